//! MAGIC reborn: the frame engine, trial-file I/O and the Rhai macro layer
//! of DREP Technical Memorandum 90-14's sensor-evaluation workflow, with the
//! rig's digital twin, the arm-speed fit, and the memo's figures.

pub mod armfit;
pub mod batch;
pub mod budget;
pub mod characterise;
pub mod classic;
pub mod cli;
pub mod dsp;
pub mod frames;
pub mod fuzzing;
pub mod io;
pub mod macro_sources;
pub mod memo;
pub mod paper;
pub mod plot;
pub mod reference;
pub mod rig;
pub mod script;
pub mod sweep;

/// The engine's version (the crate's), as `magic --version` prints it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
