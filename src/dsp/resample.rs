//! Changing a signal's time base: polyphase resampling by a rational
//! factor (as `scipy.signal.resample_poly`, Kaiser β = 5 anti-alias FIR),
//! decimation (as `scipy.signal.decimate(x, q, ftype="fir")`, a Hamming FIR
//! applied with zero phase), and interpolation of a uniformly sampled signal
//! at arbitrary x values (linear, or the not-a-knot cubic spline of
//! `scipy.interpolate.CubicSpline`); for a ratio of rates that is no
//! ratio of small integers (a logger's clock a few ppm off), a windowed-sinc
//! resampler at the exact ratio with the same filter. The `*_within`
//! functions estimate their allocations with a [`Budget`] before making
//! them and check its deadline in their loops; the plain names run them
//! unlimited.

use super::DspError;
use crate::budget::Budget;

/// Estimates `count` f64 values against the memory ceiling (counts here are
/// products of lengths and factors, so they are taken as `u128`).
fn check_f64(budget: &Budget, what: &str, count: u128) -> Result<(), DspError> {
    let count = u64::try_from(count).unwrap_or(u64::MAX);
    Ok(budget.check_items::<f64>(what, count)?)
}

/// The largest up or down factor `resample` accepts: the anti-alias filter
/// has `20 · max(up, down) + 1` taps.
pub const MAX_FACTOR: u64 = 10_000;

/// Modified Bessel function of the first kind, order 0 (power series).
fn bessel_i0(x: f64) -> f64 {
    let q = x * x / 4.0;
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..500 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum
}

fn sinc(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        let p = std::f64::consts::PI * x;
        p.sin() / p
    }
}

/// A symmetric window for an FIR design.
#[derive(Debug, Clone, Copy)]
pub enum FirWindow {
    Kaiser(f64),
    Hamming,
}

/// A low-pass FIR of `taps` points (odd) with its cut-off at `cutoff` times
/// the Nyquist frequency, scaled to unit DC gain, as `scipy.signal.firwin`.
pub fn firwin(taps: usize, cutoff: f64, window: FirWindow) -> Vec<f64> {
    let alpha = (taps - 1) as f64 / 2.0;
    let mut h: Vec<f64> = (0..taps)
        .map(|n| {
            let m = n as f64 - alpha;
            let w = match window {
                FirWindow::Kaiser(beta) => {
                    let r = if alpha > 0.0 { m / alpha } else { 0.0 };
                    bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / bessel_i0(beta)
                }
                FirWindow::Hamming => {
                    if taps > 1 {
                        0.54 - 0.46
                            * (2.0 * std::f64::consts::PI * n as f64 / (taps - 1) as f64).cos()
                    } else {
                        1.0
                    }
                }
            };
            cutoff * sinc(cutoff * m) * w
        })
        .collect();
    let s: f64 = h.iter().sum();
    for v in &mut h {
        *v /= s;
    }
    h
}

/// `up / down` in lowest terms for a ratio of rates, if one with both terms
/// at most [`MAX_FACTOR`] gives it to 1e-9.
pub fn rational(ratio: f64) -> Option<(u64, u64)> {
    if !(ratio.is_finite() && ratio > 0.0) {
        return None;
    }
    // Continued fraction convergents.
    let (mut h0, mut h1, mut k0, mut k1) = (0u64, 1u64, 1u64, 0u64);
    let mut x = ratio;
    for _ in 0..64 {
        let a = x.floor();
        if a > MAX_FACTOR as f64 * 2.0 {
            break;
        }
        let a = a as u64;
        let h2 = a.checked_mul(h1)?.checked_add(h0)?;
        let k2 = a.checked_mul(k1)?.checked_add(k0)?;
        if h2 > MAX_FACTOR || k2 > MAX_FACTOR {
            break;
        }
        (h0, h1, k0, k1) = (h1, h2, k1, k2);
        if ((h1 as f64 / k1 as f64) - ratio).abs() <= 1e-9 * ratio {
            return Some((h1, k1));
        }
        let frac = x - a as f64;
        if frac < 1e-15 {
            break;
        }
        x = 1.0 / frac;
    }
    None
}

/// Upsamples by `up`, filters with `h` (centred, `h.len()` odd), keeps
/// every `down`-th point: `scipy.signal.resample_poly(x, up, down,
/// window=h)` once `h` is scaled by `up`. Only the kept outputs are
/// computed, `y[j] = Σ_n x[n] h[j·down − pad − n·up]`, each as a contiguous
/// dot product with one phase of `h` (stored reversed).
pub(crate) fn polyphase(
    x: &[f64],
    up: usize,
    down: usize,
    h: &[f64],
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    let n_in = x.len();
    let n_out = (n_in * up).div_ceil(down);
    let mut meter = budget.meter();
    let half_len = (h.len() - 1) / 2;
    let n_pre_pad = down - half_len % down;
    let n_pre_remove = (half_len + n_pre_pad) / down;
    // Phase r holds h[r], h[r + up], h[r + 2 up], …, reversed.
    let phases: Vec<Vec<f64>> = (0..up)
        .map(|r| {
            let mut taps: Vec<f64> = h.iter().skip(r).step_by(up).copied().collect();
            taps.reverse();
            taps
        })
        .collect();
    let mut out = Vec::with_capacity(n_out);
    for i in 0..n_out {
        let t = (n_pre_remove + i) * down - n_pre_pad;
        let (q, r) = (t / up, t % up);
        let taps = &phases[r];
        let k = taps.len();
        meter.tick(k as u64 + 1)?;
        // Terms i with x[q − i]·taps[k − 1 − i], 0 ≤ i < k, 0 ≤ q − i < n_in.
        let i_min = q.saturating_sub(n_in - 1);
        let i_max = k.saturating_sub(1).min(q);
        if k == 0 || i_min > i_max {
            out.push(0.0);
            continue;
        }
        out.push(dot(
            &x[q - i_max..=q - i_min],
            &taps[k - 1 - i_max..=k - 1 - i_min],
        ));
    }
    Ok(out)
}

/// Σ a[i]·b[i] with four running sums (so the loop vectorises).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Resamples by `up / down` with a Kaiser (β = 5) anti-alias FIR of
/// `20 max(up, down) + 1` taps, as `scipy.signal.resample_poly(x, up, down)`.
/// The output holds `ceil(len · up / down)` points; its first is at the
/// input's first.
pub fn resample_poly(x: &[f64], up: u64, down: u64) -> Result<Vec<f64>, DspError> {
    resample_poly_within(x, up, down, &Budget::unlimited())
}

/// [`resample_poly`] within a budget: the output and the filter (twice:
/// whole and in phases) are estimated first, the deadline checked as the
/// outputs are made.
pub fn resample_poly_within(
    x: &[f64],
    up: u64,
    down: u64,
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    if x.is_empty() {
        return Err(DspError::Argument("the signal is empty".into()));
    }
    if up == 0 || down == 0 || up > MAX_FACTOR || down > MAX_FACTOR {
        return Err(DspError::Argument(format!(
            "the factors {up}/{down} must lie in 1..={MAX_FACTOR}"
        )));
    }
    let g = gcd(up, down);
    let (up, down) = ((up / g) as usize, (down / g) as usize);
    let max_rate = up.max(down);
    let n_out = (x.len() as u128 * up as u128).div_ceil(down as u128);
    check_f64(
        budget,
        "the resampled signal and its filter",
        n_out + 2 * (20 * max_rate as u128 + 1),
    )?;
    if up == 1 && down == 1 {
        return Ok(x.to_vec());
    }
    let mut h = firwin(
        20 * max_rate + 1,
        1.0 / max_rate as f64,
        FirWindow::Kaiser(5.0),
    );
    for v in &mut h {
        *v *= up as f64;
    }
    polyphase(x, up, down, &h, budget)
}

/// How [`resample_to`] changed the rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// The ratio is 1: the signal is copied.
    Copy,
    /// Polyphase by `up / down` (the ratio to 1e-9 or better).
    Polyphase { up: u64, down: u64 },
    /// Windowed sinc at the exact ratio: no `up / down` with both at most
    /// [`MAX_FACTOR`] gives it to 1e-9.
    Sinc,
}

/// A resampled signal and how it was made.
#[derive(Debug, Clone, PartialEq)]
pub struct Resampled {
    pub values: Vec<f64>,
    pub method: Method,
    /// The ratio of output to input rate actually used (`up / down`, or the
    /// ratio asked for).
    pub ratio: f64,
}

/// The signal at `ratio` times its rate, as [`resample_poly`] when the
/// ratio is `up / down` to 1e-9 with both at most [`MAX_FACTOR`], else by
/// [`resample_sinc`] at the exact ratio. `ceil(n · ratio)` points, the
/// first at the input's first.
pub fn resample_to(x: &[f64], ratio: f64, budget: &Budget) -> Result<Resampled, DspError> {
    if !(ratio.is_finite() && ratio > 0.0) {
        return Err(DspError::Argument(format!(
            "the ratio of rates is {ratio}: it must be positive"
        )));
    }
    if x.is_empty() {
        return Err(DspError::Argument("the signal is empty".into()));
    }
    let n_out = (x.len() as f64 * ratio).ceil();
    if n_out < 2.0 && x.len() >= 2 {
        return Err(DspError::Argument(format!(
            "a ratio of {} would leave {} point of {}: the new rate must keep at least 2",
            short(ratio),
            n_out,
            x.len()
        )));
    }
    check_f64(budget, "the resampled signal", n_out as u128)?;
    if (ratio - 1.0).abs() <= 1e-12 {
        return Ok(Resampled {
            values: x.to_vec(),
            method: Method::Copy,
            ratio: 1.0,
        });
    }
    match rational(ratio) {
        Some((up, down)) => Ok(Resampled {
            values: resample_poly_within(x, up, down, budget)?,
            method: Method::Polyphase { up, down },
            ratio: up as f64 / down as f64,
        }),
        None => Ok(Resampled {
            values: resample_sinc(x, ratio, budget)?,
            method: Method::Sinc,
            ratio,
        }),
    }
}

/// Resamples by any `ratio` (output over input rate) with the filter
/// [`resample_poly`] uses, taken as a continuous kernel: a Kaiser (β = 5)
/// windowed sinc, cut off at the lower Nyquist (c = min(1, ratio) of the
/// input's), 10 lower-rate periods each side (10/c input samples). Output j
/// sits at input position j/ratio; samples beyond the ends count as zero,
/// as in `resample_poly`, and each kernel is scaled to a DC gain of 1.
/// `ceil(n · ratio)` points.
pub fn resample_sinc(x: &[f64], ratio: f64, budget: &Budget) -> Result<Vec<f64>, DspError> {
    if !(ratio.is_finite() && ratio > 0.0) || x.is_empty() {
        return Err(DspError::Argument(format!(
            "the ratio {ratio} must be positive and the signal not empty"
        )));
    }
    let n = x.len();
    let n_out = (n as f64 * ratio).ceil() as usize;
    let c = ratio.min(1.0);
    let half = 10.0 / c;
    // The kernel's work is bounded: n_out · (2·half + 1) ≤ 21·n·max(1, ratio).
    check_f64(
        budget,
        "the resampled signal",
        n_out as u128 + WINDOW_TABLE as u128,
    )?;
    let window = kaiser_table(5.0);
    let mut meter = budget.meter();
    let mut out = Vec::with_capacity(n_out);
    for j in 0..n_out {
        let u = j as f64 / ratio;
        let lo = (u - half).ceil();
        let hi = (u + half).floor();
        let (mut acc, mut sum) = (0.0, 0.0);
        let mut m = lo;
        meter.tick((hi - lo) as u64 + 1)?;
        while m <= hi {
            let d = u - m;
            let w = c * sinc(c * d) * window_at(&window, d.abs() / half);
            sum += w;
            if m >= 0.0 && (m as usize) < n {
                acc += w * x[m as usize];
            }
            m += 1.0;
        }
        out.push(if sum != 0.0 { acc / sum } else { 0.0 });
    }
    Ok(out)
}

/// Points of the tabulated Kaiser window (over [0, 1], linearly
/// interpolated: its error, below 1e-7, is far under the filter's ripple).
const WINDOW_TABLE: usize = 4097;

fn kaiser_table(beta: f64) -> Vec<f64> {
    let i0 = bessel_i0(beta);
    (0..WINDOW_TABLE)
        .map(|i| {
            let r = i as f64 / (WINDOW_TABLE - 1) as f64;
            bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / i0
        })
        .collect()
}

fn window_at(table: &[f64], r: f64) -> f64 {
    if r >= 1.0 {
        return if r == 1.0 {
            table[table.len() - 1]
        } else {
            0.0
        };
    }
    let p = r * (table.len() - 1) as f64;
    let i = p.floor() as usize;
    let t = p - i as f64;
    table[i] + t * (table[i + 1] - table[i])
}

/// A number in at most 9 significant digits, without a run of zeros
/// (1e-300 is `1e-300`, not 300 zeros).
pub fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !(1e-4..1e9).contains(&v.abs()) {
        let text = format!("{v:.8e}");
        let (mantissa, exponent) = text.split_once('e').expect("an exponent");
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let digits = v.abs().log10().floor() as i32 + 1;
    let decimals = (9 - digits).clamp(0, 15) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// Keeps every `q`-th point after a zero-phase Hamming FIR of `20 q + 1`
/// taps with its cut-off at 1/q of Nyquist, as
/// `scipy.signal.decimate(x, q, ftype="fir")`.
pub fn decimate(x: &[f64], q: usize) -> Result<Vec<f64>, DspError> {
    decimate_within(x, q, &Budget::unlimited())
}

/// [`decimate`] within a budget (the output and the filter estimated
/// first, the deadline checked as the outputs are made).
pub fn decimate_within(x: &[f64], q: usize, budget: &Budget) -> Result<Vec<f64>, DspError> {
    if q == 0 || q as u64 > MAX_FACTOR {
        return Err(DspError::Argument(format!(
            "the factor {q} must lie in 1..={MAX_FACTOR}"
        )));
    }
    if x.is_empty() {
        return Err(DspError::Argument("the signal is empty".into()));
    }
    check_f64(
        budget,
        "the decimated signal and its filter",
        x.len().div_ceil(q) as u128 + 2 * (20 * q as u128 + 1),
    )?;
    if q == 1 {
        return Ok(x.to_vec());
    }
    let h = firwin(20 * q + 1, 1.0 / q as f64, FirWindow::Hamming);
    polyphase(x, 1, q, &h, budget)
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// How to interpolate between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interp {
    Linear,
    /// Not-a-knot cubic spline.
    Cubic,
}

/// The values of `y`, sampled at `x0 + i·dx`, at the points `at`. A point
/// outside the samples (beyond rounding) is an error giving its index.
pub fn interp(y: &[f64], x0: f64, dx: f64, at: &[f64], kind: Interp) -> Result<Vec<f64>, DspError> {
    interp_within(y, x0, dx, at, kind, &Budget::unlimited())
}

/// [`interp`] within a budget: the result and the spline's working arrays
/// estimated first, the deadline checked as the points are made.
pub fn interp_within(
    y: &[f64],
    x0: f64,
    dx: f64,
    at: &[f64],
    kind: Interp,
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    let n = y.len();
    let min = match kind {
        Interp::Linear => 2,
        Interp::Cubic => 4,
    };
    if n < min {
        return Err(DspError::Argument(format!(
            "{} interpolation needs at least {min} samples, found {n}",
            if kind == Interp::Linear {
                "linear"
            } else {
                "cubic"
            }
        )));
    }
    if !(dx.is_finite() && dx > 0.0 && x0.is_finite()) {
        return Err(DspError::Argument(format!(
            "the sample step is {dx}: it must be positive"
        )));
    }
    let last = (n - 1) as f64;
    check_f64(
        budget,
        "the interpolation",
        at.len() as u128
            + if kind == Interp::Cubic {
                4 * n as u128
            } else {
                0
            },
    )?;
    let m = match kind {
        Interp::Linear => Vec::new(),
        Interp::Cubic => spline_second_derivatives(y),
    };
    let mut meter = budget.meter();
    let mut out = Vec::with_capacity(at.len());
    for (k, &x) in at.iter().enumerate() {
        meter.tick(8)?;
        let mut u = (x - x0) / dx;
        if !(u >= -1e-9 && u <= last + 1e-9) {
            return Err(DspError::Argument(format!(
                "point {} (x = {x}) lies outside the source's x range {x0} … {}",
                k + 1,
                x0 + last * dx
            )));
        }
        u = u.clamp(0.0, last);
        let i = (u.floor() as usize).min(n - 2);
        let t = u - i as f64;
        let v = match kind {
            Interp::Linear => y[i] + t * (y[i + 1] - y[i]),
            Interp::Cubic => {
                let s = 1.0 - t;
                m[i] * s * s * s / 6.0
                    + m[i + 1] * t * t * t / 6.0
                    + (y[i] - m[i] / 6.0) * s
                    + (y[i + 1] - m[i + 1] / 6.0) * t
            }
        };
        out.push(v);
    }
    Ok(out)
}

/// Second derivatives (per sample²) of the not-a-knot cubic spline through
/// `y` at unit spacing; `y.len() ≥ 4`.
fn spline_second_derivatives(y: &[f64]) -> Vec<f64> {
    let n = y.len();
    let r: Vec<f64> = (0..n)
        .map(|i| {
            if i == 0 || i == n - 1 {
                0.0
            } else {
                6.0 * (y[i + 1] - 2.0 * y[i] + y[i - 1])
            }
        })
        .collect();
    let mut m = vec![0.0; n];
    // Not-a-knot: M0 − 2M1 + M2 = 0 turns row 1 into 6 M1 = r1; the same at
    // the other end. Rows 2..n−3: M[i−1] + 4 M[i] + M[i+1] = r[i].
    m[1] = r[1] / 6.0;
    m[n - 2] = r[n - 2] / 6.0;
    if n > 4 {
        // Thomas algorithm on rows 2..=n−3 with the known ends moved right.
        let lo = 2;
        let hi = n - 3;
        let size = hi - lo + 1;
        let mut c = vec![0.0; size];
        let mut d = vec![0.0; size];
        for (k, i) in (lo..=hi).enumerate() {
            let mut rhs = r[i];
            if i == lo {
                rhs -= m[1];
            }
            if i == hi {
                rhs -= m[n - 2];
            }
            let (prev_c, prev_d) = if k == 0 {
                (0.0, 0.0)
            } else {
                (c[k - 1], d[k - 1])
            };
            let denom = 4.0 - prev_c;
            c[k] = if i < hi { 1.0 / denom } else { 0.0 };
            d[k] = (rhs - prev_d) / denom;
        }
        for k in (0..size).rev() {
            let next = if k + 1 < size { m[lo + k + 1] } else { 0.0 };
            m[lo + k] = d[k] - c[k] * next;
        }
    }
    m[0] = 2.0 * m[1] - m[2];
    m[n - 1] = 2.0 * m[n - 2] - m[n - 3];
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rational_ratios() {
        assert_eq!(rational(0.03), Some((3, 100)));
        assert_eq!(rational(2.0), Some((2, 1)));
        assert_eq!(rational(1.0 / 3.0), Some((1, 3)));
        assert_eq!(rational(std::f64::consts::PI), None);
    }

    #[test]
    fn the_sinc_path_agrees_with_the_polyphase_one_at_a_ratio_both_can_do() {
        // 3/200 is exact for polyphase; the sinc path at the same ratio uses
        // the same filter as a continuous kernel: inside the record they
        // agree to the filter's own stopband level.
        let x: Vec<f64> = (0..20_000)
            .map(|i| (2.0 * std::f64::consts::PI * 0.2 * i as f64 / 200.0).sin())
            .collect();
        let b = Budget::unlimited();
        let poly = resample_poly(&x, 3, 200).unwrap();
        let sinc = resample_sinc(&x, 3.0 / 200.0, &b).unwrap();
        assert_eq!(poly.len(), sinc.len());
        let worst = (20..poly.len() - 20)
            .map(|j| (poly[j] - sinc[j]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2e-3, "{worst}");
        let r = resample_to(&x, 3.0 / 200.0 * (1.0 + 3e-7), &b).unwrap();
        assert_eq!(r.method, Method::Sinc);
        let r = resample_to(&x, 0.015, &b).unwrap();
        assert_eq!(r.method, Method::Polyphase { up: 3, down: 200 });
        // The budget refuses before allocating.
        let small = Budget::unlimited().with_max_bytes(1 << 20);
        let e = resample_to(&x, 100.0, &small).unwrap_err().to_string();
        assert!(e.contains("--max-memory"), "{e}");
        assert_eq!(short(1e-300), "1e-300");
        assert_eq!(short(200.00006), "200.00006");
        assert_eq!(short(0.015), "0.015");
    }

    #[test]
    fn cubic_spline_reproduces_a_cubic() {
        let y: Vec<f64> = (0..9)
            .map(|i| (i as f64).powi(3) - 2.0 * i as f64)
            .collect();
        let at = [0.5, 3.25, 7.9];
        let v = interp(&y, 0.0, 1.0, &at, Interp::Cubic).unwrap();
        for (x, v) in at.iter().zip(v) {
            assert!((v - (x.powi(3) - 2.0 * x)).abs() < 1e-9, "{x}: {v}");
        }
        assert!(interp(&y, 0.0, 1.0, &[8.5], Interp::Linear).is_err());
    }

    #[test]
    fn bessel_i0_known_values() {
        assert!((bessel_i0(0.0) - 1.0).abs() < 1e-15);
        assert!((bessel_i0(5.0) - 27.239871823604442).abs() < 1e-12);
    }
}
