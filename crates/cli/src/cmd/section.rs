//! `hunting section`: the Poincare section x2 = 0 of the attractor at one speed, the paper's
//! figures 11 (V = 37 m/s) and 12 (V = 45 m/s).
//!
//! Both crossing directions are recorded and marked: `max` (x2 from positive to negative, x1
//! at a maximum: the paper's upper part, figures 11a, 12a) and `min` (the lower part, 11b,
//! 12b). Columns `x1,x3,x4,direction,t,n,contacts` (`contacts`: the flange contacts since the
//! previous return of the same kind, see `hunting_analysis::section`). The plot shows x1
//! against x3 (or x4) for both parts, with the flange positions x1 = +-delta marked; with
//! `--mirror` the lower part is drawn reflected by the symmetry x -> -x, so that an asymmetric
//! attractor shows as two sets that do not coincide.

use std::io::Write as _;

use super::Ctx;
use std::path::Path;

use anyhow::{Context, Result};
use hunting_analysis::section::{Extremum, PoincareSection};
use hunting_report::plot::{Colour, Legend, Marker, PlotWarning, ScatterPlot, Series, scatter};
use hunting_report::write::{Cell, Provenance, csv_table, provenance_sidecar};
use serde_json::json;

use super::one_speed::{OneSpeed, PointsHelp, record};
use crate::model::{Laws, ModelSpec, with_model};
use crate::model_args::ModelArgs;
use crate::options::{
    Integration, Output, OutputDefaults, PlotAxes, Sections, Standard, Start, report_plot_warnings,
};

/// Arguments of `hunting section`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    run: OneSpeed<SectionPoints>,
    /// Which crossings to keep: max (upper part), min (lower part) or both.
    #[arg(long, default_value = "both", value_parser = ["max", "min", "both"])]
    parts: String,
    #[command(flatten)]
    start: Start<Standard>,
    #[command(flatten)]
    integration: Integration<Sections>,
    #[command(flatten)]
    output: Output<CsvOutput>,
    /// Vertical axis of the plot: a coordinate of the model (default: the wheelset's x3, the
    /// yaw angle; the bogie's q2, the leading wheelset's yaw angle).
    #[arg(long, value_name = "COORDINATE")]
    y: Option<String>,
    /// Draw the lower part reflected by x -> -x (shows the asymmetry).
    #[arg(long)]
    mirror: bool,
    #[command(flatten)]
    axes: PlotAxes,
}

/// `--out` and `--plot` of `hunting section`.
#[derive(Debug, Clone)]
pub struct CsvOutput;
impl OutputDefaults for CsvOutput {}

/// `--points` of `hunting section`.
#[derive(Debug, Clone)]
pub struct SectionPoints;
impl PointsHelp for SectionPoints {
    const POINTS_HELP: &'static str =
        "Number of maxima to record (the minima in between are recorded too)";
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
    let yi = match &a.y {
        Some(name) => M::coordinate(name).context("in --y")?,
        None => M::SECTION_Y,
    };
    let rec = record::<M, L, _, N>(
        (&a.model, &a.run, a.run.points),
        &a.start,
        &a.integration,
        "recording the section",
    )?;
    let columns: Vec<usize> = (0..N).filter(|&i| i != M::SECTION.index).collect();
    let rows = rec
        .sec
        .returns
        .iter()
        .filter(|r| keep(&a, r.extremum))
        .map(|r| {
            let mut row: Vec<Cell> = columns.iter().map(|&i| Cell::Num(r.x[i])).collect();
            row.extend([
                Cell::from(r.extremum.name()),
                Cell::Num(r.t),
                Cell::from(r.index),
                Cell::Text(r.contacts.to_string()),
            ]);
            row
        });
    let mut header: Vec<&str> = columns.iter().map(|&i| M::STATE_NAMES[i]).collect();
    header.extend(["direction", "t", "n", "contacts"]);
    let n = csv_table(out, &header, rows)?;
    let command = ctx.command.clone();
    let mut prov = Provenance::new(command);
    prov.parameters = rec.m.parameters_json()?;
    let s = M::STATE_NAMES[M::SECTION.index];
    prov.method = format!(
        "{} with event-located flange kinks; section {s} = 0 located on the dense output; max: {s} from + to - (upper part), min: {s} from - to + (lower part)",
        a.integration.method
    );
    prov.tolerances = json!({"rtol": a.integration.rtol, "atol": a.integration.atol});
    prov.extra = json!({"transient_s": a.run.transient, "x0": &rec.x0[..], "maxima": rec.sec.run.maxima,
        "minima": rec.sec.run.minima, "stats": rec.sec.run.stats, "wall_time_s": rec.wall,
        "attractor": rec.attractor, "stop": rec.sec.run.stop});
    provenance_sidecar(out, &prov)?;

    let mut drawn = Vec::new();
    for p in &a.output.plot {
        let w = plot::<M, N>(
            p,
            &a,
            yi,
            &rec.sec,
            M::delta(&rec.m.params),
            rec.attractor.name(),
        )?;
        drawn.push((p.clone(), w));
        provenance_sidecar(p, &prov)?;
    }
    report_plot_warnings(ctx, &drawn);
    rec.m.print_banner(&mut ctx.out)?;
    writeln!(
        ctx.out,
        "V = {} m/s: {} maxima and {} minima after {} s ({}), {:.2} s wall",
        a.run.speed,
        rec.sec.run.maxima,
        rec.sec.run.minima,
        a.run.transient,
        rec.attractor.name(),
        rec.wall
    )?;
    writeln!(ctx.out, "wrote {} ({n} points)", out.display())?;
    for p in &a.output.plot {
        writeln!(ctx.out, "wrote {}", p.display())?;
    }
    Ok(())
}

/// Whether `--parts` keeps the returns at extrema `e`.
fn keep(a: &Args, e: Extremum) -> bool {
    match a.parts.as_str() {
        "max" => e == Extremum::Maximum,
        "min" => e == Extremum::Minimum,
        _ => true,
    }
}

/// The section: x3 or x4 against x1, upper and lower parts.
fn plot<M: ModelSpec<N>, const N: usize>(
    path: &Path,
    a: &Args,
    yi: usize,
    sec: &PoincareSection<N>,
    delta: f64,
    attractor: &str,
) -> Result<Vec<PlotWarning>> {
    let (mx, sx) = M::plot_names();
    let (upper, lower) = (
        format!("upper part: {mx} maxima"),
        format!("lower part: {mx} minima"),
    );
    let mut series = Vec::new();
    for (ext, label, colour) in [
        (Extremum::Maximum, upper.as_str(), Colour::Palette(2)),
        (
            Extremum::Minimum,
            if a.mirror {
                "lower part reflected (x → −x)"
            } else {
                lower.as_str()
            },
            Colour::Palette(1),
        ),
    ] {
        if !keep(a, ext) {
            continue;
        }
        let sign = if a.mirror && ext == Extremum::Minimum {
            -1.0
        } else {
            1.0
        };
        let pts: Vec<(f64, f64)> = sec
            .of(ext)
            .map(|r| (sign * r.x[M::SECTION.measure], sign * r.x[yi]))
            .collect();
        series.push(
            Series::new(label, pts)
                .colour(colour)
                .marker(Marker::Dot(1)),
        );
    }
    let mut vlines = vec![(delta, format!("{mx} = δ"))];
    if keep(a, Extremum::Minimum) && !a.mirror && keep(a, Extremum::Maximum) {
        vlines.push((-delta, format!("{mx} = −δ")));
    } else if keep(a, Extremum::Minimum) && !a.mirror {
        vlines = vec![(-delta, format!("{mx} = −δ"))];
    }
    let plot = ScatterPlot {
        title: format!(
            "Poincaré section {sx} = 0, V = {} m/s ({})",
            a.run.speed, attractor
        ),
        x_label: M::axis_label(M::SECTION.measure),
        y_label: M::axis_label(yi),
        series,
        vlines,
        legend: Legend::LowerRight,
        x_range: a.axes.x_range,
        y_range: a.axes.y_range,
        ..ScatterPlot::default()
    }
    .with_units(a.axes.axis_units());
    Ok(scatter(path, &plot)?)
}
