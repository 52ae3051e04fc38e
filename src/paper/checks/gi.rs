//! g·I ≈ A (Eqs. 14 and 16) on the pitching-table accelerometer trials.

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

    Ok(())
}
