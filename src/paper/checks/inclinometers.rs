//! The inclinometers: the Humphrey's 4.4° both ways, the Schaevitz's excess and its gain/delay tables (Figs. 22-26).

use super::super::figures::{get, schaevitz_rows};
use super::super::TrialResult;
use super::stats::*;
use super::*;
use crate::script::G;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Appends this part's rows, in the report's order.
pub(super) fn rows(
    trials: &BTreeMap<&'static str, TrialResult>,
    rows: &mut Vec<CheckRow>,
) -> Result<(), String> {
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
    let osc = super::super::figures::schaevitz_oscillator();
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
    let list = |f: &dyn Fn(&super::super::figures::SchaevitzRow) -> f64| {
        sch.iter()
            .map(|r| format!("{:.3}", f(r)))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let tol = SCHAEVITZ_TOLERANCE;
    let worst_of = |f: &dyn Fn(&super::super::figures::SchaevitzRow) -> f64| {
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
                    super::super::figures::schaevitz_oscillator().decay_per_s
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

    Ok(())
}
