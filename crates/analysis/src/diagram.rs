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
use crate::bifurcation::{
    BranchStart, Kind, SYMMETRIC_DEFECT, SpecialPoint, classify, hopf_start, switch_branch,
    symmetry_defect,
};
use crate::continuation::{Branch, Continuation, Point, Settings, Stop, TestKind, Verdict};
use crate::equilibrium::HopfPoint;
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
    /// Parameter (speed, m/s).
    pub speed: f64,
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
            speed: p.p,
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

fn stop_text(s: &Stop) -> String {
    match s {
        Stop::ParameterBound => "left the parameter range".into(),
        Stop::MaxPoints => "maximum number of points".into(),
        Stop::Closed => "closed loop".into(),
        Stop::StepFloor { p, ds, reason } => {
            format!("step-size floor at p = {p:.8} (ds = {ds:.2e}): {reason}")
        }
        Stop::Error(e) => format!("error: {e}"),
        Stop::Caller(e) => format!("stopped: {e}"),
    }
}

struct Job<S, const N: usize, const D: usize> {
    start: BranchStart<S, N, D>,
    origin: String,
    parent: Option<usize>,
    depth: usize,
    switch: Option<(Kind, f64, f64)>,
}

/// Builds a diagram. `hopf`: start at this Hopf point of the equilibrium `x_e`; `seeds`:
/// further branch starts (e.g. from [`seed_from_orbit`]), each followed in both directions.
pub fn diagram<S, const N: usize, const D: usize>(
    sys: &S,
    x_e: &[f64; N],
    hopf: Option<&HopfPoint>,
    symmetry: Option<[[f64; N]; N]>,
    seeds: Vec<BranchStart<S, N, D>>,
    config: &DiagramConfig,
) -> Result<Diagram, AnalysisError>
where
    S: System<N> + Parametric + Clone,
{
    config.continuation.validate()?;
    let mut out = Diagram {
        hopf: hopf.cloned(),
        branches: vec![],
        special: vec![],
        errors: vec![],
    };
    let mut queue: Vec<Job<S, N, D>> = Vec::new();
    if let Some(h) = hopf {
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
        out.special.push(SpecialPoint {
            kind: Kind::Hopf,
            speed: h.value,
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
                if start.first.info.stable { "stable" } else { "unstable" },
                start.first.info.period
            ),
            x0: x_e.to_vec(),
            u: vec![],
        });
        queue.push(Job {
            start,
            origin: "hopf".into(),
            parent: None,
            depth: 0,
            switch: None,
        });
    }
    // Seeds are followed once the branches connected to the Hopf point are done, and only
    // when their orbit is not on a computed branch.
    let mut seeds: std::collections::VecDeque<BranchStart<S, N, D>> = seeds.into();
    let mut switched: Vec<(Kind, f64, f64)> = Vec::new();
    let mut qi = 0;
    let mut branch_specials: Vec<Vec<SpecialPoint>> = Vec::new();
    loop {
        if out.branches.len() >= config.max_branches {
            break;
        }
        if qi >= queue.len() {
            let Some(seed) = seeds.pop_front() else {
                break;
            };
            let f = &seed.first;
            if let Some(id) = on_known_branch(&out.branches, f.p, &f.info) {
                out.errors.push(format!(
                    "seed at {:.4} (period {:.4} s) not followed: it lies on branch {id}",
                    f.p, f.info.period
                ));
                continue;
            }
            let mut back = seed.first.clone();
            back.tangent.iter_mut().for_each(|v| *v = -*v);
            let back_start = BranchStart {
                engine: Continuation::new(seed.engine.problem.clone(), seed.engine.settings),
                first: back,
            };
            // Seed branches are followed (and continued where they end on another family)
            // but not switched from: their bifurcations are located, not followed.
            let origin = format!("seed at {:.4}", seed.first.p);
            queue.push(Job {
                start: seed,
                origin: origin.clone(),
                parent: None,
                depth: config.depth,
                switch: None,
            });
            queue.push(Job {
                start: back_start,
                origin: format!("{origin} (backwards)"),
                parent: None,
                depth: config.depth,
                switch: None,
            });
        }
        let job = &mut queue[qi];
        qi += 1;
        if job.origin.ends_with("(backwards)")
            && job.switch.is_none()
            && job.parent.is_none()
            && out.branches.last().is_some_and(|b| b.stop == "closed loop")
        {
            continue; // the forward pass of this seed closed on itself
        }
        // A switch whose point another branch already passed through is not followed again.
        if let Some((kind, p, t)) = job.switch {
            let seen = out.branches.iter().zip(&branch_specials).any(|(b, sps)| {
                !b.symmetric
                    && sps.iter().any(|s| {
                        matches!(
                            s.kind,
                            Kind::Fold | Kind::BranchPoint | Kind::SymmetryBreaking
                        ) && (s.speed - p).abs() < 1e-3
                            && (s.period - t).abs() < 1e-3 * t
                    })
            });
            if seen {
                out.errors.push(format!(
                    "not followed: the {} point {p:.6} was already reached by a computed branch",
                    kind.name()
                ));
                continue;
            }
        }
        let t0 = std::time::Instant::now();
        let first = job.start.first.clone();
        let param_name = job.start.engine.problem.parameter().to_string();
        let symmetric = job.start.engine.problem.is_symmetric();
        let sym_mat = symmetry;
        let integ = job.start.engine.problem.integration;
        let model = job.start.engine.problem.system().clone();
        // Symmetry and multiple-cover measures from the profile of each orbit (its states a
        // half and a third of the period on), no extra integration.
        let defect = |info: &OrbitInfo, _p: f64| -> Option<f64> {
            let s = sym_mat?;
            Some(info.profile.symmetry_defect(&s, &info.x0)).filter(|d| d.is_finite())
        };
        let cover_defect = |info: &OrbitInfo| -> Option<(f64, usize)> {
            let (d, k) = info.profile.cover_defect(&info.x0);
            d.is_finite().then_some((d, k))
        };
        // A general branch ends where it reaches a symmetric orbit (its pitchfork): beyond it
        // the continuation would retrace the symmetric branch or the mirror image.
        let mut on_symmetric = 0usize;
        let mut halved = 0usize;
        let mut covered: Option<usize> = None;
        let mut last_defect: Option<f64> = None;
        let collapse = 0.5 * config.hopf_amplitude;
        let branch: Branch<OrbitInfo> = job.start.engine.follow_with(first, |pt, found| {
            let size = pt
                .info
                .profile
                .max
                .iter()
                .chain(&pt.info.profile.min)
                .fold(0.0f64, |m, v| m.max(v.abs()));
            if size < collapse {
                return Verdict::Stop(format!(
                    "the orbit shrank onto the equilibrium (size {size:.2e}) at {:.6}",
                    pt.p
                ));
            }
            // An orbit that closes after a half or a third of its period is a shorter one
            // covered several times (a doubled branch that has run back onto its parent, or a
            // long symmetric orbit that has become the primary one traversed three times).
            match cover_defect(&pt.info) {
                Some((d, k)) if d < 1e-3 => {
                    halved += 1;
                    covered = Some(k);
                    if halved >= 2 {
                        return Verdict::Stop(format!(
                            "ran onto an orbit covered {k} times at {:.6}",
                            pt.p
                        ));
                    }
                }
                _ => halved = 0,
            }
            if symmetric {
                return Verdict::Accept;
            }
            if sym_mat.is_none() {
                return Verdict::Accept;
            }
            // Where a general branch reaches a symmetric orbit (a pitchfork, located as a
            // multiplier through +1 there), it ends: beyond it the continuation would retrace
            // the symmetric branch or the mirror image.
            for sp in found {
                if matches!(sp.test, TestKind::Problem(0) | TestKind::Turning)
                    && sp.converged
                    && let Some(d) = defect(&sp.point.info, sp.point.p)
                    && d < SYMMETRIC_DEFECT
                {
                    return Verdict::Stop(format!(
                        "reached the symmetric branch at the pitchfork {:.6}",
                        sp.point.p
                    ));
                }
            }
            let d = defect(&pt.info, pt.p);
            // A sudden drop of the asymmetry is a jump onto the symmetric branch: refine.
            if let (Some(d), Some(prev)) = (d, last_defect)
                && d < 0.1 * prev
                && d < SYMMETRIC_DEFECT
            {
                return Verdict::Reject(format!(
                    "the step jumped onto symmetric orbits (defect {prev:.1e} -> {d:.1e})"
                ));
            }
            match d {
                Some(d) if d < 0.1 * SYMMETRIC_DEFECT => on_symmetric += 1,
                _ => on_symmetric = 0,
            }
            last_defect = d;
            if on_symmetric >= 2 {
                return Verdict::Stop(format!("ran onto symmetric orbits at {:.6}", pt.p));
            }
            Verdict::Accept
        });
        let id = out.branches.len();
        let mut specials = classify(&branch, symmetric, defect);
        for sp in &mut specials {
            sp.branch = id;
        }
        out.branches.push(BranchRecord {
            id,
            symmetric,
            origin: job.origin.clone(),
            parent: job.parent,
            points: branch.points.iter().map(PointRecord::of).collect(),
            stop: stop_text(&branch.stop),
            failures: branch.failures,
            wall_s: t0.elapsed().as_secs_f64(),
        });
        let depth = job.depth;
        if depth < config.depth {
            for sp in &specials {
                let can = matches!(
                    (sp.kind, symmetric),
                    (Kind::SymmetryBreaking, true) | (Kind::PeriodDoubling, false)
                );
                if !can || !sp.converged {
                    continue;
                }
                let dup = switched.iter().any(|&(k, p, t)| {
                    k == sp.kind && (p - sp.speed).abs() < 1e-4 && (t - sp.period).abs() < 1e-4 * t
                });
                if dup {
                    continue;
                }
                switched.push((sp.kind, sp.speed, sp.period));
                // Smaller perturbations until the first orbit converges; the first steps are
                // short against the perturbation, so that the corrector cannot fall back onto
                // the parent branch.
                let mut result = Err(AnalysisError::InvalidInput("no perturbation tried".into()));
                for f in [1.0, 3.0, 1.0 / 3.0, 1.0 / 9.0] {
                    let eps = config.switch_eps * f;
                    let mut settings = config.continuation;
                    settings.ds = (0.25 * eps).clamp(settings.ds_min, settings.ds);
                    result =
                        switch_branch(&mut queue[qi - 1].start.engine.problem, sp, eps, settings);
                    if result.is_ok() {
                        break;
                    }
                }
                match result {
                    Ok(start) => {
                        let towards = (sp.kind == Kind::SymmetryBreaking).then(|| {
                            (
                                Continuation::new(
                                    start.engine.problem.clone(),
                                    start.engine.settings,
                                ),
                                start.first.clone(),
                            )
                        });
                        queue.push(Job {
                            start,
                            origin: format!("{} at {:.6} on branch {id}", sp.kind.name(), sp.speed),
                            parent: Some(id),
                            depth: depth + 1,
                            switch: Some((sp.kind, sp.speed, sp.period)),
                        });
                        // After a pitchfork also the short arm back towards it, which may hold
                        // bifurcations between the pitchfork and the first point.
                        if let Some((engine, mut back)) = towards {
                            back.tangent.iter_mut().for_each(|v| *v = -*v);
                            queue.push(Job {
                                start: BranchStart {
                                    engine,
                                    first: back,
                                },
                                origin: format!(
                                    "{} at {:.6} on branch {id} (towards it)",
                                    sp.kind.name(),
                                    sp.speed
                                ),
                                parent: Some(id),
                                depth: depth + 1,
                                switch: None,
                            });
                        }
                    }
                    Err(e) => out.errors.push(format!(
                        "switching at the {} point {:.6} of branch {id}: {}",
                        sp.kind.name(),
                        sp.speed,
                        crate::continuation::error_text(&e)
                    )),
                }
            }
        }
        // A branch that ran onto a shorter orbit covered k times (a doubled branch back at its
        // period doubling): follow that shorter orbit too, if no branch has.
        if let (Some(k), Stop::Caller(_)) = (covered, &branch.stop)
            && let Some(last) = branch.points.last()
        {
            let (p, t) = (last.p, last.info.period / k as f64);
            let mut x = [0.0; N];
            x.copy_from_slice(&last.info.x0);
            let mut shorter = last.info.clone();
            shorter.period = t;
            let known = on_known_branch(&out.branches, p, &shorter).is_some()
                || queue[qi..].iter().any(|j| {
                    let f = &j.start.first;
                    (f.p - p).abs() < 2e-2 && (f.info.period - t).abs() < 1e-3 * t
                });
            if !known {
                let sym = symmetry.filter(|s| {
                    let size = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let mut m = model.clone();
                    m.set(&param_name, p).is_ok()
                        && symmetry_defect(&m, s, &x, t, &integ, size).is_ok_and(|d| d < 1e-6)
                });
                match seed_from_orbit::<S, N, D>(sys, &param_name, p, &x, t, sym, config) {
                    Ok(start) => {
                        let mut back = start.first.clone();
                        back.tangent.iter_mut().for_each(|v| *v = -*v);
                        let back_start = BranchStart {
                            engine: Continuation::new(
                                start.engine.problem.clone(),
                                start.engine.settings,
                            ),
                            first: back,
                        };
                        for (st, dir) in [(start, ""), (back_start, " (backwards)")] {
                            queue.push(Job {
                                start: st,
                                origin: format!(
                                    "orbit of period {t:.5} s at {p:.6} ending branch {id}{dir}"
                                ),
                                parent: Some(id),
                                depth,
                                switch: None,
                            });
                        }
                    }
                    Err(e) => out.errors.push(format!(
                        "the orbit of period {t:.5} s at {p:.6} ending branch {id} did not converge: {}",
                        crate::continuation::error_text(&e)
                    )),
                }
            }
        }
        // A general branch that ended on a symmetric orbit no symmetric branch has passed:
        // follow that symmetric orbit too (both ways), in the symmetric formulation.
        if !symmetric
            && let (Some(s), Stop::Caller(_)) = (symmetry, &branch.stop)
            && let Some(last) = branch.points.last()
        {
            let (p, t) = (last.p, last.info.period);
            let known = on_known_branch(&out.branches, p, &last.info)
                .is_some_and(|b| out.branches[b].symmetric)
                || queue[qi..].iter().any(|j| {
                    let f = &j.start.first;
                    j.start.engine.problem.is_symmetric()
                        && (f.p - p).abs() < 2e-2
                        && (f.info.period - t).abs() < 1e-3 * t
                });
            let mut x = [0.0; N];
            x.copy_from_slice(&last.info.x0);
            if !known {
                match seed_from_orbit::<S, N, D>(sys, &param_name, p, &x, t, Some(s), config) {
                    Ok(start) => {
                        let mut back = start.first.clone();
                        back.tangent.iter_mut().for_each(|v| *v = -*v);
                        let back_start = BranchStart {
                            engine: Continuation::new(
                                start.engine.problem.clone(),
                                start.engine.settings,
                            ),
                            first: back,
                        };
                        for (st, dir) in [(start, ""), (back_start, " (backwards)")] {
                            queue.push(Job {
                                start: st,
                                origin: format!(
                                    "symmetric orbit at {p:.6} ending branch {id}{dir}"
                                ),
                                parent: Some(id),
                                depth,
                                switch: None,
                            });
                        }
                    }
                    Err(e) => out.errors.push(format!(
                        "the symmetric orbit at {p:.6} ending branch {id} did not converge: {}",
                        crate::continuation::error_text(&e)
                    )),
                }
            }
        }
        branch_specials.push(specials.clone());
        out.special.extend(specials);
    }
    Ok(out)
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
            let (lo, hi) = if a.speed <= c.speed {
                (a.speed, c.speed)
            } else {
                (c.speed, a.speed)
            };
            if p < lo - 1e-9 || p > hi + 1e-9 {
                continue;
            }
            let th = if hi > lo {
                (p - a.speed) / (c.speed - a.speed)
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
        return Err(AnalysisError::InvalidInput(format!(
            "transient {transient} s must be >= 0, returns {returns} >= 4, tol {tol} > 0"
        )));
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
                        crate::continuation::error_text(&e)
                    )),
                }
            }
            Ok(None) => notes.push(format!(
                "{parameter} = {v}: no periodic attractor (chaos or long transient)"
            )),
            Err(e) => notes.push(format!(
                "{parameter} = {v}: {}",
                crate::continuation::error_text(&e)
            )),
        }
    }
    (starts, notes)
}
