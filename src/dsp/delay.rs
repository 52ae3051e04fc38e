//! Fractional delays of sampled signals, so that the unfiltered arm angle can
//! be shifted by the filter's actual phase delay at the arm frequency
//! (0.615 to 0.665 s) instead of the memo's two whole samples (0.667 s).

use super::DspError;

/// Unwraps an angle sequence in degrees: removes the ±360° jumps so that the
/// result is continuous (each step taken in (−180°, 180°]).
pub fn unwrap_deg(angles_deg: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(angles_deg.len());
    let mut previous_raw = 0.0;
    let mut previous_unwrapped = 0.0;
    for (i, &raw) in angles_deg.iter().enumerate() {
        let value = if i == 0 {
            raw
        } else {
            previous_unwrapped + wrap_deg_180(raw - previous_raw)
        };
        out.push(value);
        previous_raw = raw;
        previous_unwrapped = value;
    }
    out
}

/// Wraps an angle in degrees into (−180, 180].
pub fn wrap_deg_180(angle_deg: f64) -> f64 {
    let wrapped = angle_deg - 360.0 * (angle_deg / 360.0).round();
    if wrapped <= -180.0 {
        wrapped + 360.0
    } else {
        wrapped
    }
}

/// Wraps an angle in degrees into [0, 360).
pub fn wrap_deg_360(angle_deg: f64) -> f64 {
    let wrapped = angle_deg.rem_euclid(360.0);
    if wrapped >= 360.0 {
        0.0
    } else {
        wrapped
    }
}

/// Delays a sampled, smooth (e.g. unwrapped) signal by `delay_samples`
/// (any real number of samples): out[i] = signal(i − delay), read by
/// 4-point (cubic) Lagrange interpolation. Points that would need samples
/// before the start or after the end are extrapolated linearly from the two
/// nearest samples, which suits a nearly linear unwrapped arm angle.
pub fn fractional_delay(signal: &[f64], delay_samples: f64) -> Result<Vec<f64>, DspError> {
    if !delay_samples.is_finite() {
        return Err(DspError::Argument(format!(
            "delay {delay_samples} samples is not finite"
        )));
    }
    let n = signal.len();
    if n < 4 {
        return Err(DspError::Argument(format!(
            "a fractional delay needs at least 4 samples, got {n}"
        )));
    }
    let last = (n - 1) as f64;
    Ok((0..n)
        .map(|i| {
            let at = i as f64 - delay_samples;
            if at < 1.0 {
                linear(signal[0], signal[1], at)
            } else if at > last - 1.0 {
                linear(signal[n - 2], signal[n - 1], at - (last - 1.0))
            } else {
                cubic_lagrange(signal, at)
            }
        })
        .collect())
}

fn linear(y0: f64, y1: f64, u: f64) -> f64 {
    y0 + (y1 - y0) * u
}

/// Cubic through samples j−1, j, j+1, j+2 with j = floor(at), 1 ≤ at ≤ n−2.
pub fn cubic_lagrange(signal: &[f64], at: f64) -> f64 {
    let j = (at.floor() as usize).min(signal.len() - 3);
    let u = at - j as f64;
    let (ym, y0, y1, y2) = (signal[j - 1], signal[j], signal[j + 1], signal[j + 2]);
    let wm = -u * (u - 1.0) * (u - 2.0) / 6.0;
    let w0 = (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0;
    let w1 = -(u + 1.0) * u * (u - 2.0) / 2.0;
    let w2 = (u + 1.0) * u * (u - 1.0) / 6.0;
    wm * ym + w0 * y0 + w1 * y1 + w2 * y2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_and_wrap() {
        let unwrapped = unwrap_deg(&[350.0, 355.0, 2.0, 8.0, 359.0]);
        assert_eq!(unwrapped, vec![350.0, 355.0, 362.0, 368.0, 359.0]);
        assert_eq!(wrap_deg_180(190.0), -170.0);
        assert_eq!(wrap_deg_180(-180.0), 180.0);
        assert_eq!(wrap_deg_360(-1.0), 359.0);
    }

    #[test]
    fn delays_a_cubic_exactly_and_a_sine_closely() {
        let cubic: Vec<f64> = (0..20)
            .map(|i| (i as f64).powi(3) * 0.01 + i as f64)
            .collect();
        let delayed = fractional_delay(&cubic, 1.85).unwrap();
        for (i, v) in delayed.iter().enumerate().skip(3).take(14) {
            let t = i as f64 - 1.85;
            assert!((v - (t.powi(3) * 0.01 + t)).abs() < 1e-9);
        }
        // A 0.12 Hz sine sampled at 3 Hz, delayed 0.64 s: error below 1e-3.
        let w = 2.0 * std::f64::consts::PI * 0.12 / 3.0;
        let sine: Vec<f64> = (0..200).map(|i| (w * i as f64).sin()).collect();
        let shifted = fractional_delay(&sine, 1.92).unwrap();
        for (i, v) in shifted.iter().enumerate().skip(4).take(190) {
            assert!((v - (w * (i as f64 - 1.92)).sin()).abs() < 1e-3);
        }
        assert!(fractional_delay(&sine, f64::NAN).is_err());
        assert!(fractional_delay(&sine[..3], 1.0).is_err());
    }
}
