//! The stepper-first integration driver.
//!
//! [`Integrator::step`] takes one accepted step of any [`Method`](crate::Method) and says why it stopped
//! ([`StepOutcome`]): an ordinary internal step, the requested end time reached, or a terminal
//! event. Convenience drivers ([`Integrator::integrate_to`],
//! [`Integrator::integrate_with_events`], [`Integrator::sample`]) are loops over it.
//!
//! One step runs in four stages, each in a module of its own:
//! 1. attempts from the current point, shrinking the step until the method's error estimate
//!    is accepted (`driver`; the step-size controller and the initial step in `control`);
//! 2. the switching surfaces (kinks): the accepted step is screened for crossings and, where
//!    one lies inside, redone so that it ends there (`crossings`);
//! 3. the user events ([`EventSet`](crate::EventSet)) are located on the final step's dense output and passed
//!    to the caller in time order, a terminal one truncating the step (`crossings`);
//! 4. the step is committed: the solution restarts strictly past a crossed surface, on the
//!    field of its far side (`driver`).
//!
//! Stages 2 and 3 use the scalar toolkit of `roots`: a screen of a function along the step's
//! cubic Hermite interpolant, the refinement of extrema by golden-section search, and root
//! bracketing by an Illinois-type secant method.

use crate::Tolerances;
use crate::events::NoEvent;
use crate::method::Evaluations;
use crate::system::Mode;

mod control;
mod crossings;
mod driver;
mod roots;

/// Number of sub-intervals used to screen and search a step for crossings.
const SAMPLES: usize = 8;

/// Number of switching surfaces whose post-crossing step size is remembered.
const MEMO: usize = 8;

/// How far past the end of a redone step (as a fraction of it) a crossing is still looked
/// for on the extrapolated dense output.
const OVERSHOOT: f64 = 1e-6;

/// Where and how a step restarts: time, state, and the surface crossing it records.
type Restart<const N: usize> = (f64, [f64; N], Option<SurfaceRecord<N>>);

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

/// What kind of crossing an [`EventRecord`] describes: a user event, by the name its
/// [`EventSet`](crate::EventSet) gives it ([`EventSet::Event`](crate::EventSet::Event)), or a
/// switching surface of the system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum EventKind<E = NoEvent> {
    /// The user event function named `E` of the [`EventSet`](crate::EventSet).
    User(E),
    /// Switching surface `i` of the system ([`System::surface`](crate::System::surface)).
    Surface(usize),
}

/// A located crossing, of a user event named by an `E` or of a switching surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventRecord<const N: usize, E = NoEvent> {
    /// Which function crossed zero.
    pub kind: EventKind<E>,
    /// Time of the crossing.
    pub t: f64,
    /// State at the crossing.
    pub x: [f64; N],
    /// Whether the function was increasing through zero.
    pub rising: bool,
}

/// The crossing of switching surface `surface`, as a record of any event set (the
/// integrator keeps surface crossings apart from the caller's events until it reports them).
#[derive(Debug, Clone, Copy, PartialEq)]
struct SurfaceRecord<const N: usize> {
    surface: usize,
    t: f64,
    x: [f64; N],
    rising: bool,
}

impl<const N: usize> SurfaceRecord<N> {
    /// The record passed to the caller's callback.
    fn record<E>(&self) -> EventRecord<N, E> {
        EventRecord {
            kind: EventKind::Surface(self.surface),
            t: self.t,
            x: self.x,
            rising: self.rising,
        }
    }
}

/// Why [`Integrator::step`] returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome<const N: usize, E = NoEvent> {
    /// An accepted internal step.
    Step,
    /// The end time was reached exactly.
    Reached,
    /// A terminal user event stopped the step; the state is at the event.
    Terminal(EventRecord<N, E>),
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
    /// The method needs the system's analytic Jacobian ([`Method::requires_analytic_jacobian`](crate::Method::requires_analytic_jacobian))
    /// and the system has none ([`System::has_analytic_jacobian`](crate::System::has_analytic_jacobian)).
    #[error(
        "the {method} method needs the system's analytic Jacobian, and the system supplies none (System::has_analytic_jacobian is false): use an explicit method or implement the Jacobian"
    )]
    AnalyticJacobianRequired {
        /// The method's name ([`Method::name`](crate::Method::name)).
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
    /// Start and size of the step whose dense output is held by the method.
    step_t0: f64,
    step_h: f64,
    dense_ready: bool,
    reset_pending: bool,
    /// The step size the controller proposed after the first accepted step that followed the
    /// last crossing of surface `i` in each direction: the next crossing of the same kind
    /// starts with it (0 = none yet).
    memo: [[f64; 2]; MEMO],
    memo_pending: Option<(usize, usize)>,
    /// A crossing made by [`Self::snap_across`] during the current step, to be reported.
    snapped: Option<SurfaceRecord<N>>,
    /// Whether the steps are taken on the smooth piece of their start
    /// ([`System::continues_pieces`](crate::System::continues_pieces), with surfaces located).
    pieces: bool,
    /// The piece the last attempted step was taken on.
    step_mode: Mode,
    attempts: u64,
    stats: Stats,
}

/// How the accepted step of [`Integrator::step`] ends, as the surface and event location
/// shape it (its end state and derivative stay with the step).
#[derive(Debug, Clone, Copy)]
struct StepEnd {
    /// Step size (of the redone step where it was redone to end on a surface).
    h: f64,
    /// The step size proposed for the next step.
    h_next: f64,
    /// Whether the step ends at the requested end time.
    reaches_end: bool,
    /// Where the step is truncated, as a fraction of `h` (`1`: at its end; above 1: just past
    /// a crossing at its end).
    theta_end: f64,
    /// The surface crossing the solution restarts past, and its direction (`true`: rising).
    crossing: Option<(usize, bool)>,
    /// A crossing within a hair of the end of a redone step: the time from its end to the
    /// restart just past the crossing, along the tangent (`crossing_at_end`).
    end_crossing: Option<f64>,
}
