//! The journal of a sweep (module docs of [`crate::sweep`], "Resuming"): an append-only text
//! file, one line per finished speed, headed by a magic word and the FNV-1a fingerprint of the
//! configuration's identity. Floating-point values are written as their IEEE-754 bits
//! (hexadecimal), so a resumed sweep reads back exactly the numbers it computed.

use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::{GridOutcome, GridResult, Pass, SweepError};
use crate::section::{ContactWord, Extremum, Return, ReturnStop};

/// The first word of a journal; the version is that of its line format.
const MAGIC_PREFIX: &str = "hunting-sweep-journal";
pub(super) const MAGIC: &str = "hunting-sweep-journal v2";

/// FNV-1a, 64 bits: the journal fingerprint of a configuration identity.
pub(super) fn fnv1a(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// An append-only record of finished speeds (module docs).
#[derive(Debug)]
pub struct Journal<const N: usize> {
    path: PathBuf,
    file: Mutex<File>,
    durable: bool,
    loaded: Vec<GridResult<N>>,
}

impl<const N: usize> Journal<N> {
    /// Opens the journal at `path` for a sweep whose results depend on `identity` (the
    /// configuration's [`super::SweepConfig::identity`] plus whatever else matters, e.g. the model
    /// parameters). An existing journal of the same identity is read back (a last line cut
    /// short is dropped); `restart` discards any existing journal. With `durable`, every line
    /// is `fsync`ed (survives a power cut, not only a killed process).
    ///
    /// # Errors
    /// The file cannot be created, read or written; it belongs to another identity; a line
    /// other than the last cannot be read back.
    pub fn open(
        path: impl AsRef<Path>,
        identity: &str,
        restart: bool,
        durable: bool,
    ) -> Result<Self, SweepError> {
        let path = path.as_ref().to_path_buf();
        let io = |action: &'static str| {
            let p = path.clone();
            move |source| SweepError::Io {
                path: p,
                action,
                source,
            }
        };
        let header = format!(
            "{MAGIC} {:016x}\n# {}\n",
            fnv1a(identity),
            identity.replace('\n', " ")
        );
        if restart || !path.exists() {
            let mut f = File::create(&path).map_err(io(
                "cannot create (does the folder exist and is it writable?)",
            ))?;
            f.write_all(header.as_bytes()).map_err(io("cannot write"))?;
            if durable {
                f.sync_data().map_err(io("cannot sync"))?;
            }
            return Ok(Self {
                path,
                file: Mutex::new(f),
                durable,
                loaded: Vec::new(),
            });
        }
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .map_err(io("cannot open for resuming"))?;
        let mut text = String::new();
        f.read_to_string(&mut text).map_err(io("cannot read"))?;
        let expected_first = header.lines().next().unwrap_or_default();
        let mut lines = text.split_inclusive('\n');
        match lines.next() {
            Some(l) if l.trim_end() == expected_first => {}
            Some(l) if l.starts_with(MAGIC) => return Err(SweepError::Mismatch { path }),
            Some(l) if l.starts_with(MAGIC_PREFIX) => {
                return Err(SweepError::Corrupt {
                    path,
                    line: 1,
                    message: format!(
                        "written in another journal format ({}, this version reads {MAGIC}); discard it (--restart)",
                        l.split(' ').take(2).collect::<Vec<_>>().join(" ")
                    ),
                });
            }
            _ => {
                return Err(SweepError::Corrupt {
                    path,
                    line: 1,
                    message: "not a sweep journal (bad header)".into(),
                });
            }
        }
        let mut offset = text.find('\n').map_or(text.len(), |i| i + 1);
        let mut loaded: Vec<GridResult<N>> = Vec::new();
        let mut keep = offset;
        let mut bad: Option<(usize, String)> = None;
        for (k, line) in lines.enumerate() {
            let lineno = k + 2;
            let start = offset;
            offset += line.len();
            if let Some((l, m)) = bad.take() {
                // A bad line followed by more lines is corruption, not a cut-short last line.
                return Err(SweepError::Corrupt {
                    path,
                    line: l,
                    message: m,
                });
            }
            if line.starts_with('#') {
                keep = offset;
                continue;
            }
            match parse_line::<N>(line) {
                Ok(mut r) => {
                    if !loaded
                        .iter()
                        .any(|o| o.pass == r.pass && o.index == r.index)
                    {
                        r.attractor = None;
                        loaded.push(r);
                    }
                    keep = offset;
                }
                Err(m) => {
                    bad = Some((lineno, m));
                    keep = start;
                }
            }
        }
        // Drop a cut-short last line, then append after the last good one.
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

    /// Results read back when the journal was opened.
    pub fn loaded(&self) -> &[GridResult<N>] {
        &self.loaded
    }

    /// Whether the speed `index` of `pass` is in the journal.
    pub fn has(&self, pass: Pass, index: usize) -> bool {
        self.find(pass, index).is_some()
    }

    /// Takes over the results read back by `other` (a journal of another shard of the same
    /// sweep), keeping this journal's where both hold a speed; `other`'s file is closed and
    /// left as it is. New speeds are still appended to this journal's file.
    pub fn absorb(&mut self, other: Self) {
        for r in other.loaded {
            if !self.has(r.pass, r.index) {
                self.loaded.push(r);
            }
        }
    }

    pub(super) fn find(&self, pass: Pass, index: usize) -> Option<&GridResult<N>> {
        self.loaded
            .iter()
            .find(|r| r.pass == pass && r.index == index)
    }

    /// Appends one finished speed.
    pub(super) fn append(&self, r: &GridResult<N>) -> Result<(), SweepError> {
        let line = format_line(r);
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        let io = |action: &'static str| {
            let p = self.path.clone();
            move |source| SweepError::Io {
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
    pub fn remove(self) -> Result<(), SweepError> {
        let Journal { path, file, .. } = self;
        drop(file);
        std::fs::remove_file(&path).map_err(|source| SweepError::Io {
            path,
            action: "cannot remove after completion",
            source,
        })
    }
}

/// One journal line: `S pass index speed stop t_final final[N] count {ext t x[N] word}* E`,
/// or `F pass index speed message`; every `f64` as the hexadecimal digits of its bits
/// ([`push_bits`]).
pub(super) fn format_line<const N: usize>(r: &GridResult<N>) -> String {
    let mut s = String::with_capacity(64 + r.returns().len() * (N + 2) * 18);
    match &r.outcome {
        GridOutcome::Done {
            returns,
            stop,
            final_state,
            t_final,
        } => {
            let stop = match stop {
                ReturnStop::Complete => 'c',
                ReturnStop::NoReturn { .. } => 'g',
            };
            let _ = write!(s, "S {} {}", r.pass.name(), r.index);
            push_bits(&mut s, r.value);
            let _ = write!(s, " {stop}");
            push_bits(&mut s, *t_final);
            for v in final_state {
                push_bits(&mut s, *v);
            }
            let _ = write!(s, " {}", returns.len());
            for q in returns {
                let _ = write!(s, " {}", q.extremum.name());
                push_bits(&mut s, q.t);
                for v in &q.x {
                    push_bits(&mut s, *v);
                }
                let _ = write!(s, " {}", q.contacts);
            }
            s.push_str(" E\n");
        }
        GridOutcome::Failed { message } => {
            let msg: String = message
                .chars()
                .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
                .collect();
            let _ = write!(s, "F {} {}", r.pass.name(), r.index);
            push_bits(&mut s, r.value);
            let _ = writeln!(s, " {msg} E");
        }
    }
    s
}

/// Appends a space and the bits of `v` in hexadecimal (without leading zeros), as `{:x}`
/// writes them but without the formatting machinery (a journal line has thousands).
pub(super) fn push_bits(s: &mut String, v: f64) {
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
pub(super) fn parse_bits(s: &str) -> Result<f64, String> {
    u64::from_str_radix(s, 16)
        .map(f64::from_bits)
        .map_err(|_| format!("bad number '{s}'"))
}

pub(super) fn parse_line<const N: usize>(line: &str) -> Result<GridResult<N>, String> {
    let Some(body) = line.strip_suffix('\n') else {
        return Err("cut short (no line end)".into());
    };
    let Some(body) = body.strip_suffix(" E") else {
        return Err("cut short (no end marker)".into());
    };
    let mut tok = body.split(' ');
    let mut next = |what: &str| tok.next().ok_or_else(|| format!("missing {what}"));
    let kind = next("record kind")?;
    let pass = Pass::parse(next("pass")?).ok_or("bad pass")?;
    let index: usize = next("index")?.parse().map_err(|_| "bad index")?;
    let speed = parse_bits(next("speed")?)?;
    let num = parse_bits;
    let outcome = match kind {
        "F" => {
            let rest: Vec<&str> = tok.collect();
            GridOutcome::Failed {
                message: rest.join(" "),
            }
        }
        "S" => {
            let stop = next("stop")?;
            let t_final = num(next("t_final")?)?;
            let stop = match stop {
                "c" => ReturnStop::Complete,
                "g" => ReturnStop::NoReturn { t: t_final },
                _ => return Err("bad stop".into()),
            };
            let mut final_state = [0.0; N];
            for v in &mut final_state {
                *v = num(next("final state")?)?;
            }
            let count: usize = next("count")?.parse().map_err(|_| "bad count")?;
            // The count is read from the file: reserve no more than a typical speed needs.
            let mut returns = Vec::with_capacity(count.min(1 << 12));
            let mut counts = [0usize; 2];
            for _ in 0..count {
                let ext = Extremum::parse(next("extremum")?).ok_or("bad extremum")?;
                let t = num(next("time")?)?;
                let mut x = [0.0; N];
                for v in &mut x {
                    *v = num(next("state")?)?;
                }
                let contacts: ContactWord = next("word")?.parse().map_err(|e| format!("{e}"))?;
                let k = usize::from(ext == Extremum::Minimum);
                returns.push(Return {
                    index: counts[k],
                    extremum: ext,
                    t,
                    x,
                    contacts,
                });
                counts[k] += 1;
            }
            if tok.next().is_some() {
                return Err("trailing data".into());
            }
            GridOutcome::Done {
                returns,
                stop,
                final_state,
                t_final,
            }
        }
        _ => return Err(format!("unknown record kind '{kind}'")),
    };
    Ok(GridResult {
        pass,
        index,
        value: speed,
        outcome,
        attractor: None,
    })
}
