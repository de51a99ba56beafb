//! The journal of a stability map (module docs of [`crate::stability_map`]): an append-only
//! text file, one line per finished cell, headed by a magic word and the FNV-1a fingerprint of
//! the configuration's identity (the format ideas of the sweep's journal). Each line is
//! `C i j V p | end | end E`, an end being `class amplitude period returns_per_period message`
//! with every `f64` as the hexadecimal digits of its IEEE-754 bits, so a resumed map reads back
//! exactly the numbers it computed.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::{CellClass, CellEnd, MapCell};

/// The first words of a map journal; the version is that of its line format.
const MAGIC: &str = "hunting-map-journal v1";

/// Failures of a [`MapJournal`].
#[derive(Debug, thiserror::Error)]
pub enum MapJournalError {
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
        "journal {path} was written by a map with other arguments or parameters; rerun with those, or discard it (--restart)"
    )]
    Mismatch {
        /// The journal file.
        path: PathBuf,
    },
    /// A line other than the last could not be read back.
    #[error("journal {path}, line {line}: {message}")]
    Corrupt {
        /// The journal file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// FNV-1a, 64 bits: the fingerprint of a configuration identity.
fn fnv1a(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The cells of a journal by their grid indices `(i, j)`.
type Cells = HashMap<(usize, usize), MapCell>;

/// An append-only record of finished cells (module docs).
#[derive(Debug)]
pub struct MapJournal {
    path: PathBuf,
    file: Mutex<File>,
    durable: bool,
    loaded: Cells,
}

impl MapJournal {
    /// Opens the journal at `path` for a map whose cells depend on `identity` (the
    /// configuration's [`super::MapConfig::identity`] plus whatever else matters, e.g. the model
    /// parameters). An existing journal of the same identity is read back (a last line cut
    /// short is dropped and truncated away); `restart` discards any existing journal. With
    /// `durable`, every line is `fsync`ed.
    ///
    /// # Errors
    /// The file cannot be created, read or written; it belongs to another identity; a line
    /// other than the last cannot be read back.
    pub fn open(
        path: impl AsRef<Path>,
        identity: &str,
        restart: bool,
        durable: bool,
    ) -> Result<Self, MapJournalError> {
        let path = path.as_ref().to_path_buf();
        let io = |action: &'static str| {
            let p = path.clone();
            move |source| MapJournalError::Io {
                path: p,
                action,
                source,
            }
        };
        let first = format!("{MAGIC} {:016x}", fnv1a(identity));
        if restart || !path.exists() {
            let mut f = File::create(&path).map_err(io(
                "cannot create (does the folder exist and is it writable?)",
            ))?;
            let header = format!("{first}\n# {}\n", identity.replace('\n', " "));
            f.write_all(header.as_bytes()).map_err(io("cannot write"))?;
            return Ok(Self {
                path,
                file: Mutex::new(f),
                durable,
                loaded: HashMap::new(),
            });
        }
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .map_err(io("cannot open"))?;
        let mut text = String::new();
        f.read_to_string(&mut text)
            .map_err(io("cannot read (not a text file?)"))?;
        let (loaded, keep) = read_lines(&path, &text, &first)?;
        f.set_len(keep as u64)
            .map_err(io("cannot truncate a cut-short last line"))?;
        f.seek(SeekFrom::End(0)).map_err(io("cannot seek"))?;
        Ok(Self {
            path,
            file: Mutex::new(f),
            durable,
            loaded,
        })
    }

    /// The journal's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Number of cells read back when the journal was opened.
    pub fn loaded(&self) -> usize {
        self.loaded.len()
    }

    /// Whether cell `(i, j)` is in the journal.
    pub fn has(&self, i: usize, j: usize) -> bool {
        self.loaded.contains_key(&(i, j))
    }

    /// Takes over the cells read back by `other` (a journal of another shard of the same map),
    /// keeping this journal's where both hold a cell; `other`'s file is closed and left as it
    /// is. New cells are still appended to this journal's file.
    pub fn absorb(&mut self, other: Self) {
        for (k, c) in other.loaded {
            self.loaded.entry(k).or_insert(c);
        }
    }

    pub(super) fn find(&self, i: usize, j: usize) -> Option<&MapCell> {
        self.loaded.get(&(i, j))
    }

    /// Appends one finished cell.
    pub(super) fn append(&self, c: &MapCell) -> Result<(), MapJournalError> {
        let line = format_line(c);
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        let io = |action: &'static str| {
            let p = self.path.clone();
            move |source| MapJournalError::Io {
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
    pub fn remove(self) -> Result<(), MapJournalError> {
        let MapJournal { path, file, .. } = self;
        drop(file);
        std::fs::remove_file(&path).map_err(|source| MapJournalError::Io {
            path,
            action: "cannot remove after completion",
            source,
        })
    }
}

/// The cells of a journal's text and the length of its good prefix (a bad last line is cut).
fn read_lines(path: &Path, text: &str, first: &str) -> Result<(Cells, usize), MapJournalError> {
    let mut lines = text.split_inclusive('\n');
    match lines.next() {
        Some(l) if l.trim_end() == first => {}
        Some(l) if l.starts_with(MAGIC) => {
            return Err(MapJournalError::Mismatch {
                path: path.to_path_buf(),
            });
        }
        _ => {
            return Err(MapJournalError::Corrupt {
                path: path.to_path_buf(),
                line: 1,
                message: format!("not a map journal (the first line is not '{MAGIC} ...')"),
            });
        }
    }
    let mut offset = text.find('\n').map_or(text.len(), |i| i + 1);
    let mut keep = offset;
    let mut loaded = HashMap::new();
    let mut bad: Option<(usize, String)> = None;
    for (k, line) in lines.enumerate() {
        let start = offset;
        offset += line.len();
        if let Some((l, m)) = bad.take() {
            return Err(MapJournalError::Corrupt {
                path: path.to_path_buf(),
                line: l,
                message: m,
            });
        }
        if line.starts_with('#') {
            keep = offset;
            continue;
        }
        match parse_line(line) {
            Ok(c) => {
                loaded.entry((c.i, c.j)).or_insert(c);
                keep = offset;
            }
            Err(m) => {
                bad = Some((k + 2, m));
                keep = start;
            }
        }
    }
    Ok((loaded, keep))
}

fn push_bits(s: &mut String, v: f64) {
    let _ = write!(s, " {:x}", v.to_bits());
}

fn parse_bits(s: &str) -> Result<f64, String> {
    u64::from_str_radix(s, 16)
        .map(f64::from_bits)
        .map_err(|_| format!("bad number '{s}'"))
}

/// One journal line (module docs).
pub(super) fn format_line(c: &MapCell) -> String {
    let mut s = format!("C {} {}", c.i, c.j);
    push_bits(&mut s, c.speed);
    push_bits(&mut s, c.value);
    let _ = write!(s, " {}", u8::from(c.bistable));
    for e in &c.ends {
        let _ = write!(s, " | {}", e.class.code());
        push_bits(&mut s, e.amplitude);
        push_bits(&mut s, e.period);
        let _ = write!(s, " {}", e.returns_per_period);
        if !e.message.is_empty() {
            let _ = write!(s, " {}", e.message);
        }
    }
    s.push_str(" E\n");
    s
}

fn parse_end(text: &str) -> Result<CellEnd, String> {
    let mut tok = text.trim().splitn(5, ' ');
    let mut next = |what: &str| tok.next().ok_or_else(|| format!("missing {what}"));
    let class = CellClass::from_code(next("class")?).ok_or("bad class")?;
    let amplitude = parse_bits(next("amplitude")?)?;
    let period = parse_bits(next("period")?)?;
    let returns_per_period = next("returns per period")?
        .parse()
        .map_err(|_| "bad returns per period")?;
    let message = tok.next().unwrap_or_default().to_string();
    Ok(CellEnd {
        class,
        amplitude,
        period,
        returns_per_period,
        message,
    })
}

/// Reads back a line of [`format_line`].
pub(super) fn parse_line(line: &str) -> Result<MapCell, String> {
    let body = line
        .strip_suffix('\n')
        .ok_or("cut short (no line end)")?
        .strip_suffix(" E")
        .ok_or("cut short (no end marker)")?;
    let mut parts = body.split(" | ");
    let head = parts.next().ok_or("empty line")?;
    let mut tok = head.split(' ');
    let mut next = |what: &str| tok.next().ok_or_else(|| format!("missing {what}"));
    if next("record kind")? != "C" {
        return Err("unknown record kind".into());
    }
    let i = next("speed index")?
        .parse()
        .map_err(|_| "bad speed index")?;
    let j = next("parameter index")?
        .parse()
        .map_err(|_| "bad parameter index")?;
    let speed = parse_bits(next("speed")?)?;
    let value = parse_bits(next("value")?)?;
    let bistable = next("bistable flag")? == "1";
    let a = parse_end(parts.next().ok_or("missing first end")?)?;
    let b = parse_end(parts.next().ok_or("missing second end")?)?;
    if parts.next().is_some() {
        return Err("trailing data".into());
    }
    Ok(MapCell {
        i,
        j,
        speed,
        value,
        ends: [a, b],
        bistable,
    })
}
