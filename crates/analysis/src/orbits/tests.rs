use super::*;
use crate::section::{ContactRule, ReturnOptions, poincare_section};
use hunting_models::{Params, Wheelset};
use hunting_ode::{MethodKind, Options};

#[test]
fn least_rotation_is_the_least_cyclic_shift() {
    assert_eq!(least_rotation(&[3, 1, 2]), vec![1, 2, 3]);
    assert_eq!(least_rotation(&[2, 2, 0, 2]), vec![0, 2, 2, 2]);
    assert_eq!(least_rotation(&[4]), vec![4]);
    assert!(least_rotation(&[]).is_empty());
}

fn chaotic_section(maxima: usize) -> (Wheelset, PoincareSection<4>) {
    let m = Wheelset::new(Params {
        v: 10.125,
        ..Params::default()
    })
    .unwrap();
    let opts = Options::with_tol(1e-10, 1e-13);
    let ro = ReturnOptions::paper(200.0, maxima);
    let sec = poincare_section(
        &m,
        [1e-3, 0.0, 0.0, 0.0],
        MethodKind::Verner65,
        opts,
        &ro,
        &ContactRule::flanges(),
    )
    .unwrap();
    (m, sec)
}

#[test]
fn bad_options_are_errors() {
    let (m, sec) = chaotic_section(30);
    let a = TransitionMatrix::parse("00001,00011,11100,11111,00111").unwrap();
    for o in [
        OrbitSearchOptions {
            max_len: 0,
            ..OrbitSearchOptions::default()
        },
        OrbitSearchOptions {
            max_len: MAX_ORBIT_LENGTH + 1,
            ..OrbitSearchOptions::default()
        },
        OrbitSearchOptions {
            seeds: 0,
            ..OrbitSearchOptions::default()
        },
    ] {
        let e = find_orbits(&m, "V", &sec, &a, &a, &o, |_, _| {}).unwrap_err();
        assert!(matches!(e, AnalysisError::InvalidInput(_)), "{e}");
    }
}

/// The short orbits at V = 10.125: every itinerary of length <= 3 that the paper's matrix
/// admits is found, each converged to 1e-10, unstable, with its itinerary checked and its
/// closure confirmed by DOP853 over the whole period; the mirror images under the symmetry
/// (the fixed points in I3 and I5, the orbits 24 and 45) have equal periods and multipliers.
#[test]
fn short_unstable_orbits_at_10_125() {
    let (m, sec) = chaotic_section(1500);
    let paper = TransitionMatrix::parse("00001,00011,11100,11111,00111").unwrap();
    let opts = OrbitSearchOptions {
        max_len: 3,
        ..OrbitSearchOptions::default()
    };
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let r = find_orbits(&m, "V", &sec, &paper, &paper, &opts, |_, _| {
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    let n = paper.prime_orbit_counts(3).unwrap();
    assert_eq!(r.counts.len(), 3);
    for (c, nk) in r.counts.iter().zip(&n) {
        assert_eq!(c.paper_n as u128, nk.as_u128().unwrap());
        assert_eq!(c.paper_found, c.paper_n, "{:#?}", r.orbits);
    }
    assert_eq!(calls.into_inner(), r.orbits.len());
    for o in &r.orbits {
        assert!(o.found);
        assert!(o.residual.unwrap() <= 1e-10, "{o:#?}");
        assert!(o.unstable_dimension.unwrap() >= 1, "{o:#?}");
        let lead = o.multipliers[0].abs();
        assert!(lead > 1.0, "{o:#?}");
        assert!(o.closure.unwrap() < 1e-8 * lead.max(1.0), "{o:#?}");
        assert!(o.trivial_error.unwrap() < 1e-6, "{o:#?}");
        assert_eq!(o.maxima.len(), o.length);
        // x1 at the maxima lies in the intervals: above delta for I2..I5.
        assert!(o.maxima.iter().all(|&x| x > 0.0));
        // A period of about one return (1.6-1.8 s) per symbol.
        let per = o.period.unwrap() / o.length as f64;
        assert!((1.3..2.2).contains(&per), "{o:#?}");
    }
    let get = |s: &str| r.orbits.iter().find(|o| o.itinerary == s).unwrap();
    for (a, b) in [("3", "5"), ("24", "45")] {
        let (a, b) = (get(a), get(b));
        let (ta, tb) = (a.period.unwrap(), b.period.unwrap());
        assert!((ta - tb).abs() < 1e-8 * ta, "{ta} {tb}");
        let (ma, mb) = (a.multipliers[0].abs(), b.multipliers[0].abs());
        assert!((ma - mb).abs() < 1e-6 * ma, "{ma} {mb}");
        assert!((a.maxima[0] - b.maxima[0]).abs() > 1e-6, "distinct orbits");
    }
}
