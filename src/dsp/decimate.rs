//! Rate changes with SciPy's options: `decimate(x, q, n, ftype, zero_phase)`
//! (IIR Chebyshev I of order 8, 0.05 dB, cut-off 0.8/q of Nyquist,
//! forward-backward, by default; or the Hamming FIR), `resample_poly`'s
//! `window` and `padtype` ("constant" zeros, or the signal's mean, median,
//! minimum or maximum taken off first and put back after), and
//! `scipy.signal.resample(x, num)`, the FFT method.

use super::filter::{sosfilt_within, sosfiltfilt_within};
use super::fir::{firwin, Window};
use super::iir_design::{iirfilter, zpk2sos, BandType, FilterKind};
use super::resample::{polyphase, rational, Method, Resampled, MAX_FACTOR};
use super::DspError;
use crate::budget::Budget;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

type C64 = Complex<f64>;

/// The anti-alias filter of `decimate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecimateType {
    Iir,
    Fir,
}

/// `scipy.signal.decimate(x, q, n=n, ftype=…, zero_phase=…)`: `n` is the
/// IIR order (default 8) or the FIR order (taps − 1, default 20 q).
pub fn decimate_opts_within(
    x: &[f64],
    q: usize,
    n: Option<usize>,
    ftype: DecimateType,
    zero_phase: bool,
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    if q == 0 || q as u64 > MAX_FACTOR {
        return Err(DspError::Argument(format!(
            "the factor {q} must lie in 1..={MAX_FACTOR}"
        )));
    }
    if x.is_empty() {
        return Err(DspError::Argument("the signal is empty".into()));
    }
    let n_out = x.len().div_ceil(q);
    match ftype {
        DecimateType::Iir => {
            let order = n.unwrap_or(8);
            // Nyquist is 1 at fs = 2: the corner 0.8/q as SciPy's Wn.
            let zpk = iirfilter(
                order,
                &[0.8 / q as f64],
                BandType::Low,
                FilterKind::Cheby1(0.05),
                2.0,
            )?;
            let sos = zpk2sos(&zpk)?;
            budget.check_items::<f64>("the decimated signal", n_out as u64)?;
            let y = if zero_phase {
                sosfiltfilt_within(&sos, x, budget)?
            } else {
                sosfilt_within(&sos, x, None, budget)?
            };
            Ok(y.into_iter().step_by(q).collect())
        }
        DecimateType::Fir => {
            let order = n.unwrap_or(20 * q);
            budget.check_items::<f64>(
                "the decimated signal and its filter",
                n_out as u64 + 2 * (order as u64 + 1),
            )?;
            if q == 1 {
                // A cut-off at Nyquist: no filter to design (SciPy's firwin
                // refuses it); decimating by 1 keeps the signal.
                return Ok(x.to_vec());
            }
            let b = firwin(order + 1, &[1.0 / q as f64], 2.0, Window::Hamming, true)?;
            if zero_phase {
                polyphase(x, 1, q, &b, budget)
            } else {
                // upfirdn(b, x, 1, q)[:n_out]: y[j] = Σ b[k] x[jq − k].
                let mut meter = budget.meter();
                let mut out = Vec::with_capacity(n_out);
                for j in 0..n_out {
                    meter.tick(b.len() as u64)?;
                    let t = j * q;
                    let kmax = t.min(b.len() - 1);
                    out.push((0..=kmax).map(|k| b[k] * x[t - k]).sum());
                }
                Ok(out)
            }
        }
    }
}

/// The value `resample_poly`'s `padtype` takes off the signal before the
/// filter and puts back after (SciPy's "mean", "median", "minimum",
/// "maximum"); "constant" is zero padding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Background {
    Constant,
    Mean,
    Median,
    Minimum,
    Maximum,
}

impl Background {
    pub fn parse(s: &str) -> Option<Background> {
        Some(match s {
            "constant" => Background::Constant,
            "mean" => Background::Mean,
            "median" => Background::Median,
            "minimum" => Background::Minimum,
            "maximum" => Background::Maximum,
            _ => return None,
        })
    }

    fn of(self, x: &[f64], budget: &Budget) -> Result<f64, DspError> {
        Ok(match self {
            Background::Constant => 0.0,
            Background::Mean => {
                // numpy's mean: pairwise sum; a plain sum differs by rounding.
                x.iter().sum::<f64>() / x.len() as f64
            }
            Background::Median => {
                budget.check_items::<f64>("the sorted copy for the median", x.len() as u64)?;
                let mut s = x.to_vec();
                s.sort_by(|a, b| a.total_cmp(b));
                let m = s.len();
                if m % 2 == 1 {
                    s[m / 2]
                } else {
                    0.5 * (s[m / 2 - 1] + s[m / 2])
                }
            }
            Background::Minimum => x.iter().copied().fold(f64::INFINITY, f64::min),
            Background::Maximum => x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    }
}

/// [`super::resample::resample_to`] with `resample_poly`'s `window` (the
/// anti-alias FIR's, default Kaiser β = 5) and `padtype`. A window other
/// than the default needs an exact ratio (the sinc path's kernel is the
/// Kaiser one).
pub fn resample_to_opts(
    x: &[f64],
    ratio: f64,
    window: Option<Window>,
    background: Background,
    budget: &Budget,
) -> Result<Resampled, DspError> {
    let bg = if x.is_empty() {
        0.0
    } else {
        background.of(x, budget)?
    };
    let shifted;
    let input = if bg != 0.0 {
        budget.check_items::<f64>("the signal less its background", x.len() as u64)?;
        shifted = x.iter().map(|v| v - bg).collect::<Vec<f64>>();
        &shifted[..]
    } else {
        x
    };
    let mut r = match window {
        None | Some(Window::Kaiser(5.0)) => super::resample::resample_to(input, ratio, budget)?,
        Some(w) => {
            if !(ratio.is_finite() && ratio > 0.0) {
                return Err(DspError::Argument(format!(
                    "the ratio of rates is {ratio}: it must be positive"
                )));
            }
            let Some((up, down)) = rational(ratio) else {
                return Err(DspError::Argument(
                    "a window other than the default needs a ratio of rates up/down with \
                     both at most 10000 (the exact-ratio sinc uses the Kaiser window)"
                        .into(),
                ));
            };
            if up == down {
                super::resample::resample_to(input, 1.0, budget)?
            } else {
                let (up, down) = (up as usize, down as usize);
                let max_rate = up.max(down);
                let n_out = (input.len() * up).div_ceil(down);
                budget.check_items::<f64>(
                    "the resampled signal and its filter",
                    n_out as u64 + 2 * (20 * max_rate as u64 + 1),
                )?;
                let mut h = firwin(20 * max_rate + 1, &[1.0 / max_rate as f64], 2.0, w, true)?;
                for v in &mut h {
                    *v *= up as f64;
                }
                Resampled {
                    values: polyphase(input, up, down, &h, budget)?,
                    method: Method::Polyphase {
                        up: up as u64,
                        down: down as u64,
                    },
                    ratio: up as f64 / down as f64,
                }
            }
        }
    };
    if bg != 0.0 {
        for v in &mut r.values {
            *v += bg;
        }
    }
    Ok(r)
}

/// The most points `resample_fft` makes.
pub const MAX_FFT_POINTS: usize = 1 << 28;

/// `scipy.signal.resample(x, num)`: the signal's spectrum cut or
/// zero-padded to `num` points (the unpaired Nyquist bin split or joined as
/// SciPy does), scaled by num / n.
pub fn resample_fft_within(x: &[f64], num: usize, budget: &Budget) -> Result<Vec<f64>, DspError> {
    let n_x = x.len();
    if n_x == 0 {
        return Err(DspError::Argument("the signal is empty".into()));
    }
    if num == 0 || num > MAX_FFT_POINTS {
        return Err(DspError::Argument(format!(
            "num is {num}: it must lie in 1..={MAX_FFT_POINTS}"
        )));
    }
    budget.check_bytes(
        "the transforms",
        (n_x as u64 + num as u64)
            .saturating_mul(super::COMPLEX_BYTES)
            .saturating_add(8 * num as u64),
    )?;
    let mut meter = budget.meter();
    let mut planner = FftPlanner::<f64>::new();
    let s_fac = n_x as f64 / num as f64;
    let m = num.min(n_x);
    let m2 = m / 2 + 1;
    // X = rfft(x)[:m2], the unpaired bin at m/2 doubled (down) or halved (up).
    let mut half = rfft(x, &mut planner);
    meter.check()?;
    half.truncate(m2);
    if m.is_multiple_of(2) && num != n_x {
        half[m / 2] *= if num < n_x { 2.0 } else { 0.5 };
    }
    // irfft(X / s_fac, n=num): bins 0 … num/2, imaginary parts of DC and of
    // an even length's Nyquist bin dropped, bins past the cut zero.
    let top = num / 2;
    let mut bins = vec![C64::new(0.0, 0.0); top + 1];
    for (k, v) in half.iter().enumerate().take(top + 1) {
        let v = v / s_fac;
        bins[k] = if k == 0 || (num.is_multiple_of(2) && k == top) {
            C64::new(v.re, 0.0)
        } else {
            v
        };
    }
    drop(half);
    let y = irfft(&bins, num, &mut planner);
    meter.check()?;
    Ok(y)
}

/// e^{−2πi k/n} for k = 0 … count − 1, each the product of two exact
/// table entries (k = hi·B + lo): within an ulp or two, for a few thousand
/// `sin_cos` calls instead of one per k.
fn twiddles(n: usize, count: usize) -> Vec<C64> {
    const B: usize = 1024;
    let w = |k: usize| {
        let (s, c) = (-2.0 * std::f64::consts::PI * k as f64 / n as f64).sin_cos();
        C64::new(c, s)
    };
    let low: Vec<C64> = (0..B.min(count)).map(w).collect();
    let high: Vec<C64> = (0..count.div_ceil(B)).map(|h| w(h * B)).collect();
    (0..count).map(|k| high[k / B] * low[k % B]).collect()
}

/// The n/2 + 1 bins of the real signal's DFT (numpy.fft.rfft): an even
/// length through one complex transform of half the length (even samples
/// in the real parts, odd in the imaginary), SciPy's saving; an odd length
/// through a full complex transform.
fn rfft(x: &[f64], planner: &mut FftPlanner<f64>) -> Vec<C64> {
    let n = x.len();
    if n < 4 || !n.is_multiple_of(2) {
        let mut spec: Vec<C64> = x.iter().map(|&v| C64::new(v, 0.0)).collect();
        planner.plan_fft_forward(n).process(&mut spec);
        spec.truncate(n / 2 + 1);
        return spec;
    }
    let h = n / 2;
    let mut z: Vec<C64> = x.chunks_exact(2).map(|p| C64::new(p[0], p[1])).collect();
    planner.plan_fft_forward(h).process(&mut z);
    let w = twiddles(n, h);
    let mut out = Vec::with_capacity(h + 1);
    for k in 0..=h {
        let zk = z[k % h];
        let zc = z[(h - k) % h].conj();
        // The even and odd samples' spectra, then X[k] = E + W^k O.
        let e = (zk + zc) * 0.5;
        let o = (zk - zc) * C64::new(0.0, -0.5);
        let wk = if k < h { w[k] } else { C64::new(-1.0, 0.0) };
        out.push(e + wk * o);
    }
    out
}

/// The real signal of `n` points whose rfft is `bins` (n/2 + 1 of them),
/// numpy.fft.irfft(bins, n): an even length through one complex inverse of
/// half the length, an odd one through a full Hermitian inverse.
fn irfft(bins: &[C64], n: usize, planner: &mut FftPlanner<f64>) -> Vec<f64> {
    let top = n / 2;
    if n < 4 || !n.is_multiple_of(2) {
        let mut y = vec![C64::new(0.0, 0.0); n];
        for (k, v) in bins.iter().enumerate().take(top + 1) {
            y[k] = *v;
            if k != 0 && n - k != k {
                y[n - k] = v.conj();
            }
        }
        planner.plan_fft_inverse(n).process(&mut y);
        return y.iter().map(|c| c.re / n as f64).collect();
    }
    let h = top;
    let w = twiddles(n, h);
    // E[k] = (X[k] + X[k+h]) / 2 and O[k] = (X[k] − X[k+h]) / (2 W^k), with
    // X[k+h] = conj(X[h−k]); Z = E + iO transforms back to (even, odd).
    let mut z: Vec<C64> = (0..h)
        .map(|k| {
            let xk = bins[k];
            let xc = bins[h - k].conj();
            let e = (xk + xc) * 0.5;
            let o = (xk - xc) * 0.5 * w[k].conj();
            e + C64::new(0.0, 1.0) * o
        })
        .collect();
    planner.plan_fft_inverse(h).process(&mut z);
    let scale = 1.0 / h as f64;
    let mut y = Vec::with_capacity(n);
    for c in &z {
        y.push(c.re * scale);
        y.push(c.im * scale);
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_resampling_of_a_band_limited_cosine_is_exact() {
        let n = 64;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * 3.0 * i as f64 / n as f64).cos())
            .collect();
        let y = resample_fft_within(&x, 96, &Budget::unlimited()).unwrap();
        for (j, v) in y.iter().enumerate() {
            let want = (2.0 * std::f64::consts::PI * 3.0 * j as f64 / 96.0).cos();
            assert!((v - want).abs() < 1e-12, "{j}: {v} vs {want}");
        }
    }

    /// The direct DFT, Σ x_j e^{−2πi jk/n}, for the half-length transforms.
    fn dft(x: &[f64]) -> Vec<C64> {
        let n = x.len();
        (0..n)
            .map(|k| {
                x.iter()
                    .enumerate()
                    .fold(C64::new(0.0, 0.0), |acc, (j, &v)| {
                        let a = -2.0 * std::f64::consts::PI * ((j * k) % n) as f64 / n as f64;
                        acc + C64::new(a.cos(), a.sin()) * v
                    })
            })
            .collect()
    }

    #[test]
    fn half_length_real_transforms_match_the_direct_dft_and_invert() {
        let mut planner = FftPlanner::<f64>::new();
        for n in [2usize, 3, 4, 6, 7, 10, 64, 2050, 3000] {
            let x: Vec<f64> = (0..n)
                .map(|i| ((i * 7919) % 101) as f64 / 17.0 - 2.5 + (0.3 * i as f64).sin())
                .collect();
            let want = dft(&x);
            let got = rfft(&x, &mut planner);
            assert_eq!(got.len(), n / 2 + 1);
            let scale = x.iter().map(|v| v.abs()).sum::<f64>();
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!((g - w).norm() < 1e-12 * scale, "n {n} bin {k}: {g} vs {w}");
            }
            let back = irfft(&got, n, &mut planner);
            assert_eq!(back.len(), n);
            for (j, (b, v)) in back.iter().zip(&x).enumerate() {
                assert!(
                    (b - v).abs() < 1e-12 * (1.0 + v.abs()),
                    "n {n} point {j}: {b} vs {v}"
                );
            }
        }
    }

    #[test]
    fn iir_decimation_keeps_a_slow_sine() {
        let x: Vec<f64> = (0..2000).map(|i| (i as f64 * 0.01).sin()).collect();
        let y = decimate_opts_within(&x, 4, None, DecimateType::Iir, true, &Budget::unlimited())
            .unwrap();
        assert_eq!(y.len(), 500);
        // SciPy's default is Chebyshev I of even order 8 with 0.05 dB ripple:
        // its gain at low frequency is the ripple's floor, 10^(-0.05/20),
        // and zero phase applies it twice (0.98855), so a slow sine comes
        // out scaled by that, not at unit gain.
        let gain = 10f64.powf(-0.05 / 20.0).powi(2);
        for (j, v) in y.iter().enumerate().skip(20).take(450) {
            let e = (v - gain * (4.0 * j as f64 * 0.01).sin()).abs();
            assert!(e < 1e-3, "{j}: {v} off by {e}");
        }
    }
}
