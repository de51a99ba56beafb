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
use super::overlap::{Offset, coverage, dodge_shifts, near_distance};
use super::panels::{bands, content, height_shares};
use super::range::robust_range;
use super::{
    AxisUnits, Colour, DEFAULT_DPI, DEFAULT_SIZE, Figure, Legend, Marker, Overlap, Panels,
    PlotWarning, SweepPair, check_frame, empty_ranges, render,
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
    /// How points of different series on one pixel are drawn; default by coverage for the
    /// `pairs`, side by side for the other series.
    pub overlap: Overlap,
    /// The series that are one diagram swept up and down ([`Overlap::Coverage`] colours
    /// their pixels by which sweep reaches them, [`Overlap::Split`] draws them in two columns).
    pub pairs: Vec<SweepPair>,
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
            overlap: Overlap::Coverage,
            pairs: Vec::new(),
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
struct Layout<'a> {
    /// Whether the panel shows the title (the top one of a single column).
    title: bool,
    /// Whether the panel is the bottom one (x label, legend).
    bottom: bool,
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
    /// Which series this panel's column shows.
    shown: &'a [bool],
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

    /// The same plot with the given up and down pairs of series.
    pub fn with_pairs(mut self, pairs: Vec<SweepPair>) -> Self {
        self.pairs = pairs;
        self
    }

    /// Draws the `shown` series: the pairs by coverage ([`Overlap::Coverage`]), the others
    /// dodging each other (see the `overlap` module); returns how many points were drawn.
    fn draw_series<DB: DrawingBackend>(
        &self,
        c: &Canvas<DB>,
        shown: &[bool],
    ) -> Result<usize, DrawFail> {
        let pixels: Vec<Vec<(i32, i32)>> = self
            .series
            .iter()
            .zip(shown)
            .map(|(s, on)| {
                let mut seen = std::collections::HashSet::new();
                let pts = s.points.iter().filter(|_| *on);
                pts.filter_map(|&p| c.pixel_of(p))
                    .filter(|q| seen.insert(*q))
                    .collect()
            })
            .collect();
        let markers: Vec<Marker> = self.series.iter().map(|s| s.marker).collect();
        let grid = self.on_grid();
        // Per series, the colour of each pixel where it is not the series' own.
        let mut both: Vec<Vec<Option<RGBColor>>> = vec![Vec::new(); pixels.len()];
        if self.overlap == Overlap::Coverage {
            for p in &self.pairs {
                let (a, b) = (&pixels[p.up][..], &pixels[p.down][..]);
                let r = near_distance((a, markers[p.up]), (b, markers[p.down]), grid, c.s);
                let (u, d) = coverage(a, b, r);
                let colour = p.colour.rgb();
                both[p.up] = u.into_iter().map(|b| b.then_some(colour)).collect();
                both[p.down] = d.into_iter().map(|b| b.then_some(colour)).collect();
            }
        }
        let shifts = match self.overlap {
            Overlap::Overdraw => vec![Offset::None; pixels.len()],
            _ => {
                // The pairs drawn by coverage take no part in the dodging.
                let dodged: Vec<Vec<(i32, i32)>> = pixels
                    .iter()
                    .zip(&both)
                    .map(|(px, b)| if b.is_empty() { px.clone() } else { Vec::new() })
                    .collect();
                dodge_shifts(&dodged, &markers, grid, c.s)
            }
        };
        for (k, (s, px)) in self.series.iter().zip(&pixels).enumerate() {
            for (i, &q) in px.iter().enumerate() {
                let colour = both[k].get(i).copied().flatten();
                let q = (q.0 + shifts[k].of(q), q.1);
                c.marker_px(q, s.marker, colour.unwrap_or_else(|| s.colour.rgb()))?;
            }
        }
        Ok(pixels.iter().map(Vec::len).sum())
    }

    /// Which series each column of panels shows: the up sweeps of the pairs on the left and
    /// the down sweeps on the right with [`Overlap::Split`] (the other series in both), every
    /// series in one column otherwise.
    fn columns(&self) -> Vec<Vec<bool>> {
        let n = self.series.len();
        if self.overlap != Overlap::Split || self.pairs.is_empty() {
            return vec![vec![true; n]];
        }
        let side = |pick: fn(&SweepPair) -> usize| -> Vec<bool> {
            (0..n)
                .map(|k| !self.pairs.iter().any(|p| pick(p) == k))
                .collect()
        };
        vec![side(|p| p.down), side(|p| p.up)]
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
        )?;
        check_pairs(&self.pairs, self.series.len())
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
        let ranges = self.row_ranges(&ys, &refs);
        let (drawn, mut warnings) = self.draw_rows(root, x, &ranges, seen)?;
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

/// Checks the pairs of series: indices of existing series, two different ones, and no series
/// in two pairs.
fn check_pairs(pairs: &[SweepPair], n: usize) -> Result<(), String> {
    let mut used = std::collections::HashSet::new();
    for p in pairs {
        if p.up >= n || p.down >= n || p.up == p.down {
            return Err(format!(
                "sweep pair ({}, {}) needs two different series of the {n}",
                p.up, p.down
            ));
        }
        if !used.insert(p.up) || !used.insert(p.down) {
            return Err(format!("sweep pair ({}, {}) reuses a series", p.up, p.down));
        }
    }
    Ok(())
}

/// `area` cut into rows of the given heights, top first (the last takes what is left).
fn split_rows<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    heights: &[u32],
) -> Vec<DrawingArea<DB, Shift>> {
    let mut rows = Vec::new();
    let mut rest = area.clone();
    for h in &heights[..heights.len() - 1] {
        let (row, below) = rest.split_vertically(*h);
        rows.push(row);
        rest = below;
    }
    rows.push(rest);
    rows
}

impl ScatterPlot {
    /// The y ranges of the stacked panels, top first: one per band far apart (see the
    /// `panels` module), a level centred, or the one robust range.
    fn row_ranges(&self, ys: &[f64], refs: &[f64]) -> Vec<(f64, f64)> {
        let bands = match (self.y_range, self.panels_wanted()) {
            (None, true) => bands(ys.iter().copied()),
            _ => Vec::new(),
        };
        if bands.len() < 2 {
            return vec![robust_range(self.y_range, ys.iter().copied(), refs).0];
        }
        bands
            .iter()
            .map(|b| {
                let inside: Vec<f64> = ys
                    .iter()
                    .copied()
                    .filter(|y| *y >= b.0 && *y <= b.1)
                    .collect();
                let r = robust_range(None, inside.iter().copied(), refs).0;
                centre_level(&inside, r)
            })
            .collect()
    }

    /// Draws the panels of the y `ranges` stacked in one column, or in two side by side with
    /// [`Overlap::Split`] (one title above both); returns the points drawn and the warnings.
    fn draw_rows<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        x: (f64, f64),
        ranges: &[(f64, f64)],
        seen: bool,
    ) -> Result<(usize, Vec<PlotWarning>), DrawFail> {
        let (w, h) = root.dim_in_pixel();
        let scale = (w as f64 / 1200.0).min(h as f64 / 800.0);
        let columns = self.columns();
        let split = columns.len() > 1;
        // Each panel fills its own area; the title of two columns goes above both.
        let cols = if split {
            root.fill(&WHITE)?;
            self.titled(root, scale)?.split_evenly((1, 2))
        } else {
            vec![root.clone()]
        };
        let hull = ranges
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| {
                (a.0.min(r.0), a.1.max(r.1))
            });
        let units = resolve_units(self.y_units, &self.y_label, hull);
        let n = ranges.len();
        let layout = |i: usize, column: usize, (tick_w, y_label): (u32, bool)| Layout {
            title: !split && i == 0,
            bottom: i == n - 1,
            scale,
            tick_w,
            y_label: column == 0 && y_label,
            units,
            legend: true,
            mark: None,
            shown: &columns[column],
        };
        let layouts: Vec<Layout> = (0..n).map(|i| layout(i, 0, (0, false))).collect();
        let (heights, plotting) = self.row_heights(&cols[0], x, ranges, &layouts)?;
        let mut tick_w = 0;
        for (y, rows) in ranges.iter().zip(&heights) {
            let at = (*y, *rows);
            tick_w = tick_w.max(y_tick_width(root, at, units, &self.y_label, scale)?);
        }
        // A long y label fits one of the stacked panels only: the one with the tallest
        // plotting area (the middle one of equal panels).
        let tallest = (0..n)
            .rev()
            .max_by_key(|&i| (plotting[i], i == n / 2))
            .unwrap_or(0);
        let (mut drawn, mut warnings) = (0, Vec::new());
        for (column, area) in cols.iter().enumerate() {
            for (i, (row, y)) in split_rows(area, &heights).iter().zip(ranges).enumerate() {
                let l = layout(i, column, (tick_w, n == 1 || i == tallest));
                let (d, w) = self.panel(row, x, *y, &l, seen)?;
                drawn += d;
                warnings.extend(w);
            }
        }
        Ok((drawn, warnings))
    }

    /// The heights in pixels of the stacked panels of the y `ranges` in a column `area`: each
    /// panel's frame (title, ticks, labels, legend; measured by laying the panel out on a
    /// scratch image of the column's size) plus its share of the plotting height left, by
    /// its content ([`height_shares`] of [`content`]); and those shares in pixels.
    fn row_heights<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: (f64, f64),
        ranges: &[(f64, f64)],
        layouts: &[Layout],
    ) -> Result<(Vec<u32>, Vec<u32>), DrawFail> {
        let (w, h) = area.dim_in_pixel();
        let n = ranges.len();
        if n == 1 {
            return Ok((vec![h], vec![h]));
        }
        let mut buf = vec![0u8; w as usize * h as usize * 3];
        let scratch = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let mut frames = Vec::new();
        for (y, l) in ranges.iter().zip(layouts) {
            let c = Canvas::new(&scratch, &self.frame(x, *y, l))?;
            frames.push(h as i32 - c.plot_height());
        }
        let free = h as i32 - frames.iter().sum::<i32>();
        let all = || self.series.iter().flat_map(|s| s.points.iter().copied());
        let contents: Vec<usize> = ranges.iter().map(|y| content(all(), x, *y)).collect();
        if free < 16 * n as i32 {
            return Ok((vec![h / n as u32; n], vec![h / n as u32; n]));
        }
        let plotting: Vec<u32> = height_shares(&contents)
            .iter()
            .map(|share| (share * free as f64).floor() as u32)
            .collect();
        let mut heights: Vec<u32> = plotting
            .iter()
            .zip(&frames)
            .map(|(p, f)| p + *f as u32)
            .collect();
        let above: u32 = heights[..n - 1].iter().sum();
        heights[n - 1] = h - above;
        Ok((heights, plotting))
    }

    /// The area under the plot's title (`root` itself without one).
    fn titled<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        scale: f64,
    ) -> Result<DrawingArea<DB, Shift>, DrawFail> {
        if self.title.is_empty() {
            return Ok(root.clone());
        }
        let size = (28.0 * scale).round().max(1.0);
        let top = (12.0 * scale).round() as i32;
        Ok(root
            .margin(top, 0, 0, 0)
            .titled(&self.title, (crate::FONT_FAMILY, size))?)
    }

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
        let body = self.titled(root, scale)?;
        let (left, right) = body.split_horizontally((w as f64 * 0.56) as i32);
        let (mut drawn, mut warnings) = (0, Vec::new());
        let shown = vec![true; self.series.len()];
        for (area, (x, y), main) in [(&left, full, true), (&right, zoom, false)] {
            let units = resolve_units(self.y_units, &self.y_label, y);
            let layout = Layout {
                title: false,
                bottom: true,
                scale,
                tick_w: 0,
                y_label: main,
                units,
                legend: main,
                mark: main.then_some(zoom),
                shown: &shown,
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

    /// The frame of one panel: the title on the top one, the x label and the legend (the
    /// series of its column, with the pixels of a pair both sweeps reach by coverage, and the
    /// reference lines) on the bottom one.
    fn frame(&self, x: (f64, f64), y: (f64, f64), layout: &Layout) -> Frame<'_> {
        let mut entries = Entries::default();
        // With a legend the reference lines are named there: a label at the end of a line
        // would sit on the points of a dense diagram.
        if layout.bottom && layout.legend {
            for (k, s) in self.series.iter().enumerate() {
                if !layout.shown[k] {
                    continue;
                }
                entries.push(&s.label, Glyph::Marker(s.marker, s.colour.rgb()));
                let last_of_pair = |p: &&SweepPair| p.up.max(p.down) == k;
                if self.overlap == Overlap::Coverage {
                    for p in self.pairs.iter().filter(last_of_pair) {
                        entries.push(&p.label, Glyph::Marker(s.marker, p.colour.rgb()));
                    }
                }
            }
            let mut seen: Vec<&str> = Vec::new();
            for (_, l) in self.hlines.iter().chain(&self.vlines) {
                if self.legend != Legend::None && !seen.contains(&l.as_str()) {
                    entries.push(l, Glyph::Line(REFERENCE_LINE));
                    seen.push(l);
                }
            }
        }
        Frame {
            title: if layout.title { &self.title } else { "" },
            x_label: if layout.bottom { &self.x_label } else { "" },
            y_label: if layout.y_label { &self.y_label } else { "" },
            x,
            y,
            x_units: self.x_units,
            y_units: layout.units,
            legend: self.legend,
            entries,
            scale: Some(layout.scale),
            y_tick_w: layout.tick_w,
        }
    }

    /// Draws one panel (its frame by [`ScatterPlot::frame`]); returns the points drawn and
    /// the warnings.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: (f64, f64),
        y: (f64, f64),
        layout: &Layout,
        seen: bool,
    ) -> Result<(usize, Vec<PlotWarning>), DrawFail> {
        let mut c = Canvas::new(area, &self.frame(x, y, layout))?;
        if self.diagonal {
            c.diagonal()?;
        }
        let named = self.legend != Legend::None;
        let text = |l: &str| if named { String::new() } else { l.to_string() };
        for (v, l) in &self.hlines {
            c.hline(*v, &text(l))?;
        }
        for (v, l) in &self.vlines {
            c.vline(*v, &text(l))?;
        }
        let drawn = self.draw_series(&c, layout.shown)?;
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
}
