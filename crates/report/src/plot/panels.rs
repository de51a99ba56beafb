//! Stacked panels sharing the x axis, for data whose y values fall into bands far apart.
//!
//! An amplitude diagram of an asymmetric oscillation holds its positive maxima near +delta
//! and its negative maxima near -delta (figure 8 of the paper: "the disjoint parts of the
//! diagram represent different maxima of one and the same oscillation"); one y axis for
//! both squeezes each band into a sliver. The y values are sorted and cut at every gap
//! wider than `GAP` of their whole extent; the pieces holding at least `MIN_SHARE` of the
//! values become bands (at most `MAX_BANDS`, the fullest kept), drawn as panels stacked top
//! (highest band) to bottom, each with its own y range. The follow diagram's cluster of
//! bifurcations near the flange (saddle-node, period doubling and grazing points within
//! a few tenths of a millimetre, above a branch that rises from 0) gets a zoomed panel the
//! same way, from the special points: the points within `CLUSTER` of the whole y extent of
//! their median, when there are at least three and they span less than a fifth of it.

/// A gap between bands, as a fraction of the whole y extent.
const GAP: f64 = 0.25;
/// The least share of the values a band must hold.
const MIN_SHARE: f64 = 0.01;
/// The most panels.
const MAX_BANDS: usize = 3;
/// The half-width of the special-point cluster around its median, as a fraction of the y extent.
const CLUSTER: f64 = 0.1;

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
    let least = (MIN_SHARE * v.len() as f64).ceil() as usize;
    let mut kept: Vec<(usize, usize)> = pieces.into_iter().filter(|p| p.1 - p.0 >= least).collect();
    kept.sort_by_key(|p| std::cmp::Reverse(p.1 - p.0));
    kept.truncate(MAX_BANDS);
    let mut out: Vec<(f64, f64)> = kept.iter().map(|p| (v[p.0], v[p.1 - 1])).collect();
    out.sort_by(|a, b| b.0.total_cmp(&a.0));
    out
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
    fn the_bifurcation_cluster_near_the_flange_is_found() {
        let ys = [0.0, 9.05e-3, 9.08e-3, 9.1e-3, 9.12e-3, 9.15e-3];
        let (lo, hi) = cluster(&ys, (-3e-4, 9.5e-3)).unwrap();
        assert!(
            lo < 9.05e-3 && lo > 8.9e-3 && hi > 9.15e-3 && hi < 9.3e-3,
            "{lo} {hi}"
        );
        assert_eq!(cluster(&[0.0, 5e-3, 9e-3], (0.0, 9e-3)), None);
    }
}
