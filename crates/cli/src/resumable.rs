//! What the resumable grid commands (`hunting sweep`, `hunting map`) share around their
//! computation: where the items come from (computed, or read from the parts of a sharded run
//! by `hunting merge`), the lock and the journal of a run, the progress bar, and the end of a
//! run (an incomplete one is an error that says how to resume; a complete one removes its
//! journal).
//!
//! A grid of `n` items (the sweep's work units, the map's cells) is split into the shards
//! `K/N` that own the items `k` with `k mod N = K - 1` (`crate::shard`). A run without
//! `--shard` journals every item to its own journal beside its outputs; a shard journals its
//! own items to its part; a merge opens the N parts, checks that each holds every item it
//! owns, and unites them, so that the run that follows reads every item and computes none.

use std::fmt::Debug;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use hunting_analysis::stability_map::MapJournal;
use hunting_analysis::sweep::Journal;

use crate::cmd::Ctx;
use crate::lock::OutputLock;
use crate::shard::{PartHeader, ShardArg, ShardSpec};

/// Where the items of a run come from.
#[derive(Debug, Clone, Copy)]
pub enum Source<'a> {
    /// Computed (the owned items only, with `--shard`).
    Run,
    /// Read from the parts of a sharded run (`hunting merge`).
    Merge(&'a [PartHeader]),
}

/// A journal of the finished items of a grid: appended to by a run, united by a merge.
pub trait GridJournal: Sized {
    /// Opens (or, with `restart`, starts over) the journal at `path` of the run `identity`;
    /// `fsync` after every item with `durable`.
    ///
    /// # Errors
    /// An unreadable journal, or one of another run.
    fn open_at(path: &Path, identity: &str, restart: bool, durable: bool) -> Result<Self>;
    /// The items of `other` that this journal does not hold, added.
    fn unite(&mut self, other: Self);
    /// Removes the journal's file once the outputs are written.
    ///
    /// # Errors
    /// The file cannot be removed.
    fn discard(self) -> Result<()>;
}

/// [`GridJournal`] for a journal type whose inherent methods are those of the trait.
macro_rules! grid_journal {
    ($([$($g:tt)*] $t:ty),*) => {$(
        impl<$($g)*> GridJournal for $t {
            fn open_at(path: &Path, identity: &str, restart: bool, durable: bool) -> Result<Self> {
                Ok(<$t>::open(path, identity, restart, durable)?)
            }
            fn unite(&mut self, other: Self) {
                self.absorb(other);
            }
            fn discard(self) -> Result<()> {
                Ok(self.remove()?)
            }
        }
    )*};
}
grid_journal!([const N: usize] Journal<N>, [] MapJournal);

/// The help texts of [`Resume`] that differ between the commands.
pub trait ResumeDefaults: Debug + Clone + Send + Sync + 'static {
    /// Help of `--no-fsync`.
    const NO_FSYNC_HELP: &'static str;
}

/// `--restart`, `--no-fsync`, `--quiet` and `--shard K/N` of a resumable grid command.
#[derive(Debug, Clone, clap::Args)]
pub struct Resume<D: ResumeDefaults> {
    /// Discard an existing journal instead of resuming from it.
    #[arg(long)]
    pub restart: bool,
    #[arg(long, help = D::NO_FSYNC_HELP)]
    pub no_fsync: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub shard: ShardArg,
    #[arg(skip)]
    defaults: PhantomData<D>,
}

impl<D: ResumeDefaults> Resume<D> {
    /// The journal of a run of `command` with inputs `identity` over `items` items, writing
    /// `out`, whose own journal (without `--shard`) is `own`.
    pub fn plan<'a>(
        &self,
        command: &'static str,
        identity: &'a str,
        (items, out): (usize, &'a Path),
        own: PathBuf,
    ) -> JournalPlan<'a> {
        JournalPlan {
            command,
            identity,
            items,
            out,
            own,
            shard: self.shard.shard,
            restart: self.restart,
            durable: !self.no_fsync,
        }
    }
}

/// The journal of one run of a grid command.
#[derive(Debug)]
pub struct JournalPlan<'a> {
    /// The command (`crate::shard::Shardable::NAME`).
    pub command: &'static str,
    /// What identifies the run's inputs (the journal's and the parts' header).
    pub identity: &'a str,
    /// The number of items of the whole grid.
    pub items: usize,
    /// The command's output (the parts lie beside it).
    pub out: &'a Path,
    /// The journal of a run without `--shard`.
    pub own: PathBuf,
    /// `--shard`.
    pub shard: Option<ShardSpec>,
    /// `--restart`: discard an existing journal.
    pub restart: bool,
    /// Not `--no-fsync`.
    pub durable: bool,
}

impl JournalPlan<'_> {
    /// The shard a run computes: `--shard` for a run, none for a merge (which reads them all).
    pub fn shard_of(&self, source: Source<'_>) -> Option<ShardSpec> {
        match source {
            Source::Run => self.shard,
            Source::Merge(_) => None,
        }
    }

    /// The file a run journals to: its shard's part or its own journal.
    fn path(&self, shard: Option<ShardSpec>) -> PathBuf {
        match shard {
            Some(s) => {
                PartHeader::for_run(self.command, self.identity, s, self.items, self.out).path
            }
            None => self.own.clone(),
        }
    }

    /// The lock of a run's journal, held until the outputs are written (a second run on the
    /// same outputs is refused); none for a merge, which writes no journal of its own.
    ///
    /// # Errors
    /// The journal is locked by a live process, or the lock cannot be written.
    pub fn lock(&self, source: Source<'_>, ctx: &mut Ctx) -> Result<Option<OutputLock>> {
        match source {
            Source::Merge(_) => Ok(None),
            Source::Run => Ok(Some(OutputLock::acquire_for(&self.path(self.shard), ctx)?)),
        }
    }

    /// The journal of a run (its own or its shard's part), or the union of the parts to merge,
    /// each checked to be of this run's inputs and to hold every item it owns (`missing(j, k)`:
    /// item `k` is not in journal `j`).
    ///
    /// # Errors
    /// A journal that cannot be opened; a part of other inputs or an incomplete one.
    pub fn open<J: GridJournal>(
        &self,
        source: Source<'_>,
        missing: impl Fn(&J, usize) -> bool,
    ) -> Result<J> {
        let Source::Merge(parts) = source else {
            let identity = match self.shard {
                Some(s) => {
                    PartHeader::for_run(self.command, self.identity, s, self.items, self.out)
                        .identity()
                }
                None => self.identity.to_string(),
            };
            return J::open_at(
                &self.path(self.shard),
                &identity,
                self.restart,
                self.durable,
            );
        };
        let mut all: Option<J> = None;
        for p in parts {
            if p.inputs != self.identity || p.items != self.items {
                bail!(
                    "the inputs of {} differ from those of this merge (a parameter file or the program changed since the shards ran?); rerun the shards",
                    p.path.display()
                );
            }
            let j = J::open_at(&p.path, &p.identity(), false, false)?;
            let absent: Vec<usize> = (0..self.items)
                .filter(|&k| p.shard.owns(k) && missing(&j, k))
                .collect();
            if !absent.is_empty() {
                return Err(p.incomplete(&absent));
            }
            match &mut all {
                None => all = Some(j),
                Some(all) => all.unite(j),
            }
        }
        all.context("no parts to merge")
    }
}

/// Before the computation: the Ctrl-C message of a run that journals (`locked`), and, unless
/// `quiet`, how many of the `total` items (`unit`: "speeds", "cells") a resumed run has done.
pub fn announce(
    journal: &Path,
    locked: bool,
    (resumed, total): (usize, usize),
    unit: &str,
    quiet: bool,
) {
    if locked {
        crate::interrupt::resume_hint(&format!(
            "interrupted: the {unit} done are kept in {}; rerun the same command to resume",
            journal.display()
        ));
    }
    if resumed > 0 && !quiet {
        eprintln!(
            "resuming from {}: {resumed} of {total} {unit} already done",
            journal.display()
        );
    }
}

/// After the computation: an error unless it is `complete` (it stops early only on Ctrl-C or
/// a failed journal), saying how to resume; and for a merge, an error if it computed items
/// (every one must come from a part).
///
/// # Errors
/// As described.
pub fn check_done(
    (complete, computed): (bool, usize),
    source: Source<'_>,
    (command, unit): (&str, &str),
    journal: &Path,
) -> Result<()> {
    if !complete {
        bail!(
            "the {command} stopped before all {unit} were done; rerun the same command to resume from {}",
            journal.display()
        );
    }
    if matches!(source, Source::Merge(_)) && computed > 0 {
        bail!("internal error: the merge computed {unit} that no part held");
    }
    Ok(())
}

/// Once the outputs are written: a run removes its journal; a merge keeps the parts.
///
/// # Errors
/// The journal cannot be removed.
pub fn finish<J: GridJournal>(journal: J, source: Source<'_>) -> Result<()> {
    match source {
        Source::Run => journal.discard(),
        Source::Merge(_) => Ok(()),
    }
}
