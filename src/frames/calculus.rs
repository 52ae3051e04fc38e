//! Calculus and delay commands: per-point derivative and integral, and the
//! delay `shift`. All work per point (multiply by the sampling rate for
//! per-second values, as the memo's macros do: `derivx 2 9; multc 9 3 9`).

use super::{finite, frame_number, FrameError, FrameResult, Workspace};

impl Workspace {
    /// `derivx S D`: D = dS/dpoint. Interior points use the fourth-order
    /// central stencil (error 0.05 % for a 0.17 Hz sine at 3 Hz, where the
    /// plain two-point difference is 2 % low); points one step from either end
    /// of the frame use the central difference, the end points a one-sided
    /// difference. Neighbours outside the point range but inside the frame
    /// are used: a derivative needs them.
    pub fn derivx(&mut self, src: i64, dest: i64) -> FrameResult<()> {
        let n_src = self.source_checked("derivx", src)?;
        let dest = frame_number("derivx", dest)?;
        let s = &self.frames[n_src].as_ref().expect("checked").values;
        if s.len() < 2 {
            return Err(FrameError::Invalid {
                command: "derivx",
                message: format!(
                    "frame {n_src} has {} point; a derivative needs two",
                    s.len()
                ),
            });
        }
        let last = s.len() - 1;
        let result: Vec<f64> = self
            .range
            .indices()
            .map(|i| {
                if i >= 2 && i + 2 <= last {
                    (8.0 * (s[i + 1] - s[i - 1]) - (s[i + 2] - s[i - 2])) / 12.0
                } else if i >= 1 && i < last {
                    (s[i + 1] - s[i - 1]) / 2.0
                } else if i == 0 {
                    s[1] - s[0]
                } else {
                    s[last] - s[last - 1]
                }
            })
            .collect();
        self.store("derivx", dest, &result, "the input was not finite")
    }

    /// `integx S D`: cumulative trapezoidal integral per point, zero at the
    /// first point of the range.
    pub fn integx(&mut self, src: i64, dest: i64) -> FrameResult<()> {
        let s = self.values("integx", src)?;
        let mut result = Vec::with_capacity(s.len());
        let mut sum = 0.0;
        result.push(0.0);
        for pair in s.windows(2) {
            sum += 0.5 * (pair[0] + pair[1]);
            result.push(sum);
        }
        let dest = frame_number("integx", dest)?;
        self.store("integx", dest, &result, "the integral overflowed")
    }

    /// `shift S n D`: delays by `n` points, D[i] = S[i − n]. A fractional `n`
    /// interpolates with a four-point (cubic) Lagrange polynomial; use it on
    /// smooth, unwrapped data. Points whose source lies outside frame S keep
    /// the value D had (for `shift 1 2 1`, the first two points stay as read).
    pub fn shift(&mut self, src: i64, n: f64, dest: i64) -> FrameResult<()> {
        finite("shift", "the number of points", n)?;
        let n_src = self.source_checked("shift", src)?;
        let dest = frame_number("shift", dest)?;
        let s = &self.frames[n_src].as_ref().expect("checked").values;
        let old = self.frames[dest].as_ref().map(|f| &f.values);
        let len = s.len() as isize;
        let whole = n.floor();
        let frac = n - whole;
        let whole = whole as isize;
        let result: Vec<f64> = self
            .range
            .indices()
            .map(|i| {
                let keep = old.and_then(|o| o.get(i).copied()).unwrap_or(0.0);
                // The delayed sample lies between j = i − whole − 1 and j + 1.
                let j = i as isize - whole;
                if frac == 0.0 {
                    return if (0..len).contains(&j) {
                        s[j as usize]
                    } else {
                        keep
                    };
                }
                // x = j − frac lies between j − 1 and j.
                let (a, b) = (j - 1, j);
                if a < 0 || b >= len {
                    return keep;
                }
                let t = 1.0 - frac; // position of x past sample a, in [0, 1)
                if a >= 1 && b + 1 < len {
                    let (p0, p1, p2, p3) = (
                        s[(a - 1) as usize],
                        s[a as usize],
                        s[b as usize],
                        s[(b + 1) as usize],
                    );
                    // Lagrange cubic through points at −1, 0, 1, 2.
                    -t * (t - 1.0) * (t - 2.0) / 6.0 * p0
                        + (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0 * p1
                        - (t + 1.0) * t * (t - 2.0) / 2.0 * p2
                        + (t + 1.0) * t * (t - 1.0) / 6.0 * p3
                } else {
                    s[a as usize] * (1.0 - t) + s[b as usize] * t
                }
            })
            .collect();
        self.store("shift", dest, &result, "the input was not finite")
    }

    /// `unwrapfr S D period`: removes the jumps of a wrapped angle (360 → 0
    /// at the arm's fly-back) so that it rises smoothly, for a fractional
    /// `shift`. Each step larger than half a period is taken as a wrap.
    pub fn unwrapfr(&mut self, src: i64, dest: i64, period: f64) -> FrameResult<()> {
        finite("unwrapfr", "the period", period)?;
        if period <= 0.0 {
            return Err(FrameError::Invalid {
                command: "unwrapfr",
                message: format!("the period must be positive, found {period}"),
            });
        }
        let s = self.values("unwrapfr", src)?;
        let mut result = Vec::with_capacity(s.len());
        let mut offset = 0.0;
        for (i, &v) in s.iter().enumerate() {
            if i > 0 {
                let step = v - s[i - 1];
                offset -= period * (step / period).round();
            }
            result.push(v + offset);
        }
        let dest = frame_number("unwrapfr", dest)?;
        self.store("unwrapfr", dest, &result, "the input was not finite")
    }

    /// Like `source`, returning the frame's index.
    pub(super) fn source_checked(&self, command: &'static str, number: i64) -> FrameResult<usize> {
        self.source(command, number)
    }
}

#[cfg(test)]
mod tests {
    use crate::frames::Workspace;

    fn ws(values: Vec<f64>) -> Workspace {
        let mut ws = Workspace::new();
        let n = values.len() as i64;
        ws.set_frame("test", 1, values).unwrap();
        ws.point(1, n).unwrap();
        ws
    }

    #[test]
    fn derivative_of_a_cubic_is_exact_inside() {
        // d/dp of p³ is 3p²; the 5-point stencil is exact for polynomials up to degree 4.
        let mut ws = ws((1..=10).map(|p| (p as f64).powi(3)).collect());
        ws.derivx(1, 2).unwrap();
        let d = &ws.frame(2).unwrap().values;
        for p in 3..=8 {
            assert!((d[p - 1] - 3.0 * (p * p) as f64).abs() < 1e-9, "point {p}");
        }
        // Point 2 uses the central difference: (27 - 1) / 2 = 13.
        assert_eq!(d[1], 13.0);
        // The ends are one-sided: 8 - 1 = 7 and 1000 - 729 = 271.
        assert_eq!(d[0], 7.0);
        assert_eq!(d[9], 271.0);
    }

    #[test]
    fn integral_of_a_line() {
        let mut ws = ws(vec![0.0, 1.0, 2.0, 3.0]);
        ws.integx(1, 2).unwrap();
        assert_eq!(ws.frame(2).unwrap().values, [0.0, 0.5, 2.0, 4.5]);
    }

    #[test]
    fn integer_and_fractional_shifts() {
        let mut ws = ws(vec![10.0, 11.0, 12.0, 13.0, 14.0]);
        ws.shift(1, 2.0, 2).unwrap();
        assert_eq!(ws.frame(2).unwrap().values, [0.0, 0.0, 10.0, 11.0, 12.0]);
        ws.shift(1, 2.0, 1).unwrap(); // in place: the first two points stay
        assert_eq!(ws.frame(1).unwrap().values, [10.0, 11.0, 10.0, 11.0, 12.0]);
        // A cubic through equally spaced samples of a cubic is exact.
        let mut ws = ws_cubic();
        ws.shift(1, 0.25, 2).unwrap();
        let d = &ws.frame(2).unwrap().values;
        for p in 3..=8 {
            let x = p as f64 - 0.25;
            assert!(
                (d[p - 1] - (x * x * x - x)).abs() < 1e-9,
                "point {p}: {}",
                d[p - 1]
            );
        }
        ws.shift(1, -1.5, 3).unwrap(); // an advance
        let x = 4.0 + 1.5;
        assert!((ws.frame(3).unwrap().values[3] - (x * x * x - x)).abs() < 1e-9);
    }

    #[test]
    fn unwrap_removes_wraps() {
        let mut ws = ws(vec![350.0, 355.0, 2.0, 7.0, 359.0]);
        ws.unwrapfr(1, 2, 360.0).unwrap();
        assert_eq!(
            ws.frame(2).unwrap().values,
            [350.0, 355.0, 362.0, 367.0, 359.0]
        );
    }

    fn ws_cubic() -> Workspace {
        ws((1..=10).map(|p| (p as f64).powi(3) - p as f64).collect())
    }
}
