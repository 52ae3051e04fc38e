//! The sensors under test (MAGIC-NOTES §4): each turns the exact sensor
//! motion into the analog outputs, in the units the sensor's macro will
//! report (so the Watson's reads 3/3.18 of the true rate, the LSMP-2's 2 %
//! high), before the data system filters, samples and quantises them.

use super::calibration::{self, Calibration};
use super::constants::sensors as k;
use super::kinematics::SensorMotion;
use super::platform::PlatformWander;
use super::rotation::{attitude, body_to_lab};
use super::spec::{SensorKind, TableKind};
use crate::dsp::oscillator::{Oscillator, RunningOscillator};
use crate::dsp::DspError;
use std::collections::BTreeMap;

/// One recorded sensor channel: file, calibration and white-noise level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorChannel {
    pub file_name: &'static str,
    pub calibration: Calibration,
    /// White noise at the A/D, rms, in the macro's units.
    pub noise_rms: f64,
}

/// The channels each sensor's macro reads, in order.
pub fn sensor_channels(sensor: SensorKind) -> Vec<SensorChannel> {
    let ch = |file_name, calibration, noise_rms| SensorChannel {
        file_name,
        calibration,
        noise_rms,
    };
    match sensor {
        SensorKind::Gyro => vec![
            ch("pit.mg2", calibration::GYRO_PITCH, 0.02),
            ch("roll.mg2", calibration::GYRO_ROLL, 0.03),
            ch("faac.mg2", calibration::GYRO_FORE, 0.01),
            ch("laac.mg2", calibration::GYRO_LAT, 0.01),
            ch("vacc.mg2", calibration::GYRO_VERT, 0.01),
        ],
        SensorKind::Watson => vec![ch("rate.mg2", calibration::WATSON_RATE, 0.05)],
        SensorKind::Humino => vec![ch("inc.mg2", calibration::HUMINO_ANGLE, 0.02)],
        SensorKind::Schinc => vec![ch("inc.mg2", calibration::SCHINC_ANGLE, 0.02)],
        SensorKind::Schacc => vec![ch("faac.mg2", calibration::SCHACC_ACCEL, 0.005)],
    }
}

/// The gyro package's imperfect vertical reference: a tilt held through
/// the trial (drawn per trial) plus its wander (`rig::platform`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlatformError {
    pub pitch_error_deg: f64,
    pub roll_error_deg: f64,
    pub wander: PlatformWander,
}

impl PlatformError {
    /// The platform's (pitch, roll) error at `t_s`, degrees: held + wander.
    pub fn at_deg(&self, t_s: f64) -> (f64, f64) {
        let (p, r) = self.wander.at_deg(t_s);
        (self.pitch_error_deg + p, self.roll_error_deg + r)
    }

    /// trial.toml's keys for the platform (the same from either engine).
    pub fn insert_constants(&self, coupling: f64, out: &mut BTreeMap<String, f64>) {
        out.insert("platform_pitch_error_deg".into(), self.pitch_error_deg);
        out.insert("platform_roll_error_deg".into(), self.roll_error_deg);
        out.insert("platform_wander_tau_s".into(), self.wander.tau_s);
        out.insert("platform_wander_rms_deg".into(), self.wander.rms_deg());
        out.insert("pitch_to_roll_coupling".into(), coupling);
    }
}

/// A sensor with its internal state, run at the internal rate.
pub struct SensorModel {
    kind: SensorKind,
    table: TableKind,
    dynamics: Option<RunningOscillator>,
    platform: PlatformError,
    /// The trial clock of the step being made (the platform's wander).
    t_s: f64,
}

/// The second-order dynamics of the slow sensors (None: "fast", G within
/// 1 % and τ < 30 ms, memo section on Eqs. 12 and 13).
pub fn sensor_dynamics(kind: SensorKind) -> Option<Oscillator> {
    match kind {
        SensorKind::Humino => Some(Oscillator::from_ratio(
            k::HUMPHREY_INCLINOMETER_HZ,
            k::HUMPHREY_INCLINOMETER_DAMPING_RATIO,
        )),
        SensorKind::Schinc => Some(Oscillator {
            natural_rad_s: 2.0 * std::f64::consts::PI * k::SCHAEVITZ_INCLINOMETER_HZ,
            decay_per_s: k::SCHAEVITZ_INCLINOMETER_DECAY_PER_S,
        }),
        SensorKind::Schacc => Some(Oscillator::from_ratio(k::LSMP2_HZ, k::LSMP2_DAMPING_RATIO)),
        SensorKind::Gyro | SensorKind::Watson => None,
    }
}

impl SensorModel {
    pub fn new(
        kind: SensorKind,
        table: TableKind,
        platform: PlatformError,
        internal_hz: f64,
    ) -> Result<Self, DspError> {
        let dynamics = match sensor_dynamics(kind) {
            Some(osc) => Some(RunningOscillator::new(osc, internal_hz)?),
            None => None,
        };
        Ok(SensorModel {
            kind,
            table,
            dynamics,
            platform,
            t_s: 0.0,
        })
    }

    /// The sensor's true constants, for trial.toml.
    pub fn constants(&self) -> BTreeMap<String, f64> {
        let mut out = BTreeMap::new();
        if let Some(osc) = sensor_dynamics(self.kind) {
            out.insert("natural_rad_s".into(), osc.natural_rad_s);
            out.insert("decay_per_s".into(), osc.decay_per_s);
        }
        match self.kind {
            SensorKind::Gyro => {
                self.platform
                    .insert_constants(k::GYRO_PITCH_TO_ROLL, &mut out);
            }
            SensorKind::Watson => {
                out.insert("true_deg_s_per_v".into(), k::WATSON_TRUE_DEG_S_PER_V);
                out.insert("nominal_deg_s_per_v".into(), k::WATSON_NOMINAL_DEG_S_PER_V);
                out.insert(
                    "accel_leak_deg_s_per_m_s2".into(),
                    k::WATSON_ACCEL_LEAK_DEG_S_PER_M_S2,
                );
            }
            SensorKind::Schacc => {
                out.insert("true_v_per_g".into(), k::LSMP2_TRUE_V_PER_G);
                out.insert("nominal_v_per_g".into(), k::LSMP2_NOMINAL_V_PER_G);
            }
            SensorKind::Humino | SensorKind::Schinc => {}
        }
        out
    }

    /// Advances one internal step at trial time `t_s`; writes the outputs
    /// of [`sensor_channels`] (in that order) into `outputs`.
    pub fn step_at(&mut self, t_s: f64, motion: &SensorMotion, outputs: &mut [f64]) {
        self.t_s = t_s;
        self.step(motion, outputs);
    }

    /// [`SensorModel::step_at`] at the clock of the last step (the wander
    /// held where it was).
    pub fn step(&mut self, motion: &SensorMotion, outputs: &mut [f64]) {
        match self.kind {
            SensorKind::Gyro => self.gyro_package(motion, outputs),
            SensorKind::Watson => {
                let (pitch_rate, _, yaw_rate) = motion.sense_rates_rad_s();
                let sensed = match self.table {
                    TableKind::Horiz => yaw_rate,
                    TableKind::Vert => pitch_rate,
                }
                .to_degrees();
                let fore_accel = (motion.body_to_lab.transpose() * motion.acceleration_m_s2).y;
                let leak = k::WATSON_ACCEL_LEAK_DEG_S_PER_M_S2 * fore_accel;
                // Volts at the true scale, read back at the nominal one.
                outputs[0] =
                    (sensed + leak) / k::WATSON_TRUE_DEG_S_PER_V * k::WATSON_NOMINAL_DEG_S_PER_V;
            }
            SensorKind::Humino | SensorKind::Schinc => {
                // Eq. 13 (second of that number): I = φ + atan(ÿ/(g + z̈)),
                // exactly atan2 of the strapdown fore-aft and vertical forces.
                let f = motion.specific_force_strapdown();
                let pendulum_deg = f.fore.atan2(f.vert).to_degrees();
                outputs[0] = self.respond(pendulum_deg);
            }
            SensorKind::Schacc => {
                // Eq. 15: A = (a + g)·f̂, the strapdown fore-aft specific force.
                let sensed = self.respond(motion.specific_force_strapdown().fore);
                outputs[0] = sensed * k::LSMP2_TRUE_V_PER_G / k::LSMP2_NOMINAL_V_PER_G;
            }
        }
    }

    fn respond(&mut self, input: f64) -> f64 {
        match &mut self.dynamics {
            Some(osc) => osc.step(input),
            None => input,
        }
    }

    /// Accelerometers on a platform levelled (imperfectly) and yawed with the
    /// case; pitch and roll are the gimbal angles between case and platform.
    fn gyro_package(&mut self, motion: &SensorMotion, outputs: &mut [f64]) {
        let (pitch, _, yaw) = attitude(&motion.body_to_lab);
        let (pitch_error_deg, roll_error_deg) = self.platform.at_deg(self.t_s);
        let platform = body_to_lab(
            yaw,
            pitch_error_deg.to_radians(),
            roll_error_deg.to_radians() + k::GYRO_PITCH_TO_ROLL * pitch,
        );
        let force = platform.transpose() * motion.specific_force_lab();
        let (gimbal_pitch, gimbal_roll, _) = attitude(&(platform.transpose() * motion.body_to_lab));
        outputs[0] = gimbal_pitch.to_degrees();
        outputs[1] = gimbal_roll.to_degrees();
        outputs[2] = force.y;
        outputs[3] = force.x;
        outputs[4] = force.z;
    }
}
