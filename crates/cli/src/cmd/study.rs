//! `hunting study SPEC.toml --out DIR`: a parameter study of the critical speeds (see
//! `hunting_analysis::study` and the README's "Parameter studies").
//!
//! The work is two functions: the rows of any subset of the design's indices
//! ([`compute`]: a function of the spec and the indices), and every output from the complete
//! set of rows alone ([`output::finish`]). Rows go to a part file `<DIR>.part-K-of-N`
//! (`crate::shard`) as they are computed (one line each, flushed), so a killed run resumes
//! from it; `--shard K/N` computes the indices `i` with `i % N == K - 1` into its own part, and
//! `hunting merge` checks the N parts (all present, from this spec, each complete) and writes
//! the outputs through [`Shardable::merge`], byte for byte those of a single run. A single run
//! is shard 1/1 followed by its merge (its part is removed once the outputs are written).

mod output;
mod part;

use std::io::Write as _;
use std::path::PathBuf;
use std::sync::Mutex;

use anyhow::{Context, Result, bail};
use clap::ValueEnum;
use hunting_analysis::periodic::matrix_of;
use hunting_analysis::study::design::Plan;
use hunting_analysis::study::rows::Row;
use hunting_analysis::study::spec::{Refusal, StudySpec};
use hunting_analysis::study::{compute_rows, critical_config, evaluate};
use hunting_models::{Parametric, Symmetry};

use super::{Ctx, StageOutput};
use crate::model::{CreepKind, FlangeKind, Laws, Loaded, ModelKind, ModelSpec, with_model};
use crate::model_args::ModelArgs;
use crate::shard::{PartFile, PartHeader, ShardArg, ShardSpec, Shardable, from_command, mark_done};

/// Arguments of `hunting study`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// The study spec (TOML): parameters and distributions, design, quantities.
    spec: PathBuf,
    /// Output folder: samples.csv, summary.json, summary.md, sobol.csv, figures.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    #[command(flatten)]
    shard: ShardArg,
    /// Discard an existing part instead of resuming from it.
    #[arg(long)]
    restart: bool,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// The spec and the model options it names.
struct Job {
    args: Args,
    spec: StudySpec,
    model: ModelArgs,
    /// The parts to merge (`hunting merge`), instead of computing.
    parts: Option<Vec<PartHeader>>,
}

impl Shardable for Args {
    const NAME: &'static str = "study";

    from_command!(Study);

    fn output(&self) -> PathBuf {
        self.out.clone()
    }

    fn merge(self, parts: &[PartHeader], ctx: &mut Ctx) -> Result<StageOutput> {
        run_job(self, Some(parts.to_vec()), ctx)
    }
}

/// The model options of a spec's `[model]` table.
fn model_args(spec: &StudySpec) -> Result<ModelArgs> {
    let m = &spec.model;
    let model = match &m.name {
        Some(n) => ModelKind::from_str(n, false).map_err(|_| {
            anyhow::anyhow!("study spec, model.name: unknown model '{n}' (wheelset or bogie)")
        })?,
        None => ModelKind::Wheelset,
    };
    let creep = match &m.creep {
        Some(c) => CreepKind::from_str(c, false).map_err(|_| {
            anyhow::anyhow!(
                "study spec, model.creep: unknown creep law '{c}' (vermeulen-johnson or linear)"
            )
        })?,
        None => CreepKind::VermeulenJohnson,
    };
    Ok(ModelArgs {
        model,
        set_name: m.set_name.clone(),
        creep,
        flange: FlangeKind::DeadBand,
        params: None,
        set: m.set.iter().map(|(k, v)| format!("{k}={v:e}")).collect(),
    })
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    run_job(a, None, ctx)
}

/// Computes (or, with `parts`, merges) the study of `a`.
fn run_job(a: Args, parts: Option<Vec<PartHeader>>, ctx: &mut Ctx) -> Result<StageOutput> {
    if a.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    let text = std::fs::read_to_string(&a.spec)
        .with_context(|| format!("cannot read study spec {}", a.spec.display()))?;
    let spec = StudySpec::from_toml(&text).with_context(|| format!("in {}", a.spec.display()))?;
    let job = Job {
        model: model_args(&spec)?,
        spec,
        args: a,
        parts,
    };
    let threads = job.args.threads.unwrap_or(0);
    let choice = job.model.clone();
    let summary =
        hunting_analysis::sweep::on_threads(threads, || with_model!(choice, run_with(job)))?.0?;
    writeln!(ctx.out, "{summary}")?;
    Ok(StageOutput::Files)
}

/// The admissible range of parameter `name` of `model`, read off what the model accepts:
/// `[0, inf)` for a non-negative one, `[MIN_POSITIVE, inf)` for a positive one; the speed
/// (what `critical` searches) and sign switches cannot vary.
fn admissible<S: Parametric + Clone>(
    model: &S,
    name: &str,
    speed: &str,
) -> Result<(f64, f64), Refusal> {
    model.get(name)?;
    if name == speed {
        return Err(Refusal::IsTheSpeed(name.into()));
    }
    let accepts = |v: f64| model.clone().set(name, v).is_ok();
    if accepts(0.0) {
        Ok((0.0, f64::INFINITY))
    } else if accepts(f64::MIN_POSITIVE) {
        Ok((f64::MIN_POSITIVE, f64::INFINITY))
    } else {
        Err(Refusal::NoContinuousRange(name.into()))
    }
}

fn run_with<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(job: Job) -> Result<String> {
    let m =
        Loaded::<M, L, N>::new(&job.model, None).context("in the study spec's [model] table")?;
    let mut spec = job.spec;
    let config = critical_config(&spec);
    spec.check_parameters(|name| admissible(&m.model, name, &config.speed))?;
    let a = &job.args;
    let title = format!(
        "{} ({} samples, {:?} design)",
        M::TITLE,
        spec.evaluations(),
        spec.design.kind
    );
    if let Some(parts) = &job.parts {
        let rows = part::merged_rows(parts, &spec)?;
        return output::finish(&spec, rows, &a.out, &title);
    }
    let given = a.shard.shard;
    let shard = given.unwrap_or(ShardSpec { index: 1, count: 1 });
    let (rows, path) = compute::<M, L, N, D>(&m, &spec, shard, a)?;
    if given.is_some() {
        return Ok(format!(
            "shard {shard}: {} rows in the part {} (combine the parts with `hunting merge`)",
            rows.len(),
            path.display()
        ));
    }
    let summary = output::finish(&spec, rows, &a.out, &title)?;
    std::fs::remove_file(&path).with_context(|| format!("cannot remove {}", path.display()))?;
    Ok(summary)
}

/// The rows of `shard`: those already in its part, and the others computed (in parallel) and
/// appended to the part as they finish; and the part's path.
fn compute<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    m: &Loaded<M, L, N>,
    spec: &StudySpec,
    shard: ShardSpec,
    a: &Args,
) -> Result<(Vec<Row>, PathBuf)> {
    let plan = Plan::new(spec)?;
    let file = PartFile::open(&part::header(spec, shard, &a.out), a.restart, true)?;
    let mut rows = part::rows_of(&file, spec)?;
    let done: std::collections::HashSet<usize> = rows.iter().map(|r| r.index).collect();
    let mine: Vec<usize> = (0..plan.len()).filter(|&i| shard.owns(i)).collect();
    let todo: Vec<usize> = mine.iter().copied().filter(|i| !done.contains(i)).collect();
    let bar = crate::progress::counting(a.quiet, mine.len(), "samples ({eta} left)");
    bar.set_position((mine.len() - todo.len()) as u64);
    let config = critical_config(spec);
    let model = &m.model;
    let symmetry = matrix_of(|x: &[f64; N]| model.symmetry(x));
    let failure = Mutex::new(None::<anyhow::Error>);
    let new = compute_rows(
        &plan,
        spec.quantities.len(),
        &todo,
        |x| evaluate::<_, N, D>(model, Some(symmetry), spec, &config, x),
        |row| {
            if let Err(e) = part::append(&file, row) {
                failure
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(e);
            }
            bar.inc(1);
        },
    );
    bar.finish_and_clear();
    if let Some(e) = failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    mark_done(file.path(), mine.len())?;
    rows.extend(new);
    Ok((rows, file.path().to_path_buf()))
}
