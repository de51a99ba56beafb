//! The bogie through the generic analysis API: the Hopf speed of each parameter set (regression
//! values from `cargo run -p hunting-analysis --example bogie_hopf`, whose error estimate is
//! below 1e-8 m/s), the 1992 wheelset's Hopf speed unchanged by the shared creep code, and
//! integrations across the four flange surfaces that decay below and grow above the Hopf speed.

use hunting_analysis::equilibrium::{locate_hopf, matrix_eigenvalues};
use hunting_analysis::timeseries::simulate;
use hunting_models::{Bogie, BogieParams, BogieSet, MPH, Params, Wheelset};
use hunting_ode::{MethodKind, Options};

/// `(set, V_Hopf m/s, omega rad/s)` as the example printed them (6 decimals).
const HOPF: [(BogieSet, f64, f64); 3] = [
    (BogieSet::L, 55.917646, 20.317597),
    (BogieSet::M, 47.397187, 17.985666),
    (BogieSet::S, 30.804458, 11.796349),
];

#[test]
fn hopf_speed_of_each_set() {
    for (set, v, omega) in HOPF {
        let b = Bogie::from_set(set);
        let h = locate_hopf(&b, &[0.0; 14], "V", 1.0, 120.0, 1e-9).unwrap();
        // The printed figures carry 6 decimals: 5e-7 of rounding, plus the located speed's
        // error estimate (< 1e-8 m/s).
        assert!((h.value - v).abs() < 6e-7, "set {set}: V = {}", h.value);
        assert!(
            (h.omega - omega).abs() < 6e-7,
            "set {set}: omega = {}",
            h.omega
        );
        assert!(
            h.transversality > 0.0,
            "set {set}: stability is lost, not gained"
        );
        // A complex pair, the rest of the spectrum in the left half plane.
        let (re0, re2) = (h.eigenvalues[0].re, h.eigenvalues[2].re);
        assert!(re0.abs() < 1e-6 && h.eigenvalues[1].re.abs() < 1e-6 && re2 < -1e-3);
    }
    // Set S, fitted to the published 68.66 mph, comes within 0.4 %.
    let s = HOPF[2].1 / MPH;
    assert!((s / 68.66 - 1.0).abs() < 4e-3, "{s} mph");
}

#[test]
fn the_wheelset_hopf_speed_is_unchanged() {
    let w = Wheelset::new(Params::default()).unwrap();
    let h = locate_hopf(&w, &[0.0; 4], "V", 1.0, 20.0, 1e-10).unwrap();
    assert!((h.value - 10.050420644).abs() < 1e-9, "{}", h.value);
}

/// The linearisation of the bogie at 50 and 80 mph: stable below, unstable above the Hopf
/// speed of set S (68.9 mph); integrations from q1 = 2 mm (inside the flange clearance) with
/// verner65 decay at 50 mph and grow into flange contact at 80 mph, crossing the surfaces.
#[test]
fn set_s_decays_below_and_grows_above_the_hopf_speed() {
    let run = |mph: f64| {
        let b = Bogie::new(BogieParams {
            v: mph * MPH,
            ..BogieSet::S.params()
        })
        .unwrap();
        let stable = matrix_eigenvalues(&b.linearised_jacobian()).unwrap()[0].re < 0.0;
        let mut y0 = [0.0; 14];
        y0[0] = 2e-3;
        let ts = simulate(&b, y0, 20.0, 0.01, MethodKind::Verner65, Options::default()).unwrap();
        let late = ts.x[ts.x.len() - 200..]
            .iter()
            .map(|y| y[0].abs())
            .fold(0.0, f64::max);
        (stable, late, ts.crossings.len())
    };
    let (stable, late, crossings) = run(50.0);
    assert!(
        stable && late < 2e-4,
        "50 mph: max |q1| over the last 2 s = {late}"
    );
    assert_eq!(crossings, 0);
    let (stable, late, crossings) = run(80.0);
    assert!(
        !stable && late > 9.1e-3,
        "80 mph: max |q1| over the last 2 s = {late}"
    );
    assert!(crossings > 0);
}
