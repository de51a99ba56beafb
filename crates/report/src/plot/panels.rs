//! Stacked panels sharing the x axis, for data whose y values fall into bands far apart.
//!
//! An amplitude diagram of an asymmetric oscillation holds its positive maxima near +delta
//! and its negative maxima near -delta (figure 8 of the paper: "the disjoint parts of the
//! diagram represent different maxima of one and the same oscillation"); one y axis for
//! both squeezes each band into a sliver. The y values are sorted and cut at every gap
//! wider than `GAP` of their whole extent; the pieces holding at least `MIN_SHARE` of the
//! values become bands (at most `MAX_BANDS`, the fullest kept), drawn as panels stacked top
//! (highest band) to bottom, each with its own y range.
//!
//! When no gap is empty, sparse points may still join two dense bands: the last transient
//! returns of a run near a Hopf point or a fold (figure 4: the decaying oscillations of the
//! down sweep below the fold, the growing ones of the up sweep above the Hopf point) leave a
//! thin streak of maxima from 0 to the band near delta. The values are then counted in
//! `BINS` equal bins of the extent; a bin holding less than `SPARSE` of the values is sparse,
//! and a run of sparse bins wider than `GAP` of the extent is a gap when it holds less than
//! `STREAK` of all values (a transient streak, not a branch: a branch rising through the
//! run, as figure 13's, puts a whole speed's returns into each bin and far more values into
//! the run). The bands are then cut at such gaps; the streak's points are left out (the
//! plot reports them as lying outside).
//!
//! The panels' heights follow their content. The content of a band is the number of cells
//! of an `OCC_X` x `OCC_Y` grid over the plot's x range and the band's y range that hold a
//! point: a flat level (the trivial solution x1 = 0 of figures 3 and 4) fills one row of
//! cells, a curve about one cell per column, a chaotic band a whole area. The plotting height
//! (the image's height less each panel's title, tick labels, axis label and legend) is shared
//! in proportion to the counts, each panel getting at least `MIN_HEIGHT` of it, so that a
//! thin band stays readable: the shares are s_i = max(`MIN_HEIGHT`, c_i K) with K chosen
//! so that they sum to 1 (panels raised to the minimum are fixed, the others share the rest
//! in proportion to their counts c_i).
//!
//! The follow diagram's cluster of
//! bifurcations near the flange (saddle-node, period doubling and grazing points within
//! a few tenths of a millimetre, above a branch that rises from 0) gets a zoomed panel the
//! same way, from the special points: the points within `CLUSTER` of the whole y extent of
//! their median, when there are at least three and they span less than a fifth of it.
//! Within that band the special points may crowd in x as well (at the Hopf point, 10 to
//! 10.7 m/s, some thirty saddle-node, period-doubling, pitchfork and grazing points): the
//! window of `CROWD_WIDTH` of the x extent holding the most of them gets an inset of its
//! own, zoomed in both axes, when it holds at least `CROWD`.

/// A gap between bands, as a fraction of the whole y extent.
const GAP: f64 = 0.25;
/// The least share of the values a band must hold.
const MIN_SHARE: f64 = 0.01;
/// The most panels.
const MAX_BANDS: usize = 3;
/// The number of bins of the sparse-gap rule.
const BINS: usize = 100;
/// The share of the values below which a bin is sparse.
const SPARSE: f64 = 0.005;
/// The largest share of the values a sparse gap may hold.
const STREAK: f64 = 0.1;
/// The width of the window of the x cluster, as a fraction of the x extent.
const CROWD_WIDTH: f64 = 0.05;
/// The fewest special points in that window for an inset.
const CROWD: usize = 8;
/// The half-width of the special-point cluster around its median, as a fraction of the y extent.
const CLUSTER: f64 = 0.1;

/// The columns of the content grid of a panel.
const OCC_X: usize = 200;
/// The rows of the content grid of a panel.
const OCC_Y: usize = 100;
/// The least share of the plotting height of a panel.
const MIN_HEIGHT: f64 = 0.2;

/// The content of the panel showing the x range `x` and the y range `y`: how many cells of
/// the `OCC_X` x `OCC_Y` grid over it hold one of the `points` (see the module notes).
pub(crate) fn content(
    points: impl IntoIterator<Item = (f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
) -> usize {
    let mut cells = vec![false; OCC_X * OCC_Y];
    let cell = |v: f64, r: (f64, f64), n: usize| ((v - r.0) / (r.1 - r.0) * n as f64) as usize;
    for (px, py) in points {
        if px >= x.0 && px <= x.1 && py >= y.0 && py <= y.1 {
            let (i, j) = (cell(px, x, OCC_X), cell(py, y, OCC_Y));
            cells[j.min(OCC_Y - 1) * OCC_X + i.min(OCC_X - 1)] = true;
        }
    }
    cells.iter().filter(|c| **c).count()
}

/// The shares of the plotting height of panels with the given contents: in proportion to
/// the contents, each at least `MIN_HEIGHT` (equal shares when no panel has content, or when
/// the minimum leaves nothing to share).
pub(crate) fn height_shares(contents: &[usize]) -> Vec<f64> {
    let n = contents.len();
    let total: usize = contents.iter().sum();
    if n == 0 || total == 0 || MIN_HEIGHT * n as f64 >= 1.0 {
        return vec![1.0 / n as f64; n];
    }
    let mut fixed = vec![false; n];
    loop {
        let free: f64 = 1.0 - MIN_HEIGHT * fixed.iter().filter(|f| **f).count() as f64;
        let rest: usize = (0..n).filter(|&i| !fixed[i]).map(|i| contents[i]).sum();
        let share = |i: usize| {
            if fixed[i] {
                MIN_HEIGHT
            } else {
                free * contents[i] as f64 / rest.max(1) as f64
            }
        };
        let low: Vec<usize> = (0..n)
            .filter(|&i| !fixed[i] && share(i) < MIN_HEIGHT)
            .collect();
        if low.is_empty() {
            return (0..n).map(share).collect();
        }
        for i in low {
            fixed[i] = true;
        }
    }
}

/// The bands `(lo, hi)` of the values, highest first; one band (the extent) when there are
/// no wide gaps, none when there are no finite values.
pub(crate) fn bands(values: impl IntoIterator<Item = f64>) -> Vec<(f64, f64)> {
    let mut v: Vec<f64> = values.into_iter().filter(|v| v.is_finite()).collect();
    if v.is_empty() {
        return Vec::new();
    }
    v.sort_by(f64::total_cmp);
    let span = v[v.len() - 1] - v[0];
    let mut pieces: Vec<(usize, usize)> = Vec::new();
    let mut start = 0;
    for i in 1..v.len() {
        if v[i] - v[i - 1] > GAP * span {
            pieces.push((start, i));
            start = i;
        }
    }
    pieces.push((start, v.len()));
    if pieces.len() == 1 && span > 0.0 {
        pieces = sparse_pieces(&v, span);
    }
    let least = (MIN_SHARE * v.len() as f64).ceil() as usize;
    let mut kept: Vec<(usize, usize)> = pieces.into_iter().filter(|p| p.1 - p.0 >= least).collect();
    kept.sort_by_key(|p| std::cmp::Reverse(p.1 - p.0));
    kept.truncate(MAX_BANDS);
    let mut out: Vec<(f64, f64)> = kept.iter().map(|p| (v[p.0], v[p.1 - 1])).collect();
    out.sort_by(|a, b| b.0.total_cmp(&a.0));
    out
}

/// The pieces (index ranges of the sorted values `v`, extent `span` > 0) between sparse gaps
/// holding few values (see the module notes); the whole when there is no such gap.
fn sparse_pieces(v: &[f64], span: f64) -> Vec<(usize, usize)> {
    let n = v.len();
    let bin = |y: f64| (((y - v[0]) / span * BINS as f64) as usize).min(BINS - 1);
    let mut count = [0usize; BINS];
    for &y in v {
        count[bin(y)] += 1;
    }
    let dense: Vec<usize> = (0..BINS)
        .filter(|&b| count[b] as f64 >= SPARSE * n as f64)
        .collect();
    // Cuts between consecutive dense bins whose sparse run is a gap: the first value of
    // the upper dense bin starts a new piece; the values in the run belong to no piece.
    let mut pieces = Vec::new();
    let mut start = 0;
    for w in dense.windows(2) {
        let between: usize = count[w[0] + 1..w[1]].iter().sum();
        let wide = (w[1] - w[0] - 1) as f64 > GAP * BINS as f64;
        if wide && (between as f64) < STREAK * n as f64 {
            let end = v.partition_point(|&y| bin(y) <= w[0]);
            pieces.push((start, end));
            start = v.partition_point(|&y| bin(y) < w[1]);
        }
    }
    pieces.push((start, n));
    pieces
}

/// The y band of the cluster of special points worth a zoomed panel, if any: see the
/// module notes; `full` is the y range of the whole diagram.
pub(crate) fn cluster(ys: &[f64], full: (f64, f64)) -> Option<(f64, f64)> {
    let mut v: Vec<f64> = ys.iter().copied().filter(|y| y.is_finite()).collect();
    if v.len() < 3 {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let span = full.1 - full.0;
    let median = v[v.len() / 2];
    let near: Vec<f64> = v
        .into_iter()
        .filter(|y| (y - median).abs() <= CLUSTER * span)
        .collect();
    let (lo, hi) = (near[0], near[near.len() - 1]);
    (near.len() >= 3 && hi - lo < 0.2 * span).then(|| {
        let pad = (0.5 * (hi - lo)).max(0.01 * span);
        (lo - pad, hi + pad)
    })
}

/// The inset (x range, y range) of the crowd of special points `pts` in x, if any: see the
/// module notes; `full_x` is the x range of the diagram, `band` the y range the points
/// are taken from (points outside it are ignored).
pub(crate) fn crowd(
    pts: &[(f64, f64)],
    full_x: (f64, f64),
    band: (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let mut v: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1 >= band.0 && p.1 <= band.1)
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let width = CROWD_WIDTH * (full_x.1 - full_x.0);
    let (mut best, mut j) = ((0, 0), 0);
    for i in 0..v.len() {
        while j < v.len() && v[j].0 - v[i].0 <= width {
            j += 1;
        }
        if j - i > best.1 - best.0 {
            best = (i, j);
        }
    }
    let inside = &v[best.0..best.1];
    if inside.len() < CROWD {
        return None;
    }
    let (x0, x1) = (inside[0].0, inside[inside.len() - 1].0);
    let (y0, y1) = inside
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
            (a.0.min(p.1), a.1.max(p.1))
        });
    let px = (0.1 * (x1 - x0)).max(0.005 * (full_x.1 - full_x.0));
    let py = (0.3 * (y1 - y0)).max(0.02 * (band.1 - band.0));
    Some(((x0 - px, x1 + px), (y0 - py, y1 + py)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_far_bands_are_found_and_outliers_ignored() {
        let mut v: Vec<f64> = (0..1000)
            .map(|i| 8.6e-3 + 8e-4 * (i % 50) as f64 / 49.0)
            .collect();
        v.extend((0..500).map(|i| -8.4e-3 + 1e-5 * (i % 7) as f64));
        v.push(0.0);
        let b = bands(v);
        assert_eq!(b.len(), 2, "{b:?}");
        assert!((b[0].0 - 8.6e-3).abs() < 1e-12 && (b[0].1 - 9.4e-3).abs() < 1e-12);
        assert!((b[1].0 + 8.4e-3).abs() < 1e-12 && (b[1].1 + 8.34e-3).abs() < 1e-9);
        let one = bands((0..100).map(|i| i as f64));
        assert_eq!(one, vec![(0.0, 99.0)]);
    }

    #[test]
    fn a_sparse_transient_streak_does_not_join_two_bands() {
        // Figure 4: 300 maxima at 0, 2000 near 9 mm, and a streak of 100 transient maxima
        // between them (4 % of the values, under 0.5 % in any bin).
        let mut v: Vec<f64> = (0..300).map(|i| 1e-6 * (i % 10) as f64).collect();
        v.extend((0..2000).map(|i| 8.8e-3 + 4e-4 * (i % 100) as f64 / 99.0));
        v.extend((0..100).map(|i| 0.5e-3 + 8e-3 * i as f64 / 99.0));
        let b = bands(v.iter().copied());
        assert_eq!(b.len(), 2, "{b:?}");
        assert!((b[0].0 - 8.8e-3).abs() < 1e-12 && (b[0].1 - 9.2e-3).abs() < 1e-12);
        assert!(b[1].0 == 0.0 && (b[1].1 - 9e-6).abs() < 1e-12, "{b:?}");
        // A branch rising through the range (a speed's 10 returns at each of 40 amplitudes,
        // each under 0.5 % of the values but 15 % of them between the bands) is not cut.
        v.truncate(2300);
        for k in 0..40 {
            v.extend(std::iter::repeat_n(0.5e-3 + 2e-4 * k as f64, 10));
        }
        assert_eq!(bands(v).len(), 1);
    }

    #[test]
    fn a_flat_level_gets_less_height_than_a_band_with_spread() {
        let x = (0.0, 1.0);
        // A level at 0 over the whole x range, one cell row; a band filling its range.
        let level: Vec<(f64, f64)> = (0..1000).map(|i| (i as f64 / 999.0, 0.0)).collect();
        let band: Vec<(f64, f64)> = (0..20_000)
            .map(|i| ((i % 997) as f64 / 996.0, (i % 101) as f64 / 100.0))
            .collect();
        let (c_level, c_band) = (content(level, x, (-1.0, 1.0)), content(band, x, (0.0, 1.0)));
        assert_eq!(c_level, OCC_X);
        assert!(c_band > 50 * OCC_X, "{c_band}");
        let s = height_shares(&[c_band, c_level]);
        assert!(
            (s[1] - MIN_HEIGHT).abs() < 1e-12 && (s[0] - 0.8).abs() < 1e-12,
            "{s:?}"
        );
        // In proportion above the minimum; equal without content.
        let s = height_shares(&[300, 100, 100]);
        assert!(
            (s[0] - 0.6).abs() < 1e-12 && (s[1] - 0.2).abs() < 1e-12,
            "{s:?}"
        );
        let s = height_shares(&[1000, 10, 500]);
        assert!((s[1] - 0.2).abs() < 1e-12, "{s:?}");
        assert!((s[0] - 0.8 * 1000.0 / 1500.0).abs() < 1e-12, "{s:?}");
        assert_eq!(height_shares(&[0, 0]), vec![0.5, 0.5]);
    }

    #[test]
    fn the_bifurcation_cluster_near_the_flange_is_found() {
        let ys = [0.0, 9.05e-3, 9.08e-3, 9.1e-3, 9.12e-3, 9.15e-3];
        let (lo, hi) = cluster(&ys, (-3e-4, 9.5e-3)).unwrap();
        assert!(
            lo < 9.05e-3 && lo > 8.9e-3 && hi > 9.15e-3 && hi < 9.3e-3,
            "{lo} {hi}"
        );
        assert_eq!(cluster(&[0.0, 5e-3, 9e-3], (0.0, 9e-3)), None);
    }

    #[test]
    fn the_crowd_of_special_points_in_x_gets_an_inset() {
        // Ten points between 10.0 and 10.7 m/s near 9.1 mm, three spread to 50 m/s, and the
        // Hopf point at 0 (outside the band, ignored).
        let mut pts: Vec<(f64, f64)> = (0..10)
            .map(|i| (10.0 + 0.07 * i as f64, 9.0e-3 + 2e-5 * i as f64))
            .collect();
        pts.extend([(20.0, 9.8e-3), (35.0, 1.0e-2), (50.0, 1.03e-2), (10.0, 0.0)]);
        let band = (8.5e-3, 1.1e-2);
        let ((x0, x1), (y0, y1)) = crowd(&pts, (10.0, 50.0), band).unwrap();
        assert!(
            x0 < 10.0 && x0 > 9.7 && x1 > 10.63 && x1 < 11.0,
            "{x0} {x1}"
        );
        assert!(
            y0 < 9.0e-3 && y0 > 8.9e-3 && y1 > 9.18e-3 && y1 < 9.3e-3,
            "{y0} {y1}"
        );
        assert_eq!(crowd(&pts[7..], (10.0, 50.0), band), None);
    }
}
