//! `hunting symbolic --speed V`: the symbolic dynamics read off the computed return map
//! (Knudsen et al. 1992, section 6) through the real binary, on good and bad input.

mod common;

use common::{fails_with, hunting, words};

/// V = 10.125 m/s with 20000 returns: JSON with all five intervals, the paper's A as the
/// covering matrix and the two extra observed transitions (see the library test), and a
/// Markdown file with the comparison, and the periodic orbits of length <= 2: all of the
/// paper's itineraries found, in the CSV too. (With 1500 returns the sampled hulls are too short for
/// the 1 % covering tolerance: f(I3) covers 98.3 % of I3; with 3000, f(I2) covered 96 % of I4
/// in one run and 100 % in another whose roundings differed.)
#[test]
fn speed_10_125_json_and_markdown() {
    let dir = std::env::temp_dir().join(format!("hunting-symflow-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let md = dir.join("symbolic.md");
    let md_s = md.to_str().unwrap();
    let csv = dir.join("orbits.csv");
    let out = hunting(&words(
        "symbolic --orbits 2 --speed 10.125 --points 20000 --transient 1000 --json --orbits-csv",
        &[csv.to_str().unwrap(), "--markdown", md_s],
    ));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let r: serde_json::Value =
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()["result"].clone();
    let a = &r["analysis"];
    assert_eq!(a["pairs"], 20000);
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
    let counts = r["orbits"]["search"]["counts"].as_array().unwrap();
    assert_eq!(counts.len(), 2);
    for (c, n) in counts.iter().zip([3, 2]) {
        assert_eq!(c["paper_n"], n, "{c}");
        assert_eq!(c["paper_found"], n, "{c}");
    }
    let table = std::fs::read_to_string(&csv).unwrap();
    assert!(
        table.starts_with("itinerary,length,in_computed,in_paper,windows,found,period_s,residual,")
    );
    for it in ["3", "4", "5", "24", "45"] {
        assert!(
            table
                .lines()
                .any(|l| l.starts_with(&format!("{it},")) && l.split(',').nth(5) == Some("1")),
            "itinerary {it} not found in:\n{table}"
        );
    }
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
    let periodic = words("symbolic --speed 12 --points 50 --transient 200", &[]);
    fails_with(&periodic, "fewer than five intervals");
    fails_with(&periodic, "I4 (50 points)");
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
    for k in ["0", "13"] {
        fails_with(
            &["symbolic", "--speed", "10.125", "--orbits", k],
            "itinerary length must lie in 1..=12",
        );
    }
    fails_with(&["symbolic", "--orbits-csv", "x.csv"], "--orbits");
}
