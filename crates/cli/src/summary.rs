//! The one JSON summary every command prints with `--json`, and the program's exit codes.
//!
//! `hunting COMMAND --json` prints one [`Summary`] object on stdout (nothing else goes to
//! stdout; progress and warnings stay on stderr): the schema name [`SCHEMA`], the command,
//! its inputs (every argument as given or defaulted, and the model with its resolved
//! parameter set), the files the run wrote, its timing, the warnings it said, and a
//! command-specific `result`. docs/outputs.md describes every field.
//!
//! The files written are found, not declared: every existing file named by an argument, in
//! the folder of a file argument, or inside a folder argument (three levels deep) that was
//! modified after the command started, with the provenance sidecars beside them. A second
//! process writing into the same folders at the same time may therefore add its files.
//!
//! Exit codes ([`ExitCode`]): 0 success, 1 error (invalid input or a failed computation),
//! 2 a command line clap rejects, 3 refused because another process holds the outputs' lock,
//! 130 interrupted by Ctrl-C (SIGINT).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Instant, SystemTime};

use clap::ArgMatches;
use clap::FromArgMatches;
use serde::{Deserialize, Serialize};

use crate::cmd::{Ctx, StageOutput};
use crate::model::ModelSpec;
use crate::model_args::ModelArgs;

/// The name and version of the summary's schema.
pub const SCHEMA: &str = "hunting-summary/1";

/// The git commit the program was built from (`unknown` outside a git checkout).
pub const COMMIT: &str = match option_env!("HUNTING_GIT_COMMIT") {
    Some(c) => c,
    None => "unknown",
};

/// The exit status of a refused run: another process holds the outputs' lock.
pub const EXIT_LOCKED: u8 = 3;

/// What `--json` prints: one object per run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// [`SCHEMA`].
    pub schema: String,
    /// The subcommand (`sweep`, `follow`, ...).
    pub command: String,
    /// The command line as typed (`hunting` and the arguments).
    pub command_line: String,
    /// The program version.
    pub version: String,
    /// The git commit of the build ([`COMMIT`]).
    pub commit: String,
    /// What the run read.
    pub inputs: Inputs,
    /// The files the run wrote, sorted by path.
    pub outputs: Vec<OutputFile>,
    /// How long it took.
    pub timings: Timings,
    /// The warnings the run printed on stderr (without the `warning: ` prefix).
    pub warnings: Vec<String>,
    /// The command's own result (an object; its fields are documented per command in
    /// docs/outputs.md).
    pub result: serde_json::Value,
}

/// The inputs of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inputs {
    /// Every argument of the subcommand, given or defaulted, by its long name without the
    /// dashes (`speed`, `out`, ...): its values as text.
    pub arguments: BTreeMap<String, Vec<String>>,
    /// The model and parameter set, for the commands that build a model.
    pub model: Option<ModelInput>,
}

/// The model of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelInput {
    /// `--model`: `wheelset` or `bogie`.
    pub name: String,
    /// `--creep`.
    pub creep: String,
    /// `--flange`.
    pub flange: String,
    /// `--set-name`, if given.
    pub set_name: Option<String>,
    /// `--params FILE`, if given.
    pub params_file: Option<PathBuf>,
    /// The `--set NAME=VALUE` overrides, in order.
    pub set: Vec<String>,
    /// The resolved parameter set (defaults, the named set, the file, the overrides; the
    /// speed as the parameter set has it, before a command's own `--speed`), SI units.
    pub parameters: serde_json::Value,
}

/// One file written by a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputFile {
    /// The path, as the arguments name it (relative paths relative to the working folder).
    pub path: PathBuf,
    /// The extension in lower case (`csv`, `json`, `png`, `svg`, `md`, `html`, ...).
    pub format: String,
    /// Size in bytes.
    pub bytes: u64,
}

/// The timing of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timings {
    /// When the run started, UTC (RFC 3339, seconds).
    pub started: String,
    /// Wall-clock time of the whole command [s].
    pub wall_s: f64,
}

/// Runs `command`, prints its summary with `--json`, and turns its error into one message on
/// stderr and an exit code.
pub fn run(command: crate::Command, json_flag: bool, matches: &ArgMatches) -> ExitCode {
    let (name, sub) = matches.subcommand().unwrap_or(("", matches));
    let json = json_flag || sub.try_get_one::<bool>("json").ok().flatten() == Some(&true);
    let started = SystemTime::now();
    let since = file_clock().unwrap_or(started);
    let clock = Instant::now();
    let mut ctx = Ctx::stdout();
    if json {
        ctx.json_mode = true;
        ctx.out = Box::new(std::io::sink());
    }
    let outcome = crate::dispatch(command, &mut ctx);
    let wall_s = clock.elapsed().as_secs_f64();
    match outcome {
        Ok(stage) if json => {
            let summary = Summary {
                schema: SCHEMA.into(),
                command: name.into(),
                command_line: ctx.command.clone(),
                version: env!("CARGO_PKG_VERSION").into(),
                commit: COMMIT.into(),
                inputs: inputs(sub),
                outputs: written_since(sub, since),
                timings: Timings {
                    started: hunting_report::stamp::utc(started),
                    wall_s,
                },
                warnings: all_warnings(std::mem::take(&mut ctx.warnings)),
                result: match std::mem::take(&mut ctx.result) {
                    serde_json::Value::Null => stage_result(&stage),
                    v => v,
                },
            };
            match serde_json::to_string_pretty(&summary) {
                Ok(text) => {
                    println!("{text}");
                    ExitCode::SUCCESS
                }
                Err(e) => fail(&e.into()),
            }
        }
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

/// The warnings of the JSON summary: the plausibility warnings of the models and states
/// ([`crate::model::printed_implausible`]), then those the command said ([`Ctx::warn`]),
/// each once.
fn all_warnings(said: Vec<String>) -> Vec<String> {
    let mut all = crate::model::printed_implausible();
    for w in said {
        if !all.contains(&w) {
            all.push(w);
        }
    }
    all
}

/// Prints `e` once and returns its exit code.
fn fail(e: &anyhow::Error) -> ExitCode {
    eprintln!("error: {e:#}");
    if e.downcast_ref::<crate::lock::Locked>().is_some() {
        ExitCode::from(EXIT_LOCKED)
    } else {
        ExitCode::FAILURE
    }
}

/// The result of a command that set none itself, from what it returned.
fn stage_result(stage: &StageOutput) -> serde_json::Value {
    use serde_json::json;
    match stage {
        StageOutput::Hopf(h) => serde_json::to_value(h).unwrap_or_default(),
        StageOutput::TimeSeries { flange_contacts } => {
            json!({ "flange_contacts": flange_contacts })
        }
        StageOutput::Sweep(points) => {
            let mut classes: BTreeMap<String, usize> = BTreeMap::new();
            for p in points {
                *classes
                    .entry(format!("{} {}", p.direction, p.class))
                    .or_default() += 1;
            }
            json!({ "speeds": points.len(), "classes": classes })
        }
        StageOutput::Follow(rows) => serde_json::json!({ "validation": rows }),
        _ => json!({}),
    }
}

/// The subcommand's arguments, given or defaulted, as text.
fn inputs(sub: &ArgMatches) -> Inputs {
    let mut arguments = BTreeMap::new();
    for id in sub.ids() {
        let id = id.as_str();
        if let Ok(Some(values)) = sub.try_get_raw(id) {
            let values = values.map(|v| v.to_string_lossy().into_owned()).collect();
            arguments.insert(id.replace('_', "-"), values);
        }
    }
    // `from_arg_matches` panics on a command without the model options: ask first.
    let model = sub
        .try_contains_id("model")
        .ok()
        .and_then(|_| ModelArgs::from_arg_matches(sub).ok())
        .map(|m| model_input(&m));
    Inputs { arguments, model }
}

/// The model options and the resolved parameter set.
fn model_input(m: &ModelArgs) -> ModelInput {
    fn params<M: ModelSpec<N>, L: crate::model::Laws, const N: usize, const D: usize>(
        m: &ModelArgs,
    ) -> serde_json::Value {
        M::params(m, None)
            .ok()
            .and_then(|p| serde_json::to_value(p).ok())
            .unwrap_or_default()
    }
    ModelInput {
        name: name(&m.model),
        creep: name(&m.creep),
        flange: name(&m.flange),
        set_name: m.set_name.clone(),
        params_file: m.params.clone(),
        set: m.set.clone(),
        parameters: crate::model::with_model!(m, params(m)),
    }
}

/// A `clap::ValueEnum` value's name, as the command line spells it.
fn name<T: clap::ValueEnum>(v: &T) -> String {
    v.to_possible_value()
        .map(|v| v.get_name().to_string())
        .unwrap_or_default()
}

/// The file system's clock now: the modification time of a file created now. File times come
/// from the kernel's coarse clock, which may lag `SystemTime::now()` by a few milliseconds, so
/// a file written right after the start could otherwise look older than the start.
fn file_clock() -> Option<SystemTime> {
    let probe = std::env::temp_dir().join(format!(".hunting-clock-{}", std::process::id()));
    std::fs::write(&probe, b"").ok()?;
    let t = std::fs::metadata(&probe).and_then(|m| m.modified()).ok();
    let _ = std::fs::remove_file(&probe);
    t
}

/// The files modified since `start` that the arguments name, lie beside, or lie in.
fn written_since(sub: &ArgMatches, start: SystemTime) -> Vec<OutputFile> {
    let mut files = std::collections::BTreeSet::new();
    for id in sub.ids() {
        let Ok(Some(values)) = sub.try_get_raw(id.as_str()) else {
            continue;
        };
        for v in values {
            let p = PathBuf::from(v);
            if p.is_dir() {
                collect(&p, 3, start, &mut files);
            } else if p.file_name().is_some() {
                let dir = match p.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                if dir.is_dir() {
                    collect(&dir, 0, start, &mut files);
                }
            }
        }
    }
    files
        .into_iter()
        .filter_map(|path: PathBuf| {
            let bytes = std::fs::metadata(&path).ok()?.len();
            let format = path
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .unwrap_or_default();
            let path = path
                .strip_prefix(".")
                .map(Path::to_path_buf)
                .unwrap_or(path);
            Some(OutputFile {
                path,
                format,
                bytes,
            })
        })
        .collect()
}

/// The files under `dir` (`depth` levels of subfolders) modified at or after `start`.
fn collect(
    dir: &Path,
    depth: usize,
    start: SystemTime,
    into: &mut std::collections::BTreeSet<PathBuf>,
) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let path = e.path();
        let Ok(meta) = e.metadata() else { continue };
        if meta.is_dir() {
            if depth > 0 {
                collect(&path, depth - 1, start, into);
            }
        } else if meta.is_file() && meta.modified().is_ok_and(|m| m >= start) {
            let name = e.file_name().to_string_lossy().into_owned();
            if !name.starts_with(".hunting-write-probe") && !name.ends_with(".lock") {
                into.insert(path);
            }
        }
    }
}
