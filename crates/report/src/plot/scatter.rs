//! Scatter plots of labelled point sets: the paper's amplitude (bifurcation) diagrams (speed
//! V \[m/s\] against the maxima of x1 \[m\] on the section x2 = 0, x2 decreasing: figures 3, 4,
//! 7, 8, 9, 13), Poincare sections (x1 \[m\] against x3 \[rad\] on x2 = 0, figures 11 and 12) and
//! first return maps (x1 at return n against x1 at return n+1, with the identity line and
//! points coloured by their flange-contact symbol, figure 14).

use std::collections::HashMap;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{
    Canvas, DrawFail, Frame, Glyph, REFERENCE_LINE, Stroke, axis_range, resolve_units, y_tick_width,
};
use super::legend::Entries;
use super::panels::bands;
use super::range::robust_range;
use super::{
    AxisUnits, Colour, DEFAULT_DPI, DEFAULT_SIZE, Figure, Legend, Marker, Overlap, Panels,
    PlotWarning, check_lines, check_range, render,
};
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
    /// The y range shown; default the band where the data is dense (see the `range` module:
    /// the 0.2 % and 99.8 % quantiles when outliers would take more than half the height,
    /// with a reference line kept if near), padded.
    pub y_range: Option<(f64, f64)>,
    /// Horizontal reference lines (y, label), dashed grey: the flange clearance delta.
    pub hlines: Vec<(f64, String)>,
    /// Vertical reference lines (x, label), dashed grey: the linear critical speed.
    pub vlines: Vec<(f64, String)>,
    /// Draw the identity line y = x (for return maps).
    pub diagonal: bool,
    /// Legend position; default below the plot, outside the data.
    pub legend: Legend,
    /// How points of different series on one pixel are drawn; default side by side.
    pub overlap: Overlap,
    /// Whether y bands far apart get stacked panels of their own (see the `panels` module).
    pub panels: Panels,
    /// Units of the x tick labels; default mm for a `[m]` axis under 0.1 m.
    /// A detail panel to the right of the plot showing this region (x range, y range), its
    /// outline drawn in the main panel (the cluster of a return map near the flange); `None`:
    /// one panel.
    pub zoom: Option<Zoom>,
    /// How the x axis labels its values.
    pub x_units: AxisUnits,
    /// Units of the y tick labels; default mm for a `[m]` axis under 0.1 m.
    pub y_units: AxisUnits,
    /// Resolution written into a PNG, dots per inch.
    pub dpi: u32,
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
            legend: Legend::Below,
            overlap: Overlap::Dodge,
            panels: Panels::Auto,
            zoom: None,
            x_units: AxisUnits::Auto,
            y_units: AxisUnits::Auto,
            dpi: DEFAULT_DPI,
            size: DEFAULT_SIZE,
        }
    }
}

/// How one of the stacked panels is laid out.
struct Layout {
    /// Whether the panel is the top one (with the title) and the bottom one (x label, legend).
    ends: (bool, bool),
    /// The scale of the whole image.
    scale: f64,
    /// The width of the y tick labels shared by all panels.
    tick_w: u32,
    /// Whether this panel shows the y label.
    y_label: bool,
    /// The y units of all panels.
    units: AxisUnits,
    /// Whether this panel draws the legend (when it is the bottom one).
    legend: bool,
    /// A box (x range, y range) to outline: the region a detail panel shows.
    mark: Option<Zoom>,
}

/// A detail region: (x range, y range).
pub type Zoom = ((f64, f64), (f64, f64));

/// Draws the point sets to `path`, PNG or SVG by extension; returns the warnings (a given
/// range that holds no data, points left outside the automatic y range).
///
/// Errors: an extension other than `.png`/`.svg`, an invalid range or reference line, an
/// unwritable path.
pub fn scatter(
    path: impl AsRef<Path>,
    plot: &ScatterPlot,
) -> Result<Vec<PlotWarning>, ReportError> {
    render(path.as_ref(), plot)
}

impl ScatterPlot {
    common_setters!();

    /// The same plot with the given treatment of coinciding points.
    pub fn with_overlap(mut self, overlap: Overlap) -> Self {
        self.overlap = overlap;
        self
    }

    /// The same plot with the given panel rule.
    pub fn with_panels(mut self, panels: Panels) -> Self {
        self.panels = panels;
        self
    }

    /// Draws the series, dodging points of different series that share a pixel (see
    /// [`Overlap::Dodge`]); returns how many points were drawn.
    fn draw_series<DB: DrawingBackend>(&self, c: &Canvas<DB>) -> Result<usize, DrawFail> {
        let pixels: Vec<Vec<(i32, i32)>> = self
            .series
            .iter()
            .map(|s| {
                let mut seen = std::collections::HashSet::new();
                s.points
                    .iter()
                    .filter_map(|&p| c.pixel_of(p))
                    .filter(|q| seen.insert(*q))
                    .collect()
            })
            .collect();
        // Only series with the same marker are dodged (up and down sweeps); a ring marking
        // a periodic orbit on a cloud of dots stays where it is.
        let mut owners: HashMap<((i32, i32), Marker), u64> = HashMap::new();
        if self.overlap == Overlap::Dodge {
            for (k, (px, s)) in pixels.iter().zip(&self.series).enumerate().take(64) {
                for q in px {
                    *owners.entry((*q, s.marker)).or_default() |= 1u64 << k;
                }
            }
        }
        let mut drawn = 0;
        for (k, (s, px)) in self.series.iter().zip(&pixels).enumerate() {
            let step = match s.marker {
                Marker::Pixel => 1.0,
                Marker::Dot(r)
                | Marker::Ring(r)
                | Marker::Cross(r)
                | Marker::Square(r)
                | Marker::Triangle(r) => (2 * r + 1) as f64 * c.s,
            };
            for &q in px {
                let mask = owners.get(&(q, s.marker)).copied().unwrap_or(0);
                let n = mask.count_ones();
                let dx = if n > 1 && k < 64 {
                    let rank = (mask & ((1u64 << k) - 1)).count_ones() as f64;
                    ((rank - (n - 1) as f64 / 2.0) * step).round() as i32
                } else {
                    0
                };
                c.marker_px((q.0 + dx, q.1), s.marker, s.colour.rgb())?;
            }
            drawn += px.len();
        }
        Ok(drawn)
    }
}

impl Figure for ScatterPlot {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn validate(&self) -> Result<(), String> {
        check_range("x_range", self.x_range)?;
        check_range("y_range", self.y_range)?;
        check_range("zoom x range", self.zoom.map(|z| z.0))?;
        check_range("zoom y range", self.zoom.map(|z| z.1))?;
        check_lines("horizontal line", &self.hlines)?;
        check_lines("vertical line", &self.vlines)
    }

    fn dpi(&self) -> u32 {
        self.dpi
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<Vec<PlotWarning>, DrawFail> {
        let all = || self.series.iter().flat_map(|s| s.points.iter().copied());
        let (x, seen) = axis_range(
            self.x_range,
            all()
                .filter(|p| p.1.is_finite())
                .map(|p| p.0)
                .chain(self.vlines.iter().map(|l| l.0)),
        );
        let in_x = |p: &(f64, f64)| p.0 >= x.0 && p.0 <= x.1;
        let ys: Vec<f64> = all()
            .filter(|p| p.0.is_finite() && in_x(p))
            .map(|p| p.1)
            .filter(|y| y.is_finite())
            .collect();
        let refs: Vec<f64> = self.hlines.iter().map(|l| l.0).collect();
        if let Some(z) = self.zoom {
            let y = robust_range(self.y_range, ys.iter().copied(), &refs).0;
            return self.draw_zoomed(root, (x, y), seen, z);
        }
        let bands = match (self.y_range, self.panels_wanted()) {
            (None, true) => bands(ys.iter().copied()),
            _ => Vec::new(),
        };
        let mut ranges = Vec::new();
        if bands.len() >= 2 {
            for b in &bands {
                let inside = ys.iter().copied().filter(|y| *y >= b.0 && *y <= b.1);
                ranges.push(robust_range(None, inside, &refs).0);
            }
        } else {
            ranges.push(robust_range(self.y_range, ys.iter().copied(), &refs).0);
        }
        let (w, h) = root.dim_in_pixel();
        let scale = (w as f64 / 1200.0).min(h as f64 / 800.0);
        let areas = if ranges.len() > 1 {
            root.split_evenly((ranges.len(), 1))
        } else {
            vec![root.clone()]
        };
        let (mut drawn, mut warnings) = (0, Vec::new());
        let last = ranges.len() - 1;
        let hull = ranges
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| {
                (a.0.min(r.0), a.1.max(r.1))
            });
        let units = resolve_units(self.y_units, &self.y_label, hull);
        let mut tick_w = 0;
        for (area, y) in areas.iter().zip(&ranges) {
            let at = (*y, area.dim_in_pixel().1);
            tick_w = tick_w.max(y_tick_width(root, at, units, &self.y_label, scale)?);
        }
        for (i, (area, y)) in areas.iter().zip(&ranges).enumerate() {
            // A long y label fits one of three stacked panels only: the middle one.
            let label = ranges.len() <= 2 || i == ranges.len() / 2;
            let layout = Layout {
                ends: (i == 0, i == last),
                scale,
                tick_w,
                y_label: label,
                units,
                legend: true,
                mark: None,
            };
            let (d, w) = self.panel(area, x, *y, &layout, seen)?;
            drawn += d;
            warnings.extend(w);
        }
        if seen && drawn == 0 {
            for (axis, r) in [("x", self.x_range), ("y", self.y_range)] {
                if let Some(range) = r {
                    warnings.push(PlotWarning::EmptyRange { axis, range });
                }
            }
        }
        let outside = ys
            .iter()
            .filter(|y| !ranges.iter().any(|r| **y >= r.0 && **y <= r.1))
            .count();
        if self.y_range.is_none() && outside > 0 {
            warnings.push(PlotWarning::PointsOutside { count: outside });
        }
        Ok(warnings)
    }
}

impl ScatterPlot {
    /// Draws the whole plot in a panel on the left (`full`: its x and y ranges) with the
    /// outline of `zoom`, and the region `zoom` in a detail panel on the right, under one
    /// title spanning both.
    fn draw_zoomed<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        full: ((f64, f64), (f64, f64)),
        seen: bool,
        zoom: Zoom,
    ) -> Result<Vec<PlotWarning>, DrawFail> {
        let (w, h) = root.dim_in_pixel();
        let scale = (w as f64 / 1200.0).min(h as f64 / 800.0);
        root.fill(&WHITE)?;
        let body = if self.title.is_empty() {
            root.clone()
        } else {
            let size = (28.0 * scale).round().max(1.0);
            let top = (12.0 * scale).round() as i32;
            root.margin(top, 0, 0, 0)
                .titled(&self.title, (crate::FONT_FAMILY, size))?
        };
        let (left, right) = body.split_horizontally((w as f64 * 0.56) as i32);
        let (mut drawn, mut warnings) = (0, Vec::new());
        for (area, (x, y), main) in [(&left, full, true), (&right, zoom, false)] {
            let units = resolve_units(self.y_units, &self.y_label, y);
            let layout = Layout {
                ends: (false, true),
                scale,
                tick_w: 0,
                y_label: main,
                units,
                legend: main,
                mark: main.then_some(zoom),
            };
            let (d, w) = self.panel(area, x, y, &layout, seen)?;
            drawn += d;
            warnings.extend(w);
        }
        if seen && drawn == 0 {
            for (axis, r) in [("x", self.x_range), ("y", self.y_range)] {
                if let Some(range) = r {
                    warnings.push(PlotWarning::EmptyRange { axis, range });
                }
            }
        }
        Ok(warnings)
    }

    /// Whether bands far apart may go in panels of their own: [`Panels::Bands`], or
    /// [`Panels::Auto`] for a parameter sweep (no diagonal; the x values on a grid of at
    /// most a tenth as many distinct values as points, as the speeds of a sweep).
    fn panels_wanted(&self) -> bool {
        match self.panels {
            Panels::Single => false,
            Panels::Bands => true,
            Panels::Auto => {
                let xs: std::collections::HashSet<u64> = self
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.0.to_bits()))
                    .collect();
                let n: usize = self.series.iter().map(|s| s.points.len()).sum();
                !self.diagonal && n >= 100 && xs.len() * 10 <= n
            }
        }
    }

    /// Draws one panel (`ends`: whether it is the top one, with the title, and the bottom
    /// one, with the x label and the legend); returns the points drawn and the warnings.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: (f64, f64),
        y: (f64, f64),
        layout: &Layout,
        seen: bool,
    ) -> Result<(usize, Vec<PlotWarning>), DrawFail> {
        let (top, bottom) = layout.ends;
        let mut entries = Entries::default();
        // With a legend the reference lines are named there: a label at the end of a line
        // would sit on the points of a dense diagram.
        let named = self.legend != Legend::None;
        if bottom && layout.legend {
            for s in &self.series {
                entries.push(&s.label, Glyph::Marker(s.marker, s.colour.rgb()));
            }
            let mut seen: Vec<&str> = Vec::new();
            for (_, l) in self.hlines.iter().chain(&self.vlines) {
                if named && !seen.contains(&l.as_str()) {
                    entries.push(l, Glyph::Line(REFERENCE_LINE));
                    seen.push(l);
                }
            }
        }
        let mut c = Canvas::new(
            area,
            &Frame {
                title: if top { &self.title } else { "" },
                x_label: if bottom { &self.x_label } else { "" },
                y_label: if layout.y_label { &self.y_label } else { "" },
                x,
                y,
                x_units: self.x_units,
                y_units: layout.units,
                legend: self.legend,
                entries,
                scale: Some(layout.scale),
                y_tick_w: layout.tick_w,
            },
        )?;
        if self.diagonal {
            c.diagonal()?;
        }
        let text = |l: &str| if named { String::new() } else { l.to_string() };
        for (v, l) in &self.hlines {
            c.hline(*v, &text(l))?;
        }
        for (v, l) in &self.vlines {
            c.vline(*v, &text(l))?;
        }
        let drawn = self.draw_series(&c)?;
        if let Some(((x0, x1), (y0, y1))) = layout.mark {
            let outline = Stroke {
                colour: RGBColor(90, 90, 90),
                width: 1,
                dashed: false,
            };
            c.polyline([(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)], outline)?;
        }
        if !seen || drawn == 0 {
            c.no_data()?;
        }
        Ok((drawn, c.finish()?))
    }
}
