//! `hunting sweep`: brute-force amplitude (bifurcation) diagrams, the paper's figures 3, 4, 7,
//! 8, 9 and 13: for each speed of a grid, the maxima of x1 on the section x2 = 0 after a
//! transient, with the flange contacts between returns and a classification of the attractor.
//!
//! Writes the returns (`speed,x1,x3,x4,t,direction,return,extremum,contacts`, one row per
//! recorded return), the per-speed classification (`<out stem>.classes.csv`), provenance
//! sidecars and optionally a plot. Finished speeds go to the journal `<out>.journal` as they
//! complete, so a killed sweep restarted with the same arguments resumes (see
//! `hunting_analysis::sweep`); the journal is removed once the outputs are written.
//!
//! With `--shard K/N` only the work units `u` with `u mod N = K - 1` are computed (units as
//! in `hunting_analysis::sweep`: chunks of consecutive speeds in follow mode, single speeds in
//! fresh mode), into the part `<out>.part-K-of-N` (a sweep journal with the shard header of
//! `crate::shard`), and no output is written; `hunting merge` writes the outputs from the N
//! parts, byte for byte those of the single run (the provenance sidecars apart: they record
//! the command line, the thread count and the wall time).

use std::io::Write as _;

use hunting_paper::reproduce::SweepPoint;

use super::{Ctx, StageOutput};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use hunting_analysis::attractor::{Attractor, ClassifyOptions};
use hunting_analysis::section::{Extremum, ReturnOptions};
use hunting_analysis::sweep::{
    Directions, GridFailure, GridOutcome, GridResult, Journal, ParameterGrid, SweepConfig,
    SweepMode, SweepOutcome, on_threads, sweep_shard,
};
use hunting_analysis::{AnalysisError, InvalidInput, RangeFault};
use hunting_report::plot::{Colour, Marker, PlotWarning, ScatterPlot, Series, SweepPair, scatter};
use hunting_report::write::{Cell, Provenance, csv_table, csv_table_blocks, provenance_sidecar};
use serde_json::json;

use crate::model::{Laws, Loaded, ModelSpec, with_model};
use crate::model_args::ModelArgs;
use crate::options::{
    Integration, IntegrationDefaults, Output, OutputDefaults, PlotAxes, PlotOverlap, Start,
    StartDefaults, check_writable, non_negative, positive, report_plot_warnings,
};
use crate::resumable::{self, Resume, ResumeDefaults, Source};
use crate::shard::{PartHeader, ShardSpec, Shardable, from_command, mark_done};

/// Arguments of `hunting sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Speed range A:B [m/s], A < B (e.g. 10.0:10.7).
    #[arg(long, value_parser = parse_range)]
    speed: (f64, f64),
    /// Number of speeds, evenly spaced from A to B inclusive.
    #[arg(long)]
    points: usize,
    /// Transient integrated at each speed before recording [s].
    #[arg(long, default_value_t = 1000.0, value_parser = non_negative, allow_hyphen_values = true)]
    transient: f64,
    /// Maxima of x1 recorded per speed.
    #[arg(long, default_value_t = 300)]
    record: usize,
    /// Also write the minima of x1 (the lower part of the section).
    #[arg(long)]
    minima: bool,
    /// Sweep direction in follow mode: up, down or both.
    #[arg(long, default_value = "up", value_parser = parse_directions)]
    direction: Directions,
    /// follow: each speed starts from the previous speed's attractor; fresh: from --x0.
    #[arg(long, default_value = "follow", value_parser = parse_mode)]
    mode: SweepMode,
    #[command(flatten)]
    start: Start<SweepStart>,
    /// Speeds per follow-mode chunk (chunks run in parallel, each starting from --x0 after
    /// --warmup, on the asymmetric twin displaced towards positive x1); 0: one chunk per
    /// direction (strictly sequential).
    #[arg(long, default_value_t = 50)]
    chunk_len: usize,
    /// Warm-up of the first speed of each follow-mode chunk, before its transient [s]
    /// (default 2 x --transient).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    warmup: Option<f64>,
    #[command(flatten)]
    integration: Integration<SweepIntegration>,
    /// Relative tolerance for "the same state" in the attractor classification.
    #[arg(long, default_value_t = 1e-6, value_parser = positive)]
    class_tol: f64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    output: Output<SweepOutput>,
    /// Output CSV of the per-speed classification (default: <out stem>.classes.csv).
    #[arg(long, value_name = "FILE")]
    classes: Option<PathBuf>,
    #[command(flatten)]
    axes: PlotAxes,
    /// Also plot the maxima of the mirror image x -> -x of each attractor (-x1 at its
    /// minima): both members of a pair of asymmetric attractors appear, as in figure 4.
    #[arg(long)]
    mirror: bool,
    /// How the up and down sweeps of `--direction both` are drawn: coverage (each pixel
    /// coloured by which sweeps reach it: up only, down only, both in dark grey), split (up
    /// and down in panels side by side), dodge (pixel columns interleaved), overdraw.
    #[arg(long, value_enum, default_value_t = PlotOverlap::Coverage)]
    overlap: PlotOverlap,
    #[command(flatten)]
    resume: Resume<SweepResume>,
}

impl Shardable for Args {
    const NAME: &'static str = "sweep";

    from_command!(Sweep);

    fn output(&self) -> PathBuf {
        self.output.out().map(Path::to_path_buf).unwrap_or_default()
    }

    fn merge(mut self, parts: &[PartHeader], ctx: &mut Ctx) -> Result<StageOutput> {
        self.resume.quiet = true;
        with_model!(self.model, run_with(self, Source::Merge(parts), ctx))
    }
}

/// The integration of `hunting sweep`: DOP853 at rtol 1e-8, more accurate and faster for
/// amplitude diagrams than Verner 6(5) at 1e-7 (docs/benchmarks.md, "Method and tolerance of
/// the sweep"); 1e-8 is what a convergence check justifies for amplitude diagrams (10.0-10.7
/// m/s, 140 speeds, against DOP853 at 1e-10: every periodic classification agrees, the maxima
/// of periodic attractors on the same branch agree to 7e-11 relative in the median and 8e-9 at
/// worst; only the symmetry flag of chaotic attractors differs, as between any two runs).
#[derive(Debug, Clone)]
pub struct SweepIntegration;
impl IntegrationDefaults for SweepIntegration {
    const METHOD: &'static str = "dop853";
    const RTOL: &'static str = "0.00000001";
    const METHOD_HELP: &'static str = "Integration method (verner65: the paper's RK 6(5)). Default `dop853` at rtol 1e-8: more accurate and faster for amplitude diagrams than Verner 6(5) at 1e-7 (docs/benchmarks.md, \"Method and tolerance of the sweep\"), and at one sweep speed the cheapest method at every accuracy down to 2e-11 (figure docs/wp/wp-sweep-10.4.png, docs/benchmarks.md \"Work-precision\")";
    const RTOL_HELP: &'static str = "Relative tolerance. The default 1e-8 (with DOP853) is what a convergence check justifies for amplitude diagrams (10.0-10.7 m/s, 140 speeds, against DOP853 at 1e-10: every periodic classification agrees, the maxima of periodic attractors on the same branch agree to 7e-11 relative in the median and 8e-9 at worst; only the symmetry flag of chaotic attractors differs, as between any two runs); tighten it for accurate single orbits";
    const MAX_STEPS_HELP: &'static str = "Maximum number of step attempts per speed";
}

/// The start of `hunting sweep`.
#[derive(Debug, Clone)]
pub struct SweepStart;
impl StartDefaults for SweepStart {
    const HELP: &'static str = "Initial state x1 [m], x2 [m/s], x3 [rad], x4 [rad/s] of fresh speeds and of the first speed of each follow-mode chunk";
}

/// `--out` and `--plot` of `hunting sweep`.
#[derive(Debug, Clone)]
pub struct SweepOutput;
impl OutputDefaults for SweepOutput {
    const OUT_HELP: &'static str = "Output CSV of the returns";
    const PLOT_HELP: &'static str = "Amplitude diagram (.png or .svg; repeat for both)";
}

/// Parses a speed range `A:B`.
pub fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("'{s}' is not a range A:B (e.g. 10.0:10.7)"))?;
    let num = |p: &str| -> Result<f64, String> {
        let v: f64 = p
            .trim()
            .parse()
            .map_err(|_| format!("'{p}' in the range '{s}' is not a number"))?;
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(format!("{p} in the range '{s}' must be a positive speed"))
        }
    };
    Ok((num(a)?, num(b)?))
}

fn parse_directions(s: &str) -> Result<Directions, String> {
    match s {
        "up" => Ok(Directions::Up),
        "down" => Ok(Directions::Down),
        "both" => Ok(Directions::Both),
        _ => Err(format!("unknown direction '{s}'; choose up, down or both")),
    }
}

fn parse_mode(s: &str) -> Result<SweepMode, String> {
    match s {
        "follow" => Ok(SweepMode::Follow),
        "fresh" => Ok(SweepMode::Fresh),
        _ => Err(format!("unknown mode '{s}'; choose follow or fresh")),
    }
}

/// `<stem>.<suffix>` beside `path`.
fn beside(path: &Path, suffix: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep".into());
    path.with_file_name(format!("{stem}.{suffix}"))
}

/// The journal of `out`: `<out>.journal`.
pub fn journal_path(out: &Path) -> PathBuf {
    let mut name = out.file_name().unwrap_or_default().to_os_string();
    name.push(".journal");
    out.with_file_name(name)
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    with_model!(a.model, run_with(a, Source::Run, ctx))
}

/// `--no-fsync` of `hunting sweep`.
#[derive(Debug, Clone)]
pub struct SweepResume;
impl ResumeDefaults for SweepResume {
    const NO_FSYNC_HELP: &'static str = "Do not fsync the journal after every speed (a killed run still resumes; a power cut may lose the last speeds)";
}

/// The end of a shard's run: the completion line in its part and a summary.
fn finish_shard<const N: usize>(
    shard: ShardSpec,
    journal: &Journal<N>,
    outcome: &SweepOutcome<N>,
    units: usize,
    wall: f64,
    ctx: &mut Ctx,
) -> Result<StageOutput> {
    let owned = shard.owned(units);
    mark_done(journal.path(), owned)?;
    writeln!(
        ctx.out,
        "shard {shard}: {owned} of {units} work units, {} speeds ({} computed, {} resumed) in {wall:.2} s; wrote the part {} (combine the parts with `hunting merge`)",
        outcome.results.len(),
        outcome.computed,
        outcome.resumed,
        journal.path().display()
    )?;
    Ok(StageOutput::Files)
}

fn run_with<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    a: Args,
    source: Source<'_>,
    ctx: &mut Ctx,
) -> Result<StageOutput> {
    let out = a.output.required()?;
    let grid = grid_of(&a)?;
    if a.record == 0 {
        bail!("--record must be at least 1");
    }
    let classes_path = a
        .classes
        .clone()
        .unwrap_or_else(|| beside(out, "classes.csv"));
    a.output.check()?;
    check_writable(&classes_path)?;
    let m = Loaded::<M, L, N>::new(&a.model, Some(a.speed.0))?;
    let model = &m.model;
    let cfg = config::<M, N>(&a, grid)?;
    cfg.validate()?;
    let identity = format!(
        "hunting {} {} params={}",
        env!("CARGO_PKG_VERSION"),
        cfg.identity(),
        M::identity(&m.params)?
    );
    // The sweep's own journal is `<out>.journal`.
    let plan = (a.resume).plan(
        Args::NAME,
        &identity,
        (cfg.units().len(), out),
        journal_path(out),
    );
    let lock = plan.lock(source, ctx)?;
    let units = cfg.units();
    let journal = plan.open(source, |j: &Journal<N>, u| {
        units[u].1.iter().any(|&i| !j.has(units[u].0, i))
    })?;
    let resumed = journal.loaded().len();
    let shard = plan.shard_of(source);
    let owns = |u: usize| shard.is_none_or(|s| s.owns(u));
    let total: usize = units
        .iter()
        .enumerate()
        .filter_map(|(u, (_, speeds))| owns(u).then_some(speeds.len()))
        .sum();
    let bar = crate::progress::counting(a.resume.quiet, total, "speeds ({eta} left) {msg}");
    resumable::announce(
        journal.path(),
        lock.is_some(),
        (resumed, total),
        "speeds",
        a.resume.quiet,
    );
    let start = Instant::now();
    let threads = crate::options::threads(a.threads, ctx);
    let (outcome, threads) = on_threads(threads, || {
        sweep_shard(model, &cfg, Some(&journal), &owns, |p| {
            bar.set_position(p.done as u64);
            bar.set_message(format!("{} V = {:.5}", p.pass.name(), p.value));
            ControlFlow::Continue(())
        })
    })?;
    let outcome = outcome?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    resumable::check_done(
        (outcome.complete, outcome.computed),
        source,
        ("sweep", "speeds"),
        journal.path(),
    )?;
    if let Some(s) = shard {
        return finish_shard(s, &journal, &outcome, units.len(), wall, ctx);
    }

    // The rows are formatted in parallel, on the sweep's number of threads.
    let (rows, _) = on_threads(threads, || write_returns::<M, N>(out, &outcome, a.minima))?;
    let rows = rows?;
    write_classes::<M, N>(&classes_path, &outcome)?;
    let prov = provenance::<M, L, N>(
        &a,
        ctx.command.clone(),
        &m,
        &cfg,
        threads,
        wall,
        &outcome,
        &classes_path,
    )?;
    provenance_sidecar(out, &prov)?;
    provenance_sidecar(&classes_path, &prov)?;
    let mut drawn = Vec::new();
    for p in &a.output.plot {
        let style = (a.minima, a.mirror, a.overlap, &a.axes);
        let w = plot_sweep::<M, N>(p, &outcome, &cfg, M::delta(&m.params), style)?;
        provenance_sidecar(p, &prov)?;
        drawn.push((p.clone(), w));
    }
    report_plot_warnings(ctx, &drawn);
    resumable::finish(journal, source)?;
    drop(lock);

    let written: Vec<&PathBuf> = std::iter::once(&classes_path)
        .chain(&a.output.plot)
        .collect();
    let run = (wall, threads, rows);
    say_done(ctx, m.banner(), &outcome, run, out, &written)?;
    every_speed_failed(&outcome)?;
    Ok(StageOutput::Sweep(points(&outcome)))
}

/// Prints what a finished sweep did: the model's banner, the speeds (computed, resumed), the
/// time (`run` = wall seconds, threads, rows of returns) and the files written.
fn say_done<const N: usize>(
    ctx: &mut Ctx,
    banner: Vec<String>,
    outcome: &SweepOutcome<N>,
    (wall, threads, rows): (f64, usize, usize),
    out: &Path,
    written: &[&PathBuf],
) -> Result<()> {
    let mut said = banner;
    said.push(format!(
        "{} speeds ({} computed, {} resumed) in {wall:.2} s on {threads} threads: {}",
        outcome.results.len(),
        outcome.computed,
        outcome.resumed,
        summary(outcome),
    ));
    said.push(format!("wrote {} ({rows} returns)", out.display()));
    said.extend(written.iter().map(|p| format!("wrote {}", p.display())));
    for line in said {
        writeln!(ctx.out, "{line}")?;
    }
    Ok(())
}

/// The speed grid of the arguments.
fn grid_of(a: &Args) -> Result<ParameterGrid> {
    ParameterGrid::new(a.speed.0, a.speed.1, a.points)
        .map_err(|e| match e {
            AnalysisError::InvalidInput(InvalidInput::Range {
                fault: RangeFault::Reversed,
                ..
            }) => anyhow!("{e} (use --direction down to sweep downwards)"),
            e => e.into(),
        })
        .context("in --speed/--points")
}

/// The provenance record of a sweep: the parameters with `V` replaced by the swept range.
#[allow(clippy::too_many_arguments)]
fn provenance<M: ModelSpec<N>, L: Laws, const N: usize>(
    a: &Args,
    command: String,
    m: &Loaded<M, L, N>,
    cfg: &SweepConfig<N>,
    threads: usize,
    wall: f64,
    outcome: &SweepOutcome<N>,
    classes_path: &Path,
) -> Result<Provenance> {
    let mut prov = Provenance::new(command);
    prov.parameters = m.parameters_json()?;
    let values = match prov.parameters.get_mut("values") {
        Some(v) => v,
        None => &mut prov.parameters,
    };
    if let Some(v) = values.get_mut("V") {
        *v = json!(format!(
            "swept: {}:{} with {} points",
            a.speed.0, a.speed.1, a.points
        ));
    }
    prov.method = method_text(a, cfg.warmup, M::STATE_NAMES[M::SECTION.index]);
    prov.tolerances =
        json!({"rtol": a.integration.rtol, "atol": a.integration.atol, "class_tol": a.class_tol});
    prov.extra = json!({
        "speed": [a.speed.0, a.speed.1], "points": a.points, "transient_s": a.transient,
        "record": a.record, "x0": &cfg.x0[..], "threads": threads,
        "wall_time_s": wall, "computed": outcome.computed, "resumed": outcome.resumed,
        "classes": classes_path.file_name().map(|n| n.to_string_lossy().into_owned()),
    });
    Ok(prov)
}

/// The attractor class at every speed, for the report.
fn points<const N: usize>(outcome: &SweepOutcome<N>) -> Vec<SweepPoint> {
    outcome
        .results
        .iter()
        .map(|r| {
            let (distinct_maxima, symmetric) = match &r.attractor {
                Some(Attractor::Periodic {
                    distinct_maxima,
                    symmetric,
                    ..
                }) => (Some(*distinct_maxima), Some(*symmetric)),
                Some(Attractor::NotPeriodic { symmetric, .. }) => (None, Some(*symmetric)),
                _ => (None, None),
            };
            SweepPoint {
                direction: r.pass.name(),
                speed: r.value,
                class: r.attractor.as_ref().map_or("failed", |a| a.name()),
                distinct_maxima,
                symmetric,
            }
        })
        .collect()
}

/// The sweep's configuration from the arguments.
fn config<M: ModelSpec<N>, const N: usize>(
    a: &Args,
    grid: ParameterGrid,
) -> Result<SweepConfig<N>> {
    Ok(SweepConfig {
        parameter: "V",
        grid,
        directions: a.direction,
        mode: a.mode,
        x0: a.start.state::<M, N>()?,
        returns: ReturnOptions {
            index: M::SECTION.index,
            ..ReturnOptions::paper(a.transient, a.record)
        },
        warmup: a.warmup.unwrap_or(2.0 * a.transient),
        chunk_len: a.chunk_len,
        method: a.integration.method,
        opts: a.integration.options(),
        rule: M::contacts(),
        classify: ClassifyOptions {
            tol: a.class_tol,
            floor: (1e3 * a.integration.atol).max(ClassifyOptions::default().floor),
            ..ClassifyOptions::on_section(M::SECTION.index, M::SECTION.measure)
        },
    })
}

/// The attractor classes found, with their counts: "12 periodic, 3 not-periodic".
fn summary<const N: usize>(outcome: &SweepOutcome<N>) -> String {
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    let mut failed = 0usize;
    for r in &outcome.results {
        match &r.attractor {
            Some(at) => *counts.entry(at.name()).or_default() += 1,
            None => failed += 1,
        }
    }
    let mut parts: Vec<String> = counts.iter().map(|(k, v)| format!("{v} {k}")).collect();
    if failed > 0 {
        parts.push(format!("{failed} failed (see the classes file)"));
    }
    parts.join(", ")
}

/// The method of the provenance record.
fn method_text(a: &Args, warmup: f64, section: &str) -> String {
    format!(
        "{} with event-located flange kinks; section {section} = 0 located on the dense output; {} mode{}",
        a.integration.method,
        match a.mode {
            SweepMode::Follow => "follow",
            SweepMode::Fresh => "fresh",
        },
        match a.mode {
            SweepMode::Follow => format!(
                " in chunks of {} speeds, each warmed up for {} s from x0",
                a.chunk_len, warmup
            ),
            SweepMode::Fresh => String::new(),
        }
    )
}

/// A sweep in which no speed could be integrated has no result to show: an error (after the
/// files, which hold every speed's reason), with the first failure's reason.
fn every_speed_failed<const N: usize>(outcome: &SweepOutcome<N>) -> Result<()> {
    fn failure<const N: usize>(r: &GridResult<N>) -> Option<(f64, &GridFailure)> {
        match &r.outcome {
            GridOutcome::Failed { failure } => Some((r.value, failure)),
            GridOutcome::Done { .. } => None,
        }
    }
    match outcome.results.first().and_then(failure) {
        Some((speed, message)) if outcome.results.iter().all(|r| failure(r).is_some()) => bail!(
            "every one of the {} speeds failed; the first, at V = {speed} m/s: {message}",
            outcome.results.len()
        ),
        _ => Ok(()),
    }
}

fn write_returns<M: ModelSpec<N>, const N: usize>(
    path: &Path,
    outcome: &SweepOutcome<N>,
    minima: bool,
) -> Result<usize> {
    // The state at the return without the section coordinate (zero there).
    let columns: Vec<usize> = (0..N).filter(|&i| i != M::SECTION.index).collect();
    let mut header = vec!["speed"];
    header.extend(columns.iter().map(|&i| M::STATE_NAMES[i]));
    header.extend(["t", "direction", "return_index", "extremum", "contacts"]);
    // One block of rows per speed, formatted in parallel.
    let rows = |r: &GridResult<N>| {
        r.returns()
            .iter()
            .filter(|q| minima || q.extremum == Extremum::Maximum)
            .map(|q| {
                let mut row = vec![Cell::Num(r.value)];
                row.extend(columns.iter().map(|&i| Cell::Num(q.x[i])));
                row.extend([
                    Cell::Num(q.t),
                    Cell::from(r.pass.name()),
                    Cell::from(q.index),
                    Cell::from(q.extremum.name()),
                    Cell::Text(q.contacts.to_string()),
                ]);
                row
            })
            .collect()
    };
    Ok(csv_table_blocks(path, &header, &outcome.results, rows)?)
}

fn write_classes<M: ModelSpec<N>, const N: usize>(
    path: &Path,
    outcome: &SweepOutcome<N>,
) -> Result<usize> {
    let measure = M::STATE_NAMES[M::SECTION.measure];
    let (min_name, max_name) = (format!("min_{measure}"), format!("max_{measure}"));
    let header = [
        "speed",
        "direction",
        "class",
        "returns_per_period",
        "distinct_maxima",
        "period",
        "symmetric",
        "symmetry_distance",
        "residual",
        "maxima",
        &min_name,
        &max_name,
        "message",
    ];
    // A missing value is NaN, as in every CSV of the program (docs/outputs.md).
    let empty = || Cell::Num(f64::NAN);
    let rows = outcome.results.iter().map(|r| {
        let maxima: Vec<f64> = r
            .returns()
            .iter()
            .filter(|q| q.extremum == Extremum::Maximum)
            .map(|q| q.x[M::SECTION.measure])
            .collect();
        let lo = maxima.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = maxima.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let range = |v: f64| {
            if maxima.is_empty() {
                empty()
            } else {
                Cell::Num(v)
            }
        };
        let mut row = vec![Cell::Num(r.value), Cell::from(r.pass.name())];
        match &r.attractor {
            None => {
                row.push(Cell::from("failed"));
                row.extend((0..6).map(|_| empty()));
            }
            Some(at) => {
                row.push(Cell::from(at.name()));
                match at {
                    Attractor::Periodic {
                        returns_per_period,
                        distinct_maxima,
                        period,
                        symmetric,
                        residual,
                    } => row.extend([
                        Cell::from(*returns_per_period),
                        Cell::from(*distinct_maxima),
                        Cell::Num(*period),
                        Cell::from(if *symmetric { "true" } else { "false" }),
                        empty(),
                        Cell::Num(*residual),
                    ]),
                    Attractor::NotPeriodic {
                        symmetric,
                        symmetry_distance,
                    } => row.extend([
                        empty(),
                        empty(),
                        empty(),
                        Cell::from(if *symmetric { "true" } else { "false" }),
                        Cell::Num(*symmetry_distance),
                        empty(),
                    ]),
                    Attractor::Decaying { ratio } => row.extend([
                        empty(),
                        empty(),
                        empty(),
                        empty(),
                        empty(),
                        Cell::Num(*ratio),
                    ]),
                    Attractor::Equilibrium => row.extend((0..6).map(|_| empty())),
                }
            }
        }
        row.push(Cell::from(maxima.len()));
        row.push(range(lo));
        row.push(range(hi));
        row.push(match &r.outcome {
            GridOutcome::Failed { failure } => Cell::Text(failure.to_string()),
            GridOutcome::Done { stop, .. } => match stop {
                hunting_analysis::section::ReturnStop::Complete => empty(),
                hunting_analysis::section::ReturnStop::NoReturn { t } => {
                    Cell::Text(format!("no return to the section after t = {t} s"))
                }
            },
        });
        row
    });
    Ok(csv_table(path, &header, rows)?)
}

/// The up and down sweeps of the extremum `ext`, series `up` and `down`: their shared pixels
/// "maxima (up and down)" in dark grey, the minima's in a lighter grey.
fn sweep_pair(up: usize, down: usize, ext: Extremum) -> SweepPair {
    match ext {
        Extremum::Maximum => SweepPair::new(up, down, "maxima (up and down)"),
        Extremum::Minimum => SweepPair {
            colour: Colour::Rgb(120, 120, 120),
            ..SweepPair::new(up, down, "minima (up and down)")
        },
    }
}

/// The number of points above which a pass is drawn in single pixels (`Marker::Pixel`).
const DENSE: usize = 50_000;

fn plot_sweep<M: ModelSpec<N>, const N: usize>(
    path: &Path,
    outcome: &SweepOutcome<N>,
    cfg: &SweepConfig<N>,
    delta: f64,
    (minima, mirror, overlap, axes): (bool, bool, PlotOverlap, &PlotAxes),
) -> Result<Vec<PlotWarning>> {
    let (mx, sx) = M::plot_names();
    let measure = M::SECTION.measure;
    // The points (speed, sign x[measure]) of one pass at its extrema `ext`.
    let points_of = |pass, ext, sign: f64| -> Vec<(f64, f64)> {
        outcome
            .results
            .iter()
            .filter(|r| r.pass == pass)
            .flat_map(|r| {
                r.returns()
                    .iter()
                    .filter(move |q| q.extremum == ext)
                    .map(move |q| (r.value, sign * q.x[measure]))
            })
            .collect()
    };
    let mut series = Vec::new();
    if mirror {
        for (k, pass) in cfg.passes().into_iter().enumerate() {
            let points = points_of(pass, Extremum::Minimum, -1.0);
            let colour = if k == 0 {
                Colour::Rgb(150, 150, 150)
            } else {
                Colour::Rgb(200, 160, 120)
            };
            series.push(
                Series::new(
                    format!("mirror image: −{mx} at the minima ({})", pass.name()),
                    points,
                )
                .colour(colour)
                .marker(Marker::Dot(1)),
            );
        }
    }
    // The series of the first pass (up) at each extremum, and the up and down pairs.
    let mut first: Vec<(Extremum, usize)> = Vec::new();
    let mut pairs = Vec::new();
    for (k, pass) in cfg.passes().into_iter().enumerate() {
        for ext in [Extremum::Maximum, Extremum::Minimum] {
            if ext == Extremum::Minimum && !minima {
                continue;
            }
            match first.iter().find(|f| f.0 == ext) {
                None => first.push((ext, series.len())),
                Some(&(_, up)) => pairs.push(sweep_pair(up, series.len(), ext)),
            }
            let points = points_of(pass, ext, 1.0);
            let colour = match (k, ext) {
                (0, Extremum::Maximum) => Colour::Palette(2),
                (_, Extremum::Maximum) => Colour::Palette(1),
                (0, Extremum::Minimum) => Colour::Palette(6),
                (_, Extremum::Minimum) => Colour::Palette(5),
            };
            let label = format!(
                "{} ({})",
                match ext {
                    Extremum::Maximum => "maxima",
                    Extremum::Minimum => "minima",
                },
                pass.name()
            );
            // A dense pass in single pixels: dots would cover the other pass's points next
            // to them, and coinciding up and down sweeps could not both show.
            let marker = if points.len() > DENSE {
                Marker::Pixel
            } else {
                Marker::Dot(1)
            };
            series.push(Series::new(label, points).colour(colour).marker(marker));
        }
    }
    let mut hlines = vec![(delta, "δ (flange)".to_string())];
    if minima {
        hlines.push((-delta, "−δ".to_string()));
    }
    let plot = ScatterPlot {
        title: format!(
            "Amplitude diagram: {mx} at {sx} = 0 after {} s ({} maxima per speed)",
            cfg.returns.transient, cfg.returns.maxima
        ),
        x_label: "speed V [m/s]".into(),
        y_label: if minima {
            format!("{mx} at the extrema [m]")
        } else {
            format!("{mx} at the maxima [m]")
        },
        series,
        // The data's extent padded, so that the first and last speeds are off the frame.
        x_range: axes.x_range,
        y_range: axes.y_range,
        hlines,
        pairs,
        overlap: overlap.overlap(),
        ..ScatterPlot::default()
    }
    .with_units(axes.axis_units());
    Ok(scatter(path, &plot)?)
}
