//! The embedded plot font.
//!
//! plotters is built with its `ab_glyph` feature only (no `ttf` feature, so no font-kit and no
//! system font lookup): a font must be registered from bytes before any text is drawn. We
//! embed DejaVu Sans 2.37 (`assets/DejaVuSans.ttf`, licence in `assets/DEJAVU-LICENSE.txt`) and
//! register it once per process under two family names:
//!
//! - [`FONT_FAMILY`] (`"DejaVu Sans, sans-serif"`), which every plot of this crate uses. In the
//!   SVG output the family name is written verbatim into the `font-family` attribute, where it
//!   is a CSS fallback list: a viewer uses DejaVu Sans when it has it (then the text matches
//!   the PNG exactly) and its own sans-serif font otherwise;
//! - `"sans-serif"`, plotters' default family, so that any text style left at its default also
//!   finds a font instead of failing at draw time.

use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::ReportError;

/// The font family name under which the embedded DejaVu Sans is registered and with which all
/// plots of this crate draw their text.
pub const FONT_FAMILY: &str = "DejaVu Sans, sans-serif";

/// The embedded font file.
static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Whether registration succeeded; set once per process.
static REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers the embedded DejaVu Sans with plotters (once per process; later calls are cheap)
/// and returns the family name to use in text styles, [`FONT_FAMILY`].
///
/// The plot functions of this crate call it themselves; call it only when drawing with
/// plotters directly.
pub fn register_font() -> Result<&'static str, ReportError> {
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok()
            && plotters::style::register_font("sans-serif", FontStyle::Normal, DEJAVU_SANS).is_ok()
    });
    if ok {
        Ok(FONT_FAMILY)
    } else {
        Err(ReportError::Font)
    }
}
