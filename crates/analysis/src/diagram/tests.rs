//! Tests on the wheelset of Knudsen, Feldberg & True (1992).

use super::*;
use crate::AnalysisError;
use crate::equilibrium::locate_hopf;
use crate::periodic::matrix_of;
use hunting_models::{Params, Symmetry, Wheelset};

pub(crate) fn wheelset() -> Wheelset {
    Wheelset::new(Params::default()).unwrap()
}

pub(crate) fn s_matrix(w: &Wheelset) -> [[f64; 4]; 4] {
    matrix_of(|x: &[f64; 4]| w.symmetry(x))
}

/// Experiment: the first branch from the Hopf point upwards, printed.
/// `cargo test -p hunting-analysis --lib diagram::tests::explore -- --ignored --nocapture`
#[test]
#[ignore]
fn explore() {
    let w = wheelset();
    let h = locate_hopf(&w, &[0.0; 4], "V", 5.0, 20.0, 1e-10).unwrap();
    let p_max: f64 = std::env::var("PMAX")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.7);
    let depth: usize = std::env::var("DEPTH")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let mut config = DiagramConfig {
        depth,
        ..DiagramConfig::default()
    };
    config.continuation.p_min = 10.0;
    config.continuation.p_max = p_max;
    let t0 = std::time::Instant::now();
    let mut seeds = vec![];
    let s = s_matrix(&w);
    for v in std::env::var("SEEDS")
        .unwrap_or_default()
        .split(',')
        .filter(|x| !x.is_empty())
    {
        let v: f64 = v.parse().unwrap();
        let mut m = w.clone();
        m.set("V", v).unwrap();
        for x1 in [0.005, 0.0095, -0.002] {
            let f = find_periodic_orbit(
                &m,
                &[x1, 0.0, 0.0, 0.0],
                300.0,
                40,
                1e-6,
                0,
                Some(s),
                &config.integration,
            )
            .unwrap();
            eprintln!("seed V {v} x1 {x1}: {f:?}");
            if let Some(f) = f {
                let mut x0 = [0.0; 4];
                x0.copy_from_slice(&f.x0);
                match seed_from_orbit::<_, 4, 20>(
                    &w,
                    "V",
                    v,
                    &x0,
                    f.period,
                    f.symmetric.then_some(s),
                    &config,
                ) {
                    Ok(st) => {
                        seeds.push(st);
                        break;
                    }
                    Err(e) => eprintln!("seed failed: {e}"),
                }
            }
        }
    }
    let hopf = if std::env::var("NOHOPF").is_ok() {
        None
    } else {
        Some(&h)
    };
    let d = diagram::<_, 4, 20>(&w, &[0.0; 4], hopf, Some(s), seeds, &config).unwrap();
    eprintln!("wall {:.2} s", t0.elapsed().as_secs_f64());
    for b in &d.branches {
        eprintln!(
            "branch {} sym {} origin {} points {} stop {} failures {} wall {:.2}",
            b.id,
            b.symmetric,
            b.origin,
            b.points.len(),
            b.stop,
            b.failures,
            b.wall_s
        );
        for p in b.points.iter().step_by(
            std::env::var("EVERY")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(1),
        ) {
            eprintln!(
                "  V {:.6} T {:.6} max {:.6e} min {:.6e} st {} it {} res {:.1e} triv {:.1e} cr {:?} mult {:?}",
                p.speed,
                p.period,
                p.max,
                p.min,
                p.stable,
                p.iterations,
                p.residual,
                p.trivial_error,
                p.crossings,
                p.multipliers
                    .iter()
                    .map(|m| (m.re, m.im))
                    .collect::<Vec<_>>()
            );
        }
    }
    for s in &d.special {
        eprintln!(
            "{} V {:.6} (+-{:.1e}) T {:.5} max {:.5e} {}",
            s.kind.name(),
            s.speed,
            s.bracket,
            s.period,
            s.max,
            s.detail
        );
    }
    for e in &d.errors {
        eprintln!("error: {e}");
    }
}

fn config(p_min: f64, p_max: f64, depth: usize) -> DiagramConfig {
    let mut c = DiagramConfig {
        depth,
        ..DiagramConfig::default()
    };
    c.continuation.p_min = p_min;
    c.continuation.p_max = p_max;
    c
}

#[test]
fn hopf_point_is_supercritical_and_the_period_tends_to_the_linear_one() {
    let w = wheelset();
    let h = locate_hopf(&w, &[0.0; 4], "V", 5.0, 20.0, 1e-10).unwrap();
    assert!((h.value - 10.0504206).abs() < 1e-6, "{}", h.value);
    assert!((h.period - 1.6425474).abs() < 1e-6, "{}", h.period);
    let c = config(10.0, 11.0, 0);
    let mut periods = vec![];
    for a in [4e-5, 2e-5, 1e-5] {
        let (start, supercritical) = crate::bifurcation::hopf_start::<_, 4, 20>(
            &w,
            &[0.0; 4],
            &h,
            a,
            0,
            1,
            Some(s_matrix(&w)),
            c.integration,
            c.continuation,
        )
        .unwrap();
        assert!(supercritical);
        assert!(start.first.p > h.value && start.first.info.stable);
        assert!(start.first.info.symmetric);
        assert!(start.first.info.residual < 1e-9);
        assert!(start.first.info.trivial_error < 1e-7);
        periods.push(start.first.info.period);
    }
    // T(a) = T_H + c a (the field is C^1 only: no a^2 law); extrapolate to a = 0.
    let t0 = 2.0 * periods[2] - periods[1];
    assert!(
        (t0 - h.period).abs() < 1e-7,
        "extrapolated {t0} vs {}",
        h.period
    );
    assert!(
        periods[0] < periods[1] && periods[1] < periods[2],
        "{periods:?}"
    );
}

#[test]
fn first_branch_grazes_then_breaks_symmetry() {
    let w = wheelset();
    let h = locate_hopf(&w, &[0.0; 4], "V", 5.0, 20.0, 1e-10).unwrap();
    let d = diagram::<_, 4, 20>(
        &w,
        &[0.0; 4],
        Some(&h),
        Some(s_matrix(&w)),
        vec![],
        &config(10.0, 10.06, 0),
    )
    .unwrap();
    assert_eq!(d.special[0].kind, Kind::Hopf);
    assert_eq!(d.special[0].supercritical, Some(true));
    let b = &d.branches[0];
    assert!(b.symmetric);
    for p in &b.points {
        assert!(p.residual < 1e-9, "{}: residual {}", p.speed, p.residual);
        assert!(
            !p.stable || p.trivial_error < 1e-7,
            "{}: {}",
            p.speed,
            p.trivial_error
        );
    }
    let graze: Vec<&SpecialPoint> = d
        .special
        .iter()
        .filter(|s| s.kind == Kind::Grazing)
        .collect();
    assert!(!graze.is_empty());
    // Paper: 10.056 (3-4 digits). Ours: 10.055536 (bracket 5e-8; unchanged to 1e-6 at
    // rtol 1e-12 and residual 1e-11, see docs/validation.md).
    for g in &graze {
        assert!(
            (g.speed - 10.0555364).abs() < 2e-6,
            "grazing at {}",
            g.speed
        );
        // The bracket in V (~5e-8) bounds the located amplitude to ~1e-7 (dmax/dV ~ 1.6).
        assert!((g.max - 9.1e-3).abs() < 1e-6, "{}", g.max);
    }
    let sb: Vec<&SpecialPoint> = d
        .special
        .iter()
        .filter(|s| s.kind == Kind::SymmetryBreaking)
        .collect();
    assert_eq!(sb.len(), 1);
    assert!(
        sb[0].speed > graze[0].speed && sb[0].speed < 10.0560,
        "{}",
        sb[0].speed
    );
    // Stable before the symmetry breaking, unstable after it.
    assert!(
        b.points
            .iter()
            .filter(|p| p.speed < sb[0].speed - 1e-5)
            .all(|p| p.stable)
    );
    assert!(
        b.points
            .iter()
            .filter(|p| p.speed > sb[0].speed + 1e-5)
            .all(|p| !p.stable)
    );
}

#[test]
fn symmetric_orbit_at_25_is_stable_and_shooting_variants_agree() {
    let mut w = wheelset();
    w.set("V", 25.0).unwrap();
    let integ = Integration::default();
    let s = s_matrix(&w);
    let found = find_periodic_orbit(
        &w,
        &[0.005, 0.0, 0.0, 0.0],
        300.0,
        24,
        1e-6,
        0,
        Some(s),
        &integ,
    )
    .unwrap()
    .expect("a periodic attractor at 25 m/s");
    assert!(found.symmetric);
    // Figure 10: two consecutive flange contacts at each rail; per period x1 has two positive
    // maxima (both beyond delta) and one negative local maximum.
    assert_eq!(found.maxima, 3, "{found:?}");
    let mut x0 = [0.0; 4];
    x0.copy_from_slice(&found.x0);
    let mut results = vec![];
    for (segments, sym) in [(1, true), (4, true), (1, false), (6, false)] {
        let c = DiagramConfig {
            segments,
            ..config(20.0, 30.0, 0)
        };
        let start =
            seed_from_orbit::<_, 4, 20>(&w, "V", 25.0, &x0, found.period, sym.then_some(s), &c)
                .unwrap();
        let i = &start.first.info;
        assert!(i.stable, "{segments} {sym}: {:?}", i.multipliers);
        assert!(i.residual < 1e-9);
        assert!(
            i.trivial_error < 1e-7,
            "{segments} {sym}: {}",
            i.trivial_error
        );
        results.push((i.period, i.multipliers.clone()));
    }
    let (t_ref, m_ref) = &results[0];
    for (t, m) in &results[1..] {
        assert!((t - t_ref).abs() < 1e-9, "{t} vs {t_ref}");
        assert_eq!(m.len(), m_ref.len());
        for (a, b) in m.iter().zip(m_ref) {
            assert!(a.dist(b.re, b.im) < 1e-7 + 1e-5 * b.abs(), "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn pitchfork_is_found_again_from_the_asymmetric_branch() {
    // The symmetric branch from the Hopf point to 17.4, switching at the symmetry breakings
    // up to depth 1: the asymmetric branch born at 13.81 ends at the pitchfork of 17.23.
    let w = wheelset();
    let h = locate_hopf(&w, &[0.0; 4], "V", 5.0, 20.0, 1e-10).unwrap();
    let d = diagram::<_, 4, 20>(
        &w,
        &[0.0; 4],
        Some(&h),
        Some(s_matrix(&w)),
        vec![],
        &config(10.0, 17.4, 1),
    )
    .unwrap();
    let sym: Vec<&SpecialPoint> = d
        .special
        .iter()
        .filter(|s| s.kind == Kind::SymmetryBreaking && d.branches[s.branch].symmetric)
        .collect();
    let asym: Vec<&SpecialPoint> = d
        .special
        .iter()
        .filter(|s| s.kind == Kind::SymmetryBreaking && !d.branches[s.branch].symmetric)
        .collect();
    assert!(
        !asym.is_empty(),
        "{:?}",
        d.special
            .iter()
            .map(|s| (s.kind, s.speed))
            .collect::<Vec<_>>()
    );
    // The pitchfork at 17.23 (paper: 17.23), where the asymmetric pair born at 13.81 rejoins
    // the symmetric branch, located from both sides.
    let near = |v: &[&SpecialPoint], x: f64| {
        v.iter()
            .map(|s| (s.speed - x).abs())
            .fold(f64::INFINITY, f64::min)
    };
    let from_sym = sym
        .iter()
        .map(|s| s.speed)
        .find(|v| (v - 17.23).abs() < 0.01)
        .expect("the pitchfork near 17.23 on the symmetric branch");
    assert!(
        near(&asym, from_sym) < 1e-6,
        "pitchfork {from_sym} not found again from the asymmetric side: {:?}",
        asym.iter().map(|s| s.speed).collect::<Vec<_>>()
    );
}

#[test]
fn bad_input_gives_clear_errors() {
    let w = wheelset();
    // No Hopf point above 12 m/s: the trivial solution is already unstable there.
    let e = locate_hopf(&w, &[0.0; 4], "V", 12.0, 20.0, 1e-8).unwrap_err();
    assert!(matches!(e, AnalysisError::NoHopf(_)), "{e}");
    // A guess far from any orbit: the Newton iteration fails, quickly, with a message.
    let t0 = std::time::Instant::now();
    let c = config(10.0, 20.0, 0);
    let e = seed_from_orbit::<_, 4, 20>(&w, "V", 12.0, &[0.02, 0.3, 0.01, -0.2], 0.2, None, &c)
        .err()
        .expect("no orbit there");
    assert!(matches!(e, AnalysisError::Newton(_)), "{e}");
    assert!(t0.elapsed().as_secs_f64() < 10.0);
}
