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

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::AnalysisError;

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

/// A problem `F(u, p) = 0` to follow.
pub trait ContinuationProblem {
    /// The problem's data at a converged point.
    type Info: Clone;

    /// The number of unknowns `n` (and of equations).
    fn dim(&self) -> usize;

    /// Evaluates the scaled residual `F(u, p)` into `r` (length `n`). The residual must be
    /// scaled so that its max norm is a relative error.
    fn residual(&mut self, u: &[f64], p: f64, r: &mut [f64]) -> Result<(), AnalysisError>;

    /// Evaluates the residual and its Jacobians `F_u` (n x n) and `F_p` (n).
    fn jacobian(
        &mut self,
        u: &[f64],
        p: f64,
        r: &mut [f64],
        fu: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) -> Result<(), AnalysisError>;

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
        let bad = |m: String| Err(AnalysisError::InvalidInput(m));
        if self.p_min.is_nan() || self.p_max.is_nan() || self.p_min >= self.p_max {
            return bad(format!(
                "parameter range {}..{} is empty",
                self.p_min, self.p_max
            ));
        }
        for (name, v) in [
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
            if !(v > 0.0) {
                return bad(format!(
                    "continuation setting {name} = {v} must be positive"
                ));
            }
        }
        if !(self.ds_min <= self.ds && self.ds <= self.ds_max) {
            return bad(format!(
                "steps must satisfy ds_min {} <= ds {} <= ds_max {}",
                self.ds_min, self.ds, self.ds_max
            ));
        }
        if self.max_points < 2 || self.newton_max_iter == 0 || self.locate_max_iter == 0 {
            return bad(
                "max_points >= 2, newton_max_iter >= 1, locate_max_iter >= 1 required".into(),
            );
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TestKind {
    /// Test function `k` of the problem.
    Problem(usize),
    /// The `p` component of the tangent: a turning point (fold in the parameter).
    Turning,
}

/// A located zero of a test function on a branch.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Special<I> {
    /// Which test function.
    pub test: TestKind,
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
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    /// Accept the point and go on.
    Accept,
    /// Reject the point: the step is halved and retried.
    Reject(String),
    /// Accept the point and end the branch there.
    Stop(String),
}

/// Why a branch ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
        reason: String,
    },
    /// A problem error stopped the branch.
    Error(String),
    /// The caller's check stopped the branch.
    Caller(String),
}

/// A computed branch: its points in order, the located special points and why it ended.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Branch<I> {
    /// The points in arclength order.
    pub points: Vec<Point<I>>,
    /// Located special points, in order along the branch.
    pub special: Vec<Special<I>>,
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
#[derive(Debug, Clone)]
pub struct Continuation<P> {
    /// The problem.
    pub problem: P,
    /// The settings.
    pub settings: Settings,
}

/// The message of an error followed by its sources (`a: b: c`).
pub fn error_text(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        let m = c.to_string();
        if !s.contains(&m) {
            s.push_str(": ");
            s.push_str(&m);
        }
        src = c.source();
    }
    s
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
            return Err(AnalysisError::InvalidInput("zero constraint normal".into()));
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
                self.problem
                    .jacobian(u.as_slice(), p, &mut r, &mut fu, &mut fp)?;
            }
            let res = inf_norm(&r);
            if !res.is_finite() {
                return Err(AnalysisError::Newton(format!(
                    "non-finite residual at iteration {it}, p = {p:.10}"
                )));
            }
            if res > 2.0 * last_res && res > 10.0 * s.residual_tol {
                growth += 1;
                if growth >= 2 {
                    return Err(AnalysisError::Newton(format!(
                        "residual grows ({last_res:.3e} -> {res:.3e}) at iteration {it}, p = {p:.10}"
                    )));
                }
            }
            let slow = it >= 2 && res > 0.3 * last_res;
            last_res = res;
            if broyden {
                // a <- a + (y - a s) s^T / (s . s) on the rows of F.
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
            } else {
                // Scaled bordered matrix.
                for i in 0..n {
                    for j in 0..n {
                        a[(i, j)] = fu[(i, j)] * w[j];
                    }
                    a[(i, n)] = fp[i] * w[n];
                }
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
                // Converged: the tangent from this Jacobian, [F_z; o] t = e_{n+1} with the
                // orientation direction o in the last row.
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
            let mut dz = lu.solve(&rhs).ok_or_else(|| {
                AnalysisError::Newton(format!("singular Jacobian at iteration {it}, p = {p:.10}"))
            })?;
            if dz.iter().any(|v| !v.is_finite()) {
                return Err(AnalysisError::Newton(format!(
                    "non-finite Newton step at iteration {it}, p = {p:.10}"
                )));
            }
            let big = dz.amax();
            if big > s.max_correction {
                dz *= s.max_correction / big;
            }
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
        Err(AnalysisError::Newton(format!(
            "no convergence in {} iterations (last residual {last_res:.3e}) near p = {p:.10}",
            s.newton_max_iter
        )))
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
            return Err(AnalysisError::InvalidInput(format!(
                "start point of length {} (want {n}), normal {} and orientation {} (want {})",
                u0.len(),
                normal.len(),
                orient.len(),
                n + 1
            )));
        }
        let c = self.correct(
            &DVector::from_column_slice(u0),
            p0,
            &DVector::from_column_slice(normal),
            &DVector::from_column_slice(orient),
        )?;
        self.make_point(c, 0.0)
    }

    /// Follows the branch from the converged point `start` along its tangent until a
    /// [`Stop`] condition. Never returns an error: failures end the branch with the points
    /// computed so far.
    pub fn follow(&mut self, start: Point<P::Info>) -> Branch<P::Info> {
        self.follow_with(start, |_, _| Verdict::Accept)
    }

    /// As [`Continuation::follow`], with a check called at every converged point, with the
    /// special points located in the step that led to it, that may accept it, reject it
    /// (the step is halved, as after a failed correction) or stop the branch there.
    pub fn follow_with<F: FnMut(&Point<P::Info>, &[Special<P::Info>]) -> Verdict>(
        &mut self,
        start: Point<P::Info>,
        mut check: F,
    ) -> Branch<P::Info> {
        let s = self.settings;
        let n = self.problem.dim();
        let mut branch = Branch {
            points: vec![],
            special: vec![],
            stop: Stop::MaxPoints,
            failures: 0,
        };
        if let Err(e) = s.validate() {
            branch.stop = Stop::Error(error_text(&e));
            branch.points.push(start);
            return branch;
        }
        self.problem.accept(&start.u, start.p);
        branch.points.push(start);
        let mut ds = s.ds;
        let mut fail_ds: Option<f64> = None;
        let mut leapt = false;
        let mut last_reason = String::new();
        let cos_max = s.max_angle.cos();
        loop {
            if branch.points.len() >= s.max_points {
                branch.stop = Stop::MaxPoints;
                return branch;
            }
            let a = branch.points.last().expect("non-empty");
            let ua = DVector::from_column_slice(&a.u);
            let ta = DVector::from_column_slice(&a.tangent);
            let w = self.weights(&a.u, a.p);
            // Unit tangent in the current scaling.
            let mut tas = ta.component_div(&w);
            let tn = tas.norm();
            if tn > 0.0 {
                tas /= tn;
            }
            let t_unscaled = tas.component_mul(&w);
            let attempt = {
                let mut u0 = ua.clone();
                for j in 0..n {
                    u0[j] += ds * t_unscaled[j];
                }
                let p0 = a.p + ds * t_unscaled[n];
                // normal . dz (unscaled) with normal = t_scaled / w (so that the scaled
                // normal is t_scaled).
                let normal = tas.component_div(&w);
                self.correct_scaled(&u0, p0, &normal, &t_unscaled, &w)
            };
            let ok = match attempt {
                Ok(c) => {
                    let tb = c.tangent.component_div(&w);
                    let cosang = tb.dot(&tas) / (tb.norm() * tas.norm()).max(f64::MIN_POSITIVE);
                    let dp = (c.p - a.p).abs();
                    if cosang < cos_max && ds > s.ds_min * 2.0 {
                        last_reason = format!(
                            "tangent turned by {:.3} rad",
                            cosang.clamp(-1.0, 1.0).acos()
                        );
                        None
                    } else if dp > s.dp_max && ds > s.ds_min * 2.0 {
                        last_reason = format!("parameter step {dp:.3e} above dp_max");
                        ds *= (0.9 * s.dp_max / dp).clamp(0.1, 0.9) * 2.0;
                        None
                    } else {
                        Some(c)
                    }
                }
                Err(e) => {
                    last_reason = error_text(&e);
                    branch.failures += 1;
                    None
                }
            };
            let Some(c) = ok else {
                // After a run of failures, try once to leap over the trouble (e.g. a grazing
                // contact, where the Jacobian of a nonsmooth problem is not Lipschitz) with a
                // step twice the one that first failed; then go on halving to the floor.
                let first = *fail_ds.get_or_insert(ds);
                if !leapt && ds < first / 64.0 {
                    leapt = true;
                    ds = (2.0 * first).min(s.ds_max);
                    continue;
                }
                ds *= 0.5;
                if ds < s.ds_min {
                    let a = branch.points.last().expect("non-empty");
                    branch.stop = Stop::StepFloor {
                        p: a.p,
                        ds,
                        reason: last_reason,
                    };
                    return branch;
                }
                continue;
            };
            fail_ds = None;
            leapt = false;
            let iters = c.iterations;
            let b = match self.make_point(c, ds) {
                Ok(b) => b,
                Err(e) => {
                    last_reason = error_text(&e);
                    branch.failures += 1;
                    ds *= 0.5;
                    if ds < s.ds_min {
                        let a = branch.points.last().expect("non-empty");
                        branch.stop = Stop::StepFloor {
                            p: a.p,
                            ds,
                            reason: last_reason,
                        };
                        return branch;
                    }
                    continue;
                }
            };
            // Special points between a and b.
            let idx = branch.points.len();
            let a = branch.points.last().expect("non-empty").clone();
            let mut found = self.locate_all(&a, &b, &w, idx);
            found.sort_by(|x, y| {
                let dx = (x.point.p - a.p).abs();
                let dy = (y.point.p - a.p).abs();
                dx.total_cmp(&dy)
            });
            let stop = match check(&b, &found) {
                Verdict::Accept => None,
                Verdict::Stop(reason) => Some(reason),
                Verdict::Reject(reason) => {
                    last_reason = reason;
                    branch.failures += 1;
                    ds *= 0.5;
                    if ds < s.ds_min {
                        let a = branch.points.last().expect("non-empty");
                        branch.stop = Stop::StepFloor {
                            p: a.p,
                            ds,
                            reason: last_reason,
                        };
                        return branch;
                    }
                    continue;
                }
            };
            branch.special.extend(found);
            let pb = b.p;
            self.problem.accept(&b.u, b.p);
            branch.points.push(b);
            if let Some(reason) = stop {
                branch.stop = Stop::Caller(reason);
                return branch;
            }
            if pb < s.p_min || pb > s.p_max {
                branch.stop = Stop::ParameterBound;
                return branch;
            }
            if branch.points.len() > 8 && self.near_start(&branch, &w) {
                branch.stop = Stop::Closed;
                return branch;
            }
            // Step adaptation on the Newton iteration count.
            let fac = match iters {
                0..=2 => 1.6,
                3 => 1.25,
                4 => 1.0,
                5 => 0.8,
                _ => 0.6,
            };
            ds = (ds * fac).clamp(s.ds_min, s.ds_max);
        }
    }

    fn near_start(&self, branch: &Branch<P::Info>, w: &DVector<f64>) -> bool {
        let first = &branch.points[0];
        let last = branch.points.last().expect("non-empty");
        let n = first.u.len();
        let mut d = 0.0f64;
        for j in 0..n {
            d = d.max(((last.u[j] - first.u[j]) / w[j]).abs());
        }
        d = d.max(((last.p - first.p) / w[n]).abs());
        d < 0.5 * last.ds
            && last
                .tangent
                .iter()
                .zip(&first.tangent)
                .map(|(a, b)| a * b)
                .sum::<f64>()
                > 0.0
    }

    fn locate_all(
        &mut self,
        a: &Point<P::Info>,
        b: &Point<P::Info>,
        w: &DVector<f64>,
        after: usize,
    ) -> Vec<Special<P::Info>> {
        let n = a.u.len();
        let mut out = Vec::new();
        let k = a.tests.len().min(b.tests.len());
        for i in 0..k {
            let (ga, gb) = (a.tests[i], b.tests[i]);
            if ga.is_finite()
                && gb.is_finite()
                && ga * gb < 0.0
                && let Some(sp) = self.locate(a, b, w, TestKind::Problem(i), after)
            {
                out.push(sp);
            }
        }
        if a.tangent[n] * b.tangent[n] < 0.0
            && let Some(sp) = self.locate(a, b, w, TestKind::Turning, after)
        {
            out.push(sp);
        }
        out
    }

    fn test_value(p: &Point<P::Info>, kind: TestKind) -> f64 {
        match kind {
            TestKind::Problem(i) => p.tests[i],
            TestKind::Turning => p.tangent[p.tangent.len() - 1],
        }
    }

    /// Locates the zero of a test function between `a` and `b` (Illinois on the secant).
    fn locate(
        &mut self,
        a: &Point<P::Info>,
        b: &Point<P::Info>,
        w: &DVector<f64>,
        kind: TestKind,
        after: usize,
    ) -> Option<Special<P::Info>> {
        let s = self.settings;
        let n = a.u.len();
        let za = DVector::from_column_slice(&a.u).push(a.p);
        let zb = DVector::from_column_slice(&b.u).push(b.p);
        let d = &zb - &za;
        // Constraint normal (unscaled) such that the scaled normal is the scaled secant.
        let ds_sec = d.component_div(w);
        let seclen = ds_sec.norm();
        let normal = ds_sec.component_div(w);
        let orient = DVector::from_column_slice(&b.tangent);
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let (mut glo, mut ghi) = (Self::test_value(a, kind), Self::test_value(b, kind));
        let (mut plo, mut phi) = (a.p, b.p);
        let mut best: Option<Point<P::Info>> = None;
        let mut side = 0i32;
        let mut bisect = false;
        for it in 1..=s.locate_max_iter {
            // Converged when the bracket is narrow in the parameter or, near a turning point
            // where the parameter hardly moves, along the branch (scaled arclength).
            if (phi - plo).abs() <= s.locate_tol
                || (hi - lo) * seclen * s.p_weight <= s.locate_tol
                || hi - lo < 1e-14
            {
                let pt = best.clone().unwrap_or_else(|| {
                    if glo.abs() < ghi.abs() {
                        a.clone()
                    } else {
                        b.clone()
                    }
                });
                return Some(Special {
                    test: kind,
                    point: pt,
                    after,
                    p_bracket: (phi - plo).abs(),
                    converged: true,
                    iterations: it - 1,
                });
            }
            // Illinois steps first; bisection after 8 of them (a test function with a kink at
            // its zero, as the grazing measure, defeats the secant).
            let mut th = hi - ghi * (hi - lo) / (ghi - glo);
            if !(th > lo && th < hi) || it > 8 || bisect {
                th = 0.5 * (lo + hi);
            }
            let z0 = &za + &d * th;
            let u0 = z0.rows(0, n).into_owned();
            let c = match self.correct_scaled(&u0, z0[n], &normal, &orient, w) {
                Ok(c) => c,
                Err(_) if !bisect => {
                    // Retry from the middle of the bracket.
                    bisect = true;
                    continue;
                }
                Err(_) => break,
            };
            bisect = false;
            let pt = match self.make_point(c, 0.0) {
                Ok(p) => p,
                Err(_) => break,
            };
            let g = Self::test_value(&pt, kind);
            if !g.is_finite() {
                break;
            }
            let pp = pt.p;
            best = Some(pt);
            if g == 0.0 {
                return Some(Special {
                    test: kind,
                    point: best.expect("set"),
                    after,
                    p_bracket: 0.0,
                    converged: true,
                    iterations: it,
                });
            }
            if (g < 0.0) == (glo < 0.0) {
                lo = th;
                glo = g;
                plo = pp;
                if side == -1 {
                    ghi *= 0.5;
                }
                side = -1;
            } else {
                hi = th;
                ghi = g;
                phi = pp;
                if side == 1 {
                    glo *= 0.5;
                }
                side = 1;
            }
        }
        let pt = best.unwrap_or_else(|| {
            if glo.abs() < ghi.abs() {
                a.clone()
            } else {
                b.clone()
            }
        });
        Some(Special {
            test: kind,
            point: pt,
            after,
            p_bracket: (phi - plo).abs(),
            converged: false,
            iterations: s.locate_max_iter,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The circle u^2 + p^2 = 1 with test function u (zero at p = +-1... no: at u = 0).
    struct Circle;
    impl ContinuationProblem for Circle {
        type Info = ();
        fn dim(&self) -> usize {
            1
        }
        fn residual(&mut self, u: &[f64], p: f64, r: &mut [f64]) -> Result<(), AnalysisError> {
            r[0] = u[0] * u[0] + p * p - 1.0;
            Ok(())
        }
        fn jacobian(
            &mut self,
            u: &[f64],
            p: f64,
            r: &mut [f64],
            fu: &mut DMatrix<f64>,
            fp: &mut [f64],
        ) -> Result<(), AnalysisError> {
            self.residual(u, p, r)?;
            fu[(0, 0)] = 2.0 * u[0];
            fp[0] = 2.0 * p;
            Ok(())
        }
        fn analyse(&mut self, u: &[f64], p: f64) -> Result<Analysed<()>, AnalysisError> {
            Ok(Analysed {
                info: (),
                tests: vec![u[0] - 0.5, p - 0.25],
                residual: (u[0] * u[0] + p * p - 1.0).abs(),
            })
        }
    }

    #[test]
    fn circle_turning_points_and_closed_loop() {
        let settings = Settings {
            ds: 0.05,
            ds_max: 0.1,
            max_points: 1000,
            locate_tol: 1e-10,
            ..Settings::default()
        };
        let mut c = Continuation::new(Circle, settings);
        let start = c
            .first_point(&[1.0], 0.0, &[0.0, 1.0], &[0.0, 1.0])
            .unwrap();
        let br = c.follow(start);
        assert_eq!(br.stop, Stop::Closed, "{:?}", br.stop);
        let turning: Vec<f64> = br
            .special
            .iter()
            .filter(|s| s.test == TestKind::Turning)
            .map(|s| s.point.p)
            .collect();
        assert_eq!(turning.len(), 2, "{turning:?}");
        assert!(turning.iter().any(|p| (p - 1.0).abs() < 1e-9));
        assert!(turning.iter().any(|p| (p + 1.0).abs() < 1e-9));
        // u = 0.5 at p = +-sqrt(3)/2, p = 0.25 twice.
        let zeros: Vec<&Special<()>> = br
            .special
            .iter()
            .filter(|s| s.test == TestKind::Problem(0))
            .collect();
        assert_eq!(zeros.len(), 2);
        for z in zeros {
            assert!((z.point.p.abs() - 0.75f64.sqrt()).abs() < 1e-9);
            assert!(z.converged);
        }
        let q: Vec<&Special<()>> = br
            .special
            .iter()
            .filter(|s| s.test == TestKind::Problem(1))
            .collect();
        assert_eq!(q.len(), 2);
        for z in q {
            assert!((z.point.p - 0.25).abs() < 1e-10);
        }
    }

    #[test]
    fn parameter_bound_and_step_floor() {
        let settings = Settings {
            p_min: -0.5,
            p_max: 0.5,
            ..Settings::default()
        };
        let mut c = Continuation::new(Circle, settings);
        let start = c
            .first_point(&[1.0], 0.0, &[0.0, 1.0], &[0.0, 1.0])
            .unwrap();
        let br = c.follow(start);
        assert_eq!(br.stop, Stop::ParameterBound);
        assert!(br.points.last().unwrap().p > 0.5);
        // No solution near u = 3, p = 3: the first correction fails with a clear error.
        let mut c = Continuation::new(
            Circle,
            Settings {
                newton_max_iter: 3,
                ..settings
            },
        );
        let e = c
            .first_point(&[0.0], 3.0, &[0.0, 1.0], &[0.0, 1.0])
            .unwrap_err();
        assert!(matches!(e, AnalysisError::Newton(_)), "{e}");
    }

    /// F = u^2 - p: a fold at p = 0 with F_u singular there; and a problem that fails for
    /// p > 0.3, so that the step floor is reached.
    struct Wall;
    impl ContinuationProblem for Wall {
        type Info = ();
        fn dim(&self) -> usize {
            1
        }
        fn residual(&mut self, u: &[f64], p: f64, r: &mut [f64]) -> Result<(), AnalysisError> {
            if p > 0.3 {
                return Err(AnalysisError::InvalidInput("wall".into()));
            }
            r[0] = u[0] - p;
            Ok(())
        }
        fn jacobian(
            &mut self,
            u: &[f64],
            p: f64,
            r: &mut [f64],
            fu: &mut DMatrix<f64>,
            fp: &mut [f64],
        ) -> Result<(), AnalysisError> {
            self.residual(u, p, r)?;
            fu[(0, 0)] = 1.0;
            fp[0] = -1.0;
            Ok(())
        }
        fn analyse(&mut self, _u: &[f64], _p: f64) -> Result<Analysed<()>, AnalysisError> {
            Ok(Analysed {
                info: (),
                tests: vec![],
                residual: 0.0,
            })
        }
    }

    #[test]
    fn step_floor_keeps_the_partial_branch() {
        let mut c = Continuation::new(
            Wall,
            Settings {
                ds_min: 1e-6,
                ..Settings::default()
            },
        );
        let start = c
            .first_point(&[0.0], 0.0, &[0.0, 1.0], &[0.0, 1.0])
            .unwrap();
        let br = c.follow(start);
        match &br.stop {
            Stop::StepFloor { p, reason, .. } => {
                assert!(*p <= 0.3 && *p > 0.29, "{p}");
                assert!(reason.contains("wall"), "{reason}");
            }
            s => panic!("unexpected stop {s:?}"),
        }
        assert!(br.points.len() > 5);
    }
}
