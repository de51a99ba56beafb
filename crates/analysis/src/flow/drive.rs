//! The one run-time method dispatch of the analysis crate: [`drive`] constructs the chosen
//! [`MethodKind`] ([`MethodKind::visit`]), integrates `x' = f(t, x)` from `(t0, x0)` step by
//! step ([`Integrator::step`]) and hands what happens to an [`Observer`]: the end time of each
//! step (and when the run is over), the located events and surface crossings, the accepted
//! steps, and the result at the end.
//!
//! Every analysis that integrates (the flow helpers of [`crate::flow`], time series, Poincare
//! sections, the transient and the tangent dynamics of the Lyapunov spectrum) is an observer;
//! the step loop is written once, here. It is monomorphised for the method, the system, the
//! event set and the observer, so it calls no function through a pointer and allocates
//! nothing: what an observer keeps is its own business.

use hunting_ode::{
    Direction, EventRecord, EventSet, Integrator, Method, MethodKind, MethodVisitor, Options,
    StepOutcome, System,
};

use crate::AnalysisError;

/// Where an integration of [`drive`] starts and what it screens for.
pub(crate) struct Run<'a, Sys, E, const N: usize> {
    /// The system.
    pub sys: Sys,
    /// Start time.
    pub t0: f64,
    /// Start state.
    pub x0: [f64; N],
    /// Integrator options.
    pub opts: Options,
    /// The user events located on the steps that [`Observer::screens`] allows.
    pub events: &'a E,
}

/// What a caller of [`drive`] does during the integration. `Ev` names the events of the run's
/// event set ([`EventSet::Event`]).
pub(crate) trait Observer<const N: usize, Ev> {
    /// What the run returns.
    type Output;

    /// The end time of the next step from the current time `t` (the step stops there or
    /// before), or `None` when the run is over.
    fn target(&mut self, t: f64) -> Result<Option<f64>, AnalysisError>;

    /// Whether the next step, from `t`, screens the run's event set (otherwise only the
    /// switching surfaces are located; a non-terminal event does not change the steps).
    fn screens(&self, _t: f64) -> bool {
        true
    }

    /// A located event or switching-surface crossing, in time order.
    fn on_event(&mut self, _e: &EventRecord<N, Ev>) {}

    /// After each accepted step, with the integrator (for its state, dense output or a
    /// restart).
    fn on_step<S: System<N>, M: Method<N>>(
        &mut self,
        it: &mut Integrator<S, M, N>,
        outcome: &StepOutcome<N, Ev>,
    ) -> Result<(), AnalysisError>;

    /// The result, once [`Observer::target`] said that the run is over.
    fn finish<S: System<N>, M: Method<N>>(
        self,
        it: &Integrator<S, M, N>,
    ) -> Result<Self::Output, AnalysisError>;
}

/// Integrates `run` with the method `method`, reporting to `observer` (module docs).
pub(crate) fn drive<Sys, E, O, const N: usize>(
    method: MethodKind,
    run: Run<'_, Sys, E, N>,
    observer: O,
) -> Result<O::Output, AnalysisError>
where
    Sys: System<N>,
    E: EventSet<N>,
    O: Observer<N, E::Event>,
{
    method.visit(Dispatch { run, observer })
}

/// The visitor of [`drive`]: the step loop, once per method.
struct Dispatch<'a, Sys, E, O, const N: usize> {
    run: Run<'a, Sys, E, N>,
    observer: O,
}

impl<Sys, E, O, const N: usize> MethodVisitor<N> for Dispatch<'_, Sys, E, O, N>
where
    Sys: System<N>,
    E: EventSet<N>,
    O: Observer<N, E::Event>,
{
    type Output = Result<O::Output, AnalysisError>;

    fn visit<M: Method<N>>(self, m: M) -> Self::Output {
        let Dispatch { run, mut observer } = self;
        let mut it = Integrator::new(run.sys, m, run.t0, run.x0, run.opts)?;
        while let Some(end) = observer.target(it.t())? {
            let events = Gate {
                events: run.events,
                open: observer.screens(it.t()),
            };
            let outcome = it.step(end, &events, &mut |e| observer.on_event(e))?;
            observer.on_step(&mut it, &outcome)?;
        }
        observer.finish(&it)
    }
}

/// An event set screened only while `open` (closed, it has no functions).
struct Gate<'a, E> {
    events: &'a E,
    open: bool,
}

impl<E: EventSet<N>, const N: usize> EventSet<N> for Gate<'_, E> {
    type Event = E::Event;
    fn count(&self) -> usize {
        if self.open { self.events.count() } else { 0 }
    }
    fn event(&self, i: usize) -> E::Event {
        self.events.event(i)
    }
    fn value(&self, i: usize, t: f64, x: &[f64; N]) -> f64 {
        self.events.value(i, t, x)
    }
    fn direction(&self, i: usize) -> Direction {
        self.events.direction(i)
    }
    fn terminal(&self, i: usize) -> bool {
        self.events.terminal(i)
    }
    fn affine(&self, i: usize) -> bool {
        self.events.affine(i)
    }
    fn axis(&self, i: usize) -> Option<(usize, f64)> {
        self.events.axis(i)
    }
}

/// The observer of a run from `t = 0` to `duration` that calls `on_event` at every event and
/// `on_step` with the state at every step end before the last (the plain runs of
/// [`crate::flow`]); its result is the end state.
pub(crate) struct Steps<F, G> {
    /// The end time.
    duration: f64,
    /// Called at every located event.
    on_event: F,
    /// Called with the state at every step end before the last.
    on_step: G,
    /// Whether the end time was reached.
    reached: bool,
}

impl<F, G> Steps<F, G> {
    /// Runs to `duration`, with `on_event` and `on_step` as the fields say.
    pub fn new(duration: f64, on_event: F, on_step: G) -> Self {
        Self {
            duration,
            on_event,
            on_step,
            reached: false,
        }
    }
}

impl<F, G, Ev, const N: usize> Observer<N, Ev> for Steps<F, G>
where
    F: FnMut(&EventRecord<N, Ev>),
    G: FnMut(&[f64; N]),
{
    type Output = [f64; N];

    fn target(&mut self, _t: f64) -> Result<Option<f64>, AnalysisError> {
        Ok((!self.reached).then_some(self.duration))
    }

    fn on_event(&mut self, e: &EventRecord<N, Ev>) {
        (self.on_event)(e);
    }

    fn on_step<S: System<N>, M: Method<N>>(
        &mut self,
        it: &mut Integrator<S, M, N>,
        outcome: &StepOutcome<N, Ev>,
    ) -> Result<(), AnalysisError> {
        match outcome {
            StepOutcome::Reached => self.reached = true,
            StepOutcome::Step | StepOutcome::Terminal(_) => (self.on_step)(it.x()),
        }
        Ok(())
    }

    fn finish<S: System<N>, M: Method<N>>(
        self,
        it: &Integrator<S, M, N>,
    ) -> Result<[f64; N], AnalysisError> {
        Ok(*it.x())
    }
}
