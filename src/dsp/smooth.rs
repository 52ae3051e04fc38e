//! Smoothing with the peers' options: `scipy.signal.detrend` with its
//! breakpoints, and MATLAB's `movmean`/`movmedian` with a `[kb kf]`
//! window and its end-point rules.

use super::DspError;
use crate::budget::Budget;

/// What `detrend` removes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trend {
    /// The mean (breakpoints ignored, as SciPy ignores them).
    Constant,
    /// A least-squares line on each piece between breakpoints.
    Linear,
}

/// `scipy.signal.detrend(y, type, bp)`: `bp` are 0-based sample indices,
/// each the first sample of a new piece (0 and len are added, duplicates
/// dropped, as SciPy does); a breakpoint past the end is an error.
pub fn detrend_within(
    y: &[f64],
    trend: Trend,
    bp: &[usize],
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    let n = y.len();
    if n == 0 {
        return Err(DspError::Argument("the signal is empty".into()));
    }
    let mut out = budget.filled("the detrended signal", n, 0.0)?;
    let mut meter = budget.meter();
    out.copy_from_slice(y);
    if trend == Trend::Constant {
        let m = y.iter().sum::<f64>() / n as f64;
        for v in &mut out {
            meter.tick(1)?;
            *v -= m;
        }
        return Ok(out);
    }
    if let Some(&b) = bp.iter().find(|&&b| b > n) {
        return Err(DspError::Argument(format!(
            "breakpoint {b} lies past the signal's {n} points (breakpoints are 0-based sample \
             indices, at most {n})"
        )));
    }
    budget.check_items::<usize>("the breakpoints", bp.len() as u64 + 2)?;
    let mut edges: Vec<usize> = bp.to_vec();
    edges.push(0);
    edges.push(n);
    edges.sort_unstable();
    edges.dedup();
    for w in edges.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        let piece = &mut out[lo..hi];
        let m = piece.len();
        meter.tick(3 * m as u64)?;
        if m == 1 {
            // One point: the least-squares (minimum-norm) line passes
            // through it.
            piece[0] = 0.0;
            continue;
        }
        let mi = (m - 1) as f64 / 2.0;
        let my = piece.iter().sum::<f64>() / m as f64;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (i, &v) in piece.iter().enumerate() {
            let d = i as f64 - mi;
            sxy += d * (v - my);
            sxx += d * d;
        }
        let slope = sxy / sxx;
        for (i, v) in piece.iter_mut().enumerate() {
            *v -= my + slope * (i as f64 - mi);
        }
    }
    Ok(out)
}

/// MATLAB's `Endpoints` of the moving statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Endpoints {
    /// Windows shortened at the ends (MATLAB's default).
    Shrink,
    /// Only points whose whole window lies inside: len − kb − kf of them.
    Discard,
    /// Points without a whole window get this value.
    Fill(f64),
}

/// The window of MATLAB's `movmean(x, k)`: odd k centred, even k
/// k/2 before and k/2 − 1 after.
pub fn window_of(k: usize) -> (usize, usize) {
    (k / 2, (k.max(1) - 1) / 2)
}

/// `movmean`/`movmedian(x, [kb kf], 'Endpoints', …)` (MATLAB's default
/// "includenan": a window holding a NaN gives NaN).
pub fn moving_within(
    x: &[f64],
    kb: usize,
    kf: usize,
    endpoints: Endpoints,
    median: bool,
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    moving_nan_within(x, kb, kf, endpoints, median, false, budget)
}

/// [`moving_within`] with MATLAB's NaN flag: `omitnan` false
/// ("includenan") makes a window holding a NaN give NaN; true leaves the
/// NaNs out (a window of NaNs only gives NaN). `Endpoints::Fill(f64::NAN)`
/// is MATLAB's "fill". Without NaN in `x` both flags give the same values,
/// by the same arithmetic.
pub fn moving_nan_within(
    x: &[f64],
    kb: usize,
    kf: usize,
    endpoints: Endpoints,
    median: bool,
    omitnan: bool,
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    let n = x.len();
    if n == 0 {
        return Err(DspError::Argument("the signal is empty".into()));
    }
    let span = kb.saturating_add(kf).saturating_add(1);
    if endpoints == Endpoints::Discard && span > n {
        return Err(DspError::Argument(format!(
            "a window of {span} points ({kb} before, {kf} after) leaves none of the {n} points \
             with \"discard\""
        )));
    }
    let kb = kb.min(n);
    let kf = kf.min(n);
    let window = kb + kf + 1;
    budget.check_items::<f64>(
        "the window and the results",
        2 * n as u64 + if median { window as u64 } else { 0 },
    )?;
    let mut meter = budget.meter();
    let full = |i: usize| i >= kb && i + kf < n;
    let mut out = Vec::with_capacity(n);
    if median {
        let mut sorted: Vec<f64> = Vec::with_capacity(window.min(n));
        let (mut lo, mut hi) = (0usize, 0usize);
        // NaNs in the window: kept out of the sorted values, counted.
        let mut nans = 0usize;
        for i in 0..n {
            meter.tick(sorted.len() as u64 + 1)?;
            let want_lo = i.saturating_sub(kb);
            let want_hi = (i + kf).min(n - 1) + 1;
            while hi < want_hi {
                let v = x[hi];
                if v.is_nan() {
                    nans += 1;
                } else {
                    let at = sorted.partition_point(|&s| s < v);
                    sorted.insert(at, v);
                }
                hi += 1;
            }
            while lo < want_lo {
                let v = x[lo];
                if v.is_nan() {
                    nans -= 1;
                } else {
                    let at = sorted.partition_point(|&s| s < v);
                    sorted.remove(at);
                }
                lo += 1;
            }
            let m = sorted.len();
            let med = if m == 0 || (nans > 0 && !omitnan) {
                f64::NAN
            } else if m % 2 == 1 {
                sorted[m / 2]
            } else {
                0.5 * (sorted[m / 2 - 1] + sorted[m / 2])
            };
            out.push(med);
        }
    } else {
        // Compensated prefix sums: each mean a difference of two sums. NaNs
        // count as 0 in the sums and are counted apart (their prefix counts
        // are made only when the signal holds one).
        let any_nan = x.iter().any(|v| v.is_nan());
        let mut nan_prefix: Vec<usize> = Vec::new();
        if any_nan {
            budget.check_items::<usize>("the NaN counts", n as u64 + 1)?;
            nan_prefix.reserve(n + 1);
            nan_prefix.push(0);
            for &v in x {
                let last = *nan_prefix.last().expect("pushed");
                nan_prefix.push(last + usize::from(v.is_nan()));
            }
        }
        let mut prefix = Vec::with_capacity(n + 1);
        let (mut sum, mut comp) = (0.0f64, 0.0f64);
        prefix.push(0.0);
        for &v in x {
            meter.tick(1)?;
            let v = if v.is_nan() { 0.0 } else { v };
            let t = sum + v;
            if sum.abs() >= v.abs() {
                comp += (sum - t) + v;
            } else {
                comp += (v - t) + sum;
            }
            sum = t;
            prefix.push(sum + comp);
        }
        for i in 0..n {
            meter.tick(1)?;
            let lo = i.saturating_sub(kb);
            let hi = (i + kf).min(n - 1);
            let nans = if any_nan {
                nan_prefix[hi + 1] - nan_prefix[lo]
            } else {
                0
            };
            let count = hi + 1 - lo - nans;
            out.push(if count == 0 || (nans > 0 && !omitnan) {
                f64::NAN
            } else {
                (prefix[hi + 1] - prefix[lo]) / count as f64
            });
        }
    }
    Ok(match endpoints {
        Endpoints::Shrink => out,
        Endpoints::Fill(v) => (0..n).map(|i| if full(i) { out[i] } else { v }).collect(),
        Endpoints::Discard => (0..n).filter(|&i| full(i)).map(|i| out[i]).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matlab_windows() {
        assert_eq!(window_of(3), (1, 1));
        assert_eq!(window_of(4), (2, 1));
        assert_eq!(window_of(1), (0, 0));
        let u = Budget::unlimited();
        let x = [4.0, 8.0, 6.0, -1.0, -2.0, -3.0, -1.0, 3.0, 4.0, 5.0];
        let d = moving_within(&x, 1, 1, Endpoints::Discard, false, &u).unwrap();
        assert_eq!(d.len(), 8);
        assert!((d[0] - 6.0).abs() < 1e-12);
    }

    #[test]
    fn nans_are_kept_or_left_out_as_matlabs_flag_says() {
        // MATLAB's documented example, "Moving Average of Vector with NaN
        // Elements": A = [4 8 NaN -1 -2 -3 NaN 3 4 5]; movmean(A, 3) and
        // movmean(A, 3, 'omitnan'); movmedian gives the same here (each
        // window's NaN-free values are one, two or three, and the
        // three-value windows [-1 -2 -3] and [3 4 5] are symmetric).
        let u = Budget::unlimited();
        let nan = f64::NAN;
        let a = [4.0, 8.0, nan, -1.0, -2.0, -3.0, nan, 3.0, 4.0, 5.0];
        let include = [6.0, nan, nan, nan, -2.0, nan, nan, nan, 4.0, 4.5];
        let omit = [6.0, 6.0, 3.5, -1.5, -2.0, -2.5, 0.0, 3.5, 4.0, 4.5];
        for median in [false, true] {
            let got = moving_nan_within(&a, 1, 1, Endpoints::Shrink, median, false, &u).unwrap();
            for (g, w) in got.iter().zip(&include) {
                assert!(
                    g.is_nan() == w.is_nan() && (w.is_nan() || (g - w).abs() < 1e-12),
                    "{median}: {got:?}"
                );
            }
            let got = moving_nan_within(&a, 1, 1, Endpoints::Shrink, median, true, &u).unwrap();
            for (g, w) in got.iter().zip(&omit) {
                assert!((g - w).abs() < 1e-12, "{median}: {got:?}");
            }
            // "fill": NaN where the window is not whole.
            let got = moving_nan_within(&a, 1, 1, Endpoints::Fill(nan), median, true, &u).unwrap();
            assert!(got[0].is_nan() && got[9].is_nan() && (got[1] - 6.0).abs() < 1e-12);
            // A window of NaNs only is NaN even when they are left out.
            let got =
                moving_nan_within(&[nan, nan, 1.0], 0, 0, Endpoints::Shrink, median, true, &u)
                    .unwrap();
            assert!(got[0].is_nan() && got[1].is_nan() && got[2] == 1.0);
        }
    }
}
