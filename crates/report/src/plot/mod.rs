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
//!   value. A given range must be finite with lo < hi, or the call fails. Scatter plots
//!   zoom their automatic y range to the dense band (robust quantiles, `range` module) and
//!   stack panels for y bands far apart; branch plots add a zoomed panel for a cluster of
//!   special points (`panels` module). A given range that holds no data is returned as a
//!   [`PlotWarning`], never printed.
//! - Legends are drawn by the crate, each swatch with the exact colour, width and dash of its
//!   series: below the plot (outside the data; the default of scatter and branch plots) or in
//!   a corner box. Point labels are placed so that none overlaps another label, a
//!   reference-line label, the legend or a marked point, none leaves the plotting area, and
//!   none covers a drawn branch or reference line where a free place exists (`labels`
//!   module); a label that finds no place is left out and reported, its point still marked.
//! - Axes labelled `[m]` (`[rad]`) showing values below 0.1 are labelled in mm (mrad) by
//!   default ([`AxisUnits`]); the data stay in SI units.
//! - An up and a down sweep named as a [`SweepPair`] are drawn by coverage
//!   ([`Overlap::Coverage`], the default): each pixel in the up sweep's colour where only the
//!   up sweep reaches it, in the down sweep's where only the down sweep does, in the pair's
//!   dark grey where both do, so that the hysteresis windows stand out; [`Overlap::Split`]
//!   draws them in two columns of panels side by side instead. Other coinciding series are
//!   drawn side by side ([`Overlap::Dodge`]; `overlap` module).
//! - Stacked panels get heights by their content: the share of the plotting height of each
//!   band grows with the cells of a 200 x 100 grid its points occupy, at least a fifth
//!   (`panels` module), so that a band with structure gets the height and a thin level
//!   stays readable.
//! - PNGs carry a pHYs chunk of [`DEFAULT_DPI`] (or the plot's `dpi`).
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

/// The builder methods shared by [`BranchPlot`] and [`ScatterPlot`]: `with_x_range`,
/// `with_y_range`, `with_units` (both axes), `with_legend` and `with_dpi`, each setting the
/// field of the same name (written inside the type's `impl` block).
macro_rules! common_setters {
    () => {
        /// The same plot with the given x range (`None`: automatic).
        pub fn with_x_range(mut self, r: Option<(f64, f64)>) -> Self {
            self.x_range = r;
            self
        }

        /// The same plot with the given y range (`None`: automatic).
        pub fn with_y_range(mut self, r: Option<(f64, f64)>) -> Self {
            self.y_range = r;
            self
        }

        /// The same plot with the given units on both axes.
        pub fn with_units(mut self, units: AxisUnits) -> Self {
            self.x_units = units;
            self.y_units = units;
            self
        }

        /// The same plot with the given legend position.
        pub fn with_legend(mut self, legend: Legend) -> Self {
            self.legend = legend;
            self
        }

        /// The same plot with the given PNG resolution.
        pub fn with_dpi(mut self, dpi: u32) -> Self {
            self.dpi = dpi;
            self
        }
    };
}

mod branches;
mod clip;
mod draw;
mod heatmap;
mod labels;
mod legend;
mod line;
mod overlap;
mod panels;
mod range;
mod scatter;
mod time_series;

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

pub use branches::{BranchLine, BranchPlot, branches};
pub use heatmap::{HeatClass, HeatMap, heatmap};
pub use labels::{Avoid, Rect, Segment, place_labels};
pub use line::{Curve, LinePlot, line_xy};
pub use overlap::{Overlap, SweepPair};
pub use scatter::{ScatterPlot, Series, Zoom, scatter};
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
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

/// Where the legend goes: below the plot (outside the data, the default of the scatter and
/// branch plots), or in a box in a corner of the plotting area; `None` draws no legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Below the x-axis label, outside the data, entries in rows as wide as the plot.
    Below,
    /// Upper right corner (the default of time series and line plots).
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

/// How an axis labels its values. The data and the given ranges stay in the caller's units;
/// only tick labels and the unit in the axis label change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AxisUnits {
    /// Millimetres (milliradians) when the label's unit is `[m]` (`[rad]`) and every value
    /// shown is below 0.1 in magnitude (the wheelset's lateral displacements, with
    /// delta = 9.1 mm); the label as given otherwise.
    #[default]
    Auto,
    /// The values and label as given.
    AsGiven,
    /// Values times 1000, `[m]` written `[mm]` and `[rad]` written `[mrad]`, on an axis whose
    /// label has one of these units (or no label: a panel of a stack, which follows the
    /// whole plot); any other axis (speed \[m/s\], time \[s\]) as given.
    Milli,
}

/// Whether a plot may be drawn as stacked panels sharing the x axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Panels {
    /// Panels where the plot's own rule finds them useful: y bands far apart in a parameter
    /// sweep (scatter plots), a cluster of special points (branch plots).
    #[default]
    Auto,
    /// Always one panel.
    Single,
    /// Panels whenever the y values fall into bands far apart, for any scatter plot.
    Bands,
}

/// Something a plot wants its caller to know; returned, never printed.
#[derive(Debug, Clone, PartialEq)]
pub enum PlotWarning {
    /// A given axis range holds none of the data, so the plot shows no data.
    EmptyRange {
        /// "x" or "y".
        axis: &'static str,
        /// The given range.
        range: (f64, f64),
    },
    /// Automatic zoom to the dense band left this many points outside the y range.
    PointsOutside {
        /// Points not shown.
        count: usize,
    },
    /// A label found no free place inside the plot and was left out.
    LabelDropped {
        /// The label's text.
        text: String,
    },
}

impl std::fmt::Display for PlotWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlotWarning::EmptyRange { axis, range } => write!(
                f,
                "the {axis} range ({}, {}) holds no data; the plot is empty",
                range.0, range.1
            ),
            PlotWarning::PointsOutside { count } => write!(
                f,
                "{count} outlying points lie outside the automatic y range (give a y range to show them)"
            ),
            PlotWarning::LabelDropped { text } => {
                write!(
                    f,
                    "label {text:?} found no free place and was left out (its point is still marked)"
                )
            }
        }
    }
}

/// The resolution written into every PNG (pHYs chunk): 150 dots per inch, so that the default
/// 1200 x 800 px image is 8 x 5.3 inches, a page-wide figure.
pub const DEFAULT_DPI: u32 = 150;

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
    /// Resolution of a PNG in dots per inch.
    fn dpi(&self) -> u32 {
        DEFAULT_DPI
    }
    /// Draws the whole figure on `root`; returns the warnings.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<Vec<PlotWarning>, DrawFail>;
}

/// Renders `fig` to `path` (PNG or SVG by extension), atomically; returns the warnings.
pub(crate) fn render<F: Figure>(path: &Path, fig: &F) -> Result<Vec<PlotWarning>, ReportError> {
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
    if !(1..=100_000).contains(&fig.dpi()) {
        return Err(invalid(format!(
            "resolution {} dpi is outside 1..=100000",
            fig.dpi()
        )));
    }
    fig.validate().map_err(invalid)?;
    crate::register_font()?;
    let render_err = |e: DrawFail| ReportError::Render {
        path: path.to_path_buf(),
        message: e.0,
    };
    let warnings;
    match format {
        Format::Png => {
            let mut rgb = vec![0u8; w as usize * h as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
                warnings = fig.draw(&root).map_err(render_err)?;
                root.present().map_err(|e| render_err(e.into()))?;
            }
            let png = encode_png(&rgb, (w, h), fig.dpi())
                .map_err(|e| render_err(DrawFail(e.to_string())))?;
            crate::write::atomic_write(path, &png)?;
        }
        Format::Svg => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
                warnings = fig.draw(&root).map_err(render_err)?;
                root.present().map_err(|e| render_err(e.into()))?;
            }
            crate::write::atomic_write(path, text.as_bytes())?;
        }
    }
    Ok(warnings)
}

/// The PNG file of an 8-bit RGB image of `size` (width, height) pixels, rows top to bottom, with
/// the adaptive filter (the best of the five PNG filters for each row: plots have long runs of
/// one colour), and a pHYs chunk giving `dpi` dots per inch (as dots per metre, rounded).
fn encode_png(rgb: &[u8], size: (u32, u32), dpi: u32) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let per_metre = (f64::from(dpi) / 0.0254).round() as u32;
    encoder.set_pixel_dims(Some(png::PixelDimensions {
        xppu: per_metre,
        yppu: per_metre,
        unit: png::Unit::Meter,
    }));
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

/// The warnings of a plot whose data (`seen`: some finite value exists) show no point
/// (`shown`) in the given ranges: one [`PlotWarning::EmptyRange`] per given range.
pub(crate) fn empty_ranges(
    seen: bool,
    shown: bool,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
) -> Vec<PlotWarning> {
    if !seen || shown {
        return Vec::new();
    }
    [("x", x_range), ("y", y_range)]
        .into_iter()
        .filter_map(|(axis, r)| r.map(|range| PlotWarning::EmptyRange { axis, range }))
        .collect()
}

/// Whether any point lies inside the ranges `x` and `y`.
pub(crate) fn any_inside(
    mut points: impl Iterator<Item = (f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
) -> bool {
    points.any(|p| p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1)
}

/// An optional user-given axis range (lower, upper).
pub(crate) type AxisRange = Option<(f64, f64)>;

/// Checks the user-given parts of a plot's frame: its axis ranges, the `zooms` (named ranges
/// of a detail panel or inset) and its reference lines.
pub(crate) fn check_frame(
    (x_range, y_range): (AxisRange, AxisRange),
    zooms: &[(&str, AxisRange)],
    hlines: &[(f64, String)],
    vlines: &[(f64, String)],
) -> Result<(), String> {
    check_range("x_range", x_range)?;
    check_range("y_range", y_range)?;
    for (name, r) in zooms {
        check_range(name, *r)?;
    }
    check_lines("horizontal line", hlines)?;
    check_lines("vertical line", vlines)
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
