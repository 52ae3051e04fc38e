//! What each channel should read, from the rig's own encoders: the table
//! angle φ(t) recovered from `phi.mg2` (harmonics of the drive frequency,
//! fitted through the data system's own Butterworth so the result is the
//! unfiltered angle), the arm angle from `roti.mg2`, the rig's geometry
//! (arm radius, the bracket's incidental angles of the memo's Table 1 at
//! that arm angle, the sensor's offsets from its file), and the channel's
//! nominal sense axis. Rig-recorded channels get the same filter and 3 Hz
//! sampling as their reading, logged ones the logger's instants. This is
//! the job of the memo's macro `accs`, for the arm still.

use super::lsq::{lsq, LsqFit};
use super::recording::{Recording, Series};
use super::ReferenceError;
use crate::dsp::butterworth::LowPass;
use crate::rig::channel::{body_to_frd, ChannelDef, Senses};
use crate::rig::incidental::IncidentalMotion;
use crate::rig::kinematics::{RigGeometry, SensorMotion, ShaftState};
use crate::rig::rotation::{attitude, body_to_lab};
use crate::rig::sensor_file::{Mount, SensorDef};
use crate::rig::{SensorKind, TableKind};
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// Harmonics of the drive fitted to φ (the table's linkage adds a second).
pub const TABLE_HARMONICS: usize = 3;

/// φ(t) = c0 + Σ a_k cos kωt + b_k sin kωt, rad, on the rig's clock.
#[derive(Debug, Clone, PartialEq)]
pub struct TableAngle {
    pub freq_hz: f64,
    pub c0: f64,
    pub cos: Vec<f64>,
    pub sin: Vec<f64>,
    /// The fundamental's relative standard error (encoder noise and
    /// rounding): it enters every gain measured on the trial.
    pub relative_error: f64,
}

impl TableAngle {
    /// (φ, φ̇, φ̈) at `t`.
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let mut out = (self.c0, 0.0, 0.0);
        let w = TAU * self.freq_hz;
        for k in 0..self.cos.len() {
            let kw = (k + 1) as f64 * w;
            let (s, c) = (kw * t).sin_cos();
            let (a, b) = (self.cos[k], self.sin[k]);
            out.0 += a * c + b * s;
            out.1 += kw * (-a * s + b * c);
            out.2 += -kw * kw * (a * c + b * s);
        }
        out
    }

    /// Fits φ to `phi.mg2`: each basis function (1, cos kωt, sin kωt) run
    /// through the data system's filter from the start of its pre-roll
    /// and sampled as the rig samples, so the coefficients are those of
    /// the unfiltered angle.
    pub fn fit(rec: &Recording) -> Result<TableAngle, ReferenceError> {
        let n = rec.phi_deg.len();
        if rec.table_hz == 0.0 {
            let mean = rec.phi_deg.iter().sum::<f64>() / n as f64;
            return Ok(TableAngle {
                freq_hz: 0.0,
                c0: mean.to_radians(),
                cos: vec![],
                sin: vec![],
                relative_error: 0.0,
            });
        }
        let w = TAU * rec.table_hz;
        let ds = rec.data_system;
        let substeps = (ds.internal_hz / ds.sample_hz).round() as usize;
        let preroll = (ds.preroll_s * ds.internal_hz).round() as usize;
        let total = preroll + (n - 1) * substeps + 1;
        let mut columns: Vec<Vec<f64>> = vec![vec![1.0; n]];
        for k in 1..=TABLE_HARMONICS {
            for phase in [0.0, -std::f64::consts::FRAC_PI_2] {
                // cos(kωt + phase): phase −π/2 is sin.
                let mut filter = LowPass::new(ds.filter_order, ds.filter_corner_hz, ds.internal_hz)
                    .map_err(|e| ReferenceError::Input(e.to_string()))?;
                let mut col = Vec::with_capacity(n);
                for step in 0..total {
                    let t = (step as f64 - preroll as f64) / ds.internal_hz;
                    let y = filter.step((k as f64 * w * t + phase).cos());
                    if step >= preroll && (step - preroll).is_multiple_of(substeps) {
                        col.push(y);
                    }
                }
                columns.push(col);
            }
        }
        let y: Vec<f64> = rec.phi_deg.iter().map(|d| d.to_radians()).collect();
        let fit = lsq(&columns, &y).ok_or_else(|| {
            ReferenceError::Trial(format!("{}: phi.mg2 cannot be fitted", rec.name))
        })?;
        let cos = (0..TABLE_HARMONICS).map(|k| fit.coef[1 + 2 * k]).collect();
        let sin = (0..TABLE_HARMONICS).map(|k| fit.coef[2 + 2 * k]).collect();
        let amp = fit.coef[1].hypot(fit.coef[2]);
        // The residual's white error, and the rounding of phi.mg2: a slow
        // sine rounded to counts is not white noise, and across seeds the
        // fitted amplitude scatters by 5e-5 to 1e-4 of itself (10 seeds at
        // 0.05 and 0.8 Hz, 20°, 0.0216° counts) where the residual says
        // 1.2e-5: taken as 0.1 count over the amplitude.
        let white = ((fit.cov[1][1] + fit.cov[2][2]) / 2.0).sqrt() / amp;
        let rounding = 0.1 * rec.phi_lsb_deg.to_radians() / amp;
        let relative_error = white.hypot(rounding);
        Ok(TableAngle {
            freq_hz: rec.table_hz,
            c0: fit.coef[0],
            cos,
            sin,
            relative_error,
        })
    }
}

/// The case inputs of a nominal channel: specific force (m/s²) and rate
/// (deg/s) in the case's FRD axes, and the attitude (deg).
#[derive(Debug, Clone, Copy, Default)]
pub struct CaseState {
    pub force: Vector3<f64>,
    pub rate_deg_s: Vector3<f64>,
    pub pitch_deg: f64,
    pub roll_deg: f64,
    pub level_force: Vector3<f64>,
}

/// The rig's motion of the sensor from the encoders.
pub struct RigModel {
    geometry: RigGeometry,
    theta_rad: f64,
    table: TableAngle,
    mount: Mount,
    orientation: Option<nalgebra::Matrix3<f64>>,
}

impl RigModel {
    pub fn new(rec: &Recording, sensor: &SensorDef) -> Result<RigModel, ReferenceError> {
        Ok(Self::with_angle(
            rec.table,
            rec.theta_deg,
            TableAngle::fit(rec)?,
            sensor,
        ))
    }

    /// The rig holding `sensor` on `table`, the arm still at `theta_deg`,
    /// the table moving as `table_angle` says.
    pub fn with_angle(
        table: TableKind,
        theta_deg: f64,
        table_angle: TableAngle,
        sensor: &SensorDef,
    ) -> RigModel {
        let placement = sensor.placement(table);
        // The bracket's incidental motion is the rig's (Table 1), the same
        // for every small sensor; the offsets are the file's.
        let base = IncidentalMotion::for_setup(table, SensorKind::Watson);
        let incidental = IncidentalMotion {
            rx_m: -placement.offset_m[0],
            fore_m: placement.offset_m[1],
            rz_m: placement.offset_m[2],
            ..base
        };
        RigModel {
            geometry: RigGeometry {
                radius_m: crate::memo::ARM_RADIUS_M,
                incidental,
                table,
            },
            theta_rad: theta_deg.to_radians(),
            table: table_angle,
            mount: sensor.mount,
            orientation: placement.orientation,
        }
    }

    pub fn table_angle(&self) -> &TableAngle {
        &self.table
    }

    fn motion(&self, t: f64) -> SensorMotion {
        let (phi, rate, accel) = match self.mount {
            Mount::Table => self.table.at(t),
            Mount::Bracket => (0.0, 0.0, 0.0),
        };
        self.geometry.motion(&ShaftState {
            theta_rad: self.theta_rad,
            omega_rad_s: 0.0,
            theta_accel_rad_s2: 0.0,
            phi_rad: phi,
            phi_rate_rad_s: rate,
            phi_accel_rad_s2: accel,
        })
    }

    fn to_case(&self, v: &Vector3<f64>) -> Vector3<f64> {
        let frd = body_to_frd(v);
        match &self.orientation {
            Some(c) => c.transpose() * frd,
            None => frd,
        }
    }

    pub fn state(&self, t: f64) -> CaseState {
        let m = self.motion(t);
        let f = m.specific_force_strapdown();
        let (pitch, roll, yaw) = attitude(&m.body_to_lab);
        let level = body_to_lab(yaw, 0.0, 0.0).transpose() * m.specific_force_lab();
        CaseState {
            force: self.to_case(&Vector3::new(f.lat, f.fore, f.vert)),
            rate_deg_s: self.to_case(&m.body_rate_rad_s).map(f64::to_degrees),
            pitch_deg: pitch.to_degrees(),
            roll_deg: roll.to_degrees(),
            level_force: body_to_frd(&level),
        }
    }
}

/// The vector quantity a channel senses (force or rate), if it is one.
pub fn sensed_vector(ch: &ChannelDef, s: &CaseState) -> Option<Vector3<f64>> {
    match ch.senses {
        Senses::SpecificForce => Some(s.force),
        Senses::AngularRate => Some(s.rate_deg_s),
        Senses::PlatformForce => Some(s.level_force),
        _ => None,
    }
}

/// What a nominal channel reads with `axis` (its nominal sense axis).
pub fn sensed(ch: &ChannelDef, axis: &Vector3<f64>, s: &CaseState) -> f64 {
    match ch.senses {
        Senses::PendulumAngle => s
            .force
            .dot(axis)
            .atan2(s.force.dot(&ch.up_axis))
            .to_degrees(),
        Senses::PlatformPitch => s.pitch_deg,
        Senses::PlatformRoll => s.roll_deg,
        _ => sensed_vector(ch, s).expect("a vector channel").dot(axis),
    }
}

/// `value(state)` at the instants of `series`: at the internal rate through
/// the data system's filter for a filtered channel, else at each instant.
pub fn expected(
    model: &RigModel,
    rec: &Recording,
    series: &Series,
    value: &dyn Fn(&CaseState) -> f64,
) -> Result<Vec<f64>, ReferenceError> {
    let n = series.values.len();
    if !series.filtered {
        return Ok((0..n)
            .map(|k| value(&model.state(series.time(k))))
            .collect());
    }
    let ds = rec.data_system;
    let substeps = (ds.internal_hz / series.rate_hz).round() as usize;
    let preroll = (ds.preroll_s * ds.internal_hz).round() as usize;
    let total = preroll + (n - 1) * substeps + 1;
    let mut filter = LowPass::new(ds.filter_order, ds.filter_corner_hz, ds.internal_hz)
        .map_err(|e| ReferenceError::Input(e.to_string()))?;
    let mut out = Vec::with_capacity(n);
    for step in 0..total {
        let t = series.start_s + (step as f64 - preroll as f64) / ds.internal_hz;
        let y = filter.step(value(&model.state(t)));
        if step >= preroll && (step - preroll).is_multiple_of(substeps) {
            out.push(y);
        }
    }
    Ok(out)
}

/// The table axis a rate on `table` turns about, in FRD (level case).
pub fn table_axis(table: TableKind) -> Vector3<f64> {
    match table {
        TableKind::Vert => Vector3::new(0.0, 1.0, 0.0),
        TableKind::Horiz => Vector3::new(0.0, 0.0, 1.0),
    }
}

/// Harmonic fit of a series at the drive frequency: offset and the cos/sin
/// pairs of harmonics 1..=H, with the covariance.
pub fn harmonic_fit(
    series: &Series,
    values: &[f64],
    freq_hz: f64,
    harmonics: usize,
) -> Option<LsqFit> {
    let n = values.len();
    let w = TAU * freq_hz;
    let mut columns: Vec<Vec<f64>> = vec![vec![1.0; n]];
    for k in 1..=harmonics {
        let (mut c, mut s) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..n {
            let (si, ci) = (k as f64 * w * series.time(i)).sin_cos();
            c.push(ci);
            s.push(si);
        }
        columns.push(c);
        columns.push(s);
    }
    lsq(&columns, values)
}

/// What a table drive does to one channel's reading, noise-free: the
/// amplitude of its fundamental and the largest swing about its mean, over
/// one cycle of a pure sine of the table angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveProbe {
    pub fundamental: f64,
    pub swing: f64,
    pub mean: f64,
}

impl DriveProbe {
    /// The drive moves the reading, and mostly at its own frequency (a
    /// down accelerometer on the pitching table sees −g cos φ, twice the
    /// drive's frequency, a yaw gyro there nothing): half the swing or more
    /// in the fundamental, and a fundamental above rounding (1e-6 of the
    /// reading's size).
    pub fn excited(&self) -> bool {
        self.fundamental >= 0.5 * self.swing
            && self.fundamental > 1e-6 * (self.mean.abs() + self.swing)
    }
}

/// Drives `table` at `freq_hz`, ±`amplitude_deg`, with the arm still, and
/// reads `ch` (its nominal axis) through the rig's geometry: whether the
/// sweep can measure the channel there, decided before any trial runs.
pub fn drive_probe(
    sensor: &SensorDef,
    ch: &ChannelDef,
    table: TableKind,
    freq_hz: f64,
    amplitude_deg: f64,
) -> DriveProbe {
    const STEPS: usize = 64;
    let angle = TableAngle {
        freq_hz,
        c0: 0.0,
        cos: vec![0.0; TABLE_HARMONICS],
        sin: (0..TABLE_HARMONICS)
            .map(|k| {
                if k == 0 {
                    amplitude_deg.to_radians()
                } else {
                    0.0
                }
            })
            .collect(),
        relative_error: 0.0,
    };
    let model = RigModel::with_angle(table, 0.0, angle, sensor);
    let axis = ch.axis[crate::rig::sensor_file::column(table)];
    let values: Vec<f64> = (0..STEPS)
        .map(|k| sensed(ch, &axis, &model.state(k as f64 / (STEPS as f64 * freq_hz))))
        .collect();
    let mean = values.iter().sum::<f64>() / STEPS as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (k, v) in values.iter().enumerate() {
        let a = TAU * k as f64 / STEPS as f64;
        re += (v - mean) * a.cos();
        im += (v - mean) * a.sin();
    }
    DriveProbe {
        fundamental: 2.0 * re.hypot(im) / STEPS as f64,
        swing: values.iter().map(|v| (v - mean).abs()).fold(0.0, f64::max),
        mean,
    }
}
