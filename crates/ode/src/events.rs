//! Event functions `g(t, x)` located along a solution.
//!
//! An [`EventSet`] is a fixed collection of scalar functions with a crossing direction each and a
//! flag saying whether reaching it stops the integration. The driver locates their zeros on the
//! dense output of every accepted step, including pairs of zeros inside one step where `g` has
//! the same sign at both ends (a grazing pass), see [`crate::integrator`].
//!
//! Each set names its functions ([`EventSet::Event`]): a located crossing is reported as
//! [`EventKind::User`](crate::EventKind::User) with the name of the function that crossed
//! zero, so that a caller matches on what the function means (a section, an extremum of some
//! component, ...), never on its position in the set. A set of one function names it `()`;
//! [`NoEvents`] names none ([`NoEvent`] has no value).

/// Which sign changes of `g` count as an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Direction {
    /// `g` goes from negative to positive.
    Rising,
    /// `g` goes from positive to negative.
    Falling,
    /// Either way.
    Both,
}

impl Direction {
    /// Whether a change from `g0` to `g1` matches this direction.
    pub fn matches(self, g0: f64, g1: f64) -> bool {
        match self {
            Direction::Rising => g0 < 0.0 && g1 >= 0.0,
            Direction::Falling => g0 > 0.0 && g1 <= 0.0,
            Direction::Both => (g0 < 0.0 && g1 >= 0.0) || (g0 > 0.0 && g1 <= 0.0),
        }
    }
}

/// The name of an event of [`NoEvents`]: there is none, so no value of this type exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum NoEvent {}

/// A fixed set of event functions `g_i(t, x)`, `i < count()`, each with a name
/// ([`EventSet::event`]) under which its crossings are reported.
pub trait EventSet<const N: usize> {
    /// What names an event function of the set (`()` for a set of one function, an enum of
    /// the roles of the functions for a larger one).
    type Event: Copy + PartialEq + std::fmt::Debug;
    /// Number of event functions.
    fn count(&self) -> usize;
    /// The name of event function `i` (`i < count()`).
    fn event(&self, i: usize) -> Self::Event;
    /// Value of event function `i`.
    fn value(&self, i: usize, t: f64, x: &[f64; N]) -> f64;
    /// Crossing direction of event `i`.
    fn direction(&self, i: usize) -> Direction;
    /// Whether event `i` stops the integration.
    fn terminal(&self, i: usize) -> bool;
    /// Whether event function `i` is affine in `(t, x)` (`false` by default). The integrator
    /// then screens each step on the exact cubic that it makes along the step's Hermite
    /// interpolant, from four of its values, as for affine switching surfaces.
    fn affine(&self, _i: usize) -> bool {
        false
    }
    /// `Some((k, level))` when event function `i` is `x[k] - level`, computed as exactly that
    /// difference (default `None`): the integrator then locates it on component `k` of the
    /// dense output alone (see [`crate::System::surface_axis`]).
    fn axis(&self, _i: usize) -> Option<(usize, f64)> {
        None
    }
}

/// No events.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoEvents;

impl<const N: usize> EventSet<N> for NoEvents {
    type Event = NoEvent;
    fn count(&self) -> usize {
        0
    }
    /// Never called: the set is empty (`count() == 0`), so no index names a function.
    fn event(&self, i: usize) -> NoEvent {
        unreachable!("NoEvents has no event function {i}")
    }
    fn value(&self, _i: usize, _t: f64, _x: &[f64; N]) -> f64 {
        0.0
    }
    fn direction(&self, _i: usize) -> Direction {
        Direction::Both
    }
    fn terminal(&self, _i: usize) -> bool {
        false
    }
}

/// A hyperplane section `g(x) = x[index] - value`, e.g. the paper's Poincare section
/// `x2 = 0` crossed from positive to negative (`index = 1`, `Direction::Falling`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Component of the state that defines the section.
    pub index: usize,
    /// Level of the section.
    pub value: f64,
    /// Crossing direction.
    pub direction: Direction,
    /// Whether a crossing stops the integration.
    pub terminal: bool,
}

impl<const N: usize> EventSet<N> for Section {
    type Event = ();
    fn count(&self) -> usize {
        1
    }
    fn event(&self, _i: usize) {}
    fn value(&self, _i: usize, _t: f64, x: &[f64; N]) -> f64 {
        x[self.index] - self.value
    }
    fn direction(&self, _i: usize) -> Direction {
        self.direction
    }
    fn terminal(&self, _i: usize) -> bool {
        self.terminal
    }
    fn axis(&self, _i: usize) -> Option<(usize, f64)> {
        Some((self.index, self.value))
    }
    fn affine(&self, _i: usize) -> bool {
        true
    }
}

/// Closure-backed event: `g(t, x)` with a direction and a terminal flag.
pub struct FnEvent<F> {
    /// The event function.
    pub g: F,
    /// Crossing direction.
    pub direction: Direction,
    /// Whether a crossing stops the integration.
    pub terminal: bool,
}

impl<const N: usize, F: Fn(f64, &[f64; N]) -> f64> EventSet<N> for FnEvent<F> {
    type Event = ();
    fn count(&self) -> usize {
        1
    }
    fn event(&self, _i: usize) {}
    fn value(&self, _i: usize, t: f64, x: &[f64; N]) -> f64 {
        (self.g)(t, x)
    }
    fn direction(&self, _i: usize) -> Direction {
        self.direction
    }
    fn terminal(&self, _i: usize) -> bool {
        self.terminal
    }
}
