//! Whole bifurcation diagrams of periodic orbits: the branch born at a Hopf point, every
//! branch reached from it by branch switching (symmetry-breaking pitchforks, period
//! doublings) up to a depth, and branches seeded from given orbits (e.g. attractors found by
//! a sweep, for isolas not connected to the rest), as plain serialisable data.
//!
//! Each branch is followed by pseudo-arclength continuation ([`crate::continuation`]) of the
//! shooting problem ([`crate::periodic`]); its located zeros are classified
//! ([`crate::bifurcation::classify`]) and the switchable ones queued. A branch point that was
//! already switched (same kind, parameter within `1e-4`, period within `1e-4` relative) is not
//! switched again, so a pitchfork reached from both sides starts one asymmetric branch.

use hunting_models::Parametric;
use hunting_ode::System;
use serde::{Deserialize, Serialize};

use crate::AnalysisError;
use crate::bifurcation::{BranchStart, Kind, SpecialPoint, hopf_start};
use crate::continuation::{Continuation, Point, Settings};
use crate::equilibrium::HopfPoint;
use crate::error::{ErrorChain, InvalidInput};
use crate::floquet::Multiplier;
use crate::periodic::{Integration, OrbitInfo, PeriodicProblem, Profile, profile};

/// Settings of a diagram computation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiagramConfig {
    /// Continuation settings (the parameter range is `p_min..p_max` there).
    pub continuation: Settings,
    /// Integration settings of the shooting.
    pub integration: Integration,
    /// Shooting segments (1: simple shooting).
    pub segments: usize,
    /// Amplitude of the first orbit at the Hopf point, in the amplitude component.
    pub hopf_amplitude: f64,
    /// The amplitude component (0: `x1`).
    pub amp: usize,
    /// Branch-switching depth (0: the first branch only).
    pub depth: usize,
    /// Largest number of branches.
    pub max_branches: usize,
    /// Perturbation along the critical eigenvector at a switch, relative to the orbit size.
    pub switch_eps: f64,
}

impl Default for DiagramConfig {
    fn default() -> Self {
        Self {
            continuation: Settings {
                ds: 0.02,
                ds_max: 0.1,
                ds_min: 1e-7,
                dp_max: 0.25,
                max_points: 2000,
                residual_tol: 1e-10,
                step_tol: 1e-9,
                locate_tol: 1e-7,
                locate_max_iter: 30,
                ..Settings::default()
            },
            integration: Integration::default(),
            segments: 1,
            hopf_amplitude: 1e-4,
            amp: 0,
            depth: 2,
            max_branches: 40,
            switch_eps: 0.005,
        }
    }
}

/// One point of a branch, as written to the output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    /// Parameter (speed, m/s, for the wheelset; serialised as `speed`).
    #[serde(rename = "speed")]
    pub value: f64,
    /// Period (s).
    pub period: f64,
    /// Maximum of the amplitude component.
    pub max: f64,
    /// Minimum of the amplitude component.
    pub min: f64,
    /// Local maxima of the amplitude component within one period.
    pub maxima: Vec<f64>,
    /// Whether the orbit is asymptotically stable.
    pub stable: bool,
    /// Number of multipliers outside the unit circle.
    pub unstable_dimension: usize,
    /// Nontrivial multipliers of the full period.
    pub multipliers: Vec<Multiplier>,
    /// `|trivial multiplier - 1|`.
    pub trivial_error: f64,
    /// Scaled residual of the shooting equations.
    pub residual: f64,
    /// Defect of the periodic Schur form.
    pub schur_defect: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Crossings of each switching surface per period.
    pub crossings: Vec<usize>,
    /// State on the section.
    pub x0: Vec<f64>,
}

impl PointRecord {
    /// The record of a branch point.
    pub fn of(p: &Point<OrbitInfo>) -> Self {
        let i = &p.info;
        Self {
            value: p.p,
            period: i.period,
            max: i.profile.max.first().copied().unwrap_or(f64::NAN),
            min: i.profile.min.first().copied().unwrap_or(f64::NAN),
            maxima: i.profile.maxima.clone(),
            stable: i.stable,
            unstable_dimension: i.unstable_dimension,
            multipliers: i.multipliers.clone(),
            trivial_error: i.trivial_error,
            residual: i.residual,
            schur_defect: i.schur_defect,
            iterations: p.iterations,
            crossings: i.profile.crossings.clone(),
            x0: i.x0.clone(),
        }
    }
}

/// A computed branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchRecord {
    /// Index in the diagram.
    pub id: usize,
    /// Whether its orbits are symmetric (`x(t + T/2) = S x(t)`); a general branch stands for
    /// itself and its image under `S`.
    pub symmetric: bool,
    /// Where it came from ("hopf", "symmetry-breaking at V = ... on branch 0", "seed").
    pub origin: String,
    /// The parent branch.
    pub parent: Option<usize>,
    /// The points in order along the branch.
    pub points: Vec<PointRecord>,
    /// Why the branch ended.
    pub stop: String,
    /// Newton failures retried with shorter steps.
    pub failures: usize,
    /// Wall time (s).
    pub wall_s: f64,
}

/// A whole diagram.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagram {
    /// The Hopf point the first branch starts from.
    pub hopf: Option<HopfPoint>,
    /// The branches.
    pub branches: Vec<BranchRecord>,
    /// The special points of all branches (the Hopf point first).
    pub special: Vec<SpecialPoint>,
    /// Errors of branch starts that failed (the diagram is kept without them).
    pub errors: Vec<String>,
}

/// How [`auto_diagram`] seeds the branches that are not connected to its starts.
///
/// Two stages, both by simulation from given initial states (an attractor is periodic when
/// 40 successive maxima repeat to `1e-6`, [`find_periodic_orbit`]; each periodic one is
/// converged by Newton at the diagram's tolerances before it is used):
/// 1. a coarse grid `speeds` (isolas, coexisting attractors);
/// 2. the gaps of the stable coverage: once the branches connected to the starts are
///    computed, the parameter intervals where none of their orbits is stable
///    ([`stable_gaps`]) are searched at spacing `gap_spacing`, at most `gap_samples` searches
///    per gap ([`gap_samples`]). At such a speed the attractor is not on a computed branch:
///    it is chaotic, or it lies on a branch not reached yet (a periodic window inside chaos,
///    born at a fold or at a grazing, that no multiplier crossing on the computed branches
///    leads to).
///
/// The seeds of both stages are taken in the order of their speeds; one whose orbit lies on
/// a computed branch is not followed.
#[derive(Debug, Clone, PartialEq)]
pub struct Seeding<const N: usize> {
    /// The parameter varied.
    pub parameter: String,
    /// The coarse grid of parameter values.
    pub values: Vec<f64>,
    /// Initial states, tried in turn at a coarse speed until one leads to a periodic
    /// attractor (only the first at a gap speed).
    pub x_inits: Vec<[f64; N]>,
    /// Transient before the maxima are recorded (time units).
    pub transient: f64,
    /// Relative tolerance of the searches (the Newton convergence of what they find uses the
    /// diagram's integration tolerance).
    pub search_rtol: f64,
    /// Spacing of the searches in the gaps of the stable coverage (0: no gap stage).
    pub gap_spacing: f64,
    /// Largest number of searches per gap (a wider gap is searched more coarsely).
    pub gap_samples: usize,
}

impl<const N: usize> Seeding<N> {
    /// The defaults of `hunting follow --auto` for a parameter: no coarse grid yet, 300 time
    /// units of transient, searches at `rtol = 1e-8`, gaps searched at spacing 0.02 with at
    /// most 32 searches each.
    pub fn new(parameter: &str, x_inits: Vec<[f64; N]>) -> Self {
        Self {
            parameter: parameter.into(),
            values: vec![],
            x_inits,
            transient: 300.0,
            search_rtol: 1e-8,
            gap_spacing: 0.02,
            gap_samples: 32,
        }
    }
}

/// The intervals of `[lo, hi]` where no orbit of `branches` is stable: the complement of the
/// union of the spans between successive stable points of each branch (a lone stable point
/// counts as a span of zero width). Sorted, disjoint, each of positive width.
pub fn stable_gaps(branches: &[BranchRecord], lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let mut spans: Vec<(f64, f64)> = Vec::new();
    for b in branches {
        let pts = &b.points;
        for (i, p) in pts.iter().enumerate() {
            if !p.stable {
                continue;
            }
            spans.push((p.value, p.value));
            if let Some(q) = pts.get(i + 1).filter(|q| q.stable) {
                spans.push((p.value.min(q.value), p.value.max(q.value)));
            }
        }
    }
    spans.retain(|s| s.0.is_finite() && s.1.is_finite());
    spans.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut gaps = Vec::new();
    let mut at = lo;
    for (a, b) in spans {
        if a > at && a > lo {
            let end = a.min(hi);
            if end > at {
                gaps.push((at, end));
            }
        }
        at = at.max(b);
        if at >= hi {
            break;
        }
    }
    if at < hi {
        gaps.push((at, hi));
    }
    gaps
}

/// The search speeds inside a gap `(a, b)`: evenly spaced, strictly inside, at spacing
/// `spacing` or, where that would need more than `max` speeds, `max` speeds at spacing
/// `(b - a) / (max + 1)`. None in a gap narrower than `spacing`.
pub fn gap_samples(a: f64, b: f64, spacing: f64, max: usize) -> Vec<f64> {
    let w = b - a;
    if !(w > spacing && spacing > 0.0) || max == 0 {
        return vec![];
    }
    let n = ((w / spacing).ceil() as usize).clamp(2, max + 1);
    (1..n).map(|i| a + w * i as f64 / n as f64).collect()
}

/// The first branch of a diagram started at a Hopf point: its start and the Hopf special
/// point.
#[allow(clippy::type_complexity)]
fn hopf_branch<S, const N: usize, const D: usize>(
    sys: &S,
    x_e: &[f64; N],
    h: &HopfPoint,
    symmetry: Option<[[f64; N]; N]>,
    config: &DiagramConfig,
) -> Result<(SpecialPoint, BranchStart<S, N, D>), AnalysisError>
where
    S: System<N> + Parametric + Clone,
{
    let (start, supercritical) = hopf_start::<S, N, D>(
        sys,
        x_e,
        h,
        config.hopf_amplitude,
        config.amp,
        config.segments,
        symmetry,
        config.integration,
        config.continuation,
    )?;
    let sp = SpecialPoint {
        kind: Kind::Hopf,
        value: h.value,
        bracket: h.bracket,
        converged: true,
        period: h.period,
        max: 0.0,
        min: 0.0,
        multiplier: None,
        map_multiplier: None,
        branch: 0,
        supercritical: Some(supercritical),
        detail: format!(
            "omega = {:.9} rad/s; first orbit (amplitude {:.1e}) at {} = {:.9}, {}, period {:.9} s",
            h.omega,
            config.hopf_amplitude,
            h.parameter,
            start.first.p,
            if start.first.info.stable {
                "stable"
            } else {
                "unstable"
            },
            start.first.info.period
        ),
        x0: x_e.to_vec(),
        u: vec![],
        jump: None,
    };
    Ok((sp, start))
}

/// Builds a diagram. `hopf`: start at this Hopf point of the equilibrium `x_e`; `seeds`:
/// further branch starts (e.g. from [`seed_from_orbit`]), each followed in both directions
/// once the branches connected to the Hopf point are done, and only when its orbit is not on
/// a computed branch. Independent branches run in parallel on the threads of the current
/// rayon pool; the result does not depend on their number (see [`auto_diagram`]).
pub fn diagram<S, const N: usize, const D: usize>(
    sys: &S,
    x_e: &[f64; N],
    hopf: Option<&HopfPoint>,
    symmetry: Option<[[f64; N]; N]>,
    seeds: Vec<BranchStart<S, N, D>>,
    config: &DiagramConfig,
) -> Result<Diagram, AnalysisError>
where
    S: System<N> + Parametric + Clone + Send + Sync,
{
    auto_diagram(sys, x_e, hopf, symmetry, seeds, None, config).map(|r| r.0)
}

/// The whole diagram, unattended: the branch from the Hopf point (if given), every branch
/// switched onto at its pitchforks and period doublings up to `config.depth` and the orbits
/// the branches end on; then the given `seeds`; then, with `seeding`, the seeds from the
/// coarse grid and from the gaps of the stable coverage ([`Seeding`]). Returns the diagram
/// and a note per search of the seeding.
///
/// The decisions (which branch is followed, in which order, what is skipped as already
/// known) are those of the sequential algorithm, taken on completed results in a fixed
/// order; the work (following a branch, switching, a search) runs on as many threads as the
/// current rayon pool has, started as soon as it is known or likely to be needed (a seed that
/// no computed branch holds is followed ahead of its turn, and dropped if a branch computed
/// before it in the sequential order turns out to hold it). The diagram is therefore the same
/// for any number of threads, apart from the measured wall times.
pub fn auto_diagram<S, const N: usize, const D: usize>(
    sys: &S,
    x_e: &[f64; N],
    hopf: Option<&HopfPoint>,
    symmetry: Option<[[f64; N]; N]>,
    seeds: Vec<BranchStart<S, N, D>>,
    seeding: Option<&Seeding<N>>,
    config: &DiagramConfig,
) -> Result<(Diagram, Vec<String>), AnalysisError>
where
    S: System<N> + Parametric + Clone + Send + Sync,
{
    config.continuation.validate()?;
    if let Some(s) = seeding
        && !(s.transient >= 0.0
            && s.transient.is_finite()
            && s.search_rtol > 0.0
            && s.gap_spacing >= 0.0
            && !s.x_inits.is_empty())
    {
        return Err(InvalidInput::Seeding {
            transient: s.transient,
            search_rtol: s.search_rtol,
            gap_spacing: s.gap_spacing,
            states: s.x_inits.len(),
        }
        .into());
    }
    let first = match hopf {
        Some(h) => {
            let (sp, start) = hopf_branch::<S, N, D>(sys, x_e, h, symmetry, config)?;
            Some((h, sp, start))
        }
        None => None,
    };
    let threads = rayon::current_num_threads();
    Ok(driver::run(
        sys, first, symmetry, seeds, seeding, config, threads,
    ))
}

/// The branch among `branches` on which the orbit `info` at `p` lies (or its image under the
/// symmetry, which exchanges max and -min): the period and the extremes of the amplitude
/// component agree with the branch interpolated at `p` to `1e-3` relative.
pub fn on_known_branch(branches: &[BranchRecord], p: f64, info: &OrbitInfo) -> Option<usize> {
    let max = info.profile.max.first().copied().unwrap_or(f64::NAN);
    let min = info.profile.min.first().copied().unwrap_or(f64::NAN);
    let t = info.period;
    let size = max.abs().max(min.abs());
    for b in branches {
        for w in b.points.windows(2) {
            let (a, c) = (&w[0], &w[1]);
            let (lo, hi) = if a.value <= c.value {
                (a.value, c.value)
            } else {
                (c.value, a.value)
            };
            if p < lo - 1e-9 || p > hi + 1e-9 {
                continue;
            }
            let th = if hi > lo {
                (p - a.value) / (c.value - a.value)
            } else {
                0.0
            };
            let lerp = |x: f64, y: f64| x + th * (y - x);
            let (bt, bmax, bmin) = (
                lerp(a.period, c.period),
                lerp(a.max, c.max),
                lerp(a.min, c.min),
            );
            let tol = 1e-3 * size;
            let same = (bmax - max).abs() < tol && (bmin - min).abs() < tol;
            let mirror = (bmax + min).abs() < tol && (bmin + max).abs() < tol;
            if (bt - t).abs() < 1e-3 * t && (same || mirror) {
                return Some(b.id);
            }
        }
    }
    None
}

/// A branch start from an orbit guess `(x0, period)` at the parameter value `p`, e.g. a
/// point of an attractor after its transient: Newton at fixed `p`. With `symmetry` the
/// symmetric (half-period) formulation is used.
#[allow(clippy::too_many_arguments)]
pub fn seed_from_orbit<S, const N: usize, const D: usize>(
    sys: &S,
    parameter: &str,
    p: f64,
    x0: &[f64; N],
    period: f64,
    symmetry: Option<[[f64; N]; N]>,
    config: &DiagramConfig,
) -> Result<BranchStart<S, N, D>, AnalysisError>
where
    S: System<N> + Parametric + Clone,
{
    let mut model = sys.clone();
    model.set(parameter, p)?;
    let size0 = x0.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let x0 = &crate::periodic::away_from_surfaces(
        &model,
        x0,
        period,
        crate::periodic::options_for(&config.integration, size0),
        config.integration.method,
    )?;
    let mut prob = PeriodicProblem::<S, N, D>::new(
        model,
        parameter,
        x0,
        period,
        config.segments,
        symmetry,
        config.integration,
    )?;
    prob.amp = config.amp;
    let size = x0.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let prof: Profile = profile(
        prob.system(),
        x0,
        period,
        config.amp,
        crate::periodic::options_for(&config.integration, size),
        config.integration.method,
    )?;
    prob.set_scales(&prof, period);
    prob.set_phase(x0);
    let u0 = prob.initial_guess(x0, period)?;
    let n = u0.len();
    let mut normal = vec![0.0; n + 1];
    normal[n] = 1.0;
    let mut engine = Continuation::new(prob, config.continuation);
    let first = engine.first_point(&u0, p, &normal, &normal)?;
    Ok(BranchStart { engine, first })
}

mod driver;
mod pool;
mod tasks;
#[cfg(test)]
mod tests;

/// A periodic orbit found by simulation: the state on the section, the period and whether it
/// looked symmetric.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoundOrbit {
    /// State at a maximum of the amplitude component.
    pub x0: Vec<f64>,
    /// Period (s).
    pub period: f64,
    /// Maxima of the amplitude component per period.
    pub maxima: usize,
    /// Relative distance of the closest return (the periodicity of the record).
    pub closure: f64,
    /// Whether `S x(t + T/2)` returned to `x(t)` as well.
    pub symmetric: bool,
}

impl std::fmt::Display for FoundOrbit {
    /// `"symmetric periodic attractor, period 1.234567 s, 3 maxima"`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} periodic attractor, period {:.6} s, {} maxima",
            if self.symmetric {
                "symmetric"
            } else {
                "asymmetric"
            },
            self.period,
            self.maxima
        )
    }
}

/// Integrates `sys` from `x_init` over `transient` seconds, then records up to `returns`
/// maxima of the amplitude component (falling zeros of its derivative) and looks for the
/// smallest `k <= returns / 3` with `|m_{i+k} - m_i| <= tol |m|` over the whole record: an
/// attracting periodic orbit with `k` maxima per period. `None` when the record is not
/// periodic to `tol` (chaos, quasi-periodicity or a long transient).
#[allow(clippy::too_many_arguments)]
pub fn find_periodic_orbit<S, const N: usize>(
    sys: &S,
    x_init: &[f64; N],
    transient: f64,
    returns: usize,
    tol: f64,
    amp: usize,
    symmetry: Option<[[f64; N]; N]>,
    integration: &Integration,
) -> Result<Option<FoundOrbit>, AnalysisError>
where
    S: System<N>,
{
    if !(transient >= 0.0 && transient.is_finite()) || returns < 4 || !(tol > 0.0) {
        return Err(InvalidInput::OrbitSearch {
            transient,
            returns,
            tol,
        }
        .into());
    }
    let size = x_init.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-6);
    let opts = crate::periodic::options_for(integration, size);
    let x = crate::periodic::flow(sys, x_init, transient, opts, integration.method)?;
    // Record maxima with their times, by integrating in chunks of time.
    let mut rec: Vec<(f64, [f64; N])> = Vec::new();
    let mut t = 0.0;
    let mut xs = x;
    let chunk = 5.0;
    let mut guard = 0;
    while rec.len() < returns && guard < 400 {
        guard += 1;
        let prof_events =
            crate::periodic::maxima_in(sys, &xs, chunk, amp, opts, integration.method)?;
        for (tm, xm) in prof_events.0 {
            rec.push((t + tm, xm));
        }
        xs = prof_events.1;
        t += chunk;
    }
    if rec.len() < returns {
        return Ok(None);
    }
    // Per-component scales; a component that is zero on the section (up to round-off) is
    // measured against the others.
    let raw: Vec<f64> = (0..N)
        .map(|i| rec.iter().fold(0.0f64, |m, r| m.max(r.1[i].abs())))
        .collect();
    let big = raw.iter().fold(0.0f64, |m, v| m.max(*v)).max(1e-300);
    let scale: Vec<f64> = raw.iter().map(|v| v.max(1e-3 * big)).collect();
    let dist = |a: &[f64; N], b: &[f64; N]| {
        (0..N).fold(0.0f64, |m, i| m.max((a[i] - b[i]).abs() / scale[i]))
    };
    let n = rec.len();
    // At least two full periods compared over the whole record.
    for k in 1..=n / 3 {
        let worst = (0..n - k).fold(0.0f64, |m, i| m.max(dist(&rec[i].1, &rec[i + k].1)));
        if worst <= tol {
            let (t0, x0) = rec[n - 1 - k];
            let period = rec[n - 1].0 - t0;
            let symmetric = match symmetry {
                Some(s) => {
                    let y =
                        crate::periodic::flow(sys, &x0, 0.5 * period, opts, integration.method)?;
                    let mut sy = [0.0; N];
                    for i in 0..N {
                        for j in 0..N {
                            sy[i] += s[i][j] * y[j];
                        }
                    }
                    dist(&sy, &x0) <= 10.0 * tol
                }
                None => false,
            };
            return Ok(Some(FoundOrbit {
                x0: x0.to_vec(),
                period,
                maxima: k,
                closure: worst,
                symmetric,
            }));
        }
    }
    Ok(None)
}

/// Seeds from the attractors of a coarse sweep: at each speed of `speeds`, integrate from each
/// of `x_inits` over `transient` seconds and look for a periodic attractor
/// ([`find_periodic_orbit`], in parallel over the speeds, results in the order of `speeds`);
/// each one found is converged by Newton ([`seed_from_orbit`], in the symmetric formulation
/// when it is symmetric). Returns the starts and a note per speed.
#[allow(clippy::too_many_arguments)]
pub fn seeds_from_sweep<S, const N: usize, const D: usize>(
    sys: &S,
    parameter: &str,
    speeds: &[f64],
    x_inits: &[[f64; N]],
    transient: f64,
    symmetry: Option<[[f64; N]; N]>,
    config: &DiagramConfig,
) -> (Vec<BranchStart<S, N, D>>, Vec<String>)
where
    S: System<N> + Parametric + Clone + Send + Sync,
{
    use rayon::prelude::*;
    let found: Vec<(f64, Result<Option<FoundOrbit>, AnalysisError>)> = speeds
        .par_iter()
        .map(|&v| {
            let mut m = sys.clone();
            if let Err(e) = m.set(parameter, v) {
                return (v, Err(e.into()));
            }
            for x in x_inits {
                match find_periodic_orbit(
                    &m,
                    x,
                    transient,
                    40,
                    1e-6,
                    config.amp,
                    symmetry,
                    &config.integration,
                ) {
                    Ok(Some(f)) => return (v, Ok(Some(f))),
                    Ok(None) => {}
                    Err(e) => return (v, Err(e)),
                }
            }
            (v, Ok(None))
        })
        .collect();
    let mut starts = Vec::new();
    let mut notes = Vec::new();
    for (v, f) in found {
        match f {
            Ok(Some(f)) => {
                let mut x0 = [0.0; N];
                x0.copy_from_slice(&f.x0);
                let sym = if f.symmetric { symmetry } else { None };
                match seed_from_orbit::<S, N, D>(sys, parameter, v, &x0, f.period, sym, config) {
                    Ok(s) => {
                        notes.push(format!(
                            "{parameter} = {v}: {} periodic attractor, period {:.6} s, {} maxima",
                            if f.symmetric { "symmetric" } else { "asymmetric" },
                            f.period,
                            f.maxima
                        ));
                        starts.push(s);
                    }
                    Err(e) => notes.push(format!(
                        "{parameter} = {v}: periodic attractor (period {:.6} s) did not converge: {}",
                        f.period,
                        ErrorChain(&e)
                    )),
                }
            }
            Ok(None) => notes.push(format!(
                "{parameter} = {v}: no periodic attractor (chaos or long transient)"
            )),
            Err(e) => notes.push(format!("{parameter} = {v}: {}", ErrorChain(&e))),
        }
    }
    (starts, notes)
}
