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
