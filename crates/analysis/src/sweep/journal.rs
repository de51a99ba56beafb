//! The journal of a sweep (module docs of [`crate::sweep`], "Resuming"): the
//! [`crate::journal`] file with one line per finished speed, headed by the magic word
//! [`MAGIC`] and the FNV-1a fingerprint of the configuration's identity. Floating-point values
//! are written as their IEEE-754 bits (hexadecimal), so a resumed sweep reads back exactly the
//! numbers it computed.

use std::fmt::Write as _;

use super::{GridFailure, GridOutcome, GridResult, Pass};
use crate::journal::{JournalFile, LineFault, Record, body, parse_bits, push_bits};
use crate::section::{ContactWord, Extremum, Return, ReturnStop};

/// The first word of a sweep journal; the version is that of its line format.
pub(super) const MAGIC: &str = "hunting-sweep-journal v2";

/// An append-only record of finished speeds (module docs).
pub type Journal<const N: usize> = JournalFile<GridResult<N>>;

impl<const N: usize> Record for GridResult<N> {
    type Key = (Pass, usize);
    const MAGIC: &'static str = MAGIC;
    const WHAT: &'static str = "sweep";

    fn key(&self) -> (Pass, usize) {
        (self.pass, self.index)
    }

    /// One journal line: `S pass index speed stop t_final final[N] count {ext t x[N] word}* E`,
    /// or `F pass index speed reason`; every `f64` as the hexadecimal digits of its bits
    /// ([`push_bits`]).
    fn format(&self) -> String {
        let mut s = String::with_capacity(64 + self.returns().len() * (N + 2) * 18);
        match &self.outcome {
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
                let _ = write!(s, "S {} {}", self.pass.name(), self.index);
                push_bits(&mut s, self.value);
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
            GridOutcome::Failed { failure } => {
                let msg: String = failure
                    .to_string()
                    .chars()
                    .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
                    .collect();
                let _ = write!(s, "F {} {}", self.pass.name(), self.index);
                push_bits(&mut s, self.value);
                let _ = writeln!(s, " {msg} E");
            }
        }
        s
    }

    /// Reads back a line of [`Record::format`].
    fn parse(line: &str) -> Result<Self, LineFault> {
        let mut tok = body(line)?.split(' ');
        let mut next = |what: &'static str| tok.next().ok_or(LineFault::Missing(what));
        let kind = next("record kind")?;
        let pass = Pass::parse(next("pass")?).ok_or(LineFault::Bad("pass"))?;
        let index: usize = next("index")?
            .parse()
            .map_err(|_| LineFault::Bad("index"))?;
        let speed = parse_bits(next("speed")?)?;
        let num = parse_bits;
        let outcome = match kind {
            "F" => {
                let rest: Vec<&str> = tok.collect();
                GridOutcome::Failed {
                    failure: GridFailure::Recorded(rest.join(" ")),
                }
            }
            "S" => {
                let stop = next("stop")?;
                let t_final = num(next("t_final")?)?;
                let stop = match stop {
                    "c" => ReturnStop::Complete,
                    "g" => ReturnStop::NoReturn { t: t_final },
                    _ => return Err(LineFault::Bad("stop")),
                };
                let mut final_state = [0.0; N];
                for v in &mut final_state {
                    *v = num(next("final state")?)?;
                }
                let count: usize = next("count")?
                    .parse()
                    .map_err(|_| LineFault::Bad("count"))?;
                // The count is read from the file: reserve no more than a typical speed needs.
                let mut returns = Vec::with_capacity(count.min(1 << 12));
                let mut counts = [0usize; 2];
                for _ in 0..count {
                    let ext =
                        Extremum::parse(next("extremum")?).ok_or(LineFault::Bad("extremum"))?;
                    let t = num(next("time")?)?;
                    let mut x = [0.0; N];
                    for v in &mut x {
                        *v = num(next("state")?)?;
                    }
                    let contacts: ContactWord = next("word")?.parse()?;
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
                    return Err(LineFault::Trailing);
                }
                GridOutcome::Done {
                    returns,
                    stop,
                    final_state,
                    t_final,
                }
            }
            _ => return Err(LineFault::Kind(kind.to_string())),
        };
        Ok(GridResult {
            pass,
            index,
            value: speed,
            outcome,
            attractor: None,
        })
    }
}

impl<const N: usize> JournalFile<GridResult<N>> {
    /// Results read back when the journal was opened (and absorbed), in file order.
    pub fn loaded(&self) -> &[GridResult<N>] {
        self.records()
    }

    /// Whether the speed `index` of `pass` is in the journal.
    pub fn has(&self, pass: Pass, index: usize) -> bool {
        self.get((pass, index)).is_some()
    }

    pub(super) fn find(&self, pass: Pass, index: usize) -> Option<&GridResult<N>> {
        self.get((pass, index))
    }
}
