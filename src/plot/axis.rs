//! Axis planning: the plotted range (auto with a margin, or fixed), the tick
//! positions and their labels, and the mapping of log axes to decades.
//!
//! Log axes are drawn as linear axes in log10 space, so every axis has one
//! coordinate type and the tick labels stay under our control.

use super::figure::{Axis, Scale};
use super::PlotError;

/// Fraction of the data span added at each end of an automatic range.
pub const AUTO_MARGIN_X: f64 = 0.02;
pub const AUTO_MARGIN_Y: f64 = 0.08;
/// An automatic log range spans at most this many decades below its maximum
/// (a spectrum's near-zero DC bin would otherwise squash the plot).
pub const MAX_LOG_DECADES: f64 = 8.0;
/// Magnitudes from which linear tick labels switch to scientific notation.
const SCI_ABOVE: f64 = 1e5;
const SCI_BELOW: f64 = 1e-4;

/// A planned axis: range and ticks in plot space (log10 of the value for log axes).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct AxisPlan {
    pub scale: Scale,
    pub lo: f64,
    pub hi: f64,
    pub ticks: Vec<f64>,
    labels: Vec<String>,
}

impl AxisPlan {
    /// Plans an axis from its settings and the values drawn against it.
    /// `name` appears in error messages ("x", "left y", "right y").
    pub fn plan(
        name: &'static str,
        axis: &Axis,
        values: impl Iterator<Item = f64>,
        margin: f64,
        target_ticks: usize,
    ) -> Result<Self, PlotError> {
        let (lo, hi) = match (axis.scale, axis.range) {
            (Scale::Linear, Some((min, max))) => {
                check_range(name, min, max, "")?;
                (min, max)
            }
            (Scale::Log, Some((min, max))) => {
                check_range(name, min, max, " and min > 0 on a log axis")?;
                if min <= 0.0 {
                    return Err(PlotError::InvalidRange {
                        axis: name,
                        min,
                        max,
                        extra: " and min > 0 on a log axis",
                    });
                }
                (min.log10(), max.log10())
            }
            (Scale::Linear, None) => {
                let (min, max) = min_max(values).ok_or(PlotError::NoSeries)?;
                with_margin(widen_if_flat(min, max), margin)
            }
            (Scale::Log, None) => {
                let (min, max) = min_max(values.filter(|v| *v > 0.0))
                    .ok_or(PlotError::NoPositiveValues { axis: name })?;
                let (lmin, lmax) = (min.log10().max(max.log10() - MAX_LOG_DECADES), max.log10());
                let (lmin, lmax) = if lmax - lmin < 1e-9 {
                    (lmin - 0.5, lmax + 0.5)
                } else {
                    (lmin, lmax)
                };
                with_margin((lmin, lmax), margin)
            }
        };
        let (ticks, labels) = match axis.scale {
            Scale::Linear => linear_ticks(lo, hi, target_ticks),
            Scale::Log => log_ticks(lo, hi),
        };
        Ok(AxisPlan {
            scale: axis.scale,
            lo,
            hi,
            ticks,
            labels,
        })
    }

    /// Maps a data value into plot space; non-positive values on a log axis
    /// go far below the range, so clipping drops them off the bottom.
    pub fn to_plot(&self, value: f64) -> f64 {
        match self.scale {
            Scale::Linear => value,
            Scale::Log if value > 0.0 => value.log10(),
            Scale::Log => self.lo - 1000.0 * (self.hi - self.lo),
        }
    }

    /// The label of a tick given in plot space (as plotters hands it back).
    pub fn label_of(&self, tick: f64) -> String {
        self.ticks
            .iter()
            .position(|t| (t - tick).abs() <= 1e-9 * (1.0 + t.abs()))
            .map(|i| self.labels[i].clone())
            .unwrap_or_default()
    }
}

fn check_range(
    name: &'static str,
    min: f64,
    max: f64,
    extra: &'static str,
) -> Result<(), PlotError> {
    if min.is_finite() && max.is_finite() && min < max {
        Ok(())
    } else {
        Err(PlotError::InvalidRange {
            axis: name,
            min,
            max,
            extra,
        })
    }
}

fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// A constant series still needs a span to draw against.
fn widen_if_flat(min: f64, max: f64) -> (f64, f64) {
    if max - min > 1e-12 * (min.abs() + max.abs()).max(1e-300) {
        (min, max)
    } else {
        let pad = (min.abs() * 0.1).max(1.0);
        (min - pad, max + pad)
    }
}

/// The range a linear y axis takes on its own for `values` (their span,
/// widened if flat, plus the automatic margin): for a figure that must know
/// its frame's edges, e.g. to draw a line from edge to edge.
pub(crate) fn auto_linear_y_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (min, max) = min_max(values.filter(|v| v.is_finite()))?;
    Some(with_margin(widen_if_flat(min, max), AUTO_MARGIN_Y))
}

fn with_margin((lo, hi): (f64, f64), margin: f64) -> (f64, f64) {
    let pad = (hi - lo) * margin;
    (lo - pad, hi + pad)
}

/// A "nice" step (1, 2, 2.5 or 5 times a power of ten) giving about `target` ticks.
pub(crate) fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let normalised = raw / magnitude;
    let nice = [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .find(|n| normalised <= *n * 1.000_001)
        .unwrap_or(10.0);
    nice * magnitude
}

fn linear_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, Vec<String>) {
    let step = nice_step(hi - lo, target);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let ticks: Vec<f64> = (first..=last).map(|k| k as f64 * step).collect();
    let largest = ticks.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    let labels = ticks
        .iter()
        .map(|t| format_tick(*t, step, largest))
        .collect();
    (ticks, labels)
}

/// Formats a tick with just the digits its step needs: "200", "0.25", "-1.5",
/// "2e-5"; never "200.0" nor "-0".
pub fn format_tick(value: f64, step: f64, largest: f64) -> String {
    if value.abs() < step * 1e-6 {
        return "0".to_string();
    }
    if !(SCI_BELOW..SCI_ABOVE).contains(&largest) {
        let digits = (largest.log10().floor() - step.log10().floor()).max(0.0) as usize
            + usize::from(needs_extra_digit(step));
        return format_scientific(value, digits);
    }
    format!("{value:.*}", decimals_for(step))
}

/// Decimal places that show every multiple of `step` exactly.
fn decimals_for(step: f64) -> usize {
    let base = (-step.log10().floor()).max(0.0) as usize;
    base + usize::from(needs_extra_digit(step))
}

/// 2.5 x 10^k needs one digit more than its power of ten, below 10 (25
/// and 250 are whole numbers).
fn needs_extra_digit(step: f64) -> bool {
    if step.log10().floor() >= 1.0 {
        return false;
    }
    let mantissa = step / 10f64.powf(step.log10().floor());
    (mantissa - mantissa.round()).abs() > 1e-6
}

/// "1.5e-5" rather than Rust's "1.5000000000000002e-5".
fn format_scientific(value: f64, digits: usize) -> String {
    let text = format!("{value:.digits$e}");
    match text.split_once('e') {
        Some((mantissa, exponent)) if mantissa.contains('.') => {
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            format!("{mantissa}e{exponent}")
        }
        _ => text,
    }
}

/// Ticks at every whole decade, labelled 10ⁿ (every other one when more
/// than eight are in view, so labels do not crowd); with less than two
/// decades in view, also at 2 and 5, labelled plainly.
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<String>) {
    let first = lo.ceil() as i64;
    let last = hi.floor() as i64;
    let decades = (last - first + 1).max(0) as usize;
    if decades < 2 {
        let mut values = Vec::new();
        for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
            for m in [1.0, 2.0, 5.0] {
                let v = m * 10f64.powi(d as i32);
                if v.log10() >= lo - 1e-12 && v.log10() <= hi + 1e-12 {
                    values.push(v);
                }
            }
        }
        let ticks = values.iter().map(|v| v.log10()).collect();
        let labels = values.iter().map(|v| format_plain_log_value(*v)).collect();
        return (ticks, labels);
    }
    let stride = decades.div_ceil(8).max(1) as i64;
    // Label the decades that are multiples of the stride, so 10⁰ is labelled.
    let ticks = (first..=last).map(|d| d as f64).collect();
    let labels = (first..=last)
        .map(|d| {
            if d.rem_euclid(stride) == 0 {
                power_of_ten(d)
            } else {
                String::new()
            }
        })
        .collect();
    (ticks, labels)
}

/// "10⁵", "10⁻³", "10⁰" in Unicode superscripts (DejaVu Sans has them).
pub fn power_of_ten(exponent: i64) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut out = String::from("10");
    if exponent < 0 {
        out.push('⁻');
    }
    for c in exponent.unsigned_abs().to_string().chars() {
        out.push(SUP[c.to_digit(10).unwrap_or(0) as usize]);
    }
    out
}

/// 2 and 5 ticks inside one or two decades: plain numbers.
fn format_plain_log_value(value: f64) -> String {
    let exponent = value.log10().floor();
    if (-3.0..=4.0).contains(&exponent) {
        let decimals = (-exponent).max(0.0) as usize;
        format!("{value:.decimals$}")
    } else {
        format_scientific(value, 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_no_spurious_decimals() {
        assert_eq!(format_tick(200.0, 50.0, 400.0), "200");
        assert_eq!(format_tick(0.25, 0.25, 1.0), "0.25");
        assert_eq!(format_tick(0.30000000000000004, 0.1, 1.0), "0.3");
        assert_eq!(format_tick(-1e-17, 0.1, 1.0), "0");
        assert_eq!(format_tick(3.0000000000000004e-5, 1e-5, 5e-5), "3e-5");
        assert_eq!(format_tick(2.5e5, 5e4, 5e5), "2.5e5");
        // A step of 25 or 250 is whole: no ".0" (a Bode phase axis).
        assert_eq!(format_tick(-25.0, 25.0, 150.0), "-25");
        assert_eq!(format_tick(-150.0, 25.0, 150.0), "-150");
        assert_eq!(format_tick(750.0, 250.0, 1000.0), "750");
        assert_eq!(format_tick(7.5, 2.5, 10.0), "7.5");
    }

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(10.0, 5), 2.0);
        assert_eq!(nice_step(1.0, 4), 0.25);
        assert_eq!(nice_step(700.0, 8), 100.0);
    }

    #[test]
    fn log_ticks_are_decades() {
        let (ticks, labels) = log_ticks(-6.2, 0.3);
        assert_eq!(ticks.len(), 7);
        assert_eq!(labels.first().unwrap(), "10⁻⁶");
        assert_eq!(labels[4], "10⁻²");
        assert_eq!(labels.last().unwrap(), "10⁰");
        // Ten decades (Fig. 5): a tick at each, none skipped, every other
        // labelled, 10⁰ among them, all in one notation.
        let (ticks, labels) = log_ticks(-4.3, 5.2);
        assert_eq!(ticks, (-4..=5).map(|d| d as f64).collect::<Vec<_>>());
        assert_eq!(
            labels,
            ["10⁻⁴", "", "10⁻²", "", "10⁰", "", "10²", "", "10⁴", ""]
        );
        assert_eq!(power_of_ten(-13), "10⁻¹³");
    }

    #[test]
    fn auto_range_has_margin_and_flat_data_still_spans() {
        let axis = Axis::default();
        let plan = AxisPlan::plan("y", &axis, [0.0, 10.0].into_iter(), 0.1, 5).unwrap();
        assert_eq!((plan.lo, plan.hi), (-1.0, 11.0));
        let flat = AxisPlan::plan("y", &axis, [3.0, 3.0].into_iter(), 0.0, 5).unwrap();
        assert!(flat.lo < 3.0 && flat.hi > 3.0);
    }

    #[test]
    fn log_axis_without_positive_values_is_an_error() {
        let axis = Axis {
            scale: Scale::Log,
            ..Axis::default()
        };
        let err = AxisPlan::plan("left y", &axis, [0.0, -1.0].into_iter(), 0.0, 5).unwrap_err();
        assert!(err.to_string().contains("logarithmic"), "{err}");
    }
}
