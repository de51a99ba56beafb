//! Test problems with known solutions and step-level measurements shared by the tests of the
//! explicit pairs ([`super::Dop853`], [`super::Verner65`]).
//!
//! Orders are measured by halving: with errors `e(h)` and `e(h/2)`, `p = log2(e(h) / e(h/2))`.
//! The stability function of a one-step method is `R(z) = x1 / x0` for `x' = z x`, `h = 1`.

use super::{Method, StepRequest};
use crate::{System, Tolerances};

/// Harmonic oscillator `x'' = -x` as a rotation in the plane.
pub struct Rotation;
impl System<2> for Rotation {
    fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        dx[0] = x[1];
        dx[1] = -x[0];
    }
}
/// The solution of [`Rotation`] through `(1, 0)`.
pub fn rotation_exact(t: f64) -> [f64; 2] {
    [t.cos(), -t.sin()]
}

/// Kepler problem on the circular orbit (nonlinear; exact solution a rotation).
pub struct Kepler;
impl System<4> for Kepler {
    fn rhs(&self, _t: f64, x: &[f64; 4], dx: &mut [f64; 4]) {
        let r3 = (x[0] * x[0] + x[1] * x[1]).powf(1.5);
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = -x[0] / r3;
        dx[3] = -x[1] / r3;
    }
}
/// The circular orbit of [`Kepler`].
pub fn kepler_exact(t: f64) -> [f64; 4] {
    [t.cos(), t.sin(), -t.sin(), t.cos()]
}

/// Scalar, nonlinear and non-autonomous: `x' = x^2 cos t`, `x = 1 / (3 - sin t)`.
pub struct Riccati;
impl System<1> for Riccati {
    fn rhs(&self, t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
        dx[0] = x[0] * x[0] * t.cos();
    }
}
/// The solution of [`Riccati`].
pub fn riccati_exact(t: f64) -> [f64; 1] {
    [1.0 / (3.0 - t.sin())]
}

/// `x' = lambda x`.
pub struct Linear(pub f64);
impl System<1> for Linear {
    fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
        dx[0] = self.0 * x[0];
    }
}

/// `x' = x` that turns NaN past `x = 1.5`.
pub struct Blowup;
impl System<1> for Blowup {
    fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
        dx[0] = if x[0] > 1.5 { f64::NAN } else { x[0] };
    }
}

/// Max-norm distance.
pub fn maxdiff<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    (0..N).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

/// The order `log2(e_coarse / e_fine)` measured from halving the step.
pub fn order(e_coarse: f64, e_fine: f64) -> f64 {
    (e_coarse / e_fine).log2()
}

/// Fixed-step integration with `m` from the exact state at `t0` to `t0 + n h`; returns the
/// max-norm global error.
pub fn global_error<const N: usize, M: Method<N>, S: System<N>>(
    mut m: M,
    sys: &S,
    exact: fn(f64) -> [f64; N],
    t0: f64,
    tend: f64,
    n: usize,
) -> f64 {
    let tol = Tolerances::new(0.0, 1.0);
    let h = (tend - t0) / n as f64;
    let mut x = exact(t0);
    let mut fx = [0.0; N];
    sys.rhs(t0, &x, &mut fx);
    for i in 0..n {
        let t = t0 + i as f64 * h;
        let a = m
            .attempt(sys, &StepRequest::new(t, &x, &fx, h, &tol))
            .unwrap();
        x = a.x1;
        fx = a.f1;
    }
    maxdiff(&x, &exact(tend))
}

/// The global order measured from `n` and `2 n` fixed steps over `[0, tend]` with fresh methods
/// from `new` ([`global_error`], [`order`]).
pub fn global_order<const N: usize, M: Method<N>, S: System<N>>(
    new: fn() -> M,
    sys: &S,
    exact: fn(f64) -> [f64; N],
    tend: f64,
    n: usize,
) -> f64 {
    order(
        global_error(new(), sys, exact, 0.0, tend, n),
        global_error(new(), sys, exact, 0.0, tend, 2 * n),
    )
}

/// One step of size `h` with `m` from the exact state at `t0`: (local error of x1,
/// error-estimate norm with unit absolute tolerance, max dense-output error over a theta grid);
/// asserts that [`Method::dense_component`] agrees with [`Method::dense`] bit for bit.
pub fn local<const N: usize, M: Method<N>, S: System<N>>(
    mut m: M,
    sys: &S,
    exact: fn(f64) -> [f64; N],
    t0: f64,
    h: f64,
) -> (f64, f64, f64) {
    let tol = Tolerances::new(0.0, 1.0);
    let x = exact(t0);
    let mut fx = [0.0; N];
    sys.rhs(t0, &x, &mut fx);
    let a = m
        .attempt(sys, &StepRequest::new(t0, &x, &fx, h, &tol))
        .unwrap();
    m.prepare_dense(sys);
    let mut dense_err: f64 = 0.0;
    let mut u = [0.0; N];
    for j in 0..=40 {
        let theta = j as f64 / 40.0;
        m.dense(theta, &mut u);
        for (k, uk) in u.iter().enumerate() {
            let one = m.dense_component(theta, k);
            assert_eq!(
                one.to_bits(),
                uk.to_bits(),
                "component {k} at theta {theta}"
            );
        }
        dense_err = dense_err.max(maxdiff(&u, &exact(t0 + theta * h)));
    }
    (maxdiff(&a.x1, &exact(t0 + h)), a.error, dense_err)
}

/// `R(z) = x1 / x0` for `x' = z x`, `h = 1`, through `m`.
pub fn stability_function<M: Method<1>>(mut m: M, z: f64) -> f64 {
    let a = m
        .attempt(
            &Linear(z),
            &StepRequest::new(0.0, &[1.0], &[z], 1.0, &Tolerances::default()),
        )
        .unwrap();
    a.x1[0]
}

/// The leading `s x s` block of a tableau `a`, row by row (for the order conditions).
pub fn tableau<const S: usize>(a: &[[f64; S]; S], s: usize) -> Vec<Vec<f64>> {
    (0..s).map(|i| a[i][..s].to_vec()).collect()
}

/// Asserts `sum_j a_ij = c_i` for every row (to `1e-14`).
pub fn assert_row_sums<const S: usize>(a: &[[f64; S]; S], c: &[f64; S]) {
    for i in 0..S {
        let s: f64 = a[i].iter().sum();
        assert!((s - c[i]).abs() < 1e-14, "row {i}: {s} vs {}", c[i]);
    }
}

/// The identity matrix: as stages `k_i = e_i` (with `h = 1`, `x0 = 0`) the dense output of a
/// pair is its weights `b_i(theta)`.
pub fn unit_stages<const S: usize>() -> [[f64; S]; S] {
    let mut k = [[0.0; S]; S];
    for (i, ki) in k.iter_mut().enumerate() {
        ki[i] = 1.0;
    }
    k
}

/// [`Method::dense`] at `theta` as a value.
pub fn dense_at<const N: usize, M: Method<N>>(m: &M, theta: f64) -> [f64; N] {
    let mut out = [0.0; N];
    m.dense(theta, &mut out);
    out
}
