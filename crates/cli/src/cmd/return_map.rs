//! `hunting return-map`: the first return map of x1 on the section x2 = 0 (x1 at maximum n
//! against x1 at maximum n + 1), the paper's figure 14 (V = 10.125 m/s), with the flange
//! contacts between the two returns as a symbol and the interval I1..I5 of figure 14 where the
//! symbol defines one (see `hunting_analysis::section`).
//!
//! Columns `x1_n,x1_next,contacts,interval,n,t_n`. The summary prints the points per interval
//! and the observed transitions between intervals next to the paper's transition matrix A
//! (section 6).

use std::io::Write as _;

use super::Ctx;
use std::path::Path;

use anyhow::Result;
use hunting_analysis::section::{ReturnPair, interval_transitions, return_map};
use hunting_paper::claims::TRANSITION_MATRIX;
use hunting_report::plot::{
    Colour, Legend, Marker, PlotWarning, ScatterPlot, Series, Zoom, scatter,
};
use hunting_report::write::{Cell, Provenance, csv_table, provenance_sidecar};
use serde_json::json;

use super::one_speed::{OneSpeed, PointsHelp, record};
use crate::model::{Laws, ModelSpec, with_model};
use crate::model_args::ModelArgs;
use crate::options::{
    Integration, Output, OutputDefaults, PlotAxes, Sections, Standard, Start, report_plot_warnings,
};

/// Arguments of `hunting return-map`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    run: OneSpeed<ReturnMapPoints>,
    #[command(flatten)]
    start: Start<Standard>,
    #[command(flatten)]
    integration: Integration<Sections>,
    #[command(flatten)]
    output: Output<ReturnMapOutput>,
    #[command(flatten)]
    axes: PlotAxes,
}

/// `--out` and `--plot` of `hunting return-map`.
#[derive(Debug, Clone)]
pub struct ReturnMapOutput;
impl OutputDefaults for ReturnMapOutput {
    const PLOT_HELP: &'static str =
        "Plot (.png or .svg; repeat for both), points coloured by interval";
}

/// `--points` of `hunting return-map`.
#[derive(Debug, Clone)]
pub struct ReturnMapPoints;
impl PointsHelp for ReturnMapPoints {
    const POINTS_HELP: &'static str = "Number of pairs (x1_n, x1_next)";
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<()> {
    with_model!(a.model, run_with(a, ctx))
}

fn run_with<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    a: Args,
    ctx: &mut Ctx,
) -> Result<()> {
    let out = a.run.check(&a.output)?;
    let rec = record::<M, L, _, N>(
        (&a.model, &a.run, a.run.points + 1),
        &a.start,
        &a.integration,
        "recording the returns",
    )?;
    let measure = M::STATE_NAMES[M::SECTION.measure];
    let section = M::STATE_NAMES[M::SECTION.index];
    let pairs = return_map(&rec.sec, M::SECTION.measure);
    let rows = pairs.iter().map(|p| {
        vec![
            Cell::Num(p.x_n),
            Cell::Num(p.x_next),
            Cell::Text(p.contacts.to_string()),
            Cell::Text(interval(p).map_or_else(|| "NaN".into(), |i| format!("I{i}"))),
            Cell::from(p.n),
            Cell::Num(p.t_n),
        ]
    });
    let (x_n, x_next) = (format!("{measure}_n"), format!("{measure}_next"));
    let n = csv_table(
        out,
        &[&x_n, &x_next, "contacts", "interval", "n", "t_n"],
        rows,
    )?;
    let observed = interval_transitions(&pairs, b'R', b'L');
    let mut per = [0usize; 6];
    for p in &pairs {
        per[interval(p).map_or(0, |i| i as usize)] += 1;
    }
    let command = ctx.command.clone();
    let mut prov = Provenance::new(command);
    prov.parameters = rec.m.parameters_json()?;
    prov.method = format!(
        "{} with event-located flange kinks; returns: {section} = 0 from + to - ({measure} maxima); symbols: flange contacts start.middle.end between returns",
        a.integration.method
    );
    prov.tolerances = json!({"rtol": a.integration.rtol, "atol": a.integration.atol});
    prov.extra = json!({"transient_s": a.run.transient, "x0": &rec.x0[..], "stats": rec.sec.run.stats,
        "wall_time_s": rec.wall, "attractor": rec.attractor, "points_per_interval":
        {"I1": per[1], "I2": per[2], "I3": per[3], "I4": per[4], "I5": per[5], "other": per[0]},
        "observed_transitions": observed, "paper_transition_matrix": TRANSITION_MATRIX});
    provenance_sidecar(out, &prov)?;

    let mut drawn = Vec::new();
    for p in &a.output.plot {
        let w = plot::<M, N>(p, &pairs, (a.run.speed, M::delta(&rec.m.params)), &a.axes)?;
        provenance_sidecar(p, &prov)?;
        drawn.push((p.clone(), w));
    }
    report_plot_warnings(ctx, &drawn);
    rec.m.print_banner(&mut ctx.out)?;
    writeln!(
        ctx.out,
        "V = {} m/s: {} return pairs after {} s ({}), {:.2} s wall",
        a.run.speed,
        pairs.len(),
        a.run.transient,
        rec.attractor.name(),
        rec.wall
    )?;
    writeln!(
        ctx.out,
        "points per interval: I1 {}, I2 {}, I3 {}, I4 {}, I5 {}, other {}",
        per[1], per[2], per[3], per[4], per[5], per[0]
    )?;
    writeln!(
        ctx.out,
        "observed transitions (rows: from I1..I5; paper's A in brackets):"
    )?;
    for (i, row) in observed.iter().enumerate() {
        let cells: Vec<String> = row
            .iter()
            .zip(TRANSITION_MATRIX[i])
            .map(|(c, p)| format!("{c:>6} [{p}]"))
            .collect();
        writeln!(ctx.out, "  I{}: {}", i + 1, cells.join(" "))?;
    }
    writeln!(ctx.out, "wrote {} ({n} pairs)", out.display())?;
    for p in &a.output.plot {
        writeln!(ctx.out, "wrote {}", p.display())?;
    }
    Ok(())
}

/// The interval I1..I5 of a pair (figure 14), from the flange contacts between its returns.
fn interval(p: &ReturnPair) -> Option<u8> {
    if p.x_n > 0.0 {
        p.contacts.paper_interval(b'R', b'L')
    } else {
        None
    }
}

/// The detail region of the return map: the square (the same range on both axes, so that the
/// diagonal stays at 45 degrees) around the pairs with more than one flange contact between
/// returns (intervals I2..I5 and other sequences, where the map's structure is) and the
/// flange clearance `delta`, padded by 15 %; `None` when those pairs fill more than a third
/// of the whole map's extent (a detail panel would show nothing new) or there are none.
fn zoom_region(pairs: &[ReturnPair], delta: f64) -> Option<Zoom> {
    let finite = |q: &&ReturnPair| q.x_n.is_finite() && q.x_next.is_finite();
    let hull = |it: &mut dyn Iterator<Item = f64>| {
        it.fold((f64::INFINITY, f64::NEG_INFINITY), |r, v| {
            (r.0.min(v), r.1.max(v))
        })
    };
    let all = hull(&mut pairs.iter().filter(finite).flat_map(|q| [q.x_n, q.x_next]));
    let cluster = hull(
        &mut pairs
            .iter()
            .filter(finite)
            .filter(|q| interval(q) != Some(1))
            .flat_map(|q| [q.x_n, q.x_next])
            .chain([delta]),
    );
    let width = cluster.1 - cluster.0;
    let pad = 0.15 * width.max(1e-3 * delta.abs());
    let region = (cluster.0 - pad, cluster.1 + pad);
    let useful = cluster.0 < cluster.1 && region.1 - region.0 < (all.1 - all.0) / 3.0;
    useful.then_some((region, region))
}

/// The return map with the points coloured by interval, and a detail panel of the region
/// near the flange ([`zoom_region`]).
fn plot<M: ModelSpec<N>, const N: usize>(
    path: &Path,
    pairs: &[ReturnPair],
    (speed, delta): (f64, f64),
    axes: &PlotAxes,
) -> Result<Vec<PlotWarning>> {
    let (mx, sx) = M::plot_names();
    let mut series = Vec::new();
    for i in 1..=5u8 {
        let pts: Vec<(f64, f64)> = pairs
            .iter()
            .filter(|q| interval(q) == Some(i))
            .map(|q| (q.x_n, q.x_next))
            .collect();
        if !pts.is_empty() {
            series.push(
                Series::new(format!("I{i}"), pts)
                    .colour(Colour::Palette(i as usize))
                    .marker(Marker::Dot(2)),
            );
        }
    }
    let other: Vec<(f64, f64)> = pairs
        .iter()
        .filter(|q| interval(q).is_none())
        .map(|q| (q.x_n, q.x_next))
        .collect();
    if !other.is_empty() {
        series.push(
            Series::new("other contact sequence", other)
                .colour(Colour::Palette(0))
                .marker(Marker::Dot(1)),
        );
    }
    let plot = ScatterPlot {
        title: format!("First return map of {mx} at {sx} = 0, V = {speed} m/s"),
        x_label: format!("{mx} at return n [m]"),
        y_label: format!("{mx} at return n + 1 [m]"),
        series,
        diagonal: true,
        vlines: vec![(delta, "δ".into())],
        hlines: vec![(delta, "δ".into())],
        legend: Legend::LowerRight,
        x_range: axes.x_range,
        y_range: axes.y_range,
        zoom: zoom_region(pairs, delta),
        ..ScatterPlot::default()
    }
    .with_units(axes.axis_units());
    Ok(scatter(path, &plot)?)
}
