//! `hunting completions SHELL` and `hunting man`: shell completions and man pages generated
//! from the same argument definitions as the program's own parser (clap_complete,
//! clap_mangen), so that neither can fall behind the options.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap_complete::Shell;

use super::Ctx;

/// Arguments of `hunting completions`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shell: bash, zsh, fish, elvish or powershell (e.g. `hunting completions bash >
    /// /etc/bash_completion.d/hunting`).
    shell: Shell,
}

/// Writes the completion script of `shell` to the command's output.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<()> {
    let mut cmd = crate::command_line();
    let mut buf = Vec::new();
    clap_complete::generate(a.shell, &mut cmd, "hunting", &mut buf);
    ctx.out.write_all(&buf)?;
    ctx.json(&serde_json::json!({ "shell": a.shell.to_string(), "bytes": buf.len() }))
}

/// Arguments of `hunting man`.
#[derive(Debug, clap::Args)]
pub struct ManArgs {
    /// Folder for `hunting.1` and one page per command (`hunting-sweep.1`, ...); created if
    /// missing. Read one with `man -l hunting.1`.
    #[arg(long, value_name = "DIR", default_value = ".")]
    out: PathBuf,
}

/// Writes the man pages.
pub fn run_man(a: ManArgs, ctx: &mut Ctx) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the folder {}", a.out.display()))?;
    let mut cmd = crate::command_line();
    cmd.build();
    let mut pages = vec![("hunting.1".to_string(), cmd.clone())];
    for sub in cmd.get_subcommands() {
        let name = format!("hunting-{}", sub.get_name());
        let page = sub
            .clone()
            .display_name(name.clone())
            .bin_name(format!("hunting {}", sub.get_name()));
        pages.push((format!("{name}.1"), page));
    }
    let mut written = Vec::new();
    for (file, page) in pages {
        let mut text = Vec::new();
        clap_mangen::Man::new(page).render(&mut text)?;
        let path = a.out.join(&file);
        hunting_report::write::atomic_write(&path, &text)?;
        writeln!(ctx.out, "wrote {}", path.display())?;
        written.push(path);
    }
    ctx.json(&serde_json::json!({ "pages": written }))
}
