//! `hunting lyapunov`: the Lyapunov spectrum of the wheelset from the variational equations
//! with QR re-orthonormalisation (Benettin et al. 1980; see `hunting_analysis::lyapunov`), with
//! error bars from independent segments, the zero exponent of the flow direction and the
//! check sum of exponents = time-averaged divergence (Liouville).
//!
//! `--speed V` prints one spectrum; `--speed A:B --points N` scans N evenly spaced speeds in
//! parallel (deterministic: every speed starts from `--x0`), optionally writing the CSV
//! `speed,lambda1..4,stderr1..4,mean_divergence,message` with a provenance sidecar and a plot
//! of the two largest exponents against speed with their error bars.
//!
//! A scan takes `--shard K/N` (with `--out`): the speeds `i` with `i mod N = K - 1` are
//! computed into the resumable part `<out>.part-K-of-N` (rows of [`rows`], see `crate::shard`)
//! and `hunting merge` writes the CSV and the plot from the N parts, byte for byte those of
//! the single run (the provenance sidecar apart, which records the run itself).

mod rows;

use std::io::Write as _;

use super::{Ctx, StageOutput};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use hunting_analysis::lyapunov::{LyapunovOptions, grid, lyapunov_scan, spectrum};
use hunting_report::plot::{Colour, Curve, Legend, LinePlot, Marker, PlotWarning, line_xy};
use hunting_report::write::{Cell, Provenance, csv_table, provenance_sidecar};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;

use crate::model::{Laws, Loaded, ModelSpec, with_model};
use crate::model_args::ModelArgs;
use crate::options::{
    Integration, IntegrationDefaults, PlotAxes, Standard, Start, positive, report_plot_warnings,
};
use crate::shard::{PartHeader, ShardArg, Shardable, from_command};
use rows::{Row, merged_rows, run_shard};

/// A single speed or a range `A:B`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedSpec {
    /// One speed, m/s.
    One(f64),
    /// A range `A:B`, m/s.
    Range(f64, f64),
}

/// Parses `V` or `A:B` (speeds in m/s).
pub fn parse_speed(s: &str) -> Result<SpeedSpec, String> {
    let num = |p: &str| -> Result<f64, String> {
        let v: f64 = p
            .trim()
            .parse()
            .map_err(|_| format!("'{p}' in --speed '{s}' is not a number"))?;
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(format!("{p} in --speed '{s}' must be a positive speed"))
        }
    };
    match s.split_once(':') {
        Some((a, b)) => Ok(SpeedSpec::Range(num(a)?, num(b)?)),
        None => Ok(SpeedSpec::One(num(s)?)),
    }
}

/// Arguments of `hunting lyapunov`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Speed V [m/s], or a range A:B (A < B) for a scan with --points.
    #[arg(long, value_parser = parse_speed)]
    speed: SpeedSpec,
    /// Number of speeds of a scan, evenly spaced from A to B inclusive (at least 2).
    #[arg(long)]
    points: Option<usize>,
    /// Transient integrated before the tangent dynamics start [s].
    #[arg(long, default_value_t = 1000.0, value_parser = positive)]
    transient: f64,
    /// Alignment of the tangent basis (re-orthonormalised, not averaged) [s].
    #[arg(long, default_value_t = 100.0, value_parser = positive)]
    align: f64,
    /// Averaging time [s].
    #[arg(long, default_value_t = 2000.0, value_parser = positive)]
    duration: f64,
    /// Consecutive segments of the averaging time for the error estimate (at least 2).
    #[arg(long, default_value_t = 10)]
    segments: usize,
    /// Longest time between re-orthonormalisations [s] (default: the model's, the wheelset
    /// 1 s, the bogie 0.02 min(1, V / 30 m/s) s at the lowest speed: its exponents span about
    /// 23600 / V 1/s).
    #[arg(long, value_parser = positive)]
    interval: Option<f64>,
    #[command(flatten)]
    start: Start<Standard>,
    #[command(flatten)]
    integration: Integration<LyapunovIntegration>,
    /// Output CSV of a scan.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Plot of a scan: the two largest exponents against speed with error bars (.png/.svg).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    axes: PlotAxes,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    shard: ShardArg,
}

impl Shardable for Args {
    const NAME: &'static str = "lyapunov";

    from_command!(Lyapunov);

    fn output(&self) -> PathBuf {
        self.out.clone().unwrap_or_default()
    }

    fn merge(mut self, parts: &[PartHeader], ctx: &mut Ctx) -> Result<StageOutput> {
        self.quiet = true;
        with_model!(self.model, run_with(self, Some(parts), ctx))?;
        Ok(StageOutput::Files)
    }
}

/// The integration of `hunting lyapunov`: DOP853 at rtol 1e-9, the least CPU time that reaches
/// the accuracy of the former default (Verner 6(5) at 1e-9) for the exponent of a periodic
/// orbit (docs/wp/wp-lyap-12.png); on the chaotic attractors every tolerance down to 1e-5 is
/// within the statistical error (docs/wp/wp-lyap-10.125.png, wp-lyap-37.png).
#[derive(Debug, Clone)]
pub struct LyapunovIntegration;
impl IntegrationDefaults for LyapunovIntegration {
    const METHOD: &'static str = "dop853";
    const METHOD_HELP: &'static str = "Integration method (verner65: the paper's RK 6(5)). Default `dop853` at rtol 1e-9: of all methods and tolerances the least CPU time that reaches the accuracy of the former default, Verner 6(5) at 1e-9, for the largest exponent of the periodic orbit at V = 12 m/s (error 2.2e-11 against 6.1e-11, in 0.39 of its time; figure docs/wp/wp-lyap-12.png); on the two chaotic attractors of docs/wp/wp-lyap-10.125.png and docs/wp/wp-lyap-37.png every method and tolerance down to 1e-5 is within the exponent's statistical error (docs/benchmarks.md \"Work-precision\")";
    const RTOL_HELP: &'static str = "Relative tolerance (state and tangent vectors)";
    const ATOL_HELP: &'static str = "Absolute tolerance";
    const MAX_STEPS_HELP: &'static str = "Maximum number of step attempts per integration";
}

impl Args {
    fn options<M: ModelSpec<N>, const N: usize>(&self, speed: f64) -> LyapunovOptions {
        LyapunovOptions {
            transient: self.transient,
            align: self.align,
            duration: self.duration,
            segments: self.segments,
            interval: self.interval.unwrap_or_else(|| M::lyapunov_interval(speed)),
            method: self.integration.method,
            opts: self.integration.options(),
            ..LyapunovOptions::default()
        }
    }
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<()> {
    crate::options::check_outputs(a.out.as_deref(), a.plot.as_deref())?;
    with_model!(a.model, run_with(a, None, ctx))
}

/// Runs a single spectrum or a scan; `merge`: the scan's rows come from these parts.
fn run_with<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    a: Args,
    merge: Option<&[PartHeader]>,
    ctx: &mut Ctx,
) -> Result<()> {
    let lowest = match a.speed {
        SpeedSpec::One(v) | SpeedSpec::Range(v, _) => v,
    };
    let opts = a.options::<M, N>(lowest);
    opts.validate()?;
    match a.speed {
        SpeedSpec::One(v) => {
            if a.points.is_some() || a.out.is_some() || a.plot.is_some() || a.shard.shard.is_some()
            {
                bail!("--points, --out, --plot and --shard belong to a scan: give --speed A:B");
            }
            single::<M, L, N, D>(&a, v, &opts, ctx)
        }
        SpeedSpec::Range(lo, hi) => {
            let Some(points) = a.points else {
                bail!("a speed range needs --points N (at least 2)");
            };
            let speeds = grid(lo, hi, points).context("in --speed/--points")?;
            scan::<M, L, N, D>(&a, &speeds, &opts, merge, ctx)
        }
    }
}

fn pm(v: f64, e: f64) -> String {
    format!("{v:+.6e} ± {e:.1e}")
}

fn single<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    a: &Args,
    v: f64,
    opts: &LyapunovOptions,
    ctx: &mut Ctx,
) -> Result<()> {
    let x0 = a.start.state::<M, N>()?;
    let m = Loaded::<M, L, N>::new(&a.model, Some(v))?;
    let start = Instant::now();
    let s = spectrum::<_, N, D>(&m.model, x0, opts)
        .with_context(|| format!("Lyapunov spectrum at V = {v} m/s"))?;
    let wall = start.elapsed().as_secs_f64();
    let (zi, zl, ze) = s.zero_exponent();
    if ctx.json_mode {
        let mut out = json!({
            "speed": m.speed(),
            "options": opts,
            "spectrum": s,
            "wall_time_s": wall,
        });
        if let Some(note) = M::note(&m.params) {
            out["model"] = json!({"name": M::NAME, "creep": L::CREEP, "note": note});
        }
        return ctx.json(&out);
    }
    m.print_banner(&mut ctx.out)?;
    writeln!(
        ctx.out,
        "V = {} m/s: Lyapunov spectrum [1/s] over {} s ({} segments of {} s) after {} s transient and {} s alignment ({}, rtol {:e}, atol {:e})",
        m.speed(),
        opts.duration,
        opts.segments,
        opts.segment_length(),
        opts.transient,
        opts.align,
        opts.method,
        a.integration.rtol,
        a.integration.atol
    )?;
    for i in 0..N {
        writeln!(
            ctx.out,
            "  lambda{} = {}",
            i + 1,
            pm(s.exponents[i], s.stderr[i])
        )?;
    }
    writeln!(
        ctx.out,
        "  sum = {:+.9e}, mean divergence = {} (relative difference {:.1e})",
        s.sum(),
        pm(s.mean_divergence, s.divergence_stderr),
        s.sum_mismatch()
    )?;
    let verdict = if ze > 0.0 && zl.abs() <= 3.0 * ze {
        "zero within 3 standard errors"
    } else {
        "NOT zero within 3 standard errors (equilibrium, or too short a run)"
    };
    writeln!(
        ctx.out,
        "  flow direction: lambda{} = {} ({verdict})",
        zi + 1,
        pm(zl, ze)
    )?;
    writeln!(
        ctx.out,
        "  Kaplan-Yorke dimension {:.4}; {} steps ({} rejected), {} re-orthonormalisations, {:.2} s wall",
        s.kaplan_yorke_dimension(),
        s.stats.accepted,
        s.stats.rejected,
        s.reorthonormalisations,
        wall
    )?;
    Ok(())
}

/// The scan's rows: computed, or (`merge`) read from the parts; `None` after a shard's run,
/// which writes its part and no output.
fn scan_rows<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    a: &Args,
    m: &Loaded<M, L, N>,
    speeds: &[f64],
    opts: &LyapunovOptions,
    merge: Option<&[PartHeader]>,
    ctx: &mut Ctx,
) -> Result<Option<Vec<Row<N>>>> {
    let x0 = a.start.state::<M, N>()?;
    let identity = format!(
        "hunting {} lyapunov speeds={:?} x0={x0:?} options={opts:?} params={}",
        env!("CARGO_PKG_VERSION"),
        (speeds[0], speeds[speeds.len() - 1], speeds.len()),
        M::identity(&m.params)?
    );
    if let Some(parts) = merge {
        return merged_rows::<N>(parts, &identity, speeds.len()).map(Some);
    }
    if let Some(shard) = a.shard.shard {
        let out = a
            .out
            .as_deref()
            .context("--shard needs --out FILE (the part goes beside it)")?;
        let header = PartHeader::for_run(Args::NAME, &identity, shard, speeds.len(), out);
        let start = Instant::now();
        let (computed, owned) =
            run_shard::<_, N, D>(&m.model, speeds, x0, opts, &header, shard, rayon_threads())?;
        writeln!(
            ctx.out,
            "shard {shard}: {owned} of {} speeds ({computed} computed, {} resumed) in {:.2} s; wrote the part {} (combine the parts with `hunting merge`)",
            speeds.len(),
            owned - computed,
            start.elapsed().as_secs_f64(),
            header.path.display()
        )?;
        return Ok(None);
    }
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        let b =
            ProgressBar::with_draw_target(Some(speeds.len() as u64), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} speeds ({eta} left) {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    };
    let points = lyapunov_scan::<_, _, N, D>(&m.model, "V", speeds, x0, opts, |p| {
        bar.set_position(p.done as u64);
        bar.set_message(format!("V = {:.4}", p.value));
    })?;
    bar.finish_and_clear();
    Ok(Some(points.iter().map(Row::of).collect()))
}

fn scan<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    a: &Args,
    speeds: &[f64],
    opts: &LyapunovOptions,
    merge: Option<&[PartHeader]>,
    ctx: &mut Ctx,
) -> Result<()> {
    // Checked again here for a merge, which does not pass through `run`.
    crate::options::check_outputs(a.out.as_deref(), a.plot.as_deref())?;
    let x0 = a.start.state::<M, N>()?;
    let m = Loaded::<M, L, N>::new(&a.model, Some(speeds[0]))?;
    let start = Instant::now();
    let Some(points) = scan_rows::<M, L, N, D>(a, &m, speeds, opts, merge, ctx)? else {
        return Ok(());
    };
    let wall = start.elapsed().as_secs_f64();
    let failed = points.iter().filter(|p| p.outcome.is_err()).count();
    let command = ctx.command.clone();
    let mut prov = Provenance::new(command);
    prov.parameters = m.parameters_json()?;
    prov.method = format!(
        "variational equations with {} and event-located flange kinks; QR (modified Gram-Schmidt twice) at least every {} s; every speed from x0 = {:?}",
        a.integration.method,
        opts.interval,
        &x0[..]
    );
    prov.tolerances = json!({"rtol": a.integration.rtol, "atol": a.integration.atol});
    prov.extra = json!({"options": opts, "speeds": [speeds[0], speeds[speeds.len() - 1]],
        "points": speeds.len(), "failed": failed, "wall_time_s": wall,
        "threads": rayon_threads()});
    if let Some(out) = &a.out {
        write_csv(out, &points)?;
        provenance_sidecar(out, &prov)?;
    }
    if let Some(p) = &a.plot {
        let w = plot_scan(p, &points, opts, &a.axes)?;
        report_plot_warnings(ctx, &[(p.clone(), w)]);
        provenance_sidecar(p, &prov)?;
    }
    if ctx.json_mode {
        let rows: Vec<_> = points
            .iter()
            .map(|p| match &p.outcome {
                Ok(s) => {
                    json!({"speed": p.value, "exponents": &s.exponents[..], "stderr": &s.stderr[..],
                    "mean_divergence": s.mean_divergence, "sum_mismatch": s.sum_mismatch,
                    "zero_index": s.zero_index})
                }
                Err(e) => json!({"speed": p.value, "error": e}),
            })
            .collect();
        ctx.json(&json!({"options": opts, "points": rows, "wall_time_s": wall}))?;
    } else {
        m.print_banner(&mut ctx.out)?;
        let mut head = format!("{:>10}", "V [m/s]");
        for i in 0..N {
            let name = if i == 0 {
                "lambda1 [1/s]".to_string()
            } else {
                format!("lambda{}", i + 1)
            };
            head.push_str(&format!(" {name:>26}"));
        }
        writeln!(ctx.out, "{head} {:>14}", "mean div")?;
        for p in &points {
            match &p.outcome {
                Ok(s) => {
                    let mut line = format!("{:>10.5}", p.value);
                    for i in 0..N {
                        line.push_str(&format!(" {:>26}", pm(s.exponents[i], s.stderr[i])));
                    }
                    writeln!(ctx.out, "{line} {:>14.6e}", s.mean_divergence)?;
                }
                Err(e) => writeln!(ctx.out, "{:>10.5} failed: {e}", p.value)?,
            }
        }
        writeln!(
            ctx.out,
            "{} speeds in {:.2} s on {} threads{}",
            points.len(),
            wall,
            rayon_threads(),
            if failed > 0 {
                format!(", {failed} failed")
            } else {
                String::new()
            }
        )?;
        if let Some(out) = &a.out {
            writeln!(ctx.out, "wrote {}", out.display())?;
        }
        if let Some(p) = &a.plot {
            writeln!(ctx.out, "wrote {}", p.display())?;
        }
    }
    if failed == points.len() {
        bail!("the spectrum failed at every speed");
    }
    Ok(())
}

/// The number of threads of rayon's global pool (`RAYON_NUM_THREADS` or the core count).
fn rayon_threads() -> usize {
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

fn write_csv<const N: usize>(path: &Path, points: &[Row<N>]) -> Result<usize> {
    let mut names = vec!["speed".to_string()];
    names.extend((1..=N).map(|i| format!("lambda{i}")));
    names.extend((1..=N).map(|i| format!("stderr{i}")));
    names.extend(["mean_divergence".to_string(), "message".to_string()]);
    let header: Vec<&str> = names.iter().map(String::as_str).collect();
    let rows = points.iter().map(|p| {
        let mut row = vec![Cell::Num(p.value)];
        match &p.outcome {
            Ok(s) => {
                row.extend(s.exponents.iter().map(|&v| Cell::Num(v)));
                row.extend(s.stderr.iter().map(|&v| Cell::Num(v)));
                row.push(Cell::Num(s.mean_divergence));
                row.push(Cell::Text(String::new()));
            }
            Err(e) => {
                row.extend((0..=2 * N).map(|_| Cell::Num(f64::NAN)));
                row.push(Cell::Text(format!("{e:#}")));
            }
        }
        row
    });
    csv_table(path, &header, rows).with_context(|| format!("writing {}", path.display()))
}

fn plot_scan<const N: usize>(
    path: &Path,
    points: &[Row<N>],
    opts: &LyapunovOptions,
    axes: &PlotAxes,
) -> Result<Vec<PlotWarning>> {
    let ok: Vec<(f64, &rows::Values<N>)> = points
        .iter()
        .filter_map(|p| p.outcome.as_ref().ok().map(|s| (p.value, s)))
        .collect();
    let curve = |i: usize, colour: usize, label: &str| Curve {
        label: label.into(),
        points: ok.iter().map(|(v, s)| (*v, s.exponents[i])).collect(),
        error: Some(ok.iter().map(|(_, s)| s.stderr[i]).collect()),
        colour: Colour::Palette(colour),
        marker: Some(Marker::Dot(2)),
        ..Curve::default()
    };
    let plot = LinePlot {
        title: format!(
            "Lyapunov exponents after {} s, averaged over {} s (± 1 standard error of {} segments)",
            opts.transient, opts.duration, opts.segments
        ),
        x_label: "speed V [m/s]".into(),
        y_label: "Lyapunov exponent [1/s]".into(),
        curves: vec![curve(0, 0, "λ₁"), curve(1, 2, "λ₂")],
        hlines: vec![(0.0, "0".into())],
        x_range: axes.x_range,
        y_range: axes.y_range,
        // Below the plot: a corner box covered the exponents at the highest speeds.
        legend: Legend::Below,
        x_units: axes.axis_units(),
        ..LinePlot::default()
    };
    line_xy(path, &plot).with_context(|| format!("writing {}", path.display()))
}
