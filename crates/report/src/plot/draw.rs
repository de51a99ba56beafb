//! Drawing helpers shared by all plots: the chart frame (axes, ticks, grid), automatic
//! ranges, tick-label formatting, clipping and pixel de-duplication.
//!
//! Clipping is done by the `clip` module. Ticks are placed at multiples of a
//! 1-2-5 step, the smallest that gives at most the requested number of ticks.

use std::cell::RefCell;
use std::collections::HashSet;
use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::clip::{clip_polygon, clip_segment};
use super::labels::{Avoid, Rect, Segment, nearest_on_box, place_labels};
use super::legend::{self, Entries, Layout};
use super::{AxisUnits, Legend, Marker, PlotWarning};
use crate::FONT_FAMILY;

/// A drawing failure with plotters' message.
#[derive(Debug)]
pub(crate) struct DrawFail(pub String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawFail {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawFail(e.to_string())
    }
}

/// The chart type of every plot: f64 against f64.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Maximum numbers of tick labels on the x and y axes.
const X_TICKS: usize = 10;
const Y_TICKS: usize = 8;

/// Titles, labels, ranges, units and legend of one chart.
pub(crate) struct Frame<'t> {
    pub title: &'t str,
    pub x_label: &'t str,
    pub y_label: &'t str,
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub x_units: AxisUnits,
    pub y_units: AxisUnits,
    pub legend: Legend,
    pub entries: Entries,
    /// The scale of fonts and margins when the chart is one panel of a larger image
    /// (`None`: from this area's size).
    pub scale: Option<f64>,
    /// The least width of the y tick labels in pixels, so that stacked panels align.
    pub y_tick_w: u32,
}

impl<'t> Frame<'t> {
    /// The frame of a chart that fills its whole image: `labels` (title, x label, y label),
    /// the ranges `(x, y)`, their units, the legend and its entries; the scale from the
    /// image's size and no aligned tick width.
    pub fn whole(
        labels: (&'t str, &'t str, &'t str),
        (x, y): ((f64, f64), (f64, f64)),
        (x_units, y_units): (AxisUnits, AxisUnits),
        legend: Legend,
        entries: Entries,
    ) -> Self {
        Self {
            title: labels.0,
            x_label: labels.1,
            y_label: labels.2,
            x,
            y,
            x_units,
            y_units,
            legend,
            entries,
            scale: None,
            y_tick_w: 0,
        }
    }
}

/// The most y ticks for an area `h` pixels high at scale `s`: [`Y_TICKS`] on a full-height
/// chart, fewer on a stacked panel (at least 3), so that tick labels never crowd.
pub(crate) fn y_tick_count(h: u32, s: f64) -> usize {
    ((h as f64 / (800.0 * s)) * Y_TICKS as f64)
        .round()
        .clamp(3.0, Y_TICKS as f64) as usize
}

/// The units `units` resolves to for an axis labelled `label` showing `range`: `Milli` or
/// `AsGiven` (so that panels without a label keep the decision of the whole plot).
pub(crate) fn resolve_units(units: AxisUnits, label: &str, range: (f64, f64)) -> AxisUnits {
    if apply_units(units, label, range).0 == 1.0 {
        AxisUnits::AsGiven
    } else {
        AxisUnits::Milli
    }
}

/// The width in pixels of the widest y tick label of a chart with y range `y` at scale `s`
/// in an area `h` pixels high.
pub(crate) fn y_tick_width<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (y, h): ((f64, f64), u32),
    units: AxisUnits,
    label: &str,
    s: f64,
) -> Result<u32, DrawFail> {
    let tick_font = TextStyle::from((FONT_FAMILY, (19.0 * s).round().max(1.0)).into_font());
    let (yf, _) = apply_units(units, label, y);
    let ystep = tick_step(y, y_tick_count(h, s));
    let mut w = 0;
    for v in ticks(y, ystep) {
        let text = format_tick(v * yf, ystep * yf, (y.0 * yf, y.1 * yf));
        w = w.max(root.estimate_text_size(&text, &tick_font)?.0);
    }
    Ok(w)
}

/// The factor by which tick values are multiplied and the axis label to show, for `units`
/// on an axis labelled `label` showing `range`.
pub(crate) fn apply_units(units: AxisUnits, label: &str, range: (f64, f64)) -> (f64, String) {
    let milli = |l: &str| l.replace("[m]", "[mm]").replace("[rad]", "[mrad]");
    let has_unit = label.contains("[m]") || label.contains("[rad]");
    match units {
        AxisUnits::AsGiven => (1.0, label.to_owned()),
        // An unlabelled panel of a stack follows the decision taken for the whole plot.
        AxisUnits::Milli if has_unit || label.is_empty() => (1e3, milli(label)),
        AxisUnits::Milli => (1.0, label.to_owned()),
        AxisUnits::Auto if has_unit && range.0.abs().max(range.1.abs()) < 0.1 => {
            (1e3, milli(label))
        }
        AxisUnits::Auto => (1.0, label.to_owned()),
    }
}

/// How a line is stroked.
#[derive(Clone, Copy)]
pub(crate) struct Stroke {
    pub colour: RGBColor,
    /// Width in pixels at the default size.
    pub width: u32,
    pub dashed: bool,
}

/// The stroke of the reference lines ([`Canvas::hline`], [`Canvas::vline`]): dashed grey,
/// their labels in the same grey.
pub(crate) const REFERENCE_LINE: Stroke = Stroke {
    colour: RGBColor(110, 110, 110),
    width: 1,
    dashed: true,
};

/// What a legend entry shows beside its label.
#[derive(Clone, Copy)]
pub(crate) enum Glyph {
    Marker(Marker, RGBColor),
    Line(Stroke),
    Band(RGBColor),
}

/// The axis range to use: the given one, or the padded extent of `data`; the flag says
/// whether any finite data value was seen.
pub(crate) fn axis_range(
    given: Option<(f64, f64)>,
    data: impl IntoIterator<Item = f64>,
) -> ((f64, f64), bool) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in data {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let seen = lo <= hi;
    if let Some(r) = given {
        return (r, seen);
    }
    if !seen {
        return ((0.0, 1.0), false);
    }
    if hi - lo <= 1e-12 * lo.abs().max(hi.abs()) {
        let w = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return ((lo - w, hi + w), true);
    }
    let pad = 0.04 * (hi - lo);
    ((lo - pad, hi + pad), true)
}

/// The tick step: the smallest of ..., 1, 2, 5, 10, ... times a power of ten that puts at most
/// `max_n` multiples of itself in `[lo, hi]`.
pub(crate) fn tick_step((lo, hi): (f64, f64), max_n: usize) -> f64 {
    let span = hi - lo;
    let count = |s: f64| ((hi / s + 1e-9).floor() - (lo / s - 1e-9).ceil() + 1.0).max(0.0) as usize;
    let mut step = 10f64.powf(span.log10().ceil());
    for _ in 0..100 {
        for f in [0.5, 0.4, 0.5] {
            let next = step * f;
            if count(next) > max_n {
                return step;
            }
            step = next;
        }
    }
    step
}

/// The tick positions: multiples of `step` in `[lo, hi]`.
fn ticks((lo, hi): (f64, f64), step: f64) -> impl Iterator<Item = f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(move |k| k as f64 * step)
}

/// A tick label: the decimals the step needs, or exponent notation when the axis values are
/// below 1e-3 or above 1e5 in magnitude; negative values with a true minus sign (U+2212).
pub(crate) fn format_tick(v: f64, step: f64, (lo, hi): (f64, f64)) -> String {
    if v.abs() < 1e-9 * step {
        return "0".into();
    }
    let max_abs = lo.abs().max(hi.abs());
    let step_exp = step.log10().floor() as i32;
    if !(1e-3..1e5).contains(&max_abs) {
        let digits = (v.abs().log10().floor() as i32 - step_exp).max(0) as usize;
        return format!("{v:.digits$e}").replace('-', "\u{2212}");
    }
    let decimals = (-step_exp).max(0) as usize;
    format!("{v:.decimals$}").replace('-', "\u{2212}")
}

fn finite(p: (f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

/// A chart with its axes drawn, ready for data in data coordinates; all data drawing is done
/// in device pixels on the root area after clipping.
pub(crate) struct Canvas<'a, DB: DrawingBackend> {
    root: &'a DrawingArea<DB, Shift>,
    chart: Chart<'a, DB>,
    /// Scale of fonts, markers and margins relative to the default 1200 x 800 image.
    pub s: f64,
    x: (f64, f64),
    y: (f64, f64),
    px: (Range<i32>, Range<i32>),
    legend: Legend,
    entries: Entries,
    /// The legend's layout and top left corner when it goes below the plot.
    below: Option<Placed>,
    /// Annotations drawn last, over the data, on a translucent white box.
    notes: Vec<Note>,
    /// Point labels, placed by [`place_labels`] when the canvas is finished.
    labels: Vec<(String, (i32, i32), RGBColor)>,
    /// The device segments of the lines drawn since [`Canvas::avoid_lines`], which the
    /// point labels keep clear of; `None`: not recorded.
    drawn: Option<RefCell<Vec<Segment>>>,
}

/// A legend layout and the device position of its top left corner.
type Placed = (Layout, (i32, i32));

/// A deferred annotation: text, device position, size at the default scale, colour, anchor.
struct Note {
    text: String,
    pos: (i32, i32),
    size: f64,
    colour: RGBColor,
    anchor: (HPos, VPos),
}

/// Font size of point labels at the default image size.
const LABEL_SIZE: f64 = 18.0;

/// Draws a marker centred on device pixel `q` at scale `s`.
pub(crate) fn draw_marker<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    q: (i32, i32),
    m: Marker,
    c: RGBColor,
    s: f64,
) -> Result<(), DrawFail> {
    let r = |r: u32| (r as f64 * s).round().max(1.0) as i32;
    let thin = c.stroke_width((1.5 * s).round().max(1.0) as u32);
    match m {
        Marker::Pixel => root.draw_pixel(q, &c)?,
        Marker::Dot(k) => root.draw(&Circle::new(q, r(k), c.filled()))?,
        Marker::Ring(k) => root.draw(&Circle::new(q, r(k), thin))?,
        Marker::Cross(k) => root.draw(&Cross::new(q, r(k), thin))?,
        Marker::Square(k) => {
            let k = r(k);
            root.draw(&Rectangle::new(
                [(q.0 - k, q.1 - k), (q.0 + k, q.1 + k)],
                c.filled(),
            ))?
        }
        Marker::Triangle(k) => root.draw(&TriangleMarker::new(q, r(k), thin))?,
    }
    Ok(())
}

impl<'a, DB: DrawingBackend> Canvas<'a, DB> {
    /// Fills the background and draws title, axes, ticks, axis labels and grid.
    pub fn new(root: &'a DrawingArea<DB, Shift>, f: &Frame) -> Result<Self, DrawFail> {
        let (w, h) = root.dim_in_pixel();
        let s = f.scale.unwrap_or((w as f64 / 1200.0).min(h as f64 / 800.0));
        let sz = |v: f64| (v * s).round().max(1.0);
        root.fill(&WHITE)?;

        let desc_size = sz(24.0);
        let (xf, x_label) = apply_units(f.x_units, f.x_label, f.x);
        let (yf, y_label) = apply_units(f.y_units, f.y_label, f.y);
        // Fewer x ticks in a panel narrower than the image (a detail panel beside the plot).
        let x_ticks = ((w as f64 / (1200.0 * s)) * X_TICKS as f64)
            .round()
            .clamp(3.0, X_TICKS as f64) as usize;
        let xstep = tick_step(f.x, x_ticks);
        let y_ticks = y_tick_count(h, s);
        let ystep = tick_step(f.y, y_ticks);
        let scaled = |r: (f64, f64), k: f64| (r.0 * k, r.1 * k);
        let y_tick_w = y_tick_width(root, (f.y, h), f.y_units, f.y_label, s)?.max(f.y_tick_w);
        let y_area = y_tick_w + (desc_size + sz(36.0)) as u32;
        let below = match (f.legend, f.entries.0.is_empty()) {
            (Legend::Below, false) => {
                let max_w = w as i32 - y_area as i32 - sz(50.0) as i32;
                Some(legend::layout(root, &f.entries, max_w, s, false)?)
            }
            _ => None,
        };
        let reserve = below.as_ref().map_or(0, |l| l.size.1 + sz(8.0) as i32);

        let mut b = ChartBuilder::on(root);
        b.margin_top(sz(20.0) as u32)
            .margin_right(sz(36.0) as u32)
            .margin_left(sz(14.0) as u32)
            .margin_bottom(sz(10.0) as u32 + reserve as u32)
            .x_label_area_size(if f.x_label.is_empty() {
                (sz(19.0) + sz(16.0)) as u32
            } else {
                (sz(19.0) + desc_size + sz(34.0)) as u32
            })
            .y_label_area_size(y_area);
        if !f.title.is_empty() {
            b.caption(f.title, (FONT_FAMILY, sz(28.0)));
        }
        let mut chart = b.build_cartesian_2d(f.x.0..f.x.1, f.y.0..f.y.1)?;

        let (fx, fy) = (f.x, f.y);
        let xfmt = move |v: &f64| format_tick(*v * xf, xstep * xf, scaled(fx, xf));
        let yfmt = move |v: &f64| format_tick(*v * yf, ystep * yf, scaled(fy, yf));
        chart
            .configure_mesh()
            .x_labels(x_ticks)
            .y_labels(y_ticks)
            .x_label_formatter(&xfmt)
            .y_label_formatter(&yfmt)
            .x_desc(x_label)
            .y_desc(y_label)
            .axis_desc_style((FONT_FAMILY, desc_size))
            .label_style((FONT_FAMILY, sz(19.0)))
            .bold_line_style(RGBColor(230, 230, 230))
            .max_light_lines(0)
            .axis_style(BLACK)
            .set_all_tick_mark_size(sz(6.0) as u32)
            .draw()?;
        // Device coordinates relative to this area (a panel need not start at the image's
        // corner), as the area's own drawing calls expect.
        let base = root.get_base_pixel();
        let (rx, ry) = chart.plotting_area().get_pixel_range();
        let px = (
            rx.start - base.0..rx.end - base.0,
            ry.start - base.1..ry.end - base.1,
        );
        let below = below.map(|l| {
            let top = h as i32 - sz(10.0) as i32 - l.size.1;
            (l, (px.0.start, top))
        });
        Ok(Self {
            root,
            chart,
            s,
            x: f.x,
            y: f.y,
            px,
            legend: f.legend,
            entries: f.entries.clone(),
            below,
            notes: Vec::new(),
            labels: Vec::new(),
            drawn: None,
        })
    }

    /// The height of the plotting area in pixels (the area less title, ticks, labels and
    /// legend).
    pub fn plot_height(&self) -> i32 {
        self.px.1.end - self.px.1.start
    }

    /// A length in pixels at the default size, scaled to this image.
    pub fn len(&self, v: f64) -> i32 {
        (v * self.s).round().max(1.0) as i32
    }

    fn to_px(&self, p: (f64, f64)) -> (i32, i32) {
        let q = self.chart.backend_coord(&p);
        let base = self.root.get_base_pixel();
        (q.0 - base.0, q.1 - base.1)
    }

    fn inside(&self, p: (f64, f64)) -> bool {
        finite(p) && p.0 >= self.x.0 && p.0 <= self.x.1 && p.1 >= self.y.0 && p.1 <= self.y.1
    }

    fn marker_at(&self, q: (i32, i32), m: Marker, c: RGBColor) -> Result<(), DrawFail> {
        draw_marker(self.root, q, m, c, self.s)
    }

    /// The device pixel of a data point inside the ranges, or `None`.
    pub fn pixel_of(&self, p: (f64, f64)) -> Option<(i32, i32)> {
        self.inside(p).then(|| self.to_px(p))
    }

    /// Draws a marker at a device pixel if that pixel is inside the plotting area.
    pub fn marker_px(&self, q: (i32, i32), m: Marker, c: RGBColor) -> Result<(), DrawFail> {
        if self.px.0.contains(&q.0) && self.px.1.contains(&q.1) {
            self.marker_at(q, m, c)?;
        }
        Ok(())
    }

    /// Draws the points inside the ranges, each device pixel at most once; returns how many
    /// were drawn.
    pub fn points(
        &self,
        pts: impl IntoIterator<Item = (f64, f64)>,
        m: Marker,
        c: RGBColor,
    ) -> Result<usize, DrawFail> {
        let mut seen = HashSet::new();
        for p in pts {
            if !self.inside(p) {
                continue;
            }
            let q = self.to_px(p);
            if seen.insert(q) {
                self.marker_at(q, m, c)?;
            }
        }
        Ok(seen.len())
    }

    /// Draws one marker at a data point (if inside), without de-duplication.
    pub fn marker(&self, p: (f64, f64), m: Marker, c: RGBColor) -> Result<(), DrawFail> {
        if self.inside(p) {
            self.marker_at(self.to_px(p), m, c)?;
        }
        Ok(())
    }

    /// From now on, records the lines drawn (polylines, reference lines), so that the point
    /// labels placed by [`Canvas::finish`] keep clear of them where they can.
    pub fn avoid_lines(&mut self) {
        self.drawn = Some(RefCell::new(Vec::new()));
    }

    fn flush(&self, run: &mut Vec<(i32, i32)>, st: Stroke) -> Result<(), DrawFail> {
        if run.len() >= 2 {
            let style = st.colour.stroke_width(self.len(st.width as f64) as u32);
            let pts = std::mem::take(run);
            if let Some(d) = &self.drawn {
                d.borrow_mut().extend(pts.windows(2).map(|w| (w[0], w[1])));
            }
            if st.dashed {
                let (dash, gap) = (self.len(9.0), self.len(6.0));
                self.root
                    .draw(&DashedPathElement::new(pts, dash, gap, style))?;
            } else {
                self.root.draw(&PathElement::new(pts, style))?;
            }
        }
        run.clear();
        Ok(())
    }

    /// Draws a polyline through the points (a non-finite point breaks it), clipped to the
    /// plotting area.
    pub fn polyline(
        &self,
        pts: impl IntoIterator<Item = (f64, f64)>,
        st: Stroke,
    ) -> Result<(), DrawFail> {
        let mut run: Vec<(i32, i32)> = Vec::new();
        let mut prev: Option<(f64, f64)> = None;
        for p in pts {
            if !finite(p) {
                self.flush(&mut run, st)?;
                prev = None;
                continue;
            }
            if let Some(a) = prev {
                match clip_segment(a, p, self.x, self.y) {
                    Some((t0, t1)) => {
                        let at = |t: f64| (a.0 + t * (p.0 - a.0), a.1 + t * (p.1 - a.1));
                        let q0 = self.to_px(if t0 > 0.0 { at(t0) } else { a });
                        let q1 = self.to_px(if t1 < 1.0 { at(t1) } else { p });
                        if t0 > 0.0 || run.is_empty() {
                            self.flush(&mut run, st)?;
                            run.push(q0);
                        }
                        if run.last() != Some(&q1) {
                            run.push(q1);
                        }
                        if t1 < 1.0 {
                            self.flush(&mut run, st)?;
                        }
                    }
                    None => self.flush(&mut run, st)?,
                }
            }
            prev = Some(p);
        }
        self.flush(&mut run, st)
    }

    /// A vertical error bar from (x, lo) to (x, hi) with caps, clipped to the plotting area.
    pub fn error_bar(&self, x: f64, lo: f64, hi: f64, c: RGBColor) -> Result<(), DrawFail> {
        let st = Stroke {
            colour: c,
            width: 1,
            dashed: false,
        };
        self.polyline([(x, lo), (x, hi)], st)?;
        let cap = self.len(4.0);
        for v in [lo, hi] {
            if self.inside((x, v)) {
                let q = self.to_px((x, v));
                self.root.draw(&PathElement::new(
                    vec![(q.0 - cap, q.1), (q.0 + cap, q.1)],
                    c.stroke_width(self.len(1.0) as u32),
                ))?;
            }
        }
        Ok(())
    }

    /// Fills a polygon (translucent), clipped to the plotting area.
    pub fn polygon(&self, poly: &[(f64, f64)], c: RGBColor) -> Result<(), DrawFail> {
        if poly.iter().any(|&p| !finite(p)) {
            return Ok(());
        }
        let clipped = clip_polygon(poly, self.x, self.y);
        if clipped.len() >= 3 {
            let pts: Vec<(i32, i32)> = clipped.into_iter().map(|p| self.to_px(p)).collect();
            self.root.draw(&Polygon::new(pts, c.mix(0.25).filled()))?;
        }
        Ok(())
    }

    /// Queues an annotation to be drawn over the data by [`Canvas::finish`].
    fn note(
        &mut self,
        text: &str,
        pos: (i32, i32),
        size: f64,
        colour: RGBColor,
        anchor: (HPos, VPos),
    ) {
        self.notes.push(Note {
            text: text.to_owned(),
            pos,
            size,
            colour,
            anchor,
        });
    }

    /// Draws text at a device position.
    pub fn text_px(
        &self,
        text: &str,
        pos: (i32, i32),
        size: f64,
        c: RGBColor,
        anchor: (HPos, VPos),
    ) -> Result<(), DrawFail> {
        let style = TextStyle::from((FONT_FAMILY, (size * self.s).round().max(1.0)).into_font())
            .color(&c)
            .pos(Pos::new(anchor.0, anchor.1));
        self.root.draw(&Text::new(text.to_owned(), pos, style))?;
        Ok(())
    }

    /// Queues a text label for a data point (if inside); [`Canvas::finish`] places all labels
    /// so that none overlaps another, a reference-line label, the legend or a labelled point,
    /// none leaves the plotting area, and none covers a line recorded since
    /// [`Canvas::avoid_lines`] where a free place exists.
    pub fn label_at(&mut self, p: (f64, f64), text: &str, c: RGBColor) -> Result<(), DrawFail> {
        if self.inside(p) && !text.is_empty() {
            self.labels.push((text.to_owned(), self.to_px(p), c));
        }
        Ok(())
    }

    /// A dashed grey horizontal reference line with its label at the right end.
    pub fn hline(&mut self, y: f64, label: &str) -> Result<(), DrawFail> {
        if !(y >= self.y.0 && y <= self.y.1) {
            return Ok(());
        }
        self.polyline([(self.x.0, y), (self.x.1, y)], REFERENCE_LINE)?;
        if !label.is_empty() {
            let q = self.to_px((self.x.1, y));
            let above = q.1 - self.len(24.0) > self.px.1.start;
            let (yy, v) = if above {
                (q.1 - self.len(4.0), VPos::Bottom)
            } else {
                (q.1 + self.len(4.0), VPos::Top)
            };
            self.note(
                label,
                (q.0 - self.len(6.0), yy),
                17.0,
                REFERENCE_LINE.colour,
                (HPos::Right, v),
            );
        }
        Ok(())
    }

    /// A dashed grey vertical reference line with its label near the top.
    pub fn vline(&mut self, x: f64, label: &str) -> Result<(), DrawFail> {
        if !(x >= self.x.0 && x <= self.x.1) {
            return Ok(());
        }
        self.polyline([(x, self.y.0), (x, self.y.1)], REFERENCE_LINE)?;
        if !label.is_empty() {
            let q = self.to_px((x, self.y.1));
            let est = (label.chars().count() as f64 * 10.0 * self.s) as i32;
            let (xx, h) = if q.0 + self.len(6.0) + est < self.px.0.end {
                (q.0 + self.len(5.0), HPos::Left)
            } else {
                (q.0 - self.len(5.0), HPos::Right)
            };
            self.note(
                label,
                (xx, q.1 + self.len(6.0)),
                17.0,
                REFERENCE_LINE.colour,
                (h, VPos::Top),
            );
        }
        Ok(())
    }

    /// The identity line y = x (for return maps), dotted grey.
    pub fn diagonal(&self) -> Result<(), DrawFail> {
        let lo = self.x.0.min(self.y.0);
        let hi = self.x.1.max(self.y.1);
        self.polyline(
            [(lo, lo), (hi, hi)],
            Stroke {
                colour: RGBColor(150, 150, 150),
                width: 1,
                dashed: true,
            },
        )
    }

    /// Writes "no data" in the middle of the plotting area.
    pub fn no_data(&self) -> Result<(), DrawFail> {
        let c = (
            (self.px.0.start + self.px.0.end) / 2,
            (self.px.1.start + self.px.1.end) / 2,
        );
        self.text_px(
            "no data",
            c,
            28.0,
            RGBColor(150, 150, 150),
            (HPos::Center, VPos::Center),
        )
    }

    /// The box of a note's text on the device, padded by `m`.
    fn note_box(&self, n: &Note, m: i32) -> Result<Rect, DrawFail> {
        let size = (n.size * self.s).round().max(1.0);
        let style = TextStyle::from((FONT_FAMILY, size).into_font());
        let (w, h) = self.root.estimate_text_size(&n.text, &style)?;
        let (w, h) = (w as i32, h as i32);
        let x0 = match n.anchor.0 {
            HPos::Left => n.pos.0,
            HPos::Center => n.pos.0 - w / 2,
            HPos::Right => n.pos.0 - w,
        };
        let y0 = match n.anchor.1 {
            VPos::Top => n.pos.1,
            VPos::Center => n.pos.1 - h / 2,
            VPos::Bottom => n.pos.1 - h,
        };
        Ok((x0 - m, y0 - m, x0 + w + m, y0 + h + m))
    }

    /// The legend's layout and corner when it goes in a box inside the plotting area.
    fn boxed_legend(&self) -> Result<Option<Placed>, DrawFail> {
        if self.entries.0.is_empty() || matches!(self.legend, Legend::Below | Legend::None) {
            return Ok(None);
        }
        let lay = legend::layout(self.root, &self.entries, i32::MAX, self.s, true)?;
        let m = self.len(12.0);
        let (w, h) = lay.size;
        let left = self.px.0.start + m;
        let right = self.px.0.end - m - w;
        let top = self.px.1.start + m;
        let bottom = self.px.1.end - m - h;
        let corner = match self.legend {
            Legend::UpperLeft => (left, top),
            Legend::LowerRight => (right, bottom),
            Legend::LowerLeft => (left, bottom),
            _ => (right, top),
        };
        Ok(Some((lay, corner)))
    }

    /// Places the point labels (see [`place_labels`]) around the fixed `obstacles` and turns
    /// them into notes, with a leader line where a label had to move away; returns the labels
    /// left out.
    fn place(&mut self, obstacles: &[Rect]) -> Result<Vec<PlotWarning>, DrawFail> {
        let size = (LABEL_SIZE * self.s).round().max(1.0);
        let style = TextStyle::from((FONT_FAMILY, size).into_font());
        let m = self.len(2.0);
        let mut sizes = Vec::new();
        for (text, _, _) in &self.labels {
            let (w, h) = self.root.estimate_text_size(text, &style)?;
            sizes.push((w as i32 + 2 * m, h as i32 + 2 * m));
        }
        let anchors: Vec<(i32, i32)> = self.labels.iter().map(|l| l.1).collect();
        let area = (
            self.px.0.start,
            self.px.1.start,
            self.px.0.end,
            self.px.1.end,
        );
        let lines = self
            .drawn
            .take()
            .map(RefCell::into_inner)
            .unwrap_or_default();
        let avoid = Avoid {
            boxes: obstacles,
            lines: &lines,
            pad: self.len(2.0),
        };
        let placed = place_labels(&anchors, &sizes, area, avoid, self.len(4.0), self.len(6.0));
        let mut warnings = Vec::new();
        for ((text, p, c), spot) in std::mem::take(&mut self.labels).into_iter().zip(placed) {
            let Some((r, leader)) = spot else {
                warnings.push(PlotWarning::LabelDropped { text });
                continue;
            };
            if leader {
                let end = nearest_on_box(r, p);
                self.root.draw(&PathElement::new(
                    vec![p, end],
                    RGBColor(90, 90, 90).stroke_width(1),
                ))?;
            }
            self.note(
                &text,
                (r.0 + m, r.1 + m),
                LABEL_SIZE,
                c,
                (HPos::Left, VPos::Top),
            );
        }
        Ok(warnings)
    }

    /// Places and draws the labels and notes, the legend (unless `None` or empty) and the
    /// frame; returns the labels that found no place.
    pub fn finish(mut self) -> Result<Vec<PlotWarning>, DrawFail> {
        let frame = [
            (self.px.0.start, self.px.1.start),
            (self.px.0.end - 1, self.px.1.end - 1),
        ];
        let boxed = self.boxed_legend()?;
        let m = self.len(2.0);
        let mut obstacles = Vec::new();
        for n in &self.notes {
            obstacles.push(self.note_box(n, m)?);
        }
        if let Some((lay, at)) = &boxed {
            obstacles.push(legend::bounds(lay, *at));
        }
        let warnings = self.place(&obstacles)?;
        for n in &self.notes {
            let r = self.note_box(n, m)?;
            self.root.draw(&Rectangle::new(
                [(r.0, r.1), (r.2, r.3)],
                WHITE.mix(0.9).filled(),
            ))?;
            self.text_px(&n.text, n.pos, n.size, n.colour, n.anchor)?;
        }
        self.root
            .draw(&Rectangle::new(frame, BLACK.stroke_width(1)))?;
        if let Some((lay, at)) = boxed {
            legend::draw(self.root, &self.entries, &lay, at, self.s, true)?;
        }
        if let (Some((lay, at)), false) = (&self.below, self.legend == Legend::None) {
            legend::draw(self.root, &self.entries, lay, *at, self.s, false)?;
        }
        Ok(warnings)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_steps_are_1_2_5_and_fit() {
        for &(r, n) in &[
            ((0.0, 1.0), 10),
            ((10.0, 10.7), 10),
            ((-0.0123, 0.0123), 8),
            ((3.3e-6, 7.1e-5), 8),
            ((0.0, 1234.0), 10),
        ] {
            let s = tick_step(r, n);
            let k = ticks(r, s).count();
            assert!(k <= n && k >= n / 5, "{r:?}: step {s}, {k} ticks");
            let m = s / 10f64.powf(s.log10().floor());
            assert!([1.0, 2.0, 5.0].iter().any(|&c| (m - c).abs() < 1e-9), "{s}");
            // A finer 1-2-5 step would exceed n.
            let finer = if (m - 5.0).abs() < 1e-9 {
                s * 0.4
            } else {
                s * 0.5
            };
            assert!(ticks(r, finer).count() > n, "{r:?}: {s} not the smallest");
        }
    }

    #[test]
    fn tick_labels_have_the_decimals_the_step_needs() {
        assert_eq!(format_tick(0.012, 0.002, (-0.0125, 0.0125)), "0.012");
        assert_eq!(
            format_tick(-0.01, 0.005, (-0.0125, 0.0125)),
            "\u{2212}0.010"
        );
        assert_eq!(format_tick(10.1, 0.1, (10.0, 10.7)), "10.1");
        assert_eq!(format_tick(200.0, 100.0, (0.0, 1234.0)), "200");
        assert_eq!(format_tick(1.5e-5, 5e-6, (0.0, 7e-5)), "1.5e\u{2212}5");
        assert_eq!(format_tick(1e-18, 0.1, (0.0, 1.0)), "0");
    }

    #[test]
    fn auto_range_pads_and_handles_degenerate_data() {
        let (r, seen) = axis_range(None, [1.0, 3.0, f64::NAN]);
        assert!(seen);
        assert!((r.0 - 0.92).abs() < 1e-12 && (r.1 - 3.08).abs() < 1e-12);
        let (r, _) = axis_range(None, [0.0, 0.0]);
        assert_eq!(r, (-1.0, 1.0));
        let (r, seen) = axis_range(None, []);
        assert!(!seen && r == (0.0, 1.0));
        let (r, _) = axis_range(Some((5.0, 6.0)), [1.0]);
        assert_eq!(r, (5.0, 6.0));
    }
}
