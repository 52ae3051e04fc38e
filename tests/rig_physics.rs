//! The rig's exact kinematics against the memo's ideal-rig equations (Eqs. 2
//! and 3, with the overall minus sign and gravity) and against a second,
//! independent method (finite differences of position and orientation).

use magic::rig::arm::ArmSpeedLaw;
use magic::rig::constants::{ARM_RADIUS_M, GRAVITY_M_S2};
use magic::rig::incidental::IncidentalMotion;
use magic::rig::kinematics::{RigGeometry, ShaftState};
use magic::rig::rotation::unskew;
use magic::rig::table::TableMotion;
use magic::rig::{SensorKind, TableKind};

fn ideal(table: TableKind) -> RigGeometry {
    RigGeometry {
        radius_m: ARM_RADIUS_M,
        incidental: IncidentalMotion::none(0.148, 0.020),
        table,
    }
}

#[test]
fn ideal_rig_gives_eq2_and_eq3_plus_gravity() {
    let omega = 0.74;
    let rw2 = ARM_RADIUS_M * omega * omega;
    let g = GRAVITY_M_S2;
    for &theta in &[0.0, 0.4, 1.9, 3.3, 5.5] {
        for &phi in &[-0.35, 0.0, 0.2, 0.4] {
            let state = ShaftState {
                theta_rad: theta,
                omega_rad_s: omega,
                theta_accel_rad_s2: 0.0,
                phi_rad: phi,
                phi_rate_rad_s: 0.3,
                phi_accel_rad_s2: -0.1,
            };
            let (s, c) = theta.sin_cos();
            let (sp, cp) = phi.sin_cos();
            // Eq. 2, yawing table.
            let f = ideal(TableKind::Horiz)
                .motion(&state)
                .specific_force_strapdown();
            assert!((f.lat - rw2 * s * sp).abs() < 1e-9);
            assert!((f.fore - (-rw2 * s * cp)).abs() < 1e-9);
            assert!((f.vert - (-rw2 * c + g)).abs() < 1e-9);
            // Eq. 3 with its minus sign, pitching table, plus gravity seen pitched.
            let f = ideal(TableKind::Vert)
                .motion(&state)
                .specific_force_strapdown();
            assert!(f.lat.abs() < 1e-9);
            assert!((f.fore - (-rw2 * (s * cp + c * sp) + g * sp)).abs() < 1e-9);
            assert!((f.vert - (-rw2 * (-s * sp + c * cp) + g * cp)).abs() < 1e-9);
        }
    }
}

fn trial_law() -> ArmSpeedLaw {
    let mut a = [0.0; 8];
    let mut b = [0.0; 8];
    for n in 0..8 {
        a[n] = 0.018 / (n + 1) as f64 * if n % 3 == 0 { 1.0 } else { -1.0 };
        b[n] = -0.012 / (n + 1) as f64;
    }
    ArmSpeedLaw {
        omega0_rad_s: 2.0 * std::f64::consts::PI * 0.12,
        a,
        b,
    }
}

/// θ at time offset `dt_s` from θ0, by RK4 with a fine step.
fn theta_after(law: &ArmSpeedLaw, theta0: f64, dt_s: f64) -> f64 {
    let steps = 2000;
    let mut theta = theta0;
    for _ in 0..steps {
        theta = law.rk4_step(theta, dt_s / steps as f64);
    }
    theta
}

#[test]
fn acceleration_and_rates_match_finite_differences() {
    let law = trial_law();
    let table_motion = TableMotion {
        amplitude_deg: 20.0,
        frequency_hz: 0.16,
        phase_deg: 30.0,
        harmonic2_ratio: 0.015,
        harmonic2_phase_deg: -60.0,
    };
    let h = 0.01;
    for table in [TableKind::Horiz, TableKind::Vert] {
        for sensor in [SensorKind::Gyro, SensorKind::Schinc] {
            let geometry = RigGeometry {
                radius_m: ARM_RADIUS_M,
                incidental: IncidentalMotion::for_setup(table, sensor),
                table,
            };
            for &(theta0, t0) in &[(0.3, 1.0), (2.2, 7.3), (4.9, 12.0)] {
                let (omega, accel) = law.omega_and_acceleration(theta0);
                let (phi, phi_rate, phi_accel) = table_motion.angle_rate_acceleration(t0);
                let state = ShaftState {
                    theta_rad: theta0,
                    omega_rad_s: omega,
                    theta_accel_rad_s2: accel,
                    phi_rad: phi,
                    phi_rate_rad_s: phi_rate,
                    phi_accel_rad_s2: phi_accel,
                };
                let motion = geometry.motion(&state);
                let thetas: Vec<f64> = [-2.0, -1.0, 0.0, 1.0, 2.0]
                    .iter()
                    .map(|k| theta_after(&law, theta0, k * h))
                    .collect();
                let p: Vec<_> = thetas.iter().map(|&t| geometry.position_m(t)).collect();
                // Fourth-order central second difference.
                let numeric =
                    (-p[0] + p[1] * 16.0 - p[2] * 30.0 + p[3] * 16.0 - p[4]) / (12.0 * h * h);
                let error = (numeric - motion.acceleration_m_s2).norm();
                assert!(
                    error < 1e-7,
                    "{table:?} {sensor:?} θ={theta0}: acceleration off by {error:e}"
                );
                assert!((geometry.position_m(theta0) - motion.position_m).norm() < 1e-15);
                // Angular velocity: Ω× = Rᵀ dR/dt by central difference.
                let orientation = |k: usize, dt: f64| {
                    geometry.body_to_lab(thetas[k], table_motion.angle_rate_acceleration(t0 + dt).0)
                };
                let r_dot = (orientation(3, h) - orientation(1, -h)) / (2.0 * h);
                let numeric_rate = unskew(&(motion.body_to_lab.transpose() * r_dot));
                let rate_error = (numeric_rate - motion.body_rate_rad_s).norm();
                assert!(rate_error < 1e-5, "rate off by {rate_error:e}");
            }
        }
    }
}

#[test]
fn incidental_angles_reach_the_sensor_attitude() {
    // Arm at θ = phase + 90°: each angle at mean + amplitude (Table 1 / macro expt).
    let geometry = RigGeometry {
        radius_m: ARM_RADIUS_M,
        incidental: IncidentalMotion::for_setup(TableKind::Horiz, SensorKind::Gyro),
        table: TableKind::Horiz,
    };
    let inc = geometry.incidental;
    let theta = (inc.pitch.phase_deg + 90.0).to_radians();
    let r = geometry.body_to_lab(theta, 0.0);
    let (pitch, _, _) = magic::rig::rotation::attitude(&r);
    let expected = inc.pitch.mean_rad + inc.pitch.amp_rad;
    // Yaw and roll are small, so pitch extraction is within their product.
    assert!((pitch - expected).abs() < 2e-4, "{pitch} vs {expected}");
}

/// `magic::dsp::allan::allan` (the overlapping Allan deviation the rig's
/// noise models are checked with) against allantools' `oadev` on the same
/// 2000-sample series at the same octave averaging times:
/// tests/fixtures/allan/oadev_2000.txt, made by make_oadev.py beside it.
/// Both evaluate the same sums in binary64 from the same values; allantools
/// integrates without removing the mean and sums in another order, so they
/// agree to rounding (measured: within 1e-12 relative), asserted at 1e-9.
#[test]
fn allan_matches_allantools_oadev() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/allan/oadev_2000.txt"
    ))
    .expect("the fixture");
    let mut section = "";
    let (mut rate, mut want, mut data) = (0.0, Vec::new(), Vec::new());
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("# rate ") {
            rate = rest.parse::<f64>().unwrap();
        } else if let Some(rest) = line.strip_prefix("# ") {
            section = if rest.starts_with("tau") {
                "tau"
            } else if rest == "data" {
                "data"
            } else {
                ""
            };
        } else if section == "tau" {
            let (t, d) = line.split_once(' ').unwrap();
            want.push((t.parse::<f64>().unwrap(), d.parse::<f64>().unwrap()));
        } else if section == "data" {
            data.push(line.parse::<f64>().unwrap());
        }
    }
    assert_eq!(data.len(), 2000);
    let got = magic::dsp::allan::allan(&data, 1.0 / rate).expect("allan");
    assert_eq!(got.tau.len(), want.len(), "taus {:?}", got.tau);
    for ((t, d), (wt, wd)) in got.tau.iter().zip(&got.adev).zip(&want) {
        assert!((t - wt).abs() < 1e-12, "tau {t} vs {wt}");
        assert!(
            (d - wd).abs() <= 1e-9 * wd,
            "oadev at {t} s: {d} vs allantools {wd}"
        );
    }
}
