//! MAGIC reborn: the frame engine, trial-file I/O and the Rhai macro layer
//! of DREP Technical Memorandum 90-14's sensor-evaluation workflow.

pub mod armfit;
pub mod dsp;
pub mod io;
pub mod rig;
