//! A Bode figure: gain above phase, both against frequency on a log axis,
//! measured points as triangles over the model's curve. Two ordinary
//! [`Figure`] panels drawn one above the other into one image, so the axes,
//! ticks, legend and font are exactly those of every other figure.

use super::figure::{Figure, Scale, Series};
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
    /// legend text, drawn on both panels.
    pub marker: Option<(f64, String)>,
}

/// Pixel size of the whole figure (two panels of 1000 × 520).
pub const BODE_SIZE: (u32, u32) = (1000, 1040);

impl BodeData {
    /// The two panels, gain on top, as plain figures.
    pub fn panels(&self) -> (Figure, Figure) {
        let (width, height) = BODE_SIZE;
        let panel = |title: &str, y_label: &str, model: &[f64], measured: &[f64]| {
            let mut fig = Figure::new(title)
                .x_label("Frequency (Hz)")
                .y_label(y_label)
                .size(width, height / 2)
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
            if let Some((f, label)) = &self.marker {
                let (lo, hi) = span(model.iter().chain(measured));
                fig.push_series(Series::dashed(label.clone(), vec![*f, *f], vec![lo, hi]));
            }
            fig
        };
        // One legend, under the phase panel with the caption.
        let gain = panel(&self.title, "Gain", &self.model_gain, &self.measured_gain).legend(false);
        let phase = panel(
            "",
            "Phase (°)",
            &self.model_phase_deg,
            &self.measured_phase_deg,
        )
        .caption(self.caption.clone());
        (gain, phase)
    }

    /// The figure as PNG bytes (for a page that inlines it).
    pub fn render_png(&self) -> Result<Vec<u8>, PlotError> {
        let (gain, phase) = self.panels();
        gain.validate()?;
        phase.validate()?;
        ensure_font_registered()?;
        let (pixels, size, ()) =
            super::output::with_bitmap(BODE_SIZE, 1.0, |root| draw_stacked(root, &gain, &phase))?;
        super::output::encode_png(&pixels, size, super::output::BASE_DPI)
    }

    /// Saves as PNG or SVG by the extension, whole or not at all.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        let path = path.as_ref();
        let (gain, phase) = self.panels();
        gain.validate()?;
        phase.validate()?;
        ensure_font_registered()?;
        let (width, height) = BODE_SIZE;
        let bytes = match Format::from_path(path)? {
            Format::Png => {
                let (pixels, size, ()) =
                    super::output::with_bitmap((width, height), 1.0, |root| {
                        draw_stacked(root, &gain, &phase)
                    })?;
                super::output::encode_png(&pixels, size, super::output::BASE_DPI)?
            }
            Format::Svg => {
                super::output::with_svg((width, height), |root| draw_stacked(root, &gain, &phase))?
                    .into_bytes()
            }
        };
        crate::io::atomic::write(path, &bytes)?;
        Ok(())
    }
}

fn draw_stacked<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    top: &Figure,
    bottom: &Figure,
) -> Result<(), PlotError> {
    let (upper, lower) = root.split_vertically(top.height);
    render::draw(&upper, top)?;
    render::draw(&lower, bottom)?;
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
        }
    }

    #[test]
    fn panels_share_a_log_frequency_axis_and_draw_points_over_the_curve() {
        let (gain, phase) = data().panels();
        for fig in [&gain, &phase] {
            assert_eq!(fig.x_axis.scale, Scale::Log);
            assert_eq!(fig.series.len(), 3);
            assert_eq!(fig.series[1].style, super::super::Style::Triangles);
            fig.validate().unwrap();
        }
        assert_eq!(gain.height + phase.height, BODE_SIZE.1);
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
