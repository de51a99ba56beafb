//! Verner's eight-stage explicit Runge-Kutta pair of orders 6 and 5 (the DVERK pair).
//!
//! # The pair
//!
//! The tableau is the one of Verner (1978), *Explicit Runge-Kutta methods with estimates of the
//! local truncation error*, SIAM J. Numer. Anal. 15, 772-790, as implemented in the code DVERK of
//! Hull, Enright & Jackson (1976, University of Toronto TR 100; the IMSL routine of the same name),
//! which is the integrator Knudsen, Feldberg & True (1992) used for the wheelset equations (1)-(14).
//! Abscissae `c = (0, 1/6, 4/15, 2/3, 5/6, 1, 1/15, 1)`. With stages
//! `k_i = f(t + c_i h, x + h sum_j a_ij k_j)` the step is
//!
//! `x1 = x + h sum_i b_i k_i` with the order-6 weights `b` (local extrapolation), and the local
//! error estimate is `x1 - x1^ = h sum_i (b_i - b^_i) k_i`, where `b^` are the order-5 weights.
//! The controller exponent is therefore `q = 5 + 1 = 6`.
//!
//! The coefficients were transcribed from DVERK and are checked in the tests against every
//! rooted-tree order condition (Butcher; Hairer, Norsett & Wanner, *Solving ODEs I*, II.2):
//! `b` satisfies all 37 conditions of order <= 6 and violates some of order 7, `b^` satisfies
//! the 17 conditions of order <= 5 and violates some of order 6.
//!
//! # Continuous extension (derived for this crate)
//!
//! DVERK itself has no dense output here, and the interpolant of Enright, Jackson, Norsett &
//! Thomsen (1986) was not available to transcribe, so a C^1 continuous extension of order 5 was
//! derived for this crate (with exact rational arithmetic in sympy) from the continuous order
//! conditions (*Solving ODEs I*, II.6):
//!
//! `u(theta) = x + h sum_{i=1}^{10} b_i(theta) k_i`, `b_i(theta) = sum_{m=1}^{5} B_im theta^m`,
//!
//! using the eight stages, the FSAL stage `k_9 = f(t + h, x1)` (row `a_9j = b_j`), and one extra
//! stage `k_10` at `c_10 = 1/2` with row `a_10 = (43/512, 0, 2125/5632, 11/256, 0, -3/704)` (stage
//! order 4: `sum_j a_10,j Phi_j(t) = c_10^|t| / gamma(t)` for all trees of order <= 4). The
//! nine-stage system (without `k_10`) admits continuous order 4 only. The polynomial weights
//! satisfy
//! - `sum_i b_i(theta) Phi_i(t) = theta^|t| / gamma(t)` for all 17 trees `t` of order <= 5;
//! - `b(1) = b` (the extension ends at `x1`), `b'(0) = e_1` and `b'(1) = e_9` (its derivative is
//!   `f` at both ends, so consecutive steps join C^1);
//! - the two remaining free parameters minimise `int_0^1 sum_{|t|=6} (sum_i b_i(theta) Phi_i(t)
//!   - theta^6/gamma(t))^2 dtheta`, the principal error of the extension (its maximum over
//!   `theta` of the 2-norm over the 20 trees of order 6 is `1.21e-3`, against `7.6e-4` for the
//!   embedded order-5 formula at `theta = 1`).
//!
//! The dense output costs one right-hand-side evaluation per step, spent only when
//! [`Method::prepare_dense`] is called.
//!
//! # Stiffness detection and stability
//!
//! Stages 6 and 8 share the abscissa `c = 1`, so `||k_8 - k_6|| / ||Y_8 - Y_6||` (Euclidean norms
//! of the stage derivatives and stage values) estimates the spectral radius of the Jacobian along
//! the step; `h` times it is returned by [`Method::stiffness_estimate`] (Hairer & Wanner, *Solving
//! ODEs II*, IV.2, as in DOPRI5/DOP853). The stability function of the order-6 solution is
//! `R(z) = sum_{k=0}^{6} z^k/k! + z^7/5400` (degree 7); on the negative real axis `|R(z)| <= 1`
//! exactly for `z` in `[-STABILITY_BOUNDARY, 0]` with `STABILITY_BOUNDARY = 4.0647774412444623`
//! (where `R = -1`). An explicit step is stability-limited when `h rho` approaches this value.

use super::tableau::{LastStep, combine, stage, unrolled, weighted_sum};
use super::{AttemptResult, Evaluations, Family, Method, StepRequest};
use crate::System;

/// Number of stages of the step proper.
const STAGES: usize = 8;
/// Stages including the FSAL stage `f(t + h, x1)` (index 8) and the dense-output stage (index 9).
const ALL: usize = 10;
// The `unrolled!` stage list below (1..=7) is written for these sizes.
const _: () = assert!(STAGES == 8 && ALL == 10);

/// Degree of the dense-output polynomials.
const DEG: usize = 5;

/// Real stability interval boundary `beta` of the order-6 solution: `|R(z)| <= 1` for real `z` in
/// `[-beta, 0]`, `R(-beta) = -1` (root of `R(z) + 1` computed to 30 digits with sympy).
pub const STABILITY_BOUNDARY: f64 = 4.064_777_441_244_462;

/// Abscissae; `C[8] = 1` is the FSAL stage and `C[9] = 1/2` the dense-output stage.
const C: [f64; ALL] = [
    0.0,
    1.0 / 6.0,
    4.0 / 15.0,
    2.0 / 3.0,
    5.0 / 6.0,
    1.0,
    1.0 / 15.0,
    1.0,
    1.0,
    0.5,
];

/// Coefficients `a_ij` (row `i` uses stages `j < i`); row 8 holds the order-6 weights (FSAL
/// stage), row 9 the dense-output stage.
const A: [[f64; ALL]; ALL] = {
    let mut a = [[0.0; ALL]; ALL];
    a[1][0] = 1.0 / 6.0;
    a[2][0] = 4.0 / 75.0;
    a[2][1] = 16.0 / 75.0;
    a[3][0] = 5.0 / 6.0;
    a[3][1] = -8.0 / 3.0;
    a[3][2] = 5.0 / 2.0;
    a[4][0] = -165.0 / 64.0;
    a[4][1] = 55.0 / 6.0;
    a[4][2] = -425.0 / 64.0;
    a[4][3] = 85.0 / 96.0;
    a[5][0] = 12.0 / 5.0;
    a[5][1] = -8.0;
    a[5][2] = 4015.0 / 612.0;
    a[5][3] = -11.0 / 36.0;
    a[5][4] = 88.0 / 255.0;
    a[6][0] = -8263.0 / 15000.0;
    a[6][1] = 124.0 / 75.0;
    a[6][2] = -643.0 / 680.0;
    a[6][3] = -81.0 / 250.0;
    a[6][4] = 2484.0 / 10625.0;
    a[7][0] = 3501.0 / 1720.0;
    a[7][1] = -300.0 / 43.0;
    a[7][2] = 297275.0 / 52632.0;
    a[7][3] = -319.0 / 2322.0;
    a[7][4] = 24068.0 / 84065.0;
    a[7][6] = 3850.0 / 26703.0;
    let mut j = 0;
    while j < STAGES {
        a[8][j] = B[j];
        j += 1;
    }
    a[9][0] = 43.0 / 512.0;
    a[9][2] = 2125.0 / 5632.0;
    a[9][3] = 11.0 / 256.0;
    a[9][5] = -3.0 / 704.0;
    a
};

/// Order-6 weights (propagated).
const B: [f64; STAGES] = [
    3.0 / 40.0,
    0.0,
    875.0 / 2244.0,
    23.0 / 72.0,
    264.0 / 1955.0,
    0.0,
    125.0 / 11592.0,
    43.0 / 616.0,
];

/// Order-5 weights (embedded, for the error estimate only).
const BHAT: [f64; STAGES] = [
    13.0 / 160.0,
    0.0,
    2375.0 / 5984.0,
    5.0 / 16.0,
    12.0 / 85.0,
    3.0 / 44.0,
    0.0,
    0.0,
];

/// Error weights `b - b^`.
const E: [f64; STAGES] = {
    let mut e = [0.0; STAGES];
    let mut j = 0;
    while j < STAGES {
        e[j] = B[j] - BHAT[j];
        j += 1;
    }
    e
};

/// Dense-output weights: `b_i(theta) = sum_m BD[i][m] theta^(m+1)` (derived for this crate, see
/// the module documentation).
const BD: [[f64; DEG]; ALL] = [
    [
        1.0,
        -8899591.0 / 2135760.0,
        16721567.0 / 2135760.0,
        -14486491.0 / 2135760.0,
        142089.0 / 64720.0,
    ],
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [
        0.0,
        2077842625.0 / 239632272.0,
        -6025692125.0 / 239632272.0,
        6285053875.0 / 239632272.0,
        -67992875.0 / 7261584.0,
    ],
    [
        0.0,
        5962921.0 / 1922184.0,
        -24196727.0 / 1922184.0,
        16787423.0 / 961092.0,
        -446273.0 / 58248.0,
    ],
    [
        0.0,
        13165792.0 / 17397545.0,
        -73396184.0 / 17397545.0,
        119041672.0 / 17397545.0,
        -5132904.0 / 1581595.0,
    ],
    [
        0.0,
        177389.0 / 195778.0,
        -364513.0 / 195778.0,
        196859.0 / 195778.0,
        -885.0 / 17798.0,
    ],
    [
        0.0,
        24546125.0 / 154735812.0,
        -81246625.0 / 154735812.0,
        194395375.0 / 309471624.0,
        -1176625.0 / 4688964.0,
    ],
    [
        0.0,
        -7627727.0 / 8222676.0,
        4194349.0 / 8222676.0,
        34728821.0 / 16445352.0,
        -404759.0 / 249172.0,
    ],
    [0.0, -1.0 / 2.0, 4.0, -15.0 / 2.0, 4.0],
    [0.0, -8.0, 32.0, -40.0, 16.0],
];

/// [`BD`] transposed: `BD_T[m][i] = BD[i][m]`, the weights of `theta^(m+1)` by stage.
const BD_T: [[f64; ALL]; DEG] = {
    let mut t = [[0.0; ALL]; DEG];
    let mut i = 0;
    while i < ALL {
        let mut m = 0;
        while m < DEG {
            t[m][i] = BD[i][m];
            m += 1;
        }
        i += 1;
    }
    t
};

/// Verner's 6(5) pair (DVERK; Verner 1978, Hull, Enright & Jackson 1976) with local
/// extrapolation: eight stages at `c = (0, 1/6, 4/15, 2/3, 5/6, 1, 1/15, 1)`, the order-6
/// solution is propagated and `x1 - x1^` (order-5 solution) is the error estimate
/// (controller exponent 6).
///
/// Dense output: a C^1 continuous extension of order 5 derived for this crate from the
/// continuous order conditions, using the FSAL stage `f(t + h, x1)` and one extra stage at
/// `c = 1/2`. Stiffness estimate: `h ||k_8 - k_6|| / ||Y_8 - Y_6||` (stages 6 and 8 both have
/// `c = 1`). Linearly stable for real `h lambda` in `[-4.0648, 0]`
/// ([`Verner65::STABILITY_BOUNDARY`]).
///
/// All stage storage is inline (`[[f64; N]; 10]`); a step costs 8 right-hand-side evaluations
/// (7 stages plus `f(t + h, x1)`), the dense output one more.
#[derive(Debug, Clone)]
pub struct Verner65<const N: usize> {
    /// Stages `k_1..k_8`, the FSAL stage `f(t + h, x1)` and the dense-output stage.
    k: [[f64; N]; ALL],
    /// Coefficients `q_m = h sum_i BD[i][m] k_i` of `u(theta) = x0 + sum_m q_m theta^(m+1)`.
    q: [[f64; N]; DEG],
    /// The last attempted step.
    last: LastStep<N>,
}

impl<const N: usize> Verner65<N> {
    /// Real stability interval boundary: the step is linearly stable on `x' = lambda x` for real
    /// `h lambda` in `[-STABILITY_BOUNDARY, 0]`.
    pub const STABILITY_BOUNDARY: f64 = STABILITY_BOUNDARY;

    /// A fresh method with zeroed counters.
    pub fn new() -> Self {
        Self {
            k: [[0.0; N]; ALL],
            q: [[0.0; N]; DEG],
            last: LastStep::new(),
        }
    }

    /// Fills `q` from the stored stages (all ten must be present).
    fn build_dense(&mut self) {
        for m in 0..DEG {
            let s = weighted_sum(&BD_T[m], &self.k);
            for n in 0..N {
                self.q[m][n] = self.last.h * s[n];
            }
        }
        self.last.dense_ready = true;
    }

    /// Component `n` of the continuous extension at `theta` (the cubic Hermite interpolant
    /// before the dense stages exist).
    #[inline]
    fn interpolant(&self, theta: f64, n: usize) -> f64 {
        if self.last.dense_ready {
            let mut p = self.q[DEG - 1][n];
            for m in (0..DEG - 1).rev() {
                p = p * theta + self.q[m][n];
            }
            self.last.x0[n] + theta * p
        } else {
            self.last.hermite(theta, n, self.k[0][n], self.k[8][n])
        }
    }
}

impl<const N: usize> Default for Verner65<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Method<N> for Verner65<N> {
    fn name(&self) -> &'static str {
        "verner65"
    }

    fn error_exponent(&self) -> f64 {
        6.0
    }

    fn attempt<S: System<N>>(&mut self, sys: &S, at: &StepRequest<'_, N>) -> AttemptResult<N> {
        let StepRequest { t, x, fx, h, tol } = *at;
        self.last.begin(t, x, h);
        self.k[0] = *fx;
        let mut y6 = *x;
        let mut y8 = *x;
        unrolled!(i in [1 2 3 4 5 6 7] {
            let y = stage(sys, (t, C[i], h), x, &A[i][..i], &mut self.k[..=i]);
            if i == 5 {
                y6 = y;
            } else if i == 7 {
                y8 = y;
            }
        });
        self.last.evals.rhs += (STAGES - 1) as u64;
        let x1 = combine(x, h, &B, &self.k[..STAGES]);
        let mut err = weighted_sum(&E, &self.k[..STAGES]);
        for e in &mut err {
            *e *= h;
        }
        let mut f1 = [0.0; N];
        sys.rhs(t + h, &x1, &mut f1);
        self.last.evals.rhs += 1;
        self.k[8] = f1;
        let error = tol.norm(&err, x, &x1);
        let stiff = (&self.k[7], &self.k[5]);
        self.last.finish(x1, f1, error, true, stiff, (&y8, &y6))
    }

    fn prepare_dense<S: System<N>>(&mut self, sys: &S) {
        if !self.last.needs_dense() {
            return;
        }
        let (t0, h) = (self.last.t0, self.last.h);
        stage(sys, (t0, C[9], h), &self.last.x0, &A[9][..9], &mut self.k);
        self.last.evals.rhs += 1;
        self.build_dense();
    }

    /// The order-5 extension; before [`Method::prepare_dense`] (a driver bug, caught by a debug
    /// assertion) it falls back to the cubic Hermite interpolant of `x0, f0, x1, f1`.
    fn dense(&self, theta: f64, out: &mut [f64; N]) {
        if let Some(end) = self.last.endpoint(theta) {
            *out = *end;
            return;
        }
        debug_assert!(
            self.last.dense_ready,
            "Verner65::dense before prepare_dense"
        );
        for (n, v) in out.iter_mut().enumerate() {
            *v = self.interpolant(theta, n);
        }
    }

    fn dense_component(&self, theta: f64, k: usize) -> f64 {
        if let Some(end) = self.last.endpoint(theta) {
            return end[k];
        }
        debug_assert!(
            self.last.dense_ready,
            "Verner65::dense before prepare_dense"
        );
        self.interpolant(theta, k)
    }

    fn dense_order(&self) -> usize {
        5
    }

    fn stiffness_estimate(&self) -> Option<f64> {
        self.last.stiffness
    }

    fn reset(&mut self) {
        self.last.reset();
    }

    fn family(&self) -> Family {
        Family::Explicit
    }

    fn evaluations(&self) -> Evaluations {
        self.last.evals
    }
}

/// Rooted trees and elementary weights for checking Runge-Kutta order conditions in tests
/// (Butcher; Hairer, Norsett & Wanner, *Solving ODEs I*, II.2).
#[cfg(test)]
pub(super) mod butcher {
    /// All rooted trees up to a given order, each as `(order, children)`, children indexing
    /// earlier trees in nondecreasing order (one canonical representative per tree).
    pub struct Trees {
        /// Order `|t|` of each tree.
        pub order: Vec<usize>,
        /// Children of each tree.
        pub children: Vec<Vec<usize>>,
        /// Density `gamma(t)`.
        pub gamma: Vec<f64>,
    }

    impl Trees {
        /// Every rooted tree with at most `p` vertices.
        pub fn up_to(p: usize) -> Self {
            let mut tr = Trees {
                order: vec![1],
                children: vec![vec![]],
                gamma: vec![1.0],
            };
            for n in 2..=p {
                let known = tr.order.len();
                let mut found = Vec::new();
                let mut cur = Vec::new();
                Self::multisets(&tr.order[..known], n - 1, 0, &mut cur, &mut found);
                for ch in found {
                    let g = n as f64 * ch.iter().map(|&c| tr.gamma[c]).product::<f64>();
                    tr.order.push(n);
                    tr.children.push(ch);
                    tr.gamma.push(g);
                }
            }
            tr
        }

        fn multisets(
            order: &[usize],
            rem: usize,
            start: usize,
            cur: &mut Vec<usize>,
            out: &mut Vec<Vec<usize>>,
        ) {
            if rem == 0 {
                out.push(cur.clone());
                return;
            }
            for i in start..order.len() {
                if order[i] <= rem {
                    cur.push(i);
                    Self::multisets(order, rem - order[i], i, cur, out);
                    cur.pop();
                }
            }
        }

        /// Number of trees of order exactly `n`.
        pub fn count(&self, n: usize) -> usize {
            self.order.iter().filter(|&&o| o == n).count()
        }

        /// Stage vectors `Phi_i(t) = prod_children (A Phi(child))_i` for every tree, for the
        /// tableau `a` (`s x s`, explicit or not).
        pub fn phi(&self, a: &[Vec<f64>]) -> Vec<Vec<f64>> {
            let s = a.len();
            let mut phi: Vec<Vec<f64>> = Vec::with_capacity(self.order.len());
            for ch in &self.children {
                let mut v = vec![1.0; s];
                for &c in ch {
                    for i in 0..s {
                        let w: f64 = (0..s).map(|j| a[i][j] * phi[c][j]).sum();
                        v[i] *= w;
                    }
                }
                phi.push(v);
            }
            phi
        }

        /// Largest residual `|sum_i b_i(theta) Phi_i(t) - theta^|t| / gamma(t)|` over the trees of
        /// order exactly `n`, given the weights `b` at `theta` (`theta = 1` for the step itself).
        pub fn residual(&self, phi: &[Vec<f64>], b: &[f64], theta: f64, n: usize) -> f64 {
            let mut worst: f64 = 0.0;
            for t in 0..self.order.len() {
                if self.order[t] != n {
                    continue;
                }
                let lhs: f64 = b.iter().zip(&phi[t]).map(|(x, y)| x * y).sum();
                let rhs = theta.powi(n as i32) / self.gamma[t];
                worst = worst.max((lhs - rhs).abs());
            }
            worst
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::problems::*;
    use super::butcher::Trees;
    use super::*;
    use crate::Tolerances;
    use crate::method::AttemptFailure;

    #[test]
    fn tree_counts() {
        let tr = Trees::up_to(8);
        let counts: Vec<usize> = (1..=8).map(|n| tr.count(n)).collect();
        assert_eq!(counts, vec![1, 1, 2, 4, 9, 20, 48, 115]);
    }

    #[test]
    fn row_sums_equal_abscissae() {
        assert_row_sums(&A, &C);
    }

    #[test]
    fn order_conditions_of_the_pair() {
        let tr = Trees::up_to(7);
        let phi = tr.phi(&tableau(&A, STAGES));
        for n in 1..=6 {
            let r = tr.residual(&phi, &B, 1.0, n);
            assert!(
                r < 1e-13,
                "order-6 weights, trees of order {n}: residual {r}"
            );
        }
        assert!(tr.residual(&phi, &B, 1.0, 7) > 1e-5, "b is not of order 7");
        for n in 1..=5 {
            let r = tr.residual(&phi, &BHAT, 1.0, n);
            assert!(
                r < 1e-13,
                "order-5 weights, trees of order {n}: residual {r}"
            );
        }
        assert!(
            tr.residual(&phi, &BHAT, 1.0, 6) > 1e-4,
            "b^ is not of order 6"
        );
    }

    #[test]
    fn dense_stage_has_stage_order_four() {
        let tr = Trees::up_to(5);
        let phi = tr.phi(&tableau(&A, ALL));
        for n in 1..=4 {
            let r = tr.residual(&phi, &A[9], C[9], n);
            assert!(r < 1e-14, "stage 10, trees of order {n}: {r}");
        }
        assert!(tr.residual(&phi, &A[9], C[9], 5) > 1e-5);
    }

    /// The weights `b_i(theta)` read off the implementation itself: with `h = 1`, `x0 = 0` and
    /// stage `i` equal to the unit vector `e_i`, the dense output is `b(theta)`.
    fn dense_weights(theta: f64) -> [f64; ALL] {
        let mut m = Verner65::<ALL>::new();
        m.last.unit_step(&B);
        m.k = unit_stages();
        m.build_dense();
        dense_at(&m, theta)
    }

    #[test]
    fn continuous_order_conditions() {
        let tr = Trees::up_to(6);
        let phi = tr.phi(&tableau(&A, ALL));
        for j in 0..=10 {
            let theta = j as f64 / 10.0;
            let b = dense_weights(theta);
            for n in 1..=5 {
                let r = tr.residual(&phi, &b, theta, n);
                assert!(r < 1e-13, "theta {theta}, trees of order {n}: residual {r}");
            }
        }
        assert!(tr.residual(&phi, &dense_weights(0.5), 0.5, 6) > 1e-6);
        // Ends: b(0) = 0, b(1) = (b, 0, 0); derivatives e_1 at 0 and e_9 at 1 (C^1 joins).
        let b0 = dense_weights(0.0);
        let b1 = dense_weights(1.0 - 1e-15);
        for i in 0..ALL {
            assert!(b0[i].abs() < 1e-15);
            let bi = if i < STAGES { B[i] } else { 0.0 };
            assert!((b1[i] - bi).abs() < 1e-12, "b_{i}(1) = {} vs {bi}", b1[i]);
            let d0 = BD[i][0];
            let d1: f64 = (0..DEG).map(|m| (m + 1) as f64 * BD[i][m]).sum();
            let e0 = if i == 0 { 1.0 } else { 0.0 };
            let e1 = if i == 8 { 1.0 } else { 0.0 };
            assert!((d0 - e0).abs() < 1e-15, "b_{i}'(0) = {d0}");
            assert!((d1 - e1).abs() < 1e-12, "b_{i}'(1) = {d1}");
        }
    }

    #[test]
    fn global_order_six() {
        let cases = [
            (
                "rotation",
                global_order(Verner65::new, &Rotation, rotation_exact, 10.0, 40),
            ),
            (
                "kepler",
                global_order(Verner65::new, &Kepler, kepler_exact, 10.0, 80),
            ),
            (
                "riccati",
                global_order(Verner65::new, &Riccati, riccati_exact, 10.0, 40),
            ),
        ];
        for (name, p) in cases {
            eprintln!("verner65 {name}: global order {p:.3}");
            assert!((p - 6.0).abs() < 0.3, "{name}: measured global order {p}");
        }
    }

    #[test]
    fn local_orders_of_step_estimate_and_dense_output() {
        fn check<const N: usize, S: System<N>>(
            name: &str,
            sys: &S,
            exact: fn(f64) -> [f64; N],
            t0: f64,
            h: f64,
        ) {
            let (l1, e1, d1) = local(Verner65::new(), sys, exact, t0, h);
            let (l2, e2, d2) = local(Verner65::new(), sys, exact, t0, h / 2.0);
            let (pl, pe, pd) = (order(l1, l2), order(e1, e2), order(d1, d2));
            eprintln!("verner65 {name}: local {pl:.3}, estimate {pe:.3}, dense {pd:.3}");
            // Local error of the order-6 step is O(h^7).
            assert!((pl - 7.0).abs() < 0.4, "{name}: local order {pl}");
            // The estimate x1 - x1^ is the local error of the order-5 formula, O(h^6).
            assert!((pe - 6.0).abs() < 0.3, "{name}: estimate order {pe}");
            // Dense output of order 5: max error over the step O(h^6).
            assert!((pd - 6.0).abs() < 0.3, "{name}: dense order {pd}");
        }
        check("kepler", &Kepler, kepler_exact, 0.3, 0.25);
        check("riccati", &Riccati, riccati_exact, 0.3, 0.25);
        check("rotation", &Rotation, rotation_exact, 0.3, 0.25);
    }

    #[test]
    fn stiffness_estimate_is_h_lambda() {
        let lambda = -1000.0;
        let sys = Linear(lambda);
        let tol = Tolerances::default();
        for h in [1e-4, 1e-3, 3e-3] {
            let mut m = Verner65::<1>::new();
            let x = [1.0];
            let fx = [lambda];
            m.attempt(&sys, &StepRequest::new(0.0, &x, &fx, h, &tol))
                .unwrap();
            let est = m.stiffness_estimate().unwrap();
            assert!(
                (est - h * lambda.abs()).abs() < 1e-9 * h * lambda.abs(),
                "h {h}: {est}"
            );
        }
    }

    #[test]
    fn stability_boundary() {
        let beta = Verner65::<1>::STABILITY_BOUNDARY;
        assert!((stability_function(Verner65::new(), -beta) + 1.0).abs() < 1e-12);
        assert!(stability_function(Verner65::new(), -beta * (1.0 + 1e-6)).abs() > 1.0);
        for j in 1..1000 {
            let z = -beta * j as f64 / 1000.0;
            assert!(
                stability_function(Verner65::new(), z).abs() < 1.0,
                "|R({z})| >= 1"
            );
        }
    }

    #[test]
    fn non_finite_is_reported() {
        let mut m = Verner65::<1>::new();
        let r = m.attempt(
            &Blowup,
            &StepRequest::new(0.0, &[1.0], &[1.0], 2.0, &Tolerances::default()),
        );
        assert_eq!(r.unwrap_err(), AttemptFailure::NonFinite);
    }

    #[test]
    fn evaluation_counts_and_idempotent_dense() {
        let mut m = Verner65::<2>::default();
        let tol = Tolerances::default();
        let x = rotation_exact(0.0);
        let mut fx = [0.0; 2];
        Rotation.rhs(0.0, &x, &mut fx);
        m.attempt(&Rotation, &StepRequest::new(0.0, &x, &fx, 0.1, &tol))
            .unwrap();
        assert_eq!(m.evaluations().rhs, 8);
        m.prepare_dense(&Rotation);
        m.prepare_dense(&Rotation);
        assert_eq!(m.evaluations().rhs, 9);
        let mut u = [0.0; 2];
        m.dense(0.0, &mut u);
        assert_eq!(u, x);
        m.reset();
        m.prepare_dense(&Rotation);
        assert_eq!(m.evaluations().rhs, 9);
    }
}
