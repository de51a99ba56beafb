//! The thread queue of a sweep: the units of consecutive speeds (module docs of
//! [`crate::sweep`], "Parallel and deterministic") are started dearest first on a rayon pool
//! of a chosen size; each finished speed is journaled and reported as progress.

use std::ops::ControlFlow;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use hunting_models::{Parametric, Symmetry};
use hunting_ode::System;

use super::{
    GridOutcome, GridResult, Journal, Pass, Progress, SweepConfig, SweepError, SweepMode,
    classify_result, run_speed,
};
use crate::AnalysisError;
use crate::error::InvalidInput;

/// The order in which the units start: decreasing in their largest grid index (stable, so
/// the passes of a speed keep their order). For the speed `V` the dearest units come first:
/// the steps per second of motion grow with `V` (about 16 at 10.3 m/s, 41 at 25 m/s;
/// docs/benchmarks.md), and the units near the low end, on the stable equilibrium, are the
/// cheapest. Started last, the cheap units fill the end of the sweep, and the thread that
/// finishes first waits less for the other (the order changes no result).
pub(super) fn start_order(units: &[(Pass, Vec<usize>)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..units.len()).collect();
    order.sort_by_key(|&u| std::cmp::Reverse(units[u].1.iter().max().copied()));
    order
}

/// What the threads of a [`sweep`] share.
pub(super) struct Shared<'a, S, P, const N: usize> {
    pub(super) model: &'a S,
    pub(super) cfg: &'a SweepConfig<N>,
    pub(super) journal: Option<&'a Journal<N>>,
    pub(super) progress: P,
    pub(super) total: usize,
    /// Speeds finished, the journal's included.
    pub(super) done: AtomicUsize,
    /// Speeds computed here.
    pub(super) computed: AtomicUsize,
    /// Set to stop after the speeds in flight.
    pub(super) stop: AtomicBool,
    /// The first journal error.
    pub(super) failure: Mutex<Option<SweepError>>,
}

impl<S, P, const N: usize> Shared<'_, S, P, N>
where
    S: System<N> + Parametric + Symmetry<N> + Clone + Sync,
    P: Fn(&Progress) -> ControlFlow<()> + Sync,
{
    /// The speeds `indices` of one unit in turn, each (in follow mode) from the final state of
    /// the one before; a speed in the journal is taken from it.
    pub(super) fn run_unit(&self, pass: Pass, indices: &[usize]) -> Vec<GridResult<N>> {
        let cfg = self.cfg;
        let mut out = Vec::with_capacity(indices.len());
        let mut x0 = cfg.x0;
        let mut warm = cfg.mode == SweepMode::Follow;
        for &i in indices {
            let r = if let Some(old) = self.journal.and_then(|j| j.find(pass, i)) {
                let mut r = old.clone();
                r.attractor = classify_result(self.model, &r, &cfg.classify);
                r
            } else {
                if self.stop.load(Ordering::Relaxed) {
                    break;
                }
                let r = run_speed(self.model, cfg, pass, i, x0, warm);
                if !self.record(&r) {
                    break;
                }
                r
            };
            match (&r.outcome, cfg.mode) {
                (GridOutcome::Done { final_state, .. }, SweepMode::Follow) => {
                    x0 = *final_state;
                    warm = false;
                }
                (GridOutcome::Failed { .. }, SweepMode::Follow) => {
                    x0 = cfg.x0;
                    warm = true;
                }
                _ => {}
            }
            out.push(r);
        }
        out
    }

    /// Appends a computed speed to the journal and reports the progress; false when the
    /// journal failed (the sweep then stops).
    fn record(&self, r: &GridResult<N>) -> bool {
        if let Some(j) = self.journal
            && let Err(e) = j.append(r)
        {
            self.stop.store(true, Ordering::Relaxed);
            let mut f = self.failure.lock().unwrap_or_else(|e| e.into_inner());
            f.get_or_insert(e.into());
            return false;
        }
        self.computed.fetch_add(1, Ordering::Relaxed);
        let d = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let flow = (self.progress)(&Progress {
            done: d,
            total: self.total,
            value: r.value,
            pass: r.pass,
        });
        if flow.is_break() {
            self.stop.store(true, Ordering::Relaxed);
        }
        true
    }
}

/// The most worker threads [`on_threads`] starts: far more than any machine's cores, and few
/// enough that a mistyped count fails at once instead of spending minutes starting threads.
pub const MAX_THREADS: usize = 1024;

/// Runs `f` on a rayon pool of `threads` worker threads (0: one per core) and returns its
/// value with the number of threads used: the way to choose the parallelism of [`super::sweep`].
///
/// # Errors
/// More than [`MAX_THREADS`] threads, or the pool cannot be started.
pub fn on_threads<T: Send, F: FnOnce() -> T + Send>(
    threads: usize,
    f: F,
) -> Result<(T, usize), AnalysisError> {
    if threads > MAX_THREADS {
        return Err(InvalidInput::too_many(
            "worker threads",
            threads,
            MAX_THREADS,
            "",
        ));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| InvalidInput::ThreadPool {
            threads,
            cause: std::sync::Arc::new(e),
        })?;
    let n = pool.current_num_threads();
    Ok((pool.install(f), n))
}
