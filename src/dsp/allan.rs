//! Overlapping Allan deviation (IEEE Std 952-1997, annex C) of a rate
//! signal `y` sampled every `tau0` seconds, at averaging times `m · tau0`
//! for m = 1, 2, 4, … up to a tenth of the record.
//!
//! With the integrated signal θ_k = τ0 Σ_{i<k} y_i (k = 0 … N),
//! σ²(τ) = Σ_{k=0}^{N−2m} (θ_{k+2m} − 2θ_{k+m} + θ_k)² / (2 τ² (N − 2m + 1)).
//! The mean of `y` is removed before integrating: it adds a straight line
//! to θ, which the second difference cancels, and removing it keeps θ small.

use super::DspError;

/// Averaging times (s) and deviations.
#[derive(Debug, Clone, PartialEq)]
pub struct Allan {
    pub tau: Vec<f64>,
    pub adev: Vec<f64>,
}

/// The overlapping Allan deviation on the octave grid.
pub fn allan(y: &[f64], tau0: f64) -> Result<Allan, DspError> {
    if !(tau0.is_finite() && tau0 > 0.0) {
        return Err(DspError::Argument(format!(
            "the sample interval is {tau0} s: it must be positive"
        )));
    }
    let n = y.len();
    if n < 10 {
        return Err(DspError::Argument(format!(
            "an Allan deviation needs at least 10 samples (τ up to a tenth of the record), \
             found {n}"
        )));
    }
    let mean = y.iter().sum::<f64>() / n as f64;
    let mut theta = Vec::with_capacity(n + 1);
    theta.push(0.0);
    let mut acc = 0.0;
    for &v in y {
        acc += (v - mean) * tau0;
        theta.push(acc);
    }
    let mut tau = Vec::new();
    let mut adev = Vec::new();
    let mut m = 1usize;
    while m <= n / 10 {
        let t = m as f64 * tau0;
        let count = n + 1 - 2 * m;
        let sum: f64 = (0..count)
            .map(|k| {
                let d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
                d * d
            })
            .sum();
        tau.push(t);
        adev.push((sum / (2.0 * t * t * count as f64)).sqrt());
        m *= 2;
    }
    Ok(Allan { tau, adev })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alternating_signal_has_a_known_deviation() {
        // y = ±1 alternating: m = 1 averages are ±1, consecutive differences
        // ±2, σ² = 4 / 2 = 2; m even averages are 0.
        let y: Vec<f64> = (0..100)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let a = allan(&y, 1.0).unwrap();
        assert_eq!(a.tau, [1.0, 2.0, 4.0, 8.0]);
        assert!((a.adev[0] - 2f64.sqrt()).abs() < 1e-12);
        assert!(a.adev[1..].iter().all(|v| v.abs() < 1e-12));
    }
}
