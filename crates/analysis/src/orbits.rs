//! # Unstable periodic orbits by itinerary (Knudsen et al. 1992, §6, beyond the paper)
//!
//! Section 6 of the paper shows that the first return map `f` of `x1` on `x2 = 0` at
//! `V = 10.125 m/s` is conjugate to the subshift `sigma_A` on the intervals `I1..I5` of
//! figure 14; a consequence (their table 2) is that the flow has `N(k)` periodic orbits of
//! prime period `k` returns, one per prime cyclically admissible itinerary
//! `s = s_0 .. s_{k-1}` (`A[s_i][s_{i+1}] = 1`, `A[s_{k-1}][s_0] = 1`). The paper counts them;
//! this module computes them, as orbits of the four-dimensional flow, and counts how many
//! exist.
//!
//! ## Method
//! * **Seeds.** On a long recorded trajectory the pair `n` (maxima `n`, `n + 1`) is labelled
//!   by its interval ([`crate::symbolic_flow::label`]: the flange contacts between the two
//!   maxima). Two kinds of seed are tried, in this order:
//!   1. *the one-dimensional map*: the transverse multipliers of the flow are tiny (about
//!      `1e-13` at `V = 10.125`), so the return map is, to plotting accuracy, the curve
//!      `x_{n+1} = f_i(x_n)` on each interval (figure 14). Inverse iteration on the sampled
//!      branches, `x <- f_{s_j}^{-1}(x)` for `j = k-1 .. 0` repeated until it settles (each
//!      pass contracts by the orbit's expansion `|(f^k)'|`), gives the orbit's `x1` on every
//!      interval; the seed state is interpolated linearly between the two recorded returns
//!      on `I_{s_0}` whose `x1` brackets the orbit's, the period is the sum of the return
//!      times interpolated in the same way at every `x_j`. The branches
//!      are interpolated linearly in the points sorted by image (a branch that is not
//!      monotone, as at a turning point, gives one of its preimages).
//!   2. *close returns*: a window of `k` consecutive labels whose least rotation is the
//!      itinerary `s`, ranked by its closeness, the scaled max-norm `|x_{n+k} - x_n|` of the
//!      states at the maxima (scaled by the largest `|x_i|` on the section, at least `1e-3` of
//!      the largest scale); the closest `seeds` windows (Auerbach, Cvitanović, Eckmann,
//!      Gunaratne & Procaccia, Phys. Rev. Lett. 58 (1987) 2387).
//! * **Newton.** The orbit is refined by [`crate::periodic::PeriodicProblem`] at fixed speed:
//!   multiple shooting with `k` segments (for a map seed, one per return, started at the
//!   interpolated states with the interpolated return times; for a close return, of equal
//!   duration, integrated from `x_n` with the period guess `t_{n+k} - t_n`), the phase on the
//!   hyperplane through the seed normal to the flow, the Jacobian from the variational
//!   equations, Newton steps halved until the residual decreases, the Floquet multipliers
//!   from the segment matrices in periodic Schur form (so multipliers of `1e3..1e6` stay
//!   accurate), the trivial multiplier's distance from 1 as the accuracy diagnostic.
//! * **Check.** A converged orbit is integrated once more for `k + 1` maxima and its own
//!   `k` labels are read off; it is accepted for `s` only if their least rotation is `s` (a
//!   seed may converge to an orbit with another itinerary, e.g. a neighbouring one through a
//!   grazing contact). An accepted orbit is therefore the unique orbit with that itinerary
//!   only if the conjugacy holds; two itineraries never share an orbit.
//!
//! Counts per `k` are reported for the itineraries of the computed matrix and of the paper's,
//! against `N(k)` of each.

use std::collections::HashMap;

use hunting_models::Parametric;
use hunting_ode::{MethodKind, System};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::Serialize;

use crate::AnalysisError;
use crate::continuation::{ContinuationProblem, Linearisation};
use crate::error::{ErrorChain, InvalidInput, NewtonFailure};
use crate::floquet::Multiplier;
use crate::periodic::{Integration, PeriodicProblem, flow, options_for, profile};
use crate::section::{
    ContactRule, Extremum, PoincareSection, Return, ReturnOptions, ReturnPair, poincare_section,
    return_map,
};
use crate::symbolic::{Itinerary, TransitionMatrix};
use crate::symbolic_flow::{FlowSymbolicOptions, label};

/// Settings of [`find_orbits`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OrbitSearchOptions {
    /// Longest itinerary `k` searched.
    pub max_len: usize,
    /// Close-return windows tried per itinerary after the map seed, before giving up.
    pub seeds: usize,
    /// Integration of the shooting.
    pub integration: Integration,
    /// Newton converges when the scaled residual (max norm, relative) is at most this.
    pub residual_tol: f64,
    /// Newton iteration limit per seed.
    pub max_iter: usize,
    /// Labels of the rails (the intervals of figure 14).
    pub symbols: FlowSymbolicOptions,
}

/// The largest `k` [`find_orbits`] accepts: the number of itineraries grows like `e^{h k}`.
pub const MAX_ORBIT_LENGTH: usize = 12;

impl Default for OrbitSearchOptions {
    /// `k <= 6`, 4 close-return seeds, the shooting's default integration (Verner65,
    /// rtol 1e-11), Newton to a scaled residual of 1e-10 in at most 30 iterations.
    fn default() -> Self {
        Self {
            max_len: 6,
            seeds: 4,
            integration: Integration::default(),
            residual_tol: 1e-10,
            max_iter: 30,
            symbols: FlowSymbolicOptions::default(),
        }
    }
}

impl OrbitSearchOptions {
    fn validate(&self) -> Result<(), AnalysisError> {
        if self.max_len == 0 || self.max_len > MAX_ORBIT_LENGTH {
            return Err(InvalidInput::OutOfRange {
                what: "itinerary length",
                value: self.max_len,
                min: 1,
                max: MAX_ORBIT_LENGTH,
                why: " (the number of itineraries grows like 3^k)",
            }
            .into());
        }
        if self.seeds == 0 {
            return Err(InvalidInput::too_few("seeds per itinerary", 0, 1, ""));
        }
        if !(self.residual_tol > 0.0 && self.residual_tol < 1e-3) || self.max_iter == 0 {
            return Err(InvalidInput::NewtonSettings {
                residual_tol: self.residual_tol,
                max_iter: self.max_iter,
            }
            .into());
        }
        Ok(())
    }
}

/// One itinerary and what the search found for it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodicOrbit {
    /// The itinerary, 1-based symbols as in the paper (`"145"`).
    pub itinerary: String,
    /// Its length `k` (returns per period).
    pub length: usize,
    /// Admissible for the computed matrix.
    pub in_computed: bool,
    /// Admissible for the paper's matrix `A`.
    pub in_paper: bool,
    /// Windows with this itinerary on the recorded trajectory (close returns).
    pub windows: usize,
    /// Whether an orbit with this itinerary was found.
    pub found: bool,
    /// Seeds tried.
    pub tried: usize,
    /// The seed that converged: `"map"` (inverse iteration of the sampled return map, the
    /// state interpolated between the two recorded returns that bracket it) or
    /// `"close return"`.
    pub seed: Option<String>,
    /// Closeness of the seed that converged (or of the best close return): for a map seed the
    /// distance in `x1` of the nearest recorded return from the map's orbit point, for a close return
    /// `|x_{n+k} - x_n|`; scaled max norm.
    pub seed_distance: Option<f64>,
    /// Period `T` (s).
    pub period: Option<f64>,
    /// State at the start (on the phase hyperplane through the seed, near `x2 = 0`).
    pub x0: Option<Vec<f64>>,
    /// `x1` at the `k` maxima of the orbit (its points on the return map).
    pub maxima: Vec<f64>,
    /// Scaled residual of the shooting equations (relative).
    pub residual: Option<f64>,
    /// `|trivial multiplier - 1|`.
    pub trivial_error: Option<f64>,
    /// Defect of the periodic Schur form.
    pub schur_defect: Option<f64>,
    /// Nontrivial Floquet multipliers, by decreasing modulus.
    pub multipliers: Vec<Multiplier>,
    /// Number of multipliers outside the unit circle.
    pub unstable_dimension: Option<usize>,
    /// Independent check: `|phi_T(x0) - x0|` (scaled max norm) over one whole period with
    /// DOP853 at the same tolerance (the shooting used `integration.method` on `k` segments).
    /// An unstable orbit amplifies the segment residuals by its multipliers, so expect about
    /// `residual * |leading multiplier|`.
    pub closure: Option<f64>,
    /// Why no orbit was accepted (last seed's failure); serialised as its text.
    #[serde(serialize_with = "crate::error::text_or_null")]
    pub failure: Option<OrbitFailure>,
}

/// Why the search found no orbit of an itinerary ([`PeriodicOrbit::failure`]).
#[derive(Debug, Clone, thiserror::Error)]
pub enum OrbitFailure {
    /// No interval of the itinerary was visited, so there is no seed.
    #[error("no seed: an interval of the itinerary was never visited")]
    NoSeed,
    /// The Newton iteration converged to an orbit of another itinerary.
    #[error("converged to an orbit with itinerary {0}")]
    OtherItinerary(Itinerary),
    /// The shooting or the itinerary of the converged orbit failed.
    #[error("{}", ErrorChain(.0))]
    Analysis(AnalysisError),
}

impl PartialEq for OrbitFailure {
    /// Two failures are the same when they read the same.
    fn eq(&self, other: &Self) -> bool {
        self.to_string() == other.to_string()
    }
}

/// Counts for one length `k`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LengthCount {
    /// Length `k`.
    pub k: usize,
    /// `N(k)` of the computed matrix.
    pub computed_n: usize,
    /// Orbits found among the computed matrix's itineraries.
    pub computed_found: usize,
    /// `N(k)` of the paper's matrix.
    pub paper_n: usize,
    /// Orbits found among the paper's itineraries.
    pub paper_found: usize,
    /// Itineraries (of either matrix) never seen as a window of the recorded trajectory.
    pub unseen: usize,
}

/// The result of [`find_orbits`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrbitSearch {
    /// The settings.
    pub options: OrbitSearchOptions,
    /// Labelled return pairs the seeds came from.
    pub labelled_pairs: usize,
    /// Counts per `k`.
    pub counts: Vec<LengthCount>,
    /// Every itinerary of either matrix, by length then lexicographically.
    pub orbits: Vec<PeriodicOrbit>,
}

impl OrbitSearch {
    /// The largest residual, trivial-multiplier error and smallest/largest leading multiplier
    /// modulus over the found orbits.
    pub fn worst(&self) -> Option<(f64, f64, f64, f64)> {
        let found: Vec<&PeriodicOrbit> = self.orbits.iter().filter(|o| o.found).collect();
        if found.is_empty() {
            return None;
        }
        let mut w = (0.0f64, 0.0f64, f64::INFINITY, 0.0f64);
        for o in found {
            w.0 = w.0.max(o.residual.unwrap_or(f64::NAN));
            w.1 = w.1.max(o.trivial_error.unwrap_or(f64::NAN));
            let lead = o.multipliers.first().map_or(f64::NAN, Multiplier::abs);
            w.2 = w.2.min(lead);
            w.3 = w.3.max(lead);
        }
        Some(w)
    }
}

/// The lexicographically least rotation of `w`.
pub fn least_rotation(w: &[u8]) -> Vec<u8> {
    (0..w.len().max(1))
        .map(|r| {
            let mut v = w[r.min(w.len())..].to_vec();
            v.extend_from_slice(&w[..r.min(w.len())]);
            v
        })
        .min()
        .unwrap_or_default()
}

/// A candidate window: closeness and index of its first maximum.
type Window = (f64, usize);

/// A starting guess for Newton.
#[derive(Debug, Clone)]
struct Seed {
    /// State at a recorded maximum.
    x: [f64; 4],
    /// Period guess (s).
    period: f64,
    /// For a map seed: the state at each of the `k` maxima and the return time after it (the
    /// multiple-shooting segments); empty for a close return (segments of equal duration
    /// integrated from `x`).
    segments: Vec<([f64; 4], f64)>,
    /// Closeness (module docs).
    distance: f64,
    /// `"map"` or `"close return"`.
    kind: &'static str,
}

/// The sampled branches `f_i` of the return map, one per interval.
struct Branches {
    /// `(x_next, x_n)` of the pairs of each interval, sorted by `x_next`.
    by_image: [Vec<(f64, f64)>; 5],
    /// `(x_n, pair index)` of the pairs of each interval, sorted by `x_n`.
    by_point: [Vec<(f64, usize)>; 5],
}

impl Branches {
    fn new(pairs: &[ReturnPair], labels: &[Option<u8>]) -> Self {
        let mut by_image: [Vec<(f64, f64)>; 5] = Default::default();
        let mut by_point: [Vec<(f64, usize)>; 5] = Default::default();
        for (n, (p, l)) in pairs.iter().zip(labels).enumerate() {
            if let Some(l) = l {
                by_image[usize::from(*l - 1)].push((p.x_next, p.x_n));
                by_point[usize::from(*l - 1)].push((p.x_n, n));
            }
        }
        for v in &mut by_image {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        for v in &mut by_point {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        Self { by_image, by_point }
    }

    /// The preimage of `y` under the branch of interval `i` (0-based), linearly interpolated
    /// and clamped to the sampled range.
    fn inverse(&self, i: u8, y: f64) -> Option<f64> {
        let v = &self.by_image[usize::from(i)];
        if v.len() < 2 {
            return None;
        }
        let p = v.partition_point(|e| e.0 < y);
        Some(match p {
            0 => v[0].1,
            p if p == v.len() => v[p - 1].1,
            p => {
                let (a, b) = (v[p - 1], v[p]);
                let w = if b.0 > a.0 {
                    (y - a.0) / (b.0 - a.0)
                } else {
                    0.5
                };
                a.1 + w * (b.1 - a.1)
            }
        })
    }

    /// The state and return time on the branch of interval `i` at `x1 = x`: interpolated
    /// linearly between the two recorded returns of that interval whose `x1` brackets `x`
    /// (the attractor is a curve on the section to the accuracy of its tiny transverse
    /// multipliers), with the distance in `x1` to the nearest recorded return.
    fn state_at(&self, i: u8, x: f64, maxima: &[&Return<4>]) -> Option<([f64; 4], f64, f64)> {
        let v = &self.by_point[usize::from(i)];
        if v.len() < 2 {
            return None;
        }
        let p = v.partition_point(|e| e.0 < x).clamp(1, v.len() - 1);
        let ((xa, na), (xb, nb)) = (v[p - 1], v[p]);
        let w = if xb > xa {
            ((x - xa) / (xb - xa)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let (a, b) = (maxima[na], maxima[nb]);
        let state = std::array::from_fn(|c| a.x[c] + w * (b.x[c] - a.x[c]));
        let (ta, tb) = (maxima[na + 1].t - a.t, maxima[nb + 1].t - b.t);
        let gap = (x - xa).abs().min((x - xb).abs());
        Some((state, ta + w * (tb - ta), gap))
    }

    /// The seed of itinerary `s` (0-based) by inverse iteration (module docs).
    fn seed(&self, s: &[u8], maxima: &[&Return<4>], scale: &[f64; 4]) -> Option<Seed> {
        let first = &self.by_point[usize::from(s[0])];
        let mut x = first.get(first.len() / 2)?.0;
        let mut xs = vec![0.0; s.len()];
        for _ in 0..100 {
            let prev = x;
            for j in (0..s.len()).rev() {
                x = self.inverse(s[j], x)?;
                xs[j] = x;
            }
            if (x - prev).abs() <= 1e-15 * x.abs() {
                break;
            }
        }
        let mut segments = Vec::with_capacity(s.len());
        let mut gap0 = 0.0;
        for (j, &xj) in xs.iter().enumerate() {
            let (state, t, gap) = self.state_at(s[j], xj, maxima)?;
            segments.push((state, t));
            if j == 0 {
                gap0 = gap;
            }
        }
        Some(Seed {
            x: segments[0].0,
            period: segments.iter().map(|s| s.1).sum(),
            segments,
            distance: gap0 / scale[0],
            kind: "map",
        })
    }
}

/// The closest `keep` windows of every length `1..=max_len`, by least rotation (0-based
/// symbols), and the number of windows of each word.
fn windows(
    labels: &[Option<u8>],
    maxima: &[&Return<4>],
    scale: &[f64; 4],
    max_len: usize,
    keep: usize,
) -> HashMap<Vec<u8>, (usize, Vec<Window>)> {
    let mut out: HashMap<Vec<u8>, (usize, Vec<Window>)> = HashMap::new();
    for k in 1..=max_len {
        for n in 0..labels.len().saturating_sub(k - 1) {
            let Some(word) = labels[n..n + k]
                .iter()
                .map(|l| l.map(|s| s - 1))
                .collect::<Option<Vec<u8>>>()
            else {
                continue;
            };
            let (a, b) = (&maxima[n].x, &maxima[n + k].x);
            let d = (0..4).fold(0.0f64, |m, i| m.max((b[i] - a[i]).abs() / scale[i]));
            let e = out.entry(least_rotation(&word)).or_default();
            e.0 += 1;
            e.1.push((d, n));
            if e.1.len() > 4 * keep {
                e.1.sort_by(|x, y| x.0.total_cmp(&y.0));
                e.1.truncate(keep);
            }
        }
    }
    for e in out.values_mut() {
        e.1.sort_by(|x, y| x.0.total_cmp(&y.0));
        e.1.truncate(keep);
    }
    out
}

/// The scale of each component on the section: its largest modulus over the maxima, at
/// least `1e-3` of the largest.
fn section_scale(maxima: &[&Return<4>]) -> [f64; 4] {
    let mut s = [0.0f64; 4];
    for r in maxima {
        for i in 0..4 {
            s[i] = s[i].max(r.x[i].abs());
        }
    }
    let big = s.iter().fold(0.0f64, |m, v| m.max(*v)).max(1e-300);
    s.map(|v| v.max(1e-3 * big))
}

/// Finds, for every prime itinerary of length up to `opts.max_len` admissible for `computed`
/// or `paper`, the periodic orbit of `sys` with that itinerary, seeded from the recorded
/// `section` (module docs). `param` names the parameter held fixed (the speed `V`).
/// Itineraries are processed in parallel; the result does not depend on the thread count.
/// `progress` is called with the number of itineraries done and the total.
///
/// # Errors
/// Invalid options, a section without maxima, itineraries beyond the enumeration limit.
/// Failures of single orbits are recorded in [`PeriodicOrbit::failure`], not returned.
pub fn find_orbits<S, F>(
    sys: &S,
    param: &str,
    section: &PoincareSection<4>,
    computed: &TransitionMatrix,
    paper: &TransitionMatrix,
    opts: &OrbitSearchOptions,
    progress: F,
) -> Result<OrbitSearch, AnalysisError>
where
    S: System<4> + Parametric + Clone + Sync,
    F: Fn(usize, usize) + Sync,
{
    opts.validate()?;
    let maxima: Vec<&Return<4>> = section.of(Extremum::Maximum).collect();
    let pairs = return_map(section, 0);
    if pairs.is_empty() {
        return Err(InvalidInput::FewMaxima.into());
    }
    let labels: Vec<Option<u8>> = pairs.iter().map(|p| label(p, &opts.symbols)).collect();
    let scale = section_scale(&maxima);
    let seen = windows(&labels, &maxima, &scale, opts.max_len, opts.seeds);
    let branches = Branches::new(&pairs, &labels);
    let sym_err = |e| AnalysisError::from(InvalidInput::Symbolic(e));
    let mut jobs: Vec<(Itinerary, bool, bool)> = Vec::new();
    for k in 1..=opts.max_len {
        let c = computed.admissible_itineraries(k).map_err(sym_err)?;
        let p = paper.admissible_itineraries(k).map_err(sym_err)?;
        let mut all: Vec<Itinerary> = c.iter().chain(&p).cloned().collect();
        all.sort();
        all.dedup();
        for it in all {
            let (ic, ip) = (c.contains(&it), p.contains(&it));
            jobs.push((it, ic, ip));
        }
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = jobs.len();
    let orbits: Vec<PeriodicOrbit> = jobs
        .par_iter()
        .map(|(it, ic, ip)| {
            let (count, close) = seen
                .get(&it.symbols)
                .map_or((0, &[][..]), |(c, w)| (*c, &w[..]));
            let k = it.len();
            let seeds: Vec<Seed> = branches
                .seed(&it.symbols, &maxima, &scale)
                .into_iter()
                .chain(close.iter().map(|&(distance, n)| Seed {
                    x: maxima[n].x,
                    period: maxima[n + k].t - maxima[n].t,
                    segments: Vec::new(),
                    distance,
                    kind: "close return",
                }))
                .collect();
            let o = search_one(sys, param, it, &seeds, opts, (*ic, *ip, count));
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                total,
            );
            o
        })
        .collect();
    let counts = (1..=opts.max_len)
        .map(|k| {
            let of_k = || orbits.iter().filter(move |o| o.length == k);
            LengthCount {
                k,
                computed_n: of_k().filter(|o| o.in_computed).count(),
                computed_found: of_k().filter(|o| o.in_computed && o.found).count(),
                paper_n: of_k().filter(|o| o.in_paper).count(),
                paper_found: of_k().filter(|o| o.in_paper && o.found).count(),
                unseen: of_k().filter(|o| o.windows == 0).count(),
            }
        })
        .collect();
    Ok(OrbitSearch {
        options: *opts,
        labelled_pairs: labels.iter().flatten().count(),
        counts,
        orbits,
    })
}

/// Tries the seeds of one itinerary in turn.
fn search_one<S: System<4> + Parametric + Clone>(
    sys: &S,
    param: &str,
    it: &Itinerary,
    seeds: &[Seed],
    opts: &OrbitSearchOptions,
    (in_computed, in_paper, windows): (bool, bool, usize),
) -> PeriodicOrbit {
    let k = it.len();
    let mut o = PeriodicOrbit {
        itinerary: it.to_string(),
        length: k,
        in_computed,
        in_paper,
        windows,
        found: false,
        tried: 0,
        seed: None,
        seed_distance: seeds.iter().find(|s| s.kind != "map").map(|s| s.distance),
        period: None,
        x0: None,
        maxima: Vec::new(),
        residual: None,
        trivial_error: None,
        schur_defect: None,
        multipliers: Vec::new(),
        unstable_dimension: None,
        closure: None,
        failure: None,
    };
    if seeds.is_empty() {
        o.failure = Some(OrbitFailure::NoSeed);
        return o;
    }
    for seed in seeds {
        o.tried += 1;
        match converge(sys, param, seed, k, opts) {
            Ok(c) => match itinerary_of(sys, &c.x0, c.period, k, opts) {
                Ok((word, x1)) if least_rotation(&word) == it.symbols => {
                    o.found = true;
                    o.seed = Some(seed.kind.to_string());
                    o.seed_distance = Some(seed.distance);
                    o.period = Some(c.period);
                    o.x0 = Some(c.x0.to_vec());
                    o.maxima = x1;
                    o.residual = Some(c.residual);
                    o.trivial_error = Some(c.trivial_error);
                    o.schur_defect = Some(c.schur_defect);
                    o.multipliers = c.multipliers;
                    o.unstable_dimension = Some(c.unstable_dimension);
                    o.closure = closure(sys, &c.x0, c.period, opts).ok();
                    o.failure = None;
                    return o;
                }
                Ok((word, _)) => {
                    o.failure = Some(OrbitFailure::OtherItinerary(Itinerary { symbols: word }));
                }
                Err(e) => o.failure = Some(OrbitFailure::Analysis(e)),
            },
            Err(e) => o.failure = Some(OrbitFailure::Analysis(e)),
        }
    }
    o
}

/// A converged orbit.
struct Converged {
    x0: [f64; 4],
    period: f64,
    residual: f64,
    trivial_error: f64,
    schur_defect: f64,
    multipliers: Vec<Multiplier>,
    unstable_dimension: usize,
}

/// Newton (multiple shooting, `k` segments) from the seed at fixed parameter.
fn converge<S: System<4> + Parametric + Clone>(
    sys: &S,
    param: &str,
    seed: &Seed,
    k: usize,
    opts: &OrbitSearchOptions,
) -> Result<Converged, AnalysisError> {
    let (start, period) = (&seed.x, seed.period);
    let mut prob = PeriodicProblem::<S, 4, 20>::new(
        sys.clone(),
        param,
        start,
        period,
        k,
        None,
        opts.integration,
    )?;
    let p = sys.get(param)?;
    let u0 = if seed.segments.len() == k {
        let durations: Vec<f64> = seed.segments.iter().map(|s| s.1).collect();
        prob.set_fractions(&durations)?;
        let mut u: Vec<f64> = seed.segments.iter().flat_map(|s| s.0).collect();
        u.push(period);
        u
    } else {
        prob.initial_guess(start, period)?
    };
    prob.accept(&u0, p);
    let u = damped_newton(&mut prob, u0, p, opts)?;
    let info = prob.analyse(&u, p)?.info;
    let x0: [f64; 4] = info
        .x0
        .as_slice()
        .try_into()
        .map_err(|_| NewtonFailure::Dimension)?;
    Ok(Converged {
        x0,
        period: info.period,
        residual: info.residual,
        trivial_error: info.trivial_error,
        schur_defect: info.schur_defect,
        multipliers: info.multipliers,
        unstable_dimension: info.unstable_dimension,
    })
}

/// Newton's method on the shooting equations at fixed parameter, `F_u du = -F`, with the
/// step halved (at most six times) until the scaled residual decreases: the seeds of strongly
/// unstable orbits can be far enough from the orbit that a full step overshoots.
fn damped_newton<P: ContinuationProblem>(
    prob: &mut P,
    mut u: Vec<f64>,
    p: f64,
    opts: &OrbitSearchOptions,
) -> Result<Vec<f64>, AnalysisError> {
    let n = prob.dim();
    let mut r = vec![0.0; n];
    let mut fu = DMatrix::zeros(n, n);
    let mut fp = vec![0.0; n];
    let mut trial = vec![0.0; n];
    let mut rt = vec![0.0; n];
    let norm = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for it in 0..opts.max_iter {
        let out = Linearisation {
            r: &mut r,
            fu: &mut fu,
            fp: &mut fp,
        };
        prob.jacobian(&u, p, out)?;
        let res = norm(&r);
        if res <= opts.residual_tol {
            return Ok(u);
        }
        let du = fu
            .clone()
            .lu()
            .solve(&DVector::from_iterator(n, r.iter().map(|v| -v)))
            .ok_or(NewtonFailure::SingularShooting { iteration: it })?;
        let mut lambda = 1.0;
        loop {
            for i in 0..n {
                trial[i] = u[i] + lambda * du[i];
            }
            let ok = prob.residual(&trial, p, &mut rt).is_ok() && norm(&rt) < res;
            if ok {
                u.copy_from_slice(&trial);
                break;
            }
            lambda *= 0.5;
            if lambda < 1.0 / 64.0 {
                return Err(NewtonFailure::NoDecrease {
                    residual: res,
                    iteration: it,
                }
                .into());
            }
        }
    }
    prob.residual(&u, p, &mut r)?;
    let res = norm(&r);
    if res <= opts.residual_tol {
        return Ok(u);
    }
    Err(NewtonFailure::Residual {
        residual: res,
        iterations: opts.max_iter,
        tol: opts.residual_tol,
    }
    .into())
}

/// `|phi_T(x0) - x0|` with DOP853, each component scaled by its largest modulus along the
/// orbit (the scaling of the shooting residual).
fn closure<S: System<4>>(
    sys: &S,
    x0: &[f64; 4],
    period: f64,
    opts: &OrbitSearchOptions,
) -> Result<f64, AnalysisError> {
    let size = x0.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
    let o = options_for(&opts.integration, size);
    let prof = profile(sys, x0, period, 0, o, opts.integration.method)?;
    let y = flow(sys, x0, period, o, MethodKind::Dop853)?;
    Ok((0..4).fold(0.0f64, |m, i| {
        let s = prof.max[i].abs().max(prof.min[i].abs()).max(1e-300);
        m.max((y[i] - x0[i]).abs() / s)
    }))
}

/// The labels (0-based) of the `k` returns of the orbit through `x0`, and `x1` at its maxima.
fn itinerary_of<S: System<4>>(
    sys: &S,
    x0: &[f64; 4],
    period: f64,
    k: usize,
    opts: &OrbitSearchOptions,
) -> Result<(Vec<u8>, Vec<f64>), AnalysisError> {
    let size = x0.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
    let mut o = options_for(&opts.integration, size);
    o.max_steps = o.max_steps.saturating_mul(k as u64 + 1);
    let ro = ReturnOptions {
        max_gap: period.max(1.0) * 2.0,
        ..ReturnOptions::paper(0.0, k + 1)
    };
    let sec = poincare_section(
        sys,
        *x0,
        opts.integration.method,
        o,
        &ro,
        &ContactRule::flanges(),
    )?;
    let pairs = return_map(&sec, 0);
    if pairs.len() < k {
        return Err(NewtonFailure::Returns {
            got: pairs.len(),
            want: k,
        }
        .into());
    }
    let word = pairs[..k]
        .iter()
        .map(|p| label(p, &opts.symbols).map(|s| s - 1))
        .collect::<Option<Vec<u8>>>()
        .ok_or(NewtonFailure::Outside)?;
    Ok((word, pairs[..k].iter().map(|p| p.x_n).collect()))
}

#[cfg(test)]
mod tests;
