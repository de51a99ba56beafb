//! `hunting symbolic`: symbolic dynamics of a subshift of finite type given by its 0/1
//! transition matrix (Knudsen et al. 1992, section 6): traces tr(A^k), prime periodic orbit
//! counts N(k) (table 2), the trace recursion, the topological entropy.
//!
//! With `--speed V` the matrix is not given but read off the computed first return map of x1
//! at x2 = 0 (figure 14): every return is labelled by its flange contacts (intervals I1-I5),
//! and `hunting_analysis::symbolic_flow` derives the partition of the x1 axis, the observed and
//! the covering transition matrices with counts, the slopes of the map on each interval (the
//! constants a..e of section 6), the expansion conditions aec, aed, aee, bd, eb > 1 and the
//! comparison with the paper's matrix A; the table of the observed matrix follows.
//! `--markdown FILE` writes all of it beside the paper's values (docs/symbolic-10.125.md is
//! `hunting symbolic --speed 10.125 --points 20000 --flow-lyapunov 10000 --markdown
//! docs/symbolic-10.125.md`).

mod orbits;

use std::io::Write as _;

use super::{Ctx, StageOutput};
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Id;
use clap::builder::Resettable;
use hunting_analysis::attractor::{Attractor, ClassifyOptions, classify};
use hunting_analysis::lyapunov::{LyapunovOptions, spectrum};
use hunting_analysis::orbits::MAX_ORBIT_LENGTH;
use hunting_analysis::section::{
    ContactRule, ReturnOptions, ReturnStop, poincare_section, return_map,
};
use hunting_analysis::symbolic::TransitionMatrix;
use hunting_analysis::symbolic_flow::{FlowSymbolicOptions, analyse};
use hunting_models::Wheelset;
use hunting_paper::claims::{INTERVAL_MODEL, TRANSITION_MATRIX_TEXT, transition_matrix};
use hunting_paper::symbolic::{FlowLyapunov, FlowRun, FlowText, markdown};

use crate::model::WheelsetSpec;
use crate::model_args::ModelArgs;
use crate::options::{
    Integration, IntegrationDefaults, Start, StartDefaults, check_plot_path, check_writable,
    non_negative, positive, report_plot_warnings,
};

/// Arguments of `hunting symbolic`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Transition matrix, rows separated by commas (default: the paper's matrix A).
    #[arg(long, default_value = TRANSITION_MATRIX_TEXT, conflicts_with = "speed")]
    matrix: String,
    /// Largest period k of the table.
    #[arg(long, default_value_t = 20)]
    up_to: usize,
    /// Also write the table as CSV (k,trace,prime_orbits).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Read the matrix off the computed return map at this speed V [m/s] instead.
    #[arg(long, value_parser = positive)]
    speed: Option<f64>,
    /// With --speed: number of return pairs (x1_n, x1_next).
    #[arg(long, default_value_t = 5000, requires = "speed")]
    points: usize,
    /// With --speed: transient integrated before recording [s].
    #[arg(long, default_value_t = 1000.0, value_parser = non_negative, allow_hyphen_values = true, requires = "speed")]
    transient: f64,
    /// With --speed: a transition is in the observed matrix when seen at least this often.
    #[arg(long, default_value_t = 3, requires = "speed")]
    min_count: u64,
    #[command(flatten)]
    start: Start<SymbolicStart>,
    #[command(flatten)]
    integration: Integration<SymbolicIntegration>,
    /// With --speed: also compute the largest Lyapunov exponent of the flow over this many
    /// seconds (`hunting lyapunov`) to compare with the map's <log |f'|> per mean return time.
    #[arg(long, value_name = "SECONDS", value_parser = positive, requires = "speed")]
    flow_lyapunov: Option<f64>,
    /// With --speed: also find the unstable periodic orbit of every admissible itinerary of
    /// length up to K (of the computed and of the paper's matrix) by Newton on the flow,
    /// seeded from close returns; `--orbits` alone means K = 6.
    #[arg(long, value_name = "K", num_args = 0..=1, default_missing_value = "6", requires = "speed")]
    orbits: Option<usize>,
    /// With --orbits: write one row per itinerary (found or not) as CSV.
    #[arg(long, value_name = "FILE", requires = "orbits")]
    orbits_csv: Option<PathBuf>,
    /// With --orbits: plot the orbits' points over the return map (PNG or SVG; repeatable).
    #[arg(long, value_name = "FILE", requires = "orbits")]
    orbits_plot: Vec<PathBuf>,
    /// With --speed: write the comparison with the paper as Markdown.
    #[arg(long, value_name = "FILE", requires = "speed")]
    markdown: Option<PathBuf>,
    #[command(flatten)]
    model: ModelArgs,
}

/// The integration of `hunting symbolic --speed V`: long runs, 2e8 steps.
#[derive(Debug, Clone)]
pub struct SymbolicIntegration;
impl IntegrationDefaults for SymbolicIntegration {
    const MAX_STEPS: &'static str = "200000000";
    fn requires() -> Resettable<Id> {
        Resettable::Value(Id::from("speed"))
    }
    const METHOD_HELP: &'static str = "With --speed: integration method";
    const RTOL_HELP: &'static str = "With --speed: relative tolerance";
    const ATOL_HELP: &'static str = "With --speed: absolute tolerance [state units]";
    const MAX_STEPS_HELP: &'static str = "With --speed: maximum number of step attempts";
}

/// The start of `hunting symbolic --speed V`.
#[derive(Debug, Clone)]
pub struct SymbolicStart;
impl StartDefaults for SymbolicStart {
    fn requires() -> Resettable<Id> {
        Resettable::Value(Id::from("speed"))
    }
    const HELP: &'static str = "With --speed: initial state x1 [m], x2 [m/s], x3 [rad], x4 [rad/s]";
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    a.model.require_wheelset("symbolic")?;
    if let Some(v) = a.speed {
        return run_flow(&a, v, ctx).map(|r| StageOutput::Symbolic(Box::new(r)));
    }
    let m =
        TransitionMatrix::parse(&a.matrix).with_context(|| format!("in --matrix {}", a.matrix))?;
    let report = m.report(a.up_to)?;
    if let Some(path) = &a.csv {
        hunting_report::write::atomic_write(path, report.table_csv().as_bytes())?;
    }
    if ctx.json_mode {
        ctx.json(&report)?;
    } else {
        write!(ctx.out, "{report}")?;
    }
    Ok(StageOutput::Table(report))
}

fn run_flow(a: &Args, speed: f64, ctx: &mut Ctx) -> Result<FlowRun> {
    check_flow_args(a)?;
    let model = a.model.wheelset_only("symbolic", Some(speed))?;
    let params = *model.params();
    let x0 = a.start.state::<WheelsetSpec, 4>()?;
    let opts = a.integration.options();
    let ro = ReturnOptions::paper(a.transient, a.points + 1);
    let start = Instant::now();
    let sec = poincare_section(
        &model,
        x0,
        a.integration.method,
        opts,
        &ro,
        &ContactRule::flanges(),
    )
    .with_context(|| format!("recording the returns at V = {speed} m/s"))?;
    let wall = start.elapsed().as_secs_f64();
    if let ReturnStop::NoReturn { t } = sec.run.stop {
        bail!(
            "at V = {speed} m/s the motion stopped returning to the section x2 = 0 (no maximum of x1 for {} s, at t = {t:.1} s): it settled on an equilibrium, so there is no return map and no symbolic dynamics",
            ro.max_gap
        );
    }
    let attractor = classify(&model, &sec.returns, &ClassifyOptions::default());
    if matches!(
        attractor,
        Attractor::Equilibrium | Attractor::Decaying { .. }
    ) {
        bail!(
            "at V = {speed} m/s the motion decays to the equilibrium x = 0 (attractor: {}): there is no attractor with a return map, hence no symbolic dynamics",
            attractor.name()
        );
    }
    let pairs = return_map(&sec, 0);
    let fo = FlowSymbolicOptions {
        min_count: a.min_count,
        ..FlowSymbolicOptions::default()
    };
    let analysis = analyse(&pairs, &fo, &INTERVAL_MODEL, a.up_to).with_context(|| {
        format!(
            "the return map at V = {speed} m/s ({} pairs after {} s, attractor: {})",
            pairs.len(),
            a.transient,
            attractor.name()
        )
    })?;
    let flow_lyapunov = match a.flow_lyapunov {
        Some(duration) => Some(flow_lyapunov(a, &model, duration, speed)?),
        None => None,
    };
    let orbits = match a.orbits {
        Some(k) => Some(orbits::search(
            &model,
            &sec,
            &analysis,
            k,
            a.integration.method,
        )?),
        None => None,
    };
    let run = FlowRun {
        command: ctx.command.clone(),
        speed,
        points: a.points,
        transient_s: a.transient,
        x0,
        method: a.integration.method.to_string(),
        rtol: a.integration.rtol,
        atol: a.integration.atol,
        delta: params.delta,
        attractor: attractor.name().to_string(),
        wall_time_s: wall,
        analysis,
        flow_lyapunov,
        paper: transition_matrix().report(a.up_to)?,
        orbits,
    };
    if let Some(o) = &run.orbits {
        if let Some(path) = &a.orbits_csv {
            orbits::write_csv(path, o)?;
        }
        let mut drawn = Vec::new();
        for path in &a.orbits_plot {
            drawn.push((
                path.clone(),
                orbits::plot(path, o, &pairs, &fo, speed, params.delta)?,
            ));
        }
        report_plot_warnings(ctx, &drawn);
    }
    if let (Some(path), Some(r)) = (&a.csv, &run.analysis.symbolic) {
        hunting_report::write::atomic_write(path, r.table_csv().as_bytes())?;
    }
    if let Some(path) = &a.markdown {
        hunting_report::write::atomic_write(path, markdown(&run).as_bytes())?;
    }
    if ctx.json_mode {
        ctx.json(&run)?;
        return Ok(run);
    }
    print_flow(a, &run, ctx)?;
    Ok(run)
}

/// Checks the settings of `--speed` and the output paths before anything is computed.
fn check_flow_args(a: &Args) -> Result<()> {
    if a.points == 0 {
        bail!("--points must be at least 1");
    }
    if a.min_count == 0 {
        bail!("--min-count must be at least 1");
    }
    if let Some(k) = a.orbits
        && !(1..=MAX_ORBIT_LENGTH).contains(&k)
    {
        bail!(
            "--orbits {k}: the itinerary length must lie in 1..={MAX_ORBIT_LENGTH} (the number of itineraries grows like 3^k; k = 6 has 108 for the paper's matrix)"
        );
    }
    for p in a.csv.iter().chain(&a.markdown).chain(&a.orbits_csv) {
        check_writable(p)?;
    }
    for p in &a.orbits_plot {
        check_plot_path(p)?;
    }
    Ok(())
}

/// The largest Lyapunov exponent of the flow over `duration` seconds (`--flow-lyapunov`).
fn flow_lyapunov(a: &Args, model: &Wheelset, duration: f64, speed: f64) -> Result<FlowLyapunov> {
    let lo = LyapunovOptions {
        transient: a.transient,
        duration,
        method: a.integration.method,
        opts: a.integration.options(),
        ..LyapunovOptions::default()
    };
    let sp = spectrum::<_, 4, 20>(model, a.start.state::<WheelsetSpec, 4>()?, &lo)
        .with_context(|| format!("Lyapunov spectrum of the flow at V = {speed} m/s"))?;
    Ok(FlowLyapunov {
        lambda1: sp.exponents[0],
        stderr: sp.stderr[0],
        duration_s: sp.averaging_time,
    })
}

/// The plain-text summary of a flow run.
fn print_flow(a: &Args, run: &FlowRun, ctx: &mut Ctx) -> Result<()> {
    writeln!(
        ctx.out,
        "V = {} m/s: {} return pairs after {} s ({}), {:.2} s wall",
        run.speed, run.analysis.pairs, a.transient, run.attractor, run.wall_time_s
    )?;
    write!(ctx.out, "{}", FlowText(&run.analysis))?;
    if let Some(l) = &run.flow_lyapunov {
        writeln!(
            ctx.out,
            "largest Lyapunov exponent of the flow: {:.4} +- {:.1e} 1/s over {} s (map: {:.4} 1/s)",
            l.lambda1, l.stderr, l.duration_s, run.analysis.expansion.lyapunov_per_second
        )?;
    }
    if let Some(o) = &run.orbits {
        write!(ctx.out, "{o}")?;
    }
    for p in a.markdown.iter().chain(&a.orbits_csv).chain(&a.orbits_plot) {
        writeln!(ctx.out, "wrote {}", p.display())?;
    }
    Ok(())
}
