//! The continuation as a stepper: [`Continuation::begin`] makes a [`Tracer`] from a converged
//! point, each [`Continuation::step`] tries one predictor-corrector step and says what
//! happened ([`Step`]), and the loop is the caller's: [`Continuation::trace`] (and the thin
//! wrappers [`Continuation::follow`], [`Continuation::follow_with`]) step until a [`Stop`],
//! calling an observer after every step. A stopped tracer can be resumed
//! ([`Tracer::resume`]) after a change of the settings.
//!
//! Step control (module docs of [`crate::continuation`]): after a failure the step is halved,
//! once leapt to twice the first failed step after six halvings, and the branch stops below
//! `ds_min`; after a success it grows or shrinks with the Newton iteration count (target 3).

use std::fmt;

use nalgebra::DVector;

use super::{
    Branch, CheckReason, Continuation, ContinuationProblem, Corrected, Point, Special, Stop,
    Verdict,
};
use crate::AnalysisError;
use crate::error::ErrorChain;

/// Why one attempted step failed (it is retried with a shorter step).
#[derive(Debug, Clone)]
pub enum StepFailure {
    /// The correction or the analysis of the corrected point failed.
    Problem(AnalysisError),
    /// The tangent turned by more than `max_angle`.
    TangentTurned {
        /// The angle (rad).
        angle: f64,
    },
    /// The parameter moved by more than `dp_max`.
    ParameterStep {
        /// The parameter change.
        dp: f64,
    },
    /// The caller's check rejected the point ([`Verdict::Reject`]).
    Rejected(CheckReason),
}

impl fmt::Display for StepFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Problem(e) => write!(f, "{}", ErrorChain(e)),
            Self::TangentTurned { angle } => write!(f, "tangent turned by {angle:.3} rad"),
            Self::ParameterStep { dp } => write!(f, "parameter step {dp:.3e} above dp_max"),
            Self::Rejected(r) => write!(f, "{r}"),
        }
    }
}

/// What one call of [`Continuation::step`] did.
#[derive(Debug, Clone)]
pub enum Step {
    /// A point was accepted at `index` of the branch; the last `located` entries of the
    /// branch's special points were located in this step.
    Accepted {
        /// Index of the new point.
        index: usize,
        /// How many special points the step located.
        located: usize,
    },
    /// The attempt failed; the next step tries the length `ds`.
    Retry {
        /// Why it failed.
        failure: StepFailure,
        /// The next step length.
        ds: f64,
    },
    /// The branch ended (the reason is also the branch's [`Branch::stop`]).
    Stopped(Stop),
}

/// A branch being traced: the branch so far and the step control's state.
#[derive(Debug, Clone)]
pub struct Tracer<I, T> {
    /// The branch so far (its `stop` is meaningful once [`Tracer::stopped`]).
    pub branch: Branch<I, T>,
    ds: f64,
    fail_ds: Option<f64>,
    leapt: bool,
    stopped: bool,
}

impl<I, T> Tracer<I, T> {
    /// Whether the branch has ended; the reason is `branch.stop`.
    pub fn stopped(&self) -> bool {
        self.stopped
    }

    /// The step length the next step tries.
    pub fn ds(&self) -> f64 {
        self.ds
    }

    /// Resumes a stopped branch from its last point with the step `ds` (e.g. after the
    /// engine's settings were changed).
    pub fn resume(&mut self, ds: f64) {
        self.stopped = false;
        self.ds = ds;
        self.fail_ds = None;
        self.leapt = false;
    }

    /// The branch.
    pub fn into_branch(self) -> Branch<I, T> {
        self.branch
    }

    fn stop(&mut self, stop: Stop) -> Step {
        self.stopped = true;
        self.branch.stop = stop.clone();
        Step::Stopped(stop)
    }
}

impl<P: ContinuationProblem> Continuation<P> {
    /// Follows the branch from the converged point `start` along its tangent until a
    /// [`Stop`] condition. Never returns an error: failures end the branch with the points
    /// computed so far.
    pub fn follow(&mut self, start: Point<P::Info>) -> Branch<P::Info, P::Test> {
        self.follow_with(start, |_, _| Verdict::Accept)
    }

    /// As [`Continuation::follow`], with a check called at every converged point, with the
    /// special points located in the step that led to it, that may accept it, reject it
    /// (the step is halved, as after a failed correction) or stop the branch there.
    pub fn follow_with<F>(&mut self, start: Point<P::Info>, check: F) -> Branch<P::Info, P::Test>
    where
        F: FnMut(&Point<P::Info>, &[Special<P::Info, P::Test>]) -> Verdict,
    {
        self.trace(start, check, |_, _| {})
    }

    /// The stepping loop: [`Continuation::begin`], then [`Continuation::step`] until the
    /// branch stops, calling `observe` with every step's outcome and the branch so far.
    pub fn trace<F, O>(
        &mut self,
        start: Point<P::Info>,
        mut check: F,
        mut observe: O,
    ) -> Branch<P::Info, P::Test>
    where
        F: FnMut(&Point<P::Info>, &[Special<P::Info, P::Test>]) -> Verdict,
        O: FnMut(&Step, &Branch<P::Info, P::Test>),
    {
        let mut tracer = self.begin(start);
        while !tracer.stopped() {
            let step = self.step(&mut tracer, &mut check);
            observe(&step, &tracer.branch);
        }
        tracer.into_branch()
    }

    /// A tracer at the converged point `start` (the problem is told of the point, see
    /// [`ContinuationProblem::accept`]); stopped at once with [`Stop::Error`] if the settings
    /// are invalid.
    pub fn begin(&mut self, start: Point<P::Info>) -> Tracer<P::Info, P::Test> {
        let mut tracer = Tracer {
            branch: Branch {
                points: vec![],
                special: vec![],
                stop: Stop::MaxPoints,
                failures: 0,
            },
            ds: self.settings.ds,
            fail_ds: None,
            leapt: false,
            stopped: false,
        };
        if let Err(e) = self.settings.validate() {
            tracer.branch.points.push(start);
            tracer.stop(Stop::Error(e));
            return tracer;
        }
        self.problem.accept(&start.u, start.p);
        tracer.branch.points.push(start);
        tracer
    }

    /// One step of the branch: predictor, corrector, the caller's `check`, the location of
    /// the special points and the stop rule ([`Continuation::stop_rule`]). A stopped tracer
    /// answers its stop again.
    pub fn step<F>(&mut self, tr: &mut Tracer<P::Info, P::Test>, check: &mut F) -> Step
    where
        F: FnMut(&Point<P::Info>, &[Special<P::Info, P::Test>]) -> Verdict,
    {
        if tr.stopped {
            return Step::Stopped(tr.branch.stop.clone());
        }
        if tr.branch.points.len() >= self.settings.max_points {
            return tr.stop(Stop::MaxPoints);
        }
        let a = tr.branch.points.last().expect("a tracer holds its start");
        let w = self.weights(&a.u, a.p);
        let c = match self.predict_correct(a, tr.ds, &w) {
            Ok(c) => c,
            Err((failure, ds)) => {
                if matches!(failure, StepFailure::Problem(_)) {
                    tr.branch.failures += 1;
                }
                tr.ds = ds;
                return self.leap_or_halve(tr, failure);
            }
        };
        tr.fail_ds = None;
        tr.leapt = false;
        let iters = c.iterations;
        let b = match self.make_point(c, tr.ds) {
            Ok(b) => b,
            Err(e) => return self.halve(tr, StepFailure::Problem(e)),
        };
        // Special points between a and b.
        let idx = tr.branch.points.len();
        let a = tr.branch.points.last().expect("non-empty").clone();
        let mut found = self.locate_all(&a, &b, &w, idx);
        found.sort_by(|x, y| {
            let dx = (x.point.p - a.p).abs();
            let dy = (y.point.p - a.p).abs();
            dx.total_cmp(&dy)
        });
        let caller_stop = match check(&b, &found) {
            Verdict::Accept => None,
            Verdict::Stop(reason) => Some(reason),
            Verdict::Reject(reason) => return self.halve(tr, StepFailure::Rejected(reason)),
        };
        let located = found.len();
        tr.branch.special.extend(found);
        self.problem.accept(&b.u, b.p);
        tr.branch.points.push(b);
        if let Some(reason) = caller_stop {
            return tr.stop(Stop::Caller(reason));
        }
        if let Some(stop) = self.stop_rule(&tr.branch, &w) {
            return tr.stop(stop);
        }
        tr.ds = (tr.ds * step_factor(iters)).clamp(self.settings.ds_min, self.settings.ds_max);
        Step::Accepted {
            index: idx,
            located,
        }
    }

    /// The stop rule after an accepted point: the parameter left `[p_min, p_max]`, or the
    /// branch (of more than eight points) came back to its first point.
    pub fn stop_rule(&self, branch: &Branch<P::Info, P::Test>, w: &DVector<f64>) -> Option<Stop> {
        let s = &self.settings;
        let pb = branch.points.last()?.p;
        if pb < s.p_min || pb > s.p_max {
            return Some(Stop::ParameterBound);
        }
        if branch.points.len() > 8 && near_start(branch, w) {
            return Some(Stop::Closed);
        }
        None
    }

    /// Predictor `z_0 = z_a + ds t_a` and corrector from the point `a` in the scaling `w`;
    /// a failure with the step length to go on from.
    fn predict_correct(
        &mut self,
        a: &Point<P::Info>,
        ds: f64,
        w: &DVector<f64>,
    ) -> Result<Corrected, (StepFailure, f64)> {
        let s = self.settings;
        let n = self.problem.dim();
        let ua = DVector::from_column_slice(&a.u);
        let ta = DVector::from_column_slice(&a.tangent);
        // Unit tangent in the current scaling.
        let mut tas = ta.component_div(w);
        let tn = tas.norm();
        if tn > 0.0 {
            tas /= tn;
        }
        let t_unscaled = tas.component_mul(w);
        let mut u0 = ua;
        for j in 0..n {
            u0[j] += ds * t_unscaled[j];
        }
        let p0 = a.p + ds * t_unscaled[n];
        // normal . dz (unscaled) with normal = t_scaled / w (so that the scaled normal is
        // t_scaled).
        let normal = tas.component_div(w);
        let c = self
            .correct_scaled(&u0, p0, &normal, &t_unscaled, w)
            .map_err(|e| (StepFailure::Problem(e), ds))?;
        let tb = c.tangent.component_div(w);
        let cosang = tb.dot(&tas) / (tb.norm() * tas.norm()).max(f64::MIN_POSITIVE);
        let dp = (c.p - a.p).abs();
        if cosang < s.max_angle.cos() && ds > s.ds_min * 2.0 {
            let angle = cosang.clamp(-1.0, 1.0).acos();
            Err((StepFailure::TangentTurned { angle }, ds))
        } else if dp > s.dp_max && ds > s.ds_min * 2.0 {
            let ds = ds * (0.9 * s.dp_max / dp).clamp(0.1, 0.9) * 2.0;
            Err((StepFailure::ParameterStep { dp }, ds))
        } else {
            Ok(c)
        }
    }

    /// After a failed correction: after a run of failures, try once to leap over the trouble
    /// (e.g. a grazing contact, where the Jacobian of a nonsmooth problem is not Lipschitz)
    /// with a step twice the one that first failed; then go on halving to the floor.
    fn leap_or_halve(&self, tr: &mut Tracer<P::Info, P::Test>, failure: StepFailure) -> Step {
        let first = *tr.fail_ds.get_or_insert(tr.ds);
        if !tr.leapt && tr.ds < first / 64.0 {
            tr.leapt = true;
            tr.ds = (2.0 * first).min(self.settings.ds_max);
            return Step::Retry { failure, ds: tr.ds };
        }
        self.floor_or_retry(tr, failure)
    }

    /// After a failed analysis or a rejected point: counted as a failure, the step halved.
    fn halve(&self, tr: &mut Tracer<P::Info, P::Test>, failure: StepFailure) -> Step {
        tr.branch.failures += 1;
        self.floor_or_retry(tr, failure)
    }

    /// Halves the step; below `ds_min` the branch stops at its last point.
    fn floor_or_retry(&self, tr: &mut Tracer<P::Info, P::Test>, failure: StepFailure) -> Step {
        tr.ds *= 0.5;
        if tr.ds < self.settings.ds_min {
            let p = tr.branch.points.last().expect("non-empty").p;
            let ds = tr.ds;
            return tr.stop(Stop::StepFloor {
                p,
                ds,
                reason: failure,
            });
        }
        Step::Retry { failure, ds: tr.ds }
    }
}

/// Step adaptation on the Newton iteration count (target 3).
fn step_factor(iterations: usize) -> f64 {
    match iterations {
        0..=2 => 1.6,
        3 => 1.25,
        4 => 1.0,
        5 => 0.8,
        _ => 0.6,
    }
}

/// Whether the last point of `branch` is back at its first (within half the last step, in
/// the scaling `w`, with the tangent pointing the same way).
fn near_start<I, T>(branch: &Branch<I, T>, w: &DVector<f64>) -> bool {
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
