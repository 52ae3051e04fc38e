//! MAGIC reborn: the frame engine, trial-file I/O and the Rhai macro layer
//! of DREP Technical Memorandum 90-14's sensor-evaluation workflow.

pub mod cli;
pub mod dsp;
pub mod frames;
pub mod io;
pub mod plot;
pub mod script;
