//! Signal processing on frames.

pub mod spectrum;
