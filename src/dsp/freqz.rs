//! The frequency response of a digital filter on SciPy's grid, as
//! `scipy.signal.freqz(b, a, worN=N)` and `sosfreqz(sos, worN=N)`: N
//! frequencies w_k = π k / N, k = 0 … N − 1 (the Nyquist frequency
//! excluded, `whole=False`), H(w) = Σ b_k e^{−iwk} / Σ a_k e^{−iwk}
//! (the product of the sections' for sos). Also `numpy.unwrap` for the
//! phase.

use super::filter::Section;
use super::DspError;
use crate::budget::Budget;
use rustfft::num_complex::Complex;
use std::f64::consts::PI;

type C64 = Complex<f64>;

/// A filter as `freqz` takes it.
#[derive(Debug, Clone, PartialEq)]
pub enum Design {
    Sos(Vec<Section>),
    Ba(Vec<f64>, Vec<f64>),
}

/// The most frequencies `freqz` computes.
pub const MAX_POINTS: usize = 1 << 24;

/// Σ c_k z^k by Horner (z = e^{−iw}).
fn polyval(c: &[f64], z: C64) -> C64 {
    c.iter()
        .rev()
        .fold(C64::new(0.0, 0.0), |acc, &v| acc * z + v)
}

/// H at the `n` frequencies π k / n, within `budget`.
pub fn freqz_within(design: &Design, n: usize, budget: &Budget) -> Result<Vec<C64>, DspError> {
    if n == 0 || n > MAX_POINTS {
        return Err(DspError::Argument(format!(
            "worN is {n}: it must lie in 1..={MAX_POINTS}"
        )));
    }
    let work = match design {
        Design::Sos(s) => {
            if s.is_empty() {
                return Err(DspError::Argument("the design has no sections".into()));
            }
            6 * s.len()
        }
        Design::Ba(b, a) => {
            if b.is_empty() || a.is_empty() {
                return Err(DspError::Argument(
                    "the coefficient arrays b and a must not be empty".into(),
                ));
            }
            b.len() + a.len()
        }
    };
    // The response and, from it, the gain and phase frames (or the FIR's
    // transform of 2n points).
    budget.check_items::<C64>("the frequency response", 2 * n as u64)?;
    if let Design::Ba(b, a) = design {
        if a.len() == 1 && b.len() <= 2 * n {
            // An FIR on SciPy's grid is the first n bins of its 2n-point
            // transform, as SciPy computes it (rfft(b, 2N)[:N] / a).
            let mut h = vec![C64::new(0.0, 0.0); 2 * n];
            for (v, &c) in h.iter_mut().zip(b) {
                v.re = c;
            }
            budget.check_time()?;
            rustfft::FftPlanner::<f64>::new()
                .plan_fft_forward(2 * n)
                .process(&mut h);
            h.truncate(n);
            let a0 = a[0];
            for v in h.iter_mut() {
                *v /= a0;
            }
            return Ok(h);
        }
    }
    Ok(
        budget.collect("the frequency response", n, work as u64, |k| {
            let w = PI * k as f64 / n as f64;
            let z = C64::new(w.cos(), -w.sin());
            match design {
                Design::Sos(s) => s.iter().fold(C64::new(1.0, 0.0), |acc, sec| {
                    acc * (polyval(&sec.b, z) / polyval(&sec.a, z))
                }),
                Design::Ba(b, a) => polyval(b, z) / polyval(a, z),
            }
        })?,
    )
}

/// `numpy.unwrap` (discontinuity π, period 2π).
pub fn unwrap(p: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(p.len());
    let mut correction = 0.0;
    for (i, &v) in p.iter().enumerate() {
        if i > 0 {
            let d = v - p[i - 1];
            let mut dm = (d + PI).rem_euclid(2.0 * PI) - PI;
            if dm == -PI && d > 0.0 {
                dm = PI;
            }
            if d.abs() >= PI {
                correction += dm - d;
            }
        }
        out.push(v + correction);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_two_point_mean_has_a_cosine_gain_and_a_linear_phase() {
        let h = freqz_within(
            &Design::Ba(vec![0.5, 0.5], vec![1.0]),
            8,
            &Budget::unlimited(),
        )
        .unwrap();
        for (k, v) in h.iter().enumerate() {
            let w = PI * k as f64 / 8.0;
            assert!((v.norm() - (w / 2.0).cos()).abs() < 1e-15);
            assert!((v.arg() + w / 2.0).abs() < 1e-15);
        }
        assert_eq!(unwrap(&[0.0, 3.0, -3.0]), [0.0, 3.0, 2.0 * PI - 3.0]);
    }
}
