//! `hunting reproduce`: the whole paper in one command.
//!
//! The pipeline is the stage list of `hunting_paper::reproduce` (each stage a `hunting`
//! command line, so that every figure comes with the command that makes it alone), run in
//! this process inside the report folder: each stage's arguments are parsed as the program
//! parses its own and the command runs with its summary discarded; a stage that fails is
//! reported with its reason and the others still run. The typed results are then assembled
//! by `hunting_paper::reproduce::document` into `index.html` and `report.md` with the
//! validation table. `--quick` runs the same pipeline at lower resolution.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use hunting_paper::reproduce::{FULL, QUICK, Stage, StageRun, document, stages};

use super::Ctx;
use crate::options::{PlotOverlap, PlotUnits, parse_figure_range};

/// Arguments of `hunting reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Report folder (created if missing).
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// Low resolution, for a smoke test (well under two minutes on two cores).
    #[arg(long)]
    quick: bool,
    /// TOML parameter file for every stage that builds a model (see `hunting params`); the
    /// report then says that its comparisons with the paper are for another parameter set.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Override one parameter in every stage that builds a model, e.g. `--set k2=1e5`
    /// (repeatable; applied after --params).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Horizontal range of one figure, FIG=LO:HI as `--x-range` of the figure's command
    /// (e.g. fig09=15:30; repeatable; FIG is a stage id: fig03 ... fig14, orbits' stage
    /// symbolic, follow, lyapunov). A range for all figures at once would leave most empty.
    #[arg(long, value_name = "FIG=LO:HI", value_parser = parse_figure_range, allow_hyphen_values = true)]
    x_range: Vec<(String, String)>,
    /// Vertical range of one figure, FIG=LO:HI as `--y-range` of the figure's command (e.g.
    /// fig07=8.6mm:9.6mm; repeatable).
    #[arg(long, value_name = "FIG=LO:HI", value_parser = parse_figure_range, allow_hyphen_values = true)]
    y_range: Vec<(String, String)>,
    /// Units of the axes in metres (radians) of every figure: auto (mm below 0.1 m), mm, m.
    #[arg(long, value_enum, default_value_t = PlotUnits::Auto)]
    units: PlotUnits,
    /// How the up and down sweeps of the amplitude diagrams are drawn (`--overlap` of
    /// `hunting sweep`): coverage (each pixel coloured by which sweeps reach it), split,
    /// dodge, overdraw.
    #[arg(long, value_enum, default_value_t = PlotOverlap::Coverage)]
    overlap: PlotOverlap,
}

impl Args {
    /// The model options every stage gets: `--params` (absolute: the stages run in the
    /// report folder) and the `--set`s.
    fn model_options(&self) -> Result<Vec<String>> {
        let mut v = Vec::new();
        if let Some(p) = &self.params {
            let abs = std::fs::canonicalize(p)
                .with_context(|| format!("cannot read parameter file {}", p.display()))?;
            v.extend(["--params".to_string(), abs.display().to_string()]);
        }
        for s in &self.set {
            v.extend(["--set".to_string(), s.clone()]);
        }
        Ok(v)
    }
}

/// Appends `extra` to the arguments of each stage (of the stage `only`, when given) whose
/// command takes them (the symbolic dynamics of a given matrix builds no model and takes no
/// `--set`; `hopf` draws no plot and takes no `--units`); returns how many stages took them.
fn append_where_taken(stages: &mut [Stage], extra: &[String], only: Option<&str>) -> usize {
    let mut taken = 0;
    for s in stages
        .iter_mut()
        .filter(|s| only.is_none_or(|id| s.id == id))
    {
        let args: Vec<String> = s.args.iter().chain(extra).cloned().collect();
        if crate::parse(args.iter().cloned()).is_ok() {
            s.args = args;
            taken += 1;
        }
    }
    taken
}

/// The plot options of the stages: `--units` on every figure that has axes in metres
/// (radians), `--overlap` on every amplitude diagram, each `--x-range`/`--y-range` on its
/// figure's stage. Errors: a figure id that is no stage, or a stage whose command draws no
/// plot with that option.
fn with_plot_options(mut stages: Vec<Stage>, a: &Args) -> Result<Vec<Stage>> {
    if a.units != PlotUnits::Auto {
        let units = match a.units {
            PlotUnits::Mm => "mm",
            _ => "m",
        };
        append_where_taken(&mut stages, &["--units".into(), units.into()], None);
    }
    if a.overlap != PlotOverlap::Coverage {
        let value = clap::ValueEnum::to_possible_value(&a.overlap)
            .map(|v| v.get_name().to_string())
            .unwrap_or_default();
        append_where_taken(&mut stages, &["--overlap".into(), value], None);
    }
    for (option, ranges) in [("--x-range", &a.x_range), ("--y-range", &a.y_range)] {
        for (fig, range) in ranges {
            if !stages.iter().any(|s| s.id == fig) {
                let ids: Vec<&str> = stages
                    .iter()
                    .filter(|s| !s.images.is_empty())
                    .map(|s| s.id)
                    .collect();
                bail!(
                    "{option} {fig}={range}: no figure {fig}; the figures are {}",
                    ids.join(", ")
                );
            }
            let extra = [option.to_string(), range.clone()];
            if append_where_taken(&mut stages, &extra, Some(fig)) == 0 {
                bail!("{option} {fig}={range}: the command of {fig} takes no {option}");
            }
        }
    }
    Ok(stages)
}

/// Says at the top of the report, and in the validation section's title, that the
/// comparisons with the paper are for another parameter set than the paper's table 1.
fn mark_other_parameters(doc: &mut hunting_report::document::Document, extra: &[String]) {
    use hunting_report::document::{Block, Section};
    let given = extra.join(" ");
    for sec in &mut doc.sections {
        for b in &mut sec.blocks {
            if let Block::Paragraph(p) = b {
                *p = p.replace(
                    "from the built-in parameters (table 1 of the paper)",
                    &format!("from table 1 of the paper changed by `{given}`"),
                );
            }
        }
        if sec.title.starts_with("Validation against the paper") {
            sec.title = format!("{} (for a different parameter set)", sec.title);
        }
    }
    doc.sections.insert(
        0,
        Section::new(
            "Another parameter set",
            vec![Block::Paragraph(format!(
                "Every stage ran with `{given}`, not with the paper's table 1. The paper's numbers below (the validation table, table 2, the captions) are for table 1: a difference from them says how this parameter set differs from the paper's, not that a computation is wrong, and an `agrees` verdict is a coincidence of the two sets, not a validation."
            ))],
        ),
    );
}

/// The Ctrl-C message of `hunting reproduce`.
const INTERRUPTED: &str = "\ninterrupted: the report folder holds the stages finished so far (each file complete); the report documents (index.html, report.md) are written last and may be missing or stale. Run the same command again: an interrupted sweep resumes from its journal, every other stage starts over.\n";

/// Runs one stage in process: its arguments parsed as a command line, its summary discarded,
/// its error as the program would print it.
fn run_stage(s: &Stage) -> StageRun {
    let start = Instant::now();
    let command = format!("hunting {}", s.args.join(" "));
    let result = match crate::parse(s.args.iter().cloned()) {
        Ok(crate::Command::Reproduce(_)) => Err("error: a stage cannot be a reproduction".into()),
        Ok(c) => crate::dispatch(c, &mut Ctx::silent(command)).map_err(|e| format!("error: {e:#}")),
        Err(e) => Err(e.to_string().trim().to_string()),
    };
    StageRun {
        seconds: start.elapsed().as_secs_f64(),
        result,
    }
}

/// Runs the stages with the report folder as the working directory (the stages' file names
/// are relative to it, as in the commands the report shows), which is restored afterwards.
fn run_stages(dir: &Path, stages: &[Stage]) -> Result<Vec<StageRun>> {
    let back = std::env::current_dir().context("cannot read the working directory")?;
    std::env::set_current_dir(dir)
        .with_context(|| format!("cannot enter the report folder {}", dir.display()))?;
    let mut runs = Vec::new();
    for (i, s) in stages.iter().enumerate() {
        eprint!("[{}/{}] {} ... ", i + 1, stages.len(), s.id);
        let o = run_stage(s);
        match &o.result {
            Ok(_) => eprintln!("done in {:.1} s", o.seconds),
            Err(e) => eprintln!("FAILED after {:.1} s: {e}", o.seconds),
        }
        runs.push(o);
    }
    std::env::set_current_dir(&back)
        .with_context(|| format!("cannot return to {}", back.display()))?;
    Ok(runs)
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<()> {
    let extra = a.model_options()?;
    let res = if a.quick { &QUICK } else { &FULL };
    let mut stages = stages(res);
    if !extra.is_empty() {
        append_where_taken(&mut stages, &extra, None);
    }
    let stages = with_plot_options(stages, &a)?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the report folder {}", a.out.display()))?;
    let total = Instant::now();
    crate::progress::quiet();
    let _busy = crate::progress::Busy::new("", INTERRUPTED);
    let runs = run_stages(&a.out, &stages)?;
    let mut doc = document(&stages, &runs, a.quick, res, env!("CARGO_PKG_VERSION"));
    if !extra.is_empty() {
        mark_other_parameters(&mut doc, &extra);
    }
    doc.write(&a.out)?;
    let result: Vec<serde_json::Value> = stages
        .iter()
        .zip(&runs)
        .map(|(s, o)| {
            serde_json::json!({
                "id": s.id,
                "ok": o.ok(),
                "seconds": o.seconds,
                "error": o.result.as_ref().err(),
                "command": format!("hunting {}", s.args.join(" ")),
            })
        })
        .collect();
    ctx.json(&serde_json::json!({
        "report": a.out.join("index.html"),
        "parameters_changed": extra,
        "stages": result,
    }))?;
    eprintln!("stage times:");
    for (s, o) in stages.iter().zip(&runs) {
        let status = if o.ok() { "ok" } else { "failed" };
        eprintln!("  {:8} {:7.1} s  {status}", s.id, o.seconds);
    }
    eprintln!(
        "total {:.1} s; report in {}",
        total.elapsed().as_secs_f64(),
        a.out.join("index.html").display()
    );
    let failed: Vec<&str> = stages
        .iter()
        .zip(&runs)
        .filter(|(_, o)| !o.ok())
        .map(|(s, _)| s.id)
        .collect();
    if !failed.is_empty() {
        bail!(
            "{} stage(s) failed: {} (the report holds what the others made)",
            failed.len(),
            failed.join(", ")
        );
    }
    Ok(())
}
