//! The real `hunting` binary on good and bad input: every bad input gets one clear message on
//! stderr and a non-zero exit, never a panic.

mod common;

use common::{fails_with, hunting, temp_in};

fn temp(name: &str) -> std::path::PathBuf {
    temp_in("cli", name)
}

#[test]
fn unknown_parameter_lists_the_valid_names() {
    fails_with(&["eigen", "--set", "mass=3"], "muN");
    fails_with(&["eigen", "--set", "mass=3"], "mass");
}

#[test]
fn non_finite_and_non_positive_values_are_refused() {
    fails_with(&["eigen", "--set", "m=NaN"], "`m`");
    fails_with(&["eigen", "--set", "m=-1"], "`m`");
    fails_with(&["eigen", "--set", "m"], "=");
    fails_with(&["simulate", "--speed", "0"], "positive");
    fails_with(&["simulate", "--duration=-3"], "positive");
    // A negative number as a separate argument is the option's value, checked as such.
    fails_with(&["simulate", "--duration", "-3"], "positive");
    fails_with(&["hopf", "--tol", "-0.001"], "positive");
    fails_with(&["simulate", "--rtol", "1"], "must be below 1");
    fails_with(&["simulate", "--x0", "1,2,3"], "4 comma-separated");
    fails_with(&["simulate", "--method", "euler"], "verner65");
    fails_with(&["hopf", "--from", "20", "--to", "10"], "below");
    fails_with(&["hopf", "--from", "1", "--to", "5"], "stays stable");
}

/// Inputs that used to hang or abort: a speed so low that the Jacobian overflows (the QR
/// iteration never ends on a NaN), a Hopf tolerance below the spacing of `f64`, a
/// re-orthonormalisation interval below the resolution of the time, and counts whose
/// up-front reservation could not be allocated.
#[test]
fn degenerate_values_end_with_a_message_not_a_hang_or_an_abort() {
    fails_with(&["eigen", "--speed", "1e-308"], "non-finite entry");
    fails_with(&["hopf", "--from", "1e-308"], "the Jacobian at V = 1e-308");
    let o = hunting(&["hopf", "--tol", "1e-300"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && stdout.contains("V = 10.05042"),
        "{stdout}"
    );
    fails_with(
        &[
            "lyapunov",
            "--speed",
            "37",
            "--transient",
            "1",
            "--duration",
            "2",
            "--segments",
            "2",
            "--interval",
            "1e-17",
        ],
        "below the resolution of the time",
    );
    let out = temp("huge.csv");
    let out = out.to_str().unwrap();
    let huge = "4294967297";
    fails_with(
        &["sweep", "--speed", "10:11", "--points", huge, "--out", out],
        "at most 10000000",
    );
    for cmd in ["section", "return-map"] {
        fails_with(
            &[
                cmd,
                "--speed",
                "37",
                "--points",
                huge,
                "--max-steps",
                "50",
                "--out",
                out,
            ],
            "maximum number of steps (50)",
        );
    }
}

/// At a speed so low that the creep terms swamp the slow pair, the eigenvalues near zero are
/// below the backward error of the decomposition: the stability is reported as undecided.
#[test]
fn eigen_reports_undecided_stability_within_the_backward_error() {
    let o = hunting(&["eigen", "--speed", "1e-30"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && stdout.contains("trivial solution undecided"),
        "{stdout}"
    );
    let o = hunting(&["eigen", "--speed", "5"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("|E| about 2.2e-13 1/s")
            && stdout.contains("trivial solution asymptotically stable"),
        "{stdout}"
    );
}

#[test]
fn malformed_toml_reports_the_line() {
    let p = temp("bad.toml");
    std::fs::write(&p, "m = 1022\nk0 = = 3\n").unwrap();
    fails_with(&["params", "--params", p.to_str().unwrap()], "line 2");
    fails_with(
        &["params", "--params", "/nonexistent/x.toml"],
        "cannot read",
    );
}

#[test]
fn unwritable_output_is_a_clear_error() {
    fails_with(
        &[
            "simulate",
            "--duration",
            "1",
            "--out",
            "/nonexistent/dir/ts.csv",
        ],
        "/nonexistent/dir",
    );
}

#[test]
fn params_prints_a_file_that_loads_back_unchanged() {
    let out = hunting(&["params"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("G = ") && text.contains('#'));
    let p = temp("defaults.toml");
    std::fs::write(&p, &text).unwrap();
    let again = hunting(&["params", "--params", p.to_str().unwrap()]);
    assert!(again.status.success());
    assert_eq!(String::from_utf8(again.stdout).unwrap(), text);
}

#[test]
fn simulate_writes_the_csv_with_its_header_and_sidecar() {
    let csv = temp("ts.csv");
    let png = temp("ts.png");
    let out = hunting(&[
        "simulate",
        "--speed",
        "12",
        "--duration",
        "5",
        "--every",
        "0.1",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("t,x1,x2,x3,x4\n"));
    assert_eq!(text.lines().count(), 52);
    let summary: serde_json::Value =
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()["result"].clone();
    assert_eq!(summary["speed"], 12.0);
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    let side = std::fs::read_to_string(csv.with_file_name("ts.csv.json")).unwrap();
    assert!(side.contains("\"rtol\""));
}

#[test]
fn hopf_prints_the_speed_and_period() {
    let out = hunting(&["hopf", "--json"]);
    assert!(out.status.success());
    let h: serde_json::Value =
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()["result"].clone();
    assert!((h["value"].as_f64().unwrap() - 10.0504206).abs() < 1e-6);
    assert!((h["period"].as_f64().unwrap() - 1.6425474).abs() < 1e-6);
}

#[test]
fn symbolic_prints_table_2() {
    let out = hunting(&["symbolic", "--json"]);
    assert!(out.status.success());
    let r: serde_json::Value =
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()["result"].clone();
    let rows = r["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 20);
    assert_eq!(rows[19]["trace"], "2768033284");
    assert_eq!(rows[19]["prime_orbits"], "138399030");
    fails_with(&["symbolic", "--matrix", "01,10,11"], "square");
    fails_with(&["symbolic", "--matrix", "02,11"], "0");
    fails_with(&["symbolic", "--matrix", "00,11"], "row");
}

/// A reader that closes the pipe early (`hunting symbolic --up-to 300 | head -2`) ends the
/// program quietly (SIGPIPE), without a panic message.
#[cfg(unix)]
#[test]
fn closed_pipe_ends_quietly() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_hunting"))
        .args(["symbolic", "--up-to", "300"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The read end is dropped here; the rest of the output goes to a closed pipe.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.trim().is_empty(), "{err}");
}
