//! One module per subcommand, and what they share: the output adapter ([`Ctx`]).
//!
//! Every command runs as `run(args, ctx)`: it writes its files, its summary to `ctx.out`, and
//! returns what it computed as a typed [`StageOutput`] (which `hunting reproduce` assembles
//! into the report without spawning a process).

pub mod completions;
pub mod critical;
pub mod eigen;
pub mod follow;
pub mod hopf;
pub mod lyapunov;
pub mod map;
pub mod merge;
mod one_speed;
pub mod params;
pub mod reproduce;
pub mod return_map;
pub mod section;
pub mod simulate;
pub mod slurm;
pub mod study;
pub mod sweep;
pub mod symbolic;

use std::io::Write;

pub use hunting_paper::reproduce::StageOutput;

/// Where a command writes its summary, and the command line it records in its provenance.
pub struct Ctx {
    /// The command line as a user would type it (`hunting` and the arguments).
    pub command: String,
    /// The summary's destination (stdout, or nothing for a stage of `hunting reproduce` and
    /// with `--json`).
    pub out: Box<dyn Write + Send>,
    /// `--json`: the program prints the JSON summary ([`crate::summary::Summary`]) at the end,
    /// with [`Ctx::json`]'s value as its `result`.
    pub json_mode: bool,
    /// The command-specific result of the JSON summary (set by [`Ctx::json`]).
    pub result: serde_json::Value,
    /// The warnings said on stderr ([`Ctx::warn`]), for the JSON summary.
    pub warnings: Vec<String>,
}

impl Ctx {
    /// The context of the program's own command line: stdout.
    pub fn stdout() -> Self {
        Self {
            command: command_line(),
            out: Box::new(std::io::stdout()),
            json_mode: false,
            result: serde_json::Value::Null,
            warnings: Vec::new(),
        }
    }

    /// The context of a command run in process for `command`, its summary discarded.
    pub fn silent(command: String) -> Self {
        Self {
            command,
            out: Box::new(std::io::sink()),
            json_mode: false,
            result: serde_json::Value::Null,
            warnings: Vec::new(),
        }
    }

    /// Keeps `value` as the `result` of the JSON summary, which the program prints when the
    /// command ends (`--json`).
    ///
    /// # Errors
    /// A value that does not serialise.
    pub fn json<T: serde::Serialize>(&mut self, value: &T) -> anyhow::Result<()> {
        self.result = serde_json::to_value(value)?;
        Ok(())
    }

    /// Says `message` on stderr as a warning and keeps it for the JSON summary.
    pub fn warn(&mut self, message: impl Into<String>) {
        let message = message.into();
        eprintln!("warning: {message}");
        self.warnings.push(message);
    }
}

/// The command line as a user would type it: `hunting` and the arguments (not the path of
/// the executable), for provenance records and generated documents.
fn command_line() -> String {
    std::iter::once("hunting".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ")
}
