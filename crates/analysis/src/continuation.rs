//! Pseudo-arclength continuation of solution branches of `F(u, p) = 0`, `u` in `R^n` (small,
//! dense), `p` a scalar parameter.
//!
//! The branch is parametrised by its arclength `s` in scaled coordinates
//! `z = (u_1 / w_1, ..., u_n / w_n, p / w_p)` with weights `w` supplied by the problem
//! (for periodic orbits the sizes of the orbit, so that a step of `ds = 0.05` changes the
//! orbit by about 5 %). From a point `z_a` with unit tangent `t_a` (the null vector of
//! `[F_u W, F_p w_p]`, oriented like the previous tangent) one step is (Keller, *Numerical
//! solution of bifurcation and nonlinear eigenvalue problems*, 1977; Allgower & Georg,
//! *Numerical continuation methods*, 1990):
//!
//! ```text
//! predictor   z_0 = z_a + ds t_a
//! corrector   Newton on  F(z) = 0,  t_a . (z - z_0) = 0
//! ```
//!
//! The corrector stops when the scaled residual `max_i |F_i|` and the scaled Newton step
//! `max_i |dz_i|` are below their tolerances; it fails on a non-finite or growing residual or
//! on the iteration limit. The step length adapts to the number of Newton iterations (target
//! 3), is cut when the tangent turns by more than `max_angle` or the parameter moves by more
//! than `dp_max`, and halves on failure (after six halvings one step of twice the failed length
//! is tried, to leap over a point where a nonsmooth problem's Newton iteration stalls, such as
//! a grazing contact); below `ds_min` the continuation stops with an error
//! that says where, and the branch computed so far is kept ([`Stop`]). Turning points
//! (folds in `p`) are passed without special treatment, since `p` is an unknown.
//!
//! Test functions `phi_k(z)` returned by the problem at every accepted point are watched for
//! sign changes; each change between `z_a` and `z_b` is located on the branch by the Illinois
//! variant of regula falsi in the secant coordinate `theta` (`z = z_a + theta (z_b - z_a)`
//! corrected on the hyperplane normal to `z_b - z_a`), then by bisection after eight steps,
//! until the bracket in `p` (or, at a turning point, along the branch) is below the user's
//! tolerance (or `|phi| = 0`). The sign of the tangent's `p` component is a built-in
//! test function that marks turning points.
//!
//! The test functions carry the problem's names ([`ContinuationProblem::Test`], reported as
//! [`TestKind::Problem`]). The engine is a stepper ([`Continuation::begin`],
//! [`Continuation::step`], module `stepper`): one predictor-corrector step per call, which
//! says what happened ([`Step`]: a point accepted with the special points located on the
//! way, a retry with the failure, or the [`Stop`]); [`Continuation::trace`] is the loop with
//! an observer, [`Continuation::follow`] and [`Continuation::follow_with`] its thin wrappers.

use std::fmt;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::AnalysisError;
use crate::error::{ErrorChain, InvalidInput, NewtonFailure, RangeFault};

mod locate;
mod stepper;

pub use stepper::{Step, StepFailure, Tracer};

/// What a converged point analysis returns: the problem's own data, the test-function values
/// and the residual (scaled, max norm).
#[derive(Debug, Clone)]
pub struct Analysed<I> {
    /// The problem's data at the point (multipliers, orbit measures, ...).
    pub info: I,
    /// Test-function values; their sign changes are located.
    pub tests: Vec<f64>,
    /// Scaled residual `max_i |F_i|` at the point.
    pub residual: f64,
}

/// Where [`ContinuationProblem::jacobian`] writes the linearisation of `F` at `(u, p)`: the
/// scaled residual and its Jacobians, named so that the two vectors cannot be swapped.
#[derive(Debug)]
pub struct Linearisation<'a> {
    /// The scaled residual `F(u, p)` (length `n`).
    pub r: &'a mut [f64],
    /// `F_u` (n x n).
    pub fu: &'a mut DMatrix<f64>,
    /// `F_p` (length `n`).
    pub fp: &'a mut [f64],
}

/// A problem `F(u, p) = 0` to follow.
pub trait ContinuationProblem {
    /// The problem's data at a converged point.
    type Info: Clone;
    /// The names of the problem's test functions (e.g. "a multiplier through +1").
    type Test: Copy + Eq + fmt::Debug;

    /// The number of unknowns `n` (and of equations).
    fn dim(&self) -> usize;

    /// Evaluates the scaled residual `F(u, p)` into `r` (length `n`). The residual must be
    /// scaled so that its max norm is a relative error.
    fn residual(&mut self, u: &[f64], p: f64, r: &mut [f64]) -> Result<(), AnalysisError>;

    /// Evaluates the residual and its Jacobians `F_u` (n x n) and `F_p` (n) into `out`.
    fn jacobian(&mut self, u: &[f64], p: f64, out: Linearisation<'_>) -> Result<(), AnalysisError>;

    /// The name of the test function at `index` of [`Analysed::tests`].
    fn test(&self, index: usize) -> Self::Test;

    /// Analyses a converged point: data, test functions, residual.
    fn analyse(&mut self, u: &[f64], p: f64) -> Result<Analysed<Self::Info>, AnalysisError>;

    /// Scales of the unknowns at `(u, p)` (length `n`), all positive. Default: 1.
    fn weights(&self, _u: &[f64], _p: f64, w: &mut [f64]) {
        w.fill(1.0);
    }

    /// Called once a point is accepted and its special points located, before the next step
    /// (e.g. to move a phase condition to the new point). The accepted point must remain a
    /// solution.
    fn accept(&mut self, _u: &[f64], _p: f64) {}
}

/// Settings of the continuation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Lower bound of the parameter: the branch stops when it leaves `[p_min, p_max]`.
    pub p_min: f64,
    /// Upper bound of the parameter.
    pub p_max: f64,
    /// Scale of the parameter in the arclength.
    pub p_weight: f64,
    /// Initial step (scaled arclength).
    pub ds: f64,
    /// Smallest step: below it the continuation stops with an error.
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// Largest change of the parameter in one step.
    pub dp_max: f64,
    /// Largest angle (rad) between successive tangents.
    pub max_angle: f64,
    /// Maximum number of points on a branch.
    pub max_points: usize,
    /// Newton iteration limit.
    pub newton_max_iter: usize,
    /// Scaled residual tolerance (max norm).
    pub residual_tol: f64,
    /// Scaled Newton-step tolerance (max norm).
    pub step_tol: f64,
    /// Tolerance on the parameter for located special points.
    pub locate_tol: f64,
    /// Iteration limit of the location of a special point.
    pub locate_max_iter: usize,
    /// Largest scaled Newton correction (max norm): longer corrections are shortened
    /// (damped Newton), so that a poor guess does not throw the parameter far away.
    pub max_correction: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            p_min: f64::NEG_INFINITY,
            p_max: f64::INFINITY,
            p_weight: 1.0,
            ds: 0.01,
            ds_min: 1e-9,
            ds_max: 0.2,
            dp_max: f64::INFINITY,
            max_angle: 0.3,
            max_points: 500,
            newton_max_iter: 12,
            residual_tol: 1e-10,
            step_tol: 1e-9,
            locate_tol: 1e-7,
            locate_max_iter: 60,
            max_correction: 0.5,
        }
    }
}

impl Settings {
    /// Checks the settings for consistency.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        if let Some(fault) = RangeFault::of(self.p_min, self.p_max, false) {
            return Err(InvalidInput::Range {
                what: "parameter range",
                start: self.p_min,
                end: self.p_max,
                fault,
            }
            .into());
        }
        for (name, value) in [
            ("p_weight", self.p_weight),
            ("ds", self.ds),
            ("ds_min", self.ds_min),
            ("ds_max", self.ds_max),
            ("dp_max", self.dp_max),
            ("max_angle", self.max_angle),
            ("residual_tol", self.residual_tol),
            ("step_tol", self.step_tol),
            ("locate_tol", self.locate_tol),
            ("max_correction", self.max_correction),
        ] {
            if !(value > 0.0) {
                return Err(InvalidInput::ContinuationSetting { name, value }.into());
            }
        }
        if !(self.ds_min <= self.ds && self.ds <= self.ds_max) {
            return Err(InvalidInput::StepOrder {
                ds_min: self.ds_min,
                ds: self.ds,
                ds_max: self.ds_max,
            }
            .into());
        }
        for (what, count, min) in [
            ("points on a branch (max_points)", self.max_points, 2),
            (
                "Newton iterations (newton_max_iter)",
                self.newton_max_iter,
                1,
            ),
            (
                "location iterations (locate_max_iter)",
                self.locate_max_iter,
                1,
            ),
        ] {
            if count < min {
                return Err(InvalidInput::TooFew {
                    what,
                    count,
                    min,
                    why: "",
                }
                .into());
            }
        }
        Ok(())
    }
}

/// A converged point of a branch.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Point<I> {
    /// The unknowns.
    pub u: Vec<f64>,
    /// The parameter.
    pub p: f64,
    /// Unit tangent in scaled coordinates, mapped back: `(du/ds, dp/ds)` (length `n + 1`).
    pub tangent: Vec<f64>,
    /// The problem's data.
    pub info: I,
    /// Test-function values.
    pub tests: Vec<f64>,
    /// Scaled residual at the point.
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// Step (scaled arclength) that led to this point (0 for the first).
    pub ds: f64,
}

/// Which test function changed sign at a special point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TestKind<T> {
    /// A test function of the problem, by its name ([`ContinuationProblem::Test`]).
    Problem(T),
    /// The `p` component of the tangent: a turning point (fold in the parameter).
    Turning,
}

/// A located zero of a test function on a branch.
#[derive(Debug, Clone)]
pub struct Special<I, T> {
    /// Which test function.
    pub test: TestKind<T>,
    /// The point at the zero.
    pub point: Point<I>,
    /// Index of the branch point after the zero (it lies between points `after - 1` and
    /// `after`).
    pub after: usize,
    /// Width of the final bracket in the parameter.
    pub p_bracket: f64,
    /// Whether the location converged to the tolerance.
    pub converged: bool,
    /// Iterations of the location.
    pub iterations: usize,
}

/// What a caller's check says about a converged point.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Accept the point and go on.
    Accept,
    /// Reject the point: the step is halved and retried.
    Reject(CheckReason),
    /// Accept the point and end the branch there.
    Stop(CheckReason),
}

/// Why a caller's check rejected a point or stopped a branch: the checks of the branches of
/// periodic orbits in a diagram ([`crate::diagram`]), with the values that decided.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckReason {
    /// The orbit shrank onto the equilibrium.
    #[error("the orbit shrank onto the equilibrium (size {size:.2e}) at {p:.6}")]
    Collapsed {
        /// The orbit's size (max norm of its extrema).
        size: f64,
        /// The parameter.
        p: f64,
    },
    /// The orbit closes after a `1 / covers` of its period: a shorter one covered `covers`
    /// times.
    #[error("ran onto an orbit covered {covers} times at {p:.6}")]
    Covered {
        /// How many times the shorter orbit is covered.
        covers: usize,
        /// The parameter.
        p: f64,
    },
    /// A general branch reached the symmetric branch at a pitchfork.
    #[error("reached the symmetric branch at the pitchfork {p:.6}")]
    Pitchfork {
        /// The pitchfork's parameter.
        p: f64,
    },
    /// The step jumped onto symmetric orbits (a sudden drop of the symmetry defect).
    #[error("the step jumped onto symmetric orbits (defect {from:.1e} -> {to:.1e})")]
    JumpedOntoSymmetric {
        /// The defect at the previous point.
        from: f64,
        /// The defect at the rejected point.
        to: f64,
    },
    /// A general branch ran onto symmetric orbits.
    #[error("ran onto symmetric orbits at {p:.6}")]
    OnSymmetric {
        /// The parameter.
        p: f64,
    },
}

/// Why a branch ended.
#[derive(Debug, Clone)]
pub enum Stop {
    /// The parameter left `[p_min, p_max]`.
    ParameterBound,
    /// `max_points` points were computed.
    MaxPoints,
    /// The branch came back to its first point (a closed loop, e.g. an isola).
    Closed,
    /// The step length fell below `ds_min`: the reason of the last failure, where.
    StepFloor {
        /// Parameter of the last accepted point.
        p: f64,
        /// The step that failed.
        ds: f64,
        /// Why the last attempt failed.
        reason: StepFailure,
    },
    /// A problem error stopped the branch (e.g. invalid settings).
    Error(AnalysisError),
    /// The caller's check stopped the branch.
    Caller(CheckReason),
}

impl fmt::Display for Stop {
    /// The stop as the diagrams report it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stop::ParameterBound => f.write_str("left the parameter range"),
            Stop::MaxPoints => f.write_str("maximum number of points"),
            Stop::Closed => f.write_str("closed loop"),
            Stop::StepFloor { p, ds, reason } => {
                write!(f, "step-size floor at p = {p:.8} (ds = {ds:.2e}): {reason}")
            }
            Stop::Error(e) => write!(f, "error: {}", ErrorChain(e)),
            Stop::Caller(e) => write!(f, "stopped: {e}"),
        }
    }
}

/// A computed branch: its points in order, the located special points and why it ended.
#[derive(Debug, Clone)]
pub struct Branch<I, T> {
    /// The points in arclength order.
    pub points: Vec<Point<I>>,
    /// Located special points, in order along the branch.
    pub special: Vec<Special<I, T>>,
    /// Why the branch ended.
    pub stop: Stop,
    /// Newton failures (retried with a shorter step).
    pub failures: usize,
}

/// Result of a Newton correction.
#[derive(Debug, Clone)]
pub struct Corrected {
    /// Unknowns.
    pub u: DVector<f64>,
    /// Parameter.
    pub p: f64,
    /// Unit tangent (unscaled: `(du/ds, dp/ds)` for the scaled arclength).
    pub tangent: DVector<f64>,
    /// Iterations.
    pub iterations: usize,
}

/// The continuation engine: a problem and settings.
///
/// The unit circle `u^2 + p^2 = 1` followed from `(u, p) = (1, 0)`, with the test function
/// `u - 1/2` named `CircleTest::Half` by the problem; stepped one step per call until the parameter
/// leaves `[-2, 0.9]`:
///
/// ```
/// use hunting_analysis::AnalysisError;
/// use hunting_analysis::continuation::{
///     Analysed, Continuation, ContinuationProblem, Linearisation, Settings, Step, Stop, TestKind,
///     Verdict,
/// };
/// use nalgebra::DMatrix;
///
/// #[derive(Debug, Clone, Copy, PartialEq, Eq)]
/// enum CircleTest {
///     Half,
/// }
///
/// struct Circle;
/// impl ContinuationProblem for Circle {
///     type Info = ();
///     type Test = CircleTest;
///     fn dim(&self) -> usize {
///         1
///     }
///     fn test(&self, _index: usize) -> CircleTest {
///         CircleTest::Half
///     }
///     fn residual(&mut self, u: &[f64], p: f64, r: &mut [f64]) -> Result<(), AnalysisError> {
///         r[0] = u[0] * u[0] + p * p - 1.0;
///         Ok(())
///     }
///     fn jacobian(&mut self, u: &[f64], p: f64, out: Linearisation<'_>) -> Result<(), AnalysisError> {
///         self.residual(u, p, out.r)?;
///         out.fu[(0, 0)] = 2.0 * u[0];
///         out.fp[0] = 2.0 * p;
///         Ok(())
///     }
///     fn analyse(&mut self, u: &[f64], p: f64) -> Result<Analysed<()>, AnalysisError> {
///         let residual = (u[0] * u[0] + p * p - 1.0).abs();
///         Ok(Analysed { info: (), tests: vec![u[0] - 0.5], residual })
///     }
/// }
///
/// let settings = Settings { p_min: -2.0, p_max: 0.9, ds: 0.05, ..Settings::default() };
/// let mut c = Continuation::new(Circle, settings);
/// // A first point on the line p = 0, oriented towards increasing p.
/// let start = c.first_point(&[1.0], 0.0, &[0.0, 1.0], &[0.0, 1.0])?;
/// let mut tracer = c.begin(start);
/// let mut accept = |_: &_, _: &[_]| Verdict::Accept;
/// let stop = loop {
///     if let Step::Stopped(stop) = c.step(&mut tracer, &mut accept) {
///         break stop;
///     }
/// };
/// assert!(matches!(stop, Stop::ParameterBound));
/// // u = 1/2 at p = sqrt(3)/2 lies on the way: located as a named special point.
/// let sp = &tracer.branch.special[0];
/// assert_eq!(sp.test, TestKind::Problem(CircleTest::Half));
/// assert!((sp.point.p - 0.75f64.sqrt()).abs() < 1e-7);
/// # Ok::<(), AnalysisError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Continuation<P> {
    /// The problem.
    pub problem: P,
    /// The settings.
    pub settings: Settings,
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

impl<P: ContinuationProblem> Continuation<P> {
    /// A new engine.
    pub fn new(problem: P, settings: Settings) -> Self {
        Self { problem, settings }
    }

    fn weights(&self, u: &[f64], p: f64) -> DVector<f64> {
        let n = self.problem.dim();
        let mut w = vec![1.0; n];
        self.problem.weights(u, p, &mut w);
        let mut out = DVector::from_element(n + 1, self.settings.p_weight);
        for i in 0..n {
            out[i] = if w[i] > 0.0 && w[i].is_finite() {
                w[i]
            } else {
                1.0
            };
        }
        out
    }

    /// Newton's method on `F(u, p) = 0`, `normal . ((u, p) - (u0, p0)) = 0` (all unscaled;
    /// `normal` of length `n + 1`), with the scaling `w`. The returned tangent is oriented
    /// along `orient` (unscaled, length `n + 1`).
    pub fn correct(
        &mut self,
        u0: &DVector<f64>,
        p0: f64,
        normal: &DVector<f64>,
        orient: &DVector<f64>,
    ) -> Result<Corrected, AnalysisError> {
        let w = self.weights(u0.as_slice(), p0);
        self.correct_scaled(u0, p0, normal, orient, &w)
    }

    /// The corrector on the hyperplane `normal . (z - z0) = 0` in the scaling `w` (module
    /// docs): Newton's method, switching to Broyden's rank-one updates once the convergence
    /// is only linear.
    fn correct_scaled(
        &mut self,
        u0: &DVector<f64>,
        p0: f64,
        normal: &DVector<f64>,
        orient: &DVector<f64>,
        w: &DVector<f64>,
    ) -> Result<Corrected, AnalysisError> {
        let n = self.problem.dim();
        let s = self.settings;
        // Scaled normal: normal . dz_unscaled = (normal * w) . dz_scaled.
        let mut ns = normal.component_mul(w);
        let nn = ns.norm();
        if !(nn > 0.0) {
            return Err(InvalidInput::ZeroNormal.into());
        }
        ns /= nn;
        let mut u = u0.clone();
        let mut p = p0;
        let mut r = vec![0.0; n];
        let mut fu = DMatrix::zeros(n, n);
        let mut fp = vec![0.0; n];
        let mut a = DMatrix::zeros(n + 1, n + 1);
        let mut rhs = DVector::zeros(n + 1);
        let mut last_res = f64::INFINITY;
        let mut growth = 0;
        let mut last_step = f64::INFINITY;
        // Broyden mode: once the iteration converges only linearly (the Jacobian does not
        // match the residual, as near a grazing contact of a nonsmooth problem), the bordered
        // matrix is corrected by rank-one updates from residual evaluations alone.
        let mut broyden = false;
        let mut r_old = vec![0.0; n];
        let mut dz_old = DVector::<f64>::zeros(n + 1);
        for it in 0..=s.newton_max_iter {
            if broyden {
                self.problem.residual(u.as_slice(), p, &mut r)?;
            } else {
                let out = Linearisation {
                    r: &mut r,
                    fu: &mut fu,
                    fp: &mut fp,
                };
                self.problem.jacobian(u.as_slice(), p, out)?;
            }
            let res = inf_norm(&r);
            if !res.is_finite() {
                return Err(NewtonFailure::NonFiniteResidual { iteration: it, p }.into());
            }
            if res > 2.0 * last_res && res > 10.0 * s.residual_tol {
                growth += 1;
                if growth >= 2 {
                    return Err(residual_grows(last_res, res, it, p));
                }
            }
            let slow = it >= 2 && res > 0.3 * last_res;
            last_res = res;
            if broyden {
                broyden_update(&mut a, &r, &r_old, &dz_old);
            } else {
                bordered(&mut a, &fu, &fp, w);
            }
            for i in 0..n {
                rhs[i] = -r[i];
            }
            let mut g = 0.0;
            for j in 0..n {
                g += normal[j] * (u[j] - u0[j]);
                a[(n, j)] = ns[j];
            }
            g += normal[n] * (p - p0);
            a[(n, n)] = ns[n];
            rhs[n] = -g / nn;
            if last_step <= s.step_tol && res <= s.residual_tol {
                let t = converged_tangent(&a, orient, &ns, w);
                return Ok(Corrected {
                    u,
                    p,
                    tangent: t.component_mul(w),
                    iterations: it,
                });
            }
            if it == s.newton_max_iter {
                break;
            }
            if slow && !broyden {
                broyden = true;
            }
            r_old.copy_from_slice(&r);
            let lu = a.clone().lu();
            let mut dz = lu
                .solve(&rhs)
                .ok_or(NewtonFailure::SingularJacobian { iteration: it, p })?;
            if dz.iter().any(|v| !v.is_finite()) {
                return Err(NewtonFailure::NonFiniteStep { iteration: it, p }.into());
            }
            let big = limit_step(&mut dz, s.max_correction);
            for j in 0..n {
                u[j] += dz[j] * w[j];
            }
            p += dz[n] * w[n];
            last_step = big;
            dz_old.copy_from(&dz);
            if std::env::var("HUNTING_DEBUG_NEWTON").is_ok() {
                eprintln!("newton it {it} res {res:.3e} step {last_step:.3e} p {p:.12}");
            }
        }
        Err(NewtonFailure::NoConvergence {
            iterations: s.newton_max_iter,
            residual: last_res,
            p,
        }
        .into())
    }

    fn make_point(&mut self, c: Corrected, ds: f64) -> Result<Point<P::Info>, AnalysisError> {
        let a = self.problem.analyse(c.u.as_slice(), c.p)?;
        Ok(Point {
            u: c.u.as_slice().to_vec(),
            p: c.p,
            tangent: c.tangent.as_slice().to_vec(),
            info: a.info,
            tests: a.tests,
            residual: a.residual,
            iterations: c.iterations,
            ds,
        })
    }

    /// Corrects a first point from the guess `(u0, p0)` on the hyperplane
    /// `normal . ((u, p) - (u0, p0)) = 0` (e.g. `normal = e_p` keeps `p = p0`) and analyses
    /// it; the tangent is oriented along `orient`.
    pub fn first_point(
        &mut self,
        u0: &[f64],
        p0: f64,
        normal: &[f64],
        orient: &[f64],
    ) -> Result<Point<P::Info>, AnalysisError> {
        let n = self.problem.dim();
        if u0.len() != n || normal.len() != n + 1 || orient.len() != n + 1 {
            return Err(InvalidInput::StartLengths {
                u: u0.len(),
                normal: normal.len(),
                orient: orient.len(),
                n,
            }
            .into());
        }
        let c = self.correct(
            &DVector::from_column_slice(u0),
            p0,
            &DVector::from_column_slice(normal),
            &DVector::from_column_slice(orient),
        )?;
        self.make_point(c, 0.0)
    }
}

/// The scaled bordered matrix `[F_u W, F_p w_p]` into the first `n` rows of `a`.
fn bordered(a: &mut DMatrix<f64>, fu: &DMatrix<f64>, fp: &[f64], w: &DVector<f64>) {
    let n = fp.len();
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = fu[(i, j)] * w[j];
        }
        a[(i, n)] = fp[i] * w[n];
    }
}

/// Broyden's update of the first `n` rows of the bordered matrix,
/// `a <- a + (y - a s) s^T / (s . s)`, with `y = r - r_old` and `s = dz_old`.
/// The failure of a Newton iteration whose residual grew from `from` to `to` twice.
fn residual_grows(from: f64, to: f64, iteration: usize, p: f64) -> AnalysisError {
    NewtonFailure::ResidualGrows {
        from,
        to,
        iteration,
        p,
    }
    .into()
}

/// Scales the Newton correction `dz` down to at most `max` in its largest component; returns
/// that component's size before the scaling.
fn limit_step(dz: &mut DVector<f64>, max: f64) -> f64 {
    let big = dz.amax();
    if big > max {
        *dz *= max / big;
    }
    big
}

fn broyden_update(a: &mut DMatrix<f64>, r: &[f64], r_old: &[f64], dz_old: &DVector<f64>) {
    let n = r.len();
    let ss = dz_old.norm_squared();
    if ss > 0.0 {
        for i in 0..n {
            let mut as_i = 0.0;
            for j in 0..=n {
                as_i += a[(i, j)] * dz_old[j];
            }
            let c = (r[i] - r_old[i] - as_i) / ss;
            for j in 0..=n {
                a[(i, j)] += c * dz_old[j];
            }
        }
    }
}

/// The unit tangent (scaled) at a converged point: `[F_z; o] t = e_{n+1}` with the
/// orientation direction `o` (`orient` scaled, or the constraint normal `ns` when zero) in
/// the last row of the bordered matrix `a`, oriented along `o`.
fn converged_tangent(
    a: &DMatrix<f64>,
    orient: &DVector<f64>,
    ns: &DVector<f64>,
    w: &DVector<f64>,
) -> DVector<f64> {
    let n = ns.len() - 1;
    let mut e = DVector::zeros(n + 1);
    e[n] = 1.0;
    let mut b = a.clone();
    let mut os = orient.component_div(w);
    let on = os.norm();
    if on > 0.0 {
        os /= on;
    } else {
        os = ns.clone();
    }
    for j in 0..=n {
        b[(n, j)] = os[j];
    }
    let mut t = b.lu().solve(&e).unwrap_or_else(|| os.clone());
    let tn = t.norm();
    if tn > 0.0 && tn.is_finite() {
        t /= tn;
    } else {
        t = os.clone();
    }
    if t.dot(&os) < 0.0 {
        t = -t;
    }
    t
}

#[cfg(test)]
mod tests;
