//! The data system run over one trial: the rig's motion at the internal rate
//! (100 × the 3 Hz sampling), the sensor, the 6-pole 1.0 Hz Butterworth on
//! every channel but the arm angle, 3 Hz sampling, white noise, quantisation
//! and the occasional arm-angle sample caught in the encoder's fly-back.

use super::arm::ArmSpeedLaw;
use super::calibration;
use super::constants::{
    sensors as sensor_consts, ARM_RADIUS_M, FILTER_CORNER_HZ, FILTER_ORDER, SAMPLE_HZ,
};
use super::draws::{draw_parameters_for, rng, STREAM_NOISE};
use super::engine::{self, SensorTrialSpec};
use super::incidental::IncidentalMotion;
use super::kinematics::{RigGeometry, ShaftState};
use super::record::*;
use super::sensors::{sensor_channels, PlatformError, SensorModel};
use super::spec::TrialSpec;
use super::table::TableMotion;
use super::{RigError, Trial};
use crate::dsp::butterworth::LowPass;
use crate::dsp::delay::wrap_deg_360;

/// Kept at their old path: the data system's constants now live in `record`.
pub use super::record::{PREROLL_S, SUBSTEPS};

/// Draws the per-trial physical parameters from the seed.
fn draw_parameters(spec: &TrialSpec) -> (ArmSpeedLaw, f64, TableMotion, PlatformError) {
    draw_parameters_for(
        spec.seed,
        spec.arm_hz,
        spec.table_hz,
        spec.amplitude_deg,
        sensor_consts::GYRO_VERTICAL_ERROR_DEG,
    )
}

/// Runs the trial in memory: the memo sensor's shipped sensor file through
/// the sensor-file engine (`rig::engine`), which gives the same bytes as
/// [`run_builtin`].
pub fn run(spec: &TrialSpec) -> Result<Trial, RigError> {
    engine::run(&SensorTrialSpec::from_spec(spec))
}

/// The twin's built-in models of the memo's sensors (`rig::sensors`), as
/// they were before sensor files: the reference the shipped files are
/// tested against, byte for byte (tests/sensor_files.rs).
pub fn run_builtin(spec: &TrialSpec) -> Result<Trial, RigError> {
    spec.validate()?;
    let (arm, theta_start_rad, table, platform) = draw_parameters(spec);
    let incidental = IncidentalMotion::for_setup(spec.table, spec.sensor);
    let geometry = RigGeometry {
        radius_m: ARM_RADIUS_M,
        incidental,
        table: spec.table,
    };
    let internal_hz = SAMPLE_HZ * SUBSTEPS as f64;
    let step_s = 1.0 / internal_hz;
    let mut sensor = SensorModel::new(spec.sensor, spec.table, platform, internal_hz)?;
    let channels = sensor_channels(spec.sensor);
    let table_calibration = calibration::table_angle(spec.sensor);

    // Filtered channels: phi first, then the sensor's.
    let filtered_count = 1 + channels.len();
    let mut filters = (0..filtered_count)
        .map(|_| LowPass::new(FILTER_ORDER, FILTER_CORNER_HZ, internal_hz))
        .collect::<Result<Vec<_>, _>>()?;
    let mut analog = vec![0.0; filtered_count];
    let mut sampled: Vec<Vec<f64>> = vec![Vec::with_capacity(spec.points); filtered_count];
    let mut arm_angle_deg = Vec::with_capacity(spec.points);
    let mut truth = Vec::with_capacity(spec.points);

    let preroll_steps = (PREROLL_S * internal_hz).round() as usize;
    let total_steps = preroll_steps + (spec.points - 1) * SUBSTEPS + 1;
    let mut theta_rad = theta_start_rad;
    for step in 0..total_steps {
        let t_s = (step as f64 - preroll_steps as f64) * step_s;
        // sin θ and cos θ once, for the speed law and the kinematics.
        let sin_cos_theta = theta_rad.sin_cos();
        let (omega_rad_s, theta_accel_rad_s2) = arm.omega_and_acceleration_from(sin_cos_theta);
        let (phi_rad, phi_rate_rad_s, phi_accel_rad_s2) = table.angle_rate_acceleration(t_s);
        let state = ShaftState {
            theta_rad,
            omega_rad_s,
            theta_accel_rad_s2,
            phi_rad,
            phi_rate_rad_s,
            phi_accel_rad_s2,
        };
        let motion = geometry.motion_from(&state, sin_cos_theta);
        analog[0] = phi_rad.to_degrees();
        sensor.step_at(t_s, &motion, &mut analog[1..]);
        for (value, filter) in analog.iter_mut().zip(filters.iter_mut()) {
            *value = filter.step(*value);
        }
        if step >= preroll_steps && (step - preroll_steps).is_multiple_of(SUBSTEPS) {
            for (column, value) in sampled.iter_mut().zip(&analog) {
                column.push(*value);
            }
            let theta_deg = wrap_deg_360(theta_rad.to_degrees());
            arm_angle_deg.push(theta_deg);
            truth.push(truth_row(t_s, theta_deg, phi_rad, &motion));
        }
        theta_rad = arm.rk4_step_from(theta_rad, omega_rad_s, step_s);
    }

    // White noise at the A/D, then quantisation through each macro's inverse calibration.
    let mut noise_rng = rng(spec.seed, STREAM_NOISE);
    let mut recorder = Recorder::default();
    recorder.encoders(
        &arm_angle_deg,
        &sampled[0],
        table_calibration,
        &mut noise_rng,
    );
    for (channel, values) in channels.iter().zip(&sampled[1..]) {
        let (quantity, units) = channel_quantity(channel.file_name, spec);
        recorder.record(
            channel.file_name,
            quantity,
            units,
            true,
            channel.calibration,
            values,
            channel.noise_rms * spec.noise_scale,
            &mut noise_rng,
        );
    }

    let Recorder {
        records: channel_records,
        mut outputs,
    } = recorder;
    let flyback = plant_flybacks(spec.seed, &mut outputs[0].counts, &arm_angle_deg);
    let record = TrialRecord {
        format: TRIAL_FORMAT.to_string(),
        // The one conversion of the set-up's fields: through the sensor-file
        // spec the engine records (the same `[spec]`, byte for byte).
        spec: (&SensorTrialSpec::from_spec(spec)).into(),
        arm: ArmRecord::new(&arm, theta_start_rad, arm_angle_deg[0]),
        table: TableRecord::from(&table),
        incidental: IncidentalRecord::from(&incidental),
        sensor: sensor.constants(),
        data_system: DataSystemRecord::memo(internal_hz),
        flyback,
        channels: channel_records,
        logger: None,
    };
    Ok(Trial {
        record,
        channels: outputs,
        truth,
        truth_frd: Vec::new(),
        logs: Vec::new(),
    })
}

fn channel_quantity(file: &str, spec: &TrialSpec) -> (&'static str, &'static str) {
    use super::spec::SensorKind::*;
    match (spec.sensor, file) {
        (Gyro, "pit.mg2") => ("gimbal pitch, nose-up", "deg"),
        (Gyro, "roll.mg2") => ("gimbal roll, starboard-up", "deg"),
        (Gyro, "faac.mg2") => (
            "platform fore-aft specific force (mean removed by readrig)",
            "m/s2",
        ),
        (Gyro, "laac.mg2") => (
            "platform lateral specific force (mean removed by readrig)",
            "m/s2",
        ),
        (Gyro, "vacc.mg2") => (
            "platform vertical specific force (mean set to g by readrig)",
            "m/s2",
        ),
        (Watson, _) => (
            "angular rate about the sense axis, at the nominal 3 deg/s/V",
            "deg/s",
        ),
        (Humino, _) | (Schinc, _) => ("inclinometer angle, bow-up", "deg"),
        (Schacc, _) => (
            "strapdown fore-aft specific force, at the nominal 2.50 V/g",
            "m/s2",
        ),
        _ => ("", ""),
    }
}
