//! `hunting simulate`: a time series of a model (`--model`), sampled on a grid from the dense
//! output, with the flange contacts located, as CSV (`t` and the model's coordinates: the
//! wheelset's `t,x1,x2,x3,x4`, the bogie's `t,q1..q7,dq1..dq7`), a provenance sidecar and an
//! optional plot of the first coordinate in the style of the paper's figures 5, 6 and 10.

use std::io::Write as _;

use super::{Ctx, StageOutput};
use std::time::Instant;

use anyhow::{Context, Result};
use hunting_analysis::timeseries::{TimeSeries, simulate};
use hunting_ode::Options;
use hunting_report::plot::{TimeSeriesPlot, time_series};
use hunting_report::write::{Provenance, csv_with_header, provenance_sidecar};
use serde_json::json;

use crate::model::{Laws, Loaded, ModelSpec, WheelsetSpec, with_model};
use crate::model_args::ModelArgs;
use crate::options::{
    Integration, IntegrationDefaults, Output, OutputDefaults, Standard, Start, non_negative,
    positive,
};

/// Arguments of `hunting simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Speed V [m/s] (default: the parameter set's V).
    #[arg(long, value_parser = positive)]
    speed: Option<f64>,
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
    const PLOT_HELP: &'static str = "Plot of x1(t) (.png or .svg; repeat for both)";
}

/// The text summary: the run's cost, the final state, the files written.
fn print_summary<const N: usize>(
    a: &Args,
    ctx: &mut Ctx,
    v: f64,
    ts: &TimeSeries<N>,
    contacts: usize,
    wall: f64,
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
    for p in &a.output.plot {
        writeln!(ctx.out, "wrote {}", p.display())?;
    }
    Ok(())
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    a.output.check()?;
    let choice = a.model.clone();
    with_model!(choice, run_with(a, ctx))
}

fn run_with<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    a: Args,
    ctx: &mut Ctx,
) -> Result<StageOutput> {
    let m = Loaded::<M, L, N>::new(&a.model, a.speed)?;
    let model = &m.model;
    let v = m.speed();
    let x_start = a.start.state::<M, N>()?;
    let opts = Options {
        locate_surfaces: !a.no_kinks,
        ..a.integration.options()
    };
    let start = Instant::now();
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
    plot_series(&a.output.plot, &m, &ts, &contacts, v)?;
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
        "plot": a.output.plot,
    });
    if let Some(note) = M::note(&m.params) {
        summary["model"] = json!({"name": M::NAME, "creep": L::CREEP, "note": note});
    }
    if ctx.json_mode {
        ctx.json(&summary)?;
    } else {
        for line in m.banner() {
            writeln!(ctx.out, "{line}")?;
        }
        print_summary(&a, ctx, v, &ts, contacts.len(), wall)?;
    }
    Ok(StageOutput::TimeSeries {
        flange_contacts: contacts.len(),
    })
}

/// The time series of the first coordinate with the flange contacts, to every `--plot` file.
fn plot_series<M: ModelSpec<N>, L: Laws, const N: usize>(
    plots: &[std::path::PathBuf],
    m: &Loaded<M, L, N>,
    ts: &TimeSeries<N>,
    contacts: &[(f64, f64)],
    v: f64,
) -> Result<()> {
    for plot in plots {
        let title = if M::NAME == WheelsetSpec::NAME {
            format!("V = {v} m/s")
        } else {
            format!("{}, V = {v} m/s", M::TITLE)
        };
        let y_label = if M::NAME == WheelsetSpec::NAME {
            String::new()
        } else {
            format!("{} [{}]", M::STATE_NAMES[0], M::STATE_UNITS[0])
        };
        time_series(
            plot,
            &TimeSeriesPlot {
                title: &title,
                t: &ts.t,
                x1: &ts.x.iter().map(|x| x[0]).collect::<Vec<_>>(),
                delta: Some(M::delta(&m.params)),
                contacts,
                y_label: if y_label.is_empty() {
                    TimeSeriesPlot::default().y_label
                } else {
                    &y_label
                },
                ..TimeSeriesPlot::default()
            },
        )?;
    }
    Ok(())
}
