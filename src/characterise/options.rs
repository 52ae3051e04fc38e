//! What a characterisation is given and how it fails.

use std::path::PathBuf;

/// Which table orientations the planned programme uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableChoice {
    Vert,
    Horiz,
    Both,
}

impl TableChoice {
    pub fn parse(text: &str) -> Result<Self, CharacteriseError> {
        match text {
            "vert" => Ok(TableChoice::Vert),
            "horiz" => Ok(TableChoice::Horiz),
            "both" => Ok(TableChoice::Both),
            other => Err(CharacteriseError::Input(format!(
                "--table '{other}': give vert, horiz or both"
            ))),
        }
    }
}

/// The options of `magic characterise`.
#[derive(Debug, Clone)]
pub struct CharacteriseOptions {
    /// The sensor file as given (for messages and the sheet).
    pub sensor_path: String,
    /// The file's text (the nominal view is read from it).
    pub sensor_text: String,
    pub out_dir: PathBuf,
    /// Recorded trial folders; empty = plan and simulate the programme.
    pub trials: Vec<PathBuf>,
    pub table: TableChoice,
    /// Independent repetitions of the whole planned programme (seeds).
    pub seeds: usize,
    /// The small programme (seconds, not minutes).
    pub quick: bool,
    /// Worker threads (0 = one per core).
    pub jobs: usize,
    /// First seed of the planned trials.
    pub seed: u64,
    /// Sizes of the planned programme in place of quick/full (tests).
    pub programme: Option<Programme>,
    pub budget: crate::budget::Budget,
}

/// Why a characterisation failed; nothing is written when it does.
#[derive(Debug, thiserror::Error)]
pub enum CharacteriseError {
    /// Bad options or a programme that cannot give what is asked.
    #[error("{0}")]
    Input(String),
    /// A trial folder that cannot be read.
    #[error("{0}")]
    Trial(String),
    #[error("{0}")]
    Rig(#[from] crate::rig::RigError),
    #[error("{0}")]
    Io(#[from] crate::io::IoError),
    #[error("{0}")]
    Budget(#[from] crate::budget::BudgetError),
    /// What a channel should read could not be had (its message names the
    /// trial or the file).
    #[error(transparent)]
    Reference(#[from] crate::reference::ReferenceError),
    #[error("{0}")]
    Lock(#[from] crate::batch::BatchError),
    #[error("{0}")]
    Plot(String),
    #[error("cannot start the worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
}

/// The planned programme's sizes.
#[derive(Debug, Clone, PartialEq)]
pub struct Programme {
    pub static_s: f64,
    pub sweep_hz: Vec<f64>,
    /// Samples at 3 Hz per sweep trial.
    pub sweep_points: usize,
    pub amplitude_deg: f64,
}

impl Programme {
    pub fn quick() -> Self {
        Programme {
            static_s: 2400.0,
            sweep_hz: vec![0.05, 0.11, 0.21, 0.31, 0.5, 0.8],
            sweep_points: 600,
            amplitude_deg: 20.0,
        }
    }

    pub fn full() -> Self {
        Programme {
            static_s: 14_400.0,
            sweep_hz: vec![0.02, 0.05, 0.11, 0.21, 0.31, 0.5, 0.8, 1.2],
            sweep_points: 2048,
            amplitude_deg: 20.0,
        }
    }
}
