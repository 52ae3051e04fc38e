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
/// g·I ≈ A "to first order": at φ = 20° the second-order terms are
/// 1 − sin φ/φ = 2 % of gφ and 1 − cos φ = 6 % of the smaller ÿ, and the
/// memo found the LSMP-2's 2.50 V/g "slightly too small": 5 % of rms A.
pub const GI_A_LIMIT: f64 = 0.05;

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
        note: "gyro_v: regression slope of measured lateral less calculated (54 − 35) on the table pitch (frame 2).".into(),
    });

    // Watson rate sensor (Figs. 19, 20).
    let wh = get(trials, "watson_h")?;
    let (r51, r9) = (wh.require(51)?, wh.require(9)?);
    let s = slope(r9, r51).map_err(|e| format!("watson_h: {e}"))?;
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
        note: "watson_h: rms of 51/s − 9 over rms of 9, s the regression slope of 51 on 9; the residual is mostly the incidental yaw rate α̇ (0.36 °/s), which frame 9 leaves out.".into(),
    });
    let theta = wh.require(1)?;
    let at_arm = fit_theta_sinusoid(theta, r51).map_err(|e| format!("watson_h: {e}"))?;
    let start = wh.truth_rows()?.first().map_or(0.0, |r| r.t_s);
    let at_table = fit_sine(r51, SAMPLE_HZ, start, wh.def.table_hz)
        .map_err(|e| format!("watson_h: sine fit: {e}"))?;
    let power_ratio = (at_arm.amp / at_table.amplitude).powi(2);
    let yaw = watson_yaw_fit(wh)?;
    rows.push(CheckRow {
        id: "watson_rejection",
        kind: CheckKind::TwinConsistency,
        claim: "Watson: accelerations cause < 1/1000 of the measured rate (Fig. 20)".into(),
        memo: "< 1/1000: the rate spectrum ×1000 below 0.132 Hz shows only a modest peak at the arm frequency; limit used: power at the arm frequency / power at the table drive < 1e-3".into(),
        ours: format!("{power_ratio:.2e}"),
        pass: power_ratio < 1e-3,
        note: format!(
            "watson_h: amplitude of 51 at the arm frequency (fit in θ, {:.3} °/s) over its amplitude at the table drive ({:.2} °/s), squared. Even this upper bound includes the incidental yaw rate α̇ ≈ ω·0.47° ({:.3} °/s recovered), which is real motion, not acceleration leakage.",
            at_arm.amp,
            at_table.amplitude,
            wh.omega0_rad_s * yaw.yaw.amp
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
            note.push_str(" The memo fitted 3.18 on the yawing table (Fig. 19). The likely reason for the miss: here arm and table both run at 0.12 Hz, so whatever the sensor feels at the arm frequency (the incidental pitch rate γ̇, about 0.09 °/s) cannot be told from the table's rate; fitting it alongside moves the scale to the other side of 3.18, so the two are not separable on this trial.");
        }
        rows.push(CheckRow {
            id,
            kind: CheckKind::TwinConsistency,
            claim: format!("Watson calibration 3.18 °/s/V ({key})"),
            memo: format!(
                "3.18 °/s/V; range used {:.3}-{:.3} (three figures)",
                WATSON_SCALE_RANGE.0, WATSON_SCALE_RANGE.1
            ),
            ours: format!("{scale:.4} °/s/V"),
            pass,
            note,
        });
    }

    // Inclinometers (Figs. 22, 23): I − φ up to ≈ 4.4°.
    let (ilo, ihi) = INCLINOMETER_RANGE_DEG;
    let humphrey = crate::dsp::oscillator::Oscillator::from_ratio(
        crate::memo::sensors::HUMPHREY_INCLINOMETER_HZ,
        crate::memo::sensors::HUMPHREY_INCLINOMETER_DAMPING_RATIO,
    );
    let mut parts = Vec::new();
    let mut all_in = true;
    let mut lag_notes = Vec::new();
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for key in ["humino_012", "humino_030"] {
        let t = get(trials, key)?;
        // As the memo reads Figs. 22 and 23: how far the reading goes beyond
        // the dashed bound of the true pitch, max |I| − max |φ + γ|.
        let bound = peak(t.require(6)?);
        let measured = peak(t.require(51)?) - bound;
        let expected = peak(t.require(40)?) - bound;
        let pointwise = max_abs_diff(t.require(51)?, t.require(6)?);
        let inside = (ilo..=ihi).contains(&measured);
        all_in &= inside;
        parts.push(format!(
            "{key}: {measured:.2}° beyond the ±{bound:.2}° bound (Eq. 14's expected reading, 40: {expected:.2}°; pointwise max |51 − 6|: {pointwise:.2}°)"
        ));
        if !inside {
            // The pendulum's lag on the table's own pitching: φ̇ τ at most.
            let f = t.def.table_hz;
            let lag = 2.0 * PI * f * t.def.amplitude_deg * humphrey.delay_s(f);
            lag_notes.push(format!(
                "{key} is outside: the pendulum's delay ({:.0} ms for 3.2 Hz and damping 0.3, Eq. 13) on the {:.0}°, {f:.2} Hz pitch moves the reading by up to {lag:.2}°",
                1e3 * humphrey.delay_s(f),
                t.def.amplitude_deg
            ));
        }
    }
    let mut note = "Humphrey trials (arm 0.16 Hz, ω0 ≈ 1.0 rad/s, R ω0² = 0.76 m/s², atan(0.76/9.81) = 4.4°): the largest |reading| (51) less the largest |true pitch| (6) over the record, as the memo reads its figures against the dashed bounds. The pointwise deviation is larger because the acceleration term and the pitch peak at different times.".to_string();
    for n in lag_notes {
        note.push_str(&format!(" {n}."));
    }
    rows.push(CheckRow {
        id: "inclinometer_deviation",
        kind: CheckKind::MemoClaim,
        claim: "Inclinometers read beyond the true pitch by up to ≈ 4.4° (Figs. 22, 23)".into(),
        memo: format!("about 4.5° observed, 4.4° computed; range used {ilo:.1}-{ihi:.1}°"),
        ours: parts.join("; "),
        pass: all_in,
        note,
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
                    "{}. Our measurement follows Eqs. 12/13 for the simulated sensor (row above); the misses are between those equations and the memo's printed table. The memo's damping figures contradict each other (\"1/γ = 0.3 s\" against its table), and the twin's single decay rate, 3.6 1/s, cannot fit all six printed values to two decimals.",
                    misses.join("; ")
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
        note: format!(
            "Sine fits of 51 against 40 at 0.11, 0.21, 0.31 Hz. The twin's inclinometer is the oscillator fitted to the memo's calculated table (Eq. 12: {}), so it follows the calculation; the memo's real sensor gave more at 0.21 and 0.31 Hz (observed − calculated: {}), which the memo's single-decay model does not explain either.",
            list(&|r| r.eq12_gain),
            sch.iter()
                .map(|r| format!("{:+.2}", r.memo_observed_gain - r.memo_gain))
                .collect::<Vec<_>>()
                .join(" / ")
        ),
    });

    // g·I ≈ A (Eqs. 14 and 16).
    let mut worst = 0.0f64;
    let mut slopes = Vec::new();
    for key in ["schacc_v_032", "schacc_v_020"] {
        let t = get(trials, key)?;
        let a = t.require(51)?;
        let gi: Vec<f64> = t.require(40)?.iter().map(|i| G * i.to_radians()).collect();
        let rel = rms(a.iter().zip(&gi).map(|(x, y)| x - y)) / rms(a.iter().copied());
        worst = worst.max(rel);
        slopes.push(slope(&gi, a).map_err(|e| format!("{key}: {e}"))?);
    }
    rows.push(CheckRow {
        id: "gi_equals_a",
        kind: CheckKind::MemoClaim,
        claim: "A strapdown accelerometer and an inclinometer measure the same quantity, g·I ≈ A (Eqs. 14, 16)".into(),
        memo: format!(
            "equal to first order; limit used: rms(A − g·I) < {:.0} % of rms A",
            100.0 * GI_A_LIMIT
        ),
        ours: format!(
            "{:.1} % at most; slope of A on g·I {}",
            100.0 * worst,
            slopes.iter().map(|s| format!("{s:.3}")).collect::<Vec<_>>().join(", ")
        ),
        pass: worst < GI_A_LIMIT,
        note: {
            let mut note = "No trial carries both instruments, so the Schaevitz accelerometer's measured A (51, pitching-table trials schacc_v_032 and schacc_v_020) is set against g times the reading the pipeline expects of an inclinometer on the same motion (frame 40, Eq. 14).".to_string();
            if worst >= GI_A_LIMIT {
                note.push_str(" The 5 % limit was set from g(φ − sin φ) and ÿ(1 − cos φ) and the calibration, and missed the product z̈ sin φ of Eq. 15 (vertical acceleration R ω0² cos θ times sin 20°, up to 0.26 m/s² at 0.16 Hz): second order too, but the largest such term; A and g·I still agree to first order, as the slope shows.");
            }
            note
        },
    });

    Ok(rows)
}

/// `PASS` or `FAIL`.
pub fn verdict(row: &CheckRow) -> &'static str {
    pass_word(row.pass)
}
