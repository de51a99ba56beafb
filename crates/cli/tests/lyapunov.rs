//! `hunting lyapunov` as a real binary: bad input gets one clear message and a non-zero exit;
//! a short single run and a short scan produce the documented outputs.

mod common;

use common::{fails_with, hunting, temp_in};

fn temp(name: &str) -> std::path::PathBuf {
    temp_in("cli-lyap", name)
}

#[test]
fn bad_input_is_refused_clearly() {
    let l = "lyapunov";
    fails_with(&[l, "--speed", "12:12", "--points", "3"], "empty");
    fails_with(&[l, "--speed", "20:10", "--points", "3"], "reversed");
    fails_with(&[l, "--speed", "10:20", "--points", "0"], "0 points");
    fails_with(&[l, "--speed", "10:20", "--points", "1"], "at least 2");
    fails_with(&[l, "--speed", "10:20"], "--points");
    fails_with(&[l, "--speed", "12", "--points", "3"], "A:B");
    fails_with(&[l, "--speed", "0"], "positive");
    fails_with(&[l, "--speed", "ten"], "not a number");
    fails_with(&[l, "--speed", "10:-2", "--points", "3"], "positive");
    fails_with(&[l, "--speed", "12", "--duration", "0"], "positive");
    fails_with(&[l, "--speed", "12", "--duration=-5"], "positive");
    fails_with(&[l, "--speed", "12", "--transient=-1"], "positive");
    fails_with(&[l, "--speed", "12", "--segments", "1"], "segments");
    fails_with(
        &[l, "--speed", "10:11", "--points", "2", "--plot", "x.jpg"],
        ".png or .svg",
    );
    fails_with(
        &[
            l,
            "--speed",
            "10:11",
            "--points",
            "2",
            "--out",
            "/nonexistent/dir/l.csv",
        ],
        "does not exist",
    );
}

#[test]
fn single_speed_json_has_the_checks() {
    let out = hunting(&[
        "lyapunov",
        "--speed",
        "37",
        "--transient",
        "100",
        "--align",
        "10",
        "--duration",
        "200",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()["result"].clone();
    let s = &v["spectrum"];
    let ex: Vec<f64> = s["exponents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(ex.len(), 4);
    assert_eq!(s["stderr"].as_array().unwrap().len(), 4);
    assert!(ex[0] > 0.0, "{ex:?}");
    assert!(s["sum_mismatch"].as_f64().unwrap().abs() < 1e-3);
    assert_eq!(s["zero_index"].as_u64(), Some(1));
    assert_eq!(v["speed"].as_f64(), Some(37.0));

    let text = hunting(&[
        "lyapunov",
        "--speed",
        "37",
        "--transient",
        "50",
        "--duration",
        "50",
    ]);
    assert!(text.status.success());
    let t = String::from_utf8_lossy(&text.stdout);
    assert!(
        t.contains("lambda4") && t.contains("mean divergence") && t.contains("flow direction"),
        "{t}"
    );
}

#[test]
fn scan_writes_csv_and_plot() {
    let csv = temp("lyap.csv");
    let png = temp("lyap.png");
    let out = hunting(&[
        "lyapunov",
        "--speed",
        "12:40",
        "--points",
        "3",
        "--transient",
        "50",
        "--align",
        "10",
        "--duration",
        "50",
        "--segments",
        "5",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "speed,lambda1,lambda2,lambda3,lambda4,stderr1,stderr2,stderr3,stderr4,mean_divergence,message"
    );
    let speeds: Vec<f64> = lines
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(speeds, vec![12.0, 26.0, 40.0]);
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    assert!(csv.with_file_name("lyap.csv.json").exists());
}
