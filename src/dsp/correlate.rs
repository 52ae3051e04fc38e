//! Cross-correlation and lag estimation between two sampled signals.
//!
//! `xcorr` gives `c[τ] = Σₙ a[n] · b[n + τ]` for every lag at which the two
//! overlap, by FFT (as `numpy.correlate(b, a, "full")`). `finddelay` removes
//! the means, takes the lag of the largest correlation, then refines it
//! below one sample on the band-limited (trigonometric) interpolation of the
//! correlation, by Newton's method on its derivative: exact for a delayed
//! copy of a band-limited signal, where a parabola through three points is
//! biased by up to a tenth of a sample.

use super::DspError;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

type C64 = Complex<f64>;

/// The spectra of `a` and `b` zero-padded to `len` and their cross
/// spectrum `conj(A) · B`.
fn cross_spectrum(a: &[f64], b: &[f64], len: usize) -> Vec<C64> {
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(len);
    let mut fa: Vec<C64> = a.iter().map(|&v| C64::new(v, 0.0)).collect();
    fa.resize(len, C64::new(0.0, 0.0));
    let mut fb: Vec<C64> = b.iter().map(|&v| C64::new(v, 0.0)).collect();
    fb.resize(len, C64::new(0.0, 0.0));
    fft.process(&mut fa);
    fft.process(&mut fb);
    fa.iter().zip(&fb).map(|(x, y)| x.conj() * y).collect()
}

fn check(a: &[f64], b: &[f64]) -> Result<(), DspError> {
    if a.is_empty() || b.is_empty() {
        return Err(DspError::Argument("a signal is empty".into()));
    }
    Ok(())
}

/// The full cross-correlation: `c[τ]` for τ from `−(len a − 1)` to
/// `len b − 1`, in that order.
pub fn xcorr(a: &[f64], b: &[f64]) -> Result<Vec<f64>, DspError> {
    check(a, b)?;
    let len = (a.len() + b.len() - 1).next_power_of_two();
    let mut c = cross_spectrum(a, b, len);
    FftPlanner::<f64>::new()
        .plan_fft_inverse(len)
        .process(&mut c);
    let scale = 1.0 / len as f64;
    let neg = a.len() - 1;
    Ok((0..a.len() + b.len() - 1)
        .map(|i| {
            let lag = i as i64 - neg as i64;
            c[lag.rem_euclid(len as i64) as usize].re * scale
        })
        .collect())
}

/// A lag estimate: `lag` samples (positive when `b` lags `a`) and the
/// correlation coefficient there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delay {
    pub lag: f64,
    pub r: f64,
}

/// The lag of `b` behind `a`, in samples, refined below one sample.
pub fn finddelay(a: &[f64], b: &[f64]) -> Result<Delay, DspError> {
    check(a, b)?;
    if a.len() < 4 || b.len() < 4 {
        return Err(DspError::Argument(format!(
            "a lag estimate needs at least 4 points in each signal, found {} and {}",
            a.len(),
            b.len()
        )));
    }
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let (ma, mb) = (mean(a), mean(b));
    let a: Vec<f64> = a.iter().map(|v| v - ma).collect();
    let b: Vec<f64> = b.iter().map(|v| v - mb).collect();
    let ea: f64 = a.iter().map(|v| v * v).sum();
    let eb: f64 = b.iter().map(|v| v * v).sum();
    if ea == 0.0 || eb == 0.0 {
        return Err(DspError::Argument(
            "a signal is constant: it has no lag to find".into(),
        ));
    }
    let len = (a.len() + b.len() - 1).next_power_of_two();
    let spectrum = cross_spectrum(&a, &b, len);
    let mut c = spectrum.clone();
    FftPlanner::<f64>::new()
        .plan_fft_inverse(len)
        .process(&mut c);
    let at = |lag: i64| c[lag.rem_euclid(len as i64) as usize].re / len as f64;
    let lo = -(a.len() as i64 - 1);
    let hi = b.len() as i64 - 1;
    let peak = (lo..=hi)
        .max_by(|&x, &y| at(x).total_cmp(&at(y)))
        .expect("non-empty");
    // Trigonometric interpolation: c(τ) = (1/L) Re Σ C_k e^{iω_k τ}, ω_k
    // signed, and its first two derivatives.
    let omega: Vec<f64> = (0..len)
        .map(|k| {
            let k = if k > len / 2 {
                k as f64 - len as f64
            } else {
                k as f64
            };
            2.0 * std::f64::consts::PI * k / len as f64
        })
        .collect();
    let derivs = |tau: f64| {
        let (mut c0, mut c1, mut c2) = (0.0, 0.0, 0.0);
        for (s, &w) in spectrum.iter().zip(&omega) {
            let e = C64::from_polar(1.0, w * tau);
            let v = s * e;
            c0 += v.re;
            c1 -= w * v.im;
            c2 -= w * w * v.re;
        }
        let l = len as f64;
        (c0 / l, c1 / l, c2 / l)
    };
    let start = peak as f64;
    let mut tau = start;
    let mut refined = true;
    for _ in 0..30 {
        let (_, d1, d2) = derivs(tau);
        if d2 >= 0.0 {
            refined = false;
            break;
        }
        let step = d1 / d2;
        tau -= step;
        if (tau - start).abs() > 1.0 {
            refined = false;
            break;
        }
        if step.abs() < 1e-10 {
            break;
        }
    }
    if !refined {
        tau = start;
    }
    let (peak_value, _, _) = derivs(tau);
    Ok(Delay {
        lag: tau,
        r: peak_value / (ea * eb).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xcorr_matches_the_sum() {
        let a = [1.0, 2.0, -1.0];
        let b = [0.5, 0.0, 3.0, 1.0];
        let c = xcorr(&a, &b).unwrap();
        assert_eq!(c.len(), 6);
        for (i, v) in c.iter().enumerate() {
            let lag = i as i64 - 2;
            let mut want = 0.0;
            for n in 0..3i64 {
                let m = n + lag;
                if (0..4).contains(&m) {
                    want += a[n as usize] * b[m as usize];
                }
            }
            assert!((v - want).abs() < 1e-12, "lag {lag}: {v} vs {want}");
        }
    }

    #[test]
    fn an_integer_lag_is_found() {
        let a: Vec<f64> = (0..200).map(|i| ((i * 7919) % 101) as f64).collect();
        let mut b = vec![0.0; 5];
        b.extend_from_slice(&a[..195]);
        let d = finddelay(&a, &b).unwrap();
        assert!((d.lag - 5.0).abs() < 0.05, "{d:?}");
    }
}
