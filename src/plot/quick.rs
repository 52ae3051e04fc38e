//! The one-line common case: several curves against one x axis in seconds.

use super::figure::{Figure, Series};
use super::PlotError;
use std::path::Path;

/// Plots each `(label, y)` as a solid curve against `x` and saves to `path`
/// (PNG or SVG by extension).
pub fn quick_plot(
    path: impl AsRef<Path>,
    x: &[f64],
    series: &[(&str, &[f64])],
) -> Result<(), PlotError> {
    let figure = series.iter().fold(Figure::new(""), |fig, (label, y)| {
        fig.with_series(Series::line(*label, x.to_vec(), y.to_vec()))
    });
    figure.save(path)
}
