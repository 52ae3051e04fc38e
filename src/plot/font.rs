//! The embedded font: DejaVu Sans, registered with plotters once per process.
//!
//! No system fonts and no fontconfig: the same bytes everywhere make the
//! golden images reproducible on any machine.

use super::PlotError;
use plotters::style::{register_font, FontStyle};
use std::sync::OnceLock;

/// The family name every text style of this module asks for.
pub const FONT_FAMILY: &str = "sans-serif";

/// DejaVu Sans (Bitstream Vera licence, see assets/fonts/DejaVuSans-LICENSE.txt).
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

static FONT: OnceLock<ab_glyph::FontRef<'static>> = OnceLock::new();

/// The embedded font for our own text layout (`text.rs`). The bytes are
/// checked by a unit test, so a broken embed fails the build's tests, not a run.
pub(crate) fn dejavu() -> &'static ab_glyph::FontRef<'static> {
    FONT.get_or_init(|| {
        ab_glyph::FontRef::try_from_slice(DEJAVU_SANS).expect("the embedded DejaVu Sans parses")
    })
}

static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

/// Registers the embedded font; cheap after the first call. Every drawing
/// entry point calls it first, since drawing before registration fails with
/// `FontUnavailable`.
pub fn ensure_font_registered() -> Result<(), PlotError> {
    REGISTERED
        .get_or_init(|| {
            // plotters' InvalidFont has no Debug, so match rather than unwrap.
            match register_font(FONT_FAMILY, FontStyle::Normal, DEJAVU_SANS) {
                Ok(()) => Ok(()),
                Err(_) => Err("embedded DejaVu Sans is not a valid TrueType font".to_string()),
            }
        })
        .clone()
        .map_err(PlotError::Font)
}
