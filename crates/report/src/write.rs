//! Data writers: CSV tables with a header line, pretty JSON, and provenance sidecars.
//!
//! Conventions (DESIGN.md, "Conventions"): SI units in every column (m, s, rad, m/s), one
//! header line naming the columns, numbers in the shortest decimal form that reads back to the
//! same `f64` (Rust's `Display`/`LowerExp` formatting, which round-trips exactly), plain
//! positional notation for 1e-5 <= |v| < 1e16 and exponent notation (`1.25e-7`) outside it;
//! `NaN`, `inf` and `-inf` for non-finite values (read as such by Python's `float`, numpy and
//! pandas).
//!
//! Every output file carries its provenance in a JSON sidecar named `<file>.json`
//! (`sweep.csv` -> `sweep.csv.json`, `fig4.png` -> `fig4.png.json`): program version, the
//! command line, the parameters, the method and its tolerances.
//!
//! Atomicity: every writer writes to a temporary file in the destination folder,
//! `.<name>.tmp.<ext>` (hidden, same extension), and renames it over the destination only when
//! the whole file has been written, so a killed run never leaves a truncated file under the
//! final name (a resumable sweep can trust any file it finds). The rename is atomic on POSIX
//! file systems; no `fsync` is done, so the guarantee covers a killed process, not a power cut.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::ReportError;

/// The temporary file used while writing `path`: `.<name>.tmp.<ext>` in the same folder
/// (`.<name>.tmp` when `path` has no extension). Keeping the extension lets format-sniffing
/// encoders (the PNG writer) work on the temporary file.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp_name = match path.extension() {
        Some(ext) => format!(".{name}.tmp.{}", ext.to_string_lossy()),
        None => format!(".{name}.tmp"),
    };
    path.with_file_name(tmp_name)
}

/// Renames the finished temporary file over `path`; on failure removes the temporary file.
pub(crate) fn commit(tmp: &Path, path: &Path) -> Result<(), ReportError> {
    std::fs::rename(tmp, path).map_err(|source| {
        let _ = std::fs::remove_file(tmp);
        ReportError::Io {
            path: path.to_path_buf(),
            action: "cannot move the finished temporary file into place",
            source,
        }
    })
}

/// Creates the temporary file for `path`.
fn create_temp(path: &Path) -> Result<(PathBuf, File), ReportError> {
    if path.file_name().is_none() {
        return Err(ReportError::InvalidData {
            path: path.to_path_buf(),
            message: "the output path has no file name".into(),
        });
    }
    let tmp = temp_path(path);
    let file = File::create(&tmp).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        action: "cannot create temporary file (does the folder exist and is it writable?)",
        source,
    })?;
    Ok((tmp, file))
}

/// Writes `bytes` to `path` atomically (temporary file, then rename).
pub fn atomic_write(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let (tmp, mut file) = create_temp(path)?;
    if let Err(source) = file.write_all(bytes).and_then(|()| file.flush()) {
        drop(file);
        let _ = std::fs::remove_file(&tmp);
        return Err(ReportError::Io {
            path: path.to_path_buf(),
            action: "cannot write",
            source,
        });
    }
    drop(file);
    commit(&tmp, path)
}

/// Formats a number for a data file: the shortest form that reads back to the same `f64`,
/// positional for 1e-5 <= |v| < 1e16 (and 0), exponent notation otherwise; `NaN`, `inf`,
/// `-inf` for non-finite values.
pub fn format_f64(v: f64) -> String {
    let mut s = String::new();
    push_f64(&mut s, v);
    s
}

/// [`format_f64`] into `s`. The digits come from `ryu` (the shortest round-trip digits, as
/// Rust's `Display`, in about a third of its time: a sweep's CSV has millions of numbers).
/// `ryu` switches to exponent notation at the same bounds, 1e-5 and 1e16, and differs from
/// `Display`/`LowerExp` in the `.0` it gives whole numbers, which is dropped here, and in the
/// last of 17 digits where the value lies exactly halfway between two 17-digit decimals (it
/// rounds up, `Display` to even; both read back to the same `f64`). The tests check this.
fn push_f64(s: &mut String, v: f64) {
    if v.is_nan() {
        s.push_str("NaN");
    } else if v.is_infinite() {
        s.push_str(if v > 0.0 { "inf" } else { "-inf" });
    } else {
        let mut digits = ryu::Buffer::new();
        let text = digits.format_finite(v);
        s.push_str(text.strip_suffix(".0").unwrap_or(text));
    }
}

/// One cell of a [`csv_table`] row.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number, formatted by [`format_f64`].
    Num(f64),
    /// An integer (a count, an index).
    Int(i64),
    /// A text cell (a direction "up"/"down", a symbol sequence such as "LR"); quoted by the
    /// CSV writer when it contains a comma, a quote or a line break.
    Text(String),
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Cell::Num(v)
    }
}

impl From<i64> for Cell {
    fn from(v: i64) -> Self {
        Cell::Int(v)
    }
}

impl From<usize> for Cell {
    fn from(v: usize) -> Self {
        Cell::Int(v as i64)
    }
}

impl From<&str> for Cell {
    fn from(v: &str) -> Self {
        Cell::Text(v.to_owned())
    }
}

impl From<String> for Cell {
    fn from(v: String) -> Self {
        Cell::Text(v)
    }
}

/// Writes a CSV file of numbers with one header line, atomically, and returns the number of
/// data rows written. Every row must have as many values as `header` has names; a row of
/// another length is an error naming its (1-based) row number, and the destination is left
/// untouched.
pub fn csv_with_header<R: AsRef<[f64]>>(
    path: impl AsRef<Path>,
    header: &[&str],
    rows: impl IntoIterator<Item = R>,
) -> Result<usize, ReportError> {
    let path = path.as_ref();
    let mut buf = String::new();
    write_csv(path, header, |w| {
        each_row(w, rows, |w, row: R, n| {
            let row = row.as_ref();
            if row.len() != header.len() {
                return Err(format!(
                    "row {n} has {} values but the header has {} columns",
                    row.len(),
                    header.len()
                ));
            }
            for &v in row {
                buf.clear();
                push_f64(&mut buf, v);
                w.write_field(&buf).map_err(|e| e.to_string())?;
            }
            Ok(())
        })
    })
}

/// Writes a CSV file of mixed cells (numbers, integers, text) with one header line,
/// atomically, and returns the number of data rows written. Row lengths are checked as in
/// [`csv_with_header`].
pub fn csv_table(
    path: impl AsRef<Path>,
    header: &[&str],
    rows: impl IntoIterator<Item = Vec<Cell>>,
) -> Result<usize, ReportError> {
    let path = path.as_ref();
    let mut buf = String::new();
    write_csv(path, header, |w| {
        each_row(w, rows, |w, row: Vec<Cell>, n| {
            put_cells(w, &row, header.len(), &mut buf).map_err(|e| e.message(n))
        })
    })
}

/// [`csv_table`] for rows that come in independent blocks (the returns of one speed of a
/// sweep, say): the blocks are formatted in parallel over rayon's threads, each into its own
/// buffer, and written in order, so the file is byte for byte the one [`csv_table`] writes for
/// the rows of all blocks in turn. Returns the number of data rows.
///
/// # Errors
/// As [`csv_table`] (a row of the wrong length is reported with its row number in the file).
pub fn csv_table_blocks<B: Sync>(
    path: impl AsRef<Path>,
    header: &[&str],
    blocks: &[B],
    rows: impl Fn(&B) -> Vec<Vec<Cell>> + Sync,
) -> Result<usize, ReportError> {
    use rayon::prelude::*;
    let path = path.as_ref();
    check_header(path, header)?;
    let formatted: Vec<FormattedBlock> = blocks
        .par_iter()
        .map(|b| format_block(&rows(b), header.len()))
        .collect();
    let mut before = 0usize;
    let mut chunks = Vec::with_capacity(formatted.len());
    for f in formatted {
        let (bytes, n) = f.map_err(|(k, e)| ReportError::InvalidData {
            path: path.to_path_buf(),
            message: e.message(before + k + 1),
        })?;
        before += n;
        chunks.push(bytes);
    }
    write_file(path, header, |file| {
        let mut w = csv_writer(&mut *file);
        w.write_record(header).map_err(Fail::Csv)?;
        w.flush().map_err(Fail::Io)?;
        drop(w);
        for bytes in &chunks {
            file.write_all(bytes).map_err(Fail::Io)?;
        }
        Ok(before)
    })
}

/// One block of [`csv_table_blocks`] in CSV form with its number of rows, or the index of its
/// bad row in the block with what is wrong.
type FormattedBlock = Result<(Vec<u8>, usize), (usize, RowError)>;

/// Formats the rows of one block (each with its terminator) into a buffer, byte for byte as
/// the CSV writer of [`csv_table`] writes them ([`push_field`]) but without its per-field
/// machinery (a sweep writes millions of fields).
fn format_block(block: &[Vec<Cell>], columns: usize) -> FormattedBlock {
    let mut out = Vec::new();
    let mut buf = String::new();
    for (k, row) in block.iter().enumerate() {
        if row.len() != columns {
            return Err((k, RowError::Length(row.len(), columns)));
        }
        for (j, cell) in row.iter().enumerate() {
            if j > 0 {
                out.push(b',');
            }
            push_field(&mut out, cell_text(cell, &mut buf), columns == 1);
        }
        out.push(b'\n');
    }
    Ok((out, block.len()))
}

/// Appends one field as [`csv_writer`] writes it (the `csv` crate's `QuoteStyle::Necessary`):
/// in double quotes, with its quotes doubled, when it holds a comma, a quote or a line break,
/// or when it is empty and the only field of its row; as it is otherwise.
fn push_field(out: &mut Vec<u8>, text: &str, only_field: bool) {
    let special = |b: &u8| matches!(b, b',' | b'"' | b'\r' | b'\n');
    if text.as_bytes().iter().any(special) || (only_field && text.is_empty()) {
        out.push(b'"');
        for &b in text.as_bytes() {
            if b == b'"' {
                out.push(b'"');
            }
            out.push(b);
        }
        out.push(b'"');
    } else {
        out.extend_from_slice(text.as_bytes());
    }
}

/// A CSV file needs at least one column.
fn check_header(path: &Path, header: &[&str]) -> Result<(), ReportError> {
    if header.is_empty() {
        return Err(ReportError::InvalidData {
            path: path.to_path_buf(),
            message: "a CSV file needs at least one column".into(),
        });
    }
    Ok(())
}

/// Why a row could not be written.
enum RowError {
    /// The row has this many cells, not the header's number.
    Length(usize, usize),
    /// The CSV writer failed.
    Csv(String),
}

impl RowError {
    /// The message for row `n` (1-based) of the file.
    fn message(&self, n: usize) -> String {
        match self {
            RowError::Length(cells, columns) => {
                format!("row {n} has {cells} cells but the header has {columns} columns")
            }
            RowError::Csv(e) => format!("row {n}: {e}"),
        }
    }
}

/// The CSV writer of every table here.
fn csv_writer<W: std::io::Write>(inner: W) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .flexible(false)
        .has_headers(false)
        .from_writer(inner)
}

/// Writes the fields of one row (without its terminator), `buf` being scratch space.
fn put_cells<W: std::io::Write>(
    w: &mut csv::Writer<W>,
    row: &[Cell],
    columns: usize,
    buf: &mut String,
) -> Result<(), RowError> {
    if row.len() != columns {
        return Err(RowError::Length(row.len(), columns));
    }
    for cell in row {
        w.write_field(cell_text(cell, buf))
            .map_err(|e| RowError::Csv(e.to_string()))?;
    }
    Ok(())
}

/// The text of one cell: a number or an integer formatted into `buf` (scratch space), a text
/// as it is.
fn cell_text<'a>(cell: &'a Cell, buf: &'a mut String) -> &'a str {
    buf.clear();
    match cell {
        Cell::Num(v) => push_f64(buf, *v),
        Cell::Int(i) => {
            let _ = write!(buf, "{i}");
        }
        Cell::Text(t) => return t,
    }
    buf
}

/// What went wrong while writing the body of a CSV file.
enum Fail {
    /// An invalid row, with the message.
    Row(String),
    /// The CSV writer failed.
    Csv(csv::Error),
    /// Writing the file failed.
    Io(std::io::Error),
}

/// Writes the rows through `put` (the fields of one row; the record terminator is written
/// here) and returns their number; `put` gets the 1-based row number for its messages.
fn each_row<W: std::io::Write, R>(
    w: &mut csv::Writer<W>,
    rows: impl IntoIterator<Item = R>,
    mut put: impl FnMut(&mut csv::Writer<W>, R, usize) -> Result<(), String>,
) -> Result<usize, Fail> {
    let mut n = 0usize;
    for row in rows {
        n += 1;
        put(w, row, n).map_err(Fail::Row)?;
        w.write_record(None::<&[u8]>).map_err(Fail::Csv)?;
    }
    Ok(n)
}

/// The CSV writer on an output file.
type FileCsv<'a> = csv::Writer<&'a mut BufWriter<File>>;

/// The shared CSV driver: header, the data rows through `body` (which returns their number),
/// atomic commit ([`write_file`]).
fn write_csv(
    path: &Path,
    header: &[&str],
    body: impl FnOnce(&mut FileCsv) -> Result<usize, Fail>,
) -> Result<usize, ReportError> {
    write_file(path, header, |file| {
        let mut w = csv_writer(file);
        w.write_record(header).map_err(Fail::Csv)?;
        let n = body(&mut w)?;
        w.flush().map_err(Fail::Io)?;
        Ok(n)
    })
}

/// Writes a CSV file of `header.len()` columns through `body` (which returns the number of
/// data rows) into the temporary file, then commits it; on failure the destination is left
/// untouched.
fn write_file(
    path: &Path,
    header: &[&str],
    body: impl FnOnce(&mut BufWriter<File>) -> Result<usize, Fail>,
) -> Result<usize, ReportError> {
    check_header(path, header)?;
    let (tmp, file) = create_temp(path)?;
    let mut file = BufWriter::new(file);
    let written = body(&mut file).and_then(|n| file.flush().map_err(Fail::Io).map(|()| n));
    drop(file);
    let n = written.map_err(|f| {
        let _ = std::fs::remove_file(&tmp);
        let path = path.to_path_buf();
        match f {
            Fail::Row(message) => ReportError::InvalidData { path, message },
            Fail::Csv(source) => ReportError::Csv { path, source },
            Fail::Io(source) => ReportError::Io {
                path,
                action: "cannot write",
                source,
            },
        }
    })?;
    commit(&tmp, path)?;
    Ok(n)
}

/// Writes `value` as pretty-printed JSON (with a final newline), atomically.
pub fn json_pretty<T: Serialize + ?Sized>(
    path: impl AsRef<Path>,
    value: &T,
) -> Result<(), ReportError> {
    let path = path.as_ref();
    let mut text = serde_json::to_string_pretty(value).map_err(|source| ReportError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    text.push('\n');
    atomic_write(path, text.as_bytes())
}

/// How an output file was obtained: written beside it as `<file>.json` by
/// [`provenance_sidecar`].
///
/// `parameters`, `tolerances` and `extra` are free-form JSON so that each command can record
/// what it used (the full model parameter set, integrator rtol/atol and Newton tolerances, the
/// number of threads, the section definition, ...) without this crate knowing the types.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The program that wrote the file; [`Provenance::new`] sets `"hunting"`.
    pub program: String,
    /// The program version; [`Provenance::new`] sets this crate's version (the workspace
    /// version).
    pub program_version: String,
    /// The command line that produced the file, as the user can re-run it.
    pub command: String,
    /// The model parameters (for the 1992 wheelset: table 1 and any `--set` overrides).
    pub parameters: serde_json::Value,
    /// The numerical method(s), in words ("DOPRI5(4) with kink restarts, section x2 = 0 ...").
    pub method: String,
    /// The tolerances of the method(s).
    pub tolerances: serde_json::Value,
    /// Anything else worth keeping (timings, thread count, accuracy estimates).
    pub extra: serde_json::Value,
    /// The git commit of the program ([`crate::stamp::commit`]; `unknown` when not built
    /// from a git checkout).
    #[serde(default)]
    pub commit: String,
    /// When the record was made, UTC (RFC 3339, [`crate::stamp::now`]).
    #[serde(default)]
    pub date: String,
}

impl Provenance {
    /// A provenance record for `command` with the program name and version filled in and the
    /// other fields empty (`null` / `""`).
    pub fn new(command: impl Into<String>) -> Self {
        Self {
            program: "hunting".into(),
            program_version: env!("CARGO_PKG_VERSION").into(),
            command: command.into(),
            parameters: serde_json::Value::Null,
            method: String::new(),
            tolerances: serde_json::Value::Null,
            extra: serde_json::Value::Null,
            commit: crate::stamp::commit().into(),
            date: crate::stamp::now(),
        }
    }
}

impl Default for Provenance {
    fn default() -> Self {
        Self::new("")
    }
}

/// The sidecar file of `path`: `path` with `.json` appended to its full name
/// (`out/sweep.csv` -> `out/sweep.csv.json`).
pub fn sidecar_path(path: impl AsRef<Path>) -> PathBuf {
    let path = path.as_ref();
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".json");
    path.with_file_name(name)
}

/// The JSON object written to a sidecar: the data file's name, then the provenance fields.
#[derive(Serialize)]
struct Sidecar<'a> {
    data_file: String,
    #[serde(flatten)]
    provenance: &'a Provenance,
}

/// Writes the provenance of the data file `path` to its sidecar [`sidecar_path`]`(path)`,
/// atomically, and returns the sidecar's path. The JSON object holds `data_file` (the data
/// file's name, without folder) followed by the fields of [`Provenance`].
pub fn provenance_sidecar(
    path: impl AsRef<Path>,
    provenance: &Provenance,
) -> Result<PathBuf, ReportError> {
    let path = path.as_ref();
    let data_file = path
        .file_name()
        .ok_or_else(|| ReportError::InvalidData {
            path: path.to_path_buf(),
            message: "the data file path has no file name".into(),
        })?
        .to_string_lossy()
        .into_owned();
    let side = sidecar_path(path);
    json_pretty(
        &side,
        &Sidecar {
            data_file,
            provenance,
        },
    )?;
    Ok(side)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh, empty folder under the system temp dir, unique to this process and test.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "hunting-report-write-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn numbers_round_trip_through_csv() {
        let dir = scratch("roundtrip");
        let path = dir.join("data.csv");
        let rows = vec![
            vec![10.0504206, 0.0091, -1.25e-7],
            vec![0.0, 1e300, f64::MIN_POSITIVE],
            vec![f64::NAN, f64::INFINITY, -0.1 - 0.2],
        ];
        let n = csv_with_header(&path, &["speed", "x1", "x3"], rows.iter()).unwrap();
        assert_eq!(n, 3);
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("speed,x1,x3"));
        for (line, row) in lines.zip(&rows) {
            let back: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
            assert_eq!(back.len(), row.len());
            for (b, r) in back.iter().zip(row) {
                assert!(
                    b.to_bits() == r.to_bits() || (b.is_nan() && r.is_nan()),
                    "{line}"
                );
            }
        }
        assert!(!temp_path(&path).exists(), "temporary file left behind");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn number_format_switches_to_exponent_outside_range() {
        assert_eq!(format_f64(0.0091), "0.0091");
        assert_eq!(format_f64(-1.25e-7), "-1.25e-7");
        assert_eq!(format_f64(0.0), "0");
        assert_eq!(format_f64(1e16), "1e16");
        assert_eq!(format_f64(f64::NEG_INFINITY), "-inf");
    }

    /// The format of [`format_f64`] written with Rust's own formatting: `Display` in the
    /// positional range, `LowerExp` outside it.
    fn std_format(v: f64) -> String {
        let a = v.abs();
        if v == 0.0 || (1e-5..1e16).contains(&a) || !v.is_finite() {
            format!("{v}")
        } else {
            format!("{v:e}")
        }
    }

    #[test]
    fn numbers_are_written_as_display_and_lower_exp_write_them() {
        let mut edges = vec![
            0.0,
            -0.0,
            1.0,
            100.0,
            1e-5,
            1e16,
            1e15,
            123456789012345680.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.1 + 0.2,
            9.1e-3,
        ];
        // Both sides of the two switching points, a few ulps away.
        for edge in [1e-5f64, 1e16] {
            for k in 1..4u64 {
                edges.push(f64::from_bits(edge.to_bits() + k));
                edges.push(f64::from_bits(edge.to_bits() - k));
            }
        }
        for v in edges {
            assert_eq!(format_f64(v), std_format(v), "{v:?}");
            assert_eq!(format_f64(-v), std_format(-v), "{:?}", -v);
        }
    }

    proptest::proptest! {
        /// Any `f64` reads back exactly, in as many characters and the same notation as
        /// `Display`/`LowerExp` give; the digits can differ only where the value lies exactly
        /// halfway between two 17-digit decimals (`ryu` then rounds up, `Display` to even).
        #[test]
        fn any_f64_is_written_as_short_as_std_writes_it(bits in proptest::prelude::any::<u64>()) {
            let v = f64::from_bits(bits);
            let (ours, std) = (format_f64(v), std_format(v));
            let back: f64 = ours.parse().unwrap();
            proptest::prop_assert!(back.to_bits() == v.to_bits() || (v.is_nan() && back.is_nan()));
            proptest::prop_assert_eq!(ours.len(), std.len(), "{} against {}", ours, std);
            proptest::prop_assert_eq!(ours.contains('e'), std.contains('e'));
        }
    }

    /// Numbers of the sizes in our files (states, times, speeds: 1e-15 to 1e3), a fixed
    /// pseudo-random set: byte for byte as `Display`/`LowerExp` write them.
    #[test]
    fn state_sized_numbers_are_written_as_std_writes_them() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..100_000 {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let mantissa = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let v = mantissa * 10f64.powi((seed % 19) as i32 - 15);
            assert_eq!(format_f64(v), std_format(v), "{v:?}");
        }
    }

    #[test]
    fn wrong_row_length_is_an_error_and_leaves_no_file() {
        let dir = scratch("rowlen");
        let path = dir.join("bad.csv");
        let rows = vec![vec![1.0, 2.0], vec![3.0]];
        let err = csv_with_header(&path, &["a", "b"], rows).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("bad.csv") && msg.contains("row 2"), "{msg}");
        assert!(!path.exists());
        assert!(!temp_path(&path).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn mixed_table_quotes_text() {
        let dir = scratch("table");
        let path = dir.join("map.csv");
        let rows = vec![
            vec![Cell::from(0.5), Cell::from(3usize), Cell::from("L,R")],
            vec![Cell::from(-0.5), Cell::from(-1i64), Cell::from("R")],
        ];
        csv_table(&path, &["x1_n", "k", "symbol"], rows).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "x1_n,k,symbol\n0.5,3,\"L,R\"\n-0.5,-1,R\n");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Blocks formatted in parallel give the file that one pass over all their rows gives,
    /// byte for byte (quoted text, empty blocks, numbers in both notations); a bad row is
    /// reported with its row number in the file.
    use proptest::strategy::Strategy as _;

    proptest::proptest! {
        /// The block writer writes the bytes of the `csv` crate's writer ([`csv_table`]) for
        /// any cells: numbers, integers, texts with commas, quotes, line breaks, empty texts,
        /// one column or several.
        #[test]
        fn blocks_write_what_the_csv_crate_writes(
            rows in proptest::collection::vec(
                proptest::collection::vec(
                    proptest::prop_oneof![
                        proptest::prelude::any::<f64>().prop_map(Cell::Num),
                        proptest::prelude::any::<i64>().prop_map(Cell::Int),
                        "[a-z,\"\r\n LR.-]{0,6}".prop_map(Cell::Text),
                    ],
                    3,
                ),
                0..8,
            ),
            columns in 1usize..4,
        ) {
            let rows: Vec<Vec<Cell>> = rows.into_iter().map(|r| r[..columns].to_vec()).collect();
            let header: Vec<&str> = ["a", "b", "c"][..columns].to_vec();
            let dir = scratch("blocks_prop");
            let (one, par) = (dir.join("one.csv"), dir.join("par.csv"));
            csv_table(&one, &header, rows.iter().cloned()).unwrap();
            csv_table_blocks(&par, &header, &[()], |_| rows.clone()).unwrap();
            let (a, b) = (std::fs::read(&one).unwrap(), std::fs::read(&par).unwrap());
            let _ = std::fs::remove_dir_all(&dir);
            proptest::prop_assert_eq!(String::from_utf8_lossy(&a), String::from_utf8_lossy(&b));
        }
    }

    #[test]
    fn blocks_write_the_table_of_their_rows() {
        let dir = scratch("blocks");
        let row = |b: usize, k: usize| {
            let v = (b * 100 + k) as f64 * 1.37e-7;
            vec![
                Cell::from(v),
                Cell::from(k),
                Cell::from(if k.is_multiple_of(2) {
                    "L,R"
                } else {
                    "say \"R\""
                }),
            ]
        };
        let sizes = [3usize, 0, 5, 1, 0, 400];
        let blocks: Vec<(usize, usize)> = sizes.iter().copied().enumerate().collect();
        let rows_of = |&(b, n): &(usize, usize)| (0..n).map(|k| row(b, k)).collect::<Vec<_>>();
        let header = ["x1", "k", "symbol"];
        let (one, par) = (dir.join("one.csv"), dir.join("par.csv"));
        let n1 = csv_table(&one, &header, blocks.iter().flat_map(rows_of)).unwrap();
        let n2 = csv_table_blocks(&par, &header, &blocks, rows_of).unwrap();
        assert_eq!((n1, n2), (409, 409));
        let text = std::fs::read(&par).unwrap();
        assert_eq!(std::fs::read(&one).unwrap(), text);
        assert!(
            String::from_utf8(text)
                .unwrap()
                .contains("\"say \"\"R\"\"\"")
        );
        let bad = dir.join("bad.csv");
        let err = csv_table_blocks(&bad, &header, &blocks, |&(b, n)| {
            let mut rows = rows_of(&(b, n));
            if b == 2 {
                rows[1].pop();
            }
            rows
        })
        .unwrap_err();
        assert!(err.to_string().contains("row 5 has 2 cells"), "{err}");
        assert!(!bad.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn unwritable_destination_is_a_clear_error() {
        let dir = scratch("unwritable");
        // A regular file used as a folder cannot hold files, whoever runs the test.
        let blocker = dir.join("not-a-dir");
        std::fs::write(&blocker, b"x").unwrap();
        let path = blocker.join("out.csv");
        let err = csv_with_header(&path, &["a"], [[1.0]]).unwrap_err();
        assert!(matches!(err, ReportError::Io { .. }), "{err:?}");
        assert!(err.to_string().contains("out.csv"), "{err}");
        let err = provenance_sidecar(&path, &Provenance::new("x")).unwrap_err();
        assert!(err.to_string().contains("out.csv.json"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn sidecar_holds_the_provenance() {
        let dir = scratch("sidecar");
        let path = dir.join("sweep.csv");
        let mut p = Provenance::new("hunting sweep --speed 10:10.7 --points 1400");
        p.parameters = serde_json::json!({ "delta": 0.0091, "V": null });
        p.method = "DOPRI5(4)".into();
        p.tolerances = serde_json::json!({ "rtol": 1e-10, "atol": 1e-12 });
        let side = provenance_sidecar(&path, &p).unwrap();
        assert_eq!(side, dir.join("sweep.csv.json"));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&side).unwrap()).unwrap();
        assert_eq!(v["data_file"], "sweep.csv");
        assert_eq!(v["command"], p.command.as_str());
        assert_eq!(v["program_version"], env!("CARGO_PKG_VERSION"));
        assert_eq!(v["tolerances"]["rtol"], 1e-10);
        let back: Provenance = serde_json::from_value(v).unwrap();
        assert_eq!(back, p);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
