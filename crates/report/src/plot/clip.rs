//! Clipping to the plotting rectangle, because plotters does not clip: line segments with
//! the Liang-Barsky algorithm (Liang & Barsky, "A new concept and method for line
//! clipping", ACM TOG 3 (1984) 1-22), polygons (uncertainty bands) with the
//! Sutherland-Hodgman algorithm (Sutherland & Hodgman, "Reentrant polygon clipping",
//! CACM 17 (1974) 32-42).

/// The Liang-Barsky clip of the segment a-b to the rectangle: the parameter interval
/// `(t0, t1)` of the visible part, or `None`.
pub(crate) fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (xl, xh): (f64, f64),
    (yl, yh): (f64, f64),
) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (p, q) in [
        (-dx, a.0 - xl),
        (dx, xh - a.0),
        (-dy, a.1 - yl),
        (dy, yh - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                if r > t1 {
                    return None;
                }
                t0 = t0.max(r);
            } else {
                if r < t0 {
                    return None;
                }
                t1 = t1.min(r);
            }
        }
    }
    Some((t0, t1))
}

/// Sutherland-Hodgman clip of a polygon to the rectangle.
pub(crate) fn clip_polygon(poly: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<(f64, f64)> {
    // Each edge as (inside test, intersection) on one coordinate.
    let mut out: Vec<(f64, f64)> = poly.to_vec();
    for edge in 0..4 {
        let inside = |p: (f64, f64)| match edge {
            0 => p.0 >= x.0,
            1 => p.0 <= x.1,
            2 => p.1 >= y.0,
            _ => p.1 <= y.1,
        };
        let cut = |a: (f64, f64), b: (f64, f64)| {
            let t = match edge {
                0 => (x.0 - a.0) / (b.0 - a.0),
                1 => (x.1 - a.0) / (b.0 - a.0),
                2 => (y.0 - a.1) / (b.1 - a.1),
                _ => (y.1 - a.1) / (b.1 - a.1),
            };
            (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
        };
        let input = std::mem::take(&mut out);
        let Some(&last) = input.last() else {
            return out;
        };
        let mut prev = last;
        for &cur in &input {
            match (inside(prev), inside(cur)) {
                (true, true) => out.push(cur),
                (true, false) => out.push(cut(prev, cur)),
                (false, true) => {
                    out.push(cut(prev, cur));
                    out.push(cur);
                }
                (false, false) => {}
            }
            prev = cur;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_clipping() {
        let x = (0.0, 1.0);
        let y = (0.0, 1.0);
        assert_eq!(
            clip_segment((-1.0, 0.5), (2.0, 0.5), x, y),
            Some((1.0 / 3.0, 2.0 / 3.0))
        );
        assert_eq!(clip_segment((2.0, 2.0), (3.0, 3.0), x, y), None);
        assert_eq!(clip_segment((0.2, 0.2), (0.4, 0.6), x, y), Some((0.0, 1.0)));
    }

    #[test]
    fn polygon_clipping_keeps_the_inside() {
        let sq = [(-1.0, 0.25), (2.0, 0.25), (2.0, 0.75), (-1.0, 0.75)];
        let c = clip_polygon(&sq, (0.0, 1.0), (0.0, 1.0));
        // Shoelace area of the clipped band: 1 x 0.5.
        let area: f64 = (0..c.len())
            .map(|i| {
                let (a, b) = (c[i], c[(i + 1) % c.len()]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f64>()
            .abs()
            / 2.0;
        assert!((area - 0.5).abs() < 1e-12, "{c:?}");
    }
}
