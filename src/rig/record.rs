//! What a trial folder records about itself: `trial.toml` (every parameter
//! used, the true constants, the seed and the planted fly-back samples) and
//! `truth.csv` (the exact motion at each sample instant).

use super::arm::ArmSpeedLaw;
use super::calibration::Calibration;
use super::constants::ARM_RADIUS_M;
use super::incidental::IncidentalMotion;
use super::spec::{TableKind, TrialSpec};
use super::table::TableMotion;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Format tag written as `format` in trial.toml.
pub const TRIAL_FORMAT: &str = "magic-trial-1";

/// The contents of trial.toml.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    pub format: String,
    pub spec: RecordedSpec,
    pub arm: ArmRecord,
    pub table: TableRecord,
    pub incidental: IncidentalRecord,
    /// The sensor's true constants (natural_rad_s, decay_per_s, true scales...).
    pub sensor: BTreeMap<String, f64>,
    pub data_system: DataSystemRecord,
    pub flyback: FlybackRecord,
    /// Per channel file: its calibration (as the macro applies it) and noise.
    pub channels: BTreeMap<String, ChannelRecord>,
    /// The sensor's own logger (sensor files with `to = "logger"` channels).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub logger: Option<LoggerRecord>,
}

/// trial.toml's `[spec]`: what was asked for. For a memo sensor given by
/// `--sensor NAME` it is written exactly as before sensor files existed;
/// `sensor_file` (the path given to `--sensor-file`) and `static = true`
/// (`--static`) appear only when used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedSpec {
    /// The sensor's name (a memo sensor's, or the sensor file's `name`).
    pub sensor: String,
    pub table: TableKind,
    pub arm_hz: f64,
    pub table_hz: f64,
    pub amplitude_deg: f64,
    pub points: usize,
    pub seed: u64,
    pub noise_scale: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_file: Option<String>,
    #[serde(default, rename = "static", skip_serializing_if = "std::ops::Not::not")]
    pub static_rig: bool,
}

impl From<&super::engine::SensorTrialSpec> for RecordedSpec {
    fn from(spec: &super::engine::SensorTrialSpec) -> Self {
        RecordedSpec {
            sensor: spec.sensor.name.clone(),
            table: spec.table,
            arm_hz: spec.arm_hz,
            table_hz: spec.table_hz,
            amplitude_deg: spec.amplitude_deg,
            points: spec.points,
            seed: spec.seed,
            noise_scale: spec.noise_scale,
            sensor_file: spec.sensor_file.clone(),
            static_rig: spec.static_rig,
        }
    }
}

impl From<&TrialSpec> for RecordedSpec {
    fn from(spec: &TrialSpec) -> Self {
        RecordedSpec {
            sensor: spec.sensor.name().to_string(),
            table: spec.table,
            arm_hz: spec.arm_hz,
            table_hz: spec.table_hz,
            amplitude_deg: spec.amplitude_deg,
            points: spec.points,
            seed: spec.seed,
            noise_scale: spec.noise_scale,
            sensor_file: None,
            static_rig: false,
        }
    }
}

/// trial.toml's `[logger]`: the sensor's own logger and its columns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoggerRecord {
    pub file: String,
    pub rate_hz: f64,
    pub bits: u32,
    /// Logger clock minus rig clock: the logger's t = rig t + this, s.
    pub clock_offset_s: f64,
    pub time_column: String,
    pub samples: usize,
    pub columns: BTreeMap<String, LoggerColumnRecord>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoggerColumnRecord {
    pub quantity: String,
    pub units: String,
    /// The ± range the logger's bits span, in `units`.
    pub full_scale: f64,
    /// One count, in `units` (2·full_scale/2^bits).
    pub lsb: f64,
    /// Samples at the ends of the range.
    pub clipped: usize,
    /// Samples clamped by the sensor's own saturation.
    pub saturated: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmRecord {
    pub radius_m: f64,
    /// ω0 of Eq. 6, rad/s (= 2π·arm_hz).
    pub omega0_rad_s: f64,
    /// θ where the integration started, at t = −preroll_s.
    pub theta_start_deg: f64,
    /// θ at the first sample, t = 0.
    pub theta_first_sample_deg: f64,
    /// Eq. 6 coefficients a_1..a_8 and b_1..b_8.
    pub a: Vec<f64>,
    pub b: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableRecord {
    pub amplitude_deg: f64,
    pub frequency_hz: f64,
    pub phase_deg: f64,
    pub harmonic2_ratio: f64,
    pub harmonic2_phase_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IncidentalRecord {
    pub yaw_mean_rad: f64,
    pub yaw_amp_rad: f64,
    pub yaw_phase_deg: f64,
    pub roll_mean_rad: f64,
    pub roll_amp_rad: f64,
    pub roll_phase_deg: f64,
    pub pitch_mean_rad: f64,
    pub pitch_amp_rad: f64,
    pub pitch_phase_deg: f64,
    pub rx_m: f64,
    pub rz_m: f64,
    /// Fore offset of the sensor from the shaft, m (sensor files only; 0 for
    /// the memo's set-ups and then not written).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fore_m: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DataSystemRecord {
    pub sample_hz: f64,
    pub internal_hz: f64,
    pub preroll_s: f64,
    pub filter_order: u32,
    pub filter_corner_hz: f64,
    pub arm_encoder_limit: f64,
    pub gravity_m_s2: f64,
}

impl DataSystemRecord {
    /// The memo's data system (3 Hz sampling of the 6-pole 1 Hz
    /// Butterworth, the arm encoder's limit, g) run at `internal_hz`.
    pub fn memo(internal_hz: f64) -> Self {
        use super::constants::{
            ARM_ENCODER_LIMIT, FILTER_CORNER_HZ, FILTER_ORDER, GRAVITY_M_S2, SAMPLE_HZ,
        };
        DataSystemRecord {
            sample_hz: SAMPLE_HZ,
            internal_hz,
            preroll_s: super::simulate::PREROLL_S,
            filter_order: FILTER_ORDER,
            filter_corner_hz: FILTER_CORNER_HZ,
            arm_encoder_limit: ARM_ENCODER_LIMIT,
            gravity_m_s2: GRAVITY_M_S2,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlybackRecord {
    /// 0-based sample indices of roti.mg2 caught in the fly-back.
    pub indices: Vec<usize>,
    /// The garbage counts written there.
    pub counts: Vec<i16>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelRecord {
    pub quantity: String,
    pub units: String,
    pub filtered: bool,
    pub calibration: Calibration,
    /// White noise rms in `units` (before noise_scale... after: as used).
    pub noise_rms: f64,
    /// Samples clipped to the 2-byte range.
    pub clipped: usize,
}

/// The exact motion at one sample instant (one row of truth.csv).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TruthRow {
    pub t_s: f64,
    pub theta_deg: f64,
    pub phi_deg: f64,
    pub strap_fore_m_s2: f64,
    pub strap_lat_m_s2: f64,
    pub strap_vert_m_s2: f64,
    pub level_fore_m_s2: f64,
    pub level_lat_m_s2: f64,
    pub level_vert_m_s2: f64,
    pub pitch_deg: f64,
    pub roll_deg: f64,
    pub yaw_deg: f64,
    pub pitch_rate_deg_s: f64,
    pub roll_rate_deg_s: f64,
    pub yaw_rate_deg_s: f64,
}

/// truth.csv's header row.
pub const TRUTH_HEADER: &str = "t_s,theta_deg,phi_deg,strap_fore_m_s2,strap_lat_m_s2,strap_vert_m_s2,level_fore_m_s2,level_lat_m_s2,level_vert_m_s2,pitch_deg,roll_deg,yaw_deg,pitch_rate_deg_s,roll_rate_deg_s,yaw_rate_deg_s";

impl TruthRow {
    pub fn values(&self) -> [f64; 15] {
        [
            self.t_s,
            self.theta_deg,
            self.phi_deg,
            self.strap_fore_m_s2,
            self.strap_lat_m_s2,
            self.strap_vert_m_s2,
            self.level_fore_m_s2,
            self.level_lat_m_s2,
            self.level_vert_m_s2,
            self.pitch_deg,
            self.roll_deg,
            self.yaw_deg,
            self.pitch_rate_deg_s,
            self.roll_rate_deg_s,
            self.yaw_rate_deg_s,
        ]
    }
}

/// The columns truth.csv gains for a sensor file with logger channels: the
/// sensor's true specific force (m/s²) and rates (deg/s) in its case's
/// forward-right-down axes, as its imu.csv columns ax..gz would read them
/// with every error off.
pub const TRUTH_FRD_HEADER: &str =
    "sensor_ax_m_s2,sensor_ay_m_s2,sensor_az_m_s2,sensor_gx_deg_s,sensor_gy_deg_s,sensor_gz_deg_s";

/// truth.csv as text (shortest round-trip decimal form: byte-identical runs).
pub fn truth_csv(rows: &[TruthRow]) -> String {
    truth_csv_with(rows, &[])
}

/// truth.csv with the FRD columns appended when `frd` is not empty (one
/// entry per row).
pub fn truth_csv_with(rows: &[TruthRow], frd: &[[f64; 6]]) -> String {
    let mut text = String::with_capacity(rows.len() * if frd.is_empty() { 200 } else { 320 });
    text.push_str(TRUTH_HEADER);
    if !frd.is_empty() {
        text.push(',');
        text.push_str(TRUTH_FRD_HEADER);
    }
    text.push('\n');
    for (k, row) in rows.iter().enumerate() {
        for (i, v) in row.values().iter().enumerate() {
            if i > 0 {
                text.push(',');
            }
            let _ = write!(text, "{v}");
        }
        if let Some(extra) = frd.get(k) {
            for v in extra {
                let _ = write!(text, ",{v}");
            }
        }
        text.push('\n');
    }
    text
}

impl ArmRecord {
    /// The arm as simulated: its speed law, where it started, and the first
    /// sample's angle.
    pub fn new(arm: &ArmSpeedLaw, theta_start_rad: f64, theta_first_sample_deg: f64) -> Self {
        ArmRecord {
            radius_m: ARM_RADIUS_M,
            omega0_rad_s: arm.omega0_rad_s,
            theta_start_deg: theta_start_rad.to_degrees(),
            theta_first_sample_deg,
            a: arm.a.to_vec(),
            b: arm.b.to_vec(),
        }
    }
}

impl From<&TableMotion> for TableRecord {
    fn from(table: &TableMotion) -> Self {
        TableRecord {
            amplitude_deg: table.amplitude_deg,
            frequency_hz: table.frequency_hz,
            phase_deg: table.phase_deg,
            harmonic2_ratio: table.harmonic2_ratio,
            harmonic2_phase_deg: table.harmonic2_phase_deg,
        }
    }
}

impl From<&IncidentalMotion> for IncidentalRecord {
    fn from(incidental: &IncidentalMotion) -> Self {
        IncidentalRecord {
            yaw_mean_rad: incidental.yaw.mean_rad,
            yaw_amp_rad: incidental.yaw.amp_rad,
            yaw_phase_deg: incidental.yaw.phase_deg,
            roll_mean_rad: incidental.roll.mean_rad,
            roll_amp_rad: incidental.roll.amp_rad,
            roll_phase_deg: incidental.roll.phase_deg,
            pitch_mean_rad: incidental.pitch.mean_rad,
            pitch_amp_rad: incidental.pitch.amp_rad,
            pitch_phase_deg: incidental.pitch.phase_deg,
            rx_m: incidental.rx_m,
            rz_m: incidental.rz_m,
            fore_m: incidental.fore_m,
        }
    }
}
