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

fn get<'a>(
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

/// Gain and delay of 51 against 40 at the table frequency, by sine fits.
pub fn schaevitz_rows(
    trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<Vec<SchaevitzRow>, String> {
    let memo = [
        ("schinc_011", 0.93, 0.72),
        ("schinc_021", 0.79, 0.67),
        ("schinc_031", 0.66, 0.61),
    ];
    let osc = schaevitz_oscillator();
    let mut rows = Vec::new();
    for (key, memo_gain, memo_delay_s) in memo {
        let t = get(trials, key)?;
        let f = t.def.table_hz;
        let start = t.x.first().copied().unwrap_or(0.0);
        let fit = |n: i64| {
            fit_sine(t.frame(n), SAMPLE_HZ, start, f)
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
        rows.push(SchaevitzRow {
            key,
            f_hz: f,
            eq12_gain: osc.gain(f),
            eq13_delay_s: osc.delay_s(f),
            measured_gain: m.amplitude / e.amplitude,
            measured_delay_s: dphi / w,
            regress_slope,
            memo_gain,
            memo_delay_s,
        });
    }
    Ok(rows)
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

/// Builds every figure's data.
pub fn build_all(trials: &BTreeMap<&'static str, TrialResult>) -> Result<Vec<FigureSpec>, String> {
    let mut out = Vec::new();
    let gh = get(trials, "gyro_h")?;
    let gv = get(trials, "gyro_v")?;

    // Figure 5: spectrum of the table-angle channel.
    let s = spectrum_of(gh, 2)?;
    let (f, p) = psd_series(&s, 1.0);
    out.push(FigureSpec {
        number: 5,
        trials: vec![gh.def.key],
        figure: Figure::new("Figure 5")
            .x_label("Frequency (Hz)")
            .y_label("PSD (deg²/Hz)")
            .log_y()
            .with_series(Series::line("table angle φ (frame 2)", f, p))
            .caption(format!(
                "Power spectrum (one-sided, Hann window) of the table-angle channel, frame 2, over the whole record: one sharp peak at the table drive, {:.3} Hz. {}",
                s.peak_frequency_hz(),
                conditions(gh)
            )),
    });

    out.push(compare(
        7,
        gh,
        56,
        30,
        "Vertical specific force, gyro-stabilised package on the yawing table",
        "Vertical specific force (m/s²)",
    ));
    out.push(compare(
        8,
        gh,
        53,
        27,
        "Fore-aft acceleration, gyro package, yawing table",
        "Fore-aft acceleration (m/s²)",
    ));
    out.push(compare(
        9,
        gh,
        54,
        26,
        "Lateral acceleration, gyro package, yawing table",
        "Lateral acceleration (m/s²)",
    ));

    // Figure 10: spectrum of lateral acceleration.
    let sm = spectrum_of(gh, 54)?;
    let sc = spectrum_of(gh, 26)?;
    let (fm, pm) = psd_series(&sm, 1.0);
    let (fc, pc) = psd_series(&sc, 1.0);
    out.push(FigureSpec {
        number: 10,
        trials: vec![gh.def.key],
        figure: Figure::new("Figure 10")
            .x_label("Frequency (Hz)")
            .y_label("PSD ((m/s²)²/Hz)")
            .log_y()
            .with_series(Series::line("measured lateral (frame 54)", fm, pm))
            .with_series(Series::dashed("calculated lateral (frame 26)", fc, pc).with_color(GREY))
            .caption(format!(
                "Power spectra of lateral acceleration, gyro package on the yawing table: peaks at the arm frequency ({:.3} Hz) and at the sum and difference of arm and table frequencies ({:.3} and {:.3} Hz). {}",
                gh.def.arm_hz,
                gh.def.arm_hz + gh.def.table_hz,
                (gh.def.table_hz - gh.def.arm_hz).abs(),
                conditions(gh)
            )),
    });

    out.push(compare(
        11,
        gh,
        51,
        28,
        "Pitch, gyro package, yawing table",
        "Pitch (deg)",
    ));
    out.push(compare(
        12,
        gh,
        52,
        29,
        "Roll, gyro package, yawing table",
        "Roll (deg)",
    ));

    out.push(compare(
        13,
        gv,
        56,
        30,
        "Vertical specific force, gyro package on the pitching table",
        "Vertical specific force (m/s²)",
    ));
    out.push(compare(
        14,
        gv,
        53,
        34,
        "Fore-aft acceleration, gyro package, pitching table",
        "Fore-aft acceleration (m/s²)",
    ));
    out.push(compare(
        15,
        gv,
        51,
        6,
        "Pitch, gyro package, pitching table (calculated: φ + γ)",
        "Pitch (deg)",
    ));
    out.push(compare(
        16,
        gv,
        52,
        29,
        "Roll, gyro package, pitching table",
        "Roll (deg)",
    ));
    let mut f17 = compare(
        17,
        gv,
        54,
        35,
        "Lateral acceleration, gyro package, pitching table",
        "Lateral acceleration (m/s²)",
    );
    let (x46, y46) = win(gv, 46);
    f17.figure
        .push_series(Series::dashed("φ/585 (frame 46)", x46, y46).with_color(GREY));
    f17.figure.caption.push_str(" Dashed: φ/585 (frame 46), the memo's pitch-coupling overlay (1 % of pitch appearing as roll puts g·φ/585 into lateral).");
    out.push(f17);

    // Figures 19-21: the Watson rate sensor.
    for (number, key, accel, accel_name) in [
        (19u32, "watson_h", 27i64, "fore-aft (27)"),
        (21, "watson_v", 34, "fore-aft (34)"),
    ] {
        let t = get(trials, key)?;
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
        out.push(spec);
        if number == 19 {
            let sr = spectrum_of(t, 51)?
                .scaled_below(0.132, 1000.0)
                .map_err(|e| format!("paper: Figure 20: {e}"))?;
            let sa = spectrum_of(t, 27)?;
            let (fr, pr) = psd_series(&sr, 1.0);
            let (fa, pa) = psd_series(&sa, 1.0);
            out.push(FigureSpec {
                number: 20,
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
            });
        }
    }

    out.push(inclinometer(
        22,
        get(trials, "humino_012")?,
        "Humphrey inclinometer",
        None,
    ));
    out.push(inclinometer(
        23,
        get(trials, "humino_030")?,
        "Humphrey inclinometer",
        None,
    ));
    let rows = schaevitz_rows(trials)?;
    for (number, row) in [24u32, 25, 26].into_iter().zip(&rows) {
        out.push(inclinometer(
            number,
            get(trials, row.key)?,
            "Schaevitz inclinometer",
            Some((row.eq13_delay_s, row.memo_delay_s)),
        ));
    }

    for (number, key) in [(27u32, "schacc_h_031"), (28, "schacc_h_020")] {
        out.push(compare(
            number,
            get(trials, key)?,
            51,
            32,
            "Schaevitz accelerometer, strapdown fore-aft acceleration on the yawing table",
            "Fore-aft acceleration (m/s²)",
        ));
    }
    for (number, key) in [(29u32, "schacc_v_032"), (30, "schacc_v_020")] {
        let t = get(trials, key)?;
        let mut spec = compare(number, t, 51, 36, "Schaevitz accelerometer, strapdown fore-aft acceleration on the pitching table (Eq. 15, dominated by g·φ)", "Fore-aft acceleration (m/s²)");
        let (x, y) = win(t, 34);
        let amp = t.frame(34).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        spec.figure
            .push_series(Series::dashed("true fore-aft (frame 34)", x, y).with_color(GREY));
        spec.figure.caption.push_str(&format!(
            " Dashed: the true (level-frame) fore-aft acceleration, frame 34, peak {amp:.2} m/s² (memo: 0.7 and 0.4 m/s² for Figs. 29 and 30)."
        ));
        out.push(spec);
    }
    out.sort_by_key(|s| s.number);
    Ok(out)
}
