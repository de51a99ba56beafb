//! Brute-force amplitude (bifurcation) diagrams: sweeps of a parameter with the attractor
//! reached at each value recorded on a Poincare section.
//!
//! # What a sweep computes
//! For each value `V_i = a + (b - a) i / (n - 1)` of the parameter (the speed `V` of Knudsen,
//! Feldberg & True 1992), integrate through a transient, then record `K` maxima of `x1` on the
//! section `x2 = 0` (and the minima between them), with the flange contacts between returns
//! ([`crate::section`]), and classify the attractor ([`crate::attractor`]). The paper's
//! amplitude plots (figures 3, 4, 7-9, 13) are the maxima against `V`.
//!
//! # Follow and fresh modes
//! - **Follow** (`SweepMode::Follow`), as the paper's amplitude plots: each speed starts from
//!   the state at the last recorded maximum of the previous speed, so the sweep stays on one
//!   attractor as long as it exists; sweeping up and sweeping down can end on different
//!   attractors (hysteresis, the pairs of asymmetric orbits). [`Directions::Both`] runs both
//!   passes and keeps both, labelled `up` and `down`.
//! - **Fresh** (`SweepMode::Fresh`): every speed starts from the same initial state
//!   `x0`; the direction plays no role and the rows are labelled `fresh`.
//!
//! # Parallel and deterministic
//! The work is split into units that depend on nothing but the configuration: in fresh mode
//! one unit per speed; in follow mode the speeds of each pass, in sweep order, are cut into
//! chunks of `chunk_len` consecutive speeds (the last one shorter). The first speed of each
//! chunk starts from `x0` with a warm-up of `warmup` seconds before its ordinary transient
//! (so that it can settle on an attractor from the fixed state); the following ones follow.
//! The units run in parallel on the threads of the rayon pool, which take them from a queue,
//! the units of the largest speeds first (`queue::start_order`); each is computed by the same
//! sequence of floating-point operations whatever the number of threads, so the output is the
//! same for any thread count (and any scheduling).
//!
//! The price is that the followed branch restarts from `x0` at each chunk boundary: where two
//! attractors coexist, a chunk can start on another branch than its predecessor ended on. For
//! the commonest case, a pair of asymmetric attractors `A` and `S A` (the symmetry maps one
//! onto the other), the warm-up ends with a deterministic choice of twin: it records
//! [`WARMUP_PROBE`] maxima and minima of `x1` after the warm-up time and, when their mean
//! `x1` is negative, continues from `S x` instead of `x` (the same motion mirrored), so every
//! chunk starts on the twin displaced towards positive `x1`, as a sequential sweep that
//! entered on that twin would stay on it. A single chunk (`chunk_len = 0`) reproduces a
//! strictly sequential sweep, on one thread.
//!
//! # Resuming
//! A [`Journal`] file receives one line per finished speed, appended (and `fsync`ed when
//! asked) as soon as the speed is done, with every `f64` written as the hexadecimal digits of
//! its bits (exact, and several times cheaper to write than the shortest decimal form, which
//! took 3% of a sweep's time). A sweep restarted with the same configuration reads it back,
//! skips the finished speeds and, in follow mode, continues a chunk from the final state of its
//! last finished speed; since every speed starts a fresh integrator from its initial state,
//! the resumed results are bit-for-bit those of an uninterrupted run. A line cut short by a
//! kill is detected (it lacks its end marker) and dropped. The journal starts with a
//! fingerprint of the configuration; a journal of another configuration is refused.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use hunting_models::{Parametric, Symmetry};
use hunting_ode::{MethodKind, Options, System};
use serde::Serialize;

use crate::AnalysisError;
use crate::attractor::{Attractor, ClassifyOptions, classify};
use crate::error::{ErrorChain, InvalidInput};
use crate::section::{ContactRule, Return, ReturnOptions, ReturnStop, poincare_section};

/// The most values a [`ParameterGrid`] may have: the sweep keeps every speed's result in memory
/// (the figure-4 sweep has 1400).
pub const MAX_POINTS: usize = 10_000_000;

/// An evenly spaced grid of `points` parameter values from `start` to `end` inclusive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParameterGrid {
    /// First value.
    pub start: f64,
    /// Last value.
    pub end: f64,
    /// Number of values.
    pub points: usize,
}

impl ParameterGrid {
    /// A grid from `start` to `end` with `points` values (`points = 1`: `start` alone).
    ///
    /// # Errors
    /// Non-finite ends, `start >= end` (an empty or reversed range), zero points or more than
    /// [`MAX_POINTS`].
    ///
    /// ```
    /// use hunting_analysis::sweep::ParameterGrid;
    /// use hunting_analysis::{AnalysisError, InvalidInput, RangeFault};
    ///
    /// let g = ParameterGrid::new(10.0, 10.7, 8).unwrap();
    /// assert_eq!((g.value(0), g.value(7)), (10.0, 10.7));
    /// // A reversed range is a typed error: the caller matches the fault, not a message.
    /// let e = ParameterGrid::new(10.7, 10.0, 8).unwrap_err();
    /// assert!(matches!(
    ///     e,
    ///     AnalysisError::InvalidInput(InvalidInput::Range { fault: RangeFault::Reversed, .. })
    /// ));
    /// assert_eq!(e.to_string(), "invalid input: parameter range 10.7:10 is reversed; give start < end");
    /// ```
    pub fn new(start: f64, end: f64, points: usize) -> Result<Self, AnalysisError> {
        InvalidInput::range("parameter range", start, end, true)?;
        if points == 0 {
            return Err(InvalidInput::too_few("points", 0, 1, ""));
        }
        if points > MAX_POINTS {
            return Err(InvalidInput::too_many(
                "points",
                points,
                MAX_POINTS,
                " (every speed's result is kept in memory)",
            ));
        }
        Ok(Self { start, end, points })
    }

    /// Value `i` (`0 <= i < points`).
    pub fn value(&self, i: usize) -> f64 {
        if self.points == 1 {
            return self.start;
        }
        if i + 1 == self.points {
            return self.end;
        }
        self.start + (self.end - self.start) * (i as f64 / (self.points - 1) as f64)
    }
}

/// Which passes a follow-mode sweep makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Directions {
    /// Increasing speed.
    Up,
    /// Decreasing speed.
    Down,
    /// Both, up first.
    Both,
}

/// How each speed's initial state is chosen (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SweepMode {
    /// From the attractor of the previous speed.
    Follow,
    /// From the configured `x0`.
    Fresh,
}

/// The pass a result belongs to, written as `up`, `down` or `fresh`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Pass {
    /// Follow mode, increasing speed.
    Up,
    /// Follow mode, decreasing speed.
    Down,
    /// Fresh mode.
    Fresh,
}

impl Pass {
    /// `up`, `down` or `fresh`.
    pub fn name(self) -> &'static str {
        match self {
            Pass::Up => "up",
            Pass::Down => "down",
            Pass::Fresh => "fresh",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        match s {
            "up" => Some(Pass::Up),
            "down" => Some(Pass::Down),
            "fresh" => Some(Pass::Fresh),
            _ => None,
        }
    }
}

/// The configuration of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepConfig<const N: usize> {
    /// Name of the swept parameter ([`Parametric::set`]), `"V"` for the speed.
    pub parameter: &'static str,
    /// The parameter values.
    pub grid: ParameterGrid,
    /// Passes (follow mode).
    pub directions: Directions,
    /// Follow or fresh.
    pub mode: SweepMode,
    /// Initial state of fresh speeds and of the first speed of each chunk.
    pub x0: [f64; N],
    /// Section, transient and number of maxima per speed (`minima` is ignored: minima are
    /// always recorded, the classification needs them).
    pub returns: ReturnOptions,
    /// Warm-up of the first speed of each follow-mode chunk (s), before its transient.
    pub warmup: f64,
    /// Speeds per follow-mode chunk; 0 for a single chunk per pass.
    pub chunk_len: usize,
    /// Integration method.
    pub method: MethodKind,
    /// Integrator options.
    pub opts: Options,
    /// Which surface crossings are contacts.
    pub rule: ContactRule,
    /// Attractor classification.
    pub classify: ClassifyOptions,
}

impl<const N: usize> SweepConfig<N> {
    /// Checks the configuration.
    ///
    /// # Errors
    /// Invalid return options or a negative or non-finite warm-up.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        self.returns.validate(N)?;
        InvalidInput::require(
            self.warmup.is_finite() && self.warmup >= 0.0,
            "warm-up",
            self.warmup,
            " s",
            "finite and not negative",
        )?;
        InvalidInput::finite_state(&self.x0)
    }

    /// The passes this configuration makes.
    pub fn passes(&self) -> Vec<Pass> {
        match (self.mode, self.directions) {
            (SweepMode::Fresh, _) => vec![Pass::Fresh],
            (SweepMode::Follow, Directions::Up) => vec![Pass::Up],
            (SweepMode::Follow, Directions::Down) => vec![Pass::Down],
            (SweepMode::Follow, Directions::Both) => vec![Pass::Up, Pass::Down],
        }
    }

    /// The grid indices of a pass in sweep order.
    pub fn order(&self, pass: Pass) -> Vec<usize> {
        let n = self.grid.points;
        match pass {
            Pass::Down => (0..n).rev().collect(),
            _ => (0..n).collect(),
        }
    }

    /// Total number of speeds over all passes.
    pub fn total(&self) -> usize {
        self.passes().len() * self.grid.points
    }

    /// A text that identifies everything the results depend on (not the classification):
    /// hashed into the journal's fingerprint.
    pub fn identity(&self) -> String {
        format!(
            "parameter={} grid={:?} directions={:?} mode={:?} x0={:?} returns={:?} warmup={:?} chunk_len={} method={} opts={:?} rule={:?}",
            self.parameter,
            self.grid,
            self.directions,
            self.mode,
            self.x0,
            self.returns,
            self.warmup,
            self.chunk_len,
            self.method,
            self.opts,
            self.rule
        )
    }

    /// The work units (module docs): `(pass, grid indices in sweep order)`, numbered in this
    /// order (the items of a sharded sweep: shard `K/N` computes the units `u` with
    /// `u % N == K - 1`, see [`sweep_shard`]).
    pub fn units(&self) -> Vec<(Pass, Vec<usize>)> {
        let mut units = Vec::new();
        for pass in self.passes() {
            let order = self.order(pass);
            match self.mode {
                SweepMode::Fresh => units.extend(order.into_iter().map(|i| (pass, vec![i]))),
                SweepMode::Follow => {
                    let len = if self.chunk_len == 0 {
                        order.len()
                    } else {
                        self.chunk_len
                    };
                    units.extend(order.chunks(len).map(|c| (pass, c.to_vec())));
                }
            }
        }
        units
    }
}

/// What happened at one speed.
#[derive(Debug, Clone, PartialEq)]
pub enum GridOutcome<const N: usize> {
    /// Returns were recorded.
    Done {
        /// Maxima and minima in time order.
        returns: Vec<Return<N>>,
        /// How the recording ended.
        stop: ReturnStop,
        /// State at the last maximum (the next speed starts there in follow mode).
        final_state: [f64; N],
        /// Time of the final state (s).
        t_final: f64,
    },
    /// The integration failed (the next speed of a chunk restarts from `x0` with the warm-up).
    Failed {
        /// What went wrong.
        message: String,
    },
}

/// The result at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct GridResult<const N: usize> {
    /// The pass.
    pub pass: Pass,
    /// Grid index.
    pub index: usize,
    /// Parameter value.
    pub value: f64,
    /// What happened.
    pub outcome: GridOutcome<N>,
    /// The classification of the attractor (`None` after a failure).
    pub attractor: Option<Attractor>,
}

impl<const N: usize> GridResult<N> {
    /// The recorded returns (empty after a failure).
    pub fn returns(&self) -> &[Return<N>] {
        match &self.outcome {
            GridOutcome::Done { returns, .. } => returns,
            GridOutcome::Failed { .. } => &[],
        }
    }
}

/// Progress report, passed after each finished speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Speeds finished (including those read from the journal).
    pub done: usize,
    /// Speeds in the sweep.
    pub total: usize,
    /// The parameter value just finished.
    pub value: f64,
    /// Its pass.
    pub pass: Pass,
}

/// The outcome of [`sweep`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOutcome<const N: usize> {
    /// Results in output order: by pass (up, down, fresh), then in sweep order.
    pub results: Vec<GridResult<N>>,
    /// Whether every speed is done (false when the progress callback stopped the sweep).
    pub complete: bool,
    /// Speeds computed by this call.
    pub computed: usize,
    /// Speeds taken from the journal.
    pub resumed: usize,
}

/// Failures of a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// Invalid configuration.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// The journal could not be read or written.
    #[error("journal {path}: {action}")]
    Io {
        /// The journal file.
        path: PathBuf,
        /// What was being done.
        action: &'static str,
        /// The cause.
        source: std::io::Error,
    },
    /// The journal belongs to another configuration.
    #[error(
        "journal {path} was written by a sweep with other arguments or parameters; rerun with those, or discard it (--restart)"
    )]
    Mismatch {
        /// The journal file.
        path: PathBuf,
    },
    /// A journal line could not be read back.
    #[error("journal {path}, line {line}: {message}")]
    Corrupt {
        /// The journal file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// Returns of each kind recorded at the end of a follow-mode warm-up to choose the twin of an
/// asymmetric attractor (module docs).
pub const WARMUP_PROBE: usize = 32;

/// The state after the follow-mode warm-up from `x0` (module docs): `warmup` seconds, then
/// [`WARMUP_PROBE`] maxima and the minima between them; mirrored by `S` when their mean `x1`
/// is negative.
fn warm_up<S, const N: usize>(
    m: &S,
    cfg: &SweepConfig<N>,
    x0: [f64; N],
) -> Result<[f64; N], AnalysisError>
where
    S: System<N> + Symmetry<N>,
{
    let ro = ReturnOptions {
        transient: cfg.warmup,
        maxima: WARMUP_PROBE,
        minima: true,
        ..cfg.returns
    };
    let k = cfg.classify.measure.min(N - 1);
    let (mut sum, mut n) = (0.0f64, 0usize);
    let run = crate::section::collect_returns(m, x0, cfg.method, cfg.opts, &ro, &cfg.rule, |r| {
        sum += r.x[k];
        n += 1;
    })?;
    if n > 0 && sum < 0.0 {
        Ok(m.symmetry(&run.final_state))
    } else {
        Ok(run.final_state)
    }
}

/// Integrates one speed from `x0` (after a warm-up when `warm`) with the ordinary transient.
fn run_speed<S, const N: usize>(
    model: &S,
    cfg: &SweepConfig<N>,
    pass: Pass,
    index: usize,
    x0: [f64; N],
    warm: bool,
) -> GridResult<N>
where
    S: System<N> + Parametric + Symmetry<N> + Clone,
{
    let speed = cfg.grid.value(index);
    let mut m = model.clone();
    let record = |m: &S| -> Result<GridOutcome<N>, AnalysisError> {
        let start = if warm { warm_up(m, cfg, x0)? } else { x0 };
        let ro = ReturnOptions {
            minima: true,
            ..cfg.returns
        };
        let sec = poincare_section(m, start, cfg.method, cfg.opts, &ro, &cfg.rule)?;
        Ok(GridOutcome::Done {
            returns: sec.returns,
            stop: sec.run.stop,
            final_state: sec.run.final_state,
            t_final: sec.run.t_final,
        })
    };
    let outcome = match m.set(cfg.parameter, speed) {
        Err(e) => GridOutcome::Failed {
            message: ErrorChain(&e).to_string(),
        },
        Ok(()) => record(&m).unwrap_or_else(|e| GridOutcome::Failed {
            message: ErrorChain(&e).to_string(),
        }),
    };
    let mut r = GridResult {
        pass,
        index,
        value: speed,
        outcome,
        attractor: None,
    };
    r.attractor = classify_result(model, &r, &cfg.classify);
    r
}

fn classify_result<Sym: Symmetry<N>, const N: usize>(
    sym: &Sym,
    r: &GridResult<N>,
    opts: &ClassifyOptions,
) -> Option<Attractor> {
    match &r.outcome {
        GridOutcome::Done { returns, .. } => Some(classify(sym, returns, opts)),
        GridOutcome::Failed { .. } => None,
    }
}

/// Runs the sweep of `cfg` over copies of `model` on the current rayon pool (install a pool
/// to choose the thread count), skipping the speeds found in `journal` and appending the new
/// ones to it. `progress` is called after each finished speed (from worker threads);
/// returning `ControlFlow::Break(())` stops the sweep after the speeds in flight (the outcome
/// then says `complete: false`).
///
/// # Errors
/// An invalid configuration, a journal that cannot be written. A failed integration at one
/// speed is a result ([`GridOutcome::Failed`]), not an error.
pub fn sweep<S, P, const N: usize>(
    model: &S,
    cfg: &SweepConfig<N>,
    journal: Option<&Journal<N>>,
    progress: P,
) -> Result<SweepOutcome<N>, SweepError>
where
    S: System<N> + Parametric + Symmetry<N> + Clone + Sync,
    P: Fn(&Progress) -> ControlFlow<()> + Sync,
{
    sweep_shard(model, cfg, journal, &|_| true, progress)
}

/// [`sweep`] restricted to the work units `u` (numbered as [`SweepConfig::units`]) for which
/// `owns(u)` holds: the computation of one shard of a sweep split over machines. Every unit
/// depends on nothing but the configuration, so the union of the shards' results is the
/// single run's, bit for bit. The outcome holds the owned units' results in unit order, and
/// `complete` says whether all of them are done.
///
/// # Errors
/// As [`sweep`].
pub fn sweep_shard<S, P, const N: usize>(
    model: &S,
    cfg: &SweepConfig<N>,
    journal: Option<&Journal<N>>,
    owns: &(dyn Fn(usize) -> bool + Sync),
    progress: P,
) -> Result<SweepOutcome<N>, SweepError>
where
    S: System<N> + Parametric + Symmetry<N> + Clone + Sync,
    P: Fn(&Progress) -> ControlFlow<()> + Sync,
{
    cfg.validate()?;
    // The model must accept the parameter name before any work starts.
    model
        .clone()
        .set(cfg.parameter, cfg.grid.value(0))
        .map_err(AnalysisError::from)?;
    let units = cfg.units();
    let total: usize = (0..units.len())
        .filter(|&u| owns(u))
        .map(|u| units[u].1.len())
        .sum();
    let resumed = journal.map_or(0, |j| {
        (0..units.len())
            .filter(|&u| owns(u))
            .flat_map(|u| {
                let (pass, indices) = &units[u];
                indices.iter().map(move |&i| (*pass, i))
            })
            .filter(|&(p, i)| j.find(p, i).is_some())
            .count()
    });
    let shared = Shared {
        model,
        cfg,
        journal,
        progress,
        total,
        done: AtomicUsize::new(resumed),
        computed: AtomicUsize::new(0),
        stop: AtomicBool::new(false),
        failure: Mutex::new(None),
    };

    // A queue of units in `start_order`, drained by every thread of the pool: an idle thread
    // takes the next unit not yet started, so the tail of the sweep is the last unit started.
    let order: Vec<usize> = start_order(&units)
        .into_iter()
        .filter(|&u| owns(u))
        .collect();
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Vec<GridResult<N>>>> =
        units.iter().map(|_| Mutex::new(Vec::new())).collect();
    rayon::broadcast(|_| {
        while let Some(&u) = order.get(next.fetch_add(1, Ordering::Relaxed)) {
            let (pass, indices) = &units[u];
            let out = shared.run_unit(*pass, indices);
            *slots[u].lock().unwrap_or_else(|e| e.into_inner()) = out;
        }
    });
    let Shared {
        failure, computed, ..
    } = shared;
    if let Some(e) = failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    let results: Vec<GridResult<N>> = slots
        .into_iter()
        .flat_map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner()))
        .collect();
    let complete = results.len() == total;
    Ok(SweepOutcome {
        results,
        complete,
        computed: computed.into_inner(),
        resumed,
    })
}

mod journal;
mod queue;

pub use journal::Journal;
pub use queue::{MAX_THREADS, on_threads};
use queue::{Shared, start_order};

#[cfg(test)]
mod tests;
