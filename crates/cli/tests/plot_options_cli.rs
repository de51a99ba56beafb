//! The plot options of `hunting map` (`--x-range`, `--y-range`, `--units`, as every plotting
//! command has them) and of `hunting reproduce` (`--units` for every figure, the ranges per
//! figure as FIG=LO:HI, checked before any stage runs).

mod common;

use std::path::PathBuf;

/// A fresh folder under the system temp dir, unique to this process and test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hunting-plot-opts-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn map_takes_the_plot_ranges_and_warns_of_an_empty_one() {
    let d = scratch("map");
    let out = d.join("m");
    let o = out.to_str().unwrap();
    let tiny = [
        "map",
        "--speed",
        "10:11",
        "--points",
        "2",
        "--vary",
        "k2=0:1e5",
        "--vary-points",
        "2",
        "--transient",
        "0.1",
        "--window",
        "2",
        "--quiet",
        "--out",
        o,
    ];
    let mut args = tiny.to_vec();
    args.extend(["--x-range", "10.2:10.8", "--units", "mm"]);
    let r = common::hunting(&args);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(out.join("map.png").exists());
    assert!(!err.contains("holds no data"), "{err}");
    // A speed range beside the map's cells: the plot is empty, and says so.
    let mut args = tiny.to_vec();
    args.extend(["--x-range", "20:30"]);
    let r = common::hunting(&args);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(err.contains("x range (20, 30) holds no data"), "{err}");
}

#[test]
fn reproduce_checks_its_figure_ranges_before_any_stage() {
    let d = scratch("reproduce");
    let out = d.join("report");
    let o = out.to_str().unwrap();
    for (option, value, needle) in [
        (
            "--y-range",
            "fig99=0:1",
            "no figure fig99; the figures are fig05",
        ),
        (
            "--x-range",
            "hopf=0:1",
            "the command of hopf takes no --x-range",
        ),
        ("--y-range", "fig07", "is not FIG=LO:HI"),
        ("--y-range", "fig07=2:1", "needs LO < HI"),
    ] {
        common::fails_with(&["reproduce", "--quick", "--out", o, option, value], needle);
    }
    assert!(
        !out.exists(),
        "the report folder was made before the options were checked"
    );
}
