//! The gyro package's pitch (Fig. 11) and the φ/585 lateral (Fig. 17).

use super::super::figures::get;
use super::super::TrialResult;
use super::stats::*;
use super::*;
use std::collections::BTreeMap;

/// Appends this part's rows, in the report's order.
pub(super) fn rows(
    trials: &BTreeMap<&'static str, TrialResult>,
    rows: &mut Vec<CheckRow>,
) -> Result<(), String> {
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
            "gyro_h over the whole record; the difference is the platform's vertical-reference error (this trial: {platform:.3}° in pitch held, and its wander of rms {:.3}°), the channel's 0.02° noise and 0.014° quantisation.",
            gh.record.sensor.get("platform_wander_rms_deg").copied().unwrap_or(f64::NAN)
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

    Ok(())
}
