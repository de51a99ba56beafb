//! Scatter plots of labelled point sets: the paper's amplitude (bifurcation) diagrams (speed
//! V \[m/s\] against the maxima of x1 \[m\] on the section x2 = 0, x2 decreasing: figures 3, 4,
//! 7, 8, 9, 13), Poincare sections (x1 \[m\] against x3 \[rad\] on x2 = 0, figures 11 and 12) and
//! first return maps (x1 at return n against x1 at return n+1, with the identity line and
//! points coloured by their flange-contact symbol, figure 14).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{Canvas, DrawFail, Frame, Glyph, axis_range};
use super::{Colour, DEFAULT_SIZE, Figure, Legend, Marker, check_lines, check_range, render};
use crate::ReportError;

/// One labelled point set of a [`ScatterPlot`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// The legend label (empty: not in the legend).
    pub label: String,
    /// The points (x, y) in the plot's units; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Colour of the points.
    pub colour: Colour,
    /// Marker of the points; default a 1 px dot for dense bands.
    pub marker: Marker,
}

impl Series {
    /// A series with the given label and points, palette colour 0 and 1 px dots.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            ..Self::default()
        }
    }

    /// The same series in another colour.
    pub fn colour(mut self, colour: impl Into<Colour>) -> Self {
        self.colour = colour.into();
        self
    }

    /// The same series with another marker.
    pub fn marker(mut self, marker: Marker) -> Self {
        self.marker = marker;
        self
    }
}

/// The data of a scatter plot. Build it with struct-update syntax from
/// [`ScatterPlot::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct ScatterPlot {
    /// Title above the plot (empty for none).
    pub title: String,
    /// The x-axis label, with its unit ("speed V \[m/s\]").
    pub x_label: String,
    /// The y-axis label, with its unit ("max x₁ \[m\]").
    pub y_label: String,
    /// The point sets, drawn in order (later ones on top).
    pub series: Vec<Series>,
    /// The x range shown; default the data's extent, padded.
    pub x_range: Option<(f64, f64)>,
    /// The y range shown; default the data's extent, padded.
    pub y_range: Option<(f64, f64)>,
    /// Horizontal reference lines (y, label), dashed grey: the flange clearance delta.
    pub hlines: Vec<(f64, String)>,
    /// Vertical reference lines (x, label), dashed grey: the linear critical speed.
    pub vlines: Vec<(f64, String)>,
    /// Draw the identity line y = x (for return maps).
    pub diagonal: bool,
    /// Legend position.
    pub legend: Legend,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for ScatterPlot {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            x_range: None,
            y_range: None,
            hlines: Vec::new(),
            vlines: Vec::new(),
            diagonal: false,
            legend: Legend::UpperRight,
            size: DEFAULT_SIZE,
        }
    }
}

/// Draws the point sets to `path`, PNG or SVG by extension.
///
/// Errors: an extension other than `.png`/`.svg`, an invalid range or reference line, an
/// unwritable path.
pub fn scatter(path: impl AsRef<Path>, plot: &ScatterPlot) -> Result<(), ReportError> {
    render(path.as_ref(), plot)
}

impl Figure for ScatterPlot {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn validate(&self) -> Result<(), String> {
        check_range("x_range", self.x_range)?;
        check_range("y_range", self.y_range)?;
        check_lines("horizontal line", &self.hlines)?;
        check_lines("vertical line", &self.vlines)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawFail> {
        let all = || self.series.iter().flat_map(|s| s.points.iter().copied());
        let (x, seen) = axis_range(
            self.x_range,
            all()
                .filter(|p| p.1.is_finite())
                .map(|p| p.0)
                .chain(self.vlines.iter().map(|l| l.0)),
        );
        let (y, _) = axis_range(
            self.y_range,
            all()
                .filter(|p| p.0.is_finite())
                .map(|p| p.1)
                .chain(self.hlines.iter().map(|l| l.0)),
        );
        let mut c = Canvas::new(
            root,
            &Frame {
                title: &self.title,
                x_label: &self.x_label,
                y_label: &self.y_label,
                x,
                y,
            },
        )?;
        if self.diagonal {
            c.diagonal()?;
        }
        for (v, l) in &self.hlines {
            c.hline(*v, l)?;
        }
        for (v, l) in &self.vlines {
            c.vline(*v, l)?;
        }
        for s in &self.series {
            c.points(s.points.iter().copied(), s.marker, s.colour.rgb())?;
        }
        if !seen {
            c.no_data()?;
        }
        for s in &self.series {
            c.legend_entry(&s.label, Glyph::Marker(s.marker, s.colour.rgb()))?;
        }
        c.finish(self.legend)
    }
}
