//! A trial of any sensor file (docs/sensor-file.md): the rig's motion at the
//! internal rate (300 Hz, or a multiple of it that the sensor's logger rate
//! divides), the encoders and the sensor's rig-recorded channels through the
//! data system exactly as `rig::simulate` does for the memo's sensors, and
//! the logger's channels sampled at the logger's own instants from the same
//! exact kinematics. For the memo's sensors the shipped files give the same
//! bytes as the built-in models (`simulate::run_builtin`).

use super::channel::{body_to_frd, CaseInputs, Recording, RunningChannel};
use super::constants::{ARM_RADIUS_M, FILTER_CORNER_HZ, FILTER_ORDER, SAMPLE_HZ};
use super::draws::{draw_parameters_for, rng, STREAM_NOISE};
use super::incidental::IncidentalMotion;
use super::kinematics::{RigGeometry, SensorMotion, ShaftState};
use super::record::*;
use super::rotation::{attitude, body_to_lab};
use super::sensor_constants::sensor_constants;
use super::sensor_file::{column, Mount, SensorDef};
use super::spec::{with_programme, Programme, SensorKind, TableKind, TrialSpec};
use super::{RigError, Trial};
use crate::budget::Budget;
use crate::dsp::butterworth::LowPass;
use crate::dsp::delay::wrap_deg_360;
use nalgebra::Vector3;
use std::fmt::Write;

/// Internal steps per 3 Hz sample at the base 300 Hz.
const BASE_SUBSTEPS: usize = 100;
/// The highest internal rate a logger may ask for, Hz.
pub const MAX_INTERNAL_HZ: f64 = 30_000.0;
/// Random streams of the sensor's own noise: channel i uses BASE + i.
const STREAM_SENSOR_BASE: u64 = 1000;

with_programme! {
    /// A trial of a sensor file: the sensor and the options of `magic simulate`.
    #[derive(Debug, Clone, PartialEq)]
    pub struct SensorTrialSpec {
        pub sensor: SensorDef,
        /// The path given to `--sensor-file` (recorded in trial.toml), if any.
        pub sensor_file: Option<String>,
        ..programme..
        /// The rig at rest (arm and table still): `--static`.
        pub static_rig: bool,
    }
}

impl SensorTrialSpec {
    /// The defaults of `magic simulate`: 20°, 2048 points, seed 1, noise ×1.
    pub fn new(sensor: SensorDef, table: TableKind, arm_hz: f64, table_hz: f64) -> Self {
        SensorTrialSpec::from_programme(
            sensor,
            None,
            Programme::new(table, arm_hz, table_hz),
            false,
        )
    }

    /// The rig at rest for `duration_s` (points = round(3·duration)).
    pub fn at_rest(sensor: SensorDef, table: TableKind, duration_s: f64) -> Self {
        SensorTrialSpec {
            static_rig: true,
            points: (duration_s * SAMPLE_HZ).round().max(0.0) as usize,
            ..SensorTrialSpec::new(sensor, table, 0.0, 0.0)
        }
    }

    /// The seed `magic simulate` uses when none is given: drawn from the
    /// set-up (sensor, table, arm and table frequencies, amplitude, at rest
    /// or not), so the same set-up gives the same files while two set-ups
    /// get their own arm speed law, fly-backs and noise, as two runs of the
    /// real rig did. Record length and noise level are left out: a longer
    /// or quieter record of one set-up is the same run. FNV-1a over the
    /// values' bytes (stable across Rust versions, unlike `DefaultHasher`),
    /// kept to 0..=2^63-1 so trial.toml can record it.
    pub fn setup_seed(&self) -> u64 {
        let mut bytes = Vec::with_capacity(64);
        bytes.extend_from_slice(self.sensor.name.as_bytes());
        bytes.push(0);
        bytes.extend_from_slice(self.table.name().as_bytes());
        for x in [self.arm_hz, self.table_hz, self.amplitude_deg] {
            // +0.0 for -0.0, so `--arm-hz -0` is the set-up `--arm-hz 0`.
            bytes.extend_from_slice(&(x + 0.0).to_bits().to_le_bytes());
        }
        bytes.push(self.static_rig as u8);
        let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        });
        hash & (i64::MAX as u64)
    }

    /// A memo sensor's trial through its shipped file.
    pub fn from_spec(spec: &TrialSpec) -> Self {
        SensorTrialSpec::from_programme(SensorDef::memo(spec.sensor), None, spec.programme(), false)
    }

    /// The programme's checks (the sensor does not matter), and a static
    /// trial's.
    pub fn validate(&self) -> Result<(), RigError> {
        self.programme().validate()?;
        if self.static_rig && (self.arm_hz != 0.0 || self.table_hz != 0.0) {
            return Err(RigError::InvalidSpec(
                "a static trial has the arm and the table still (arm_hz = table_hz = 0)".into(),
            ));
        }
        Ok(())
    }

    /// The length of the record, s: points / 3 Hz.
    pub fn duration_s(&self) -> f64 {
        self.points as f64 / SAMPLE_HZ
    }
}

/// What trial.toml's `[spec]` records of the trial asked for.
impl From<&SensorTrialSpec> for RecordedSpec {
    fn from(spec: &SensorTrialSpec) -> Self {
        RecordedSpec::from_programme(
            spec.sensor.name.clone(),
            spec.programme(),
            spec.sensor_file.clone(),
            spec.static_rig,
        )
    }
}

/// The internal rate's multiple of 300 Hz for a logger rate (integer Hz):
/// the smallest m with 300·m a multiple of the rate.
pub fn internal_multiple(logger_hz: Option<f64>) -> usize {
    match logger_hz {
        Some(fs) if fs >= 1.0 => {
            let fs = fs as u64;
            let g = gcd(300, fs);
            (fs / g) as usize
        }
        _ => 1,
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The inputs every channel of the sensor may need, from one motion.
struct InputMaker {
    orientation: Option<nalgebra::Matrix3<f64>>,
    need_force: bool,
    need_rate: bool,
    need_accel: bool,
    /// The gyro platform's error (held + wander) and its pitch-to-roll coupling.
    platform: Option<(super::sensors::PlatformError, f64)>,
}

impl InputMaker {
    fn to_case(&self, v: &Vector3<f64>) -> Vector3<f64> {
        let frd = body_to_frd(v);
        match &self.orientation {
            Some(c) => c.transpose() * frd,
            None => frd,
        }
    }

    fn inputs(&self, motion: &SensorMotion, t_s: f64) -> CaseInputs {
        let mut out = CaseInputs::default();
        if self.need_force {
            let f = motion.specific_force_strapdown();
            out.specific_force = self.to_case(&Vector3::new(f.lat, f.fore, f.vert));
        }
        if self.need_rate {
            out.rate_rad_s = self.to_case(&motion.body_rate_rad_s);
        }
        if self.need_accel {
            out.acceleration =
                self.to_case(&(motion.body_to_lab.transpose() * motion.acceleration_m_s2));
        }
        if let Some((error, coupling)) = &self.platform {
            // The gyro package (rig::sensors::SensorModel::gyro_package).
            let (pitch, _, yaw) = attitude(&motion.body_to_lab);
            let (pitch_error_deg, roll_error_deg) = error.at_deg(t_s);
            let platform = body_to_lab(
                yaw,
                pitch_error_deg.to_radians(),
                roll_error_deg.to_radians() + coupling * pitch,
            );
            let force = platform.transpose() * motion.specific_force_lab();
            let (gimbal_pitch, gimbal_roll, _) =
                attitude(&(platform.transpose() * motion.body_to_lab));
            out.platform_pitch = gimbal_pitch;
            out.platform_roll = gimbal_roll;
            out.platform_force = body_to_frd(&force);
        }
        out
    }
}

/// One logger column being recorded.
struct LoggerColumn {
    channel: RunningChannel,
    lsb: f64,
    max_count: f64,
    clipped: usize,
    last_front: f64,
}

/// Steps of the 300 Hz loop held per pass (three arm and two kinematics
/// buffers of this many steps: about 1.1 MB, whatever the trial's length).
const STEP_CHUNK: usize = 2048;

/// One step's time, arm (θ, its sine and cosine, ω and θ̈) and table
/// angles (φ, φ̇, φ̈): the arm pass.
#[derive(Clone, Copy)]
struct ArmStep {
    t_s: f64,
    theta_rad: f64,
    sin_cos_theta: (f64, f64),
    omega_rad_s: f64,
    theta_accel_rad_s2: f64,
    phi: (f64, f64, f64),
}

/// One step's motion of the sensor, when the step needs it, and whether it
/// repeats the step before's (a rig at rest): the kinematics pass.
#[derive(Clone, Copy)]
struct RigStep {
    motion: Option<SensorMotion>,
    repeat: bool,
}

/// Runs the trial in memory.
pub fn run(spec: &SensorTrialSpec) -> Result<Trial, RigError> {
    run_within(spec, &Budget::unlimited())
}

/// Runs the trial, checking the budget's deadline every 2^16 steps and its
/// memory ceiling before the large buffers are made.
pub fn run_within(spec: &SensorTrialSpec, budget: &Budget) -> Result<Trial, RigError> {
    spec.validate()?;
    let def = &spec.sensor;
    let col = column(spec.table);
    let vertical_error_deg = def.platform.map_or(0.0, |p| p.vertical_error_deg);
    let (arm, theta_start_rad, table, platform_error) = draw_parameters_for(
        spec.seed,
        spec.arm_hz,
        spec.table_hz,
        spec.amplitude_deg,
        vertical_error_deg,
    );
    let placement = def.placement(spec.table);
    let base = IncidentalMotion::for_setup(spec.table, SensorKind::Watson);
    let incidental = IncidentalMotion {
        rx_m: -placement.offset_m[0],
        fore_m: placement.offset_m[1],
        rz_m: placement.offset_m[2],
        ..base
    };
    let geometry = RigGeometry {
        radius_m: ARM_RADIUS_M,
        incidental,
        table: spec.table,
    };
    let multiple = internal_multiple(def.logger.as_ref().map(|l| l.rate_hz));
    let substeps = BASE_SUBSTEPS * multiple;
    let internal_hz = SAMPLE_HZ * substeps as f64;
    if internal_hz > MAX_INTERNAL_HZ {
        return Err(RigError::InvalidSpec(format!(
            "the logger's rate needs an internal rate of {internal_hz} Hz (a multiple of 300 Hz it divides), above {MAX_INTERNAL_HZ} Hz: choose a rate that divides a smaller multiple of 300 Hz"
        )));
    }
    let step_s = 1.0 / internal_hz;
    let maker = InputMaker {
        orientation: placement.orientation,
        need_force: def.channels.iter().any(|c| {
            use super::channel::Senses::*;
            matches!(c.senses, SpecificForce | PendulumAngle)
                || c.cross_axis.is_some()
                || matches!(
                    c.g_sensitivity,
                    Some((_, super::channel::GInput::SpecificForce))
                )
        }) || def.logger.is_some(),
        need_rate: def
            .channels
            .iter()
            .any(|c| c.senses == super::channel::Senses::AngularRate)
            || def.logger.is_some(),
        need_accel: def.channels.iter().any(|c| {
            matches!(
                c.g_sensitivity,
                Some((_, super::channel::GInput::Acceleration))
            )
        }),
        platform: def
            .platform
            .map(|p| (platform_error, p.pitch_to_roll_coupling)),
    };

    // Rig-recorded channels (filtered, 3 Hz) and logger columns.
    let mut rig_channels = Vec::new();
    let mut logger_columns = Vec::new();
    let logger_hz = def.logger.as_ref().map_or(SAMPLE_HZ, |l| l.rate_hz);
    for (i, ch) in def.channels.iter().enumerate() {
        let stream = rng(spec.seed, STREAM_SENSOR_BASE + i as u64);
        match &ch.recording {
            Recording::Rig { .. } => rig_channels.push(RunningChannel::new(
                ch,
                col,
                internal_hz,
                internal_hz,
                spec.noise_scale,
                stream,
            )?),
            Recording::Logger { full_scale, .. } => {
                let bits = def.logger.as_ref().map_or(16, |l| l.bits);
                let lsb = 2.0 * full_scale / 2f64.powi(bits as i32);
                logger_columns.push(LoggerColumn {
                    channel: RunningChannel::new(
                        ch,
                        col,
                        internal_hz,
                        logger_hz,
                        spec.noise_scale,
                        stream,
                    )?,
                    lsb,
                    max_count: 2f64.powi(bits as i32 - 1),
                    clipped: 0,
                    last_front: 0.0,
                })
            }
        }
    }
    let stateful_logger = logger_columns.iter().any(|c| c.channel.has_state());
    let motion_every_step = !rig_channels.is_empty() || stateful_logger;

    // Logger instants: k/fs for k = 0..n, n = round(duration·fs).
    let logger_samples = def
        .logger
        .as_ref()
        .map_or(0, |l| (spec.duration_s() * l.rate_hz).round() as usize);
    let logger_stride = def
        .logger
        .as_ref()
        .map_or(1, |l| (internal_hz / l.rate_hz).round() as usize);

    let filtered_count = 1 + rig_channels.len();
    let bytes = (spec.points as u64) * (filtered_count as u64 + 4) * 8
        + spec.points as u64 * 200
        + logger_samples as u64 * (logger_columns.len() as u64 * 12 + 12)
        + if logger_samples > 0 {
            spec.points as u64 * 130
        } else {
            0
        }
        + (STEP_CHUNK * (3 * std::mem::size_of::<ArmStep>() + 2 * std::mem::size_of::<RigStep>()))
            as u64;
    budget.check_bytes("the simulated trial", bytes)?;

    let mut filters = (0..filtered_count)
        .map(|_| LowPass::new(FILTER_ORDER, FILTER_CORNER_HZ, internal_hz))
        .collect::<Result<Vec<_>, _>>()?;
    let mut analog = vec![0.0; filtered_count];
    let mut sampled: Vec<Vec<f64>> = vec![Vec::with_capacity(spec.points); filtered_count];
    let mut arm_angle_deg = Vec::with_capacity(spec.points);
    let mut truth = Vec::with_capacity(spec.points);
    let mut truth_frd = Vec::new();
    let mut log_text = String::new();
    let time_decimals = decimals_for(1.0 / logger_hz);
    let column_decimals: Vec<usize> = logger_columns.iter().map(|c| decimals_for(c.lsb)).collect();
    if let Some(l) = &def.logger {
        log_text.reserve(logger_samples * (logger_columns.len() * 11 + 12));
        log_text.push_str(&l.time_column);
        for c in &logger_columns {
            log_text.push(',');
            log_text.push_str(&c.channel.def.name);
        }
        log_text.push('\n');
    }

    let preroll_steps = (PREROLL_S * internal_hz).round() as usize;
    let rig_steps = (spec.points - 1) * substeps;
    let logger_steps = logger_samples.saturating_sub(1) * logger_stride;
    let total_steps = preroll_steps + rig_steps.max(logger_steps) + 1;
    let arm_turns = arm.omega0_rad_s != 0.0;
    let points = spec.points;
    // Which steps are samples: a pure function of the step (the logger's
    // k-th instant is logged while k < logger_samples, as a count would say).
    let is_rig_sample = |step: usize| {
        step >= preroll_steps
            && (step - preroll_steps).is_multiple_of(substeps)
            && (step - preroll_steps) / substeps < points
    };
    let is_logger_sample = |step: usize| {
        step >= preroll_steps
            && (step - preroll_steps).is_multiple_of(logger_stride)
            && (step - preroll_steps) / logger_stride < logger_samples
    };

    // The 300 Hz loop runs in chunks through three passes, each step's
    // arithmetic exactly the one-pass loop's (the same bits): the arm's RK4
    // (serial: each step starts from the last) with the table's angles, the
    // kinematics (a pure function of the step's state: free to run beside
    // the others), and the sensor, filters and sampling (serial: state and
    // random streams). Chunk j's arm, chunk j − 1's kinematics and chunk
    // j − 2's sensor run at once (rayon::join), so two cores share a trial
    // (the kinematics about half of a step's work, the rest the other half).
    // Arm pass: θ and its law at each step of a chunk, then θ advanced.
    let arm_pass = |theta_rad: &mut f64, first: usize, out: &mut Vec<ArmStep>| {
        out.clear();
        for step in first..(first + STEP_CHUNK).min(total_steps) {
            let t_s = (step as f64 - preroll_steps as f64) * step_s;
            // sin θ and cos θ once, for the speed law and the kinematics.
            let sin_cos_theta = theta_rad.sin_cos();
            let (omega_rad_s, theta_accel_rad_s2) = arm.omega_and_acceleration_from(sin_cos_theta);
            out.push(ArmStep {
                t_s,
                theta_rad: *theta_rad,
                sin_cos_theta,
                omega_rad_s,
                theta_accel_rad_s2,
                phi: table.angle_rate_acceleration(t_s),
            });
            // A still arm (ω0 = 0) stays where it is: RK4 would add exactly 0.
            if arm_turns {
                *theta_rad = arm.rk4_step_from(*theta_rad, omega_rad_s, step_s);
            }
        }
    };
    // Kinematics pass: the motion at each step that needs it.
    let motion_pass = |first: usize, arm_steps: &[ArmStep], out: &mut Vec<RigStep>| {
        out.clear();
        let mut cached: Option<(ShaftState, SensorMotion)> = None;
        for (i, a) in arm_steps.iter().enumerate() {
            let step = first + i;
            let need_motion = motion_every_step || is_rig_sample(step) || is_logger_sample(step);
            let mut repeat = false;
            let motion = if need_motion {
                let sensor_phi = match def.mount {
                    Mount::Table => a.phi,
                    Mount::Bracket => (0.0, 0.0, 0.0),
                };
                let state = ShaftState {
                    theta_rad: a.theta_rad,
                    omega_rad_s: a.omega_rad_s,
                    theta_accel_rad_s2: a.theta_accel_rad_s2,
                    phi_rad: sensor_phi.0,
                    phi_rate_rad_s: sensor_phi.1,
                    phi_accel_rad_s2: sensor_phi.2,
                };
                // A rig at rest repeats its state: the same motion, computed once.
                repeat = matches!(&cached, Some((s, _)) if *s == state);
                if !repeat {
                    cached = Some((state, geometry.motion_from(&state, a.sin_cos_theta)));
                }
                cached.as_ref().map(|(_, m)| *m)
            } else {
                cached = None;
                None
            };
            out.push(RigStep { motion, repeat });
        }
    };
    let mut logged = 0usize;
    let mut inputs = CaseInputs::default();
    // Sensor pass: the inputs, the channels, the filters, the samples and
    // the logger.
    let mut record_pass = |first: usize, arm_steps: &[ArmStep], rig: &[RigStep]| {
        for (i, (a, r)) in arm_steps.iter().zip(rig).enumerate() {
            let step = first + i;
            let t_s = a.t_s;
            let phi_rad = a.phi.0;
            let rig_sample = is_rig_sample(step);
            let logger_sample = is_logger_sample(step);
            let Some(motion) = &r.motion else {
                analog[0] = phi_rad.to_degrees();
                for (value, filter) in analog.iter_mut().zip(filters.iter_mut()) {
                    *value = filter.step(*value);
                }
                continue;
            };
            // A gyro platform's wander moves even when the rig repeats its state.
            if !r.repeat || maker.platform.is_some() {
                inputs = maker.inputs(motion, t_s);
            }
            let inputs = &inputs;
            analog[0] = phi_rad.to_degrees();
            for (value, ch) in analog[1..].iter_mut().zip(rig_channels.iter_mut()) {
                let front = ch.front(inputs);
                *value = ch.errors(front);
            }
            if stateful_logger {
                for c in logger_columns.iter_mut().filter(|c| c.channel.has_state()) {
                    c.last_front = c.channel.front(inputs);
                }
            }
            for (value, filter) in analog.iter_mut().zip(filters.iter_mut()) {
                *value = filter.step(*value);
            }
            if rig_sample {
                for (column, value) in sampled.iter_mut().zip(analog.iter()) {
                    column.push(*value);
                }
                let theta_deg = wrap_deg_360(a.theta_rad.to_degrees());
                arm_angle_deg.push(theta_deg);
                truth.push(truth_row(t_s, theta_deg, phi_rad, motion));
                if def.logger.is_some() {
                    let f = inputs.specific_force;
                    let w = inputs.rate_rad_s;
                    truth_frd.push([
                        f.x,
                        f.y,
                        f.z,
                        w.x.to_degrees(),
                        w.y.to_degrees(),
                        w.z.to_degrees(),
                    ]);
                }
            }
            if logger_sample {
                let l = def.logger.as_ref().expect("logger samples need a logger");
                let t_logger = logged as f64 / l.rate_hz + l.clock_offset_s;
                push_fixed(&mut log_text, t_logger, time_decimals);
                for (c, &dec) in logger_columns.iter_mut().zip(&column_decimals) {
                    let front = if c.channel.has_state() {
                        c.last_front
                    } else {
                        c.channel.front(inputs)
                    };
                    let reading = c.channel.errors(front);
                    let mut count = (reading / c.lsb).round();
                    if count < -c.max_count || count > c.max_count - 1.0 {
                        c.clipped += 1;
                        count = count.clamp(-c.max_count, c.max_count - 1.0);
                    }
                    log_text.push(',');
                    push_fixed(&mut log_text, count * c.lsb, dec);
                }
                log_text.push('\n');
                logged += 1;
            }
        }
    };
    let chunks = total_steps.div_ceil(STEP_CHUNK);
    let mut theta_rad = theta_start_rad;
    let mut next_arm = Vec::with_capacity(STEP_CHUNK);
    let mut cur_arm = Vec::with_capacity(STEP_CHUNK);
    let mut prev_arm = Vec::with_capacity(STEP_CHUNK);
    let mut cur_rig = Vec::with_capacity(STEP_CHUNK);
    let mut prev_rig = Vec::with_capacity(STEP_CHUNK);
    for j in 0..chunks + 2 {
        budget.check_time()?;
        rayon::join(
            || {
                if j >= 2 {
                    record_pass((j - 2) * STEP_CHUNK, &prev_arm, &prev_rig);
                }
                if j < chunks {
                    arm_pass(&mut theta_rad, j * STEP_CHUNK, &mut next_arm);
                }
            },
            || {
                if (1..=chunks).contains(&j) {
                    motion_pass((j - 1) * STEP_CHUNK, &cur_arm, &mut cur_rig);
                }
            },
        );
        // Chunk j − 1 goes to be recorded, chunk j to its kinematics; the
        // recorded chunk's buffer is filled again.
        std::mem::swap(&mut prev_arm, &mut cur_arm);
        std::mem::swap(&mut cur_arm, &mut next_arm);
        std::mem::swap(&mut prev_rig, &mut cur_rig);
    }

    // White noise at the A/D, then quantisation through each calibration.
    let mut noise_rng = rng(spec.seed, STREAM_NOISE);
    let mut recorder = Recorder::default();
    recorder.encoders(
        &arm_angle_deg,
        &sampled[0],
        def.phi_calibration[col],
        &mut noise_rng,
    );
    for (ch, values) in rig_channels.iter().zip(&sampled[1..]) {
        if let Recording::Rig {
            file,
            calibration,
            adc_noise_rms,
            quantity,
        } = &ch.def.recording
        {
            recorder.record(
                file,
                quantity,
                ch.def.senses.units(),
                true,
                *calibration,
                values,
                adc_noise_rms * spec.noise_scale,
                &mut noise_rng,
            );
        }
    }

    let Recorder {
        records: channel_records,
        mut outputs,
    } = recorder;
    let flyback = plant_flybacks(spec.seed, &mut outputs[0].counts, &arm_angle_deg);
    let logger = def.logger.as_ref().map(|l| LoggerRecord {
        file: l.file.clone(),
        rate_hz: l.rate_hz,
        bits: l.bits,
        clock_offset_s: l.clock_offset_s,
        time_column: l.time_column.clone(),
        samples: logged,
        columns: logger_columns
            .iter()
            .map(|c| {
                let (full_scale, quantity) = match &c.channel.def.recording {
                    Recording::Logger {
                        full_scale,
                        quantity,
                    } => (*full_scale, quantity.clone()),
                    Recording::Rig { quantity, .. } => (0.0, quantity.clone()),
                };
                (
                    c.channel.def.name.clone(),
                    LoggerColumnRecord {
                        quantity,
                        units: c.channel.def.senses.units().to_string(),
                        full_scale,
                        lsb: c.lsb,
                        clipped: c.clipped,
                        saturated: c.channel.saturated,
                    },
                )
            })
            .collect(),
    });
    let record = TrialRecord {
        format: TRIAL_FORMAT.to_string(),
        spec: spec.into(),
        arm: ArmRecord::new(&arm, theta_start_rad, arm_angle_deg[0]),
        table: TableRecord::from(&table),
        incidental: IncidentalRecord::from(&incidental),
        sensor: sensor_constants(def, platform_error),
        data_system: DataSystemRecord::memo(internal_hz),
        flyback,
        channels: channel_records,
        logger,
    };
    let logs = match &def.logger {
        Some(l) => vec![(l.file.clone(), log_text)],
        None => Vec::new(),
    };
    Ok(Trial {
        record,
        channels: outputs,
        truth,
        truth_frd,
        logs,
    })
}

/// Appends `v` with `decimals` digits after the point, rounded to nearest
/// (by integer arithmetic: the logger's columns are millions of numbers).
fn push_fixed(out: &mut String, v: f64, decimals: usize) {
    let scale = 10f64.powi(decimals as i32);
    let scaled = (v * scale).round();
    if !scaled.is_finite() || scaled.abs() >= 9.0e15 {
        let _ = write!(out, "{v:.decimals$}");
        return;
    }
    let n = scaled as i64;
    let unit = 10i64.pow(decimals as u32);
    if n < 0 {
        out.push('-');
    }
    let m = n.unsigned_abs();
    let unit = unit as u64;
    if decimals == 0 {
        let _ = write!(out, "{m}");
    } else {
        let _ = write!(out, "{}.{:0width$}", m / unit, m % unit, width = decimals);
    }
}

/// Decimals that print a multiple of `step` with three digits to spare, so
/// value/step rounds back to the logger's count.
fn decimals_for(step: f64) -> usize {
    ((-step.log10()).ceil().max(0.0) as usize + 3).min(15)
}
