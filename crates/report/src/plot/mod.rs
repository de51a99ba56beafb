//! Plots of plain data, written as PNG or SVG by file extension.
//!
//! Four kinds, each a data struct and a function (all take the output path first):
//!
//! | function | struct | the paper's figures |
//! |---|---|---|
//! | [`time_series`] | [`TimeSeriesPlot`] | 5, 6, 10: x1(t) with the flange positions +-delta |
//! | [`scatter`] | [`ScatterPlot`] | 3, 4, 7, 8, 9, 13 (amplitude diagrams), 11, 12 (sections), 14 (return map) |
//! | [`branches`] | [`BranchPlot`] | continuation diagrams: stable solid, unstable dashed |
//! | [`line_xy`] | [`LinePlot`] | curves with error bars or bands (Lyapunov exponent against V) |
//!
//! Defaults aim at a figure that can go into a report unchanged: 1200 x 800 px, axis labels
//! with units, fonts of 19-30 px at that size (scaled with the image), a faint grid, a frame,
//! a colour-blind-safe palette (Okabe & Ito, "Color universal design", 2002, with black
//! first), and points of 1 px radius so that a dense chaotic band shows its structure.
//!
//! Drawing rules shared by all plots:
//! - Non-finite points are skipped. Axis ranges are the given ones, or the data's extent
//!   (including reference lines) padded by 4 %; a degenerate range is widened around its
//!   value. A given range must be finite with lo < hi, or the call fails.
//! - Everything is clipped to the plotting area (points outside are dropped, lines are cut at
//!   the frame with the Liang-Barsky algorithm, bands with Sutherland-Hodgman), because
//!   plotters does not clip.
//! - Points of one series that land on the same device pixel as an earlier point of that
//!   series are drawn once, and consecutive line vertices on the same pixel are merged. The
//!   picture is identical; a 400 000-point amplitude diagram becomes an SVG of at most a few
//!   megabytes instead of tens.
//! - Tick labels use as many decimals as the tick step needs (0.002, 0.004, ...) and switch to
//!   exponent notation (1.2e-5) for very small or very large values.
//! - Output is atomic: a temporary file in the same folder, renamed on success
//!   ([`crate::write::temp_path`]).

mod branches;
mod draw;
mod heatmap;
mod line;
mod scatter;
mod time_series;

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

pub use branches::{BranchLine, BranchPlot, branches};
pub use heatmap::{HeatClass, HeatMap, heatmap};
pub use line::{Curve, LinePlot, line_xy};
pub use scatter::{ScatterPlot, Series, scatter};
pub use time_series::{TimeSeriesPlot, time_series};

use crate::ReportError;
use draw::DrawFail;

/// The default image size in pixels (width, height); also the size at which the font sizes
/// and margins are designed (they scale with min(width / 1200, height / 800)).
pub const DEFAULT_SIZE: (u32, u32) = (1200, 800);

/// A series colour: an entry of the built-in palette (cycled) or an explicit RGB triple.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colour {
    /// Palette entry `i % 8` of black, vermillion, blue, bluish green, reddish purple,
    /// orange, sky blue, yellow (Okabe & Ito).
    Palette(usize),
    /// An explicit colour.
    Rgb(u8, u8, u8),
}

impl Default for Colour {
    fn default() -> Self {
        Colour::Palette(0)
    }
}

impl From<usize> for Colour {
    fn from(i: usize) -> Self {
        Colour::Palette(i)
    }
}

impl Colour {
    /// The palette's grey, used for overlays and reference lines.
    pub const GREY: Colour = Colour::Rgb(150, 150, 150);

    pub(crate) fn rgb(self) -> RGBColor {
        const PALETTE: [(u8, u8, u8); 8] = [
            (0, 0, 0),
            (213, 94, 0),
            (0, 114, 178),
            (0, 158, 115),
            (204, 121, 167),
            (230, 159, 0),
            (86, 180, 233),
            (240, 228, 66),
        ];
        match self {
            Colour::Palette(i) => {
                let (r, g, b) = PALETTE[i % PALETTE.len()];
                RGBColor(r, g, b)
            }
            Colour::Rgb(r, g, b) => RGBColor(r, g, b),
        }
    }
}

/// How the points of a series are drawn. Sizes are radii (half-widths) in pixels at the
/// default image size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A single pixel: the right choice for very dense sets, such as brute-force amplitude
    /// diagrams with more than about 50 000 points, where `Dot(1)` turns a chaotic band into
    /// a solid black area.
    Pixel,
    /// A filled disc of the given radius; `Dot(1)` is the default for amplitude diagrams
    /// and sections.
    Dot(u32),
    /// An open circle.
    Ring(u32),
    /// A diagonal cross.
    Cross(u32),
    /// A filled square.
    Square(u32),
    /// An open upward triangle.
    Triangle(u32),
}

impl Default for Marker {
    fn default() -> Self {
        Marker::Dot(1)
    }
}

/// Where the legend box goes inside the plotting area; `None` draws no legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Upper right corner (the default).
    #[default]
    UpperRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower right corner.
    LowerRight,
    /// Lower left corner.
    LowerLeft,
    /// No legend.
    None,
}

/// The image format, from the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Png,
    Svg,
}

fn format_of(path: &Path) -> Result<Format, ReportError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "png" => Ok(Format::Png),
        "svg" => Ok(Format::Svg),
        _ => Err(ReportError::UnsupportedExtension {
            path: path.to_path_buf(),
            ext,
        }),
    }
}

/// A figure that can draw itself on any plotters backend.
pub(crate) trait Figure {
    /// Image size in pixels.
    fn size(&self) -> (u32, u32);
    /// Checks the data; the message becomes [`ReportError::InvalidData`].
    fn validate(&self) -> Result<(), String>;
    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawFail>;
}

/// Renders `fig` to `path` (PNG or SVG by extension), atomically.
pub(crate) fn render<F: Figure>(path: &Path, fig: &F) -> Result<(), ReportError> {
    let format = format_of(path)?;
    let invalid = |message: String| ReportError::InvalidData {
        path: path.to_path_buf(),
        message,
    };
    let (w, h) = fig.size();
    if !(16..=20_000).contains(&w) || !(16..=20_000).contains(&h) {
        return Err(invalid(format!(
            "image size {w} x {h} px is outside 16..=20000 px"
        )));
    }
    fig.validate().map_err(invalid)?;
    crate::register_font()?;
    let render_err = |e: DrawFail| ReportError::Render {
        path: path.to_path_buf(),
        message: e.0,
    };
    match format {
        Format::Png => {
            let mut rgb = vec![0u8; w as usize * h as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
                fig.draw(&root).map_err(render_err)?;
                root.present().map_err(|e| render_err(e.into()))?;
            }
            let png = encode_png(&rgb, (w, h)).map_err(|e| render_err(DrawFail(e.to_string())))?;
            crate::write::atomic_write(path, &png)
        }
        Format::Svg => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
                fig.draw(&root).map_err(render_err)?;
                root.present().map_err(|e| render_err(e.into()))?;
            }
            crate::write::atomic_write(path, text.as_bytes())
        }
    }
}

/// The PNG file of an 8-bit RGB image of `size` (width, height) pixels, rows top to bottom, with
/// the adaptive filter (the best of the five PNG filters for each row: plots have long runs of
/// one colour).
fn encode_png(rgb: &[u8], size: (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(out)
}

/// Checks an optional user-given axis range.
pub(crate) fn check_range(name: &str, r: Option<(f64, f64)>) -> Result<(), String> {
    match r {
        Some((lo, hi)) if !(lo.is_finite() && hi.is_finite() && lo < hi) => Err(format!(
            "{name} ({lo}, {hi}) must be finite with lower < upper"
        )),
        _ => Ok(()),
    }
}

/// Checks reference lines (their positions must be finite).
pub(crate) fn check_lines(name: &str, lines: &[(f64, String)]) -> Result<(), String> {
    match lines.iter().find(|(v, _)| !v.is_finite()) {
        Some((v, l)) => Err(format!("{name} {l:?} at {v} is not finite")),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests;
