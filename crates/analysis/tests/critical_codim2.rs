//! Codimension-two points and codimension-one curves in two parameters (issue 19): the
//! criticality changes of the Hopf point along the Hopf curve in k2, located by bisection on
//! the amplitude coefficient sigma (`V(a) = V_L + sgn(dRe/dV) sigma a + ...`), and the curves
//! of the symmetry-breaking and grazing points of the wheelset's branch, continued in k2 and
//! checked against the branch followed at a point of each curve.

use hunting_analysis::bifurcation::{Kind, SpecialPoint};
use hunting_analysis::continuation::Settings;
use hunting_analysis::critical::codim2::{hopf_coefficient, locate_criticality_change};
use hunting_analysis::critical::fold_curve::{Condition, FoldCurve, FoldStart, condition_curve};
use hunting_analysis::critical::{CriticalConfig, CriticalError, critical_speeds};
use hunting_models::{Parametric, Params, Wheelset};

const S: [[f64; 4]; 4] = [
    [-1.0, 0.0, 0.0, 0.0],
    [0.0, -1.0, 0.0, 0.0],
    [0.0, 0.0, -1.0, 0.0],
    [0.0, 0.0, 0.0, -1.0],
];

fn wheelset() -> Wheelset {
    Wheelset::new(Params::default()).unwrap()
}

fn quick() -> CriticalConfig {
    CriticalConfig {
        convergence: false,
        ..CriticalConfig::default()
    }
}

fn sigma(k2: f64) -> f64 {
    hopf_coefficient::<_, 4, 20>(&wheelset(), Some(S), &quick(), "k2", k2, 1e-4)
        .unwrap()
        .sigma
}

/// The samples of docs/critical.md put a subcritical Hopf point at k2 = 4e4 and 5e4 N/m and a
/// supercritical one at 3e4 and 6e4: both changes are zeros of sigma, located to a few N/m;
/// sigma has the right sign 50 N/m on either side. Between 6e4 and 1e5 (where V_NL separates
/// from V_L at k2 = 8.78e4) sigma keeps its sign: that point is not a criticality change.
#[test]
fn criticality_changes_in_k2_are_located() {
    let m = wheelset();
    let c = quick();
    let lo = locate_criticality_change::<_, 4, 20>(&m, Some(S), &c, "k2", (3e4, 4e4), 1.0).unwrap();
    assert!(lo.supercritical_below, "{lo:?}");
    assert!(lo.error < 10.0, "{lo:?}");
    assert!(lo.parameter > 3e4 && lo.parameter < 4e4, "{lo:?}");
    assert!(sigma(lo.parameter - 50.0) > 0.0 && sigma(lo.parameter + 50.0) < 0.0);
    let hi = locate_criticality_change::<_, 4, 20>(&m, Some(S), &c, "k2", (5e4, 6e4), 1.0).unwrap();
    assert!(!hi.supercritical_below, "{hi:?}");
    assert!(hi.error < 10.0, "{hi:?}");
    assert!(hi.parameter > 5e4 && hi.parameter < 6e4, "{hi:?}");
    assert!(sigma(hi.parameter - 50.0) < 0.0 && sigma(hi.parameter + 50.0) > 0.0);
    let none = locate_criticality_change::<_, 4, 20>(&m, Some(S), &c, "k2", (6e4, 1e5), 10.0);
    assert!(
        matches!(none, Err(CriticalError::InvalidInput(_))),
        "{none:?}"
    );
}

/// The first smooth special point of `kind` on the branch of the table-1 wheelset.
fn start_of(kind: Kind) -> SpecialPoint {
    let r = critical_speeds::<_, 4, 20>(&wheelset(), Some(S), &quick()).unwrap();
    r.special
        .into_iter()
        .find(|s| s.kind == kind && s.is_smooth_crossing() && s.converged)
        .unwrap_or_else(|| panic!("no smooth {kind:?} on the branch"))
}

fn curve(kind: Kind, condition: Condition) -> FoldCurve {
    let s = start_of(kind);
    let start = FoldStart {
        parameter: "k2".into(),
        p0: 0.0,
        speed: s.value,
        x0: s.x0[..].try_into().unwrap(),
        period: s.period,
    };
    let settings = Settings {
        p_weight: 1e4,
        ds: 0.01,
        ds_max: 0.05,
        ds_min: 1e-6,
        dp_max: 500.0,
        max_points: 8,
        residual_tol: 1e-9,
        step_tol: 1e-8,
        ..Settings::default()
    };
    let task = (Default::default(), 0, (0.0, 1e4), settings);
    condition_curve::<_, 4, 20>(&wheelset(), "V", &start, condition, Some(S), task).unwrap()
}

/// The branch followed at the curve's last point has a special point of `kind` at the
/// curve's speed.
fn on_branch(c: &FoldCurve, kind: Kind) {
    assert!(c.points.len() >= 4, "{c:?}");
    let last = c.points.last().unwrap();
    assert!(last.parameter > 200.0, "{last:?} ({:?})", c.stops);
    let mut m = wheelset();
    m.set("k2", last.parameter).unwrap();
    let r = critical_speeds::<_, 4, 20>(&m, Some(S), &quick()).unwrap();
    let near = r
        .special
        .iter()
        .filter(|s| s.kind == kind)
        .map(|s| (s.value - last.speed).abs())
        .fold(f64::INFINITY, f64::min);
    assert!(
        near < 1e-6,
        "{kind:?} at {} on the curve, {near:e} off: {:?}",
        last.speed,
        r.special
    );
}

#[test]
fn symmetry_breaking_curve_in_k2_lies_on_the_branches() {
    let c = curve(Kind::SymmetryBreaking, Condition::SymmetryBreaking);
    assert!(c.points.iter().all(|q| q.fold_test.abs() < 1e-7), "{c:?}");
    on_branch(&c, Kind::SymmetryBreaking);
}

#[test]
fn grazing_curve_in_k2_lies_on_the_branches() {
    let delta = wheelset().get("delta").unwrap();
    let c = curve(Kind::Grazing, Condition::Grazing { level: delta });
    assert!(
        c.points.iter().all(|q| (q.amplitude - delta).abs() < 1e-9),
        "{c:?}"
    );
    on_branch(&c, Kind::Grazing);
}
