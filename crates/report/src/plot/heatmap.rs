//! Heat maps of classes on a regular grid: the two-parameter stability map (speed `V`
//! against a model parameter, each cell coloured by the class of the attractor reached), with
//! marked cells (bistable) and curves overlaid (the critical curves `V_L(p)`, `V_NL(p)`).
//!
//! Cell `(c, r)` of a grid of `columns x rows` cells has its centre at
//! `x = x0 + (x1 - x0) c / (columns - 1)`, `y = y0 + (y1 - y0) r / (rows - 1)` and extends half
//! a spacing each way, so the axes run from half a spacing below the first centre to half a
//! spacing above the last. Consecutive cells of one row and class are drawn as one rectangle.
//! The cells are tinted, not opaque: [`TINT_LAYERS`] layers of the plots' translucent fill
//! (25 % each) give `1 - 0.75^4 = 68 %` of the class colour over white, so that the curves and
//! marks drawn over them stay readable; the legend shows the tinted colour.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{Canvas, DrawFail, Frame, Glyph, Stroke};
use super::legend::Entries;
use super::{
    AxisUnits, Colour, Curve, DEFAULT_DPI, DEFAULT_SIZE, Figure, Legend, Marker, PlotWarning,
    check_range, render,
};
use crate::ReportError;

/// Layers of translucent fill per cell (module docs).
const TINT_LAYERS: usize = 4;

/// One class of a [`HeatMap`]: its legend label and colour.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatClass {
    /// Legend label.
    pub label: String,
    /// Colour (tinted when drawn).
    pub colour: Colour,
}

/// The data of a heat map. Build it with struct-update syntax from [`HeatMap::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    /// Title above the plot (empty for none).
    pub title: String,
    /// The x-axis label with unit.
    pub x_label: String,
    /// The y-axis label with unit.
    pub y_label: String,
    /// Centres of the first and the last column.
    pub x_centres: (f64, f64),
    /// Centres of the first and the last row.
    pub y_centres: (f64, f64),
    /// Number of columns (x).
    pub columns: usize,
    /// Number of rows (y).
    pub rows: usize,
    /// Class index of each cell, row by row (`cells[r * columns + c]`); `None`: no data
    /// (left white).
    pub cells: Vec<Option<usize>>,
    /// The classes.
    pub classes: Vec<HeatClass>,
    /// The x range shown; default the cells' extent (half a spacing beyond the first and
    /// the last centre).
    pub x_range: Option<(f64, f64)>,
    /// The y range shown; default the cells' extent.
    pub y_range: Option<(f64, f64)>,
    /// How the x axis labels its values (the speed \[m/s\] is never rescaled).
    pub x_units: AxisUnits,
    /// How the y axis labels its values (mm for a parameter in \[m\] under 0.1 m).
    pub y_units: AxisUnits,
    /// Resolution written into a PNG, dots per inch.
    pub dpi: u32,
    /// Points `(x, y)` marked with a cross (e.g. bistable cells).
    pub marked: Vec<(f64, f64)>,
    /// Legend label of the marks.
    pub marked_label: String,
    /// Curves drawn over the cells.
    pub curves: Vec<Curve>,
    /// Legend position.
    pub legend: Legend,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for HeatMap {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x_centres: (0.0, 1.0),
            y_centres: (0.0, 1.0),
            columns: 0,
            rows: 0,
            cells: Vec::new(),
            classes: Vec::new(),
            x_range: None,
            y_range: None,
            x_units: AxisUnits::Auto,
            y_units: AxisUnits::Auto,
            dpi: DEFAULT_DPI,
            marked: Vec::new(),
            marked_label: String::new(),
            curves: Vec::new(),
            legend: Legend::UpperRight,
            size: DEFAULT_SIZE,
        }
    }
}

impl HeatMap {
    common_setters!();
}

/// Draws the heat map to `path`, PNG or SVG by extension.
///
/// Errors: an extension other than `.png`/`.svg`, a cell count other than `columns x rows`,
/// a class index without a class, non-finite or reversed centres, an unwritable path.
pub fn heatmap(path: impl AsRef<Path>, plot: &HeatMap) -> Result<Vec<PlotWarning>, ReportError> {
    render(path.as_ref(), plot)
}

/// Half a spacing of `n` centres from `a` to `b` (half of one unit for a single centre).
fn half_step((a, b): (f64, f64), n: usize) -> f64 {
    if n > 1 {
        0.5 * (b - a) / (n - 1) as f64
    } else {
        0.5
    }
}

/// The colour `c` seen through [`TINT_LAYERS`] layers of 25 % fill over white.
fn tinted(c: Colour) -> RGBColor {
    let RGBColor(r, g, b) = c.rgb();
    let a = 1.0 - 0.75f64.powi(TINT_LAYERS as i32);
    let mix = |v: u8| (a * f64::from(v) + (1.0 - a) * 255.0).round() as u8;
    RGBColor(mix(r), mix(g), mix(b))
}

impl HeatMap {
    /// The centre of column `c` or row `r` along an axis.
    fn centre((a, b): (f64, f64), n: usize, k: usize) -> f64 {
        if n > 1 {
            a + (b - a) * k as f64 / (n - 1) as f64
        } else {
            a
        }
    }

    /// The runs `(row, first column, last column, class)` of equal classes.
    fn runs(&self) -> Vec<(usize, usize, usize, usize)> {
        let mut out = Vec::new();
        for r in 0..self.rows {
            let row = &self.cells[r * self.columns..(r + 1) * self.columns];
            let mut c = 0;
            while c < self.columns {
                let Some(k) = row[c] else {
                    c += 1;
                    continue;
                };
                let mut e = c;
                while e + 1 < self.columns && row[e + 1] == Some(k) {
                    e += 1;
                }
                out.push((r, c, e, k));
                c = e + 1;
            }
        }
        out
    }
}

impl HeatMap {
    /// The legend: the classes, the marked cells, the curves.
    fn entries(&self) -> Entries {
        let mut e = Entries::default();
        for h in &self.classes {
            e.push(&h.label, Glyph::Marker(Marker::Square(6), tinted(h.colour)));
        }
        if !self.marked.is_empty() {
            let black = Colour::Palette(0).rgb();
            e.push(&self.marked_label, Glyph::Marker(Marker::Cross(5), black));
        }
        for c in &self.curves {
            let stroke = Stroke {
                colour: c.colour.rgb(),
                width: 3,
                dashed: c.dashed,
            };
            e.push(&c.label, Glyph::Line(stroke));
        }
        e
    }
}

impl Figure for HeatMap {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn dpi(&self) -> u32 {
        self.dpi
    }

    fn validate(&self) -> Result<(), String> {
        check_range("x_range", self.x_range)?;
        check_range("y_range", self.y_range)?;
        if self.columns == 0 || self.rows == 0 {
            return Err("a heat map needs at least one column and one row".into());
        }
        if self.cells.len() != self.columns.saturating_mul(self.rows) {
            return Err(format!(
                "{} cells for {} columns x {} rows",
                self.cells.len(),
                self.columns,
                self.rows
            ));
        }
        if let Some(k) = self
            .cells
            .iter()
            .flatten()
            .find(|k| **k >= self.classes.len())
        {
            return Err(format!(
                "cell class {k} but only {} classes",
                self.classes.len()
            ));
        }
        let ok = |(a, b): (f64, f64), n: usize| a.is_finite() && b.is_finite() && (a < b || n == 1);
        if !ok(self.x_centres, self.columns) || !ok(self.y_centres, self.rows) {
            return Err(format!(
                "cell centres x {:?}, y {:?} must be finite and increasing",
                self.x_centres, self.y_centres
            ));
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<Vec<PlotWarning>, DrawFail> {
        let (hx, hy) = (
            half_step(self.x_centres, self.columns),
            half_step(self.y_centres, self.rows),
        );
        let full_x = (self.x_centres.0 - hx, self.x_centres.1 + hx);
        let full_y = (self.y_centres.0 - hy, self.y_centres.1 + hy);
        check_range("x range", Some(full_x)).map_err(DrawFail)?;
        check_range("y range", Some(full_y)).map_err(DrawFail)?;
        let (x, y) = (
            self.x_range.unwrap_or(full_x),
            self.y_range.unwrap_or(full_y),
        );
        let cv = Canvas::new(
            root,
            &Frame::whole(
                (&self.title, &self.x_label, &self.y_label),
                (x, y),
                (self.x_units, self.y_units),
                self.legend,
                self.entries(),
            ),
        )?;
        for (r, c0, c1, k) in self.runs() {
            let yc = Self::centre(self.y_centres, self.rows, r);
            let xa = Self::centre(self.x_centres, self.columns, c0) - hx;
            let xb = Self::centre(self.x_centres, self.columns, c1) + hx;
            let rect = [(xa, yc - hy), (xb, yc - hy), (xb, yc + hy), (xa, yc + hy)];
            for _ in 0..TINT_LAYERS {
                cv.polygon(&rect, self.classes[k].colour.rgb())?;
            }
        }
        let black = Colour::Palette(0).rgb();
        // Crosses of about a third of a cell (at the default size, about 950 px of plot width).
        let r = (950.0 / (3.0 * self.columns.max(self.rows) as f64)).clamp(1.0, 4.0) as u32;
        for p in &self.marked {
            cv.marker(*p, Marker::Cross(r), black)?;
        }
        for c in &self.curves {
            cv.polyline(
                c.points.iter().copied(),
                Stroke {
                    colour: c.colour.rgb(),
                    width: 3,
                    dashed: c.dashed,
                },
            )?;
            if let Some(m) = c.marker {
                cv.points(c.points.iter().copied(), m, c.colour.rgb())?;
            }
        }
        // The cells cover their whole extent: a given range shows data when it overlaps it.
        let overlaps = |a: (f64, f64), b: (f64, f64)| a.0 < b.1 && b.0 < a.1;
        let shown = overlaps(x, full_x) && overlaps(y, full_y);
        let mut warnings = cv.finish()?;
        warnings.extend(super::empty_ranges(true, shown, self.x_range, self.y_range));
        Ok(warnings)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> HeatMap {
        HeatMap {
            title: "stability map".into(),
            x_label: "speed V [m/s]".into(),
            y_label: "k2 [N/m]".into(),
            x_centres: (5.0, 40.0),
            y_centres: (0.0, 1.6e5),
            columns: 4,
            rows: 3,
            cells: vec![
                Some(0),
                Some(0),
                Some(1),
                Some(2),
                Some(0),
                Some(1),
                Some(1),
                None,
                Some(0),
                Some(0),
                Some(0),
                Some(1),
            ],
            classes: vec![
                HeatClass {
                    label: "trivial".into(),
                    colour: Colour::Rgb(220, 220, 220),
                },
                HeatClass {
                    label: "symmetric periodic".into(),
                    colour: Colour::Palette(2),
                },
                HeatClass {
                    label: "asymmetric periodic".into(),
                    colour: Colour::Palette(1),
                },
            ],
            marked: vec![(16.67, 8e4)],
            marked_label: "bistable".into(),
            curves: vec![Curve::new("V_L", vec![(10.0, 0.0), (30.0, 1.6e5)])],
            ..HeatMap::default()
        }
    }

    #[test]
    fn runs_merge_equal_neighbours() {
        let m = map();
        assert_eq!(
            m.runs(),
            vec![
                (0, 0, 1, 0),
                (0, 2, 2, 1),
                (0, 3, 3, 2),
                (1, 0, 0, 0),
                (1, 1, 2, 1),
                (2, 0, 2, 0),
                (2, 3, 3, 1)
            ]
        );
        assert_eq!(tinted(Colour::Rgb(255, 255, 255)), RGBColor(255, 255, 255));
        assert_eq!(tinted(Colour::Rgb(0, 0, 0)).0, 81);
    }

    #[test]
    fn writes_png_and_svg_and_rejects_bad_data() {
        let dir = std::env::temp_dir().join(format!("hunting-heatmap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        heatmap(dir.join("m.png"), &map()).unwrap();
        assert!(std::fs::metadata(dir.join("m.png")).unwrap().len() > 1000);
        heatmap(dir.join("m.svg"), &map()).unwrap();
        let s = std::fs::read_to_string(dir.join("m.svg")).unwrap();
        for t in ["stability map", "bistable", "V_L", "asymmetric periodic"] {
            assert!(s.contains(t), "{t}");
        }
        let mut bad = map();
        bad.cells.pop();
        let e = heatmap(dir.join("bad.png"), &bad).unwrap_err().to_string();
        assert!(e.contains("11 cells for 4 columns x 3 rows"), "{e}");
        let mut bad = map();
        bad.cells[0] = Some(7);
        assert!(heatmap(dir.join("bad.png"), &bad).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
