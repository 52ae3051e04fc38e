//! MAGIC-NOTES §6: every number the memo concludes with, beside what our
//! pipeline measures on the simulated trials, with a plain PASS or FAIL on
//! whether it falls in the range stated in the row. The ranges are chosen
//! from the memo's wording and written beside each row; a FAIL is reported
//! as it is, with the likely reason.

use super::figures::schaevitz_rows;
use super::incidental_fit::{
    fit_theta_sinusoid, least_squares, watson_yaw_fit, IncidentalRow, Part,
};
use super::TrialResult;
use crate::dsp::sine_fit::fit_sine;
use crate::memo::SAMPLE_HZ;
use crate::rig::TableKind;
use crate::script::G;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// What a row can show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckKind {
    /// The memo's number against ours, where ours follows from the physics
    /// the twin simulates and not from a constant it was built with.
    MemoClaim,
    /// We recover what the twin was built with (Table 1's motion, the
    /// Butterworth, the 1 % coupling, the 3.18 scale, the platform error,
    /// the Schaevitz constants fitted to the memo's table): a check of the
    /// pipeline, not of the memo.
    TwinConsistency,
}

impl CheckKind {
    pub fn name(self) -> &'static str {
        match self {
            CheckKind::MemoClaim => "memo claim",
            CheckKind::TwinConsistency => "twin consistency",
        }
    }
}

/// One checked number.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckRow {
    /// Stable name, for tests.
    pub id: &'static str,
    pub kind: CheckKind,
    pub claim: String,
    /// The memo's value and the range we accept, with why.
    pub memo: String,
    pub ours: String,
    pub pass: bool,
    /// The row's headline number (what `ours` leads with), in `unit`: the
    /// value `paper --seeds N` gives min / median / max of.
    pub value: f64,
    pub unit: &'static str,
    /// How ours was measured, and the likely reason for a FAIL.
    pub note: String,
}

use super::figures::get;

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (n, s) = v.fold((0usize, 0.0), |(n, s), x| (n + 1, s + x * x));
    if n == 0 {
        0.0
    } else {
        (s / n as f64).sqrt()
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Pearson correlation of two equal-length series (0 if either is flat).
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()).max(1) as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa == 0.0 || sbb == 0.0 {
        0.0
    } else {
        sab / (saa * sbb).sqrt()
    }
}

/// Slope of y on x (with an intercept).
fn slope(x: &[f64], y: &[f64]) -> Result<f64, String> {
    Ok(least_squares(&[x.to_vec(), vec![1.0; x.len()]], y)?[0])
}

fn wrap_pi(mut a: f64) -> f64 {
    while a > PI {
        a -= 2.0 * PI;
    }
    while a <= -PI {
        a += 2.0 * PI;
    }
    a
}

/// The data system's delay measured on a trial: sine fits at the table
/// frequency to the recorded table angle (frame 2: filtered, sampled,
/// quantised) and to the true φ at the same sample instants (truth.csv).
pub fn measured_filter_delay_s(t: &TrialResult) -> Result<f64, String> {
    let f = t.def.table_hz;
    let rows = t.truth_rows()?;
    let start = rows.first().map_or(0.0, |r| r.t_s);
    let truth: Vec<f64> = rows.iter().map(|r| r.phi_deg).collect();
    let key = t.def.key;
    let recorded = fit_sine(t.require(2)?, SAMPLE_HZ, start, f)
        .map_err(|e| format!("{key}: sine fit of frame 2: {e}"))?;
    let exact = fit_sine(&truth, SAMPLE_HZ, start, f)
        .map_err(|e| format!("{key}: sine fit of true φ: {e}"))?;
    Ok(wrap_pi(exact.phase_rad - recorded.phase_rad) / (2.0 * PI * f))
}

/// Memo §6 filter-delay range: 0.64 s "over the range 0.05 to 0.7 Hz". The
/// 6-pole 1 Hz Butterworth's own phase delay runs 0.615-0.665 s over that
/// band, so 0.64 ± 0.04 s holds everything the memo's sentence covers.
pub const FILTER_DELAY_RANGE_S: (f64, f64) = (0.60, 0.68);
/// Table 1 amplitudes: "our working accuracy, 0.1°" (memo, Table 1 text).
pub const INCIDENTAL_AMP_TOLERANCE_DEG: f64 = 0.1;
/// "agreement is within about 0.2°": 0.2 to one significant figure, < 0.25°.
pub const GYRO_PITCH_LIMIT_DEG: f64 = 0.25;
/// φ/585: the memo *supposes* roll of "1 % of the pitch" (one figure); we
/// accept the divisor within ±10 %: 527-644 °/(m/s²).
pub const PHI_585_RANGE: (f64, f64) = (527.0, 644.0);
/// "good agreement" of the rate with the encoder rate: we ask the residual
/// after the scale fit to be under 5 % of the rate's rms.
pub const WATSON_AGREEMENT_LIMIT: f64 = 0.05;
/// 3.18 °/s/V, three figures: 3.175-3.185.
pub const WATSON_SCALE_RANGE: (f64, f64) = (3.175, 3.185);
/// "about 4.5°" observed, tan⁻¹(0.75/9.8) = 4.4° "with ω ≃ 1 rad/s": ω
/// to one figure (0.95-1.05 rad/s at R = 0.75 m) spans 4.0-4.9°; 4.0-5.0°.
pub const INCLINOMETER_RANGE_DEG: (f64, f64) = (4.0, 5.0);
/// The memo prints gains and delays to two decimals: ±0.01.
pub const SCHAEVITZ_TOLERANCE: f64 = 0.01;
/// g·I ≈ A: beyond the second-order terms and the calibration (computed
/// per trial), what noise, quantisation and the 131 Hz dynamics may add:
/// the channel's noise is 0.01 m/s² on an rms A near 2.4 m/s² (0.4 %), so
/// one per cent.
pub const GI_A_NOISE_MARGIN: f64 = 0.01;
/// Fig. 12: "do not agree even qualitatively" read as a correlation of
/// measured with calculated roll below one half.
pub const ROLL_QUALITATIVE_CORRELATION: f64 = 0.5;
/// Fig. 15: "a constant value of about 1°": 0.5-1.5°.
pub const PITCH_OFFSET_RANGE_DEG: (f64, f64) = (0.5, 1.5);

fn pass_word(pass: bool) -> &'static str {
    if pass {
        "PASS"
    } else {
        "FAIL"
    }
}

/// Every §6 number. `incidental` is [`super::incidental_fit::recover_table1`]'s output.
pub fn memo_checks(
    trials: &BTreeMap<&'static str, TrialResult>,
    incidental: &[IncidentalRow],
) -> Result<Vec<CheckRow>, String> {
    let mut rows = Vec::new();

    // Filter delay: armfit's analytic value at each arm frequency, and the
    // delay measured on every trial's table-angle channel.
    // (armfit's own filter_delay_s is the Butterworth's formula at ω0: it
    // cannot fail, so it is not a row; the delay is measured instead.)
    let (lo, hi) = FILTER_DELAY_RANGE_S;
    let mut measured = Vec::new();
    for t in trials.values().filter(|t| t.def.table_hz > 0.0) {
        measured.push((t.def.table_hz, measured_filter_delay_s(t)?));
    }
    measured.sort_by(|a, b| a.0.total_cmp(&b.0));
    let ok = !measured.is_empty() && measured.iter().all(|(_, d)| (lo..=hi).contains(d));
    let (dmin, dmax) = measured
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, d)| {
            (a.min(*d), b.max(*d))
        });
    rows.push(CheckRow {
        id: "filter_delay_measured",
        kind: CheckKind::TwinConsistency,
        claim: "Filter delay ≈ 0.64 s: measured on the recorded table angle".into(),
        memo: format!("0.64 s; range used {lo:.2}-{hi:.2} s"),
        ours: format!(
            "{dmin:.3}-{dmax:.3} s at {:.2}-{:.2} Hz ({} trials)",
            measured.first().map_or(0.0, |m| m.0),
            measured.last().map_or(0.0, |m| m.0),
            measured.len()
        ),
        pass: ok,
        value: dmax,
        unit: "s",
        note: "Sine fits at the table frequency to frame 2 (φ through the 1 Hz filter, 3 Hz sampling, quantisation) and to the true φ of truth.csv at the same instants.".into(),
    });

    // Incidental amplitudes (Table 1), from the recovered Table 1.
    let amp_of = |angle: &str| {
        incidental
            .iter()
            .find(|r| r.angle == angle && r.part == Part::Amp && r.table == TableKind::Horiz)
            .map(|r| (r.recovered_deg, r.source.clone()))
    };
    let tol = INCIDENTAL_AMP_TOLERANCE_DEG;
    for (id, angle, memo, laser) in [
        ("incidental_yaw_amp", "yaw α", 0.47, Some(0.45)),
        ("incidental_roll_amp", "roll β", 0.61, None),
        ("incidental_pitch_amp", "pitch γ", 0.12, Some(0.15)),
    ] {
        let (ours, source) =
            amp_of(angle).ok_or_else(|| format!("§6 needs the recovered {angle} amplitude"))?;
        let mut pass = (ours - memo).abs() <= tol;
        let mut memo_text = format!("{memo:.2}° (Table 1)");
        if let Some(l) = laser {
            memo_text.push_str(&format!(", laser {l:.2}°"));
            pass &= (ours - l).abs() <= tol;
        }
        memo_text.push_str(&format!("; within ±{tol}° (the memo's working accuracy)"));
        rows.push(CheckRow {
            id,
            kind: CheckKind::TwinConsistency,
            claim: format!("Incidental {angle} amplitude"),
            memo: memo_text,
            ours: format!("{ours:.3}°"),
            pass,
            value: ours,
            unit: "°",
            note: format!("Recovered by the least-squares fit in θ ({source})."),
        });
    }

    // Gyro package pitch (Fig. 11): measured 51 against calculated 28.
    let gh = get(trials, "gyro_h")?;
    let (p51, p28) = (gh.require(51)?, gh.require(28)?);
    let worst = max_abs_diff(p51, p28);
    let spread = rms(p51.iter().zip(p28).map(|(a, b)| a - b));
    let platform = gh
        .record
        .sensor
        .get("platform_pitch_error_deg")
        .copied()
        .unwrap_or(f64::NAN);
    rows.push(CheckRow {
        id: "gyro_pitch_0_2",
        kind: CheckKind::TwinConsistency,
        claim: "Gyro package pitch agrees with the calculated pitch (Fig. 11)".into(),
        memo: format!("within about 0.2°; limit used max |51 − 28| < {GYRO_PITCH_LIMIT_DEG}°"),
        ours: format!("max {worst:.3}°, rms {spread:.3}°"),
        pass: worst < GYRO_PITCH_LIMIT_DEG,
        value: worst,
        unit: "°",
        note: format!(
            "gyro_h over the whole record; the difference is the platform's vertical-reference error (this trial: {platform:.3}° in pitch), the channel's 0.02° noise and 0.014° quantisation."
        ),
    });

    // Lateral acceleration on the pitching table follows φ/585 (Fig. 17).
    let gv = get(trials, "gyro_v")?;
    let excess: Vec<f64> = gv
        .require(54)?
        .iter()
        .zip(gv.require(35)?)
        .map(|(m, c)| m - c)
        .collect();
    let k = slope(gv.require(2)?, &excess).map_err(|e| format!("gyro_v: φ/585 slope: {e}"))?;
    let divisor = 1.0 / k;
    rows.push(CheckRow {
        id: "lateral_phi_585",
        kind: CheckKind::TwinConsistency,
        claim: "Lateral acceleration on the pitching table follows φ/585 (Fig. 17)".into(),
        memo: format!(
            "φ/585 (m/s², φ in °); divisor within {:.0}-{:.0}",
            PHI_585_RANGE.0, PHI_585_RANGE.1
        ),
        ours: format!("φ/{divisor:.0} (slope {k:.3e} m/s² per °)"),
        pass: (PHI_585_RANGE.0..=PHI_585_RANGE.1).contains(&divisor),
        value: divisor,
        unit: "°/(m/s²)",
        note: "gyro_v: regression slope of measured lateral less calculated (54 − 35) on the table pitch (frame 2).".into(),
    });

    // Watson rate sensor (Figs. 19, 20).
    let wh = get(trials, "watson_h")?;
    let (r51, r9) = (wh.require(51)?, wh.require(9)?);
    let s = slope(r9, r51).map_err(|e| format!("watson_h: {e}"))?;
    let yaw = watson_yaw_fit(wh)?;
    let yaw_rate = (wh.omega0_rad_s * yaw.yaw.amp.to_radians()).to_degrees();
    let agreement = rms(r51.iter().zip(r9).map(|(m, e)| m / s - e)) / rms(r9.iter().copied());
    rows.push(CheckRow {
        id: "watson_rate_agrees",
        kind: CheckKind::TwinConsistency,
        claim: "Watson rate agrees with the encoder-derived rate (Fig. 19)".into(),
        memo: format!(
            "\"good agreement\"; limit used: residual < {:.0} % of the rate's rms",
            100.0 * WATSON_AGREEMENT_LIMIT
        ),
        ours: format!("{:.2} %", 100.0 * agreement),
        pass: agreement < WATSON_AGREEMENT_LIMIT,
        value: 100.0 * agreement,
        unit: "%",
        note: format!("watson_h: rms of 51/s − 9 over rms of 9, s the regression slope of 51 on 9; the residual is mostly the incidental yaw rate α̇ (amplitude ω0 × the recovered yaw amplitude: {yaw_rate:.2} °/s), which frame 9 leaves out."),
    });
    let theta = wh.require(1)?;
    let at_arm = fit_theta_sinusoid(theta, r51).map_err(|e| format!("watson_h: {e}"))?;
    let start = wh.truth_rows()?.first().map_or(0.0, |r| r.t_s);
    let at_table = fit_sine(r51, SAMPLE_HZ, start, wh.def.table_hz)
        .map_err(|e| format!("watson_h: sine fit: {e}"))?;
    let power_ratio = (at_arm.amp / at_table.amplitude).powi(2);
    rows.push(CheckRow {
        id: "watson_rejection",
        kind: CheckKind::TwinConsistency,
        claim: "Watson: accelerations cause < 1/1000 of the measured rate (Fig. 20)".into(),
        memo: "< 1/1000: the rate spectrum ×1000 below 0.132 Hz shows only a modest peak at the arm frequency; limit used: power at the arm frequency / power at the table drive < 1e-3".into(),
        ours: format!("{power_ratio:.2e}"),
        pass: power_ratio < 1e-3,
        value: power_ratio,
        unit: "",
        note: format!(
            "watson_h: amplitude of 51 at the arm frequency (fit in θ, {:.3} °/s) over its amplitude at the table drive ({:.2} °/s), squared. Even this upper bound includes the incidental yaw rate α̇ ≈ ω·0.47° ({:.3} °/s recovered), which is real motion, not acceleration leakage.",
            at_arm.amp,
            at_table.amplitude,
            yaw_rate
        ),
    });
    for (id, key) in [
        ("watson_scale_h", "watson_h"),
        ("watson_scale_v", "watson_v"),
    ] {
        let t = get(trials, key)?;
        let scale = t
            .summary
            .iter()
            .find(|(k, _)| k == "scale_deg_s_per_v")
            .map(|(_, v)| *v)
            .ok_or_else(|| format!("{key}: examples/watson.rhai returned no scale_deg_s_per_v"))?;
        let pass = (WATSON_SCALE_RANGE.0..=WATSON_SCALE_RANGE.1).contains(&scale);
        let mut note = format!(
            "{key}: 3 × the regression slope of the encoder rate 9 on the sensor rate 51 (examples/watson.rhai's scale_deg_s_per_v)."
        );
        // The same regression with the incidental motion's θ-sinusoid beside
        // the encoder rate (the yaw recovery's fit).
        let joint = if key == "watson_h" {
            Some(yaw.scale)
        } else {
            watson_yaw_fit(t).ok().map(|f| f.scale)
        };
        if let Some(j) = joint {
            note.push_str(&format!(
                " With the incidental rate's θ-sinusoid fitted beside it (rate = s·9 + c + θ-sinusoid): {:.4} °/s/V.",
                3.0 / j
            ));
        }
        if !pass && t.def.table == TableKind::Vert {
            let gamma = incidental
                .iter()
                .find(|r| r.angle == "pitch γ" && r.part == Part::Amp)
                .map_or(f64::NAN, |r| r.recovered_deg);
            let gamma_rate = (t.omega0_rad_s * gamma.to_radians()).to_degrees();
            note.push_str(&format!(" The memo fitted 3.18 on the yawing table (Fig. 19). The likely reason for the miss: here arm and table both run at the stated 0.12 Hz ({:.4} and {:.4} Hz as run), so whatever the sensor feels at the arm frequency (the incidental pitch rate γ̇, ω0 × the recovered γ amplitude: {gamma_rate:.3} °/s) is hard to tell from the table's rate; fitting it alongside moves the scale to the other side of 3.18, so the two are not separable on this trial.", t.def.arm_hz, t.def.table_hz));
        }
        rows.push(CheckRow {
            id,
            kind: CheckKind::TwinConsistency,
            claim: format!("Watson calibration 3.18 °/s/V ({key})"),
            memo: format!(
                "3.18 °/s/V; range used {:.3}-{:.3} (three figures)",
                WATSON_SCALE_RANGE.0, WATSON_SCALE_RANGE.1
            ),
            ours: format!(
                "{scale:.4} °/s/V (twin built with {:.2})",
                crate::memo::sensors::WATSON_TRUE_DEG_S_PER_V
            ),
            pass,
            value: scale,
            unit: "°/s/V",
            note,
        });
    }

    // Inclinometers (Figs. 22, 23): I − φ up to ≈ 4.4°, one row per trial
    // and per measure: beyond the dashed bound (max |I| − max |φ + γ|, as
    // the memo reads its figures) and pointwise (max |I − (φ + γ)|).
    let (ilo, ihi) = INCLINOMETER_RANGE_DEG;
    let humphrey = crate::dsp::oscillator::Oscillator::from_ratio(
        crate::memo::sensors::HUMPHREY_INCLINOMETER_HZ,
        crate::memo::sensors::HUMPHREY_INCLINOMETER_DAMPING_RATIO,
    );
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut humphrey_excess = Vec::new();
    for (key, fig) in [("humino_012", 22), ("humino_030", 23)] {
        let t = get(trials, key)?;
        let bound = peak(t.require(6)?);
        let measured = peak(t.require(51)?) - bound;
        let expected = peak(t.require(40)?) - bound;
        let pointwise = max_abs_diff(t.require(51)?, t.require(6)?);
        humphrey_excess.push(measured);
        let accel_deg = (crate::memo::ARM_RADIUS_M * t.omega0_rad_s.powi(2) / G)
            .atan()
            .to_degrees();
        let f = t.def.table_hz;
        let tau = humphrey.delay_s(f);
        let lag_deg = 2.0 * PI * f * t.def.amplitude_deg * tau;
        let suffix = if key == "humino_012" { "012" } else { "030" };
        rows.push(CheckRow {
            id: if suffix == "012" { "inclinometer_deviation_012" } else { "inclinometer_deviation_030" },
            kind: CheckKind::MemoClaim,
            claim: format!("Humphrey inclinometer reads beyond the true pitch by up to ≈ 4.4° (Fig. {fig}, beyond the bound)"),
            memo: format!("about 4.5° observed, 4.4° computed; range used {ilo:.1}-{ihi:.1}°"),
            ours: format!("{measured:.2}° beyond the ±{bound:.2}° bound (Eq. 14's expected reading, 40: {expected:.2}°)"),
            pass: (ilo..=ihi).contains(&measured),
            value: measured,
            unit: "°",
            note: format!("{key} (arm {:.4} Hz, table {f:.4} Hz as run): the largest |reading| (51) less the largest |true pitch| (6) over the record. atan(R ω0²/g) with armfit's ω0 = {:.3} rad/s is {accel_deg:.2}°; the arm-frequency term reaches it only where the table's pitch peaks too, so the measure depends on how the two frequencies drift past each other (the motors' speeds are placed within their stated figure, never exactly 4:3).", t.def.arm_hz, t.omega0_rad_s),
        });
        rows.push(CheckRow {
            id: if suffix == "012" { "inclinometer_pointwise_012" } else { "inclinometer_pointwise_030" },
            kind: CheckKind::MemoClaim,
            claim: format!("Humphrey inclinometer deviates from the true pitch by up to ≈ 4.4° (Fig. {fig}, pointwise)"),
            memo: format!("up to about 4.4°; range used {ilo:.1}-{ihi:.1}°"),
            ours: format!("max |51 − 6| {pointwise:.2}°; predicted {:.2}° (the acceleration term {accel_deg:.2}° plus the pendulum's lag on the pitch, {:.0} ms × {:.1} °/s = {lag_deg:.2}°)", accel_deg + lag_deg, 1e3 * tau, 2.0 * PI * f * t.def.amplitude_deg),
            pass: (ilo..=ihi).contains(&pointwise),
            value: pointwise,
            unit: "°",
            note: format!("{key}: the pointwise deviation adds to the acceleration term the reading's lag behind the true pitch, Eq. 13's delay for 3.2 Hz and damping 0.3 ({:.0} ms at {f:.2} Hz) times the pitch rate, here {lag_deg:.2}° at most; the two peak at different times, so the sum is an upper bound. The memo's 4.4° is the acceleration term alone: read pointwise, a reading with any lag exceeds it without anything being wrong with the sensor.", 1e3 * tau),
        });
    }

    // Figs. 24-26: "the deviations from true pitch due to acceleration of
    // the sensor are essentially identical" to the Humphrey's.
    let osc = super::figures::schaevitz_oscillator();
    let mut sch_excess = Vec::new();
    let mut predicted = Vec::new();
    for key in ["schinc_011", "schinc_021", "schinc_031"] {
        let t = get(trials, key)?;
        let bound = peak(t.require(6)?);
        sch_excess.push(peak(t.require(51)?) - bound);
        let accel_deg = (crate::memo::ARM_RADIUS_M * t.omega0_rad_s.powi(2) / G)
            .atan()
            .to_degrees();
        let arm_hz = t.omega0_rad_s / (2.0 * PI);
        // The two terms at their own gains, at best in phase.
        predicted.push(osc.gain(t.def.table_hz) * bound + osc.gain(arm_hz) * accel_deg - bound);
    }
    let best = sch_excess.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let humphrey_min = humphrey_excess
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let list2 = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:+.2}°"))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    rows.push(CheckRow {
        id: "schaevitz_deviation_like_humphrey",
        kind: CheckKind::MemoClaim,
        claim: "Schaevitz inclinometer: deviations from true pitch essentially identical to the Humphrey's (Figs. 24-26)".into(),
        memo: format!("as Figs. 22-23 (4.4°); range used {ilo:.1}-{ihi:.1}° beyond the bound on at least one trial"),
        ours: format!("beyond the bound {} at 0.11 / 0.21 / 0.31 Hz (Humphrey, this run: {})", list2(&sch_excess), list2(&humphrey_excess)),
        pass: (ilo..=ihi).contains(&best),
        value: best,
        unit: "°",
        note: format!("CONTRADICTED by the twin. Cause: the twin's Schaevitz is the Eq. 12 oscillator fitted to the memo's calculated gains (0.5 Hz, decay {} 1/s), which passes the table's pitch at gain {} and the arm-frequency acceleration term at {:.3}, so even with both at their peaks in phase the reading's excess over the bound is at most {} (negative: it stays inside the dashed lines), well short of the Humphrey's. The memo's sensor read more (observed gains 0.94/0.87/0.79 against 0.93/0.79/0.66 calculated), as a less damped pendulum would; the Humphrey's least excess in this run is {humphrey_min:.2}°.", osc.decay_per_s, ["schinc_011", "schinc_021", "schinc_031"].iter().filter_map(|k| trials.get(k)).map(|t| format!("{:.3}", osc.gain(t.def.table_hz))).collect::<Vec<_>>().join(" / "), osc.gain(get(trials, "schinc_011")?.omega0_rad_s / (2.0 * PI)), list2(&predicted)),
    });

    // Schaevitz gain and delay (Figs. 24-26, Eqs. 12 and 13).
    let sch = schaevitz_rows(trials)?;
    let list = |f: &dyn Fn(&super::figures::SchaevitzRow) -> f64| {
        sch.iter()
            .map(|r| format!("{:.3}", f(r)))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let tol = SCHAEVITZ_TOLERANCE;
    let worst_of = |f: &dyn Fn(&super::figures::SchaevitzRow) -> f64| {
        sch.iter().map(f).fold(0.0f64, |m, x| m.max(x.abs()))
    };
    let eq_worst = worst_of(&|r| {
        (r.measured_gain - r.eq12_gain)
            .abs()
            .max((r.measured_delay_s - r.eq13_delay_s).abs())
    });
    let memo_worst = worst_of(&|r| {
        (r.measured_gain - r.memo_gain)
            .abs()
            .max((r.measured_delay_s - r.memo_delay_s).abs())
    });
    let observed_worst = worst_of(&|r| r.measured_gain - r.memo_observed_gain);
    let eq_ok = sch.iter().all(|r| {
        (r.measured_gain - r.eq12_gain).abs() <= tol
            && (r.measured_delay_s - r.eq13_delay_s).abs() <= tol
    });
    rows.push(CheckRow {
        id: "schaevitz_eq12_13",
        kind: CheckKind::TwinConsistency,
        claim: "Schaevitz gain and delay follow Eqs. 12 and 13".into(),
        memo: format!(
            "Eqs. 12/13 for the simulated sensor: gain {}, delay {} s; within ±{tol}",
            list(&|r| r.eq12_gain),
            list(&|r| r.eq13_delay_s)
        ),
        ours: format!(
            "gain {}, delay {} s",
            list(&|r| r.measured_gain),
            list(&|r| r.measured_delay_s)
        ),
        pass: !sch.is_empty() && eq_ok,
        value: eq_worst,
        unit: "",
        note: "Sine fits of 51 and 40 at 0.11, 0.21, 0.31 Hz (the gain/delay table above).".into(),
    });
    let memo_ok = sch.iter().all(|r| {
        (r.measured_gain - r.memo_gain).abs() <= tol + 1e-9
            && (r.measured_delay_s - r.memo_delay_s).abs() <= tol + 1e-9
    });
    rows.push(CheckRow {
        id: "schaevitz_memo_table",
        kind: CheckKind::TwinConsistency,
        claim: "Schaevitz gain and delay match the memo's table".into(),
        memo: format!(
            "gain {}, delay {} s; within ±{tol}",
            list(&|r| r.memo_gain),
            list(&|r| r.memo_delay_s)
        ),
        ours: format!(
            "gain {}, delay {} s",
            list(&|r| r.measured_gain),
            list(&|r| r.measured_delay_s)
        ),
        pass: !sch.is_empty() && memo_ok,
        value: memo_worst,
        unit: "",
        note: {
            let misses: Vec<String> = sch
                .iter()
                .flat_map(|r| {
                    let mut m = Vec::new();
                    if (r.measured_gain - r.memo_gain).abs() > tol + 1e-9 {
                        m.push(format!("gain at {:.2} Hz off by {:+.3}", r.f_hz, r.measured_gain - r.memo_gain));
                    }
                    if (r.measured_delay_s - r.memo_delay_s).abs() > tol + 1e-9 {
                        m.push(format!("delay at {:.2} Hz off by {:+.3} s", r.f_hz, r.measured_delay_s - r.memo_delay_s));
                    }
                    m
                })
                .collect();
            if misses.is_empty() {
                "Measured as in the row above.".into()
            } else {
                format!(
                    "{}. Our measurement follows Eqs. 12/13 for the simulated sensor (row above); the misses are between those equations and the memo's printed table. The memo's damping figures contradict each other (\"1/γ = 0.3 s\" against its table), and the twin's single decay rate, {} 1/s, cannot fit all six printed values to two decimals.",
                    misses.join("; "),
                    super::figures::schaevitz_oscillator().decay_per_s
                )
            }
        },
    });

    // The memo's observed Schaevitz gains (its figures, not Eq. 12).
    let observed_ok = sch
        .iter()
        .all(|r| (r.measured_gain - r.memo_observed_gain).abs() <= tol + 1e-9);
    rows.push(CheckRow {
        id: "schaevitz_observed_gains",
        kind: CheckKind::MemoClaim,
        claim: "Schaevitz gains observed on the rig (Figs. 24-26)".into(),
        memo: format!(
            "observed gain {}; within ±{tol}",
            list(&|r| r.memo_observed_gain)
        ),
        ours: format!("gain {}", list(&|r| r.measured_gain)),
        pass: !sch.is_empty() && observed_ok,
        value: observed_worst,
        unit: "",
        note: format!(
            "Sine fits of 51 against 40 at 0.11, 0.21, 0.31 Hz. The twin's inclinometer is the oscillator fitted to the memo's calculated table (Eq. 12: {}), so it follows the calculation; the memo's real sensor gave more at 0.21 and 0.31 Hz (observed − calculated: {}), which the memo's single-decay model does not explain either.",
            list(&|r| r.eq12_gain),
            sch.iter()
                .map(|r| format!("{:+.2}", r.memo_observed_gain - r.memo_gain))
                .collect::<Vec<_>>()
                .join(" / ")
        ),
    });

    // Fig. 12: "The roll data do not always agree even qualitatively ...
    // more apparent in trials with the table vertical".
    let mut corr = Vec::new();
    let mut resid = Vec::new();
    let mut calc_rms = Vec::new();
    for (key, calc) in [("gyro_h", 29), ("gyro_v", 47)] {
        let t = get(trials, key)?;
        let (m, c) = (t.require(52)?, t.require(calc)?);
        corr.push(correlation(m, c));
        let d: Vec<f64> = m.iter().zip(c).map(|(a, b)| a - b).collect();
        let mean = d.iter().sum::<f64>() / d.len().max(1) as f64;
        resid.push(rms(d.iter().map(|x| x - mean)));
        let cm = c.iter().sum::<f64>() / c.len().max(1) as f64;
        calc_rms.push(rms(c.iter().map(|x| x - cm)));
    }
    let least = corr.iter().copied().fold(f64::INFINITY, f64::min);
    let sensor_value = |key: &str, name: &str| {
        get(trials, key)
            .ok()
            .and_then(|t| t.record.sensor.get(name).copied())
            .unwrap_or(f64::NAN)
    };
    // measured = calculated + e, e independent of it: ρ = σc / √(σc² + σe²),
    // so ρ < ½ needs σe > √3 σc.
    let needed: Vec<f64> = calc_rms.iter().map(|c| 3f64.sqrt() * c).collect();
    let need_least = needed.iter().copied().fold(f64::INFINITY, f64::min);
    let wander = sensor_value("gyro_h", "platform_wander_rms_deg");
    let pitch_worst = max_abs_diff(gh.require(51)?, gh.require(28)?);
    rows.push(CheckRow {
        id: "gyro_roll_qualitative",
        kind: CheckKind::MemoClaim,
        claim: "Gyro package roll does not always agree with the calculated roll, even qualitatively, more so on the pitching table (Figs. 12, 16)".into(),
        memo: format!("disagreement; reproduced if the correlation of measured and calculated roll falls below {ROLL_QUALITATIVE_CORRELATION} on either table"),
        ours: format!("correlation {:.3} (gyro_h, 52 with 29) and {:.3} (gyro_v, 52 with 47); residual about its mean {:.3}° and {:.3}°", corr[0], corr[1], resid[0], resid[1]),
        pass: least < ROLL_QUALITATIVE_CORRELATION,
        value: least,
        unit: "",
        note: format!("CONTRADICTED by the twin. Cause: the twin's vertical reference is a held tilt (roll {:+.3}° on gyro_h, {:+.3}° on gyro_v) plus a wander (a Gauss-Markov tilt, τ {:.0} s, rms {wander:.3}° per axis in the band: docs/rig.md), so measured − calculated roll about its mean is {:.3}° and {:.3}° against calculated rolls of rms {:.3}° and {:.3}°. A correlation below {ROLL_QUALITATIVE_CORRELATION} needs that residual above √3 × the calculated rms, at least {need_least:.3}° ({:.0} times the wander here, {:.1} times the memo's 0.2° vertical reference); a gyro whose vertical wandered so far in roll would wander as far in pitch, where Fig. 11 agrees within about 0.2° (max |51 − 28| {pitch_worst:.3}° here). So the memo's roll disagreement is not a vertical reference wandering within its stated 0.2°; it is something of the roll channel alone that the twin does not model.", sensor_value("gyro_h", "platform_roll_error_deg"), sensor_value("gyro_v", "platform_roll_error_deg"), sensor_value("gyro_h", "platform_wander_tau_s"), resid[0], resid[1], calc_rms[0], calc_rms[1], need_least / wander, need_least / 0.2),
    });

    // Fig. 15: "the mean values disagree by a constant value of about 1°".
    let t = get(trials, "gyro_v")?;
    let d: Vec<f64> = t
        .require(51)?
        .iter()
        .zip(t.require(6)?)
        .map(|(a, b)| a - b)
        .collect();
    let offset = d.iter().sum::<f64>() / d.len().max(1) as f64;
    let platform = sensor_value("gyro_v", "platform_pitch_error_deg");
    let (olo, ohi) = PITCH_OFFSET_RANGE_DEG;
    // What a table-encoder zero error of the size that would close the gap
    // would do to the other pitching-table rows.
    let zero = 1.0 - offset.abs();
    let gi_shift = G * zero.to_radians();
    let a_rms = get(trials, "schacc_v_020")
        .and_then(|t| t.require(51).map(|a| rms(a.iter().copied())))
        .unwrap_or(f64::NAN);
    rows.push(CheckRow {
        id: "gyro_pitch_offset_1deg",
        kind: CheckKind::MemoClaim,
        claim: "Gyro package pitch on the pitching table: measured and calculated means differ by about 1° (Fig. 15)".into(),
        memo: format!("about 1°; range used |mean(51 − 6)| within {olo:.1}-{ohi:.1}°"),
        ours: format!("mean(51 − 6) = {offset:+.3}°"),
        pass: (olo..=ohi).contains(&offset.abs()),
        value: offset.abs(),
        unit: "°",
        note: format!("CONTRADICTED by the twin. Cause: the memo puts its 1° down to \"a small error in establishing the offset\" (a zero error of the pitch channel's calibration or of the table encoder), which the twin does not draw; its offset here is minus the platform's held pitch error ({platform:+.3}° on this trial; the gimbal reads case against platform, and the wander averages out over the record) plus the incidental pitch's mean. Closing the gap would take a zero error of {zero:.2}°. Drawn at that size it would be the memo's answer put into the twin (as Table 1's oracle column is), and as a table-encoder zero it would move every calculated pitch on the pitching table: the Humphrey's excess over the bound (Figs. 22-23) by up to {:.2}° and g·I by g·e = {gi_shift:.3} m/s², {:.1} % of the rms A on schacc_v_020, where the memo saw neither; so the twin leaves it out (docs/rig.md).", 2.0 * zero, 100.0 * gi_shift / a_rms),
    });

    // g·I ≈ A (Eqs. 14 and 16). The tolerance is what the physics leaves
    // between the two on the same motion: Eq. 15's exact strapdown
    // fore-aft A (frame 36, accs) against g times Eq. 14's exact reading
    // (frame 40), the second-order terms g(φ − sin φ), ÿ(1 − cos φ),
    // z̈ sin φ and the atan's curvature; plus the LSMP-2's calibration
    // error, which the memo observed ("slightly too small") and the twin
    // was built with, plus GI_A_NOISE_MARGIN.
    let cal = crate::memo::sensors::LSMP2_TRUE_V_PER_G
        / crate::memo::sensors::LSMP2_NOMINAL_V_PER_G
        - 1.0;
    let mut parts = Vec::new();
    let mut slopes = Vec::new();
    let mut all_ok = true;
    let mut worst = 0.0f64;
    for key in ["schacc_v_032", "schacc_v_020"] {
        let t = get(trials, key)?;
        let a = t.require(51)?;
        let gi: Vec<f64> = t.require(40)?.iter().map(|i| G * i.to_radians()).collect();
        let exact = t.require(36)?;
        let rel = rms(a.iter().zip(&gi).map(|(x, y)| x - y)) / rms(a.iter().copied());
        let second = rms(exact.iter().zip(&gi).map(|(x, y)| x - y)) / rms(exact.iter().copied());
        let limit = second + cal + GI_A_NOISE_MARGIN;
        all_ok &= rel <= limit;
        worst = worst.max(rel);
        slopes.push(slope(&gi, a).map_err(|e| format!("{key}: {e}"))?);
        parts.push(format!(
            "{key}: {:.1} % (limit {:.1} % = second order {:.1} % + calibration {:.1} % + {:.1} %)",
            100.0 * rel,
            100.0 * limit,
            100.0 * second,
            100.0 * cal,
            100.0 * GI_A_NOISE_MARGIN
        ));
    }
    let peak_zdd = ["schacc_v_032", "schacc_v_020"]
        .iter()
        .filter_map(|k| trials.get(k))
        .map(|t| {
            crate::memo::ARM_RADIUS_M
                * t.omega0_rad_s.powi(2)
                * t.def.amplitude_deg.to_radians().sin()
        })
        .fold(0.0f64, f64::max);
    rows.push(CheckRow {
        id: "gi_equals_a",
        kind: CheckKind::MemoClaim,
        claim: "A strapdown accelerometer and an inclinometer measure the same quantity, g·I ≈ A (Eqs. 14, 16)".into(),
        memo: "equal to first order; limit used: rms(A − g·I)/rms(A) within what the second-order terms leave on the same motion, plus the calibration".into(),
        ours: format!("{}; slope of A on g·I {}", parts.join("; "), slopes.iter().map(|s| format!("{s:.3}")).collect::<Vec<_>>().join(", ")),
        pass: all_ok,
        value: 100.0 * worst,
        unit: "%",
        note: format!("No trial carries both instruments, so the Schaevitz accelerometer's measured A (51, pitching-table trials) is set against g times the reading Eq. 14 expects of an inclinometer on the same motion (frame 40). The second-order part is rms(36 − g·40)/rms(36) on the calculated motion: the largest term is z̈ sin φ (R ω0² sin {:.0}°, up to {peak_zdd:.2} m/s²); the calibration part is the LSMP-2's true sensitivity over its nominal (twin built with {:.2} against {:.2} V/g).", trials.get("schacc_v_020").map_or(20.0, |t| t.def.amplitude_deg), crate::memo::sensors::LSMP2_TRUE_V_PER_G, crate::memo::sensors::LSMP2_NOMINAL_V_PER_G),
    });

    Ok(rows)
}

/// `PASS` or `FAIL`.
pub fn verdict(row: &CheckRow) -> &'static str {
    pass_word(row.pass)
}

/// One §6 row over seeds 1..=N: its value on each seed and how many pass.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedSpread {
    pub id: &'static str,
    pub kind: CheckKind,
    pub claim: String,
    pub unit: &'static str,
    /// The value on seeds 1, 2, … (NaN where a seed lacked the row).
    pub values: Vec<f64>,
    pub passes: usize,
    pub seeds: usize,
}

impl SeedSpread {
    /// (min, median, max) of the finite values (NaNs if none).
    pub fn min_median_max(&self) -> (f64, f64, f64) {
        let mut v: Vec<f64> = self
            .values
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        if v.is_empty() {
            return (f64::NAN, f64::NAN, f64::NAN);
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        (v[0], median, v[n - 1])
    }
    /// "PASS" on every seed, "FAIL" on none, otherwise "SPLIT".
    pub fn verdict(&self) -> &'static str {
        if self.passes == self.seeds {
            "PASS"
        } else if self.passes == 0 {
            "FAIL"
        } else {
            "SPLIT"
        }
    }
}

/// Gathers the rows of `fixed` (the figures' run, for the order and the
/// wording) over the per-seed runs.
pub fn spread_over_seeds(fixed: &[CheckRow], per_seed: &[Vec<CheckRow>]) -> Vec<SeedSpread> {
    fixed
        .iter()
        .map(|row| {
            let found: Vec<Option<&CheckRow>> = per_seed
                .iter()
                .map(|rows| rows.iter().find(|r| r.id == row.id))
                .collect();
            SeedSpread {
                id: row.id,
                kind: row.kind,
                claim: row.claim.clone(),
                unit: row.unit,
                values: found
                    .iter()
                    .map(|r| r.map_or(f64::NAN, |r| r.value))
                    .collect(),
                passes: found.iter().filter(|r| r.is_some_and(|r| r.pass)).count(),
                seeds: per_seed.len(),
            }
        })
        .collect()
}
