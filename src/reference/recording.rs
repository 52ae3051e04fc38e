//! One trial as the characterisation sees it: the rig's encoders (arm angle
//! from `roti.mg2`, table angle from `phi.mg2`), the data system's settings,
//! and each channel's reading, from a folder or from a simulated trial in
//! memory by the same path (its trial.toml text). Read from trial.toml:
//! `[spec]`, `[data_system]` and the channels' calibrations only; never
//! `[sensor]` (the sensor's true constants) and never `truth.csv`.

use super::ReferenceError;
use crate::rig::calibration::Calibration;
use crate::rig::channel::Recording as ChannelRecording;
use crate::rig::{SensorDef, TableKind, Trial};
use std::collections::BTreeMap;
use std::path::Path;

/// The longest trial.toml or logger file read, bytes.
const MAX_TEXT_BYTES: u64 = 1 << 30;

/// One channel's samples: values at `start_s + k / rate_hz` on the rig's
/// clock; `filtered` when they passed the data system's Butterworth.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub values: Vec<f64>,
    pub start_s: f64,
    pub rate_hz: f64,
    pub filtered: bool,
}

impl Series {
    pub fn time(&self, k: usize) -> f64 {
        self.start_s + k as f64 / self.rate_hz
    }
}

/// The data system's settings, as trial.toml records them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DataSystem {
    pub sample_hz: f64,
    pub internal_hz: f64,
    pub preroll_s: f64,
    pub filter_order: u32,
    pub filter_corner_hz: f64,
}

/// A trial loaded for the characterisation.
#[derive(Debug, Clone)]
pub struct Recording {
    pub name: String,
    pub table: TableKind,
    pub arm_hz: f64,
    pub table_hz: f64,
    pub static_rig: bool,
    pub data_system: DataSystem,
    /// The arm angle (median of roti.mg2, the arm still), degrees.
    pub theta_deg: f64,
    /// phi.mg2 decoded, degrees, at the 3 Hz instants.
    pub phi_deg: Vec<f64>,
    /// One count of phi.mg2, degrees.
    pub phi_lsb_deg: f64,
    /// Each channel of the sensor file, by name.
    pub channels: BTreeMap<String, Series>,
}

impl Recording {
    pub fn duration_s(&self) -> f64 {
        self.phi_deg.len() as f64 / self.data_system.sample_hz
    }

    /// A simulated trial, through its trial.toml text as a folder's would be read.
    pub fn from_trial(
        name: &str,
        trial: &Trial,
        sensor: &SensorDef,
    ) -> Result<Self, ReferenceError> {
        let toml = trial.trial_toml()?;
        let mg2 = |file: &str| -> Result<Vec<i16>, String> {
            trial
                .channel(file)
                .map(|c| c.to_vec())
                .ok_or_else(|| format!("trial {name} has no {file}"))
        };
        let log = |file: &str| -> Result<String, String> {
            trial
                .log(file)
                .map(str::to_string)
                .ok_or_else(|| format!("trial {name} has no {file}"))
        };
        Self::build(name, &toml, sensor, &mg2, &log).map_err(ReferenceError::Trial)
    }

    /// A trial folder on disk.
    pub fn read(dir: &Path, sensor: &SensorDef) -> Result<Self, ReferenceError> {
        let name = dir.display().to_string();
        let toml = crate::io::open::read_text(&dir.join("trial.toml"), 1 << 24)?;
        let mg2 = |file: &str| -> Result<Vec<i16>, String> {
            crate::io::mg2::read_i2(&dir.join(file)).map_err(|e| e.to_string())
        };
        let log = |file: &str| -> Result<String, String> {
            crate::io::open::read_text(&dir.join(file), MAX_TEXT_BYTES).map_err(|e| e.to_string())
        };
        Self::build(&name, &toml, sensor, &mg2, &log).map_err(ReferenceError::Trial)
    }

    fn build(
        name: &str,
        toml_text: &str,
        sensor: &SensorDef,
        mg2: &dyn Fn(&str) -> Result<Vec<i16>, String>,
        log: &dyn Fn(&str) -> Result<String, String>,
    ) -> Result<Self, String> {
        let doc: toml::Table = toml_text
            .parse()
            .map_err(|e| format!("{name}/trial.toml: {e}"))?;
        let table_of = |key: &str| -> Result<&toml::Table, String> {
            doc.get(key)
                .and_then(|v| v.as_table())
                .ok_or_else(|| format!("{name}/trial.toml has no [{key}]"))
        };
        let num = |t: &toml::Table, sect: &str, key: &str| -> Result<f64, String> {
            match t.get(key) {
                Some(toml::Value::Float(x)) => Ok(*x),
                Some(toml::Value::Integer(i)) => Ok(*i as f64),
                _ => Err(format!(
                    "{name}/trial.toml: [{sect}] {key} is missing or not a number"
                )),
            }
        };
        let spec = table_of("spec")?;
        let table = match spec.get("table").and_then(|v| v.as_str()) {
            Some("vert") => TableKind::Vert,
            Some("horiz") => TableKind::Horiz,
            _ => {
                return Err(format!(
                    "{name}/trial.toml: [spec] table is not vert or horiz"
                ))
            }
        };
        let arm_hz = num(spec, "spec", "arm_hz")?;
        let table_hz = num(spec, "spec", "table_hz")?;
        let static_rig = spec
            .get("static")
            .and_then(|v| v.as_bool())
            .unwrap_or(false);
        if let Some(s) = spec.get("sensor").and_then(|v| v.as_str()) {
            if s != sensor.name {
                return Err(format!(
                    "{name}: the trial is of sensor '{s}', the sensor file describes '{}'",
                    sensor.name
                ));
            }
        }
        let ds = table_of("data_system")?;
        let data_system = DataSystem {
            sample_hz: num(ds, "data_system", "sample_hz")?,
            internal_hz: num(ds, "data_system", "internal_hz")?,
            preroll_s: num(ds, "data_system", "preroll_s")?,
            filter_order: num(ds, "data_system", "filter_order")? as u32,
            filter_corner_hz: num(ds, "data_system", "filter_corner_hz")?,
        };
        let channels_toml = table_of("channels")?;
        let calibration = |file: &str| -> Result<(Calibration, bool), String> {
            let c = channels_toml
                .get(file)
                .and_then(|v| v.as_table())
                .ok_or_else(|| format!("{name}/trial.toml records no channel {file}"))?;
            let cal = c
                .get("calibration")
                .and_then(|v| v.as_table())
                .ok_or_else(|| format!("{name}/trial.toml: {file} has no calibration"))?;
            let sect = format!("channels.\"{file}\".calibration");
            Ok((
                Calibration {
                    offset_counts: num(cal, &sect, "offset_counts")?,
                    units_per_count: num(cal, &sect, "units_per_count")?,
                    added: num(cal, &sect, "added")?,
                },
                c.get("filtered").and_then(|v| v.as_bool()).unwrap_or(true),
            ))
        };
        let decode = |file: &str| -> Result<(Vec<f64>, bool), String> {
            let (cal, filtered) = calibration(file)?;
            let counts = mg2(file)?;
            Ok((
                counts.iter().map(|&d| cal.to_value(d as f64)).collect(),
                filtered,
            ))
        };
        let (phi_deg, _) = decode("phi.mg2")?;
        let phi_lsb_deg = calibration("phi.mg2")?.0.units_per_count.abs();
        let (theta, _) = decode("roti.mg2")?;
        if phi_deg.len() < 16 || theta.len() != phi_deg.len() {
            return Err(format!(
                "{name}: phi.mg2 and roti.mg2 hold {} and {} samples (at least 16 each, the same)",
                phi_deg.len(),
                theta.len()
            ));
        }
        if arm_hz != 0.0 {
            return Err(format!(
                "{name}: the arm turns (arm_hz = {arm_hz}); what a channel should read is computed from the encoders with the arm still (table sweeps and static records)"
            ));
        }
        let mut sorted = theta.clone();
        sorted.sort_by(f64::total_cmp);
        let theta_deg = sorted[sorted.len() / 2];
        let mut channels = BTreeMap::new();
        let mut logger_rows: Option<(Vec<String>, Vec<Vec<f64>>)> = None;
        for ch in &sensor.channels {
            let series = match &ch.recording {
                ChannelRecording::Rig { file, .. } => {
                    let (values, filtered) = decode(file)?;
                    Series {
                        values,
                        start_s: 0.0,
                        rate_hz: data_system.sample_hz,
                        filtered,
                    }
                }
                ChannelRecording::Logger { .. } => {
                    let logger = sensor.logger.as_ref().ok_or_else(|| {
                        format!("channel {} is logged but the file has no [logger]", ch.name)
                    })?;
                    if logger_rows.is_none() {
                        let text = log(&logger.file)?;
                        logger_rows = Some(parse_log(name, &logger.file, &text)?);
                    }
                    let (header, rows) = logger_rows.as_ref().expect("read above");
                    let find = |col: &str| {
                        header
                            .iter()
                            .position(|h| h == col)
                            .ok_or_else(|| format!("{name}/{}: no column '{col}'", logger.file))
                    };
                    let ti = find(&logger.time_column)?;
                    let ci = find(&ch.name)?;
                    if rows.len() < 16 {
                        return Err(format!("{name}/{}: only {} rows", logger.file, rows.len()));
                    }
                    // The logger's clock less the file's stated offset is
                    // the rig's; its rate is the file's.
                    let start_s = rows[0][ti] - logger.clock_offset_s;
                    let last = rows[rows.len() - 1][ti] - logger.clock_offset_s;
                    let expect = start_s + (rows.len() - 1) as f64 / logger.rate_hz;
                    if (last - expect).abs() > 0.5 / logger.rate_hz {
                        return Err(format!(
                            "{name}/{}: {} rows from {start_s} s to {last} s are not {} Hz (a gap or another rate)",
                            logger.file,
                            rows.len(),
                            logger.rate_hz
                        ));
                    }
                    Series {
                        values: rows.iter().map(|r| r[ci]).collect(),
                        start_s,
                        rate_hz: logger.rate_hz,
                        filtered: false,
                    }
                }
            };
            channels.insert(ch.name.clone(), series);
        }
        Ok(Recording {
            name: name.to_string(),
            table,
            arm_hz,
            table_hz,
            static_rig,
            data_system,
            theta_deg,
            phi_deg,
            phi_lsb_deg,
            channels,
        })
    }
}

/// A logger CSV: header and rows of numbers (`#` and blank lines skipped).
fn parse_log(trial: &str, file: &str, text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| format!("{trial}/{file} is empty"))?
        .1
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let mut rows = Vec::new();
    for (i, line) in lines {
        let row: Result<Vec<f64>, String> = line
            .split(',')
            .map(|s| {
                s.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        format!(
                            "{trial}/{file} line {}: '{}' is not a number",
                            i + 1,
                            s.trim()
                        )
                    })
            })
            .collect();
        let row = row?;
        if row.len() != header.len() {
            return Err(format!(
                "{trial}/{file} line {}: {} fields, the header has {}",
                i + 1,
                row.len(),
                header.len()
            ));
        }
        rows.push(row);
    }
    Ok((header, rows))
}
