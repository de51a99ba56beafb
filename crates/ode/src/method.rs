//! One-step methods: the [`Method`] trait and its implementations.
//!
//! A method attempts a step of size `h` from `(t, x)` and returns the candidate end state, the
//! derivative there and the weighted RMS norm of its local error estimate. The driver
//! ([`crate::Integrator`]) decides acceptance and the next step size; the method keeps what it
//! needs for dense output of the last attempted step.
//!
//! Implementations:
//! - [`Verner65`]: an eight-stage explicit Runge-Kutta pair of orders 6 and 5 (Verner's DVERK
//!   pair, as used by Knudsen et al. 1992), with a continuous extension.
//! - [`Dop853`]: Dormand-Prince 8(5,3) with its dense output of order 7 (Hairer, Norsett &
//!   Wanner, *Solving ODEs I*, II.10).
//! - [`Rodas4`]: a stiffly accurate Rosenbrock method of order 4 (Hairer & Wanner, *Solving
//!   ODEs II*, VI.4) with dense output, using the system's analytic Jacobian.
//! - [`Auto`]: LSODA-like automatic switching between [`Verner65`] and [`Rodas4`].

mod auto;
mod dop853;
#[cfg(test)]
mod problems;
mod rodas4;
mod tableau;
mod verner65;

pub use auto::Auto;
pub use dop853::Dop853;
pub use rodas4::Rodas4;
pub use verner65::Verner65;

use crate::{System, Tolerances};

/// The result of one attempted step.
#[derive(Debug, Clone, Copy)]
pub struct Attempt<const N: usize> {
    /// Candidate state at `t + h`.
    pub x1: [f64; N],
    /// `f(t + h, x1)`.
    pub f1: [f64; N],
    /// Weighted RMS norm of the local error estimate; the step is acceptable when `<= 1`.
    pub error: f64,
}

/// What the driver asks of [`Method::attempt`]: a step of size `h` from `(t, x)`, where
/// `fx = f(t, x)`, with the error measured in the norm of `tol`.
#[derive(Debug, Clone, Copy)]
pub struct StepRequest<'a, const N: usize> {
    /// Start time.
    pub t: f64,
    /// Start state.
    pub x: &'a [f64; N],
    /// `f(t, x)`.
    pub fx: &'a [f64; N],
    /// Step size.
    pub h: f64,
    /// Tolerances of the error norm.
    pub tol: &'a Tolerances,
}

impl<'a, const N: usize> StepRequest<'a, N> {
    /// The request for a step of size `h` from `(t, x)` with `fx = f(t, x)`.
    #[inline(always)]
    pub fn new(t: f64, x: &'a [f64; N], fx: &'a [f64; N], h: f64, tol: &'a Tolerances) -> Self {
        Self { t, x, fx, h, tol }
    }
}

/// The result of [`Method::attempt`].
pub type AttemptResult<const N: usize> = Result<Attempt<N>, AttemptFailure>;

/// Why a step attempt produced no usable result (the driver then reduces the step).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttemptFailure {
    /// The stage values or the error estimate were not finite.
    NonFinite,
    /// The linear system of an implicit or linearly implicit method was singular.
    SingularMatrix,
}

/// Evaluation counters kept by each method.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Evaluations {
    /// Right-hand-side evaluations.
    pub rhs: u64,
    /// Jacobian evaluations.
    pub jacobian: u64,
    /// LU decompositions.
    pub lu: u64,
}

/// Which family of method took the last step (for [`Auto`] and reports).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Family {
    /// An explicit Runge-Kutta pair.
    Explicit,
    /// A stiff (linearly implicit) method.
    Stiff,
}

/// A one-step method with error estimate and dense output over states `[f64; N]`.
pub trait Method<const N: usize> {
    /// Short name used in reports (`"verner65"`, `"dop853"`, ...).
    fn name(&self) -> &'static str;

    /// The exponent `q` of the step-size controller, `h_new = h * safety * err^(-1/q)`:
    /// one more than the order of the error estimator.
    fn error_exponent(&self) -> f64;

    /// Attempts the step `at` (of size `at.h > 0` from `(at.t, at.x)`, `at.fx = f(at.t, at.x)`).
    fn attempt<S: System<N>>(&mut self, sys: &S, at: &StepRequest<'_, N>) -> AttemptResult<N>;

    /// Makes the dense output of the last attempted step available (may cost extra
    /// right-hand-side evaluations; calling it twice for the same step costs nothing more).
    fn prepare_dense<S: System<N>>(&mut self, sys: &S);

    /// The dense output at `t + theta h` of the last attempted step, `theta` in `[0, 1]`.
    /// Valid after [`Method::prepare_dense`].
    fn dense(&self, theta: f64, out: &mut [f64; N]);

    /// Component `k` of [`Method::dense`], computed as there (the same value, bit for bit),
    /// for event functions that read one coordinate. The default computes the whole state.
    fn dense_component(&self, theta: f64, k: usize) -> f64 {
        let mut out = [0.0; N];
        self.dense(theta, &mut out);
        out[k]
    }

    /// Order of the dense output (for documentation and tests).
    fn dense_order(&self) -> usize;

    /// Estimate of `h rho(J)` for the last attempted step, where available (explicit methods
    /// with two stages at the same abscissa, after Hairer & Wanner, *Solving ODEs II*, IV.2).
    fn stiffness_estimate(&self) -> Option<f64> {
        None
    }

    /// Called when the driver accepts the last attempted step.
    fn accepted(&mut self) {}

    /// Called when the solution is restarted (after a kink or a terminal event): cached data
    /// from earlier steps must not be reused.
    fn reset(&mut self) {}

    /// Whether the method needs the system's analytic Jacobian
    /// ([`System::has_analytic_jacobian`]); [`crate::Integrator::new`] refuses it for a system
    /// without one. `false` by default (the explicit methods never evaluate a Jacobian).
    fn requires_analytic_jacobian(&self) -> bool {
        false
    }

    /// Which family took the last step.
    fn family(&self) -> Family;

    /// How often the method switched between families (non-zero only for [`Auto`]).
    fn switches(&self) -> u64 {
        0
    }

    /// Evaluation counters since construction.
    fn evaluations(&self) -> Evaluations;
}
