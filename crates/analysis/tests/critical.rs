//! The critical speeds of three parameter sets of the wheelset (issue 19): the defaults
//! (table 1, a supercritical Hopf point with no fold below it), `k2 = 1e5` N/m (a branch that
//! grazes the flange, folds back and folds again lower down) and `G = 8.08e10`, `k2 = 1e6`
//! (a subcritical Hopf point whose branch turns at the flange). Reference values were measured
//! with `hunting follow` (the branch alone, independent of the reading of `V_NL` tested here)
//! and `hunting hopf`.

use hunting_analysis::critical::check::{CheckConfig, attractor_check, disturbances};
use hunting_analysis::critical::{
    Bound, CriticalConfig, CriticalError, CriticalInput, Criticality, NonlinearMethod,
    critical_speeds,
};
use hunting_analysis::equilibrium::locate_hopf;
use hunting_analysis::periodic::matrix_of;
use hunting_models::{Params, Symmetry, Wheelset};

fn model(set: &[&str]) -> Wheelset {
    let mut p = Params::default();
    for s in set {
        p.apply_override(s).unwrap();
    }
    Wheelset::new(p).unwrap()
}

fn quick() -> CriticalConfig {
    CriticalConfig {
        convergence: false,
        ..CriticalConfig::default()
    }
}

fn sym(m: &Wheelset) -> Option<[[f64; 4]; 4]> {
    Some(matrix_of(|x: &[f64; 4]| m.symmetry(x)))
}

#[test]
fn defaults_hunt_from_the_supercritical_hopf_point() {
    let m = model(&[]);
    let r = critical_speeds::<_, 4, 20>(&m, sym(&m), &quick()).unwrap();
    assert!(
        (r.hopf.value - 10.050420645).abs() < 1e-8,
        "{}",
        r.hopf.value
    );
    assert_eq!(r.criticality, Criticality::Supercritical);
    let v = r.nonlinear.unwrap();
    assert_eq!(v.method, NonlinearMethod::HopfPoint);
    assert_eq!(v.speed, r.hopf.value);
    assert!(r.bistable.is_none());
}

#[test]
fn k2_1e5_folds_back_below_the_hopf_point() {
    let m = model(&["k2=1e5"]);
    let c = CriticalConfig::default();
    let r = critical_speeds::<_, 4, 20>(&m, sym(&m), &c).unwrap();
    let h = locate_hopf(&m, &[0.0; 4], "V", 1.0, 50.0, 1e-10).unwrap();
    assert!((r.hopf.value - h.value).abs() < 1e-9);
    assert!((r.hopf.value - 26.582598739).abs() < 1e-8);
    assert_eq!(r.criticality, Criticality::Supercritical);
    let v = r.nonlinear.clone().unwrap();
    assert_eq!(v.method, NonlinearMethod::Fold, "{}", v.detail);
    assert_eq!(v.bound, Bound::Located);
    // `hunting follow --set k2=1e5 --speed 20 --to 30`: fold at 26.209417 m/s, 9.24219 mm.
    assert!((v.speed - 26.209417).abs() < 1e-5, "{}", v.speed);
    assert!((v.amplitude - 9.24219e-3).abs() < 1e-7, "{}", v.amplitude);
    assert!((v.period - 0.66298).abs() < 1e-4, "{}", v.period);
    assert!(v.error < 1e-8, "{}", v.error);
    let (lo, hi) = r.bistable.unwrap();
    assert_eq!((lo, hi), (v.speed, r.hopf.value));
    // The branch reaches above V_L first (the grazing fold at 26.6316 m/s) and turns.
    assert!(r.branch.iter().any(|p| p.value > 26.63));
    // Brute force: a hunting attractor persists 300 s just above V_NL, none just below.
    let check = CheckConfig {
        duration: 300.0,
        ..CheckConfig::default()
    };
    let d = disturbances::<4>(&v.x0, &[]);
    let a = attractor_check(&m, "V", v.speed, d, 0, &check).unwrap();
    assert!(a.hunting_above && !a.hunting_below, "{:?}", a.runs);
}

#[test]
fn stiff_contact_gives_a_subcritical_hopf_point() {
    let m = model(&["G=8.08e10", "k2=1e6"]);
    let r = critical_speeds::<_, 4, 20>(&m, sym(&m), &quick()).unwrap();
    assert!(
        (r.hopf.value - 67.057185260).abs() < 1e-8,
        "{}",
        r.hopf.value
    );
    assert_eq!(r.criticality, Criticality::Subcritical);
    let v = r.nonlinear.unwrap();
    assert_eq!(v.method, NonlinearMethod::Fold, "{}", v.detail);
    // `hunting follow --set G=8.08e10 --set k2=1e6 --speed 5 --to 100`: fold at 66.554710.
    assert!((v.speed - 66.554710).abs() < 1e-5, "{}", v.speed);
}

#[test]
fn bad_input_is_a_typed_error() {
    let m = model(&[]);
    let c = CriticalConfig {
        search: (20.0, 30.0),
        ..quick()
    };
    // The trivial solution is already unstable at 20 m/s.
    let e = critical_speeds::<_, 4, 20>(&m, sym(&m), &c).unwrap_err();
    assert!(matches!(e, CriticalError::NoHopf { .. }), "{e}");
    let c = CriticalConfig {
        search: (1.0, 5.0),
        ..quick()
    };
    let e = critical_speeds::<_, 4, 20>(&m, sym(&m), &c).unwrap_err();
    assert!(matches!(e, CriticalError::NoHopf { .. }), "{e}");
    let c = CriticalConfig {
        speed: "speed".into(),
        ..quick()
    };
    let e = critical_speeds::<_, 4, 20>(&m, sym(&m), &c).unwrap_err();
    assert!(matches!(e, CriticalError::Parameter { .. }), "{e}");
    let c = CriticalConfig {
        floor: Some(20.0),
        ..quick()
    };
    let e = critical_speeds::<_, 4, 20>(&m, sym(&m), &c).unwrap_err();
    assert!(
        matches!(
            e,
            CriticalError::InvalidInput(CriticalInput::Bracket { .. })
        ),
        "{e}"
    );
}
