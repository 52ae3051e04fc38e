//! Trigonometric commands. A trailing `degrees` flag of 1 means the angles
//! are in degrees, as in MAGIC's `sinfr 1 10 1`; 0 means radians.

use super::{FrameResult, Workspace};

const IMPOSSIBLE: &str = "the input was not finite";

fn to_radians(degrees: bool) -> f64 {
    if degrees {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    }
}

impl Workspace {
    /// `sinfr S D deg`: D = sin S.
    pub fn sinfr(&mut self, src: i64, dest: i64, degrees: bool) -> FrameResult<()> {
        let k = to_radians(degrees);
        self.map1("sinfr", src, dest, IMPOSSIBLE, |v| (v * k).sin())
    }

    /// `cosfr S D deg`: D = cos S.
    pub fn cosfr(&mut self, src: i64, dest: i64, degrees: bool) -> FrameResult<()> {
        let k = to_radians(degrees);
        self.map1("cosfr", src, dest, IMPOSSIBLE, |v| (v * k).cos())
    }

    /// `atanfr S D deg`: D = atan S, in degrees when the flag is set.
    pub fn atanfr(&mut self, src: i64, dest: i64, degrees: bool) -> FrameResult<()> {
        let k = to_radians(degrees);
        self.map1("atanfr", src, dest, IMPOSSIBLE, |v| v.atan() / k)
    }

    /// `atan2fr Y X D deg`: D = atan2(Y, X), in degrees when the flag is set.
    pub fn atan2fr(&mut self, y: i64, x: i64, dest: i64, degrees: bool) -> FrameResult<()> {
        let k = to_radians(degrees);
        self.map2("atan2fr", y, x, dest, IMPOSSIBLE, |y, x| y.atan2(x) / k)
    }
}

#[cfg(test)]
mod tests {
    use crate::frames::Workspace;

    #[test]
    fn degrees_and_radians() {
        let mut ws = Workspace::new();
        ws.set_frame("test", 1, vec![0.0, 30.0, 90.0]).unwrap();
        ws.set_frame("test", 2, vec![1.0, -1.0, 0.0]).unwrap();
        ws.point(1, 3).unwrap();
        ws.sinfr(1, 3, true).unwrap();
        let s = &ws.frame(3).unwrap().values;
        assert!(s[0].abs() < 1e-15 && (s[1] - 0.5).abs() < 1e-15 && (s[2] - 1.0).abs() < 1e-15);
        ws.cosfr(1, 4, true).unwrap();
        assert!((ws.frame(4).unwrap().values[1] - 3f64.sqrt() / 2.0).abs() < 1e-15);
        ws.sinfr(2, 5, false).unwrap();
        assert!((ws.frame(5).unwrap().values[0] - 1f64.sin()).abs() < 1e-15);
        ws.atanfr(2, 6, true).unwrap();
        assert!((ws.frame(6).unwrap().values[1] + 45.0).abs() < 1e-12);
        ws.atan2fr(2, 2, 7, false).unwrap(); // atan2(y, y)
        assert!((ws.frame(7).unwrap().values[1] + 3.0 * std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    }
}
