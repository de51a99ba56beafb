//! Time series: integrate a model from an initial state and sample the solution on a grid.
//!
//! The solution is sampled every `every` seconds from the method's dense output (so the grid
//! does not constrain the step size) and every crossing of a switching surface (for the
//! wheelset, the flange positions `x1 = +-delta`, eq. (8) of Knudsen et al. 1992) is recorded
//! with its time and state. Integration uses any [`MethodKind`], through the crate's one
//! method dispatch (an observer of the steps).

use hunting_ode::integrator::EventKind;
use hunting_ode::{
    EventRecord, Integrator, Method, MethodKind, NoEvent, NoEvents, Options, Stats, StepOutcome,
    System,
};
use serde::Serialize;

use crate::AnalysisError;
use crate::error::InvalidInput;
use crate::flow::{Observer, Run, drive};

/// A crossing of a switching surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfaceCrossing<const N: usize> {
    /// Index of the surface.
    pub surface: usize,
    /// Time (s).
    pub t: f64,
    /// State at the crossing.
    #[serde(with = "serde_arrays")]
    pub x: [f64; N],
    /// Whether the surface function was increasing.
    pub rising: bool,
}

mod serde_arrays {
    use serde::Serializer;
    pub fn serialize<S: Serializer, const N: usize>(x: &[f64; N], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(x.iter())
    }
}

/// A sampled solution.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries<const N: usize> {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Samples.
    pub x: Vec<[f64; N]>,
    /// Located crossings of the switching surfaces, in time order.
    pub crossings: Vec<SurfaceCrossing<N>>,
    /// Integration counters.
    pub stats: Stats,
    /// Method name.
    pub method: &'static str,
    /// Stiff/non-stiff switches (automatic method only).
    pub switches: u64,
    /// State at the end time.
    pub final_state: [f64; N],
}

/// Integrates `sys` from `x0` at `t = 0` for `duration` seconds with `method`, sampling every
/// `every` seconds (first sample at `t = 0`).
pub fn simulate<S: System<N>, const N: usize>(
    sys: &S,
    x0: [f64; N],
    duration: f64,
    every: f64,
    method: MethodKind,
    opts: Options,
) -> Result<TimeSeries<N>, AnalysisError> {
    InvalidInput::require(
        duration.is_finite() && duration > 0.0,
        "duration",
        duration,
        " s",
        "positive and finite",
    )?;
    InvalidInput::require(
        every.is_finite() && every > 0.0,
        "sampling interval",
        every,
        " s",
        "positive and finite",
    )?;
    let samples = (duration / every).floor() + 1.0;
    if samples > 5e7 {
        return Err(InvalidInput::TooManySamples {
            samples,
            duration,
            every,
        }
        .into());
    }
    let run = Run {
        sys,
        t0: 0.0,
        x0,
        opts,
        events: &NoEvents,
    };
    let n = (duration / every).floor() as usize + 1;
    let mut ts = TimeSeries {
        t: Vec::with_capacity(n),
        x: Vec::with_capacity(n),
        crossings: Vec::new(),
        stats: Stats::default(),
        method: "",
        switches: 0,
        final_state: x0,
    };
    ts.t.push(0.0);
    ts.x.push(x0);
    let sampler = Sampler {
        ts,
        duration,
        every,
        n,
        k: 1,
        reached: false,
    };
    drive(method, run, sampler)
}

/// The observer of [`simulate`]: samples the dense output of every step on the grid `k every`
/// and records the surface crossings.
struct Sampler<const N: usize> {
    ts: TimeSeries<N>,
    duration: f64,
    every: f64,
    /// Number of samples.
    n: usize,
    /// The next sample.
    k: usize,
    reached: bool,
}

impl<const N: usize> Observer<N, NoEvent> for Sampler<N> {
    type Output = TimeSeries<N>;

    fn target(&mut self, _t: f64) -> Result<Option<f64>, AnalysisError> {
        Ok((!self.reached).then_some(self.duration))
    }

    fn on_event(&mut self, e: &EventRecord<N>) {
        if let EventKind::Surface(i) = e.kind {
            self.ts.crossings.push(SurfaceCrossing {
                surface: i,
                t: e.t,
                x: e.x,
                rising: e.rising,
            });
        }
    }

    fn on_step<S: System<N>, M: Method<N>>(
        &mut self,
        it: &mut Integrator<S, M, N>,
        outcome: &StepOutcome<N>,
    ) -> Result<(), AnalysisError> {
        while self.k < self.n && (self.k as f64) * self.every <= it.t() {
            let tk = self.k as f64 * self.every;
            let xk = it.dense(tk)?;
            self.ts.t.push(tk);
            self.ts.x.push(xk);
            self.k += 1;
        }
        self.reached = matches!(outcome, StepOutcome::Reached);
        Ok(())
    }

    fn finish<S: System<N>, M: Method<N>>(
        self,
        it: &Integrator<S, M, N>,
    ) -> Result<TimeSeries<N>, AnalysisError> {
        Ok(TimeSeries {
            stats: it.stats(),
            method: it.method().name(),
            switches: it.method().switches(),
            final_state: *it.x(),
            ..self.ts
        })
    }
}
