//! The rows of a study: one per design point, with its parameters, its quantities, its
//! status and the reason of a failure, written as CSV whose numbers read back exactly.
//!
//! Columns: `index,block,<parameters>,<quantities>,status,reason`. A number is written in
//! Rust's shortest round-trip form (`{:e}`: the shortest digits that parse back to the same
//! double), a missing one as an empty field; `status` is `ok` or `failed`; `reason` is last,
//! so it may hold commas (line breaks become spaces). Rows are independent of each other and
//! of their order in a file: a part of the work (a shard) writes its own rows, in any order,
//! and the whole study is a function of the set of rows alone.

use std::fmt::Write as _;

use super::StudyError;
use super::design::Block;
use super::spec::StudySpec;

/// Whether a sample was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Every quantity computed.
    Ok,
    /// The computation failed (see the reason).
    Failed,
}

/// One computed design point.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Index of the point in the design.
    pub index: usize,
    /// Its block.
    pub block: Block,
    /// The parameter values.
    pub x: Vec<f64>,
    /// The quantities, in the order of the spec (NaN where not computed).
    pub values: Vec<f64>,
    /// Whether it was computed.
    pub status: Status,
    /// Why it failed, or a remark on a computed sample (empty when there is none).
    pub reason: String,
}

/// The header line of the rows of `spec` (without a line break).
pub fn header(spec: &StudySpec) -> String {
    let mut h = String::from("index,block");
    for n in spec.names() {
        h.push(',');
        h.push_str(n);
    }
    for q in &spec.quantities {
        h.push(',');
        h.push_str(q.name());
    }
    h.push_str(",status,reason");
    h
}

fn number(out: &mut String, v: f64) {
    out.push(',');
    if !v.is_nan() {
        let _ = write!(out, "{v:e}");
    }
}

/// One row as a CSV line (without a line break).
pub fn format_row(row: &Row) -> String {
    let mut s = format!("{},{}", row.index, row.block.label());
    row.x
        .iter()
        .chain(&row.values)
        .for_each(|&v| number(&mut s, v));
    s.push_str(match row.status {
        Status::Ok => ",ok,",
        Status::Failed => ",failed,",
    });
    s.push_str(&row.reason.replace(['\n', '\r'], " "));
    s
}

/// What is wrong with a line of the rows ([`StudyError::Rows`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RowFault {
    /// Another number of columns than the study's.
    #[error("{found} columns, expected {expected}")]
    Columns {
        /// Columns found.
        found: usize,
        /// Columns of the study.
        expected: usize,
    },
    /// The index is not a number.
    #[error("index '{0}' is not a number")]
    Index(String),
    /// The index lies outside the design.
    #[error("index {index} is outside the design (0..{evaluations})")]
    OutsideDesign {
        /// The index.
        index: usize,
        /// The design's number of points.
        evaluations: usize,
    },
    /// The block is not a block of the design.
    #[error("unknown block '{0}'")]
    Block(String),
    /// A value is not a number.
    #[error("'{0}' is not a number")]
    Number(String),
    /// The status is neither `ok` nor `failed`.
    #[error("status '{0}' is neither ok nor failed")]
    Status(String),
    /// The header is not this study's.
    #[error("header '{found}' is not this study's '{expected}'")]
    Header {
        /// The header found.
        found: String,
        /// This study's header.
        expected: String,
    },
}

fn bad(line: usize, fault: RowFault) -> StudyError {
    StudyError::Rows { line, fault }
}

/// Reads one row of `spec` from a CSV line (`line`: its number, for the error).
///
/// # Errors
/// [`StudyError::Rows`] for a wrong number of columns, a number that does not parse, an
/// unknown block or status, or an index outside the design.
pub fn parse_row(text: &str, spec: &StudySpec, line: usize) -> Result<Row, StudyError> {
    let (d, q) = (spec.parameters.len(), spec.quantities.len());
    let fields: Vec<&str> = text.splitn(d + q + 4, ',').collect();
    if fields.len() != d + q + 4 {
        return Err(bad(
            line,
            RowFault::Columns {
                found: fields.len(),
                expected: d + q + 4,
            },
        ));
    }
    let index: usize = fields[0]
        .parse()
        .map_err(|_| bad(line, RowFault::Index(fields[0].to_string())))?;
    if index >= spec.evaluations() {
        return Err(bad(
            line,
            RowFault::OutsideDesign {
                index,
                evaluations: spec.evaluations(),
            },
        ));
    }
    let block =
        Block::parse(fields[1]).ok_or_else(|| bad(line, RowFault::Block(fields[1].to_string())))?;
    let num = |s: &str| -> Result<f64, StudyError> {
        if s.is_empty() {
            Ok(f64::NAN)
        } else {
            s.parse()
                .map_err(|_| bad(line, RowFault::Number(s.to_string())))
        }
    };
    let nums = fields[2..2 + d + q]
        .iter()
        .map(|s| num(s))
        .collect::<Result<Vec<_>, _>>()?;
    let status = match fields[2 + d + q] {
        "ok" => Status::Ok,
        "failed" => Status::Failed,
        s => return Err(bad(line, RowFault::Status(s.to_string()))),
    };
    Ok(Row {
        index,
        block,
        x: nums[..d].to_vec(),
        values: nums[d..].to_vec(),
        status,
        reason: fields[3 + d + q].to_string(),
    })
}

/// The rows of a CSV text: the header must be that of `spec`; lines starting with `#` are
/// comments; an incomplete last line (a run killed while writing) is dropped when
/// `tolerate_torn_tail`.
///
/// # Errors
/// A wrong header or a bad row ([`StudyError::Rows`]).
pub fn parse_rows(
    text: &str,
    spec: &StudySpec,
    tolerate_torn_tail: bool,
) -> Result<Vec<Row>, StudyError> {
    let want = header(spec);
    let mut rows = Vec::new();
    let mut seen_header = false;
    let torn = !text.is_empty() && !text.ends_with('\n');
    let lines: Vec<&str> = text.lines().collect();
    for (k, l) in lines.iter().enumerate() {
        if l.starts_with('#') || l.is_empty() {
            continue;
        }
        if !seen_header {
            if *l != want {
                return Err(bad(
                    k + 1,
                    RowFault::Header {
                        found: l.to_string(),
                        expected: want,
                    },
                ));
            }
            seen_header = true;
            continue;
        }
        if torn && tolerate_torn_tail && k + 1 == lines.len() {
            break;
        }
        rows.push(parse_row(l, spec, k + 1)?);
    }
    Ok(rows)
}

/// The CSV text of `rows` (header first, each row on its own line).
pub fn rows_csv(spec: &StudySpec, rows: &[Row]) -> String {
    let mut s = header(spec);
    s.push('\n');
    for r in rows {
        s.push_str(&format_row(r));
        s.push('\n');
    }
    s
}
