//! `hunting critical` on good and bad input.

mod common;

use common::{fails_with, hunting};

#[test]
fn bad_input_is_reported() {
    fails_with(&["critical", "--set", "nope=1"], "unknown parameter");
    fails_with(&["critical", "--set", "m=-1"], "invalid");
    fails_with(&["critical", "--to", "5"], "no Hopf point");
    fails_with(&["critical", "--from", "30", "--to", "20"], "--from");
    fails_with(&["critical", "--rates", "0.01"], "--rates");
    fails_with(&["critical", "--floor", "20"], "floor");
}

#[test]
fn k2_1e5_json() {
    let o = hunting(&[
        "critical",
        "--set",
        "k2=1e5",
        "--json",
        "--search-duration",
        "300",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["result"].clone();
    assert_eq!(v["criticality"], "supercritical");
    assert_eq!(v["nonlinear"]["method"], "fold");
    let vnl = v["nonlinear"]["speed"].as_f64().unwrap();
    assert!((vnl - 26.209417).abs() < 1e-5, "{vnl}");
    assert_eq!(v["search"]["confirms"], true);
    let ramp = v["ramp"]["runs"].as_array().unwrap();
    assert_eq!(ramp.len(), 2);
    // The ramp's speeds lie below V_NL, the faster ramp lower.
    let v1 = ramp[0]["speed"].as_f64().unwrap();
    let v2 = ramp[1]["speed"].as_f64().unwrap();
    assert!(v1 < v2 && v2 < vnl, "{v1} {v2} {vnl}");
}

#[test]
fn two_parameter_mode_writes_the_curves() {
    let dir = common::temp_in("critical", "k2");
    let plot = dir.join("k2.svg");
    let o = hunting(&common::words(
        "critical --vary k2=0:1e5 --at 1e3,1e4 --samples 3 --csv",
        &[dir.to_str().unwrap(), "--plot", plot.to_str().unwrap()],
    ));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("k2 = 1e3: V_L = 10.2601097"), "{text}");
    let csv = std::fs::read_to_string(dir.join("hopf_curve.csv")).unwrap();
    assert!(csv.lines().count() > 200, "{csv}");
    let nl = std::fs::read_to_string(dir.join("nonlinear.csv")).unwrap();
    assert_eq!(
        nl.lines().filter(|l| !l.starts_with('#')).count(),
        4,
        "{nl}"
    );
    assert!(plot.exists());
    // The samples at 0, 5e4 and 1e5 N/m are super-, sub- and supercritical: both changes of
    // the criticality are located between them (near 3.14e4 and 5.18e4 N/m).
    let changes: Vec<f64> = std::fs::read_to_string(dir.join("codim2.csv"))
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("1,"))
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(changes.len(), 2, "{changes:?}");
    assert!((changes[0] - 3.1425e4).abs() < 20.0, "{changes:?}");
    assert!((changes[1] - 5.1798e4).abs() < 20.0, "{changes:?}");
    assert_eq!(
        text.matches("criticality change of the Hopf point").count(),
        2,
        "{text}"
    );
    // The symmetry-breaking and grazing curves of the branches are continued and written.
    for f in ["symmetry_breaking_curve.csv", "grazing_curve.csv"] {
        let c = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(
            c.lines().filter(|l| !l.starts_with('#')).count() > 3,
            "{f}: {c}"
        );
    }
    // Bad input: the parameter name, the range, a --plot without --vary.
    fails_with(&["critical", "--vary", "k9=0:1"], "unknown parameter");
    fails_with(&["critical", "--vary", "k2=1:0"], "must increase");
    fails_with(&["critical", "--vary", "m=-1:10"], "invalid");
    fails_with(&["critical", "--plot", "x.png"], "--vary");
    // A range in which V_L leaves for infinite speed: partial results, non-zero exit.
    fails_with(
        &["critical", "--vary", "k2=1e5:1e6", "--samples", "0"],
        "infinite speed",
    );
}
