//! Time series: integrate a model from an initial state and sample the solution on a grid.
//!
//! The solution is sampled every `every` seconds from the method's dense output (so the grid
//! does not constrain the step size) and every crossing of a switching surface (for the
//! wheelset, the flange positions `x1 = +-delta`, eq. (8) of Knudsen et al. 1992) is recorded
//! with its time and state. Integration uses any [`MethodKind`], monomorphised through
//! [`MethodVisitor`].

use hunting_ode::integrator::EventKind;
use hunting_ode::{
    EventRecord, Integrator, Method, MethodKind, MethodVisitor, NoEvents, Options, Stats,
    StepOutcome, System,
};
use serde::Serialize;

use crate::AnalysisError;
use crate::error::InvalidInput;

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
    method.visit(Run {
        sys,
        x0,
        duration,
        every,
        opts,
    })
}

struct Run<'a, S, const N: usize> {
    sys: &'a S,
    x0: [f64; N],
    duration: f64,
    every: f64,
    opts: Options,
}

impl<S: System<N>, const N: usize> MethodVisitor<N> for Run<'_, S, N> {
    type Output = Result<TimeSeries<N>, AnalysisError>;

    fn visit<M: Method<N>>(self, m: M) -> Self::Output {
        let mut it = Integrator::new(self.sys, m, 0.0, self.x0, self.opts)?;
        let n = (self.duration / self.every).floor() as usize + 1;
        let mut ts = TimeSeries {
            t: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            crossings: Vec::new(),
            stats: Stats::default(),
            method: "",
            switches: 0,
            final_state: self.x0,
        };
        ts.t.push(0.0);
        ts.x.push(self.x0);
        let mut k = 1usize;
        let mut on_event = |e: &EventRecord<N>| {
            if let EventKind::Surface(i) = e.kind {
                ts.crossings.push(SurfaceCrossing {
                    surface: i,
                    t: e.t,
                    x: e.x,
                    rising: e.rising,
                });
            }
        };
        loop {
            let outcome = it.step(self.duration, &NoEvents, &mut on_event)?;
            while k < n && (k as f64) * self.every <= it.t() {
                let tk = k as f64 * self.every;
                let xk = it.dense(tk)?;
                ts.t.push(tk);
                ts.x.push(xk);
                k += 1;
            }
            if matches!(outcome, StepOutcome::Reached) {
                break;
            }
        }
        ts.stats = it.stats();
        ts.method = it.method().name();
        ts.switches = it.method().switches();
        ts.final_state = *it.x();
        Ok(ts)
    }
}
