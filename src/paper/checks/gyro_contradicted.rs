//! The gyro package's observations the twin contradicts: the roll of Fig. 12 and the 1° offset of Fig. 15, with the numbers of why.

use super::super::figures::get;
use super::super::TrialResult;
use super::stats::*;
use super::*;
use crate::script::G;
use std::collections::BTreeMap;

/// Appends this part's rows, in the report's order.
pub(super) fn rows(
    trials: &BTreeMap<&'static str, TrialResult>,
    rows: &mut Vec<CheckRow>,
) -> Result<(), String> {
    let gh = get(trials, "gyro_h")?;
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

    Ok(())
}
