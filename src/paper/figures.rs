//! The figures of the memo, from the frames of the simulated trials.

use super::TrialResult;
use crate::dsp::oscillator::Oscillator;
use crate::dsp::sine_fit::fit_sine;
use crate::dsp::spectrum::{welch_spectrum, Spectrum, Window};
use crate::plot::{DelayBar, Figure, Note, RefLine, Rgb, Series};
use crate::rig::TableKind;
use crate::script::G;
use std::collections::BTreeMap;

/// Where every time plot starts, seconds: past the Butterworth's start-up.
pub const WINDOW_START_S: f64 = 60.0;
/// The shortest time window shown, seconds: the memo's time plots span about 100 s.
pub const WINDOW_MIN_S: f64 = 100.0;
/// Where the trial beats (arm and table at different frequencies), a time
/// plot shows at least this many beat periods 1/|ν − ω|.
pub const MIN_BEAT_PERIODS: f64 = 1.5;
/// The Watson scale the memo's Figs. 19 and 21 use, °/s/V (the maker's is 3).
pub const WATSON_MEMO_SCALE_DEG_S_PER_V: f64 = 3.18;
/// The Watson scale the example script reads frame 51 with, °/s/V.
pub const WATSON_MAKER_SCALE_DEG_S_PER_V: f64 = 3.0;

/// One figure to draw.
#[derive(Debug, Clone)]
pub struct FigureSpec {
    pub number: u32,
    /// Trial keys it shows.
    pub trials: Vec<&'static str>,
    pub figure: Figure,
}

impl FigureSpec {
    /// The figure as it goes into the report: without the in-image
    /// "Figure N" title and caption, which the report carries as text.
    pub fn for_report(&self) -> Figure {
        let mut f = self.figure.clone();
        f.title.clear();
        f.caption.clear();
        f
    }

    /// The figure with a residual panel under it: measured (the first
    /// triangles series) less calculated (the first solid curve on the same
    /// instants), its rms and largest magnitude in the legend. `None` for a
    /// figure with no such pair (spectra) or already in panels.
    pub fn with_residual_panel(&self) -> Option<FigureSpec> {
        use crate::plot::Style;
        let fig = &self.figure;
        if fig.panel_count() > 1 {
            return None;
        }
        let measured = fig.series.iter().find(|s| s.style == Style::Triangles)?;
        let calculated = fig
            .series
            .iter()
            .find(|s| s.style == Style::Line && s.x == measured.x)?;
        let residual: Vec<f64> = measured
            .y
            .iter()
            .zip(&calculated.y)
            .map(|(m, c)| m - c)
            .collect();
        let rms = (residual.iter().map(|r| r * r).sum::<f64>() / residual.len() as f64).sqrt();
        let max = residual.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        let mut spec = self.clone();
        let f = &mut spec.figure;
        let unit = f.y_left.label.clone();
        f.select_panel(1);
        f.set_y_label(format!("Residual, {unit}"));
        f.push_series(
            Series::line(
                format!("measured − calculated (rms {}, max {})", sig(rms), sig(max)),
                measured.x.clone(),
                residual,
            )
            .with_color(crate::plot::cycle_colour(1)),
        );
        f.push_ref_line(RefLine::new(0.0));
        f.caption.push_str(&format!(
            " Lower panel: measured − calculated, rms {}, largest {}.",
            sig(rms),
            sig(max)
        ));
        Some(spec)
    }
}

const GREY: Rgb = Rgb(110, 110, 110);
const SAMPLE_HZ: f64 = crate::memo::SAMPLE_HZ;

/// A trial by key, or an error naming it.
pub(super) fn get<'a>(
    trials: &'a BTreeMap<&'static str, TrialResult>,
    key: &str,
) -> Result<&'a TrialResult, String> {
    trials
        .get(key)
        .ok_or_else(|| format!("trial {key} is missing"))
}

/// The arm frequency armfit measured, Hz (ω0 / 2π).
pub fn arm_hz_measured(t: &TrialResult) -> f64 {
    t.omega0_rad_s / (2.0 * std::f64::consts::PI)
}

/// The table drive frequency found on the spectrum of the table angle
/// (frame 2), Hz, or the trial's setting if the spectrum cannot be taken.
pub fn table_hz_measured(t: &TrialResult) -> f64 {
    spectrum_of(t, 2)
        .ok()
        .and_then(|s| s.peaks(0.0, 1, 1).first().map(|p| p.frequency_hz))
        .unwrap_or(t.def.table_hz)
}

/// The beat period 1/|ν − ω| of the measured arm and table frequencies, s,
/// or None when they coincide within a frequency bin of the record.
pub fn beat_period_s(t: &TrialResult) -> Option<f64> {
    let record_s = t.x.len() as f64 / SAMPLE_HZ;
    let d = (table_hz_measured(t) - arm_hz_measured(t)).abs();
    (d * record_s > 1.0).then(|| 1.0 / d)
}

/// The time window of the trial's plots, seconds: from `WINDOW_START_S`,
/// `WINDOW_MIN_S` long or `MIN_BEAT_PERIODS` beat periods if longer, within the record.
pub fn window(t: &TrialResult) -> (f64, f64) {
    let beats = beat_period_s(t).map_or(0.0, |p| MIN_BEAT_PERIODS * p);
    let last = t.x.last().copied().unwrap_or(0.0);
    let end = (WINDOW_START_S + WINDOW_MIN_S.max(beats)).min(last);
    (WINDOW_START_S.min(end), end)
}

/// The window of a frame: (x, y) with x in [`window`].
fn win(t: &TrialResult, n: i64) -> (Vec<f64>, Vec<f64>) {
    let (a, b) = window(t);
    let y = t.frame(n);
    t.x.iter()
        .zip(y)
        .filter(|(x, _)| (a..=b).contains(*x))
        .map(|(x, y)| (*x, *y))
        .unzip()
}

fn win_map(t: &TrialResult, n: i64, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let (x, y) = win(t, n);
    (x, y.into_iter().map(f).collect())
}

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
    Agreement {
        measured_amplitude: half_pp(m),
        calculated_amplitude: half_pp(c),
        rms_difference: rms,
        mean_difference: mm - mc,
        lag_s: lag_samples / SAMPLE_HZ,
        correlation,
    }
}

/// Significant figures for a caption: three, at least two decimals below 1.
fn sig(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() {
        return format!("{v}");
    }
    let decimals = (2 - a.log10().floor() as i64).max(0) as usize;
    format!("{v:.decimals$}")
}

/// Below this normalised cross-correlation a caption gives no lag: the two
/// series do not share a shape to align.
const MIN_CORRELATION_FOR_LAG: f64 = 0.5;

fn agreement_note(a: &Agreement, unit: &str) -> String {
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
        "Measured over the window shown: amplitude (half peak-to-peak) {}{unit} measured against {}{unit} calculated; measured − calculated has rms {}{unit} and mean {}{unit}; {lag}.",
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

fn window_note(t: &TrialResult) -> String {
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
fn compare(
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

type Xy = (Vec<f64>, Vec<f64>);

/// [`compare`] with the measured and calculated series given, each with the
/// name of what it is.
fn compare_xy(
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

/// Welch segment length for the figures' spectra, samples: 1024 of the
/// 2048-sample record (341 s, resolution 0.0029 Hz, fine enough to part ν−ω
/// = 0.0154 Hz from DC), half overlapping: three segments averaged.
pub const WELCH_SEGMENT: usize = 1024;
pub const WELCH_OVERLAP: usize = 512;

/// The figures' PSD of a frame: Welch-averaged Hann segments.
pub fn spectrum_of(t: &TrialResult, n: i64) -> Result<Spectrum, String> {
    welch_spectrum(
        t.frame(n),
        1.0 / SAMPLE_HZ,
        Window::Hann,
        WELCH_SEGMENT,
        WELCH_OVERLAP,
    )
    .map_err(|e| format!("spectrum of frame {n} of {}: {e}", t.def.key))
}

/// PSD bins up to `max_hz`, with positive values only (log axis).
fn psd_series(s: &Spectrum, max_hz: f64) -> (Vec<f64>, Vec<f64>) {
    s.frequency_hz
        .iter()
        .zip(&s.psd)
        .filter(|(f, p)| **f <= max_hz && **f > 0.0 && **p > 0.0)
        .map(|(f, p)| (*f, *p))
        .unzip()
}

/// The combinations of arm (ω) and table (ν) frequency a peak is named by,
/// as (name, arm multiple, table multiple).
const COMBINATIONS: [(&str, f64, f64); 10] = [
    ("ω", 1.0, 0.0),
    ("ν", 0.0, 1.0),
    ("ν−ω", -1.0, 1.0),
    ("ω−ν", 1.0, -1.0),
    ("ν+ω", 1.0, 1.0),
    ("2ω", 2.0, 0.0),
    ("2ν", 0.0, 2.0),
    ("2ω−ν", 2.0, -1.0),
    ("2ω+ν", 2.0, 1.0),
    ("2ν−ω", -1.0, 2.0),
];

/// The combination of `arm_hz` and `table_hz` nearest `f_hz`, if within
/// `tolerance_hz`.
pub fn name_peak(f_hz: f64, arm_hz: f64, table_hz: f64, tolerance_hz: f64) -> Option<&'static str> {
    COMBINATIONS
        .iter()
        .map(|(name, a, b)| (*name, (a * arm_hz + b * table_hz - f_hz).abs()))
        .filter(|(_, d)| *d <= tolerance_hz)
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .map(|(name, _)| name)
}

/// Peaks found on a spectrum (within 3 decades of the largest, up to six,
/// at least 4 bins apart), each named by the combination of the measured
/// arm and table frequencies it falls on within two bins.
pub fn named_peaks(s: &Spectrum, t: &TrialResult) -> Vec<(f64, f64, Option<&'static str>)> {
    let (arm, table) = (arm_hz_measured(t), table_hz_measured(t));
    let tol = 2.0 * s.resolution_hz();
    s.peaks(1e-3, 6, 4)
        .into_iter()
        .filter(|p| p.frequency_hz <= 1.0)
        .map(|p| {
            (
                p.frequency_hz,
                p.psd,
                name_peak(p.frequency_hz, arm, table, tol),
            )
        })
        .collect()
}

/// Puts each named peak's name above it on the figure (the PSD multiplied
/// by `scale(f)`, as drawn).
fn label_peaks(fig: &mut Figure, peaks: &[(f64, f64, Option<&str>)], scale: impl Fn(f64) -> f64) {
    for (f, psd, name) in peaks {
        if let Some(name) = name {
            fig.push_note(Note::new(*f, psd * scale(*f), *name));
        }
    }
}

fn peaks_note(peaks: &[(f64, f64, Option<&str>)]) -> String {
    let mut sorted = peaks.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    sorted
        .iter()
        .map(|(f, _, name)| match name {
            Some(n) => format!("{f:.4} Hz ({n})"),
            None => format!("{f:.4} Hz (unnamed)"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn bound_of(t: &TrialResult) -> f64 {
    t.frame(6).iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Eq. 12/13 oscillator of the simulated Schaevitz inclinometer.
pub fn schaevitz_oscillator() -> Oscillator {
    Oscillator {
        natural_rad_s: 2.0 * std::f64::consts::PI * crate::memo::sensors::SCHAEVITZ_INCLINOMETER_HZ,
        decay_per_s: crate::memo::sensors::SCHAEVITZ_INCLINOMETER_DECAY_PER_S,
    }
}

/// One row of the Schaevitz gain/delay table.
#[derive(Debug, Clone)]
pub struct SchaevitzRow {
    pub key: &'static str,
    pub f_hz: f64,
    pub eq12_gain: f64,
    pub eq13_delay_s: f64,
    pub measured_gain: f64,
    pub measured_delay_s: f64,
    pub regress_slope: Option<f64>,
    /// The memo's calculated gain and delay (its Eqs. 12/13 table).
    pub memo_gain: f64,
    pub memo_delay_s: f64,
    /// The gain the memo observed on its figures.
    pub memo_observed_gain: f64,
}

/// The Schaevitz trials and the memo's calculated gain and delay and its
/// observed gain for each (MAGIC-NOTES §4).
const SCHAEVITZ_MEMO: [(&str, f64, f64, f64); 3] = [
    ("schinc_011", 0.93, 0.72, 0.94),
    ("schinc_021", 0.79, 0.67, 0.87),
    ("schinc_031", 0.66, 0.61, 0.79),
];

/// Gain and delay of 51 against 40 at the table frequency of one Schaevitz
/// trial, by sine fits.
pub fn schaevitz_row(
    trials: &BTreeMap<&'static str, TrialResult>,
    key: &str,
) -> Result<SchaevitzRow, String> {
    let &(key, memo_gain, memo_delay_s, memo_observed_gain) = SCHAEVITZ_MEMO
        .iter()
        .find(|(k, _, _, _)| *k == key)
        .ok_or_else(|| format!("{key} is not a Schaevitz inclinometer trial"))?;
    let osc = schaevitz_oscillator();
    let t = get(trials, key)?;
    let f = t.def.table_hz;
    let start = t.x.first().copied().unwrap_or(0.0);
    let fit = |n: i64| {
        fit_sine(t.require(n)?, SAMPLE_HZ, start, f)
            .map_err(|e| format!("sine fit of frame {n} of {key}: {e}"))
    };
    let m = fit(51)?;
    let e = fit(40)?;
    let w = 2.0 * std::f64::consts::PI * f;
    let mut dphi = e.phase_rad - m.phase_rad;
    while dphi > std::f64::consts::PI {
        dphi -= 2.0 * std::f64::consts::PI;
    }
    while dphi <= -std::f64::consts::PI {
        dphi += 2.0 * std::f64::consts::PI;
    }
    let regress_slope = t
        .summary
        .iter()
        .find(|(k, _)| k == "gain_vs_expected")
        .map(|(_, v)| *v);
    Ok(SchaevitzRow {
        key,
        f_hz: f,
        eq12_gain: osc.gain(f),
        eq13_delay_s: osc.delay_s(f),
        measured_gain: m.amplitude / e.amplitude,
        measured_delay_s: dphi / w,
        regress_slope,
        memo_gain,
        memo_delay_s,
        memo_observed_gain,
    })
}

/// Gain and delay of 51 against 40 at the table frequency, by sine fits,
/// for the three Schaevitz trials (0.11, 0.21, 0.31 Hz).
pub fn schaevitz_rows(
    trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<Vec<SchaevitzRow>, String> {
    SCHAEVITZ_MEMO
        .iter()
        .map(|(key, _, _, _)| schaevitz_row(trials, key))
        .collect()
}

fn inclinometer(number: u32, t: &TrialResult, name: &str, bar: Option<(f64, f64)>) -> FigureSpec {
    let bound = bound_of(t);
    let mut spec = compare(
        number,
        t,
        51,
        40,
        &format!("{name} reading against the expected reading of Eq. 14 (true pitch plus the acceleration term)"),
        "Angle (°)",
    );
    let fig = &mut spec.figure;
    fig.push_ref_line(RefLine::labelled(
        bound,
        format!("true pitch amplitude ±{bound:.1}°"),
    ));
    fig.push_ref_line(RefLine::new(-bound));
    let mut extra = format!(
        " Dashed lines: ± the true pitch amplitude ({bound:.2}°), which the reading exceeds under the arm's accelerations."
    );
    if let Some((ours, memo)) = bar {
        let top = t
            .frame(51)
            .iter()
            .chain(t.frame(40))
            .fold(bound, |m, v| m.max(*v));
        fig.push_bar(DelayBar::new(
            window(t).0 + 2.0,
            ours,
            top * 1.06,
            format!("Eq. 13 delay {ours:.2} s (memo {memo:.2} s)"),
        ));
        extra.push_str(&format!(
            " The bar is the delay Eqs. 12 and 13 predict for the simulated sensor ({:.2} Hz, decay {} 1/s) at {:.3} Hz: {ours:.2} s (memo: {memo:.2} s).",
            schaevitz_oscillator().natural_rad_s / (2.0 * std::f64::consts::PI),
            schaevitz_oscillator().decay_per_s,
            t.def.table_hz
        ));
    }
    fig.caption.push_str(&extra);
    spec
}

/// How a figure is built: its number, the trial it shows (`t`), and all
/// the trials (for the figures that also need another's numbers).
pub type BuildFigure =
    fn(u32, &TrialResult, &BTreeMap<&'static str, TrialResult>) -> Result<FigureSpec, String>;

/// One of the memo's data figures: adding a figure is one row of [`FIGURES`]
/// and, unless an existing builder fits, its builder below.
pub struct FigureDef {
    pub number: u32,
    /// Trial keys it is drawn from (the first is the one it shows).
    pub trials: &'static [&'static str],
    pub build: BuildFigure,
}

/// Every figure `magic paper` draws, in order (6 and 18 are a photograph
/// and a diagram).
pub const FIGURES: [FigureDef; 24] = [
    FigureDef {
        number: 5,
        trials: &["gyro_h"],
        build: figure_05,
    },
    FigureDef {
        number: 7,
        trials: &["gyro_h"],
        build: |number, t, _| {
            Ok(compare(
                number,
                t,
                56,
                30,
                "Vertical specific force, gyro-stabilised package on the yawing table",
                "Vertical specific force (m/s²)",
            ))
        },
    },
    FigureDef {
        number: 8,
        trials: &["gyro_h"],
        build: |number, t, _| {
            Ok(compare(
                number,
                t,
                53,
                27,
                "Fore-aft acceleration, gyro package, yawing table",
                "Fore-aft acceleration (m/s²)",
            ))
        },
    },
    FigureDef {
        number: 9,
        trials: &["gyro_h"],
        build: |number, t, _| {
            Ok(compare(
                number,
                t,
                54,
                26,
                "Lateral acceleration, gyro package, yawing table",
                "Lateral acceleration (m/s²)",
            ))
        },
    },
    FigureDef {
        number: 10,
        trials: &["gyro_h"],
        build: figure_10,
    },
    FigureDef {
        number: 11,
        trials: &["gyro_h"],
        build: |number, t, _| {
            Ok(compare(
                number,
                t,
                51,
                28,
                "Pitch, gyro package, yawing table",
                "Pitch (°)",
            ))
        },
    },
    FigureDef {
        number: 12,
        trials: &["gyro_h"],
        build: |number, t, _| {
            Ok(compare(
                number,
                t,
                52,
                29,
                "Roll, gyro package, yawing table",
                "Roll (°)",
            ))
        },
    },
    FigureDef {
        number: 13,
        trials: &["gyro_v"],
        build: |number, t, _| {
            Ok(compare(
                number,
                t,
                56,
                30,
                "Vertical specific force, gyro package on the pitching table",
                "Vertical specific force (m/s²)",
            ))
        },
    },
    FigureDef {
        number: 14,
        trials: &["gyro_v"],
        build: |number, t, _| {
            Ok(compare(
                number,
                t,
                53,
                34,
                "Fore-aft acceleration, gyro package, pitching table",
                "Fore-aft acceleration (m/s²)",
            ))
        },
    },
    FigureDef {
        number: 15,
        trials: &["gyro_v"],
        build: |number, t, _| {
            Ok(compare(
                number,
                t,
                51,
                6,
                "Pitch, gyro package, pitching table (calculated: φ + γ)",
                "Pitch (°)",
            ))
        },
    },
    FigureDef {
        number: 16,
        trials: &["gyro_v"],
        build: figure_16,
    },
    FigureDef {
        number: 17,
        trials: &["gyro_v"],
        build: figure_17,
    },
    FigureDef {
        number: 19,
        trials: &["watson_h"],
        build: figure_19_21,
    },
    FigureDef {
        number: 20,
        trials: &["watson_h"],
        build: figure_20,
    },
    FigureDef {
        number: 21,
        trials: &["watson_v"],
        build: figure_19_21,
    },
    FigureDef {
        number: 22,
        trials: &["humino_012"],
        build: |number, t, _| Ok(inclinometer(number, t, "Humphrey inclinometer", None)),
    },
    FigureDef {
        number: 23,
        trials: &["humino_030"],
        build: |number, t, _| Ok(inclinometer(number, t, "Humphrey inclinometer", None)),
    },
    FigureDef {
        number: 24,
        trials: &["schinc_011"],
        build: figure_24_25_26,
    },
    FigureDef {
        number: 25,
        trials: &["schinc_021"],
        build: figure_24_25_26,
    },
    FigureDef {
        number: 26,
        trials: &["schinc_031"],
        build: figure_24_25_26,
    },
    FigureDef {
        number: 27,
        trials: &["schacc_h_031"],
        build: SCHAEVITZ_ACCELEROMETER_YAWING,
    },
    FigureDef {
        number: 28,
        trials: &["schacc_h_020"],
        build: SCHAEVITZ_ACCELEROMETER_YAWING,
    },
    FigureDef {
        number: 29,
        trials: &["schacc_v_032"],
        build: figure_29_30,
    },
    FigureDef {
        number: 30,
        trials: &["schacc_v_020"],
        build: figure_29_30,
    },
];

/// Figures 27 and 28: the Schaevitz accelerometer on the yawing table,
/// strapdown fore-aft acceleration; measured frame 51 over calculated frame 32.
const SCHAEVITZ_ACCELEROMETER_YAWING: BuildFigure = |number, t, _| {
    Ok(compare(
        number,
        t,
        51,
        32,
        "Schaevitz accelerometer, strapdown fore-aft acceleration on the yawing table",
        "Fore-aft acceleration (m/s²)",
    ))
};

/// The trials each figure is drawn from (what [`build_figure`] needs).
pub fn figure_trials(number: u32) -> Result<&'static [&'static str], String> {
    figure_def(number).map(|d| d.trials)
}

fn figure_def(number: u32) -> Result<&'static FigureDef, String> {
    FIGURES.iter().find(|d| d.number == number).ok_or_else(|| {
        format!("Figure {number} is not one of the memo's data plots (5, 7-17, 19-30)")
    })
}

/// Builds every figure's data, in figure order.
pub fn build_all(trials: &BTreeMap<&'static str, TrialResult>) -> Result<Vec<FigureSpec>, String> {
    FIGURES
        .iter()
        .map(|d| build_figure(d.number, trials))
        .collect()
}

/// Builds one figure's data from the trials of [`figure_trials`].
pub fn build_figure(
    number: u32,
    trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    let def = figure_def(number)?;
    let t = get(trials, def.trials[0])?;
    (def.build)(number, t, trials)
}

/// Figure 5: spectrum of the table-angle channel.
fn figure_05(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let s = spectrum_of(t, 2)?;
        let peaks = named_peaks(&s, t);
        let (f, p) = psd_series(&s, 1.0);
        let mut spec = FigureSpec {
            number,
            trials: vec![t.def.key],
            figure: Figure::new("Figure 5")
                .x_label("Frequency (Hz)")
                .y_label("PSD (°²/Hz)")
                .log_y()
                .with_series(Series::line("table angle φ (frame 2)", f, p))
                .caption(format!(
                    "Power spectrum of the table-angle channel, frame 2, over the whole record (one-sided; Welch average of three half-overlapping 1024-sample Hann segments). Peaks found within three decades of the largest: {}; the table drive was set to {:.4} Hz. {}",
                    peaks_note(&peaks),
                    t.def.table_hz,
                    conditions(t)
                )),
        };
        label_peaks(&mut spec.figure, &peaks, |_| 1.0);
        spec
    })
}

/// Figure 10: spectrum of lateral acceleration.
fn figure_10(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let sm = spectrum_of(t, 54)?;
        let peaks = named_peaks(&sm, t);
        let sc = spectrum_of(t, 26)?;
        let (fm, pm) = psd_series(&sm, 1.0);
        let (fc, pc) = psd_series(&sc, 1.0);
        let mut spec = FigureSpec {
            number,
            trials: vec![t.def.key],
            figure: Figure::new("Figure 10")
                .x_label("Frequency (Hz)")
                .y_label("PSD ((m/s²)²/Hz)")
                .log_y()
                // Calculated first, so the measured is drawn over it.
                .with_series(Series::dashed("calculated lateral (frame 26)", fc, pc).with_color(GREY))
                .with_series(Series::line("measured lateral (frame 54)", fm, pm))
                .caption(format!(
                    "Power spectra (Welch, three half-overlapping 1024-sample Hann segments) of lateral acceleration, gyro package on the yawing table, measured (solid, frame 54, drawn over) and calculated (dashed, frame 26). Peaks found on the measured spectrum within three decades of the largest, named by the arm frequency ω = {:.4} Hz (armfit) and the table frequency ν = {:.4} Hz (spectrum of frame 2): {}. The memo: \"almost entirely the sum and difference frequencies, plus contributions from the primary frequencies due to the lesser terms\". {}",
                    arm_hz_measured(t),
                    table_hz_measured(t),
                    peaks_note(&peaks),
                    conditions(t)
                )),
        };
        label_peaks(&mut spec.figure, &peaks, |_| 1.0);
        spec
    })
}

/// Figure 16: roll of the gyro package on the pitching table against β/cos(φ+γ).
fn figure_16(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let mut spec = compare(
            number,
            t,
            52,
            47,
            "Roll, gyro package, pitching table (calculated: the incidental roll β through the pitch, β / cos(φ + γ), frame 47 = 17 / 7)",
            "Roll (°)",
        );
        let residual: Vec<f64> = t
            .require(52)?
            .iter()
            .zip(t.require(47)?)
            .map(|(m, c)| m - c)
            .collect();
        let (_, slope, rest) = line_fit(t.require(2)?, &residual);
        let (_, _, all) = line_fit(&vec![0.0; residual.len()], &residual);
        spec.figure.caption.push_str(&format!(
            " Over the whole record measured − calculated has standard deviation {all:.3}°; regressed on the table pitch φ (frame 2) it follows {slope:.4}·φ, a {:.2} % pitch-to-roll coupling (twin built with {:.0} %, the memo's supposition, Fig. 17), and what is left has rms {rest:.3}°.",
            slope.abs() * 100.0,
            crate::memo::sensors::GYRO_PITCH_TO_ROLL * 100.0
        ));
        spec
    })
}

/// Figure 17: lateral acceleration on the pitching table, with the 1 % pitch coupling.
fn figure_17(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let mut f17 = compare(
            number,
            t,
            54,
            35,
            "Lateral acceleration, gyro package, pitching table",
            "Lateral acceleration (m/s²)",
        );
        let (x46, y46) = win(t, 46);
        f17.figure
            .push_series(Series::dashed("φ/585 (frame 46)", x46, y46).with_color(GREY));
        let (_, lateral_slope, lateral_rest) = line_fit(t.require(46)?, t.require(54)?);
        let coupling = crate::memo::sensors::GYRO_PITCH_TO_ROLL;
        let divisor = 1.0 / (G * coupling * std::f64::consts::PI / 180.0);
        f17.figure.caption.push_str(&format!(" Dashed: φ/585 (frame 46), the memo's pitch-coupling overlay, in m/s² with the table pitch φ in degrees: {:.0} % of pitch appearing as roll tilts g into lateral by g·{coupling}·φ·π/180 = φ/{divisor:.0} m/s² (g is inside the 585). Regressed on φ/585 over the whole record, the measured lateral (frame 54) has slope {lateral_slope:.3} (the lateral follows φ/{:.0}) and a residual rms of {lateral_rest:.4} m/s².", coupling * 100.0, 585.0 / lateral_slope));
        f17
    })
}

/// Figures 19 and 21: the Watson rate sensor, rate above and the
/// accelerations below (stacked panels).
fn figure_19_21(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let (accel, accel_name) = if number == 19 {
            (27i64, "fore-aft (27)")
        } else {
            (34, "fore-aft (34)")
        };
        let factor = WATSON_MEMO_SCALE_DEG_S_PER_V / WATSON_MAKER_SCALE_DEG_S_PER_V;
        let measured = win_map(t, 51, |v| v * factor);
        let mut spec = compare_xy(
            number,
            t,
            (
                measured,
                &format!("frame 51 × {WATSON_MEMO_SCALE_DEG_S_PER_V}/{WATSON_MAKER_SCALE_DEG_S_PER_V}"),
            ),
            (win(t, 9), "frame 9"),
            &format!(
                "Watson angular rate at the memo's {WATSON_MEMO_SCALE_DEG_S_PER_V} °/s/V (the example script reads it at the maker's {WATSON_MAKER_SCALE_DEG_S_PER_V} °/s/V; its regression on this trial finds {}) against the rate from the table encoder",
                t.summary
                    .iter()
                    .find(|(k, _)| k == "scale_deg_s_per_v")
                    .map_or("no scale".to_string(), |(_, v)| format!("{v:.3} °/s/V, twin built with {}", crate::memo::sensors::WATSON_TRUE_DEG_S_PER_V))
            ),
            "Rate (°/s)",
        );
        let (xv, yv) = win_map(t, 30, |v| v - G);
        let (xa, ya) = win(t, accel);
        // The accelerations in a panel of their own under the rate,
        // sharing its time axis (the memo's double axis is hard to read).
        let fig = &mut spec.figure;
        fig.select_panel(1);
        fig.set_y_label("Acceleration (m/s²)".into());
        fig.push_series(Series::dashed("vertical − g (30 − g)", xv, yv).with_color(GREY));
        fig.push_series(Series::dashed(accel_name, xa, ya));
        fig.caption.push_str(&format!(
            " Lower panel, dashed: the accelerations the sensor sees, vertical specific force less g (frame 30 − g) and fore-aft (frame {accel}); the rate does not follow them."
        ));
        spec
    })
}

/// Figure 20: spectrum of the Watson rate, ×1000 below 0.132 Hz (the memo's boundary).
fn figure_20(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        // Peaks are found on the rate spectrum as measured (unmagnified).
        let rate = spectrum_of(t, 51)?;
        let rate_peaks = named_peaks(&rate, t);
        let sr = rate
            .scaled_below(0.132, 1000.0)
            .map_err(|e| format!("Figure 20: {e}"))?;
        let sa = spectrum_of(t, 27)?;
        let (fr, pr) = psd_series(&sr, 1.0);
        let (fa, pa) = psd_series(&sa, 1.0);
        // The ×1000 boundary, from the rate spectrum's top to 12 decades
        // under it, past the foot of the log axis (clipping trims it).
        let top = pr.iter().fold(0.0f64, |m, v| m.max(*v));
        let boundary = Series::dashed(
            "0.132 Hz: rate ×1000 below",
            vec![0.132, 0.132],
            vec![top, top * 1e-12],
        )
        .with_color(GREY);
        let mut spec = FigureSpec {
            number,
            trials: vec![t.def.key],
            figure: Figure::new("Figure 20")
                .x_label("Frequency (Hz)")
                .y_label("Rate PSD ((°/s)²/Hz)")
                .y_right_label("Acceleration PSD ((m/s²)²/Hz)")
                .log_y()
                .log_y_right()
                .with_series(boundary)
                .with_series(Series::line("measured rate (51), ×1000 below 0.132 Hz", fr, pr))
                .with_series(Series::dashed("fore-aft acceleration (27)", fa, pa).on_right())
                .caption(format!(
                    "Power spectra (Welch, three half-overlapping 1024-sample Hann segments) of the Watson rate (solid, left scale, multiplied by 1000 below 0.132 Hz as in the memo, the boundary a grey dashed vertical line, so that any response at the arm frequency ω = {:.4} Hz would show) and of the fore-aft acceleration (dashed, right scale). Peaks found on the rate spectrum (unmagnified, within three decades of the largest): {}; on the acceleration spectrum: {}. Compare the rate's level near ω (magnified 1000 times) with the acceleration's peak there: the acceleration rejection. {}",
                    arm_hz_measured(t),
                    peaks_note(&rate_peaks),
                    peaks_note(&named_peaks(&sa, t)),
                    conditions(t)
                )),
        };
        // Named where drawn: the rate is magnified below the boundary.
        let magnified = |f: f64| if f < 0.132 { 1000.0 } else { 1.0 };
        label_peaks(&mut spec.figure, &rate_peaks, magnified);
        spec
    })
}

/// Figures 24-26: the Schaevitz inclinometer, with its Eq. 13 delay bar.
fn figure_24_25_26(
    number: u32,
    t: &TrialResult,
    trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let row = schaevitz_row(trials, t.def.key)?;
        inclinometer(
            number,
            t,
            "Schaevitz inclinometer",
            Some((row.eq13_delay_s, row.memo_delay_s)),
        )
    })
}

/// Figures 29 and 30: the Schaevitz accelerometer on the pitching table, with
/// the true fore-aft acceleration dashed.
fn figure_29_30(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let mut spec = compare(number, t, 51, 36, "Schaevitz accelerometer, strapdown fore-aft acceleration on the pitching table (Eq. 15, dominated by g·φ)", "Fore-aft acceleration (m/s²)");
        let (x, y) = win(t, 34);
        let peak = t.frame(34).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let omega = 2.0 * std::f64::consts::PI * t.def.arm_hz;
        let centripetal = crate::memo::ARM_RADIUS_M * omega * omega;
        let memo = if number == 29 { 0.7 } else { 0.4 };
        spec.figure
            .push_series(Series::dashed("true fore-aft (frame 34)", x, y).with_color(GREY));
        spec.figure.caption.push_str(&format!(
            " Dashed: the true (level-frame) fore-aft acceleration, frame 34, peak {peak:.2} m/s². The memo gives {memo} m/s² for this figure, but at the arm frequency it states ({:.3} Hz) the fore-aft amplitude is R ω0² = {centripetal:.2} m/s², so the memo's amplitude and its stated trial conditions disagree; we keep the stated conditions.",
            t.def.arm_hz
        ));
        spec
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agreement_finds_a_known_lag_and_amplitudes() {
        // A 0.16 Hz sine and the same delayed by 0.5 s (1.5 samples), scaled 0.9.
        let w = 2.0 * std::f64::consts::PI * 0.16;
        let t: Vec<f64> = (0..300).map(|i| i as f64 / SAMPLE_HZ).collect();
        let c: Vec<f64> = t.iter().map(|t| 2.0 * (w * t).sin()).collect();
        let m: Vec<f64> = t.iter().map(|t| 1.8 * (w * (t - 0.5)).sin()).collect();
        let a = agreement(&m, &c);
        assert!((a.lag_s - 0.5).abs() < 0.02, "{a:?}");
        assert!((a.measured_amplitude - 1.8).abs() < 0.01, "{a:?}");
        assert!((a.calculated_amplitude - 2.0).abs() < 0.01, "{a:?}");
        assert!(a.correlation > 0.95, "{a:?}");
    }

    #[test]
    fn peaks_are_named_by_the_nearest_combination() {
        // Fig. 10's trial: ω = 0.1178, ν = 0.1332 Hz.
        let (w, v) = (0.1178, 0.1332);
        assert_eq!(name_peak(0.0154, w, v, 0.003), Some("ν−ω"));
        assert_eq!(name_peak(0.2510, w, v, 0.003), Some("ν+ω"));
        assert_eq!(name_peak(2.0 * w - v, w, v, 0.003), Some("2ω−ν"));
        assert_eq!(name_peak(0.6, w, v, 0.003), None);
    }

    #[test]
    fn the_report_figure_has_no_title_or_caption() {
        let spec = FigureSpec {
            number: 7,
            trials: vec![],
            figure: Figure::new("Figure 7").caption("a caption"),
        };
        let f = spec.for_report();
        assert!(f.title.is_empty() && f.caption.is_empty());
        assert_eq!(spec.figure.caption, "a caption");
    }

    #[test]
    fn line_fit_recovers_a_line() {
        let x: Vec<f64> = (0..50).map(|i| i as f64 * 0.3).collect();
        let y: Vec<f64> = x.iter().map(|x| 1.5 - 0.0105 * x).collect();
        let (a, b, rms) = line_fit(&x, &y);
        assert!((a - 1.5).abs() < 1e-12 && (b + 0.0105).abs() < 1e-12 && rms < 1e-12);
    }
}
