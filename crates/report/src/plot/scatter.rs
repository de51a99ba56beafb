//! Scatter plots of labelled point sets: the paper's amplitude (bifurcation) diagrams (speed
//! V \[m/s\] against the maxima of x1 \[m\] on the section x2 = 0, x2 decreasing: figures 3, 4,
//! 7, 8, 9, 13), Poincare sections (x1 \[m\] against x3 \[rad\] on x2 = 0, figures 11 and 12) and
//! first return maps (x1 at return n against x1 at return n+1, with the identity line and
//! points coloured by their flange-contact symbol, figure 14).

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
    PlotWarning, check_frame, empty_ranges, render,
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

    /// Draws the series, dodging coinciding series (see [`Overlap::Dodge`] and
    /// [`dodge_shifts`]); returns how many points were drawn.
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
        let markers: Vec<Marker> = self.series.iter().map(|s| s.marker).collect();
        let shifts = match self.overlap {
            Overlap::Dodge => dodge_shifts(&pixels, &markers, self.on_grid(), c.s),
            Overlap::Overdraw => vec![Offset::None; pixels.len()],
        };
        let mut drawn = 0;
        for ((s, px), shift) in self.series.iter().zip(&pixels).zip(&shifts) {
            for &q in px {
                let dx = match shift {
                    Offset::None => 0,
                    Offset::All(dx) => *dx,
                    Offset::Shared(dx, shared) => {
                        if shared.contains(&q) {
                            *dx
                        } else {
                            0
                        }
                    }
                };
                c.marker_px((q.0 + dx, q.1), s.marker, s.colour.rgb())?;
            }
            drawn += px.len();
        }
        Ok(drawn)
    }

    /// Whether the x values lie on a grid, as the speeds of a parameter sweep: at least 100
    /// points and at most a tenth as many distinct x values as points.
    fn on_grid(&self) -> bool {
        let xs: std::collections::HashSet<u64> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0.to_bits()))
            .collect();
        let n: usize = self.series.iter().map(|s| s.points.len()).sum();
        n >= 100 && xs.len() * 10 <= n
    }
}

/// The range `r` of a panel whose `values` sit at one level (the trivial solution x1 = 0 of
/// figure 4 below the Hopf point, with a few decaying transients above it), centred on that
/// level, so that the level is drawn in the middle of the panel, not on its lower frame; `r`
/// itself for any other band. A level: the central 90 % of the values (quantiles 0.05 and
/// 0.95) span under 2 % of `r` (in the full report's figure 4, 24 600 maxima below 0.1 mm:
/// q(0.05) = -1e-14 m, q(0.95) = 3e-8 m, the transients reaching 6e-5 m).
fn centre_level(values: &[f64], r: (f64, f64)) -> (f64, f64) {
    let mut v = values.to_vec();
    if v.len() < 100 {
        return r;
    }
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    let (lo, hi, median) = (q(0.05), q(0.95), q(0.5));
    if hi - lo >= 0.02 * (r.1 - r.0) {
        return r;
    }
    let h = (r.1 - median).max(median - r.0);
    (median - h, median + h)
}

/// The horizontal shift of one series' points, in device pixels.
#[derive(Debug, Clone, PartialEq)]
enum Offset {
    /// Drawn where they are.
    None,
    /// Every point shifted.
    All(i32),
    /// The points on these pixels (shared with another series) shifted, the others not.
    Shared(i32, std::collections::HashSet<(i32, i32)>),
}

/// The shifts of [`Overlap::Dodge`] for series drawn on the device pixels `pixels` with
/// `markers` at scale `s`. The series of one marker that share a pixel with another series
/// of that marker form a group of n; its k-th member (k = 0, ..., n - 1, in drawing order)
/// is shifted by floor((k - (n - 1) / 2) d) pixels. On a grid of x values (`grid`: a sweep,
/// whose columns are g pixels apart, g the median spacing of the occupied columns) the whole
/// series is shifted, with d = min(marker width, floor(g / n)), at least 1: coinciding up
/// and down sweeps then interleave, the down sweep's column beside the up sweep's, instead
/// of the later one covering the earlier (with single pixels 2 px apart a shift of 1 px puts
/// the down sweep into the free column between two speeds, where a centred shift of one
/// pixel each way would land on the neighbouring speed's column). Off a grid only the shared
/// pixels are shifted, by d = the marker width.
fn dodge_shifts(pixels: &[Vec<(i32, i32)>], markers: &[Marker], grid: bool, s: f64) -> Vec<Offset> {
    use std::collections::{HashMap, HashSet};
    let mut owners: HashMap<((i32, i32), Marker), Vec<usize>> = HashMap::new();
    for (k, (px, m)) in pixels.iter().zip(markers).enumerate() {
        for q in px {
            owners.entry((*q, *m)).or_default().push(k);
        }
    }
    let mut shared: Vec<HashSet<(i32, i32)>> = vec![HashSet::new(); pixels.len()];
    for ((q, _), ks) in &owners {
        if ks.len() > 1 {
            for &k in ks {
                shared[k].insert(*q);
            }
        }
    }
    let gap = grid.then(|| column_spacing(pixels)).flatten();
    let mut shifts = vec![Offset::None; pixels.len()];
    let mut done: HashSet<Marker> = HashSet::new();
    for m in markers {
        if !done.insert(*m) {
            continue;
        }
        let group: Vec<usize> = (0..pixels.len())
            .filter(|&k| markers[k] == *m && !shared[k].is_empty())
            .collect();
        let n = group.len() as i32;
        if n < 2 {
            continue;
        }
        let width = match m {
            Marker::Pixel => 1.0,
            Marker::Dot(r)
            | Marker::Ring(r)
            | Marker::Cross(r)
            | Marker::Square(r)
            | Marker::Triangle(r) => (2 * r + 1) as f64 * s,
        };
        let d = match gap {
            Some(g) => width.min((g / n).max(1) as f64),
            None => width,
        };
        for (rank, &k) in group.iter().enumerate() {
            let dx = ((rank as f64 - f64::from(n - 1) / 2.0) * d).floor() as i32;
            shifts[k] = match gap {
                Some(_) => Offset::All(dx),
                None => Offset::Shared(dx, std::mem::take(&mut shared[k])),
            };
        }
    }
    shifts
}

/// The median spacing in pixels of the occupied pixel columns of all series (`None` with
/// fewer than two columns).
fn column_spacing(pixels: &[Vec<(i32, i32)>]) -> Option<i32> {
    let mut cols: Vec<i32> = pixels.iter().flatten().map(|q| q.0).collect();
    cols.sort_unstable();
    cols.dedup();
    let mut gaps: Vec<i32> = cols.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_unstable();
    gaps.get(gaps.len() / 2).copied()
}

impl Figure for ScatterPlot {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn validate(&self) -> Result<(), String> {
        let zooms = [
            ("zoom x range", self.zoom.map(|z| z.0)),
            ("zoom y range", self.zoom.map(|z| z.1)),
        ];
        check_frame(
            (self.x_range, self.y_range),
            &zooms,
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
                let inside: Vec<f64> = ys
                    .iter()
                    .copied()
                    .filter(|y| *y >= b.0 && *y <= b.1)
                    .collect();
                let r = robust_range(None, inside.iter().copied(), &refs).0;
                ranges.push(centre_level(&inside, r));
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
        warnings.extend(empty_ranges(seen, drawn > 0, self.x_range, self.y_range));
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
        warnings.extend(empty_ranges(seen, drawn > 0, self.x_range, self.y_range));
        Ok(warnings)
    }

    /// Whether bands far apart may go in panels of their own: [`Panels::Bands`], or
    /// [`Panels::Auto`] for a parameter sweep (no diagonal; the x values on a grid of at
    /// most a tenth as many distinct values as points, as the speeds of a sweep).
    fn panels_wanted(&self) -> bool {
        match self.panels {
            Panels::Single => false,
            Panels::Bands => true,
            Panels::Auto => !self.diagonal && self.on_grid(),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_level_with_transients_is_centred_in_its_panel() {
        // Figure 4's lower band: 960 maxima at 0 and 40 transients (4 %) up to 6e-5 m.
        let mut v = vec![0.0; 960];
        v.extend((1..=40).map(|i| 1.5e-6 * i as f64));
        let r = centre_level(&v, (-2.4e-6, 6.24e-5));
        assert!(
            (r.0 + 6.24e-5).abs() < 1e-12 && (r.1 - 6.24e-5).abs() < 1e-12,
            "{r:?}"
        );
        // A band spread over its range keeps its range.
        let spread: Vec<f64> = (0..1000).map(|i| 1e-6 * i as f64).collect();
        assert_eq!(centre_level(&spread, (0.0, 1e-3)), (0.0, 1e-3));
    }

    #[test]
    fn sweeps_on_a_dense_grid_shift_into_the_free_columns() {
        // Two identical series on columns 2 px apart, single pixels: the first is shifted one
        // pixel left, the second stays, so each lands in a column of its own.
        let px: Vec<(i32, i32)> = (0..50).map(|i| (100 + 2 * i, 10)).collect();
        let pixels = vec![px.clone(), px];
        let m = [Marker::Pixel, Marker::Pixel];
        assert_eq!(
            dodge_shifts(&pixels, &m, true, 1.0),
            vec![Offset::All(-1), Offset::All(0)]
        );
        // Off a grid only the shared pixels move, by a marker width (3 px for Dot(1)).
        let d = [Marker::Dot(1), Marker::Dot(1)];
        let shifts = dodge_shifts(&pixels, &d, false, 1.0);
        assert!(
            matches!(&shifts[0], Offset::Shared(-2, s) if s.len() == 50),
            "{shifts:?}"
        );
        assert!(matches!(&shifts[1], Offset::Shared(1, _)), "{shifts:?}");
        // A series sharing no pixel is not moved.
        let apart = vec![vec![(1, 1)], vec![(5, 5)]];
        assert_eq!(
            dodge_shifts(&apart, &m, true, 1.0),
            vec![Offset::None, Offset::None]
        );
    }
}
