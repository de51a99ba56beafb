//! Curves y(x) with optional error bars or an uncertainty band: the largest Lyapunov exponent
//! \[1/s\] against speed V \[m/s\] with its spread over initial conditions, the period of a
//! branch against V, the trivial-multiplier error of each orbit, and similar derived
//! quantities that the paper does not plot but the reproduction report adds.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{Canvas, DrawFail, Frame, Glyph, Stroke, axis_range};
use super::legend::Entries;
use super::{
    AxisUnits, Colour, DEFAULT_SIZE, Figure, Legend, Marker, PlotWarning, check_frame, render,
};
use crate::ReportError;

/// One curve of a [`LinePlot`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Curve {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// The points (x, y) in order; a non-finite point breaks the line.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub colour: Colour,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Markers at the points, if any.
    pub marker: Option<Marker>,
    /// Symmetric error-bar half-widths, one per point (the same length as `points`).
    pub error: Option<Vec<f64>>,
    /// A shaded band (lower, upper) per point (the same length as `points`).
    pub band: Option<Vec<(f64, f64)>>,
    /// Legend label of the band ("± 2σ over initial conditions"; empty: not in the legend).
    pub band_label: String,
}

impl Curve {
    /// A solid curve with the given label and points in palette colour 0.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            ..Self::default()
        }
    }
}

/// The data of a line plot. Build it with struct-update syntax from [`LinePlot::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    /// Title above the plot (empty for none).
    pub title: String,
    /// The x-axis label with unit.
    pub x_label: String,
    /// The y-axis label with unit.
    pub y_label: String,
    /// The curves, drawn in order.
    pub curves: Vec<Curve>,
    /// The x range shown; default the data's extent, padded.
    pub x_range: Option<(f64, f64)>,
    /// The y range shown; default the extent of the data, error bars and bands, padded.
    pub y_range: Option<(f64, f64)>,
    /// Horizontal reference lines (y, label): zero for a Lyapunov exponent.
    pub hlines: Vec<(f64, String)>,
    /// Vertical reference lines (x, label).
    pub vlines: Vec<(f64, String)>,
    /// How the x axis labels its values.
    pub x_units: AxisUnits,
    /// How the y axis labels its values.
    pub y_units: AxisUnits,
    /// Legend position.
    pub legend: Legend,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for LinePlot {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            curves: Vec::new(),
            x_range: None,
            y_range: None,
            hlines: Vec::new(),
            vlines: Vec::new(),
            x_units: AxisUnits::Auto,
            y_units: AxisUnits::Auto,
            legend: Legend::UpperRight,
            size: DEFAULT_SIZE,
        }
    }
}

/// Draws the curves to `path`, PNG or SVG by extension.
///
/// Errors: an extension other than `.png`/`.svg`, error bars or a band whose length differs
/// from the curve's, a negative error, an invalid range or reference line, an unwritable path.
///
/// Returns the warnings: given ranges that hold no point of any curve, reference-line labels
/// that found no place.
pub fn line_xy(path: impl AsRef<Path>, plot: &LinePlot) -> Result<Vec<PlotWarning>, ReportError> {
    render(path.as_ref(), plot)
}

impl LinePlot {
    /// The legend entries: a line (or a marker for a single point) per curve, a band swatch
    /// per labelled band.
    fn entries(&self) -> Entries {
        let mut e = Entries::default();
        for c in &self.curves {
            let glyph = match c.marker {
                Some(m) if c.points.len() < 2 => Glyph::Marker(m, c.colour.rgb()),
                _ => Glyph::Line(Stroke {
                    colour: c.colour.rgb(),
                    width: 2,
                    dashed: c.dashed,
                }),
            };
            e.push(&c.label, glyph);
            if c.band.is_some() {
                e.push(&c.band_label, Glyph::Band(c.colour.rgb()));
            }
        }
        e
    }
}

impl Figure for LinePlot {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn validate(&self) -> Result<(), String> {
        for (i, c) in self.curves.iter().enumerate() {
            let n = c.points.len();
            if let Some(e) = &c.error {
                if e.len() != n {
                    return Err(format!(
                        "curve {i} ({:?}) has {n} points but {} error bars",
                        c.label,
                        e.len()
                    ));
                }
                if let Some(bad) = e.iter().find(|v| **v < 0.0) {
                    return Err(format!(
                        "curve {i} ({:?}) has a negative error bar {bad}",
                        c.label
                    ));
                }
            }
            if let Some(b) = &c.band
                && b.len() != n
            {
                return Err(format!(
                    "curve {i} ({:?}) has {n} points but {} band entries",
                    c.label,
                    b.len()
                ));
            }
        }
        check_frame(
            (self.x_range, self.y_range),
            &[],
            &self.hlines,
            &self.vlines,
        )
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<Vec<PlotWarning>, DrawFail> {
        let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
        let (x, seen) = axis_range(
            self.x_range,
            self.curves
                .iter()
                .flat_map(|c| c.points.iter().filter(|p| finite(p)).map(|p| p.0))
                .chain(self.vlines.iter().map(|l| l.0)),
        );
        let ys = self.curves.iter().flat_map(|c| {
            let pts = c.points.iter().copied();
            let err = c.error.iter().flat_map(move |e| {
                c.points
                    .iter()
                    .zip(e)
                    .flat_map(|(p, e)| [(p.0, p.1 - e), (p.0, p.1 + e)])
            });
            let band = c.band.iter().flat_map(move |b| {
                c.points
                    .iter()
                    .zip(b)
                    .flat_map(|(p, b)| [(p.0, b.0), (p.0, b.1)])
            });
            pts.chain(err).chain(band).filter(finite).map(|p| p.1)
        });
        let (y, _) = axis_range(self.y_range, ys.chain(self.hlines.iter().map(|l| l.0)));
        let mut cv = Canvas::new(
            root,
            &Frame::whole(
                (&self.title, &self.x_label, &self.y_label),
                (x, y),
                (self.x_units, self.y_units),
                self.legend,
                self.entries(),
            ),
        )?;
        for (v, l) in &self.hlines {
            cv.hline(*v, l)?;
        }
        for (v, l) in &self.vlines {
            cv.vline(*v, l)?;
        }
        for c in &self.curves {
            if let Some(b) = &c.band {
                // Lower edge forward, upper edge backward; a non-finite entry splits the band.
                let mut start = 0;
                let n = c.points.len();
                while start < n {
                    let ok =
                        |k: usize| finite(&c.points[k]) && b[k].0.is_finite() && b[k].1.is_finite();
                    while start < n && !ok(start) {
                        start += 1;
                    }
                    let mut end = start;
                    while end < n && ok(end) {
                        end += 1;
                    }
                    if end > start + 1 {
                        let poly: Vec<(f64, f64)> = (start..end)
                            .map(|k| (c.points[k].0, b[k].0))
                            .chain((start..end).rev().map(|k| (c.points[k].0, b[k].1)))
                            .collect();
                        cv.polygon(&poly, c.colour.rgb())?;
                    }
                    start = end;
                }
            }
        }
        for c in &self.curves {
            let col = c.colour.rgb();
            if let Some(e) = &c.error {
                for (p, e) in c.points.iter().zip(e) {
                    if finite(p) && e.is_finite() {
                        cv.error_bar(p.0, p.1 - e, p.1 + e, col)?;
                    }
                }
            }
            cv.polyline(
                c.points.iter().copied(),
                Stroke {
                    colour: col,
                    width: 2,
                    dashed: c.dashed,
                },
            )?;
            if let Some(m) = c.marker {
                cv.points(c.points.iter().copied(), m, col)?;
            }
        }
        if !seen {
            cv.no_data()?;
        }
        let points = self.curves.iter().flat_map(|c| c.points.iter().copied());
        let shown = super::any_inside(points, x, y);
        let mut warnings = cv.finish()?;
        warnings.extend(super::empty_ranges(seen, shown, self.x_range, self.y_range));
        Ok(warnings)
    }
}
