//! The diagram driver: decides, in a fixed order, which branches are followed (the Hopf
//! branch, the branches switched onto at its pitchforks and period doublings, the orbits a
//! branch ends on, then the seeds), and runs the independent work (following a branch,
//! switching, searching an attractor) on a [`Pool`] as soon as it is known or likely to be
//! needed. Every decision is taken from completed results in the order of the sequential
//! algorithm, so the diagram is the same for any number of threads; work that turns out not to
//! be needed (a speculatively followed seed that lies on a branch computed before it in that
//! order) is discarded.

use std::collections::{BTreeMap, VecDeque};

use hunting_models::Parametric;
use hunting_ode::System;

use super::pool::{Pool, Task};
use super::tasks::{Followed, FoundSeed, Out, follow, reversed, switch};
use super::{
    BranchRecord, Diagram, DiagramConfig, FoundOrbit, PointRecord, Seeding, find_periodic_orbit,
    gap_samples, on_known_branch, seed_from_orbit, stable_gaps,
};
use crate::bifurcation::{BranchStart, Kind, SpecialPoint, classify, symmetry_defect};
use crate::continuation::{Point, Stop};
use crate::equilibrium::HopfPoint;
use crate::error::ErrorChain;
use crate::periodic::{Integration, OrbitInfo};

type Matrix<const N: usize> = [[f64; N]; N];

/// A finished switch: the follow task of the new branch with its bookkeeping, and the one of
/// the arm back towards the pitchfork; or why switching failed.
type Switched = Result<(usize, Meta, Option<(usize, Meta)>), String>;

/// Bookkeeping of a branch to follow.
#[derive(Clone)]
struct Meta {
    origin: String,
    parent: Option<usize>,
    depth: usize,
    switch: Option<(Kind, f64, f64)>,
    seed_back: bool,
    p: f64,
    period: f64,
    symmetric: bool,
}

enum Entry {
    Follow(usize, Meta),
    Switch {
        task: usize,
        sp: Box<SpecialPoint>,
        parent: usize,
        depth: usize,
    },
}

/// A seed from the sweep: an attractor search at one speed.
struct SweepSeed<S, const N: usize, const D: usize> {
    speed: f64,
    task: usize,
    done: bool,
    found: Option<FoundOrbit>,
    note: Option<String>,
    first: Option<Point<OrbitInfo>>,
    start: Option<BranchStart<S, N, D>>,
    spec: Option<(usize, usize)>,
}

impl<S, const N: usize, const D: usize> SweepSeed<S, N, D> {
    /// A search at `speed` submitted as task `task`, not yet done.
    fn pending(speed: f64, task: usize) -> Self {
        Self {
            speed,
            task,
            done: false,
            found: None,
            note: None,
            first: None,
            start: None,
            spec: None,
        }
    }
}

struct Driver<'p, 'a, S, const N: usize, const D: usize> {
    pool: &'p Pool<'a, Out<S, N, D>>,
    symmetry: Option<Matrix<N>>,
    config: &'a DiagramConfig,
    out: Diagram,
    branch_specials: Vec<Vec<SpecialPoint>>,
    switched: Vec<(Kind, f64, f64)>,
    queue: VecDeque<Entry>,
    next_id: usize,
    seen: usize,
    followed: BTreeMap<usize, Result<Box<Followed<S, N, D>>, String>>,
    switches: BTreeMap<usize, Switched>,
    switch_kind: BTreeMap<usize, Kind>,
    sweep: Vec<SweepSeed<S, N, D>>,
    notes: Vec<String>,
    /// Period of the first orbit of the first start (for the speculation before any branch
    /// is known).
    first_period: Option<f64>,
}

/// Whether two attractors look like the same family (same symmetry, maxima count and
/// period within 2 %): a seed like an earlier speculated one waits for that one's branch.
fn similar(a: &FoundOrbit, b: &FoundOrbit) -> bool {
    a.symmetric == b.symmetric
        && a.maxima == b.maxima
        && (a.period - b.period).abs() < 0.02 * a.period.max(b.period)
}

impl<'p, 'a, S, const N: usize, const D: usize> Driver<'p, 'a, S, N, D>
where
    S: System<N> + Parametric + Clone + Send + Sync + 'a,
{
    fn id(&mut self) -> usize {
        self.next_id += 1;
        self.next_id
    }

    fn meta_of(start: &BranchStart<S, N, D>, origin: String, parent: Option<usize>) -> Meta {
        Meta {
            origin,
            parent,
            depth: 0,
            switch: None,
            seed_back: false,
            p: start.first.p,
            period: start.first.info.period,
            symmetric: start.engine.problem.is_symmetric(),
        }
    }

    fn submit_follow(&mut self, start: BranchStart<S, N, D>, class: usize) -> usize {
        let id = self.id();
        let sym = self.symmetry;
        let collapse = 0.5 * self.config.hopf_amplitude;
        let task: Task<'a, Out<S, N, D>> = Box::new(move || follow(start, sym, collapse));
        self.pool.submit(id, class, task);
        id
    }

    /// Collects finished results; turns finished switches into follow tasks and speculates
    /// on the seeds found so far.
    fn harvest(&mut self) {
        let (res, seen) = self.pool.harvest();
        self.seen = seen;
        for (id, r) in res {
            match r {
                Err(panic) => {
                    if let Some(s) = self.sweep.iter_mut().find(|s| s.task == id) {
                        s.done = true;
                        s.note = Some(format!("search failed: {panic}"));
                    } else if self.switch_kind.contains_key(&id) {
                        self.switches.insert(id, Err(panic));
                    } else {
                        self.followed.insert(id, Err(panic));
                    }
                }
                Ok(Out::Followed(f)) => {
                    self.followed.insert(id, Ok(f));
                }
                Ok(Out::Switched(r)) => {
                    let v = match *r {
                        Ok(start) => {
                            // After a pitchfork also the short arm back towards it.
                            let towards = (self.switch_kind.get(&id)
                                == Some(&Kind::SymmetryBreaking))
                            .then(|| reversed(&start));
                            let m = Self::meta_of(&start, String::new(), None);
                            let fwd = self.submit_follow(start, 0);
                            let back = towards.map(|t| {
                                let mt = Self::meta_of(&t, String::new(), None);
                                (self.submit_follow(t, 0), mt)
                            });
                            Ok((fwd, m, back))
                        }
                        Err(e) => Err(ErrorChain(&e).to_string()),
                    };
                    self.switches.insert(id, v);
                }
                Ok(Out::Found(f)) => {
                    let Some(s) = self.sweep.iter_mut().find(|s| s.task == id) else {
                        continue;
                    };
                    s.done = true;
                    let FoundSeed { found, start } = *f;
                    match (found, start) {
                        (Ok(Some(f)), Some(Ok(st))) => {
                            s.first = Some(st.first.clone());
                            s.start = Some(st);
                            s.found = Some(f);
                        }
                        (Ok(Some(f)), Some(Err(e))) => {
                            s.note = Some(format!(
                                "periodic attractor (period {:.6} s) did not converge: {}",
                                f.period,
                                ErrorChain(&e)
                            ));
                        }
                        (Ok(_), _) => {
                            s.note = Some("no periodic attractor (chaos or long transient)".into())
                        }
                        (Err(e), _) => s.note = Some(ErrorChain(&e).to_string()),
                    }
                }
            }
        }
        self.speculate();
    }

    /// Follows seeds ahead of their turn (low priority) when no computed branch holds them
    /// and no similar seed is already being followed: the ones far from the special points
    /// found so far first (near them the switched branches are likely to pass).
    fn speculate(&mut self) {
        // Before any branch is known, only seeds much longer than the first orbit (unlikely
        // to lie on the branch that starts with it) are worth following ahead.
        let long = match (self.out.branches.is_empty(), self.first_period) {
            (false, _) => 0.0,
            (true, Some(t)) => 1.5 * t,
            (true, None) => return,
        };
        let mut cand: Vec<(f64, usize)> = Vec::new();
        for (i, s) in self.sweep.iter().enumerate() {
            let (Some(f), Some(first), true) = (&s.found, &s.first, s.start.is_some()) else {
                continue;
            };
            if f.period <= long {
                continue;
            }
            if s.spec.is_some()
                || on_known_branch(&self.out.branches, first.p, &first.info).is_some()
            {
                continue;
            }
            let twin = self
                .sweep
                .iter()
                .any(|o| o.spec.is_some() && o.found.as_ref().is_some_and(|g| similar(f, g)));
            if twin {
                continue;
            }
            let dist = self
                .out
                .special
                .iter()
                .filter(|sp| matches!(sp.kind, Kind::SymmetryBreaking | Kind::PeriodDoubling))
                .map(|sp| (sp.value - s.speed).abs())
                .fold(f64::INFINITY, f64::min);
            cand.push((dist, i));
        }
        cand.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        for (_, i) in cand {
            // Re-check the twin rule against the seeds speculated in this round.
            let f = self.sweep[i].found.clone();
            if let Some(f) = &f
                && self
                    .sweep
                    .iter()
                    .any(|o| o.spec.is_some() && o.found.as_ref().is_some_and(|g| similar(f, g)))
            {
                continue;
            }
            let Some(start) = self.sweep[i].start.take() else {
                continue;
            };
            let back = reversed(&start);
            let a = self.submit_follow(start, 2);
            let b = self.submit_follow(back, 2);
            self.sweep[i].spec = Some((a, b));
        }
    }

    fn wait_followed(&mut self, id: usize) -> Result<Box<Followed<S, N, D>>, String> {
        self.pool.promote(id);
        loop {
            self.harvest();
            if let Some(r) = self.followed.remove(&id) {
                return r;
            }
            self.pool.wait(self.seen);
        }
    }

    fn wait_switch(&mut self, task: usize) -> Switched {
        self.pool.promote(task);
        loop {
            self.harvest();
            if let Some(r) = self.switches.remove(&task) {
                return r;
            }
            self.pool.wait(self.seen);
        }
    }

    fn wait_sweep(&mut self, i: usize) {
        self.pool.promote(self.sweep[i].task);
        loop {
            self.harvest();
            if self.sweep[i].done {
                return;
            }
            self.pool.wait(self.seen);
        }
    }

    /// Whether an orbit at `(p, period)` is already queued to be followed.
    fn queued(&self, p: f64, t: f64, symmetric_only: bool) -> bool {
        self.queue.iter().any(|e| match e {
            Entry::Follow(_, m) => {
                (!symmetric_only || m.symmetric)
                    && (m.p - p).abs() < 2e-2
                    && (m.period - t).abs() < 1e-3 * t
            }
            _ => false,
        })
    }

    /// Processes the queue in order until it is empty.
    fn drain(&mut self) {
        while let Some(entry) = self.queue.pop_front() {
            if self.out.branches.len() >= self.config.max_branches {
                // Drop what is left (its tasks are cancelled).
                self.cancel_entry(&entry);
                while let Some(e) = self.queue.pop_front() {
                    self.cancel_entry(&e);
                }
                return;
            }
            match entry {
                Entry::Switch {
                    task,
                    sp,
                    parent,
                    depth,
                } => match self.wait_switch(task) {
                    Ok((fwd, mut m, towards)) => {
                        m.origin =
                            format!("{} at {:.6} on branch {parent}", sp.kind.name(), sp.value);
                        m.parent = Some(parent);
                        m.depth = depth;
                        m.switch = Some((sp.kind, sp.value, sp.period));
                        let mut front = vec![Entry::Follow(fwd, m)];
                        // After a pitchfork also the short arm back towards it, which may hold
                        // bifurcations between the pitchfork and the first point.
                        if let Some((back, mut mt)) = towards {
                            mt.origin = format!(
                                "{} at {:.6} on branch {parent} (towards it)",
                                sp.kind.name(),
                                sp.value
                            );
                            mt.parent = Some(parent);
                            mt.depth = depth;
                            front.push(Entry::Follow(back, mt));
                        }
                        for e in front.into_iter().rev() {
                            self.queue.push_front(e);
                        }
                    }
                    Err(e) => self.out.errors.push(format!(
                        "switching at the {} point {:.6} of branch {parent}: {e}",
                        sp.kind.name(),
                        sp.value
                    )),
                },
                Entry::Follow(id, m) => self.run_follow(id, m),
            }
        }
    }

    fn cancel_entry(&mut self, e: &Entry) {
        match e {
            Entry::Follow(id, _) => self.pool.cancel(*id),
            Entry::Switch { task, .. } => self.pool.cancel(*task),
        }
    }

    fn run_follow(&mut self, id: usize, m: Meta) {
        if m.seed_back
            && self
                .out
                .branches
                .last()
                .is_some_and(|b| b.stop == "closed loop")
        {
            self.pool.cancel(id);
            return; // the forward pass of this seed closed on itself
        }
        // A switch whose point another branch already passed through is not followed again.
        if let Some((kind, p, t)) = m.switch {
            let seen = self
                .out
                .branches
                .iter()
                .zip(&self.branch_specials)
                .any(|(b, sps)| {
                    !b.symmetric
                        && sps.iter().any(|s| {
                            matches!(
                                s.kind,
                                Kind::Fold | Kind::BranchPoint | Kind::SymmetryBreaking
                            ) && (s.value - p).abs() < 1e-3
                                && (s.period - t).abs() < 1e-3 * t
                        })
                });
            if seen {
                self.pool.cancel(id);
                self.out.errors.push(format!(
                    "not followed: the {} point {p:.6} was already reached by a computed branch",
                    kind.name()
                ));
                return;
            }
        }
        let f = match self.wait_followed(id) {
            Ok(f) => f,
            Err(panic) => {
                self.out.errors.push(format!(
                    "following the branch '{}' failed: {panic}",
                    m.origin
                ));
                return;
            }
        };
        self.process(m, *f);
    }

    /// Submits a branch switch at every converged pitchfork of a symmetric branch and
    /// period doubling of a general one among `specials` of branch `id` (found at `depth`),
    /// except where one was switched at already.
    fn submit_switches(
        &mut self,
        start: &BranchStart<S, N, D>,
        specials: &[SpecialPoint],
        id: usize,
        depth: usize,
    ) {
        let symmetric = start.engine.problem.is_symmetric();
        for sp in specials {
            let can = matches!(
                (sp.kind, symmetric),
                (Kind::SymmetryBreaking, true) | (Kind::PeriodDoubling, false)
            );
            if !can || !sp.converged {
                continue;
            }
            let dup = self.switched.iter().any(|&(k, p, t)| {
                k == sp.kind && (p - sp.value).abs() < 1e-4 && (t - sp.period).abs() < 1e-4 * t
            });
            if dup {
                continue;
            }
            self.switched.push((sp.kind, sp.value, sp.period));
            let task = self.id();
            let parent = start.engine.problem.clone();
            let spc = sp.clone();
            let config = self.config;
            let t: Task<'a, Out<S, N, D>> = Box::new(move || switch(parent, &spc, config));
            self.switch_kind.insert(task, sp.kind);
            self.pool.submit(task, 0, t);
            self.queue.push_back(Entry::Switch {
                task,
                sp: Box::new(sp.clone()),
                parent: id,
                depth: depth + 1,
            });
        }
    }

    /// Records a followed branch and queues what it leads to.
    fn process(&mut self, m: Meta, f: Followed<S, N, D>) {
        let Followed {
            start,
            branch,
            covered,
            wall,
        } = f;
        let symmetric = start.engine.problem.is_symmetric();
        let sym_mat = self.symmetry;
        let defect = |info: &OrbitInfo, _p: f64| -> Option<f64> {
            let s = sym_mat?;
            Some(info.profile.symmetry_defect(&s, &info.x0)).filter(|d| d.is_finite())
        };
        let id = self.out.branches.len();
        let mut specials = classify(&branch, symmetric, defect);
        for sp in &mut specials {
            sp.branch = id;
        }
        self.out.branches.push(BranchRecord {
            id,
            symmetric,
            origin: m.origin.clone(),
            parent: m.parent,
            points: branch.points.iter().map(PointRecord::of).collect(),
            stop: branch.stop.to_string(),
            failures: branch.failures,
            wall_s: wall,
        });
        let depth = m.depth;
        if depth < self.config.depth {
            self.submit_switches(&start, &specials, id, depth);
        }
        let param_name = start.engine.problem.parameter().to_string();
        let integ = start.engine.problem.integration;
        let model = start.engine.problem.system().clone();
        // A branch that ran onto a shorter orbit covered k times (a doubled branch back at its
        // period doubling): follow that shorter orbit too, if no branch has.
        if let (Some(k), Stop::Caller(_)) = (covered, &branch.stop)
            && let Some(last) = branch.points.last()
        {
            let (p, t) = (last.p, last.info.period / k as f64);
            let mut x = [0.0; N];
            x.copy_from_slice(&last.info.x0);
            let mut shorter = last.info.clone();
            shorter.period = t;
            let known = on_known_branch(&self.out.branches, p, &shorter).is_some()
                || self.queued(p, t, false);
            if !known {
                let sym = self.symmetry.filter(|s| {
                    let size = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let mut mm = model.clone();
                    mm.set(&param_name, p).is_ok()
                        && symmetry_defect(&mm, s, &x, t, &integ, size).is_ok_and(|d| d < 1e-6)
                });
                let origin = format!("orbit of period {t:.5} s at {p:.6} ending branch {id}");
                match seed_from_orbit::<S, N, D>(&model, &param_name, p, &x, t, sym, self.config) {
                    Ok(start) => self.push_pair(start, origin, Some(id), depth, false),
                    Err(e) => self
                        .out
                        .errors
                        .push(format!("the {origin} did not converge: {}", ErrorChain(&e))),
                }
            }
        }
        // A general branch that ended on a symmetric orbit no symmetric branch has passed:
        // follow that symmetric orbit too (both ways), in the symmetric formulation.
        if !symmetric
            && let (Some(s), Stop::Caller(_)) = (self.symmetry, &branch.stop)
            && let Some(last) = branch.points.last()
        {
            let (p, t) = (last.p, last.info.period);
            let known = on_known_branch(&self.out.branches, p, &last.info)
                .is_some_and(|b| self.out.branches[b].symmetric)
                || self.queued(p, t, true);
            let mut x = [0.0; N];
            x.copy_from_slice(&last.info.x0);
            if !known {
                let origin = format!("symmetric orbit at {p:.6} ending branch {id}");
                match seed_from_orbit::<S, N, D>(
                    &model,
                    &param_name,
                    p,
                    &x,
                    t,
                    Some(s),
                    self.config,
                ) {
                    Ok(start) => self.push_pair(start, origin, Some(id), depth, false),
                    Err(e) => self
                        .out
                        .errors
                        .push(format!("the {origin} did not converge: {}", ErrorChain(&e))),
                }
            }
        }
        self.branch_specials.push(specials.clone());
        self.out.special.extend(specials);
    }

    /// Refinement: the speeds where no computed branch is stable (in `range`) hold
    /// attractors that are not on them (chaos, or periodic windows on branches not reached
    /// yet); searches there at the seeding's gap spacing, with the tolerances `search`.
    fn search_gaps(
        &mut self,
        sys: &'a S,
        s: &'a Seeding<N>,
        range: (f64, f64),
        search: Integration,
    ) {
        let (p_lo, p_hi) = range;
        if !(s.gap_spacing > 0.0 && s.gap_samples > 0) {
            return;
        }
        let gaps = stable_gaps(&self.out.branches, p_lo, p_hi);
        let mut n_samples = 0;
        for &(a, b) in &gaps {
            let vs = gap_samples(a, b, s.gap_spacing, s.gap_samples);
            if vs.is_empty() {
                continue;
            }
            self.notes.push(format!(
                "gap in the stable coverage {} = {a:.4} .. {b:.4}: {} searches at spacing {:.4}",
                s.parameter,
                vs.len(),
                (b - a) / (vs.len() + 1) as f64
            ));
            for v in vs {
                n_samples += 1;
                let id = self.id();
                submit_search(
                    self.pool,
                    id,
                    sys,
                    &s.parameter,
                    v,
                    s.x_inits[..s.x_inits.len().min(1)].to_vec(),
                    s.transient,
                    self.symmetry,
                    search,
                    self.config,
                );
                self.sweep.push(SweepSeed::pending(v, id));
            }
        }
        if n_samples == 0 {
            self.notes
                .push("no gap in the stable coverage wider than the spacing".into());
        }
    }

    /// Queues a start followed both ways.
    fn push_pair(
        &mut self,
        start: BranchStart<S, N, D>,
        origin: String,
        parent: Option<usize>,
        depth: usize,
        seed: bool,
    ) {
        let back = reversed(&start);
        let mut m = Self::meta_of(&start, origin.clone(), parent);
        m.depth = depth;
        let mut mb = Self::meta_of(&back, format!("{origin} (backwards)"), parent);
        mb.depth = depth;
        mb.seed_back = seed;
        let a = self.submit_follow(start, 0);
        let b = self.submit_follow(back, 0);
        self.queue.push_back(Entry::Follow(a, m));
        self.queue.push_back(Entry::Follow(b, mb));
    }

    /// Seeds from the sweep, in the order of their speeds, each followed (with all it leads
    /// to) before the next is looked at.
    fn sweep_seeds(&mut self, parameter: &str) {
        let mut order: Vec<usize> = (0..self.sweep.len()).collect();
        order.sort_by(|&a, &b| {
            self.sweep[a]
                .speed
                .total_cmp(&self.sweep[b].speed)
                .then(a.cmp(&b))
        });
        for i in order {
            if self.out.branches.len() >= self.config.max_branches {
                break;
            }
            self.wait_sweep(i);
            let v = self.sweep[i].speed;
            if let Some(n) = self.sweep[i].note.take() {
                self.notes.push(format!("{parameter} = {v}: {n}"));
                continue;
            }
            let (Some(f), Some(first)) = (self.sweep[i].found.clone(), self.sweep[i].first.clone())
            else {
                continue;
            };
            self.notes.push(format!("{parameter} = {v}: {f}"));
            if let Some(b) = on_known_branch(&self.out.branches, first.p, &first.info) {
                if let Some((a, c)) = self.sweep[i].spec {
                    self.pool.cancel(a);
                    self.pool.cancel(c);
                }
                self.out.errors.push(format!(
                    "seed at {:.4} (period {:.4} s) not followed: it lies on branch {b}",
                    first.p, first.info.period
                ));
                continue;
            }
            // Seed branches are followed (and continued where they end on another family)
            // but not switched from: their bifurcations are located, not followed.
            let origin = format!("seed at {:.4}", first.p);
            let depth = self.config.depth;
            match (self.sweep[i].spec, self.sweep[i].start.take()) {
                (Some((a, b)), _) => {
                    let mut m = Meta {
                        origin: origin.clone(),
                        parent: None,
                        depth,
                        switch: None,
                        seed_back: false,
                        p: first.p,
                        period: first.info.period,
                        symmetric: f.symmetric,
                    };
                    self.queue.push_back(Entry::Follow(a, m.clone()));
                    m.origin = format!("{origin} (backwards)");
                    m.seed_back = true;
                    self.queue.push_back(Entry::Follow(b, m));
                }
                (None, Some(start)) => self.push_pair(start, origin, None, depth, true),
                (None, None) => continue,
            }
            self.drain();
        }
        // Speculated seeds never reached (branch limit) are dropped.
        for s in &self.sweep {
            if let Some((a, b)) = s.spec {
                self.pool.cancel(a);
                self.pool.cancel(b);
            }
        }
    }
}

/// Submits the attractor search at `v` (and the Newton convergence of what it finds).
#[allow(clippy::too_many_arguments)]
fn submit_search<'a, S, const N: usize, const D: usize>(
    pool: &Pool<'a, Out<S, N, D>>,
    id: usize,
    sys: &'a S,
    parameter: &'a str,
    v: f64,
    x_inits: Vec<[f64; N]>,
    transient: f64,
    symmetry: Option<Matrix<N>>,
    search: Integration,
    config: &'a DiagramConfig,
) where
    S: System<N> + Parametric + Clone + Send + Sync,
{
    let task: Task<'a, Out<S, N, D>> = Box::new(move || {
        let mut m = sys.clone();
        if let Err(e) = m.set(parameter, v) {
            return Out::Found(Box::new(FoundSeed {
                found: Err(e.into()),
                start: None,
            }));
        }
        let mut found = Ok(None);
        for x in &x_inits {
            found = find_periodic_orbit(&m, x, transient, 40, 1e-6, config.amp, symmetry, &search);
            if !matches!(found, Ok(None)) {
                break;
            }
        }
        // What the search found is recorded once more at the diagram's tolerance (no
        // transient): period, section point and symmetry at full accuracy.
        if let Ok(Some(f)) = &found {
            let mut x0 = [0.0; N];
            x0.copy_from_slice(&f.x0);
            if let Ok(Some(g)) = find_periodic_orbit(
                &m,
                &x0,
                0.0,
                40,
                1e-6,
                config.amp,
                symmetry,
                &config.integration,
            ) {
                found = Ok(Some(g));
            }
        }
        let start = match &found {
            Ok(Some(f)) => {
                let mut x0 = [0.0; N];
                x0.copy_from_slice(&f.x0);
                let sym = if f.symmetric { symmetry } else { None };
                Some(seed_from_orbit::<S, N, D>(
                    sys, parameter, v, &x0, f.period, sym, config,
                ))
            }
            _ => None,
        };
        Out::Found(Box::new(FoundSeed { found, start }))
    });
    pool.submit(id, 1, task);
}

/// The whole diagram: see [`super::auto_diagram`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn run<S, const N: usize, const D: usize>(
    sys: &S,
    hopf: Option<(&HopfPoint, SpecialPoint, BranchStart<S, N, D>)>,
    symmetry: Option<Matrix<N>>,
    seeds: Vec<BranchStart<S, N, D>>,
    seeding: Option<&Seeding<N>>,
    config: &DiagramConfig,
    threads: usize,
) -> (Diagram, Vec<String>)
where
    S: System<N> + Parametric + Clone + Send + Sync,
{
    let pool: Pool<'_, Out<S, N, D>> = Pool::new();
    let workers = threads.max(1);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| pool.worker());
        }
        let mut d = Driver {
            pool: &pool,
            symmetry,
            config,
            out: Diagram {
                hopf: hopf.as_ref().map(|h| h.0.clone()),
                branches: vec![],
                special: vec![],
                errors: vec![],
            },
            branch_specials: vec![],
            switched: vec![],
            queue: VecDeque::new(),
            next_id: 0,
            seen: 0,
            followed: BTreeMap::new(),
            switches: BTreeMap::new(),
            switch_kind: BTreeMap::new(),
            sweep: vec![],
            notes: vec![],
            first_period: hopf.as_ref().map(|h| h.2.first.info.period),
        };
        let parameter: &str = match (&hopf, seeds.first(), seeding) {
            (_, _, Some(s)) => &s.parameter,
            (Some((h, _, _)), _, _) => &h.parameter,
            _ => "",
        };
        let p_lo = hopf
            .as_ref()
            .map_or(config.continuation.p_min, |h| h.0.value)
            .max(config.continuation.p_min);
        let p_hi = config.continuation.p_max;
        let search = |s: &Seeding<N>| Integration {
            rtol: s.search_rtol,
            ..config.integration
        };
        // The coarse searches start at once (they do not depend on any branch).
        if let Some(s) = seeding {
            for &v in s.values.iter().filter(|v| **v > p_lo && **v < p_hi) {
                let id = d.id();
                submit_search(
                    &pool,
                    id,
                    sys,
                    &s.parameter,
                    v,
                    s.x_inits.clone(),
                    s.transient,
                    symmetry,
                    search(s),
                    config,
                );
                d.sweep.push(SweepSeed::pending(v, id));
            }
        }
        if let Some((_, sp, start)) = hopf {
            d.out.special.push(sp);
            let m = Driver::<S, N, D>::meta_of(&start, "hopf".into(), None);
            let id = d.submit_follow(start, 0);
            d.queue.push_back(Entry::Follow(id, m));
        }
        d.drain();
        // Explicitly given seeds, in order, each when the queue is empty.
        for seed in seeds {
            if d.out.branches.len() >= config.max_branches {
                break;
            }
            let f = &seed.first;
            if let Some(b) = on_known_branch(&d.out.branches, f.p, &f.info) {
                d.out.errors.push(format!(
                    "seed at {:.4} (period {:.4} s) not followed: it lies on branch {b}",
                    f.p, f.info.period
                ));
                continue;
            }
            let origin = format!("seed at {:.4}", f.p);
            d.push_pair(seed, origin, None, config.depth, true);
            d.drain();
        }
        if let Some(s) = seeding {
            d.search_gaps(sys, s, (p_lo, p_hi), search(s));
            d.sweep_seeds(parameter);
        }
        pool.shutdown();
        (d.out, d.notes)
    })
}
