//! `hunting follow`: path following of periodic orbits in the speed, as the program PATH of
//! Knudsen, Feldberg & True (1992, section 4): the branch born at the Hopf point of the trivial
//! solution (`--from hopf`) or the branch through an attractor found by simulation
//! (`--from orbit --speed V`), with Floquet multipliers, stability and the located special
//! points (fold, symmetry-breaking pitchfork, period doubling, Neimark-Sacker, grazing of the
//! flange). With `--auto` it switches onto the new branches at every pitchfork and period
//! doubling up to `--depth`, and seeds further branches from the periodic attractors of a
//! coarse sweep (`--seeds`), producing the whole diagram in one run.
//!
//! Writes the branches and special points as JSON (`--out`, with a provenance sidecar), one
//! CSV per branch (`--csv DIR`), a diagram (`--plot`, stable solid, unstable dashed, special
//! points marked, a sweep's points overlaid with `--overlay`) and, with `--validation`, a
//! Markdown table of the located points beside the paper's values (with `--convergence`, the
//! whole computation is repeated at tighter tolerances and the changes reported).

use std::io::Write as _;

use super::{Ctx, StageOutput};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use hunting_analysis::diagram::{
    Diagram, DiagramConfig, Seeding, auto_diagram, diagram, find_periodic_orbit, seed_from_orbit,
};
use hunting_analysis::equilibrium::locate_hopf;
use hunting_analysis::periodic::{Integration, matrix_of};
use hunting_models::{Parametric, Symmetry};
use hunting_ode::MethodKind;
use hunting_paper::special_points::{PaperRow, significant, validation_markdown, validation_rows};
use hunting_report::plot::{BranchLine, BranchPlot, Colour, PlotWarning, branches};
use hunting_report::write::{
    Cell, Provenance, csv_table, format_f64, json_pretty, provenance_sidecar,
};
use serde::Serialize;
use serde_json::json;

use crate::model::{Laws, Loaded, ModelSpec, WheelsetSpec, with_model};
use crate::model_args::ModelArgs;
use crate::options::{
    PlotAxes, Start, StartDefaults, parse_method, positive, relative_tolerance,
    report_plot_warnings,
};
use crate::progress::{Busy, NOTHING_WRITTEN};

/// Where the first branch starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum From {
    /// The Hopf point of the trivial solution.
    Hopf,
    /// An attractor found by simulation at `--speed`.
    Orbit,
}

fn parse_from(s: &str) -> Result<From, String> {
    match s {
        "hopf" => Ok(From::Hopf),
        "orbit" => Ok(From::Orbit),
        _ => Err(format!("unknown start '{s}': choose hopf or orbit")),
    }
}

/// A list of speeds from the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Speeds(pub Vec<f64>);

fn parse_list(s: &str) -> Result<Speeds, String> {
    parse_speeds(s).map(Speeds)
}

fn parse_speeds(s: &str) -> Result<Vec<f64>, String> {
    if s.trim().is_empty() || s.trim() == "none" {
        return Ok(vec![]);
    }
    // A:B:STEP or a comma-separated list.
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() == 3 {
        let v: Vec<f64> = parts
            .iter()
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("'{s}' is not a grid A:B:STEP"))?;
        let (a, b, h) = (v[0], v[1], v[2]);
        if !(a > 0.0 && b >= a && h > 0.0 && (b - a) / h <= 1000.0) {
            return Err(format!(
                "grid '{s}' needs 0 < A <= B, STEP > 0, at most 1000 points"
            ));
        }
        let n = ((b - a) / h + 1e-9).floor() as usize;
        return Ok((0..=n).map(|k| a + k as f64 * h).collect());
    }
    s.split(',')
        .map(|p| {
            let v: f64 = p
                .trim()
                .parse()
                .map_err(|_| format!("'{p}' in '{s}' is not a number"))?;
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(format!("{p} in '{s}' must be a positive speed"))
            }
        })
        .collect()
}

/// Arguments of `hunting follow`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Start: `hopf` (the Hopf point of the trivial solution) or `orbit` (an attractor found
    /// by simulation at --speed).
    #[arg(long, value_parser = parse_from, default_value = "hopf")]
    from: From,
    /// For --from hopf: lower end of the Hopf search and of the branches [m/s] (default: 1 m/s
    /// for the search, 0.5 m/s below the Hopf point for the branches); for --from orbit: the
    /// speed of the attractor.
    #[arg(long, value_parser = positive)]
    speed: Option<f64>,
    /// Upper end of the speed range [m/s].
    #[arg(long, default_value_t = 50.0, value_parser = positive)]
    to: f64,
    /// Lower end of the speed range for --from orbit [m/s].
    #[arg(long, default_value_t = 10.0, value_parser = positive)]
    from_speed: f64,
    /// Largest speed step between branch points [m/s].
    #[arg(long, default_value_t = 0.25, value_parser = positive)]
    max_step: f64,
    /// Newton tolerance on the relative residual of the periodic orbits.
    #[arg(long, default_value_t = 1e-10, value_parser = positive)]
    tol: f64,
    /// Integration method (verner65: the paper's RK 6(5)). Default `dop853` at rtol 1e-12: of
    /// all methods and tolerances the least CPU time that reaches the accuracy of the former
    /// default, Verner 6(5) at 1e-11, on the periodic orbit at V = 12 m/s (error of x(100 s)
    /// 7.2e-13 against 8.7e-13, in 0.46 of its time; figure docs/wp/wp-v12.png,
    /// docs/benchmarks.md "Work-precision").
    #[arg(long, default_value = "dop853", value_parser = parse_method)]
    method: MethodKind,
    /// Relative tolerance of the integration (the variational equations included).
    #[arg(long, default_value_t = 1e-12, value_parser = relative_tolerance)]
    rtol: f64,
    /// Tolerance on the speed of located special points [m/s].
    #[arg(long, default_value_t = 1e-7, value_parser = positive)]
    locate_tol: f64,
    /// Shooting segments (1: simple shooting).
    #[arg(long, default_value_t = 1)]
    segments: usize,
    /// Switch at every pitchfork and period doubling and seed branches from a sweep.
    #[arg(long)]
    auto: bool,
    /// Branch-switching depth (with --auto).
    #[arg(long, default_value_t = 2)]
    depth: usize,
    /// Speeds of the seed attractors (with --auto): A:B:STEP or a list; `none` for none.
    #[arg(long, value_parser = parse_list, default_value = "10.5:49.5:1")]
    seeds: Speeds,
    /// Extra seed speeds added to --seeds (not needed for the paper's diagram: narrow windows
    /// are found by the gap searches).
    #[arg(long, value_parser = parse_list, default_value = "none")]
    extra_seeds: Speeds,
    /// Transient before a seed attractor is recorded [s].
    #[arg(long, default_value_t = 300.0, value_parser = positive)]
    transient: f64,
    /// Spacing of the attractor searches in the gaps of the stable coverage (with --auto: the
    /// speed intervals where no branch connected to the Hopf point is stable) [m/s]; 0: none.
    #[arg(long, default_value_t = 0.02)]
    gap_spacing: f64,
    /// Largest number of searches per gap (wider gaps are searched more coarsely).
    #[arg(long, default_value_t = 32)]
    gap_samples: usize,
    /// Relative tolerance of the attractor searches (what they find is converged by Newton at
    /// --rtol).
    #[arg(long, default_value_t = 1e-8, value_parser = relative_tolerance)]
    search_rtol: f64,
    /// Worker threads (default: all cores); the diagram does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    start: Start<FollowStart>,
    /// Amplitude of the first orbit at the Hopf point [m].
    #[arg(long, default_value_t = 1e-4, value_parser = positive)]
    hopf_amplitude: f64,
    /// Largest number of branches.
    #[arg(long, default_value_t = 40)]
    max_branches: usize,
    /// Output JSON file with the branches and special points.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Folder for one CSV per branch and special.csv.
    #[arg(long, value_name = "DIR")]
    csv: Option<PathBuf>,
    /// Diagram (.png or .svg).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    axes: PlotAxes,
    /// A sweep CSV (columns speed and x1, as written by `hunting sweep`) drawn under the
    /// branches.
    #[arg(long, value_name = "FILE")]
    overlay: Option<PathBuf>,
    /// Write a Markdown validation table (located points beside the paper's values).
    #[arg(long, value_name = "FILE")]
    validation: Option<PathBuf>,
    /// Repeat the computation at tighter tolerances (rtol / 10, tol / 10, locate_tol / 10)
    /// and report the change of every located point (for --validation).
    #[arg(long)]
    convergence: bool,
}

/// The start of the simulations of `hunting follow`.
#[derive(Debug, Clone)]
pub struct FollowStart;
impl StartDefaults for FollowStart {
    const FIRST: f64 = 0.005;
    const HELP: &'static str = "Initial state of the simulations (--from orbit and seeds)";
}

#[derive(Serialize)]
struct Output<'a> {
    provenance: &'a Provenance,
    wall_s: f64,
    #[serde(flatten)]
    diagram: &'a Diagram,
    seeds: &'a [String],
    /// The paper's special points matched with the located ones (the validation table).
    validation: &'a [PaperRow],
}

fn config(a: &Args, scale: f64) -> DiagramConfig {
    let mut c = DiagramConfig {
        integration: Integration {
            method: a.method,
            rtol: a.rtol * scale,
            ..Integration::default()
        },
        segments: a.segments,
        hopf_amplitude: a.hopf_amplitude,
        depth: if a.auto { a.depth } else { 0 },
        max_branches: a.max_branches,
        ..DiagramConfig::default()
    };
    c.continuation.residual_tol = a.tol * scale;
    c.continuation.step_tol = 10.0 * a.tol * scale;
    c.continuation.locate_tol = a.locate_tol * scale;
    c.continuation.dp_max = a.max_step;
    c
}

/// Computes the diagram with the given tolerance scale.
fn compute<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    a: &Args,
    model: &M::Model<L>,
    x_start: [f64; N],
    scale: f64,
) -> Result<(Diagram, Vec<String>)> {
    let s = matrix_of(|x: &[f64; N]| model.symmetry(x));
    let mut c = config(a, scale);
    match a.from {
        From::Hopf => {
            let lo = a.speed.unwrap_or(1.0);
            if lo >= a.to {
                bail!("--speed {lo} must be below --to {}", a.to);
            }
            let h = locate_hopf(model, &[0.0; N], "V", lo, a.to, 1e-10).with_context(|| {
                format!(
                    "looking for the Hopf point in {}..{} m/s",
                    format_f64(lo),
                    format_f64(a.to)
                )
            })?;
            c.continuation.p_min = a.speed.unwrap_or(h.value - 0.5).min(h.value);
            c.continuation.p_max = a.to;
            let seeding = a.auto.then(|| {
                let mut speeds: Vec<f64> = a
                    .seeds
                    .0
                    .iter()
                    .chain(&a.extra_seeds.0)
                    .copied()
                    .filter(|v| *v > h.value && *v < a.to)
                    .collect();
                speeds.sort_by(f64::total_cmp);
                speeds.dedup();
                Seeding {
                    values: speeds,
                    transient: a.transient,
                    search_rtol: a.search_rtol,
                    gap_spacing: a.gap_spacing,
                    gap_samples: a.gap_samples,
                    ..Seeding::new("V", vec![x_start, mirrored_first(x_start)])
                }
            });
            let (d, notes) = auto_diagram::<_, N, D>(
                model,
                &[0.0; N],
                Some(&h),
                Some(s),
                vec![],
                seeding.as_ref(),
                &c,
            )?;
            Ok((d, notes))
        }
        From::Orbit => {
            let v = a
                .speed
                .context("--from orbit needs --speed V (the speed of the attractor)")?;
            if !(a.from_speed < v && v < a.to) {
                bail!(
                    "--speed {v} must lie inside --from-speed {} .. --to {}",
                    a.from_speed,
                    a.to
                );
            }
            c.continuation.p_min = a.from_speed;
            c.continuation.p_max = a.to;
            let mut m = model.clone();
            m.set("V", v)?;
            let f = find_periodic_orbit(&m, &x_start, a.transient, 40, 1e-6, 0, Some(s), &c.integration)?
                .with_context(|| {
                    format!(
                        "no periodic attractor at V = {v} m/s after {} s from x0 = {:?} (chaotic, or a longer --transient is needed)",
                        a.transient, &x_start[..]
                    )
                })?;
            let mut x0 = [0.0; N];
            x0.copy_from_slice(&f.x0);
            let start = seed_from_orbit::<_, N, D>(
                model,
                "V",
                v,
                &x0,
                f.period,
                f.symmetric.then_some(s),
                &c,
            )
            .with_context(|| format!("converging the attractor at V = {v} m/s"))?;
            let note = format!("V = {v}: {f}");
            let d = diagram::<_, N, D>(model, &[0.0; N], None, Some(s), vec![start], &c)?;
            Ok((d, vec![note]))
        }
    }
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    if a.segments == 0 || a.segments > 64 {
        bail!("--segments {} must be 1 to 64", a.segments);
    }
    if !(a.gap_spacing >= 0.0 && a.gap_spacing.is_finite()) {
        bail!("--gap-spacing {} must be >= 0", a.gap_spacing);
    }
    if a.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    crate::options::check_outputs(
        std::iter::once(a.out.as_path()).chain(a.validation.as_deref()),
        a.plot.as_deref(),
    )?;
    let choice = a.model.clone();
    let threads = crate::options::threads(a.threads, ctx);
    hunting_analysis::sweep::on_threads(threads, || with_model!(choice, run_inner(a, ctx)))?.0
}

/// `x` with its first coordinate negated and the others zero: the mirror start of `--auto`.
fn mirrored_first<const N: usize>(x: [f64; N]) -> [f64; N] {
    let mut y = [0.0; N];
    y[0] = -x[0];
    y
}

fn run_inner<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    a: Args,
    ctx: &mut Ctx,
) -> Result<StageOutput> {
    let wheelset = M::NAME == WheelsetSpec::NAME;
    if !wheelset && a.validation.is_some() {
        bail!("--validation compares with the 1992 paper: only for --model wheelset");
    }
    let x_start = a.start.state::<M, N>()?;
    let m = Loaded::<M, L, N>::new(&a.model, None)?;
    let model = &m.model;
    let start = Instant::now();
    let busy = Busy::new("following the periodic orbits", NOTHING_WRITTEN);
    let (d, notes) = compute::<M, L, N, D>(&a, model, x_start, 1.0)?;
    let wall = start.elapsed().as_secs_f64();
    let tight = if a.convergence {
        let t0 = Instant::now();
        let r = compute::<M, L, N, D>(&a, model, x_start, 0.1)?;
        eprintln!(
            "convergence run (tolerances / 10): {:.1} s",
            t0.elapsed().as_secs_f64()
        );
        Some(r.0)
    } else {
        None
    };
    drop(busy);

    let command = ctx.command.clone();
    let c = config(&a, 1.0);
    let mut prov = Provenance::new(command);
    prov.parameters = m.parameters_json()?;
    prov.method = format!(
        "periodic orbits by {} shooting ({} segment(s)) with the variational equations ({}), \
         symmetric orbits via the half-period map S phi(T/2); pseudo-arclength continuation in V; \
         Floquet multipliers in periodic Schur product form",
        if a.segments == 1 {
            "simple"
        } else {
            "multiple"
        },
        a.segments,
        c.integration.method.name()
    );
    prov.tolerances = json!({
        "integration_rtol": c.integration.rtol,
        "newton_residual": c.continuation.residual_tol,
        "newton_step": c.continuation.step_tol,
        "locate_speed": c.continuation.locate_tol,
        "max_speed_step": c.continuation.dp_max,
    });
    prov.extra = json!({ "wall_s": wall, "auto": a.auto, "depth": c.depth });
    let validation = if wheelset {
        validation_rows(&d, tight.as_ref())
    } else {
        Vec::new()
    };
    let measure = M::STATE_NAMES[M::SECTION.measure];
    json_pretty(
        &a.out,
        &Output {
            provenance: &prov,
            wall_s: wall,
            diagram: &d,
            seeds: &notes,
            validation: &validation,
        },
    )?;
    provenance_sidecar(&a.out, &prov)?;
    if let Some(dir) = &a.csv {
        write_csv(dir, &d, &prov, measure)?;
    }
    if let Some(path) = &a.plot {
        let overlay = match &a.overlay {
            Some(p) => read_overlay(p)?,
            None => vec![],
        };
        let w = plot::<M, N>(path, &d, (overlay, M::delta(&m.params)), &a.axes)?;
        report_plot_warnings(ctx, &[(path.clone(), w)]);
    }
    if let Some(path) = &a.validation {
        let md = validation_markdown(&d, tight.as_ref(), wall, &prov);
        hunting_report::write::atomic_write(path, md.as_bytes())?;
    }
    // Summary on stdout.
    m.print_banner(&mut ctx.out)?;
    writeln!(
        ctx.out,
        "{} branches, {} special points in {wall:.1} s",
        d.branches.len(),
        d.special.len(),
    )?;
    for line in error_summary(&d.errors, &a.out) {
        writeln!(ctx.out, "{line}")?;
    }
    for s in significant(&d) {
        writeln!(
            ctx.out,
            "  {:<18} V = {:.6} m/s (+- {:.1e})  period {:.4} s  max {measure} {:.5} mm  branch {}",
            s.kind.name(),
            s.value,
            s.bracket,
            s.period,
            1e3 * s.max,
            s.branch
        )?;
    }
    Ok(StageOutput::Follow(validation))
}

/// What the diagram's `errors` (kept in the JSON file `out`) mean, in lines for the console:
/// how many are starts skipped because a computed branch already covers them (harmless),
/// branch switchings that fell back onto the parent branch and Newton corrections that did
/// not converge (the branch that would have started there is not in the diagram), and other
/// failures; empty when there are none.
fn error_summary(errors: &[String], out: &Path) -> Vec<String> {
    if errors.is_empty() {
        return vec!["no branch start failed: the diagram holds every branch it found".into()];
    }
    let (mut skipped, mut fell_back, mut newton, mut other) = (0, 0, 0, Vec::new());
    for e in errors {
        if e.contains("not followed") {
            skipped += 1;
        } else if e.contains("fell back onto the parent branch") {
            fell_back += 1;
        } else if e.contains("did not converge") {
            newton += 1;
        } else {
            other.push(e.as_str());
        }
    }
    let mut lines = vec![format!(
        "{} notes in \"errors\" of {}:",
        errors.len(),
        out.display()
    )];
    if skipped > 0 {
        lines.push(format!(
            "  {skipped} starts not followed because a computed branch already passes there (harmless: nothing is missing)"
        ));
    }
    if fell_back > 0 {
        lines.push(format!(
            "  {fell_back} branch switchings at a symmetry-breaking or period-doubling point that converged back onto the parent branch: the daughter branch born there is not in the diagram"
        ));
    }
    if newton > 0 {
        lines.push(format!(
            "  {newton} end points (a symmetric orbit ending a branch) where Newton's method did not converge: the branch that would continue from there is not in the diagram"
        ));
    }
    if !other.is_empty() {
        lines.push(format!(
            "  {} other failures (a branch that could not be followed)",
            other.len()
        ));
    }
    if fell_back + newton + other.len() > 0 {
        lines.push(
            "  so the diagram may lack the branches named there; the branches and special points it holds are not affected (the located points are compared with the paper in --validation)".into(),
        );
    }
    lines
}

fn write_csv(dir: &Path, d: &Diagram, prov: &Provenance, measure: &str) -> Result<()> {
    let (max_name, min_name) = (format!("max_{measure}"), format!("min_{measure}"));
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for b in &d.branches {
        let path = dir.join(format!("branch_{:02}.csv", b.id));
        let n = b.points.first().map_or(0, |p| p.multipliers.len());
        let mut header: Vec<String> = [
            "speed",
            "period",
            &max_name,
            &min_name,
            "stable",
            "unstable_dimension",
            "trivial_error",
            "residual",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for k in 0..n {
            header.push(format!("mu{}_re", k + 1));
            header.push(format!("mu{}_im", k + 1));
        }
        let rows = b.points.iter().map(|p| {
            let mut r = vec![
                Cell::Num(p.value),
                Cell::Num(p.period),
                Cell::Num(p.max),
                Cell::Num(p.min),
                Cell::from(if p.stable { "true" } else { "false" }),
                Cell::from(p.unstable_dimension),
                Cell::Num(p.trivial_error),
                Cell::Num(p.residual),
            ];
            for k in 0..n {
                let m = p.multipliers.get(k);
                r.push(Cell::Num(m.map_or(f64::NAN, |m| m.re)));
                r.push(Cell::Num(m.map_or(f64::NAN, |m| m.im)));
            }
            r
        });
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        csv_table(&path, &h, rows)?;
        provenance_sidecar(&path, prov)?;
    }
    let path = dir.join("special.csv");
    // The kind by name (hopf, fold, ..., grazing), NaN where no multiplier crossed.
    let rows = d.special.iter().map(|s| {
        vec![
            Cell::from(s.kind.name()),
            Cell::Num(s.value),
            Cell::Num(s.bracket),
            Cell::Num(s.period),
            Cell::Num(s.max),
            Cell::Num(s.min),
            Cell::from(s.branch),
            Cell::Num(s.multiplier.map_or(f64::NAN, |m| m.re)),
            Cell::Num(s.multiplier.map_or(f64::NAN, |m| m.im)),
        ]
    });
    csv_table(
        &path,
        &[
            "kind", "speed", "bracket", "period", &max_name, &min_name, "branch", "mu_re", "mu_im",
        ],
        rows,
    )?;
    provenance_sidecar(&path, prov)?;
    Ok(())
}

fn read_overlay(path: &Path) -> Result<Vec<(f64, f64)>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the overlay {}", path.display()))?;
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines
        .next()
        .with_context(|| format!("{} is empty", path.display()))?
        .split(',')
        .map(str::trim)
        .collect();
    let col = |names: &[&str]| header.iter().position(|h| names.contains(h));
    let (Some(cv), Some(cx)) = (col(&["speed", "V"]), col(&["x1", "max_x1"])) else {
        bail!(
            "{}: the overlay needs columns 'speed' and 'x1' (found {:?})",
            path.display(),
            header
        );
    };
    let mut out = Vec::new();
    for (n, l) in lines.enumerate() {
        let f: Vec<&str> = l.split(',').collect();
        let get = |i: usize| f.get(i).and_then(|s| s.trim().parse::<f64>().ok());
        match (get(cv), get(cx)) {
            (Some(v), Some(x)) => out.push((v, x)),
            _ => bail!(
                "{}: row {} is not numeric in speed/x1",
                path.display(),
                n + 2
            ),
        }
    }
    Ok(out)
}

/// The legend's name of the family of branch `b`: symmetric orbits, the orbits born at a
/// period doubling, the other asymmetric ones.
fn family(b: &hunting_analysis::diagram::BranchRecord) -> &'static str {
    if b.symmetric {
        "symmetric orbits"
    } else if b.origin.starts_with("period-doubling") {
        "period-doubled orbits"
    } else {
        "asymmetric orbits"
    }
}

fn plot<M: ModelSpec<N>, const N: usize>(
    path: &Path,
    d: &Diagram,
    (overlay, delta): (Vec<(f64, f64)>, f64),
    axes: &PlotAxes,
) -> Result<Vec<PlotWarning>> {
    let (mx, _) = M::plot_names();
    let plain = M::STATE_NAMES[M::SECTION.measure];
    let mut lines = Vec::new();
    let mut families = Vec::new();
    for b in &d.branches {
        let family = family(b);
        families.push(family.to_string());
        let colour = Colour::Palette(if b.symmetric { 0 } else { 1 + b.id % 6 });
        lines.push(BranchLine {
            label: if b.id == 0 || b.origin.starts_with("seed at") && !b.origin.ends_with(')') {
                format!(
                    "{} ({})",
                    if b.symmetric {
                        "symmetric"
                    } else {
                        "asymmetric"
                    },
                    b.origin
                )
            } else {
                String::new()
            },
            points: b.points.iter().map(|p| (p.value, p.max)).collect(),
            stable: b.points.iter().map(|p| p.stable).collect(),
            colour,
        });
        if !b.symmetric {
            // The mirror image under S: its maximum is minus this branch's minimum.
            families.push(family.to_string());
            lines.push(BranchLine {
                label: String::new(),
                points: b.points.iter().map(|p| (p.value, -p.min)).collect(),
                stable: b.points.iter().map(|p| p.stable).collect(),
                colour,
            });
        }
    }
    let special = significant(d)
        .into_iter()
        .map(|s| (s.value, s.max, s.kind.label().to_string()))
        .collect();
    let p = BranchPlot {
        title: format!("Periodic orbits of {} (max {plain} per period)", M::TITLE),
        x_label: "speed V [m/s]".into(),
        y_label: format!("amplitude max {mx} [m]"),
        branches: lines,
        families,
        special,
        overlay_label: if overlay.is_empty() {
            String::new()
        } else {
            "sweep".into()
        },
        overlay,
        hlines: vec![(delta, "flange δ".into())],
        x_range: axes.x_range,
        y_range: axes.y_range,
        ..BranchPlot::default()
    }
    .with_units(axes.axis_units());
    Ok(branches(path, &p)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_errors_are_explained_by_kind() {
        let errors = [
            "seed at 10.3215 (period 1.6059 s) not followed: it lies on branch 1",
            "not followed: the symmetry-breaking point 17.232859 was already reached by a computed branch",
            "switching at the period-doubling point 13.814362 of branch 4: Newton iteration did not converge: branch switching at the period-doubling point V = 13.81436223 with perturbation 5.6e-4 fell back onto the parent branch",
            "the symmetric orbit at 14.927110 ending branch 20 did not converge: no convergence",
        ]
        .map(String::from);
        let lines = error_summary(&errors, Path::new("f.json"));
        let text = lines.join("\n");
        assert!(
            lines[0].starts_with("4 notes in \"errors\" of f.json"),
            "{text}"
        );
        assert!(
            text.contains("2 starts not followed") && text.contains("harmless"),
            "{text}"
        );
        assert!(text.contains("1 branch switchings"), "{text}");
        assert!(text.contains("1 end points"), "{text}");
        assert!(text.contains("may lack"), "{text}");
        // Only harmless notes: nothing is said to be missing.
        let lines = error_summary(&errors[..2], Path::new("f.json"));
        assert!(!lines.join("\n").contains("may lack"));
    }
}
