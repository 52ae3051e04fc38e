//! Cross-correlation and lag estimation between two sampled signals.
//!
//! `xcorr` gives `c[τ] = Σₙ a[n] · b[n + τ]` for every lag at which the two
//! overlap, by FFT (as `numpy.correlate(b, a, "full")`). `finddelay` removes
//! the means, takes the lag of the largest correlation, then refines it
//! below one sample on the band-limited (trigonometric) interpolation of the
//! correlation, by Newton's method on its derivative: exact for a delayed
//! copy of a band-limited signal, where a parabola through three points is
//! biased by up to a tenth of a sample.

use super::{DspError, COMPLEX_BYTES};
use crate::budget::{Budget, Meter};
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

type C64 = Complex<f64>;

/// The spectra of `a` and `b` zero-padded to `len` and their cross
/// spectrum `conj(A) · B`.
/// The product goes into `fa`'s buffer, so two buffers are held at most.
/// The deadline is checked between the transforms (one transform is not
/// interruptible; its size is bounded by the memory ceiling checked first).
fn cross_spectrum(
    a: &[f64],
    b: &[f64],
    len: usize,
    meter: &mut Meter,
) -> Result<Vec<C64>, DspError> {
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(len);
    let mut fa: Vec<C64> = Vec::with_capacity(len);
    fa.extend(a.iter().map(|&v| C64::new(v, 0.0)));
    fa.resize(len, C64::new(0.0, 0.0));
    let mut fb: Vec<C64> = Vec::with_capacity(len);
    fb.extend(b.iter().map(|&v| C64::new(v, 0.0)));
    fb.resize(len, C64::new(0.0, 0.0));
    meter.check()?;
    fft.process(&mut fa);
    meter.check()?;
    fft.process(&mut fb);
    meter.check()?;
    for (x, y) in fa.iter_mut().zip(&fb) {
        *x = x.conj() * y;
    }
    Ok(fa)
}

/// The transform length for the full correlation of `na` and `nb` points,
/// after checking its buffers (`buffers` complex ones of that length, plus
/// `extra` bytes) fit the memory ceiling.
fn fft_len(
    na: usize,
    nb: usize,
    buffers: u64,
    extra: u64,
    budget: &Budget,
) -> Result<usize, DspError> {
    let full = na + nb - 1;
    let len = full
        .checked_next_power_of_two()
        .ok_or_else(|| DspError::Argument(format!("a correlation of {full} points is too long")))?;
    budget.check_bytes(
        "the correlation's transforms",
        (len as u64)
            .saturating_mul(buffers * COMPLEX_BYTES)
            .saturating_add(extra),
    )?;
    Ok(len)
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
    xcorr_within(a, b, &Budget::unlimited())
}

/// [`xcorr`] within `budget`: two complex buffers of the padded length and
/// the output are checked against the memory ceiling before any is made.
pub fn xcorr_within(a: &[f64], b: &[f64], budget: &Budget) -> Result<Vec<f64>, DspError> {
    check(a, b)?;
    let full = a.len() + b.len() - 1;
    let len = fft_len(a.len(), b.len(), 2, 8 * full as u64, budget)?.max(4);
    let mut meter = budget.meter();
    let c = circular_correlation(a, b, len, &mut meter)?;
    let neg = a.len() - 1;
    Ok(budget.collect("the correlation", full, 1, |i| {
        let lag = i as i64 - neg as i64;
        c[lag.rem_euclid(len as i64) as usize]
    })?)
}

/// The circular correlation c[j] = Σ a[i] b[i + j] (mod `len`, `len` even
/// and at least the full length) of two real signals by two transforms
/// instead of three: one complex transform of a + ib gives both spectra
/// (by conjugate symmetry), and the real result comes from a half-length
/// inverse (even samples as real parts, odd as imaginary), as SciPy's
/// real FFTs save the same work.
fn circular_correlation(
    a: &[f64],
    b: &[f64],
    len: usize,
    meter: &mut Meter,
) -> Result<Vec<f64>, DspError> {
    let mut x: Vec<C64> = Vec::with_capacity(len);
    x.extend((0..len).map(|i| {
        C64::new(
            a.get(i).copied().unwrap_or(0.0),
            b.get(i).copied().unwrap_or(0.0),
        )
    }));
    meter.check()?;
    let mut planner = FftPlanner::<f64>::new();
    planner.plan_fft_forward(len).process(&mut x);
    meter.check()?;
    // C[k] = conj(A[k]) B[k], A = (X[k] + conj X[−k]) / 2,
    // B = (X[k] − conj X[−k]) / 2i; k and −k together, in place.
    let cross = |xk: C64, xm: C64| {
        let ak = (xk + xm.conj()) * 0.5;
        let bk = (xk - xm.conj()) * C64::new(0.0, -0.5);
        ak.conj() * bk
    };
    for k in 0..=len / 2 {
        let m = (len - k) % len;
        let (xk, xm) = (x[k], x[m]);
        x[k] = cross(xk, xm);
        x[m] = cross(xm, xk);
    }
    // Z[k] = (C[k] + C[k + L/2]) + i w^k (C[k] − C[k + L/2]), w = e^{2πi/L},
    // the twiddles as a coarse table times a fine one.
    let half = len / 2;
    const FINE: usize = 1024;
    let step = 2.0 * std::f64::consts::PI / len as f64;
    let fine: Vec<C64> = (0..FINE)
        .map(|j| C64::from_polar(1.0, step * j as f64))
        .collect();
    let coarse: Vec<C64> = (0..half.div_ceil(FINE))
        .map(|j| C64::from_polar(1.0, step * (j * FINE) as f64))
        .collect();
    for k in 0..half {
        let w = coarse[k / FINE] * fine[k % FINE];
        let (lo, hi) = (x[k], x[k + half]);
        x[k] = (lo + hi) + C64::new(0.0, 1.0) * w * (lo - hi);
    }
    meter.check()?;
    planner.plan_fft_inverse(half).process(&mut x[..half]);
    meter.check()?;
    let scale = 1.0 / len as f64;
    let mut c = Vec::with_capacity(len);
    for z in &x[..half] {
        c.push(z.re * scale);
        c.push(z.im * scale);
    }
    Ok(c)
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
    finddelay_within(a, b, &Budget::unlimited())
}

/// [`finddelay`] within `budget`: the mean-removed copies, three complex
/// buffers and the frequencies are checked before any is made, and the
/// Newton refinement (a sum over every frequency per step) ticks the meter.
pub fn finddelay_within(a: &[f64], b: &[f64], budget: &Budget) -> Result<Delay, DspError> {
    check(a, b)?;
    if a.len() < 4 || b.len() < 4 {
        return Err(DspError::Argument(format!(
            "a lag estimate needs at least 4 points in each signal, found {} and {}",
            a.len(),
            b.len()
        )));
    }
    let copies = 8 * (a.len() + b.len()) as u64;
    let len = fft_len(a.len(), b.len(), 3, copies, budget)?;
    // The frequencies: 8 bytes a point more.
    budget.check_bytes(
        "the correlation's transforms",
        (len as u64).saturating_mul(3 * COMPLEX_BYTES + 8) + copies,
    )?;
    let mut meter = budget.meter();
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
    let spectrum = cross_spectrum(&a, &b, len, &mut meter)?;
    let mut c = spectrum.clone();
    FftPlanner::<f64>::new()
        .plan_fft_inverse(len)
        .process(&mut c);
    meter.check()?;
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
    // Each sum costs a sine and a cosine per frequency: the meter counts
    // 16 steps for each, in chunks.
    let derivs = |tau: f64, meter: &mut Meter| -> Result<(f64, f64, f64), DspError> {
        let (mut c0, mut c1, mut c2) = (0.0, 0.0, 0.0);
        for (sc, wc) in spectrum.chunks(4096).zip(omega.chunks(4096)) {
            meter.tick(16 * sc.len() as u64)?;
            for (s, &w) in sc.iter().zip(wc) {
                let e = C64::from_polar(1.0, w * tau);
                let v = s * e;
                c0 += v.re;
                c1 -= w * v.im;
                c2 -= w * w * v.re;
            }
        }
        let l = len as f64;
        Ok((c0 / l, c1 / l, c2 / l))
    };
    let start = peak as f64;
    let mut tau = start;
    let mut refined = true;
    for _ in 0..30 {
        let (_, d1, d2) = derivs(tau, &mut meter)?;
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
    let (peak_value, _, _) = derivs(tau, &mut meter)?;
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

    #[test]
    fn correlations_refuse_past_the_memory_ceiling() {
        use crate::budget::BudgetError;
        // 3000 + 3000 points pad to 8192: two complex buffers are 256 KiB.
        let a = vec![1.0; 3000];
        let b: Vec<f64> = (0..3000).map(|i| (i % 7) as f64).collect();
        let small = Budget::unlimited().with_max_bytes(200 << 10);
        let memory = |e: DspError| matches!(e, DspError::Budget(BudgetError::Memory { .. }));
        assert!(memory(xcorr_within(&a, &b, &small).unwrap_err()));
        assert!(memory(finddelay_within(&b, &b, &small).unwrap_err()));
        let enough = Budget::unlimited().with_max_bytes(1 << 20);
        assert_eq!(xcorr_within(&a, &b, &enough).unwrap().len(), 5999);
    }
}
