//! Tests of the sweep: grid, journal format, determinism across thread counts, resuming.

use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::journal::MAGIC;
use super::*;
use crate::journal::{JournalError, LineFault, Record, fnv1a, parse_bits, push_bits};
use crate::section::Extremum;
use hunting_models::{Params, Wheelset};

fn model() -> Wheelset {
    Wheelset::new(Params::default()).unwrap()
}

/// A small follow-mode sweep over the asymmetric/symmetric periodic range 10.3-10.7 m/s.
fn config(directions: Directions, mode: SweepMode) -> SweepConfig<4> {
    SweepConfig {
        parameter: "V",
        grid: ParameterGrid::new(10.3, 10.7, 6).unwrap(),
        directions,
        mode,
        x0: [0.001, 0.0, 0.0, 0.0],
        returns: ReturnOptions::paper(60.0, 12),
        warmup: 150.0,
        chunk_len: 2,
        method: MethodKind::Verner65,
        opts: Options::with_tol(1e-9, 1e-12),
        rule: ContactRule::flanges(),
        classify: ClassifyOptions::default(),
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hunting-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn go(cfg: &SweepConfig<4>, journal: Option<&Journal<4>>) -> SweepOutcome<4> {
    sweep(&model(), cfg, journal, |_| ControlFlow::Continue(())).unwrap()
}

#[test]
fn grid_checks_and_end_points() {
    let g = ParameterGrid::new(10.0, 10.7, 1400).unwrap();
    assert_eq!(g.value(0), 10.0);
    assert_eq!(g.value(1399), 10.7);
    assert!((g.value(700) - (10.0 + 0.7 * 700.0 / 1399.0)).abs() < 1e-14);
    for (a, b, n, what) in [
        (10.0, 10.0, 5, "empty"),
        (10.7, 10.0, 5, "reversed"),
        (10.0, 10.7, 0, "at least 1"),
        (f64::NAN, 10.7, 5, "not finite"),
        (10.0, 10.7, MAX_POINTS + 1, "too many"),
    ] {
        let e = ParameterGrid::new(a, b, n).unwrap_err().to_string();
        assert!(e.contains(what), "{e}");
    }
}

#[test]
fn passes_and_units() {
    let c = config(Directions::Both, SweepMode::Follow);
    assert_eq!(c.passes(), vec![Pass::Up, Pass::Down]);
    assert_eq!(c.order(Pass::Down), vec![5, 4, 3, 2, 1, 0]);
    let u = c.units();
    assert_eq!(u.len(), 6);
    assert_eq!(u[3], (Pass::Down, vec![5, 4]));
    let f = config(Directions::Both, SweepMode::Fresh);
    assert_eq!(f.passes(), vec![Pass::Fresh]);
    assert_eq!(f.units().len(), 6);
    let one = SweepConfig {
        chunk_len: 0,
        ..config(Directions::Up, SweepMode::Follow)
    };
    assert_eq!(one.units(), vec![(Pass::Up, (0..6).collect())]);
}

#[test]
fn journal_lines_round_trip_exactly() {
    let cfg = config(Directions::Up, SweepMode::Follow);
    let out = go(
        &SweepConfig {
            grid: ParameterGrid::new(10.3, 10.31, 2).unwrap(),
            ..cfg
        },
        None,
    );
    let mut samples = out.results.clone();
    samples.push(GridResult {
        pass: Pass::Down,
        index: 7,
        value: 1.0 / 3.0,
        outcome: GridOutcome::Failed {
            failure: GridFailure::Analysis(AnalysisError::Internal {
                what: "maximum number of steps (5)\nreached",
            }),
        },
        attractor: None,
    });
    samples.push(GridResult {
        pass: Pass::Fresh,
        index: 0,
        value: 5.0,
        outcome: GridOutcome::Done {
            returns: Vec::new(),
            stop: ReturnStop::NoReturn { t: 160.25 },
            final_state: [1e-300, -0.0, f64::MIN_POSITIVE, 3.0],
            t_final: 160.25,
        },
        attractor: None,
    });
    for r in &samples {
        let line = r.format();
        let back = GridResult::<4>::parse(&line).unwrap();
        let mut expect = r.clone();
        expect.attractor = None;
        if let GridOutcome::Failed { failure } = &mut expect.outcome {
            // The journal records the reason by its text, line breaks as spaces.
            *failure = GridFailure::Recorded(failure.to_string().replace('\n', " "));
            assert!(matches!(
                &back.outcome,
                GridOutcome::Failed { failure: GridFailure::Recorded(t) }
                    if t == "maximum number of steps (5) reached (internal)"
            ));
        }
        assert_eq!(back, expect, "{line}");
        // Bitwise, not only ==: -0.0 and the subnormal survive.
        if let (
            GridOutcome::Done { final_state: a, .. },
            GridOutcome::Done { final_state: b, .. },
        ) = (&back.outcome, &expect.outcome)
        {
            assert!(a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
        assert!(GridResult::<4>::parse(&line[..line.len() - 3]).is_err());
    }
}

/// The same sweep on one and on two worker threads gives identical results (module docs:
/// the work units depend on the configuration only).
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let cfg = config(Directions::Both, SweepMode::Follow);
    let (one, n1) = on_threads(1, || go(&cfg, None)).unwrap();
    let (two, n2) = on_threads(2, || go(&cfg, None)).unwrap();
    assert_eq!((n1, n2), (1, 2));
    assert!(one.complete && two.complete);
    assert_eq!(one.results.len(), 12);
    assert_eq!(one, two);
    // The order is up in increasing speed, then down in decreasing speed.
    let speeds: Vec<(Pass, usize)> = one.results.iter().map(|r| (r.pass, r.index)).collect();
    assert_eq!(speeds[0], (Pass::Up, 0));
    assert_eq!(speeds[6], (Pass::Down, 5));
    assert_eq!(speeds[11], (Pass::Down, 0));
    // Every speed recorded its maxima and was classified.
    for r in &one.results {
        let m = r
            .returns()
            .iter()
            .filter(|q| q.extremum == Extremum::Maximum)
            .count();
        assert_eq!(m, 12, "{}", r.value);
        assert!(r.attractor.is_some());
    }
}

/// In follow mode the second speed of a chunk starts where the first ended: rerunning it
/// without warm-up from that state reproduces it.
#[test]
fn follow_mode_starts_from_the_previous_attractor() {
    let cfg = config(Directions::Up, SweepMode::Follow);
    let out = go(&cfg, None);
    let GridOutcome::Done { final_state, .. } = &out.results[0].outcome else {
        panic!("first speed failed");
    };
    let again = run_speed(&model(), &cfg, Pass::Up, 1, *final_state, false);
    assert_eq!(again, out.results[1]);
}

/// A sweep stopped after a few speeds, with a line cut short by the "kill", resumes from its
/// journal and ends with exactly the results of an uninterrupted run.
#[test]
fn interrupted_sweep_resumes_to_the_same_results() {
    let dir = scratch("resume");
    let path = dir.join("s.journal");
    for mode in [SweepMode::Follow, SweepMode::Fresh] {
        let cfg = config(Directions::Both, mode);
        let id = cfg.identity();
        let full = go(&cfg, None);
        {
            let j = Journal::<4>::open(&path, &id, true, true).unwrap();
            let stopped = on_threads(2, || {
                sweep(&model(), &cfg, Some(&j), |p| {
                    if p.done >= 3 {
                        ControlFlow::Break(())
                    } else {
                        ControlFlow::Continue(())
                    }
                })
            })
            .unwrap()
            .0
            .unwrap();
            assert!(!stopped.complete);
            assert!(stopped.computed >= 3 && stopped.computed < full.results.len());
        }
        // A line cut short, as a kill during the write would leave it.
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"S up 4 1.05e1 c 6.1e1 0.001 0").unwrap();
        drop(f);
        let j = Journal::<4>::open(&path, &id, false, true).unwrap();
        let before = j.loaded().len();
        assert!(before >= 3);
        let resumed = on_threads(2, || go(&cfg, Some(&j))).unwrap().0;
        assert!(resumed.complete);
        assert_eq!(resumed.resumed, before);
        assert_eq!(resumed.computed, full.results.len() - before);
        assert_eq!(resumed.results, full.results, "{mode:?}");
        // Everything is in the journal now; a third run computes nothing.
        drop(j);
        let j = Journal::<4>::open(&path, &id, false, false).unwrap();
        assert_eq!(j.loaded().len(), full.results.len());
        let third = go(&cfg, Some(&j));
        assert_eq!((third.computed, third.resumed), (0, full.results.len()));
        assert_eq!(third.results, full.results);
        j.remove().unwrap();
        assert!(!path.exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Writes a journal by hand: the header `magic` with the fingerprint of `cfg`, then `body`.
fn write_journal(path: &Path, magic: &str, cfg: &SweepConfig<4>, body: &str) {
    let header = format!("{magic} {:016x}\n# x\n", fnv1a(&cfg.identity()));
    std::fs::write(path, header + body).unwrap();
}

#[test]
fn journal_of_another_configuration_is_refused() {
    let dir = scratch("mismatch");
    let path = dir.join("s.journal");
    let cfg = config(Directions::Up, SweepMode::Follow);
    drop(Journal::<4>::open(&path, &cfg.identity(), false, false).unwrap());
    let other = SweepConfig {
        warmup: 151.0,
        ..cfg.clone()
    };
    let e = Journal::<4>::open(&path, &other.identity(), false, false).unwrap_err();
    assert!(
        matches!(e, JournalError::Mismatch { what: "sweep", .. }),
        "{e}"
    );
    assert!(Journal::<4>::open(&path, &other.identity(), true, false).is_ok());
    // A corrupt line in the middle is an error, not silently dropped.
    write_journal(&path, MAGIC, &cfg, "S garbage\nF up 0 1e1 boom E\n");
    let e = Journal::<4>::open(&path, &cfg.identity(), false, false).unwrap_err();
    assert!(
        matches!(
            e,
            JournalError::Corrupt {
                line: 3,
                fault: LineFault::NoEndMarker,
                ..
            }
        ),
        "{e}"
    );
    // A journal of the earlier decimal format is refused with the way out.
    write_journal(
        &path,
        "hunting-sweep-journal v1",
        &cfg,
        "F up 0 1e1 boom E\n",
    );
    let e = Journal::<4>::open(&path, &cfg.identity(), false, false).unwrap_err();
    let text = e.to_string();
    assert!(
        matches!(
            e,
            JournalError::Corrupt {
                line: 1,
                fault: LineFault::OtherFormat { .. },
                ..
            }
        ),
        "{text}"
    );
    assert!(
        text.contains("hunting-sweep-journal v1") && text.contains("--restart"),
        "{text}"
    );
    let missing = dir.join("no-such-folder").join("s.journal");
    let e = Journal::<4>::open(&missing, &cfg.identity(), false, false).unwrap_err();
    assert!(e.to_string().contains("cannot create"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An unknown parameter name is an error before any work.
#[test]
fn unknown_parameter_is_an_error() {
    let cfg = SweepConfig {
        parameter: "speed",
        ..config(Directions::Up, SweepMode::Fresh)
    };
    let e = sweep(&model(), &cfg, None, |_| ControlFlow::Continue(())).unwrap_err();
    assert!(e.to_string().contains("speed"), "{e}");
}

/// The warm-up of a follow-mode chunk ends on the twin of an asymmetric pair displaced towards
/// positive x1 (module docs): in 10.35-10.55 m/s (the two asymmetric orbits of figure 4) every
/// chunk of one speed has a positive mean x1 over its extrema, from x0 and from its mirror
/// image -x0 (which, by the symmetry, leads to the other twin without the choice).
#[test]
fn warm_up_chooses_the_positive_twin() {
    let base = config(Directions::Up, SweepMode::Follow);
    for x0 in [base.x0, base.x0.map(|v| -v)] {
        let cfg = SweepConfig {
            grid: ParameterGrid::new(10.35, 10.55, 3).unwrap(),
            chunk_len: 1,
            x0,
            ..base.clone()
        };
        check_positive_twin(&go(&cfg, None));
    }
}

fn check_positive_twin(out: &SweepOutcome<4>) {
    for r in &out.results {
        assert!(
            matches!(
                r.attractor,
                Some(Attractor::Periodic {
                    symmetric: false,
                    ..
                })
            ),
            "{}: {:?}",
            r.value,
            r.attractor
        );
        let mean: f64 = r.returns().iter().map(|q| q.x[0]).sum::<f64>() / r.returns().len() as f64;
        assert!(mean > 0.0, "{}: mean x1 {mean}", r.value);
    }
}

/// Figure 4 between the reverse period doubling (paper: 10.32 m/s) and the reverse symmetry
/// breaking (paper: 10.59 m/s): sweeping up, the attractor is one of the two asymmetric
/// orbits with one maximum per period from 10.32 to 10.58 m/s and the symmetric orbit from
/// 10.61 m/s, and not yet of period one at 10.28-10.29 m/s. (Our brute-force estimates:
/// period one from 10.3057, symmetric from 10.5994; `hunting sweep --speed 10.0:10.7
/// --points 1400 --direction both`.)
#[test]
fn figure_4_asymmetric_pair_then_symmetric_orbit() {
    let cfg = SweepConfig {
        grid: ParameterGrid::new(10.28, 10.64, 37).unwrap(),
        returns: ReturnOptions::paper(400.0, 60),
        warmup: 600.0,
        chunk_len: 4,
        opts: Options::with_tol(1e-7, 1e-10),
        ..config(Directions::Up, SweepMode::Follow)
    };
    let out = go(&cfg, None);
    for r in &out.results {
        let v = r.value;
        let at = r.attractor.unwrap();
        let period_one = |sym: bool| matches!(at, Attractor::Periodic { returns_per_period: 1, symmetric, .. } if symmetric == sym);
        if (10.32 - 1e-9..=10.58 + 1e-9).contains(&v) {
            assert!(period_one(false), "{v}: {at:?}");
        } else if v >= 10.61 - 1e-9 {
            assert!(period_one(true), "{v}: {at:?}");
        } else if v <= 10.29 + 1e-9 {
            assert!(!period_one(false) && !period_one(true), "{v}: {at:?}");
        }
    }
}

/// The journal's numbers are the `{:x}` digits of the bits, and read back exactly.
#[test]
fn journal_numbers_are_the_hex_digits_of_their_bits() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut values = vec![0.0, -0.0, 1.0, f64::NAN, f64::INFINITY, 5e-324, f64::MAX];
    for _ in 0..10_000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        values.push(f64::from_bits(seed >> (seed % 64)));
    }
    for v in values {
        let mut s = String::new();
        push_bits(&mut s, v);
        assert_eq!(s, format!(" {:x}", v.to_bits()));
        assert_eq!(parse_bits(&s[1..]).unwrap().to_bits(), v.to_bits());
    }
}

/// Units start from the largest speeds down, the passes of one speed in their order.
#[test]
fn units_start_from_the_largest_speeds() {
    let cfg = SweepConfig {
        grid: ParameterGrid::new(10.0, 10.5, 6).unwrap(),
        chunk_len: 4,
        ..config(Directions::Both, SweepMode::Follow)
    };
    let units = cfg.units();
    let started: Vec<(Pass, Vec<usize>)> = start_order(&units)
        .into_iter()
        .map(|u| units[u].clone())
        .collect();
    assert_eq!(
        started,
        vec![
            (Pass::Up, vec![4, 5]),
            (Pass::Down, vec![5, 4, 3, 2]),
            (Pass::Up, vec![0, 1, 2, 3]),
            (Pass::Down, vec![1, 0]),
        ]
    );
}
