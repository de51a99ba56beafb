//! `hunting follow` on good and bad input: clear messages and non-zero exits on bad input,
//! the first branch with its special points on good input.

mod common;

use common::{fails_with, hunting, temp_in};

fn temp(name: &str) -> std::path::PathBuf {
    temp_in("follow", name)
}

#[test]
fn bad_input_is_reported() {
    let out = temp("x.json");
    let out = out.to_str().unwrap();
    // No Hopf point above 12 m/s (the trivial solution is already unstable there).
    fails_with(&["follow", "--speed", "12", "--out", out], "no Hopf point");
    fails_with(
        &["follow", "--from", "orbit", "--out", out],
        "needs --speed",
    );
    fails_with(
        &["follow", "--from", "nowhere", "--out", out],
        "choose hopf or orbit",
    );
    fails_with(&["follow", "--segments", "0", "--out", out], "--segments");
    fails_with(
        &["follow", "--auto", "--seeds", "1:x:2", "--out", out],
        "grid",
    );
    fails_with(&["follow", "--threads", "0", "--out", out], "--threads");
    fails_with(
        &["follow", "--auto", "--gap-spacing=-1", "--out", out],
        "--gap-spacing",
    );
}

#[test]
fn first_branch_to_the_grazing() {
    let out = temp("first.json");
    let csv = temp("csv");
    let o = hunting(&[
        "follow",
        "--to",
        "10.057",
        "--out",
        out.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let special = v["special"].as_array().unwrap();
    let kinds: Vec<&str> = special
        .iter()
        .map(|s| s["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds[0], "hopf");
    assert_eq!(special[0]["supercritical"], true);
    assert!(
        kinds.contains(&"grazing") && kinds.contains(&"symmetry-breaking"),
        "{kinds:?}"
    );
    assert!(csv.join("branch_00.csv").exists() && csv.join("special.csv").exists());
    assert!(std::path::Path::new(&format!("{}.json", out.display())).exists());
}

/// The whole diagram, unattended (no hand-chosen seed): the paper's narrow window 14.33-14.38
/// (a pitchfork at 14.33 and a fold at 14.38 on orbits of about 4.05 s) lies inside a chaotic
/// stretch that the coarse seed grid (1 m/s) misses; the searches in the gaps of the stable
/// coverage must find it, and the rest of the paper's points must be there too. Long (about
/// 20-40 s in release): `cargo test --release -p hunting-cli --test follow -- --ignored`.
#[test]
#[ignore]
fn unattended_diagram_finds_the_narrow_window() {
    let out = temp("auto.json");
    let o = hunting(&[
        "follow",
        "--auto",
        "--to",
        "50",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let special = v["special"].as_array().unwrap();
    let found = |kinds: &[&str], lo: f64, hi: f64| {
        special.iter().any(|s| {
            let sp = s["speed"].as_f64().unwrap();
            kinds.contains(&s["kind"].as_str().unwrap())
                && sp > lo
                && sp < hi
                && s["bracket"].as_f64().unwrap() < 1e-4
        })
    };
    // The paper's points, each within its printed precision (0.01 m/s), 10.32 excepted
    // (ours 10.303, see docs/validation.md).
    for (kinds, value) in [
        (&["hopf"][..], 10.05),
        (&["grazing"][..], 10.056),
        (&["symmetry-breaking"][..], 10.59),
        (&["symmetry-breaking", "fold", "branch-point"][..], 14.33),
        (&["fold", "symmetry-breaking", "branch-point"][..], 14.38),
        (&["period-doubling"][..], 14.83),
        (&["symmetry-breaking"][..], 17.23),
        (&["fold"][..], 35.20),
        (&["period-doubling"][..], 39.78),
        (&["fold"][..], 40.58),
    ] {
        assert!(
            found(kinds, value - 0.01, value + 0.01),
            "no {kinds:?} near {value}"
        );
    }
    // The window was reached from a seed of the gap searches, not from a given speed.
    let branches = v["branches"].as_array().unwrap();
    assert!(branches.iter().any(|b| {
        let o = b["origin"].as_str().unwrap();
        let p0 = b["points"][0]["speed"].as_f64().unwrap();
        o.starts_with("seed at") && p0 > 14.32 && p0 < 14.38
    }));
}
