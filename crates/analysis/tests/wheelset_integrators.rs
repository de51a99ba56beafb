//! The integrators on the wheelset (issue 2 acceptance): agreement of the four methods at
//! V = 12 m/s, the benefit of locating the flange kinks, the automatic stiff/non-stiff switch
//! at low speed, and the Hopf point of the trivial solution.

use hunting_analysis::equilibrium::{backward_error, locate_hopf, matrix_eigenvalues};
use hunting_analysis::timeseries::{TimeSeries, simulate};
use hunting_models::{Params, Wheelset};
use hunting_ode::{MethodKind, Options};

fn wheelset(v: f64) -> Wheelset {
    Wheelset::new(Params {
        v,
        ..Params::default()
    })
    .unwrap()
}

fn run(v: f64, duration: f64, method: MethodKind, rtol: f64, kinks: bool) -> TimeSeries<4> {
    let opts = Options {
        locate_surfaces: kinks,
        ..Options::with_tol(rtol, rtol * 1e-3)
    };
    simulate(
        &wheelset(v),
        [1e-3, 0.0, 0.0, 0.0],
        duration,
        0.05,
        method,
        opts,
    )
    .unwrap()
}

#[test]
fn four_methods_agree_on_200_s_at_12_m_per_s() {
    let runs: Vec<_> = MethodKind::ALL
        .iter()
        .map(|&m| (m, run(12.0, 200.0, m, 1e-11, true)))
        .collect();
    let reference = &runs[1].1; // dop853
    // A flange contact every half period (period about 1.44 s at V = 12).
    let contacts = reference
        .crossings
        .iter()
        .filter(|c| (c.surface == 0) == c.rising)
        .count();
    assert!(contacts > 250, "{contacts} contacts");
    for (m, ts) in &runs {
        let worst =
            ts.x.iter()
                .zip(&reference.x)
                .map(|(a, b)| (a[0] - b[0]).abs())
                .fold(0.0, f64::max);
        assert!(worst < 1e-7, "{m}: max |x1 - x1_dop853| = {worst:e}");
        assert_eq!(ts.t.len(), reference.t.len());
    }
}

/// Every flange-kink crossing restarts strictly on the far side of the kink, also at tight
/// tolerances where a redone step can end exactly on it (x1 = +-delta to the last bit).
/// Regression: such a step restarted on the surface, in the wrong piece of the flange law:
/// at these speeds and tolerances dop853 then failed with a step-size underflow (V = 13.59,
/// 16.92 m/s at rtol 1e-14) or recorded crossings on the surface and went on with a wrong
/// state (V = 16.18, 17.29 m/s), and its x(100 s) differed from Verner65's by up to 1e-4.
#[test]
fn kink_restarts_are_strictly_past_the_kink() {
    let delta = Params::default().delta;
    for (v, rtol) in [
        (13.59, 1e-14),
        (16.18, 1e-14),
        (16.92, 1e-14),
        (17.29, 1e-13),
    ] {
        let ts = run(v, 100.0, MethodKind::Dop853, rtol, true);
        for c in &ts.crossings {
            let g = if c.surface == 0 {
                c.x[0] - delta
            } else {
                c.x[0] + delta
            };
            assert!(
                if c.rising { g > 0.0 } else { g < 0.0 },
                "V = {v}, rtol {rtol}: crossing of surface {} at t = {} restarts at g = {g:e}",
                c.surface,
                c.t
            );
        }
        let reference = run(v, 100.0, MethodKind::Verner65, rtol, true);
        let worst =
            ts.x.iter()
                .zip(&reference.x)
                .flat_map(|(p, q)| p.iter().zip(q).map(|(a, b)| (a - b).abs()))
                .fold(0.0, f64::max);
        assert!(
            worst < 1e-9,
            "V = {v}, rtol {rtol}: |dop853 - verner65| = {worst:e}"
        );
    }
}

#[test]
fn locating_the_kinks_rejects_fewer_steps() {
    for m in [MethodKind::Verner65, MethodKind::Dop853] {
        let located = run(12.0, 100.0, m, 1e-11, true);
        let straddled = run(12.0, 100.0, m, 1e-11, false);
        assert!(
            2 * located.stats.rejected < straddled.stats.rejected,
            "{m}: {} rejected with kink location, {} without",
            located.stats.rejected,
            straddled.stats.rejected
        );
        let d = (located.final_state[0] - straddled.final_state[0]).abs();
        assert!(d < 1e-6, "{m}: the two runs disagree by {d:e}");
    }
}

#[test]
fn auto_switches_to_stiff_at_low_speed_and_beats_the_explicit_pair() {
    for v in [0.05, 0.2, 1.0] {
        let auto = run(v, 200.0, MethodKind::Auto, 1e-8, true);
        let explicit = run(v, 200.0, MethodKind::Verner65, 1e-8, true);
        let tight = run(v, 200.0, MethodKind::Dop853, 1e-13, true);
        assert!(auto.switches >= 1, "V = {v}: no switch");
        assert!(
            auto.stats.accepted * 5 < explicit.stats.accepted,
            "V = {v}: auto {} steps, verner65 {}",
            auto.stats.accepted,
            explicit.stats.accepted
        );
        let err = |ts: &TimeSeries<4>| {
            ts.x.iter()
                .zip(&tight.x)
                .map(|(a, b)| (a[0] - b[0]).abs())
                .fold(0.0, f64::max)
        };
        // Same accuracy: both within 1e-8 of the 1e-3 m initial offset's scale.
        assert!(err(&auto) < 1e-10, "V = {v}: auto error {:e}", err(&auto));
        assert!(
            err(&explicit) < 1e-10,
            "V = {v}: verner65 error {:e}",
            err(&explicit)
        );
    }
}

#[test]
fn auto_stays_explicit_at_12_m_per_s() {
    let auto = run(12.0, 100.0, MethodKind::Auto, 1e-10, true);
    assert_eq!(auto.switches, 0);
    assert_eq!(auto.stats.method.jacobian, 0);
}

#[test]
fn hopf_point_of_the_trivial_solution() {
    let h = locate_hopf(&wheelset(5.0), &[0.0; 4], "V", 1.0, 50.0, 1e-9).unwrap();
    // Paper: 10.050 m/s and 1.64 s; our converged values 10.0504206 m/s, 1.6425474 s.
    assert!((h.value - 10.050_420_6).abs() < 1e-6, "{}", h.value);
    assert!(h.bracket <= 1e-9);
    assert!((h.period - 1.642_547_4).abs() < 1e-6, "{}", h.period);
    assert!((h.value - 10.050).abs() < 0.001 && (h.period - 1.64).abs() < 0.005);
    assert!(h.transversality > 0.0);
}

/// A tolerance below the spacing of `f64` ends the bisection at adjacent numbers (it used to
/// loop forever), with the bracket reported as the error bound.
#[test]
fn hopf_bisection_stops_at_the_resolution_of_f64() {
    let h = locate_hopf(&wheelset(5.0), &[0.0; 4], "V", 1.0, 50.0, 1e-300).unwrap();
    assert!((h.value - 10.050_420_6).abs() < 1e-6, "{}", h.value);
    assert!(
        h.bracket > 0.0 && h.bracket <= 2.0 * f64::EPSILON * h.value,
        "{}",
        h.bracket
    );
}

/// A matrix with a non-finite entry has no eigenvalues (nalgebra's QR iteration does not end
/// on one); the backward error bound scales with the matrix.
#[test]
fn eigenvalues_refuse_non_finite_matrices() {
    let e = matrix_eigenvalues(&[[1.0, f64::NAN], [0.0, 1.0]]).unwrap_err();
    assert!(e.to_string().contains("non-finite entry (0, 1)"), "{e}");
    let ev = matrix_eigenvalues(&[[-1.0, 2.0], [0.0, -3.0]]).unwrap();
    assert_eq!((ev[0].re, ev[1].re), (-1.0, -3.0));
    let b = backward_error(&[[-1.0, 2.0], [0.0, -3.0]]);
    assert!((b - 2.0 * f64::EPSILON * 14f64.sqrt()).abs() < 1e-30, "{b}");
}

#[test]
fn hopf_search_reports_a_range_without_a_crossing() {
    let e = locate_hopf(&wheelset(5.0), &[0.0; 4], "V", 1.0, 9.0, 1e-9).unwrap_err();
    assert!(e.to_string().contains("stays stable"), "{e}");
    let e = locate_hopf(&wheelset(5.0), &[0.0; 4], "V", 11.0, 20.0, 1e-9).unwrap_err();
    assert!(e.to_string().contains("already unstable"), "{e}");
}
