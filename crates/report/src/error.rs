//! The error type of the report layer: every variant names the file it concerns, so that a
//! message such as "out/fig4.png: cannot create temporary file: Permission denied" tells the
//! user what to fix without a backtrace.

use std::path::PathBuf;

/// What went wrong while writing a plot or a data file, and where.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The plot file name does not end in `.png` or `.svg`.
    #[error("{}: unsupported plot file extension {ext:?}; use .png or .svg", path.display())]
    UnsupportedExtension {
        /// The requested output path.
        path: PathBuf,
        /// The extension found (empty when there is none).
        ext: String,
    },
    /// An operating-system error while creating, writing or renaming a file.
    #[error("{}: {action}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What was being done ("cannot create temporary file", ...).
        action: &'static str,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The drawing library failed (for example while encoding or saving the PNG).
    #[error("{}: drawing failed: {message}", path.display())]
    Render {
        /// The plot file concerned.
        path: PathBuf,
        /// The drawing library's message.
        message: String,
    },
    /// The data handed to a plot or writer is inconsistent (mismatched lengths, an empty or
    /// non-finite axis range, a row with the wrong number of columns, ...).
    #[error("{}: invalid data: {message}", path.display())]
    InvalidData {
        /// The output file the data was meant for.
        path: PathBuf,
        /// What is inconsistent.
        message: String,
    },
    /// The CSV writer failed.
    #[error("{}: writing CSV", path.display())]
    Csv {
        /// The CSV file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: csv::Error,
    },
    /// Serialising JSON failed.
    #[error("{}: writing JSON", path.display())]
    Json {
        /// The JSON file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: serde_json::Error,
    },
    /// The embedded font could not be registered with the drawing library (a broken build).
    #[error("the embedded font DejaVuSans.ttf could not be parsed; the build is broken")]
    Font,
}
