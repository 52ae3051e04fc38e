//! General filters for scripts: Butterworth designs as second-order
//! sections (as `scipy.signal.butter(..., output="sos")`), causal filtering
//! (`sosfilt`, `lfilter`), zero-phase filtering (`sosfiltfilt` with its
//! default odd padding), and moving mean and median windows.
//!
//! The design is `iir_design::iirfilter`'s (SciPy's steps, and its
//! "nearest" pairing of `zpk2sos`, so the sections are SciPy's to rounding;
//! the fixtures in `tests/sigproc_scipy.rs` and `tests/sigproc_filters.rs`
//! check 1e-10).

use super::iir_design::{self, BandType, FilterKind};
use super::DspError;
use crate::budget::{Budget, Meter};
use rustfft::num_complex::Complex;
use std::f64::consts::PI;

type C64 = Complex<f64>;

/// The highest Butterworth order accepted (the sections stay stable far
/// beyond it; SciPy's own tests go to 28).
pub const MAX_ORDER: usize = iir_design::MAX_ORDER;

/// One second-order section (defined beside the designs that make it).
pub use super::iir_design::Section;

/// Band of a Butterworth design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Band {
    Low(f64),
    High(f64),
    /// Pass band from the first to the second frequency (Hz).
    Pass(f64, f64),
    /// Stop band from the first to the second frequency (Hz).
    Stop(f64, f64),
}

impl Section {
    /// The complex response at `z`.
    fn response(&self, z: C64) -> C64 {
        let zi = z.inv();
        let num = self.b[0] + zi * (self.b[1] + zi * self.b[2]);
        let den = self.a[0] + zi * (self.a[1] + zi * self.a[2]);
        num / den
    }
}

/// The complex frequency response of a cascade at `f_hz`.
pub fn sos_response(sos: &[Section], f_hz: f64, sample_hz: f64) -> C64 {
    let z = C64::from_polar(1.0, 2.0 * PI * f_hz / sample_hz);
    sos.iter()
        .fold(C64::new(1.0, 0.0), |acc, s| acc * s.response(z))
}

/// Designs an `order`-pole digital Butterworth filter at `sample_hz`, as
/// `scipy.signal.butter(order, f, btype, fs=sample_hz, output="sos")`
/// (through [`iir_design::iirfilter`], SciPy's steps and pairing).
pub fn butter(order: usize, band: Band, sample_hz: f64) -> Result<Vec<Section>, DspError> {
    let (wn, btype) = match band {
        Band::Low(f) => (vec![f], BandType::Low),
        Band::High(f) => (vec![f], BandType::High),
        Band::Pass(f1, f2) => (vec![f1, f2], BandType::Pass),
        Band::Stop(f1, f2) => (vec![f1, f2], BandType::Stop),
    };
    let zpk = iir_design::iirfilter(order, &wn, btype, FilterKind::Butter, sample_hz)?;
    iir_design::zpk2sos(&zpk)
}

/// Filters `signal` through the cascade, each section in direct form II
/// transposed from the given states (`zi[s]` for section `s`, zero when
/// `None`), as `scipy.signal.sosfilt`.
///
/// Sections are run up to three at a time in one sweep over the samples,
/// their states in registers: each section's recursion is a chain of
/// dependent operations, and sweeping several at once lets them overlap.
pub fn sosfilt(sos: &[Section], signal: &[f64], zi: Option<&[[f64; 2]]>) -> Vec<f64> {
    let mut out = signal.to_vec();
    sosfilt_in_place(sos, &mut out, zi);
    out
}

/// [`sosfilt`] within `budget`: the output checked against the memory
/// ceiling before it is made, the deadline checked as the sweeps go.
pub fn sosfilt_within(
    sos: &[Section],
    signal: &[f64],
    zi: Option<&[[f64; 2]]>,
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    budget.check_items::<f64>("the filtered signal", signal.len() as u64)?;
    let mut out = signal.to_vec();
    sosfilt_metered(sos, &mut out, zi, &mut budget.meter())?;
    Ok(out)
}

/// [`sosfilt`] over `out` in place.
pub fn sosfilt_in_place(sos: &[Section], out: &mut [f64], zi: Option<&[[f64; 2]]>) {
    sosfilt_metered(sos, out, zi, &mut Budget::unlimited().meter())
        .expect("an unlimited budget has no deadline");
}

/// The samples each group of sections runs at a time: the chunk stays in
/// the cache while every group passes over it, and the meter ticks once a
/// chunk.
const SWEEP_CHUNK: usize = 1 << 12;

/// [`sosfilt`] over `out` in place from the states `zi`, ticking `meter`.
pub fn sosfilt_within_states(
    sos: &[Section],
    out: &mut [f64],
    zi: Option<&[[f64; 2]]>,
    meter: &mut Meter,
) -> Result<(), DspError> {
    sosfilt_metered(sos, out, zi, meter)
}

/// The sections three at a time (their states in registers, their chains
/// overlapping), each group over one cache-sized chunk before the next
/// group, the states carried from chunk to chunk: one pass over memory
/// for any number of sections, with each section's arithmetic in the same
/// order as section-by-section filtering.
fn sosfilt_metered(
    sos: &[Section],
    out: &mut [f64],
    zi: Option<&[[f64; 2]]>,
    meter: &mut Meter,
) -> Result<(), DspError> {
    let mut states: Vec<[f64; 2]> = (0..sos.len())
        .map(|k| zi.map_or([0.0, 0.0], |z| z[k]))
        .collect();
    for chunk in out.chunks_mut(SWEEP_CHUNK) {
        meter.tick((chunk.len() * sos.len()) as u64)?;
        let mut start = 0;
        while start < sos.len() {
            let take = (sos.len() - start).min(3);
            let secs = &sos[start..start + take];
            let st = &mut states[start..start + take];
            match take {
                3 => sweep::<3>(secs, st, chunk),
                2 => sweep::<2>(secs, st, chunk),
                _ => sweep::<1>(secs, st, chunk),
            }
            start += take;
        }
    }
    Ok(())
}

/// `S` sections in cascade over `data`, in place, from the states `st`
/// (left there for the next chunk).
#[inline(always)]
fn sweep<const S: usize>(secs: &[Section], st: &mut [[f64; 2]], data: &mut [f64]) {
    let mut b = [[0.0; 3]; S];
    let mut a = [[0.0; 2]; S];
    let mut z1 = [0.0; S];
    let mut z2 = [0.0; S];
    for k in 0..S {
        b[k] = secs[k].b;
        a[k] = [secs[k].a[1], secs[k].a[2]];
        z1[k] = st[k][0];
        z2[k] = st[k][1];
    }
    for v in data.iter_mut() {
        let mut x = *v;
        for k in 0..S {
            let y = b[k][0] * x + z1[k];
            z1[k] = b[k][1] * x - a[k][0] * y + z2[k];
            z2[k] = b[k][2] * x - a[k][1] * y;
            x = y;
        }
        *v = x;
    }
    for k in 0..S {
        st[k] = [z1[k], z2[k]];
    }
}

/// The section states in steady state for a unit step, as
/// `scipy.signal.sosfilt_zi`.
pub fn sosfilt_zi(sos: &[Section]) -> Vec<[f64; 2]> {
    let mut scale = 1.0;
    sos.iter()
        .map(|s| {
            let [b0, b1, b2] = s.b;
            let [_, a1, a2] = s.a;
            let h = (b0 + b1 + b2) / (1.0 + a1 + a2);
            let zi = [scale * (b1 + b2 - (a1 + a2) * h), scale * (b2 - a2 * h)];
            scale *= h;
            zi
        })
        .collect()
}

/// The padding `sosfiltfilt` uses by default.
pub fn sosfiltfilt_padlen(sos: &[Section]) -> usize {
    let zero_b2 = sos.iter().filter(|s| s.b[2] == 0.0).count();
    let zero_a2 = sos.iter().filter(|s| s.a[2] == 0.0).count();
    3 * (2 * sos.len() + 1 - zero_b2.min(zero_a2))
}

/// Odd extension by `n` points at each end: `2 x[0] − x[n..0]`, `x`,
/// `2 x[-1] − x[-2..-n-2]`.
fn odd_extend(x: &[f64], n: usize) -> Vec<f64> {
    let len = x.len();
    let mut ext = Vec::with_capacity(len + 2 * n);
    ext.extend((1..=n).rev().map(|i| 2.0 * x[0] - x[i]));
    ext.extend_from_slice(x);
    ext.extend((1..=n).map(|i| 2.0 * x[len - 1] - x[len - 1 - i]));
    ext
}

/// Zero-phase filtering forward then backward, as
/// `scipy.signal.sosfiltfilt(sos, x)` (odd padding of `3 (2 sections + 1)`
/// points less the first-order sections, steady-state initial states).
pub fn sosfiltfilt(sos: &[Section], signal: &[f64]) -> Result<Vec<f64>, DspError> {
    sosfiltfilt_within(sos, signal, &Budget::unlimited())
}

/// [`sosfiltfilt`] within `budget`.
pub fn sosfiltfilt_within(
    sos: &[Section],
    signal: &[f64],
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    let pad = sosfiltfilt_padlen(sos);
    if signal.len() <= pad {
        return Err(DspError::Argument(format!(
            "zero-phase filtering pads {pad} points at each end and needs more than {pad} \
             points, found {}",
            signal.len()
        )));
    }
    budget.check_items::<f64>(
        "the padded signal",
        (signal.len() as u64).saturating_add(2 * pad as u64),
    )?;
    let mut y = odd_extend(signal, pad);
    let zi = sosfilt_zi(sos);
    let start = |x0: f64| -> Vec<[f64; 2]> { zi.iter().map(|z| [z[0] * x0, z[1] * x0]).collect() };
    let mut meter = budget.meter();
    let z = start(y[0]);
    sosfilt_metered(sos, &mut y, Some(&z), &mut meter)?;
    y.reverse();
    let z = start(y[0]);
    sosfilt_metered(sos, &mut y, Some(&z), &mut meter)?;
    y.reverse();
    y.truncate(pad + signal.len());
    y.drain(..pad);
    Ok(y)
}

/// Direct-form filter `a[0] y[n] = Σ b[k] x[n−k] − Σ a[k] y[n−k]` from rest,
/// as `scipy.signal.lfilter(b, a, x)`.
pub fn lfilter(b: &[f64], a: &[f64], signal: &[f64]) -> Result<Vec<f64>, DspError> {
    lfilter_within(b, a, signal, &Budget::unlimited())
}

/// [`lfilter`] within `budget`: each output costs one step per coefficient,
/// so a long filter on a long signal is stopped by the deadline.
pub fn lfilter_within(
    b: &[f64],
    a: &[f64],
    signal: &[f64],
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    if b.is_empty() || a.is_empty() {
        return Err(DspError::Argument(
            "the coefficient arrays b and a must not be empty".into(),
        ));
    }
    if a[0] == 0.0 {
        return Err(DspError::Argument(
            "the first denominator coefficient a[0] must not be 0".into(),
        ));
    }
    if let Some(v) = b.iter().chain(a).find(|v| !v.is_finite()) {
        return Err(DspError::Argument(format!(
            "a coefficient is {v}, not a finite number"
        )));
    }
    let n = b.len().max(a.len());
    budget.check_items::<f64>(
        "the filter's output and states",
        (signal.len() as u64).saturating_add(3 * n as u64),
    )?;
    let mut bn = vec![0.0; n];
    let mut an = vec![0.0; n];
    for (i, v) in b.iter().enumerate() {
        bn[i] = v / a[0];
    }
    for (i, v) in a.iter().enumerate() {
        an[i] = v / a[0];
    }
    // Transposed direct form II with n − 1 states.
    let mut z = vec![0.0; n];
    let mut out = Vec::with_capacity(signal.len());
    let mut meter = budget.meter();
    for &x in signal {
        meter.tick(n as u64)?;
        let y = bn[0] * x + z[0];
        for k in 1..n {
            z[k - 1] = bn[k] * x - an[k] * y + z[k];
        }
        out.push(y);
    }
    Ok(out)
}

/// The window `[i − before, i + after]` of a moving window of `n` points,
/// centred as MATLAB's `movmean`: `before = n/2`, `after = (n−1)/2`, cut
/// at the signal's ends ("shrink").
fn window(n: usize) -> (usize, usize) {
    (n / 2, (n - 1) / 2)
}

fn check_window(n: usize, len: usize) -> Result<(), DspError> {
    if n == 0 || n > len {
        return Err(DspError::Argument(format!(
            "the window of {n} points must hold between 1 point and the signal's {len}"
        )));
    }
    Ok(())
}

/// Moving mean over `n` points (the window shrinks at the ends), as
/// MATLAB's `movmean(x, n)`.
pub fn movmean(signal: &[f64], n: usize) -> Result<Vec<f64>, DspError> {
    movmean_within(signal, n, &Budget::unlimited())
}

/// [`movmean`] within `budget`.
pub fn movmean_within(signal: &[f64], n: usize, budget: &Budget) -> Result<Vec<f64>, DspError> {
    check_window(n, signal.len())?;
    let (before, after) = window(n);
    let len = signal.len();
    budget.check_items::<f64>("the prefix sums and means", 2 * len as u64 + 1)?;
    let mut meter = budget.meter();
    // Prefix sums with Neumaier compensation: each mean is a difference of
    // two sums, exact to about 1e-16 of the running magnitude.
    let mut prefix = Vec::with_capacity(len + 1);
    let (mut sum, mut comp) = (0.0f64, 0.0f64);
    prefix.push(0.0);
    for &v in signal {
        meter.tick(1)?;
        let t = sum + v;
        if sum.abs() >= v.abs() {
            comp += (sum - t) + v;
        } else {
            comp += (v - t) + sum;
        }
        sum = t;
        prefix.push(sum + comp);
    }
    Ok(budget.collect("the means", len, 1, |i| {
        let lo = i.saturating_sub(before);
        let hi = (i + after).min(len - 1);
        (prefix[hi + 1] - prefix[lo]) / (hi + 1 - lo) as f64
    })?)
}

/// Moving median over `n` points (window as [`movmean`]; the mean of the
/// two middle values for an even count), as MATLAB's `movmedian(x, n)`.
pub fn movmedian(signal: &[f64], n: usize) -> Result<Vec<f64>, DspError> {
    movmedian_within(signal, n, &Budget::unlimited())
}

/// [`movmedian`] within `budget`: each step moves up to `n` values in the
/// sorted window, so the meter counts `n` per point.
pub fn movmedian_within(signal: &[f64], n: usize, budget: &Budget) -> Result<Vec<f64>, DspError> {
    check_window(n, signal.len())?;
    let (before, after) = window(n);
    let len = signal.len();
    budget.check_items::<f64>("the window and the medians", (n + len) as u64)?;
    let mut meter = budget.meter();
    let mut sorted: Vec<f64> = Vec::with_capacity(n);
    let (mut lo, mut hi) = (0usize, 0usize); // window is signal[lo..hi]
    let mut out = Vec::with_capacity(len);
    for i in 0..len {
        meter.tick(sorted.len() as u64 + 1)?;
        let want_lo = i.saturating_sub(before);
        let want_hi = (i + after).min(len - 1) + 1;
        while hi < want_hi {
            let v = signal[hi];
            let at = sorted.partition_point(|&s| s < v);
            sorted.insert(at, v);
            hi += 1;
        }
        while lo < want_lo {
            let v = signal[lo];
            let at = sorted.partition_point(|&s| s < v);
            sorted.remove(at);
            lo += 1;
        }
        let m = sorted.len();
        out.push(if m % 2 == 1 {
            sorted[m / 2]
        } else {
            0.5 * (sorted[m / 2 - 1] + sorted[m / 2])
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn low_pass_has_unit_dc_gain_and_half_power_at_the_corner() {
        for order in 1..=8 {
            let sos = butter(order, Band::Low(5.0), 100.0).unwrap();
            assert!((sos_response(&sos, 0.0, 100.0).norm() - 1.0).abs() < 1e-12);
            let at = sos_response(&sos, 5.0, 100.0).norm();
            assert!((at - 0.5f64.sqrt()).abs() < 1e-12, "{order}: {at}");
        }
    }

    #[test]
    fn moving_windows_match_hand_values() {
        let x = [1.0, 2.0, 9.0, 4.0, 5.0];
        assert_eq!(movmean(&x, 3).unwrap(), [1.5, 4.0, 5.0, 6.0, 4.5]);
        assert_eq!(movmedian(&x, 3).unwrap(), [1.5, 2.0, 4.0, 5.0, 4.5]);
        // Even window: [i − 1, i].
        assert_eq!(movmean(&x, 2).unwrap(), [1.0, 1.5, 5.5, 6.5, 4.5]);
        assert!(movmean(&x, 0).is_err());
        assert!(movmedian(&x, 6).is_err());
    }

    #[test]
    fn lfilter_runs_a_difference_equation() {
        // y[n] = x[n] + 0.5 y[n−1]
        let y = lfilter(&[2.0], &[2.0, -1.0], &[1.0, 0.0, 0.0]).unwrap();
        assert_eq!(y, [1.0, 0.5, 0.25]);
        assert!(lfilter(&[1.0], &[0.0], &[1.0]).is_err());
    }

    #[test]
    fn filters_refuse_past_the_memory_ceiling_and_stop_at_the_deadline() {
        use crate::budget::BudgetError;
        use std::time::{Duration, Instant};
        let x = vec![1.0; 100_000];
        // 800 kB of output against a 512 kB ceiling.
        let small = Budget::unlimited().with_max_bytes(512 << 10);
        let memory = |r: Result<Vec<f64>, DspError>| {
            matches!(r, Err(DspError::Budget(BudgetError::Memory { .. })))
        };
        assert!(memory(lfilter_within(&[1.0], &[1.0], &x, &small)));
        assert!(memory(movmean_within(&x, 3, &small)));
        assert!(memory(movmedian_within(&x, 3, &small)));
        let sos = butter(2, Band::Low(5.0), 100.0).unwrap();
        assert!(memory(sosfilt_within(&sos, &x, None, &small)));
        assert!(memory(sosfiltfilt_within(&sos, &x, &small)));
        // A deadline already passed stops each after at most CHECK_EVERY steps.
        let late = Budget::new(
            Instant::now() - Duration::from_secs(5),
            Duration::from_secs(1),
            1 << 30,
        );
        let timeout = |r: Result<Vec<f64>, DspError>| {
            matches!(r, Err(DspError::Budget(BudgetError::Timeout { .. })))
        };
        let taps = vec![1e-3; 1000];
        assert!(timeout(lfilter_within(&taps, &[1.0], &x, &late)));
        assert!(timeout(movmedian_within(&x, 50_000, &late)));
        let long = vec![1.0; 1 << 21];
        assert!(timeout(movmean_within(&long, 3, &late)));
        assert!(timeout(sosfilt_within(&sos, &long, None, &late)));
    }
}
