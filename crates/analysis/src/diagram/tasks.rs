//! The work of the diagram's tasks: following one branch with the stops of a diagram, and
//! switching branches at a special point. A general branch ends where it reaches symmetric
//! orbits (its relative symmetry defect `|S x(T/2) - x(0)| / |x(0)|` below
//! [`SYMMETRIC_DEFECT`], the pitchfork of the symmetric branch); any branch ends where its
//! orbit shrinks onto the equilibrium or closes after a half or a third of its period (a
//! shorter orbit covered several times).

use hunting_models::Parametric;
use hunting_ode::System;

use super::{DiagramConfig, FoundOrbit};
use crate::AnalysisError;
use crate::bifurcation::{BranchStart, SYMMETRIC_DEFECT, SpecialPoint, switch_branch};
use crate::continuation::{
    Branch, CheckReason, Continuation, Point, Special, Stop, TestKind, Verdict,
};
use crate::periodic::{OrbitInfo, PeriodicProblem, PeriodicTest};

type Matrix<const N: usize> = [[f64; N]; N];

/// What a task returns.
pub(crate) enum Out<S, const N: usize, const D: usize> {
    Followed(Box<Followed<S, N, D>>),
    Switched(Box<Result<BranchStart<S, N, D>, AnalysisError>>),
    Found(Box<FoundSeed<S, N, D>>),
}

/// A followed branch with its start, the cover count where it ran onto a multiply covered
/// orbit, and its wall time (s).
pub(crate) struct Followed<S, const N: usize, const D: usize> {
    pub(super) start: BranchStart<S, N, D>,
    pub(super) branch: Branch<OrbitInfo, PeriodicTest>,
    pub(super) covered: Option<usize>,
    pub(super) wall: f64,
}

/// A seed search: the periodic attractor found (if any) and the branch start made from it.
pub(crate) struct FoundSeed<S, const N: usize, const D: usize> {
    pub(super) found: Result<Option<FoundOrbit>, AnalysisError>,
    pub(super) start: Option<Result<BranchStart<S, N, D>, AnalysisError>>,
}

/// The diagram's check of every converged point of a branch (a [`Verdict`] for
/// [`Continuation::follow_with`]), with the state it keeps along the branch.
struct BranchCheck<const N: usize> {
    sym_mat: Option<Matrix<N>>,
    symmetric: bool,
    collapse: f64,
    on_symmetric: usize,
    halved: usize,
    covered: Option<usize>,
    last_defect: Option<f64>,
}

impl<const N: usize> BranchCheck<N> {
    fn defect(&self, info: &OrbitInfo) -> Option<f64> {
        let s = self.sym_mat?;
        Some(info.profile.symmetry_defect(&s, &info.x0)).filter(|d| d.is_finite())
    }

    fn verdict(
        &mut self,
        pt: &Point<OrbitInfo>,
        found: &[Special<OrbitInfo, PeriodicTest>],
    ) -> Verdict {
        let size = pt
            .info
            .profile
            .max
            .iter()
            .chain(&pt.info.profile.min)
            .fold(0.0f64, |m, v| m.max(v.abs()));
        if size < self.collapse {
            return Verdict::Stop(CheckReason::Collapsed { size, p: pt.p });
        }
        // An orbit that closes after a half or a third of its period is a shorter one
        // covered several times (a doubled branch that has run back onto its parent, or a
        // long symmetric orbit that has become the primary one traversed three times).
        let (d, k) = pt.info.profile.cover_defect(&pt.info.x0);
        if d.is_finite() && d < 1e-3 {
            self.halved += 1;
            self.covered = Some(k);
            if self.halved >= 2 {
                return Verdict::Stop(CheckReason::Covered { covers: k, p: pt.p });
            }
        } else {
            self.halved = 0;
        }
        if self.symmetric || self.sym_mat.is_none() {
            return Verdict::Accept;
        }
        self.general_verdict(pt, found)
    }

    /// The stops of a general branch that reaches symmetric orbits.
    fn general_verdict(
        &mut self,
        pt: &Point<OrbitInfo>,
        found: &[Special<OrbitInfo, PeriodicTest>],
    ) -> Verdict {
        // Where a general branch reaches a symmetric orbit (a pitchfork, located as a
        // multiplier through +1 there), it ends: beyond it the continuation would retrace
        // the symmetric branch or the mirror image.
        for sp in found {
            if matches!(
                sp.test,
                TestKind::Problem(PeriodicTest::PlusOne) | TestKind::Turning
            ) && sp.converged
                && let Some(d) = self.defect(&sp.point.info)
                && d < SYMMETRIC_DEFECT
            {
                return Verdict::Stop(CheckReason::Pitchfork { p: sp.point.p });
            }
        }
        let d = self.defect(&pt.info);
        // A sudden drop of the asymmetry is a jump onto the symmetric branch: refine.
        if let (Some(d), Some(prev)) = (d, self.last_defect)
            && d < 0.1 * prev
            && d < SYMMETRIC_DEFECT
        {
            return Verdict::Reject(CheckReason::JumpedOntoSymmetric { from: prev, to: d });
        }
        match d {
            Some(d) if d < 0.1 * SYMMETRIC_DEFECT => self.on_symmetric += 1,
            _ => self.on_symmetric = 0,
        }
        self.last_defect = d;
        if self.on_symmetric >= 2 {
            return Verdict::Stop(CheckReason::OnSymmetric { p: pt.p });
        }
        Verdict::Accept
    }
}

/// Follows one branch (the work of a task): the continuation with the stops of a diagram
/// (collapse onto the equilibrium, a multiply covered orbit, a general branch reaching
/// symmetric orbits).
pub(super) fn follow<S, const N: usize, const D: usize>(
    mut start: BranchStart<S, N, D>,
    sym_mat: Option<Matrix<N>>,
    collapse: f64,
) -> Out<S, N, D>
where
    S: System<N> + Parametric + Clone,
{
    let t0 = std::time::Instant::now();
    let first = start.first.clone();
    let mut state = BranchCheck {
        sym_mat,
        symmetric: start.engine.problem.is_symmetric(),
        collapse,
        on_symmetric: 0,
        halved: 0,
        covered: None,
        last_defect: None,
    };
    let mut check = |pt: &Point<OrbitInfo>, found: &[Special<OrbitInfo, PeriodicTest>]| {
        state.verdict(pt, found)
    };
    let mut branch = start.engine.follow_with(first, &mut check);
    continue_stalled(&mut start.engine, &mut branch, &mut check);
    Out::Followed(Box::new(Followed {
        start,
        branch,
        covered: state.covered,
        wall: t0.elapsed().as_secs_f64(),
    }))
}

/// At a fold that coincides with a grazing (a nonsmooth turning point) the step may shrink
/// to the floor; once, the branch is continued from its last point with a floor 100 times
/// lower (steps that small are what it takes to turn there). A continued branch checks its
/// closure against the point it was continued from, so a false closed loop is continued too
/// (at most three times).
fn continue_stalled<S, F, const N: usize, const D: usize>(
    engine: &mut Continuation<PeriodicProblem<S, N, D>>,
    branch: &mut Branch<OrbitInfo, PeriodicTest>,
    check: &mut F,
) where
    S: System<N> + Parametric + Clone,
    F: FnMut(&Point<OrbitInfo>, &[Special<OrbitInfo, PeriodicTest>]) -> Verdict,
{
    let mut retried = false;
    let mut restarts = 0;
    loop {
        let floor = matches!(branch.stop, Stop::StepFloor { .. }) && !retried;
        // A continued branch checks its closure against the point it was continued from;
        // it is closed only when it is back at its very first orbit.
        let false_loop = retried
            && matches!(branch.stop, Stop::Closed)
            && restarts < 3
            && !back_at_start(branch);
        if !(floor || false_loop) {
            break;
        }
        let Some(last) = branch.points.last().cloned() else {
            break;
        };
        let saved = engine.settings;
        if floor {
            retried = true;
            engine.settings.ds_min = saved.ds_min / 100.0;
            engine.settings.ds = saved.ds_min;
        } else {
            restarts += 1;
        }
        let more = engine.follow_with(last, &mut *check);
        engine.settings = saved;
        let offset = branch.points.len() - 1;
        branch.failures += more.failures;
        if more.points.len() > 1 {
            branch.points.extend(more.points.into_iter().skip(1));
            branch
                .special
                .extend(more.special.into_iter().map(|mut sp| {
                    sp.after += offset;
                    sp
                }));
            branch.stop = more.stop;
        } else if !floor {
            break;
        }
    }
}

/// Whether the last orbit of a branch is its first one again (parameter within 0.05, period
/// and extremes of the amplitude component within 1e-3 relative).
fn back_at_start(branch: &Branch<OrbitInfo, PeriodicTest>) -> bool {
    let (Some(a), Some(b)) = (branch.points.first(), branch.points.last()) else {
        return false;
    };
    let rel = |x: f64, y: f64| (x - y).abs() <= 1e-3 * x.abs().max(y.abs());
    let ext = |p: &Point<OrbitInfo>| {
        (
            p.info.profile.max.first().copied().unwrap_or(f64::NAN),
            p.info.profile.min.first().copied().unwrap_or(f64::NAN),
        )
    };
    let (ea, eb) = (ext(a), ext(b));
    (a.p - b.p).abs() < 0.05
        && rel(a.info.period, b.info.period)
        && rel(ea.0, eb.0)
        && rel(ea.1, eb.1)
}

/// Branch switching at `sp` (the work of a task): smaller perturbations until the first
/// orbit converges; the first steps are short against the perturbation, so that the
/// corrector cannot fall back onto the parent branch.
pub(super) fn switch<S, const N: usize, const D: usize>(
    mut parent: PeriodicProblem<S, N, D>,
    sp: &SpecialPoint,
    config: &DiagramConfig,
) -> Out<S, N, D>
where
    S: System<N> + Parametric + Clone,
{
    let mut attempt = |f: f64| {
        let eps = config.switch_eps * f;
        let mut settings = config.continuation;
        settings.ds = (0.25 * eps).clamp(settings.ds_min, settings.ds);
        switch_branch(&mut parent, sp, eps, settings)
    };
    let mut result = attempt(1.0);
    for f in [3.0, 1.0 / 3.0, 1.0 / 9.0] {
        if result.is_ok() {
            break;
        }
        result = attempt(f);
    }
    Out::Switched(Box::new(result))
}

/// The start of the same branch in the opposite direction.
pub(super) fn reversed<S, const N: usize, const D: usize>(
    start: &BranchStart<S, N, D>,
) -> BranchStart<S, N, D>
where
    S: System<N> + Parametric + Clone,
{
    let mut back = start.first.clone();
    back.tangent.iter_mut().for_each(|v| *v = -*v);
    BranchStart {
        engine: Continuation::new(start.engine.problem.clone(), start.engine.settings),
        first: back,
    }
}
