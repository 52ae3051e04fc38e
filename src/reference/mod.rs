//! What a sensor's channel should read, from the rig's own encoders: a
//! trial as a measurement reads it (`recording.rs`: trial.toml's `[spec]`,
//! `[data_system]` and calibrations, `roti.mg2`, `phi.mg2`, the channels,
//! never `truth.csv` or `[sensor]`), the sensor file as its datasheet
//! (`nominal.rs`), the table's motion fitted to `phi.mg2` and the case's
//! inputs from the rig's geometry (`model.rs`, the job of the memo's macro
//! `accs` for the arm still), and least squares with covariance
//! (`lsq.rs`). One definition below `sweep` and `characterise`, which
//! both measure a channel against it.

pub mod lsq;
pub mod model;
pub mod nominal;
pub mod recording;

pub use model::{
    drive_probe, expected, harmonic_fit, sensed, sensed_vector, table_axis, CaseState, DriveProbe,
    RigModel, TableAngle, TABLE_HARMONICS,
};
pub use nominal::nominal_view;
pub use recording::{DataSystem, Recording, Series};

/// Why a trial or a sensor file cannot give a reference. The message names
/// the trial or the file.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// The sensor file or a setting the reference needs is unusable.
    #[error("{0}")]
    Input(String),
    /// A trial folder (or a simulated trial) that cannot be read.
    #[error("{0}")]
    Trial(String),
    #[error("{0}")]
    Rig(#[from] crate::rig::RigError),
    #[error("{0}")]
    Io(#[from] crate::io::IoError),
}
