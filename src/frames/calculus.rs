//! Calculus and delay commands: per-point derivative and integral, and the
//! delay `shift`. All work per point (multiply by the sampling rate for
//! per-second values, as the memo's macros do: `derivx 2 9; multc 9 3 9`).

use super::{finite, frame_number, FrameError, FrameResult, Workspace};

impl Workspace {
    /// `derivx S D`: D = dS/dpoint, with fourth-order differences everywhere:
    /// central inside the frame, one-sided at its first and last two points
    /// (the plain two-point difference would be 2 % low for a 0.17 Hz sine
    /// sampled at 3 Hz; these are good to 0.05 %). Like every command it reads
    /// only the range: its ends are the range's ends. Ranges of fewer than
    /// five points fall back to second-order differences.
    pub fn derivx(&mut self, src: i64, dest: i64) -> FrameResult<()> {
        self.require_points("derivx", 3, "a derivative")?;
        let dest = frame_number("derivx", dest)?;
        let s = self.values("derivx", src)?;
        let last = s.len() - 1;
        let short = s.len() < 5;
        let result: Vec<f64> = (0..s.len())
            .map(|i| {
                if short {
                    return match i {
                        0 => (-3.0 * s[0] + 4.0 * s[1] - s[2]) / 2.0,
                        i if i == last => (3.0 * s[last] - 4.0 * s[last - 1] + s[last - 2]) / 2.0,
                        i => (s[i + 1] - s[i - 1]) / 2.0,
                    };
                }
                match i {
                    0 => {
                        (-25.0 * s[0] + 48.0 * s[1] - 36.0 * s[2] + 16.0 * s[3] - 3.0 * s[4]) / 12.0
                    }
                    1 => (-3.0 * s[0] - 10.0 * s[1] + 18.0 * s[2] - 6.0 * s[3] + s[4]) / 12.0,
                    i if i == last => {
                        (25.0 * s[i] - 48.0 * s[i - 1] + 36.0 * s[i - 2] - 16.0 * s[i - 3]
                            + 3.0 * s[i - 4])
                            / 12.0
                    }
                    i if i == last - 1 => {
                        (3.0 * s[i + 1] + 10.0 * s[i] - 18.0 * s[i - 1] + 6.0 * s[i - 2] - s[i - 3])
                            / 12.0
                    }
                    i => (8.0 * (s[i + 1] - s[i - 1]) - (s[i + 2] - s[i - 2])) / 12.0,
                }
            })
            .collect();
        self.store("derivx", src, dest, &result, "the input was not finite")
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
        self.store("integx", src, dest, &result, "the integral overflowed")
    }

    /// `shift S n D`: delays by `n` points, D[i] = S[i − n]. A fractional `n`
    /// interpolates with a four-point (cubic) Lagrange polynomial; use it on
    /// smooth, unwrapped data. Points whose source lies outside the range keep
    /// the value D had (for `shift 1 2 1`, the first two points stay as read).
    pub fn shift(&mut self, src: i64, n: f64, dest: i64) -> FrameResult<()> {
        finite("shift", "the number of points", n)?;
        let dest = frame_number("shift", dest)?;
        let s = self.values("shift", src)?;
        let old = self.frames[dest].as_ref().map(|f| &f.values);
        let first = self.range.first - 1;
        let len = s.len() as isize;
        let whole = n.floor();
        let frac = n - whole;
        let whole = whole as isize;
        let result: Vec<f64> = (0..s.len())
            .map(|i| {
                let keep = old.and_then(|o| o.get(first + i).copied()).unwrap_or(0.0);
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
                    crate::dsp::delay::cubic_lagrange(s, a as f64 + t)
                } else {
                    s[a as usize] * (1.0 - t) + s[b as usize] * t
                }
            })
            .collect();
        self.store("shift", src, dest, &result, "the input was not finite")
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
        self.store("unwrapfr", src, dest, &result, "the input was not finite")
    }

    /// `flyback S D`: mends the arm-angle samples (degrees) caught in the
    /// encoder's fly-back, with the same repair armfit uses
    /// ([`crate::dsp::flyback::repair_flybacks`]): the sample furthest from its
    /// neighbours' prediction is replaced while its misfit exceeds 2° plus ten
    /// times the median misfit. Returns how many were mended.
    pub fn flyback(&mut self, src: i64, dest: i64) -> FrameResult<usize> {
        self.require_points("flyback", 3, "mending")?;
        let mut angle_deg = self.values("flyback", src)?.to_vec();
        let mended = crate::dsp::flyback::repair_flybacks(&mut angle_deg).len();
        let dest = frame_number("flyback", dest)?;
        self.store("flyback", src, dest, &angle_deg, "the input was not finite")?;
        Ok(mended)
    }

    /// Refuses a point range too short for a stencil.
    fn require_points(&self, command: &'static str, needed: usize, what: &str) -> FrameResult<()> {
        if self.range.len() < needed {
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "the point range {} holds {} points; {what} needs {needed}",
                    self.range,
                    self.range.len()
                ),
            });
        }
        Ok(())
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
    fn derivative_of_a_quartic_is_exact_everywhere() {
        // d/dp of p⁴ is 4p³; fourth-order differences are exact up to degree 4,
        // at the ends as inside.
        let mut ws = ws((1..=10).map(|p| (p as f64).powi(4)).collect());
        ws.derivx(1, 2).unwrap();
        let d = &ws.frame(2).unwrap().values;
        for p in 1..=10 {
            assert!(
                (d[p - 1] - 4.0 * (p * p * p) as f64).abs() < 1e-9,
                "point {p}: {}",
                d[p - 1]
            );
        }
        // Three points: second-order differences, exact for p², derivative 2p.
        let mut ws = ws_from(vec![1.0, 4.0, 9.0]);
        ws.derivx(1, 2).unwrap();
        assert_eq!(ws.frame(2).unwrap().values, [2.0, 4.0, 6.0]);
    }

    fn ws_from(values: Vec<f64>) -> Workspace {
        ws(values)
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

    #[test]
    fn flyback_mends_only_garbage() {
        // 14.4° a sample; sample 4 caught mid-fly-back at 200°.
        let good: Vec<f64> = (0..10)
            .map(|k| (330.0 + 14.4 * k as f64).rem_euclid(360.0))
            .collect();
        let mut bad = good.clone();
        bad[4] = 200.0;
        let mut ws = ws(bad);
        assert_eq!(ws.flyback(1, 2).unwrap(), 1);
        for (got, want) in ws.frame(2).unwrap().values.iter().zip(&good) {
            assert!((got - want).abs() < 1e-9, "{got} against {want}");
        }
        let mut ws2 = super::tests::ws(good.clone());
        assert_eq!(ws2.flyback(1, 2).unwrap(), 0);
    }

    fn ws_cubic() -> Workspace {
        ws((1..=10).map(|p| (p as f64).powi(3) - p as f64).collect())
    }
}
