//! The one error type of the plotting layer.

use std::path::PathBuf;

/// Everything that can go wrong between a [`crate::plot::Figure`] and a file.
/// Messages say what was expected and what was found.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("the figure has no series: expected at least one to draw")]
    NoSeries,
    #[error("series '{series}' is empty: expected at least one point")]
    EmptySeries { series: String },
    #[error("series '{series}' has {x_len} x values but {y_len} y values: expected equal lengths")]
    LengthMismatch {
        series: String,
        x_len: usize,
        y_len: usize,
    },
    #[error(
        "series '{series}': {axis} value at index {index} is {value}: expected a finite number"
    )]
    NonFinite {
        series: String,
        axis: &'static str,
        index: usize,
        value: f64,
    },
    #[error("{what} is {value}: expected a finite number")]
    NonFiniteParameter { what: String, value: f64 },
    #[error("{axis} range {min}..{max} is invalid: expected finite bounds with min < max{extra}")]
    InvalidRange {
        axis: &'static str,
        min: f64,
        max: f64,
        extra: &'static str,
    },
    #[error("the {axis} axis is logarithmic but none of its values is positive: expected at least one value > 0")]
    NoPositiveValues { axis: &'static str },
    #[error("figure size {width}x{height} is invalid: expected each side between {min} and {max} pixels")]
    InvalidSize {
        width: u32,
        height: u32,
        min: u32,
        max: u32,
    },
    #[error("print scale {scale} is invalid: expected a finite number from {min} to {max}")]
    InvalidScale { scale: f64, min: f64, max: f64 },
    #[error("print scale {scale} makes a {width}x{height} image: expected at most {limit} pixels")]
    ScaledTooLarge {
        scale: f64,
        width: u32,
        height: u32,
        limit: u64,
    },
    #[error("cannot save '{path}': expected a .png or .svg extension, found {found}")]
    UnsupportedExtension { path: PathBuf, found: String },
    #[error(
        "panel {panel} of {panels} holds no series: every panel up to the last used needs one"
    )]
    EmptyPanel { panel: usize, panels: usize },
    #[error("a figure with stacked panels has no right-hand axis: put each quantity in a panel of its own")]
    RightAxisInPanels,
    #[error("cannot register the embedded font: {0}")]
    Font(String),
    #[error("drawing failed: {0}")]
    Draw(String),
    #[error("PNG encoding failed: {0}")]
    Encode(String),
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
}

impl PlotError {
    /// Wraps any plotters drawing error, whose types differ per backend.
    pub(crate) fn draw(error: impl std::fmt::Display) -> Self {
        PlotError::Draw(error.to_string())
    }
}
