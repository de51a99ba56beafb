//! The Hopf curve `V_L(p)` by continuation (issue 19, acceptance): its values at k2 = 1e3,
//! 1e4, 1e5 N/m and at G = 8.08e10 Pa agree with the Hopf point located at those parameter
//! sets by bisection (`hunting hopf --set ...`) to 1e-6 m/s, and the curve is one continuous
//! curve (bounded steps). Over k2 the curve rises to infinite speed near k2 = 1.70e5 N/m: the
//! continuation says so and keeps the part computed.

use hunting_analysis::critical::CriticalConfig;
use hunting_analysis::critical::hopf_curve::{CurveConfig, HopfCurve, hopf_curve};
use hunting_analysis::equilibrium::locate_hopf;
use hunting_models::{Parametric, Params, Wheelset};

fn bisection(name: &str, value: f64) -> f64 {
    let mut m = Wheelset::new(Params::default()).unwrap();
    m.set(name, value).unwrap();
    locate_hopf(&m, &[0.0; 4], "V", 1.0, 200.0, 1e-10)
        .unwrap()
        .value
}

fn continuous(c: &HopfCurve) {
    let width = c.range.1 - c.range.0;
    for w in c.points.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        assert!(
            (b.parameter - a.parameter).abs() <= 0.0051 * width,
            "{a:?} {b:?}"
        );
        assert!(
            (b.speed - a.speed).abs() <= 0.0051 * a.speed.max(1.0) * 1.5,
            "{a:?} {b:?}"
        );
        assert!(a.first_loss, "{a:?}");
    }
}

#[test]
fn hopf_curve_in_k2_agrees_with_the_bisection() {
    let m = Wheelset::new(Params::default()).unwrap();
    let at = vec![1e3, 1e4, 1e5];
    let c = CurveConfig {
        at: at.clone(),
        ..CurveConfig::new("k2", (0.0, 1e6))
    };
    let curve = hopf_curve::<_, 4>(&m, &CriticalConfig::default(), &c).unwrap();
    assert_eq!(curve.at.len(), 3);
    for (p, k2) in curve.at.iter().zip(&at) {
        assert_eq!(p.parameter, *k2);
        let v = bisection("k2", *k2);
        assert!(
            (p.speed - v).abs() < 1e-6,
            "k2 = {k2}: {} against {v}",
            p.speed
        );
    }
    continuous(&curve);
    // The curve starts at the table-1 Hopf point and leaves for infinite speed.
    assert!((curve.points[0].speed - 10.050420645).abs() < 1e-8);
    assert!(!curve.complete);
    assert!(curve.stop.contains("infinite speed"), "{}", curve.stop);
    let last = curve.points.last().unwrap();
    assert!(
        last.parameter > 1.69e5 && last.parameter < 1.71e5,
        "{last:?}"
    );
}

#[test]
fn hopf_curve_in_g_agrees_with_the_bisection() {
    let m = Wheelset::new(Params::default()).unwrap();
    let c = CurveConfig {
        at: vec![8.08e10],
        ..CurveConfig::new("G", (8.08e8, 1e11))
    };
    let curve = hopf_curve::<_, 4>(&m, &CriticalConfig::default(), &c).unwrap();
    assert!(curve.complete, "{}", curve.stop);
    continuous(&curve);
    let v = bisection("G", 8.08e10);
    assert!(
        (curve.at[0].speed - v).abs() < 1e-6,
        "{} against {v}",
        curve.at[0].speed
    );
}

#[test]
fn hopf_curve_bad_input() {
    let m = Wheelset::new(Params::default()).unwrap();
    let speed = CriticalConfig::default();
    // An unknown name, a range where the model is invalid, a value outside the range.
    assert!(hopf_curve::<_, 4>(&m, &speed, &CurveConfig::new("k9", (0.0, 1.0))).is_err());
    assert!(hopf_curve::<_, 4>(&m, &speed, &CurveConfig::new("m", (-10.0, 1000.0))).is_err());
    let c = CurveConfig {
        at: vec![2.0],
        ..CurveConfig::new("k2", (0.0, 1.0))
    };
    assert!(hopf_curve::<_, 4>(&m, &speed, &c).is_err());
    // A range in which the Hopf point leaves the search range at once: partial, labelled.
    let c = CurveConfig::new("k2", (1.7e5, 1e6));
    assert!(hopf_curve::<_, 4>(&m, &speed, &c).is_err());
}

/// The fold-of-cycles curve from the fold that sets `V_NL` at k2 = 1e5 N/m: every point of
/// it is a fold of the branch from the Hopf point at its own k2, so `critical_speeds` there
/// finds `V_NL` at the curve's speed.
#[test]
fn fold_curve_points_are_folds_of_the_branch() {
    use hunting_analysis::continuation::Settings;
    use hunting_analysis::critical::critical_speeds;
    use hunting_analysis::critical::fold_curve::{FoldStart, fold_curve};
    use hunting_analysis::periodic::matrix_of;
    use hunting_models::Symmetry;

    let mut m = Wheelset::new(Params::default()).unwrap();
    m.set("k2", 1e5).unwrap();
    let s = Some(matrix_of(|x: &[f64; 4]| m.symmetry(x)));
    let quick = CriticalConfig {
        convergence: false,
        ..CriticalConfig::default()
    };
    let v = critical_speeds::<_, 4, 20>(&m, s, &quick)
        .unwrap()
        .nonlinear
        .unwrap();
    let start = FoldStart {
        parameter: "k2".into(),
        p0: 1e5,
        speed: v.speed,
        x0: v.x0[..].try_into().unwrap(),
        period: v.period,
    };
    let settings = Settings {
        p_weight: 1e4,
        ds: 0.05,
        ds_max: 0.2,
        ds_min: 1e-6,
        dp_max: 1e3,
        max_points: 8,
        residual_tol: 1e-9,
        step_tol: 1e-8,
        ..Settings::default()
    };
    let c = fold_curve::<_, 4, 20>(
        &m,
        "V",
        &start,
        s,
        Default::default(),
        0,
        (9.5e4, 1.05e5),
        settings,
    )
    .unwrap();
    assert!(c.points.len() >= 5, "{:?}", c.stops);
    let far = c
        .points
        .iter()
        .max_by(|a, b| a.parameter.total_cmp(&b.parameter))
        .unwrap();
    assert!(far.parameter > 1.01e5, "{far:?}");
    let mut here = m.clone();
    here.set("k2", far.parameter).unwrap();
    let w = critical_speeds::<_, 4, 20>(&here, s, &quick)
        .unwrap()
        .nonlinear
        .unwrap();
    assert!(
        (w.speed - far.speed).abs() < 1e-6,
        "{} against {}",
        w.speed,
        far.speed
    );
    assert!(c.points.iter().all(|q| q.fold_test.abs() < 1e-8));
}
