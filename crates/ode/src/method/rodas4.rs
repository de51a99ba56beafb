//! RODAS: a stiffly accurate, L-stable Rosenbrock method of order 4 with an embedded method
//! of order 3 and a continuous extension of order 3 (Hairer & Wanner, *Solving Ordinary
//! Differential Equations II*, 2nd ed., Springer 1996, section VI.4, Table 4.2 and the
//! implementation of section VI.7; coefficients as in Hairer's Fortran code `rodas.f`,
//! subroutine `ROCOE`, `METH = 1`).
//!
//! With `J = df/dx (t0, x0)`, `f_t = df/dt (t0, x0)` and `gamma = 1/4`, one step of size `h`
//! solves six linear systems with the same matrix
//!
//! ```text
//! (I / (h gamma) - J) u_i = f(t0 + c_i h, x0 + sum_{j<i} a_ij u_j) + sum_{j<i} (c_ij / h) u_j
//!                           + h d_i f_t,                                   i = 1..6,
//! ```
//!
//! (the "u-form" (7.3') of section VI.7, `u_i = sum_j gamma_ij k_j`, which needs no
//! matrix-vector products). The method is stiffly accurate: stage 5 is the embedded solution
//! `x0 + sum_{j<=4} a_5j u_j + u_5` (order 3), stage 6 evaluates at that point and
//! `x1 = x0 + sum_{j<=4} a_5j u_j + u_5 + u_6` (order 4), so the local error estimate is
//! `u_6` itself. Both end points sit at `c = 1`. The coefficients were checked against the
//! Rosenbrock order conditions of Table VII.7.1 (through order 4 for `x1`, order 3 for the
//! embedded solution) in double precision before transcription; the tests measure the orders.
//!
//! Dense output (Hairer's `CONTRO` for RODAS, order 3: its error over a step is `O(h^4)`):
//! `x(t0 + theta h) = (1 - theta) x0 + theta (x1 + (1 - theta) (q2 + theta q3))` with
//! `q2 = sum_j d2j u_j`, `q3 = sum_j d3j u_j` (`j = 1..5`).
//!
//! Jacobian and LU reuse: the Jacobian (and `f_t`) is kept for a retried step from the same
//! `(t0, x0)` (compared exactly), so a rejected step costs a new LU of `I/(h gamma) - J` only;
//! a retry with the same `h` also keeps the LU. [`Method::reset`] drops both (a kink or a new
//! system). The time derivative `f_t` is a central difference with step
//! `eps^(1/3) max(|t|, 1)` (two right-hand sides per new Jacobian), skipped (`f_t = 0`) for
//! systems that declare themselves autonomous ([`System::autonomous`]) or are declared so with
//! [`Rodas4::with_autonomous`].
//!
//! Requirements and storage: the method needs the system's analytic Jacobian
//! ([`System::has_analytic_jacobian`]; [`crate::Integrator::new`] refuses it otherwise), and
//! keeps its `N x N` matrices (the Jacobian, the LU factors of `I/(h gamma) - J` and the
//! workspaces of the spectral-radius bound) on the heap, allocated once by [`Rodas4::new`]:
//! a step allocates nothing, and its stack use is a few vectors of `N`.
//!
//! Evaluation counts: every call of `System::rhs` made here, every call of
//! `System::jacobian` (the right-hand sides a finite-difference default Jacobian spends
//! internally are not visible here and not counted), every LU factorisation.

use std::cell::RefCell;

use super::{Attempt, AttemptFailure, AttemptResult, Evaluations, Family, Method, StepRequest};
use crate::System;
use crate::linalg::{lu_in_place, lu_solve, spectral_radius_bound_corner, zero_matrix};

/// Diagonal coefficient `gamma` of RODAS.
const GAMMA: f64 = 0.25;

/// Abscissae `c_i` (stages 5 and 6 at `c = 1`).
const C: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];

/// `d_i = sum_j gamma_ij`, the weights of `h f_t` (zero for the last two stages).
const D: [f64; 6] = [0.25, -0.1043, 0.1035, -0.362_000_000_000_002_3e-1, 0.0, 0.0];

/// Stage coefficients `a_ij` of the u-form (row 6 = row 5 plus `a_65 = 1`: stiff accuracy).
const A: [[f64; 5]; 6] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1.544, 0.0, 0.0, 0.0, 0.0],
    [
        0.946_678_528_081_582_6,
        0.255_701_169_898_328_4,
        0.0,
        0.0,
        0.0,
    ],
    [
        3.314_825_187_068_521,
        2.896_124_015_972_201,
        0.998_641_913_997_781_7,
        0.0,
        0.0,
    ],
    [
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
        0.0,
    ],
    [
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
        1.0,
    ],
];

/// Coefficients `c_ij` of the u-form (`C = diag(1/gamma) - Gamma^-1`), strictly lower.
const CC: [[f64; 5]; 6] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [-5.6688, 0.0, 0.0, 0.0, 0.0],
    [
        -2.430_093_356_833_875,
        -0.206_359_915_709_191_5,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.107_352_905_815_137_5,
        -9.594_562_251_023_355,
        -20.470_286_148_096_16,
        0.0,
        0.0,
    ],
    [
        7.496_443_313_967_647,
        -10.246_804_314_643_52,
        -33.999_903_528_199_05,
        11.708_908_932_061_6,
        0.0,
    ],
    [
        8.083_246_795_921_522,
        -7.981_132_988_064_893,
        -31.521_594_328_743_71,
        16.319_305_431_231_36,
        -6.058_818_238_834_054,
    ],
];

/// Dense-output coefficients `d2j` and `d3j` (Hairer's `D21..D25`, `D31..D35`).
const DENSE: [[f64; 5]; 2] = [
    [
        10.126_235_083_445_86,
        -7.487_995_877_610_167,
        -34.800_918_615_557_47,
        -7.992_771_707_568_823,
        1.025_137_723_295_662,
    ],
    [
        -0.676_280_339_280_125_3,
        6.087_714_651_680_015,
        16.430_843_208_924_78,
        24.767_225_114_183_86,
        -6.594_389_125_716_872,
    ],
];

/// Repeated squarings in the spectral-radius bound `||J^16||_inf^(1/16)`.
const RHO_SQUARINGS: u32 = 4;

/// An `N x N` matrix.
type Matrix<const N: usize> = [[f64; N]; N];

/// The RODAS Rosenbrock method (order 4(3), six stages, stiffly accurate, L-stable) with
/// Jacobian/LU reuse on rejected steps and a dense output of order 3.
///
/// The `N x N` matrices (the Jacobian, the LU factors and the two workspaces of the
/// spectral-radius bound) live on the heap, allocated once by [`Rodas4::new`]; a step
/// allocates nothing, and its stack use grows with `N` only (a few vectors of `N`), so the
/// method runs with large states (e.g. the variational equations of a 14-state system,
/// `N = 210`) on a thread with the default stack.
#[derive(Debug, Clone)]
pub struct Rodas4<const N: usize> {
    autonomous: bool,
    // Jacobian cache, valid for the key (t, x).
    jac: Box<Matrix<N>>,
    ft: [f64; N],
    jac_valid: bool,
    key_t: f64,
    key_x: [f64; N],
    // LU of I/(h gamma) - J for the step size lu_h (valid when lu_valid).
    lu: Box<Matrix<N>>,
    perm: [usize; N],
    lu_valid: bool,
    lu_h: f64,
    // Block structure of the last Jacobian (System::block_triangular): the leading block's
    // size n; its LU is then kept in the leading n x n corner of `lu` and `perm`.
    block: Option<usize>,
    // Workspaces of the spectral-radius bound (`&self` methods compute it).
    rho_work: RefCell<(Box<Matrix<N>>, Box<Matrix<N>>)>,
    // Last attempted step.
    has_step: bool,
    h: f64,
    x0: [f64; N],
    x1: [f64; N],
    q: [[f64; N]; 2],
    evals: Evaluations,
}

impl<const N: usize> Default for Rodas4<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Rodas4<N> {
    /// A RODAS integrator for non-autonomous systems (computes `df/dt` numerically).
    pub fn new() -> Self {
        Self {
            autonomous: false,
            jac: zero_matrix(),
            ft: [0.0; N],
            jac_valid: false,
            key_t: f64::NAN,
            key_x: [f64::NAN; N],
            lu: zero_matrix(),
            perm: [0; N],
            lu_valid: false,
            lu_h: f64::NAN,
            block: None,
            rho_work: RefCell::new((zero_matrix(), zero_matrix())),
            has_step: false,
            h: 0.0,
            x0: [0.0; N],
            x1: [0.0; N],
            q: [[0.0; N]; 2],
            evals: Evaluations::default(),
        }
    }

    /// Declares the system autonomous (`df/dt = 0`): saves the two right-hand sides per new
    /// Jacobian that the time derivative costs. Wrong results if the system depends on `t`.
    /// Not needed for a system whose [`System::autonomous`] is `true`.
    pub fn with_autonomous(mut self, autonomous: bool) -> Self {
        self.autonomous = autonomous;
        self.jac_valid = false;
        self
    }

    /// Whether the system was declared autonomous with [`Rodas4::with_autonomous`] (a system's
    /// own [`System::autonomous`] is read at each new Jacobian).
    pub fn is_autonomous(&self) -> bool {
        self.autonomous
    }

    /// Upper bound `||J^16||_inf^(1/16) >= rho(J)` on the spectral radius of the Jacobian used
    /// by the last attempted step (see [`crate::linalg::spectral_radius_bound`]), `None`
    /// before the first step or after [`Method::reset`]. For a block-triangular Jacobian
    /// ([`System::block_triangular`], the variational equations of an `n`-dimensional system)
    /// the bound is taken on the leading `n x n` block `M`, the base system's Jacobian: the
    /// diagonal blocks all equal `M`, so `rho(J) = rho(M)`, at `O(n^3)` per squaring instead of
    /// `O(N^3)`.
    pub fn spectral_radius_estimate(&self) -> Option<f64> {
        if !self.jac_valid {
            return None;
        }
        let mut work = self.rho_work.borrow_mut();
        let (b, sq) = &mut *work;
        let n = self.block.unwrap_or(N);
        let r = spectral_radius_bound_corner(&self.jac, n, RHO_SQUARINGS, (b, sq));
        r.is_finite().then_some(r)
    }

    /// Evaluates the Jacobian and `f_t` at `(t, x)` unless they are cached for that point.
    fn ensure_jacobian<S: System<N>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &[f64; N],
    ) -> Result<(), AttemptFailure> {
        if self.jac_valid && self.key_t == t && self.key_x == *x {
            return Ok(());
        }
        self.jac_valid = false;
        self.lu_valid = false;
        sys.jacobian(t, x, &mut self.jac);
        self.evals.jacobian += 1;
        self.block = sys
            .block_triangular()
            .filter(|&n| n > 0 && n * (n + 1) == N);
        if self.autonomous || sys.autonomous() {
            self.ft = [0.0; N];
        } else {
            let delta = f64::EPSILON.cbrt() * t.abs().max(1.0);
            let (tp, tm) = (t + delta, t - delta);
            let mut fp = [0.0; N];
            let mut fm = [0.0; N];
            sys.rhs(tp, x, &mut fp);
            sys.rhs(tm, x, &mut fm);
            self.evals.rhs += 2;
            let inv = 1.0 / (tp - tm);
            for i in 0..N {
                self.ft[i] = (fp[i] - fm[i]) * inv;
            }
        }
        let finite = self.jac.iter().flatten().all(|v| v.is_finite())
            && self.ft.iter().all(|v| v.is_finite());
        if !finite {
            return Err(AttemptFailure::NonFinite);
        }
        self.jac_valid = true;
        self.key_t = t;
        self.key_x = *x;
        Ok(())
    }

    /// Factorises `I/(h gamma) - J` into `lu` unless it is cached for this `h`.
    fn ensure_lu(&mut self, h: f64) -> Result<(), AttemptFailure> {
        if self.lu_valid && self.lu_h == h {
            return Ok(());
        }
        self.lu_valid = false;
        let diag = 1.0 / (h * GAMMA);
        if let Some(n) = self.block {
            self.evals.lu += 1;
            if !self.factor_block(n, diag) {
                return Err(AttemptFailure::SingularMatrix);
            }
            self.lu_valid = true;
            self.lu_h = h;
            return Ok(());
        }
        for (m, j) in self.lu.iter_mut().zip(self.jac.iter()) {
            for (mij, jij) in m.iter_mut().zip(j) {
                *mij = -jij;
            }
        }
        for i in 0..N {
            self.lu[i][i] += diag;
        }
        self.evals.lu += 1;
        if !lu_in_place(&mut self.lu, &mut self.perm) {
            return Err(AttemptFailure::SingularMatrix);
        }
        self.lu_valid = true;
        self.lu_h = h;
        Ok(())
    }
}

impl<const N: usize> Rodas4<N> {
    /// LU with partial pivoting of the leading `n x n` block of `I diag - J` into the leading
    /// corner of `lu` and `perm` (no allocation); `false` at a zero or non-finite pivot.
    fn factor_block(&mut self, n: usize, diag: f64) -> bool {
        for i in 0..n {
            for j in 0..n {
                self.lu[i][j] = -self.jac[i][j];
            }
            self.lu[i][i] += diag;
            self.perm[i] = i;
        }
        let a = &mut self.lu;
        for k in 0..n {
            let p = (k..n)
                .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
                .unwrap_or(k);
            let best = a[p][k].abs();
            if best == 0.0 || !best.is_finite() {
                return false;
            }
            if p != k {
                a.swap(p, k);
                self.perm.swap(p, k);
            }
            let piv = a[k][k];
            for i in k + 1..n {
                let l = a[i][k] / piv;
                a[i][k] = l;
                for c in k + 1..n {
                    a[i][c] -= l * a[k][c];
                }
            }
        }
        true
    }

    /// Solves `(I/(h gamma) - J) u = b` in place on `u[off..off + n]` with the block LU.
    fn solve_block_in_place(&self, n: usize, u: &mut [f64; N], off: usize) {
        let (a, perm) = (&self.lu, &self.perm);
        let mut y = [0.0; N];
        for i in 0..n {
            let mut s = u[off + perm[i]];
            for j in 0..i {
                s -= a[i][j] * y[j];
            }
            y[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = y[i];
            for j in i + 1..n {
                s -= a[i][j] * y[j];
            }
            y[i] = s / a[i][i];
        }
        u[off..off + n].copy_from_slice(&y[..n]);
    }

    /// Solves `(I/(h gamma) - J) u = b` with the factorisation of [`Rodas4::ensure_lu`]: for a
    /// block-triangular Jacobian (leading block `M`, coupling `H_j` in the first block
    /// column) by block forward substitution, `u_0 = M^-1 b_0`, `u_j = M^-1 (b_j + H_j u_0)`.
    fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let Some(n) = self.block else {
            return lu_solve(&self.lu, &self.perm, b);
        };
        let mut u = *b;
        self.solve_block_in_place(n, &mut u, 0);
        for blk in 1..N / n {
            for i in 0..n {
                let row = &self.jac[blk * n + i][..n];
                u[blk * n + i] += row.iter().zip(&u[..n]).map(|(h, z)| h * z).sum::<f64>();
            }
            self.solve_block_in_place(n, &mut u, blk * n);
        }
        u
    }
}

/// `acc_i += c v_i` for every component: the stage sums `x0 + sum_j a_ij u_j`,
/// `f + h d_i f_t + sum_j (c_ij / h) u_j` and the dense coefficients are accumulated one term
/// `j` at a time over all components (a fixed-length loop the compiler unrolls and
/// vectorises), which adds each component's terms in the same order as a sum over `j` per
/// component: the same result bit for bit.
#[inline]
fn add_scaled<const N: usize>(acc: &mut [f64; N], c: f64, v: &[f64; N]) {
    for (a, v) in acc.iter_mut().zip(v) {
        *a += c * v;
    }
}

impl<const N: usize> Method<N> for Rodas4<N> {
    fn name(&self) -> &'static str {
        "rodas4"
    }

    fn error_exponent(&self) -> f64 {
        4.0
    }

    fn attempt<S: System<N>>(&mut self, sys: &S, at: &StepRequest<'_, N>) -> AttemptResult<N> {
        let StepRequest { t, x, fx, h, tol } = *at;
        self.has_step = false;
        if !h.is_finite() || h == 0.0 {
            return Err(AttemptFailure::NonFinite);
        }
        self.ensure_jacobian(sys, t, x)?;
        self.ensure_lu(h)?;
        let inv_h = 1.0 / h;
        let mut u = [[0.0; N]; 6];
        let mut y = [0.0; N];
        let mut f = *fx;
        for s in 0..6 {
            if s > 0 {
                y = *x;
                for (a, uj) in A[s][..s].iter().zip(&u) {
                    add_scaled(&mut y, *a, uj);
                }
                sys.rhs(t + C[s] * h, &y, &mut f);
                self.evals.rhs += 1;
            }
            let mut b = f;
            add_scaled(&mut b, h * D[s], &self.ft);
            for (c, uj) in CC[s][..s].iter().zip(&u) {
                add_scaled(&mut b, c * inv_h, uj);
            }
            u[s] = self.solve(&b);
        }
        // y holds stage 6's point x0 + sum a_5j u_j + u_5 (the embedded solution).
        let mut x1 = [0.0; N];
        for i in 0..N {
            x1[i] = y[i] + u[5][i];
        }
        if !x1.iter().all(|v| v.is_finite()) {
            return Err(AttemptFailure::NonFinite);
        }
        let error = tol.norm(&u[5], x, &x1);
        let mut f1 = [0.0; N];
        sys.rhs(t + h, &x1, &mut f1);
        self.evals.rhs += 1;
        if !error.is_finite() || !f1.iter().all(|v| v.is_finite()) {
            return Err(AttemptFailure::NonFinite);
        }
        for (q, dk) in self.q.iter_mut().zip(&DENSE) {
            *q = [0.0; N];
            for (d, uj) in dk.iter().zip(&u) {
                add_scaled(q, *d, uj);
            }
        }
        self.x0 = *x;
        self.x1 = x1;
        self.h = h;
        self.has_step = true;
        Ok(Attempt { x1, f1, error })
    }

    /// The dense coefficients are formed in `attempt` from the stages (no extra evaluation).
    fn prepare_dense<S: System<N>>(&mut self, _sys: &S) {}

    fn dense(&self, theta: f64, out: &mut [f64; N]) {
        let s1 = 1.0 - theta;
        for i in 0..N {
            out[i] =
                s1 * self.x0[i] + theta * (self.x1[i] + s1 * (self.q[0][i] + theta * self.q[1][i]));
        }
    }

    fn dense_order(&self) -> usize {
        3
    }

    /// `|h| rho(J)` for the last attempted step, with the upper bound of
    /// [`Rodas4::spectral_radius_estimate`].
    fn stiffness_estimate(&self) -> Option<f64> {
        if !self.has_step {
            return None;
        }
        self.spectral_radius_estimate().map(|r| r * self.h.abs())
    }

    fn reset(&mut self) {
        self.jac_valid = false;
        self.lu_valid = false;
        self.has_step = false;
    }

    /// The Rosenbrock stages are exact only with the exact Jacobian.
    fn requires_analytic_jacobian(&self) -> bool {
        true
    }

    fn family(&self) -> Family {
        Family::Stiff
    }

    fn evaluations(&self) -> Evaluations {
        self.evals
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Tolerances;

    /// `m.attempt` of a step `h` from `(t, x)`, `fx = f(t, x)`, at [`tol`].
    fn step<S: System<N>, const N: usize>(
        m: &mut Rodas4<N>,
        sys: &S,
        (t, x, fx): (f64, &[f64; N], &[f64; N]),
        h: f64,
    ) -> AttemptResult<N> {
        m.attempt(sys, &StepRequest::new(t, x, fx, h, &tol()))
    }

    /// Hopf normal form `z' = (1 + i) z - |z|^2 z`: `r(t) = 1 / sqrt(1 + (1/r0^2 - 1) e^-2t)`,
    /// `phase(t) = phase0 + t`. Nonlinear, autonomous, analytic Jacobian.
    struct Hopf;
    impl System<2> for Hopf {
        fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
            let a = 1.0 - x[0] * x[0] - x[1] * x[1];
            dx[0] = -x[1] + x[0] * a;
            dx[1] = x[0] + x[1] * a;
        }
        fn jacobian(&self, _t: f64, x: &[f64; 2], j: &mut [[f64; 2]; 2]) {
            let a = 1.0 - x[0] * x[0] - x[1] * x[1];
            *j = [
                [a - 2.0 * x[0] * x[0], -1.0 - 2.0 * x[0] * x[1]],
                [1.0 - 2.0 * x[0] * x[1], a - 2.0 * x[1] * x[1]],
            ];
        }
    }
    fn hopf_exact(t: f64) -> [f64; 2] {
        // x(0) = (0.5, 0).
        let r = 1.0 / (1.0 + 3.0 * (-2.0 * t).exp()).sqrt();
        [r * t.cos(), r * t.sin()]
    }

    /// `x' = g(t)^2 - x^2 + g'(t)` with `g = 1 + cos t`: solution `x = g`. Nonlinear and
    /// non-autonomous.
    struct Riccati;
    impl System<1> for Riccati {
        fn rhs(&self, t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
            let g = 1.0 + t.cos();
            dx[0] = g * g - x[0] * x[0] - t.sin();
        }
        fn jacobian(&self, _t: f64, x: &[f64; 1], j: &mut [[f64; 1]; 1]) {
            j[0][0] = -2.0 * x[0];
        }
    }

    /// The same problem made autonomous, with `t` as the second state.
    struct RiccatiAutonomised;
    impl System<2> for RiccatiAutonomised {
        fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
            let g = 1.0 + x[1].cos();
            dx[0] = g * g - x[0] * x[0] - x[1].sin();
            dx[1] = 1.0;
        }
        fn jacobian(&self, _t: f64, x: &[f64; 2], j: &mut [[f64; 2]; 2]) {
            let g = 1.0 + x[1].cos();
            *j = [
                [-2.0 * x[0], -2.0 * g * x[1].sin() - x[1].cos()],
                [0.0, 0.0],
            ];
        }
    }

    /// Prothero-Robinson `x' = lambda (x - cos t) - sin t`, solution `cos t`.
    struct ProtheroRobinson(f64);
    impl System<1> for ProtheroRobinson {
        fn rhs(&self, t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
            dx[0] = self.0 * (x[0] - t.cos()) - t.sin();
        }
        fn jacobian(&self, _t: f64, _x: &[f64; 1], j: &mut [[f64; 1]; 1]) {
            j[0][0] = self.0;
        }
    }

    fn tol() -> Tolerances {
        Tolerances::new(1e-6, 1e-8)
    }

    /// Fixed-step integration from `t0` over `n` steps of size `h`.
    fn fixed<S: System<N>, const N: usize>(
        m: &mut Rodas4<N>,
        sys: &S,
        t0: f64,
        x0: [f64; N],
        h: f64,
        n: usize,
    ) -> [f64; N] {
        let mut x = x0;
        let mut fx = [0.0; N];
        sys.rhs(t0, &x, &mut fx);
        for k in 0..n {
            let a = step(m, sys, (t0 + k as f64 * h, &x, &fx), h).unwrap();
            x = a.x1;
            fx = a.f1;
        }
        x
    }

    fn orders(errs: &[f64]) -> Vec<f64> {
        errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
    }

    #[test]
    fn global_order_is_four_on_a_nonlinear_autonomous_problem() {
        let t_end = 4.0;
        let errs: Vec<f64> = [80usize, 160, 320, 640]
            .iter()
            .map(|&n| {
                let mut m = Rodas4::new().with_autonomous(true);
                let x = fixed(&mut m, &Hopf, 0.0, [0.5, 0.0], t_end / n as f64, n);
                let e = hopf_exact(t_end);
                ((x[0] - e[0]).powi(2) + (x[1] - e[1]).powi(2)).sqrt()
            })
            .collect();
        let p = orders(&errs);
        eprintln!("hopf errors {errs:?} orders {p:?}");
        for &q in &p {
            assert!(
                (3.7..4.4).contains(&q),
                "observed order {q}, errors {errs:?}"
            );
        }
    }

    #[test]
    fn global_order_is_four_on_a_nonlinear_non_autonomous_problem() {
        let t_end = 3.0;
        let errs: Vec<f64> = [15usize, 30, 60, 120]
            .iter()
            .map(|&n| {
                let mut m = Rodas4::new();
                let x = fixed(&mut m, &Riccati, 0.0, [2.0], t_end / n as f64, n);
                (x[0] - (1.0 + t_end.cos())).abs()
            })
            .collect();
        let p = orders(&errs);
        eprintln!("riccati errors {errs:?} orders {p:?}");
        for &q in &p {
            assert!(
                (3.7..4.4).contains(&q),
                "observed order {q}, errors {errs:?}"
            );
        }
    }

    #[test]
    fn time_derivative_term_matches_the_autonomised_system() {
        // A Rosenbrock step of the autonomised system uses the exact df/dt through the
        // Jacobian's last column; the non-autonomous step uses the central difference.
        let (h, n) = (0.25, 12);
        let mut m1 = Rodas4::new();
        let x1 = fixed(&mut m1, &Riccati, 0.0, [2.0], h, n);
        let mut m2 = Rodas4::new().with_autonomous(true);
        let x2 = fixed(&mut m2, &RiccatiAutonomised, 0.0, [2.0, 0.0], h, n);
        assert!((x1[0] - x2[0]).abs() < 1e-9, "{} vs {}", x1[0], x2[0]);
        // Ignoring df/dt must make a visible difference (the term is really used).
        let mut m3 = Rodas4::new().with_autonomous(true);
        let x3 = fixed(&mut m3, &Riccati, 0.0, [2.0], h, n);
        assert!((x3[0] - x2[0]).abs() > 1e3 * (x1[0] - x2[0]).abs().max(1e-12));
    }

    /// [`Hopf`], declaring itself autonomous through [`System::autonomous`].
    struct DeclaredHopf;
    impl System<2> for DeclaredHopf {
        fn rhs(&self, t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
            Hopf.rhs(t, x, dx)
        }
        fn jacobian(&self, t: f64, x: &[f64; 2], j: &mut [[f64; 2]; 2]) {
            Hopf.jacobian(t, x, j)
        }
        fn autonomous(&self) -> bool {
            true
        }
    }

    #[test]
    fn a_system_that_declares_itself_autonomous_skips_the_time_derivative() {
        // For a field that ignores t the central difference of df/dt is exactly 0, so skipping
        // it changes no bit of the solution, only the count: two right-hand sides per Jacobian.
        let (h, n) = (0.1, 20);
        let mut plain = Rodas4::new();
        let x_plain = fixed(&mut plain, &Hopf, 0.0, [0.5, 0.0], h, n);
        let mut declared = Rodas4::new();
        let x_declared = fixed(&mut declared, &DeclaredHopf, 0.0, [0.5, 0.0], h, n);
        assert_eq!(x_plain, x_declared);
        let (p, d) = (plain.evaluations(), declared.evaluations());
        assert_eq!(p.jacobian, n as u64);
        assert_eq!(d.jacobian, p.jacobian);
        assert_eq!(p.rhs - d.rhs, 2 * p.jacobian, "{p:?} vs {d:?}");
        assert!(!declared.is_autonomous(), "the builder flag stays unset");
    }

    #[test]
    fn dense_output_has_order_three() {
        // Error over one step ~ h^4 (local order of a continuous extension of order 3).
        let t0 = 0.3;
        let x0 = hopf_exact(t0);
        let mut f0 = [0.0; 2];
        Hopf.rhs(t0, &x0, &mut f0);
        let errs: Vec<f64> = [0.4, 0.2, 0.1, 0.05]
            .iter()
            .map(|&h| {
                let mut m = Rodas4::new().with_autonomous(true);
                let a = step(&mut m, &Hopf, (t0, &x0, &f0), h).unwrap();
                m.prepare_dense(&Hopf);
                let mut out = [0.0; 2];
                m.dense(0.0, &mut out);
                assert_eq!(out, x0);
                m.dense(1.0, &mut out);
                assert!((out[0] - a.x1[0]).abs() < 1e-15 && (out[1] - a.x1[1]).abs() < 1e-15);
                (1..10)
                    .map(|k| {
                        let th = k as f64 / 10.0;
                        m.dense(th, &mut out);
                        let e = hopf_exact(t0 + th * h);
                        ((out[0] - e[0]).powi(2) + (out[1] - e[1]).powi(2)).sqrt()
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        let p = orders(&errs);
        eprintln!("dense errors {errs:?} orders {p:?}");
        for &q in &p[1..] {
            assert!(
                (3.6..4.6).contains(&q),
                "dense local order {q}, errors {errs:?}"
            );
        }
    }

    #[test]
    fn prothero_robinson_is_accurate_with_large_steps() {
        // |lambda h| = 1e5 and more: far outside any explicit stability region.
        let sys = ProtheroRobinson(-1e6);
        let mut errs = Vec::new();
        for n in [50usize, 100, 200] {
            let h = 10.0 / n as f64;
            let mut m = Rodas4::new();
            let x = fixed(&mut m, &sys, 0.0, [1.0], h, n);
            errs.push((x[0] - 10f64.cos()).abs());
            // One Jacobian per step, six right-hand sides plus two for df/dt.
            let ev = m.evaluations();
            assert_eq!(
                (ev.jacobian, ev.lu, ev.rhs),
                (n as u64, n as u64, 8 * n as u64)
            );
        }
        eprintln!(
            "prothero-robinson errors {errs:?} orders {:?}",
            orders(&errs)
        );
        // Stable and accurate at |lambda h| = 1e5, and convergent in this stiff regime.
        assert!(errs[0] < 1e-8, "{errs:?}");
        assert!(errs[1] < errs[0] && errs[2] < errs[1], "{errs:?}");
    }

    #[test]
    fn prothero_robinson_error_estimate_allows_large_steps() {
        // Local test controller: a handful of steps over [0, 10] despite lambda = -1e6.
        let sys = ProtheroRobinson(-1e6);
        let tol = Tolerances::new(1e-6, 1e-6);
        let mut m = Rodas4::new();
        let (mut t, mut x, mut h) = (0.0, [1.0], 1e-3_f64);
        let mut fx = [0.0];
        sys.rhs(t, &x, &mut fx);
        let mut steps = 0;
        while t < 10.0 {
            h = h.min(10.0 - t);
            let a = m
                .attempt(&sys, &StepRequest::new(t, &x, &fx, h, &tol))
                .unwrap();
            if a.error <= 1.0 {
                t += h;
                x = a.x1;
                fx = a.f1;
                steps += 1;
            }
            h *= (0.9 * a.error.powf(-0.25)).clamp(0.2, 5.0);
        }
        let err = (x[0] - 10f64.cos()).abs();
        eprintln!("prothero-robinson controlled: {steps} steps, error {err:e}");
        assert!(steps < 200, "{steps} steps");
        assert!(err < 1e-5, "error {err:e}");
    }

    #[test]
    fn singular_matrix_is_reported() {
        // J = 8 and h gamma = 1/8: I/(h gamma) - J = 0 exactly.
        struct Growth;
        impl System<1> for Growth {
            fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
                dx[0] = 8.0 * x[0];
            }
            fn jacobian(&self, _t: f64, _x: &[f64; 1], j: &mut [[f64; 1]; 1]) {
                j[0][0] = 8.0;
            }
        }
        let mut m = Rodas4::new().with_autonomous(true);
        let r = step(&mut m, &Growth, (0.0, &[1.0], &[8.0]), 0.5);
        assert_eq!(r.unwrap_err(), AttemptFailure::SingularMatrix);
        // A smaller step from the same point succeeds, reusing the Jacobian.
        let a = step(&mut m, &Growth, (0.0, &[1.0], &[8.0]), 0.01).unwrap();
        assert!((a.x1[0] - 0.08f64.exp()).abs() < 1e-8);
        assert_eq!(m.evaluations().jacobian, 1);
    }

    #[test]
    fn jacobian_and_lu_are_reused_for_retried_steps() {
        let x0 = [0.5, 0.0];
        let mut f0 = [0.0; 2];
        Hopf.rhs(0.0, &x0, &mut f0);
        let mut m = Rodas4::new();
        let a1 = step(&mut m, &Hopf, (0.0, &x0, &f0), 0.2).unwrap();
        let e1 = m.evaluations();
        assert_eq!((e1.jacobian, e1.lu, e1.rhs), (1, 1, 8));
        // Retry with a smaller step: same Jacobian, new LU, no df/dt.
        step(&mut m, &Hopf, (0.0, &x0, &f0), 0.1).unwrap();
        let e2 = m.evaluations();
        assert_eq!((e2.jacobian, e2.lu, e2.rhs), (1, 2, 14));
        // Retry with that same step: the LU too.
        step(&mut m, &Hopf, (0.0, &x0, &f0), 0.1).unwrap();
        assert_eq!(m.evaluations().lu, 2);
        // Back to the first step size reproduces the first result bit for bit.
        let a3 = step(&mut m, &Hopf, (0.0, &x0, &f0), 0.2).unwrap();
        assert_eq!(a1.x1, a3.x1);
        assert_eq!(m.evaluations().jacobian, 1);
        // A new point, or a reset, needs a new Jacobian.
        step(&mut m, &Hopf, (0.2, &a1.x1, &a1.f1), 0.2).unwrap();
        assert_eq!(m.evaluations().jacobian, 2);
        m.reset();
        step(&mut m, &Hopf, (0.2, &a1.x1, &a1.f1), 0.2).unwrap();
        assert_eq!(m.evaluations().jacobian, 3);
    }

    #[test]
    fn stiffness_estimate_bounds_h_rho() {
        let sys = ProtheroRobinson(-1e4);
        let mut m = Rodas4::new();
        assert!(m.stiffness_estimate().is_none());
        let mut f0 = [0.0];
        sys.rhs(0.0, &[1.0], &mut f0);
        step(&mut m, &sys, (0.0, &[1.0], &f0), 0.01).unwrap();
        let s = m.stiffness_estimate().unwrap();
        assert!((s - 100.0).abs() < 1e-9, "{s}");
    }

    #[test]
    fn non_finite_values_are_reported() {
        struct Blowup;
        impl System<1> for Blowup {
            fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
                dx[0] = if x[0] > 1.5 { f64::NAN } else { x[0] };
            }
            fn jacobian(&self, _t: f64, _x: &[f64; 1], j: &mut [[f64; 1]; 1]) {
                j[0][0] = 1.0;
            }
        }
        let mut m = Rodas4::new().with_autonomous(true);
        let r = step(&mut m, &Blowup, (0.0, &[1.0], &[1.0]), 1.0);
        assert_eq!(r.unwrap_err(), AttemptFailure::NonFinite);
        let r = step(&mut m, &Blowup, (0.0, &[1.0], &[1.0]), f64::NAN);
        assert_eq!(r.unwrap_err(), AttemptFailure::NonFinite);
    }
}
