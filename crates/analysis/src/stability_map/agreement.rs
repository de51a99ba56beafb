//! Agreement of a map's boundaries with a critical curve (module docs of
//! [`crate::stability_map`], "Boundaries against the critical curves").
//!
//! A cell `(i, j)` of disturbance `d` is a *boundary cell* when it is trivial and one of its
//! four neighbours `(i +- 1, j)`, `(i, j +- 1)` is hunting, or the other way round (failed
//! cells are neither). It *agrees* with the curve, a polyline of points `(p, V)`, when some
//! segment of the polyline meets the box `[V_i - dV, V_i + dV] x [p_j - dp, p_j + dp]` of
//! half-widths one grid spacing (the Liang-Barsky clip of the segment to the box is not
//! empty). A curve that is not single-valued in `p` (a fold curve turning back) is handled the
//! same way.

use serde::Serialize;

use super::{CellClass, MapCell};
use crate::sweep::ParameterGrid;

/// The result of [`boundary_agreement`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Agreement {
    /// Boundary cells of the disturbance.
    pub boundary_cells: usize,
    /// Those within one cell of the curve.
    pub agreeing: usize,
    /// `agreeing / boundary_cells` (NaN without boundary cells).
    pub fraction: f64,
    /// The boundary cells away from the curve, as `(V, p)` (at most 50, in cell order).
    pub outliers: Vec<(f64, f64)>,
}

/// Whether the segment `a -> b` meets the box `[x0, x1] x [y0, y1]` (Liang-Barsky).
fn segment_meets_box(a: (f64, f64), b: (f64, f64), x: (f64, f64), y: (f64, f64)) -> bool {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x.0),
        (dx, x.1 - a.0),
        (-dy, a.1 - y.0),
        (dy, y.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    t0 <= t1
}

/// Whether the polyline `curve` of points `(p, V)` passes through the box around `(p, v)`.
fn near_curve(curve: &[(f64, f64)], p: f64, v: f64, dp: f64, dv: f64) -> bool {
    let (bx, by) = ((p - dp, p + dp), (v - dv, v + dv));
    let finite = |q: &(f64, f64)| q.0.is_finite() && q.1.is_finite();
    match curve {
        [q] => finite(q) && (q.0 - p).abs() <= dp && (q.1 - v).abs() <= dv,
        _ => curve
            .windows(2)
            .any(|w| finite(&w[0]) && finite(&w[1]) && segment_meets_box(w[0], w[1], bx, by)),
    }
}

/// The fraction of the boundary cells of disturbance `d` (0 small, 1 large) that lie within
/// one cell of `curve` (points `(p, V)` in order along the curve), for a map on the grids
/// `speed` x `values` whose `cells` are in the order of
/// [`super::MapOutcome::cells`] (a complete map; missing cells make no boundary).
pub fn boundary_agreement(
    cells: &[MapCell],
    speed: &ParameterGrid,
    values: &ParameterGrid,
    d: usize,
    curve: &[(f64, f64)],
) -> Agreement {
    let (nv, np) = (speed.points, values.points);
    let spacing = |g: &ParameterGrid| {
        if g.points > 1 {
            (g.end - g.start) / (g.points - 1) as f64
        } else {
            0.0
        }
    };
    let (dv, dp) = (spacing(speed), spacing(values));
    let d = d.min(1);
    let state = |i: usize, j: usize| -> Option<bool> {
        let c = cells.get(j * nv + i).filter(|c| c.i == i && c.j == j)?;
        match c.ends[d].class {
            CellClass::Failed => None,
            k => Some(k.hunting()),
        }
    };
    let (mut boundary, mut agreeing, mut outliers) = (0usize, 0usize, Vec::new());
    for j in 0..np {
        for i in 0..nv {
            let Some(h) = state(i, j) else { continue };
            let neighbours = [
                i.checked_sub(1).map(|a| (a, j)),
                (i + 1 < nv).then_some((i + 1, j)),
                j.checked_sub(1).map(|b| (i, b)),
                (j + 1 < np).then_some((i, j + 1)),
            ];
            let is_boundary = neighbours
                .into_iter()
                .flatten()
                .any(|(a, b)| state(a, b).is_some_and(|o| o != h));
            if !is_boundary {
                continue;
            }
            boundary += 1;
            let (v, p) = (speed.value(i), values.value(j));
            if near_curve(curve, p, v, dp, dv) {
                agreeing += 1;
            } else if outliers.len() < 50 {
                outliers.push((v, p));
            }
        }
    }
    Agreement {
        boundary_cells: boundary,
        agreeing,
        fraction: if boundary == 0 {
            f64::NAN
        } else {
            agreeing as f64 / boundary as f64
        },
        outliers,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability_map::CellEnd;

    fn end(class: CellClass) -> CellEnd {
        CellEnd {
            class,
            amplitude: 0.0,
            period: f64::NAN,
            returns_per_period: 0,
            failure: None,
        }
    }

    /// A synthetic 10 x 3 map, trivial below V = 5 + 0.5 j, hunting above.
    fn synthetic() -> (Vec<MapCell>, ParameterGrid, ParameterGrid) {
        let speed = ParameterGrid::new(0.0, 9.0, 10).unwrap();
        let values = ParameterGrid::new(0.0, 2.0, 3).unwrap();
        let mut cells = Vec::new();
        for j in 0..3 {
            for i in 0..10 {
                let (v, p) = (speed.value(i), values.value(j));
                let k = if v < 5.0 + 0.5 * p {
                    CellClass::Trivial
                } else {
                    CellClass::Symmetric
                };
                cells.push(MapCell {
                    i,
                    j,
                    speed: v,
                    value: p,
                    ends: [end(k), end(k)],
                    bistable: false,
                });
            }
        }
        (cells, speed, values)
    }

    #[test]
    fn boundaries_on_the_curve_agree_and_a_shifted_curve_does_not() {
        let (cells, speed, values) = synthetic();
        let on = [(0.0, 5.0), (2.0, 6.0)];
        let a = boundary_agreement(&cells, &speed, &values, 0, &on);
        // Boundary cells: V = 4, 5 at p = 0; 5, 6 at p = 1 and 2, and the p-neighbours whose
        // state differs (V = 5 at p = 0 against p = 1, which is trivial at V = 5).
        assert!(a.boundary_cells >= 6, "{a:?}");
        assert_eq!(a.agreeing, a.boundary_cells, "{a:?}");
        assert_eq!(a.fraction, 1.0);
        let off = [(0.0, 8.0), (2.0, 9.0)];
        let b = boundary_agreement(&cells, &speed, &values, 0, &off);
        assert_eq!(b.boundary_cells, a.boundary_cells);
        assert_eq!(b.agreeing, 0, "{b:?}");
        assert_eq!(b.outliers.len(), b.boundary_cells);
    }

    #[test]
    fn segment_box_test() {
        assert!(segment_meets_box(
            (0.0, 0.0),
            (2.0, 2.0),
            (0.9, 1.1),
            (0.9, 1.1)
        ));
        assert!(!segment_meets_box(
            (0.0, 0.0),
            (2.0, 2.0),
            (0.9, 1.1),
            (1.5, 1.7)
        ));
        // A vertical segment (a fold curve turning back) inside the x range.
        assert!(segment_meets_box(
            (1.0, 0.0),
            (1.0, 3.0),
            (0.5, 1.5),
            (1.0, 2.0)
        ));
    }
}
