//! The stepper-first integration driver.
//!
//! [`Integrator::step`] takes one accepted step of any [`Method`] and says why it stopped
//! ([`StepOutcome`]): an ordinary internal step, the requested end time reached, or a terminal
//! event. Convenience drivers ([`Integrator::integrate_to`], [`Integrator::sample`]) are loops
//! over it.
//!
//! ## Step-size control
//! Elementary controller (Hairer, Norsett & Wanner, *Solving ODEs I*, II.4):
//! `h_new = h min(5, max(0.2, 0.9 err^(-1/q)))`, no growth right after a rejection, with `q`
//! the method's [`Method::error_exponent`]. The initial step follows Hairer's `hinit`.
//!
//! ## Switching surfaces (kinks)
//! After every accepted step each surface `s_i(t, x)` of the system is screened on the cubic
//! Hermite interpolant through `(x0, f0, x1, f1)`. A sign change, or an interior extremum of
//! the sampled values that comes within the step's variation of zero, triggers a search on the
//! method's own dense output: sign changes between samples are bracketed, and interior extrema
//! are refined by golden-section search, so that a grazing pass that enters and leaves the
//! surface within one step (same sign at both ends) is found as two roots (between values of
//! one sign the refinement stops as soon as a curvature bound settles that the extremum keeps
//! that sign: most extrema near a kink do not reach it). Roots are
//! bracketed by Brent's method to a relative accuracy of `1e-13` in `t`. An affine surface
//! ([`System::surfaces_affine`]) makes an exact cubic along the interpolant, known from four of
//! its values; the screen then first checks the cubic's Bernstein coefficients and skips the
//! sampling where they lie well clear of zero (most steps, far from every kink). A coordinate
//! surface `x[k] - level` ([`System::surface_axis`]; likewise an event with
//! [`EventSet::axis`]) is searched on component `k` of the dense output alone, with the same
//! values as on the whole state.
//!
//! When the first crossing lies inside the step, the step is **redone** from its start with
//! the step size that ends on the crossing; the solution is then restarted on the far side of
//! the surface (the right end of the final root bracket), so that every step sees one smooth
//! branch of the vector field, the step-size control never straddles the kink, and the
//! Jacobian used by the variational equations is that of the side the solution is on. (The
//! redo costs one attempt per crossing; restarting from the dense output of the long step
//! instead would save it, but on the wheelset that is 5 to 30 times less accurate, the dense
//! output being of lower order than the step.) The redone step ends on the crossing to the
//! accuracy of the long step's dense output (about 1e-7 of the step on the wheelset at rtol
//! 1e-8, before or after it); where the tangent at its end crosses within 1e-6 of the step,
//! the solution restarts just past the crossing on the tangent (`crossing_at_end`, which
//! bounds the error), without the redone step's own dense output; otherwise that is searched,
//! slightly past its end too.
//!
//! When the system continues its smooth pieces beyond the surfaces
//! ([`System::continues_pieces`]), every stage of a step is evaluated on the piece of the
//! step's start ([`System::rhs_in_mode`]), so a step that runs past a surface integrates a
//! smooth vector field, its error estimate knows nothing of the kink, and it is accepted or
//! rejected on its merits; its dense output, the solution up to the first crossing, locates
//! the crossing, and the redone step (on the same piece, shorter, so accepted) ends there. This
//! is the classical switching-function treatment of discontinuous right-hand sides (Hairer,
//! Norsett & Wanner, *Solving ODEs I*, II.6): no attempt is rejected because of a kink.
//! Otherwise a rejected attempt that straddles a kink is retried up to the kink of its cubic
//! Hermite interpolant.
//!
//! Each side of a kink starts with the step size the controller proposed after the first step
//! on that side at the previous crossing of the same kind (surface and direction): the time
//! scales differ across a kink (a stiff flange spring on one side, none on the other), so the
//! step before the kink says little about the step after it.
//!
//! ## Events
//! User event functions ([`EventSet`]) are screened and located the same way (affine ones, such
//! as a [`crate::Section`], on their cubic) on the final dense output of each accepted step,
//! after the kink handling; every crossing in the requested direction is
//! passed to the caller's callback in time order, and a terminal one ends the step there.

use crate::events::EventSet;
use crate::method::{Evaluations, Method};
use crate::system::{InMode, Mode, mode_at};
use crate::{System, Tolerances};

/// Number of sub-intervals used to screen and search a step for crossings.
const SAMPLES: usize = 8;

/// Number of switching surfaces whose post-crossing step size is remembered.
const MEMO: usize = 8;

/// How far past the end of a redone step (as a fraction of it) a crossing is still looked
/// for on the extrapolated dense output.
const OVERSHOOT: f64 = 1e-6;

/// Where and how a step restarts: time, state, and the surface crossing it records.
type Restart<const N: usize> = (f64, [f64; N], Option<(usize, EventRecord<N>)>);

/// Options of the driver.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Options {
    /// Error tolerances.
    pub tol: Tolerances,
    /// First step size; `None` selects one automatically.
    pub h_init: Option<f64>,
    /// Largest step size.
    pub h_max: f64,
    /// Maximum number of attempted steps (accepted plus rejected) over the life of the
    /// integrator; exceeding it is an error, never a silent stop.
    pub max_steps: u64,
    /// Locate switching surfaces and restart on them (default `true`).
    pub locate_surfaces: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            tol: Tolerances::default(),
            h_init: None,
            h_max: f64::INFINITY,
            max_steps: 10_000_000,
            locate_surfaces: true,
        }
    }
}

impl Options {
    /// Options with the given tolerances and defaults otherwise.
    pub fn with_tol(rtol: f64, atol: f64) -> Self {
        Self {
            tol: Tolerances::new(rtol, atol),
            ..Self::default()
        }
    }
}

/// Counters of an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Accepted steps (a step redone to end on a switching surface counts once).
    pub accepted: u64,
    /// Rejected step attempts (error too large or non-finite stages).
    pub rejected: u64,
    /// Steps redone to end on a switching surface.
    pub redone: u64,
    /// Restarts on switching surfaces.
    pub surface_crossings: u64,
    /// Right-hand-side evaluations by the driver itself (after restarts).
    pub driver_rhs: u64,
    /// Evaluations by the method.
    pub method: Evaluations,
}

impl Stats {
    /// Total right-hand-side evaluations.
    pub fn rhs(&self) -> u64 {
        self.driver_rhs + self.method.rhs
    }
}

/// What kind of crossing an [`EventRecord`] describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum EventKind {
    /// User event function `i` of the [`EventSet`].
    User(usize),
    /// Switching surface `i` of the system.
    Surface(usize),
}

/// A located crossing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventRecord<const N: usize> {
    /// Which function crossed zero.
    pub kind: EventKind,
    /// Time of the crossing.
    pub t: f64,
    /// State at the crossing.
    pub x: [f64; N],
    /// Whether the function was increasing through zero.
    pub rising: bool,
}

/// Why [`Integrator::step`] returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome<const N: usize> {
    /// An accepted internal step.
    Step,
    /// The end time was reached exactly.
    Reached,
    /// A terminal user event stopped the step; the state is at the event.
    Terminal(EventRecord<N>),
}

/// Failure of an integration, with where and why.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum IntegratorError {
    /// The step size fell below what the floating-point time can resolve.
    #[error(
        "step size underflow at t = {t:.9e} (h = {h:.3e}): the problem may be too stiff for the method or singular"
    )]
    StepSizeUnderflow {
        /// Time.
        t: f64,
        /// Step size.
        h: f64,
    },
    /// The caller's limit on the number of steps was reached.
    #[error(
        "maximum number of steps ({max}) reached at t = {t:.9e} (h = {h:.3e}); raise the limit or loosen the tolerances"
    )]
    TooManySteps {
        /// The limit.
        max: u64,
        /// Time.
        t: f64,
        /// Step size.
        h: f64,
    },
    /// The tolerances are not usable ([`Tolerances::is_usable`]).
    #[error(
        "tolerances rtol = {rtol:e}, atol = {atol:e} are not usable: both must be finite and not negative, not both zero, and rtol below 1"
    )]
    InvalidTolerances {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// The initial state or the vector field there was not finite.
    #[error("non-finite state or vector field at t = {t:.9e}")]
    NonFinite {
        /// Time.
        t: f64,
    },
    /// A requested time lies outside the last step.
    #[error("time {t:.9e} outside the last step [{t0:.9e}, {t1:.9e}]")]
    OutsideStep {
        /// Requested time.
        t: f64,
        /// Start of the step.
        t0: f64,
        /// End of the step.
        t1: f64,
    },
    /// The end time lies before the current time.
    #[error("end time {t_end:.9e} lies before the current time {t:.9e}")]
    Backwards {
        /// Requested end time.
        t_end: f64,
        /// Current time.
        t: f64,
    },
    /// The method needs the system's analytic Jacobian ([`Method::requires_analytic_jacobian`])
    /// and the system has none ([`System::has_analytic_jacobian`]).
    #[error(
        "the {method} method needs the system's analytic Jacobian, and the system supplies none (System::has_analytic_jacobian is false): use an explicit method or implement the Jacobian"
    )]
    AnalyticJacobianRequired {
        /// The method's name ([`Method::name`]).
        method: &'static str,
    },
    /// The end time is NaN (which no step could reach: without this check the integration
    /// would run on until the step limit).
    #[error("end time is not a number (NaN), at t = {t:.9e}")]
    NanEnd {
        /// Current time.
        t: f64,
    },
}

/// Integrates `sys` with `method`, forward in time.
#[derive(Debug, Clone)]
pub struct Integrator<S, M, const N: usize> {
    sys: S,
    method: M,
    opts: Options,
    t: f64,
    x: [f64; N],
    fx: [f64; N],
    h: f64,
    /// Start, size and start state of the step whose dense output is held by the method.
    step_t0: f64,
    step_h: f64,
    step_x0: [f64; N],
    step_f0: [f64; N],
    step_x1: [f64; N],
    step_f1: [f64; N],
    dense_ready: bool,
    reset_pending: bool,
    /// The step size the controller proposed after the first accepted step that followed the
    /// last crossing of surface `i` in each direction: the next crossing of the same kind
    /// starts with it (0 = none yet).
    memo: [[f64; 2]; MEMO],
    memo_pending: Option<(usize, usize)>,
    /// A crossing made by [`Self::snap_across`] during the current step, to be reported.
    snapped: Option<EventRecord<N>>,
    /// Whether the steps are taken on the smooth piece of their start
    /// ([`System::continues_pieces`], with surfaces located).
    pieces: bool,
    /// The piece the last attempted step was taken on.
    step_mode: Mode,
    attempts: u64,
    stats: Stats,
}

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
            step_x0: x0,
            step_f0: fx,
            step_x1: x0,
            step_f1: fx,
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

    fn dense_theta(&mut self, theta: f64) -> [f64; N] {
        self.prepare_dense();
        let mut out = [0.0; N];
        self.method
            .dense(theta.clamp(0.0, 1.0 + OVERSHOOT), &mut out);
        out
    }

    /// Component `k` of [`Integrator::dense_theta`], bit for bit.
    fn dense_theta_component(&mut self, theta: f64, k: usize) -> f64 {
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
    pub fn integrate_with_events<E: EventSet<N>, F: FnMut(&EventRecord<N>)>(
        &mut self,
        t_end: f64,
        events: &E,
        on_event: &mut F,
    ) -> Result<Option<EventRecord<N>>, IntegratorError> {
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
    pub fn step<E: EventSet<N>, F: FnMut(&EventRecord<N>)>(
        &mut self,
        t_end: f64,
        events: &E,
        on_event: &mut F,
    ) -> Result<StepOutcome<N>, IntegratorError> {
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
            on_event(&rec);
        }
        let mut h_next = self.next_step_size(h, err, false);
        if let Some((i, r)) = self.memo_pending.take() {
            self.memo[i][r] = h_next;
        }

        // Switching surfaces: redo the step so that it ends on the first crossing.
        let mut theta_end = 1.0;
        let mut crossing: Option<(usize, bool)> = None;
        // A crossing within a hair of the end of a redone step: the time from its end to the
        // restart just past the crossing, along the tangent (`crossing_at_end`).
        let mut end_crossing: Option<f64> = None;
        if self.opts.locate_surfaces && self.sys.surface_count() > 0 {
            // Look slightly past the end too: a step that ends a hair before a surface must
            // not leave the next step to start on the near side of it.
            let reach = if reaches_end { 1.0 } else { 1.0 + OVERSHOOT };
            if let Some((i, theta, far, rising)) =
                self.first_surface_crossing_within(t0, h, &x0, &f0, &x1, &f1, reach)
            {
                let negligible = 1e-10 * h + 1e3 * f64::EPSILON * t0.abs();
                if theta * h <= negligible || (1.0 - theta) * h <= negligible {
                    // At the very start or end of the step: restart just past it.
                    theta_end = far;
                    crossing = Some((i, rising));
                } else {
                    let mut h_redo = theta * h;
                    self.stats.redone += 1;
                    let mut short = false;
                    let (rx1, rf1, rerr) =
                        self.attempt_until_accepted(&mut h_redo, &mut short, t_end)?;
                    x1 = rx1;
                    f1 = rf1;
                    h_next = h_next.min(self.next_step_size(h_redo, rerr, false).max(h_redo));
                    h = h_redo;
                    reaches_end = false;
                    // The redone step ends on the crossing up to the accuracy of the first
                    // estimate (1e-7 of the step, typically): where the tangent at its end
                    // crosses within 1e-6 of the step, take the crossing from there.
                    // Otherwise look slightly past its end (the dense output extrapolates
                    // accurately over 1e-6 of a step) so that the restart is on the far side.
                    if let Some(tau) = self.crossing_at_end(i, rising, t0 + h, h, &x1, &f1) {
                        crossing = Some((i, rising));
                        end_crossing = Some(tau);
                        theta_end = 1.0 + tau / h;
                    } else if let Some((j, _, far, rising)) = self.first_surface_crossing_within(
                        t0,
                        h,
                        &x0,
                        &f0,
                        &x1,
                        &f1,
                        1.0 + OVERSHOOT,
                    ) {
                        theta_end = far;
                        crossing = Some((j, rising));
                    }
                }
            }
        }
        self.set_step(t0, h, &x0, &f0, &x1, &f1);

        // User events on the final step, in time order; a terminal one truncates.
        let mut terminal: Option<EventRecord<N>> = None;
        if events.count() > 0 {
            let mut best: Option<(f64, f64, usize, bool)> = None;
            let mut found = [(0.0f64, 0.0f64, 0usize, false); 2 * SAMPLES + 2];
            let mut nfound = 0;
            for i in 0..events.count() {
                let dir = events.direction(i);
                let axis = events.axis(i);
                let g = |it: &mut Self, th: f64| match axis {
                    Some((k, level)) => it.dense_theta_component(th, k) - level,
                    None => {
                        let x = it.dense_theta(th);
                        events.value(i, t0 + th * h, &x)
                    }
                };
                let mut record = |th: f64, far: f64, rising: bool| {
                    if nfound < found.len() {
                        found[nfound] = (th, far, i, rising);
                        nfound += 1;
                    }
                };
                let value = |th: f64, x: &[f64; N]| events.value(i, t0 + th * h, x);
                let screened = if events.affine(i) {
                    affine_may_cross(
                        &affine_cubic(value, &x0, &x1, &tangent_points(h, &x0, &f0, &x1, &f1)),
                        theta_end,
                    )
                } else {
                    may_cross(
                        |th| value(th, &hermite(th, h, &x0, &f0, &x1, &f1)),
                        theta_end,
                    )
                };
                if screened {
                    search(self, &g, theta_end, dir, &mut record);
                }
            }
            found[..nfound].sort_by(|a, b| a.0.total_cmp(&b.0));
            for &(th, far, i, rising) in &found[..nfound] {
                if best.is_some() {
                    break;
                }
                let x = self.dense_theta(th);
                let rec = EventRecord {
                    kind: crate::integrator::EventKind::User(i),
                    t: t0 + th * h,
                    x,
                    rising,
                };
                on_event(&rec);
                if events.terminal(i) {
                    best = Some((th, far, i, rising));
                    terminal = Some(rec);
                }
            }
            if let Some((_, far, _, _)) = best {
                theta_end = far.min(theta_end);
                crossing = None;
                end_crossing = None;
            }
        }

        // Commit the (possibly truncated) step.
        self.stats.accepted += 1;
        self.method.accepted();
        let restart = match (end_crossing, crossing) {
            (Some(tau), Some((i, rising))) => {
                // Just past the crossing, on the tangent at the end of the step.
                let mut x = x1;
                for n in 0..N {
                    x[n] += tau * f1[n];
                }
                let t = t0 + h + tau;
                let kind = EventKind::Surface(i);
                Some((t, x, Some((i, EventRecord { kind, t, x, rising }))))
            }
            _ => {
                let end = reaches_end.then_some(t_end);
                self.restart_in_step(t0, h, &x1, end, &mut theta_end, crossing)
            }
        };
        if let Some((te, xe, at)) = restart {
            if let Some((i, at)) = at {
                self.stats.surface_crossings += 1;
                if i < MEMO {
                    self.memo_pending = Some((i, usize::from(at.rising)));
                }
                on_event(&at);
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
            self.x = x1;
            self.fx = f1;
        }
        self.h = h_next.min(self.opts.h_max);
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

        if let Some(rec) = terminal {
            return Ok(StepOutcome::Terminal(rec));
        }
        if reaches_end && theta_end >= 1.0 {
            return Ok(StepOutcome::Reached);
        }
        Ok(StepOutcome::Step)
    }

    /// Where a step restarts that is truncated inside (at `theta_end`, by a crossing or a
    /// terminal event), or that ends on or strictly past the surface it crosses: `(t, x, the
    /// crossing's surface and record)`; `None` when the step ends as usual. A restart on a
    /// surface moves strictly past it (`theta_end` too).
    fn restart_in_step(
        &mut self,
        t0: f64,
        h: f64,
        x1: &[f64; N],
        t_end: Option<f64>,
        theta_end: &mut f64,
        crossing: Option<(usize, bool)>,
    ) -> Option<Restart<N>> {
        // A step that ends on the surface it crosses (a redone step can land on it to the
        // last bit) restarts strictly past it too, as a truncated one does.
        let on_surface = *theta_end == 1.0
            && crossing.is_some_and(|(i, rising)| !self.beyond(i, rising, t0 + h, x1));
        if let Some((i, rising)) = crossing
            && (on_surface || *theta_end != 1.0)
        {
            *theta_end = self.strictly_past(i, rising, t0, h, *theta_end);
        }
        if *theta_end == 1.0 && crossing.is_none() {
            return None;
        }
        // At the end (strictly past the surface): `f1`, from the piece of the step's start,
        // is not the field of the far side, so the step restarts there too.
        let (te, xe) = if *theta_end == 1.0 {
            (t_end.unwrap_or(t0 + h), *x1)
        } else {
            (t0 + *theta_end * h, self.dense_theta(*theta_end))
        };
        let at = crossing.map(|(i, rising)| {
            let rec = EventRecord {
                kind: EventKind::Surface(i),
                t: te,
                x: xe,
                rising,
            };
            (i, rec)
        });
        Some((te, xe, at))
    }

    fn set_step(
        &mut self,
        t0: f64,
        h: f64,
        x0: &[f64; N],
        f0: &[f64; N],
        x1: &[f64; N],
        f1: &[f64; N],
    ) {
        self.step_t0 = t0;
        self.step_h = h;
        self.step_x0 = *x0;
        self.step_f0 = *f0;
        self.step_x1 = *x1;
        self.step_f1 = *f1;
    }

    /// Attempts steps from the current point, shrinking `h` until one is accepted.
    fn attempt_until_accepted(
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
                self.method
                    .attempt(&sys, t0, &self.x, &self.fx, *h, &self.opts.tol)
            } else {
                self.method
                    .attempt(&self.sys, t0, &self.x, &self.fx, *h, &self.opts.tol)
            };
            match res {
                Ok(a) if a.error <= 1.0 && a.error.is_finite() => {
                    let (x0, f0) = (self.x, self.fx);
                    self.set_step(t0, *h, &x0, &f0, &a.x1, &a.f1);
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

    /// Moves `theta` forward until the surface `i` has strictly the sign of its far side, so
    /// that the restart state is never exactly on the surface (where the side, and so the
    /// Jacobian the variational equations see, would be ambiguous).
    fn strictly_past(&mut self, i: usize, rising: bool, t0: f64, h: f64, theta: f64) -> f64 {
        let mut th = theta;
        let mut step = 4.0 * f64::EPSILON * (1.0 + (t0 / h).abs());
        for _ in 0..60 {
            let x = self.dense_theta(th);
            if self.beyond(i, rising, t0 + th * h, &x) || th >= 1.0 + OVERSHOOT {
                break;
            }
            th = (th + step).min(1.0 + OVERSHOOT);
            step *= 2.0;
        }
        th
    }

    /// Where the solution restarts after a redone step that ends at `(t1, x1)`,
    /// `f1 = f(t1, x1)`, within [`OVERSHOOT`] of the step `h` before or after the crossing of
    /// surface `i` (in direction `rising`) that it aimed at: the time `tau` from its end, just
    /// past the crossing along the tangent `x1 + tau f1` (the first such `tau` after a secant
    /// root on the tangent, which is exact for an affine surface); `None` where the tangent
    /// does not cross within that reach.
    ///
    /// The tangent departs from the solution by `tau^2 |x''| / 2`. Where the step ends past
    /// the surface (`tau < 0`), it integrated the near side's smooth piece there instead of
    /// the far side's; going back along the tangent to the crossing drops that part. With
    /// `|tau| <= 1e-6 h` the error lies far below the tolerances (under `5e-15 |x''|` for
    /// steps up to 0.1 s).
    fn crossing_at_end(
        &self,
        i: usize,
        rising: bool,
        t1: f64,
        h: f64,
        x1: &[f64; N],
        f1: &[f64; N],
    ) -> Option<f64> {
        let on_tangent = |tau: f64| {
            let mut x = *x1;
            for n in 0..N {
                x[n] += tau * f1[n];
            }
            self.sys.surface(i, t1 + tau, &x)
        };
        let past = |g: f64| if rising { g > 0.0 } else { g < 0.0 };
        let reach = OVERSHOOT * h;
        let (g_back, g1, g_ahead) = (on_tangent(-reach), on_tangent(0.0), on_tangent(reach));
        if past(g_back) || !past(g_ahead) {
            return None;
        }
        // The bracket on the tangent: its far end is past the surface.
        let (lo, glo, hi, ghi) = if past(g1) {
            (-reach, g_back, 0.0, g1)
        } else {
            (0.0, g1, reach, g_ahead)
        };
        let root = (lo - glo * (hi - lo) / (ghi - glo)).clamp(lo, hi);
        // The first representable tau past the root on the far side (doubling the increment).
        let mut extra = 4.0 * f64::EPSILON * (t1.abs() + h);
        let mut tau = root;
        while !past(on_tangent(tau)) {
            tau = (root + extra).min(hi);
            extra *= 2.0;
        }
        Some(tau)
    }

    /// Whether `(t, x)` lies strictly on the far side of surface `i` crossed in direction
    /// `rising`.
    fn beyond(&self, i: usize, rising: bool, t: f64, x: &[f64; N]) -> bool {
        let g = self.sys.surface(i, t, x);
        if rising { g > 0.0 } else { g < 0.0 }
    }

    /// Where the first switching surface is crossed inside a rejected attempt of size `h`,
    /// from the cubic Hermite interpolant through its ends: `(surface, theta, rising)`.
    fn straddled_kink(&self, h: f64, x1: &[f64; N], f1: &[f64; N]) -> Option<(usize, f64, bool)> {
        // On a continued piece the kink plays no part in the error estimate.
        if !self.opts.locate_surfaces || self.pieces {
            return None;
        }
        self.first_hermite_crossing(self.t, h, &self.x, &self.fx, x1, f1, 0.0, 1.0)
            .filter(|&(_, th, _)| th > 0.0 && th < 1.0)
    }

    /// The first sign change of any switching surface along the cubic Hermite polynomial of
    /// the step `(t0, h)` for `theta` in `[from, to]`, sampled and then bisected:
    /// `(surface, theta just past the crossing, rising)`.
    #[allow(clippy::too_many_arguments)]
    fn first_hermite_crossing(
        &self,
        t0: f64,
        h: f64,
        x0: &[f64; N],
        f0: &[f64; N],
        x1: &[f64; N],
        f1: &[f64; N],
        from: f64,
        to: f64,
    ) -> Option<(usize, f64, bool)> {
        let width = (to - from) / SAMPLES as f64;
        let mut first: Option<(usize, f64, bool)> = None;
        for i in 0..self.sys.surface_count() {
            let g = |th: f64| {
                self.sys
                    .surface(i, t0 + th * h, &hermite(th, h, x0, f0, x1, f1))
            };
            let mut ga = g(from);
            for k in 1..=SAMPLES {
                let b = from + width * k as f64;
                let gb = g(b);
                if ga * gb < 0.0 {
                    let (mut lo, mut hi) = (b - width, b);
                    for _ in 0..40 {
                        let mid = 0.5 * (lo + hi);
                        if (g(mid) < 0.0) == (ga < 0.0) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    if first.is_none_or(|(_, f, _)| hi < f) {
                        first = Some((i, hi, ga < 0.0));
                    }
                    break;
                }
                ga = gb;
            }
        }
        first
    }

    /// Crosses surface `i`, which the solution reaches within a time too short for a step, by
    /// an Euler step just past it (its error, of order `tau^2 |f'|`, is far below any
    /// tolerance at such `tau`), and records the crossing for the caller.
    fn snap_across(&mut self, i: usize, rising: bool, tau0: f64) -> Result<(), IntegratorError> {
        let mut tau = tau0.max(f64::EPSILON * self.t.abs().max(1e-300));
        for _ in 0..80 {
            let mut x = self.x;
            for k in 0..N {
                x[k] += tau * self.fx[k];
            }
            let t = self.t + tau;
            let g = self.sys.surface(i, t, &x);
            if (rising && g > 0.0) || (!rising && g < 0.0) {
                self.restart(t, x)?;
                self.stats.surface_crossings += 1;
                self.snapped = Some(EventRecord {
                    kind: EventKind::Surface(i),
                    t,
                    x,
                    rising,
                });
                return Ok(());
            }
            tau *= 2.0;
        }
        Err(IntegratorError::StepSizeUnderflow { t: self.t, h: tau })
    }

    fn next_step_size(&self, h: f64, err: f64, rejected: bool) -> f64 {
        let q = self.method.error_exponent();
        let fac = if err.is_finite() && err > 0.0 {
            0.9 * inverse_root(err, q)
        } else if err == 0.0 {
            5.0
        } else {
            0.2
        };
        let upper = if rejected { 1.0 } else { 5.0 };
        h * fac.clamp(0.2, upper)
    }

    /// Hairer's initial step-size selection (*Solving ODEs I*, II.4).
    fn initial_step(&mut self) -> f64 {
        let tol = self.opts.tol;
        let sc = |i: usize, x: &[f64; N]| tol.atol + tol.rtol * x[i].abs();
        let norm = |v: &[f64; N], x: &[f64; N]| {
            ((0..N).map(|i| (v[i] / sc(i, x)).powi(2)).sum::<f64>() / N as f64).sqrt()
        };
        let d0 = norm(&self.x, &self.x);
        let d1 = norm(&self.fx, &self.x);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let mut x1 = self.x;
        for i in 0..N {
            x1[i] += h0 * self.fx[i];
        }
        let mut f1 = [0.0; N];
        self.sys.rhs(self.t + h0, &x1, &mut f1);
        self.stats.driver_rhs += 1;
        let mut df = [0.0; N];
        for i in 0..N {
            df[i] = f1[i] - self.fx[i];
        }
        let d2 = norm(&df, &self.x) / h0;
        let q = self.method.error_exponent();
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / q)
        };
        (100.0 * h0).min(h1).min(self.opts.h_max)
    }

    /// The first crossing of any switching surface in the last attempted step, searching
    /// `theta` in `[0, theta_end]`: `(surface, theta of the root, theta of the far end of its
    /// bracket, rising)`.
    #[allow(clippy::too_many_arguments)]
    fn first_surface_crossing_within(
        &mut self,
        t0: f64,
        h: f64,
        x0: &[f64; N],
        f0: &[f64; N],
        x1: &[f64; N],
        f1: &[f64; N],
        theta_end: f64,
    ) -> Option<(usize, f64, f64, bool)> {
        let mut best: Option<(usize, f64, f64, bool)> = None;
        let affine = self.sys.surfaces_affine();
        // The Hermite states at the screen's nodes, shared by all surfaces (unless the
        // surfaces are affine: then their values along the interpolant form the cubic Hermite
        // polynomial of their end values and slopes); the two next to the ends (for the
        // one-sided slopes) only when a surface needs them.
        let mut nodes = [[0.0; N]; SAMPLES + 1];
        if !affine {
            for (k, xk) in nodes.iter_mut().enumerate() {
                *xk = hermite(theta_end * k as f64 / SAMPLES as f64, h, x0, f0, x1, f1);
            }
        }
        let eps = 1e-7 * theta_end;
        let mut ends: Option<([f64; N], [f64; N])> = None;
        let tangents = if affine {
            tangent_points(h, x0, f0, x1, f1)
        } else {
            ([0.0; N], [0.0; N])
        };
        for i in 0..self.sys.surface_count() {
            let candidate = if affine {
                let s = |th: f64, x: &[f64; N]| self.sys.surface(i, t0 + th * h, x);
                affine_may_cross(&affine_cubic(s, x0, x1, &tangents), theta_end)
            } else {
                let mut v = [0.0; SAMPLES + 1];
                for (k, vk) in v.iter_mut().enumerate() {
                    let th = theta_end * k as f64 / SAMPLES as f64;
                    *vk = self.sys.surface(i, t0 + th * h, &nodes[k]);
                }
                let (lo, hi) = min_max(&v);
                (lo <= 0.0 && hi >= 0.0) || {
                    let (xa, xb) = *ends.get_or_insert_with(|| {
                        (
                            hermite(eps, h, x0, f0, x1, f1),
                            hermite(theta_end - eps, h, x0, f0, x1, f1),
                        )
                    });
                    let ga = self.sys.surface(i, t0 + eps * h, &xa);
                    let gb = self.sys.surface(i, t0 + (theta_end - eps) * h, &xb);
                    extremum_near_zero(&v, ga - v[0], v[SAMPLES] - gb, eps, theta_end)
                }
            };
            if !candidate {
                continue;
            }
            let mut first: Option<(f64, f64, bool)> = None;
            let axis = self.sys.surface_axis(i);
            let g = |it: &mut Self, th: f64| match axis {
                Some((k, level)) => it.dense_theta_component(th, k) - level,
                None => {
                    let x = it.dense_theta(th);
                    it.sys.surface(i, t0 + th * h, &x)
                }
            };
            let mut record = |th: f64, far: f64, rising: bool| {
                if first.is_none_or(|(t, _, _)| th < t) {
                    first = Some((th, far, rising));
                }
            };
            search(self, &g, theta_end, crate::Direction::Both, &mut record);
            if let Some((th, far, rising)) = first
                && best.is_none_or(|(_, t, _, _)| th < t)
            {
                best = Some((i, th, far, rising));
            }
        }
        best
    }
}

/// The smallest and largest of `v`.
fn min_max(v: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &vk in v {
        if vk < lo {
            lo = vk;
        }
        if vk > hi {
            hi = vk;
        }
    }
    (lo, hi)
}

/// The screen's test for samples `v` of one sign at `theta_end k / SAMPLES`: an extremum
/// inside, or next to an end (one-sided slopes over `eps` there), within the step's variation
/// of zero.
fn extremum_near_zero(
    v: &[f64; SAMPLES + 1],
    start_slope: f64,
    end_slope: f64,
    eps: f64,
    theta_end: f64,
) -> bool {
    let (lo, hi) = min_max(v);
    let mut prev = start_slope;
    let mut turns = false;
    for d in v
        .windows(2)
        .map(|w| w[1] - w[0])
        .chain(std::iter::once(end_slope))
    {
        turns |= d * prev < 0.0;
        prev = d;
    }
    let spread = (hi - lo).max(start_slope.abs().max(end_slope.abs()) / eps * theta_end);
    let nearest = lo.abs().min(hi.abs());
    turns && nearest <= 2.0 * spread
}

/// Search `g(theta)` on `[0, theta_end]` for zeros crossed in direction `dir`, including pairs
/// of zeros around an interior extremum. Calls `record(theta_root, theta_far, rising)`.
fn search<T, G: Fn(&mut T, f64) -> f64, R: FnMut(f64, f64, bool)>(
    it: &mut T,
    g: &G,
    theta_end: f64,
    dir: crate::Direction,
    record: &mut R,
) {
    let mut th = [0.0; SAMPLES + 1];
    let mut v = [0.0; SAMPLES + 1];
    for k in 0..=SAMPLES {
        th[k] = theta_end * k as f64 / SAMPLES as f64;
        v[k] = g(it, th[k]);
    }
    // Slope signs: one-sided differences at both ends, then between samples. Where two
    // consecutive slopes disagree, an extremum lies between: refine it and add it as a node.
    let eps = 1e-7 * theta_end;
    let mut d = [0.0; SAMPLES + 2];
    d[0] = g(it, eps) - v[0];
    for k in 1..=SAMPLES {
        d[k] = v[k] - v[k - 1];
    }
    d[SAMPLES + 1] = v[SAMPLES] - g(it, theta_end - eps);
    let mut nodes = [(0.0f64, 0.0f64); 2 * SAMPLES + 4];
    let mut n = 0;
    for k in 0..=SAMPLES {
        nodes[n] = (th[k], v[k]);
        n += 1;
    }
    for k in 0..=SAMPLES {
        if d[k] * d[k + 1] < 0.0 {
            let (ia, ib) = (k.saturating_sub(1), (k + 1).min(SAMPLES));
            // A maximum above the positive values around it (or a minimum below negative
            // ones) cannot reach zero: nothing to refine.
            let maximum = d[k] > 0.0;
            let (lo, hi) = min_max(&v[ia..=ib]);
            if (maximum && lo > 0.0) || (!maximum && hi < 0.0) {
                continue;
            }
            let a = th[ia];
            let b = th[ib];
            // Around values of one sign the refinement may stop once the extremum provably
            // keeps that sign; otherwise (a zero is bracketed already) it runs to the end.
            let one_sign = if maximum { hi < 0.0 } else { lo > 0.0 };
            let (te, ve) = golden_extremum(it, g, a, b, maximum, one_sign);
            if te > a && te < b && nodes[..n].iter().all(|&(t, _)| t != te) {
                nodes[n] = (te, ve);
                n += 1;
            }
        }
    }
    // The samples are in order already (`theta_end k / SAMPLES` grows with `k`): only refined
    // extrema have to be sorted in.
    if n > SAMPLES + 1 {
        nodes[..n].sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    for w in nodes[..n].windows(2) {
        let ((ta, ga), (tb, gb)) = (w[0], w[1]);
        if ga == 0.0 && ta == 0.0 {
            continue;
        }
        if dir.matches(ga, gb) {
            let (root, far) = brent_root(it, g, ta, tb, ga, gb);
            record(root, far, gb > ga);
        }
    }
}

/// Golden-section search for an extremum of `g` on `[a, b]`, to `1e-12` in `theta`: the
/// extremum and its value.
///
/// With `stop_when_clear`, the search stops early, at its best point so far, once the extremum
/// keeps the sign of that point by a wide margin. With `f = -g` at a maximum (`g` at a
/// minimum), the best value `f_b` found in the bracket `[a, b]` lies above the minimum `f*` by
/// `f_b - f* = f''(xi) (t_b - t*)^2 / 2 <= (|f''| / 2) (b - a)^2` (Taylor at the stationary
/// point `t*`). `|f''| / 2` is estimated by the second divided difference `q` of the last
/// three evaluations (equal to `f''/2` somewhere among them); the search stops when
/// `f_b > 100 q (b - a)^2`, i.e. when `|f''|` would have to exceed a hundred times its
/// estimate anywhere in the bracket for the extremum to reach zero. (`g` is the dense output
/// along one step, a polynomial of degree 7 for DOP853, whose curvature does not change by
/// such factors within a bracket around an extremum.) Once a value of the other sign is found
/// the test cannot pass, and the search runs to the end as without `stop_when_clear`: the
/// roots bracketed from such an extremum do not move.
fn golden_extremum<T, G: Fn(&mut T, f64) -> f64>(
    it: &mut T,
    g: &G,
    mut a: f64,
    mut b: f64,
    maximum: bool,
    stop_when_clear: bool,
) -> (f64, f64) {
    let sign = if maximum { -1.0 } else { 1.0 };
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let mut gc = sign * g(it, c);
    let mut gd = sign * g(it, d);
    // The last three evaluations, oldest first (the first is a copy until there are three).
    let mut last = [(c, gc), (c, gc), (d, gd)];
    for _ in 0..60 {
        if (b - a).abs() <= 1e-12 {
            break;
        }
        if stop_when_clear {
            let (tb, fb) = if gc < gd { (c, gc) } else { (d, gd) };
            if last[0].0 != last[1].0 && fb > 100.0 * curvature(&last) * (b - a).powi(2) {
                return (tb, sign * fb);
            }
        }
        let (t, f) = if gc < gd {
            b = d;
            d = c;
            gd = gc;
            c = b - r * (b - a);
            gc = sign * g(it, c);
            (c, gc)
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + r * (b - a);
            gd = sign * g(it, d);
            (d, gd)
        };
        last = [last[1], last[2], (t, f)];
    }
    let t = 0.5 * (a + b);
    (t, g(it, t))
}

/// The absolute second divided difference of three points `(t, f)` with distinct `t`.
fn curvature(p: &[(f64, f64); 3]) -> f64 {
    let [(t0, f0), (t1, f1), (t2, f2)] = *p;
    (((f2 - f1) / (t2 - t1) - (f1 - f0) / (t1 - t0)) / (t2 - t0)).abs()
}

/// Brent's root bracketing on `[a, b]` with `g(a) g(b) <= 0`; returns the root estimate and the
/// end of the final bracket on the side of `b` (past the crossing in time).
fn brent_root<T, G: Fn(&mut T, f64) -> f64>(
    it: &mut T,
    g: &G,
    a0: f64,
    b0: f64,
    ga0: f64,
    gb0: f64,
) -> (f64, f64) {
    if gb0 == 0.0 {
        return (b0, b0);
    }
    // Keep the bracket [lo, hi] with sign(g(lo)) = sign(ga0), sign(g(hi)) = sign(gb0).
    let (mut lo, mut hi, mut glo, mut ghi) = (a0, b0, ga0, gb0);
    let tol = 1e-13 * (1.0 + b0.abs());
    // Which end the last step replaced (`true`: `hi`).
    let mut last: Option<bool> = None;
    for _ in 0..200 {
        if hi - lo <= tol {
            break;
        }
        // Illinois-style secant step (the value kept at the end retained twice in a row is
        // halved, which forces the other end to move and the bracket to shrink on both sides;
        // Dowell & Jarratt 1971, order 1.44), by bisection only where the secant point falls
        // outside the bracket through rounding.
        let mut m = hi - ghi * (hi - lo) / (ghi - glo);
        if !(m > lo && m < hi) {
            m = 0.5 * (lo + hi);
        }
        let gm = g(it, m);
        if gm == 0.0 {
            return (m, m);
        }
        if (gm < 0.0) == (glo < 0.0) {
            lo = m;
            glo = gm;
            if last == Some(false) {
                ghi *= 0.5;
            }
            last = Some(false);
        } else {
            hi = m;
            ghi = gm;
            if last == Some(true) {
                glo *= 0.5;
            }
            last = Some(true);
        }
    }
    let root = if (glo.abs() + ghi.abs()) > 0.0 {
        lo + (hi - lo) * glo.abs() / (glo.abs() + ghi.abs())
    } else {
        0.5 * (lo + hi)
    };
    (root.clamp(lo, hi), hi)
}

/// `err^(-1/q)`, by square (and cube) roots for the exponents of the methods here (several
/// times cheaper than `powf`, equal to it up to roundings).
#[inline]
fn inverse_root(err: f64, q: f64) -> f64 {
    let r = if q == 8.0 {
        err.sqrt().sqrt().sqrt()
    } else if q == 6.0 {
        err.sqrt().cbrt()
    } else if q == 4.0 {
        err.sqrt().sqrt()
    } else {
        return err.powf(-1.0 / q);
    };
    1.0 / r
}

/// The cubic Hermite polynomial with values `c[0]`, `c[2]` at `theta = 0, 1` and slopes (in
/// `theta`) `c[1]`, `c[3]` there.
#[inline]
fn hermite_scalar(theta: f64, c: &[f64; 4]) -> f64 {
    let t = theta;
    let h00 = (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t);
    let h10 = t * (1.0 - t) * (1.0 - t);
    let h01 = t * t * (3.0 - 2.0 * t);
    let h11 = t * t * (t - 1.0);
    h00 * c[0] + h10 * c[1] + h01 * c[2] + h11 * c[3]
}

/// Cheap screen of a function `g(theta)` on `[0, theta_end]` (its values along the step's
/// cubic Hermite interpolant): could it have a zero in the step? Samples at `theta_end k /
/// SAMPLES` of both signs, or of one sign with an extremum near zero ([`extremum_near_zero`]).
fn may_cross<G: Fn(f64) -> f64>(g: G, theta_end: f64) -> bool {
    let mut v = [0.0; SAMPLES + 1];
    for (k, vk) in v.iter_mut().enumerate() {
        *vk = g(theta_end * k as f64 / SAMPLES as f64);
    }
    let (lo, hi) = min_max(&v);
    if lo <= 0.0 && hi >= 0.0 {
        return true;
    }
    let eps = 1e-7 * theta_end;
    let start_slope = g(eps) - v[0];
    let end_slope = v[SAMPLES] - g(theta_end - eps);
    extremum_near_zero(&v, start_slope, end_slope, eps, theta_end)
}

/// [`may_cross`] for an affine function (a switching surface or an event), whose values along
/// the step's Hermite interpolant form the cubic `c` (as in [`hermite_scalar`]).
fn cubic_may_cross(c: &[f64; 4], theta_end: f64) -> bool {
    may_cross(|th| hermite_scalar(th, c), theta_end)
}

/// [`cubic_may_cross`], skipped where [`clear_of_zero`] or [`monotone_one_sign`] already tells
/// that it rejects.
fn affine_may_cross(c: &[f64; 4], theta_end: f64) -> bool {
    !clear_of_zero(c, theta_end)
        && !monotone_one_sign(c, theta_end)
        && cubic_may_cross(c, theta_end)
}

/// The points `x0 + h f0` and `x1 + h f1` from which [`affine_cubic`] takes the slopes.
fn tangent_points<const N: usize>(
    h: f64,
    x0: &[f64; N],
    f0: &[f64; N],
    x1: &[f64; N],
    f1: &[f64; N],
) -> ([f64; N], [f64; N]) {
    let (mut xa, mut xb) = (*x0, *x1);
    for n in 0..N {
        xa[n] += h * f0[n];
        xb[n] += h * f1[n];
    }
    (xa, xb)
}

/// The cubic (as in [`hermite_scalar`]) that a function `s(theta, x)`, affine in both, makes
/// along the step's cubic Hermite interpolant: `s(theta, hermite(theta)) = h00 s0 + h10 d0 +
/// h01 s1 + h11 d1` exactly, with the slopes `d0 = s(1, x0 + h f0) - s0` and
/// `d1 = s(2, x1 + h f1) - s1` (`tangents` from [`tangent_points`]).
fn affine_cubic<const N: usize, G: Fn(f64, &[f64; N]) -> f64>(
    s: G,
    x0: &[f64; N],
    x1: &[f64; N],
    tangents: &([f64; N], [f64; N]),
) -> [f64; 4] {
    let s0 = s(0.0, x0);
    let s1 = s(1.0, x1);
    [s0, s(1.0, &tangents.0) - s0, s1, s(2.0, &tangents.1) - s1]
}

/// The Bernstein coefficients on `[0, 1]` of the cubic Hermite polynomial `c` (as in
/// [`hermite_scalar`]): `(c0, c0 + c1/3, c2 - c3/3, c2)`, with 1/3 as a product.
#[inline]
fn bernstein(c: &[f64; 4]) -> [f64; 4] {
    let third = 1.0 / 3.0;
    [c[0], c[0] + c[1] * third, c[2] - c[3] * third, c[2]]
}

/// Whether [`cubic_may_cross`] would certainly reject the cubic Hermite polynomial `c` (as in
/// [`hermite_scalar`]) on `[0, theta_end]`, decided from its Bernstein coefficients on
/// `[0, 1]` without sampling it (most steps lie well clear of every kink). `false` (undecided)
/// for `theta_end > 1 + 1e-3`.
///
/// The Bernstein coefficients of `c` on `[0, 1]` are `b = (c0, c0 + c1/3, c2 - c3/3, c2)`; with
/// `M = max |b_(k+1) - b_k|`, the convex hull property bounds `c` on `[0, 1]` by `min b` and
/// `max b`, and `|c'|` by `3 M` (and `|c''|` by `12 M`). On `[0, theta_end]` with
/// `theta_end <= 1 + 1e-3`, `c` therefore stays within `0.004 M` of `[min b, max b]`, and
/// `theta_end |c'|` is at most `3.02 M`. If all `b` have one sign and `min |b| > 7 M`, every
/// sample of the screen has that sign, their spread and the screen's one-sided end slopes
/// (scaled to the step) are at most `3.02 M`, and the nearest value is more than `6.99 M`,
/// over twice that: [`extremum_near_zero`] rejects the step. A margin of `1e-6` of the
/// coefficients' size covers the roundings of both computations.
fn clear_of_zero(c: &[f64; 4], theta_end: f64) -> bool {
    if theta_end > 1.0 + 1e-3 {
        return false;
    }
    // 1/3 as a product in `bernstein`: the margin below covers its rounding.
    let b = bernstein(c);
    let (lo, hi) = min_max(&b);
    let nearest = if lo > 0.0 {
        lo
    } else if hi < 0.0 {
        -hi
    } else {
        return false;
    };
    let step = (b[1] - b[0])
        .abs()
        .max((b[2] - b[1]).abs())
        .max((b[3] - b[2]).abs());
    let size = lo.abs().max(hi.abs()) + c[1].abs() + c[3].abs();
    nearest > 7.0 * step + 1e-6 * size
}

/// Whether [`cubic_may_cross`] would certainly reject the cubic Hermite polynomial `c` (as in
/// [`hermite_scalar`]) on `[0, theta_end]` because `c` is strictly monotone there, with the same
/// strict sign at both ends, by margins that the roundings of the screen's samples cannot undo
/// (the steps that approach or leave a kink without reaching it). `false` (undecided) for
/// `theta_end > 1 + 1e-3`.
///
/// With the Bernstein coefficients `b` of [`clear_of_zero`], `c' = 3 sum_k (b_(k+1) - b_k)
/// B_(k,2)`, so if the three differences have one strict sign, `|c'| >= 3 min |b_(k+1) - b_k|`
/// on `[0, 1]`; beyond 1, `|c''| <= 12.1 M` (`M` as in [`clear_of_zero`]) takes at most
/// `12.1 M (theta_end - 1)` off that bound. Call the result `s`, and `S = sum |c_i|`. Each
/// sample of the screen is `c` at its node with an error below `1e-15 S` (eight roundings of
/// terms at most `S`); consecutive nodes are `theta_end / SAMPLES` apart and the one-sided
/// slopes are taken over `1e-7 theta_end`, so if `s theta_end > 1e-6 S` every difference the
/// screen forms exceeds `1e-13 S`, fifty times the roundings, and has the sign of `c'`: the
/// screen sees no turn. Its samples then lie between the two end samples, `c0` (exact at
/// `theta = 0`) and `c(theta_end)`, evaluated here by the same function: if they have one strict
/// sign, no sample pair changes sign, and the screen rejects.
fn monotone_one_sign(c: &[f64; 4], theta_end: f64) -> bool {
    if theta_end > 1.0 + 1e-3 {
        return false;
    }
    let b = bernstein(c);
    let (lo, hi) = min_max(&[b[1] - b[0], b[2] - b[1], b[3] - b[2]]);
    let least = if lo > 0.0 {
        lo
    } else if hi < 0.0 {
        -hi
    } else {
        return false;
    };
    let most = lo.abs().max(hi.abs());
    let slope = 3.0 * least - 12.1 * most * (theta_end - 1.0).max(0.0);
    let size = c[0].abs() + c[1].abs() + c[2].abs() + c[3].abs();
    size.is_finite() && slope * theta_end > 1e-6 * size && c[0] * hermite_scalar(theta_end, c) > 0.0
}

/// Cubic Hermite interpolant through `(x0, f0)` and `(x1, f1)` at `theta` of a step `h`.
fn hermite<const N: usize>(
    theta: f64,
    h: f64,
    x0: &[f64; N],
    f0: &[f64; N],
    x1: &[f64; N],
    f1: &[f64; N],
) -> [f64; N] {
    let t = theta;
    let h00 = (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t);
    let h10 = t * (1.0 - t) * (1.0 - t);
    let h01 = t * t * (3.0 - 2.0 * t);
    let h11 = t * t * (t - 1.0);
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::Dop853;
    use proptest::prelude::*;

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

    proptest! {
        /// The Bernstein shortcut only skips steps the sampled screen rejects too.
        #[test]
        fn clear_of_zero_implies_the_screen_rejects(
            s0 in -1.0f64..1.0,
            d0 in -1.0f64..1.0,
            s1 in -1.0f64..1.0,
            d1 in -1.0f64..1.0,
            scale in -12i32..2,
            theta_end in prop_oneof![Just(1.0), Just(1.0 + OVERSHOOT), 1e-3f64..1.0, 1.0f64..1.001],
        ) {
            let m = 10f64.powi(scale);
            // Slopes from small to large against the values.
            let c = [s0, d0 * m, s1, d1 * m];
            if clear_of_zero(&c, theta_end) {
                prop_assert!(!cubic_may_cross(&c, theta_end), "{c:?} on [0, {theta_end}]");
            }
        }
    }

    proptest! {
        /// The monotone shortcut only skips steps the sampled screen rejects too; the draws
        /// are monotone cubics ending near zero on either side, as steps that approach a kink.
        #[test]
        fn monotone_one_sign_implies_the_screen_rejects(
            s0 in -1.0f64..1.0,
            gap in prop_oneof![Just(0.0), 1e-15f64..1e-9, -1e-9f64..1e-9, -1.0f64..1.0],
            slope0 in prop_oneof![0.0f64..3.0, (-12.0f64..0.0).prop_map(|e| 10f64.powf(e))],
            slope1 in prop_oneof![0.0f64..3.0, (-12.0f64..0.0).prop_map(|e| 10f64.powf(e))],
            theta_end in prop_oneof![Just(1.0), Just(1.0 + OVERSHOOT), 1e-3f64..1.0, 1.0f64..1.001],
        ) {
            // From s0 to a value `gap` from zero, moving towards zero at both ends.
            let s1 = gap;
            let dir = (s1 - s0).signum();
            let c = [s0, dir * slope0 * (s1 - s0).abs(), s1, dir * slope1 * (s1 - s0).abs()];
            if monotone_one_sign(&c, theta_end) {
                prop_assert!(!cubic_may_cross(&c, theta_end), "{c:?} on [0, {theta_end}]");
            }
        }
    }

    /// The monotone shortcut takes a step that ends just short of a kink, not one that ends
    /// on it and looks past it, nor one that turns.
    #[test]
    fn monotone_one_sign_only_for_steps_that_stay_on_one_side() {
        let short = [-5.6e-6, 5.5e-6, -5.1e-8, 5.8e-6];
        assert!(!clear_of_zero(&short, 1.0));
        assert!(monotone_one_sign(&short, 1.0));
        assert!(!cubic_may_cross(&short, 1.0));
        // The same step ending 5e-14 short of the surface, searched to 1 + OVERSHOOT.
        let on = [-5.6e-6, 5.5e-6, -5.1e-14, 5.8e-6];
        assert!(!monotone_one_sign(&on, 1.0 + OVERSHOOT));
        assert!(cubic_may_cross(&on, 1.0 + OVERSHOOT));
        let turning = [1e-3, -1.2e-3, 1e-4, 8e-4];
        assert!(!monotone_one_sign(&turning, 1.0));
    }

    /// The shortcut is taken far from a kink and not near one (a step of the V = 12 m/s
    /// oscillation: surface value 5e-3 m, change over the step about 1e-3 m).
    #[test]
    fn clear_of_zero_far_from_the_surface_only() {
        let far = [5e-3, 1e-3, 6e-3, 1e-3];
        assert!(clear_of_zero(&far, 1.0));
        assert!(!cubic_may_cross(&far, 1.0));
        let near = [1e-3, -1.2e-3, 1e-4, 8e-4];
        assert!(!clear_of_zero(&near, 1.0));
        assert!(cubic_may_cross(&near, 1.0));
        let crossing = [1e-3, -2e-3, -1e-3, -2e-3];
        assert!(!clear_of_zero(&crossing, 1.0));
        assert!(cubic_may_cross(&crossing, 1.0));
    }

    /// A quartic with a maximum at `t0` of value `top` in `[0, 1]`, counting its evaluations.
    fn quartic(t0: f64, top: f64, c3: f64, c4: f64) -> impl Fn(&mut usize, f64) -> f64 {
        move |n: &mut usize, t: f64| {
            *n += 1;
            let u = t - t0;
            top - u * u * (1.0 + c3 * u + c4 * u * u)
        }
    }

    proptest! {
        /// Stopping early never changes whether the refined extremum reaches zero (what the
        /// event search asks of it), for maxima between negative values on both sides.
        #[test]
        fn golden_stops_early_only_where_the_sign_is_settled(
            t0 in 0.05f64..0.95,
            top in -1e-2f64..1e-3,
            c3 in -0.9f64..0.9,
            c4 in 0.0f64..2.0,
        ) {
            let g = quartic(t0, top, c3, c4);
            let mut n = 0;
            prop_assume!(g(&mut n, 0.0) < 0.0 && g(&mut n, 1.0) < 0.0);
            let (_, full) = golden_extremum(&mut n, &g, 0.0, 1.0, true, false);
            let (_, early) = golden_extremum(&mut n, &g, 0.0, 1.0, true, true);
            prop_assert_eq!(full > 0.0, early > 0.0, "full {} early {}", full, early);
        }
    }

    /// A maximum clear of zero is settled in a few evaluations, a maximum just above zero is
    /// refined until a positive value is found.
    #[test]
    fn golden_stops_early_for_a_clear_maximum() {
        let clear = quartic(0.37, -1e-3, 0.3, 0.5);
        let (mut n_full, mut n_early) = (0, 0);
        let (_, full) = golden_extremum(&mut n_full, &clear, 0.0, 1.0, true, false);
        let (_, early) = golden_extremum(&mut n_early, &clear, 0.0, 1.0, true, true);
        assert!(full < 0.0 && early < 0.0);
        assert!(
            n_early <= 16 && n_full >= 50,
            "{n_early} against {n_full} evaluations"
        );

        let touching = quartic(0.37, 1e-9, 0.3, 0.5);
        let mut n = 0;
        let (t, v) = golden_extremum(&mut n, &touching, 0.0, 1.0, true, true);
        assert!(v > 0.0 && (t - 0.37).abs() < 1e-4, "{t} {v}");
    }
}
