use super::*;

/// The Lorenz system (Lorenz 1963) at the classic parameters sigma = 10, rho = 28,
/// beta = 8/3, with its analytic Jacobian (divergence -(sigma + 1 + beta)).
#[derive(Debug, Clone, Copy)]
struct Lorenz;

const SIGMA: f64 = 10.0;
const RHO: f64 = 28.0;
const BETA: f64 = 8.0 / 3.0;

impl System<3> for Lorenz {
    fn rhs(&self, _t: f64, x: &[f64; 3], dx: &mut [f64; 3]) {
        dx[0] = SIGMA * (x[1] - x[0]);
        dx[1] = x[0] * (RHO - x[2]) - x[1];
        dx[2] = x[0] * x[1] - BETA * x[2];
    }
    fn jacobian(&self, _t: f64, x: &[f64; 3], j: &mut [[f64; 3]; 3]) {
        *j = [
            [-SIGMA, SIGMA, 0.0],
            [RHO - x[2], -1.0, -x[0]],
            [x[1], x[0], -BETA],
        ];
    }
}

fn lorenz_opts(duration: f64, segments: usize) -> LyapunovOptions {
    LyapunovOptions {
        transient: 50.0,
        align: 50.0,
        duration,
        segments,
        interval: 0.5,
        growth: 1e3,
        method: MethodKind::Verner65,
        opts: Options::with_tol(1e-9, 1e-9),
    }
}

/// Published values (Sprott, "Chaos and Time-Series Analysis", 2003, table A.1; Wolf et
/// al., Physica D 16 (1985) 285): 0.9056, 0, -14.5723, each to 1 % (the zero one to 1 % of
/// lambda_1) after 10000 time units (about 1.5 s in the test profile).
#[test]
fn lorenz_spectrum_to_one_percent() {
    let s = spectrum::<_, 3, 12>(&Lorenz, [1.0, 1.0, 20.0], &lorenz_opts(10000.0, 20)).unwrap();
    let [l1, l2, l3] = s.exponents;
    assert!(
        (l1 - 0.9056).abs() < 0.01 * 0.9056,
        "lambda1 = {l1} ± {}",
        s.stderr[0]
    );
    assert!(l2.abs() < 0.01 * 0.9056, "lambda2 = {l2} ± {}", s.stderr[1]);
    assert!((l3 + 14.5723).abs() < 0.01 * 14.5723, "lambda3 = {l3}");
    // The error estimates are meaningful: small, and covering the published values.
    for i in 0..3 {
        assert!(s.stderr[i] > 0.0 && s.stderr[i] < 0.005, "{:?}", s.stderr);
    }
    assert!(
        (l1 - 0.9056).abs() < 4.0 * s.stderr[0],
        "{l1} ± {}",
        s.stderr[0]
    );
    assert!(l2.abs() < 4.0 * s.stderr[1], "{l2} ± {}", s.stderr[1]);
    assert_eq!(s.zero_exponent().0, 1);
    let div = -(SIGMA + 1.0 + BETA);
    assert!(
        (s.mean_divergence - div).abs() < 1e-9 * div.abs(),
        "{}",
        s.mean_divergence
    );
    assert!(s.sum_mismatch().abs() < 1e-6, "{}", s.sum_mismatch());
    assert_eq!(s.segments.len(), 20);
    assert_eq!(s.surface_nudges, 0);
    let dky = s.kaplan_yorke_dimension();
    assert!((dky - 2.062).abs() < 0.01, "D_KY = {dky}");
}

#[test]
fn exponents_of_a_linear_flow_are_its_eigenvalues() {
    // x' = A x with A upper triangular: exponents are the diagonal entries, sorted.
    struct Linear;
    impl System<2> for Linear {
        fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
            dx[0] = -0.5 * x[0] + 2.0 * x[1];
            dx[1] = -3.0 * x[1];
        }
    }
    let opts = LyapunovOptions {
        transient: 0.0,
        align: 5.0,
        duration: 40.0,
        segments: 4,
        interval: 0.3,
        ..LyapunovOptions::default()
    };
    let s = spectrum::<_, 2, 6>(&Linear, [1.0, 1.0], &opts).unwrap();
    assert!((s.exponents[0] + 0.5).abs() < 1e-6, "{:?}", s.exponents);
    assert!((s.exponents[1] + 3.0).abs() < 1e-6, "{:?}", s.exponents);
    assert!(s.sum_mismatch().abs() < 1e-8);
}

/// Regression: a re-orthonormalisation every 0.01 s after a transient of 1000 s summed the
/// intervals to a target 8 ulps short of the end of the alignment, and the last step of 8 ulps
/// was a step-size underflow at t = 1001 (`hunting lyapunov --align 1 --interval 0.01`).
#[test]
fn short_intervals_after_a_long_transient_reach_the_phase_ends() {
    struct Rotation;
    impl System<2> for Rotation {
        fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
            dx[0] = -0.1 * x[0] + x[1];
            dx[1] = -x[0] - 0.1 * x[1];
        }
    }
    let opts = LyapunovOptions {
        transient: 1000.0,
        align: 1.0,
        duration: 1.0,
        segments: 2,
        interval: 0.01,
        ..LyapunovOptions::default()
    };
    let s = spectrum::<_, 2, 6>(&Rotation, [1.0, 0.0], &opts).unwrap();
    for l in s.exponents {
        assert!((l + 0.1).abs() < 1e-6, "{:?}", s.exponents);
    }
}

#[test]
fn qr_targets_merge_a_sliver_into_the_last_interval() {
    let end = 1001.0;
    let short = end - 8.0 * f64::EPSILON * end;
    assert_eq!(qr_target(short - 0.01, 0.01, end), end);
    assert_eq!(qr_target(1000.5, 0.01, end), 1000.51);
    assert_eq!(qr_target(1000.995, 0.01, end), end);
}

#[test]
fn bad_settings_are_refused() {
    let ok = LyapunovOptions::default();
    let cases = [
        (
            LyapunovOptions {
                duration: 0.0,
                ..ok
            },
            "duration",
        ),
        (
            LyapunovOptions {
                duration: -1.0,
                ..ok
            },
            "duration",
        ),
        (
            LyapunovOptions {
                transient: f64::NAN,
                ..ok
            },
            "transient",
        ),
        (LyapunovOptions { align: -1.0, ..ok }, "alignment"),
        (LyapunovOptions { segments: 1, ..ok }, "segments"),
        (
            LyapunovOptions {
                interval: 0.0,
                ..ok
            },
            "interval",
        ),
        (LyapunovOptions { growth: 1.0, ..ok }, "growth"),
    ];
    for (o, needle) in cases {
        let e = spectrum::<_, 3, 12>(&Lorenz, [1.0, 1.0, 1.0], &o).unwrap_err();
        assert!(e.to_string().contains(needle), "{e}");
    }
    let e = spectrum::<_, 3, 12>(&Lorenz, [f64::NAN, 1.0, 1.0], &ok).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
}

#[test]
fn grids_and_their_errors() {
    let g = grid(10.0, 50.0, 5).unwrap();
    assert_eq!(g, vec![10.0, 20.0, 30.0, 40.0, 50.0]);
    assert!(grid(5.0, 5.0, 3).unwrap_err().to_string().contains("empty"));
    assert!(
        grid(6.0, 5.0, 3)
            .unwrap_err()
            .to_string()
            .contains("reversed")
    );
    assert!(
        grid(5.0, 6.0, 0)
            .unwrap_err()
            .to_string()
            .contains("0 points")
    );
    assert!(
        grid(5.0, 6.0, 1)
            .unwrap_err()
            .to_string()
            .contains("at least 2")
    );
    assert!(grid(5.0, f64::INFINITY, 3).is_err());
}

#[test]
fn reorthonormalisation_accumulates_the_r_diagonal() {
    // Phi = [[2, 1], [0, 3]] (column-major after x): R = [[2, 1], [0, 3]].
    let mut y = [0.0, 0.0, 2.0, 0.0, 1.0, 3.0];
    let mut logs = [0.0; 2];
    reorthonormalise::<2, 6>(&mut y, &mut logs).unwrap();
    assert!((logs[0] - 2f64.ln()).abs() < 1e-15);
    assert!((logs[1] - 3f64.ln()).abs() < 1e-15);
    assert_eq!(&y[2..], &[1.0, 0.0, 0.0, 1.0]);
    let mut z = [0.0, 0.0, 1.0, 1.0, 2.0, 2.0];
    assert_eq!(reorthonormalise::<2, 6>(&mut z, &mut logs), Err(1));
}
