//! # The paper as a library layer
//!
//! Knudsen, Feldberg & True (1992), *Bifurcations and chaos in a model of a rolling railway
//! wheelset*, Phil. Trans. R. Soc. Lond. A 338, 455-469: its claims, each defined once
//! ([`claims`]), the typed verdict of a comparison ([`verdict::Verdict`]: agrees within a
//! tolerance, or differs with a reason), the validation of the located special points of the
//! periodic branches against section 5 ([`special_points`]), the symbolic dynamics of
//! section 6 read off a computed return map ([`symbolic`]) and the reproduction report
//! ([`reproduce`]: the stage list as data and the document assembled from typed results).
//!
//! No other crate of the workspace names a paper value: a test greps their sources for them
//! (`tests/paper_values.rs`).

pub mod claims;
pub mod reproduce;
pub mod special_points;
pub mod symbolic;
pub mod verdict;
