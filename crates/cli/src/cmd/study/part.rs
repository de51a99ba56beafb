//! The part files of a study: `<DIR>.part-K-of-N`, a comment line naming the part and the
//! spec's fingerprint, the rows' header, then one row per line in the order they finished.
//! A part is resumed (its rows kept, a torn last line dropped) unless `--restart`; a part of
//! another spec or another split is refused.

use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use hunting_analysis::study::rows::{Row, format_row, header, parse_rows};
use hunting_analysis::study::spec::StudySpec;

/// Shard `index` (1-based) of `count`: it owns the design indices `i % count == index - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// K, from 1.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// Whether design index `item` belongs to this shard.
    pub fn owns(self, item: usize) -> bool {
        item % self.count == self.index - 1
    }
}

/// Parses `K/N` with `1 <= K <= N`.
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("'{s}' is not K/N (e.g. 2/8)"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|_| format!("'{t}' in '{s}' is not a whole number"))
    };
    let (index, count) = (num(k)?, num(n)?);
    if count == 0 || index == 0 || index > count {
        return Err(format!("shard {s}: need 1 <= K <= N"));
    }
    Ok(Shard { index, count })
}

/// `<out>.part-K-of-N`.
pub fn part_path(out: &Path, shard: Shard) -> PathBuf {
    let mut name = out.as_os_str().to_owned();
    name.push(format!(".part-{}-of-{}", shard.index, shard.count));
    PathBuf::from(name)
}

/// The first line of a part.
fn tag(spec: &StudySpec, shard: Shard) -> String {
    format!(
        "# hunting study part {} of {}, spec {}",
        shard.index,
        shard.count,
        spec.fingerprint()
    )
}

/// The rows of an existing part (checked against the spec and the split).
fn read_part(
    path: &Path,
    spec: &StudySpec,
    shard: Shard,
    tolerate_torn_tail: bool,
) -> Result<Vec<Row>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let want = tag(spec, shard);
    let first = text.lines().next().unwrap_or_default();
    if first != want {
        bail!(
            "{} is not part {} of {} of this study (its first line is '{first}', expected '{want}'): written for another spec or another split",
            path.display(),
            shard.index,
            shard.count
        );
    }
    let rows = parse_rows(&text, spec, tolerate_torn_tail)
        .with_context(|| format!("in {}", path.display()))?;
    if let Some(r) = rows.iter().find(|r| !shard.owns(r.index)) {
        bail!(
            "{}: row {} does not belong to part {} of {}",
            path.display(),
            r.index,
            shard.index,
            shard.count
        );
    }
    Ok(rows)
}

/// Opens the part of `shard` for appending: its rows so far (none with `restart` or when it
/// does not exist) and the file, rewritten without a torn last line.
pub fn open(out: &Path, spec: &StudySpec, shard: Shard, restart: bool) -> Result<(Vec<Row>, File)> {
    let path = part_path(out, shard);
    let rows = if path.exists() && !restart {
        read_part(&path, spec, shard, true)?
    } else {
        Vec::new()
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut text = format!("{}\n{}\n", tag(spec, shard), header(spec));
    for r in &rows {
        text.push_str(&format_row(r));
        text.push('\n');
    }
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    let mut file = OpenOptions::new()
        .append(true)
        .open(&path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    file.flush()?;
    Ok((rows, file))
}

/// The rows of parts 1..=n of `out`: every part must exist and belong to this spec and split.
///
/// # Errors
/// Missing parts (all named), a part of another spec or split, a row in the wrong part, a
/// torn line.
pub fn read_parts(out: &Path, spec: &StudySpec, n: usize) -> Result<Vec<Row>> {
    let shards: Vec<Shard> = (1..=n).map(|index| Shard { index, count: n }).collect();
    let missing: Vec<String> = shards
        .iter()
        .map(|&s| part_path(out, s))
        .filter(|p| !p.exists())
        .map(|p| p.display().to_string())
        .collect();
    if !missing.is_empty() {
        bail!(
            "cannot merge: {} of {n} parts missing: {}",
            missing.len(),
            missing.join(", ")
        );
    }
    let mut rows = Vec::new();
    for s in shards {
        rows.extend(read_part(&part_path(out, s), spec, s, false)?);
    }
    Ok(rows)
}

/// Removes the part of `shard`.
pub fn remove(out: &Path, shard: Shard) -> Result<()> {
    let path = part_path(out, shard);
    std::fs::remove_file(&path).with_context(|| format!("cannot remove {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_split_the_indices() {
        let s = parse_shard("2/3").unwrap();
        assert_eq!(s, Shard { index: 2, count: 3 });
        assert_eq!((0..7).filter(|&i| s.owns(i)).collect::<Vec<_>>(), [1, 4]);
        for bad in ["0/3", "4/3", "1/0", "x/3", "3"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
        assert_eq!(
            part_path(Path::new("out/st"), s),
            PathBuf::from("out/st.part-2-of-3")
        );
    }
}
