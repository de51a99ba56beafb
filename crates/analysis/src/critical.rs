//! Critical speeds of one parameter set: the linear critical speed `V_L`, the criticality of
//! the Hopf point, the nonlinear critical speed `V_NL` and the bistable range `[V_NL, V_L]`
//! (True, VSD 31 (1999) and VSD 51 (2013); Knudsen, Feldberg & True 1992, sections 4-5).
//!
//! ## Linear critical speed
//! `V_L` is the speed where the trivial solution `x = 0` of eqs (11)-(14) loses stability: the
//! spectral abscissa of `J(0; V)` changes sign and a complex pair `+- i omega` crosses the
//! imaginary axis ([`crate::equilibrium::locate_hopf`], bisection to `1e-10` m/s).
//!
//! ## Nonlinear critical speed
//! `V_NL` is the lowest speed at which a hunting attractor exists. It is read off the branch
//! of periodic orbits born at the Hopf point ([`crate::bifurcation::hopf_start`]), followed by
//! pseudo-arclength continuation of the shooting equations ([`crate::periodic`]) with no
//! clipped range: from the Hopf point in the direction of growing amplitude, across every
//! fold (the parameter is an unknown, so turning points are passed), down to a floor and up to
//! a ceiling that are both reported. On that branch `V_NL` is the lowest speed of a stable
//! part:
//! - the Hopf point itself when it is supercritical and no stable orbit lies lower
//!   (`V_NL = V_L`, orbits of vanishing amplitude);
//! - a located fold of periodic orbits (turning point, a Floquet multiplier through `+1`)
//!   where the branch turns and gains stability (the usual case after a subcritical Hopf point
//!   or a branch that grazes the flange and folds back);
//! - a located stability change (a multiplier through `-1` or a complex pair through the unit
//!   circle) below which the branch continues unstable (another attractor may then exist
//!   lower: the cross-checks say);
//! - otherwise the lowest stable computed point, as an upper bound when the branch ended
//!   there (at the floor, or by a failure).
//!
//! The Hopf point is supercritical when the first orbit lies where the trivial solution is
//! unstable (`(V - V_L) dRe(lambda)/dV > 0`) and is stable, subcritical when it lies on the
//! stable side; the field is only `C^1` at `x = 0`, so no normal-form coefficient decides it.
//!
//! ## Error estimate
//! The location bracket of the point that sets `V_NL`, and the change of `V_NL` when the whole
//! branch is recomputed with the integration, Newton and location tolerances divided by ten
//! ([`Convergence`]).
//!
//! ## Cross-checks
//! - [`check::AttractorCheck`]: brute-force attractor searches from a reported set of large
//!   disturbances just above and just below `V_NL`, each integrated over a long time (1000 s
//!   by default): a hunting attractor must persist above and none may exist below.
//! - [`ramp::RampCheck`]: the ramping method (True 2013): start on the hunting attractor above
//!   `V_L` and decrease `V` slowly, at two rates; the speed where the oscillation dies lags
//!   `V_NL` by a bias that shrinks with the rate, measured from the two rates.
//!
//! ## Two-parameter curves
//! [`hopf_curve`] continues the Hopf condition in the plane of the speed and a second named
//! parameter; [`samples`] computes `V_NL` at sample values of that parameter (point by
//! point); [`fold_curve`] continues a fold of periodic orbits, and with
//! [`fold_curve::condition_curve`] a symmetry-breaking, period-doubling or grazing point, in
//! both parameters; [`codim2`] locates the codimension-two points: the criticality changes of
//! the Hopf point (zeros of the amplitude coefficient `sigma`, the analogue of a Bautin point
//! for this `C^1` field) and the cusps and fold-grazing points of the fold curve.

pub mod check;
pub mod codim2;
mod error;
pub mod fold_curve;
pub mod hopf_curve;

pub mod ramp;
pub mod samples;

use hunting_models::{ParamError, Parametric};
use hunting_ode::System;
use serde::{Deserialize, Serialize};

use crate::AnalysisError;
use crate::ErrorChain;
use crate::bifurcation::{SpecialPoint, classify, hopf_start};
use crate::continuation::{Branch, Point, Stop, TestKind};
use crate::diagram::{DiagramConfig, PointRecord};
use crate::equilibrium::{HopfPoint, locate_hopf};
use crate::periodic::OrbitInfo;
use crate::periodic::PeriodicTest;

pub use check::{AttractorCheck, CheckConfig};
pub use error::{CriticalError, CriticalInput, HopfCurveFailure};
pub use ramp::{RampCheck, RampConfig};

/// Settings of [`critical_speeds`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticalConfig {
    /// The name of the speed parameter (`"V"` for the wheelset).
    pub speed: String,
    /// The range `[from, to]` searched for the Hopf point.
    pub search: (f64, f64),
    /// Tolerance of the Hopf point's bisection.
    pub hopf_tol: f64,
    /// Lowest speed the branch is followed to (`None`: a tenth of `V_L`).
    pub floor: Option<f64>,
    /// Highest speed the branch is followed to (`None`: `V_L + max(1, 0.1 V_L)`).
    pub ceiling: Option<f64>,
    /// Shooting, continuation and integration settings (the parameter range is replaced by
    /// the floor and the ceiling).
    pub diagram: DiagramConfig,
    /// Recompute the branch at tolerances / 10 for the error estimate.
    pub convergence: bool,
}

impl Default for CriticalConfig {
    fn default() -> Self {
        Self {
            speed: "V".into(),
            search: (1.0, 200.0),
            hopf_tol: 1e-10,
            floor: None,
            ceiling: None,
            diagram: DiagramConfig {
                depth: 0,
                ..DiagramConfig::default()
            },
            convergence: true,
        }
    }
}

/// The criticality of the Hopf point, read off the computed branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Criticality {
    /// Stable orbits on the side where the trivial solution is unstable.
    Supercritical,
    /// Orbits on the side where the trivial solution is stable (unstable orbits).
    Subcritical,
    /// Orbits on the unstable side that are not stable (not decided by the branch).
    Undecided,
}

/// How `V_NL` was found on the branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NonlinearMethod {
    /// The supercritical Hopf point: `V_NL = V_L`.
    HopfPoint,
    /// A located fold of periodic orbits (turning point) where stability is gained.
    Fold,
    /// A located stability change (multiplier through `-1`, a complex pair through the unit
    /// circle, or through `+1` without a turning point).
    StabilityChange,
    /// The lowest stable computed point (no located special point next to it).
    LowestStablePoint,
}

/// Whether `V_NL` is located or only bounded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Bound {
    /// Located to the error estimate.
    Located,
    /// The branch was still stable where it reached the floor: `V_NL <= speed`.
    BelowFloor,
    /// The branch ended (a failure) at its lowest stable point: `V_NL <= speed`.
    AtMost,
}

/// The nonlinear critical speed and the orbit there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NonlinearSpeed {
    /// `V_NL` (m/s).
    pub speed: f64,
    /// Error estimate: the location bracket, and with [`CriticalConfig::convergence`] at least
    /// the change at tolerances / 10.
    pub error: f64,
    /// Located or bounded.
    pub bound: Bound,
    /// How it was found.
    pub method: NonlinearMethod,
    /// Words: the test that vanished, the multipliers, the neighbouring points.
    pub detail: String,
    /// Maximum of the amplitude component on the orbit at `V_NL` (m; 0 at a Hopf point).
    pub amplitude: f64,
    /// Minimum of the amplitude component on the orbit.
    pub min: f64,
    /// Period of the orbit (s).
    pub period: f64,
    /// State of the orbit on its section.
    pub x0: Vec<f64>,
}

/// The change of the results at tolerances / 10.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Convergence {
    /// `V_NL` at tolerances / 10.
    pub speed: f64,
    /// Its change from the result at the given tolerances.
    pub change: f64,
}

/// Everything [`critical_speeds`] finds for one parameter set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticalSpeeds {
    /// The Hopf point: `V_L`.
    pub hopf: HopfPoint,
    /// The criticality of the Hopf point.
    pub criticality: Criticality,
    /// `V_NL`, or `None` when no orbit of the branch is stable (see `notes`).
    pub nonlinear: Option<NonlinearSpeed>,
    /// `[V_NL, V_L]` when `V_NL < V_L`: both the trivial solution and a hunting attractor are
    /// stable there.
    pub bistable: Option<(f64, f64)>,
    /// The floor the branch was followed to.
    pub floor: f64,
    /// The ceiling the branch was followed to.
    pub ceiling: f64,
    /// The lowest speed the branch reached.
    pub lowest_speed: f64,
    /// Why the branch ended.
    pub stop: String,
    /// The branch from the Hopf point.
    pub branch: Vec<PointRecord>,
    /// Its classified special points.
    pub special: Vec<SpecialPoint>,
    /// The tolerance study.
    pub convergence: Option<Convergence>,
    /// Remarks (what could not be decided).
    pub notes: Vec<String>,
}

fn param_error(name: &str, value: f64, source: ParamError) -> CriticalError {
    CriticalError::Parameter {
        name: name.to_string(),
        value,
        source,
    }
}

/// Sets `name = value` on a copy of `sys`.
pub fn with_parameter<S: Parametric + Clone>(
    sys: &S,
    name: &str,
    value: f64,
) -> Result<S, CriticalError> {
    let mut m = sys.clone();
    m.set(name, value)
        .map_err(|e| param_error(name, value, e))?;
    Ok(m)
}

/// Locates `V_L` in `config.search`, with the reason in the error when there is none.
pub fn linear_critical_speed<S, const N: usize>(
    sys: &S,
    config: &CriticalConfig,
) -> Result<HopfPoint, CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let (from, to) = config.search;
    sys.get(&config.speed)
        .map_err(|e| param_error(&config.speed, f64::NAN, e))?;
    locate_hopf(sys, &[0.0; N], &config.speed, from, to, config.hopf_tol).map_err(|e| match e {
        AnalysisError::NoHopf(reason) => CriticalError::NoHopf {
            parameter: config.speed.clone(),
            from,
            to,
            reason,
        },
        other => other.into(),
    })
}

/// The branch from the Hopf point `h`, followed in `[floor, ceiling]`, and the criticality.
fn follow_from_hopf<S, const N: usize, const D: usize>(
    sys: &S,
    h: &HopfPoint,
    symmetry: Option<[[f64; N]; N]>,
    config: &DiagramConfig,
    floor: f64,
    ceiling: f64,
) -> Result<(Branch<OrbitInfo, PeriodicTest>, Criticality, bool), CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let mut settings = config.continuation;
    settings.p_min = floor;
    settings.p_max = ceiling;
    let (mut start, supercritical) = hopf_start::<S, N, D>(
        sys,
        &[0.0; N],
        h,
        config.hopf_amplitude,
        config.amp,
        config.segments,
        symmetry,
        config.integration,
        settings,
    )
    .map_err(|source| CriticalError::BranchStart {
        speed: h.value,
        source,
    })?;
    let criticality = if supercritical {
        Criticality::Supercritical
    } else if (start.first.p - h.value) * h.transversality < 0.0 {
        Criticality::Subcritical
    } else {
        Criticality::Undecided
    };
    let first = start.first.clone();
    let symmetric = start.engine.problem.is_symmetric();
    let branch = start.engine.follow(first);
    Ok((branch, criticality, symmetric))
}

/// The words of a test function's zero.
fn test_words(t: TestKind<PeriodicTest>) -> &'static str {
    match t {
        TestKind::Turning => "turning point of the branch (fold of periodic orbits)",
        TestKind::Problem(PeriodicTest::PlusOne) => "a multiplier through +1",
        TestKind::Problem(PeriodicTest::MinusOne) => {
            "a multiplier through -1 (symmetry breaking of the half-period map)"
        }
        TestKind::Problem(PeriodicTest::NeimarkSacker) => "a complex pair through the unit circle",
        TestKind::Problem(PeriodicTest::Grazing { .. }) => {
            "a grazing contact with a switching surface"
        }
    }
}

fn orbit_speed(p: &Point<OrbitInfo>, amp: usize) -> (f64, f64, f64, Vec<f64>) {
    let i = &p.info;
    (
        i.profile.max.get(amp).copied().unwrap_or(f64::NAN),
        i.profile.min.get(amp).copied().unwrap_or(f64::NAN),
        i.period,
        i.x0.clone(),
    )
}

/// `V_NL` on `branch` (see the module docs), `None` when no orbit is stable.
pub fn nonlinear_on_branch(
    branch: &Branch<OrbitInfo, PeriodicTest>,
    hopf: &HopfPoint,
    criticality: Criticality,
    floor: f64,
    amp: usize,
) -> Option<NonlinearSpeed> {
    let pts = &branch.points;
    let (i, low) = pts
        .iter()
        .enumerate()
        .filter(|(_, p)| p.info.stable)
        .min_by(|a, b| a.1.p.total_cmp(&b.1.p))?;
    if i == 0 && criticality == Criticality::Supercritical {
        return Some(NonlinearSpeed {
            speed: hopf.value,
            error: hopf.bracket,
            bound: Bound::Located,
            method: NonlinearMethod::HopfPoint,
            detail: format!(
                "supercritical Hopf point: stable orbits from V_L up (first orbit at {:.9}, amplitude {:.1e})",
                low.p,
                low.info.profile.max.get(amp).copied().unwrap_or(f64::NAN)
            ),
            amplitude: 0.0,
            min: 0.0,
            period: hopf.period,
            x0: vec![0.0; low.info.x0.len()],
        });
    }
    let mut best = lowest_point(branch, i, floor, amp);
    for s in branch
        .special
        .iter()
        .filter(|s| s.after == i || s.after == i + 1)
    {
        let across = if s.after == i {
            i.checked_sub(1)
        } else {
            Some(i + 1)
        };
        let unstable_across = across
            .and_then(|j| pts.get(j))
            .is_some_and(|q| !q.info.stable);
        let turning = branch
            .special
            .iter()
            .any(|o| o.after == s.after && o.test == TestKind::Turning);
        if s.point.p < best.speed && (turning || unstable_across) {
            let (amplitude, min, period, x0) = orbit_speed(&s.point, amp);
            let mult = s
                .point
                .info
                .multipliers
                .iter()
                .map(|m| format!("{:.6}{:+.6}i", m.re, m.im))
                .collect::<Vec<_>>()
                .join(", ");
            best = NonlinearSpeed {
                speed: s.point.p,
                error: s.p_bracket,
                bound: Bound::Located,
                method: if turning {
                    NonlinearMethod::Fold
                } else {
                    NonlinearMethod::StabilityChange
                },
                detail: format!(
                    "{}{} between branch points {} and {}, located to {:.1e}{}; multipliers {mult}",
                    test_words(s.test),
                    if turning && s.test != TestKind::Turning {
                        " at a turning point of the branch"
                    } else {
                        ""
                    },
                    s.after.saturating_sub(1),
                    s.after,
                    s.p_bracket,
                    if s.converged {
                        ""
                    } else {
                        " (location not converged)"
                    }
                ),
                amplitude,
                min,
                period,
                x0,
            };
        }
    }
    Some(best)
}

/// The candidate from the lowest stable point `i` itself.
fn lowest_point(
    branch: &Branch<OrbitInfo, PeriodicTest>,
    i: usize,
    floor: f64,
    amp: usize,
) -> NonlinearSpeed {
    let pts = &branch.points;
    let p = &pts[i];
    let last = i + 1 == pts.len();
    let (bound, detail) = if last
        && matches!(branch.stop, Stop::ParameterBound)
        && p.p <= floor + 1e-9
    {
        (
            Bound::BelowFloor,
            format!("the branch is still stable at the floor {floor}: V_NL is at most this"),
        )
    } else if last {
        (
            Bound::AtMost,
            "the branch ended at its lowest stable point: V_NL is at most this".to_string(),
        )
    } else {
        (
            Bound::Located,
            "lowest stable point; no located special point next to it (error: the distance to the neighbouring unstable point)".to_string(),
        )
    };
    let spacing = [i.checked_sub(1), Some(i + 1)]
        .into_iter()
        .flatten()
        .filter_map(|j| pts.get(j))
        .filter(|q| !q.info.stable)
        .map(|q| (q.p - p.p).abs())
        .fold(0.0f64, f64::max);
    let (amplitude, min, period, x0) = orbit_speed(p, amp);
    NonlinearSpeed {
        speed: p.p,
        error: spacing,
        bound,
        method: NonlinearMethod::LowestStablePoint,
        detail,
        amplitude,
        min,
        period,
        x0,
    }
}

/// The floor and the ceiling of the branch for the Hopf speed `v_l`.
fn range_for(config: &CriticalConfig, v_l: f64) -> Result<(f64, f64), CriticalError> {
    let floor = config.floor.unwrap_or(0.1 * v_l);
    let ceiling = config.ceiling.unwrap_or(v_l + (0.1 * v_l).max(1.0));
    if !(floor.is_finite() && ceiling.is_finite() && floor > 0.0 && floor < v_l && v_l < ceiling) {
        return Err(CriticalInput::Bracket {
            floor,
            ceiling,
            v_l,
        }
        .into());
    }
    Ok((floor, ceiling))
}

/// The branch from the Hopf point with the given shooting; where it ends early (a Newton
/// failure, typically next to a grazing contact), once more with 4 shooting segments, and
/// the one that got further (to the floor or the ceiling, else with more points) is kept.
/// Returns the branch, the criticality, the formulation and the settings used.
#[allow(clippy::type_complexity)]
fn follow_robustly<S, const N: usize, const D: usize>(
    sys: &S,
    hopf: &HopfPoint,
    symmetry: Option<[[f64; N]; N]>,
    config: &CriticalConfig,
    (floor, ceiling): (f64, f64),
    notes: &mut Vec<String>,
) -> Result<
    (
        Branch<OrbitInfo, PeriodicTest>,
        Criticality,
        bool,
        DiagramConfig,
    ),
    CriticalError,
>
where
    S: System<N> + Parametric + Clone,
{
    let d = &config.diagram;
    let first = follow_from_hopf::<S, N, D>(sys, hopf, symmetry, d, floor, ceiling)?;
    if matches!(first.0.stop, Stop::ParameterBound) || d.segments >= 4 {
        return Ok((first.0, first.1, first.2, d.clone()));
    }
    let multi = DiagramConfig {
        segments: 4,
        ..d.clone()
    };
    let second = follow_from_hopf::<S, N, D>(sys, hopf, symmetry, &multi, floor, ceiling);
    let better = second.as_ref().is_ok_and(|b| {
        matches!(b.0.stop, Stop::ParameterBound) || b.0.points.len() > first.0.points.len()
    });
    notes.push(format!(
        "the branch with {} shooting segment(s) ended early ({}); with 4 segments: {}",
        d.segments,
        stop_words(&first.0.stop),
        match &second {
            Ok(b) => format!(
                "{} ({} points){}",
                stop_words(&b.0.stop),
                b.0.points.len(),
                if better { ", kept" } else { ", not kept" }
            ),
            Err(e) => ErrorChain(e).to_string(),
        }
    ));
    match second {
        Ok(b) if better => Ok((b.0, b.1, b.2, multi)),
        _ => Ok((first.0, first.1, first.2, d.clone())),
    }
}

/// The settings at tolerances / 10.
fn tightened(c: &DiagramConfig) -> DiagramConfig {
    let mut t = c.clone();
    t.integration.rtol /= 10.0;
    t.continuation.residual_tol /= 10.0;
    t.continuation.step_tol /= 10.0;
    t.continuation.locate_tol /= 10.0;
    t
}

/// `V_L`, the criticality of the Hopf point, `V_NL` and the bistable range of the trivial
/// solution `x = 0` of `sys` (see the module docs). `symmetry` is the matrix of the model's
/// symmetry (symmetric orbits are computed in the half-period formulation).
///
/// # Errors
/// No Hopf point in the search range, a speed the model refuses, a branch that cannot start.
/// A branch that ends early is not an error: the result says where and why.
pub fn critical_speeds<S, const N: usize, const D: usize>(
    sys: &S,
    symmetry: Option<[[f64; N]; N]>,
    config: &CriticalConfig,
) -> Result<CriticalSpeeds, CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let hopf = linear_critical_speed(sys, config)?;
    let (floor, ceiling) = range_for(config, hopf.value)?;
    let amp = config.diagram.amp;
    let mut notes = Vec::new();
    let (branch, criticality, symmetric, diagram) =
        follow_robustly::<S, N, D>(sys, &hopf, symmetry, config, (floor, ceiling), &mut notes)?;
    let nonlinear = nonlinear_on_branch(&branch, &hopf, criticality, floor, amp).map(|mut v| {
        if !matches!(branch.stop, Stop::ParameterBound) && v.bound == Bound::Located {
            v.bound = Bound::AtMost;
            v.detail.push_str(&format!(
                "; the branch ended early ({}): a lower stable part further along is not excluded, so V_NL is at most this",
                stop_words(&branch.stop)
            ));
        }
        v
    });
    let convergence = match (&nonlinear, config.convergence) {
        (Some(v), true) => {
            let tight = tightened(&diagram);
            let (b2, c2, _) =
                follow_from_hopf::<S, N, D>(sys, &hopf, symmetry, &tight, floor, ceiling)?;
            match nonlinear_on_branch(&b2, &hopf, c2, floor, amp) {
                Some(v2) => Some(Convergence {
                    speed: v2.speed,
                    change: v2.speed - v.speed,
                }),
                None => {
                    notes.push("at tolerances / 10 no orbit of the branch is stable".into());
                    None
                }
            }
        }
        _ => None,
    };
    let nonlinear = nonlinear.map(|mut v| {
        if let Some(c) = &convergence {
            v.error = v.error.max(c.change.abs());
        }
        v
    });
    if nonlinear.is_none() {
        notes.push(format!(
            "no orbit of the branch from the Hopf point is stable in [{floor}, {ceiling}]: V_NL is not on this branch (see the attractor searches)"
        ));
    }
    let bistable = nonlinear
        .as_ref()
        .filter(|v| v.speed < hopf.value)
        .map(|v| (v.speed, hopf.value));
    let mut special = classify(&branch, symmetric, |_, _| None);
    special.iter_mut().for_each(|s| s.branch = 0);
    Ok(CriticalSpeeds {
        criticality,
        nonlinear,
        bistable,
        floor,
        ceiling,
        lowest_speed: branch
            .points
            .iter()
            .map(|p| p.p)
            .fold(f64::INFINITY, f64::min),
        stop: stop_words(&branch.stop),
        branch: branch.points.iter().map(PointRecord::of).collect(),
        special,
        convergence,
        notes,
        hopf,
    })
}

/// Why a branch in the speed ended, in words.
pub fn stop_words(s: &Stop) -> String {
    stop_words_in(s, "V")
}

/// Why a branch in the parameter `name` ended, in words.
pub fn stop_words_in(s: &Stop, name: &str) -> String {
    match s {
        Stop::ParameterBound => "reached the floor or the ceiling".into(),
        Stop::MaxPoints => "maximum number of points".into(),
        Stop::Closed => "closed loop".into(),
        Stop::StepFloor { p, ds, reason } => {
            format!("step-size floor at {name} = {p:.8} (ds = {ds:.2e}): {reason}")
        }
        Stop::Error(e) => format!("error: {e}"),
        Stop::Caller(e) => format!("stopped: {e}"),
    }
}
