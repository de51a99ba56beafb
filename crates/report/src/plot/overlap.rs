//! How the points of series that fall on the same device pixels are drawn ([`Overlap`]).
//!
//! An amplitude diagram swept up and down in speed (figures 3, 4, 7, 8, 9 of the paper) holds
//! two point sets that coincide wherever one attractor is reached from both sides, and differ
//! in the hysteresis windows, where the up sweep follows one attractor and the down sweep
//! another (or only one sweep exists). Two rules make both sweeps visible:
//!
//! - **Coverage** ([`Overlap::Coverage`], for the pairs of [`SweepPair`]): each device pixel
//!   of the pair is coloured by which sweeps reach it. A pixel p of one sweep counts as
//!   reached by both when the other sweep has a pixel q with |q_x - p_x| <= r_x and
//!   |q_y - p_y| <= r, r = `NEAR` pixels (scaled with the image) plus the marker radius, and
//!   r_x = r, or on a grid of x values (a sweep's speeds, columns g pixels apart) the
//!   neighbouring columns too, r_x = max(r, min(g, 3 r)): two samples of one chaotic
//!   attractor (300 maxima per speed each) do not hit the same pixels, but they come within
//!   r of each other wherever the attractor's band is dense (100 maxima in a band 300 px
//!   high leave a pixel without the other sweep's point within r = 2 px in its own column
//!   with probability (1 - 5/300)^100 = 0.19, in three columns 0.006), while two attractors
//!   that differ by more than r pixels stay apart. The relation is symmetric, so a pixel of
//!   one sweep alone lies farther from every pixel of the other: a hysteresis window shows
//!   as a patch of one colour against the "both" colour.
//! - **Dodge** ([`Overlap::Dodge`], and every series outside a pair): the series of one marker
//!   that share a pixel with another series of that marker form a group of n; its k-th member
//!   (k = 0, ..., n - 1, in drawing order) is shifted by floor((k - (n - 1) / 2) d) pixels. On
//!   a grid of x values (a sweep, whose columns are g pixels apart, g the median spacing of
//!   the occupied columns) the whole series is shifted, with d = min(marker width,
//!   floor(g / n)), at least 1: coinciding up and down sweeps then interleave, the down
//!   sweep's column beside the up sweep's (with single pixels 2 px apart a shift of 1 px puts
//!   the down sweep into the free column between two speeds). Off a grid only the shared
//!   pixels are shifted, by d = the marker width.

use std::collections::{HashMap, HashSet};

use super::{Colour, Marker};

/// The distance in pixels (at the default image size, 1200 x 800) within which a pixel of one
/// sweep of a pair counts as reached by the other too.
const NEAR: f64 = 2.0;

/// How the points of different series that fall on the same device pixels are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Overlap {
    /// Each pixel of an up and down pair ([`SweepPair`]) is coloured by which sweeps reach it
    /// (see the module notes): the up sweep's colour where only the up sweep has points, the
    /// down sweep's where only the down sweep has them, and the pair's colour (a dark neutral,
    /// named in the legend) where both do, so that the hysteresis windows stand out. Series
    /// outside a pair are drawn as with [`Overlap::Dodge`].
    #[default]
    Coverage,
    /// The up sweep of each pair in a column of panels on the left, the down sweep in a column
    /// on the right, with the same y ranges; series outside a pair in both columns.
    Split,
    /// Series with the same marker that share pixels are drawn side by side. In a parameter
    /// sweep (x values on a grid) the whole series is shifted, by one marker width per
    /// series or, where the grid's columns are closer, by a fraction of their spacing (at
    /// least one pixel), so that coinciding up and down sweeps interleave column by column;
    /// elsewhere only the shared points are shifted, by one marker width per series (the
    /// first series leftmost).
    Dodge,
    /// Later series are painted over earlier ones.
    Overdraw,
}

/// Two series of a scatter plot that are one diagram swept up and down in the parameter:
/// indices into the plot's series, and how the pixels both reach are drawn and named with
/// [`Overlap::Coverage`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPair {
    /// The index of the up sweep's series.
    pub up: usize,
    /// The index of the down sweep's series.
    pub down: usize,
    /// The legend label of the pixels both sweeps reach ("maxima (up and down)").
    pub label: String,
    /// Their colour; default a dark grey, apart from every palette colour.
    pub colour: Colour,
}

impl SweepPair {
    /// The dark grey of the pixels both sweeps reach.
    pub const BOTH: Colour = Colour::Rgb(55, 55, 55);

    /// The pair of series `up` and `down`, their shared pixels named `label` in dark grey.
    pub fn new(up: usize, down: usize, label: impl Into<String>) -> Self {
        Self {
            up,
            down,
            label: label.into(),
            colour: Self::BOTH,
        }
    }
}

/// The horizontal shift of one series' points, in device pixels.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Offset {
    /// Drawn where they are.
    None,
    /// Every point shifted.
    All(i32),
    /// The points on these pixels (shared with another series) shifted, the others not.
    Shared(i32, HashSet<(i32, i32)>),
}

impl Offset {
    /// The shift of the point on pixel `q`.
    pub(crate) fn of(&self, q: (i32, i32)) -> i32 {
        match self {
            Offset::None => 0,
            Offset::All(dx) => *dx,
            Offset::Shared(dx, shared) if shared.contains(&q) => *dx,
            Offset::Shared(..) => 0,
        }
    }
}

/// The width of a marker in pixels at scale `s`.
pub(crate) fn marker_width(m: Marker, s: f64) -> f64 {
    match m {
        Marker::Pixel => 1.0,
        Marker::Dot(r)
        | Marker::Ring(r)
        | Marker::Cross(r)
        | Marker::Square(r)
        | Marker::Triangle(r) => (2 * r + 1) as f64 * s,
    }
}

/// The shifts of [`Overlap::Dodge`] for series drawn on the device pixels `pixels` with
/// `markers` at scale `s`, `grid` when the x values lie on a grid (see the module notes).
/// A series with no pixels (one drawn by another rule) takes part in no group.
pub(crate) fn dodge_shifts(
    pixels: &[Vec<(i32, i32)>],
    markers: &[Marker],
    grid: bool,
    s: f64,
) -> Vec<Offset> {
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
        let width = marker_width(*m, s);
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

/// The distances (r_x, r) of [`Overlap::Coverage`] for the pixels `a` and `b` of a pair
/// drawn with markers `ma` and `mb` at scale `s`, `grid` when the x values lie on a grid
/// (see the module notes), in whole pixels (at least 1).
pub(crate) fn near_distance(
    (a, ma): (&[(i32, i32)], Marker),
    (b, mb): (&[(i32, i32)], Marker),
    grid: bool,
    s: f64,
) -> (i32, i32) {
    let radius = 0.5 * (marker_width(ma, s).max(marker_width(mb, s)) - 1.0);
    let r = (NEAR * s + radius).round().max(1.0) as i32;
    let gap = grid
        .then(|| column_spacing(&[a.to_vec(), b.to_vec()]))
        .flatten();
    (gap.map_or(r, |g| r.max(g.min(3 * r))), r)
}

/// For the pixels `a` and `b` of the two sweeps of a pair: whether each pixel of `a`, and
/// each of `b`, is reached by the other sweep within `r.0` pixels in x and `r.1` in y (see
/// the module notes).
pub(crate) fn coverage(
    a: &[(i32, i32)],
    b: &[(i32, i32)],
    r: (i32, i32),
) -> (Vec<bool>, Vec<bool>) {
    (near_any(a, b, r), near_any(b, a, r))
}

/// Whether each pixel of `from` has a pixel of `to` within `rx` in x and `ry` in y: `to`
/// marked on a bitmap of its bounding box, each pixel of `from` looking at its neighbours.
fn near_any(from: &[(i32, i32)], to: &[(i32, i32)], (rx, ry): (i32, i32)) -> Vec<bool> {
    let Some((x0, y0, x1, y1)) = to.iter().fold(None, |b: Option<(i32, i32, i32, i32)>, q| {
        Some(b.map_or((q.0, q.1, q.0, q.1), |b| {
            (b.0.min(q.0), b.1.min(q.1), b.2.max(q.0), b.3.max(q.1))
        }))
    }) else {
        return vec![false; from.len()];
    };
    let (w, h) = ((x1 - x0 + 1) as usize, (y1 - y0 + 1) as usize);
    let mut grid = vec![false; w * h];
    for q in to {
        grid[(q.1 - y0) as usize * w + (q.0 - x0) as usize] = true;
    }
    let hit = |x: i32, y: i32| {
        x >= x0 && x <= x1 && y >= y0 && y <= y1 && grid[(y - y0) as usize * w + (x - x0) as usize]
    };
    from.iter()
        .map(|p| (-ry..=ry).any(|dy| (-rx..=rx).any(|dx| hit(p.0 + dx, p.1 + dy))))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn coverage_marks_the_pixels_near_the_other_sweep() {
        // Up on columns 0..10, down on columns 5..15 two rows lower: columns 5..10 are shared
        // within r = 2, the others belong to one sweep (column 3 is 2 columns from column 5).
        let up: Vec<(i32, i32)> = (0..10).map(|x| (x, 50)).collect();
        let down: Vec<(i32, i32)> = (5..15).map(|x| (x, 52)).collect();
        let (u, d) = coverage(&up, &down, (2, 2));
        let on = |v: &[bool], pts: &[(i32, i32)]| -> Vec<i32> {
            pts.iter()
                .zip(v)
                .filter(|(_, b)| **b)
                .map(|(q, _)| q.0)
                .collect()
        };
        assert_eq!(on(&u, &up), (3..10).collect::<Vec<_>>());
        assert_eq!(on(&d, &down), (5..12).collect::<Vec<_>>());
        // Three rows apart is not near; an empty sweep reaches nothing.
        let far: Vec<(i32, i32)> = up.iter().map(|q| (q.0, q.1 + 3)).collect();
        assert!(coverage(&up, &far, (2, 2)).0.iter().all(|b| !b));
        assert_eq!(coverage(&up, &[], (2, 2)).0, vec![false; 10]);
        // Wider in x than in y: the neighbouring column 4 px away counts, 3 rows do not.
        let next: Vec<(i32, i32)> = up.iter().map(|q| (q.0 + 4, q.1 + 2)).collect();
        assert!(coverage(&up[..1], &next[..1], (4, 2)).0[0]);
        assert!(!coverage(&up[..1], &far[..1], (4, 2)).0[0]);
        // r = NEAR plus the marker radius; on a grid of columns 5 px apart r_x = 5, 20 px
        // apart 3 r = 6.
        let cols = |g: i32| -> Vec<(i32, i32)> { (0..10).map(|i| (g * i, 0)).collect() };
        let px = Marker::Pixel;
        let (c5, c20) = (cols(5), cols(20));
        assert_eq!(near_distance((&c5, px), (&c5, px), false, 1.0), (2, 2));
        assert_eq!(
            near_distance((&c5, Marker::Dot(1)), (&c5, px), false, 1.0),
            (3, 3)
        );
        assert_eq!(near_distance((&c5, px), (&c5, px), true, 1.0), (5, 2));
        assert_eq!(near_distance((&c20, px), (&c20, px), true, 1.0), (6, 2));
    }
}
