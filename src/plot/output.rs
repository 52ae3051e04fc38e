//! From a figure to bytes and files: PNG (RGB, deterministic) or SVG, chosen
//! by the file extension, written atomically through `crate::io::atomic`.

use super::figure::Figure;
use super::font::ensure_font_registered;
use super::render;
use super::PlotError;
use image::ImageEncoder;
use plotters::prelude::{BitMapBackend, IntoDrawingArea, SVGBackend};
use std::path::Path;

/// The output formats `Figure::save` understands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Png,
    Svg,
}

impl Format {
    /// Picks the format from the extension (case-insensitive); anything else is an error.
    pub fn from_path(path: &Path) -> Result<Self, PlotError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            other => Err(PlotError::UnsupportedExtension {
                path: path.to_path_buf(),
                found: match other {
                    Some(e) => format!("'.{e}'"),
                    None => "no extension".to_string(),
                },
            }),
        }
    }
}

impl Figure {
    /// Renders to raw RGB8 pixels, row-major, `width * height * 3` bytes.
    pub fn render_rgb(&self) -> Result<Vec<u8>, PlotError> {
        Ok(self.render_rgb_with_layout()?.0)
    }

    /// [`Figure::render_rgb`], with where the plotting rectangle and the
    /// footer landed (for tests that check what was drawn where).
    pub fn render_rgb_with_layout(&self) -> Result<(Vec<u8>, render::PixelLayout), PlotError> {
        self.validate()?;
        ensure_font_registered()?;
        let mut pixels = vec![0u8; self.width as usize * self.height as usize * 3];
        let layout = {
            let root = BitMapBackend::with_buffer(&mut pixels, (self.width, self.height))
                .into_drawing_area();
            render::draw(&root, self)?
        };
        Ok((pixels, layout))
    }

    /// Renders to PNG file contents.
    pub fn render_png(&self) -> Result<Vec<u8>, PlotError> {
        let pixels = self.render_rgb()?;
        let mut png = Vec::new();
        // Fast deflate and the `Up` filter: a plot's rows are mostly alike,
        // so this is as small as the adaptive filter and far quicker.
        use image::codecs::png::{CompressionType, FilterType, PngEncoder};
        PngEncoder::new_with_quality(&mut png, CompressionType::Fast, FilterType::Up)
            .write_image(&pixels, self.width, self.height, image::ColorType::Rgb8)
            .map_err(|e| PlotError::Encode(e.to_string()))?;
        Ok(png)
    }

    /// Renders to SVG text.
    pub fn render_svg(&self) -> Result<String, PlotError> {
        self.validate()?;
        ensure_font_registered()?;
        let mut svg = String::new();
        {
            let root =
                SVGBackend::with_string(&mut svg, (self.width, self.height)).into_drawing_area();
            render::draw(&root, self)?;
        }
        Ok(svg)
    }

    /// Saves as PNG or SVG by the path's extension. The file appears whole or
    /// not at all (temporary file, then rename).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        let path = path.as_ref();
        let bytes = match Format::from_path(path)? {
            Format::Png => self.render_png()?,
            Format::Svg => self.render_svg()?.into_bytes(),
        };
        crate::io::atomic::write(path, &bytes)?;
        Ok(())
    }
}
