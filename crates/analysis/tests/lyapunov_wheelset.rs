//! Lyapunov spectra of the wheelset of Knudsen, Feldberg & True (1992) at the speeds the paper
//! calls chaotic (10.125, 37, 45 m/s) and periodic (12, 25 m/s), through the parallel scan.

use hunting_analysis::lyapunov::{LyapunovOptions, ScanPoint, Spectrum, lyapunov_scan};
use hunting_models::{Params, Wheelset};
use hunting_ode::{MethodKind, Options};

const X0: [f64; 4] = [0.001, 0.0, 0.0, 0.0];

fn model() -> Wheelset {
    Wheelset::new(Params::default()).unwrap()
}

/// 500 s transient, 50 s alignment, 1000 s averaging in 10 segments of 100 s.
fn opts() -> LyapunovOptions {
    LyapunovOptions {
        transient: 500.0,
        align: 50.0,
        duration: 1000.0,
        segments: 10,
        ..LyapunovOptions::default()
    }
}

fn show(p: &ScanPoint<4>) -> String {
    match &p.outcome {
        Ok(s) => format!(
            "V = {}: {:?} ± {:?}, div {}, mismatch {:e}",
            p.value,
            s.exponents,
            s.stderr,
            s.mean_divergence,
            s.sum_mismatch()
        ),
        Err(e) => format!("V = {}: {e}", p.value),
    }
}

/// About 5 s on two cores in the test profile.
#[test]
fn chaotic_and_periodic_speeds() {
    let speeds = [10.125, 12.0, 25.0, 37.0, 45.0];
    let points = lyapunov_scan::<_, _, 4, 20>(&model(), "V", &speeds, X0, &opts(), |_| {}).unwrap();
    assert_eq!(points.len(), speeds.len());
    for (p, v) in points.iter().zip(speeds) {
        assert_eq!(p.value, v, "results in speed order");
        let s: &Spectrum<4> = p.outcome.as_ref().unwrap();
        let msg = show(p);
        // Liouville: sum of exponents = mean divergence (acceptance: 1e-3 relative).
        assert!(s.sum_mismatch().abs() < 1e-3, "{msg}");
        assert!(s.mean_divergence < 0.0, "{msg}");
        // Ordered spectrum.
        for i in 1..4 {
            assert!(s.exponents[i] <= s.exponents[i - 1] + s.stderr[i], "{msg}");
        }
        let (zi, zl, ze) = s.zero_exponent();
        assert!(
            ze > 0.0 && zl.abs() <= 3.0 * ze,
            "zero exponent {zl} ± {ze}: {msg}"
        );
        if v == 12.0 || v == 25.0 {
            // Periodic attractor: the largest exponent is the flow's zero, the rest negative.
            assert_eq!(zi, 0, "{msg}");
            assert!(s.exponents[1] < -3.0 * s.stderr[1] - 0.1, "{msg}");
        } else {
            // Chaotic attractor: lambda_1 > 0 well beyond its error, lambda_2 the zero one.
            assert_eq!(zi, 1, "{msg}");
            assert!(
                s.exponents[0] > 5.0 * s.stderr[0] && s.exponents[0] > 0.1,
                "{msg}"
            );
            assert!(s.exponents[2] < -3.0 * s.stderr[2] - 0.1, "{msg}");
        }
    }
}

/// The same scan gives bit-identical results on one thread and on several.
#[test]
fn scan_is_deterministic() {
    let o = LyapunovOptions {
        transient: 20.0,
        align: 5.0,
        duration: 20.0,
        segments: 4,
        method: MethodKind::Dop853,
        opts: Options::with_tol(1e-8, 1e-11),
        ..LyapunovOptions::default()
    };
    let speeds = [10.125, 20.0, 30.0, 40.0];
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let count = std::sync::atomic::AtomicUsize::new(0);
        let pts = pool.install(|| {
            lyapunov_scan::<_, _, 4, 20>(&model(), "V", &speeds, X0, &o, |p| {
                assert_eq!(p.total, 4);
                count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            })
            .unwrap()
        });
        assert_eq!(count.into_inner(), 4);
        pts.into_iter()
            .map(|p| p.outcome.unwrap())
            .collect::<Vec<_>>()
    };
    let one = run(1);
    let three = run(3);
    assert_eq!(one, three);
}

#[test]
fn scan_input_errors() {
    let m = model();
    let e = lyapunov_scan::<_, _, 4, 20>(&m, "V", &[], X0, &opts(), |_| {}).unwrap_err();
    assert!(e.to_string().contains("no parameter values"), "{e}");
    let e = lyapunov_scan::<_, _, 4, 20>(&m, "speed", &[10.0], X0, &opts(), |_| {}).unwrap_err();
    assert!(e.to_string().contains("speed"), "{e}");
    let e = lyapunov_scan::<_, _, 4, 20>(&m, "V", &[-1.0], X0, &opts(), |_| {}).unwrap_err();
    assert!(e.to_string().contains('V'), "{e}");
    let bad = LyapunovOptions {
        segments: 0,
        ..opts()
    };
    let e = lyapunov_scan::<_, _, 4, 20>(&m, "V", &[10.0], X0, &bad, |_| {}).unwrap_err();
    assert!(e.to_string().contains("segments"), "{e}");
}
