//! The ramping method (True, VSD 51 (2013)): start on the hunting attractor above `V_L` and
//! decrease the speed slowly, `V(t) = V_start - r t`; the speed where the oscillation dies
//! estimates `V_NL`.
//!
//! The solution first settles for `settle` seconds at `V_start` (where the trivial solution is
//! unstable, so every disturbance ends on a hunting attractor); the amplitude `A_0` there is
//! the median of the maxima of the amplitude component over the last 20 maxima. Then `V`
//! falls at the rate `r` down to `V_end`, with the system integrated as a non-autonomous one
//! (the speed is set from `t` in every evaluation of the vector field, so the ramp is smooth,
//! not a staircase). The ramp speed `V_r` is `V(t_k)` at the first maximum `t_k` after which
//! every maximum stays below `fraction * A_0`.
//!
//! `V_r` lies below `V_NL`: the solution needs time to leave the vanished attractor (a slow
//! passage past the fold, then the decay of the oscillation), during which `V` keeps falling.
//! That bias `V_NL - V_r` shrinks with `r`; it is measured by running two rates (default
//! `0.01` and `0.0025` m/s per s) and extrapolated to `r = 0` under two laws of the bias
//! `b(r) = c r^q`: `q = 1` (the decay of the oscillation at a fixed rate dominates) and
//! `q = 2/3` (the slow passage through a saddle-node, the delay of a dynamic fold):
//! `V_0 = V_2 + (V_2 - V_1) r_2^q / (r_1^q - r_2^q)`. The exponent cannot be fitted from two
//! rates; the two extrapolations are reported as the range the ramp leaves for `V_NL`.
//!
//! The switching surfaces of the wrapped model must not depend on the speed (for the
//! wheelset they are `|x1| = delta`).

use hunting_models::Parametric;
use hunting_ode::System;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{CriticalError, CriticalInput, with_parameter};
use crate::periodic::{Integration, flow, maxima_in, options_for};

/// Settings of [`ramp_check`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RampConfig {
    /// The ramp rates (m/s per s), at least two, distinct.
    pub rates: Vec<f64>,
    /// Speed at which the ramp starts (above `V_L`).
    pub start: f64,
    /// Speed at which the ramp ends.
    pub end: f64,
    /// Time to settle on the attractor at `start` (s).
    pub settle: f64,
    /// The initial state of the settling.
    pub x_init: Vec<f64>,
    /// The oscillation has died when its maxima stay below this fraction of `A_0`.
    pub fraction: f64,
    /// Integration settings.
    pub integration: Integration,
}

impl RampConfig {
    /// The defaults for a Hopf speed `v_l` and a floor: rates 0.01 and 0.0025 m/s per s, from
    /// `V_L + max(0.2, 0.02 V_L)` down to `max(floor, V_NL - max(0.5, 0.05 V_NL))`, 200 s of
    /// settling from `x_init`, fraction 0.5, integration at `rtol = 1e-9`.
    pub fn new(v_l: f64, v_nl: f64, floor: f64, x_init: Vec<f64>) -> Self {
        Self {
            rates: vec![0.01, 0.0025],
            start: v_l + (0.02 * v_l).max(0.2),
            end: floor.max(v_nl - (0.05 * v_nl).max(0.5)),
            settle: 200.0,
            x_init,
            fraction: 0.5,
            integration: Integration {
                rtol: 1e-9,
                max_steps: super::check::LONG_RUN_STEPS,
                ..Integration::default()
            },
        }
    }

    /// Checks the settings for a model of dimension `dim` and the amplitude component `amp`.
    ///
    /// # Errors
    /// Fewer than two distinct positive rates, `start <= end`, `end <= 0`, a negative
    /// settling time, a fraction outside `(0, 1)`, an initial state of another dimension or
    /// `amp >= dim`.
    pub fn validate(&self, dim: usize, amp: usize) -> Result<(), CriticalError> {
        let c = self;
        let distinct = c.rates.len() >= 2 && c.rates[0] != c.rates[1];
        if !(distinct
            && c.rates.iter().all(|r| *r > 0.0 && r.is_finite())
            && c.start > c.end
            && c.end > 0.0
            && c.start.is_finite()
            && c.settle >= 0.0
            && c.settle.is_finite()
            && c.fraction > 0.0
            && c.fraction < 1.0
            && c.x_init.len() == dim
            && amp < dim)
        {
            return Err(CriticalInput::Ramp {
                rates: c.rates.clone(),
                start: c.start,
                end: c.end,
                settle: c.settle,
                fraction: c.fraction,
                dim,
            }
            .into());
        }
        Ok(())
    }
}

/// One ramp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RampRun {
    /// The rate (m/s per s).
    pub rate: f64,
    /// The speed where the oscillation died, `None` if it was still alive at the end.
    pub speed: Option<f64>,
    /// The amplitude `A_0` on the attractor at the start.
    pub start_amplitude: f64,
    /// The threshold `fraction * A_0`.
    pub threshold: f64,
    /// Maxima recorded during the ramp.
    pub maxima: usize,
}

/// The result of [`ramp_check`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RampCheck {
    /// The settings.
    pub config: RampConfig,
    /// One run per rate, in the order of the rates.
    pub runs: Vec<RampRun>,
    /// The extrapolation of the first two runs to rate 0 with a bias linear in the rate.
    pub extrapolated_linear: Option<f64>,
    /// The extrapolation with a bias proportional to `rate^(2/3)` (slow passage of a fold).
    pub extrapolated_two_thirds: Option<f64>,
}

/// The model with the speed falling linearly in time.
#[derive(Debug, Clone)]
struct Ramped<S> {
    base: S,
    name: String,
    start: f64,
    rate: f64,
    end: f64,
}

impl<S: Parametric + Clone> Ramped<S> {
    fn at(&self, t: f64) -> Option<S> {
        let mut m = self.base.clone();
        let v = (self.start - self.rate * t).max(self.end);
        m.set(&self.name, v).ok().map(|_| m)
    }

    fn speed(&self, t: f64) -> f64 {
        (self.start - self.rate * t).max(self.end)
    }
}

impl<S: System<N> + Parametric + Clone, const N: usize> System<N> for Ramped<S> {
    fn rhs(&self, t: f64, x: &[f64; N], dx: &mut [f64; N]) {
        match self.at(t) {
            Some(m) => m.rhs(t, x, dx),
            None => dx.fill(f64::NAN),
        }
    }

    fn jacobian(&self, t: f64, x: &[f64; N], jac: &mut [[f64; N]; N]) {
        match self.at(t) {
            Some(m) => m.jacobian(t, x, jac),
            None => jac.iter_mut().for_each(|r| r.fill(f64::NAN)),
        }
    }

    fn surface_count(&self) -> usize {
        self.base.surface_count()
    }

    fn surface(&self, i: usize, t: f64, x: &[f64; N]) -> f64 {
        self.base.surface(i, t, x)
    }

    fn surfaces_affine(&self) -> bool {
        self.base.surfaces_affine()
    }

    fn surface_axis(&self, i: usize) -> Option<(usize, f64)> {
        self.base.surface_axis(i)
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// One ramp at `rate`.
fn ramp<S, const N: usize>(
    sys: &S,
    speed: &str,
    rate: f64,
    c: &RampConfig,
    amp: usize,
) -> Result<RampRun, CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let at_start = with_parameter(sys, speed, c.start)?;
    with_parameter(sys, speed, c.end)?;
    let mut x = [0.0; N];
    x.copy_from_slice(&c.x_init);
    let size = x.iter().fold(1e-6f64, |m, v| m.max(v.abs()));
    let opts = options_for(&c.integration, size);
    let m = c.integration.method;
    let x = flow(&at_start, &x, c.settle, opts, m)?;
    let (settled, x) = maxima_in(&at_start, &x, 40.0_f64.max(0.1 * c.settle), amp, opts, m)?;
    let tail: Vec<f64> = settled.iter().rev().take(20).map(|(_, s)| s[amp]).collect();
    let start_amplitude = median(tail);
    let threshold = c.fraction * start_amplitude;
    let ramped = Ramped {
        base: sys.clone(),
        name: speed.to_string(),
        start: c.start,
        rate,
        end: c.end,
    };
    let duration = (c.start - c.end) / rate;
    let (maxima, _) = maxima_in(&ramped, &x, duration, amp, opts, m)?;
    let alive = maxima.iter().rposition(|(_, s)| s[amp] >= threshold);
    let speed = match alive {
        Some(k) if k + 1 < maxima.len() => Some(ramped.speed(maxima[k + 1].0)),
        Some(_) => None,
        None => Some(c.start),
    };
    Ok(RampRun {
        rate,
        speed,
        start_amplitude,
        threshold,
        maxima: maxima.len(),
    })
}

/// Runs the ramps of `config` (in parallel, one per rate) and extrapolates the first two to
/// rate 0 (see the module docs).
///
/// # Errors
/// Bad settings, a speed the model refuses, a failed integration.
pub fn ramp_check<S, const N: usize>(
    sys: &S,
    speed: &str,
    amp: usize,
    config: &RampConfig,
) -> Result<RampCheck, CriticalError>
where
    S: System<N> + Parametric + Clone + Send + Sync,
{
    config.validate(N, amp)?;
    let c = config;
    let runs = c
        .rates
        .par_iter()
        .map(|&r| ramp(sys, speed, r, c, amp))
        .collect::<Result<Vec<_>, _>>()?;
    let extrapolate = |q: f64| match (runs[0].speed, runs[1].speed) {
        (Some(v1), Some(v2)) => {
            let (r1, r2) = (runs[0].rate.powf(q), runs[1].rate.powf(q));
            Some(v2 + (v2 - v1) * r2 / (r1 - r2))
        }
        _ => None,
    };
    Ok(RampCheck {
        config: c.clone(),
        extrapolated_linear: extrapolate(1.0),
        extrapolated_two_thirds: extrapolate(2.0 / 3.0),
        runs,
    })
}
