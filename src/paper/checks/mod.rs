//! MAGIC-NOTES §6: every number the memo concludes with, beside what our
//! pipeline measures on the simulated trials, with a plain PASS or FAIL on
//! whether it falls in the range stated in the row. The ranges are chosen
//! from the memo's wording and written beside each row; a FAIL is reported
//! as it is, with the likely reason.

use super::incidental_fit::IncidentalRow;
use super::TrialResult;
use crate::dsp::sine_fit::fit_sine;
use crate::memo::SAMPLE_HZ;
use std::collections::BTreeMap;
use std::f64::consts::PI;

mod delay_and_table1;
mod gi;
mod gyro_contradicted;
mod gyro_pitch;
mod inclinometers;
mod seeds;
mod stats;
mod watson;

pub use seeds::{spread_over_seeds, SeedSpread};
use stats::wrap_pi;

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
    // The report's order: each part appends its rows.
    delay_and_table1::rows(trials, incidental, &mut rows)?;
    gyro_pitch::rows(trials, &mut rows)?;
    watson::rows(trials, incidental, &mut rows)?;
    inclinometers::rows(trials, &mut rows)?;
    gyro_contradicted::rows(trials, &mut rows)?;
    gi::rows(trials, &mut rows)?;
    Ok(rows)
}

/// `PASS` or `FAIL`.
pub fn verdict(row: &CheckRow) -> &'static str {
    pass_word(row.pass)
}
