//! Tests of the plot functions: files appear in both formats, hold the labels, and bad input
//! gives errors naming the file.

use std::path::{Path, PathBuf};

use super::*;
use crate::FONT_FAMILY;

/// A fresh, empty folder under the system temp dir, unique to this process and test.
fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("hunting-report-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Checks the PNG signature and the IHDR size.
fn check_png(path: &Path, size: (u32, u32)) {
    let b = std::fs::read(path).unwrap();
    assert!(b.len() > 1000, "{}: only {} bytes", path.display(), b.len());
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    assert_eq!((w, h), size);
}

fn svg_text(path: &Path) -> String {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.starts_with("<svg"), "{}", &s[..s.len().min(80)]);
    s
}

fn sine(n: usize) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
    let x = t
        .iter()
        .map(|t| 0.011 * (2.0 * std::f64::consts::PI * t / 1.64).sin())
        .collect();
    (t, x)
}

#[test]
fn time_series_writes_png_and_svg() {
    let dir = scratch("ts");
    let (t, x1) = sine(2000);
    let contacts = [(0.41, 0.011), (1.23, -0.011)];
    let plot = TimeSeriesPlot {
        title: "V = 25 m/s",
        t: &t,
        x1: &x1,
        delta: Some(0.0091),
        contacts: &contacts,
        ..Default::default()
    };
    time_series(dir.join("ts.png"), &plot).unwrap();
    check_png(&dir.join("ts.png"), DEFAULT_SIZE);
    time_series(dir.join("ts.svg"), &plot).unwrap();
    let s = svg_text(&dir.join("ts.svg"));
    assert!(s.contains("time t [s]"));
    assert!(s.contains("lateral displacement x₁ [mm]"));
    assert!(s.contains("V = 25 m/s"));
    assert!(s.contains("flange contact"));
    assert!(s.contains(FONT_FAMILY));
    assert!(s.contains("x₁(t)"));
    let named = TimeSeriesPlot {
        curve_label: "q1(t)",
        ..plot
    };
    time_series(dir.join("q1.svg"), &named).unwrap();
    let s = svg_text(&dir.join("q1.svg"));
    assert!(s.contains("q1(t)") && !s.contains("x₁(t)"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn time_series_rejects_mismatched_lengths() {
    let dir = scratch("ts-bad");
    let plot = TimeSeriesPlot {
        t: &[0.0, 1.0],
        x1: &[0.0],
        ..Default::default()
    };
    let err = time_series(dir.join("x.png"), &plot).unwrap_err();
    assert!(matches!(err, ReportError::InvalidData { .. }), "{err:?}");
    assert!(err.to_string().contains("x.png"));
    assert!(!dir.join("x.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

fn bifurcation_like() -> ScatterPlot {
    // A logistic-map cascade mapped onto speed and amplitude units: a dense band.
    let mut pts = Vec::new();
    for i in 0..200 {
        let r = 3.4 + 0.6 * i as f64 / 199.0;
        let mut z = 0.5;
        for k in 0..300 {
            z = r * z * (1.0 - z);
            if k >= 200 {
                pts.push((10.0 + 0.7 * i as f64 / 199.0, 0.006 + 0.006 * z));
            }
        }
    }
    ScatterPlot {
        title: "amplitude diagram".into(),
        x_label: "speed V [m/s]".into(),
        y_label: "max x₁ [m]".into(),
        series: vec![Series::new("sweep up", pts)],
        hlines: vec![(0.0091, "δ".into())],
        vlines: vec![(10.0504206, "linear critical speed".into())],
        ..Default::default()
    }
}

#[test]
fn scatter_writes_png_and_svg() {
    let dir = scratch("scatter");
    let plot = bifurcation_like();
    scatter(dir.join("s.png"), &plot).unwrap();
    check_png(&dir.join("s.png"), DEFAULT_SIZE);
    scatter(dir.join("s.svg"), &plot).unwrap();
    let s = svg_text(&dir.join("s.svg"));
    assert!(s.contains("speed V [m/s]") && s.contains("max x₁ [mm]"));
    assert!(s.contains("sweep up") && s.contains("linear critical speed"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scatter_draws_each_pixel_once_and_clips() {
    let dir = scratch("dedup");
    let same = vec![(0.5, 0.5); 10_000];
    let outside: Vec<(f64, f64)> = (0..100).map(|i| (2.0 + i as f64, 0.5)).collect();
    let plot = ScatterPlot {
        x_label: "a [m]".into(),
        y_label: "b [m]".into(),
        series: vec![Series::new("", same), Series::new("", outside)],
        x_range: Some((0.0, 1.0)),
        y_range: Some((0.0, 1.0)),
        ..Default::default()
    };
    scatter(dir.join("d.svg"), &plot).unwrap();
    let s = svg_text(&dir.join("d.svg"));
    assert_eq!(s.matches("<circle").count(), 1, "expected one drawn point");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn return_map_with_symbols_and_diagonal() {
    let dir = scratch("rmap");
    let mut z = 0.3f64;
    let mut series: Vec<Series> = (0..3)
        .map(|k| {
            Series::new(format!("I{}", k + 1), vec![])
                .colour(k + 1)
                .marker(Marker::Dot(2))
        })
        .collect();
    for _ in 0..500 {
        let next = 3.9 * z * (1.0 - z);
        series[((z * 3.0) as usize).min(2)].points.push((z, next));
        z = next;
    }
    let plot = ScatterPlot {
        x_label: "x₁ at return n [m]".into(),
        y_label: "x₁ at return n+1 [m]".into(),
        series,
        diagonal: true,
        ..Default::default()
    };
    scatter(dir.join("r.png"), &plot).unwrap();
    check_png(&dir.join("r.png"), DEFAULT_SIZE);
    scatter(dir.join("r.svg"), &plot).unwrap();
    let s = svg_text(&dir.join("r.svg"));
    assert!(s.contains(">\nI1\n") || s.contains("I1"));
    assert!(s.contains("x₁ at return n+1 [m]"));
    let _ = std::fs::remove_dir_all(&dir);
}

fn branch_like() -> BranchPlot {
    let xs: Vec<f64> = (0..60).map(|i| 10.05 + 0.02 * i as f64).collect();
    let stable_pts: Vec<(f64, f64)> = xs
        .iter()
        .map(|&v| (v, 0.004 * (v - 10.04).sqrt()))
        .collect();
    let unstable_pts: Vec<(f64, f64)> = xs
        .iter()
        .map(|&v| (v, 0.0015 * (v - 10.04).sqrt()))
        .collect();
    BranchPlot {
        title: "periodic branches".into(),
        x_label: "speed V [m/s]".into(),
        y_label: "amplitude max |x₁| [m]".into(),
        branches: vec![
            BranchLine {
                label: "symmetric orbits".into(),
                stable: (0..60).map(|i| i > 20).collect(),
                points: stable_pts,
                colour: Colour::Palette(2),
            },
            BranchLine {
                label: "".into(),
                stable: vec![false; 60],
                points: unstable_pts,
                colour: Colour::Palette(1),
            },
        ],
        special: vec![(10.05, 0.0004, "H".into()), (10.47, 0.0026, "SN".into())],
        overlay: (0..50).map(|i| (10.5 + 0.01 * i as f64, 0.0035)).collect(),
        overlay_label: "brute-force sweep".into(),
        ..Default::default()
    }
}

#[test]
fn branches_write_png_and_svg_with_dashes() {
    let dir = scratch("branches");
    let plot = branch_like();
    branches(dir.join("b.png"), &plot).unwrap();
    check_png(&dir.join("b.png"), DEFAULT_SIZE);
    branches(dir.join("b.svg"), &plot).unwrap();
    let s = svg_text(&dir.join("b.svg"));
    assert!(s.contains("speed V [m/s]") && s.contains("amplitude max |x₁| [mm]"));
    assert!(s.contains("unstable") && s.contains("SN") && s.contains("brute-force sweep"));
    // The unstable parts are dashed: many short polylines, far more than the solid runs.
    assert!(s.matches("<polyline").count() > 30);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn branches_reject_mismatched_stability() {
    let dir = scratch("branches-bad");
    let mut plot = branch_like();
    plot.branches[0].stable.pop();
    let err = branches(dir.join("b.svg"), &plot).unwrap_err();
    assert!(err.to_string().contains("stability flags"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn lyapunov_like() -> LinePlot {
    let pts: Vec<(f64, f64)> = (0..30)
        .map(|i| {
            let v = 10.0 + 0.02 * i as f64;
            (v, 0.3 * (v - 10.1).max(0.0) - 0.02)
        })
        .collect();
    let err = vec![0.01; 30];
    LinePlot {
        x_label: "speed V [m/s]".into(),
        y_label: "largest Lyapunov exponent λ₁ [1/s]".into(),
        curves: vec![Curve {
            error: Some(err),
            band: Some(pts.iter().map(|p| (p.1 - 0.02, p.1 + 0.02)).collect()),
            marker: Some(Marker::Dot(3)),
            ..Curve::new("λ₁", pts)
        }],
        hlines: vec![(0.0, "λ = 0".into())],
        ..Default::default()
    }
}

#[test]
fn line_xy_writes_png_and_svg() {
    let dir = scratch("line");
    let plot = lyapunov_like();
    line_xy(dir.join("l.png"), &plot).unwrap();
    check_png(&dir.join("l.png"), DEFAULT_SIZE);
    line_xy(dir.join("l.svg"), &plot).unwrap();
    let s = svg_text(&dir.join("l.svg"));
    assert!(s.contains("largest Lyapunov exponent λ₁ [1/s]"));
    assert!(s.contains("<polygon"), "band not drawn");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn line_xy_rejects_bad_error_bars() {
    let dir = scratch("line-bad");
    let mut plot = lyapunov_like();
    plot.curves[0].error = Some(vec![0.1; 3]);
    assert!(matches!(
        line_xy(dir.join("l.svg"), &plot),
        Err(ReportError::InvalidData { .. })
    ));
    let mut plot = lyapunov_like();
    plot.curves[0].error.as_mut().unwrap()[4] = -1.0;
    assert!(line_xy(dir.join("l.svg"), &plot).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_extension_is_an_error() {
    let dir = scratch("ext");
    for name in ["plot.jpg", "plot", "plot.PNG.txt"] {
        let err = scatter(dir.join(name), &bifurcation_like()).unwrap_err();
        assert!(
            matches!(err, ReportError::UnsupportedExtension { .. }),
            "{name}: {err:?}"
        );
        assert!(err.to_string().contains(name), "{err}");
        assert!(!dir.join(name).exists());
    }
    // Upper-case extensions are accepted.
    scatter(dir.join("plot.SVG"), &bifurcation_like()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unwritable_directory_is_an_error() {
    let dir = scratch("unwritable");
    // A regular file used as a folder cannot hold files, whoever runs the test.
    let blocker = dir.join("not-a-dir");
    std::fs::write(&blocker, b"x").unwrap();
    let missing = dir.join("missing").join("deeper");
    for parent in [&blocker, &missing] {
        for ext in ["png", "svg"] {
            let path = parent.join(format!("fig.{ext}"));
            let err = line_xy(&path, &lyapunov_like()).unwrap_err();
            assert!(matches!(err, ReportError::Io { .. }), "{err:?}");
            assert!(err.to_string().contains(&format!("fig.{ext}")), "{err}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn invalid_range_and_size_are_errors() {
    let dir = scratch("range");
    let mut plot = bifurcation_like();
    plot.x_range = Some((1.0, 1.0));
    assert!(matches!(
        scatter(dir.join("a.svg"), &plot),
        Err(ReportError::InvalidData { .. })
    ));
    let mut plot = bifurcation_like();
    plot.y_range = Some((0.0, f64::NAN));
    assert!(scatter(dir.join("a.svg"), &plot).is_err());
    let mut plot = bifurcation_like();
    plot.size = (0, 800);
    assert!(scatter(dir.join("a.svg"), &plot).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn empty_data_still_makes_a_labelled_plot() {
    let dir = scratch("empty");
    let plot = ScatterPlot {
        x_label: "speed V [m/s]".into(),
        y_label: "max x₁ [m]".into(),
        ..Default::default()
    };
    scatter(dir.join("e.svg"), &plot).unwrap();
    let s = svg_text(&dir.join("e.svg"));
    assert!(s.contains("no data"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn larger_images_scale() {
    let dir = scratch("size");
    let mut plot = bifurcation_like();
    plot.size = (2400, 1600);
    scatter(dir.join("big.png"), &plot).unwrap();
    check_png(&dir.join("big.png"), (2400, 1600));
    let _ = std::fs::remove_dir_all(&dir);
}
