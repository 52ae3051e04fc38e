//! The inclinometers and the pitching-table accelerometer: the bounds of the true pitch, the Schaevitz gain/delay rows (Eqs. 12, 13), the measured lag at a zero crossing, and Figures 22-26, 29 and 30.

use super::*;

pub(super) fn bound_of(t: &TrialResult) -> f64 {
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
pub(super) const SCHAEVITZ_MEMO: [(&str, f64, f64, f64); 3] = [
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

/// The first upward zero crossing of `y` (linearly interpolated) at or
/// after `from` seconds, if any.
pub fn upward_crossing(x: &[f64], y: &[f64], from: f64) -> Option<f64> {
    x.windows(2)
        .zip(y.windows(2))
        .find(|(xs, ys)| xs[0] >= from && ys[0] < 0.0 && ys[1] >= 0.0)
        .map(|(xs, ys)| xs[0] + (xs[1] - xs[0]) * (-ys[0]) / (ys[1] - ys[0]))
}

/// Figs. 24-26's measured lag: from an upward zero crossing of the
/// expected reading (40) one table period into the window to the matching
/// crossing of the reading (51), the next within half a period.
/// (crossing of 40, crossing of 51), seconds.
pub fn crossing_lag(t: &TrialResult) -> Option<(f64, f64)> {
    let period = 1.0 / t.def.table_hz;
    let c40 = upward_crossing(&t.x, t.frame(40), window(t).0 + period)?;
    let c51 = upward_crossing(&t.x, t.frame(51), c40 - 0.25 * period)?;
    (c51 - c40 < 0.5 * period).then_some((c40, c51))
}

/// `bar`: (Eq. 13's delay, the memo's, the sine fits'), seconds.
pub(super) fn inclinometer(
    number: u32,
    t: &TrialResult,
    name: &str,
    bar: Option<(f64, f64, f64)>,
) -> FigureSpec {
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
    if let Some((ours, memo, fitted)) = bar {
        // Zoomed to two and a half table periods around a zero crossing,
        // so a lag of a fraction of a second is wide enough to see; the
        // bar runs from the expected reading's crossing to the reading's.
        let period = 1.0 / t.def.table_hz;
        if let Some((c40, c51)) = crossing_lag(t) {
            let (lo, hi) = (c40 - 0.75 * period, c40 + 1.75 * period);
            // A sample inside each edge: a marker is wider than its point.
            let margin = 1.0 / SAMPLE_HZ;
            fig.x_axis.range = Some((lo, hi));
            // Only the zoom's samples: a line to a point past the range
            // would be drawn past the plot's edge.
            for series in &mut fig.series {
                let (x, y): (Vec<f64>, Vec<f64>) = series
                    .x
                    .iter()
                    .zip(&series.y)
                    .filter(|(x, _)| (lo + margin..=hi - margin).contains(*x))
                    .map(|(x, y)| (*x, *y))
                    .unzip();
                series.x = x;
                series.y = y;
            }
            fig.push_bar(DelayBar::new(
                c40,
                c51 - c40,
                0.0,
                format!(
                    "lag {:.2} s at this crossing (sine fit {fitted:.2} s; Eq. 13 {ours:.2} s)",
                    c51 - c40
                ),
            ));
            extra.push_str(&format!(
                " The plot is zoomed to {:.1}-{:.1} s of that window (the numbers above are over the whole window). The bar runs from an upward zero crossing of the expected reading (40, {c40:.2} s) to the matching one of the reading (51, {c51:.2} s): {:.2} s measured there, {fitted:.3} s by sine fits of the whole record at the table frequency.",
                c40 - 0.75 * period,
                c40 + 1.75 * period,
                c51 - c40
            ));
        }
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

/// Figures 24-26: the Schaevitz inclinometer, with its Eq. 13 delay bar.
pub(super) fn figure_24_25_26(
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
            Some((row.eq13_delay_s, row.memo_delay_s, row.measured_delay_s)),
        )
    })
}

/// Figures 29 and 30: the Schaevitz accelerometer on the pitching table, with
/// the true fore-aft acceleration dashed.
pub(super) fn figure_29_30(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let mut spec = compare(number, t, 51, 36, "Schaevitz accelerometer, strapdown fore-aft acceleration on the pitching table (Eq. 15, dominated by g·φ)", "Fore-aft acceleration (m/s²)");
        // Eq. 3 in the sensor's frame: the fore-aft acceleration a strapdown
        // unit pitched by φ feels without gravity, 34·cos φ + 25·sin φ
        // (frame 36 less its g·sin φ); frame 34 alone is the level frame's.
        let sensor_frame = eq3_sensor_fore_aft(t)?;
        let (a, b) = window(t);
        let (x, y): (Vec<f64>, Vec<f64>) =
            t.x.iter()
                .zip(&sensor_frame)
                .filter(|(x, _)| (a..=b).contains(*x))
                .map(|(x, y)| (*x, *y))
                .unzip();
        let start = t.x.first().copied().unwrap_or(0.0);
        let arm_hz = arm_hz_measured(t);
        // Its amplitude at the arm frequency by a sine fit, not half the
        // peak-to-peak (which noise and the table's harmonic bias).
        let fitted = crate::dsp::sine_fit::fit_sine(&sensor_frame, SAMPLE_HZ, start, arm_hz)
            .map_err(|e| format!("{}: sine fit of Eq. 3: {e}", t.def.key))?;
        let omega = t.omega0_rad_s;
        let centripetal = crate::memo::ARM_RADIUS_M * omega * omega;
        let memo = if number == 29 { 0.7 } else { 0.4 };
        spec.figure.push_series(
            Series::dashed("true fore-aft, sensor frame (34·cos φ + 25·sin φ)", x, y)
                .with_color(GREY),
        );
        spec.figure.caption.push_str(&format!(
            " Dashed: Eq. 3 in the sensor's frame, the fore-aft acceleration the pitched sensor feels without gravity, 34·cos φ + 25·sin φ (frame 36 less g·sin φ), amplitude {:.2} m/s² at the arm frequency by a sine fit. The memo gives {memo} m/s² for this figure, but at the arm frequency it states (armfit: {:.3} Hz) the fore-aft amplitude is R ω0² = {centripetal:.2} m/s², so the memo's amplitude and its stated trial conditions disagree; we keep the stated conditions.",
            fitted.amplitude,
            arm_hz
        ));
        spec
    })
}

/// Eq. 3's fore-aft acceleration in the frame of a sensor pitched by the
/// table: 34·cos(6) + 25·sin(6) at every kept point.
pub fn eq3_sensor_fore_aft(t: &TrialResult) -> Result<Vec<f64>, String> {
    Ok(t.require(34)?
        .iter()
        .zip(t.require(25)?)
        .zip(t.require(6)?)
        .map(|((f, z), p)| f * p.to_radians().cos() + z * p.to_radians().sin())
        .collect())
}
