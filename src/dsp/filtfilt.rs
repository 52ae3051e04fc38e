//! Filtering with initial states and zero-phase filtering with SciPy's
//! options: `lfilter(b, a, x, zi=…)`, `lfilter_zi`, `filtfilt(b, a, x,
//! padtype=…, padlen=…, method="pad"|"gust")` and `sosfiltfilt(sos, x,
//! padtype=…, padlen=…)`, step for step as SciPy: the extension (odd, even,
//! constant or none), each pass started in steady state on its first value,
//! and Gustafsson's edges (the initial states of both passes chosen by
//! least squares so that forward-backward equals backward-forward; the
//! whole impulse response, as SciPy's `irlen=None`).

use super::filter::{sosfilt_within_states, sosfilt_zi, Section};
use super::DspError;
use crate::budget::Budget;

/// How a zero-phase filter extends the signal at each end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PadType {
    Odd,
    Even,
    Constant,
    /// No extension (`padtype=None`).
    None,
}

impl PadType {
    pub fn parse(s: &str) -> Option<PadType> {
        Some(match s {
            "odd" => PadType::Odd,
            "even" => PadType::Even,
            "constant" => PadType::Constant,
            "none" => PadType::None,
            _ => return None,
        })
    }
}

/// Normalised coefficients, as long as each other (`a[0]` = 1).
fn normalise(b: &[f64], a: &[f64]) -> Result<(Vec<f64>, Vec<f64>), DspError> {
    if b.is_empty() || a.is_empty() {
        return Err(DspError::Argument(
            "the coefficient arrays b and a must not be empty".into(),
        ));
    }
    if let Some(v) = b.iter().chain(a).find(|v| !v.is_finite()) {
        return Err(DspError::Argument(format!(
            "a coefficient is {v}, not a finite number"
        )));
    }
    if a[0] == 0.0 {
        return Err(DspError::Argument(
            "the first denominator coefficient a[0] must not be 0".into(),
        ));
    }
    let n = b.len().max(a.len());
    let mut bn = vec![0.0; n];
    let mut an = vec![0.0; n];
    for (i, v) in b.iter().enumerate() {
        bn[i] = v / a[0];
    }
    for (i, v) in a.iter().enumerate() {
        an[i] = v / a[0];
    }
    Ok((bn, an))
}

/// The direct form II transposed recursion over `x` from the states `z`
/// (`n − 1` of them, updated in place), normalised coefficients.
fn run(
    b: &[f64],
    a: &[f64],
    x: &[f64],
    z: &mut [f64],
    meter: &mut crate::budget::Meter,
) -> Result<Vec<f64>, DspError> {
    let n = b.len();
    let mut out = Vec::with_capacity(x.len());
    if n == 1 {
        for chunk in x.chunks(1 << 14) {
            meter.tick(chunk.len() as u64)?;
            out.extend(chunk.iter().map(|v| b[0] * v));
        }
        return Ok(out);
    }
    // Common orders with the coefficients and states in fixed arrays (in
    // registers); the same arithmetic in the same order as the general loop.
    match n {
        2 => run_fixed::<2>(b, a, x, z, meter, &mut out)?,
        3 => run_fixed::<3>(b, a, x, z, meter, &mut out)?,
        4 => run_fixed::<4>(b, a, x, z, meter, &mut out)?,
        5 => run_fixed::<5>(b, a, x, z, meter, &mut out)?,
        6 => run_fixed::<6>(b, a, x, z, meter, &mut out)?,
        7 => run_fixed::<7>(b, a, x, z, meter, &mut out)?,
        8 => run_fixed::<8>(b, a, x, z, meter, &mut out)?,
        9 => run_fixed::<9>(b, a, x, z, meter, &mut out)?,
        _ => {
            for chunk in x.chunks(1 << 12) {
                meter.tick((chunk.len() * n) as u64)?;
                for &xv in chunk {
                    let y = b[0] * xv + z[0];
                    for k in 1..n - 1 {
                        z[k - 1] = b[k] * xv - a[k] * y + z[k];
                    }
                    z[n - 2] = b[n - 1] * xv - a[n - 1] * y;
                    out.push(y);
                }
            }
        }
    }
    Ok(out)
}

/// [`run`]'s loop for `N` coefficients (N ≥ 2).
#[inline(always)]
fn run_fixed<const N: usize>(
    b: &[f64],
    a: &[f64],
    x: &[f64],
    z: &mut [f64],
    meter: &mut crate::budget::Meter,
    out: &mut Vec<f64>,
) -> Result<(), DspError> {
    let mut bb = [0.0; N];
    let mut aa = [0.0; N];
    bb.copy_from_slice(&b[..N]);
    aa.copy_from_slice(&a[..N]);
    // One state more than used, so the update below needs no special last.
    let mut zz = [0.0; N];
    zz[..N - 1].copy_from_slice(&z[..N - 1]);
    for chunk in x.chunks(1 << 12) {
        meter.tick((chunk.len() * N) as u64)?;
        for &xv in chunk {
            let y = bb[0] * xv + zz[0];
            for k in 1..N - 1 {
                zz[k - 1] = bb[k] * xv - aa[k] * y + zz[k];
            }
            zz[N - 2] = bb[N - 1] * xv - aa[N - 1] * y;
            out.push(y);
        }
    }
    z[..N - 1].copy_from_slice(&zz[..N - 1]);
    Ok(())
}

/// `scipy.signal.lfilter(b, a, x, zi=zi)`: the output and the final
/// states. `zi` holds max(len(a), len(b)) − 1 values (zero when `None`).
pub fn lfilter_zi_within(
    b: &[f64],
    a: &[f64],
    x: &[f64],
    zi: Option<&[f64]>,
    budget: &Budget,
) -> Result<(Vec<f64>, Vec<f64>), DspError> {
    let (b, a) = normalise(b, a)?;
    let n = b.len();
    budget.check_items::<f64>(
        "the filter's output and states",
        (x.len() as u64).saturating_add(3 * n as u64),
    )?;
    let mut z = vec![0.0; n - 1];
    if let Some(zi) = zi {
        if zi.len() != n - 1 {
            return Err(DspError::Argument(format!(
                "zi holds {} values: it must hold max(len(a), len(b)) − 1 = {}",
                zi.len(),
                n - 1
            )));
        }
        if let Some(v) = zi.iter().find(|v| !v.is_finite()) {
            return Err(DspError::Argument(format!(
                "a value of zi is {v}, not a finite number"
            )));
        }
        z.copy_from_slice(zi);
    }
    let y = run(&b, &a, x, &mut z, &mut budget.meter())?;
    Ok((y, z))
}

/// The steady state of the step response, as `scipy.signal.lfilter_zi`
/// (SciPy's explicit solution of zi = A zi + B).
pub fn lfilter_zi(b: &[f64], a: &[f64]) -> Result<Vec<f64>, DspError> {
    let (b, a) = normalise(b, a)?;
    let n = b.len();
    if n == 1 {
        return Ok(vec![]);
    }
    let asum: f64 = a.iter().sum();
    if asum == 0.0 {
        return Err(DspError::Argument(
            "the filter has a pole at z = 1 (the a coefficients sum to 0): it has no steady \
             state"
                .into(),
        ));
    }
    let bsum: f64 = (1..n).map(|k| b[k] - a[k] * b[0]).sum();
    let mut zi = vec![0.0; n - 1];
    zi[0] = bsum / asum;
    let (mut asum, mut csum) = (1.0, 0.0);
    for k in 1..n - 1 {
        asum += a[k];
        csum += b[k] - a[k] * b[0];
        zi[k] = asum * zi[0] - csum;
    }
    Ok(zi)
}

/// The extended signal (`edge` points each end) of SciPy's `_validate_pad`.
fn extend(x: &[f64], edge: usize, pad: PadType) -> Vec<f64> {
    let len = x.len();
    let mut ext = Vec::with_capacity(len + 2 * edge);
    match pad {
        PadType::Odd => {
            ext.extend((1..=edge).rev().map(|i| 2.0 * x[0] - x[i]));
            ext.extend_from_slice(x);
            ext.extend((1..=edge).map(|i| 2.0 * x[len - 1] - x[len - 1 - i]));
        }
        PadType::Even => {
            ext.extend((1..=edge).rev().map(|i| x[i]));
            ext.extend_from_slice(x);
            ext.extend((1..=edge).map(|i| x[len - 1 - i]));
        }
        PadType::Constant => {
            ext.extend(std::iter::repeat_n(x[0], edge));
            ext.extend_from_slice(x);
            ext.extend(std::iter::repeat_n(x[len - 1], edge));
        }
        PadType::None => ext.extend_from_slice(x),
    }
    ext
}

/// The padding length, as SciPy's `_validate_pad`: `padlen` when given,
/// else 3 · `ntaps`; 0 without padding. The signal must be longer.
fn edge(pad: PadType, padlen: Option<usize>, len: usize, ntaps: usize) -> Result<usize, DspError> {
    let edge = match (pad, padlen) {
        (PadType::None, _) => 0,
        (_, Some(p)) => p,
        (_, None) => 3 * ntaps,
    };
    if len <= edge {
        return Err(DspError::Argument(format!(
            "the signal must hold more points than the padding, {edge}; it holds {len}"
        )));
    }
    Ok(edge)
}

/// `scipy.signal.filtfilt(b, a, x, padtype=pad, padlen=padlen)` (method "pad").
pub fn filtfilt_within(
    b: &[f64],
    a: &[f64],
    x: &[f64],
    pad: PadType,
    padlen: Option<usize>,
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    let (b, a) = normalise(b, a)?;
    let ntaps = b.len();
    let edge = edge(pad, padlen, x.len(), ntaps)?;
    // The extension and the two passes' outputs.
    budget.check_items::<f64>(
        "the padded signal and its passes",
        3 * (x.len() as u64).saturating_add(2 * edge as u64),
    )?;
    let ext = extend(x, edge, pad);
    let zi = lfilter_zi(&b, &a)?;
    let mut meter = budget.meter();
    let mut z: Vec<f64> = zi.iter().map(|v| v * ext[0]).collect();
    let mut y = run(&b, &a, &ext, &mut z, &mut meter)?;
    drop(ext);
    y.reverse();
    let mut z: Vec<f64> = zi.iter().map(|v| v * y[0]).collect();
    let mut y = run(&b, &a, &y, &mut z, &mut meter)?;
    y.reverse();
    y.truncate(edge + x.len());
    y.drain(..edge);
    Ok(y)
}

/// `scipy.signal.filtfilt(b, a, x, method="gust")`: Gustafsson's initial
/// states for both passes, over the whole impulse response (`irlen=None`).
pub fn filtfilt_gust_within(
    b: &[f64],
    a: &[f64],
    x: &[f64],
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    use nalgebra::{DMatrix, DVector};
    let (b, a) = normalise(b, a)?;
    let order = b.len() - 1;
    let n = x.len();
    if order == 0 {
        let scale = b[0] * b[0];
        return Ok(budget.collect("the filtered signal", n, 1, |i| scale * x[i])?);
    }
    if n == 0 {
        return Err(DspError::Argument("the signal is empty".into()));
    }
    // Obs and S (n × order each), M (n × 2 order) and its SVD's U and
    // work (as much again), the four passes (4 n).
    budget.check_items::<f64>(
        "Gustafsson's observability matrices and their least-squares solve",
        (n as u64).saturating_mul(8 * order as u64 + 4),
    )?;
    let mut meter = budget.meter();
    // The response of each state to a zero input: column 0 of Obs; the
    // others are its shifts.
    let mut z = vec![0.0; order];
    z[0] = 1.0;
    let zeros = vec![0.0; n];
    let obs0 = run(&b, &a, &zeros, &mut z, &mut meter)?;
    drop(zeros);
    let obs_col = |k: usize, i: usize| if i >= k { obs0[i - k] } else { 0.0 };
    // S: each column of Obs reversed, filtered from rest.
    let mut s_cols = Vec::with_capacity(order);
    for k in 0..order {
        let rev: Vec<f64> = (0..n).map(|i| obs_col(k, n - 1 - i)).collect();
        let mut z = vec![0.0; order];
        s_cols.push(run(&b, &a, &rev, &mut z, &mut meter)?);
    }
    // M = [Sr − Obs, Obsr − S].
    let mut m = DMatrix::<f64>::zeros(n, 2 * order);
    for k in 0..order {
        for i in 0..n {
            m[(i, k)] = s_cols[k][n - 1 - i] - obs_col(k, i);
            m[(i, order + k)] = obs_col(k, n - 1 - i) - s_cols[k][i];
        }
        meter.tick(2 * n as u64)?;
    }
    let pass = |input: &[f64], meter: &mut crate::budget::Meter| {
        let mut z = vec![0.0; order];
        run(&b, &a, input, &mut z, meter)
    };
    let rev = |v: &[f64]| -> Vec<f64> { v.iter().rev().copied().collect() };
    let y_f = pass(x, &mut meter)?;
    let mut y_fb = rev(&pass(&rev(&y_f), &mut meter)?);
    drop(y_f);
    let y_b = rev(&pass(&rev(x), &mut meter)?);
    let y_bf = pass(&y_b, &mut meter)?;
    drop(y_b);
    let delta = DVector::from_iterator(n, y_bf.iter().zip(&y_fb).map(|(p, q)| p - q));
    drop(y_bf);
    meter.check()?;
    let svd = m.svd(true, true);
    let ic = svd
        .solve(&delta, f64::EPSILON * n.max(2 * order) as f64)
        .map_err(|e| DspError::Argument(format!("Gustafsson's least squares failed: {e}")))?;
    meter.check()?;
    // y_opt = y_fb + [Sr, Obsr] · ic.
    for (i, y) in y_fb.iter_mut().enumerate() {
        let mut acc = 0.0;
        for k in 0..order {
            acc += s_cols[k][n - 1 - i] * ic[k] + obs_col(k, n - 1 - i) * ic[order + k];
        }
        *y += acc;
    }
    Ok(y_fb)
}

/// SciPy's `_validate_sos`: six numbers a section, a0 = 1.
pub fn validate_sos(sos: &[[f64; 6]]) -> Result<Vec<Section>, DspError> {
    if sos.is_empty() {
        return Err(DspError::Argument(
            "the sos array must hold at least one section".into(),
        ));
    }
    sos.iter()
        .enumerate()
        .map(|(i, s)| {
            if let Some(v) = s.iter().find(|v| !v.is_finite()) {
                return Err(DspError::Argument(format!(
                    "section {i} holds {v}, not a finite number"
                )));
            }
            if s[3] != 1.0 {
                return Err(DspError::Argument(format!(
                    "section {i} has a0 = {}: every section's a0 (its fourth value) must be 1",
                    super::num(s[3])
                )));
            }
            Ok(Section {
                b: [s[0], s[1], s[2]],
                a: [s[3], s[4], s[5]],
            })
        })
        .collect()
}

/// `scipy.signal.sosfiltfilt(sos, x, padtype=pad, padlen=padlen)`.
pub fn sosfiltfilt_opts_within(
    sos: &[Section],
    x: &[f64],
    pad: PadType,
    padlen: Option<usize>,
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    let zero_b2 = sos.iter().filter(|s| s.b[2] == 0.0).count();
    let zero_a2 = sos.iter().filter(|s| s.a[2] == 0.0).count();
    let ntaps = 2 * sos.len() + 1 - zero_b2.min(zero_a2);
    let edge = edge(pad, padlen, x.len(), ntaps)?;
    budget.check_items::<f64>(
        "the padded signal",
        (x.len() as u64).saturating_add(2 * edge as u64),
    )?;
    let mut y = extend(x, edge, pad);
    let zi = sosfilt_zi(sos);
    let start = |x0: f64| -> Vec<[f64; 2]> { zi.iter().map(|z| [z[0] * x0, z[1] * x0]).collect() };
    let mut meter = budget.meter();
    let z = start(y[0]);
    sosfilt_within_states(sos, &mut y, Some(&z), &mut meter)?;
    y.reverse();
    let z = start(y[0]);
    sosfilt_within_states(sos, &mut y, Some(&z), &mut meter)?;
    y.reverse();
    y.truncate(edge + x.len());
    y.drain(..edge);
    Ok(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zi_gives_a_step_response_in_steady_state() {
        let (b, a) = ([0.2, 0.3, -0.1], [1.0, -0.5, 0.1]);
        let zi = lfilter_zi(&b, &a).unwrap();
        let (y, _) =
            lfilter_zi_within(&b, &a, &[1.0; 20], Some(&zi), &Budget::unlimited()).unwrap();
        let dc = (0.2 + 0.3 - 0.1) / (1.0 - 0.5 + 0.1);
        assert!(y.iter().all(|v| (v - dc).abs() < 1e-14), "{y:?}");
    }

    #[test]
    fn gust_of_a_pure_gain_is_its_square() {
        let y = filtfilt_gust_within(&[3.0], &[1.5], &[1.0, -2.0], &Budget::unlimited()).unwrap();
        assert_eq!(y, [4.0, -8.0]);
    }
}
