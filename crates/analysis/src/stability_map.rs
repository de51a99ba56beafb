//! Two-parameter brute-force stability maps: the attractor reached from a small and from a
//! large initial disturbance in every cell of a grid over the speed `V` and one other named
//! parameter `p` of the model (issue 19, item 3).
//!
//! # What a cell computes
//! The cell `(V_i, p_j)` of the grid `V_i = a + (b - a) i / (n_V - 1)`,
//! `p_j = c + (d - c) j / (n_p - 1)` ([`ParameterGrid`]) sets both parameters on a copy of the
//! model (Knudsen, Feldberg & True 1992, equations (1)-(4) with the creep law (5)-(7) and the
//! flange force (8)) and, for each of the two disturbances `x0` (default: `x1 = 1e-3 m` and
//! `x1 = 1.5 delta`, the other components at rest), integrates through a transient of
//! `T` seconds, then records `K` maxima of `x1` on the section `x2 = 0` and the minima between
//! them ([`crate::section`]). The record is classified ([`crate::attractor`]) into one of
//! - **trivial**: the record is an equilibrium or a decaying oscillation (the trivial solution
//!   `x = 0` attracts the disturbance: below the linear critical speed `V_L`, or above it where
//!   the decay is too slow to tell in the window);
//! - **symmetric periodic**: a periodic orbit mapped onto itself by `S x = -x`;
//! - **asymmetric periodic**: one of a pair of periodic orbits `{x(t)}`, `{S x(t)}`;
//! - **not periodic**: chaotic or quasi-periodic motion;
//!
//! with the amplitude `A = max |x1|` over the recorded extrema (on the section `x2 = dx1/dt =
//! 0`, so these are the extrema of `x1` on the attractor, and `A` is the same for both members
//! of an asymmetric pair). A cell is **bistable** when the two disturbances end on different
//! attractors: different classes, or the same non-trivial class with amplitudes that differ
//! by more than [`MapConfig::amplitude_tol`] (relative); the asymmetric twins `A` and `S A`
//! count as one attractor.
//!
//! # Parallel, deterministic, resumable
//! Every cell starts a fresh integrator from its own disturbances and depends on nothing but
//! the configuration, so the cells run in any order on the threads of the current rayon pool
//! ([`crate::sweep::on_threads`] chooses the count) and the result is the same, bit for bit,
//! for any thread count. Finished cells are appended to a [`MapJournal`] (the ideas of the
//! sweep's journal: a header with the FNV-1a fingerprint of the configuration, every `f64` as
//! the hexadecimal digits of its bits, an end marker per line so that a line cut short by a
//! kill is dropped); a map restarted with the same configuration reads the finished cells
//! back and computes only the others.
//!
//! # Boundaries against the critical curves
//! [`boundary_agreement`] measures how well the map agrees with a curve `V = f(p)` (the Hopf
//! curve `V_L(p)` for the small disturbance, `V_NL(p)` for the large one): a *boundary cell*
//! is a cell whose trivial/non-trivial state differs from that of a neighbour in `V`; it
//! *agrees* when the curve passes within one cell spacing `dV` of it (`|V_i - f(p_j)| <= dV`).
//! The fraction of boundary cells that agree is the map's agreement with the curve to the grid
//! spacing.

use std::fmt;
use std::ops::ControlFlow;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use hunting_models::{ParamError, Parametric, Symmetry};
use hunting_ode::{MethodKind, Options, System};
use rayon::prelude::*;
use serde::Serialize;

use crate::AnalysisError;
use crate::attractor::{Attractor, ClassifyOptions, classify};
use crate::error::{ErrorChain, InvalidInput};
use crate::journal::JournalError;
use crate::section::{ContactRule, ReturnOptions, poincare_section};
use crate::sweep::ParameterGrid;

mod agreement;
mod journal;

pub use agreement::{Agreement, boundary_agreement};
pub use journal::MapJournal;

/// The most cells a map may have (every cell is kept in memory; a 200 x 100 map has 20 000).
pub const MAX_CELLS: usize = 4_000_000;

/// The class of the attractor one disturbance ends on (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CellClass {
    /// The trivial solution attracts (equilibrium or decaying record).
    Trivial,
    /// A symmetric periodic orbit.
    Symmetric,
    /// One of a pair of asymmetric periodic orbits.
    Asymmetric,
    /// Chaotic or quasi-periodic.
    NotPeriodic,
    /// The parameters are not admissible for the model, or the integration failed.
    Failed,
}

impl CellClass {
    /// All classes, in the order of their codes.
    pub const ALL: [CellClass; 5] = [
        CellClass::Trivial,
        CellClass::Symmetric,
        CellClass::Asymmetric,
        CellClass::NotPeriodic,
        CellClass::Failed,
    ];

    /// `trivial`, `symmetric-periodic`, `asymmetric-periodic`, `not-periodic` or `failed`.
    pub fn name(self) -> &'static str {
        match self {
            CellClass::Trivial => "trivial",
            CellClass::Symmetric => "symmetric-periodic",
            CellClass::Asymmetric => "asymmetric-periodic",
            CellClass::NotPeriodic => "not-periodic",
            CellClass::Failed => "failed",
        }
    }

    /// The class of a classified record.
    pub fn of(a: &Attractor) -> Self {
        match a {
            Attractor::Equilibrium | Attractor::Decaying { .. } => CellClass::Trivial,
            Attractor::Periodic { symmetric, .. } => {
                if *symmetric {
                    CellClass::Symmetric
                } else {
                    CellClass::Asymmetric
                }
            }
            Attractor::NotPeriodic { .. } => CellClass::NotPeriodic,
        }
    }

    /// Whether the class is a hunting motion (periodic or not periodic).
    pub fn hunting(self) -> bool {
        matches!(
            self,
            CellClass::Symmetric | CellClass::Asymmetric | CellClass::NotPeriodic
        )
    }

    /// One-letter journal code.
    fn code(self) -> char {
        match self {
            CellClass::Trivial => 't',
            CellClass::Symmetric => 's',
            CellClass::Asymmetric => 'a',
            CellClass::NotPeriodic => 'n',
            CellClass::Failed => 'f',
        }
    }

    fn from_code(c: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|k| c.len() == 1 && c.starts_with(k.code()))
    }
}

/// An initial disturbance of a cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Disturbance<const N: usize> {
    /// How it is described in outputs (`"x1 = 1e-3 m"`).
    pub label: String,
    /// The initial state.
    #[serde(serialize_with = "serialize_state")]
    pub x0: [f64; N],
}

fn serialize_state<S: serde::Serializer, const N: usize>(
    x: &[f64; N],
    s: S,
) -> Result<S::Ok, S::Error> {
    s.collect_seq(x.iter())
}

/// The configuration of a map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapConfig<const N: usize> {
    /// The speed axis (parameter `"V"`).
    pub speed: ParameterGrid,
    /// The name of the second parameter ([`Parametric::set`]).
    pub parameter: String,
    /// The second axis.
    pub values: ParameterGrid,
    /// The small and the large disturbance.
    pub disturbances: [Disturbance<N>; 2],
    /// Section, transient and number of maxima of the classification window (minima are
    /// always recorded).
    pub returns: ReturnOptions,
    /// Integration method.
    pub method: MethodKind,
    /// Integrator options.
    pub opts: Options,
    /// Which surface crossings are contacts.
    pub rule: ContactRule,
    /// Attractor classification.
    pub classify: ClassifyOptions,
    /// Relative amplitude difference above which two records of one class are different
    /// attractors.
    pub amplitude_tol: f64,
}

impl<const N: usize> MapConfig<N> {
    /// Checks the configuration (not the model: see [`stability_map`]).
    ///
    /// # Errors
    /// Invalid return options, a non-finite disturbance, a second parameter named `V`, too many
    /// cells, a negative or non-finite amplitude tolerance.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        self.returns.validate(N)?;
        for d in &self.disturbances {
            InvalidInput::finite_state(&d.x0)?;
        }
        InvalidInput::require(
            self.amplitude_tol.is_finite() && self.amplitude_tol >= 0.0,
            "amplitude tolerance",
            self.amplitude_tol,
            "",
            "finite and not negative",
        )?;
        if self.parameter == "V" {
            return Err(InvalidInput::too_many(
                "axes named V",
                2,
                1,
                " (the speed is the first axis; vary another parameter)",
            ));
        }
        let cells = self.speed.points.saturating_mul(self.values.points);
        if cells > MAX_CELLS {
            return Err(InvalidInput::too_many(
                "cells",
                cells,
                MAX_CELLS,
                " (every cell is kept in memory)",
            ));
        }
        Ok(())
    }

    /// [`MapConfig::validate`], and that `model` knows the names `V` and
    /// [`MapConfig::parameter`] (a value may still be refused, cell by cell): the checks
    /// [`stability_map`] makes before any work, for a caller to make before it opens a journal.
    ///
    /// # Errors
    /// Those of [`MapConfig::validate`]; an unknown parameter name.
    pub fn validate_for<S: Parametric>(&self, model: &S) -> Result<(), AnalysisError> {
        self.validate()?;
        model.get(&self.parameter)?;
        model.get("V")?;
        Ok(())
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.speed.points * self.values.points
    }

    /// The grid indices `(i, j)` of cell `k` (speed index fastest).
    pub fn indices(&self, k: usize) -> (usize, usize) {
        (k % self.speed.points, k / self.speed.points)
    }

    /// A text that identifies everything the cells depend on, the classification included
    /// (the journal stores classified cells): hashed into the journal's fingerprint.
    pub fn identity(&self) -> String {
        format!(
            "speed={:?} parameter={} values={:?} disturbances={:?} returns={:?} method={} opts={:?} rule={:?} classify={:?} amplitude_tol={:?}",
            self.speed,
            self.parameter,
            self.values,
            self.disturbances,
            self.returns,
            self.method,
            self.opts,
            self.rule,
            self.classify,
            self.amplitude_tol
        )
    }
}

/// Where one disturbance of a cell ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CellEnd {
    /// The class.
    pub class: CellClass,
    /// `max |x1|` over the recorded extrema (m); 0 without returns, NaN after a failure.
    pub amplitude: f64,
    /// Period of a periodic orbit (s), NaN otherwise.
    pub period: f64,
    /// Returns per period of a periodic orbit, 0 otherwise.
    pub returns_per_period: usize,
    /// Why the cell failed (`None` otherwise); serialised as `message`, its text (empty
    /// when none).
    #[serde(rename = "message", serialize_with = "failure_text")]
    pub failure: Option<CellFailure>,
}

impl CellEnd {
    fn failed(failure: CellFailure) -> Self {
        Self {
            class: CellClass::Failed,
            amplitude: f64::NAN,
            period: f64::NAN,
            returns_per_period: 0,
            failure: Some(failure),
        }
    }

    /// Why the cell failed, as the CSV and the journal write it (empty when it did not).
    pub fn message(&self) -> String {
        self.failure
            .as_ref()
            .map_or_else(String::new, |f| f.to_string())
    }
}

fn failure_text<S: serde::Serializer>(f: &Option<CellFailure>, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(&f.as_ref().map_or_else(String::new, |f| f.to_string()))
}

/// Why one disturbance of a cell failed. Its `Display` is the text the map's CSV and journal
/// record: the reason with its sources, line breaks and `|` (the journal's separator) written
/// as spaces.
#[derive(Debug, Clone)]
pub enum CellFailure {
    /// The model refused the cell's parameters.
    Parameters {
        /// The map's parameter.
        parameter: String,
        /// Its value at the cell.
        value: f64,
        /// The speed at the cell.
        speed: f64,
        /// The model's refusal.
        error: ParamError,
    },
    /// The integration or the recording of the returns failed.
    Analysis(AnalysisError),
    /// A failure read back from a journal, which records the reason by its text.
    Recorded(String),
}

impl fmt::Display for CellFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = match self {
            Self::Parameters {
                parameter,
                value,
                speed,
                error,
            } => format!("{parameter} = {value:e}, V = {speed}: {error}"),
            Self::Analysis(e) => ErrorChain(e).to_string(),
            Self::Recorded(text) => text.clone(),
        };
        f.write_str(&text.replace(['\n', '\r', '|'], " "))
    }
}

impl std::error::Error for CellFailure {}

impl PartialEq for CellFailure {
    /// Two failures are the same when they read the same: a failure read back from a journal
    /// equals the one that was written.
    fn eq(&self, other: &Self) -> bool {
        self.to_string() == other.to_string()
    }
}

/// One cell of the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapCell {
    /// Speed index.
    pub i: usize,
    /// Parameter index.
    pub j: usize,
    /// Speed (m/s).
    pub speed: f64,
    /// Parameter value.
    pub value: f64,
    /// The ends of the small and of the large disturbance.
    pub ends: [CellEnd; 2],
    /// Whether the two disturbances ended on different attractors (module docs).
    pub bistable: bool,
}

/// Whether two ends are different attractors: different classes, or one non-trivial class
/// with amplitudes differing by more than `tol` relative.
pub fn different_attractors(a: &CellEnd, b: &CellEnd, tol: f64) -> bool {
    if a.class == CellClass::Failed || b.class == CellClass::Failed {
        return false;
    }
    if a.class != b.class {
        return true;
    }
    a.class != CellClass::Trivial
        && (a.amplitude - b.amplitude).abs() > tol * a.amplitude.abs().max(b.amplitude.abs())
}

/// Progress report, passed after each finished cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapProgress {
    /// Cells finished (including those read from the journal).
    pub done: usize,
    /// Cells in the map.
    pub total: usize,
    /// The speed of the cell just finished.
    pub speed: f64,
    /// Its parameter value.
    pub value: f64,
}

/// The outcome of [`stability_map`].
#[derive(Debug, Clone, PartialEq)]
pub struct MapOutcome {
    /// The finished cells, speed index fastest (cell `k` is `(k % n_V, k / n_V)` when
    /// complete).
    pub cells: Vec<MapCell>,
    /// Whether every cell is done (false when the progress callback stopped the map).
    pub complete: bool,
    /// Cells computed by this call.
    pub computed: usize,
    /// Cells taken from the journal.
    pub resumed: usize,
}

impl MapOutcome {
    /// Number of cells of each class of disturbance `d` (0 small, 1 large), in the order of
    /// [`CellClass::ALL`].
    pub fn counts(&self, d: usize) -> [usize; 5] {
        let mut c = [0usize; 5];
        for cell in &self.cells {
            c[cell.ends[d.min(1)].class as usize] += 1;
        }
        c
    }

    /// Number of bistable cells.
    pub fn bistable(&self) -> usize {
        self.cells.iter().filter(|c| c.bistable).count()
    }
}

/// Failures of a map.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// Invalid configuration or an unknown parameter name.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// The journal failed.
    #[error(transparent)]
    Journal(#[from] JournalError),
}

/// The end of one disturbance on a model whose parameters are set.
fn run_end<S, const N: usize>(m: &S, cfg: &MapConfig<N>, x0: [f64; N]) -> CellEnd
where
    S: System<N> + Symmetry<N>,
{
    let ro = ReturnOptions {
        minima: true,
        ..cfg.returns
    };
    match poincare_section(m, x0, cfg.method, cfg.opts, &ro, &cfg.rule) {
        Err(e) => CellEnd::failed(CellFailure::Analysis(e)),
        Ok(sec) => {
            let at = classify(m, &sec.returns, &cfg.classify);
            let k = cfg.classify.measure.min(N - 1);
            let amplitude = sec.returns.iter().fold(0.0f64, |a, r| a.max(r.x[k].abs()));
            let (period, returns_per_period) = match at {
                Attractor::Periodic {
                    period,
                    returns_per_period,
                    ..
                } => (period, returns_per_period),
                _ => (f64::NAN, 0),
            };
            CellEnd {
                class: CellClass::of(&at),
                amplitude,
                period,
                returns_per_period,
                failure: None,
            }
        }
    }
}

/// Computes cell `(i, j)`: both parameters set on a copy of `model`, then both disturbances.
pub fn run_cell<S, const N: usize>(model: &S, cfg: &MapConfig<N>, i: usize, j: usize) -> MapCell
where
    S: System<N> + Parametric + Symmetry<N> + Clone,
{
    let speed = cfg.speed.value(i);
    let value = cfg.values.value(j);
    let mut m = model.clone();
    let set = m
        .set(&cfg.parameter, value)
        .and_then(|()| m.set("V", speed));
    let ends = match set {
        Err(error) => {
            let failure = CellFailure::Parameters {
                parameter: cfg.parameter.clone(),
                value,
                speed,
                error,
            };
            [CellEnd::failed(failure.clone()), CellEnd::failed(failure)]
        }
        Ok(()) => [
            run_end(&m, cfg, cfg.disturbances[0].x0),
            run_end(&m, cfg, cfg.disturbances[1].x0),
        ],
    };
    let bistable = different_attractors(&ends[0], &ends[1], cfg.amplitude_tol);
    MapCell {
        i,
        j,
        speed,
        value,
        ends,
        bistable,
    }
}

/// Computes the map of `cfg` over copies of `model` on the current rayon pool, skipping the
/// cells found in `journal` and appending the new ones to it. `progress` is called after each
/// finished cell (from worker threads); `ControlFlow::Break(())` stops the map after the cells
/// in flight (the outcome then says `complete: false`).
///
/// # Errors
/// An invalid configuration, a parameter name the model does not know, a journal that cannot
/// be written. Parameters outside the model's admissible range make failed cells
/// ([`CellClass::Failed`], with the reason), not an error.
pub fn stability_map<S, P, const N: usize>(
    model: &S,
    cfg: &MapConfig<N>,
    journal: Option<&MapJournal>,
    progress: P,
) -> Result<MapOutcome, MapError>
where
    S: System<N> + Parametric + Symmetry<N> + Clone + Sync,
    P: Fn(&MapProgress) -> ControlFlow<()> + Sync,
{
    stability_map_shard(model, cfg, journal, &|_| true, progress)
}

/// [`stability_map`] restricted to the cells `k` (numbered as [`MapConfig::indices`], speed
/// index fastest) for which `owns(k)` holds: one shard of a map split over machines. Each cell
/// depends on nothing but the configuration, so the union of the shards' cells is the single
/// run's, bit for bit. The outcome holds the owned cells in cell order; `complete` says
/// whether all of them are done.
///
/// # Errors
/// As [`stability_map`].
pub fn stability_map_shard<S, P, const N: usize>(
    model: &S,
    cfg: &MapConfig<N>,
    journal: Option<&MapJournal>,
    owns: &(dyn Fn(usize) -> bool + Sync),
    progress: P,
) -> Result<MapOutcome, MapError>
where
    S: System<N> + Parametric + Symmetry<N> + Clone + Sync,
    P: Fn(&MapProgress) -> ControlFlow<()> + Sync,
{
    cfg.validate_for(model)?;
    let total = (0..cfg.cells()).filter(|&k| owns(k)).count();
    let resumed = journal.map_or(0, |jn| {
        (0..cfg.cells())
            .filter(|&k| owns(k))
            .filter(|&k| {
                let (i, j) = cfg.indices(k);
                jn.has(i, j)
            })
            .count()
    });
    let done = AtomicUsize::new(resumed);
    let computed = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let failure: Mutex<Option<JournalError>> = Mutex::new(None);
    let cells: Vec<Option<MapCell>> = (0..cfg.cells())
        .into_par_iter()
        .with_max_len(1)
        .map(|k| {
            if !owns(k) {
                return None;
            }
            let (i, j) = cfg.indices(k);
            if let Some(c) = journal.and_then(|jn| jn.find(i, j)) {
                return Some(c.clone());
            }
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            let cell = run_cell(model, cfg, i, j);
            if let Some(jn) = journal
                && let Err(e) = jn.append(&cell)
            {
                stop.store(true, Ordering::Relaxed);
                let mut f = failure.lock().unwrap_or_else(|e| e.into_inner());
                f.get_or_insert(e);
                return None;
            }
            computed.fetch_add(1, Ordering::Relaxed);
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            let flow = progress(&MapProgress {
                done: d,
                total,
                speed: cell.speed,
                value: cell.value,
            });
            if flow.is_break() {
                stop.store(true, Ordering::Relaxed);
            }
            Some(cell)
        })
        .collect();
    if let Some(e) = failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e.into());
    }
    let cells: Vec<MapCell> = cells.into_iter().flatten().collect();
    Ok(MapOutcome {
        complete: cells.len() == total,
        cells,
        computed: computed.into_inner(),
        resumed,
    })
}

#[cfg(test)]
mod tests;
