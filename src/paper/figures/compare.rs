//! Time plots: measured against calculated over the window, and the numbers their captions give (`agreement`, `compare`).

use super::*;

/// Agreement of a measured and a calculated series over the same samples.
#[derive(Debug, Clone, Copy)]
pub struct Agreement {
    /// Half the peak-to-peak of each, over the window.
    pub measured_amplitude: f64,
    pub calculated_amplitude: f64,
    /// rms of measured − calculated.
    pub rms_difference: f64,
    /// Mean of measured − calculated.
    pub mean_difference: f64,
    /// Lag of the measured behind the calculated, s, at the peak of their
    /// cross-correlation (mean removed) within ±2 s, refined by a parabola.
    pub lag_s: f64,
    /// The normalised cross-correlation at that peak (1 = same shape).
    pub correlation: f64,
    /// Least-squares slope of measured on calculated (zero lag): the
    /// amplitude ratio noise does not bias, unlike half the peak-to-peak.
    pub slope: f64,
}

/// Measures [`Agreement`] of `m` against `c`, sampled at 3 Hz.
pub fn agreement(m: &[f64], c: &[f64]) -> Agreement {
    let n = m.len().min(c.len());
    let (m, c) = (&m[..n], &c[..n]);
    let half_pp = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                (l.min(*x), h.max(*x))
            });
        if n == 0 {
            0.0
        } else {
            0.5 * (hi - lo)
        }
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n.max(1) as f64;
    let diff: Vec<f64> = m.iter().zip(c).map(|(a, b)| a - b).collect();
    let rms = (diff.iter().map(|d| d * d).sum::<f64>() / n.max(1) as f64).sqrt();
    let (mm, mc) = (mean(m), mean(c));
    // r(k) = Σ (m[i] − m̄)(c[i − k] − c̄): positive k, measured later.
    let max_lag = (2.0 * SAMPLE_HZ) as i64;
    let r = |k: i64| -> f64 {
        (0..n as i64)
            .filter(|i| (0..n as i64).contains(&(i - k)))
            .map(|i| (m[i as usize] - mm) * (c[(i - k) as usize] - mc))
            .sum()
    };
    let rs: Vec<f64> = (-max_lag - 1..=max_lag + 1).map(r).collect();
    let best = (1..rs.len() - 1)
        .max_by(|a, b| rs[*a].total_cmp(&rs[*b]))
        .unwrap_or(1);
    let (a, b, cc) = (rs[best - 1], rs[best], rs[best + 1]);
    let curvature = a - 2.0 * b + cc;
    let shift = if curvature < 0.0 {
        (0.5 * (a - cc) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    let lag_samples = (best as i64 - max_lag - 1) as f64 + shift;
    let ss = |v: &[f64], mean: f64| v.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
    let norm = (ss(m, mm) * ss(c, mc)).sqrt();
    let correlation = if norm > 0.0 { b / norm } else { 0.0 };
    let scc = ss(c, mc);
    let slope = if scc > 0.0 {
        m.iter()
            .zip(c)
            .map(|(x, y)| (x - mm) * (y - mc))
            .sum::<f64>()
            / scc
    } else {
        f64::NAN
    };
    Agreement {
        measured_amplitude: half_pp(m),
        calculated_amplitude: half_pp(c),
        rms_difference: rms,
        mean_difference: mm - mc,
        lag_s: lag_samples / SAMPLE_HZ,
        correlation,
        slope,
    }
}

/// Significant figures for a caption: three, at least two decimals below 1.
pub(super) fn sig(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() {
        return format!("{v}");
    }
    let decimals = (2 - a.log10().floor() as i64).max(0) as usize;
    format!("{v:.decimals$}")
}

/// Below this normalised cross-correlation a caption gives no lag: the two
/// series do not share a shape to align.
pub(super) const MIN_CORRELATION_FOR_LAG: f64 = 0.5;

pub(super) fn agreement_note(a: &Agreement, unit: &str) -> String {
    let lag = if a.correlation >= MIN_CORRELATION_FOR_LAG {
        format!(
            "the measured lags the calculated by {:.2} s (cross-correlation peak {:.2})",
            a.lag_s, a.correlation
        )
    } else {
        format!(
            "the two do not share a shape (cross-correlation at most {:.2}), so no lag is given",
            a.correlation
        )
    };
    format!(
        "Measured over the window shown: regression slope of measured on calculated {:.3} (half the peak-to-peak, which noise inflates: {}{unit} measured against {}{unit} calculated); measured − calculated has rms {}{unit} and mean {}{unit}; {lag}.",
        a.slope,
        sig(a.measured_amplitude),
        sig(a.calculated_amplitude),
        sig(a.rms_difference),
        sig(a.mean_difference),
    )
}

/// Least-squares line y = a + b x: (a, b, rms of the residual).
pub fn line_fit(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let n = x.len().min(y.len()).max(1) as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let a = my - b * mx;
    let rms = (x
        .iter()
        .zip(y)
        .map(|(u, v)| (v - a - b * u).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    (a, b, rms)
}

/// The trial's conditions, for captions.
pub fn conditions(t: &TrialResult) -> String {
    let d = &t.def;
    let table = match d.table {
        TableKind::Horiz => "horizontal (yawing) table",
        TableKind::Vert => "vertical (pitching) table",
    };
    format!(
        "Simulated trial {}: {} on the {table}, arm {:.4} Hz (armfit ω0 = {:.4} rad/s), table drive {:.3} Hz at {}°, seed {}, analysed by examples/{}.rhai{}.",
        d.key,
        d.sensor,
        d.arm_hz,
        t.omega0_rad_s,
        d.table_hz,
        d.amplitude_deg,
        d.seed,
        d.script,
        if d.table == TableKind::Vert { " with plate = 0" } else { "" }
    )
}

pub(super) fn window_note(t: &TrialResult) -> String {
    let last = t.x.last().copied().unwrap_or(0.0);
    let (a, b) = window(t);
    let beats = match beat_period_s(t) {
        Some(p) => format!(
            " (arm {:.4} Hz measured by armfit, table {:.4} Hz found on the spectrum of frame 2: beat period {:.1} s, {:.1} periods shown)",
            arm_hz_measured(t),
            table_hz_measured(t),
            p,
            (b - a) / p
        ),
        None => format!(
            " (arm {:.4} Hz and table {:.4} Hz coincide: no beat)",
            arm_hz_measured(t),
            table_hz_measured(t)
        ),
    };
    format!("{a:.0}-{b:.0} s of the {last:.0} s record shown{beats}.")
}

/// Measured frame as triangles over the calculated one as a curve.
pub(super) fn compare(
    number: u32,
    t: &TrialResult,
    measured: i64,
    calculated: i64,
    what: &str,
    y_label: &str,
) -> FigureSpec {
    let m = win(t, measured);
    let c = win(t, calculated);
    compare_xy(
        number,
        t,
        (m, &format!("frame {measured}")),
        (c, &format!("frame {calculated}")),
        what,
        y_label,
    )
}

pub(super) type Xy = (Vec<f64>, Vec<f64>);

/// [`compare`] with the measured and calculated series given, each with the
/// name of what it is.
pub(super) fn compare_xy(
    number: u32,
    t: &TrialResult,
    (measured, m_name): (Xy, &str),
    (calculated, c_name): (Xy, &str),
    what: &str,
    y_label: &str,
) -> FigureSpec {
    let unit = y_label
        .rsplit_once('(')
        .and_then(|(_, u)| u.strip_suffix(')'))
        .map(|u| u.replace("deg", "°"))
        .unwrap_or_default();
    // "0.87°" but "0.15 m/s²".
    let unit = if unit.starts_with('°') {
        unit
    } else {
        format!(" {unit}")
    };
    let a = agreement(&measured.1, &calculated.1);
    let figure = Figure::new(format!("Figure {number}"))
        .y_label(y_label)
        .with_series(Series::line(format!("calculated ({c_name})"), calculated.0, calculated.1))
        .with_series(Series::triangles(format!("measured ({m_name})"), measured.0, measured.1))
        .caption(format!(
            "{what}: measured (triangles, {m_name}) and calculated from the encoders (curve, {c_name}). {} {} {}",
            agreement_note(&a, &unit),
            conditions(t),
            window_note(t)
        ));
    FigureSpec {
        number,
        trials: vec![t.def.key],
        figure,
    }
}
