//! The data system run over one trial: the rig's motion at the internal rate
//! (100 × the 3 Hz sampling), the sensor, the 6-pole 1.0 Hz Butterworth on
//! every channel but the arm angle, 3 Hz sampling, white noise, quantisation
//! and the occasional arm-angle sample caught in the encoder's fly-back.

use super::arm::ArmSpeedLaw;
use super::calibration::{self, Calibration};
use super::constants::{
    sensors as sensor_consts, ARM_HARMONICS, ARM_RADIUS_M, FILTER_CORNER_HZ, FILTER_ORDER,
    SAMPLE_HZ,
};
use super::incidental::IncidentalMotion;
use super::kinematics::{RigGeometry, ShaftState};
use super::record::*;
use super::sensors::{sensor_channels, PlatformError, SensorModel};
use super::spec::TrialSpec;
use super::table::TableMotion;
use super::{ChannelData, RigError, Trial};
use crate::dsp::butterworth::LowPass;
use crate::dsp::delay::wrap_deg_360;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Internal steps per 3 Hz sample (300 Hz internal rate).
pub const SUBSTEPS: usize = 100;
/// Simulated time before the first sample, so filters and sensors settle.
pub const PREROLL_S: f64 = 20.0;

/// Independent random streams, so that e.g. the noise level never changes
/// the arm's coefficients.
pub(super) const STREAM_PARAMETERS: u64 = 1;
pub(super) const STREAM_NOISE: u64 = 2;
pub(super) const STREAM_FLYBACK: u64 = 3;

pub(super) fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// Standard normal deviate (Box-Muller).
pub(super) fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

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

/// The same draws for any sensor: `vertical_error_deg` bounds the gyro
/// platform's error (drawn whether or not the sensor has a platform, so the
/// stream is the same for every sensor).
pub(super) fn draw_parameters_for(
    seed: u64,
    arm_hz: f64,
    table_hz: f64,
    amplitude_deg: f64,
    vertical_error_deg: f64,
) -> (ArmSpeedLaw, f64, TableMotion, PlatformError) {
    let mut rng = rng(seed, STREAM_PARAMETERS);
    let mut a = [0.0; ARM_HARMONICS];
    let mut b = [0.0; ARM_HARMONICS];
    for n in 0..ARM_HARMONICS {
        // "a and b are the Fourier coefficients (<<1)": |a_n|, |b_n| ≤ 0.02/n.
        let bound = 0.02 / (n + 1) as f64;
        a[n] = rng.gen_range(-bound..bound);
        b[n] = rng.gen_range(-bound..bound);
    }
    let arm = ArmSpeedLaw {
        omega0_rad_s: 2.0 * PI * arm_hz,
        a,
        b,
    };
    let theta_start_rad = rng.gen_range(0.0..2.0 * PI);
    let table = TableMotion {
        amplitude_deg,
        frequency_hz: table_hz,
        phase_deg: rng.gen_range(-180.0..180.0),
        // Fig. 5: one sharp peak; the linkage adds a 1-2 % second harmonic.
        harmonic2_ratio: rng.gen_range(0.01..0.02),
        harmonic2_phase_deg: rng.gen_range(-180.0..180.0),
    };
    let error_deg = vertical_error_deg * rng.gen_range(0.5..1.0);
    let direction: f64 = rng.gen_range(0.0..2.0 * PI);
    let platform = PlatformError {
        pitch_error_deg: error_deg * direction.cos(),
        roll_error_deg: error_deg * direction.sin(),
    };
    (arm, theta_start_rad, table, platform)
}

/// Runs the trial in memory: the memo sensor's shipped sensor file through
/// the sensor-file engine (`rig::engine`), which gives the same bytes as
/// [`run_builtin`].
pub fn run(spec: &TrialSpec) -> Result<Trial, RigError> {
    super::engine::run(&super::engine::SensorTrialSpec::from_spec(spec))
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
        sensor.step(&motion, &mut analog[1..]);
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
        spec: spec.into(),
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

/// The channel files of a trial as the data system writes them, and what
/// trial.toml records of each: white noise at the A/D, then quantisation
/// through the channel's calibration, counts past ±32767 clipped (and
/// counted). Both the built-in sensors and sensor files record through it.
#[derive(Default)]
pub(super) struct Recorder {
    pub records: BTreeMap<String, ChannelRecord>,
    pub outputs: Vec<ChannelData>,
}

impl Recorder {
    /// The rig's two encoder channels, first, as every trial holds them:
    /// the arm angle unfiltered (±0.5 count quantisation only), the table
    /// angle through the data system, with `phi_cal`.
    pub(super) fn encoders(
        &mut self,
        arm_angle_deg: &[f64],
        phi_deg: &[f64],
        phi_cal: Calibration,
        rng: &mut ChaCha8Rng,
    ) {
        self.record(
            "roti.mg2",
            "arm angle θ (unfiltered)",
            "deg",
            false,
            calibration::ARM_ANGLE,
            arm_angle_deg,
            0.0,
            rng,
        );
        self.record(
            "phi.mg2",
            "table angle φ",
            "deg",
            true,
            phi_cal,
            phi_deg,
            0.0,
            rng,
        );
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn record(
        &mut self,
        file: &str,
        quantity: &str,
        units: &str,
        filtered: bool,
        cal: Calibration,
        values: &[f64],
        noise_rms: f64,
        rng: &mut ChaCha8Rng,
    ) {
        let counts_f: Vec<f64> = values
            .iter()
            .map(|&v| {
                let noisy = if noise_rms > 0.0 {
                    v + noise_rms * gaussian(rng)
                } else {
                    v
                };
                cal.to_counts(noisy)
            })
            .collect();
        let clipped = counts_f
            .iter()
            .filter(|c| c.round() < i16::MIN as f64 || c.round() > i16::MAX as f64)
            .count();
        self.records.insert(
            file.to_string(),
            ChannelRecord {
                quantity: quantity.to_string(),
                units: units.to_string(),
                filtered,
                calibration: cal,
                noise_rms,
                clipped,
            },
        );
        self.outputs.push(ChannelData {
            file_name: file.to_string(),
            counts: crate::io::mg2::to_counts(&counts_f),
        });
    }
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

pub(super) fn truth_row(
    t_s: f64,
    theta_deg: f64,
    phi_rad: f64,
    motion: &super::kinematics::SensorMotion,
) -> TruthRow {
    let strap = motion.specific_force_strapdown();
    let level = motion.specific_force_level();
    let (pitch, roll, yaw) = motion.attitude_rad();
    let (pitch_rate, roll_rate, yaw_rate) = motion.sense_rates_rad_s();
    TruthRow {
        t_s,
        theta_deg,
        phi_deg: phi_rad.to_degrees(),
        strap_fore_m_s2: strap.fore,
        strap_lat_m_s2: strap.lat,
        strap_vert_m_s2: strap.vert,
        level_fore_m_s2: level.fore,
        level_lat_m_s2: level.lat,
        level_vert_m_s2: level.vert,
        pitch_deg: pitch.to_degrees(),
        roll_deg: roll.to_degrees(),
        yaw_deg: yaw.to_degrees(),
        pitch_rate_deg_s: pitch_rate.to_degrees(),
        roll_rate_deg_s: roll_rate.to_degrees(),
        yaw_rate_deg_s: yaw_rate.to_degrees(),
    }
}

/// Replaces a few arm-angle samples next to a 360→0 wrap by a value caught
/// in the fly-back: somewhere in the middle 80 % between the counts before
/// and after the wrap (a sample caught at the very ends would be harmless and
/// indistinguishable from a good one). About one per 512 samples, never in
/// the first or last two samples, never adjacent to another.
pub(super) fn plant_flybacks(
    seed: u64,
    arm_counts: &mut [i16],
    arm_angle_deg: &[f64],
) -> FlybackRecord {
    let mut rng = rng(seed, STREAM_FLYBACK);
    let n = arm_angle_deg.len();
    let wraps: Vec<usize> = (3..n.saturating_sub(3))
        .filter(|&i| arm_angle_deg[i] < arm_angle_deg[i - 1])
        .collect();
    let wanted = (n / 512).clamp(1, 8);
    let mut indices: Vec<usize> = Vec::new();
    let mut counts = Vec::new();
    let mut candidates = wraps;
    while indices.len() < wanted && !candidates.is_empty() {
        let wrap = candidates.remove(rng.gen_range(0..candidates.len()));
        // The sample just before or just after the wrap is the one caught.
        let index = if rng.gen_bool(0.5) { wrap - 1 } else { wrap };
        if indices.iter().any(|&j| j.abs_diff(index) < 3) {
            continue;
        }
        let before = arm_counts[wrap - 1] as f64;
        let after = arm_counts[wrap] as f64;
        let garbage = before + (after - before) * rng.gen_range(0.1..0.9);
        arm_counts[index] = garbage.round() as i16;
        indices.push(index);
        counts.push(arm_counts[index]);
    }
    let mut order: Vec<usize> = (0..indices.len()).collect();
    order.sort_by_key(|&i| indices[i]);
    FlybackRecord {
        indices: order.iter().map(|&i| indices[i]).collect(),
        counts: order.iter().map(|&i| counts[i]).collect(),
    }
}
