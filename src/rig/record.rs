//! What a trial folder records about itself: `trial.toml` (every parameter
//! used, the true constants, the seed and the planted fly-back samples) and
//! `truth.csv` (the exact motion at each sample instant), and the channel
//! files as the data system writes them (the `Recorder`: noise,
//! quantisation, clipping; the planted fly-backs). The engine and the
//! built-in models both record through here; it imports neither.

use super::arm::ArmSpeedLaw;
use super::calibration;
use super::calibration::Calibration;
use super::constants::ARM_RADIUS_M;
use super::draws::{gaussian, rng, STREAM_FLYBACK};
use super::incidental::IncidentalMotion;
use super::kinematics::SensorMotion;
use super::spec::with_programme;
use super::table::TableMotion;
use super::ChannelData;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Format tag written as `format` in trial.toml.
pub const TRIAL_FORMAT: &str = "magic-trial-1";

/// Internal steps per 3 Hz sample (300 Hz internal rate).
pub const SUBSTEPS: usize = 100;
/// Simulated time before the first sample, so filters and sensors settle.
pub const PREROLL_S: f64 = 20.0;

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

with_programme! {
    /// trial.toml's `[spec]`: what was asked for. For a memo sensor given by
    /// `--sensor NAME` it is written exactly as before sensor files existed;
    /// `sensor_file` (the path given to `--sensor-file`) and `static = true`
    /// (`--static`) appear only when used.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct RecordedSpec {
        /// The sensor's name (a memo sensor's, or the sensor file's `name`).
        pub sensor: String,
        ..programme..
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub sensor_file: Option<String>,
        #[serde(default, rename = "static", skip_serializing_if = "std::ops::Not::not")]
        pub static_rig: bool,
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
            preroll_s: PREROLL_S,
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

pub(super) fn truth_row(t_s: f64, theta_deg: f64, phi_rad: f64, motion: &SensorMotion) -> TruthRow {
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
