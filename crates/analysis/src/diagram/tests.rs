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
                p.value,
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
            s.value,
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

/// The diagram of the wheelset from its Hopf point, `V` in `[10, p_max]`, switching at the
/// symmetry breakings up to `depth`.
fn hopf_diagram(w: &Wheelset, p_max: f64, depth: usize) -> Diagram {
    let h = locate_hopf(w, &[0.0; 4], "V", 5.0, 20.0, 1e-10).unwrap();
    diagram::<_, 4, 20>(
        w,
        &[0.0; 4],
        Some(&h),
        Some(s_matrix(w)),
        vec![],
        &config(10.0, p_max, depth),
    )
    .unwrap()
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
    let d = hopf_diagram(&w, 10.06, 0);
    assert_eq!(d.special[0].kind, Kind::Hopf);
    assert_eq!(d.special[0].supercritical, Some(true));
    let b = &d.branches[0];
    assert!(b.symmetric);
    for p in &b.points {
        assert!(p.residual < 1e-9, "{}: residual {}", p.value, p.residual);
        assert!(
            !p.stable || p.trivial_error < 1e-7,
            "{}: {}",
            p.value,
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
            (g.value - 10.0555364).abs() < 2e-6,
            "grazing at {}",
            g.value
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
        sb[0].value > graze[0].value && sb[0].value < 10.0560,
        "{}",
        sb[0].value
    );
    // Stable before the symmetry breaking, unstable after it.
    assert!(
        b.points
            .iter()
            .filter(|p| p.value < sb[0].value - 1e-5)
            .all(|p| p.stable)
    );
    assert!(
        b.points
            .iter()
            .filter(|p| p.value > sb[0].value + 1e-5)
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
    let d = hopf_diagram(&w, 17.4, 1);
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
            .map(|s| (s.kind, s.value))
            .collect::<Vec<_>>()
    );
    // The pitchfork at 17.23 (paper: 17.23), where the asymmetric pair born at 13.81 rejoins
    // the symmetric branch, located from both sides.
    let near = |v: &[&SpecialPoint], x: f64| {
        v.iter()
            .map(|s| (s.value - x).abs())
            .fold(f64::INFINITY, f64::min)
    };
    let from_sym = sym
        .iter()
        .map(|s| s.value)
        .find(|v| (v - 17.23).abs() < 0.01)
        .expect("the pitchfork near 17.23 on the symmetric branch");
    assert!(
        near(&asym, from_sym) < 1e-6,
        "pitchfork {from_sym} not found again from the asymmetric side: {:?}",
        asym.iter().map(|s| s.value).collect::<Vec<_>>()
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

fn point(speed: f64, stable: bool) -> PointRecord {
    PointRecord {
        value: speed,
        period: 1.0,
        max: 1.0,
        min: -1.0,
        maxima: vec![],
        stable,
        unstable_dimension: usize::from(!stable),
        multipliers: vec![],
        trivial_error: 0.0,
        residual: 0.0,
        schur_defect: 0.0,
        iterations: 1,
        crossings: vec![],
        x0: vec![],
    }
}

fn record(id: usize, pts: &[(f64, bool)]) -> BranchRecord {
    BranchRecord {
        id,
        symmetric: false,
        origin: String::new(),
        parent: None,
        points: pts.iter().map(|&(v, s)| point(v, s)).collect(),
        stop: String::new(),
        failures: 0,
        wall_s: 0.0,
    }
}

#[test]
fn stable_gaps_are_the_complement_of_the_stable_spans() {
    // Branch 0 stable on [1, 2] and [3, 3.5] (then unstable, turning back); branch 1 stable
    // on [2.5, 2.8] and at the lone point 4.2.
    let b0 = record(
        0,
        &[
            (1.0, true),
            (1.5, true),
            (2.0, true),
            (2.2, false),
            (3.0, true),
            (3.5, true),
            (3.2, false),
            (1.2, false),
        ],
    );
    let b1 = record(1, &[(2.5, true), (2.8, true), (3.9, false), (4.2, true)]);
    let g = stable_gaps(&[b0.clone(), b1], 1.0, 5.0);
    assert_eq!(g, vec![(2.0, 2.5), (2.8, 3.0), (3.5, 4.2), (4.2, 5.0)]);
    // A range that starts inside a stable span, and one with no stable orbit at all.
    assert_eq!(stable_gaps(&[b0], 1.7, 2.1), vec![(2.0, 2.1)]);
    assert_eq!(stable_gaps(&[], 1.0, 2.0), vec![(1.0, 2.0)]);
}

#[test]
fn gap_samples_hit_every_window_wider_than_their_spacing() {
    assert!(gap_samples(1.0, 1.01, 0.02, 32).is_empty());
    assert_eq!(gap_samples(1.0, 1.03, 0.02, 32).len(), 1);
    for (a, b, h, max) in [
        (10.0, 10.3, 0.02, 32),
        (13.8, 14.8, 0.02, 32),
        (35.0, 50.0, 0.02, 32),
        (1.0, 1.05, 0.02, 32),
        (0.0, 7.0, 0.5, 4),
    ] {
        let v = gap_samples(a, b, h, max);
        assert!(!v.is_empty() && v.len() <= max);
        assert!(v.iter().all(|x| *x > a && *x < b));
        assert!(v.windows(2).all(|w| w[1] > w[0]));
        // The spacing: h, or the gap over max + 1 where that is wider; every window of that
        // width inside the gap holds a search speed.
        let step = (b - a) / (v.len() + 1) as f64;
        assert!(step <= h.max((b - a) / (max + 1) as f64) * (1.0 + 1e-12));
        let mut lo = a;
        while lo + step * 1.001 < b {
            let hi = lo + step * 1.001;
            assert!(
                v.iter().any(|x| *x >= lo && *x <= hi),
                "window {lo}..{hi} of gap {a}..{b} missed: {v:?}"
            );
            lo += 0.37 * step;
        }
    }
}

/// The diagram from the Hopf point to 15 m/s (depth 1: the asymmetric pairs born at the
/// pitchforks of 10.597 and 13.814) leaves speeds without a stable computed orbit (10.056-10.34,
/// 13.814-14.90); the searches in those gaps must find a periodic attractor there that no
/// computed branch holds and follow it as a seed (no coarse grid is given, so nothing else
/// can): the window of 14.33-14.38 is 0.05 m/s wide, the searches there 0.034 m/s apart. The
/// result must not depend on the number of threads.
#[test]
fn gap_seeding_finds_an_attractor_off_the_computed_branches_the_same_on_1_and_2_threads() {
    let w = wheelset();
    let h = locate_hopf(&w, &[0.0; 4], "V", 5.0, 20.0, 1e-10).unwrap();
    let mut c = config(10.0, 15.0, 1);
    // The Hopf branch, the four arms at 10.597 and 13.814 and two seeds followed both ways.
    c.max_branches = 9;
    let seeding = Seeding {
        gap_spacing: 0.02,
        ..Seeding::new("V", vec![[0.005, 0.0, 0.0, 0.0]])
    };
    let run = |threads: usize| {
        crate::sweep::on_threads(threads, || {
            auto_diagram::<_, 4, 20>(
                &w,
                &[0.0; 4],
                Some(&h),
                Some(s_matrix(&w)),
                vec![],
                Some(&seeding),
                &c,
            )
        })
        .unwrap()
        .0
        .unwrap()
    };
    let (mut d1, n1) = run(1);
    let (mut d2, n2) = run(2);
    assert_eq!(n1, n2);
    for d in [&mut d1, &mut d2] {
        d.branches.iter_mut().for_each(|b| b.wall_s = 0.0);
    }
    assert_eq!(d1, d2, "the diagram depends on the number of threads");
    let tree: Vec<BranchRecord> = d1
        .branches
        .iter()
        .filter(|b| !b.origin.starts_with("seed at"))
        .take(5)
        .cloned()
        .collect();
    let gaps = stable_gaps(&tree, h.value, 15.0);
    let seeded: Vec<&BranchRecord> = d1
        .branches
        .iter()
        .filter(|b| b.origin.starts_with("seed at"))
        .collect();
    assert!(
        !seeded.is_empty(),
        "no seed followed: {n1:?} {:?}",
        d1.errors
    );
    for b in &seeded {
        let f = &b.points[0];
        let v = f.value;
        assert!(
            gaps.iter().any(|&(a, z)| v > a && v < z),
            "seed at {v} outside the gaps {gaps:?}"
        );
        // Not an orbit of the branches connected to the Hopf point.
        let on_tree = tree.iter().any(|o| {
            o.points.windows(2).any(|q| {
                let (lo, hi) = (q[0].value.min(q[1].value), q[0].value.max(q[1].value));
                v >= lo && v <= hi && (q[0].period - f.period).abs() < 1e-2 * f.period
            })
        });
        assert!(!on_tree, "the seed at {v} lies on a computed branch");
    }
}
