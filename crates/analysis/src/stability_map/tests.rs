//! Tests of the stability map: known cells, determinism across thread counts, resuming from a
//! partial journal, bad input.

use std::io::Write;
use std::path::PathBuf;

use super::*;
use crate::journal::{JournalError, Record};
use crate::sweep::on_threads;
use hunting_models::{Params, Wheelset};

fn model() -> Wheelset {
    Wheelset::new(Params::default()).unwrap()
}

/// A map with the given axes, 150 s transient and 12 maxima (DOP853 at rtol 1e-8, as the CLI).
fn config(speed: ParameterGrid, parameter: &str, values: ParameterGrid) -> MapConfig<4> {
    let delta = Params::default().delta;
    MapConfig {
        speed,
        parameter: parameter.into(),
        values,
        disturbances: [
            Disturbance {
                label: "x1 = 1e-3 m".into(),
                x0: [1e-3, 0.0, 0.0, 0.0],
            },
            Disturbance {
                label: "x1 = 1.5 delta".into(),
                x0: [1.5 * delta, 0.0, 0.0, 0.0],
            },
        ],
        returns: ReturnOptions::paper(150.0, 12),
        method: MethodKind::Dop853,
        opts: Options::with_tol(1e-8, 1e-11),
        rule: ContactRule::flanges(),
        classify: ClassifyOptions {
            floor: 1e-8,
            ..ClassifyOptions::default()
        },
        amplitude_tol: 0.01,
    }
}

/// A 3 x 3 map over V in [9, 10.6] and k2 in [0, 2000] N/m (default 0).
fn tiny() -> MapConfig<4> {
    config(
        ParameterGrid::new(9.0, 10.6, 3).unwrap(),
        "k2",
        ParameterGrid::new(0.0, 2e3, 3).unwrap(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hunting-map-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn go(cfg: &MapConfig<4>, journal: Option<&MapJournal>) -> MapOutcome {
    stability_map(&model(), cfg, journal, |_| ControlFlow::Continue(())).unwrap()
}

#[test]
fn known_cells_at_the_default_parameters() {
    // Below the Hopf speed 10.050 m/s the small disturbance decays; at 10.4 m/s both end on
    // an asymmetric periodic orbit (the paper's figure 4) of period 1.5963 s. (At 10.3 m/s the
    // 300 s record is not yet periodic to 1e-6 at rtol 1e-8 or 1e-10: a slow transient.)
    let cfg = tiny();
    let m = model();
    let j = 0;
    let slow = run_cell(
        &m,
        &config(ParameterGrid::new(9.0, 10.0, 2).unwrap(), "k2", cfg.values),
        0,
        j,
    );
    assert_eq!(slow.speed, 9.0);
    assert_eq!(slow.ends[0].class, CellClass::Trivial, "{slow:?}");
    let mut long = config(ParameterGrid::new(10.4, 11.0, 2).unwrap(), "k2", cfg.values);
    long.returns.transient = 300.0;
    let fast = run_cell(&m, &long, 0, j);
    assert_eq!(fast.speed, 10.4);
    for e in &fast.ends {
        assert_eq!(e.class, CellClass::Asymmetric, "{fast:?}");
        assert!((e.period - 1.5963).abs() < 1e-3, "{fast:?}");
        assert!(e.amplitude > 1e-3 && e.amplitude < 2e-2, "{fast:?}");
    }
}

#[test]
fn same_cells_on_one_and_two_threads() {
    let cfg = tiny();
    let (one, n1) = on_threads(1, || go(&cfg, None)).unwrap();
    let (two, n2) = on_threads(2, || go(&cfg, None)).unwrap();
    assert_eq!((n1, n2), (1, 2));
    assert!(one.complete && two.complete);
    assert_eq!(one.cells.len(), 9);
    // Same bytes: compare the exact journal lines of every cell.
    let lines = |o: &MapOutcome| o.cells.iter().map(Record::format).collect::<Vec<_>>();
    assert_eq!(lines(&one), lines(&two));
    for (k, c) in one.cells.iter().enumerate() {
        assert_eq!((c.i, c.j), cfg.indices(k));
    }
}

#[test]
fn resume_after_a_partial_journal() {
    let cfg = tiny();
    let dir = scratch("resume");
    let path = dir.join("map.journal");
    let id = cfg.identity();
    let full = go(&cfg, None);
    {
        let j = MapJournal::open(&path, &id, true, false).unwrap();
        // Stop after 4 cells (one thread: exactly 4 are computed).
        let (part, _) = on_threads(1, || {
            stability_map(&model(), &cfg, Some(&j), |p| {
                if p.done >= 4 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            })
            .unwrap()
        })
        .unwrap();
        assert!(!part.complete);
        assert_eq!(part.computed, 4);
    }
    // A line cut short by a kill is dropped.
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap();
    f.write_all(b"C 1 2 40").unwrap();
    drop(f);
    let j = MapJournal::open(&path, &id, false, false).unwrap();
    assert_eq!(j.loaded(), 4);
    let rest = go(&cfg, Some(&j));
    assert!(rest.complete);
    assert_eq!((rest.resumed, rest.computed), (4, 5));
    // Exact equality, NaN periods included: the journal lines of every cell.
    let lines = |o: &MapOutcome| o.cells.iter().map(Record::format).collect::<Vec<_>>();
    assert_eq!(lines(&rest), lines(&full));
    // Another configuration refuses the journal.
    let mut other = cfg.clone();
    other.amplitude_tol = 0.02;
    let e = MapJournal::open(&path, &other.identity(), false, false).unwrap_err();
    assert!(
        matches!(e, JournalError::Mismatch { what: "map", .. }),
        "{e}"
    );
    j.remove().unwrap();
    assert!(!path.exists());
}

#[test]
fn journal_lines_read_back_exactly() {
    let c = MapCell {
        i: 3,
        j: 7,
        speed: 10.1,
        value: 1.0 / 3.0,
        ends: [
            CellEnd {
                class: CellClass::Asymmetric,
                amplitude: 5.3e-3,
                period: 0.7,
                returns_per_period: 2,
                failure: None,
            },
            CellEnd::failed(CellFailure::Recorded(
                "parameter `m` = -1 is invalid | bad\nline".into(),
            )),
        ],
        bistable: true,
    };
    let line = c.format();
    let back = MapCell::parse(&line).unwrap();
    assert_eq!(back.ends[0], c.ends[0]);
    assert_eq!(back.ends[1].failure, c.ends[1].failure);
    assert_eq!(
        back.ends[1].message(),
        "parameter `m` = -1 is invalid   bad line"
    );
    assert!(back.ends[1].amplitude.is_nan());
    assert_eq!(
        (back.i, back.j, back.speed, back.value),
        (3, 7, 10.1, 1.0 / 3.0)
    );
    assert!(MapCell::parse(&line[..line.len() - 3]).is_err());
}

#[test]
fn bad_input_is_a_clear_error_or_a_labelled_cell() {
    let m = model();
    let speed = ParameterGrid::new(9.0, 10.0, 2).unwrap();
    // Unknown parameter: an error before any work.
    let cfg = config(speed, "k9", ParameterGrid::new(0.0, 1.0, 2).unwrap());
    let e = stability_map(&m, &cfg, None, |_| ControlFlow::Continue(())).unwrap_err();
    assert!(e.to_string().contains("unknown parameter `k9`"), "{e}");
    // Empty range.
    let e = ParameterGrid::new(1.0, 1.0, 3).unwrap_err();
    assert!(e.to_string().contains("empty"), "{e}");
    // V as the second axis.
    let cfg = config(speed, "V", ParameterGrid::new(1.0, 2.0, 2).unwrap());
    assert!(stability_map(&m, &cfg, None, |_| ControlFlow::Continue(())).is_err());
    // A mass range through zero: the cells with m <= 0 are failed and say why, the others
    // are computed.
    let mut cfg = config(speed, "m", ParameterGrid::new(-1000.0, 1022.0, 2).unwrap());
    cfg.returns.transient = 20.0;
    let out = go(&cfg, None);
    assert!(out.complete);
    for c in &out.cells {
        if c.value < 0.0 {
            assert_eq!(c.ends[0].class, CellClass::Failed);
            assert!(
                matches!(
                    &c.ends[0].failure,
                    Some(CellFailure::Parameters { parameter, .. }) if parameter == "m"
                ),
                "{c:?}"
            );
            assert!(c.ends[0].message().contains("`m`"), "{c:?}");
            assert!(!c.bistable);
        } else {
            assert_ne!(c.ends[0].class, CellClass::Failed, "{c:?}");
        }
    }
    assert_eq!(out.counts(0)[CellClass::Failed as usize], 2);
}
