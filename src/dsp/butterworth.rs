//! The data system's anti-alias filter: a Butterworth low-pass ("6-pole,
//! 1.0 Hz corner, 120 dB/decade", memo section "Data Acquisition"), designed
//! digitally by `iir_filters` (bilinear transform, checked against scipy) and
//! described analytically from its analog prototype.

use super::DspError;
use iir_filters::filter::{DirectForm2Transposed, Filter};
use iir_filters::filter_design::{butter, FilterType};
use iir_filters::sos::zpk2sos;
use std::f64::consts::PI;

/// A running digital Butterworth low-pass filter.
pub struct LowPass {
    sections: DirectForm2Transposed,
    /// The first input, subtracted so the filter starts in steady state on it
    /// (unity DC gain) instead of ringing from zero.
    start_level: Option<f64>,
}

impl LowPass {
    /// Designs an `order`-pole low-pass with `corner_hz` at `sample_hz`.
    pub fn new(order: u32, corner_hz: f64, sample_hz: f64) -> Result<Self, DspError> {
        if order == 0 || order > 20 {
            return Err(DspError::Design(format!("order {order} is not in 1..=20")));
        }
        if !(corner_hz > 0.0 && sample_hz.is_finite() && corner_hz < sample_hz / 2.0) {
            return Err(DspError::Design(format!(
                "corner {corner_hz} Hz must lie between 0 and half the sample rate {sample_hz} Hz"
            )));
        }
        let zpk = butter(order, FilterType::LowPass(corner_hz), sample_hz)
            .map_err(|e| DspError::Design(e.to_string()))?;
        let sos = zpk2sos(&zpk, None).map_err(|e| DspError::Design(e.to_string()))?;
        Ok(LowPass {
            sections: DirectForm2Transposed::new(&sos),
            start_level: None,
        })
    }

    /// Filters one sample.
    pub fn step(&mut self, input: f64) -> f64 {
        let level = *self.start_level.get_or_insert(input);
        self.sections.filter(input - level) + level
    }
}

/// Filters a whole signal (see [`LowPass::new`]).
pub fn low_pass(
    order: u32,
    corner_hz: f64,
    sample_hz: f64,
    signal: &[f64],
) -> Result<Vec<f64>, DspError> {
    let mut filter = LowPass::new(order, corner_hz, sample_hz)?;
    Ok(signal.iter().map(|&x| filter.step(x)).collect())
}

/// Poles of the analog Butterworth prototype with a 1 rad/s corner, as
/// (decay, frequency) pairs: p_k = -sin(u_k) + i cos(u_k), u_k = (2k+1)π/(2n).
fn prototype_poles(order: u32) -> impl Iterator<Item = (f64, f64)> {
    let n = order as f64;
    (0..order).map(move |k| {
        let u = (2.0 * k as f64 + 1.0) * PI / (2.0 * n);
        (u.sin(), u.cos())
    })
}

/// Phase delay (s) of the analog Butterworth low-pass at `f_hz`: −phase/ω,
/// with the phase of H(iω) = Π 1/(iω/ωc − p_k) summed pole by pole so that it
/// is continuous (each term lies in (−π/2, π/2)). Tends to Σ sin(u_k)/ωc at
/// DC: 0.615 s for 6 poles at 1.0 Hz.
pub fn butterworth_phase_delay(order: u32, corner_hz: f64, f_hz: f64) -> f64 {
    let corner_rad_s = 2.0 * PI * corner_hz;
    let x = f_hz / corner_hz;
    if x.abs() < 1e-9 {
        return prototype_poles(order).map(|(decay, _)| decay).sum::<f64>() / corner_rad_s;
    }
    let phase_lag: f64 = prototype_poles(order)
        .map(|(decay, freq)| (x - freq).atan2(decay))
        .sum();
    phase_lag / (2.0 * PI * f_hz)
}

/// Gain |H(iω)| of the analog Butterworth low-pass: 1/sqrt(1 + (f/fc)^(2n)).
pub fn butterworth_gain(order: u32, corner_hz: f64, f_hz: f64) -> f64 {
    1.0 / (1.0 + (f_hz / corner_hz).powi(2 * order as i32)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analytic_delay_matches_memo_range() {
        // MAGIC-NOTES §6: 0.615 s at low frequency, about 0.665 s at 0.7 Hz.
        assert!((butterworth_phase_delay(6, 1.0, 0.0) - 0.6149).abs() < 1e-3);
        assert!((butterworth_phase_delay(6, 1.0, 0.05) - 0.615).abs() < 2e-3);
        let at_07 = butterworth_phase_delay(6, 1.0, 0.7);
        assert!((0.655..0.675).contains(&at_07), "{at_07}");
        assert!((butterworth_gain(6, 1.0, 1.0) - 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn bad_design_is_an_error() {
        assert!(LowPass::new(0, 1.0, 300.0).is_err());
        assert!(LowPass::new(6, 200.0, 300.0).is_err());
        assert!(LowPass::new(6, f64::NAN, 300.0).is_err());
    }
}
