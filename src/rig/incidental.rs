//! The bracket's incidental yaw α, roll β and pitch γ (Eq. 4, Table 1, macro
//! expt): each `mean + amp·sin(θ − phase)`, one cycle per arm turn, and the
//! sensor's offset r from the bracket shaft.

use super::constants::incidental as table1;
use super::spec::{SensorKind, TableKind};

/// One incidental angle, `mean + amp·sin(θ − phase)` (Eq. 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IncidentalAngle {
    pub mean_rad: f64,
    pub amp_rad: f64,
    pub phase_deg: f64,
}

impl IncidentalAngle {
    /// The angle and its first and second θ-derivatives, rad and rad/rad^k.
    pub fn value_and_derivatives(&self, theta_rad: f64) -> [f64; 3] {
        let (s, c) = (theta_rad - self.phase_deg.to_radians()).sin_cos();
        [
            self.mean_rad + self.amp_rad * s,
            self.amp_rad * c,
            -self.amp_rad * s,
        ]
    }
}

/// The incidental motion and sensor offset of one set-up (macro expt).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IncidentalMotion {
    pub yaw: IncidentalAngle,
    pub roll: IncidentalAngle,
    pub pitch: IncidentalAngle,
    /// rx: offset of the sensor from the bracket shaft, positive in −x, m.
    pub rx_m: f64,
    /// rz: offset up, m.
    pub rz_m: f64,
    /// Offset forward, m (0 in the memo's set-ups).
    pub fore_m: f64,
}

impl IncidentalMotion {
    /// Macro expt's table for this table and sensor.
    pub fn for_setup(table: TableKind, sensor: SensorKind) -> Self {
        let col = table.column();
        let (rx_m, rz_m) = if sensor.is_gyro_package() {
            table1::GYRO_OFFSET_M[col]
        } else {
            table1::SMALL_OFFSET_M[col]
        };
        IncidentalMotion {
            yaw: IncidentalAngle {
                mean_rad: table1::YAW_MEAN_RAD[col],
                amp_rad: table1::YAW_AMP_RAD,
                phase_deg: table1::YAW_PHASE_DEG,
            },
            roll: IncidentalAngle {
                mean_rad: table1::ROLL_MEAN_RAD[col],
                amp_rad: table1::ROLL_AMP_RAD,
                phase_deg: table1::ROLL_PHASE_DEG,
            },
            pitch: IncidentalAngle {
                mean_rad: table1::PITCH_MEAN_RAD[col],
                amp_rad: table1::PITCH_AMP_RAD,
                phase_deg: table1::PITCH_PHASE_DEG,
            },
            rx_m,
            rz_m,
            fore_m: 0.0,
        }
    }

    /// No incidental motion (for the cross-check against Eqs. 2 and 3).
    pub fn none(rx_m: f64, rz_m: f64) -> Self {
        let zero = IncidentalAngle {
            mean_rad: 0.0,
            amp_rad: 0.0,
            phase_deg: 0.0,
        };
        IncidentalMotion {
            yaw: zero,
            roll: zero,
            pitch: zero,
            rx_m,
            rz_m,
            fore_m: 0.0,
        }
    }
}
