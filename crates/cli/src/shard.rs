//! Sharding (issue 22): a command's work split into `N` deterministic shards that run on
//! different machines (a Slurm job array), each writing a resumable *part*, and combined by
//! `hunting merge` into exactly the files a single-machine run writes.
//!
//! # Items and shards
//! A shardable command numbers its independent units of work `0, 1, ..., T - 1` in the order
//! of the single-machine run (the *items*: the sweep's work units of consecutive speeds, the
//! map's cells with the speed index fastest, a study's samples). Shard `K/N` (`1 <= K <= N`)
//! owns the items `i` with `i mod N = K - 1`: a round robin, so that the dear items (the
//! high speeds of a sweep, the last rows of a map) spread over all shards instead of piling up
//! on the last one. Each item depends on nothing but the command's inputs, and every
//! floating-point number of a part is written as the bits of the IEEE-754 double, so the union
//! of the parts is the single run's results, bit for bit; the command's final outputs are a
//! function of those results alone, computed in the same order, hence byte-identical.
//!
//! # The part file `<out>.part-K-of-N`
//! One text file beside the command's output `<out>` (the `--out` file of `sweep`, the `--out`
//! folder of `map`: then a file beside the folder). Its first line is the format's magic word
//! and the FNV-1a fingerprint of the second line; the second line is the header:
//!
//! ```text
//! hunting-sweep-journal v2 0123456789abcdef            (or hunting-map-journal v1, hunting-part v1)
//! # part v1 command=sweep digest=89abcdef01234567 shard=2/3 items=17 args=["sweep","--speed",...] inputs=<identity>
//! ```
//!
//! - `command`: the subcommand (`hunting merge` dispatches on it);
//! - `digest`: FNV-1a (64 bits) of the inputs' identity (everything that changes a result: the
//!   configuration, the model parameters, the program version) and of the command line without
//!   `--shard`, `--threads`, `--quiet`, `--restart` and `--no-fsync`: equal digests mean the
//!   parts belong to one run;
//! - `shard=K/N`, `items=T`: the shard and the total item count of the whole run;
//! - `args`: that command line as a JSON array (merge re-parses it to write the outputs);
//! - `inputs`: the identity itself, for a reader.
//!
//! The rows follow, keyed by item: the command's own journal lines (a sweep's speeds with the
//! pass and grid index, whose unit is the item; a map's cells `C i j ...`, the item being
//! `i + n_V j`), or, for a command without a journal of its own, `R <item> <payload> E`
//! ([`PartFile`]). A line cut short by a kill (no end marker) is dropped when the part is
//! reopened, so a shard killed with SIGKILL and rerun with the same arguments resumes. A
//! finished shard appends `# part done items=M` ([`mark_done`]), which `hunting slurm-status`
//! reads; `hunting merge` checks the rows themselves.

use std::collections::BTreeMap;
use std::fmt::{self, Write as _};
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Mutex;

use anyhow::{Context, Result, anyhow, bail};

use crate::Command;
use crate::cmd::{Ctx, StageOutput};

/// One shard of a sharded run: shard `index` (`K`, from 1) of `count` (`N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ShardSpec {
    /// `K`, 1-based.
    pub index: usize,
    /// `N`.
    pub count: usize,
}

impl FromStr for ShardSpec {
    type Err = String;

    /// Parses `K/N` with `1 <= K <= N`.
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("'{s}' is not a shard K/N (e.g. 2/8: the second of 8)"))?;
        let whole = |t: &str, what: &str| {
            t.trim()
                .parse::<usize>()
                .map_err(|_| format!("{what} '{t}' of the shard '{s}' is not a whole number"))
        };
        let (index, count) = (whole(k, "K")?, whole(n, "N")?);
        if count == 0 {
            return Err(format!("shard '{s}': the shard count N must be at least 1"));
        }
        if index == 0 || index > count {
            return Err(format!(
                "shard '{s}': K must be between 1 and N = {count} (shards are numbered from 1)"
            ));
        }
        Ok(Self { index, count })
    }
}

impl fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl ShardSpec {
    /// Whether this shard computes item `item` (items numbered from 0 in the single run's
    /// order): `item mod N = K - 1`.
    pub fn owns(&self, item: usize) -> bool {
        item % self.count == self.index - 1
    }

    /// How many of the items `0..total` this shard owns.
    pub fn owned(&self, total: usize) -> usize {
        (total + self.count - self.index) / self.count
    }

    /// The part of this shard for the output `out`: `<out>.part-K-of-N`.
    pub fn part_path(&self, out: &Path) -> PathBuf {
        let mut name = out.file_name().unwrap_or_default().to_os_string();
        name.push(format!(".part-{}-of-{}", self.index, self.count));
        out.with_file_name(name)
    }
}

/// The `--shard K/N` option, flattened into every shardable command.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ShardArg {
    /// Compute only shard K of N (1 <= K <= N): the items i with i mod N = K - 1, written to
    /// the resumable part <out>.part-K-of-N instead of the outputs; combine the N parts with
    /// `hunting merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<ShardSpec>,
}

/// The version word of the header line.
const HEADER_MAGIC: &str = "part v1";

/// FNV-1a, 64 bits.
pub fn fnv1a(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The options left out of a part's command line: they change no result.
const NEUTRAL_FLAGS: [&str; 3] = ["--quiet", "--restart", "--no-fsync"];
/// The options with a value left out of a part's command line.
const NEUTRAL_VALUES: [&str; 2] = ["--shard", "--threads"];

/// `args` without the options that change no result (module docs, `digest`).
pub fn result_args<I: IntoIterator<Item = String>>(args: I) -> Vec<String> {
    let mut out = Vec::new();
    let mut skip_value = false;
    for a in args {
        if std::mem::take(&mut skip_value) {
            continue;
        }
        if NEUTRAL_FLAGS.contains(&a.as_str()) {
            continue;
        }
        if NEUTRAL_VALUES.contains(&a.as_str()) {
            skip_value = true;
            continue;
        }
        if NEUTRAL_VALUES
            .iter()
            .any(|o| a.starts_with(o) && a[o.len()..].starts_with('='))
        {
            continue;
        }
        out.push(a);
    }
    out
}

/// The header of a part (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct PartHeader {
    /// The part file.
    pub path: PathBuf,
    /// The subcommand.
    pub command: String,
    /// FNV-1a of the inputs and of the result-changing command line.
    pub digest: u64,
    /// The shard.
    pub shard: ShardSpec,
    /// Items of the whole run.
    pub items: usize,
    /// The command line (subcommand first) without the options that change no result.
    pub args: Vec<String>,
    /// The identity of the inputs.
    pub inputs: String,
}

impl PartHeader {
    /// The header of shard `shard` of `command` with inputs `inputs`, the program's own
    /// command line and `items` items, for the part beside `out`.
    pub fn for_run(
        command: &str,
        inputs: &str,
        shard: ShardSpec,
        items: usize,
        out: &Path,
    ) -> Self {
        let args = result_args(std::env::args().skip(1));
        Self::new(command, inputs, args, shard, items, shard.part_path(out))
    }

    /// A header from its parts; the digest is computed.
    pub fn new(
        command: &str,
        inputs: &str,
        args: Vec<String>,
        shard: ShardSpec,
        items: usize,
        path: PathBuf,
    ) -> Self {
        let inputs = inputs.replace(['\n', '\r'], " ");
        let digest = fnv1a(&format!("{inputs}\n{}", args.join("\0")));
        Self {
            path,
            command: command.to_string(),
            digest,
            shard,
            items,
            args,
            inputs,
        }
    }

    /// The header line without its `# `: the identity a part's journal is opened with.
    pub fn identity(&self) -> String {
        format!(
            "{HEADER_MAGIC} command={} digest={:016x} shard={} items={} args={} inputs={}",
            self.command,
            self.digest,
            self.shard,
            self.items,
            serde_json::to_string(&self.args).unwrap_or_default(),
            self.inputs
        )
    }

    /// Reads the header of the part at `path` (its second line).
    ///
    /// # Errors
    /// The file cannot be read or is not a part.
    pub fn read(path: &Path) -> Result<Self> {
        let f =
            File::open(path).with_context(|| format!("cannot open the part {}", path.display()))?;
        let mut lines = BufReader::new(f).lines();
        let mut line = || -> Result<String> {
            lines
                .next()
                .transpose()
                .with_context(|| format!("cannot read the part {}", path.display()))?
                .ok_or_else(|| {
                    anyhow!(
                        "{} is not a part file: it ends before its header",
                        path.display()
                    )
                })
        };
        line()?;
        let header = line()?;
        Self::parse(path, &header)
            .map_err(|m| anyhow!("{} is not a part file of this version: {m}", path.display()))
    }

    /// Parses the header line `header` of the part at `path`.
    fn parse(path: &Path, header: &str) -> Result<Self, String> {
        let rest = header
            .strip_prefix("# ")
            .and_then(|r| r.strip_prefix(HEADER_MAGIC))
            .and_then(|r| r.strip_prefix(' '))
            .ok_or_else(|| format!("its second line does not start with '# {HEADER_MAGIC}'"))?;
        let mut rest = rest;
        let mut field = |name: &str| -> Result<String, String> {
            let r = rest
                .strip_prefix(name)
                .and_then(|r| r.strip_prefix('='))
                .ok_or_else(|| format!("no field {name}"))?;
            let (value, tail) = r
                .split_once(' ')
                .ok_or_else(|| format!("nothing after {name}"))?;
            rest = tail;
            Ok(value.to_string())
        };
        let command = field("command")?;
        let digest = u64::from_str_radix(&field("digest")?, 16).map_err(|_| "bad digest")?;
        let shard: ShardSpec = field("shard")?.parse()?;
        let items = field("items")?.parse().map_err(|_| "bad item count")?;
        let json = rest.strip_prefix("args=").ok_or("no field args")?;
        let mut stream = serde_json::Deserializer::from_str(json).into_iter::<Vec<String>>();
        let args = stream
            .next()
            .ok_or("no args")?
            .map_err(|e| format!("bad args: {e}"))?;
        let inputs = json[stream.byte_offset()..]
            .strip_prefix(" inputs=")
            .ok_or("no field inputs")?
            .to_string();
        let h = Self::new(&command, &inputs, args, shard, items, path.to_path_buf());
        if h.digest != digest {
            return Err("its digest does not match its inputs (edited?)".into());
        }
        Ok(h)
    }

    /// The path of shard `k` of the same run, beside this part.
    pub fn sibling(&self, k: usize) -> PathBuf {
        let name = self.path.file_name().unwrap_or_default().to_string_lossy();
        let suffix = format!(".part-{}-of-{}", self.shard.index, self.shard.count);
        let base = name.strip_suffix(&suffix).unwrap_or(&name);
        self.path
            .with_file_name(format!("{base}.part-{k}-of-{}", self.shard.count))
    }

    /// The error of a part whose owned items `missing` are not done.
    pub fn incomplete(&self, missing: &[usize]) -> anyhow::Error {
        let owned = self.shard.owned(self.items);
        anyhow!(
            "part {} (shard {}) is incomplete: {} of its {owned} items are not done (the first: item {}); rerun that shard with the same arguments to finish it",
            self.path.display(),
            self.shard,
            missing.len(),
            missing.first().copied().unwrap_or_default()
        )
    }
}

/// Checks that `parts` are one whole run: the same command, inputs and shard count, every
/// shard exactly once. The messages name the parts.
///
/// # Errors
/// No parts; parts of different commands, inputs or shard counts; a shard given twice or
/// missing.
pub fn check_parts(parts: &[PartHeader]) -> Result<()> {
    let first = parts.first().ok_or_else(|| anyhow!("no parts to merge"))?;
    let mut seen: BTreeMap<usize, &PartHeader> = BTreeMap::new();
    for p in parts {
        if p.command != first.command {
            bail!(
                "{} is a part of `hunting {}` but {} of `hunting {}`",
                p.path.display(),
                p.command,
                first.path.display(),
                first.command
            );
        }
        if p.shard.count != first.shard.count {
            bail!(
                "the parts come from runs with different shard counts: {} is shard {}, {} is shard {}",
                first.path.display(),
                first.shard,
                p.path.display(),
                p.shard
            );
        }
        if p.digest != first.digest || p.items != first.items {
            bail!(
                "{} and {} come from different inputs (digests {:016x} and {:016x}): every shard must run the same command line",
                first.path.display(),
                p.path.display(),
                first.digest,
                p.digest
            );
        }
        if let Some(q) = seen.insert(p.shard.index, p) {
            bail!(
                "{} and {} are both shard {}: give each shard once",
                q.path.display(),
                p.path.display(),
                p.shard
            );
        }
    }
    let missing: Vec<String> = (1..=first.shard.count)
        .filter(|k| !seen.contains_key(k))
        .map(|k| format!("{k}/{} ({})", first.shard.count, first.sibling(k).display()))
        .collect();
    if !missing.is_empty() {
        bail!(
            "{} of {} shards missing: {}",
            missing.len(),
            first.shard.count,
            missing.join(", ")
        );
    }
    Ok(())
}

/// Appends the completion line `# part done items=M` to the part at `path`.
///
/// # Errors
/// The file cannot be appended to.
pub fn mark_done(path: &Path, items: usize) -> Result<()> {
    let mut f = OpenOptions::new()
        .append(true)
        .open(path)
        .with_context(|| format!("cannot append to the part {}", path.display()))?;
    writeln!(f, "# part done items={items}")
        .with_context(|| format!("cannot append to the part {}", path.display()))
}

/// Whether the part at `path` ends with its completion line ([`mark_done`]).
pub fn is_done(path: &Path) -> bool {
    let Ok(mut f) = File::open(path) else {
        return false;
    };
    let len = f.metadata().map(|m| m.len()).unwrap_or(0);
    let mut tail = String::new();
    let ok = f.seek(SeekFrom::Start(len.saturating_sub(64))).is_ok()
        && f.read_to_string(&mut tail).is_ok();
    ok && tail
        .trim_end()
        .rsplit('\n')
        .next()
        .is_some_and(|l| l.starts_with("# part done"))
}

/// A command whose work `hunting merge` can combine from shards (module docs). A shardable
/// command takes `--shard K/N` ([`ShardArg`]); with it, it computes the items it owns into
/// its part, opened with a [`PartHeader::for_run`] identity, and appends [`mark_done`] when
/// they are all done. `hunting merge` re-parses the command line stored in the parts and
/// calls [`Shardable::merge`], which reads every part's rows, refuses an incomplete part
/// ([`PartHeader::incomplete`]) and writes the single run's outputs from the rows alone.
/// A new command implements this trait and adds one arm to `cmd::merge::run` (and one to
/// `cmd::slurm::describe`, for `hunting slurm`).
pub trait Shardable: Sized {
    /// The subcommand's name, as in the part headers.
    const NAME: &'static str;
    /// This command's arguments, when `command` is this command.
    fn from_command(command: Command) -> Option<Self>;
    /// The output the parts sit beside (`<output>.part-K-of-N`).
    fn output(&self) -> PathBuf;
    /// Writes the outputs of the single-machine run from `parts`, which [`check_parts`] has
    /// found to be one whole run; `out` replaces the command's own `--out` when given.
    ///
    /// # Errors
    /// A part lacks items or cannot be read; the inputs changed since the shards ran; the
    /// outputs cannot be written.
    fn merge(self, parts: &[PartHeader], ctx: &mut Ctx) -> Result<StageOutput>;
}

/// [`Shardable::from_command`] for the arguments of the [`Command`] variant `$variant`
/// (written inside the type's `impl Shardable` block).
macro_rules! from_command {
    ($variant:ident) => {
        fn from_command(command: crate::Command) -> Option<Self> {
            match command {
                crate::Command::$variant(a) => Some(a),
                _ => None,
            }
        }
    };
}
pub(crate) use from_command;

/// The magic word of a generic part ([`PartFile`]).
const PART_FILE_MAGIC: &str = "hunting-part v1";

/// A generic part for a command without a journal of its own: after the two header lines,
/// one line `R <item> <payload> E` per finished item, appended (and `fsync`ed when durable)
/// as it completes. The payload is the command's own text of one item's row (one line;
/// write floats with [`push_f64`]).
#[derive(Debug)]
pub struct PartFile {
    path: PathBuf,
    file: Mutex<File>,
    durable: bool,
    rows: BTreeMap<usize, String>,
}

impl PartFile {
    /// Opens the part of `header` (at `header.path`): an existing part of the same identity is
    /// read back (a last line cut short is dropped), `restart` discards it.
    ///
    /// # Errors
    /// The file cannot be created, read or written; it is a part of another identity; a line
    /// other than the last is damaged.
    pub fn open(header: &PartHeader, restart: bool, durable: bool) -> Result<Self> {
        let path = header.path.clone();
        let identity = header.identity();
        let first = format!("{PART_FILE_MAGIC} {:016x}", fnv1a(&identity));
        let ctx = |what: &str| format!("part {}: {what}", path.display());
        if restart || !path.exists() {
            let mut f = File::create(&path).with_context(|| ctx("cannot create"))?;
            write!(f, "{first}\n# {identity}\n").with_context(|| ctx("cannot write"))?;
            return Ok(Self {
                path,
                file: Mutex::new(f),
                durable,
                rows: BTreeMap::new(),
            });
        }
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .with_context(|| ctx("cannot open"))?;
        let mut text = String::new();
        f.read_to_string(&mut text)
            .with_context(|| ctx("cannot read"))?;
        if text.lines().next() != Some(first.as_str()) {
            bail!(
                "part {} was written with other arguments or by another shard; rerun with those, or discard it (--restart)",
                path.display()
            );
        }
        let (rows, keep) =
            read_rows(&text).map_err(|(line, m)| anyhow!(ctx(&format!("line {line}: {m}"))))?;
        f.set_len(keep as u64)
            .with_context(|| ctx("cannot truncate a cut-short line"))?;
        f.seek(SeekFrom::End(0))
            .with_context(|| ctx("cannot seek"))?;
        Ok(Self {
            path,
            file: Mutex::new(f),
            durable,
            rows,
        })
    }

    /// The part's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The finished items' payloads by item.
    pub fn rows(&self) -> &BTreeMap<usize, String> {
        &self.rows
    }

    /// Appends the finished item `item` (line ends in the payload become spaces).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn append(&self, item: usize, payload: &str) -> Result<()> {
        let line = format!("R {item} {} E\n", payload.replace(['\n', '\r'], " "));
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(line.as_bytes())
            .and_then(|()| if self.durable { f.sync_data() } else { Ok(()) })
            .with_context(|| format!("part {}: cannot append", self.path.display()))
    }
}

/// The rows of a generic part's text and the length of its good prefix; a damaged line
/// followed by more lines is an error `(line number, message)`.
fn read_rows(text: &str) -> Result<(BTreeMap<usize, String>, usize), (usize, String)> {
    let mut rows = BTreeMap::new();
    let (mut offset, mut keep) = (0, 0);
    let mut bad: Option<(usize, String)> = None;
    for (k, line) in text.split_inclusive('\n').enumerate() {
        let start = offset;
        offset += line.len();
        if let Some(b) = bad.take() {
            return Err(b);
        }
        if k < 2 || line.starts_with('#') {
            keep = offset;
            continue;
        }
        let row = line
            .strip_suffix(" E\n")
            .and_then(|l| l.strip_prefix("R "))
            .and_then(|l| l.split_once(' '))
            .and_then(|(i, p)| Some((i.parse::<usize>().ok()?, p)));
        match row {
            Some((i, p)) => {
                rows.entry(i).or_insert_with(|| p.to_string());
                keep = offset;
            }
            None => {
                bad = Some((
                    k + 1,
                    "not a row 'R <item> <payload> E' (cut short?)".into(),
                ));
                keep = start;
            }
        }
    }
    Ok((rows, keep))
}

/// Appends a space and the bits of `v` in hexadecimal: exact, read back by [`parse_f64`].
pub fn push_f64(s: &mut String, v: f64) {
    let _ = write!(s, " {:x}", v.to_bits());
}

/// The `f64` whose bits [`push_f64`] wrote.
///
/// # Errors
/// `s` is not hexadecimal digits of 64 bits.
pub fn parse_f64(s: &str) -> Result<f64> {
    u64::from_str_radix(s, 16)
        .map(f64::from_bits)
        .map_err(|_| anyhow!("bad number '{s}' in a part"))
}

#[cfg(test)]
mod tests;
