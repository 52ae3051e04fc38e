//! A Bode figure: gain above phase (and, when given, the delay −phase/ω
//! below), all against frequency on a log axis, measured points as
//! triangles over the model's curve, reference points (a memo's table) as
//! dots. Ordinary [`Figure`] panels drawn one above the other into one
//! image, so the axes, ticks, legend and font are exactly those of every
//! other figure.

use super::figure::{Figure, Rgb, Scale, Series};
use super::font::ensure_font_registered;
use super::output::Format;
use super::render;
use super::PlotError;
use plotters::prelude::{DrawingArea, DrawingBackend};
use std::path::Path;

/// What a Bode figure shows: frequencies in Hz, gains as ratios, phases in
/// degrees.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BodeData {
    pub title: String,
    /// Text under the phase panel.
    pub caption: String,
    pub measured_label: String,
    pub measured_hz: Vec<f64>,
    pub measured_gain: Vec<f64>,
    pub measured_phase_deg: Vec<f64>,
    pub model_label: String,
    pub model_hz: Vec<f64>,
    pub model_gain: Vec<f64>,
    pub model_phase_deg: Vec<f64>,
    /// A vertical dashed line (e.g. the sampling's Nyquist frequency) with its
    /// legend text, drawn on every panel.
    pub marker: Option<(f64, String)>,
    /// Delays −phase/ω in ms, measured and model (same lengths as their
    /// frequencies): when given, a third panel under the phase.
    pub measured_delay_ms: Vec<f64>,
    pub model_delay_ms: Vec<f64>,
    /// Reference points drawn as dots over the panels they give values for.
    pub references: Vec<BodeReference>,
}

/// Points from elsewhere (e.g. the memo's Table 1) on a Bode figure: a gain
/// or a delay (ms) per frequency; an empty list is not drawn.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BodeReference {
    pub label: String,
    pub hz: Vec<f64>,
    pub gain: Vec<f64>,
    pub delay_ms: Vec<f64>,
}

/// The reference points' colours, in order (blue, red, green).
const REFERENCE_COLOURS: [Rgb; 3] = [
    Rgb(0x1f, 0x5f, 0xbf),
    Rgb(0xc8, 0x2a, 0x2a),
    Rgb(0x2a, 0x8a, 0x3a),
];

/// Pixel size of the figure with two panels (1000 × 520 each).
pub const BODE_SIZE: (u32, u32) = (1000, 1040);
/// With the delay panel: three panels of 1000 × 520.
pub const BODE_SIZE_WITH_DELAY: (u32, u32) = (1000, 1560);

impl BodeData {
    /// The figure's size: two panels, or three with the delay.
    pub fn size(&self) -> (u32, u32) {
        if self.has_delay() {
            BODE_SIZE_WITH_DELAY
        } else {
            BODE_SIZE
        }
    }

    fn has_delay(&self) -> bool {
        !self.measured_delay_ms.is_empty() || !self.model_delay_ms.is_empty()
    }

    /// The panels, gain on top, then phase, then the delay when given, as
    /// plain figures.
    pub fn panels(&self) -> Vec<Figure> {
        let (width, _) = self.size();
        let panel_height = BODE_SIZE.1 / 2;
        let panel = |title: &str,
                     y_label: &str,
                     model: &[f64],
                     measured: &[f64],
                     refs: &dyn Fn(&BodeReference) -> Vec<f64>| {
            let mut fig = Figure::new(title)
                .x_label("Frequency (Hz)")
                .y_label(y_label)
                .size(width, panel_height)
                .with_series(Series::line(
                    self.model_label.clone(),
                    self.model_hz.clone(),
                    model.to_vec(),
                ))
                .with_series(Series::triangles(
                    self.measured_label.clone(),
                    self.measured_hz.clone(),
                    measured.to_vec(),
                ));
            fig.x_axis.scale = Scale::Log;
            let mut all: Vec<f64> = model.iter().chain(measured).copied().collect();
            for (i, r) in self.references.iter().enumerate() {
                let y = refs(r);
                if !y.is_empty() {
                    all.extend(&y);
                    let mut dots = Series::points(r.label.clone(), r.hz.clone(), y);
                    // Each reference its own colour, larger than a curve's dots.
                    dots.color = REFERENCE_COLOURS[i % REFERENCE_COLOURS.len()];
                    dots.marker_px = Some(5);
                    fig.push_series(dots);
                }
            }
            if let Some((f, label)) = &self.marker {
                // The panel's own automatic range, fixed, so that the line
                // runs from the frame's bottom edge to its top.
                let (lo, hi) = super::axis::auto_linear_y_range(all.iter().copied())
                    .unwrap_or_else(|| span(all.iter()));
                fig.set_y_range(Some((lo, hi)));
                fig.push_series(Series::dashed(label.clone(), vec![*f, *f], vec![lo, hi]));
            }
            fig
        };
        let gain = panel(
            &self.title,
            "Gain",
            &self.model_gain,
            &self.measured_gain,
            &|r| r.gain.clone(),
        );
        let phase = panel(
            "",
            "Phase (°)",
            &self.model_phase_deg,
            &self.measured_phase_deg,
            &|_| Vec::new(),
        );
        let mut panels = vec![gain, phase];
        if self.has_delay() {
            panels.push(panel(
                "",
                "Delay −phase/ω (ms)",
                &self.model_delay_ms,
                &self.measured_delay_ms,
                &|r| r.delay_ms.clone(),
            ));
        }
        // One legend, under the panel that draws the most series (the last
        // on a tie, where the caption is), so every series is in it.
        let most = panels.iter().map(|p| p.series.len()).max().unwrap_or(0);
        let with_legend = panels
            .iter()
            .rposition(|p| p.series.len() == most)
            .unwrap_or(0);
        let last = panels.len() - 1;
        panels
            .into_iter()
            .enumerate()
            .map(|(i, p)| {
                let p = p.legend(i == with_legend);
                if i == last {
                    p.caption(self.caption.clone())
                } else {
                    p
                }
            })
            .collect()
    }

    fn checked_panels(&self) -> Result<Vec<Figure>, PlotError> {
        let panels = self.panels();
        for p in &panels {
            p.validate()?;
        }
        ensure_font_registered()?;
        Ok(panels)
    }

    /// The figure as PNG bytes (for a page that inlines it).
    pub fn render_png(&self) -> Result<Vec<u8>, PlotError> {
        let panels = self.checked_panels()?;
        let (pixels, size, ()) =
            super::output::with_bitmap(self.size(), 1.0, |root| draw_stacked(root, &panels))?;
        super::output::encode_png(&pixels, size, super::output::BASE_DPI)
    }

    /// Saves as PNG or SVG by the extension, whole or not at all.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        let path = path.as_ref();
        let panels = self.checked_panels()?;
        let bytes = match Format::from_path(path)? {
            Format::Png => {
                let (pixels, size, ()) = super::output::with_bitmap(self.size(), 1.0, |root| {
                    draw_stacked(root, &panels)
                })?;
                super::output::encode_png(&pixels, size, super::output::BASE_DPI)?
            }
            Format::Svg => {
                super::output::with_svg(self.size(), |root| draw_stacked(root, &panels))?
                    .into_bytes()
            }
        };
        crate::io::atomic::write(path, &bytes)?;
        Ok(())
    }
}

fn draw_stacked<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    panels: &[Figure],
) -> Result<(), PlotError> {
    let mut rest = root.clone();
    for (i, p) in panels.iter().enumerate() {
        if i + 1 == panels.len() {
            render::draw(&rest, p)?;
        } else {
            let (upper, lower) = rest.split_vertically(p.height);
            render::draw(&upper, p)?;
            rest = lower;
        }
    }
    Ok(())
}

/// The range of the values a vertical marker must cross (with the axes'
/// own margin it then reaches the frame's edges or near them).
fn span<'a>(values: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    if lo.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> BodeData {
        let f: Vec<f64> = (0..50).map(|i| 0.01 * 1.1f64.powi(i)).collect();
        BodeData {
            title: "t".into(),
            caption: "c".into(),
            measured_label: "measured".into(),
            measured_hz: vec![0.05, 0.1, 0.2],
            measured_gain: vec![1.0, 0.9, 0.8],
            measured_phase_deg: vec![-10.0, -20.0, -40.0],
            model_label: "model".into(),
            model_gain: f.iter().map(|f| 1.0 / (1.0 + f)).collect(),
            model_phase_deg: f.iter().map(|f| -100.0 * f).collect(),
            model_hz: f,
            marker: Some((1.5, "Nyquist".into())),
            ..BodeData::default()
        }
    }

    #[test]
    fn panels_share_a_log_frequency_axis_and_draw_points_over_the_curve() {
        let panels = data().panels();
        assert_eq!(panels.len(), 2);
        for fig in &panels {
            assert_eq!(fig.x_axis.scale, Scale::Log);
            assert_eq!(fig.series.len(), 3);
            assert_eq!(fig.series[1].style, super::super::Style::Triangles);
            fig.validate().unwrap();
        }
        assert_eq!(panels[0].height + panels[1].height, BODE_SIZE.1);
    }

    /// The Nyquist line runs from the frame's bottom edge to its top: its
    /// ends are the panel's y range, which holds every value drawn with the
    /// automatic margin (8 % of the span each side).
    #[test]
    fn the_marker_line_spans_its_panel_from_edge_to_edge() {
        for fig in data().panels() {
            let line = fig.series.last().unwrap();
            assert_eq!(line.x, [1.5, 1.5]);
            let (lo, hi) = fig.y_left.range.expect("the panel's range is fixed");
            assert_eq!(line.y, [lo, hi]);
            let values: Vec<f64> = fig.series[..2].iter().flat_map(|s| s.y.clone()).collect();
            let (min, max) = values
                .iter()
                .fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
            let pad = 0.08 * (max - min);
            assert!((lo - (min - pad)).abs() < 1e-12 && (hi - (max + pad)).abs() < 1e-12);
        }
    }

    #[test]
    fn a_delay_panel_and_reference_dots_are_drawn_when_given() {
        let mut d = data();
        d.measured_delay_ms = vec![500.0, 550.0, 600.0];
        d.model_delay_ms = d.model_hz.iter().map(|f| 500.0 + 100.0 * f).collect();
        d.references = vec![BodeReference {
            label: "memo".into(),
            hz: vec![0.1, 0.2],
            gain: vec![0.9, 0.8],
            delay_ms: vec![],
        }];
        let panels = d.panels();
        assert_eq!(panels.len(), 3);
        assert_eq!(d.size(), BODE_SIZE_WITH_DELAY);
        assert_eq!(panels.iter().map(|p| p.height).sum::<u32>(), d.size().1);
        // Gain: model, measured, the reference's dots, the marker.
        assert_eq!(panels[0].series.len(), 4);
        assert_eq!(panels[0].series[2].style, super::super::Style::Points);
        assert_eq!(panels[0].series[2].y, [0.9, 0.8]);
        // No delays given for the reference: none drawn on the delay panel.
        assert_eq!(panels[2].series.len(), 3);
        assert_eq!(panels[2].series[1].y, [500.0, 550.0, 600.0]);
        let dir = tempfile::tempdir().unwrap();
        d.save(dir.path().join("b.png")).unwrap();
        let img = image::open(dir.path().join("b.png")).unwrap();
        assert_eq!((img.width(), img.height()), BODE_SIZE_WITH_DELAY);
    }

    #[test]
    fn saves_png_and_svg_and_refuses_other_extensions() {
        let dir = tempfile::tempdir().unwrap();
        data().save(dir.path().join("b.png")).unwrap();
        data().save(dir.path().join("b.svg")).unwrap();
        let png = std::fs::read(dir.path().join("b.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(data().save(dir.path().join("b.txt")).is_err());
        let mut bad = data();
        bad.measured_gain[1] = f64::NAN;
        assert!(bad.save(dir.path().join("c.png")).is_err());
        assert!(!dir.path().join("c.png").exists());
    }
}
