//! From one channel's measurements to its estimates with standard errors.
//!
//! - The gain points' errors are white (each from its own trial's fit), so
//!   scale, delay and bandwidth take the covariance of weighted fits over
//!   frequency: 1/|G|² = c0 + c1 w + c2 w² and −arg G/ω = τ0 + τ1 w + τ2 w²
//!   in w = ω² (exact for a delay, a first- and a second-order lag), with
//!   scale 1/√c0 and delay τ0 at zero frequency.
//! - The bias is a mean over independent records (every trial draws its
//!   own flicker state), so its error is their scatter, not a fit's.
//! - The Allan floor's errors are not white either: the static record is
//!   cut in segments, N² and the flicker floor F² fitted on each
//!   (σ²(τ) = N²/τ + F²), and the error is their scatter over √segments.

use super::estimate::{BodeMeasure, OffsetMeasure, PickupMeasure};
use crate::reference::lsq::weighted_lsq;
use std::f64::consts::TAU;

/// One estimate: value, standard error, unit and how.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    pub quantity: String,
    pub estimate: f64,
    pub std_error: f64,
    pub unit: String,
    pub method: String,
}

/// The fits over frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyFit {
    /// Static gain (reading over nominal input) and its error.
    pub gain: (f64, f64),
    pub delay_s: (f64, f64),
    /// Half-power frequency, when the points reach it.
    pub bandwidth_hz: Option<(f64, f64)>,
    /// 1/|G|² polynomial in w = ω², lowest power first (for the figure).
    pub inv_gain2: Vec<f64>,
    pub delay_poly: Vec<f64>,
}

fn degree_for(points: usize) -> usize {
    match points {
        0..=3 => 1,
        4..=5 => 1,
        _ => 2,
    }
}

/// Fits the gain points. Needs at least three frequencies.
pub fn frequency_fit(points: &[BodeMeasure]) -> Result<FrequencyFit, String> {
    let mut freqs: Vec<f64> = points.iter().map(|p| p.freq_hz).collect();
    freqs.sort_by(f64::total_cmp);
    freqs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    if freqs.len() < 3 {
        return Err(format!(
            "{} excited frequenc{} (scale and delay need 3)",
            freqs.len(),
            if freqs.len() == 1 { "y" } else { "ies" }
        ));
    }
    let lowest = points
        .iter()
        .min_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz))
        .expect("points");
    if lowest.gain.arg().abs() > std::f64::consts::FRAC_PI_2 {
        return Err(format!(
            "at {} Hz it reads its input reversed (phase {:.0}°): check the sign of its axis or scale",
            lowest.freq_hz,
            lowest.gain.arg().to_degrees()
        ));
    }
    let deg = degree_for(freqs.len());
    let w: Vec<f64> = points.iter().map(|p| (TAU * p.freq_hz).powi(2)).collect();
    let columns: Vec<Vec<f64>> = (0..=deg)
        .map(|k| w.iter().map(|x| x.powi(k as i32)).collect())
        .collect();
    let g: Vec<f64> = points.iter().map(|p| p.gain.norm()).collect();
    let y: Vec<f64> = g.iter().map(|g| 1.0 / (g * g)).collect();
    let wy: Vec<f64> = points
        .iter()
        .zip(&g)
        .map(|(p, g)| g.powi(3) / (2.0 * p.sigma))
        .collect();
    let fit = weighted_lsq(&columns, &y, Some(&wy)).ok_or("the gain points cannot be fitted")?;
    let c0 = fit.coef[0];
    if c0 <= 0.0 {
        return Err("the gain fit extrapolates to no gain at zero frequency".into());
    }
    let gain = (1.0 / c0.sqrt(), 0.5 * fit.cov[0][0].sqrt() / c0.powf(1.5));
    let d: Vec<f64> = points
        .iter()
        .map(|p| -p.gain.arg() / (TAU * p.freq_hz))
        .collect();
    let wd: Vec<f64> = points
        .iter()
        .map(|p| TAU * p.freq_hz * p.gain.norm() / p.sigma)
        .collect();
    let dfit = weighted_lsq(&columns, &d, Some(&wd)).ok_or("the delay points cannot be fitted")?;
    // Small lags: −phase/ω, a series in w for any lag or delay. Large ones
    // (a resonance near or inside the band, where that series diverges):
    // ω·cot(−phase), exactly linear in w for a second-order lag
    // (ω0²/2ζ − w/2ζ) and constant for a first-order one, delay 1/c0.
    // A lag counts when it stands 3σ clear of noise (a weakly excited
    // channel's phase can scatter past 20°).
    let max_lag = points
        .iter()
        .map(|p| p.gain.arg().abs() - 3.0 * p.sigma / p.gain.norm())
        .fold(0.0, f64::max);
    let cot = if max_lag > 20f64.to_radians() {
        let pts: Vec<&BodeMeasure> = points
            .iter()
            .filter(|p| p.gain.arg().abs() < 150f64.to_radians())
            .collect();
        let w: Vec<f64> = pts.iter().map(|p| (TAU * p.freq_hz).powi(2)).collect();
        let deg = degree_for(pts.len()).min(pts.len().saturating_sub(2));
        let cols: Vec<Vec<f64>> = (0..=deg)
            .map(|k| w.iter().map(|x| x.powi(k as i32)).collect())
            .collect();
        let y: Vec<f64> = pts
            .iter()
            .map(|p| TAU * p.freq_hz / (-p.gain.arg()).tan())
            .collect();
        let wy: Vec<f64> = pts
            .iter()
            .map(|p| {
                let sp = p.gain.arg().sin();
                sp * sp * p.gain.norm() / (TAU * p.freq_hz * p.sigma)
            })
            .collect();
        weighted_lsq(&cols, &y, Some(&wy))
            .filter(|cf| cf.coef[0] > 0.0)
            .map(|cf| {
                let c0 = cf.coef[0];
                (1.0 / c0, cf.cov[0][0].sqrt() / (c0 * c0))
            })
    } else {
        None
    };
    let delay_s = cot.unwrap_or((dfit.coef[0], dfit.cov[0][0].sqrt()));
    // Half power: c1 w + c2 w² = c0 at the smallest w > 0.
    let c1 = fit.coef[1];
    let c2 = if deg >= 2 { fit.coef[2] } else { 0.0 };
    let root = if c2.abs() > 0.0 {
        let disc = c1 * c1 + 4.0 * c2 * c0;
        (disc >= 0.0).then(|| {
            let r = [
                (-c1 + disc.sqrt()) / (2.0 * c2),
                (-c1 - disc.sqrt()) / (2.0 * c2),
            ];
            r.into_iter()
                .filter(|x| *x > 0.0)
                .fold(f64::INFINITY, f64::min)
        })
    } else if c1 > 0.0 {
        Some(c0 / c1)
    } else {
        None
    };
    let w_max = w.iter().copied().fold(0.0, f64::max);
    // Only when a measured point has fallen well below the static gain: a
    // flat channel's curvature is noise, not a roll-off.
    let fell = points.iter().any(|p| p.gain.norm() < 0.85 * gain.0);
    let bandwidth_hz = root
        .filter(|_| fell)
        .filter(|r| r.is_finite() && *r <= 1.5625 * w_max)
        .map(|wb| {
            // Implicit function: F = c1 w + c2 w² − c0; dw = −∇_c F · dc / F_w.
            let grad = [-1.0, wb, wb * wb];
            let fw = c1 + 2.0 * c2 * wb;
            let mut var = 0.0;
            for a in 0..=deg {
                for b in 0..=deg {
                    var += grad[a] * fit.cov[a][b] * grad[b];
                }
            }
            let sw = var.sqrt() / fw.abs();
            let fb = wb.sqrt() / TAU;
            (fb, sw / (2.0 * TAU * wb.sqrt()))
        });
    Ok(FrequencyFit {
        gain,
        delay_s,
        bandwidth_hz,
        inv_gain2: fit.coef.clone(),
        delay_poly: dfit.coef.clone(),
    })
}

/// The misalignment: for each excited direction, the pickup's in-phase
/// part at low frequency (≤ 0.25 Hz, where a lag turns it little), a
/// weighted mean, as a tilt toward it; the angle between the true and the
/// nominal axis is the root sum square of the tilts (each table sees one).
pub fn misalignment(pickups: &[PickupMeasure]) -> Option<(f64, f64, String)> {
    let low: Vec<&PickupMeasure> = pickups.iter().filter(|p| p.freq_hz <= 0.25).collect();
    let mut dirs: Vec<nalgebra::Vector3<f64>> = Vec::new();
    for p in &low {
        if !dirs.iter().any(|d| (d - p.direction).norm() < 1e-6) {
            dirs.push(p.direction);
        }
    }
    dirs.sort_by_key(direction_name);
    let mut tilts = Vec::new();
    for d in &dirs {
        let (mut sw, mut swx) = (0.0, 0.0);
        for p in low.iter().filter(|p| (p.direction - d).norm() < 1e-6) {
            let w = 1.0 / (p.sigma * p.sigma);
            sw += w;
            swx += w * p.gain.re;
        }
        let m = (swx / sw).clamp(-1.0, 1.0).asin();
        tilts.push((m, (1.0 / sw).sqrt() / m.cos(), direction_name(d)));
    }
    if tilts.is_empty() {
        return None;
    }
    let total = tilts.iter().map(|t| t.0 * t.0).sum::<f64>().sqrt();
    let sigma = if total > 0.0 {
        tilts
            .iter()
            .map(|t| (t.0 * t.1).powi(2))
            .sum::<f64>()
            .sqrt()
            / total
    } else {
        tilts.iter().map(|t| t.1).fold(0.0, f64::max)
    };
    let parts: Vec<String> = tilts
        .iter()
        .map(|t| {
            format!(
                "toward {} {:.4} ± {:.4} deg",
                t.2,
                t.0.to_degrees(),
                t.1.to_degrees()
            )
        })
        .collect();
    let how = if tilts.len() == 1 {
        format!(
            "in-phase pickup of the table's input at ≤ 0.25 Hz: tilt {}",
            parts[0]
        )
    } else {
        format!(
            "in-phase pickups at ≤ 0.25 Hz, root sum square of the tilts {}",
            parts.join(", ")
        )
    };
    Some((total.to_degrees(), sigma.to_degrees(), how))
}

/// "right", "−forward" or the vector.
pub fn direction_name(d: &nalgebra::Vector3<f64>) -> String {
    let names = ["forward", "right", "down"];
    for i in 0..3 {
        if (d[i].abs() - 1.0).abs() < 1e-9 {
            return if d[i] > 0.0 {
                names[i].into()
            } else {
                format!("-{}", names[i])
            };
        }
    }
    format!("[{:.3}, {:.3}, {:.3}] FRD", d[0], d[1], d[2])
}

/// The bias: each record's mean reading less gain × its mean input; the
/// mean over records, with their scatter (at least 3 records) or, fewer,
/// the records' own errors; plus the gain's error times the mean input.
pub fn bias(offsets: &[OffsetMeasure], gain: (f64, f64)) -> Option<(f64, f64, String)> {
    let n = offsets.len();
    if n == 0 {
        return None;
    }
    let vals: Vec<f64> = offsets
        .iter()
        .map(|o| o.reading_mean - gain.0 * o.input_mean)
        .collect();
    let mean = vals.iter().sum::<f64>() / n as f64;
    let xbar = offsets.iter().map(|o| o.input_mean).sum::<f64>() / n as f64;
    let (se, how) = if n >= 3 {
        let var = vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        ((var / n as f64).sqrt(), format!("scatter of {n} records"))
    } else {
        let var: f64 = offsets
            .iter()
            .map(|o| o.reading_mean_sigma.powi(2))
            .sum::<f64>();
        (
            var.sqrt() / n as f64,
            format!("{n} record(s), white error only"),
        )
    };
    Some(((mean), (se * se + (xbar * gain.1).powi(2)).sqrt(), how))
}

/// Segments a static record is cut into for the Allan floor's scatter.
pub const SEGMENTS: usize = 8;
/// The shortest static record: each segment must reach τ = 10 s, where the
/// flicker floor is flat (docs/sensor-file.md).
pub const MIN_STATIC_S: f64 = 800.0;

/// N (white, reading unit·√s) and the flicker floor F (reading unit) with
/// their errors, from static residuals (each with its sample rate), and the
/// whole first record's Allan deviation for the figure.
#[derive(Debug, Clone, PartialEq)]
pub struct AllanResult {
    pub n: (f64, f64),
    pub floor: (f64, f64),
    pub segments: usize,
    /// (τ, σ(τ), error) of the first record.
    pub curve: Vec<(f64, f64, f64)>,
}

pub fn allan_floor(
    records: &[(Vec<f64>, f64)],
    filtered: bool,
    budget: &crate::budget::Budget,
) -> Result<AllanResult, String> {
    let mut n2 = Vec::new();
    let mut f2 = Vec::new();
    let mut curve = Vec::new();
    for (ri, (y, rate)) in records.iter().enumerate() {
        let duration = y.len() as f64 / rate;
        if duration < MIN_STATIC_S {
            return Err(format!(
                "the static record is {duration:.0} s long: the Allan floor needs at least {MIN_STATIC_S:.0} s ({SEGMENTS} segments each reaching τ = 10 s)"
            ));
        }
        if ri == 0 {
            let a = crate::dsp::allan::allan_within(y, 1.0 / rate, budget)
                .map_err(|e| e.to_string())?;
            curve = a
                .tau
                .iter()
                .zip(&a.adev)
                .map(|(&t, &s)| {
                    let m = duration / t;
                    (t, s, s / (2.0 * (m - 1.0)).max(1.0).sqrt())
                })
                .collect();
        }
        let len = y.len() / SEGMENTS;
        for s in 0..SEGMENTS {
            let seg = &y[s * len..(s + 1) * len];
            let a = crate::dsp::allan::allan_within(seg, 1.0 / rate, budget)
                .map_err(|e| e.to_string())?;
            // The data system's 1 Hz filter shapes σ(τ) below 2 s. A logged
            // channel's fit takes τ ≤ 0.1 s, where white noise is all
            // (flicker there is under 0.4 % of it for the shipped IMU), and
            // τ ≥ 10 s, where the flicker floor is flat (docs/sensor-file.md);
            // between, the twin's flicker bank (correlation times from
            // 0.32 s) is still rising to its floor: N comes from the short
            // times, F from the long ones.
            let t_seg = len as f64 / rate;
            let keep = |t: f64| {
                if filtered {
                    t >= 2.0
                } else {
                    t <= 0.1 + 1e-9 || t >= 10.0
                }
            };
            let pts: Vec<(f64, f64)> = a
                .tau
                .iter()
                .zip(&a.adev)
                .filter(|(t, _)| keep(**t))
                .map(|(&t, &s)| (t, s))
                .collect();
            if pts.len() < 3 || !pts.iter().any(|p| p.0 >= 10.0) {
                return Err(format!(
                    "a static segment of {t_seg:.0} s does not reach τ = 10 s, where the flicker floor is read: record at least {MIN_STATIC_S:.0} s at rest"
                ));
            }
            let cols = vec![
                pts.iter().map(|p| 1.0 / p.0).collect::<Vec<_>>(),
                vec![1.0; pts.len()],
            ];
            let y2: Vec<f64> = pts.iter().map(|p| p.1 * p.1).collect();
            // Var(σ̂²) ∝ σ⁴ τ / T: weights 1/(σ² √τ), σ² from the model (the
            // measured σ² would favour the points that came out low).
            let mut model: Vec<f64> = y2.clone();
            let mut fit = None;
            for _ in 0..4 {
                let w: Vec<f64> = pts
                    .iter()
                    .zip(&model)
                    .map(|(p, m)| (t_seg / p.0).sqrt() / m.abs().max(1e-300))
                    .collect();
                let f = weighted_lsq(&cols, &y2, Some(&w))
                    .ok_or("the Allan deviation cannot be fitted")?;
                model = pts.iter().map(|p| f.coef[0] / p.0 + f.coef[1]).collect();
                fit = Some(f);
            }
            let fit = fit.expect("fitted");
            n2.push(fit.coef[0]);
            f2.push(fit.coef[1]);
        }
    }
    let stat = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
        (m, (var / v.len() as f64).sqrt())
    };
    let root = |(m, s): (f64, f64)| {
        if m > 0.0 {
            let r = m.sqrt();
            (r, s / (2.0 * r))
        } else {
            (0.0, s.sqrt())
        }
    };
    Ok(AllanResult {
        n: root(stat(&n2)),
        floor: root(stat(&f2)),
        segments: n2.len(),
        curve,
    })
}
