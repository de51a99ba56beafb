//! Legends drawn by the crate itself (not by plotters), so that each swatch is drawn with the
//! very colour, width and dash of its series: below the plot in rows as wide as the plotting
//! area (outside the data), or stacked in a box in a corner.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::Marker;
use super::draw::{DrawFail, Glyph, draw_marker};
use super::labels::Rect;
use crate::FONT_FAMILY;

/// One legend entry: its label and what it shows beside it.
#[derive(Clone)]
pub(crate) struct Entry {
    pub label: String,
    pub glyph: Glyph,
}

/// Legend entries, skipping empty labels.
#[derive(Clone, Default)]
pub(crate) struct Entries(pub Vec<Entry>);

impl Entries {
    /// Adds an entry unless `label` is empty.
    pub fn push(&mut self, label: &str, glyph: Glyph) {
        if !label.is_empty() {
            self.0.push(Entry {
                label: label.to_owned(),
                glyph,
            });
        }
    }
}

/// Sizes at the default image size: swatch width, swatch-label gap, gap between entries in a
/// row, row height, font size, box padding.
const SWATCH: f64 = 30.0;
const GAP: f64 = 8.0;
const SPACING: f64 = 28.0;
const ROW: f64 = 30.0;
const FONT: f64 = 19.0;
const PAD: f64 = 10.0;

fn px(v: f64, s: f64) -> i32 {
    (v * s).round().max(1.0) as i32
}

fn font(s: f64) -> TextStyle<'static> {
    TextStyle::from((FONT_FAMILY, (FONT * s).round().max(1.0)).into_font())
}

/// Where each entry goes, relative to the legend's top left corner (swatch left edge, row
/// centre), and the legend's size.
pub(crate) struct Layout {
    pub items: Vec<(i32, i32)>,
    pub size: (i32, i32),
}

/// Lays the entries out in rows no wider than `max_w` (`stacked`: one entry per row, padded
/// for a box).
pub(crate) fn layout<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &Entries,
    max_w: i32,
    s: f64,
    stacked: bool,
) -> Result<Layout, DrawFail> {
    let style = font(s);
    let pad = if stacked { px(PAD, s) } else { 0 };
    let (mut x, mut row, mut width) = (pad, 0, 0);
    let mut items = Vec::new();
    for e in &entries.0 {
        let (tw, _) = root.estimate_text_size(&e.label, &style)?;
        let w = px(SWATCH, s) + px(GAP, s) + tw as i32;
        if x > pad && (stacked || x + w > max_w) {
            row += 1;
            x = pad;
        }
        items.push((x, pad + row * px(ROW, s) + px(ROW, s) / 2));
        width = width.max(x + w + pad);
        x += w + px(SPACING, s);
    }
    let rows = if entries.0.is_empty() { 0 } else { row + 1 };
    Ok(Layout {
        items,
        size: (width, rows * px(ROW, s) + 2 * pad),
    })
}

/// Draws the legend with its top left corner at `origin`; `boxed` draws a white box with a
/// grey border under it.
pub(crate) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &Entries,
    lay: &Layout,
    origin: (i32, i32),
    s: f64,
    boxed: bool,
) -> Result<(), DrawFail> {
    if boxed {
        let r = bounds(lay, origin);
        root.draw(&Rectangle::new(
            [(r.0, r.1), (r.2, r.3)],
            WHITE.mix(0.95).filled(),
        ))?;
        root.draw(&Rectangle::new(
            [(r.0, r.1), (r.2, r.3)],
            RGBColor(120, 120, 120).stroke_width(1),
        ))?;
    }
    let style = font(s).pos(Pos::new(HPos::Left, VPos::Center));
    for (e, &(x, y)) in entries.0.iter().zip(&lay.items) {
        let (x, y) = (origin.0 + x, origin.1 + y);
        swatch(root, &e.glyph, (x, y), s)?;
        let tx = x + px(SWATCH, s) + px(GAP, s);
        root.draw(&Text::new(e.label.clone(), (tx, y), style.clone()))?;
    }
    Ok(())
}

/// The box the legend covers, for the label placer.
pub(crate) fn bounds(lay: &Layout, origin: (i32, i32)) -> Rect {
    (
        origin.0,
        origin.1,
        origin.0 + lay.size.0,
        origin.1 + lay.size.1,
    )
}

/// Draws the swatch of one entry with its left edge at `x` and centre at `y`.
fn swatch<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    glyph: &Glyph,
    (x, y): (i32, i32),
    s: f64,
) -> Result<(), DrawFail> {
    let w = px(SWATCH, s);
    match *glyph {
        Glyph::Marker(m, c) => {
            let m = match m {
                Marker::Pixel => Marker::Dot(3),
                Marker::Dot(k) => Marker::Dot(k.max(3)),
                other => other,
            };
            draw_marker(root, (x + w / 2, y), m, c, s)?;
        }
        Glyph::Line(st) => {
            let style = st.colour.stroke_width(px(st.width as f64, s) as u32);
            let pts = vec![(x, y), (x + w, y)];
            if st.dashed {
                root.draw(&DashedPathElement::new(pts, px(7.0, s), px(4.0, s), style))?;
            } else {
                root.draw(&PathElement::new(pts, style))?;
            }
        }
        Glyph::Band(c) => {
            root.draw(&Rectangle::new(
                [(x, y - px(6.0, s)), (x + w, y + px(6.0, s))],
                c.mix(0.25).filled(),
            ))?;
        }
    }
    Ok(())
}
