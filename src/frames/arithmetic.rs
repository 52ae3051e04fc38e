//! Arithmetic commands: frame with constant, frame with frame, copy.

use super::{finite, FrameResult, Workspace};

const OVERFLOW: &str = "the arithmetic overflowed";

impl Workspace {
    /// `addc S c D`: D = S + c.
    pub fn addc(&mut self, src: i64, c: f64, dest: i64) -> FrameResult<()> {
        finite("addc", "the constant", c)?;
        self.map1("addc", src, dest, OVERFLOW, |v| v + c)
    }

    /// `multc S c D`: D = S · c.
    pub fn multc(&mut self, src: i64, c: f64, dest: i64) -> FrameResult<()> {
        finite("multc", "the constant", c)?;
        self.map1("multc", src, dest, OVERFLOW, |v| v * c)
    }

    /// `divc S c D`: D = S / c.
    pub fn divc(&mut self, src: i64, c: f64, dest: i64) -> FrameResult<()> {
        finite("divc", "the constant", c)?;
        if c == 0.0 {
            return Err(super::FrameError::Invalid {
                command: "divc",
                message: "division by the constant 0".into(),
            });
        }
        self.map1("divc", src, dest, OVERFLOW, |v| v / c)
    }

    /// `add A B D`: D = A + B.
    pub fn add(&mut self, a: i64, b: i64, dest: i64) -> FrameResult<()> {
        self.map2("add", a, b, dest, OVERFLOW, |x, y| x + y)
    }

    /// `sub A B D`: D = A − B.
    pub fn sub(&mut self, a: i64, b: i64, dest: i64) -> FrameResult<()> {
        self.map2("sub", a, b, dest, OVERFLOW, |x, y| x - y)
    }

    /// `mult A B D`: D = A · B.
    pub fn mult(&mut self, a: i64, b: i64, dest: i64) -> FrameResult<()> {
        self.map2("mult", a, b, dest, OVERFLOW, |x, y| x * y)
    }

    /// `div A B D`: D = A / B; a zero in B is an error naming the point.
    pub fn div(&mut self, a: i64, b: i64, dest: i64) -> FrameResult<()> {
        self.map2("div", a, b, dest, "the divisor is zero there", |x, y| x / y)
    }

    /// `move S D`: D = S.
    pub fn move_frame(&mut self, src: i64, dest: i64) -> FrameResult<()> {
        self.map1("move", src, dest, OVERFLOW, |v| v)
    }

    /// `abs S D`: D = |S|.
    pub fn abs(&mut self, src: i64, dest: i64) -> FrameResult<()> {
        self.map1("abs", src, dest, OVERFLOW, f64::abs)
    }

    /// `sqrtfr S D`: D = √S; a negative value is an error naming the point.
    pub fn sqrtfr(&mut self, src: i64, dest: i64) -> FrameResult<()> {
        self.map1(
            "sqrtfr",
            src,
            dest,
            "the value there is negative",
            f64::sqrt,
        )
    }
}

#[cfg(test)]
mod tests {
    use crate::frames::{FrameError, Workspace};

    fn ws(values: &[f64]) -> Workspace {
        let mut ws = Workspace::new();
        ws.set_frame("test", 1, values.to_vec()).unwrap();
        ws.point(1, values.len() as i64).unwrap();
        ws
    }

    #[test]
    fn constants_and_frames() {
        let mut ws = ws(&[1.0, 2.0, 4.0]);
        ws.addc(1, 0.5, 2).unwrap();
        assert_eq!(ws.frame(2).unwrap().values, [1.5, 2.5, 4.5]);
        ws.multc(2, -2.0, 3).unwrap();
        assert_eq!(ws.frame(3).unwrap().values, [-3.0, -5.0, -9.0]);
        ws.sub(3, 1, 4).unwrap();
        assert_eq!(ws.frame(4).unwrap().values, [-4.0, -7.0, -13.0]);
        ws.mult(1, 1, 5).unwrap();
        assert_eq!(ws.frame(5).unwrap().values, [1.0, 4.0, 16.0]);
        ws.div(5, 1, 6).unwrap();
        assert_eq!(ws.frame(6).unwrap().values, [1.0, 2.0, 4.0]);
        ws.divc(6, 4.0, 6).unwrap();
        assert_eq!(ws.frame(6).unwrap().values, [0.25, 0.5, 1.0]);
        ws.abs(3, 7).unwrap();
        assert_eq!(ws.frame(7).unwrap().values, [3.0, 5.0, 9.0]);
        ws.sqrtfr(5, 8).unwrap();
        assert_eq!(ws.frame(8).unwrap().values, [1.0, 2.0, 4.0]);
        ws.add(1, 1, 1).unwrap(); // same frame as sources and destination
        assert_eq!(ws.frame(1).unwrap().values, [2.0, 4.0, 8.0]);
    }

    #[test]
    fn only_the_range_is_written_and_short_destinations_grow() {
        let mut ws = ws(&[1.0, 2.0, 3.0, 4.0]);
        ws.set_frame("test", 2, vec![9.0, 9.0]).unwrap();
        ws.point(2, 3).unwrap();
        ws.multc(1, 10.0, 2).unwrap();
        assert_eq!(ws.frame(2).unwrap().values, [9.0, 20.0, 30.0]);
        ws.move_frame(1, 3).unwrap();
        assert_eq!(ws.frame(3).unwrap().values, [0.0, 2.0, 3.0]);
    }

    #[test]
    fn errors_leave_the_destination_alone() {
        let mut ws = ws(&[1.0, 0.0, 2.0]);
        ws.move_frame(1, 2).unwrap();
        let err = ws.div(1, 2, 2).unwrap_err();
        assert!(
            matches!(
                err,
                FrameError::NotFiniteResult {
                    point: 2,
                    frame: 2,
                    ..
                }
            ),
            "{err}"
        );
        assert_eq!(ws.frame(2).unwrap().values, [1.0, 0.0, 2.0]);
        assert!(ws.addc(1, f64::NAN, 2).is_err());
        assert!(ws
            .sqrtfr(3, 4)
            .unwrap_err()
            .to_string()
            .contains("never been written"));
        assert!(ws
            .addc(0, 1.0, 2)
            .unwrap_err()
            .to_string()
            .contains("frame 0 does not exist"));
        assert!(ws.addc(1, 1.0, 257).is_err());
        ws.point(1, 4).unwrap();
        let past = ws.addc(1, 1.0, 2).unwrap_err().to_string();
        assert!(past.contains("runs past the end of frame 1"), "{past}");
        assert!(ws.point(5, 3).is_err());
        assert!(ws.point(0, 3).is_err());
    }
}
