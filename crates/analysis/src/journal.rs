//! Append-only journals of finished work items: the speeds of a sweep ([`crate::sweep`]) and
//! the cells of a stability map ([`crate::stability_map`]), one [`JournalFile`] generic over
//! the [`Record`] it holds.
//!
//! A journal is a text file: a first line `MAGIC fingerprint`, where `MAGIC` names the kind
//! of journal and the version of its line format and the fingerprint is the FNV-1a hash
//! (64 bits) of the configuration's identity, a comment line `# identity`, then one line per
//! finished item, appended (and `fsync`ed when asked) as soon as the item is done. Every
//! `f64` is written as the hexadecimal digits of its IEEE-754 bits ([`push_bits`]), so a
//! resumed computation reads back exactly the numbers it computed. A last line cut short by a
//! kill lacks its end marker and is dropped (truncated away, the next item appended after the
//! last good line); a bad line followed by more lines is corruption ([`JournalError::Corrupt`]);
//! a journal of another identity is refused ([`JournalError::Mismatch`]).

use std::collections::HashMap;
use std::fmt::Debug;
use std::fs::{File, OpenOptions};
use std::hash::Hash;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::section::ParseContactWordError;

/// One finished item of a journal: its key, its line and how the line is read back.
pub trait Record: Sized {
    /// What identifies an item (the first record of a key read back is kept).
    type Key: Copy + Eq + Hash + Debug;
    /// The first word of the journal and the version of its line format, e.g.
    /// `hunting-sweep-journal v2`.
    const MAGIC: &'static str;
    /// What computation writes the journal (`sweep`, `map`), for the messages.
    const WHAT: &'static str;

    /// The item's key.
    fn key(&self) -> Self::Key;

    /// The item's line, ending in ` E\n` (the end marker that tells a complete line).
    fn format(&self) -> String;

    /// Reads back a line of [`Record::format`] (with its line end).
    ///
    /// # Errors
    /// What is wrong with the line.
    fn parse(line: &str) -> Result<Self, LineFault>;
}

/// What is wrong with a journal line.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LineFault {
    /// The line has no line end (the last line, cut short by a kill).
    #[error("cut short (no line end)")]
    NoLineEnd,
    /// The line lacks its end marker ` E`.
    #[error("cut short (no end marker)")]
    NoEndMarker,
    /// The line is empty.
    #[error("empty line")]
    Empty,
    /// A field is missing.
    #[error("missing {0}")]
    Missing(&'static str),
    /// A field cannot be read.
    #[error("bad {0}")]
    Bad(&'static str),
    /// A number is not the hexadecimal digits of the bits of an `f64`.
    #[error("bad number '{0}'")]
    Number(String),
    /// A contact word cannot be read.
    #[error(transparent)]
    ContactWord(#[from] ParseContactWordError),
    /// More fields than the record has.
    #[error("trailing data")]
    Trailing,
    /// The first field is not a known record kind.
    #[error("unknown record kind '{0}'")]
    Kind(String),
    /// The journal was written in another version of the line format.
    #[error(
        "written in another journal format ({found}, this version reads {reads}); discard it (--restart)"
    )]
    OtherFormat {
        /// The first two words of the journal.
        found: String,
        /// The magic word this version reads.
        reads: &'static str,
    },
    /// The first line is not a journal header.
    #[error("not a {what} journal (the first line is not '{magic} ...')")]
    NotAJournal {
        /// The kind of journal expected ([`Record::WHAT`]).
        what: &'static str,
        /// Its magic word ([`Record::MAGIC`]).
        magic: &'static str,
    },
}

/// Failures of a [`JournalFile`].
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// The journal could not be read or written.
    #[error("journal {path}: {action}")]
    Io {
        /// The journal file.
        path: PathBuf,
        /// What was being done.
        action: &'static str,
        /// The cause.
        source: std::io::Error,
    },
    /// The journal belongs to another configuration.
    #[error(
        "journal {path} was written by a {what} with other arguments or parameters; rerun with those, or discard it (--restart)"
    )]
    Mismatch {
        /// The journal file.
        path: PathBuf,
        /// The computation ([`Record::WHAT`]).
        what: &'static str,
    },
    /// A line other than the last could not be read back.
    #[error("journal {path}, line {line}: {fault}")]
    Corrupt {
        /// The journal file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        fault: LineFault,
    },
}

/// FNV-1a, 64 bits: the journal fingerprint of a configuration identity.
pub(crate) fn fnv1a(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Appends a space and the bits of `v` in hexadecimal (without leading zeros, as `{:x}`
/// writes them) without the formatting machinery (a sweep's journal line has thousands).
pub(crate) fn push_bits(s: &mut String, v: f64) {
    const HEX: &[u8; 16] = b"0123456789abcdef";
    let bits = v.to_bits();
    let digits = (64 - bits.leading_zeros()).div_ceil(4).max(1) as usize;
    let mut text = [b' '; 17];
    for k in 0..digits {
        text[digits - k] = HEX[((bits >> (4 * k)) & 0xf) as usize];
    }
    // ASCII by construction.
    s.push_str(std::str::from_utf8(&text[..=digits]).unwrap_or_default());
}

/// The `f64` whose bits [`push_bits`] wrote.
pub(crate) fn parse_bits(s: &str) -> Result<f64, LineFault> {
    u64::from_str_radix(s, 16)
        .map(f64::from_bits)
        .map_err(|_| LineFault::Number(s.to_string()))
}

/// The body of a journal line: without its line end and its end marker.
pub(crate) fn body(line: &str) -> Result<&str, LineFault> {
    line.strip_suffix('\n')
        .ok_or(LineFault::NoLineEnd)?
        .strip_suffix(" E")
        .ok_or(LineFault::NoEndMarker)
}

/// An append-only record of finished items (module docs).
#[derive(Debug)]
pub struct JournalFile<R: Record> {
    path: PathBuf,
    file: Mutex<File>,
    durable: bool,
    loaded: Vec<R>,
    index: HashMap<R::Key, usize>,
}

impl<R: Record> JournalFile<R> {
    /// Opens the journal at `path` for a computation whose results depend on `identity` (the
    /// configuration's identity plus whatever else matters, e.g. the model parameters). An
    /// existing journal of the same identity is read back (a last line cut short is dropped
    /// and truncated away); `restart` discards any existing journal. With `durable`, every
    /// line is `fsync`ed (survives a power cut, not only a killed process).
    ///
    /// # Errors
    /// The file cannot be created, read or written; it belongs to another identity; a line
    /// other than the last cannot be read back.
    pub fn open(
        path: impl AsRef<Path>,
        identity: &str,
        restart: bool,
        durable: bool,
    ) -> Result<Self, JournalError> {
        let path = path.as_ref().to_path_buf();
        let io = |action: &'static str| {
            let p = path.clone();
            move |source| JournalError::Io {
                path: p,
                action,
                source,
            }
        };
        let first = format!("{} {:016x}", R::MAGIC, fnv1a(identity));
        if restart || !path.exists() {
            let mut f = File::create(&path).map_err(io(
                "cannot create (does the folder exist and is it writable?)",
            ))?;
            let header = format!("{first}\n# {}\n", identity.replace('\n', " "));
            f.write_all(header.as_bytes()).map_err(io("cannot write"))?;
            if durable {
                f.sync_data().map_err(io("cannot sync"))?;
            }
            return Ok(Self::with(path, f, durable, Vec::new()));
        }
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .map_err(io("cannot open for resuming"))?;
        let mut text = String::new();
        f.read_to_string(&mut text)
            .map_err(io("cannot read (not a text file?)"))?;
        let (loaded, keep) = read_lines::<R>(&path, &text, &first)?;
        f.set_len(keep as u64)
            .map_err(io("cannot truncate a cut-short last line"))?;
        f.seek(SeekFrom::End(0)).map_err(io("cannot seek"))?;
        Ok(Self::with(path, f, durable, loaded))
    }

    fn with(path: PathBuf, file: File, durable: bool, records: Vec<R>) -> Self {
        let mut journal = Self {
            path,
            file: Mutex::new(file),
            durable,
            loaded: Vec::new(),
            index: HashMap::new(),
        };
        for r in records {
            journal.insert(r);
        }
        journal
    }

    /// Keeps `r` unless an item of its key is held already.
    fn insert(&mut self, r: R) {
        let k = r.key();
        if !self.index.contains_key(&k) {
            self.index.insert(k, self.loaded.len());
            self.loaded.push(r);
        }
    }

    /// The journal's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The items read back when the journal was opened (and absorbed), in file order.
    pub fn records(&self) -> &[R] {
        &self.loaded
    }

    /// The item of `key` read back, if any.
    pub fn get(&self, key: R::Key) -> Option<&R> {
        self.index.get(&key).map(|&k| &self.loaded[k])
    }

    /// Takes over the items read back by `other` (a journal of another shard of the same
    /// computation), keeping this journal's where both hold an item; `other`'s file is
    /// closed and left as it is. New items are still appended to this journal's file.
    pub fn absorb(&mut self, other: Self) {
        for r in other.loaded {
            self.insert(r);
        }
    }

    /// Appends one finished item.
    ///
    /// # Errors
    /// The line cannot be written (or synced).
    pub(crate) fn append(&self, r: &R) -> Result<(), JournalError> {
        let line = r.format();
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        let io = |action: &'static str| {
            let p = self.path.clone();
            move |source| JournalError::Io {
                path: p,
                action,
                source,
            }
        };
        f.write_all(line.as_bytes()).map_err(io("cannot append"))?;
        if self.durable {
            f.sync_data().map_err(io("cannot sync"))?;
        }
        Ok(())
    }

    /// Deletes the journal file (after the final outputs have been written).
    ///
    /// # Errors
    /// The file cannot be removed.
    pub fn remove(self) -> Result<(), JournalError> {
        let JournalFile { path, file, .. } = self;
        drop(file);
        std::fs::remove_file(&path).map_err(|source| JournalError::Io {
            path,
            action: "cannot remove after completion",
            source,
        })
    }
}

/// Checks the first line of a journal against the expected `first` (magic and fingerprint).
fn check_header<R: Record>(
    path: &Path,
    line: Option<&str>,
    first: &str,
) -> Result<(), JournalError> {
    let corrupt = |fault| JournalError::Corrupt {
        path: path.to_path_buf(),
        line: 1,
        fault,
    };
    let family = R::MAGIC.rsplit_once(' ').map_or(R::MAGIC, |(f, _)| f);
    match line {
        Some(l) if l.trim_end() == first => Ok(()),
        Some(l) if l.starts_with(R::MAGIC) => Err(JournalError::Mismatch {
            path: path.to_path_buf(),
            what: R::WHAT,
        }),
        Some(l) if l.starts_with(family) => Err(corrupt(LineFault::OtherFormat {
            found: l.split(' ').take(2).collect::<Vec<_>>().join(" "),
            reads: R::MAGIC,
        })),
        _ => Err(corrupt(LineFault::NotAJournal {
            what: R::WHAT,
            magic: R::MAGIC,
        })),
    }
}

/// The items of a journal's text (after the header `first`) and the length of its good
/// prefix (a bad last line is cut).
fn read_lines<R: Record>(
    path: &Path,
    text: &str,
    first: &str,
) -> Result<(Vec<R>, usize), JournalError> {
    let mut lines = text.split_inclusive('\n');
    check_header::<R>(path, lines.next(), first)?;
    let mut offset = text.find('\n').map_or(text.len(), |i| i + 1);
    let mut keep = offset;
    let mut loaded = Vec::new();
    let mut bad: Option<(usize, LineFault)> = None;
    for (k, line) in lines.enumerate() {
        let start = offset;
        offset += line.len();
        if let Some((line, fault)) = bad.take() {
            // A bad line followed by more lines is corruption, not a cut-short last line.
            return Err(JournalError::Corrupt {
                path: path.to_path_buf(),
                line,
                fault,
            });
        }
        if line.starts_with('#') {
            keep = offset;
            continue;
        }
        match R::parse(line) {
            Ok(r) => {
                loaded.push(r);
                keep = offset;
            }
            Err(fault) => {
                bad = Some((k + 2, fault));
                keep = start;
            }
        }
    }
    Ok((loaded, keep))
}
