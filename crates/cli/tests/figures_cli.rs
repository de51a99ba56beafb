//! The plot options every plotting command shares (`--x-range`, `--y-range`, `--units`),
//! `sweep --overlap` (up and down by coverage or in two columns), `simulate`'s coordinate plots
//! and phase portraits, the plot warnings (printed once) and
//! the plausibility warnings of models and start states.

mod common;

use common::{fails_with, hunting, temp_in, words};

fn temp(name: &str) -> String {
    temp_in("figures", name).to_string_lossy().into_owned()
}

/// Runs `args`, expects success, returns stderr.
fn ok_stderr<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(args: &[S]) -> String {
    let out = hunting(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{args:?} failed: {err}");
    err
}

#[test]
fn simulate_plots_any_coordinate_and_a_phase_portrait() {
    let plot = temp("coords.png");
    let simulate = |plot: &str, extra: &[&str]| {
        let mut args = words("simulate --speed 12 --duration 2 --plot", &[plot]);
        args.extend(extra.iter().map(|s| s.to_string()));
        ok_stderr(&args)
    };
    simulate(&plot, &["--plot-coords", "x1,x3"]);
    for c in ["x1", "x3"] {
        let p = temp(&format!("coords-{c}.png"));
        assert!(std::path::Path::new(&p).is_file(), "{p} missing");
    }
    let phase = temp("phase.svg");
    simulate(&phase, &["--phase", "x1:x2"]);
    let svg = std::fs::read_to_string(&phase).unwrap();
    assert!(svg.contains("Phase portrait"), "no title");
    assert!(svg.contains("[mm]"), "x1 in mm by default");
    fails_with(
        &["simulate", "--plot", &plot, "--plot-coords", "x9"],
        "unknown coordinate `x9`",
    );
    fails_with(
        &["simulate", "--plot", &plot, "--phase", "x1"],
        "is not A:B",
    );
}

#[test]
fn sweep_draws_up_and_down_by_coverage_or_in_two_columns() {
    let (csv, svg) = (temp("overlap.csv"), temp("overlap.svg"));
    let sweep = |extra: &[&str]| {
        let line = "sweep --speed 12:12.5 --points 2 --transient 2 --record 3 --direction both \
                    --quiet --restart --out";
        let mut args = words(line, &[&csv, "--plot", &svg]);
        args.extend(extra.iter().map(|s| s.to_string()));
        ok_stderr(&args);
        std::fs::read_to_string(&svg).unwrap()
    };
    // By default the legend names the pixels both sweeps reach.
    let coverage = sweep(&[]);
    assert!(coverage.contains("maxima (up and down)"), "no shared entry");
    // Split: each column's legend names its own sweep, and nothing is shared.
    let split = sweep(&["--overlap", "split"]);
    assert!(split.contains("maxima (up)") && split.contains("maxima (down)"));
    assert!(
        !split.contains("up and down"),
        "split names a shared colour"
    );
    fails_with(&["sweep", "--overlap", "olive"], "invalid value 'olive'");
}

#[test]
fn units_m_keeps_metres_and_a_range_without_data_warns_once() {
    let png = temp("empty.png");
    let svg = temp("empty.svg");
    let args = [
        "simulate",
        "--speed",
        "12",
        "--duration",
        "1",
        "--plot",
        &png,
        "--plot",
        &svg,
        "--y-range",
        "1:2",
        "--units",
        "m",
    ];
    let err = ok_stderr(&args);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("holds no data"))
        .collect();
    assert_eq!(lines.len(), 1, "one warning for both files: {err}");
    assert!(lines[0].starts_with("warning: ") && lines[0].contains("empty.svg"));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("[m]") && !text.contains("[mm]"), "--units m");
    fails_with(&["simulate", "--y-range", "2:1"], "needs LO < HI");
}

#[test]
fn plot_and_plausibility_warnings_reach_the_json_summary() {
    let csv = temp("json-warn.csv");
    let png = temp("json-warn.png");
    let out = hunting(&[
        "sweep",
        "--speed",
        "12:12.5",
        "--points",
        "2",
        "--transient",
        "2",
        "--record",
        "3",
        "--quiet",
        "--restart",
        "--out",
        &csv,
        "--plot",
        &png,
        "--y-range",
        "0.5:0.6",
        "--set",
        "mu=1.5",
        "--json",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "sweep failed: {err}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let warnings: Vec<&str> = summary["warnings"]
        .as_array()
        .expect("warnings is an array")
        .iter()
        .filter_map(|w| w.as_str())
        .collect();
    let empty = warnings
        .iter()
        .filter(|w| w.contains("json-warn.png") && w.contains("holds no data"))
        .count();
    assert_eq!(empty, 1, "the empty y range once in {warnings:?}");
    assert!(
        warnings.iter().any(|w| w.contains("mu = 1.5e0")),
        "the implausible mu in {warnings:?}"
    );
    // Said once on stderr as well.
    assert_eq!(err.matches("holds no data").count(), 1, "{err}");
}

#[test]
fn implausible_parameters_and_states_warn_once_and_run() {
    let err = ok_stderr(&[
        "simulate",
        "--duration",
        "0.1",
        "--set",
        "k0=1e12",
        "--set",
        "delta=1e-6",
    ]);
    for name in ["k0 = 1e12", "delta = 1e-6"] {
        let n = err.lines().filter(|l| l.contains(name)).count();
        assert_eq!(n, 1, "{name} once in: {err}");
    }
    assert!(err.contains("the range the model was made for"), "{err}");
    let err = ok_stderr(&["simulate", "--duration", "0.1", "--x0", "x1=1"]);
    assert!(err.contains("state x1 = 1e0 m"), "{err}");
    let err = ok_stderr(&["eigen", "--speed", "10000"]);
    assert!(err.contains("V = 1e4 m/s"), "{err}");
    let err = ok_stderr(&["simulate", "--duration", "0.1"]);
    assert!(
        !err.contains("warning"),
        "the defaults are plausible: {err}"
    );
}

/// Ctrl-C on a long command that cannot resume says so and exits with 130.
#[cfg(unix)]
#[test]
fn an_interrupted_follow_says_what_it_left() {
    let out = temp("interrupted.json");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_hunting"))
        .args(["follow", "--auto", "--to", "50", "--out", &out])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The whole diagram takes far longer than this; the model is built well within it.
    std::thread::sleep(std::time::Duration::from_secs(3));
    let pid = child.id().to_string();
    let kill = std::process::Command::new("kill")
        .args(["-INT", &pid])
        .status();
    assert!(kill.unwrap().success());
    let res = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted: this command cannot resume"),
        "{err}"
    );
    assert!(!std::path::Path::new(&out).exists(), "no output written");
}
