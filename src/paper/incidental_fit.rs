//! Recovering the bracket's incidental motion (Table 1, Eq. 4) from the
//! simulated trials: each angle is `mean + amp·sin(θ − phase)` in the arm
//! angle θ, found by linear least squares on [1, sin θ, cos θ].
//!
//! What the physics lets us see (`rig::kinematics`, `rig::sensors`):
//! - the gyro package's gimbal pitch and roll are the sensor's tilt; the
//!   table turns the sensor by φ after the bracket's B = Rz(−α) Rx(γ) Ry(−β),
//!   so the lab vertical in body axes is T(φ)ᵀ u_B with
//!   u_B = (sin β cos γ, sin γ, cos β cos γ). Undoing T(φ) with the measured
//!   φ gives γ and β exactly; yaw α drops out (a turn about the vertical
//!   leaves the vertical alone), so the gyro package cannot see α;
//! - the Watson rate sensor on the yawing table senses φ̇ + α̇, with
//!   α̇ = ω dα/dθ: its rate less the encoder's, over ω, is dα/dθ, a sinusoid
//!   in θ with α's amplitude and a phase 90° behind. α's mean is zero by
//!   the memo's definition (the yaw centre nulls lateral acceleration).

use super::TrialResult;
use crate::memo::SAMPLE_HZ;
use crate::rig::rotation::{rotation, Axis};
use crate::rig::TableKind;
use nalgebra::{DMatrix, DVector, Vector3};
use std::collections::BTreeMap;

/// `mean + amp·sin(θ − phase)`, in the units of the fitted values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThetaSinusoid {
    pub mean: f64,
    pub amp: f64,
    /// Phase, degrees in (−180, 180].
    pub phase_deg: f64,
    /// Root-mean-square residual of the fit.
    pub rms_residual: f64,
    pub points: usize,
}

/// Least-squares coefficients of `y ≈ Σ c_j columns[j]` (QR via SVD, so an
/// ill-posed design is an error, never a silent wild answer).
pub fn least_squares(columns: &[Vec<f64>], y: &[f64]) -> Result<Vec<f64>, String> {
    let n = y.len();
    let k = columns.len();
    if k == 0 || n < k {
        return Err(format!(
            "least squares needs at least as many points as unknowns (got {n} points, {k} unknowns)"
        ));
    }
    if let Some(bad) = columns.iter().position(|c| c.len() != n) {
        return Err(format!(
            "least squares: column {} has {} values, the data {n}",
            bad + 1,
            columns[bad].len()
        ));
    }
    if columns.iter().flatten().chain(y).any(|v| !v.is_finite()) {
        return Err("least squares: the data hold NaN or infinite values".into());
    }
    let a = DMatrix::from_fn(n, k, |i, j| columns[j][i]);
    let svd = a.svd(true, true);
    let largest = svd.singular_values.max();
    let smallest = svd.singular_values.min();
    if largest <= 0.0 || smallest <= 1e-10 * largest {
        return Err(format!(
            "least squares is singular (condition {:.1e}): the regressors do not span the data",
            largest / smallest.max(f64::MIN_POSITIVE)
        ));
    }
    let coef = svd
        .solve(&DVector::from_column_slice(y), 0.0)
        .map_err(|e| format!("least squares: {e}"))?;
    Ok(coef.iter().copied().collect())
}

fn wrap_deg(mut deg: f64) -> f64 {
    while deg > 180.0 {
        deg -= 360.0;
    }
    while deg <= -180.0 {
        deg += 360.0;
    }
    deg
}

/// Fits `values ≈ mean + amp·sin(θ − phase)` with θ in degrees (Eq. 4).
/// Since amp·sin(θ − p) = amp cos p · sin θ − amp sin p · cos θ, the linear
/// fit on [1, sin θ, cos θ] gives (mean, c_s, c_c), amp = |(c_s, c_c)| and
/// p = atan2(−c_c, c_s).
pub fn fit_theta_sinusoid(theta_deg: &[f64], values: &[f64]) -> Result<ThetaSinusoid, String> {
    if theta_deg.len() != values.len() {
        return Err(format!(
            "incidental fit: {} arm angles but {} values",
            theta_deg.len(),
            values.len()
        ));
    }
    if values.len() < 4 {
        return Err(format!(
            "incidental fit needs at least 4 points, got {}",
            values.len()
        ));
    }
    let (sin, cos): (Vec<f64>, Vec<f64>) =
        theta_deg.iter().map(|t| t.to_radians().sin_cos()).unzip();
    let ones = vec![1.0; values.len()];
    let c = least_squares(&[ones, sin.clone(), cos.clone()], values)
        .map_err(|e| format!("incidental fit: {e} (does θ cover the circle?)"))?;
    let sum_sq: f64 = values
        .iter()
        .zip(sin.iter().zip(&cos))
        .map(|(y, (s, k))| (y - c[0] - c[1] * s - c[2] * k).powi(2))
        .sum();
    Ok(ThetaSinusoid {
        mean: c[0],
        amp: c[1].hypot(c[2]),
        phase_deg: wrap_deg((-c[2]).atan2(c[1]).to_degrees()),
        rms_residual: (sum_sq / values.len() as f64).sqrt(),
        points: values.len(),
    })
}

/// The sinusoid whose θ-derivative was fitted: if dα/dθ = m + A sin(θ − p)
/// then α = A sin(θ − p − 90°) + const (the constant is unknowable; `mean`
/// is set to zero and `m`, which should vanish, is dropped).
pub fn integrate_in_theta(derivative: &ThetaSinusoid) -> ThetaSinusoid {
    ThetaSinusoid {
        mean: 0.0,
        amp: derivative.amp,
        phase_deg: wrap_deg(derivative.phase_deg + 90.0),
        ..*derivative
    }
}

/// The bracket's incidental pitch γ and roll β (rad) from the sensor's
/// measured pitch and roll (deg) and the table angle φ (deg): exact for the
/// rig's B(θ) T(φ) (module notes), whatever the size of φ.
pub fn bracket_tilt(pitch_deg: f64, roll_deg: f64, phi_deg: f64, table: TableKind) -> (f64, f64) {
    let (p, r) = (pitch_deg.to_radians(), roll_deg.to_radians());
    // Lab vertical in body axes: rig::rotation::attitude reads pitch from its
    // y component and roll from atan2(x, z).
    let up_body = Vector3::new(r.sin() * p.cos(), p.sin(), r.cos() * p.cos());
    let table_turn = match table {
        TableKind::Horiz => rotation(Axis::Z, -phi_deg.to_radians()),
        TableKind::Vert => rotation(Axis::X, phi_deg.to_radians()),
    };
    let up_bracket = table_turn * up_body;
    let gamma = up_bracket.y.clamp(-1.0, 1.0).asin();
    let beta = up_bracket.x.atan2(up_bracket.z);
    (gamma, beta)
}

/// Table 1 as the memo prints it (degrees): (mean horizontal, mean vertical,
/// amplitude, phase). macro expt holds the same numbers in radians.
pub const MEMO_TABLE1_DEG: [(&str, [f64; 4]); 3] = [
    ("yaw α", [0.0, 0.0, 0.47, 114.0]),
    ("roll β", [-0.06, 0.15, 0.61, -171.0]),
    ("pitch γ", [-0.19, -0.16, 0.12, -21.0]),
];

/// How far a recovered value may sit from the twin's, and why.
///
/// - Means: the gyro package's vertical reference "can be 0.2° or so off"
///   (memo; the twin draws a fixed 0.1-0.2° platform error per trial), and a
///   constant error cannot be told from a mean: 0.2°, plus 0.01° for noise
///   and quantisation.
/// - Amplitudes: white noise of 0.02-0.05 (°, °/s) over ~2000 samples gives
///   an amplitude error σ√(2/N) ≈ 0.0006-0.002° (σ/ω for the rate); the
///   1 % pitch-to-roll coupling and the platform error sit at the table
///   frequency and leak into the θ-fit at well under 0.005°: 0.01°.
/// - Phases: the macros' two-sample θ shift (0.667 s) exceeds the filter's
///   0.615 s delay at 0.12 Hz by 0.05 s, i.e. 2.2° of arm angle (MAGIC-NOTES
///   §6), plus a noise phase σ of 0.35° on the smallest (0.115°) amplitude: 4°.
pub const MEAN_TOLERANCE_DEG: f64 = 0.21;
pub const AMP_TOLERANCE_DEG: f64 = 0.01;
pub const PHASE_TOLERANCE_DEG: f64 = 4.0;

/// Mean, amplitude or phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    Mean,
    Amp,
    Phase,
}

impl Part {
    pub fn name(self) -> &'static str {
        match self {
            Part::Mean => "mean",
            Part::Amp => "amplitude",
            Part::Phase => "phase",
        }
    }
    pub fn tolerance_deg(self) -> f64 {
        match self {
            Part::Mean => MEAN_TOLERANCE_DEG,
            Part::Amp => AMP_TOLERANCE_DEG,
            Part::Phase => PHASE_TOLERANCE_DEG,
        }
    }
}

/// One row of the recovered Table 1, all in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct IncidentalRow {
    /// "yaw α", "roll β", "pitch γ".
    pub angle: &'static str,
    pub part: Part,
    pub table: TableKind,
    /// Table 1 as printed.
    pub memo_deg: f64,
    /// What the twin was simulated with (trial.toml; macro expt's numbers).
    pub simulated_deg: f64,
    pub recovered_deg: f64,
    /// What is added to `recovered_deg` to undo the biases known from the
    /// trial: the two-sample shift's excess over the filter delay (phases)
    /// and the gyro platform's vertical-reference error (means), both in
    /// trial.toml / armfit. Zero where nothing is known.
    pub correction_deg: f64,
    /// What the correction is, for the report.
    pub correction: String,
    /// Trial and method.
    pub source: String,
}

impl IncidentalRow {
    /// recovered − simulated (phases wrapped to ±180°).
    pub fn error_deg(&self) -> f64 {
        let d = self.recovered_deg - self.simulated_deg;
        if self.part == Part::Phase {
            wrap_deg(d)
        } else {
            d
        }
    }
    pub fn within_tolerance(&self) -> bool {
        self.error_deg().abs() <= self.part.tolerance_deg()
    }
    /// recovered + correction.
    pub fn corrected_deg(&self) -> f64 {
        let v = self.recovered_deg + self.correction_deg;
        if self.part == Part::Phase {
            wrap_deg(v)
        } else {
            v
        }
    }
    /// corrected − simulated (phases wrapped to ±180°).
    pub fn corrected_error_deg(&self) -> f64 {
        let d = self.corrected_deg() - self.simulated_deg;
        if self.part == Part::Phase {
            wrap_deg(d)
        } else {
            d
        }
    }
}

/// The macros shift θ by two 3 Hz samples (0.667 s) to meet the filtered
/// channels, but the Butterworth delays them by armfit's `filter_delay_s`;
/// the excess pairs each channel sample with the arm angle of 0.667 s −
/// delay after the motion it shows, so a fitted sin(θ − phase) comes out
/// with the phase low by ω0 × excess (°), which is added back.
pub fn shift_phase_bias_deg(t: &TrialResult) -> f64 {
    (t.omega0_rad_s * (2.0 / SAMPLE_HZ - t.filter_delay_s)).to_degrees()
}

/// Per part, what to add to the recovered value of angle `angle` (0 yaw,
/// 1 roll, 2 pitch) of trial `t`, and a description.
fn corrections(t: &TrialResult, angle: usize) -> [(f64, String); 3] {
    let phase = shift_phase_bias_deg(t);
    let phase_note = format!(
        "+{phase:.1}°: ω0 × (0.667 s shift − {:.3} s filter delay)",
        t.filter_delay_s
    );
    // The gimbals read case against platform (platformᵀ · body), so a
    // platform tilted by +e reads the case's angle − e: add e back.
    let key = match angle {
        1 => Some(("platform_roll_error_deg", "roll")),
        2 => Some(("platform_pitch_error_deg", "pitch")),
        _ => None,
    };
    let mean = key
        .and_then(|(k, what)| t.record.sensor.get(k).map(|e| (*e, what)))
        .map_or((0.0, String::new()), |(e, what)| {
            (
                e,
                format!("{e:+.3}°: the platform's {what} error (trial.toml)"),
            )
        });
    [mean, (0.0, String::new()), (phase, phase_note)]
}

fn memo_value(angle: usize, part: Part, table: TableKind) -> f64 {
    let v = MEMO_TABLE1_DEG[angle].1;
    match (part, table) {
        (Part::Mean, TableKind::Horiz) => v[0],
        (Part::Mean, TableKind::Vert) => v[1],
        (Part::Amp, _) => v[2],
        (Part::Phase, _) => v[3],
    }
}

/// Roll β and pitch γ from a gyro-package trial: the measured pitch (51) and
/// roll (52) turned back through the table angle (2), fitted against θ (1).
pub fn gyro_tilt_fits(t: &TrialResult) -> Result<(ThetaSinusoid, ThetaSinusoid), String> {
    let (theta, phi) = (t.require(1)?, t.require(2)?);
    let (pitch, roll) = (t.require(51)?, t.require(52)?);
    let (gamma, beta): (Vec<f64>, Vec<f64>) = pitch
        .iter()
        .zip(roll)
        .zip(phi)
        .map(|((p, r), f)| {
            let (g, b) = bracket_tilt(*p, *r, *f, t.def.table);
            (g.to_degrees(), b.to_degrees())
        })
        .unzip();
    let key = t.def.key;
    let gamma = fit_theta_sinusoid(theta, &gamma).map_err(|e| format!("{key}: pitch γ: {e}"))?;
    let beta = fit_theta_sinusoid(theta, &beta).map_err(|e| format!("{key}: roll β: {e}"))?;
    Ok((gamma, beta))
}

/// The Watson fit on the yawing table: rate (51) = s·(encoder rate, 9) +
/// c₀ + c₁ sin θ + c₂ cos θ, by least squares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WatsonFit {
    /// Measured rate per true rate (the nominal 3 °/s/V over the true scale).
    pub scale: f64,
    /// Incidental yaw α (deg) from (51 − s·9) / (s ω), integrated in θ.
    pub yaw: ThetaSinusoid,
    /// Rms of the rate residual after the rate, scale and yaw fit, °/s.
    pub residual_rms_deg_s: f64,
}

/// Incidental yaw from the Watson rate sensor on the yawing table.
pub fn watson_yaw_fit(t: &TrialResult) -> Result<WatsonFit, String> {
    let key = t.def.key;
    let (theta, rate) = (t.require(1)?, t.require(51)?);
    let (encoder_rate, speed) = (t.require(9)?, t.require(22)?);
    let (sin, cos): (Vec<f64>, Vec<f64>) = theta.iter().map(|v| v.to_radians().sin_cos()).unzip();
    let c = least_squares(
        &[
            encoder_rate.to_vec(),
            vec![1.0; theta.len()],
            sin.clone(),
            cos.clone(),
        ],
        rate,
    )
    .map_err(|e| format!("{key}: Watson rate fit: {e}"))?;
    let scale = c[0];
    if scale.abs() < 1e-6 {
        return Err(format!(
            "{key}: the Watson rate does not follow the encoder rate"
        ));
    }
    let residual_rms_deg_s = (rate
        .iter()
        .zip(encoder_rate)
        .zip(sin.iter().zip(&cos))
        .map(|((r, e), (s, k))| (r - c[0] * e - c[1] - c[2] * s - c[3] * k).powi(2))
        .sum::<f64>()
        / rate.len() as f64)
        .sqrt()
        / scale.abs();
    // dα/dθ = α̇/ω, ω = ω0 (1 + frame 22) (Eq. 6), in degrees per radian.
    let d_alpha: Vec<f64> = rate
        .iter()
        .zip(encoder_rate)
        .zip(speed)
        .map(|((r, e), f)| (r - scale * e) / (scale * t.omega0_rad_s * (1.0 + f)))
        .collect();
    let derivative =
        fit_theta_sinusoid(theta, &d_alpha).map_err(|e| format!("{key}: yaw α: {e}"))?;
    Ok(WatsonFit {
        scale,
        yaw: integrate_in_theta(&derivative),
        residual_rms_deg_s,
    })
}

#[allow(clippy::too_many_arguments)]
fn rows_for(
    angle: usize,
    table: TableKind,
    corrections: &[(f64, String); 3],
    fit: &ThetaSinusoid,
    simulated_rad: [f64; 3],
    parts: &[Part],
    source: &str,
) -> Vec<IncidentalRow> {
    parts
        .iter()
        .map(|&part| {
            let (sim, rec, i) = match part {
                Part::Mean => (simulated_rad[0].to_degrees(), fit.mean, 0),
                Part::Amp => (simulated_rad[1].to_degrees(), fit.amp, 1),
                Part::Phase => (simulated_rad[2], fit.phase_deg, 2),
            };
            IncidentalRow {
                angle: MEMO_TABLE1_DEG[angle].0,
                part,
                table,
                memo_deg: memo_value(angle, part, table),
                simulated_deg: sim,
                recovered_deg: rec,
                correction_deg: corrections[i].0,
                correction: corrections[i].1.clone(),
                source: source.to_string(),
            }
        })
        .collect()
}

/// Table 1 recovered: yaw α (amplitude, phase) from the Watson rate on the
/// yawing table, roll β and pitch γ (mean, amplitude, phase) from the gyro
/// package on both tables. Trials that are absent are skipped.
pub fn recover_table1(
    trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<Vec<IncidentalRow>, String> {
    use Part::*;
    let mut rows = Vec::new();
    if let Some(t) = trials.get("watson_h") {
        let fit = watson_yaw_fit(t)?;
        let i = &t.record.incidental;
        rows.extend(rows_for(
            0,
            t.def.table,
            &corrections(t, 0),
            &fit.yaw,
            [i.yaw_mean_rad, i.yaw_amp_rad, i.yaw_phase_deg],
            &[Amp, Phase],
            &format!(
                "{}: Watson rate − s·encoder rate, over ω, integrated in θ",
                t.def.key
            ),
        ));
    }
    for key in ["gyro_h", "gyro_v"] {
        let Some(t) = trials.get(key) else { continue };
        let (gamma, beta) = gyro_tilt_fits(t)?;
        let i = &t.record.incidental;
        let source = format!("{key}: gyro pitch 51 and roll 52, table angle undone");
        rows.extend(rows_for(
            1,
            t.def.table,
            &corrections(t, 1),
            &beta,
            [i.roll_mean_rad, i.roll_amp_rad, i.roll_phase_deg],
            &[Mean, Amp, Phase],
            &source,
        ));
        rows.extend(rows_for(
            2,
            t.def.table,
            &corrections(t, 2),
            &gamma,
            [i.pitch_mean_rad, i.pitch_amp_rad, i.pitch_phase_deg],
            &[Mean, Amp, Phase],
            &source,
        ));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::rotation::{attitude, body_to_lab};

    fn theta_grid(n: usize) -> Vec<f64> {
        // Uneven coverage, like a real arm: several turns, not a whole number.
        (0..n).map(|i| 17.0 + i as f64 * 7.3).collect()
    }

    #[test]
    fn recovers_a_closed_form_sinusoid() {
        let theta = theta_grid(500);
        for (mean, amp, phase) in [
            (-0.0011, 0.0106, -171.0),
            (-0.0033, 0.0020, -21.0),
            (0.0, 0.0082, 114.0),
            (2.5, 1.0, 180.0),
        ] {
            let y: Vec<f64> = theta
                .iter()
                .map(|t| mean + amp * (t - phase).to_radians().sin())
                .collect();
            let fit = fit_theta_sinusoid(&theta, &y).unwrap();
            assert!((fit.mean - mean).abs() < 1e-9, "{fit:?}");
            assert!((fit.amp - amp).abs() < 1e-9, "{fit:?}");
            assert!(wrap_deg(fit.phase_deg - phase).abs() < 1e-9, "{fit:?}");
            assert!(fit.rms_residual < 1e-12);
        }
    }

    #[test]
    fn the_integral_of_a_fitted_derivative_has_the_angles_phase() {
        let theta = theta_grid(400);
        let (amp, phase) = (0.0082f64, 114.0f64);
        let derivative: Vec<f64> = theta
            .iter()
            .map(|t| amp * (t - phase).to_radians().cos())
            .collect();
        let alpha = integrate_in_theta(&fit_theta_sinusoid(&theta, &derivative).unwrap());
        assert!((alpha.amp - amp).abs() < 1e-12);
        assert!(wrap_deg(alpha.phase_deg - phase).abs() < 1e-9, "{alpha:?}");
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        assert!(fit_theta_sinusoid(&[1.0, 2.0], &[1.0]).is_err());
        assert!(fit_theta_sinusoid(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]).is_err());
        // θ stuck at one angle: sin and cos are constants, the fit is singular.
        assert!(fit_theta_sinusoid(&[30.0; 10], &[1.0; 10]).is_err());
        let mut y = vec![0.0; 10];
        y[3] = f64::NAN;
        assert!(fit_theta_sinusoid(&theta_grid(10), &y).is_err());
        assert!(least_squares(&[], &[1.0]).is_err());
    }

    #[test]
    fn bracket_tilt_undoes_the_table_exactly() {
        // Build the sensor's attitude as the twin does: B = Rz(−α) Rx(γ) Ry(−β)
        // then the table; read pitch and roll; recover γ, β.
        let (alpha, gamma, beta) = (0.008, -0.004, 0.011);
        let bracket = body_to_lab(alpha, gamma, beta);
        for table in [TableKind::Horiz, TableKind::Vert] {
            for phi_deg in [-23.0f64, -5.0, 0.0, 12.0, 20.0] {
                let turn = match table {
                    TableKind::Horiz => rotation(Axis::Z, -phi_deg.to_radians()),
                    TableKind::Vert => rotation(Axis::X, phi_deg.to_radians()),
                };
                let (p, r, _) = attitude(&(bracket * turn));
                let (g, b) = bracket_tilt(p.to_degrees(), r.to_degrees(), phi_deg, table);
                assert!((g - gamma).abs() < 1e-12, "{table} {phi_deg}: γ {g}");
                assert!((b - beta).abs() < 1e-12, "{table} {phi_deg}: β {b}");
            }
        }
    }
}
