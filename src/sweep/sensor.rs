//! What the sweep can characterise: a sensor channel (`SweepSensor`), how
//! its trial is made at a table frequency, which two recorded signals are
//! compared, and its model's response. The memo's sensors (`MemoSensor`)
//! and a sensor file's channel (`FileSensor`) implement it.

use super::options::SweepOptions;
use crate::dsp::oscillator::Oscillator;
use crate::rig::{self, SensorKind, TableKind, Trial, TrialSpec};
use rustfft::num_complex::Complex;
use std::f64::consts::PI;

/// One sampled signal: values at `start_s + i / sample_hz`.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    pub values: Vec<f64>,
    pub sample_hz: f64,
    pub start_s: f64,
}

/// A sensor channel the sweep can characterise: how to make its trial at a
/// table frequency, which two signals to compare, and its model.
pub trait SweepSensor: Sync {
    /// For titles and the printed table, e.g. "schinc inc.mg2 against phi.mg2".
    fn label(&self) -> String;
    /// The trial's parameters at `table_hz`, checked without simulating.
    fn check(&self, table_hz: f64, options: &SweepOptions) -> Result<(), String>;
    /// The trial at `table_hz`, in memory.
    fn simulate(&self, table_hz: f64, options: &SweepOptions) -> Result<Trial, String>;
    /// The sensor's reading and its true input, from one trial.
    fn signals(&self, trial: &Trial) -> Result<(Signal, Signal), String>;
    /// The model's complex response (reading / true input) at `f_hz`.
    fn model_response(&self, f_hz: f64) -> Complex<f64>;
    /// What the model is, for the legend.
    fn model_label(&self) -> String;
    /// A resonance worth drawing the model curve out to, Hz.
    fn resonance_hz(&self) -> Option<f64> {
        None
    }
    /// Points from elsewhere drawn over the measured ones (the memo's table).
    fn references(&self) -> Vec<crate::plot::BodeReference> {
        Vec::new()
    }
    /// Samples a trial holds per 3 Hz point (a fast logger holds more), for
    /// the memory check.
    fn samples_per_point(&self) -> u64 {
        1
    }
}

/// One of the memo's sensors, as `--sensor NAME` names it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemoSensor {
    pub kind: SensorKind,
    pub table: TableKind,
    reading: &'static str,
    dynamics: Option<Oscillator>,
}

impl MemoSensor {
    /// The sensors whose true input the rig records: the two inclinometers
    /// and the gyro package's pitch pickoff, each on the pitching table,
    /// where the true input is the table angle φ (`phi.mg2`).
    pub fn new(kind: SensorKind, table: TableKind) -> Result<Self, String> {
        let reading = match (kind, table) {
            (SensorKind::Humino | SensorKind::Schinc, TableKind::Vert) => "inc.mg2",
            (SensorKind::Gyro, TableKind::Vert) => "pit.mg2",
            (SensorKind::Humino | SensorKind::Schinc | SensorKind::Gyro, TableKind::Horiz) => {
                return Err(format!(
                    "--sensor {kind} --table horiz: the yawing table does not move the {kind}'s pitch, so there is no input to sweep; use --table vert (the memo's setup)"
                ))
            }
            (SensorKind::Watson | SensorKind::Schacc, _) => {
                return Err(format!(
                    "--sensor {kind}: its true input (a rate or a specific force) is not a channel the data system records, so the sweep cannot measure it against one; the sweep takes humino, schinc or gyro on --table vert"
                ))
            }
        };
        Ok(MemoSensor {
            kind,
            table,
            reading,
            dynamics: rig::sensors::sensor_dynamics(kind),
        })
    }

    fn spec(&self, table_hz: f64, options: &SweepOptions) -> TrialSpec {
        TrialSpec {
            amplitude_deg: options.amplitude_deg,
            points: options.points,
            seed: options.seed,
            ..TrialSpec::new(self.kind, self.table, options.arm_hz, table_hz)
        }
    }
}

impl SweepSensor for MemoSensor {
    fn label(&self) -> String {
        format!("{} {} against phi.mg2", self.kind, self.reading)
    }

    fn check(&self, table_hz: f64, options: &SweepOptions) -> Result<(), String> {
        check_spec(|f| self.spec(f, options).validate(), table_hz)
    }

    fn simulate(&self, table_hz: f64, options: &SweepOptions) -> Result<Trial, String> {
        rig::simulate_in_memory(&self.spec(table_hz, options)).map_err(|e| format!("{e}"))
    }

    fn signals(&self, trial: &Trial) -> Result<(Signal, Signal), String> {
        Ok((
            data_system_signal(trial, self.reading)?,
            data_system_signal(trial, "phi.mg2")?,
        ))
    }

    fn model_response(&self, f_hz: f64) -> Complex<f64> {
        match self.dynamics {
            Some(osc) => oscillator_response(&osc, f_hz),
            None => Complex::new(1.0, 0.0),
        }
    }

    fn model_label(&self) -> String {
        match self.dynamics {
            Some(osc) => format!(
                "model, Eqs. 12 and 13: f0 = {} Hz, ζ = {:.3} 1/s (damping ratio {:.3})",
                osc.natural_rad_s / (2.0 * PI),
                osc.decay_per_s,
                osc.decay_per_s / osc.natural_rad_s
            ),
            None => "model: no dynamics (G = 1, as the memo finds for its fast sensors)".into(),
        }
    }

    fn resonance_hz(&self) -> Option<f64> {
        self.dynamics.map(|osc| osc.natural_rad_s / (2.0 * PI))
    }

    fn references(&self) -> Vec<crate::plot::BodeReference> {
        if self.kind != SensorKind::Schinc {
            return Vec::new();
        }
        // The memo's Table 1: Eqs. 12 and 13 calculated at its three
        // frequencies, and the gains it observed on the rig (it printed no
        // observed delays).
        let t = crate::memo::sensors::SCHAEVITZ_TABLE_1;
        vec![
            crate::plot::BodeReference {
                label: "memo Table 1, calculated (Eqs. 12, 13)".into(),
                hz: t.iter().map(|r| r.0).collect(),
                gain: t.iter().map(|r| r.1).collect(),
                delay_ms: t.iter().map(|r| r.2 * 1e3).collect(),
            },
            crate::plot::BodeReference {
                label: "memo Table 1, observed on the rig".into(),
                hz: t.iter().map(|r| r.0).collect(),
                gain: t.iter().map(|r| r.3).collect(),
                delay_ms: Vec::new(),
            },
        ]
    }
}

/// A channel of a sensor description file (`--sensor-file`), of any kind
/// and recorded either way (the rig's data system or the sensor's logger).
/// A channel that reads pitch through the data system on the pitching
/// table (a pendulum's angle, a gyro platform's pitch pickoff) is measured
/// against `phi.mg2`, as the memo's sensors are; every other against what
/// the rig's encoders say it should read (`crate::reference`: the table
/// rate for a rate gyro, `accs`'s specific force for an accelerometer),
/// with the file's nominal axis and at the channel's own instants.
#[derive(Debug, Clone)]
pub struct FileSensor {
    /// The file as written: the twin simulates it, the model is its channel's.
    sensor: rig::sensor_file::SensorDef,
    /// The file as its datasheet (no `true =`, no misalignment): what the
    /// expected reading is computed from.
    nominal: rig::sensor_file::SensorDef,
    path: String,
    channel: rig::channel::ChannelDef,
    table: TableKind,
    input: FileInput,
}

/// What a file's channel is measured against.
#[derive(Debug, Clone, PartialEq)]
enum FileInput {
    /// The recorded table angle (`phi.mg2`), the reading being `file`.
    TableAngle { file: String },
    /// The encoders' expected reading (`crate::reference::expected`).
    Encoders,
}

impl FileSensor {
    /// `text` is the file's contents, `path` its name for messages;
    /// `channel` names one of its channels, by default the first that the
    /// table drives.
    pub fn new(
        text: &str,
        path: String,
        table: TableKind,
        channel: Option<&str>,
    ) -> Result<Self, String> {
        let sensor = rig::sensor_file::SensorDef::parse(text, &path).map_err(|e| e.to_string())?;
        let nominal = crate::reference::nominal_view(text, &path).map_err(|e| e.to_string())?;
        // The probe drives the table at a mid-band frequency; which of the
        // reading's harmonics the drive reaches does not depend on it.
        let probe = |c: &rig::channel::ChannelDef| {
            crate::reference::drive_probe(&nominal, c, table, 0.2, 20.0)
        };
        let index = match channel {
            Some(name) => {
                let i = sensor
                    .channels
                    .iter()
                    .position(|c| c.name == name)
                    .ok_or_else(|| {
                        let names: Vec<&str> =
                            sensor.channels.iter().map(|c| c.name.as_str()).collect();
                        format!(
                            "--channel {name}: {path} has no such channel (it has {})",
                            names.join(", ")
                        )
                    })?;
                let p = probe(&nominal.channels[i]);
                if !p.excited() {
                    return Err(unexcited_message(&nominal.channels[i], table, &p));
                }
                i
            }
            None => nominal
                .channels
                .iter()
                .position(|c| probe(c).excited())
                .ok_or_else(|| {
                    format!(
                        "--sensor-file {path} --table {table}: the table drives none of its channels ({}); try the other --table",
                        nominal
                            .channels
                            .iter()
                            .map(|c| c.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })?,
        };
        let chosen = &sensor.channels[index];
        use rig::channel::{Recording, Senses};
        let input = match (&chosen.recording, chosen.senses, table) {
            (
                Recording::Rig { file, .. },
                Senses::PendulumAngle | Senses::PlatformPitch,
                TableKind::Vert,
            ) => FileInput::TableAngle { file: file.clone() },
            _ => FileInput::Encoders,
        };
        Ok(FileSensor {
            channel: chosen.clone(),
            sensor,
            nominal,
            path,
            table,
            input,
        })
    }

    fn spec(&self, table_hz: f64, options: &SweepOptions) -> rig::engine::SensorTrialSpec {
        rig::engine::SensorTrialSpec {
            sensor_file: Some(self.path.clone()),
            amplitude_deg: options.amplitude_deg,
            points: options.points,
            seed: options.seed,
            ..rig::engine::SensorTrialSpec::new(
                self.sensor.clone(),
                self.table,
                options.arm_hz,
                table_hz,
            )
        }
    }

    /// Where the reading is, for the label: a `.mg2` file or `LOG:column`.
    fn reading_name(&self) -> String {
        match &self.channel.recording {
            rig::channel::Recording::Rig { file, .. } => file.clone(),
            rig::channel::Recording::Logger { .. } => format!(
                "{}:{}",
                self.sensor
                    .logger
                    .as_ref()
                    .map_or("logger", |l| l.file.as_str()),
                self.channel.name
            ),
        }
    }
}

/// Why the table cannot drive a channel: it names the channel, the table
/// and what the drive does to it.
fn unexcited_message(
    ch: &rig::channel::ChannelDef,
    table: TableKind,
    p: &crate::reference::DriveProbe,
) -> String {
    let other = match table {
        TableKind::Vert => "horiz",
        TableKind::Horiz => "vert",
    };
    let what = if p.swing <= 1e-6 * (p.mean.abs() + 1.0) {
        "does not move its reading".to_string()
    } else {
        format!(
            "moves its reading mostly at other harmonics of the drive (fundamental {:.3e}, swing {:.3e} {})",
            p.fundamental,
            p.swing,
            ch.senses.units()
        )
    };
    format!(
        "--channel {}: the {} table ({}) {what}, so there is nothing to sweep against; try --table {other}",
        ch.name,
        table,
        match table {
            TableKind::Vert => "pitching, about the case's right axis",
            TableKind::Horiz => "yawing, about the case's down axis",
        }
    )
}

impl SweepSensor for FileSensor {
    fn label(&self) -> String {
        match &self.input {
            FileInput::TableAngle { file } => {
                format!("{} {file} against phi.mg2", self.sensor.name)
            }
            FileInput::Encoders => format!(
                "{} {} against the encoders' {}",
                self.sensor.name,
                self.reading_name(),
                match self.channel.senses {
                    rig::channel::Senses::AngularRate => "table rate",
                    rig::channel::Senses::SpecificForce | rig::channel::Senses::PlatformForce =>
                        "specific force (accs)",
                    _ => "table angle",
                }
            ),
        }
    }

    fn check(&self, table_hz: f64, options: &SweepOptions) -> Result<(), String> {
        if self.input == FileInput::Encoders && options.arm_hz != 0.0 {
            return Err(format!(
                "--arm-hz {}: channel {} is measured against what the encoders say it reads with the arm still; sweep it with --arm-hz 0",
                options.arm_hz, self.channel.name
            ));
        }
        check_spec(|f| self.spec(f, options).validate(), table_hz)
    }

    fn simulate(&self, table_hz: f64, options: &SweepOptions) -> Result<Trial, String> {
        rig::engine::run(&self.spec(table_hz, options)).map_err(|e| format!("{e}"))
    }

    fn signals(&self, trial: &Trial) -> Result<(Signal, Signal), String> {
        if let FileInput::TableAngle { file } = &self.input {
            return Ok((
                data_system_signal(trial, file)?,
                data_system_signal(trial, "phi.mg2")?,
            ));
        }
        use crate::reference::{expected, sensed, Recording, RigModel};
        let name = &self.channel.name;
        // Read as a measurement reads a folder: trial.toml's spec, data
        // system and calibrations, the encoders and the channels, never the
        // twin's truth.
        let rec = Recording::from_trial(name, trial, &self.nominal).map_err(|e| e.to_string())?;
        let model = RigModel::new(&rec, &self.nominal).map_err(|e| e.to_string())?;
        let series = rec
            .channels
            .get(name)
            .ok_or_else(|| format!("the trial has no recording of channel {name}"))?;
        let ch = self
            .nominal
            .channel(name)
            .ok_or_else(|| format!("the nominal view has no channel {name}"))?;
        let axis = ch.axis[rig::sensor_file::column(self.table)];
        let input =
            expected(&model, &rec, series, &|s| sensed(ch, &axis, s)).map_err(|e| e.to_string())?;
        let signal = |values: Vec<f64>| Signal {
            values,
            sample_hz: series.rate_hz,
            start_s: series.start_s,
        };
        Ok((signal(series.values.clone()), signal(input)))
    }

    fn model_response(&self, f_hz: f64) -> Complex<f64> {
        let h = self.channel.response(f_hz);
        Complex::new(h.re, h.im)
    }

    fn model_label(&self) -> String {
        use rig::channel::Lag;
        let lag = match &self.channel.dynamics.lag {
            Lag::None => "no lag".to_string(),
            Lag::FirstOrder { tau_s } => format!("first order, τ = {tau_s} s"),
            Lag::SecondOrder(osc) => format!(
                "second order, f0 = {:.3} Hz, decay {:.3} 1/s (damping ratio {:.3})",
                osc.natural_rad_s / (2.0 * PI),
                osc.decay_per_s,
                osc.decay_per_s / osc.natural_rad_s
            ),
        };
        let delay = if self.channel.dynamics.delay_s > 0.0 {
            format!(", delay {} s", self.channel.dynamics.delay_s)
        } else {
            String::new()
        };
        format!(
            "model from {}: channel {}, {lag}{delay}, static gain {:.4}",
            self.path,
            self.channel.name,
            self.channel.static_gain()
        )
    }

    fn resonance_hz(&self) -> Option<f64> {
        match &self.channel.dynamics.lag {
            rig::channel::Lag::SecondOrder(osc) => Some(osc.natural_rad_s / (2.0 * PI)),
            _ => None,
        }
    }

    fn samples_per_point(&self) -> u64 {
        // A logger's rows are held beside the 3 Hz channels, as text and as numbers.
        match &self.sensor.logger {
            Some(l) => 1 + (l.rate_hz / crate::memo::SAMPLE_HZ).ceil() as u64,
            None => 1,
        }
    }
}

/// Checks a trial's parameters: those every trial shares first (with the
/// table still), so an error about them does not blame a frequency, then
/// those at `table_hz`.
fn check_spec<E: std::fmt::Display>(
    validate: impl Fn(f64) -> Result<(), E>,
    table_hz: f64,
) -> Result<(), String> {
    validate(0.0).map_err(|e| format!("{e}"))?;
    validate(table_hz).map_err(|e| format!("--table-hz {table_hz}: {e}"))
}

/// ẍ + 2ζẋ + ω0²x = ω0²u at s = iω: ω0² / (ω0² − ω² + 2iζω). Its modulus is
/// the memo's Eq. 12 and −arg/ω its Eq. 13.
pub fn oscillator_response(osc: &Oscillator, f_hz: f64) -> Complex<f64> {
    let w = 2.0 * PI * f_hz;
    let w0sq = osc.natural_rad_s * osc.natural_rad_s;
    Complex::new(w0sq, 0.0) / Complex::new(w0sq - w * w, 2.0 * osc.decay_per_s * w)
}

/// A channel a trial recorded through the data system, in its macro's
/// units (the calibration trial.toml records for it).
pub fn data_system_signal(trial: &Trial, file: &str) -> Result<Signal, String> {
    let counts = trial
        .channel(file)
        .ok_or_else(|| format!("the trial has no channel '{file}'"))?;
    let cal = trial
        .record
        .channels
        .get(file)
        .ok_or_else(|| format!("trial.toml records no calibration for '{file}'"))?
        .calibration;
    Ok(Signal {
        values: counts.iter().map(|&c| cal.to_value(c as f64)).collect(),
        sample_hz: trial.record.data_system.sample_hz,
        start_s: 0.0,
    })
}
