//! Automatic axis ranges that zoom to where the data is dense.
//!
//! A brute-force amplitude diagram holds a few outlying maxima (the last transient returns
//! of a run that jumped between attractors) far from the band where nearly all maxima lie;
//! an extent-based range then squeezes the band into a sliver. The robust range is the
//! band between the empirical quantiles q(0.002) and q(0.998) (the order statistics of
//! ranks floor(0.002 (n - 1)) and ceil(0.998 (n - 1))), used only when it is less than half
//! of the full extent, that is when the outliers would waste more than half the height;
//! a reference line (the flange clearance delta) within a quarter of the band's width of
//! the band (or of the extent, when that is used) is kept in view, a farther one is not, and
//! the result is padded by 4 %. With fewer than 200 values the extent is the band (a
//! quantile of a few points is no statistic).

use super::draw::axis_range;

/// The lower and upper tail fractions left out of the robust band.
const TAIL: f64 = 0.002;

/// The fewest values for which the robust band is used.
const MIN_VALUES: usize = 200;

/// The range to show for `values` with reference positions `refs` (given: used as is), the
/// flag whether any finite value was seen, and how many finite values lie outside.
pub(crate) fn robust_range(
    given: Option<(f64, f64)>,
    values: impl IntoIterator<Item = f64>,
    refs: &[f64],
) -> ((f64, f64), bool, usize) {
    let mut v: Vec<f64> = values.into_iter().filter(|v| v.is_finite()).collect();
    let count_outside =
        |r: (f64, f64), v: &[f64]| v.iter().filter(|&&x| x < r.0 || x > r.1).count();
    if given.is_some() || v.is_empty() {
        let (r, seen) = axis_range(given, v.iter().copied().chain(refs.iter().copied()));
        return (r, seen, count_outside(r, &v));
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let (lo, hi) = (v[0], v[n - 1]);
    let (lo_q, hi_q) = if n < MIN_VALUES {
        (lo, hi)
    } else {
        (
            v[(TAIL * (n - 1) as f64).floor() as usize],
            v[(((1.0 - TAIL) * (n - 1) as f64).ceil() as usize).min(n - 1)],
        )
    };
    let (lo_b, hi_b) = if hi_q - lo_q >= 0.5 * (hi - lo) {
        (lo, hi)
    } else {
        (lo_q, hi_q)
    };
    let reach = 0.25 * (hi_b - lo_b);
    let near = refs
        .iter()
        .copied()
        .filter(|&r| r.is_finite() && r >= lo_b - reach && r <= hi_b + reach);
    let (r, seen) = axis_range(None, [lo_b, hi_b].into_iter().chain(near));
    (r, seen, count_outside(r, &v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outliers_do_not_squeeze_the_dense_band() {
        // 10 000 values in [8.0, 9.0] mm and 5 outliers down to 0.
        let mut v: Vec<f64> = (0..10_000)
            .map(|i| 8.0e-3 + 1e-3 * i as f64 / 9999.0)
            .collect();
        v.extend([0.0, 1e-3, 2e-3, 3e-3, 4e-3]);
        let (r, seen, out) = robust_range(None, v.iter().copied(), &[9.1e-3, -9.1e-3]);
        assert!(seen);
        // The band and the flange line at 9.1 mm (near), padded; not the line at -9.1 mm.
        assert!(r.0 > 7.8e-3 && r.0 < 8.0e-3, "{r:?}");
        assert!(r.1 > 9.1e-3 && r.1 < 9.2e-3, "{r:?}");
        assert_eq!(out, 5);
    }

    #[test]
    fn spread_data_and_given_ranges_keep_the_extent() {
        let v: Vec<f64> = (0..1000).map(|i| i as f64).collect();
        let (r, _, out) = robust_range(None, v.iter().copied(), &[]);
        assert!(
            (r.0 + 39.96).abs() < 1e-9 && (r.1 - 1038.96).abs() < 1e-9,
            "{r:?}"
        );
        assert_eq!(out, 0);
        let (r, seen, out) = robust_range(Some((2000.0, 3000.0)), v.iter().copied(), &[]);
        assert_eq!(r, (2000.0, 3000.0));
        assert!(seen);
        assert_eq!(out, 1000);
    }
}
