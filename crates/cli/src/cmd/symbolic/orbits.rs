//! `hunting symbolic --speed V --orbits K`: the periodic orbit of every admissible itinerary
//! of length up to K (`hunting_analysis::orbits`), counted against N(k) of the computed and
//! of the paper's matrix, as a table, a CSV and a plot over the return map.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use hunting_analysis::orbits::{OrbitSearchOptions, find_orbits};
use hunting_analysis::section::{PoincareSection, ReturnPair};
use hunting_analysis::symbolic::TransitionMatrix;
use hunting_analysis::symbolic_flow::{FlowSymbolicOptions, FlowSymbolics, label};
use hunting_models::Wheelset;
use hunting_ode::MethodKind;
use hunting_paper::claims::transition_matrix;
use hunting_paper::symbolic::Orbits;
use hunting_report::plot::{Colour, Legend, Marker, ScatterPlot, Series, scatter};
use hunting_report::write::{Cell, csv_table};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

fn rows_text(m: &[[u8; 5]; 5]) -> String {
    m.iter()
        .map(|r| r.iter().map(|v| char::from(b'0' + v)).collect::<String>())
        .collect::<Vec<_>>()
        .join(",")
}

/// Runs the search up to length `k` with itineraries from the observed matrix of `analysis`
/// and from the paper's, seeded from `sec`; a progress bar on stderr.
pub fn search(
    model: &Wheelset,
    sec: &PoincareSection<4>,
    analysis: &FlowSymbolics,
    k: usize,
    method: MethodKind,
) -> Result<Orbits> {
    let observed = &analysis.transitions.observed;
    let computed = TransitionMatrix::new(observed.iter().map(|r| r.to_vec()).collect())
        .with_context(|| {
            format!(
                "the observed transition matrix {} cannot seed periodic orbits",
                rows_text(observed)
            )
        })?;
    let mut opts = OrbitSearchOptions {
        max_len: k,
        symbols: analysis.options,
        ..OrbitSearchOptions::default()
    };
    opts.integration.method = method;
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} itineraries ({eta} left)",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let start = Instant::now();
    let search = find_orbits(
        model,
        "V",
        sec,
        &computed,
        &transition_matrix(),
        &opts,
        |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        },
    )
    .with_context(|| format!("periodic orbits of itineraries up to length {k}"))?;
    bar.finish_and_clear();
    Ok(Orbits {
        computed_matrix: rows_text(observed),
        wall_time_s: start.elapsed().as_secs_f64(),
        search,
    })
}

/// One row per itinerary: `itinerary,length,in_computed,in_paper,windows,found,period,...`.
pub fn write_csv(path: &Path, o: &Orbits) -> Result<()> {
    let header = [
        "itinerary",
        "length",
        "in_computed",
        "in_paper",
        "windows",
        "found",
        "period_s",
        "residual",
        "trivial_error",
        "closure_dop853",
        "unstable_dimension",
        "multiplier1_re",
        "multiplier1_im",
        "multiplier2_re",
        "multiplier2_im",
        "multiplier3_re",
        "multiplier3_im",
        "x1",
        "x2",
        "x3",
        "x4",
        "x1_maxima",
        "seed_distance",
        "seeds_tried",
        "failure",
    ];
    let num = |v: Option<f64>| Cell::Num(v.unwrap_or(f64::NAN));
    let rows = o.search.orbits.iter().map(|r| {
        let mut row = vec![
            Cell::Text(r.itinerary.clone()),
            Cell::Int(r.length as i64),
            Cell::Int(i64::from(r.in_computed)),
            Cell::Int(i64::from(r.in_paper)),
            Cell::Int(r.windows as i64),
            Cell::Int(i64::from(r.found)),
            num(r.period),
            num(r.residual),
            num(r.trivial_error),
            num(r.closure),
            r.unstable_dimension
                .map_or(Cell::Num(f64::NAN), |d| Cell::Int(d as i64)),
        ];
        for i in 0..3 {
            let m = r.multipliers.get(i);
            row.push(num(m.map(|m| m.re)));
            row.push(num(m.map(|m| m.im)));
        }
        for i in 0..4 {
            row.push(num(r.x0.as_ref().map(|x| x[i])));
        }
        row.push(Cell::Text(
            r.maxima
                .iter()
                .map(|x| format!("{x:.12e}"))
                .collect::<Vec<_>>()
                .join(";"),
        ));
        row.push(num(r.seed_distance));
        row.push(Cell::Int(r.tried as i64));
        row.push(Cell::Text(
            r.failure
                .as_ref()
                .map(|f| f.to_string())
                .unwrap_or_default(),
        ));
        row
    });
    csv_table(path, &header, rows)?;
    Ok(())
}

/// The return map in grey with every found orbit's points `(x1_i, x1_{i+1})` on top,
/// coloured by the orbit's length; returns the plot's warnings.
pub fn plot(
    path: &Path,
    o: &Orbits,
    pairs: &[ReturnPair],
    fo: &FlowSymbolicOptions,
    speed: f64,
    delta: f64,
) -> Result<Vec<hunting_report::plot::PlotWarning>> {
    let mut series = vec![
        Series::new(
            "return map",
            pairs
                .iter()
                .filter(|p| label(p, fo).is_some())
                .map(|p| (p.x_n, p.x_next))
                .collect(),
        )
        .colour(Colour::Rgb(190, 190, 190))
        .marker(Marker::Dot(1)),
    ];
    // Long periods first, so that the few short orbits are drawn on top.
    for k in (1..=o.search.options.max_len).rev() {
        let pts: Vec<(f64, f64)> = o
            .search
            .orbits
            .iter()
            .filter(|r| r.found && r.length == k)
            .flat_map(|r| {
                let m = &r.maxima;
                (0..m.len()).map(move |i| (m[i], m[(i + 1) % m.len()]))
            })
            .collect();
        if !pts.is_empty() {
            series.push(
                Series::new(format!("period {k}"), pts)
                    .colour(Colour::Palette(k))
                    .marker(if k <= 2 {
                        Marker::Ring(4)
                    } else {
                        Marker::Dot(2)
                    }),
            );
        }
    }
    let plot = ScatterPlot {
        title: format!("Periodic orbits by itinerary on the return map, V = {speed} m/s"),
        x_label: "x₁ at return n [m]".into(),
        y_label: "x₁ at return n + 1 [m]".into(),
        series,
        diagonal: true,
        vlines: vec![(delta, "δ".into())],
        hlines: vec![(delta, "δ".into())],
        legend: Legend::LowerRight,
        ..ScatterPlot::default()
    };
    Ok(scatter(path, &plot)?)
}
