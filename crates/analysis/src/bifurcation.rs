//! Bifurcations of periodic orbits: the start of the periodic branch at a Hopf point, the
//! classification of the test-function zeros located on a branch, and branch switching.
//!
//! ## Hopf point
//! At a Hopf point `p_H` of an equilibrium `x_e` with critical eigenvalues `+-i omega` and
//! eigenvector `a + i b`, the bifurcating orbit starts as `x_e + eps (a cos wt - b sin wt)`
//! with period `2 pi / omega`. The first orbit is computed at a small fixed amplitude `eps`
//! of the amplitude component (the constraint `x_amp(0) = eps` replaces `p = const`, so `p`
//! is an unknown), and the branch is followed from there in the direction of growing
//! amplitude. The vector field of the wheelset is only `C^1` at `x = 0` (the `|w| w` term of
//! the creep law), so no normal-form coefficient exists; the Hopf point is classified from
//! the computed branch: supercritical when the orbits exist on the side where the equilibrium
//! is unstable (`(p - p_H) * dRe(lambda)/dp > 0`) and are stable there, subcritical when they
//! exist on the stable side.
//!
//! ## Classification of the located zeros
//! (test functions of [`crate::periodic`]; `gamma` are the multipliers of the map solved
//! for, the half-period map `S phi_{T/2}` of a symmetric orbit):
//! - `gamma -> +1` with a turning point of the branch: **fold** (saddle-node of orbits); without
//!   one: a **branch point**, classified as the **symmetry-breaking pitchfork** seen from the
//!   asymmetric side when the orbit at the zero is symmetric (`|S x(T/2) - x(0)|` small);
//! - `gamma -> -1`: **symmetry breaking** on a symmetric branch, **period doubling** on a
//!   general one;
//! - a complex pair through the unit circle: **Neimark-Sacker** (for a symmetric orbit, a pair
//!   at `+-i` for `G` is a double `-1` of the full orbit, reported as such in the detail);
//!   a real reciprocal pair (neutral saddle) is dropped;
//! - a zero of a surface's nearest extremum, where the number of crossings of the surface per
//!   period changes: **grazing** (the contact sequence changes; no multiplier crosses).
//!
//! ## Branch switching
//! At a symmetry-breaking pitchfork (`gamma = -1` for `G`, eigenvector `v`) the asymmetric
//! orbits start at `x* +- eps v` (the two are images of each other under `S`); at a period
//! doubling (`gamma = -1` for the full map) the doubled orbit starts at `x* + eps v` with
//! period `2T`. Both are corrected on the hyperplane `v . (x_1 - x* - eps v) = 0` with the
//! parameter free (the perpendicular branch-switching of Keller 1977) and followed in the
//! direction of growing `v . x_1`.

use hunting_models::Parametric;
use hunting_ode::System;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::AnalysisError;
use crate::continuation::{Branch, Continuation, Point, Settings, Special, TestKind};
use crate::equilibrium::HopfPoint;
use crate::error::{InvalidInput, NewtonFailure};
use crate::floquet::Multiplier;
use crate::periodic::{
    Integration, OrbitInfo, PeriodicProblem, PeriodicTest, flow, hopf_orbit, options_for,
};

/// The kind of a special point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// Hopf bifurcation of the equilibrium.
    Hopf,
    /// Fold (saddle-node) of periodic orbits: a multiplier through +1 at a turning point.
    Fold,
    /// A multiplier through +1 without a turning point (transcritical or pitchfork).
    BranchPoint,
    /// Symmetry-breaking pitchfork of a symmetric orbit.
    SymmetryBreaking,
    /// Period doubling (flip): a multiplier through -1.
    PeriodDoubling,
    /// Neimark-Sacker (torus): a complex pair through the unit circle.
    NeimarkSacker,
    /// Grazing: the orbit touches a switching surface (the flange contact sequence changes).
    Grazing,
}

impl Kind {
    /// A short label for plots.
    pub fn label(self) -> &'static str {
        match self {
            Kind::Hopf => "H",
            Kind::Fold => "LP",
            Kind::BranchPoint => "BP",
            Kind::SymmetryBreaking => "SB",
            Kind::PeriodDoubling => "PD",
            Kind::NeimarkSacker => "NS",
            Kind::Grazing => "G",
        }
    }

    /// The kebab-case name used in the JSON output.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Hopf => "hopf",
            Kind::Fold => "fold",
            Kind::BranchPoint => "branch-point",
            Kind::SymmetryBreaking => "symmetry-breaking",
            Kind::PeriodDoubling => "period-doubling",
            Kind::NeimarkSacker => "neimark-sacker",
            Kind::Grazing => "grazing",
        }
    }
}

/// A classified special point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecialPoint {
    /// The kind.
    pub kind: Kind,
    /// The parameter value (speed, m/s, for the wheelset; serialised as `speed`).
    #[serde(rename = "speed")]
    pub value: f64,
    /// Width of the final location bracket in the parameter (its error bound).
    pub bracket: f64,
    /// Whether the location converged to the requested tolerance.
    pub converged: bool,
    /// Period of the orbit (s).
    pub period: f64,
    /// Maximum of the amplitude component on the orbit.
    pub max: f64,
    /// Minimum of the amplitude component on the orbit.
    pub min: f64,
    /// The multiplier (of the full orbit) that crossed, where one did.
    pub multiplier: Option<Multiplier>,
    /// The multiplier of the map solved for (the half-period map for symmetric orbits).
    pub map_multiplier: Option<Multiplier>,
    /// Branch index (filled by the caller).
    pub branch: usize,
    /// For a Hopf point: whether it is supercritical.
    pub supercritical: Option<bool>,
    /// Words: the multipliers, the contact sequences, the test.
    pub detail: String,
    /// The state on the section.
    pub x0: Vec<f64>,
    /// The unknowns of the located point (for branch switching).
    #[serde(skip)]
    pub u: Vec<f64>,
    /// Where the test function changed sign across a jump of the multipliers instead of a
    /// smooth crossing (see [`MultiplierJump`]); `None` for a smooth crossing.
    #[serde(skip)]
    pub jump: Option<MultiplierJump>,
}

impl SpecialPoint {
    /// Whether the point is a smooth crossing of its test function (no jump of the
    /// multipliers inside the location bracket).
    pub fn is_smooth_crossing(&self) -> bool {
        self.jump.is_none()
    }
}

/// A test function that changed sign without passing through zero: the location did not
/// converge and no multiplier lies near the crossing value at the located point, because the
/// multipliers jump inside the bracket (the Jacobian of the flow of a nonsmooth field is
/// discontinuous where a contact appears or disappears).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultiplierJump {
    /// The value a multiplier should cross (+1 or -1).
    pub target: f64,
    /// The multiplier nearest it at the located point.
    pub nearest: Multiplier,
}

/// Below this relative symmetry defect `|S x(T/2) - x(0)| / |x|` an orbit of a general branch
/// counts as symmetric (the defect of an asymmetric orbit grows like the square root of the
/// distance from its pitchfork).
pub const SYMMETRIC_DEFECT: f64 = 2e-3;

fn nearest(gamma: &[Multiplier], re: f64, im: f64) -> Option<Multiplier> {
    gamma
        .iter()
        .copied()
        .min_by(|a, b| a.dist(re, im).total_cmp(&b.dist(re, im)))
}

/// How far an orbit is from symmetric: `|S x(T/2) - x(0)|` relative to the orbit's size.
pub fn symmetry_defect<S, const N: usize>(
    sys: &S,
    symmetry: &[[f64; N]; N],
    x0: &[f64; N],
    period: f64,
    integ: &Integration,
    size: f64,
) -> Result<f64, AnalysisError>
where
    S: System<N>,
{
    let y = flow(
        sys,
        x0,
        0.5 * period,
        options_for(integ, size),
        integ.method,
    )?;
    let mut d = 0.0f64;
    for i in 0..N {
        let mut sy = 0.0;
        for j in 0..N {
            sy += symmetry[i][j] * y[j];
        }
        d = d.max((sy - x0[i]).abs());
    }
    Ok(d / size.max(f64::MIN_POSITIVE))
}

/// The real part of the multiplier of largest modulus.
fn dominant(m: &[Multiplier]) -> f64 {
    m.iter()
        .copied()
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .map_or(f64::NAN, |m| m.re)
}

/// A classified zero before it becomes a [`SpecialPoint`]: its kind, the multiplier (of the
/// map solved for) that crossed, and the words.
struct Classified {
    kind: Kind,
    crossed: Option<Multiplier>,
    detail: String,
}

impl Classified {
    fn new(kind: Kind, crossed: Option<Multiplier>, detail: impl Into<String>) -> Self {
        Self {
            kind,
            crossed,
            detail: detail.into(),
        }
    }
}

/// Classifies the located zeros of a branch. `symmetric` says whether the branch was
/// computed in the symmetric formulation; `sym_defect(orbit, p)` measures the symmetry of a
/// general orbit (`None` when the model has no symmetry).
pub fn classify(
    branch: &Branch<OrbitInfo, PeriodicTest>,
    symmetric: bool,
    mut sym_defect: impl FnMut(&OrbitInfo, f64) -> Option<f64>,
) -> Vec<SpecialPoint> {
    let mut out = Vec::new();
    for sp in &branch.special {
        let here = |t: TestKind<PeriodicTest>| {
            branch
                .special
                .iter()
                .any(|o| o.after == sp.after && o.test == t)
        };
        let info = &sp.point.info;
        let gamma = &info.map_multipliers;
        let defect = |f: &mut dyn FnMut(&OrbitInfo, f64) -> Option<f64>| {
            if symmetric { None } else { f(info, sp.point.p) }
        };
        let c = match sp.test {
            TestKind::Turning => {
                if here(TestKind::Problem(PeriodicTest::PlusOne)) {
                    continue;
                }
                turning(gamma, defect(&mut sym_defect))
            }
            TestKind::Problem(PeriodicTest::PlusOne) => {
                plus_one(gamma, defect(&mut sym_defect), here(TestKind::Turning))
            }
            TestKind::Problem(PeriodicTest::MinusOne) => minus_one(gamma, symmetric),
            TestKind::Problem(PeriodicTest::NeimarkSacker) => {
                let Some(c) = neimark_sacker(gamma, symmetric) else {
                    continue;
                };
                c
            }
            TestKind::Problem(PeriodicTest::Grazing { surface }) => {
                let Some(mut c) = grazing(branch, sp, surface) else {
                    continue;
                };
                // A symmetric orbit grazes mirror surfaces (x1 = +-delta) at one point: one
                // event, kept at the lowest surface and naming the others.
                let twins = grazing_twins(branch, sp, surface);
                if twins.iter().any(|&t| t < surface) {
                    continue;
                }
                for t in twins {
                    c.detail
                        .push_str(&format!("; surface {t} grazes at the same point"));
                }
                c
            }
        };
        out.push(special_point(branch, sp, c, symmetric));
    }
    out
}

/// A turning point: a fold, or (on a general branch at a symmetric orbit) the pitchfork seen
/// from the asymmetric branch.
fn turning(gamma: &[Multiplier], defect: Option<f64>) -> Classified {
    let crossed = nearest(gamma, 1.0, 0.0);
    if let Some(d) = defect.filter(|d| *d < SYMMETRIC_DEFECT) {
        Classified::new(
            Kind::SymmetryBreaking,
            crossed,
            format!(
                "turning point where the orbit is symmetric (defect {d:.1e}): the pitchfork seen from the asymmetric branch"
            ),
        )
    } else {
        Classified::new(Kind::Fold, crossed, "turning point of the branch")
    }
}

/// A multiplier through +1: the pitchfork seen from the asymmetric branch, a fold (at a
/// turning point) or a branch point.
fn plus_one(gamma: &[Multiplier], defect: Option<f64>, turning_here: bool) -> Classified {
    let crossed = nearest(gamma, 1.0, 0.0);
    let genuine = crossed.is_some_and(|m| m.dist(1.0, 0.0) < 0.05);
    if let Some(d) = defect.filter(|d| *d < SYMMETRIC_DEFECT && genuine) {
        Classified::new(
            Kind::SymmetryBreaking,
            crossed,
            format!(
                "multiplier through +1 where the orbit is symmetric (defect {d:.1e}): the pitchfork seen from the asymmetric branch"
            ),
        )
    } else if turning_here {
        Classified::new(
            Kind::Fold,
            crossed,
            "multiplier through +1 at a turning point",
        )
    } else {
        let mut detail = String::from("multiplier through +1 without a turning point");
        if let Some(d) = defect {
            detail.push_str(&format!("; symmetry defect {d:.2e}"));
        }
        Classified::new(Kind::BranchPoint, crossed, detail)
    }
}

/// A multiplier through -1: symmetry breaking of a symmetric orbit (a half-period map
/// multiplier), period doubling of a general one.
fn minus_one(gamma: &[Multiplier], symmetric: bool) -> Classified {
    let crossed = nearest(gamma, -1.0, 0.0);
    if symmetric {
        Classified::new(
            Kind::SymmetryBreaking,
            crossed,
            "half-period map multiplier through -1 (full multiplier through +1, antisymmetric)",
        )
    } else {
        Classified::new(Kind::PeriodDoubling, crossed, "multiplier through -1")
    }
}

/// A complex pair through the unit circle (the pair with the product nearest 1); `None` for
/// a real reciprocal pair (a neutral saddle, no bifurcation).
fn neimark_sacker(gamma: &[Multiplier], symmetric: bool) -> Option<Classified> {
    let mut best: Option<(usize, usize, f64)> = None;
    for i in 0..gamma.len() {
        for j in i + 1..gamma.len() {
            let (a, b) = (gamma[i], gamma[j]);
            let pr = Multiplier {
                re: a.re * b.re - a.im * b.im,
                im: a.re * b.im + a.im * b.re,
            };
            let d = pr.dist(1.0, 0.0);
            if best.is_none_or(|(_, _, e)| d < e) {
                best = Some((i, j, d));
            }
        }
    }
    let (i, _, _) = best?;
    let g = gamma[i];
    if g.im.abs() < 1e-6 * g.abs().max(1.0) {
        return None;
    }
    let f = if symmetric { g.square() } else { g };
    let mut detail = format!(
        "complex pair through the unit circle at angle {:.4} rad (full orbit: {:.4} rad)",
        g.im.atan2(g.re).abs(),
        f.im.atan2(f.re).abs()
    );
    if symmetric && (f.im.atan2(f.re).abs() - std::f64::consts::PI).abs() < 0.05 {
        detail.push_str("; a double -1 of the full orbit");
    }
    Some(Classified::new(Kind::NeimarkSacker, Some(g), detail))
}

/// The other surfaces that a grazing of surface `s` at `sp` grazes at the same point (the
/// same step and speed within the brackets), where that is a grazing too.
fn grazing_twins(branch: &Branch<OrbitInfo, PeriodicTest>, sp: &Located, s: usize) -> Vec<usize> {
    branch
        .special
        .iter()
        .filter_map(|o| match o.test {
            TestKind::Problem(PeriodicTest::Grazing { surface: t })
                if t != s
                    && o.after == sp.after
                    && (o.point.p - sp.point.p).abs() <= sp.p_bracket.max(o.p_bracket)
                    && grazing(branch, o, t).is_some() =>
            {
                Some(t)
            }
            _ => None,
        })
        .collect()
}

/// A grazing of the surface `s`: the crossings per period change across the zero and the
/// extremum of the surface is at zero there; `None` when only the nearest extremum switched.
fn grazing(branch: &Branch<OrbitInfo, PeriodicTest>, sp: &Located, s: usize) -> Option<Classified> {
    let info = &sp.point.info;
    let after = &branch.points[sp.after];
    let before = &branch.points[sp.after - 1];
    let cb = before.info.profile.crossings.get(s).copied();
    let ca = after.info.profile.crossings.get(s).copied();
    if cb == ca {
        return None; // the nearest extremum switched: no contact change
    }
    let v = info
        .profile
        .nearest_extremum
        .get(s)
        .copied()
        .unwrap_or(f64::NAN);
    let size = info
        .profile
        .max
        .iter()
        .chain(&info.profile.min)
        .fold(0.0f64, |m, x| m.max(x.abs()));
    if !(v.abs() <= 1e-6 * size.max(f64::MIN_POSITIVE)) && sp.p_bracket > 0.0 {
        return None;
    }
    Some(Classified::new(
        Kind::Grazing,
        None,
        format!(
            "surface {s}: {} -> {} crossings per period (contacts '{}' -> '{}')",
            cb.unwrap_or(0),
            ca.unwrap_or(0),
            before.info.profile.contacts,
            after.info.profile.contacts
        ),
    ))
}

/// Where the location did not converge: a test function that changes sign without passing
/// through zero means the multipliers jumped (the Jacobian of the flow of a nonsmooth field
/// is discontinuous where a contact appears or disappears), which is not a smooth crossing
/// of +-1. Appends the words and returns the jump, if any.
fn unconverged_note(
    branch: &Branch<OrbitInfo, PeriodicTest>,
    sp: &Located,
    crossed: Option<Multiplier>,
    detail: &mut String,
) -> Option<MultiplierJump> {
    detail.push_str("; location did not converge to the tolerance");
    let target = match sp.test {
        TestKind::Problem(PeriodicTest::MinusOne) => Some(-1.0),
        TestKind::Problem(PeriodicTest::PlusOne) | TestKind::Turning => Some(1.0),
        _ => None,
    };
    let (Some(t), Some(m)) = (target, crossed) else {
        return None;
    };
    if !(m.dist(t, 0.0) > 0.05 && sp.after >= 1) {
        return None;
    }
    let before = &branch.points[sp.after - 1];
    let after = &branch.points[sp.after];
    detail.push_str(&format!(
        "; no multiplier near {t:+} at the located point (nearest {:.3}): the multipliers jump inside the bracket, not a smooth crossing (contacts per period {:?} -> {:?}, dominant multiplier {:.3} -> {:.3} between the branch points at {:.6} and {:.6})",
        m.re,
        before.info.profile.crossings,
        after.info.profile.crossings,
        dominant(&before.info.multipliers),
        dominant(&after.info.multipliers),
        before.p,
        after.p
    ));
    Some(MultiplierJump {
        target: t,
        nearest: m,
    })
}

/// The record of a classified zero.
fn special_point(
    branch: &Branch<OrbitInfo, PeriodicTest>,
    sp: &Located,
    c: Classified,
    symmetric: bool,
) -> SpecialPoint {
    let info = &sp.point.info;
    let Classified {
        kind,
        crossed,
        mut detail,
    } = c;
    let jump = if sp.converged {
        None
    } else {
        unconverged_note(branch, sp, crossed, &mut detail)
    };
    detail.push_str(&format!(
        "; multipliers {}",
        info.multipliers
            .iter()
            .map(|m| if m.im == 0.0 {
                format!("{:.6}", m.re)
            } else {
                format!("{:.6}{:+.6}i", m.re, m.im)
            })
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let full = |g: Multiplier| if symmetric { g.square() } else { g };
    SpecialPoint {
        kind,
        value: sp.point.p,
        bracket: sp.p_bracket,
        converged: sp.converged,
        period: info.period,
        max: info.profile.max.first().copied().unwrap_or(f64::NAN),
        min: info.profile.min.first().copied().unwrap_or(f64::NAN),
        multiplier: crossed.map(full),
        map_multiplier: crossed,
        branch: 0,
        supercritical: None,
        detail,
        x0: info.x0.clone(),
        u: sp.point.u.clone(),
        jump,
    }
}

/// A periodic problem with its first point, ready to follow.
pub struct BranchStart<S, const N: usize, const D: usize> {
    /// The continuation engine (problem and settings).
    pub engine: Continuation<PeriodicProblem<S, N, D>>,
    /// The first converged point.
    pub first: Point<OrbitInfo>,
}

/// Starts the periodic branch at the Hopf point `hopf` of the equilibrium `x_e`: the first
/// orbit has amplitude `amplitude` in component `amp` (see the module docs); its section
/// point is where component `amp` passes its mean value. `symmetry` is
/// used (symmetric formulation) when given and the linear orbit satisfies
/// `x(t + T/2) = S x(t)`. Returns the start and whether the Hopf point is supercritical.
#[allow(clippy::too_many_arguments)]
pub fn hopf_start<S, const N: usize, const D: usize>(
    sys: &S,
    x_e: &[f64; N],
    hopf: &HopfPoint,
    amplitude: f64,
    amp: usize,
    segments: usize,
    symmetry: Option<[[f64; N]; N]>,
    integration: Integration,
    settings: Settings,
) -> Result<(BranchStart<S, N, D>, bool), AnalysisError>
where
    S: System<N> + Parametric + Clone,
{
    if !(amplitude > 0.0 && amplitude.is_finite()) || amp >= N {
        return Err(InvalidInput::HopfAmplitude {
            amplitude,
            component: amp,
            dim: N,
        }
        .into());
    }
    let mut model = sys.clone();
    model.set(&hopf.parameter, hopf.value)?;
    let mut jac = [[0.0; N]; N];
    model.jacobian(0.0, x_e, &mut jac);
    let (a, b) = hopf_orbit(&jac, hopf.omega, amp, amplitude);
    // Start a quarter period after the maximum of the amplitude component, where it passes
    // its mean value: the section then lies away from switching surfaces at the extremes of
    // the orbit (a grazing contact happens at the maximum), `x(T/4) = -b`.
    let mut x0 = *x_e;
    for i in 0..N {
        x0[i] -= b[i];
    }
    // Symmetric formulation if S fixes x_e and maps a, b to -a, -b.
    let sym = symmetry.filter(|s| {
        let mut ok = true;
        for i in 0..N {
            let (mut sa, mut sb, mut se) = (0.0, 0.0, 0.0);
            for j in 0..N {
                sa += s[i][j] * a[j];
                sb += s[i][j] * b[j];
                se += s[i][j] * x_e[j];
            }
            ok &= (sa + a[i]).abs() <= 1e-9 * amplitude
                && (sb + b[i]).abs() <= 1e-9 * amplitude
                && (se - x_e[i]).abs() <= 1e-12 * (1.0 + x_e[i].abs());
        }
        ok
    });
    let mut prob = PeriodicProblem::<S, N, D>::new(
        model,
        &hopf.parameter,
        &x0,
        hopf.period,
        segments,
        sym,
        integration,
    )?;
    prob.amp = amp;
    // Scales from the linear orbit: |a_k + i b_k|.
    let mut scale = [0.0; N];
    for i in 0..N {
        scale[i] = a[i].hypot(b[i]);
    }
    let prof =
        crate::periodic::Profile::from_sizes(scale.to_vec(), scale.iter().map(|v| -v).collect());
    prob.set_scales(&prof, hopf.period);
    prob.set_phase(&x0);
    let u0 = prob.initial_guess(&x0, hopf.period)?;
    let n = u0.len();
    // The amplitude condition (-b) . x_1 = |b|^2.
    let mut normal = vec![0.0; n + 1];
    for i in 0..N {
        normal[i] = -b[i];
    }
    let mut engine = Continuation::new(prob, settings);
    let first = engine
        .first_point(&u0, hopf.value, &normal, &normal)
        .map_err(|e| AnalysisError::HopfStart {
            amplitude,
            parameter: hopf.parameter.clone(),
            value: hopf.value,
            cause: Box::new(e),
        })?;
    let side = (first.p - hopf.value) * hopf.transversality;
    let supercritical = side > 0.0 && first.info.stable;
    Ok((BranchStart { engine, first }, supercritical))
}

/// The real eigenvector of a small matrix for its real eigenvalue nearest `lambda`: the right
/// singular vector of `A - lambda I` for the smallest singular value.
pub fn real_eigenvector(a: &DMatrix<f64>, lambda: f64) -> Vec<f64> {
    let n = a.nrows();
    let m = a - DMatrix::identity(n, n) * lambda;
    let svd = m.svd(false, true);
    let vt = svd.v_t.expect("requested");
    let (k, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))
        .expect("non-empty");
    (0..n).map(|i| vt[(k, i)]).collect()
}

/// Starts a new branch off the special point `sp` of a branch of `parent` by the perturbation
/// along the critical eigenvector: onto the asymmetric orbits at a symmetry-breaking pitchfork
/// of a symmetric branch (`gamma = -1` for `S phi_{T/2}`), or onto the period-doubled orbit at
/// a period doubling of a general branch. `eps` is the perturbation relative to the orbit's
/// size.
pub fn switch_branch<S, const N: usize, const D: usize>(
    parent: &mut PeriodicProblem<S, N, D>,
    sp: &SpecialPoint,
    eps: f64,
    settings: Settings,
) -> Result<BranchStart<S, N, D>, AnalysisError>
where
    S: System<N> + Parametric + Clone,
{
    let doubling = match (sp.kind, parent.is_symmetric()) {
        (Kind::SymmetryBreaking, true) => false,
        (Kind::PeriodDoubling, false) => true,
        (kind, symmetric) => {
            return Err(InvalidInput::NoSwitching { kind, symmetric }.into());
        }
    };
    let p = sp.value;
    let map = parent.map_matrix(&sp.u, p)?;
    let v = real_eigenvector(&map, -1.0);
    let (x, period) = PeriodicProblem::<S, N, D>::orbit_of(&sp.u);
    // Size of the orbit and the flow direction (to project v onto the section).
    let mut f = [0.0; N];
    parent.set_parameter(p)?;
    parent.system().rhs(0.0, &x, &mut f);
    let size = x
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let fn2: f64 = f.iter().map(|v| v * v).sum();
    let vf: f64 = v.iter().zip(&f).map(|(a, b)| a * b).sum();
    let mut w = [0.0; N];
    for i in 0..N {
        w[i] = v[i] - vf / fn2.max(f64::MIN_POSITIVE) * f[i];
    }
    let wn = w.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(wn > 0.0) {
        return Err(InvalidInput::ParallelEigenvector.into());
    }
    let mut x1 = x;
    for i in 0..N {
        w[i] /= wn;
        x1[i] += eps * size * w[i];
    }
    let new_period = if doubling { 2.0 * period } else { period };
    let mut prob = PeriodicProblem::<S, N, D>::new(
        parent.system().clone(),
        parent.parameter(),
        &x1,
        new_period,
        parent.segments(),
        None,
        parent.integration,
    )?;
    prob.amp = parent.amp;
    let prof = crate::periodic::profile(
        prob.system(),
        &x1,
        new_period,
        prob.amp,
        options_for(&prob.integration, size),
        prob.integration.method,
    )?;
    prob.set_scales(&prof, new_period);
    prob.set_phase(&x);
    let u0 = prob.initial_guess(&x1, new_period)?;
    let n = u0.len();
    let mut normal = vec![0.0; n + 1];
    normal[..N].copy_from_slice(&w);
    let mut engine = Continuation::new(prob, settings);
    let first =
        engine
            .first_point(&u0, p, &normal, &normal)
            .map_err(|e| AnalysisError::Switch {
                kind: sp.kind,
                parameter: parent.parameter().to_string(),
                p,
                cause: Box::new(e),
            })?;
    check_switched(parent, sp, &first, doubling, eps, size, new_period)?;
    Ok(BranchStart { engine, first })
}

/// Checks the first orbit after a switch at `sp` (perturbation `eps`): it must not be the
/// parent's kind again (symmetric after a pitchfork, of half the period after a period
/// doubling) and must lie near the switching point.
fn check_switched<S, const N: usize, const D: usize>(
    parent: &PeriodicProblem<S, N, D>,
    sp: &SpecialPoint,
    first: &Point<OrbitInfo>,
    doubling: bool,
    eps: f64,
    size: f64,
    new_period: f64,
) -> Result<(), AnalysisError>
where
    S: System<N> + Parametric + Clone,
{
    let p = sp.value;
    // The new orbit must not be the parent's kind again: symmetric (after a pitchfork) or of
    // half the period (after a period doubling).
    let (fx, fperiod) = PeriodicProblem::<S, N, D>::orbit_of(&first.u);
    let mut model = parent.system().clone();
    model.set(parent.parameter(), first.p)?;
    let back = match parent.symmetry_matrix() {
        Some(s) if !doubling => {
            symmetry_defect(&model, &s, &fx, fperiod, &parent.integration, size)?
        }
        _ => {
            let half = [[0.0; N]; N];
            let mut id = half;
            for (i, row) in id.iter_mut().enumerate() {
                row[i] = 1.0;
            }
            symmetry_defect(&model, &id, &fx, fperiod, &parent.integration, size)?
        }
    };
    if back < 0.2 * eps {
        return Err(NewtonFailure::FellBack {
            kind: sp.kind,
            parameter: parent.parameter().to_string(),
            p,
            eps,
            defect: back,
            at: first.p,
        }
        .into());
    }
    // The new orbit must lie near the switching point: a converged point far away is a
    // different orbit (e.g. the parent traversed twice).
    let dp = (first.p - p).abs();
    let dt = (first.info.period - new_period).abs();
    if dp > 0.01 * p.abs().max(1.0) || dt > 0.05 * new_period {
        return Err(NewtonFailure::Distant {
            kind: sp.kind,
            parameter: parent.parameter().to_string(),
            p,
            eps,
            at: first.p,
            period: first.info.period,
            expected: new_period,
        }
        .into());
    }
    Ok(())
}

/// Re-exported for the callers that classify: the located zero type.
pub type Located = Special<OrbitInfo, PeriodicTest>;

#[cfg(test)]
mod tests;
