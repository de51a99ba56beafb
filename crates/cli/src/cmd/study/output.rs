//! The outputs of a study, every one a function of the complete set of rows alone (so the
//! merged parts of a split run give the same bytes as one run): `samples.csv` (the rows in
//! index order), `summary.json` (the spec and the results), `summary.md`, `sobol.csv` (the
//! indices with their bootstrap intervals, Saltelli's design) and SVG figures of the main
//! quantity (`V_NL` when computed, else the first): its histogram, its Sobol indices as bars
//! with whiskers, and its scatter against each parameter. Nothing in them depends on the
//! machine, the time or the split.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use hunting_analysis::study::estimate::Summary;
use hunting_analysis::study::rows::{Row, rows_csv};
use hunting_analysis::study::spec::{Quantity, StudySpec};
use hunting_analysis::study::{QuantityResult, StudyResults, analyse};
use hunting_report::plot::{
    Colour, Curve, LinePlot, Marker, ScatterPlot, Series, line_xy, scatter,
};
use hunting_report::write::{atomic_write, json_pretty};
use serde::Serialize;

/// `summary.json`.
#[derive(Serialize)]
struct SummaryFile<'a> {
    spec: &'a StudySpec,
    results: &'a StudyResults,
}

/// Writes every output of the complete `rows` into `dir`; returns the text summary.
///
/// # Errors
/// Rows that do not cover the design exactly once (the missing and duplicated indices are
/// named), an unwritable folder.
pub fn finish(spec: &StudySpec, mut rows: Vec<Row>, dir: &Path, title: &str) -> Result<String> {
    let results = analyse(spec, &mut rows)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    atomic_write(&dir.join("samples.csv"), rows_csv(spec, &rows).as_bytes())?;
    json_pretty(
        dir.join("summary.json"),
        &SummaryFile {
            spec,
            results: &results,
        },
    )?;
    let md = markdown(spec, &results, title);
    atomic_write(&dir.join("summary.md"), md.as_bytes())?;
    if let Some(csv) = sobol_csv(spec, &results) {
        atomic_write(&dir.join("sobol.csv"), csv.as_bytes())?;
    }
    figures(spec, &rows, &results, dir)?;
    Ok(md)
}

/// The main quantity: `V_NL` when computed, else the first.
fn main_quantity(spec: &StudySpec) -> usize {
    spec.quantities
        .iter()
        .position(|q| *q == Quantity::NonlinearSpeed)
        .unwrap_or(0)
}

fn summary_line(q: Quantity, s: &Summary) -> String {
    let quant: Vec<String> = s
        .quantiles
        .iter()
        .map(|(p, v)| format!("Q{:.0}% {v:.6}", 100.0 * p))
        .collect();
    format!(
        "| {} [{}] | {} | {:.6} ± {:.1e} | {:.6} | {:.6} | {:.6} | {} |",
        q.name(),
        q.unit(),
        s.count,
        s.mean,
        s.mean_error,
        s.sd,
        s.min,
        s.max,
        quant.join(", ")
    )
}

/// `summary.md`: counts, the statistics of every quantity and the Sobol indices.
fn markdown(spec: &StudySpec, r: &StudyResults, title: &str) -> String {
    let mut s = format!("# Parameter study: {title}\n\n");
    let _ = writeln!(
        s,
        "Parameters: {}. {} evaluations: {} computed ({} with a remark), {} failed (see samples.csv). Spec fingerprint {}.\n",
        spec.names().join(", "),
        r.evaluations,
        r.ok,
        r.noted,
        r.failed,
        r.fingerprint
    );
    s.push_str("| quantity | n | mean ± standard error | sd | min | max | quantiles |\n|---|---|---|---|---|---|---|\n");
    for q in &r.quantities {
        match &q.summary {
            Some(sm) => s.push_str(&summary_line(q.quantity, sm)),
            None => {
                let _ = write!(s, "| {} | 0 | | | | | |", q.quantity.name());
            }
        }
        s.push('\n');
    }
    for q in r.quantities.iter().filter(|q| q.sobol.is_some()) {
        let _ = write!(
            s,
            "\nSobol indices of {} ({} base rows, {} bootstrap resamples, {:.0} % intervals):\n\n| parameter | first order S_i | total S_Ti |\n|---|---|---|\n",
            q.quantity.name(),
            q.sobol_rows,
            spec.statistics.bootstrap,
            100.0 * spec.statistics.confidence
        );
        for (name, i) in spec.names().iter().zip(q.sobol.iter().flatten()) {
            let _ = writeln!(
                s,
                "| {name} | {:.4} [{:.4}, {:.4}] | {:.4} [{:.4}, {:.4}] |",
                i.first, i.first_ci.0, i.first_ci.1, i.total, i.total_ci.0, i.total_ci.1
            );
        }
    }
    s
}

/// `sobol.csv`, when any quantity has indices.
fn sobol_csv(spec: &StudySpec, r: &StudyResults) -> Option<String> {
    let with: Vec<&QuantityResult> = r.quantities.iter().filter(|q| q.sobol.is_some()).collect();
    if with.is_empty() {
        return None;
    }
    let mut s = String::from(
        "quantity,parameter,S1,S1_low,S1_high,ST,ST_low,ST_high,base_rows,bootstrap,confidence\n",
    );
    for q in with {
        for (name, i) in spec.names().iter().zip(q.sobol.iter().flatten()) {
            let _ = writeln!(
                s,
                "{},{name},{:e},{:e},{:e},{:e},{:e},{:e},{},{},{:e}",
                q.quantity.name(),
                i.first,
                i.first_ci.0,
                i.first_ci.1,
                i.total,
                i.total_ci.0,
                i.total_ci.1,
                q.sobol_rows,
                spec.statistics.bootstrap,
                spec.statistics.confidence
            );
        }
    }
    Some(s)
}

/// The figures of the main quantity.
fn figures(spec: &StudySpec, rows: &[Row], r: &StudyResults, dir: &Path) -> Result<()> {
    let k = main_quantity(spec);
    let q = spec.quantities[k];
    let label = format!("{} [{}]", q.name(), q.unit());
    let values: Vec<f64> = rows
        .iter()
        .map(|r| r.values[k])
        .filter(|v| v.is_finite())
        .collect();
    if let Some(curve) = histogram(&values) {
        let p = LinePlot {
            title: format!("Distribution of {} ({} samples)", q.name(), values.len()),
            x_label: label.clone(),
            y_label: "samples per bin".into(),
            curves: vec![curve],
            ..LinePlot::default()
        };
        line_xy(dir.join(format!("histogram-{}.svg", q.name())), &p)?;
    }
    if let Some(idx) = &r.quantities[k].sobol {
        let p = LinePlot {
            title: format!(
                "Sobol indices of {} (parameters: {})",
                q.name(),
                spec.names()
                    .iter()
                    .enumerate()
                    .map(|(i, n)| format!("{} = {n}", i + 1))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            x_label: "parameter".into(),
            y_label: "index".into(),
            curves: bars(
                idx.iter()
                    .map(|i| (i.first, i.first_ci, i.total, i.total_ci)),
            ),
            x_range: Some((0.5, idx.len() as f64 + 0.5)),
            ..LinePlot::default()
        };
        line_xy(dir.join(format!("sobol-{}.svg", q.name())), &p)?;
    }
    for (j, name) in spec.names().iter().enumerate() {
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.x[j], r.values[k])).collect();
        let p = ScatterPlot {
            title: format!("{} against {name}", q.name()),
            x_label: (*name).to_string(),
            y_label: label.clone(),
            series: vec![Series::new("", pts).marker(Marker::Dot(3))],
            ..ScatterPlot::default()
        };
        scatter(dir.join(format!("scatter-{}-{name}.svg", q.name())), &p)?;
    }
    Ok(())
}

/// The histogram of `v` as a step line over `clamp(sqrt n, 5, 50)` equal bins.
fn histogram(v: &[f64]) -> Option<Curve> {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if v.is_empty() {
        return None;
    }
    let bins = ((v.len() as f64).sqrt().ceil() as usize).clamp(5, 50);
    let width = if hi > lo {
        (hi - lo) / bins as f64
    } else {
        lo.abs().max(1.0) * 1e-3
    };
    let mut count = vec![0usize; bins];
    for &x in v {
        count[(((x - lo) / width) as usize).min(bins - 1)] += 1;
    }
    let mut pts = vec![(lo, 0.0)];
    for (b, &c) in count.iter().enumerate() {
        let e = lo + b as f64 * width;
        pts.push((e, c as f64));
        pts.push((e + width, c as f64));
    }
    pts.push((lo + bins as f64 * width, 0.0));
    Some(Curve::new("", pts))
}

/// Bars of the first-order (left) and total (right) index of each parameter `i` at `x = i`,
/// with their intervals as whiskers.
fn bars(idx: impl Iterator<Item = (f64, (f64, f64), f64, (f64, f64))>) -> Vec<Curve> {
    let mut curves = Vec::new();
    for (i, (s, s_ci, t, t_ci)) in idx.enumerate() {
        let x = i as f64 + 1.0;
        for (k, (v, ci, name)) in [(s, s_ci, "first order S_i"), (t, t_ci, "total S_Ti")]
            .into_iter()
            .enumerate()
        {
            let c = x + if k == 0 { -0.17 } else { 0.17 };
            let w = 0.14;
            let mut bar = Curve::new(
                if i == 0 { name } else { "" },
                vec![(c - w, 0.0), (c - w, v), (c + w, v), (c + w, 0.0)],
            );
            bar.colour = Colour::Palette(k + 1);
            let mut whisker = Curve::new("", vec![(c, ci.0), (c, ci.1)]);
            whisker.colour = Colour::Palette(0);
            curves.push(bar);
            curves.push(whisker);
        }
    }
    curves
}
