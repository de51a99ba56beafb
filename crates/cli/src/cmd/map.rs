//! `hunting map`: a two-dimensional brute-force stability map over the speed `V` and one named
//! parameter (`--vary k2=0:1.6e5`): every cell classified from a small and a large initial
//! disturbance (trivial, symmetric periodic, asymmetric periodic, not periodic), with the
//! amplitude and the bistable cells; parallel, deterministic for any thread count, resumable
//! from `<out>/map.journal`. Writes `<out>/map.csv` (with a provenance sidecar),
//! `<out>/summary.json`, and the figure `<out>/map.png` and `<out>/map.svg`, on which the curves
//! of `hunting critical --vary ... --csv DIR` are drawn with `--curves DIR`; the agreement of
//! the map's boundaries with those curves goes into the summary.
//! See `hunting_analysis::stability_map` and docs/critical.md.
//!
//! With `--shard K/N` only the cells `k = i + n_V j` with `k mod N = K - 1` are computed, into
//! the part `<out>.part-K-of-N` (a file beside the folder: a map journal with the shard header
//! of `crate::shard`), and nothing else is written; `hunting merge` writes the folder from
//! the N parts: map.csv and the figures byte for byte those of the single run; the summary and
//! the provenance sidecars differ only in what they record of the run itself (command line,
//! threads, wall time, cells computed and resumed).

use std::io::Write as _;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use hunting_analysis::attractor::ClassifyOptions;
use hunting_analysis::section::{ContactRule, ReturnOptions};
use hunting_analysis::stability_map::{
    Agreement, CellClass, Disturbance, MapConfig, MapJournal, MapOutcome, boundary_agreement,
    stability_map_shard,
};
use hunting_analysis::sweep::{ParameterGrid, on_threads};
use hunting_report::plot::{Colour, Curve, HeatClass, HeatMap, Legend, Marker, heatmap};
use hunting_report::write::{Cell, Provenance, csv_table, json_pretty, provenance_sidecar};
use serde::Serialize;
use serde_json::json;

use super::sweep::{SweepIntegration, parse_range};
use super::{Ctx, StageOutput};
use crate::model::{ModelSpec, WheelsetSpec, resolve_state};
use crate::model_args::ModelArgs;
use crate::options::{
    Integration, non_negative, parse_named_range, positive, report_plot_warnings,
};
use crate::resumable::{self, Resume, ResumeDefaults, Source};
use crate::shard::{PartHeader, Shardable, from_command, mark_done};

/// Arguments of `hunting map`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Speed range A:B [m/s], A < B.
    #[arg(long, value_parser = parse_range)]
    speed: (f64, f64),
    /// Number of speeds, evenly spaced from A to B inclusive.
    #[arg(long)]
    points: usize,
    /// The second parameter and its range, NAME=LO:HI (any model parameter, e.g. k2=0:1.6e5).
    #[arg(long, value_name = "NAME=LO:HI", value_parser = parse_vary)]
    vary: (String, f64, f64),
    /// Number of values of the second parameter, evenly spaced from LO to HI inclusive.
    #[arg(long)]
    vary_points: usize,
    /// Transient integrated in each cell before the classification window [s].
    #[arg(long, default_value_t = 300.0, value_parser = non_negative, allow_hyphen_values = true)]
    transient: f64,
    /// Maxima of x1 recorded in the classification window.
    #[arg(long, default_value_t = 20)]
    window: usize,
    /// The small disturbance: x1 [m] at rest.
    #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
    small: f64,
    /// The large disturbance: x1 in multiples of the flange clearance delta, at rest.
    #[arg(long, default_value_t = 1.5, allow_hyphen_values = true)]
    large: f64,
    /// The yaw angle x3 [rad] of the large disturbance. States with x1 alone (at rest, up to
    /// 5 delta) do not reach the hunting attractors born at a fold below V_L (k2 = 1.2e5 N/m,
    /// V = 30-32 m/s); a yaw of 0.005-0.01 rad does (docs/critical.md, "Stability map").
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    large_yaw: f64,
    /// The large disturbance as a full state x1 [m], x2 [m/s], x3 [rad], x4 [rad/s]
    /// (comma separated; replaces --large): e.g. 0,0.15,0,0, a lateral velocity kick, which
    /// reaches the hunting attractors born at a fold below V_L that no state at rest reaches.
    #[arg(long, value_name = "X1,X2,X3,X4", allow_hyphen_values = true)]
    large_x0: Option<String>,
    #[command(flatten)]
    integration: Integration<SweepIntegration>,
    /// Relative tolerance for "the same state" in the attractor classification.
    #[arg(long, default_value_t = 1e-6, value_parser = positive)]
    class_tol: f64,
    /// Relative amplitude difference above which two orbits of one class are different
    /// attractors (bistability).
    #[arg(long, default_value_t = 0.01, value_parser = non_negative)]
    amplitude_tol: f64,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder (map.csv, summary.json, map.png, map.svg, the journal while running).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Folder written by `hunting critical --vary ... --csv DIR`: hopf_curve.csv,
    /// nonlinear.csv and fold_curve.csv (any present) are overlaid and compared.
    #[arg(long, value_name = "DIR")]
    curves: Option<PathBuf>,
    #[command(flatten)]
    axes: crate::options::PlotAxes,
    #[command(flatten)]
    resume: Resume<MapResume>,
}

impl Shardable for Args {
    const NAME: &'static str = "map";

    from_command!(Map);

    fn output(&self) -> PathBuf {
        self.out.clone()
    }

    fn merge(mut self, parts: &[PartHeader], ctx: &mut Ctx) -> Result<StageOutput> {
        self.resume.quiet = true;
        run_source(self, Source::Merge(parts), ctx)
    }
}

/// `--no-fsync` of `hunting map`.
#[derive(Debug, Clone)]
pub struct MapResume;
impl ResumeDefaults for MapResume {
    const NO_FSYNC_HELP: &'static str = "Do not fsync the journal after every cell";
}

/// Creates the output folder.
fn create_out(a: &Args) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the output folder {}", a.out.display()))
}

/// Parses `NAME=LO:HI`.
fn parse_vary(s: &str) -> Result<(String, f64, f64), String> {
    parse_named_range(s, " (e.g. k2=0:1.6e5)")
}

/// One critical curve read from `--curves`, as points `(p, V)`.
#[derive(Debug, Clone, Serialize)]
struct CriticalCurve {
    name: &'static str,
    file: String,
    #[serde(skip)]
    points: Vec<(f64, f64)>,
}

/// The agreement of one disturbance's boundaries with one curve.
#[derive(Debug, Serialize)]
struct CurveAgreement {
    disturbance: &'static str,
    curve: &'static str,
    #[serde(flatten)]
    agreement: Agreement,
}

/// The summary (`summary.json`, `--json`).
#[derive(Debug, Serialize)]
struct Summary<'a> {
    parameter: &'a str,
    speed: ParameterGrid,
    values: ParameterGrid,
    disturbances: &'a [Disturbance<4>; 2],
    transient_s: f64,
    window_maxima: usize,
    cells: usize,
    computed: usize,
    resumed: usize,
    threads: usize,
    wall_s: f64,
    thread_seconds_per_cell: f64,
    classes_small: serde_json::Value,
    classes_large: serde_json::Value,
    bistable: usize,
    failed: usize,
    curves: Vec<CriticalCurve>,
    agreement: Vec<CurveAgreement>,
}

/// Reads columns `x` and `y` of a CSV file with a header line, as points `(x, y)`; a cell
/// that is not a number gives NaN (which breaks a drawn line).
fn read_columns(path: &Path, x: &str, y: &str) -> Result<Vec<(f64, f64)>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.trim() == name)
            .with_context(|| format!("{} has no column {name}", path.display()))
    };
    let (ix, iy) = (col(x)?, col(y)?);
    Ok(lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let v = |k: usize| {
                f.get(k)
                    .and_then(|t| t.trim().parse().ok())
                    .unwrap_or(f64::NAN)
            };
            (v(ix), v(iy))
        })
        .collect())
}

/// The curves present in `dir`: the Hopf curve `V_L`, the sampled `V_NL`, the fold curve.
fn read_curves(dir: &Path) -> Result<Vec<CriticalCurve>> {
    let mut out = Vec::new();
    for (name, file, col) in [
        ("V_L (Hopf curve)", "hopf_curve.csv", "V_L"),
        ("V_NL (samples)", "nonlinear.csv", "V_NL"),
        ("V_NL (fold-of-cycles curve)", "fold_curve.csv", "V_fold"),
    ] {
        let path = dir.join(file);
        if path.exists() {
            let points = read_columns(&path, "parameter", col)?;
            out.push(CriticalCurve {
                name,
                file: path.display().to_string(),
                points,
            });
        }
    }
    if out.is_empty() {
        bail!(
            "--curves {}: none of hopf_curve.csv, nonlinear.csv, fold_curve.csv is there (write them with `hunting critical --vary ... --csv {}`)",
            dir.display(),
            dir.display()
        );
    }
    Ok(out)
}

/// The map's configuration from the arguments and the model's flange clearance.
fn config(a: &Args, delta: f64) -> Result<MapConfig<4>> {
    let speed = ParameterGrid::new(a.speed.0, a.speed.1, a.points).context("--speed/--points")?;
    let values = ParameterGrid::new(a.vary.1, a.vary.2, a.vary_points)
        .with_context(|| format!("--vary {}/--vary-points", a.vary.0))?;
    Ok(MapConfig {
        speed,
        parameter: a.vary.0.clone(),
        values,
        disturbances: [
            Disturbance {
                label: format!("small: x1 = {:e} m at rest", a.small),
                x0: [a.small, 0.0, 0.0, 0.0],
            },
            match large_x0(a)? {
                Some(x0) => Disturbance {
                    label: format!("large: x0 = {x0:?}"),
                    x0,
                },
                None => Disturbance {
                    label: format!(
                        "large: x1 = {} delta = {:e} m, x3 = {} rad, at rest",
                        a.large,
                        a.large * delta,
                        a.large_yaw
                    ),
                    x0: [a.large * delta, 0.0, a.large_yaw, 0.0],
                },
            },
        ],
        returns: ReturnOptions::paper(a.transient, a.window),
        method: a.integration.method,
        opts: a.integration.options(),
        rule: ContactRule::flanges(),
        classify: ClassifyOptions {
            tol: a.class_tol,
            floor: (1e3 * a.integration.atol).max(ClassifyOptions::default().floor),
            ..ClassifyOptions::default()
        },
        amplitude_tol: a.amplitude_tol,
    })
}

/// The large disturbance given as a whole state (`--large-x0`), numbers or named coordinates.
fn large_x0(a: &Args) -> Result<Option<[f64; 4]>> {
    let names = <WheelsetSpec as ModelSpec<4>>::STATE_NAMES;
    a.large_x0
        .as_deref()
        .map(|s| resolve_state::<4>(Some(s), 0.0, "wheelset", &names))
        .transpose()
        .context("in --large-x0")
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    run_source(a, Source::Run, ctx)
}

fn run_source(a: Args, source: Source<'_>, ctx: &mut Ctx) -> Result<StageOutput> {
    if a.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    let model = a.model.wheelset_only("map", None)?;
    let params = *model.params();
    let cfg = config(&a, params.delta)?;
    cfg.validate_for(&model)?;
    let curves = a.curves.as_deref().map(read_curves).transpose()?;
    let identity = format!(
        "hunting {} {} params={}",
        env!("CARGO_PKG_VERSION"),
        cfg.identity(),
        serde_json::to_string(&params)?
    );
    // The map's own journal is `<out>/map.journal`.
    let own = a.out.join("map.journal");
    let plan = (a.resume).plan(Args::NAME, &identity, (cfg.cells(), &a.out), own);
    let shard = plan.shard_of(source);
    if matches!(source, Source::Run) && shard.is_none() {
        create_out(&a)?;
    }
    let lock = plan.lock(source, ctx)?;
    let journal = plan.open(source, |j: &MapJournal, k| {
        let (i, jj) = cfg.indices(k);
        !j.has(i, jj)
    })?;
    let jpath = journal.path().to_path_buf();
    let owns = |k: usize| shard.is_none_or(|s| s.owns(k));
    let total = (0..cfg.cells()).filter(|&k| owns(k)).count();
    resumable::announce(
        &jpath,
        lock.is_some(),
        (journal.loaded(), total),
        "cells",
        a.resume.quiet,
    );
    let bar = crate::progress::counting(a.resume.quiet, total, "cells ({eta} left) {msg}");
    let start = Instant::now();
    let threads = crate::options::threads(a.threads, ctx);
    let (outcome, threads) = on_threads(threads, || {
        stability_map_shard(&model, &cfg, Some(&journal), &owns, |p| {
            bar.set_position(p.done as u64);
            bar.set_message(format!(
                "V = {:.4}, {} = {:.4e}",
                p.speed, cfg.parameter, p.value
            ));
            ControlFlow::Continue(())
        })
    })?;
    let outcome = outcome?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    resumable::check_done(
        (outcome.complete, outcome.computed),
        source,
        ("map", "cells"),
        &jpath,
    )?;
    if let Some(s) = shard {
        mark_done(&jpath, total)?;
        writeln!(
            ctx.out,
            "shard {s}: {total} of {} cells ({} computed, {} resumed) in {wall:.2} s; wrote the part {} (combine the parts with `hunting merge`)",
            cfg.cells(),
            outcome.computed,
            outcome.resumed,
            jpath.display()
        )?;
        return Ok(StageOutput::Files);
    }
    if matches!(source, Source::Merge(_)) {
        create_out(&a)?;
    }
    let curves = curves.unwrap_or_default();
    let summary = summarise(&a, &cfg, &outcome, &curves, threads, wall);
    write_outputs(&a, &cfg, &outcome, &curves, &summary, ctx, params.delta)?;
    resumable::finish(journal, source)?;
    drop(lock);
    report(&a, &summary, ctx)?;
    let failed = summary.failed;
    if failed > 0 {
        let first = outcome
            .cells
            .iter()
            .find(|c| c.ends[0].class == CellClass::Failed)
            .map(|c| c.ends[0].message())
            .unwrap_or_default();
        bail!(
            "{failed} of {total} cells failed (labelled `failed` with the reason in {}; the other cells are valid); the first: {first}",
            a.out.join("map.csv").display()
        );
    }
    Ok(StageOutput::Files)
}

/// Class counts of one disturbance as a JSON object.
fn counts_json(outcome: &MapOutcome, d: usize) -> serde_json::Value {
    let c = outcome.counts(d);
    let mut m = serde_json::Map::new();
    for (k, n) in CellClass::ALL.iter().zip(c) {
        m.insert(k.name().into(), json!(n));
    }
    serde_json::Value::Object(m)
}

fn summarise<'a>(
    a: &'a Args,
    cfg: &'a MapConfig<4>,
    outcome: &MapOutcome,
    curves: &[CriticalCurve],
    threads: usize,
    wall: f64,
) -> Summary<'a> {
    let mut agreement = Vec::new();
    // All curves as one polyline, a NaN point between them (no segment joins two curves).
    let any: Vec<(f64, f64)> = curves
        .iter()
        .flat_map(|c| c.points.iter().copied().chain([(f64::NAN, f64::NAN)]))
        .collect();
    for (d, dname) in [(0, "small"), (1, "large")] {
        if curves.len() > 1 {
            agreement.push(CurveAgreement {
                disturbance: dname,
                curve: "any of the curves",
                agreement: boundary_agreement(&outcome.cells, &cfg.speed, &cfg.values, d, &any),
            });
        }
        for c in curves {
            agreement.push(CurveAgreement {
                disturbance: dname,
                curve: c.name,
                agreement: boundary_agreement(
                    &outcome.cells,
                    &cfg.speed,
                    &cfg.values,
                    d,
                    &c.points,
                ),
            });
        }
    }
    Summary {
        parameter: &cfg.parameter,
        speed: cfg.speed,
        values: cfg.values,
        disturbances: &cfg.disturbances,
        transient_s: a.transient,
        window_maxima: a.window,
        cells: outcome.cells.len(),
        computed: outcome.computed,
        resumed: outcome.resumed,
        threads,
        wall_s: wall,
        thread_seconds_per_cell: if outcome.computed > 0 {
            wall * threads as f64 / outcome.computed as f64
        } else {
            f64::NAN
        },
        classes_small: counts_json(outcome, 0),
        classes_large: counts_json(outcome, 1),
        bistable: outcome.bistable(),
        failed: outcome.counts(0)[CellClass::Failed as usize],
        curves: curves.to_vec(),
        agreement,
    }
}

fn write_outputs(
    a: &Args,
    cfg: &MapConfig<4>,
    outcome: &MapOutcome,
    curves: &[CriticalCurve],
    summary: &Summary<'_>,
    ctx: &mut Ctx,
    delta: f64,
) -> Result<()> {
    let csv = a.out.join("map.csv");
    let p = cfg.parameter.as_str();
    let header = [
        "V",
        p,
        "class_small",
        "amplitude_small",
        "period_small",
        "class_large",
        "amplitude_large",
        "period_large",
        "bistable",
        "message",
    ];
    let rows = outcome.cells.iter().map(|c| {
        let mut row = vec![Cell::Num(c.speed), Cell::Num(c.value)];
        for e in &c.ends {
            row.extend([
                Cell::from(e.class.name()),
                Cell::Num(e.amplitude),
                Cell::Num(e.period),
            ]);
        }
        row.push(Cell::from(if c.bistable { "true" } else { "false" }));
        row.push(Cell::Text(c.ends[0].message()));
        row
    });
    csv_table(&csv, &header, rows)?;
    let mut prov = Provenance::new(ctx.command.clone());
    prov.parameters = serde_json::to_value(a.model.wheelset_only("map", None)?.params())?;
    prov.method = format!(
        "{} with event-located flange kinks; each cell (V, {p}) integrated from each disturbance for {} s, then {} maxima of x1 on x2 = 0 classified (hunting_analysis::attractor); amplitude = max |x1| over the recorded extrema",
        a.integration.method, a.transient, a.window
    );
    prov.tolerances = json!({"rtol": a.integration.rtol, "atol": a.integration.atol,
        "class_tol": a.class_tol, "amplitude_tol": a.amplitude_tol});
    prov.extra = serde_json::to_value(summary)?;
    provenance_sidecar(&csv, &prov)?;
    json_pretty(a.out.join("summary.json"), summary)?;
    let mut drawn = Vec::new();
    for ext in ["png", "svg"] {
        let path = a.out.join(format!("map.{ext}"));
        let plot = figure(cfg, outcome, curves, delta)
            .with_x_range(a.axes.x_range)
            .with_y_range(a.axes.y_range)
            .with_units(a.axes.axis_units());
        let w = heatmap(&path, &plot)?;
        provenance_sidecar(&path, &prov)?;
        drawn.push((path, w));
    }
    report_plot_warnings(ctx, &drawn);
    Ok(())
}

/// The heat map of the large disturbance's classes, bistable cells crossed, curves overlaid.
fn figure(
    cfg: &MapConfig<4>,
    outcome: &MapOutcome,
    curves: &[CriticalCurve],
    delta: f64,
) -> HeatMap {
    let colours = [
        Colour::Rgb(225, 225, 225),
        Colour::Palette(2),
        Colour::Palette(1),
        Colour::Palette(4),
        Colour::Rgb(90, 90, 90),
    ];
    let classes = CellClass::ALL
        .iter()
        .zip(colours)
        .map(|(k, colour)| HeatClass {
            label: k.name().replace('-', " "),
            colour,
        })
        .collect();
    let styles = [
        (Colour::Palette(0), false),
        (Colour::Palette(6), false),
        (Colour::Palette(5), true),
    ];
    let plot_curves = curves
        .iter()
        .zip(styles)
        .map(|(c, (colour, dashed))| Curve {
            label: c.name.into(),
            points: c.points.iter().map(|&(p, v)| (v, p)).collect(),
            colour,
            dashed,
            marker: (c.name == "V_NL (samples)").then_some(Marker::Dot(4)),
            ..Curve::default()
        })
        .collect();
    HeatMap {
        title: format!(
            "Stability map from x1 = {:.2} delta, x3 = {} rad ({} s transient)",
            cfg.disturbances[1].x0[0] / delta,
            cfg.disturbances[1].x0[2],
            cfg.returns.transient
        ),
        x_label: "speed V [m/s]".into(),
        y_label: match hunting_models::PARAMETERS
            .iter()
            .find(|q| q.name == cfg.parameter)
        {
            Some(q) => format!("{} [{}]", q.name, q.unit),
            None => cfg.parameter.clone(),
        },
        x_centres: (cfg.speed.start, cfg.speed.end),
        y_centres: (cfg.values.start, cfg.values.end),
        columns: cfg.speed.points,
        rows: cfg.values.points,
        cells: outcome
            .cells
            .iter()
            .map(|c| Some(c.ends[1].class as usize))
            .collect(),
        classes,
        marked: outcome
            .cells
            .iter()
            .filter(|c| c.bistable)
            .map(|c| (c.speed, c.value))
            .collect(),
        marked_label: "bistable (small and large disturbance differ)".into(),
        curves: plot_curves,
        legend: Legend::UpperLeft,
        ..HeatMap::default()
    }
}

fn report(a: &Args, s: &Summary<'_>, ctx: &mut Ctx) -> Result<()> {
    if ctx.json_mode {
        return ctx.json(s);
    }
    writeln!(
        ctx.out,
        "{} cells ({} computed, {} resumed) in {:.2} s on {} threads ({:.3} thread-seconds per computed cell)",
        s.cells, s.computed, s.resumed, s.wall_s, s.threads, s.thread_seconds_per_cell
    )?;
    writeln!(ctx.out, "{}: {}", s.disturbances[0].label, s.classes_small)?;
    writeln!(ctx.out, "{}: {}", s.disturbances[1].label, s.classes_large)?;
    writeln!(ctx.out, "bistable cells: {}", s.bistable)?;
    for g in &s.agreement {
        writeln!(
            ctx.out,
            "boundaries of the {} disturbance within one cell of {}: {} of {} ({:.1} %)",
            g.disturbance,
            g.curve,
            g.agreement.agreeing,
            g.agreement.boundary_cells,
            100.0 * g.agreement.fraction
        )?;
    }
    for f in ["map.csv", "summary.json", "map.png", "map.svg"] {
        writeln!(ctx.out, "wrote {}", a.out.join(f).display())?;
    }
    Ok(())
}
