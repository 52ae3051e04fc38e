//! Exact kinematics of the sensor (the ground truth for macro `accs`): full
//! rotation matrices, no small-angle approximations. The bracket shaft is at
//! (0, R sin θ, R cos θ) (Eq. 1); the incidental rotations act about that
//! shaft (memo text before Eq. 5), so the sensor is at c(θ) + B(θ) r with
//! B = Rz(−α) Rx(γ) Ry(−β) and r = (−rx, 0, rz); the table then turns the
//! sensor by φ about its own z (horizontal table, yaw) or x (vertical, pitch).
//! Position depends on θ alone, so a = P''(θ) ω² + P'(θ) θ̈ (Eq. 9) exactly,
//! with P', P'' from analytic derivatives of the rotation matrices.

use super::constants::GRAVITY_M_S2;
use super::incidental::IncidentalMotion;
use super::rotation::{attitude, rotation_with_derivatives, Axis};
use super::spec::TableKind;
use nalgebra::{Matrix3, Vector3};

/// The rig's geometry for one set-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigGeometry {
    pub radius_m: f64,
    pub incidental: IncidentalMotion,
    pub table: TableKind,
}

/// The two shaft angles and their time derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShaftState {
    pub theta_rad: f64,
    pub omega_rad_s: f64,
    pub theta_accel_rad_s2: f64,
    pub phi_rad: f64,
    pub phi_rate_rad_s: f64,
    pub phi_accel_rad_s2: f64,
}

/// The sensor's exact motion at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorMotion {
    /// Sensor centre in the lab frame, m.
    pub position_m: Vector3<f64>,
    /// Its acceleration in the lab frame, m/s².
    pub acceleration_m_s2: Vector3<f64>,
    /// Sensor (body) axes to lab axes.
    pub body_to_lab: Matrix3<f64>,
    /// Angular velocity in body axes (right-handed about x, y, z), rad/s.
    pub body_rate_rad_s: Vector3<f64>,
}

/// Specific force components along (fore-aft, lateral, vertical), m/s².
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForeLatVert {
    pub fore: f64,
    pub lat: f64,
    pub vert: f64,
}

impl ForeLatVert {
    fn from_xyz(v: Vector3<f64>) -> Self {
        ForeLatVert {
            fore: v.y,
            lat: v.x,
            vert: v.z,
        }
    }
}

impl SensorMotion {
    /// f = a + g ẑ in the lab frame (what an accelerometer feels).
    pub fn specific_force_lab(&self) -> Vector3<f64> {
        self.acceleration_m_s2 + Vector3::z() * GRAVITY_M_S2
    }

    /// Specific force in the strapdown sensor frame.
    pub fn specific_force_strapdown(&self) -> ForeLatVert {
        ForeLatVert::from_xyz(self.body_to_lab.transpose() * self.specific_force_lab())
    }

    /// Specific force in the level frame yawed by the sensor's heading (an
    /// ideal gyro-stabilised platform).
    pub fn specific_force_level(&self) -> ForeLatVert {
        let (_, _, yaw) = self.attitude_rad();
        let heading = super::rotation::rotation(Axis::Z, -yaw);
        ForeLatVert::from_xyz(heading.transpose() * self.specific_force_lab())
    }

    /// (pitch, roll, yaw), rad.
    pub fn attitude_rad(&self) -> (f64, f64, f64) {
        attitude(&self.body_to_lab)
    }

    /// Rates about the sense axes in the memo's sign conventions:
    /// (pitch rate about lateral x, roll rate about fore-aft y, yaw rate about
    /// vertical z), rad/s; positive bow-up, starboard-up, bow-to-starboard.
    pub fn sense_rates_rad_s(&self) -> (f64, f64, f64) {
        let w = self.body_rate_rad_s;
        (w.x, -w.y, -w.z)
    }
}

/// B(θ), B'(θ), B''(θ) for the incidental rotation B = Rz(−α) Rx(γ) Ry(−β).
fn incidental_rotation(incidental: &IncidentalMotion, theta_rad: f64) -> [Matrix3<f64>; 3] {
    // Each factor M(ψ(θ)): M' = M_ψ ψ', M'' = M_ψψ ψ'² + M_ψ ψ''.
    let factor = |axis: Axis, angle: [f64; 3], sign: f64| {
        let [psi, dpsi, ddpsi] = angle.map(|v| sign * v);
        let [m, m1, m2] = rotation_with_derivatives(axis, psi);
        [m, m1 * dpsi, m2 * dpsi * dpsi + m1 * ddpsi]
    };
    let [a, a1, a2] = factor(
        Axis::Z,
        incidental.yaw.value_and_derivatives(theta_rad),
        -1.0,
    );
    let [b, b1, b2] = factor(
        Axis::X,
        incidental.pitch.value_and_derivatives(theta_rad),
        1.0,
    );
    let [c, c1, c2] = factor(
        Axis::Y,
        incidental.roll.value_and_derivatives(theta_rad),
        -1.0,
    );
    let r0 = a * b * c;
    let r1 = a1 * b * c + a * b1 * c + a * b * c1;
    let r2 = a2 * b * c + a * b2 * c + a * b * c2 + (a1 * b1 * c + a1 * b * c1 + a * b1 * c1) * 2.0;
    [r0, r1, r2]
}

/// The table's rotation T(φ) and dT/dφ.
fn table_rotation(table: TableKind, phi_rad: f64) -> [Matrix3<f64>; 2] {
    match table {
        // Yaw φ, bow to starboard positive: −φ about z.
        TableKind::Horiz => {
            let [t, t1, _] = rotation_with_derivatives(Axis::Z, -phi_rad);
            [t, -t1]
        }
        // Pitch φ, bow up positive: +φ about x.
        TableKind::Vert => {
            let [t, t1, _] = rotation_with_derivatives(Axis::X, phi_rad);
            [t, t1]
        }
    }
}

impl RigGeometry {
    fn offset(&self) -> Vector3<f64> {
        Vector3::new(
            -self.incidental.rx_m,
            self.incidental.fore_m,
            self.incidental.rz_m,
        )
    }

    /// Sensor position P(θ), m.
    pub fn position_m(&self, theta_rad: f64) -> Vector3<f64> {
        let (s, c) = theta_rad.sin_cos();
        let bracket = Vector3::new(0.0, self.radius_m * s, self.radius_m * c);
        bracket + incidental_rotation(&self.incidental, theta_rad)[0] * self.offset()
    }

    /// Sensor body-to-lab matrix at (θ, φ).
    pub fn body_to_lab(&self, theta_rad: f64, phi_rad: f64) -> Matrix3<f64> {
        incidental_rotation(&self.incidental, theta_rad)[0] * table_rotation(self.table, phi_rad)[0]
    }

    /// The sensor's exact motion for the given shaft state.
    pub fn motion(&self, state: &ShaftState) -> SensorMotion {
        self.motion_from(state, state.theta_rad.sin_cos())
    }

    /// [`RigGeometry::motion`] with (sin θ, cos θ) of `state.theta_rad`
    /// already known (the simulation has them from the arm's speed law).
    pub fn motion_from(&self, state: &ShaftState, (s, c): (f64, f64)) -> SensorMotion {
        let inc = &self.incidental;
        let theta = state.theta_rad;
        // Angles of B = Rz(ψa) Rx(ψb) Ry(ψc) and their θ-derivatives.
        let psi_a = inc.yaw.value_and_derivatives(theta).map(|v| -v);
        let psi_b = inc.pitch.value_and_derivatives(theta);
        let psi_c = inc.roll.value_and_derivatives(theta).map(|v| -v);
        let [a0, a1, a2] = rotation_with_derivatives(Axis::Z, psi_a[0]);
        let [b0, b1, b2] = rotation_with_derivatives(Axis::X, psi_b[0]);
        let [c0, c1, c2] = rotation_with_derivatives(Axis::Y, psi_c[0]);
        // (M(ψ(θ)) v(θ))' and '' by the chain and product rules, as vectors.
        let apply = |m: [Matrix3<f64>; 3], psi: [f64; 3], v: [Vector3<f64>; 3]| {
            let [m0, m1, m2] = m;
            let m1v0 = m1 * v[0];
            [
                m0 * v[0],
                m1v0 * psi[1] + m0 * v[1],
                m2 * v[0] * (psi[1] * psi[1])
                    + m1v0 * psi[2]
                    + m1 * v[1] * (2.0 * psi[1])
                    + m0 * v[2],
            ]
        };
        let r = [self.offset(), Vector3::zeros(), Vector3::zeros()];
        let offset = apply(
            [a0, a1, a2],
            psi_a,
            apply([b0, b1, b2], psi_b, apply([c0, c1, c2], psi_c, r)),
        );
        let radius = self.radius_m;
        let position_m = Vector3::new(0.0, radius * s, radius * c) + offset[0];
        let dp = Vector3::new(0.0, radius * c, -radius * s) + offset[1];
        let ddp = Vector3::new(0.0, -radius * s, -radius * c) + offset[2];
        // Eq. 9 without its approximations: d²P/dt² = P'' ω² + P' θ̈.
        let acceleration_m_s2 =
            ddp * (state.omega_rad_s * state.omega_rad_s) + dp * state.theta_accel_rad_s2;
        let [t0, _] = table_rotation(self.table, state.phi_rad);
        let body_to_lab = a0 * b0 * c0 * t0;
        // Body rate: each factor's rate about its own axis, carried to body axes.
        let (table_axis, table_rate) = match self.table {
            TableKind::Horiz => (Vector3::z(), -state.phi_rate_rad_s),
            TableKind::Vert => (Vector3::x(), state.phi_rate_rad_s),
        };
        let w = state.omega_rad_s;
        let tc = (c0 * t0).transpose();
        let body_rate_rad_s = tc * (b0.transpose() * Vector3::z()) * (psi_a[1] * w)
            + tc * Vector3::x() * (psi_b[1] * w)
            + t0.transpose() * Vector3::y() * (psi_c[1] * w)
            + table_axis * table_rate;
        SensorMotion {
            position_m,
            acceleration_m_s2,
            body_to_lab,
            body_rate_rad_s,
        }
    }
}
