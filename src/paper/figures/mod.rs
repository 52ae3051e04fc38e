//! The figures of the memo, from the frames of the simulated trials.

use super::TrialResult;
use crate::dsp::oscillator::Oscillator;
use crate::dsp::sine_fit::fit_sine;
use crate::dsp::spectrum::{welch_spectrum, Spectrum, Window};
use crate::plot::{DelayBar, Figure, Note, RefLine, Rgb, Series};
use crate::rig::TableKind;
use crate::script::G;
use std::collections::BTreeMap;

mod compare;
use compare::*;
pub use compare::{agreement, conditions, line_fit, Agreement};
mod spectra;
use spectra::*;
pub use spectra::{name_peak, named_peaks, spectrum_of, WELCH_OVERLAP, WELCH_SEGMENT};
mod inclinometers;
use inclinometers::*;
pub use inclinometers::{
    crossing_lag, eq3_sensor_fore_aft, schaevitz_oscillator, schaevitz_row, schaevitz_rows,
    upward_crossing, SchaevitzRow,
};
mod gyro_watson;
use gyro_watson::*;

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
