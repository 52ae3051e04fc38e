//! The figures of the memo, from the frames of the simulated trials.

use super::TrialResult;
use crate::dsp::oscillator::Oscillator;
use crate::dsp::sine_fit::fit_sine;
use crate::dsp::spectrum::{power_spectrum, Spectrum, Window};
use crate::plot::{DelayBar, Figure, RefLine, Rgb, Series};
use crate::rig::TableKind;
use crate::script::G;
use std::collections::BTreeMap;

/// The memo's figure numbers this module draws (6 and 18 are photographs/diagrams).
pub const FIGURE_NUMBERS: [u32; 24] = [
    5, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30,
];

/// The time window shown, seconds (like the memo's plots: a few cycles).
pub const WINDOW_S: (f64, f64) = (60.0, 100.0);

/// One figure to draw.
#[derive(Debug, Clone)]
pub struct FigureSpec {
    pub number: u32,
    /// Trial keys it shows.
    pub trials: Vec<&'static str>,
    pub figure: Figure,
}

const GREY: Rgb = Rgb(110, 110, 110);
const SAMPLE_HZ: f64 = crate::rig::constants::SAMPLE_HZ;

/// A trial by key, or an error naming it.
pub(super) fn get<'a>(
    trials: &'a BTreeMap<&'static str, TrialResult>,
    key: &str,
) -> Result<&'a TrialResult, String> {
    trials
        .get(key)
        .ok_or_else(|| format!("paper: trial {key} is missing"))
}

/// The window of a frame: (x, y) with x in `WINDOW_S`.
fn win(t: &TrialResult, n: i64) -> (Vec<f64>, Vec<f64>) {
    let y = t.frame(n);
    t.x.iter()
        .zip(y)
        .filter(|(x, _)| (WINDOW_S.0..=WINDOW_S.1).contains(*x))
        .map(|(x, y)| (*x, *y))
        .unzip()
}

fn win_map(t: &TrialResult, n: i64, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let (x, y) = win(t, n);
    (x, y.into_iter().map(f).collect())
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
    format!(
        "{}-{} s of the {:.0} s record shown.",
        WINDOW_S.0, WINDOW_S.1, last
    )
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
    let (xm, ym) = win(t, measured);
    let (xc, yc) = win(t, calculated);
    let figure = Figure::new(format!("Figure {number}"))
        .y_label(y_label)
        .with_series(Series::line(format!("calculated (frame {calculated})"), xc, yc))
        .with_series(Series::triangles(format!("measured (frame {measured})"), xm, ym))
        .caption(format!(
            "{what}: measured (triangles, frame {measured}) and calculated from the encoders (curve, frame {calculated}). {} {}",
            conditions(t),
            window_note(t)
        ));
    FigureSpec {
        number,
        trials: vec![t.def.key],
        figure,
    }
}

fn spectrum_of(t: &TrialResult, n: i64) -> Result<Spectrum, String> {
    power_spectrum(t.frame(n), 1.0 / SAMPLE_HZ, Window::Hann)
        .map_err(|e| format!("paper: spectrum of frame {n} of {}: {e}", t.def.key))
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

fn bound_of(t: &TrialResult) -> f64 {
    t.frame(6).iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Eq. 12/13 oscillator of the simulated Schaevitz inclinometer.
pub fn schaevitz_oscillator() -> Oscillator {
    Oscillator {
        natural_rad_s: 2.0
            * std::f64::consts::PI
            * crate::rig::constants::sensors::SCHAEVITZ_INCLINOMETER_HZ,
        decay_per_s: crate::rig::constants::sensors::SCHAEVITZ_INCLINOMETER_DECAY_PER_S,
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
    pub memo_gain: f64,
    pub memo_delay_s: f64,
}

/// The Schaevitz trials and the memo's gain and delay for each.
const SCHAEVITZ_MEMO: [(&str, f64, f64); 3] = [
    ("schinc_011", 0.93, 0.72),
    ("schinc_021", 0.79, 0.67),
    ("schinc_031", 0.66, 0.61),
];

/// Gain and delay of 51 against 40 at the table frequency of one Schaevitz
/// trial, by sine fits.
pub fn schaevitz_row(
    trials: &BTreeMap<&'static str, TrialResult>,
    key: &str,
) -> Result<SchaevitzRow, String> {
    let &(key, memo_gain, memo_delay_s) = SCHAEVITZ_MEMO
        .iter()
        .find(|(k, _, _)| *k == key)
        .ok_or_else(|| format!("paper: {key} is not a Schaevitz inclinometer trial"))?;
    let osc = schaevitz_oscillator();
    let t = get(trials, key)?;
    let f = t.def.table_hz;
    let start = t.x.first().copied().unwrap_or(0.0);
    let fit = |n: i64| {
        fit_sine(t.require(n)?, SAMPLE_HZ, start, f)
            .map_err(|e| format!("paper: sine fit of frame {n} of {key}: {e}"))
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
    })
}

/// Gain and delay of 51 against 40 at the table frequency, by sine fits,
/// for the three Schaevitz trials (0.11, 0.21, 0.31 Hz).
pub fn schaevitz_rows(
    trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<Vec<SchaevitzRow>, String> {
    SCHAEVITZ_MEMO
        .iter()
        .map(|(key, _, _)| schaevitz_row(trials, key))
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
        "Angle (deg)",
    );
    let fig = &mut spec.figure;
    fig.ref_lines.push(RefLine::labelled(
        bound,
        format!("true pitch amplitude ±{bound:.1}°"),
    ));
    fig.ref_lines.push(RefLine::new(-bound));
    let mut extra = format!(
        " Dashed lines: ± the true pitch amplitude ({bound:.2}°), which the reading exceeds under the arm's accelerations."
    );
    if let Some((ours, memo)) = bar {
        let top = t
            .frame(51)
            .iter()
            .chain(t.frame(40))
            .fold(bound, |m, v| m.max(*v));
        fig.bars.push(DelayBar::new(
            WINDOW_S.0 + 2.0,
            ours,
            top * 1.06,
            format!("Eq. 13 delay {ours:.2} s (memo {memo:.2} s)"),
        ));
        extra.push_str(&format!(
            " The bar is the delay Eqs. 12 and 13 predict for the simulated sensor (0.5 Hz, decay 3.6 1/s) at {:.2} Hz: {ours:.2} s (memo: {memo:.2} s).",
            t.def.table_hz
        ));
    }
    fig.caption.push_str(&extra);
    spec
}

/// The trials each figure is drawn from (what [`build_figure`] needs).
pub fn figure_trials(number: u32) -> Result<&'static [&'static str], String> {
    Ok(match number {
        5 | 7..=12 => &["gyro_h"],
        13..=17 => &["gyro_v"],
        19 | 20 => &["watson_h"],
        21 => &["watson_v"],
        22 => &["humino_012"],
        23 => &["humino_030"],
        24 => &["schinc_011"],
        25 => &["schinc_021"],
        26 => &["schinc_031"],
        27 => &["schacc_h_031"],
        28 => &["schacc_h_020"],
        29 => &["schacc_v_032"],
        30 => &["schacc_v_020"],
        _ => {
            return Err(format!(
                "paper: Figure {number} is not one of the memo's data plots (5, 7-17, 19-30)"
            ))
        }
    })
}

/// Builds every figure's data, in figure order.
pub fn build_all(trials: &BTreeMap<&'static str, TrialResult>) -> Result<Vec<FigureSpec>, String> {
    FIGURE_NUMBERS
        .iter()
        .map(|&n| build_figure(n, trials))
        .collect()
}

/// Builds one figure's data from the trials of [`figure_trials`].
pub fn build_figure(
    number: u32,
    trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    let key = figure_trials(number)?[0];
    let t = get(trials, key)?;
    Ok(match number {
        // Figure 5: spectrum of the table-angle channel.
        5 => {
            let s = spectrum_of(t, 2)?;
            let (f, p) = psd_series(&s, 1.0);
            FigureSpec {
                number,
                trials: vec![t.def.key],
                figure: Figure::new("Figure 5")
                    .x_label("Frequency (Hz)")
                    .y_label("PSD (deg²/Hz)")
                    .log_y()
                    .with_series(Series::line("table angle φ (frame 2)", f, p))
                    .caption(format!(
                        "Power spectrum (one-sided, Hann window) of the table-angle channel, frame 2, over the whole record: one sharp peak at the table drive, {:.3} Hz. {}",
                        s.peak_frequency_hz(),
                        conditions(t)
                    )),
            }
        }
        7 => compare(
            number,
            t,
            56,
            30,
            "Vertical specific force, gyro-stabilised package on the yawing table",
            "Vertical specific force (m/s²)",
        ),
        8 => compare(
            number,
            t,
            53,
            27,
            "Fore-aft acceleration, gyro package, yawing table",
            "Fore-aft acceleration (m/s²)",
        ),
        9 => compare(
            number,
            t,
            54,
            26,
            "Lateral acceleration, gyro package, yawing table",
            "Lateral acceleration (m/s²)",
        ),
        // Figure 10: spectrum of lateral acceleration.
        10 => {
            let sm = spectrum_of(t, 54)?;
            let sc = spectrum_of(t, 26)?;
            let (fm, pm) = psd_series(&sm, 1.0);
            let (fc, pc) = psd_series(&sc, 1.0);
            FigureSpec {
                number,
                trials: vec![t.def.key],
                figure: Figure::new("Figure 10")
                    .x_label("Frequency (Hz)")
                    .y_label("PSD ((m/s²)²/Hz)")
                    .log_y()
                    .with_series(Series::line("measured lateral (frame 54)", fm, pm))
                    .with_series(Series::dashed("calculated lateral (frame 26)", fc, pc).with_color(GREY))
                    .caption(format!(
                        "Power spectra of lateral acceleration, gyro package on the yawing table: peaks at the arm frequency ({:.3} Hz) and at the sum and difference of arm and table frequencies ({:.3} and {:.3} Hz). {}",
                        t.def.arm_hz,
                        t.def.arm_hz + t.def.table_hz,
                        (t.def.table_hz - t.def.arm_hz).abs(),
                        conditions(t)
                    )),
            }
        }
        11 => compare(
            number,
            t,
            51,
            28,
            "Pitch, gyro package, yawing table",
            "Pitch (deg)",
        ),
        12 => compare(
            number,
            t,
            52,
            29,
            "Roll, gyro package, yawing table",
            "Roll (deg)",
        ),
        13 => compare(
            number,
            t,
            56,
            30,
            "Vertical specific force, gyro package on the pitching table",
            "Vertical specific force (m/s²)",
        ),
        14 => compare(
            number,
            t,
            53,
            34,
            "Fore-aft acceleration, gyro package, pitching table",
            "Fore-aft acceleration (m/s²)",
        ),
        15 => compare(
            number,
            t,
            51,
            6,
            "Pitch, gyro package, pitching table (calculated: φ + γ)",
            "Pitch (deg)",
        ),
        16 => compare(
            number,
            t,
            52,
            29,
            "Roll, gyro package, pitching table",
            "Roll (deg)",
        ),
        17 => {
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
            f17.figure.caption.push_str(" Dashed: φ/585 (frame 46), the memo's pitch-coupling overlay (1 % of pitch appearing as roll puts g·φ/585 into lateral).");
            f17
        }
        // Figures 19 and 21: the Watson rate sensor, accelerations on the right.
        19 | 21 => {
            let (accel, accel_name) = if number == 19 {
                (27i64, "fore-aft (27)")
            } else {
                (34, "fore-aft (34)")
            };
            let mut spec = compare(
                number,
                t,
                51,
                9,
                "Watson angular rate against the rate from the table encoder",
                "Rate (deg/s)",
            );
            let (xv, yv) = win_map(t, 30, |v| v - G);
            let (xa, ya) = win(t, accel);
            let fig = &mut spec.figure;
            fig.y_right.label = "Acceleration (m/s²)".into();
            fig.push_series(
                Series::dashed("vertical − g (30 − g)", xv, yv)
                    .on_right()
                    .with_color(GREY),
            );
            fig.push_series(Series::dashed(accel_name, xa, ya).on_right());
            fig.caption.push_str(&format!(
                " Dashed, right scale: the accelerations the sensor sees, vertical specific force less g (frame 30 − g) and fore-aft (frame {accel}); the rate does not follow them."
            ));
            spec
        }
        20 => {
            let sr = spectrum_of(t, 51)?
                .scaled_below(0.132, 1000.0)
                .map_err(|e| format!("paper: Figure 20: {e}"))?;
            let sa = spectrum_of(t, 27)?;
            let (fr, pr) = psd_series(&sr, 1.0);
            let (fa, pa) = psd_series(&sa, 1.0);
            FigureSpec {
                number,
                trials: vec![t.def.key],
                figure: Figure::new("Figure 20")
                    .x_label("Frequency (Hz)")
                    .y_label("Rate PSD ((deg/s)²/Hz)")
                    .y_right_label("Acceleration PSD ((m/s²)²/Hz)")
                    .log_y()
                    .log_y_right()
                    .with_series(Series::line("measured rate (51), ×1000 below 0.132 Hz", fr, pr))
                    .with_series(Series::dashed("fore-aft acceleration (27)", fa, pa).on_right())
                    .caption(format!(
                        "Power spectra of the Watson rate (solid, left scale, multiplied by 1000 below 0.132 Hz as in the memo so that any response at the arm frequency, {:.3} Hz, would show) and of the fore-aft acceleration (dashed, right scale). The rate's main peak is the table drive at {:.3} Hz; compare its level near the arm frequency (magnified 1000 times) with the acceleration's peak there: the acceleration rejection. {}",
                        t.def.arm_hz,
                        t.def.table_hz,
                        conditions(t)
                    )),
            }
        }
        22 | 23 => inclinometer(number, t, "Humphrey inclinometer", None),
        24..=26 => {
            let row = schaevitz_row(trials, key)?;
            inclinometer(
                number,
                t,
                "Schaevitz inclinometer",
                Some((row.eq13_delay_s, row.memo_delay_s)),
            )
        }
        27 | 28 => compare(
            number,
            t,
            51,
            32,
            "Schaevitz accelerometer, strapdown fore-aft acceleration on the yawing table",
            "Fore-aft acceleration (m/s²)",
        ),
        29 | 30 => {
            let mut spec = compare(number, t, 51, 36, "Schaevitz accelerometer, strapdown fore-aft acceleration on the pitching table (Eq. 15, dominated by g·φ)", "Fore-aft acceleration (m/s²)");
            let (x, y) = win(t, 34);
            let peak = t.frame(34).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let omega = 2.0 * std::f64::consts::PI * t.def.arm_hz;
            let centripetal = crate::rig::constants::ARM_RADIUS_M * omega * omega;
            let memo = if number == 29 { 0.7 } else { 0.4 };
            spec.figure
                .push_series(Series::dashed("true fore-aft (frame 34)", x, y).with_color(GREY));
            spec.figure.caption.push_str(&format!(
                " Dashed: the true (level-frame) fore-aft acceleration, frame 34, peak {peak:.2} m/s². The memo gives {memo} m/s² for this figure, but at the arm frequency it states ({:.3} Hz) the fore-aft amplitude is R ω0² = {centripetal:.2} m/s², so the memo's amplitude and its stated trial conditions disagree; we keep the stated conditions.",
                t.def.arm_hz
            ));
            spec
        }
        _ => return Err(format!("paper: no builder for Figure {number}")),
    })
}
