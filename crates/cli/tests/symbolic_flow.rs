//! `hunting symbolic --speed V`: the symbolic dynamics read off the computed return map
//! (Knudsen et al. 1992, section 6) through the real binary, on good and bad input.

use std::process::{Command, Output};

fn hunting(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hunting"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn fails_with(args: &[&str], needle: &str) {
    let out = hunting(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(
        err.contains(needle),
        "{args:?}: expected '{needle}' in: {err}"
    );
}

/// V = 10.125 m/s with 3000 returns: JSON with all five intervals, the paper's A as the
/// covering matrix and the two extra observed transitions (see the library test), and a
/// Markdown file with the comparison. (With 1500 returns the sampled hulls are too short for
/// the 1 % covering tolerance: f(I3) covers 98.3 % of I3.)
#[test]
fn speed_10_125_json_and_markdown() {
    let dir = std::env::temp_dir().join(format!("hunting-symflow-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let md = dir.join("symbolic.md");
    let md_s = md.to_str().unwrap();
    let out = hunting(&[
        "symbolic",
        "--speed",
        "10.125",
        "--points",
        "3000",
        "--transient",
        "500",
        "--json",
        "--markdown",
        md_s,
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let a = &r["analysis"];
    assert_eq!(a["pairs"], 3000);
    assert_eq!(a["partition"]["ordered"], true);
    let t = &a["transitions"];
    assert_eq!(t["covering_equals_paper"], true, "{t}");
    let diffs: Vec<(u64, u64)> = t["observed_differences"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| (d["from"].as_u64().unwrap(), d["to"].as_u64().unwrap()))
        .collect();
    assert_eq!(diffs, vec![(1, 4), (5, 2)], "{t}");
    for s in a["slopes"].as_array().unwrap() {
        assert_eq!(s["sign_ok"], true, "{s}");
    }
    assert_eq!(r["paper"]["rows"][19]["prime_orbits"], "138399030");
    let text = std::fs::read_to_string(&md).unwrap();
    for needle in [
        "## 1. Partition",
        "## 3. Transition matrix",
        "| paper's A | 00001 / 00011 / 11100 / 11111 / 00111 |",
        "## 5. Expansion conditions",
        "| aec | > 1 |",
        "## 7. The differences explained",
    ] {
        assert!(text.contains(needle), "missing '{needle}' in:\n{text}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A periodic attractor (V = 12 m/s, one contact word) has one interval: a clear error. The
/// equilibrium below the Hopf speed has no return map at all. Options of --speed need it.
#[test]
fn bad_input_is_refused_clearly() {
    fails_with(
        &[
            "symbolic",
            "--speed",
            "12",
            "--points",
            "50",
            "--transient",
            "200",
        ],
        "fewer than five intervals",
    );
    fails_with(
        &[
            "symbolic",
            "--speed",
            "12",
            "--points",
            "50",
            "--transient",
            "200",
        ],
        "I4 (50 points)",
    );
    fails_with(
        &[
            "symbolic",
            "--speed",
            "8",
            "--points",
            "50",
            "--transient",
            "100",
        ],
        "equilibrium",
    );
    fails_with(&["symbolic", "--points", "50"], "--speed");
    fails_with(
        &[
            "symbolic",
            "--speed",
            "10.125",
            "--matrix",
            "00001,00011,11100,11111,00111",
        ],
        "cannot be used with",
    );
    fails_with(
        &["symbolic", "--speed", "10.125", "--points", "0"],
        "--points",
    );
}
