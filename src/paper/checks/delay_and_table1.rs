//! The data system's delay measured on the trials and the Table 1 amplitudes recovered (twin consistency).

use super::super::incidental_fit::{IncidentalRow, Part};
use super::super::TrialResult;
use super::*;
use crate::rig::TableKind;
use std::collections::BTreeMap;

/// Appends this part's rows, in the report's order.
pub(super) fn rows(
    trials: &BTreeMap<&'static str, TrialResult>,
    incidental: &[IncidentalRow],
    rows: &mut Vec<CheckRow>,
) -> Result<(), String> {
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

    Ok(())
}
