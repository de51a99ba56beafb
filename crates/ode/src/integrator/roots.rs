//! The scalar toolkit of the crossing location: functions `g(theta)` of the position
//! `theta` in a step (`theta = 0` at its start, `1` at its end), evaluated on the step's cubic
//! Hermite interpolant or the method's dense output.
//!
//! - Screening ([`may_cross`]): samples at `theta_end k / SAMPLES`, `k = 0..SAMPLES`; a step
//!   may cross zero when the samples take both signs, or when they have one sign and an
//!   extremum (a sign change of the differences, one-sided slopes over `1e-7 theta_end` at the
//!   ends) lies within twice the samples' spread of zero ([`extremum_near_zero`]).
//! - Affine functions (a switching surface or event affine in `(t, x)`): along the cubic
//!   Hermite interpolant `h00 x0 + h10 h f0 + h01 x1 + h11 h f1` their values form the cubic
//!   Hermite polynomial of four of their values ([`affine_cubic`]); its Bernstein
//!   coefficients bound it (convex hull property) and decide most steps without sampling
//!   ([`clear_of_zero`], [`monotone_one_sign`]).
//! - Search ([`search`]): the samples, the extrema between them refined by golden-section
//!   search ([`golden_extremum`], with an early stop once a curvature bound settles the sign
//!   of the extremum), and every sign change between consecutive nodes bracketed by
//!   [`brent_root`], an Illinois-type secant method (Dowell & Jarratt 1971) to `1e-13` in
//!   `theta`.

use super::SAMPLES;

/// The smallest and largest of `v`.
#[inline]
pub(super) fn min_max(v: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &vk in v {
        if vk < lo {
            lo = vk;
        }
        if vk > hi {
            hi = vk;
        }
    }
    (lo, hi)
}

/// The screen's test for samples `v` of one sign at `theta_end k / SAMPLES`: an extremum
/// inside, or next to an end (one-sided slopes over `eps` there), within the step's variation
/// of zero.
pub(super) fn extremum_near_zero(
    v: &[f64; SAMPLES + 1],
    start_slope: f64,
    end_slope: f64,
    eps: f64,
    theta_end: f64,
) -> bool {
    let (lo, hi) = min_max(v);
    let mut prev = start_slope;
    let mut turns = false;
    for d in v
        .windows(2)
        .map(|w| w[1] - w[0])
        .chain(std::iter::once(end_slope))
    {
        turns |= d * prev < 0.0;
        prev = d;
    }
    let spread = (hi - lo).max(start_slope.abs().max(end_slope.abs()) / eps * theta_end);
    let nearest = lo.abs().min(hi.abs());
    turns && nearest <= 2.0 * spread
}

/// Search `g(theta)` on `[0, theta_end]` for zeros crossed in direction `dir`, including pairs
/// of zeros around an interior extremum. Calls `record(theta_root, theta_far, rising)`.
pub(super) fn search<T, G: Fn(&mut T, f64) -> f64, R: FnMut(f64, f64, bool)>(
    it: &mut T,
    g: &G,
    theta_end: f64,
    dir: crate::Direction,
    record: &mut R,
) {
    let mut th = [0.0; SAMPLES + 1];
    let mut v = [0.0; SAMPLES + 1];
    for k in 0..=SAMPLES {
        th[k] = theta_end * k as f64 / SAMPLES as f64;
        v[k] = g(it, th[k]);
    }
    // Slope signs: one-sided differences at both ends, then between samples. Where two
    // consecutive slopes disagree, an extremum lies between: refine it and add it as a node.
    let eps = 1e-7 * theta_end;
    let mut d = [0.0; SAMPLES + 2];
    d[0] = g(it, eps) - v[0];
    for k in 1..=SAMPLES {
        d[k] = v[k] - v[k - 1];
    }
    d[SAMPLES + 1] = v[SAMPLES] - g(it, theta_end - eps);
    let mut nodes = [(0.0f64, 0.0f64); 2 * SAMPLES + 4];
    let mut n = 0;
    for k in 0..=SAMPLES {
        nodes[n] = (th[k], v[k]);
        n += 1;
    }
    for k in 0..=SAMPLES {
        if d[k] * d[k + 1] < 0.0 {
            let (ia, ib) = (k.saturating_sub(1), (k + 1).min(SAMPLES));
            // A maximum above the positive values around it (or a minimum below negative
            // ones) cannot reach zero: nothing to refine.
            let maximum = d[k] > 0.0;
            let (lo, hi) = min_max(&v[ia..=ib]);
            if (maximum && lo > 0.0) || (!maximum && hi < 0.0) {
                continue;
            }
            let a = th[ia];
            let b = th[ib];
            // Around values of one sign the refinement may stop once the extremum provably
            // keeps that sign; otherwise (a zero is bracketed already) it runs to the end.
            let one_sign = if maximum { hi < 0.0 } else { lo > 0.0 };
            let (te, ve) = golden_extremum(it, g, a, b, maximum, one_sign);
            if te > a && te < b && nodes[..n].iter().all(|&(t, _)| t != te) {
                nodes[n] = (te, ve);
                n += 1;
            }
        }
    }
    // The samples are in order already (`theta_end k / SAMPLES` grows with `k`): only refined
    // extrema have to be sorted in.
    if n > SAMPLES + 1 {
        nodes[..n].sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    for w in nodes[..n].windows(2) {
        let ((ta, ga), (tb, gb)) = (w[0], w[1]);
        if ga == 0.0 && ta == 0.0 {
            continue;
        }
        if dir.matches(ga, gb) {
            let (root, far) = brent_root(it, g, ta, tb, ga, gb);
            record(root, far, gb > ga);
        }
    }
}

/// Golden-section search for an extremum of `g` on `[a, b]`, to `1e-12` in `theta`: the
/// extremum and its value.
///
/// With `stop_when_clear`, the search stops early, at its best point so far, once the extremum
/// keeps the sign of that point by a wide margin. With `f = -g` at a maximum (`g` at a
/// minimum), the best value `f_b` found in the bracket `[a, b]` lies above the minimum `f*` by
/// `f_b - f* = f''(xi) (t_b - t*)^2 / 2 <= (|f''| / 2) (b - a)^2` (Taylor at the stationary
/// point `t*`). `|f''| / 2` is estimated by the second divided difference `q` of the last
/// three evaluations (equal to `f''/2` somewhere among them); the search stops when
/// `f_b > 100 q (b - a)^2`, i.e. when `|f''|` would have to exceed a hundred times its
/// estimate anywhere in the bracket for the extremum to reach zero. (`g` is the dense output
/// along one step, a polynomial of degree 7 for DOP853, whose curvature does not change by
/// such factors within a bracket around an extremum.) Once a value of the other sign is found
/// the test cannot pass, and the search runs to the end as without `stop_when_clear`: the
/// roots bracketed from such an extremum do not move.
pub(super) fn golden_extremum<T, G: Fn(&mut T, f64) -> f64>(
    it: &mut T,
    g: &G,
    mut a: f64,
    mut b: f64,
    maximum: bool,
    stop_when_clear: bool,
) -> (f64, f64) {
    let sign = if maximum { -1.0 } else { 1.0 };
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let mut gc = sign * g(it, c);
    let mut gd = sign * g(it, d);
    // The last three evaluations, oldest first (the first is a copy until there are three).
    let mut last = [(c, gc), (c, gc), (d, gd)];
    for _ in 0..60 {
        if (b - a).abs() <= 1e-12 {
            break;
        }
        if stop_when_clear {
            let (tb, fb) = if gc < gd { (c, gc) } else { (d, gd) };
            if last[0].0 != last[1].0 && fb > 100.0 * curvature(&last) * (b - a).powi(2) {
                return (tb, sign * fb);
            }
        }
        let (t, f) = if gc < gd {
            b = d;
            d = c;
            gd = gc;
            c = b - r * (b - a);
            gc = sign * g(it, c);
            (c, gc)
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + r * (b - a);
            gd = sign * g(it, d);
            (d, gd)
        };
        last = [last[1], last[2], (t, f)];
    }
    let t = 0.5 * (a + b);
    (t, g(it, t))
}

/// The absolute second divided difference of three points `(t, f)` with distinct `t`.
pub(super) fn curvature(p: &[(f64, f64); 3]) -> f64 {
    let [(t0, f0), (t1, f1), (t2, f2)] = *p;
    (((f2 - f1) / (t2 - t1) - (f1 - f0) / (t1 - t0)) / (t2 - t0)).abs()
}

/// Brent's root bracketing on `[a, b]` with `g(a) g(b) <= 0`; returns the root estimate and the
/// end of the final bracket on the side of `b` (past the crossing in time).
pub(super) fn brent_root<T, G: Fn(&mut T, f64) -> f64>(
    it: &mut T,
    g: &G,
    a0: f64,
    b0: f64,
    ga0: f64,
    gb0: f64,
) -> (f64, f64) {
    if gb0 == 0.0 {
        return (b0, b0);
    }
    // Keep the bracket [lo, hi] with sign(g(lo)) = sign(ga0), sign(g(hi)) = sign(gb0).
    let (mut lo, mut hi, mut glo, mut ghi) = (a0, b0, ga0, gb0);
    let tol = 1e-13 * (1.0 + b0.abs());
    // Which end the last step replaced (`true`: `hi`).
    let mut last: Option<bool> = None;
    for _ in 0..200 {
        if hi - lo <= tol {
            break;
        }
        // Illinois-style secant step (the value kept at the end retained twice in a row is
        // halved, which forces the other end to move and the bracket to shrink on both sides;
        // Dowell & Jarratt 1971, order 1.44), by bisection only where the secant point falls
        // outside the bracket through rounding.
        let mut m = hi - ghi * (hi - lo) / (ghi - glo);
        if !(m > lo && m < hi) {
            m = 0.5 * (lo + hi);
        }
        let gm = g(it, m);
        if gm == 0.0 {
            return (m, m);
        }
        if (gm < 0.0) == (glo < 0.0) {
            lo = m;
            glo = gm;
            if last == Some(false) {
                ghi *= 0.5;
            }
            last = Some(false);
        } else {
            hi = m;
            ghi = gm;
            if last == Some(true) {
                glo *= 0.5;
            }
            last = Some(true);
        }
    }
    let root = if (glo.abs() + ghi.abs()) > 0.0 {
        lo + (hi - lo) * glo.abs() / (glo.abs() + ghi.abs())
    } else {
        0.5 * (lo + hi)
    };
    (root.clamp(lo, hi), hi)
}

/// The cubic Hermite polynomial with values `c[0]`, `c[2]` at `theta = 0, 1` and slopes (in
/// `theta`) `c[1]`, `c[3]` there.
#[inline]
pub(super) fn hermite_scalar(theta: f64, c: &[f64; 4]) -> f64 {
    let t = theta;
    let h00 = (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t);
    let h10 = t * (1.0 - t) * (1.0 - t);
    let h01 = t * t * (3.0 - 2.0 * t);
    let h11 = t * t * (t - 1.0);
    h00 * c[0] + h10 * c[1] + h01 * c[2] + h11 * c[3]
}

/// Cheap screen of a function `g(theta)` on `[0, theta_end]` (its values along the step's
/// cubic Hermite interpolant): could it have a zero in the step? Samples at `theta_end k /
/// SAMPLES` of both signs, or of one sign with an extremum near zero ([`extremum_near_zero`]).
pub(super) fn may_cross<G: Fn(f64) -> f64>(g: G, theta_end: f64) -> bool {
    let mut v = [0.0; SAMPLES + 1];
    for (k, vk) in v.iter_mut().enumerate() {
        *vk = g(theta_end * k as f64 / SAMPLES as f64);
    }
    let (lo, hi) = min_max(&v);
    if lo <= 0.0 && hi >= 0.0 {
        return true;
    }
    let eps = 1e-7 * theta_end;
    let start_slope = g(eps) - v[0];
    let end_slope = v[SAMPLES] - g(theta_end - eps);
    extremum_near_zero(&v, start_slope, end_slope, eps, theta_end)
}

/// [`may_cross`] for an affine function (a switching surface or an event), whose values along
/// the step's Hermite interpolant form the cubic `c` (as in [`hermite_scalar`]).
pub(super) fn cubic_may_cross(c: &[f64; 4], theta_end: f64) -> bool {
    may_cross(|th| hermite_scalar(th, c), theta_end)
}

/// [`cubic_may_cross`], skipped where [`clear_of_zero`] or [`monotone_one_sign`] already tells
/// that it rejects.
#[inline]
pub(super) fn affine_may_cross(c: &[f64; 4], theta_end: f64) -> bool {
    !clear_of_zero(c, theta_end)
        && !monotone_one_sign(c, theta_end)
        && cubic_may_cross(c, theta_end)
}

/// The cubic (as in [`hermite_scalar`]) that a function `s(theta, x)`, affine in both, makes
/// along the step's cubic Hermite interpolant: `s(theta, hermite(theta)) = h00 s0 + h10 d0 +
/// h01 s1 + h11 d1` exactly, with the slopes `d0 = s(1, x0 + h f0) - s0` and
/// `d1 = s(2, x1 + h f1) - s1` (`tangents` from [`Hermite::tangent_points`]).
#[inline]
pub(super) fn affine_cubic<const N: usize, G: Fn(f64, &[f64; N]) -> f64>(
    s: G,
    x0: &[f64; N],
    x1: &[f64; N],
    tangents: &([f64; N], [f64; N]),
) -> [f64; 4] {
    let s0 = s(0.0, x0);
    let s1 = s(1.0, x1);
    [s0, s(1.0, &tangents.0) - s0, s1, s(2.0, &tangents.1) - s1]
}

/// The Bernstein coefficients on `[0, 1]` of the cubic Hermite polynomial `c` (as in
/// [`hermite_scalar`]): `(c0, c0 + c1/3, c2 - c3/3, c2)`, with 1/3 as a product.
#[inline]
pub(super) fn bernstein(c: &[f64; 4]) -> [f64; 4] {
    let third = 1.0 / 3.0;
    [c[0], c[0] + c[1] * third, c[2] - c[3] * third, c[2]]
}

/// Whether [`cubic_may_cross`] would certainly reject the cubic Hermite polynomial `c` (as in
/// [`hermite_scalar`]) on `[0, theta_end]`, decided from its Bernstein coefficients on
/// `[0, 1]` without sampling it (most steps lie well clear of every kink). `false` (undecided)
/// for `theta_end > 1 + 1e-3`.
///
/// The Bernstein coefficients of `c` on `[0, 1]` are `b = (c0, c0 + c1/3, c2 - c3/3, c2)`; with
/// `M = max |b_(k+1) - b_k|`, the convex hull property bounds `c` on `[0, 1]` by `min b` and
/// `max b`, and `|c'|` by `3 M` (and `|c''|` by `12 M`). On `[0, theta_end]` with
/// `theta_end <= 1 + 1e-3`, `c` therefore stays within `0.004 M` of `[min b, max b]`, and
/// `theta_end |c'|` is at most `3.02 M`. If all `b` have one sign and `min |b| > 7 M`, every
/// sample of the screen has that sign, their spread and the screen's one-sided end slopes
/// (scaled to the step) are at most `3.02 M`, and the nearest value is more than `6.99 M`,
/// over twice that: [`extremum_near_zero`] rejects the step. A margin of `1e-6` of the
/// coefficients' size covers the roundings of both computations.
pub(super) fn clear_of_zero(c: &[f64; 4], theta_end: f64) -> bool {
    if theta_end > 1.0 + 1e-3 {
        return false;
    }
    // 1/3 as a product in `bernstein`: the margin below covers its rounding.
    let b = bernstein(c);
    let (lo, hi) = min_max(&b);
    let nearest = if lo > 0.0 {
        lo
    } else if hi < 0.0 {
        -hi
    } else {
        return false;
    };
    let step = (b[1] - b[0])
        .abs()
        .max((b[2] - b[1]).abs())
        .max((b[3] - b[2]).abs());
    let size = lo.abs().max(hi.abs()) + c[1].abs() + c[3].abs();
    nearest > 7.0 * step + 1e-6 * size
}

/// Whether [`cubic_may_cross`] would certainly reject the cubic Hermite polynomial `c` (as in
/// [`hermite_scalar`]) on `[0, theta_end]` because `c` is strictly monotone there, with the same
/// strict sign at both ends, by margins that the roundings of the screen's samples cannot undo
/// (the steps that approach or leave a kink without reaching it). `false` (undecided) for
/// `theta_end > 1 + 1e-3`.
///
/// With the Bernstein coefficients `b` of [`clear_of_zero`], `c' = 3 sum_k (b_(k+1) - b_k)
/// B_(k,2)`, so if the three differences have one strict sign, `|c'| >= 3 min |b_(k+1) - b_k|`
/// on `[0, 1]`; beyond 1, `|c''| <= 12.1 M` (`M` as in [`clear_of_zero`]) takes at most
/// `12.1 M (theta_end - 1)` off that bound. Call the result `s`, and `S = sum |c_i|`. Each
/// sample of the screen is `c` at its node with an error below `1e-15 S` (eight roundings of
/// terms at most `S`); consecutive nodes are `theta_end / SAMPLES` apart and the one-sided
/// slopes are taken over `1e-7 theta_end`, so if `s theta_end > 1e-6 S` every difference the
/// screen forms exceeds `1e-13 S`, fifty times the roundings, and has the sign of `c'`: the
/// screen sees no turn. Its samples then lie between the two end samples, `c0` (exact at
/// `theta = 0`) and `c(theta_end)`, evaluated here by the same function: if they have one strict
/// sign, no sample pair changes sign, and the screen rejects.
pub(super) fn monotone_one_sign(c: &[f64; 4], theta_end: f64) -> bool {
    if theta_end > 1.0 + 1e-3 {
        return false;
    }
    let b = bernstein(c);
    let (lo, hi) = min_max(&[b[1] - b[0], b[2] - b[1], b[3] - b[2]]);
    let least = if lo > 0.0 {
        lo
    } else if hi < 0.0 {
        -hi
    } else {
        return false;
    };
    let most = lo.abs().max(hi.abs());
    let slope = 3.0 * least - 12.1 * most * (theta_end - 1.0).max(0.0);
    let size = c[0].abs() + c[1].abs() + c[2].abs() + c[3].abs();
    size.is_finite() && slope * theta_end > 1e-6 * size && c[0] * hermite_scalar(theta_end, c) > 0.0
}

/// A step of size `h` by its ends: the states `x0`, `x1` and the derivatives `f0`, `f1`
/// there, which define its cubic Hermite interpolant.
#[derive(Debug, Clone, Copy)]
pub(super) struct Hermite<'a, const N: usize> {
    /// Step size.
    pub h: f64,
    /// State at the start.
    pub x0: &'a [f64; N],
    /// Derivative at the start.
    pub f0: &'a [f64; N],
    /// State at the end.
    pub x1: &'a [f64; N],
    /// Derivative at the end.
    pub f1: &'a [f64; N],
}

impl<const N: usize> Hermite<'_, N> {
    /// The cubic Hermite interpolant at `theta`.
    #[inline]
    pub(super) fn at(&self, theta: f64) -> [f64; N] {
        let (h, t) = (self.h, theta);
        let h00 = (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t);
        let h10 = t * (1.0 - t) * (1.0 - t);
        let h01 = t * t * (3.0 - 2.0 * t);
        let h11 = t * t * (t - 1.0);
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] =
                h00 * self.x0[i] + h10 * h * self.f0[i] + h01 * self.x1[i] + h11 * h * self.f1[i];
        }
        out
    }

    /// The points `x0 + h f0` and `x1 + h f1` from which [`affine_cubic`] takes the slopes.
    #[inline]
    pub(super) fn tangent_points(&self) -> ([f64; N], [f64; N]) {
        let (mut xa, mut xb) = (*self.x0, *self.x1);
        for n in 0..N {
            xa[n] += self.h * self.f0[n];
            xb[n] += self.h * self.f1[n];
        }
        (xa, xb)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::OVERSHOOT;
    use proptest::prelude::*;

    proptest! {
        /// The Bernstein shortcut only skips steps the sampled screen rejects too.
        #[test]
        fn clear_of_zero_implies_the_screen_rejects(
            s0 in -1.0f64..1.0,
            d0 in -1.0f64..1.0,
            s1 in -1.0f64..1.0,
            d1 in -1.0f64..1.0,
            scale in -12i32..2,
            theta_end in prop_oneof![Just(1.0), Just(1.0 + OVERSHOOT), 1e-3f64..1.0, 1.0f64..1.001],
        ) {
            let m = 10f64.powi(scale);
            // Slopes from small to large against the values.
            let c = [s0, d0 * m, s1, d1 * m];
            if clear_of_zero(&c, theta_end) {
                prop_assert!(!cubic_may_cross(&c, theta_end), "{c:?} on [0, {theta_end}]");
            }
        }
    }

    proptest! {
        /// The monotone shortcut only skips steps the sampled screen rejects too; the draws
        /// are monotone cubics ending near zero on either side, as steps that approach a kink.
        #[test]
        fn monotone_one_sign_implies_the_screen_rejects(
            s0 in -1.0f64..1.0,
            gap in prop_oneof![Just(0.0), 1e-15f64..1e-9, -1e-9f64..1e-9, -1.0f64..1.0],
            slope0 in prop_oneof![0.0f64..3.0, (-12.0f64..0.0).prop_map(|e| 10f64.powf(e))],
            slope1 in prop_oneof![0.0f64..3.0, (-12.0f64..0.0).prop_map(|e| 10f64.powf(e))],
            theta_end in prop_oneof![Just(1.0), Just(1.0 + OVERSHOOT), 1e-3f64..1.0, 1.0f64..1.001],
        ) {
            // From s0 to a value `gap` from zero, moving towards zero at both ends.
            let s1 = gap;
            let dir = (s1 - s0).signum();
            let c = [s0, dir * slope0 * (s1 - s0).abs(), s1, dir * slope1 * (s1 - s0).abs()];
            if monotone_one_sign(&c, theta_end) {
                prop_assert!(!cubic_may_cross(&c, theta_end), "{c:?} on [0, {theta_end}]");
            }
        }
    }

    /// The monotone shortcut takes a step that ends just short of a kink, not one that ends
    /// on it and looks past it, nor one that turns.
    #[test]
    fn monotone_one_sign_only_for_steps_that_stay_on_one_side() {
        let short = [-5.6e-6, 5.5e-6, -5.1e-8, 5.8e-6];
        assert!(!clear_of_zero(&short, 1.0));
        assert!(monotone_one_sign(&short, 1.0));
        assert!(!cubic_may_cross(&short, 1.0));
        // The same step ending 5e-14 short of the surface, searched to 1 + OVERSHOOT.
        let on = [-5.6e-6, 5.5e-6, -5.1e-14, 5.8e-6];
        assert!(!monotone_one_sign(&on, 1.0 + OVERSHOOT));
        assert!(cubic_may_cross(&on, 1.0 + OVERSHOOT));
        let turning = [1e-3, -1.2e-3, 1e-4, 8e-4];
        assert!(!monotone_one_sign(&turning, 1.0));
    }

    /// The shortcut is taken far from a kink and not near one (a step of the V = 12 m/s
    /// oscillation: surface value 5e-3 m, change over the step about 1e-3 m).
    #[test]
    fn clear_of_zero_far_from_the_surface_only() {
        let far = [5e-3, 1e-3, 6e-3, 1e-3];
        assert!(clear_of_zero(&far, 1.0));
        assert!(!cubic_may_cross(&far, 1.0));
        let near = [1e-3, -1.2e-3, 1e-4, 8e-4];
        assert!(!clear_of_zero(&near, 1.0));
        assert!(cubic_may_cross(&near, 1.0));
        let crossing = [1e-3, -2e-3, -1e-3, -2e-3];
        assert!(!clear_of_zero(&crossing, 1.0));
        assert!(cubic_may_cross(&crossing, 1.0));
    }

    /// A quartic with a maximum at `t0` of value `top` in `[0, 1]`, counting its evaluations.
    fn quartic(t0: f64, top: f64, c3: f64, c4: f64) -> impl Fn(&mut usize, f64) -> f64 {
        move |n: &mut usize, t: f64| {
            *n += 1;
            let u = t - t0;
            top - u * u * (1.0 + c3 * u + c4 * u * u)
        }
    }

    proptest! {
        /// Stopping early never changes whether the refined extremum reaches zero (what the
        /// event search asks of it), for maxima between negative values on both sides.
        #[test]
        fn golden_stops_early_only_where_the_sign_is_settled(
            t0 in 0.05f64..0.95,
            top in -1e-2f64..1e-3,
            c3 in -0.9f64..0.9,
            c4 in 0.0f64..2.0,
        ) {
            let g = quartic(t0, top, c3, c4);
            let mut n = 0;
            prop_assume!(g(&mut n, 0.0) < 0.0 && g(&mut n, 1.0) < 0.0);
            let (_, full) = golden_extremum(&mut n, &g, 0.0, 1.0, true, false);
            let (_, early) = golden_extremum(&mut n, &g, 0.0, 1.0, true, true);
            prop_assert_eq!(full > 0.0, early > 0.0, "full {} early {}", full, early);
        }
    }

    /// A maximum clear of zero is settled in a few evaluations, a maximum just above zero is
    /// refined until a positive value is found.
    #[test]
    fn golden_stops_early_for_a_clear_maximum() {
        let clear = quartic(0.37, -1e-3, 0.3, 0.5);
        let (mut n_full, mut n_early) = (0, 0);
        let (_, full) = golden_extremum(&mut n_full, &clear, 0.0, 1.0, true, false);
        let (_, early) = golden_extremum(&mut n_early, &clear, 0.0, 1.0, true, true);
        assert!(full < 0.0 && early < 0.0);
        assert!(
            n_early <= 16 && n_full >= 50,
            "{n_early} against {n_full} evaluations"
        );

        let touching = quartic(0.37, 1e-9, 0.3, 0.5);
        let mut n = 0;
        let (t, v) = golden_extremum(&mut n, &touching, 0.0, 1.0, true, true);
        assert!(v > 0.0 && (t - 0.37).abs() < 1e-4, "{t} {v}");
    }
}
