//! Slopes of the return map on one interval (the parent module's docs): a least-squares line
//! `x_{n+1} = p + s x_n` with the standard error `sqrt(RSS / (n - 2) / S_xx)` of `s`, local
//! slopes from lines over bins of equal width, the curve thickness (median RMS residual of a
//! cubic fit per bin) and the turning points where `f'` changes sign next to an end (the
//! `u^(3/2)` grazing term of di Bernardo et al. 2008, ch. 7).

use nalgebra::{Matrix4, Vector4};

use super::{FlowSymbolicOptions, SlopeBin, SlopeFit, TurningPoint};

/// Least-squares line through `pts`: (slope, stderr, residual rms).
fn line_fit(pts: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for p in pts {
        let (dx, dy) = (p.0 - mx, p.1 - my);
        sxx += dx * dx;
        sxy += dx * dy;
    }
    if sxx <= 0.0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let s = sxy / sxx;
    let rss: f64 = pts
        .iter()
        .map(|p| {
            let r = p.1 - my - s * (p.0 - mx);
            r * r
        })
        .sum();
    let stderr = if pts.len() > 2 {
        (rss / (n - 2.0) / sxx).sqrt()
    } else {
        f64::NAN
    };
    (s, stderr, (rss / n).sqrt())
}

/// RMS residual of a least-squares cubic through `pts` (at least 8 points), or NaN.
fn cubic_residual(pts: &[(f64, f64)]) -> f64 {
    if pts.len() < 8 {
        return f64::NAN;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let h = pts.iter().map(|p| (p.0 - mx).abs()).fold(0.0f64, f64::max);
    if h <= 0.0 {
        return f64::NAN;
    }
    let mut ata = Matrix4::<f64>::zeros();
    let mut aty = Vector4::<f64>::zeros();
    for p in pts {
        let u = (p.0 - mx) / h;
        let row = Vector4::new(1.0, u, u * u, u * u * u);
        ata += row * row.transpose();
        aty += row * (p.1 - my);
    }
    let Some(c) = ata.lu().solve(&aty) else {
        return f64::NAN;
    };
    let rss: f64 = pts
        .iter()
        .map(|p| {
            let u = (p.0 - mx) / h;
            let r = p.1 - my - (c[0] + u * (c[1] + u * (c[2] + u * c[3])));
            r * r
        })
        .sum();
    (rss / (n - 4.0)).sqrt()
}

pub(super) fn fit_interval(
    i: usize,
    pts: &[(f64, f64)],
    opts: &FlowSymbolicOptions,
    sign: i8,
) -> SlopeFit {
    let (slope, slope_stderr, residual_rms) = line_fit(pts);
    let (lo, hi) = (pts[0].0, pts[pts.len() - 1].0);
    let nb = (pts.len() / opts.points_per_bin).clamp(1, opts.max_bins);
    let width = (hi - lo) / nb as f64;
    let mut bins = Vec::with_capacity(nb);
    let mut thick = Vec::with_capacity(nb);
    let mut start = 0;
    for k in 0..nb {
        let edge = if k + 1 == nb {
            f64::INFINITY
        } else {
            lo + (k + 1) as f64 * width
        };
        let end = start + pts[start..].partition_point(|p| p.0 < edge);
        let b = &pts[start..end];
        if b.len() >= opts.min_bin_points {
            let (s, _, _) = line_fit(b);
            if s.is_finite() {
                bins.push(SlopeBin {
                    x: b.iter().map(|p| p.0).sum::<f64>() / b.len() as f64,
                    y: b.iter().map(|p| p.1).sum::<f64>() / b.len() as f64,
                    slope: s,
                    points: b.len(),
                });
            }
            let r = cubic_residual(b);
            if r.is_finite() {
                thick.push(r);
            }
        }
        start = end;
    }
    let local_min = bins
        .iter()
        .map(|b| (b.slope, b.x))
        .fold(
            (f64::INFINITY, f64::NAN),
            |m, q| if q.0 < m.0 { q } else { m },
        );
    let local_max =
        bins.iter()
            .map(|b| (b.slope, b.x))
            .fold(
                (f64::NEG_INFINITY, f64::NAN),
                |m, q| {
                    if q.0 > m.0 { q } else { m }
                },
            );
    let s = f64::from(sign);
    let local_sign_ok = !bins.is_empty() && bins.iter().all(|b| s * b.slope > 0.0);
    thick.sort_by(f64::total_cmp);
    let thickness = if thick.is_empty() {
        f64::NAN
    } else {
        thick[thick.len() / 2]
    };
    let turning_points = turning_points(pts, sign, thickness, opts.turning_threshold);
    SlopeFit {
        interval: i as u8 + 1,
        expected_sign: sign,
        slope,
        slope_stderr,
        residual_rms,
        sign_ok: s * slope > 0.0,
        bins,
        bin_width: width,
        local_min,
        local_max,
        local_sign_ok,
        thickness,
        turning_points,
    }
}

/// Image extremes that are not at the end where the expected sign puts them (module docs).
pub(super) fn turning_points(
    pts: &[(f64, f64)],
    sign: i8,
    thickness: f64,
    factor: f64,
) -> Vec<TurningPoint> {
    let (first, last) = (pts[0], pts[pts.len() - 1]);
    let scale = pts.iter().map(|p| p.1.abs()).fold(0.0f64, f64::max);
    let floor = 16.0 * f64::EPSILON * scale;
    let thr = if thickness.is_finite() {
        (factor * thickness).max(floor)
    } else {
        floor
    };
    let (imax, pmax) =
        pts.iter().enumerate().fold(
            (0, first),
            |m, (k, p)| if p.1 > m.1.1 { (k, *p) } else { m },
        );
    let (imin, pmin) =
        pts.iter().enumerate().fold(
            (0, first),
            |m, (k, p)| if p.1 < m.1.1 { (k, *p) } else { m },
        );
    let mut out = Vec::new();
    // Increasing: the image is lowest at the left end and highest at the right end.
    let (left, right) = if sign > 0 {
        (
            (imin, pmin, first.1 - pmin.1),
            (imax, pmax, pmax.1 - last.1),
        )
    } else {
        (
            (imax, pmax, pmax.1 - first.1),
            (imin, pmin, last.1 - pmin.1),
        )
    };
    if left.0 != 0 && left.2 > thr {
        out.push(TurningPoint {
            x: left.1.0,
            left_end: true,
            distance: left.1.0 - first.0,
            overshoot: left.2,
        });
    }
    if right.0 != pts.len() - 1 && right.2 > thr {
        out.push(TurningPoint {
            x: right.1.0,
            left_end: false,
            distance: last.0 - right.1.0,
            overshoot: right.2,
        });
    }
    out
}
