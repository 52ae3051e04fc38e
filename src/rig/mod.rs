//! The rig's digital twin: a rotating-arm ("Ferris wheel") trial simulated
//! from exact kinematics, through the sensor under test and the data system,
//! into a trial folder the memo's macros can read.
//!
//! Rules kept here: the physics is exact (full rotation matrices, the arm-speed
//! law integrated, not linearised) and independent of the memo's Eqs. 5-10,
//! so it can prove the ported macros right or wrong; the same seed gives
//! byte-identical files; a trial folder is written whole (staged beside it,
//! then swapped in), never into a folder magic did not make, and over one
//! it made only when the caller asks to overwrite (`io::staging`).

pub mod arm;
pub mod calibration;
pub mod channel;
pub mod draws;
pub mod engine;
/// The memo's numbers, under the name the twin has always used.
pub use crate::memo as constants;
pub mod incidental;
pub mod kinematics;
pub mod platform;
pub mod record;
pub mod rotation;
pub mod sensor_constants;
pub mod sensor_file;
pub mod sensors;
pub mod simulate;
pub mod spec;
pub mod table;
pub mod units;

pub use engine::SensorTrialSpec;
pub use record::{RecordedSpec, TrialRecord, TruthRow};
pub use sensor_file::{SensorDef, SensorFileError};
pub use spec::{Programme, SensorKind, TableKind, TrialSpec};

use crate::dsp::DspError;
use crate::io::{atomic, mg2, staging, IoError};
use std::path::{Path, PathBuf};

/// A failure of the rig, naming the file or parameter concerned.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    #[error("unknown sensor '{0}' (expected gyro, watson, humino, schinc or schacc)")]
    UnknownSensor(String),
    #[error("unknown table '{0}' (expected horiz or vert)")]
    UnknownTable(String),
    #[error("invalid trial: {0}")]
    InvalidSpec(String),
    #[error("'{dir}' already holds a recording ({file}); refusing to overwrite it (give --overwrite to replace the trial)")]
    WouldOverwrite { dir: PathBuf, file: String },
    #[error("cannot create folder '{path}': {source}")]
    CreateDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot list folder '{path}': {source}")]
    ListDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot remove '{path}': {source}")]
    Remove {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot encode trial.toml: {0}")]
    Toml(String),
    #[error(transparent)]
    Io(#[from] IoError),
    #[error("signal processing: {0}")]
    Dsp(#[from] DspError),
    #[error("{0}")]
    SensorFile(String),
    #[error(transparent)]
    Budget(#[from] crate::budget::BudgetError),
    #[error(transparent)]
    OutputFolder(#[from] staging::OutputFolderError),
}

/// One channel file's contents.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelData {
    pub file_name: String,
    pub counts: Vec<i16>,
}

/// A simulated trial held in memory: exactly what [`simulate`] writes.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    pub record: TrialRecord,
    /// roti.mg2, phi.mg2, then the sensor's channels in its macro's order.
    pub channels: Vec<ChannelData>,
    pub truth: Vec<TruthRow>,
    /// The truth rows' extra FRD columns (record::TRUTH_FRD_HEADER), one per
    /// row, for sensors with a logger; empty otherwise.
    pub truth_frd: Vec<[f64; 6]>,
    /// Text files of the sensor's own logger: (file name, contents).
    pub logs: Vec<(String, String)>,
}

/// What [`simulate`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSummary {
    pub dir: PathBuf,
    /// Every file written, in writing order.
    pub files: Vec<String>,
    pub points: usize,
    /// 0-based indices of the planted fly-back samples in roti.mg2.
    pub flyback_indices: Vec<usize>,
    /// Samples clipped to the 2-byte range, over all channels.
    pub clipped_samples: usize,
}

impl Trial {
    /// The counts of one channel file, e.g. `trial.channel("roti.mg2")`.
    pub fn channel(&self, file_name: &str) -> Option<&[i16]> {
        self.channels
            .iter()
            .find(|c| c.file_name == file_name)
            .map(|c| c.counts.as_slice())
    }

    /// The text of trial.toml.
    pub fn trial_toml(&self) -> Result<String, RigError> {
        toml::to_string(&self.record).map_err(|e| RigError::Toml(e.to_string()))
    }

    /// The text of truth.csv.
    pub fn truth_csv(&self) -> String {
        record::truth_csv_with(&self.truth, &self.truth_frd)
    }

    /// The text of a logger's file, e.g. `trial.log("imu.csv")`.
    pub fn log(&self, file_name: &str) -> Option<&str> {
        self.logs
            .iter()
            .find(|(n, _)| n == file_name)
            .map(|(_, t)| t.as_str())
    }

    /// Writes the trial folder (created if missing) whole: built in a
    /// staging folder beside it (`.magic-simulate.*`, stale ones removed
    /// first) and swapped in, with a manifest of every file written
    /// (`io::staging`). A folder that holds files but no manifest was not
    /// made by magic and is refused, even with `overwrite`; one magic made is
    /// replaced only with `overwrite`, and then only the files its manifest
    /// lists (the old recording and the coefficients armfit added): every
    /// other file in it is kept.
    pub fn write(&self, dir: &Path, overwrite: bool) -> Result<TrialSummary, RigError> {
        // Every text first: a failure here must leave nothing on disk.
        let mut texts = vec![
            (
                "limfr".to_string(),
                format!("{}\n", self.record.data_system.arm_encoder_limit),
            ),
            ("trial.toml".to_string(), self.trial_toml()?),
            ("truth.csv".to_string(), self.truth_csv()),
        ];
        for (name, text) in &self.logs {
            texts.push((name.clone(), text.clone()));
        }
        // One name, one file: a log or channel named like another file
        // of the trial would silently replace it.
        let mut names = std::collections::BTreeSet::new();
        for name in self
            .channels
            .iter()
            .map(|c| &c.file_name)
            .chain(texts.iter().map(|(n, _)| n))
        {
            if !names.insert(name.to_ascii_lowercase()) || name == staging::MANIFEST {
                return Err(RigError::InvalidSpec(format!(
                    "the trial would write '{name}' twice (a logger or channel takes the name of another file of the trial)"
                )));
            }
        }
        let target = staging::follow_link(dir);
        let parent = staging::parent_of(&target)?;
        staging::remove_stale(&parent, STAGING_PREFIX);
        let state = staging::inspect(&target, "simulate", overwrite).map_err(|e| match e {
            staging::OutputFolderError::WouldOverwrite { file, .. } => RigError::WouldOverwrite {
                dir: dir.to_path_buf(),
                file,
            },
            e => e.into(),
        })?;
        let scratch = staging::Staging::new(&parent, STAGING_PREFIX)?;
        let mut files = Vec::new();
        for channel in &self.channels {
            mg2::write_i2(&scratch.path().join(&channel.file_name), &channel.counts)?;
            files.push(channel.file_name.clone());
        }
        for (name, text) in &texts {
            atomic::write(&scratch.path().join(name), text.as_bytes())?;
            files.push(name.clone());
        }
        scratch.commit(&target, &state, "simulate")?;
        Ok(TrialSummary {
            dir: dir.to_path_buf(),
            files,
            points: self.truth.len(),
            flyback_indices: self.record.flyback.indices.clone(),
            clipped_samples: self.record.channels.values().map(|c| c.clipped).sum(),
        })
    }
}

/// The files every trial folder holds or gains besides its channels (the
/// rig's texts, armfit's coefficients, the manifest): no logger or channel
/// may take one of these names.
pub const TRIAL_OWN_FILES: [&str; 8] = [
    "limfr",
    "trial.toml",
    "truth.csv",
    "acoeff",
    "bcoeff",
    "freq",
    "align",
    staging::MANIFEST,
];

/// The staging folders of `Trial::write`, beside the trial folder.
pub const STAGING_PREFIX: &str = ".magic-simulate.";

/// Simulates a trial without touching the file system.
pub fn simulate_in_memory(spec: &TrialSpec) -> Result<Trial, RigError> {
    simulate::run(spec)
}

/// Simulates a trial and writes its folder: roti.mg2, phi.mg2, the sensor's
/// channel files, limfr, trial.toml and truth.csv (see docs/trial-format.md).
pub fn simulate(
    spec: &TrialSpec,
    out_dir: &Path,
    overwrite: bool,
) -> Result<TrialSummary, RigError> {
    simulate_in_memory(spec)?.write(out_dir, overwrite)
}
