//! A small work pool for the diagram driver: tasks with an id and a priority class run on
//! `workers` scoped threads; the driver collects the results by id. The driver makes every
//! decision in a fixed (sequential) order from the results, so the diagram does not depend
//! on the number of workers or on the order in which tasks finish; the pool only lets the
//! independent tasks (branches, attractor searches) run at the same time.

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::sync::{Condvar, Mutex, MutexGuard};

/// Priority classes: the lowest number runs first.
pub(crate) const CLASSES: usize = 3;

/// A finished task: its id and its result (or the message of its panic).
pub(crate) type Done<T> = (usize, Result<T, String>);

/// A task: runs once on some worker.
pub(crate) type Task<'a, T> = Box<dyn FnOnce() -> T + Send + 'a>;

struct State<'a, T> {
    pending: [VecDeque<(usize, Task<'a, T>)>; CLASSES],
    done: BTreeMap<usize, Result<T, String>>,
    cancelled: BTreeSet<usize>,
    completions: usize,
    shutdown: bool,
}

/// The pool (shared between the driver and the workers).
pub(crate) struct Pool<'a, T> {
    state: Mutex<State<'a, T>>,
    work: Condvar,
    finished: Condvar,
}

impl<'a, T: Send> Pool<'a, T> {
    /// An empty pool.
    pub(crate) fn new() -> Self {
        Self {
            state: Mutex::new(State {
                pending: std::array::from_fn(|_| VecDeque::new()),
                done: BTreeMap::new(),
                cancelled: BTreeSet::new(),
                completions: 0,
                shutdown: false,
            }),
            work: Condvar::new(),
            finished: Condvar::new(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, State<'a, T>> {
        // A panicking task is caught in `worker`, so the lock is never poisoned by one; if it
        // were, the data is still consistent (every update is a single push or remove).
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Queues a task.
    pub(crate) fn submit(&self, id: usize, class: usize, task: Task<'a, T>) {
        let mut s = self.lock();
        s.pending[class.min(CLASSES - 1)].push_back((id, task));
        drop(s);
        self.work.notify_one();
    }

    /// Moves a queued task to class 0 (it is needed now).
    pub(crate) fn promote(&self, id: usize) {
        let mut s = self.lock();
        for c in 1..CLASSES {
            if let Some(k) = s.pending[c].iter().position(|(i, _)| *i == id) {
                if let Some(t) = s.pending[c].remove(k) {
                    s.pending[0].push_back(t);
                }
                return;
            }
        }
    }

    /// Drops a task: removed if still queued, its result discarded if running or done.
    pub(crate) fn cancel(&self, id: usize) {
        let mut s = self.lock();
        for c in 0..CLASSES {
            if let Some(k) = s.pending[c].iter().position(|(i, _)| *i == id) {
                s.pending[c].remove(k);
                return;
            }
        }
        if s.done.remove(&id).is_none() {
            s.cancelled.insert(id);
        }
    }

    /// Takes every finished result; `seen` is the completion count the caller has handled.
    pub(crate) fn harvest(&self) -> (Vec<Done<T>>, usize) {
        let mut s = self.lock();
        let out = std::mem::take(&mut s.done).into_iter().collect();
        (out, s.completions)
    }

    /// Waits until more than `seen` tasks have completed.
    pub(crate) fn wait(&self, seen: usize) {
        let mut s = self.lock();
        while s.completions <= seen && !s.shutdown {
            s = self.finished.wait(s).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// Ends the workers once their current tasks are done (queued tasks are dropped).
    pub(crate) fn shutdown(&self) {
        let mut s = self.lock();
        s.shutdown = true;
        for q in &mut s.pending {
            q.clear();
        }
        drop(s);
        self.work.notify_all();
        self.finished.notify_all();
    }

    /// The worker loop: runs tasks, highest priority first, until shut down.
    pub(crate) fn worker(&self) {
        loop {
            let mut s = self.lock();
            let next = loop {
                if s.shutdown {
                    return;
                }
                if let Some(t) = s.pending.iter_mut().find_map(|q| q.pop_front()) {
                    break t;
                }
                s = self.work.wait(s).unwrap_or_else(|e| e.into_inner());
            };
            drop(s);
            let (id, task) = next;
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(task)).map_err(|e| {
                e.downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| e.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "a task panicked".into())
            });
            let mut s = self.lock();
            if !s.cancelled.remove(&id) {
                s.done.insert(id, r);
            }
            s.completions += 1;
            drop(s);
            self.finished.notify_all();
        }
    }
}
