//! Renders one example of each plot kind of `hunting-report` from synthetic data (maps and
//! closed-form curves shaped like the paper's figures, not wheelset results), as PNG and SVG,
//! for looking at the styling:
//!
//! ```text
//! cargo run -p hunting-report --example gallery -- /tmp/report-examples
//! ```

use std::f64::consts::PI;
use std::path::PathBuf;

use hunting_report::plot::{
    BranchLine, BranchPlot, Colour, Curve, LinePlot, Marker, ScatterPlot, Series, SweepPair,
    TimeSeriesPlot, branches, line_xy, scatter, time_series,
};

const DELTA: f64 = 0.0091;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "/tmp/report-examples".into()),
    );
    std::fs::create_dir_all(&dir)?;
    for ext in ["png", "svg"] {
        let out = |name: &str| dir.join(format!("{name}.{ext}"));
        time_series_example(&out)?;
        amplitude_example(&out)?;
        section_example(&out)?;
        return_map_example(&out)?;
        continuation_example(&out)?;
        lyapunov_example(&out)?;
        hysteresis_and_families(&out)?;
    }
    println!("wrote examples to {}", dir.display());
    Ok(())
}

/// Time series: a sine of period 1.64 s whose peaks are flattened beyond the flange.
fn time_series_example(out: &dyn Fn(&str) -> PathBuf) -> Result<(), Box<dyn std::error::Error>> {
    let t: Vec<f64> = (0..4000).map(|i| i as f64 * 0.0025).collect();
    let x1: Vec<f64> = t
        .iter()
        .map(|&t| {
            let x = 0.0115 * (2.0 * PI * t / 1.6425).sin() + 0.0008 * (6.0 * PI * t / 1.6425).sin();
            if x.abs() > DELTA {
                x.signum() * (DELTA + 0.25 * (x.abs() - DELTA))
            } else {
                x
            }
        })
        .collect();
    let contacts: Vec<(f64, f64)> = (1..t.len() - 1)
        .filter(|&i| {
            x1[i].abs() > DELTA && x1[i].abs() >= x1[i - 1].abs() && x1[i].abs() >= x1[i + 1].abs()
        })
        .map(|i| (t[i], x1[i]))
        .collect();
    time_series(
        out("time-series"),
        &TimeSeriesPlot {
            title: "x₁(t) at V = 25 m/s (synthetic)",
            t: &t,
            x1: &x1,
            delta: Some(DELTA),
            contacts: &contacts,
            ..Default::default()
        },
    )?;
    Ok(())
}

/// Amplitude diagram: 1400 speeds x 300 returns of a logistic cascade.
fn amplitude_example(out: &dyn Fn(&str) -> PathBuf) -> Result<(), Box<dyn std::error::Error>> {
    let mut pts = Vec::with_capacity(420_000);
    for i in 0..1400 {
        let v = 10.0 + 0.7 * i as f64 / 1399.0;
        if v < 10.0504 {
            pts.push((v, 0.0));
            continue;
        }
        let r = 2.9 + 1.1 * ((v - 10.0504) / 0.65).min(1.0);
        let mut z = 0.4;
        for k in 0..600 {
            z = r * z * (1.0 - z);
            if k >= 300 {
                pts.push((v, 0.003 + 0.008 * z));
            }
        }
    }
    scatter(
        out("amplitude"),
        &ScatterPlot {
            title: "amplitude diagram (synthetic)".into(),
            x_label: "speed V [m/s]".into(),
            y_label: "max x₁ at x₂ = 0 [m]".into(),
            series: vec![Series::new("", pts).marker(Marker::Pixel)],
            hlines: vec![(DELTA, "δ = 9.1 mm".into())],
            vlines: vec![(10.0504206, "linear critical speed".into())],
            ..Default::default()
        },
    )?;
    Ok(())
}

/// Poincare section: a Henon attractor and its mirror image.
fn section_example(out: &dyn Fn(&str) -> PathBuf) -> Result<(), Box<dyn std::error::Error>> {
    let (mut a, mut b) = (0.1f64, 0.1f64);
    let mut up = Vec::new();
    for k in 0..20_000 {
        let (na, nb) = (1.0 - 1.4 * a * a + b, 0.3 * a);
        a = na;
        b = nb;
        if k > 100 {
            up.push((0.008 * a, 0.004 * b));
        }
    }
    let down: Vec<(f64, f64)> = up.iter().map(|p| (-p.0, -p.1)).collect();
    scatter(
        out("section"),
        &ScatterPlot {
            title: "Poincaré section x₂ = 0 (synthetic)".into(),
            x_label: "x₁ [m]".into(),
            y_label: "x₃ [rad]".into(),
            series: vec![
                Series::new("x₂ decreasing", up).colour(0),
                Series::new("x₂ increasing", down).colour(2),
            ],
            vlines: vec![(DELTA, "δ".into()), (-DELTA, "−δ".into())],
            ..Default::default()
        },
    )?;
    Ok(())
}

/// Return map of the logistic map, coloured by five intervals.
fn return_map_example(out: &dyn Fn(&str) -> PathBuf) -> Result<(), Box<dyn std::error::Error>> {
    let mut series: Vec<Series> = (0..5)
        .map(|k| {
            Series::new(format!("I{}", k + 1), vec![])
                .colour(k + 1)
                .marker(Marker::Dot(2))
        })
        .collect();
    let mut z = 0.3f64;
    for _ in 0..3000 {
        let next = 3.95 * z * (1.0 - z);
        series[((z * 5.0) as usize).min(4)]
            .points
            .push((0.012 * z, 0.012 * next));
        z = next;
    }
    scatter(
        out("return-map"),
        &ScatterPlot {
            title: "first return map (synthetic)".into(),
            x_label: "x₁ at return n [m]".into(),
            y_label: "x₁ at return n+1 [m]".into(),
            series,
            diagonal: true,
            legend: hunting_report::plot::Legend::UpperLeft,
            ..Default::default()
        },
    )?;
    Ok(())
}

/// Continuation diagram: subcritical Hopf, fold, period doubling.
fn continuation_example(out: &dyn Fn(&str) -> PathBuf) -> Result<(), Box<dyn std::error::Error>> {
    let amp: Vec<f64> = (0..=160).map(|i| 0.008 * i as f64 / 160.0).collect();
    let speed = |a: f64| {
        let u = a / 0.004;
        10.0504 - 0.4 * u * u + 0.2 * u.powi(4)
    };
    let periodic: Vec<(f64, f64)> = amp.iter().map(|&a| (speed(a), a)).collect();
    let stable: Vec<bool> = amp.iter().map(|&a| a > 0.004 && a < 0.007).collect();
    let trivial: Vec<(f64, f64)> = (0..=40).map(|i| (9.8 + 0.05 * i as f64, 0.0)).collect();
    let trivial_stable = trivial.iter().map(|p| p.0 < 10.0504).collect();
    let overlay: Vec<(f64, f64)> = (0..120)
        .map(|i| {
            let a = 0.0042 + 0.0028 * i as f64 / 119.0;
            (speed(a), a + 0.00004 * (i as f64 * 1.7).sin())
        })
        .collect();
    branches(
        out("branches"),
        &BranchPlot {
            title: "periodic branches (synthetic)".into(),
            x_label: "speed V [m/s]".into(),
            y_label: "amplitude max |x₁| [m]".into(),
            branches: vec![
                BranchLine {
                    label: "trivial solution".into(),
                    points: trivial,
                    stable: trivial_stable,
                    colour: Colour::Palette(0),
                },
                BranchLine {
                    label: "symmetric periodic orbits".into(),
                    points: periodic,
                    stable,
                    colour: Colour::Palette(2),
                },
            ],
            special: vec![
                (10.0504, 0.0, "H".into()),
                (speed(0.004), 0.004, "SN".into()),
                (speed(0.007), 0.007, "PD".into()),
            ],
            overlay,
            overlay_label: "brute-force sweep".into(),
            hlines: vec![(DELTA, "δ".into())],
            ..Default::default()
        },
    )?;
    Ok(())
}

/// Largest Lyapunov exponent with error bars and a band.
fn lyapunov_example(out: &dyn Fn(&str) -> PathBuf) -> Result<(), Box<dyn std::error::Error>> {
    let lyap: Vec<(f64, f64)> = (0..60)
        .map(|i| {
            let v = 10.0 + 0.7 * i as f64 / 59.0;
            let l = if v < 10.3 {
                -0.15 + 0.4 * (v - 10.0)
            } else {
                0.05 + 0.1 * (v * 9.0).sin().abs()
            };
            (v, l)
        })
        .collect();
    let err: Vec<f64> = lyap.iter().map(|p| 0.01 + 0.03 * p.1.max(0.0)).collect();
    let band: Vec<(f64, f64)> = lyap
        .iter()
        .zip(&err)
        .map(|(p, e)| (p.1 - 2.0 * e, p.1 + 2.0 * e))
        .collect();
    line_xy(
        out("lyapunov"),
        &LinePlot {
            title: "largest Lyapunov exponent (synthetic)".into(),
            x_label: "speed V [m/s]".into(),
            y_label: "λ₁ [1/s]".into(),
            curves: vec![Curve {
                marker: Some(Marker::Dot(3)),
                error: Some(err),
                band: Some(band),
                band_label: "± 2σ over 8 runs".into(),
                ..Curve::new("λ₁ (mean of 8 runs)", lyap)
            }],
            hlines: vec![(0.0, "λ = 0".into())],
            legend: hunting_report::plot::Legend::UpperLeft,
            ..Default::default()
        },
    )?;
    Ok(())
}

/// An up and a down sweep that coincide except in a hysteresis loop (as a pair: dark grey where
/// both reach a pixel, each sweep's colour in the loop), and a follow diagram with branch families and a cluster of special points
/// near the flange (a zoomed panel, labels placed without overlap).
fn hysteresis_and_families(
    out: &dyn Fn(&str) -> PathBuf,
) -> Result<(), Box<dyn std::error::Error>> {
    let amplitude = |v: f64, up: bool| {
        let hunting = if up { v > 10.6 } else { v > 10.2 };
        if hunting {
            0.0088 + 0.0004 * (v - 10.0)
        } else {
            0.0
        }
    };
    let sweep = |up: bool| -> Vec<(f64, f64)> {
        (0..=100)
            .flat_map(|i| {
                let v = 10.0 + 0.01 * i as f64;
                (0..5).map(move |k| (v, amplitude(v, up) + 1e-5 * k as f64))
            })
            .collect()
    };
    let warnings = scatter(
        out("hysteresis"),
        &ScatterPlot {
            title: "up and down sweeps (synthetic)".into(),
            x_label: "speed V [m/s]".into(),
            y_label: "x₁ at the maxima [m]".into(),
            series: vec![
                Series::new("maxima (up)", sweep(true)).colour(2),
                Series::new("maxima (down)", sweep(false)).colour(1),
            ],
            hlines: vec![(DELTA, "δ (flange)".into())],
            pairs: vec![SweepPair::new(0, 1, "maxima (up and down)")],
            ..Default::default()
        },
    )?;
    for w in warnings {
        println!("hysteresis: {w}");
    }
    let arc = |v0: f64, a0: f64, slope: f64| -> Vec<(f64, f64)> {
        (0..=40)
            .map(|i| (v0 + 0.01 * i as f64, a0 + slope * i as f64))
            .collect()
    };
    let line = |points: Vec<(f64, f64)>, colour: usize| BranchLine {
        label: String::new(),
        stable: (0..points.len()).map(|i| i % 20 < 12).collect(),
        points,
        colour: Colour::Palette(colour),
    };
    let rise: Vec<(f64, f64)> = (0..=30).map(|i| (10.04, 0.0003 * i as f64)).collect();
    let plot = BranchPlot {
        title: "branch families (synthetic)".into(),
        x_label: "speed V [m/s]".into(),
        y_label: "amplitude max x₁ [m]".into(),
        branches: vec![
            line(rise, 0),
            line(arc(10.04, 0.0090, 2e-6), 0),
            line(arc(10.1, 0.0091, 3e-6), 2),
            line(arc(10.1, 0.0091, -2e-6), 2),
            line(arc(10.2, 0.00915, 1e-6), 3),
        ],
        families: [
            "symmetric",
            "symmetric",
            "asymmetric",
            "asymmetric",
            "period 2",
        ]
        .map(String::from)
        .to_vec(),
        special: vec![
            (10.04, 0.0, "H".into()),
            (10.04, 0.0090, "SN".into()),
            (10.1, 0.0091, "PD".into()),
            (10.1, 0.00911, "LP".into()),
            (10.2, 0.00915, "PD".into()),
            (10.2, 0.00912, "G".into()),
        ],
        hlines: vec![(DELTA, "δ".into())],
        ..Default::default()
    };
    for w in branches(out("families"), &plot)? {
        println!("families: {w}");
    }
    Ok(())
}
