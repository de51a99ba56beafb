//! The parts of a study (`crate::shard`): a generic part `<DIR>.part-K-of-N` whose rows are
//! the study's own CSV lines ([`format_row`]: numbers in their shortest round-trip form, so
//! they read back exactly), keyed by design index. The inputs' identity is the spec's
//! fingerprint (the spec after the model's checks) and the program version: a part of
//! another spec is neither resumed nor merged.

use anyhow::{Result, anyhow, bail};
use hunting_analysis::study::rows::{Row, format_row, parse_row};
use hunting_analysis::study::spec::StudySpec;

use crate::shard::{PartFile, PartHeader, ShardSpec};

/// The identity of a study's inputs.
pub fn identity(spec: &StudySpec) -> String {
    format!(
        "study spec {} hunting {}",
        spec.fingerprint(),
        env!("CARGO_PKG_VERSION")
    )
}

/// The header of `shard`'s part beside `out`.
pub fn header(spec: &StudySpec, shard: ShardSpec, out: &std::path::Path) -> PartHeader {
    PartHeader::for_run("study", &identity(spec), shard, spec.evaluations(), out)
}

/// The rows of an open part.
pub fn rows_of(part: &PartFile, spec: &StudySpec) -> Result<Vec<Row>> {
    part.rows()
        .iter()
        .map(|(&i, text)| {
            let r = parse_row(text, spec, i)
                .map_err(|e| anyhow!("part {}: {e}", part.path().display()))?;
            if r.index != i {
                bail!(
                    "part {}: item {i} holds the row of index {}",
                    part.path().display(),
                    r.index
                );
            }
            Ok(r)
        })
        .collect()
}

/// Appends `row` to `part`.
pub fn append(part: &PartFile, row: &Row) -> Result<()> {
    part.append(row.index, &format_row(row))
}

/// The rows of the complete set `parts` (checked by `crate::shard::check_parts`): every part
/// of this spec, each complete.
///
/// # Errors
/// A part of other inputs, an incomplete part (named, with its first missing item), a row
/// that does not read.
pub fn merged_rows(parts: &[PartHeader], spec: &StudySpec) -> Result<Vec<Row>> {
    let id = identity(spec);
    let n = spec.evaluations();
    let mut rows = Vec::with_capacity(n);
    for p in parts {
        if p.inputs != id || p.items != n {
            bail!(
                "the inputs of {} differ from this study's (the spec or the program changed since the shards ran?); rerun the shards",
                p.path.display()
            );
        }
        let part = PartFile::open(p, false, false)?;
        let missing: Vec<usize> = (0..n)
            .filter(|&i| p.shard.owns(i) && !part.rows().contains_key(&i))
            .collect();
        if !missing.is_empty() {
            return Err(p.incomplete(&missing));
        }
        rows.extend(
            rows_of(&part, spec)?
                .into_iter()
                .filter(|r| p.shard.owns(r.index)),
        );
    }
    Ok(rows)
}
