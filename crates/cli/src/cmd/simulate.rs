//! `hunting simulate`: a time series of a model (`--model`), sampled on a grid from the dense
//! output, with the flange contacts located, as CSV (`t` and the model's coordinates: the
//! wheelset's `t,x1,x2,x3,x4`, the bogie's `t,q1..q7,dq1..dq7`), a provenance sidecar and
//! optional plots: any coordinates against time (the first by default, in the style of the
//! paper's figures 5, 6 and 10, with the flange positions +-delta of eq. (4)) or a phase
//! portrait of two coordinates.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::{Ctx, StageOutput};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use hunting_analysis::timeseries::{TimeSeries, simulate};
use hunting_ode::Options;
use hunting_report::plot::{
    Curve, Legend, LinePlot, PlotWarning, TimeSeriesPlot, line_xy, time_series,
};
use hunting_report::write::{Provenance, csv_with_header, provenance_sidecar};
use serde_json::json;

use crate::model::{Laws, Loaded, ModelSpec, WheelsetSpec, with_model};
use crate::model_args::ModelAtSpeed;
use crate::options::{
    Integration, IntegrationDefaults, Output, OutputDefaults, PlotAxes, Standard, Start,
    non_negative, positive, report_plot_warnings,
};
use crate::progress::{Busy, NOTHING_WRITTEN};

/// Arguments of `hunting simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    at: ModelAtSpeed,
    /// Duration of the recorded time series [s].
    #[arg(long, default_value_t = 20.0, value_parser = positive)]
    duration: f64,
    /// Time integrated first and not recorded [s] (transients die out); the recorded series
    /// starts at t = 0 from the state reached.
    #[arg(long, default_value_t = 0.0, value_parser = non_negative)]
    transient: f64,
    #[command(flatten)]
    start: Start<Standard>,
    #[command(flatten)]
    integration: Integration<SimulateIntegration>,
    /// Sampling interval of the output [s].
    #[arg(long, default_value_t = 0.01, value_parser = positive)]
    every: f64,
    /// Do not locate the flange kinks (for comparison: steps then straddle them).
    #[arg(long)]
    no_kinks: bool,
    #[command(flatten)]
    output: Output<SimulateOutput>,
    /// Coordinates to plot against time, comma-separated: the model's names (the wheelset's
    /// x1..x4, the bogie's q1..q7, dq1..dq7) or x1..xN for the N-th state of any model; with
    /// more than one, each `--plot FILE` becomes one file per coordinate, `FILE` with
    /// `-<name>` before the extension. Default: the first coordinate.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        conflicts_with = "phase"
    )]
    plot_coords: Vec<String>,
    /// Draw every `--plot` as a phase portrait `A:B` (B against A, e.g. x1:x2) instead of a
    /// time series.
    #[arg(long, value_name = "A:B")]
    phase: Option<String>,
    #[command(flatten)]
    axes: PlotAxes,
}

/// The integration of `hunting simulate`: DOP853 at rtol 1e-10, the least CPU time that reaches
/// the accuracy of the former default (Verner 6(5) at 1e-9) on the work-precision diagram of
/// the periodic case (docs/wp/wp-v12.png, docs/benchmarks.md "Work-precision").
#[derive(Debug, Clone)]
pub struct SimulateIntegration;
impl IntegrationDefaults for SimulateIntegration {
    const METHOD: &'static str = "dop853";
    const RTOL: &'static str = "0.0000000001";
    const METHOD_HELP: &'static str = "Integration method (verner65: the paper's RK 6(5)). Default `dop853` at rtol 1e-10: of all methods and tolerances the least CPU time that reaches the accuracy of the former default, Verner 6(5) at 1e-9 (error of x(100 s) at V = 12 m/s 9.9e-11 against 1.1e-10, in 0.55 of its time; figure docs/wp/wp-v12.png, docs/benchmarks.md \"Work-precision\")";
}

/// `--out` and `--plot` of `hunting simulate`.
#[derive(Debug, Clone)]
pub struct SimulateOutput;
impl OutputDefaults for SimulateOutput {
    const REQUIRED: bool = false;
    const OUT_HELP: &'static str = "Output CSV file";
    const PLOT_HELP: &'static str = "Plot (.png or .svg; repeat for both): the first coordinate against time, or what --plot-coords and --phase choose";
}

/// The text summary: the run's cost, the final state, the files written.
fn print_summary<const N: usize>(
    a: &Args,
    ctx: &mut Ctx,
    (v, ts, contacts, wall): (f64, &TimeSeries<N>, usize, f64),
    plots: &[&PathBuf],
) -> Result<()> {
    writeln!(
        ctx.out,
        "V = {} m/s, {} s with {}: {} steps ({} rejected), {} rhs evaluations, {} flange contacts, {:.3} s wall",
        v,
        a.duration,
        ts.method,
        ts.stats.accepted,
        ts.stats.rejected,
        ts.stats.rhs(),
        contacts,
        wall
    )?;
    let x: Vec<String> = ts.final_state.iter().map(|v| format!("{v:.9e}")).collect();
    writeln!(ctx.out, "x({}) = [{}]", a.duration, x.join(", "))?;
    if let Some(out) = a.output.out() {
        writeln!(ctx.out, "wrote {} ({} samples)", out.display(), ts.t.len())?;
    }
    for p in plots {
        writeln!(ctx.out, "wrote {}", p.display())?;
    }
    Ok(())
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    a.output.check()?;
    with_model!(a.at.model, at a.at.speed, integrate(a, ctx))
}

/// Integrates the model `m` and writes the time series, its plots and the summary.
fn integrate<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    m: Loaded<M, L, N>,
    a: Args,
    ctx: &mut Ctx,
) -> Result<StageOutput> {
    let model = &m.model;
    let v = m.speed();
    let x_start = a.start.state::<M, N>()?;
    let kind = PlotKind::of::<M, N>(&a)?;
    let opts = Options {
        locate_surfaces: !a.no_kinks,
        ..a.integration.options()
    };
    let start = Instant::now();
    let busy = Busy::new("integrating", NOTHING_WRITTEN);
    let x0 = if a.transient > 0.0 {
        simulate(
            model,
            x_start,
            a.transient,
            a.transient,
            a.integration.method,
            opts,
        )
        .with_context(|| format!("integrating the transient at V = {v} m/s"))?
        .final_state
    } else {
        x_start
    };
    let ts = simulate(model, x0, a.duration, a.every, a.integration.method, opts)
        .with_context(|| format!("simulating V = {v} m/s"))?;
    drop(busy);
    let rule = M::contacts();
    let wall = start.elapsed().as_secs_f64();
    let contacts: Vec<(f64, f64)> = ts
        .crossings
        .iter()
        .filter(|c| rule.entering(c.surface, c.rising).is_some())
        .map(|c| (c.t, c.x[0]))
        .collect();
    let command = ctx.command.clone();
    if let Some(out) = a.output.out() {
        let rows = ts.t.iter().zip(&ts.x).map(|(t, x)| {
            let mut row = Vec::with_capacity(N + 1);
            row.push(*t);
            row.extend_from_slice(x);
            row
        });
        let mut header = vec!["t"];
        header.extend(M::STATE_NAMES);
        csv_with_header(out, &header, rows)?;
        let mut prov = Provenance::new(command.clone());
        prov.parameters = m.parameters_json()?;
        prov.method = format!(
            "{} with {} flange-kink location; samples from the dense output every {} s",
            ts.method,
            if a.no_kinks { "no" } else { "event-located" },
            a.every
        );
        prov.tolerances = json!({"rtol": a.integration.rtol, "atol": a.integration.atol});
        prov.extra = json!({"stats": ts.stats, "wall_time_s": wall, "x0": &x_start[..], "transient": a.transient,
            "flange_contacts": contacts.len()});
        provenance_sidecar(out, &prov)?;
    }
    let drawn = plot_series(&a, &kind, &m, &ts, v)?;
    let plot_warnings = report_plot_warnings(ctx, &drawn);
    let plots: Vec<&PathBuf> = drawn.iter().map(|d| &d.0).collect();
    let mut summary = json!({
        "speed": v,
        "duration": a.duration,
        "method": ts.method,
        "rtol": a.integration.rtol,
        "atol": a.integration.atol,
        "locate_kinks": !a.no_kinks,
        "accepted_steps": ts.stats.accepted,
        "rejected_steps": ts.stats.rejected,
        "rhs_evaluations": ts.stats.rhs(),
        "jacobian_evaluations": ts.stats.method.jacobian,
        "flange_crossings": ts.crossings.len(),
        "flange_contacts": contacts.len(),
        "stiffness_switches": ts.switches,
        "final_state": &ts.final_state[..],
        "wall_time_s": wall,
        "out": a.output.out(),
        "plot": plots,
        "plot_warnings": plot_warnings,
        "plausibility_warnings": m.warnings.iter().cloned().chain(
            M::state_plausibility(&x_start).iter().map(ToString::to_string)
        ).collect::<Vec<_>>(),
    });
    if let Some(note) = M::note(&m.params) {
        summary["model"] = json!({"name": M::NAME, "creep": L::CREEP, "note": note});
    }
    if ctx.json_mode {
        ctx.json(&summary)?;
    } else {
        m.print_banner(&mut ctx.out)?;
        print_summary(&a, ctx, (v, &ts, contacts.len(), wall), &plots)?;
    }
    Ok(StageOutput::TimeSeries {
        flange_contacts: contacts.len(),
    })
}

/// The index of a coordinate named `name` in model `M`: one of its state names, or `xK` for
/// the K-th state (1-based).
fn coordinate<M: ModelSpec<N>, const N: usize>(name: &str) -> Result<usize> {
    let name = name.trim();
    if let Some(i) = M::STATE_NAMES.iter().position(|n| *n == name) {
        return Ok(i);
    }
    match name.strip_prefix('x').and_then(|k| k.parse::<usize>().ok()) {
        Some(k) if (1..=N).contains(&k) => Ok(k - 1),
        _ => bail!(
            "unknown coordinate `{name}` of the {}; choose one of {} or x1..x{N}",
            M::NAME,
            M::STATE_NAMES.join(", ")
        ),
    }
}

/// What the plots show: coordinates against time, or one phase portrait (B against A).
enum PlotKind {
    Series(Vec<usize>),
    Phase(usize, usize),
}

impl PlotKind {
    /// From `--plot-coords` and `--phase`, checked against model `M`.
    fn of<M: ModelSpec<N>, const N: usize>(a: &Args) -> Result<Self> {
        if let Some(p) = &a.phase {
            let (x, y) = p
                .split_once(':')
                .with_context(|| format!("--phase {p} is not A:B (e.g. x1:x2)"))?;
            return Ok(PlotKind::Phase(
                coordinate::<M, N>(x)?,
                coordinate::<M, N>(y)?,
            ));
        }
        let coords = a
            .plot_coords
            .iter()
            .map(|c| coordinate::<M, N>(c))
            .collect::<Result<Vec<_>>>()?;
        Ok(PlotKind::Series(if coords.is_empty() {
            vec![0]
        } else {
            coords
        }))
    }
}

/// The file of coordinate `name` for `--plot FILE` when several coordinates are plotted:
/// `FILE` with `-name` before the extension.
fn coordinate_file(plot: &Path, name: &str, several: bool) -> PathBuf {
    if !several {
        return plot.to_path_buf();
    }
    let stem = plot.file_stem().unwrap_or_default().to_string_lossy();
    let ext = plot.extension().unwrap_or_default().to_string_lossy();
    plot.with_file_name(format!("{stem}-{name}.{ext}"))
}

/// The plots of every `--plot` file; returns each file written with its warnings.
fn plot_series<M: ModelSpec<N>, L: Laws, const N: usize>(
    a: &Args,
    kind: &PlotKind,
    m: &Loaded<M, L, N>,
    ts: &TimeSeries<N>,
    v: f64,
) -> Result<Vec<(PathBuf, Vec<PlotWarning>)>> {
    let title = if M::NAME == WheelsetSpec::NAME {
        format!("V = {v} m/s")
    } else {
        format!("{}, V = {v} m/s", M::TITLE)
    };
    let delta = M::delta(&m.params);
    let lateral = M::SECTION.measure;
    let mut drawn = Vec::new();
    for plot in &a.output.plot {
        match kind {
            PlotKind::Series(coords) => {
                for &k in coords {
                    let path = coordinate_file(plot, M::STATE_NAMES[k], coords.len() > 1);
                    let w = time_plot::<M, L, N>(&path, (&title, k), m, ts, &a.axes)?;
                    drawn.push((path, w));
                }
            }
            &PlotKind::Phase(i, j) => {
                let refs = |k: usize| {
                    if k == lateral {
                        vec![(delta, "+δ".to_string()), (-delta, "−δ".to_string())]
                    } else {
                        Vec::new()
                    }
                };
                let curve = Curve::new(
                    format!("{} against {}", M::STATE_NAMES[j], M::STATE_NAMES[i]),
                    ts.x.iter().map(|x| (x[i], x[j])).collect(),
                );
                let p = LinePlot {
                    title: format!("Phase portrait, {title}"),
                    x_label: M::axis_label(i),
                    y_label: M::axis_label(j),
                    curves: vec![curve],
                    x_range: a.axes.x_range,
                    y_range: a.axes.y_range,
                    vlines: refs(i),
                    hlines: refs(j),
                    x_units: a.axes.axis_units(),
                    y_units: a.axes.axis_units(),
                    legend: Legend::None,
                    ..LinePlot::default()
                };
                drawn.push((plot.clone(), line_xy(plot, &p)?));
            }
        }
    }
    Ok(drawn)
}

/// One coordinate `k` against time, with the flange positions and contacts when `k` is the
/// lateral displacement of the flange law.
fn time_plot<M: ModelSpec<N>, L: Laws, const N: usize>(
    path: &Path,
    (title, k): (&str, usize),
    m: &Loaded<M, L, N>,
    ts: &TimeSeries<N>,
    axes: &PlotAxes,
) -> Result<Vec<PlotWarning>> {
    let lateral = k == M::SECTION.measure;
    let rule = M::contacts();
    let contacts: Vec<(f64, f64)> = ts
        .crossings
        .iter()
        .filter(|c| rule.entering(c.surface, c.rising).is_some())
        .map(|c| (c.t, c.x[k]))
        .collect();
    let (y_label, curve_label) = if M::NAME == WheelsetSpec::NAME && k == 0 {
        let d = TimeSeriesPlot::default();
        (d.y_label.to_string(), d.curve_label.to_string())
    } else {
        (M::axis_label(k), format!("{}(t)", M::STATE_NAMES[k]))
    };
    let values: Vec<f64> = ts.x.iter().map(|x| x[k]).collect();
    Ok(time_series(
        path,
        &TimeSeriesPlot {
            title,
            t: &ts.t,
            x1: &values,
            delta: lateral.then(|| M::delta(&m.params)),
            contacts: &contacts,
            y_label: &y_label,
            curve_label: &curve_label,
            t_range: axes.x_range,
            y_range: axes.y_range,
            y_units: axes.axis_units(),
            ..TimeSeriesPlot::default()
        },
    )?)
}
