//! `hunting`: the command-line program of the hunting toolkit.
//!
//! Thin by design: every computation lives in a library crate; this binary parses arguments
//! into validated configurations, runs the library, writes files through `hunting-report`,
//! and turns every error into one clear message on stderr and a non-zero exit status.

mod cmd;
mod interrupt;
mod lock;
mod model;
mod model_args;
mod options;
mod progress;
mod resumable;
mod shard;
mod summary;

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use crate::cmd::{Ctx, StageOutput};

/// Nonlinear dynamics of railway wheelsets: hunting, bifurcations and chaos
/// (Knudsen, Feldberg & True 1992). SI units throughout (m, s, N, rad, m/s).
#[derive(Debug, Parser)]
#[command(name = "hunting", version = VERSION, about, long_about = None)]
struct Cli {
    /// Print one JSON summary on stdout (inputs, files written, timings, warnings and the
    /// command's result; schema in docs/outputs.md) instead of the text summary.
    #[arg(long, global = true)]
    json: bool,
    #[command(subcommand)]
    command: Command,
}

/// `--version`: the version and the git commit of the build.
const VERSION: &str = match option_env!("HUNTING_VERSION_LINE") {
    Some(v) => v,
    None => env!("CARGO_PKG_VERSION"),
};

/// The subcommands.
#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Regenerate the paper: every figure, table 2 and the validation table, in one folder.
    Reproduce(cmd::reproduce::Args),
    /// Integrate a model (`--model wheelset|bogie`) and write its time series (CSV: t and the
    /// model's coordinates) and a plot.
    Simulate(cmd::simulate::Args),
    /// Eigenvalues of the Jacobian at the trivial solution (x = 0).
    Eigen(cmd::eigen::Args),
    /// Locate the speed where the trivial solution loses stability (Hopf point).
    Hopf(cmd::hopf::Args),
    /// Follow periodic orbits in the speed (PATH): Floquet multipliers, stability, folds,
    /// pitchforks, period doublings, grazing; `--auto` for the whole diagram.
    Follow(cmd::follow::Args),
    /// Critical speeds of a parameter set: V_L (Hopf), V_NL (lowest hunting speed), the
    /// bistable range, with attractor searches and the ramping method as cross-checks.
    Critical(cmd::critical::Args),
    /// Stability map over V and one parameter: each cell classified from a small and a large
    /// disturbance (trivial, symmetric/asymmetric periodic, not periodic), bistable cells marked.
    Map(cmd::map::Args),
    /// Print a model's parameters (the wheelset: table 1) as a commented TOML file, or
    /// validate a file.
    Params(cmd::params::Args),
    /// Lyapunov spectrum with error bars at one speed, or a parallel scan over a speed range.
    Lyapunov(cmd::lyapunov::Args),
    /// Symbolic dynamics of a transition matrix: traces, prime periodic orbits, entropy.
    Symbolic(cmd::symbolic::Args),
    /// Brute-force amplitude diagram: maxima of the model's first coordinate on its section
    /// (the wheelset: x1 at x2 = 0) over a speed range (figs 3, 4, 7-9, 13).
    Sweep(cmd::sweep::Args),
    /// Poincare section at one speed (the wheelset: x2 = 0; the bogie: dq1 = 0), upper and
    /// lower parts (figs 11, 12).
    Section(cmd::section::Args),
    /// Parameter study of the critical speeds from a TOML spec: distributions, Monte Carlo,
    /// Sobol or Saltelli designs, statistics and Sobol indices (`--shard K/N`, `--merge N`).
    Study(cmd::study::Args),
    /// First return map of the first coordinate (the wheelset: x1) with the flange contacts
    /// between returns (fig 14).
    ReturnMap(cmd::return_map::Args),
    /// Combine the parts written by `--shard K/N` runs of sweep, map or a Lyapunov scan into
    /// exactly the files of a single-machine run.
    Merge(cmd::merge::Args),
    /// Write (and with --submit submit) a Slurm job array running the shards of a sweep, map
    /// or Lyapunov scan, and a merge job after it.
    Slurm(cmd::slurm::Args),
    /// Which shards of a `hunting slurm` job are done, running, failed or missing;
    /// --resubmit submits the failed and missing ones again.
    SlurmStatus(cmd::slurm::StatusArgs),
    /// Shell completions (bash, zsh, fish, elvish, powershell) on stdout, or the man pages
    /// (`hunting completions man --out DIR`).
    Completions(cmd::completions::Args),
    /// Man pages of the program and of every command (roff, `man -l hunting.1`).
    Man(cmd::completions::ManArgs),
}

/// Restores the default action of SIGPIPE, which the Rust runtime ignores: without it a
/// reader that closes the pipe early (`hunting symbolic | head`) turns the next print into a
/// panic; with it the program ends quietly, as other command-line tools do.
#[cfg(unix)]
#[allow(unsafe_code)]
fn default_sigpipe() {
    // SAFETY: called first in `main`, before any other thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE and no handler of ours is replaced.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// The command line, with every option that takes a value accepting a negative number as that
/// value: `--duration -3` then reaches the check that says a duration must be positive,
/// instead of failing as "unexpected argument '-3'" (a negative number never names an option:
/// none of ours is a digit). clap's test of a number allows digits, one dot and an exponent
/// without a sign, so `-1e-9` still has to be written `--tol=-1e-9`.
fn command_line() -> clap::Command {
    Cli::command().mut_subcommands(|sub| {
        sub.mut_args(|arg| {
            if arg.get_action().takes_values() {
                arg.allow_negative_numbers(true)
            } else {
                arg
            }
        })
    })
}

/// Parses the arguments of a command line (without the program name first), as the program
/// does its own.
pub(crate) fn parse<I: IntoIterator<Item = String>>(args: I) -> Result<Command, clap::Error> {
    let argv = std::iter::once("hunting".to_string()).chain(args);
    Ok(Cli::from_arg_matches(&command_line().try_get_matches_from(argv)?)?.command)
}

/// Runs one command with its output going to `ctx`.
pub(crate) fn dispatch(command: Command, ctx: &mut Ctx) -> anyhow::Result<StageOutput> {
    let files = |r: anyhow::Result<()>| r.map(|()| StageOutput::Files);
    match command {
        Command::Reproduce(a) => files(cmd::reproduce::run(a, ctx)),
        Command::Simulate(a) => cmd::simulate::run(a, ctx),
        Command::Eigen(a) => cmd::eigen::run(a, ctx),
        Command::Hopf(a) => cmd::hopf::run(a, ctx),
        Command::Follow(a) => cmd::follow::run(a, ctx),
        Command::Critical(a) => files(cmd::critical::run(a, ctx)),
        Command::Map(a) => cmd::map::run(a, ctx),
        Command::Params(a) => cmd::params::run(a, ctx),
        Command::Lyapunov(a) => files(cmd::lyapunov::run(a, ctx)),
        Command::Symbolic(a) => cmd::symbolic::run(a, ctx),
        Command::Sweep(a) => cmd::sweep::run(a, ctx),
        Command::Section(a) => files(cmd::section::run(a, ctx)),
        Command::Study(a) => cmd::study::run(a, ctx),
        Command::ReturnMap(a) => files(cmd::return_map::run(a, ctx)),
        Command::Merge(a) => cmd::merge::run(a, ctx),
        Command::Slurm(a) => cmd::slurm::run(a, ctx),
        Command::SlurmStatus(a) => cmd::slurm::run_status(a, ctx),
        Command::Completions(a) => files(cmd::completions::run(a, ctx)),
        Command::Man(a) => files(cmd::completions::run_man(a, ctx)),
    }
}

fn main() -> ExitCode {
    #[cfg(unix)]
    default_sigpipe();
    hunting_report::stamp::set_commit(summary::COMMIT);
    let matches = command_line().get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    summary::run(cli.command, cli.json, &matches)
}
