//! Brute-force cross-check of `V_NL`: attractor searches from large disturbances.
//!
//! At `V_above = V_NL + offset` and `V_below = V_NL - offset` every disturbance `x_k` of a
//! reported set is integrated over `duration` (1000 s by default); the maxima of the amplitude
//! component over the last `record` seconds are kept. A run **hunts** when the largest of them
//! is at least `threshold` and the record is not a decaying oscillation (maxima falling at
//! every return and by at least 1 % over the record, as the slow decay just below a
//! supercritical Hopf point, where `Re lambda ~ (dRe lambda/dV) (V - V_L)` is small). An
//! oscillation of that size after the whole duration is an attractor, not a transient: below
//! `V_NL` the decay towards `x = 0` takes seconds, or a few hundred seconds next to a fold (the
//! passage past its ghost) or next to `V_L`. `V_NL` is confirmed when some disturbance hunts
//! at `V_above` and none hunts at `V_below`.
//!
//! The runs are independent and go in parallel on the current rayon pool; their order in the
//! result is fixed (speed, then disturbance), so the result does not depend on the threads.

use hunting_models::Parametric;
use hunting_ode::System;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{CriticalError, CriticalInput, with_parameter};
use crate::periodic::{Integration, flow, maxima_in, options_for};

/// Step limit of one long run (a stiff parameter set, e.g. `G = 8.08e10`, takes steps of
/// about 1e-3 s: a million steps per 1000 s).
pub const LONG_RUN_STEPS: u64 = 100_000_000;

/// Settings of [`attractor_check`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckConfig {
    /// Distance of the two speeds from `V_NL` (m/s).
    pub offset: f64,
    /// Integration time of each run (s).
    pub duration: f64,
    /// The final part of the run whose maxima are kept (s).
    pub record: f64,
    /// Amplitude (of the amplitude component) from which a run counts as hunting (m).
    pub threshold: f64,
    /// Integration settings (tolerances of the searches).
    pub integration: Integration,
}

impl Default for CheckConfig {
    fn default() -> Self {
        Self {
            offset: 0.02,
            duration: 1000.0,
            record: 20.0,
            threshold: 1e-3,
            integration: Integration {
                rtol: 1e-9,
                max_steps: LONG_RUN_STEPS,
                ..Integration::default()
            },
        }
    }
}

/// One initial state of the searches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Disturbance {
    /// Where it comes from.
    pub label: String,
    /// The state.
    pub x0: Vec<f64>,
}

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// The speed (m/s).
    pub speed: f64,
    /// Index of the disturbance.
    pub disturbance: usize,
    /// Whether the run ends hunting.
    pub hunting: bool,
    /// The largest maximum of the amplitude component in the record (0 when there is none).
    pub amplitude: f64,
    /// Maxima in the record.
    pub maxima: usize,
    /// Whether the maxima fall at every return, by at least 1 % over the record.
    pub decaying: bool,
}

/// The result of [`attractor_check`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttractorCheck {
    /// The speed above `V_NL`.
    pub above: f64,
    /// The speed below `V_NL`.
    pub below: f64,
    /// The settings.
    pub config: CheckConfig,
    /// The initial states.
    pub disturbances: Vec<Disturbance>,
    /// Every run, speed `above` first.
    pub runs: Vec<Run>,
    /// Whether some disturbance hunts at `above`.
    pub hunting_above: bool,
    /// Whether some disturbance hunts at `below`.
    pub hunting_below: bool,
    /// `hunting_above && !hunting_below`.
    pub confirms: bool,
}

/// The standard disturbances around an orbit through `x0` (on its section): the state
/// scaled by 1, 1.1, 1.25 and 1.5 (on and outside the orbit), followed by `extra`.
pub fn disturbances<const N: usize>(x0: &[f64], extra: &[(String, [f64; N])]) -> Vec<Disturbance> {
    let mut out: Vec<Disturbance> = Vec::new();
    if x0.len() == N && x0.iter().any(|v| *v != 0.0) {
        for f in [1.0, 1.1, 1.25, 1.5] {
            out.push(Disturbance {
                label: format!("the orbit at V_NL (section state) x {f}"),
                x0: x0.iter().map(|v| v * f).collect(),
            });
        }
    }
    out.extend(extra.iter().map(|(label, x)| Disturbance {
        label: label.clone(),
        x0: x.to_vec(),
    }));
    out
}

/// One run: `duration - record` seconds of transient, then the maxima of the record.
fn run<S, const N: usize>(
    sys: &S,
    x0: &[f64; N],
    c: &CheckConfig,
    amp: usize,
) -> Result<(f64, usize, bool), CriticalError>
where
    S: System<N>,
{
    let size = x0.iter().fold(1e-6f64, |m, v| m.max(v.abs()));
    let opts = options_for(&c.integration, size);
    let x = flow(sys, x0, c.duration - c.record, opts, c.integration.method)?;
    let (maxima, _) = maxima_in(sys, &x, c.record, amp, opts, c.integration.method)?;
    let values: Vec<f64> = maxima.iter().map(|(_, s)| s[amp]).collect();
    let big = values.iter().copied().fold(0.0f64, f64::max);
    let decaying = values.len() >= 2
        && values.windows(2).all(|w| w[1] < w[0])
        && values[values.len() - 1] <= 0.99 * values[0];
    Ok((big, maxima.len(), decaying))
}

/// Searches for attractors from `disturbances` at `v_nl +- config.offset` (see the module
/// docs). `speed` names the speed parameter; `amp` is the amplitude component.
///
/// # Errors
/// Bad settings, a speed the model refuses, a failed integration.
pub fn attractor_check<S, const N: usize>(
    sys: &S,
    speed: &str,
    v_nl: f64,
    disturbances: Vec<Disturbance>,
    amp: usize,
    config: &CheckConfig,
) -> Result<AttractorCheck, CriticalError>
where
    S: System<N> + Parametric + Clone + Send + Sync,
{
    let c = config;
    if !(c.offset > 0.0
        && c.record > 0.0
        && c.duration > c.record
        && c.duration.is_finite()
        && c.threshold > 0.0)
        || disturbances.is_empty()
        || disturbances.iter().any(|d| d.x0.len() != N)
        || amp >= N
    {
        return Err(CriticalInput::Check {
            offset: c.offset,
            record: c.record,
            duration: c.duration,
            threshold: c.threshold,
            dim: N,
        }
        .into());
    }
    let (above, below) = (v_nl + c.offset, v_nl - c.offset);
    let models = [
        with_parameter(sys, speed, above)?,
        with_parameter(sys, speed, below)?,
    ];
    let jobs: Vec<(usize, usize)> = (0..2)
        .flat_map(|s| (0..disturbances.len()).map(move |k| (s, k)))
        .collect();
    let results: Vec<Result<Run, CriticalError>> = jobs
        .par_iter()
        .map(|&(s, k)| {
            let mut x = [0.0; N];
            x.copy_from_slice(&disturbances[k].x0);
            let (amplitude, maxima, decaying) = run(&models[s], &x, c, amp)?;
            Ok(Run {
                speed: if s == 0 { above } else { below },
                disturbance: k,
                hunting: amplitude >= c.threshold && !decaying,
                amplitude,
                maxima,
                decaying,
            })
        })
        .collect();
    let runs = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let hunting_above = runs.iter().any(|r| r.speed == above && r.hunting);
    let hunting_below = runs.iter().any(|r| r.speed == below && r.hunting);
    Ok(AttractorCheck {
        above,
        below,
        config: c.clone(),
        disturbances,
        runs,
        hunting_above,
        hunting_below,
        confirms: hunting_above && !hunting_below,
    })
}
