//! Construction, the step loop and the convenience drivers of [`Integrator`].
//!
//! A step is attempted from the current point `(t, x)` with `f = f(t, x)` known; a rejected
//! attempt is retried with the controller's smaller step (`control`), an attempt with
//! non-finite stages with a quarter of the step, and one that straddles a kink (when the
//! pieces are not continued beyond their surfaces) up to the kink of its cubic Hermite
//! interpolant. When the system continues its smooth pieces ([`System::continues_pieces`]),
//! every attempt from `(t, x)` evaluates the field of the piece `x` lies in
//! ([`System::rhs_in_mode`]). The accepted step then passes through the location of
//! switching surfaces and user events (`crossings`) and is committed: the solution moves to
//! the step's end, or restarts strictly past the surface it crossed, where the method's
//! caches are reset before the next attempt.
//!
//! Each side of a kink starts with the step size the controller proposed after the first step
//! on that side at the previous crossing of the same kind (surface and direction): the time
//! scales differ across a kink (a stiff flange spring on one side, none on the other), so the
//! step before the kink says little about the step after it.

use super::{EventRecord, Integrator, IntegratorError, MEMO, OVERSHOOT, Options};
use super::{Stats, StepEnd, StepOutcome, SurfaceRecord};
use crate::System;
use crate::events::EventSet;
use crate::method::{Method, StepRequest};
use crate::system::{InMode, mode_at};

impl<S: System<N>, M: Method<N>, const N: usize> Integrator<S, M, N> {
    /// A new integrator at `(t0, x0)`. Fails on unusable tolerances, a non-finite start, or a
    /// method that needs an analytic Jacobian the system does not have.
    pub fn new(
        sys: S,
        method: M,
        t0: f64,
        x0: [f64; N],
        opts: Options,
    ) -> Result<Self, IntegratorError> {
        if method.requires_analytic_jacobian() && !sys.has_analytic_jacobian() {
            return Err(IntegratorError::AnalyticJacobianRequired {
                method: method.name(),
            });
        }
        if !opts.tol.is_usable() {
            return Err(IntegratorError::InvalidTolerances {
                rtol: opts.tol.rtol,
                atol: opts.tol.atol,
            });
        }
        let mut fx = [0.0; N];
        sys.rhs(t0, &x0, &mut fx);
        if !t0.is_finite() || x0.iter().chain(fx.iter()).any(|v| !v.is_finite()) {
            return Err(IntegratorError::NonFinite { t: t0 });
        }
        let sys_pieces = sys.continues_pieces();
        let n_surfaces = sys.surface_count();
        let mut it = Self {
            sys,
            method,
            opts,
            t: t0,
            x: x0,
            fx,
            h: 0.0,
            step_t0: t0,
            step_h: 0.0,
            dense_ready: false,
            reset_pending: false,
            memo: [[0.0; 2]; MEMO],
            memo_pending: None,
            snapped: None,
            pieces: opts.locate_surfaces && sys_pieces && n_surfaces > 0 && n_surfaces <= 64,
            step_mode: 0,
            attempts: 0,
            stats: Stats {
                driver_rhs: 1,
                ..Stats::default()
            },
        };
        it.h = match opts.h_init {
            Some(h) if h > 0.0 => h.min(opts.h_max),
            _ => it.initial_step(),
        };
        Ok(it)
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn x(&self) -> &[f64; N] {
        &self.x
    }

    /// The step size the next step will try.
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Counters so far.
    pub fn stats(&self) -> Stats {
        Stats {
            method: self.method.evaluations(),
            ..self.stats
        }
    }

    /// The system.
    pub fn system(&self) -> &S {
        &self.sys
    }

    /// The method (e.g. to ask an [`crate::method::Auto`] how often it switched).
    pub fn method(&self) -> &M {
        &self.method
    }

    /// Start time of the last step (the dense output covers `[last_step_start, t]`).
    pub fn last_step_start(&self) -> f64 {
        self.step_t0
    }

    /// Restarts at `(t, x)`, e.g. after the caller changed the state; keeps the step size.
    pub fn restart(&mut self, t: f64, x: [f64; N]) -> Result<(), IntegratorError> {
        self.sys.rhs(t, &x, &mut self.fx);
        self.stats.driver_rhs += 1;
        if x.iter().chain(self.fx.iter()).any(|v| !v.is_finite()) {
            return Err(IntegratorError::NonFinite { t });
        }
        self.t = t;
        self.x = x;
        self.step_t0 = t;
        self.step_h = 0.0;
        self.dense_ready = false;
        self.method.reset();
        Ok(())
    }

    /// The solution at `tq` from the dense output of the last step, `tq` in
    /// `[last_step_start, t]`.
    pub fn dense(&mut self, tq: f64) -> Result<[f64; N], IntegratorError> {
        let t1 = self.t;
        let slack = 4.0 * f64::EPSILON * t1.abs().max(1.0);
        if tq < self.step_t0 - slack || tq > t1 + slack {
            return Err(IntegratorError::OutsideStep {
                t: tq,
                t0: self.step_t0,
                t1,
            });
        }
        if self.step_h == 0.0 || tq >= t1 {
            return Ok(self.x);
        }
        Ok(self.dense_theta((tq - self.step_t0) / self.step_h))
    }

    pub(super) fn dense_theta(&mut self, theta: f64) -> [f64; N] {
        self.prepare_dense();
        let mut out = [0.0; N];
        self.method
            .dense(theta.clamp(0.0, 1.0 + OVERSHOOT), &mut out);
        out
    }

    /// Component `k` of [`Integrator::dense_theta`], bit for bit.
    pub(super) fn dense_theta_component(&mut self, theta: f64, k: usize) -> f64 {
        self.prepare_dense();
        self.method
            .dense_component(theta.clamp(0.0, 1.0 + OVERSHOOT), k)
    }

    /// Makes the method's dense output of the step just taken available (on the step's piece).
    fn prepare_dense(&mut self) {
        if self.dense_ready {
            return;
        }
        if self.pieces {
            let sys = InMode {
                sys: &self.sys,
                mode: self.step_mode,
            };
            self.method.prepare_dense(&sys);
        } else {
            self.method.prepare_dense(&self.sys);
        }
        self.dense_ready = true;
    }

    /// Integrates to `t_end` with no events.
    pub fn integrate_to(&mut self, t_end: f64) -> Result<(), IntegratorError> {
        self.integrate_with_events(t_end, &crate::NoEvents, &mut |_| {})
            .map(|_| ())
    }

    /// Integrates to `t_end`, passing every located event (and surface crossing) to
    /// `on_event`; returns the terminal event if one stopped the integration.
    pub fn integrate_with_events<E: EventSet<N>, F: FnMut(&EventRecord<N, E::Event>)>(
        &mut self,
        t_end: f64,
        events: &E,
        on_event: &mut F,
    ) -> Result<Option<EventRecord<N, E::Event>>, IntegratorError> {
        loop {
            match self.step(t_end, events, on_event)? {
                StepOutcome::Step => {}
                StepOutcome::Reached => return Ok(None),
                StepOutcome::Terminal(e) => return Ok(Some(e)),
            }
        }
    }

    /// Integrates to `t_end` and calls `out(t, x)` at `t0, t0 + dt, ...` (from the dense
    /// output), including `t_end` itself when it lies on the grid.
    pub fn sample<F: FnMut(f64, &[f64; N])>(
        &mut self,
        t_end: f64,
        dt: f64,
        out: &mut F,
    ) -> Result<(), IntegratorError> {
        let t0 = self.t;
        let mut k: u64 = 0;
        let grid = |k: u64| t0 + k as f64 * dt;
        out(t0, &self.x);
        k += 1;
        let tiny = 1e-9 * dt;
        loop {
            let outcome = self.step(t_end, &crate::NoEvents, &mut |_| {})?;
            while grid(k) <= self.t + tiny && grid(k) <= t_end + tiny {
                let tk = grid(k).min(self.t);
                let xk = self.dense(tk)?;
                out(grid(k), &xk);
                k += 1;
            }
            if matches!(outcome, StepOutcome::Reached) {
                return Ok(());
            }
        }
    }

    /// Takes one accepted step towards `t_end`, handling switching surfaces and events.
    pub fn step<E: EventSet<N>, F: FnMut(&EventRecord<N, E::Event>)>(
        &mut self,
        t_end: f64,
        events: &E,
        on_event: &mut F,
    ) -> Result<StepOutcome<N, E::Event>, IntegratorError> {
        if !(t_end >= self.t) {
            return Err(if t_end.is_nan() {
                IntegratorError::NanEnd { t: self.t }
            } else {
                IntegratorError::Backwards { t_end, t: self.t }
            });
        }
        if t_end == self.t {
            return Ok(StepOutcome::Reached);
        }
        let mut h = self.h.min(self.opts.h_max);
        let mut reaches_end = false;
        if self.t + h >= t_end || self.t + 1.01 * h >= t_end {
            h = t_end - self.t;
            reaches_end = true;
        }
        let (mut x1, mut f1, err) = self.attempt_until_accepted(&mut h, &mut reaches_end, t_end)?;
        // The accepted step starts here (a surface reached within a rounding-level time may
        // have been crossed by `snap_across` before it).
        let (t0, x0, f0) = (self.t, self.x, self.fx);
        if let Some(rec) = self.snapped.take() {
            on_event(&rec.record());
        }
        let h_next = self.next_step_size(h, err, false);
        if let Some((i, r)) = self.memo_pending.take() {
            self.memo[i][r] = h_next;
        }
        let mut end = StepEnd {
            h,
            h_next,
            reaches_end,
            theta_end: 1.0,
            crossing: None,
            end_crossing: None,
        };
        // Switching surfaces: redo the step so that it ends on the first crossing.
        if self.opts.locate_surfaces && self.sys.surface_count() > 0 {
            self.end_on_first_crossing(t0, (&x0, &f0), (&mut x1, &mut f1), t_end, &mut end)?;
        }
        self.set_step(t0, end.h);
        // User events on the final step, in time order; a terminal one truncates.
        let terminal = if events.count() > 0 {
            self.locate_user_events(t0, (&x0, &f0), (&x1, &f1), events, on_event, &mut end)
        } else {
            None
        };
        self.commit(t0, t_end, (&x1, &f1), &mut end, on_event);
        if let Some(rec) = terminal {
            return Ok(StepOutcome::Terminal(rec));
        }
        if end.reaches_end && end.theta_end >= 1.0 {
            return Ok(StepOutcome::Reached);
        }
        Ok(StepOutcome::Step)
    }

    /// Commits the (possibly truncated) step `end` from `t0` to `x1`, `f1 = f(x1)`: the new time, state and
    /// derivative (restarted past a crossing where the step was truncated or crosses at its
    /// end; `end.theta_end` then moves strictly past the surface) and the next step size.
    /// Inlined into [`Integrator::step`], its one caller, as are the surface and event stages:
    /// the step keeps its end state in place instead of passing it between functions.
    #[inline(always)]
    fn commit<E, F: FnMut(&EventRecord<N, E>)>(
        &mut self,
        t0: f64,
        t_end: f64,
        (x1, f1): (&[f64; N], &[f64; N]),
        end: &mut StepEnd,
        on_event: &mut F,
    ) {
        let (h, reaches_end) = (end.h, end.reaches_end);
        self.stats.accepted += 1;
        self.method.accepted();
        let restart = match (end.end_crossing, end.crossing) {
            (Some(tau), Some((i, rising))) => {
                // Just past the crossing, on the tangent at the end of the step.
                let mut x = *x1;
                for n in 0..N {
                    x[n] += tau * f1[n];
                }
                let t = t0 + h + tau;
                let at = SurfaceRecord {
                    surface: i,
                    t,
                    x,
                    rising,
                };
                Some((t, x, Some(at)))
            }
            _ => {
                let stop = reaches_end.then_some(t_end);
                let crossing = end.crossing;
                self.restart_in_step(t0, h, x1, stop, &mut end.theta_end, crossing)
            }
        };
        if let Some((te, xe, at)) = restart {
            if let Some(at) = at {
                self.stats.surface_crossings += 1;
                if at.surface < MEMO {
                    self.memo_pending = Some((at.surface, usize::from(at.rising)));
                }
                on_event(&at.record());
            }
            self.t = te;
            self.x = xe;
            self.sys.rhs(te, &xe, &mut self.fx);
            self.stats.driver_rhs += 1;
            // The method's caches are stale from here on, but its dense output must keep
            // serving the step just taken: reset it before the next attempt.
            self.reset_pending = true;
        } else {
            self.t = if reaches_end { t_end } else { t0 + h };
            self.x = *x1;
            self.fx = *f1;
        }
        self.h = end.h_next.min(self.opts.h_max);
        // Across a kink the time scales change (the flange spring is stiff): start the other
        // side with the step the controller proposed there after the previous crossing of this
        // kind (in either direction: the step before the kink says nothing about the far side).
        // Recording the proposal rather than the step taken lets the memo grow towards the
        // step the far side allows instead of repeating the first, cautious, step forever.
        if let Some((i, r)) = self.memo_pending
            && self.memo[i][r] > 0.0
        {
            self.h = self.memo[i][r].min(self.opts.h_max);
        }
    }

    /// Records the step of size `h` from `t0` as the one whose dense output the method holds.
    pub(super) fn set_step(&mut self, t0: f64, h: f64) {
        self.step_t0 = t0;
        self.step_h = h;
    }

    /// Attempts steps from the current point, shrinking `h` until one is accepted.
    pub(super) fn attempt_until_accepted(
        &mut self,
        h: &mut f64,
        reaches_end: &mut bool,
        t_end: f64,
    ) -> Result<([f64; N], [f64; N], f64), IntegratorError> {
        let t0 = self.t;
        let mode = if self.pieces {
            mode_at(&self.sys, t0, &self.x)
        } else {
            0
        };
        loop {
            if self.attempts >= self.opts.max_steps {
                return Err(IntegratorError::TooManySteps {
                    max: self.opts.max_steps,
                    t: t0,
                    h: *h,
                });
            }
            if *h <= 8.0 * f64::EPSILON * t0.abs().max(1e-300) || *h < 1e-300 {
                return Err(IntegratorError::StepSizeUnderflow { t: t0, h: *h });
            }
            self.attempts += 1;
            self.dense_ready = false;
            if self.reset_pending {
                self.method.reset();
                self.reset_pending = false;
            }
            let res = if self.pieces {
                self.step_mode = mode;
                let sys = InMode {
                    sys: &self.sys,
                    mode,
                };
                self.method.attempt(
                    &sys,
                    &StepRequest::new(t0, &self.x, &self.fx, *h, &self.opts.tol),
                )
            } else {
                self.method.attempt(
                    &self.sys,
                    &StepRequest::new(t0, &self.x, &self.fx, *h, &self.opts.tol),
                )
            };
            match res {
                Ok(a) if a.error <= 1.0 && a.error.is_finite() => {
                    self.set_step(t0, *h);
                    return Ok((a.x1, a.f1, a.error));
                }
                Ok(a) => {
                    self.stats.rejected += 1;
                    let shrink = self.next_step_size(*h, a.error, true);
                    // A rejected step that straddles a kink is retried up to the kink (from
                    // its Hermite interpolant), not merely shrunk by the error estimate, which
                    // the kink dominates.
                    let floor = 64.0 * f64::EPSILON * t0.abs().max(1.0);
                    *h = match self.straddled_kink(*h, &a.x1, &a.f1) {
                        Some((i, theta, rising)) if theta * *h <= floor => {
                            self.snap_across(i, rising, theta * *h)?;
                            if *reaches_end || self.t + *h > t_end {
                                *h = t_end - self.t;
                                *reaches_end = true;
                            }
                            return self.attempt_until_accepted(h, reaches_end, t_end);
                        }
                        Some((_, theta, _)) => theta * *h,
                        None => shrink,
                    };
                }
                Err(_) => {
                    self.stats.rejected += 1;
                    *h *= 0.25;
                }
            }
            if *reaches_end && t0 + *h < t_end {
                *reaches_end = false;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::Dop853;

    /// `x' = -x`.
    struct Decay;

    impl System<1> for Decay {
        fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
            dx[0] = -x[0];
        }
    }

    #[test]
    fn unusable_tolerances_are_refused_before_any_step() {
        let start = |rtol: f64, atol: f64| {
            Integrator::new(
                Decay,
                Dop853::new(),
                0.0,
                [1.0],
                Options::with_tol(rtol, atol),
            )
        };
        for (rtol, atol) in [
            (1.0, 1e-12),
            (2.0, 1e-12),
            (-1e-9, 1e-12),
            (1e-9, -1e-12),
            (0.0, 0.0),
            (f64::NAN, 1e-12),
            (1e-9, f64::INFINITY),
        ] {
            match start(rtol, atol) {
                Err(IntegratorError::InvalidTolerances { .. }) => {}
                other => panic!("rtol {rtol}, atol {atol}: {:?}", other.map(|_| ())),
            }
        }
        // The limits themselves: a pure absolute or a pure relative tolerance, rtol just
        // below 1.
        for (rtol, atol) in [(0.0, 1e-9), (1e-9, 0.0), (0.999, 1e-12)] {
            let mut it = start(rtol, atol).unwrap();
            it.integrate_to(1.0).unwrap();
            assert!(
                (it.x()[0] - (-1.0f64).exp()).abs() < 1e-6_f64.max(2.0 * rtol),
                "rtol {rtol}, atol {atol}: x(1) = {}",
                it.x()[0]
            );
        }
    }
}
