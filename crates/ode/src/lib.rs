//! # hunting-ode
//!
//! Integrators for small autonomous or non-autonomous systems `x' = f(t, x)` whose state is a
//! fixed-size array `[f64; N]` (const generic `N`), written for vector fields that are
//! continuous but whose Jacobian jumps on declared switching surfaces (kinks), as in the flange
//! law of a railway wheelset.
//!
//! Layers:
//! - [`system`]: the [`System`] trait (vector field, Jacobian with a finite-difference default,
//!   switching surfaces) and the [`Variational`] wrapper that integrates `x` together with the
//!   fundamental matrix `Phi' = J(x) Phi`.
//! - [`method`]: the [`Method`] trait, one accepted or rejected step of a one-step method with
//!   an error estimate and dense output. Implementations: [`Verner65`](method::Verner65),
//!   [`Dop853`](method::Dop853), [`Rodas4`](method::Rodas4) (stiff) and [`Auto`](method::Auto)
//!   (LSODA-like switching between the two families).
//! - [`integrator`]: the stepper-first driver [`Integrator`]: step-size control, event location
//!   on the dense output (with detection of double crossings inside a step), restarts exactly on
//!   switching surfaces, and convenience drivers (integrate to a time, sample on a grid).
//! - [`events`]: user event functions ([`EventSet`], [`Section`]); [`kind`]: run-time choice of
//!   a method ([`MethodKind`]); [`linalg`]: the dense LU and matrix helpers of the stiff
//!   methods; [`tolerance`]: the weighted RMS error norm.
//!
//! Nothing in the step loop allocates or uses dynamic dispatch. States and stages are arrays
//! inside the method structs; the `N x N` matrices of the stiff methods are heap buffers
//! allocated once when the method is built, so that large states (the variational equations
//! of a 14-state system have `N = 210`) run on a thread with the default stack.
//!
//! Capabilities are checked when an integrator is built: the stiff methods
//! ([`Method::requires_analytic_jacobian`]) need a system with an analytic Jacobian
//! ([`System::has_analytic_jacobian`]), and [`Integrator::new`] returns
//! [`IntegratorError::AnalyticJacobianRequired`] otherwise.
#![forbid(unsafe_code)]

pub mod events;
pub mod integrator;
pub mod kind;
pub mod linalg;
pub mod method;
pub mod system;
pub mod tolerance;

pub use events::{Direction, EventSet, FnEvent, NoEvent, NoEvents, Section};
pub use integrator::{
    EventKind, EventRecord, Integrator, IntegratorError, Options, Stats, StepOutcome,
};
pub use kind::{MethodKind, MethodVisitor};
pub use method::Method;
pub use system::{Mode, System, Variational, mode_at};
pub use tolerance::Tolerances;
