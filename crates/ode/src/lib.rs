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
//!
//! Nothing in the step loop allocates or uses dynamic dispatch: states, stages and Jacobians are
//! stack arrays inside the method structs.
#![forbid(unsafe_code)]

pub mod events;
pub mod integrator;
pub mod kind;
pub mod linalg;
pub mod method;
pub mod system;
pub mod tolerance;

pub use events::{Direction, EventSet, FnEvent, NoEvents, Section};
pub use integrator::{
    EventKind, EventRecord, Integrator, IntegratorError, Options, Stats, StepOutcome,
};
pub use kind::{MethodKind, MethodVisitor};
pub use method::Method;
pub use system::{Mode, System, Variational, mode_at};
pub use tolerance::Tolerances;
