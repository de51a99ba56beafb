//! Data writers and plots for `hunting`: the layer that turns computed results into files a
//! railway engineer can put in a report or load in Python or a spreadsheet.
//!
//! The crate computes nothing about wheelsets. Every function takes plain data (slices of
//! numbers, labelled point sets, branches with a stability flag per point) and renders it, so
//! that the same code draws the figures of Knudsen, Feldberg & True (1992), "Bifurcations and
//! chaos in a model of a rolling railway wheelset":
//!
//! - [`plot::time_series`]: the lateral displacement x1(t) \[m\] against time \[s\] with the flange
//!   positions x1 = +-delta (the dead band of the flange force, eq. (4) of the paper) and the
//!   flange contacts marked, as the paper's figures 5, 6 and 10;
//! - [`plot::scatter`]: point sets coloured by series: amplitude (bifurcation) diagrams (speed V
//!   \[m/s\] against the maxima of x1 \[m\] at the section x2 = 0, figures 3, 4, 7, 8, 9, 13),
//!   Poincare sections (x1 against x3 on x2 = 0, figures 11 and 12) and first return maps
//!   (x1 at return n against x1 at return n+1, coloured by flange-contact symbol, figure 14);
//! - [`plot::branches`]: continuation diagrams, stable parts solid and unstable parts dashed,
//!   with special points (Hopf, pitchfork, saddle-node, period doubling, grazing) labelled and
//!   brute-force sweep points overlaid;
//! - [`plot::line_xy`]: curves such as the largest Lyapunov exponent \[1/s\] against speed, with
//!   optional error bars or an uncertainty band.
//!
//! Each plot is written as PNG or SVG, chosen by the file extension, with an embedded font
//! (DejaVu Sans, see `assets/DEJAVU-LICENSE.txt`), so no system font is needed.
//!
//! [`write`](mod@write) holds the data writers: CSV with a header, pretty JSON, and the provenance sidecar
//! (`<data file>.json`: program version, command, parameters, method, tolerances) that every
//! output file carries. All files are written atomically: to a temporary file in the same
//! folder, then renamed, so a killed run never leaves a half-written file under the final name.
//!
//! Every fallible function returns [`ReportError`], whose message names the file concerned.

pub mod document;
mod error;
mod font;
pub mod plot;
pub mod stamp;
pub mod write;

pub use error::ReportError;
pub use font::{FONT_FAMILY, register_font};
