//! The affine calibrations the memo's macros apply to counts, and their
//! inverses, which the rig uses to turn physical values into counts so that
//! each macro recovers physical units: value = (D + offset_counts) ·
//! units_per_count + added.

use super::constants::{calibration as cal, ARM_ENCODER_LIMIT, GRAVITY_M_S2};
use super::spec::SensorKind;
use serde::{Deserialize, Serialize};

/// One channel's calibration as its macro applies it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    pub offset_counts: f64,
    pub units_per_count: f64,
    pub added: f64,
}

impl Calibration {
    const fn new(offset_counts: f64, units_per_count: f64, added: f64) -> Self {
        Calibration {
            offset_counts,
            units_per_count,
            added,
        }
    }

    /// Physical value → (unrounded) counts: the inverse of the macro.
    pub fn to_counts(&self, value: f64) -> f64 {
        (value - self.added) / self.units_per_count - self.offset_counts
    }

    /// Counts → physical value, as the macro computes it (before any mean removal).
    pub fn to_value(&self, counts: f64) -> f64 {
        (counts + self.offset_counts) * self.units_per_count + self.added
    }
}

/// roti.mg2: "multc 1 -360/limit 1; addc 1 360 1", θ = 360 − 360·D/limit.
pub const ARM_ANGLE: Calibration = Calibration::new(0.0, -360.0 / ARM_ENCODER_LIMIT, 360.0);

/// phi.mg2 for this sensor's macro (readrig and watson read yaw; humino and
/// schinc pitch; schacc "pitch or yaw").
pub fn table_angle(sensor: SensorKind) -> Calibration {
    match sensor {
        SensorKind::Gyro | SensorKind::Watson => {
            Calibration::new(cal::YAW_OFFSET_COUNTS, cal::YAW_DEG_PER_COUNT, 0.0)
        }
        SensorKind::Humino | SensorKind::Schinc => Calibration::new(
            0.0,
            1.0 / cal::TABLE_COUNTS_PER_DEG,
            cal::INCLINOMETER_TABLE_OFFSET_DEG,
        ),
        SensorKind::Schacc => Calibration::new(
            0.0,
            1.0 / cal::TABLE_COUNTS_PER_DEG,
            cal::ACCELEROMETER_TABLE_OFFSET_DEG,
        ),
    }
}

/// gyro pit.mg2, degrees nose-up.
pub const GYRO_PITCH: Calibration = Calibration::new(
    cal::GYRO_PITCH_OFFSET_COUNTS,
    cal::GYRO_PITCH_DEG_PER_COUNT,
    0.0,
);
/// gyro roll.mg2, degrees starboard-up.
pub const GYRO_ROLL: Calibration = Calibration::new(
    cal::GYRO_ROLL_OFFSET_COUNTS,
    cal::GYRO_ROLL_DEG_PER_COUNT,
    0.0,
);
/// gyro faac.mg2, m/s² forward (the macro then removes the mean).
pub const GYRO_FORE: Calibration = Calibration::new(
    cal::GYRO_FORE_OFFSET_COUNTS,
    cal::GYRO_FORE_M_S2_PER_COUNT,
    0.0,
);
/// gyro laac.mg2, m/s² to starboard (mean removed by the macro).
pub const GYRO_LAT: Calibration = Calibration::new(
    cal::GYRO_LAT_OFFSET_COUNTS,
    cal::GYRO_LAT_M_S2_PER_COUNT,
    0.0,
);
/// gyro vacc.mg2, m/s² up: the macro removes the mean count, scales and adds
/// g, so counts are written with zero meaning g.
pub const GYRO_VERT: Calibration =
    Calibration::new(0.0, cal::GYRO_VERT_M_S2_PER_COUNT, GRAVITY_M_S2);
/// watson rate.mg2, deg/s at the nominal 3 °/s/V.
pub const WATSON_RATE: Calibration =
    Calibration::new(cal::WATSON_OFFSET_COUNTS, cal::WATSON_DEG_S_PER_COUNT, 0.0);
/// humino inc.mg2, degrees.
pub const HUMINO_ANGLE: Calibration =
    Calibration::new(cal::HUMINO_OFFSET_COUNTS, cal::HUMINO_DEG_PER_COUNT, 0.0);
/// schinc inc.mg2, degrees.
pub const SCHINC_ANGLE: Calibration =
    Calibration::new(cal::SCHINC_OFFSET_COUNTS, cal::SCHINC_DEG_PER_COUNT, 0.0);
/// schacc faac.mg2, m/s² at the nominal 2.50 V/g.
pub const SCHACC_ACCEL: Calibration =
    Calibration::new(cal::SCHACC_OFFSET_COUNTS, cal::SCHACC_M_S2_PER_COUNT, 0.0);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverses_round_trip_and_arm_angle_runs_backwards() {
        for c in [
            ARM_ANGLE,
            GYRO_PITCH,
            GYRO_VERT,
            WATSON_RATE,
            SCHINC_ANGLE,
            table_angle(SensorKind::Schacc),
        ] {
            assert!((c.to_value(c.to_counts(1.234)) - 1.234).abs() < 1e-12);
        }
        assert!((ARM_ANGLE.to_counts(0.0) - 4092.0).abs() < 1e-12);
        assert!((ARM_ANGLE.to_counts(90.0) - 3069.0).abs() < 1e-9);
    }
}
