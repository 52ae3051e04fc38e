//! Statistics commands: `examine`, `regress`, `removemean`, `frar`.

use super::{frame_number, FrameError, FrameResult, Workspace};

/// What `examine` reports over the point range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    pub mean: f64,
    pub min: f64,
    pub max: f64,
    /// Sample standard deviation (n − 1 in the denominator; 0 for one point).
    pub std: f64,
    /// Number of points of the range that the frame holds.
    pub n: usize,
}

/// A least-squares straight line y = slope·x + intercept.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regression {
    pub slope: f64,
    pub intercept: f64,
    /// Pearson correlation coefficient.
    pub r: f64,
    pub n: usize,
}

impl Workspace {
    /// `examine F`: statistics of frame F over the point range. Unlike the
    /// other commands, a range running past the frame's end is clipped to it,
    /// and `n` counts the points held: that is how the memo's macros learn a
    /// trial's length (`point 1 2048; readi2 2 phi.mg2; examine 2 … num`).
    pub fn examine(&self, frame: i64) -> FrameResult<Stats> {
        let n = frame_number("examine", frame)?;
        let f = self.frame(n).ok_or(FrameError::NeverWritten {
            command: "examine",
            frame: n,
        })?;
        let first = self.range.first - 1;
        let last = self.range.last.min(f.values.len());
        if first >= last {
            return Err(FrameError::PastEnd {
                command: "examine",
                frame: n,
                range: self.range,
                len: f.values.len(),
            });
        }
        let v = &f.values[first..last];
        let count = v.len() as f64;
        let mean = v.iter().sum::<f64>() / count;
        let ss: f64 = v.iter().map(|x| (x - mean) * (x - mean)).sum();
        Ok(Stats {
            mean,
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            std: if v.len() > 1 {
                (ss / (count - 1.0)).sqrt()
            } else {
                0.0
            },
            n: v.len(),
        })
    }

    /// `regress X Y`: least-squares line of Y against X over the range.
    pub fn regress(&self, x: i64, y: i64) -> FrameResult<Regression> {
        let xs = self.values("regress", x)?;
        let ys = self.values("regress", y)?;
        let n = xs.len() as f64;
        let mx = xs.iter().sum::<f64>() / n;
        let my = ys.iter().sum::<f64>() / n;
        let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
        for (a, b) in xs.iter().zip(ys) {
            sxx += (a - mx) * (a - mx);
            syy += (b - my) * (b - my);
            sxy += (a - mx) * (b - my);
        }
        if sxx == 0.0 {
            return Err(FrameError::Invalid {
                command: "regress",
                message: format!("frame {x} is constant over the range, so no line can be fitted"),
            });
        }
        let slope = sxy / sxx;
        Ok(Regression {
            slope,
            intercept: my - slope * mx,
            r: if syy == 0.0 {
                1.0
            } else {
                sxy / (sxx * syy).sqrt()
            },
            n: xs.len(),
        })
    }

    /// `removemean S D`: D = S − mean of S over the range.
    pub fn removemean(&mut self, src: i64, dest: i64) -> FrameResult<()> {
        let v = self.values("removemean", src)?;
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        self.map1("removemean", src, dest, "the input was not finite", |x| {
            x - mean
        })
    }

    /// `frar F`: the values of frame F over the range, as an array
    /// (MAGIC's `frar 63 a`, read later as `a(n)`).
    pub fn frar(&self, frame: i64) -> FrameResult<Vec<f64>> {
        Ok(self.values("frar", frame)?.to_vec())
    }
}

#[cfg(test)]
mod tests {
    use crate::frames::Workspace;

    #[test]
    fn examine_by_hand() {
        let mut ws = Workspace::new();
        ws.set_frame("test", 1, vec![2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0])
            .unwrap();
        ws.point(1, 8).unwrap();
        let s = ws.examine(1).unwrap();
        assert_eq!((s.mean, s.min, s.max, s.n), (5.0, 2.0, 9.0, 8));
        // Sum of squares about the mean is 32; 32 / 7.
        assert!((s.std - (32.0f64 / 7.0).sqrt()).abs() < 1e-15);
        ws.point(1, 2048).unwrap();
        assert_eq!(ws.examine(1).unwrap().n, 8); // clipped to the frame
        ws.point(9, 10).unwrap();
        assert!(ws.examine(1).is_err());
    }

    #[test]
    fn regression_of_a_known_line() {
        let mut ws = Workspace::new();
        ws.set_frame("test", 1, vec![1.0, 2.0, 3.0, 4.0]).unwrap();
        ws.set_frame("test", 2, vec![3.0, 5.0, 7.0, 9.0]).unwrap();
        ws.set_frame("test", 3, vec![1.0, 0.0, 1.0, 0.0]).unwrap();
        ws.point(1, 4).unwrap();
        let r = ws.regress(1, 2).unwrap();
        assert!((r.slope - 2.0).abs() < 1e-15 && (r.intercept - 1.0).abs() < 1e-15);
        assert!((r.r - 1.0).abs() < 1e-15);
        // y = 1,0,1,0 against x = 1..4: slope −0.2, r = −0.4472.
        let r = ws.regress(1, 3).unwrap();
        assert!((r.slope + 0.2).abs() < 1e-15);
        assert!((r.r + 1.0 / 5f64.sqrt()).abs() < 1e-12);
        ws.removemean(2, 4).unwrap();
        assert_eq!(ws.frame(4).unwrap().values, [-3.0, -1.0, 1.0, 3.0]);
        ws.point(2, 3).unwrap();
        assert_eq!(ws.frar(2).unwrap(), [5.0, 7.0]);
    }
}
