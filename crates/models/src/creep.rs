//! Creep force laws: the tangential wheel-rail contact force as a function of the creepages.
//!
//! With the normalised creepages `p = xi_x / Psi`, `q = xi_y / Phi` (eqs (1)-(3) of Knudsen,
//! Feldberg & True 1992), a [`CreepLaw`] returns the lateral and longitudinal creep forces
//! `(F_x, F_y)` and their partial derivatives with respect to `p` and `q`, from which the model
//! assembles its analytic Jacobian.
//!
//! The default is [`VermeulenJohnson`] (Vermeulen & Johnson 1964; the paper's eqs (3)-(7)):
//!
//! ```text
//! xi_R = sqrt(p^2 + q^2),  u = (C / muN) xi_R,  C = G pi a_e b_e,
//! F_R  = muN (u - u^2/3 + u^3/27)  (u < 3),   F_R = muN  (u >= 3),
//! F_x  = p F_R / xi_R,   F_y = q F_R / xi_R.
//! ```
//!
//! The ratio `g(xi_R) = F_R / xi_R` is computed without `0/0`: for `u < 3` it is the polynomial
//! `C (1 - u/3 + u^2/27)`, exactly `C` at `xi_R = 0` (evaluated as `(C + g2 xi_R^2) - g1 xi_R`
//! with `g1 = C^2 / (3 muN)`, `g2 = C^3 / (27 muN^2)`, where `xi_R^2 = p^2 + q^2` needs no
//! square root); for `u >= 3` it is `muN / xi_R`. Its
//! derivative is `g' = (C^2 / muN)(-1/3 + 2u/27)` resp. `-muN / xi_R^2`; both `g` and `g'` are
//! continuous at `u = 3`, where `dF_R/dxi_R = C (1 - u/3)^2` and its derivative vanish from the
//! left as from the right: the law is C^2. The partial derivatives are
//!
//! ```text
//! dF_x/dp = g + g' p^2 / xi_R,  dF_x/dq = dF_y/dp = g' p q / xi_R,  dF_y/dq = g + g' q^2 / xi_R,
//! ```
//!
//! and `p^2 / xi_R`, `p q / xi_R` are bounded by `xi_R`, so they tend to 0 at the origin: there the
//! Jacobian is exactly `C I`, the limit from every direction (the forces are C^1 at 0, though not
//! C^2: `F_x` has a `|w| w` term).
//!
//! [`LinearKalker`] (`F = C (p, q)`, no saturation) is the linearisation at zero creepage and
//! shows that the law is a replaceable part of the model.
//!
//! Both laws are odd, `F(-p, -q) = -F(p, q)`, which the wheelset's symmetry `x -> -x` needs.
//!
//! A law is built from its own parameters, [`CreepParams`] (`C` and `muN`), so that every
//! vehicle (the wheelset of [`crate::Wheelset`], the two wheelsets of [`crate::Bogie`]) uses the
//! same code; [`CreepLaw::from_params`] reads them from the wheelset's [`Params`].

use crate::params::Params;

/// The contact parameters a creep law is built from, independent of the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepParams {
    /// Creep coefficient `C = G pi a_e b_e`, N: the slope of the law at zero creepage.
    pub creep_coefficient: f64,
    /// Saturation force `muN`, N.
    pub mu_n: f64,
}

/// Creep forces and their partial derivatives at one pair of normalised creepages `(p, q)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepForce {
    /// Lateral creep force `F_x`, N.
    pub fx: f64,
    /// Longitudinal creep force `F_y`, N.
    pub fy: f64,
    /// `dF_x / dp`, N.
    pub dfx_dp: f64,
    /// `dF_x / dq`, N.
    pub dfx_dq: f64,
    /// `dF_y / dp`, N.
    pub dfy_dp: f64,
    /// `dF_y / dq`, N.
    pub dfy_dq: f64,
}

/// A resultant creep force law `(p, q) -> (F_x, F_y)` with its derivatives.
///
/// Implementations must be odd (`F(-p, -q) = -F(p, q)`) for the wheelset's [`crate::Symmetry`]
/// to hold, continuous, and at least C^1 where the integrator does not restart (the model
/// declares no switching surfaces for the creep law).
pub trait CreepLaw: Clone + core::fmt::Debug {
    /// Builds the law from its contact parameters (both positive and finite, as the vehicles'
    /// validation ensures). Called again whenever a parameter changes.
    fn from_creep_params(params: &CreepParams) -> Self;

    /// Builds the law from the wheelset parameters: [`CreepLaw::from_creep_params`] of
    /// [`Params::creep_params`] (`C = G pi a_e b_e`, `muN`).
    fn from_params(params: &Params) -> Self {
        Self::from_creep_params(&params.creep_params())
    }

    /// The forces `[F_x, F_y]` at normalised creepages `(p, q)`.
    fn force(&self, p: f64, q: f64) -> [f64; 2] {
        let f = self.force_with_derivatives(p, q);
        [f.fx, f.fy]
    }

    /// The forces and their partial derivatives at `(p, q)`.
    fn force_with_derivatives(&self, p: f64, q: f64) -> CreepForce;

    /// `[a[0] - s[0] F_x(p, q), a[1] - s[1] F_y(p, q)]`: the forces as they enter the vector
    /// field (eqs (12), (14)).
    #[inline]
    fn opposed(&self, p: f64, q: f64, s: [f64; 2], a: [f64; 2]) -> [f64; 2] {
        let [fx, fy] = self.force(p, q);
        [a[0] - s[0] * fx, a[1] - s[1] * fy]
    }
}

/// The Vermeulen & Johnson (1964) law with cubic saturation, eqs (3)-(7) of the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VermeulenJohnson {
    /// Creep coefficient `C = G pi a_e b_e`, N.
    c: f64,
    /// Saturation force `muN`, N.
    mu_n: f64,
    /// `C / muN`, 1.
    c_over_mu_n: f64,
    /// Resultant creepage at saturation, `3 muN / C`.
    xi_sat: f64,
    /// `C^2 / (3 muN)` and `C^3 / (27 muN^2)`: below saturation `g = C - g1 xi_R + g2 xi_R^2`.
    g1: f64,
    g2: f64,
}

impl VermeulenJohnson {
    /// The law with creep coefficient `c = G pi a_e b_e` (N) and saturation force `mu_n` (N);
    /// both must be positive and finite (ensured by [`Params::validate`]).
    pub fn new(c: f64, mu_n: f64) -> Self {
        Self {
            c,
            mu_n,
            c_over_mu_n: c / mu_n,
            xi_sat: 3.0 * mu_n / c,
            g1: c * (c / mu_n) / 3.0,
            g2: c * (c / mu_n) * (c / mu_n) / 27.0,
        }
    }

    /// Creep coefficient `C`, N.
    pub fn creep_coefficient(&self) -> f64 {
        self.c
    }

    /// Saturation force `muN`, N.
    pub fn saturation_force(&self) -> f64 {
        self.mu_n
    }

    /// The resultant creepage `xi_R = 3 muN / C` where the law saturates (`u = 3`).
    pub fn saturation_creepage(&self) -> f64 {
        self.xi_sat
    }

    /// `(F_R, dF_R / dxi_R)` at resultant creepage `xi_r >= 0`, eq (7).
    pub fn resultant(&self, xi_r: f64) -> (f64, f64) {
        if xi_r < self.xi_sat {
            let u = self.c_over_mu_n * xi_r;
            let f = self.mu_n * u * (1.0 - u / 3.0 + u * u / 27.0);
            let w = 1.0 - u / 3.0;
            (f, self.c * w * w)
        } else {
            (self.mu_n, 0.0)
        }
    }

    /// `(g, dg / dxi_R)` with `g = F_R / xi_R`, at `xi_r >= 0`, without `0/0`: `g(0) = C`,
    /// `g'(0) = -C^2 / (3 muN)`.
    pub fn ratio(&self, xi_r: f64) -> (f64, f64) {
        self.ratio_at(xi_r * xi_r, xi_r)
    }

    /// [`VermeulenJohnson::ratio`] from `xi_R^2 = p^2 + q^2` and `xi_R`: below saturation
    /// `g = (C + g2 xi_R^2) - g1 xi_R`, `g' = 2 g2 xi_R - g1`, the polynomial `C (1 - u/3 +
    /// u^2/27)` expanded so that one product and one subtraction wait for the square root.
    #[inline]
    fn ratio_at(&self, r2: f64, xi_r: f64) -> (f64, f64) {
        if xi_r < self.xi_sat {
            let g = (self.c + self.g2 * r2) - self.g1 * xi_r;
            (g, 2.0 * self.g2 * xi_r - self.g1)
        } else {
            let g = self.mu_n / xi_r;
            (g, -g / xi_r)
        }
    }
}

impl CreepLaw for VermeulenJohnson {
    fn from_creep_params(params: &CreepParams) -> Self {
        Self::new(params.creep_coefficient, params.mu_n)
    }

    #[inline]
    fn force(&self, p: f64, q: f64) -> [f64; 2] {
        let r2 = p * p + q * q;
        let (g, _) = self.ratio_at(r2, r2.sqrt());
        [p * g, q * g]
    }

    /// Below saturation `a - s p g = (a - s p (C + g2 xi_R^2)) + (s p g1) xi_R` (and the same
    /// with `q`): everything but one product and one addition is computed while the square
    /// root `xi_R` is pending, which shortens the chain of dependent operations of each
    /// right-hand side (its latency bounds the explicit methods' stages); equal to
    /// `a - s F` up to roundings.
    #[inline]
    fn opposed(&self, p: f64, q: f64, s: [f64; 2], a: [f64; 2]) -> [f64; 2] {
        let r2 = p * p + q * q;
        let xi = r2.sqrt();
        if xi < self.xi_sat {
            let b = self.c + self.g2 * r2;
            let (sp, sq) = (s[0] * p, s[1] * q);
            [
                (a[0] - sp * b) + (sp * self.g1) * xi,
                (a[1] - sq * b) + (sq * self.g1) * xi,
            ]
        } else {
            let (g, _) = self.ratio_at(r2, xi);
            [a[0] - s[0] * (p * g), a[1] - s[1] * (q * g)]
        }
    }

    #[inline]
    fn force_with_derivatives(&self, p: f64, q: f64) -> CreepForce {
        let r2 = p * p + q * q;
        let xi_r = r2.sqrt();
        let (g, dg) = self.ratio_at(r2, xi_r);
        // Direction cosines; at the origin the terms they multiply vanish in the limit.
        let (ep, eq) = if xi_r > 0.0 {
            (p / xi_r, q / xi_r)
        } else {
            (0.0, 0.0)
        };
        let cross = dg * p * eq;
        CreepForce {
            fx: p * g,
            fy: q * g,
            dfx_dp: g + dg * p * ep,
            dfx_dq: cross,
            dfy_dp: cross,
            dfy_dq: g + dg * q * eq,
        }
    }
}

/// The linear creep law `F_x = C p`, `F_y = C q` (Kalker's linear theory with the paper's
/// coefficients, no spin, no saturation): the linearisation of [`VermeulenJohnson`] at zero
/// creepage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearKalker {
    /// Creep coefficient `C = G pi a_e b_e`, N.
    pub c: f64,
}

impl LinearKalker {
    /// The law with creep coefficient `c = G pi a_e b_e` (N).
    pub fn new(c: f64) -> Self {
        Self { c }
    }
}

impl CreepLaw for LinearKalker {
    /// Reads `C` only: the linear law does not saturate.
    fn from_creep_params(params: &CreepParams) -> Self {
        Self::new(params.creep_coefficient)
    }

    #[inline]
    fn force(&self, p: f64, q: f64) -> [f64; 2] {
        [self.c * p, self.c * q]
    }

    #[inline]
    fn force_with_derivatives(&self, p: f64, q: f64) -> CreepForce {
        CreepForce {
            fx: self.c * p,
            fy: self.c * q,
            dfx_dp: self.c,
            dfx_dq: 0.0,
            dfy_dp: 0.0,
            dfy_dq: self.c,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn law() -> VermeulenJohnson {
        VermeulenJohnson::from_params(&Params::default())
    }

    #[test]
    fn ratio_tends_to_c_at_zero() {
        let l = law();
        let c = Params::default().creep_coefficient();
        assert_eq!(l.ratio(0.0).0, c);
        let f = l.force_with_derivatives(0.0, 0.0);
        assert_eq!((f.fx, f.fy), (0.0, 0.0));
        assert_eq!((f.dfx_dp, f.dfy_dq, f.dfx_dq, f.dfy_dp), (c, c, 0.0, 0.0));
        for k in 1..12 {
            let xi = 10f64.powi(-k);
            let (g, _) = l.ratio(xi);
            // F_R computed the naive way, divided by xi_R.
            let naive = l.resultant(xi).0 / xi;
            assert!((g - naive).abs() <= 1e-12 * c, "xi = {xi}");
            // g = C (1 - u/3 + ...): relative distance to C is about u/3.
            let u = c / 10e3 * xi;
            let err = ((g - c) / c + u / 3.0).abs();
            assert!(err <= u * u / 20.0 + 4.0 * f64::EPSILON, "xi = {xi}");
        }
    }

    #[test]
    fn resultant_is_c2_at_saturation() {
        let l = law();
        let xs = l.saturation_creepage();
        let h = 1e-6 * xs;
        let (fl, dl) = l.resultant(xs * (1.0 - 1e-15));
        let (fr, dr) = l.resultant(xs);
        assert!((fl - fr).abs() <= 1e-9 * fr);
        assert!(dl.abs() <= 1e-9 * l.creep_coefficient() && dr == 0.0);
        // Left and right second derivatives from one-sided differences of F_R'.
        let d2l = (l.resultant(xs - h).1 - dl) / -h;
        let d2r = (l.resultant(xs + h).1 - dr) / h;
        assert!(d2l.abs() < 1e-3 * l.creep_coefficient() / xs, "{d2l}");
        assert_eq!(d2r, 0.0);
        // g and g' continuous.
        let (gl, dgl) = l.ratio(xs * (1.0 - 1e-15));
        let (gr, dgr) = l.ratio(xs);
        assert!((gl - gr).abs() <= 1e-12 * gr);
        assert!((dgl - dgr).abs() <= 1e-12 * dgr.abs());
    }

    #[test]
    fn linear_kalker_matches_vj_slope_at_zero() {
        let p = Params::default();
        let lin = LinearKalker::from_params(&p);
        let vj = VermeulenJohnson::from_params(&p);
        let a = lin.force_with_derivatives(0.0, 0.0);
        let b = vj.force_with_derivatives(0.0, 0.0);
        assert_eq!(a, b);
        let [fx, fy] = lin.force(1e-3, -2e-3);
        assert_eq!((fx, fy), (lin.c * 1e-3, lin.c * -2e-3));
    }

    fn close(a: f64, b: f64, scale: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * scale
    }

    proptest! {
        #[test]
        fn derivatives_match_central_differences(
            r in 1e-3f64..1.5, theta in 0.0f64..std::f64::consts::TAU
        ) {
            let l = law();
            let (p, q) = (r * theta.cos(), r * theta.sin());
            // Stay away from the saturation circle, where the third derivative jumps.
            prop_assume!((r - l.saturation_creepage()).abs() > 1e-3);
            let f = l.force_with_derivatives(p, q);
            let h = 1e-6 * r;
            let fp = l.force(p + h, q);
            let fm = l.force(p - h, q);
            let gp = l.force(p, q + h);
            let gm = l.force(p, q - h);
            let c = l.creep_coefficient();
            prop_assert!(close(f.dfx_dp, (fp[0] - fm[0]) / (2.0 * h), c, 1e-6));
            prop_assert!(close(f.dfy_dp, (fp[1] - fm[1]) / (2.0 * h), c, 1e-6));
            prop_assert!(close(f.dfx_dq, (gp[0] - gm[0]) / (2.0 * h), c, 1e-6));
            prop_assert!(close(f.dfy_dq, (gp[1] - gm[1]) / (2.0 * h), c, 1e-6));
            let [fx, fy] = l.force(p, q);
            prop_assert_eq!((fx, fy), (f.fx, f.fy));
        }

        #[test]
        fn force_is_odd_bounded_and_finite(p in -10.0f64..10.0, q in -10.0f64..10.0) {
            let l = law();
            let a = l.force_with_derivatives(p, q);
            let b = l.force_with_derivatives(-p, -q);
            prop_assert_eq!((a.fx, a.fy), (-b.fx, -b.fy));
            prop_assert_eq!((a.dfx_dp, a.dfx_dq, a.dfy_dq), (b.dfx_dp, b.dfx_dq, b.dfy_dq));
            for v in [a.fx, a.fy, a.dfx_dp, a.dfx_dq, a.dfy_dp, a.dfy_dq] {
                prop_assert!(v.is_finite());
            }
            prop_assert!(a.fx.hypot(a.fy) <= 10e3 * (1.0 + 1e-12));
        }

        /// The fused form of the vector field's creep terms is `a - s F` up to roundings, on
        /// both sides of the saturation circle, and exactly odd.
        #[test]
        fn opposed_is_a_minus_s_force_and_odd(
            r in 0.0f64..3.0, theta in 0.0f64..std::f64::consts::TAU,
            s0 in 0.1f64..10.0, s1 in 0.1f64..10.0, a0 in -1e5f64..1e5, a1 in -1e5f64..1e5,
        ) {
            let l = law();
            let xi = r * l.saturation_creepage();
            let (p, q) = (xi * theta.cos(), xi * theta.sin());
            let [fx, fy] = l.force(p, q);
            let [d0, d1] = l.opposed(p, q, [s0, s1], [a0, a1]);
            let scale = a0.abs().max(a1.abs()) + s0.max(s1) * l.creep_coefficient() * xi;
            prop_assert!(close(d0, a0 - s0 * fx, scale, 1e-14), "{} vs {}", d0, a0 - s0 * fx);
            prop_assert!(close(d1, a1 - s1 * fy, scale, 1e-14), "{} vs {}", d1, a1 - s1 * fy);
            let [e0, e1] = l.opposed(-p, -q, [s0, s1], [-a0, -a1]);
            prop_assert_eq!((e0, e1), (-d0, -d1));
        }

        #[test]
        fn derivatives_continuous_across_saturation(theta in 0.0f64..std::f64::consts::TAU) {
            let l = law();
            let xs = l.saturation_creepage();
            let (c, s) = (theta.cos(), theta.sin());
            let inside = l.force_with_derivatives(xs * (1.0 - 1e-12) * c, xs * (1.0 - 1e-12) * s);
            let outside = l.force_with_derivatives(xs * (1.0 + 1e-12) * c, xs * (1.0 + 1e-12) * s);
            let k = l.creep_coefficient();
            for (a, b) in [
                (inside.fx, outside.fx), (inside.fy, outside.fy),
                (inside.dfx_dp, outside.dfx_dp), (inside.dfx_dq, outside.dfx_dq),
                (inside.dfy_dq, outside.dfy_dq),
            ] {
                prop_assert!(close(a, b, k, 1e-9), "{} vs {}", a, b);
            }
        }

        #[test]
        fn jacobian_continuous_at_origin(r in 1e-14f64..1e-9, theta in 0.0f64..std::f64::consts::TAU) {
            let l = law();
            let f = l.force_with_derivatives(r * theta.cos(), r * theta.sin());
            let c = l.creep_coefficient();
            // Distance to C I is O(C u), u = C r / muN < 1e-4.
            let u = c / 10e3 * r;
            prop_assert!(close(f.dfx_dp, c, c, u));
            prop_assert!(close(f.dfy_dq, c, c, u));
            prop_assert!(close(f.dfx_dq, 0.0, c, u));
        }
    }
}
