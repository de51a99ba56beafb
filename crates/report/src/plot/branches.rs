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
//!
//! The legend names every branch family, not every branch: the branches of one family (its
//! entry of `families`, else its `label`; an unnamed branch joins the nearest earlier family of its
//! colour, or "other branches") are all drawn in the colour of the family's first branch,
//! and the swatch is drawn with that colour, so legend and lines match by construction.
//! The stable/unstable swatches are a neutral grey that no family uses, so that they show
//! a line style and cannot be read as a family.
//!
//! Special-point labels are placed by the placer of the `labels` module, which keeps them
//! off each other, the markers and, where a free place exists, the drawn branch and
//! reference lines (a label moved away gets a leader line). Special points whose markers
//! coincide on the image (within `SAME` px: a grazing, a symmetry-breaking and a period-
//! doubling point a thousandth of a m/s apart) share one label, their distinct labels
//! joined by "/" ("G/SB/PD").
//!
//! Where the special points cluster (the `panels` module), a panel above the whole diagram
//! zooms to their y band, and an inset to its right zooms in both axes to their crowd in
//! x; each special point is labelled once, in the panel that zooms in most, and each
//! zoomed region is outlined (dashed) in the panels around it, the inset's region named
//! "inset" in the panel beside it.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{
    Canvas, DrawFail, Frame, Glyph, Stroke, axis_range, resolve_units, y_tick_width,
};
use super::legend::Entries;
use super::panels::{cluster, crowd};
use super::{
    AxisUnits, Colour, DEFAULT_DPI, DEFAULT_SIZE, Figure, Legend, Marker, Panels, PlotWarning,
    Zoom, check_frame, render,
};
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
    /// Line colour (the family's first branch gives the colour of the whole family).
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
    /// The family of each branch, named in the legend ("symmetric", "asymmetric",
    /// "period 2"), by index into `branches`; missing or empty: the branch's label, or the
    /// family of the nearest earlier branch of the same colour, or "other branches".
    pub families: Vec<String>,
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
    /// Whether the cluster of special points gets a zoomed panel above the whole diagram
    /// (see the `panels` module); default where the special points cluster.
    pub panels: Panels,
    /// The y band of the zoomed panel; `None`: found from the special points.
    pub zoom: Option<(f64, f64)>,
    /// Legend position; default below the plot, outside the data.
    pub legend: Legend,
    /// Units of the x tick labels; default mm for a `[m]` axis under 0.1 m.
    pub x_units: AxisUnits,
    /// Units of the y tick labels; default mm for a `[m]` axis under 0.1 m.
    pub y_units: AxisUnits,
    /// Resolution written into a PNG, dots per inch.
    pub dpi: u32,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
}

/// A legend family: its name and colour.
struct Family {
    name: String,
    colour: Colour,
}

impl Default for BranchPlot {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            branches: Vec::new(),
            families: Vec::new(),
            special: Vec::new(),
            overlay: Vec::new(),
            overlay_label: String::new(),
            x_range: None,
            y_range: None,
            hlines: Vec::new(),
            vlines: Vec::new(),
            panels: Panels::Auto,
            zoom: None,
            legend: Legend::Below,
            x_units: AxisUnits::Auto,
            y_units: AxisUnits::Auto,
            dpi: DEFAULT_DPI,
            size: DEFAULT_SIZE,
        }
    }
}

/// Draws the continuation diagram to `path`, PNG or SVG by extension.
///
/// Errors: an extension other than `.png`/`.svg`, a branch whose `stable` flags do not match
/// its points in number, an invalid range or reference line, an unwritable path.
///
/// Returns the warnings: a given range that holds no data, labels that found no place.
pub fn branches(
    path: impl AsRef<Path>,
    plot: &BranchPlot,
) -> Result<Vec<PlotWarning>, ReportError> {
    render(path.as_ref(), plot)
}

impl BranchPlot {
    common_setters!();

    /// The same plot with the given panel rule and zoom band (`None`: automatic).
    pub fn with_zoom(mut self, panels: Panels, zoom: Option<(f64, f64)>) -> Self {
        self.panels = panels;
        self.zoom = zoom;
        self
    }

    /// The families in order of first appearance and the family index of each branch.
    fn families(&self) -> (Vec<Family>, Vec<usize>) {
        let mut fams: Vec<Family> = Vec::new();
        let mut of = Vec::with_capacity(self.branches.len());
        for (i, b) in self.branches.iter().enumerate() {
            let family = self.families.get(i).map_or("", String::as_str);
            let name = if !family.is_empty() {
                Some(family)
            } else if !b.label.is_empty() {
                Some(b.label.as_str())
            } else {
                None
            };
            let found = match name {
                Some(n) => fams.iter().position(|f| f.name == n),
                None => fams
                    .iter()
                    .rposition(|f| f.colour == b.colour)
                    .or_else(|| fams.iter().position(|f| f.name == OTHER)),
            };
            let k = found.unwrap_or_else(|| {
                fams.push(Family {
                    name: name.unwrap_or(OTHER).to_owned(),
                    colour: b.colour,
                });
                fams.len() - 1
            });
            of.push(k);
        }
        (fams, of)
    }

    /// The legend: one line per family, then stable/unstable, special point, overlay.
    fn entries(&self, fams: &[Family], any_unstable: bool) -> Entries {
        let mut e = Entries::default();
        let line = |colour, dashed| {
            Glyph::Line(Stroke {
                colour,
                width: 2,
                dashed,
            })
        };
        for f in fams {
            e.push(&f.name, line(f.colour.rgb(), false));
        }
        if any_unstable {
            e.push("stable", line(STABILITY, false));
            e.push("unstable", line(STABILITY, true));
        }
        if !self.special.is_empty() {
            e.push("special point", Glyph::Marker(SPECIAL, BLACK));
        }
        e.push(&self.overlay_label, Glyph::Marker(Marker::Dot(1), OVERLAY));
        e
    }

    /// Draws one branch in `colour`: runs of stable segments solid, the others dashed.
    fn draw_branch<DB: DrawingBackend>(
        c: &Canvas<DB>,
        b: &BranchLine,
        colour: RGBColor,
    ) -> Result<(), DrawFail> {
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
            c.polyline(
                b.points[i..=j].iter().copied(),
                Stroke {
                    colour,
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
            c.marker(b.points[0], m, colour)?;
        }
        Ok(())
    }
}

/// The labels of the special points `pts` (x, y, label) drawn in canvas `c`, one per group
/// of points whose markers coincide (within `SAME` px of the group's first point, at the
/// default scale): the group's first point and its distinct labels joined by "/" in order
/// of appearance ("G/SB/PD" for a grazing, a symmetry-breaking and a period-doubling point
/// a thousandth of a m/s apart).
fn coincident<DB: DrawingBackend>(
    c: &Canvas<DB>,
    pts: &[(f64, f64, &str)],
) -> Vec<((f64, f64), String)> {
    /// A group: its first point's pixel and data coordinates, its distinct labels.
    struct Group<'l> {
        px: (i32, i32),
        at: (f64, f64),
        labels: Vec<&'l str>,
    }
    let near = c.len(SAME);
    let mut groups: Vec<Group> = Vec::new();
    for &(x, y, label) in pts {
        let Some(q) = c.pixel_of((x, y)) else {
            continue;
        };
        let found = groups
            .iter_mut()
            .find(|g| (g.px.0 - q.0).abs().max((g.px.1 - q.1).abs()) <= near);
        match found {
            Some(g) if g.labels.contains(&label) => {}
            Some(g) => g.labels.push(label),
            None => groups.push(Group {
                px: q,
                at: (x, y),
                labels: vec![label],
            }),
        }
    }
    groups
        .into_iter()
        .map(|g| (g.at, g.labels.join("/")))
        .collect()
}

/// The distance in pixels (at the default scale) within which special points share a label.
const SAME: f64 = 4.0;

/// How one panel of a branch plot is laid out.
struct Spec {
    /// Whether the panel has the title, and the x label and legend.
    ends: (bool, bool),
    /// The scale of the whole image.
    scale: f64,
    /// The shared width of the y tick labels (0: its own).
    tick_w: u32,
    /// Regions shown in a zoomed panel, each with its name (empty: none): outlined and
    /// named, their special points not labelled.
    boxes: Vec<(Zoom, &'static str)>,
    /// Whether the panel shows the y label.
    y_label: bool,
    /// The y units (an inset without a label takes those of the whole diagram).
    y_units: AxisUnits,
}

/// The family name of unnamed branches that match no named family by colour.
const OTHER: &str = "other branches";

/// The marker of special points.
const SPECIAL: Marker = Marker::Square(4);

/// The colour of the overlaid sweep points.
const OVERLAY: RGBColor = RGBColor(140, 140, 140);

/// The colour of the legend's stable/unstable swatches: a neutral grey that no family
/// uses, so that the line style, not a family, is what they show.
const STABILITY: RGBColor = RGBColor(130, 130, 130);

/// The colour of the outlines of zoomed regions and of their names.
const OUTLINE: RGBColor = RGBColor(120, 120, 120);

/// The name written beside the outline of the inset's region in the panel it zooms into.
const INSET: &str = "inset";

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
        check_frame(
            (self.x_range, self.y_range),
            &[("zoom", self.zoom)],
            &self.hlines,
            &self.vlines,
        )
    }

    fn dpi(&self) -> u32 {
        self.dpi
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<Vec<PlotWarning>, DrawFail> {
        let (x, seen) = axis_range(
            self.x_range,
            self.all()
                .map(|p| p.0)
                .chain(self.vlines.iter().map(|l| l.0)),
        );
        let (y, _) = axis_range(
            self.y_range,
            self.all()
                .map(|p| p.1)
                .chain(self.hlines.iter().map(|l| l.0)),
        );
        let zoom = match (self.zoom, self.panels, self.y_range) {
            (Some(z), _, _) => Some(z),
            (None, Panels::Single, _) | (None, _, Some(_)) => None,
            (None, _, None) => {
                let ys: Vec<f64> = self
                    .special
                    .iter()
                    .filter(|s| s.0 >= x.0 && s.0 <= x.1)
                    .map(|s| s.1)
                    .collect();
                cluster(&ys, y)
            }
        };
        let inset = match (self.panels, self.x_range, self.y_range) {
            (Panels::Single, _, _) | (_, Some(_), _) | (_, _, Some(_)) => None,
            _ => {
                let pts: Vec<(f64, f64)> = self.special.iter().map(|s| (s.0, s.1)).collect();
                crowd(&pts, x, zoom.unwrap_or(y))
            }
        };
        let (w, h) = root.dim_in_pixel();
        let scale = (w as f64 / 1200.0).min(h as f64 / 800.0);
        let shown = self
            .all()
            .any(|p| p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1);
        let mut warnings = if inset.is_some() || zoom.is_some() {
            self.draw_panels(root, (x, y), zoom, inset, scale)?
        } else {
            let spec = Spec {
                ends: (true, true),
                scale,
                tick_w: 0,
                boxes: Vec::new(),
                y_label: true,
                y_units: self.y_units,
            };
            self.panel(root, (x, y), &spec)?
        };
        if seen && !shown {
            for (axis, r) in [("x", self.x_range), ("y", self.y_range)] {
                if let Some(range) = r {
                    warnings.push(PlotWarning::EmptyRange { axis, range });
                }
            }
        }
        Ok(warnings)
    }
}

impl BranchPlot {
    /// Every finite point of the plot: branch points, special points, overlay.
    fn all(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.branches
            .iter()
            .flat_map(|b| b.points.iter().copied())
            .chain(self.special.iter().map(|s| (s.0, s.1)))
            .chain(self.overlay.iter().copied())
            .filter(|p| p.0.is_finite() && p.1.is_finite())
    }

    /// Draws the zoomed panels: the y band `zoom` of the special points over the whole x
    /// range above the whole diagram (ranges `full`), and the `inset` of their crowd in x to
    /// the right of the top panel (or of the whole diagram, without a band), under one title
    /// spanning the image. The labels of the special points go into the panel that zooms
    /// in most; the others outline its region.
    fn draw_panels<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (x, y): ((f64, f64), (f64, f64)),
        zoom: Option<(f64, f64)>,
        inset: Option<Zoom>,
        scale: f64,
    ) -> Result<Vec<PlotWarning>, DrawFail> {
        let body = if inset.is_some() && !self.title.is_empty() {
            root.fill(&WHITE)?;
            let size = (28.0 * scale).round().max(1.0);
            let top = (12.0 * scale).round() as i32;
            root.margin(top, 0, 0, 0)
                .titled(&self.title, (crate::FONT_FAMILY, size))?
        } else {
            root.clone()
        };
        let titled = inset.is_none();
        let h = body.dim_in_pixel().1;
        let (upper, lower) = match zoom {
            Some(_) => {
                let (a, b) = body.split_vertically((h as f64 * 0.55) as i32);
                (a, Some(b))
            }
            None => (body.clone(), None),
        };
        let (main, detail) = match inset {
            Some(_) => {
                let w = upper.dim_in_pixel().0;
                let (a, b) = upper.split_horizontally((w as f64 * 0.6) as i32);
                (a, Some(b))
            }
            None => (upper, None),
        };
        let main_y = zoom.unwrap_or(y);
        let tick = |r, a: &DrawingArea<DB, Shift>| {
            let at = (r, a.dim_in_pixel().1);
            y_tick_width(root, at, self.y_units, &self.y_label, scale)
        };
        let tick_w = match &lower {
            Some(l) => tick(main_y, &main)?.max(tick(y, l)?),
            None => 0,
        };
        let spec = |ends, boxes: Vec<(Zoom, &'static str)>, y_label| Spec {
            ends,
            scale,
            tick_w,
            boxes,
            y_label,
            y_units: self.y_units,
        };
        let named: Vec<(Zoom, &'static str)> = inset.into_iter().map(|r| (r, INSET)).collect();
        let mut warnings = self.panel(
            &main,
            (x, main_y),
            &spec((titled, lower.is_none()), named, true),
        )?;
        if let (Some(area), Some(r)) = (&detail, inset) {
            let s = Spec {
                tick_w: 0,
                y_units: resolve_units(self.y_units, &self.y_label, y),
                ..spec((false, false), Vec::new(), false)
            };
            warnings.extend(self.panel(area, r, &s)?);
        }
        if let (Some(area), Some(z)) = (&lower, zoom) {
            let mut b: Vec<(Zoom, &'static str)> = inset.into_iter().map(|r| (r, "")).collect();
            b.push(((x, z), ""));
            warnings.extend(self.panel(area, (x, y), &spec((false, true), b, true))?);
        }
        Ok(warnings)
    }

    /// Draws one panel with ranges `(x, y)` laid out by `spec`; the special points inside its
    /// boxes (shown in a zoomed panel) are not labelled again.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        (x, y): ((f64, f64), (f64, f64)),
        spec: &Spec,
    ) -> Result<Vec<PlotWarning>, DrawFail> {
        let (top, bottom) = spec.ends;
        let (scale, tick_w) = (spec.scale, spec.tick_w);
        let (fams, of) = self.families();
        let any_unstable = self
            .branches
            .iter()
            .any(|b| b.stable.windows(2).any(|w| !(w[0] && w[1])));
        let entries = if bottom {
            self.entries(&fams, any_unstable)
        } else {
            Entries::default()
        };
        let mut c = Canvas::new(
            area,
            &Frame {
                title: if top { &self.title } else { "" },
                x_label: if bottom { &self.x_label } else { "" },
                y_label: if spec.y_label { &self.y_label } else { "" },
                x,
                y,
                x_units: self.x_units,
                y_units: spec.y_units,
                legend: self.legend,
                entries,
                scale: Some(scale),
                y_tick_w: tick_w,
            },
        )?;
        c.avoid_lines();
        for (v, l) in &self.hlines {
            c.hline(*v, l)?;
        }
        for (v, l) in &self.vlines {
            c.vline(*v, l)?;
        }
        c.points(self.overlay.iter().copied(), Marker::Dot(1), OVERLAY)?;
        for (b, &k) in self.branches.iter().zip(&of) {
            Self::draw_branch(&c, b, fams[k].colour.rgb())?;
        }
        for (sx, sy, _) in &self.special {
            c.marker((*sx, *sy), SPECIAL, BLACK)?;
        }
        let boxed = |p: (f64, f64)| {
            spec.boxes
                .iter()
                .any(|(b, _)| p.0 >= b.0.0 && p.0 <= b.0.1 && p.1 >= b.1.0 && p.1 <= b.1.1)
        };
        for &(((x0, x1), (y0, y1)), name) in &spec.boxes {
            c.polyline(
                [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
                Stroke {
                    colour: OUTLINE,
                    width: 1,
                    dashed: true,
                },
            )?;
            c.label_at((x1, y1), name, OUTLINE)?;
        }
        let shown: Vec<(f64, f64, &str)> = self
            .special
            .iter()
            .filter(|s| !s.2.is_empty() && !boxed((s.0, s.1)))
            .map(|s| (s.0, s.1, s.2.as_str()))
            .collect();
        for (p, text) in coincident(&c, &shown) {
            c.label_at(p, &text, BLACK)?;
        }
        if !self
            .all()
            .any(|p| p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1)
        {
            c.no_data()?;
        }
        c.finish()
    }
}
