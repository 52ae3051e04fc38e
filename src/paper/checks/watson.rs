//! The Watson rate sensor: agreement, rejection, the 3.18 scale (Figs. 19-21).

use super::super::figures::get;
use super::super::incidental_fit::{fit_theta_sinusoid, watson_yaw_fit, IncidentalRow, Part};
use super::super::TrialResult;
use super::stats::*;
use super::*;
use crate::dsp::sine_fit::fit_sine;
use crate::memo::SAMPLE_HZ;
use crate::rig::TableKind;
use std::collections::BTreeMap;

/// Appends this part's rows, in the report's order.
pub(super) fn rows(
    trials: &BTreeMap<&'static str, TrialResult>,
    incidental: &[IncidentalRow],
    rows: &mut Vec<CheckRow>,
) -> Result<(), String> {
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

    Ok(())
}
