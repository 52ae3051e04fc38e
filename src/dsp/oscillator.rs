//! A driven, damped second-order sensor, ẍ + 2ζẋ + ω0²x = ω0²u (the memo's
//! oscillator behind Eqs. 12 and 13, with ζ a decay RATE in 1/s), discretised
//! by the trapezoidal rule (bilinear transform): A-stable at any step, so the
//! 131 Hz accelerometer runs at the same internal rate as the 0.5 Hz
//! inclinometer, and accurate to (ωT)²/12 at the rig's frequencies.

use super::DspError;

/// The oscillator's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    /// Natural (undamped) angular frequency ω0, rad/s.
    pub natural_rad_s: f64,
    /// Decay rate ζ, 1/s (= damping ratio × ω0).
    pub decay_per_s: f64,
}

impl Oscillator {
    /// From a natural frequency in Hz and a damping ratio (the manufacturers'
    /// way of stating it: "3.2 Hz, damping 0.3").
    pub fn from_ratio(natural_hz: f64, damping_ratio: f64) -> Self {
        let natural_rad_s = 2.0 * std::f64::consts::PI * natural_hz;
        Oscillator {
            natural_rad_s,
            decay_per_s: damping_ratio * natural_rad_s,
        }
    }

    /// Gain G at `f_hz` (memo Eq. 12).
    pub fn gain(&self, f_hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let w0sq = self.natural_rad_s.powi(2);
        w0sq / ((w0sq - w * w).powi(2) + 4.0 * self.decay_per_s.powi(2) * w * w).sqrt()
    }

    /// Time delay τ (s) at `f_hz` (memo Eq. 13, the phase taken in (0, π)).
    pub fn delay_s(&self, f_hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let w0sq = self.natural_rad_s.powi(2);
        if w == 0.0 {
            return 2.0 * self.decay_per_s / w0sq;
        }
        (2.0 * self.decay_per_s * w).atan2(w0sq - w * w) / w
    }
}

/// The oscillator running at a fixed step, as a direct-form-II-transposed
/// biquad.
#[derive(Debug, Clone)]
pub struct RunningOscillator {
    b: [f64; 3],
    a: [f64; 2],
    state: [f64; 2],
    started: bool,
}

impl RunningOscillator {
    pub fn new(constants: Oscillator, sample_hz: f64) -> Result<Self, DspError> {
        let Oscillator {
            natural_rad_s: w0,
            decay_per_s: zeta,
        } = constants;
        if !(w0 > 0.0 && zeta >= 0.0 && sample_hz > 0.0 && sample_hz.is_finite()) {
            return Err(DspError::Argument(format!(
                "oscillator needs ω0 > 0, ζ ≥ 0 and a positive sample rate (got {w0}, {zeta}, {sample_hz})"
            )));
        }
        // s = K (z − 1)/(z + 1), K = 2/T.
        let k = 2.0 * sample_hz;
        let w0sq = w0 * w0;
        let a0 = k * k + 2.0 * zeta * k + w0sq;
        let a1 = 2.0 * (w0sq - k * k);
        let a2 = k * k - 2.0 * zeta * k + w0sq;
        Ok(RunningOscillator {
            b: [w0sq / a0, 2.0 * w0sq / a0, w0sq / a0],
            a: [a1 / a0, a2 / a0],
            state: [0.0; 2],
            started: false,
        })
    }

    /// Advances one step with input `u`; the first call starts at rest on it.
    pub fn step(&mut self, u: f64) -> f64 {
        if !self.started {
            // Steady state of the DF2T form for a constant input (unity DC gain).
            self.state[1] = (self.b[2] - self.a[1]) * u;
            self.state[0] = (self.b[1] - self.a[0]) * u + self.state[1];
            self.started = true;
        }
        let y = self.b[0] * u + self.state[0];
        self.state[0] = self.b[1] * u - self.a[0] * y + self.state[1];
        self.state[1] = self.b[2] * u - self.a[1] * y;
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_at_rest_and_follows_dc() {
        let mut osc = RunningOscillator::new(Oscillator::from_ratio(3.2, 0.3), 300.0).unwrap();
        for _ in 0..10 {
            assert!((osc.step(2.5) - 2.5).abs() < 1e-12);
        }
        assert!(RunningOscillator::new(Oscillator::from_ratio(0.0, 0.3), 300.0).is_err());
    }

    #[test]
    fn low_frequency_delay_is_two_zeta_over_w0_squared() {
        let osc = Oscillator::from_ratio(131.0, 0.71);
        assert!(
            (osc.delay_s(1e-6) - 2.0 * 0.71 / (2.0 * std::f64::consts::PI * 131.0)).abs() < 1e-9
        );
        assert!((osc.gain(0.3) - 1.0).abs() < 1e-4);
    }
}
