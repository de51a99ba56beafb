//! The journal of a stability map (module docs of [`crate::stability_map`]): the
//! [`crate::journal`] file with one line per finished cell, headed by the magic word and the
//! FNV-1a fingerprint of the configuration's identity. Each line is `C i j V p | end | end E`,
//! an end being `class amplitude period returns_per_period reason` with every `f64` as the
//! hexadecimal digits of its IEEE-754 bits, so a resumed map reads back exactly the numbers
//! it computed.

use std::fmt::Write as _;

use super::{CellClass, CellEnd, CellFailure, MapCell};
use crate::journal::{JournalFile, LineFault, Record, body, parse_bits, push_bits};

/// An append-only record of finished cells (module docs).
pub type MapJournal = JournalFile<MapCell>;

impl Record for MapCell {
    type Key = (usize, usize);
    const MAGIC: &'static str = "hunting-map-journal v1";
    const WHAT: &'static str = "map";

    fn key(&self) -> (usize, usize) {
        (self.i, self.j)
    }

    /// One journal line (module docs).
    fn format(&self) -> String {
        let mut s = format!("C {} {}", self.i, self.j);
        push_bits(&mut s, self.speed);
        push_bits(&mut s, self.value);
        let _ = write!(s, " {}", u8::from(self.bistable));
        for e in &self.ends {
            let _ = write!(s, " | {}", e.class.code());
            push_bits(&mut s, e.amplitude);
            push_bits(&mut s, e.period);
            let _ = write!(s, " {}", e.returns_per_period);
            if let Some(failure) = &e.failure {
                let _ = write!(s, " {failure}");
            }
        }
        s.push_str(" E\n");
        s
    }

    /// Reads back a line of [`Record::format`].
    fn parse(line: &str) -> Result<Self, LineFault> {
        let mut parts = body(line)?.split(" | ");
        let head = parts.next().ok_or(LineFault::Empty)?;
        let mut tok = head.split(' ');
        let mut next = |what: &'static str| tok.next().ok_or(LineFault::Missing(what));
        let kind = next("record kind")?;
        if kind != "C" {
            return Err(LineFault::Kind(kind.to_string()));
        }
        let i = next("speed index")?
            .parse()
            .map_err(|_| LineFault::Bad("speed index"))?;
        let j = next("parameter index")?
            .parse()
            .map_err(|_| LineFault::Bad("parameter index"))?;
        let speed = parse_bits(next("speed")?)?;
        let value = parse_bits(next("value")?)?;
        let bistable = next("bistable flag")? == "1";
        let a = parse_end(parts.next().ok_or(LineFault::Missing("first end"))?)?;
        let b = parse_end(parts.next().ok_or(LineFault::Missing("second end"))?)?;
        if parts.next().is_some() {
            return Err(LineFault::Trailing);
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
}

impl JournalFile<MapCell> {
    /// Number of cells read back when the journal was opened (and absorbed).
    pub fn loaded(&self) -> usize {
        self.records().len()
    }

    /// Whether cell `(i, j)` is in the journal.
    pub fn has(&self, i: usize, j: usize) -> bool {
        self.get((i, j)).is_some()
    }

    pub(super) fn find(&self, i: usize, j: usize) -> Option<&MapCell> {
        self.get((i, j))
    }
}

fn parse_end(text: &str) -> Result<CellEnd, LineFault> {
    let mut tok = text.trim().splitn(5, ' ');
    let mut next = |what: &'static str| tok.next().ok_or(LineFault::Missing(what));
    let class = CellClass::from_code(next("class")?).ok_or(LineFault::Bad("class"))?;
    let amplitude = parse_bits(next("amplitude")?)?;
    let period = parse_bits(next("period")?)?;
    let returns_per_period = next("returns per period")?
        .parse()
        .map_err(|_| LineFault::Bad("returns per period"))?;
    let failure = tok
        .next()
        .filter(|t| !t.is_empty())
        .map(|t| CellFailure::Recorded(t.to_string()));
    Ok(CellEnd {
        class,
        amplitude,
        period,
        returns_per_period,
        failure,
    })
}
