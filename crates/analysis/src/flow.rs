//! Flow helpers shared by the analyses: integration settings ([`Integration`],
//! [`options_for`]), plain and variational flows `phi_t(x0)` and `(phi_t(x0), Phi)` with
//! `Phi' = J Phi`, `Phi(0) = I` ([`flow`], [`flow_variational`]), the measures of a periodic
//! orbit over one period ([`profile`]: extrema of the amplitude component as the zeros of
//! `f_amp`, extrema of each switching surface `s_k` as the zeros of `d s_k/dt`, crossings of
//! the flange surfaces `x1 = +-delta` of eq. (8)), the maxima along a solution
//! ([`maxima_in`]) and a section point away from the surfaces ([`away_from_surfaces`]).
//!
//! Every helper is retried once without kink restarts when the integrator gets stuck on a
//! switching surface ([`retry_without_kinks`]); the method is chosen at run time and
//! dispatched once for the whole crate, in the private `drive` submodule (an integration
//! reports to an observer of its steps and events).

use hunting_ode::integrator::EventKind;
use hunting_ode::{
    Direction, EventRecord, EventSet, IntegratorError, MethodKind, NoEvents, Options, System,
    Tolerances, Variational,
};
use serde::{Deserialize, Serialize};

use crate::AnalysisError;

mod drive;

use drive::Steps;
pub(crate) use drive::{Observer, Run, drive};

/// Integration settings of the shooting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Integration {
    /// The method.
    pub method: MethodKind,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance as a fraction of the smallest orbit size: `atol = rtol * atol_scale
    /// * min_k size_k` (so that tiny orbits near a Hopf point keep their relative accuracy).
    pub atol_scale: f64,
    /// Step-attempt limit per integration.
    pub max_steps: u64,
}

impl Default for Integration {
    fn default() -> Self {
        Self {
            method: MethodKind::Verner65,
            rtol: 1e-11,
            atol_scale: 1.0,
            max_steps: 200_000,
        }
    }
}

/// Integrates `sys` from `x0` at `t = 0` over `duration` with the method `method`, calling
/// `on_event` at every located event of `events` and `on_step` at every step end before the
/// last; the end state.
#[allow(clippy::too_many_arguments)]
fn drive_steps<Sys, E, const K: usize>(
    method: MethodKind,
    sys: Sys,
    x0: [f64; K],
    duration: f64,
    opts: Options,
    events: &E,
    on_event: &mut impl FnMut(&EventRecord<K, E::Event>),
    on_step: &mut impl FnMut(&[f64; K]),
) -> Result<[f64; K], AnalysisError>
where
    Sys: System<K>,
    E: EventSet<K>,
{
    let run = Run {
        sys,
        t0: 0.0,
        x0,
        opts,
        events,
    };
    drive(method, run, Steps::new(duration, on_event, on_step))
}

/// [`drive_steps`] without events or step callbacks: `phi_duration(x0)`.
fn drive_plain<Sys: System<K>, const K: usize>(
    method: MethodKind,
    sys: Sys,
    x0: [f64; K],
    duration: f64,
    opts: Options,
) -> Result<[f64; K], AnalysisError> {
    drive_steps(
        method,
        sys,
        x0,
        duration,
        opts,
        &NoEvents,
        &mut |_| {},
        &mut |_| {},
    )
}

/// What an event function of [`Extrema`] marks.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mark {
    /// An extremum of the amplitude component (a zero of `f_amp`).
    Amplitude,
    /// An extremum of switching surface `k` (a zero of `d s_k / dt`).
    SurfaceExtremum(usize),
    /// A crossing of switching surface `k` (a zero of `s_k`).
    SurfaceCrossing(usize),
}

/// Extrema of the amplitude component (zeros of `f_amp`), extrema of each switching surface
/// (zeros of `d s_k / dt`, by a central difference along `f`) and the crossings of the
/// surfaces themselves (as user events, so that they are counted whether or not the
/// integrator restarts on them).
struct Extrema<'a, S, const N: usize, const K: usize> {
    sys: &'a S,
    amp: usize,
}

impl<S: System<N>, const N: usize, const K: usize> Extrema<'_, S, N, K> {
    fn head(x: &[f64; K]) -> [f64; N] {
        let mut h = [0.0; N];
        h.copy_from_slice(&x[..N]);
        h
    }
}

impl<S: System<N>, const N: usize, const K: usize> EventSet<K> for Extrema<'_, S, N, K> {
    type Event = Mark;
    fn count(&self) -> usize {
        1 + 2 * self.sys.surface_count()
    }
    /// The amplitude first, then the extrema of the surfaces, then their crossings.
    fn event(&self, i: usize) -> Mark {
        let ns = self.sys.surface_count();
        match i {
            0 => Mark::Amplitude,
            i if i <= ns => Mark::SurfaceExtremum(i - 1),
            i => Mark::SurfaceCrossing(i - ns - 1),
        }
    }
    fn value(&self, i: usize, t: f64, y: &[f64; K]) -> f64 {
        let x = Self::head(y);
        let mark = self.event(i);
        if let Mark::SurfaceCrossing(k) = mark {
            return self.sys.surface(k, t, &x);
        }
        let mut f = [0.0; N];
        self.sys.rhs(t, &x, &mut f);
        let Mark::SurfaceExtremum(k) = mark else {
            return f[self.amp];
        };
        let fnorm = f.iter().map(|v| v * v).sum::<f64>().sqrt();
        let xnorm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let eps = 1e-6 * (xnorm / fnorm.max(f64::MIN_POSITIVE)).clamp(1e-12, 1.0);
        let mut xp = x;
        let mut xm = x;
        for k in 0..N {
            xp[k] += eps * f[k];
            xm[k] -= eps * f[k];
        }
        (self.sys.surface(k, t, &xp) - self.sys.surface(k, t, &xm)) / (2.0 * eps)
    }
    fn direction(&self, _i: usize) -> Direction {
        Direction::Both
    }
    fn terminal(&self, _i: usize) -> bool {
        false
    }
    /// The crossings of coordinate surfaces read one component of the state (the first `N`
    /// of `y`).
    fn axis(&self, i: usize) -> Option<(usize, f64)> {
        match self.event(i) {
            Mark::SurfaceCrossing(k) => self.sys.surface_axis(k),
            Mark::Amplitude | Mark::SurfaceExtremum(_) => None,
        }
    }
}

/// Measures of a periodic orbit over one full period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Largest value of each component (located exactly for the amplitude component, over
    /// the step ends for the others).
    pub max: Vec<f64>,
    /// Smallest value of each component.
    pub min: Vec<f64>,
    /// The amplitude component at its local maxima, in time order from the section.
    pub maxima: Vec<f64>,
    /// The amplitude component at its local minima, in time order.
    pub minima: Vec<f64>,
    /// Crossings of each switching surface in one period.
    pub crossings: Vec<usize>,
    /// For each switching surface, the signed value of its local extremum nearest to zero
    /// (NaN if it has none).
    pub nearest_extremum: Vec<f64>,
    /// The surfaces crossed, in time order, with the crossing direction (`+` rising, `-`
    /// falling), e.g. `"0+0-1-1+"`: the flange contact sequence.
    pub contacts: String,
    /// The state a third of the period after the section.
    pub at_third: Vec<f64>,
    /// The state half the period after the section.
    pub at_half: Vec<f64>,
}

impl Profile {
    /// A profile with only the sizes known (for a first guess).
    pub fn from_sizes(max: Vec<f64>, min: Vec<f64>) -> Self {
        Self {
            max,
            min,
            maxima: vec![],
            minima: vec![],
            crossings: vec![],
            nearest_extremum: vec![],
            contacts: String::new(),
            at_third: vec![],
            at_half: vec![],
        }
    }

    /// `max_i |y_i - x0_i| / max_i |x0_i|`.
    fn rel(y: &[f64], x0: &[f64]) -> f64 {
        let size = x0
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        y.iter()
            .zip(x0)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / size
    }

    /// The relative symmetry defect `|S x(T/2) - x(0)| / |x(0)|` of the orbit through `x0`.
    pub fn symmetry_defect<const N: usize>(&self, s: &[[f64; N]; N], x0: &[f64]) -> f64 {
        if self.at_half.len() != N || x0.len() != N {
            return f64::NAN;
        }
        let mut sy = [0.0; N];
        for i in 0..N {
            for j in 0..N {
                sy[i] += s[i][j] * self.at_half[j];
            }
        }
        Self::rel(&sy, x0)
    }

    /// The smallest `|x(T/k) - x(0)| / |x(0)|` for `k = 2, 3` and its `k`: small when the
    /// orbit through `x0` is a shorter one covered `k` times.
    pub fn cover_defect(&self, x0: &[f64]) -> (f64, usize) {
        let d2 = if self.at_half.len() == x0.len() {
            Self::rel(&self.at_half, x0)
        } else {
            f64::NAN
        };
        let d3 = if self.at_third.len() == x0.len() {
            Self::rel(&self.at_third, x0)
        } else {
            f64::NAN
        };
        if d3 < d2 { (d3, 3) } else { (d2, 2) }
    }
}

/// Runs `f` with `opts`; if the integration got stuck (step-size underflow or the step
/// limit, which happens to the kink restarts on an orbit exactly tangent to a switching
/// surface), runs it again with the switching surfaces not located: the steps then straddle
/// the kink under plain error control (as LSODA did in Knudsen et al. 1992). The vector field
/// is continuous there, so the result stays accurate to the tolerance; crossings are still
/// seen as user events.
pub fn retry_without_kinks<T>(
    opts: Options,
    mut f: impl FnMut(Options) -> Result<T, AnalysisError>,
) -> Result<T, AnalysisError> {
    match f(opts) {
        Err(AnalysisError::Integration(
            IntegratorError::TooManySteps { .. } | IntegratorError::StepSizeUnderflow { .. },
        )) if opts.locate_surfaces => f(Options {
            locate_surfaces: false,
            ..opts
        }),
        r => r,
    }
}

/// Integrates `sys` from `x0` over `period` and measures the orbit ([`Profile`]).
/// Retried without kink restarts if the integrator gets stuck ([`retry_without_kinks`]).
pub fn profile<S: System<N>, const N: usize>(
    sys: &S,
    x0: &[f64; N],
    period: f64,
    amp: usize,
    opts: Options,
    method: MethodKind,
) -> Result<Profile, AnalysisError> {
    retry_without_kinks(opts, |opts| {
        let ns = sys.surface_count();
        let mut max = x0.to_vec();
        let mut min = x0.to_vec();
        let mut maxima = Vec::new();
        let mut minima = Vec::new();
        let mut crossings = vec![0usize; ns];
        let mut nearest = vec![f64::NAN; ns];
        let mut contacts = String::new();
        let (mut amp_max, mut amp_min) = (x0[amp], x0[amp]);
        let ev = Extrema::<S, N, N> { sys, amp };
        let mut on_event = |e: &EventRecord<N, Mark>| match e.kind {
            EventKind::User(Mark::Amplitude) => {
                let v = e.x[amp];
                if e.rising {
                    minima.push(v);
                } else {
                    maxima.push(v);
                }
                amp_max = amp_max.max(v);
                amp_min = amp_min.min(v);
            }
            EventKind::User(Mark::SurfaceExtremum(k)) => {
                let v = sys.surface(k, e.t, &e.x);
                if nearest[k].is_nan() || v.abs() < nearest[k].abs() {
                    nearest[k] = v;
                }
            }
            // Crossings: the integrator's restarts on the surfaces when it locates them, else
            // the user events on the surface values.
            EventKind::User(Mark::SurfaceCrossing(k)) | EventKind::Surface(k)
                if matches!(e.kind, EventKind::Surface(_)) == opts.locate_surfaces && k < ns =>
            {
                crossings[k] += 1;
                contacts.push_str(&format!("{k}{}", if e.rising { '+' } else { '-' }));
            }
            _ => {}
        };
        let mut on_step = |x: &[f64; N]| {
            for k in 0..N {
                max[k] = max[k].max(x[k]);
                min[k] = min[k].min(x[k]);
            }
        };
        // Three legs, so that the states a third and a half of the period on are known: they
        // measure whether the orbit is a shorter one covered several times, or symmetric.
        let mut x = *x0;
        let mut at = [[0.0; N]; 2];
        for (leg, d) in [period / 3.0, period / 6.0, period / 2.0]
            .into_iter()
            .enumerate()
        {
            x = drive_steps(method, sys, x, d, opts, &ev, &mut on_event, &mut on_step)?;
            if leg < 2 {
                at[leg] = x;
            }
        }
        max[amp] = amp_max;
        min[amp] = amp_min;
        if maxima.is_empty() || minima.is_empty() {
            max[amp] = max[amp].max(x0[amp]);
            min[amp] = min[amp].min(x0[amp]);
        }
        Ok(Profile {
            max,
            min,
            maxima,
            minima,
            crossings,
            nearest_extremum: nearest,
            contacts,
            at_third: at[0].to_vec(),
            at_half: at[1].to_vec(),
        })
    })
}

/// The state on the orbit through `x0` (period `period`) farthest from every switching
/// surface (the largest `min_k |s_k(x)|` over the step ends of one period; `x0` itself when
/// the system has none): a section point where no grazing contact can begin.
/// Retried without kink restarts if the integrator gets stuck ([`retry_without_kinks`]).
pub fn away_from_surfaces<S: System<N>, const N: usize>(
    sys: &S,
    x0: &[f64; N],
    period: f64,
    opts: Options,
    method: MethodKind,
) -> Result<[f64; N], AnalysisError> {
    let ns = sys.surface_count();
    if ns == 0 {
        return Ok(*x0);
    }
    let dist = |x: &[f64; N]| {
        (0..ns)
            .map(|k| sys.surface(k, 0.0, x).abs())
            .fold(f64::INFINITY, f64::min)
    };
    retry_without_kinks(opts, |o| {
        let mut best = *x0;
        let mut best_d = dist(x0);
        let mut on_step = |x: &[f64; N]| {
            let d = dist(x);
            if d > best_d {
                best_d = d;
                best = *x;
            }
        };
        drive_steps(
            method,
            sys,
            *x0,
            period,
            o,
            &NoEvents,
            &mut |_| {},
            &mut on_step,
        )?;
        Ok(best)
    })
}

/// The maxima of component `amp` along the solution from `x0` over `duration`: their times
/// and states (falling zeros of `f_amp`), and the end state.
/// Retried without kink restarts if the integrator gets stuck ([`retry_without_kinks`]).
#[allow(clippy::type_complexity)]
pub fn maxima_in<S: System<N>, const N: usize>(
    sys: &S,
    x0: &[f64; N],
    duration: f64,
    amp: usize,
    opts: Options,
    method: MethodKind,
) -> Result<(Vec<(f64, [f64; N])>, [f64; N]), AnalysisError> {
    let ev = Extrema::<S, N, N> { sys, amp };
    retry_without_kinks(opts, |o| {
        let mut out = Vec::new();
        let mut on_event = |e: &EventRecord<N, Mark>| {
            if e.kind == EventKind::User(Mark::Amplitude) && !e.rising {
                out.push((e.t, e.x));
            }
        };
        let end = drive_steps(
            method,
            sys,
            *x0,
            duration,
            o,
            &ev,
            &mut on_event,
            &mut |_| {},
        )?;
        Ok((out, end))
    })
}

/// Flows `x0` over `duration` (no events).
/// Retried without kink restarts if the integrator gets stuck ([`retry_without_kinks`]).
pub fn flow<S: System<N>, const N: usize>(
    sys: &S,
    x0: &[f64; N],
    duration: f64,
    opts: Options,
    method: MethodKind,
) -> Result<[f64; N], AnalysisError> {
    retry_without_kinks(opts, |o| drive_plain(method, sys, *x0, duration, o))
}

/// Flows `x0` over `duration` with the variational equations: the end state and the
/// fundamental matrix `Phi[i][j]`.
/// Retried without kink restarts if the integrator gets stuck ([`retry_without_kinks`]).
#[allow(clippy::type_complexity)]
pub fn flow_variational<S: System<N>, const N: usize, const D: usize>(
    sys: &S,
    x0: &[f64; N],
    duration: f64,
    opts: Options,
    method: MethodKind,
) -> Result<([f64; N], [[f64; N]; N]), AnalysisError> {
    let var = Variational::<&S, N, D>::new(sys);
    let y0 = Variational::<&S, N, D>::initial(x0);
    retry_without_kinks(opts, |o| {
        let y1 = drive_plain(method, var, y0, duration, o)?;
        Ok(Variational::<&S, N, D>::split(&y1))
    })
}

/// The matrix of a linear map given as a function (e.g. a symmetry `S`).
pub fn matrix_of<const N: usize, F: Fn(&[f64; N]) -> [f64; N]>(map: F) -> [[f64; N]; N] {
    let mut m = [[0.0; N]; N];
    for j in 0..N {
        let mut e = [0.0; N];
        e[j] = 1.0;
        let c = map(&e);
        for i in 0..N {
            m[i][j] = c[i];
        }
    }
    m
}

/// `m x`.
pub(crate) fn apply<const N: usize>(m: &[[f64; N]; N], x: &[f64; N]) -> [f64; N] {
    let mut y = [0.0; N];
    for i in 0..N {
        for j in 0..N {
            y[i] += m[i][j] * x[j];
        }
    }
    y
}

/// Tolerances of a plain integration with the settings of `integ` and absolute scale
/// `size`.
pub fn options_for(integ: &Integration, size: f64) -> Options {
    Options {
        tol: Tolerances::new(integ.rtol, integ.rtol * integ.atol_scale * size),
        max_steps: integ.max_steps,
        ..Options::default()
    }
}
