//! Continuation (bifurcation) diagrams: branches of equilibria or periodic orbits drawn
//! against a parameter (speed V \[m/s\] against the amplitude max |x1| \[m\], as figure 4 of the
//! paper with the unstable orbits that brute force cannot show), stable parts solid and
//! unstable parts dashed, the special points (Hopf, saddle-node, pitchfork, period doubling,
//! grazing) marked and labelled, and optionally the points of a brute-force sweep overlaid in
//! grey for comparison.
//!
//! A segment between consecutive points i and i+1 is drawn solid when both points are stable
//! and dashed otherwise, so a stability change shows as the first dashed segment after the
//! last stable point; the special point located between them marks the exact place.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{Canvas, DrawFail, Frame, Glyph, Stroke, axis_range};
use super::{Colour, DEFAULT_SIZE, Figure, Legend, Marker, check_lines, check_range, render};
use crate::ReportError;

/// One branch of a [`BranchPlot`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BranchLine {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// The branch points (parameter, measure) in order along the branch.
    pub points: Vec<(f64, f64)>,
    /// Stability of each point (the same length as `points`).
    pub stable: Vec<bool>,
    /// Line colour.
    pub colour: Colour,
}

/// The data of a continuation diagram. Build it with struct-update syntax from
/// [`BranchPlot::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPlot {
    /// Title above the plot (empty for none).
    pub title: String,
    /// The x-axis label with unit ("speed V \[m/s\]").
    pub x_label: String,
    /// The y-axis label with unit ("amplitude max |x₁| \[m\]").
    pub y_label: String,
    /// The branches.
    pub branches: Vec<BranchLine>,
    /// Special points (x, y, label), marked with a black square and labelled ("H", "SN",
    /// "PD", "graze").
    pub special: Vec<(f64, f64, String)>,
    /// Points of a brute-force sweep, drawn small and grey under the branches.
    pub overlay: Vec<(f64, f64)>,
    /// Legend label of the overlay (empty: not in the legend).
    pub overlay_label: String,
    /// The x range shown; default the data's extent, padded.
    pub x_range: Option<(f64, f64)>,
    /// The y range shown; default the data's extent, padded.
    pub y_range: Option<(f64, f64)>,
    /// Horizontal reference lines (y, label).
    pub hlines: Vec<(f64, String)>,
    /// Vertical reference lines (x, label).
    pub vlines: Vec<(f64, String)>,
    /// Legend position.
    pub legend: Legend,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for BranchPlot {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            branches: Vec::new(),
            special: Vec::new(),
            overlay: Vec::new(),
            overlay_label: String::new(),
            x_range: None,
            y_range: None,
            hlines: Vec::new(),
            vlines: Vec::new(),
            legend: Legend::UpperLeft,
            size: DEFAULT_SIZE,
        }
    }
}

/// Draws the continuation diagram to `path`, PNG or SVG by extension.
///
/// Errors: an extension other than `.png`/`.svg`, a branch whose `stable` flags do not match
/// its points in number, an invalid range or reference line, an unwritable path.
pub fn branches(path: impl AsRef<Path>, plot: &BranchPlot) -> Result<(), ReportError> {
    render(path.as_ref(), plot)
}

impl Figure for BranchPlot {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn validate(&self) -> Result<(), String> {
        for (i, b) in self.branches.iter().enumerate() {
            if b.points.len() != b.stable.len() {
                return Err(format!(
                    "branch {i} ({:?}) has {} points but {} stability flags",
                    b.label,
                    b.points.len(),
                    b.stable.len()
                ));
            }
        }
        check_range("x_range", self.x_range)?;
        check_range("y_range", self.y_range)?;
        check_lines("horizontal line", &self.hlines)?;
        check_lines("vertical line", &self.vlines)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawFail> {
        let all = || {
            self.branches
                .iter()
                .flat_map(|b| b.points.iter().copied())
                .chain(self.special.iter().map(|s| (s.0, s.1)))
                .chain(self.overlay.iter().copied())
                .filter(|p| p.0.is_finite() && p.1.is_finite())
        };
        let (x, seen) = axis_range(
            self.x_range,
            all().map(|p| p.0).chain(self.vlines.iter().map(|l| l.0)),
        );
        let (y, _) = axis_range(
            self.y_range,
            all().map(|p| p.1).chain(self.hlines.iter().map(|l| l.0)),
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
        for (v, l) in &self.hlines {
            c.hline(*v, l)?;
        }
        for (v, l) in &self.vlines {
            c.vline(*v, l)?;
        }
        let grey = Colour::Rgb(140, 140, 140).rgb();
        c.points(self.overlay.iter().copied(), Marker::Dot(1), grey)?;

        let mut any_unstable = false;
        for b in &self.branches {
            let n = b.points.len();
            let mut i = 0;
            while i + 1 < n {
                // A maximal run of segments with the same stability.
                let seg_stable = |k: usize| b.stable[k] && b.stable[k + 1];
                let st = seg_stable(i);
                let mut j = i + 1;
                while j + 1 < n && seg_stable(j) == st {
                    j += 1;
                }
                any_unstable |= !st;
                c.polyline(
                    b.points[i..=j].iter().copied(),
                    Stroke {
                        colour: b.colour.rgb(),
                        width: 2,
                        dashed: !st,
                    },
                )?;
                i = j;
            }
            if n == 1 {
                let m = if b.stable[0] {
                    Marker::Dot(3)
                } else {
                    Marker::Ring(3)
                };
                c.marker(b.points[0], m, b.colour.rgb())?;
            }
        }
        let mark = Marker::Square(4);
        for (sx, sy, _) in &self.special {
            c.marker((*sx, *sy), mark, BLACK)?;
        }
        for (sx, sy, label) in &self.special {
            c.label_at((*sx, *sy), label, BLACK)?;
        }
        if !seen {
            c.no_data()?;
        }

        for b in &self.branches {
            c.legend_entry(
                &b.label,
                Glyph::Line(Stroke {
                    colour: b.colour.rgb(),
                    width: 2,
                    dashed: false,
                }),
            )?;
        }
        if any_unstable {
            for (label, dashed) in [("stable", false), ("unstable", true)] {
                c.legend_entry(
                    label,
                    Glyph::Line(Stroke {
                        colour: BLACK,
                        width: 2,
                        dashed,
                    }),
                )?;
            }
        }
        if !self.special.is_empty() {
            c.legend_entry("special point", Glyph::Marker(mark, BLACK))?;
        }
        c.legend_entry(&self.overlay_label, Glyph::Marker(Marker::Dot(1), grey))?;
        c.finish(self.legend)
    }
}
