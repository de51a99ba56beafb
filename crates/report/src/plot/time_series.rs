//! Time series of the lateral displacement, in the style of figures 5, 6 and 10 of Knudsen,
//! Feldberg & True (1992): x1(t) \[m\] against t \[s\], the flange positions x1 = +delta and
//! x1 = -delta (where the flange force of eq. (4) switches on) as dashed lines, and the
//! flange contacts marked.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{Canvas, DrawFail, Frame, Glyph, REFERENCE_LINE, Stroke, axis_range};
use super::legend::Entries;
use super::{
    AxisUnits, Colour, DEFAULT_SIZE, Figure, Legend, Marker, PlotWarning, check_range, render,
};
use crate::ReportError;

/// The data of a time-series plot. Build it with struct-update syntax from
/// [`TimeSeriesPlot::default`], which sets the axis label and the image size.
#[derive(Debug, Clone)]
pub struct TimeSeriesPlot<'a> {
    /// Title above the plot (empty for none).
    pub title: &'a str,
    /// Times \[s\], one per sample.
    pub t: &'a [f64],
    /// Lateral displacement x1 \[m\] at each time (the same length as `t`).
    pub x1: &'a [f64],
    /// The flange clearance delta \[m\]: dashed lines at +-delta when given.
    pub delta: Option<f64>,
    /// Flange contacts to mark, as (t \[s\], x1 \[m\]) points.
    pub contacts: &'a [(f64, f64)],
    /// The y-axis label; default "lateral displacement x₁ \[m\]".
    pub y_label: &'a str,
    /// The curve's legend entry; default "x₁(t)".
    pub curve_label: &'a str,
    /// The time range shown; default the data's extent.
    pub t_range: Option<(f64, f64)>,
    /// The x1 range shown; default the data's extent and +-delta, padded.
    pub y_range: Option<(f64, f64)>,
    /// How the y axis labels its values (the time axis is always in seconds).
    pub y_units: AxisUnits,
    /// Legend position; default below the plot, outside the data (a corner box would
    /// cover the last oscillation's maximum and its flange contact).
    pub legend: Legend,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for TimeSeriesPlot<'_> {
    fn default() -> Self {
        Self {
            title: "",
            t: &[],
            x1: &[],
            delta: None,
            contacts: &[],
            y_label: "lateral displacement x₁ [m]",
            curve_label: "x₁(t)",
            t_range: None,
            y_range: None,
            y_units: AxisUnits::Auto,
            legend: Legend::Below,
            size: DEFAULT_SIZE,
        }
    }
}

/// Draws x1 against t with the flange positions and contacts (figures 5, 6, 10 of the paper)
/// to `path`, PNG or SVG by extension.
///
/// Errors: an extension other than `.png`/`.svg`, `t` and `x1` of different lengths, a
/// non-positive or non-finite `delta`, an invalid range, an unwritable path.
///
/// Returns the warnings (labels of reference lines that found no place, given ranges that
/// hold no data).
pub fn time_series(
    path: impl AsRef<Path>,
    plot: &TimeSeriesPlot<'_>,
) -> Result<Vec<PlotWarning>, ReportError> {
    render(path.as_ref(), plot)
}

impl Figure for TimeSeriesPlot<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn validate(&self) -> Result<(), String> {
        if self.t.len() != self.x1.len() {
            return Err(format!(
                "t has {} samples but x1 has {}",
                self.t.len(),
                self.x1.len()
            ));
        }
        if let Some(d) = self.delta
            && !(d.is_finite() && d > 0.0)
        {
            return Err(format!(
                "flange clearance delta = {d} must be finite and > 0"
            ));
        }
        check_range("t_range", self.t_range)?;
        check_range("y_range", self.y_range)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<Vec<PlotWarning>, DrawFail> {
        let (x, seen) = axis_range(self.t_range, self.t.iter().copied());
        let deltas = self.delta.map(|d| [-d, d]).unwrap_or([f64::NAN; 2]);
        let (mut y, _) = axis_range(self.y_range, self.x1.iter().copied().chain(deltas));
        if self.y_range.is_none() && matches!(self.legend, Legend::UpperLeft | Legend::UpperRight) {
            // Headroom above the curve for a legend box in an upper corner.
            y.1 += 0.15 * (y.1 - y.0);
        }
        let line = Stroke {
            colour: Colour::Palette(0).rgb(),
            width: 1,
            dashed: false,
        };
        let red = Colour::Palette(1).rgb();
        let contact = Marker::Ring(5);
        let mut entries = Entries::default();
        entries.push(self.curve_label, Glyph::Line(line));
        if !self.contacts.is_empty() {
            entries.push("flange contact", Glyph::Marker(contact, red));
        }
        // The flange lines are named in the legend (outside the data), not by a
        // label on the line, which the curve would cross wherever it is put.
        let in_legend = self.delta.is_some() && self.legend != Legend::None;
        if in_legend {
            entries.push("±δ (flange)", Glyph::Line(REFERENCE_LINE));
        }
        let mut c = Canvas::new(
            root,
            &Frame::whole(
                (self.title, "time t [s]", self.y_label),
                (x, y),
                (AxisUnits::Auto, self.y_units),
                self.legend,
                entries,
            ),
        )?;
        if let Some(d) = self.delta {
            let (up, down) = if in_legend {
                ("", "")
            } else {
                ("+δ (flange)", "−δ (flange)")
            };
            c.hline(d, up)?;
            c.hline(-d, down)?;
        }
        c.polyline(self.t.iter().copied().zip(self.x1.iter().copied()), line)?;
        for &p in self.contacts {
            c.marker(p, contact, red)?;
        }
        if !seen {
            c.no_data()?;
        }
        let points = self.t.iter().copied().zip(self.x1.iter().copied());
        let shown = super::any_inside(points, x, y);
        let mut warnings = c.finish()?;
        warnings.extend(super::empty_ranges(seen, shown, self.t_range, self.y_range));
        Ok(warnings)
    }
}
