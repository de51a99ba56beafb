//! One module per subcommand, and what they share: the output adapter ([`Ctx`]).
//!
//! Every command runs as `run(args, ctx)`: it writes its files, its summary to `ctx.out`, and
//! returns what it computed as a typed [`StageOutput`] (which `hunting reproduce` assembles
//! into the report without spawning a process).

pub mod critical;
pub mod eigen;
pub mod follow;
pub mod hopf;
pub mod lyapunov;
pub mod map;
pub mod merge;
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
    /// The summary's destination (stdout, or nothing for a stage of `hunting reproduce`).
    pub out: Box<dyn Write + Send>,
}

impl Ctx {
    /// The context of the program's own command line: stdout.
    pub fn stdout() -> Self {
        Self {
            command: command_line(),
            out: Box::new(std::io::stdout()),
        }
    }

    /// The context of a command run in process for `command`, its summary discarded.
    pub fn silent(command: String) -> Self {
        Self {
            command,
            out: Box::new(std::io::sink()),
        }
    }

    /// Writes `value` as pretty JSON.
    pub fn json<T: serde::Serialize>(&mut self, value: &T) -> anyhow::Result<()> {
        writeln!(self.out, "{}", serde_json::to_string_pretty(value)?)?;
        Ok(())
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
