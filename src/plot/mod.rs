//! Figures from data, in the look of the memo's plots: measured values as
//! triangles over a calculated curve, time in seconds on the x axis.
//!
//! Build a [`Figure`] from [`Series`] (plus [`RefLine`]s and [`DelayBar`]s),
//! then [`Figure::save`] it as PNG or SVG. Text uses the embedded DejaVu Sans
//! font, so output is byte-identical on every machine.

mod axis;
mod bode;
mod clip;
mod error;
mod figure;
mod font;
mod footer;
mod output;
mod quick;
mod render;
mod style;
pub mod text;

pub use axis::format_tick;
pub use bode::{BodeData, BodeReference, BODE_SIZE, BODE_SIZE_WITH_DELAY};
pub use error::PlotError;
pub use figure::{
    cycle_colour, named_colour, Axis, AxisSide, DelayBar, Figure, Note, NotePlace, RefLine, Rgb,
    Scale, Series, Style, COLOUR_NAMES, DEFAULT_SIZE, MAX_PANELS, NAMED_COLOURS, SIZE_LIMITS,
};
pub use font::{ensure_font_registered, FONT_FAMILY};
pub use output::{check_scale, text_image, Format, BASE_DPI, SCALE_LIMITS, TEXT_IMAGE_MARGIN};
pub use quick::quick_plot;
pub use render::PixelLayout;
