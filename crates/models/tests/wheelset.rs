//! Tests of the wheelset model through its public API: analytic Jacobian against central
//! differences, the symmetry `x -> -x`, the trivial solution, the switching surfaces, the
//! parameter interface and the linear stability boundary (Hopf speed) of section 5.

use hunting_models::{
    CreepLaw, DeadBandSpring, FlangeLaw, LinearKalker, ParamError, Parametric, Params, Symmetry,
    VermeulenJohnson, Wheelset,
};
use hunting_ode::System;
use proptest::prelude::*;

fn wheelset(v: f64) -> Wheelset {
    Wheelset::new(Params {
        v,
        ..Params::default()
    })
    .unwrap()
}

fn rhs<S: System<4>>(s: &S, x: &[f64; 4]) -> [f64; 4] {
    let mut dx = [0.0; 4];
    s.rhs(0.0, x, &mut dx);
    dx
}

fn jac<S: System<4>>(s: &S, x: &[f64; 4]) -> [[f64; 4]; 4] {
    let mut j = [[0.0; 4]; 4];
    s.jacobian(0.0, x, &mut j);
    j
}

/// Typical magnitudes of the state components (m, m/s, rad, rad/s) for scaled comparisons.
const SCALE: [f64; 4] = [0.01, 0.1, 0.01, 0.1];

fn arb_state() -> impl Strategy<Value = [f64; 4]> {
    (-0.03f64..0.03, -2.0f64..2.0, -0.05f64..0.05, -2.0f64..2.0)
        .prop_map(|(a, b, c, d)| [a, b, c, d])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Analytic Jacobian against central differences, away from the flange kinks
    /// |x1| = delta, the saturation circle u = 3, and the origin of the creepages (where the
    /// creep force is only C^1).
    #[test]
    fn jacobian_matches_central_differences(x in arb_state(), v in 1.0f64..50.0) {
        let w = wheelset(v);
        let p = *w.params();
        let (cp, cq) = w.creepages(&x);
        let r = cp.hypot(cq);
        let xi_sat = 3.0 * p.mu_n / p.creep_coefficient();
        let h: [f64; 4] = std::array::from_fn(|j| 1e-6 * SCALE[j]);
        prop_assume!(r > 1e-3 && (r - xi_sat).abs() > 1e-3);
        prop_assume!((x[0].abs() - p.delta).abs() > 10.0 * h[0]);
        let j = jac(&w, &x);
        for col in 0..4 {
            let mut xp = x;
            let mut xm = x;
            xp[col] += h[col];
            xm[col] -= h[col];
            let (fp, fm) = (rhs(&w, &xp), rhs(&w, &xm));
            for row in 0..4 {
                let fd = (fp[row] - fm[row]) / (2.0 * h[col]);
                // Scale of the row: the largest scaled entry, divided back by this column's scale.
                let row_scale = (0..4).map(|k| (j[row][k] * SCALE[k]).abs()).fold(0.0, f64::max);
                // Rounding error of the difference quotient itself.
                let rounding = 4.0 * f64::EPSILON * fp[row].abs().max(fm[row].abs()) / h[col];
                let tol = 1e-6 * j[row][col].abs() + 1e-9 * row_scale / SCALE[col] + rounding;
                prop_assert!(
                    (fd - j[row][col]).abs() <= tol,
                    "J[{}][{}] = {} but central difference {} at x = {:?}, V = {}",
                    row, col, j[row][col], fd, x, v
                );
            }
        }
    }

    /// f(S x) = S f(x) exactly (the laws are odd and IEEE rounding is symmetric), so also
    /// J(S x) = J(x); the state range covers the flange zone |x1| > delta.
    #[test]
    fn vector_field_is_equivariant(x in arb_state(), v in 1.0f64..50.0) {
        let w = wheelset(v);
        let sx = w.symmetry(&x);
        prop_assert_eq!(sx, [-x[0], -x[1], -x[2], -x[3]]);
        prop_assert_eq!(w.symmetry(&sx), x);
        let f = rhs(&w, &x);
        prop_assert_eq!(rhs(&w, &sx), w.symmetry(&f));
        prop_assert_eq!(jac(&w, &sx), jac(&w, &x));
        for v in f.iter().chain(jac(&w, &x).iter().flatten()) {
            prop_assert!(v.is_finite());
        }
    }

    /// Each surface is the level `x1 = kink` it claims to be, with the same value bit for bit
    /// (the integrator locates it on the first component of the dense output alone).
    #[test]
    fn surface_axis_is_the_surface(x in arb_state()) {
        let w = wheelset(12.0);
        for i in 0..w.surface_count() {
            let (k, level) = w.surface_axis(i).expect("the flange kinks are levels of x1");
            prop_assert_eq!(k, 0);
            prop_assert_eq!((x[k] - level).to_bits(), w.surface(i, 0.0, &x).to_bits());
        }
    }

    /// The wheelset declares itself autonomous (so Rodas4 skips its `df/dt`), and it is: the
    /// field, on every piece, and the Jacobian are the same bit for bit at any two times.
    #[test]
    fn the_wheelset_is_autonomous(x in arb_state(), t in -1e4f64..1e4) {
        let w = wheelset(12.0);
        prop_assert!(w.autonomous());
        let bits = |f: [f64; 4]| f.map(f64::to_bits);
        for mode in 0..4 {
            let (mut f0, mut ft) = ([0.0; 4], [0.0; 4]);
            w.rhs_in_mode(0.0, &x, mode, &mut f0);
            w.rhs_in_mode(t, &x, mode, &mut ft);
            prop_assert_eq!(bits(f0), bits(ft));
        }
        let (mut f0, mut ft) = ([0.0; 4], [0.0; 4]);
        w.rhs(0.0, &x, &mut f0);
        w.rhs(t, &x, &mut ft);
        prop_assert_eq!(bits(f0), bits(ft));
        let (mut j0, mut jt) = ([[0.0; 4]; 4], [[0.0; 4]; 4]);
        w.jacobian(0.0, &x, &mut j0);
        w.jacobian(t, &x, &mut jt);
        prop_assert_eq!(j0.map(bits), jt.map(bits));
    }

    /// The vector field is continuous across the flange surfaces x1 = +-delta.
    #[test]
    fn rhs_continuous_at_flange(x in arb_state(), side in prop::bool::ANY) {
        let w = wheelset(12.0);
        let d = if side { w.params().delta } else { -w.params().delta };
        let eps = 1e-12;
        let (mut xl, mut xr) = (x, x);
        xl[0] = d - eps;
        xr[0] = d + eps;
        let (fl, fr) = (rhs(&w, &xl), rhs(&w, &xr));
        // |f(xl) - f(xr)| <= Lipschitz * 2 eps with Lipschitz ~ (k0 + creep stiffness) / m.
        let lip = (w.params().k0 + 1e6) / w.params().m;
        for i in 0..4 {
            prop_assert!((fl[i] - fr[i]).abs() <= lip * 2.0 * eps * 1.01, "{} {}", fl[i], fr[i]);
        }
    }
}

#[test]
fn trivial_solution_is_an_equilibrium_without_nan() {
    let w = wheelset(12.0);
    let x0 = [0.0; 4];
    assert_eq!(rhs(&w, &x0), [0.0; 4]);
    let j = jac(&w, &x0);
    assert!(j.iter().flatten().all(|v| v.is_finite()));
    for tiny in [1e-300, 5e-324, 1e-160] {
        let x = [tiny, -tiny, tiny, tiny];
        assert!(rhs(&w, &x).iter().all(|v| v.is_finite()));
        assert!(jac(&w, &x).iter().flatten().all(|v| v.is_finite()));
    }
}

#[test]
fn linearised_jacobian_is_jacobian_at_zero_and_closed_form() {
    for v in [2.0, 10.05, 30.0] {
        let w = wheelset(v);
        let lin = w.linearised_jacobian();
        assert_eq!(lin, jac(&w, &[0.0; 4]));
        // Closed form with C = G pi a_e b_e, written out from eqs (1)-(14).
        let p = w.params();
        let c = p.g * std::f64::consts::PI * p.a_e * p.b_e;
        let expect = [
            [0.0, 1.0, 0.0, 0.0],
            [
                -2.0 * p.k1 / p.m,
                -2.0 * c / (p.m * v * p.psi),
                2.0 * c / (p.m * p.psi),
                0.0,
            ],
            [0.0, 0.0, 0.0, 1.0],
            [
                -2.0 * p.a * c * p.lambda / (p.inertia * p.phi * p.r0),
                0.0,
                -2.0 * p.k2 * p.d1 * p.d1 / p.inertia,
                -2.0 * p.a * p.a * c / (p.inertia * p.phi * v),
            ],
        ];
        for i in 0..4 {
            for k in 0..4 {
                let tol = 1e-14 * expect[i][k].abs();
                assert!(
                    (lin[i][k] - expect[i][k]).abs() <= tol,
                    "[{i}][{k}] at V = {v}"
                );
            }
        }
        // The linear creep law has the same linearisation.
        let lk = Wheelset::<LinearKalker>::with_laws(*p).unwrap();
        assert_eq!(lk.linearised_jacobian(), lin);
    }
}

#[test]
fn linear_kalker_agrees_to_first_order() {
    let p = Params::default();
    let vj = Wheelset::new(p).unwrap();
    let lk = Wheelset::<LinearKalker, DeadBandSpring>::with_laws(p).unwrap();
    let dir = [1e-3, 2e-3, -1e-4, 5e-3];
    let mut last = f64::INFINITY;
    for k in 1..5 {
        let s = 10f64.powi(-k);
        let x = dir.map(|d| d * s);
        let (a, b) = (rhs(&vj, &x), rhs(&lk, &x));
        // The difference is the quadratic |w| w creep term: O(s^2), so relative O(s).
        let rel = (a[1] - b[1]).abs() / b[1].abs();
        assert!(rel < last / 5.0, "k = {k}: {rel} vs {last}");
        last = rel;
    }
}

#[test]
fn surfaces_are_the_flange_kinks() {
    let w = wheelset(12.0);
    let d = 9.1e-3;
    assert_eq!(w.surface_count(), 2);
    let x = [0.004, 1.0, 2.0, 3.0];
    assert_eq!(w.surface(0, 0.0, &x), 0.004 - d);
    assert_eq!(w.surface(1, 0.0, &x), 0.004 + d);
    assert_eq!(w.flange_law().kink_count(), 2);
    // A state on surface 0 is mapped by S onto surface 1.
    let on = [d, 0.1, 0.0, 0.0];
    assert_eq!(w.surface(0, 0.0, &on), 0.0);
    assert_eq!(w.surface(1, 0.0, &w.symmetry(&on)), 0.0);
}

#[test]
fn parametric_interface() {
    let mut w = wheelset(12.0);
    assert_eq!(w.parameter_names().len(), 18);
    assert_eq!(w.parameter_names()[17], "V");
    w.set("V", 10.3).unwrap();
    assert_eq!(w.get("V").unwrap(), 10.3);
    assert_eq!(
        w.linearised_jacobian(),
        wheelset(10.3).linearised_jacobian()
    );
    // Changing G rebuilds the creep law.
    w.set("G", 8.08e10).unwrap();
    let c = 8.08e10 * std::f64::consts::PI * 6.578e-3 * 3.934e-3;
    assert_eq!(w.creep_law().creep_coefficient(), c);
    let before = w.clone();
    assert!(matches!(
        w.set("V", 0.0),
        Err(ParamError::Invalid { name: "V", .. })
    ));
    assert!(matches!(
        w.set("v", 1.0),
        Err(ParamError::UnknownName { .. })
    ));
    assert_eq!(w.params(), before.params());
    assert_eq!(w.linearised_jacobian(), before.linearised_jacobian());
    // Construction validates.
    let bad = Params {
        m: -1022.0,
        ..Params::default()
    };
    let e = Wheelset::new(bad).unwrap_err();
    assert!(e.to_string().contains("`m`"), "{e}");
    assert!(
        Wheelset::new(Params {
            a_e: f64::NAN,
            ..Params::default()
        })
        .is_err()
    );
    let mut ok = wheelset(12.0);
    assert!(ok.set_params(bad).is_err());
    assert_eq!(ok.params().m, 1022.0);
    // Laws are rebuilt by from_params.
    let vj = VermeulenJohnson::from_params(ok.params());
    assert_eq!(*ok.creep_law(), vj);
}

// ---------------------------------------------------------------------------------------------
// Linear stability: eigenvalues of the linearisation via the characteristic polynomial.

/// Coefficients `[c0, c1, c2, c3]` of `det(s I - A) = s^4 + c3 s^3 + c2 s^2 + c1 s + c0`
/// (Faddeev-LeVerrier).
fn char_poly(a: &[[f64; 4]; 4]) -> [f64; 4] {
    let mut c = [0.0; 5];
    c[4] = 1.0;
    let mut m = [[0.0; 4]; 4];
    for k in 1..=4 {
        // M_k = A M_{k-1} + c_{n-k+1} I
        let mut next = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                next[i][j] = (0..4).map(|l| a[i][l] * m[l][j]).sum::<f64>();
            }
            next[i][i] += c[5 - k];
        }
        m = next;
        let tr: f64 = (0..4)
            .map(|i| (0..4).map(|l| a[i][l] * m[l][i]).sum::<f64>())
            .sum();
        c[4 - k] = -tr / k as f64;
    }
    [c[0], c[1], c[2], c[3]]
}

type Cx = (f64, f64);
fn mul(a: Cx, b: Cx) -> Cx {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}
fn div(a: Cx, b: Cx) -> Cx {
    let d = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
}
fn sub(a: Cx, b: Cx) -> Cx {
    (a.0 - b.0, a.1 - b.1)
}

/// Roots of the monic quartic by Durand-Kerner (Weierstrass) iteration.
fn quartic_roots(c: [f64; 4]) -> [Cx; 4] {
    let bound = 1.0 + c.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let mut z: [Cx; 4] = std::array::from_fn(|k| {
        let t = 0.4 + 2.0 * std::f64::consts::PI * k as f64 / 4.0;
        (0.5 * bound * t.cos(), 0.5 * bound * t.sin())
    });
    let eval = |s: Cx| {
        let mut p = (1.0, 0.0);
        for k in (0..4).rev() {
            p = mul(p, s);
            p.0 += c[k];
        }
        p
    };
    for _ in 0..1000 {
        for i in 0..4 {
            let mut den = (1.0, 0.0);
            for j in 0..4 {
                if j != i {
                    den = mul(den, sub(z[i], z[j]));
                }
            }
            z[i] = sub(z[i], div(eval(z[i]), den));
        }
    }
    z
}

fn max_real_part(v: f64) -> (f64, [Cx; 4]) {
    let c = char_poly(&wheelset(v).linearised_jacobian());
    let z = quartic_roots(c);
    // Check they are roots: the trace and the determinant of the matrix agree.
    let sum: f64 = z.iter().map(|r| r.0).sum();
    assert!((sum + c[3]).abs() <= 1e-9 * c[3].abs());
    (z.iter().map(|r| r.0).fold(f64::NEG_INFINITY, f64::max), z)
}

/// The trivial solution loses stability between V = 10.05 and 10.051 (paper: 10.050).
#[test]
fn hopf_eigenvalues_cross_between_10_05_and_10_051() {
    let (below, _) = max_real_part(10.05);
    let (above, z) = max_real_part(10.051);
    assert!(below < 0.0, "max Re at 10.05 = {below}");
    assert!(above > 0.0, "max Re at 10.051 = {above}");
    // The crossing pair is complex: a Hopf, not a steady-state bifurcation.
    let crossing = z.iter().find(|r| r.0 == above).unwrap();
    assert!(crossing.1.abs() > 1.0);
    let (low, _) = max_real_part(5.0);
    assert!(low < 0.0);
}

/// Routh-Hurwitz: the quartic s^4 + a1 s^3 + a2 s^2 + a3 s + a4 has a pair +-i w exactly when
/// D3 = a1 a2 a3 - a3^2 - a1^2 a4 = 0, and then w^2 = a3 / a1. Bisection gives the critical speed
/// and the period of the bifurcating orbit, against the independently computed 10.0504206 m/s
/// and 1.6425474 s.
#[test]
fn hopf_speed_and_period_by_routh_hurwitz() {
    let d3 = |v: f64| {
        let [a4, a3, a2, a1] = char_poly(&wheelset(v).linearised_jacobian());
        assert!(a1 > 0.0 && a2 > 0.0 && a3 > 0.0 && a4 > 0.0);
        (a1 * a2 * a3 - a3 * a3 - a1 * a1 * a4, (a3 / a1).sqrt())
    };
    let (mut lo, mut hi) = (9.0, 11.0);
    assert!(d3(lo).0 > 0.0 && d3(hi).0 < 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if d3(mid).0 > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let vc = 0.5 * (lo + hi);
    let period = 2.0 * std::f64::consts::PI / d3(vc).1;
    assert!((vc - 10.0504206).abs() < 1e-6, "V_c = {vc}");
    assert!((period - 1.6425474).abs() < 1e-6, "T = {period}");
}
