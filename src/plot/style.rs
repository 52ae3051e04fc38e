//! The memo's look in one place: black on white, sizes of text, marks and dashes.

use super::figure::Rgb;
use super::font::FONT_FAMILY;
use plotters::style::{Color, RGBColor, ShapeStyle, TextStyle};

pub const TITLE_PX: f64 = 24.0;
pub const AXIS_LABEL_PX: f64 = 18.0;
pub const TICK_LABEL_PX: f64 = 15.0;
pub const LEGEND_PX: f64 = 15.0;
pub const CAPTION_PX: f64 = 15.0;
/// Half-height of a measured-value triangle, in pixels (Figs. 7-30).
pub const TRIANGLE_PX: i32 = 5;
pub const POINT_PX: i32 = 2;
pub const LINE_WIDTH: u32 = 2;
/// Dash and gap lengths, in pixels, for dashed curves and reference lines.
pub const DASH_PX: i32 = 9;
pub const GAP_PX: i32 = 6;
/// Half-height of the end caps of a delay bar (Figs. 24-26).
pub const BAR_CAP_PX: i32 = 6;
/// Grid lines (`grid`), light enough not to compete with the data.
pub const GRID: Rgb = Rgb(0xdd, 0xdd, 0xdd);

pub fn color(rgb: Rgb) -> RGBColor {
    RGBColor(rgb.0, rgb.1, rgb.2)
}

pub fn text(px: f64) -> TextStyle<'static> {
    TextStyle::from((FONT_FAMILY, px).into_font()).color(&plotters::style::BLACK)
}

pub fn stroke(rgb: Rgb, width: u32) -> ShapeStyle {
    color(rgb).stroke_width(width)
}

use plotters::style::IntoFont;

/// Pixel offsets of an open triangle's outline around its centre, closed, so
/// the curve under a measured value stays visible (Figs. 7-30).
pub fn triangle_outline(h: i32) -> Vec<(i32, i32)> {
    vec![(0, -h), (h, h * 4 / 5), (-h, h * 4 / 5), (0, -h)]
}
