//! # Symbolic dynamics read off the computed first return map (Knudsen et al. 1992, §6)
//!
//! Section 6 of Knudsen, Feldberg & True (1992) models the first return map of `x1` on the
//! section `x2 = 0` (figure 14, `V = 10.125 m/s`) by a map `f: I -> I` of an interval
//! `I = I1 u ... u I5` whose pieces are told apart by the flange contacts between two returns
//! (text under figure 14, [`crate::section::ContactWord::paper_interval`]). The paper requires
//!
//! * the covering relations `f(I1) > I5`, `f(I2) > I4 u I5`, `f(I3) > I1 u I2 u I3`,
//!   `f(I4) > I`, `f(I5) > I3 u I4 u I5`, i.e. the transition matrix
//!   `A = 00001/00011/11100/11111/00111` with `A_ij = 1` iff `f(I_i) > I_j`;
//! * the slope bounds `0 < a < f'(I1)`, `0 < b < -f'(I2)`, `1 < c < -f'(I3)`,
//!   `1 < d < f'(I4)`, `1 < e < -f'(I5)`;
//! * the expansion conditions `aec > 1`, `aed > 1`, `aee > 1`, `bd > 1`, `eb > 1`, which bound
//!   `|(f^3)'|` on orbits through `I1` (`I1 -> I5 -> I3, I4, I5`) and `|(f^2)'|` on orbits
//!   through `I2` (`I2 -> I4, I5`) from below, so that `f` expands every interval and the
//!   itinerary map is a conjugacy to the subshift `sigma_A` (their theorem).
//!
//! This module measures all of it on computed return pairs `(x_n, x_{n+1})`
//! ([`crate::section::ReturnPair`]): the pair `n` is labelled by the contacts between return `n`
//! and return `n + 1`, so the label is the interval of `x_n` (returns with `x_n <= 0` and words
//! of other shapes stay unlabelled and are counted).
//!
//! * **Partition.** The interval `I_i` is estimated by the hull `[min x_n, max x_n]` of its
//!   labelled points and its image `f(I_i)` by the hull of the `x_{n+1}`; the hulls must be
//!   disjoint and ordered `I1 < I2 < ... < I5` (gaps and overlaps are reported with the number of
//!   points that lie inside a neighbour's hull).
//! * **Transitions.** `counts[i][j]` is the number of consecutive pairs `n, n + 1` with
//!   `x_n in I_i` and `x_{n+1} in I_j`; the *observed* matrix has a 1 where the count is at least
//!   `min_count`. An observed transition says `f(I_i)` *meets* `I_j`; the paper's `A` says
//!   `f(I_i)` *covers* `I_j`. The *covering* matrix is therefore computed too, from the fraction
//!   `|f(I_i) n I_j| / |I_j|` of the hulls (1 when the fraction is at least
//!   `1 - cover_tolerance`, the tolerance absorbing the unsampled ends of the hulls).
//! * **Slopes.** A least-squares line `x_{n+1} = p + s x_n` per interval, with the standard error
//!   `sqrt(RSS / (n - 2) / S_xx)` of `s` and the residual RMS (which measures the curvature of
//!   the branch, not noise). Local slopes `f'` come from least-squares lines over `bins` bins of
//!   equal width of the sorted points (a chord over a window of neighbours; single neighbouring
//!   pairs are too close for the finite integration accuracy). The curve thickness is the median
//!   over the bins of the RMS residual of a cubic fit.
//! * **Turning points.** The grazing of a flange by a return-to-return motion changes the map by
//!   a term of order `u^(3/2)` in the distance `u` from the grazing boundary (contact time
//!   `~ u^(1/2)` times penetration `~ u`: di Bernardo, Budd, Champneys & Kowalczyk 2008,
//!   *Piecewise-smooth dynamical systems*, ch. 7, degree of smoothness 2), so `f'` is continuous
//!   across the boundary and changes by `~ u^(1/2)` inside the interval with the contact: with
//!   the large flange stiffness of eq. (8) `f'` can change sign within nanometres of the
//!   boundary. An interval whose image extreme is not at the end where the expected slope sign
//!   puts it, by more than `turning_threshold` times the curve thickness, has such a turning
//!   point; there the strict lower bound of `+-f'` is `<= 0`.
//! * **Constants.** `a..e` are the lower bounds of the sign-corrected local slopes
//!   (`+f'` on I1 and I4, `-f'` on I2, I3 and I5), resolved at the bin width; the products
//!   are formed from them. Where a turning point was found the constant holds only away from it.
//! * **Orbit-wise expansion.** The conditions above are sufficient, with worst cases taken
//!   independently; along the observed orbit the products `|f'(x_n) f'(x_{n+1}) f'(x_{n+2})|`
//!   (`x_n in I1`) and `|f'(x_n) f'(x_{n+1})|` (`x_n in I2`) are evaluated with the local slopes
//!   (interpolated between bin centres), and the Lyapunov exponent of the map,
//!   `lambda = <log |f'(x_n)|>`, per return and per second (divided by the mean return time).

use std::collections::BTreeMap;
use std::fmt;

use nalgebra::{Matrix4, Vector4};
use serde::Serialize;

use crate::section::ReturnPair;
use crate::symbolic::{SymbolicReport, TransitionMatrix};

/// The transition matrix `A` of section 6 (rows and columns `I1..I5`).
pub const PAPER_A: [[u8; 5]; 5] = [
    [0, 0, 0, 0, 1],
    [0, 0, 0, 1, 1],
    [1, 1, 1, 0, 0],
    [1, 1, 1, 1, 1],
    [0, 0, 1, 1, 1],
];

/// The sign of `f'` the paper requires on `I1..I5`.
pub const PAPER_SIGNS: [i8; 5] = [1, -1, -1, 1, -1];

/// The bound each of `a..e` must exceed (`0 < a`, `0 < b`, `1 < c`, `1 < d`, `1 < e`).
pub const PAPER_BOUNDS: [f64; 5] = [0.0, 0.0, 1.0, 1.0, 1.0];

/// The expansion conditions of section 6 as products of the constants (0-based: `a = 0`).
pub const PAPER_PRODUCTS: [(&str, &[usize]); 5] = [
    ("aec", &[0, 4, 2]),
    ("aed", &[0, 4, 3]),
    ("aee", &[0, 4, 4]),
    ("bd", &[1, 3]),
    ("eb", &[4, 1]),
];

const NAMES: [char; 5] = ['a', 'b', 'c', 'd', 'e'];

/// What went wrong in [`analyse`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlowSymbolicError {
    /// An option is out of range.
    #[error("invalid option: {0}")]
    InvalidOptions(String),
    /// Too few return pairs to say anything.
    #[error("the return map has only {pairs} pairs; the symbolic analysis needs at least {needed}")]
    TooFewPairs {
        /// Pairs given.
        pairs: usize,
        /// Pairs needed.
        needed: usize,
    },
    /// Not all five intervals of figure 14 were observed (e.g. a periodic attractor).
    #[error(
        "the return map has fewer than five intervals: {summary}; the symbolic dynamics of section 6 needs all of I1..I5 (a periodic attractor visits only a few, a chaotic one may not reach all)"
    )]
    MissingIntervals {
        /// Points per interval `I1..I5`.
        counts: [usize; 5],
        /// Pairs without an interval label.
        unlabelled: usize,
        /// Human-readable summary (intervals seen, missing, contact words).
        summary: String,
    },
    /// An interval has too few points for a slope.
    #[error("interval I{interval} has only {points} points; a slope fit needs at least {needed}")]
    TooFewPoints {
        /// The interval (1..=5).
        interval: u8,
        /// Its points.
        points: usize,
        /// Points needed.
        needed: usize,
    },
}

/// Options of [`analyse`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlowSymbolicOptions {
    /// Letter of the rail touched at the maxima (the wheelset: `R`, positive `x1`).
    pub max_rail: u8,
    /// Letter of the rail touched at the minima (`L`).
    pub min_rail: u8,
    /// A transition is in the observed matrix when seen at least this often.
    pub min_count: u64,
    /// Most local-slope bins per interval.
    pub max_bins: usize,
    /// Points per bin aimed at (fewer bins for sparse intervals).
    pub points_per_bin: usize,
    /// Least points for a bin's slope (at least 3).
    pub min_bin_points: usize,
    /// Fraction of `I_j` that `f(I_i)` may miss and still count as covering it.
    pub cover_tolerance: f64,
    /// An image overshoot larger than this many curve thicknesses is a turning point.
    pub turning_threshold: f64,
}

impl Default for FlowSymbolicOptions {
    /// Rails `R`/`L`, `min_count` 3, at most 32 bins of about 20 points (at least 5), 1 %
    /// covering tolerance, turning points above 10 thicknesses.
    fn default() -> Self {
        Self {
            max_rail: b'R',
            min_rail: b'L',
            min_count: 3,
            max_bins: 32,
            points_per_bin: 20,
            min_bin_points: 5,
            cover_tolerance: 0.01,
            turning_threshold: 10.0,
        }
    }
}

impl FlowSymbolicOptions {
    /// Checks the ranges.
    ///
    /// # Errors
    /// `min_count` 0, `max_bins` or `points_per_bin` 0, `min_bin_points < 3`, a covering
    /// tolerance outside `[0, 1)`, a non-positive turning threshold.
    pub fn validate(&self) -> Result<(), FlowSymbolicError> {
        let bad = |m: String| Err(FlowSymbolicError::InvalidOptions(m));
        if self.min_count == 0 {
            return bad("min_count must be at least 1".into());
        }
        if self.max_bins == 0 || self.points_per_bin == 0 {
            return bad("max_bins and points_per_bin must be at least 1".into());
        }
        if self.min_bin_points < 3 {
            return bad(format!(
                "min_bin_points {} must be at least 3",
                self.min_bin_points
            ));
        }
        if !(self.cover_tolerance >= 0.0 && self.cover_tolerance < 1.0) {
            return bad(format!(
                "cover_tolerance {} must lie in [0, 1)",
                self.cover_tolerance
            ));
        }
        if !(self.turning_threshold.is_finite() && self.turning_threshold > 0.0) {
            return bad(format!(
                "turning_threshold {} must be positive",
                self.turning_threshold
            ));
        }
        Ok(())
    }
}

/// One interval `I_i` as observed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IntervalHull {
    /// 1..=5.
    pub interval: u8,
    /// Labelled points.
    pub points: usize,
    /// Smallest `x_n`.
    pub lo: f64,
    /// Largest `x_n`.
    pub hi: f64,
    /// Smallest `x_{n+1}` (the image hull).
    pub image_lo: f64,
    /// Largest `x_{n+1}`.
    pub image_hi: f64,
}

impl IntervalHull {
    /// `hi - lo`.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
}

/// The border between `I_i` and `I_{i+1}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Border {
    /// The left interval `i` (1..=4).
    pub left: u8,
    /// `lo(I_{i+1}) - hi(I_i)`: positive a gap, negative an overlap.
    pub gap: f64,
    /// The boundary estimate: the middle of the gap.
    pub at: f64,
    /// Points of `I_i` right of `lo(I_{i+1})` plus points of `I_{i+1}` left of `hi(I_i)`.
    pub misplaced: usize,
}

/// Where `f` sends a boundary point, against the paper's cycle of boundary points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundaryImage {
    /// `k` of `b_k` (0..=5: `b0 = lo(I1)`, `b_k` the border `I_k | I_{k+1}`, `b5 = hi(I5)`).
    pub k: usize,
    /// `b_k`.
    pub x: f64,
    /// `x_{n+1}` of the labelled point next to `b_k` on its left (the last point of `I_k`).
    pub image_from_left: Option<f64>,
    /// ... on its right (the first point of `I_{k+1}`).
    pub image_from_right: Option<f64>,
    /// The boundary point the paper's matrix requires as the image ([`PAPER_BOUNDARY_CYCLE`]).
    pub target: usize,
    /// `b_target`.
    pub target_x: f64,
    /// Mean of the one-sided images minus `b_target`.
    pub miss: f64,
}

/// The images of the boundary points that make the paper's `A` exact (a Markov partition):
/// `f(b0) = b4`, `f(b1) = b5`, `f(b2) = b3`, `f(b3) = b0`, `f(b4) = b5`, `f(b5) = b2`
/// (`f(I1) = [b4, b5] = I5`, `f(I2) = [b3, b5]`, `f(I3) = [b0, b3]`, `f(I4) = [b0, b5]`,
/// `f(I5) = [b2, b5]`; the cycle `b0 b4 b5 b2 b3` is the paper's five-cycle).
pub const PAPER_BOUNDARY_CYCLE: [usize; 6] = [4, 5, 3, 0, 5, 2];

/// The partition of the `x1` axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Partition {
    /// `I1..I5`.
    pub intervals: [IntervalHull; 5],
    /// The four borders.
    pub borders: [Border; 4],
    /// The six boundary points `b0 = lo(I1)`, the four border estimates, `b5 = hi(I5)`.
    pub boundaries: [f64; 6],
    /// Whether all hulls are disjoint and in the order `I1 < ... < I5` (also non-adjacent
    /// pairs).
    pub ordered: bool,
}

/// One bin of the local-slope estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlopeBin {
    /// Mean `x_n` of the bin's points.
    pub x: f64,
    /// Mean `x_{n+1}` of the bin's points.
    pub y: f64,
    /// Least-squares slope over the bin.
    pub slope: f64,
    /// Points.
    pub points: usize,
}

/// A place where `f'` changes sign inside an interval, next to one of its ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurningPoint {
    /// `x_n` of the image extreme.
    pub x: f64,
    /// Whether it lies at the left end (`true`) or the right end of the interval.
    pub left_end: bool,
    /// Its distance from that end.
    pub distance: f64,
    /// How far the image extends beyond the image of the end point.
    pub overshoot: f64,
}

/// The map on one interval.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SlopeFit {
    /// 1..=5.
    pub interval: u8,
    /// The sign of `f'` the paper requires.
    pub expected_sign: i8,
    /// Least-squares slope of `x_{n+1}` on `x_n` over the whole interval.
    pub slope: f64,
    /// Its standard error.
    pub slope_stderr: f64,
    /// RMS residual of that line.
    pub residual_rms: f64,
    /// Whether `slope` has the expected sign.
    pub sign_ok: bool,
    /// The bins.
    pub bins: Vec<SlopeBin>,
    /// Bin width.
    pub bin_width: f64,
    /// Smallest bin slope and its `x`.
    pub local_min: (f64, f64),
    /// Largest bin slope and its `x`.
    pub local_max: (f64, f64),
    /// Whether every bin slope has the expected sign.
    pub local_sign_ok: bool,
    /// Median RMS residual of cubic fits over the bins (the curve's thickness); NaN without
    /// bins of at least 8 points.
    pub thickness: f64,
    /// Turning points at the ends.
    pub turning_points: Vec<TurningPoint>,
}

impl SlopeFit {
    /// The local slope at `x`: piecewise linear between bin centres, constant beyond.
    pub fn local_slope(&self, x: f64) -> f64 {
        let b = &self.bins;
        match b.len() {
            0 => self.slope,
            1 => b[0].slope,
            _ => {
                if x <= b[0].x {
                    return b[0].slope;
                }
                let last = b.len() - 1;
                if x >= b[last].x {
                    return b[last].slope;
                }
                let k = b.partition_point(|q| q.x <= x).clamp(1, last);
                let (p, q) = (b[k - 1], b[k]);
                let t = (x - p.x) / (q.x - p.x);
                p.slope + t * (q.slope - p.slope)
            }
        }
    }
}

/// One of the constants `a..e`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlopeConstant {
    /// `a`..`e`.
    pub name: char,
    /// 1..=5.
    pub interval: u8,
    /// The lower bound of `sign * f'` over the bins (the constant resolved at the bin width).
    pub value: f64,
    /// Where it is attained.
    pub at: f64,
    /// What it must exceed (0 or 1).
    pub bound: f64,
    /// `value > bound`.
    pub holds: bool,
    /// A turning point makes the strict bound `<= 0` within nanometres of an end.
    pub turning_point: bool,
}

/// One expansion condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProductCheck {
    /// `aec`, `aed`, `aee`, `bd` or `eb`.
    pub name: String,
    /// The product of the constants.
    pub value: f64,
    /// `value > 1`.
    pub holds: bool,
}

/// The expansion along the observed orbit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrbitExpansion {
    /// Orbit segments starting in `I1` (three steps).
    pub through_i1: usize,
    /// Smallest `|(f^3)'|` on them and the itinerary where it occurred.
    pub min_i1: (f64, String),
    /// How many of them have `|(f^3)'| <= 1`.
    pub contracting_i1: usize,
    /// Orbit segments starting in `I2` (two steps).
    pub through_i2: usize,
    /// Smallest `|(f^2)'|` and its itinerary.
    pub min_i2: (f64, String),
    /// How many have `|(f^2)'| <= 1`.
    pub contracting_i2: usize,
    /// `<log |f'(x_n)|>` over the labelled points (per return).
    pub lyapunov_per_return: f64,
    /// Mean time between returns (s).
    pub mean_return_time: f64,
    /// `lyapunov_per_return / mean_return_time` (1/s).
    pub lyapunov_per_second: f64,
}

/// A transition where two matrices differ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Difference {
    /// From `I_from` (1..=5).
    pub from: u8,
    /// To `I_to`.
    pub to: u8,
    /// The paper's entry.
    pub paper: u8,
    /// The computed entry.
    pub computed: u8,
    /// How often the transition was seen.
    pub count: u64,
    /// Fraction of `I_to` covered by the image hull of `I_from`.
    pub coverage: f64,
    /// Why, in words.
    pub explanation: String,
}

/// The transition matrices.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Transitions {
    /// Observed counts.
    pub counts: [[u64; 5]; 5],
    /// Transitions counted in total.
    pub total: u64,
    /// The threshold used.
    pub min_count: u64,
    /// `counts >= min_count`.
    pub observed: [[u8; 5]; 5],
    /// `|f(I_i) n I_j| / |I_j|` from the hulls.
    pub coverage: [[f64; 5]; 5],
    /// `coverage >= 1 - cover_tolerance`.
    pub covering: [[u8; 5]; 5],
    /// The paper's `A`.
    pub paper: [[u8; 5]; 5],
    /// Whether the observed matrix equals `A`.
    pub observed_equals_paper: bool,
    /// Where it differs.
    pub observed_differences: Vec<Difference>,
    /// Whether the covering matrix equals `A`.
    pub covering_equals_paper: bool,
    /// Where it differs.
    pub covering_differences: Vec<Difference>,
    /// Transitions seen, but fewer than `min_count` times: `(from, to, count)`.
    pub rare: Vec<(u8, u8, u64)>,
}

/// Everything [`analyse`] finds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlowSymbolics {
    /// The options used.
    pub options: FlowSymbolicOptions,
    /// Pairs analysed.
    pub pairs: usize,
    /// Pairs with an interval label.
    pub labelled: usize,
    /// The contact words of the unlabelled pairs with their counts.
    pub unlabelled_words: BTreeMap<String, usize>,
    /// The partition.
    pub partition: Partition,
    /// The contact words per interval (index 0 is I1) with their counts.
    pub interval_words: Vec<BTreeMap<String, usize>>,
    /// The images of the six boundary points against [`PAPER_BOUNDARY_CYCLE`].
    pub boundary_images: [BoundaryImage; 6],
    /// The slopes per interval.
    pub slopes: Vec<SlopeFit>,
    /// `a..e`.
    pub constants: [SlopeConstant; 5],
    /// `aec, aed, aee, bd, eb`.
    pub products: Vec<ProductCheck>,
    /// Along the orbit.
    pub expansion: OrbitExpansion,
    /// The matrices.
    pub transitions: Transitions,
    /// The symbolic dynamics of the observed matrix (traces, `N(k)`, entropy).
    pub symbolic: Option<SymbolicReport>,
    /// Why there is none (e.g. a zero row: an interval whose transitions were all rarer than
    /// `min_count`).
    pub symbolic_error: Option<String>,
}

impl FlowSymbolics {
    /// Whether every slope constant and every product condition holds at the bin resolution.
    pub fn conditions_hold(&self) -> bool {
        self.constants.iter().all(|c| c.holds) && self.products.iter().all(|p| p.holds)
    }
}

/// The interval `1..=5` of a pair, or `None` (module docs).
pub fn label(p: &ReturnPair, opts: &FlowSymbolicOptions) -> Option<u8> {
    if p.x_n > 0.0 {
        p.contacts.paper_interval(opts.max_rail, opts.min_rail)
    } else {
        None
    }
}

/// Least pairs [`analyse`] accepts.
pub const MIN_PAIRS: usize = 20;

/// Least points per interval.
pub const MIN_INTERVAL_POINTS: usize = 3;

/// The symbolic analysis of a computed first return map (module docs); `up_to` is the
/// largest period of the table of the observed matrix.
///
/// # Errors
/// Invalid options, fewer than [`MIN_PAIRS`] pairs, an interval never observed or with fewer
/// than [`MIN_INTERVAL_POINTS`] points.
pub fn analyse(
    pairs: &[ReturnPair],
    opts: &FlowSymbolicOptions,
    up_to: usize,
) -> Result<FlowSymbolics, FlowSymbolicError> {
    opts.validate()?;
    if pairs.len() < MIN_PAIRS {
        return Err(FlowSymbolicError::TooFewPairs {
            pairs: pairs.len(),
            needed: MIN_PAIRS,
        });
    }
    let labels: Vec<Option<u8>> = pairs.iter().map(|p| label(p, opts)).collect();
    let mut pts: [Vec<(f64, f64)>; 5] = Default::default();
    let mut unlabelled_words = BTreeMap::new();
    let mut interval_words = vec![BTreeMap::new(); 5];
    for (p, l) in pairs.iter().zip(&labels) {
        match l {
            Some(i) => {
                pts[*i as usize - 1].push((p.x_n, p.x_next));
                *interval_words[*i as usize - 1]
                    .entry(p.contacts.to_string())
                    .or_insert(0) += 1;
            }
            None => *unlabelled_words.entry(p.contacts.to_string()).or_insert(0) += 1,
        }
    }
    let counts: [usize; 5] = std::array::from_fn(|i| pts[i].len());
    let labelled: usize = counts.iter().sum();
    let unlabelled = pairs.len() - labelled;
    if counts.contains(&0) {
        let seen: Vec<String> = (0..5)
            .filter(|&i| counts[i] > 0)
            .map(|i| format!("I{} ({} points)", i + 1, counts[i]))
            .collect();
        let missing: Vec<String> = (0..5)
            .filter(|&i| counts[i] == 0)
            .map(|i| format!("I{}", i + 1))
            .collect();
        let mut words: Vec<(usize, String)> = pairs
            .iter()
            .fold(BTreeMap::<String, usize>::new(), |mut m, p| {
                *m.entry(p.contacts.to_string()).or_insert(0) += 1;
                m
            })
            .into_iter()
            .map(|(w, c)| (c, w))
            .collect();
        words.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
        let words: Vec<String> = words
            .iter()
            .take(6)
            .map(|(c, w)| format!("{w} x{c}"))
            .collect();
        let summary = format!(
            "{} of {} pairs show {} of the five ({}), never {}; {} pairs unlabelled; contact words seen: {}",
            labelled,
            pairs.len(),
            seen.len(),
            if seen.is_empty() {
                "none".into()
            } else {
                seen.join(", ")
            },
            missing.join(", "),
            unlabelled,
            words.join(", ")
        );
        return Err(FlowSymbolicError::MissingIntervals {
            counts,
            unlabelled,
            summary,
        });
    }
    for (i, &c) in counts.iter().enumerate() {
        if c < MIN_INTERVAL_POINTS {
            return Err(FlowSymbolicError::TooFewPoints {
                interval: i as u8 + 1,
                points: c,
                needed: MIN_INTERVAL_POINTS,
            });
        }
    }
    for v in &mut pts {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let partition = partition(&pts);
    let boundary_images: [BoundaryImage; 6] = std::array::from_fn(|k| {
        let left = (k >= 1).then(|| pts[k - 1][pts[k - 1].len() - 1].1);
        let right = (k <= 4).then(|| pts[k][0].1);
        let target = PAPER_BOUNDARY_CYCLE[k];
        let target_x = partition.boundaries[target];
        let mean = match (left, right) {
            (Some(a), Some(b)) => 0.5 * (a + b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => f64::NAN,
        };
        BoundaryImage {
            k,
            x: partition.boundaries[k],
            image_from_left: left,
            image_from_right: right,
            target,
            target_x,
            miss: mean - target_x,
        }
    });
    let slopes: Vec<SlopeFit> = (0..5).map(|i| fit_interval(i, &pts[i], opts)).collect();
    let constants: [SlopeConstant; 5] =
        std::array::from_fn(|i| {
            let s = &slopes[i];
            let sign = f64::from(PAPER_SIGNS[i]);
            let (value, at) = s.bins.iter().map(|b| (sign * b.slope, b.x)).fold(
                (f64::INFINITY, f64::NAN),
                |m, q| if q.0 < m.0 { q } else { m },
            );
            SlopeConstant {
                name: NAMES[i],
                interval: i as u8 + 1,
                value,
                at,
                bound: PAPER_BOUNDS[i],
                holds: value > PAPER_BOUNDS[i],
                turning_point: !s.turning_points.is_empty(),
            }
        });
    let products = PAPER_PRODUCTS
        .iter()
        .map(|(name, idx)| {
            let value: f64 = idx.iter().map(|&k| constants[k].value).product();
            ProductCheck {
                name: (*name).into(),
                value,
                holds: value > 1.0,
            }
        })
        .collect();
    let expansion = orbit_expansion(pairs, &labels, &slopes);
    let transitions = transitions(pairs, &labels, &partition, opts);
    let symbolic = TransitionMatrix::new(
        transitions
            .observed
            .iter()
            .map(|r| r.to_vec())
            .collect::<Vec<_>>(),
    )
    .and_then(|m| m.report(up_to));
    let (symbolic, symbolic_error) = match symbolic {
        Ok(r) => (Some(r), None),
        Err(e) => (None, Some(e.to_string())),
    };
    Ok(FlowSymbolics {
        options: *opts,
        pairs: pairs.len(),
        labelled,
        unlabelled_words,
        partition,
        interval_words,
        boundary_images,
        slopes,
        constants,
        products,
        expansion,
        transitions,
        symbolic,
        symbolic_error,
    })
}

fn partition(pts: &[Vec<(f64, f64)>; 5]) -> Partition {
    let intervals: [IntervalHull; 5] = std::array::from_fn(|i| {
        let v = &pts[i];
        let (image_lo, image_hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            });
        IntervalHull {
            interval: i as u8 + 1,
            points: v.len(),
            lo: v[0].0,
            hi: v[v.len() - 1].0,
            image_lo,
            image_hi,
        }
    });
    let borders: [Border; 4] = std::array::from_fn(|i| {
        let (l, r) = (&intervals[i], &intervals[i + 1]);
        let misplaced = pts[i].iter().filter(|p| p.0 >= r.lo).count()
            + pts[i + 1].iter().filter(|p| p.0 <= l.hi).count();
        Border {
            left: i as u8 + 1,
            gap: r.lo - l.hi,
            at: 0.5 * (r.lo + l.hi),
            misplaced,
        }
    });
    let ordered = (0..5).all(|i| (i + 1..5).all(|j| intervals[i].hi < intervals[j].lo));
    let boundaries = [
        intervals[0].lo,
        borders[0].at,
        borders[1].at,
        borders[2].at,
        borders[3].at,
        intervals[4].hi,
    ];
    Partition {
        intervals,
        borders,
        boundaries,
        ordered,
    }
}

/// Least-squares line through `pts`: (slope, stderr, residual rms).
fn line_fit(pts: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for p in pts {
        let (dx, dy) = (p.0 - mx, p.1 - my);
        sxx += dx * dx;
        sxy += dx * dy;
    }
    if sxx <= 0.0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let s = sxy / sxx;
    let rss: f64 = pts
        .iter()
        .map(|p| {
            let r = p.1 - my - s * (p.0 - mx);
            r * r
        })
        .sum();
    let stderr = if pts.len() > 2 {
        (rss / (n - 2.0) / sxx).sqrt()
    } else {
        f64::NAN
    };
    (s, stderr, (rss / n).sqrt())
}

/// RMS residual of a least-squares cubic through `pts` (at least 8 points), or NaN.
fn cubic_residual(pts: &[(f64, f64)]) -> f64 {
    if pts.len() < 8 {
        return f64::NAN;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let h = pts.iter().map(|p| (p.0 - mx).abs()).fold(0.0f64, f64::max);
    if h <= 0.0 {
        return f64::NAN;
    }
    let mut ata = Matrix4::<f64>::zeros();
    let mut aty = Vector4::<f64>::zeros();
    for p in pts {
        let u = (p.0 - mx) / h;
        let row = Vector4::new(1.0, u, u * u, u * u * u);
        ata += row * row.transpose();
        aty += row * (p.1 - my);
    }
    let Some(c) = ata.lu().solve(&aty) else {
        return f64::NAN;
    };
    let rss: f64 = pts
        .iter()
        .map(|p| {
            let u = (p.0 - mx) / h;
            let r = p.1 - my - (c[0] + u * (c[1] + u * (c[2] + u * c[3])));
            r * r
        })
        .sum();
    (rss / (n - 4.0)).sqrt()
}

fn fit_interval(i: usize, pts: &[(f64, f64)], opts: &FlowSymbolicOptions) -> SlopeFit {
    let sign = PAPER_SIGNS[i];
    let (slope, slope_stderr, residual_rms) = line_fit(pts);
    let (lo, hi) = (pts[0].0, pts[pts.len() - 1].0);
    let nb = (pts.len() / opts.points_per_bin).clamp(1, opts.max_bins);
    let width = (hi - lo) / nb as f64;
    let mut bins = Vec::with_capacity(nb);
    let mut thick = Vec::with_capacity(nb);
    let mut start = 0;
    for k in 0..nb {
        let edge = if k + 1 == nb {
            f64::INFINITY
        } else {
            lo + (k + 1) as f64 * width
        };
        let end = start + pts[start..].partition_point(|p| p.0 < edge);
        let b = &pts[start..end];
        if b.len() >= opts.min_bin_points {
            let (s, _, _) = line_fit(b);
            if s.is_finite() {
                bins.push(SlopeBin {
                    x: b.iter().map(|p| p.0).sum::<f64>() / b.len() as f64,
                    y: b.iter().map(|p| p.1).sum::<f64>() / b.len() as f64,
                    slope: s,
                    points: b.len(),
                });
            }
            let r = cubic_residual(b);
            if r.is_finite() {
                thick.push(r);
            }
        }
        start = end;
    }
    let local_min = bins
        .iter()
        .map(|b| (b.slope, b.x))
        .fold(
            (f64::INFINITY, f64::NAN),
            |m, q| if q.0 < m.0 { q } else { m },
        );
    let local_max =
        bins.iter()
            .map(|b| (b.slope, b.x))
            .fold(
                (f64::NEG_INFINITY, f64::NAN),
                |m, q| {
                    if q.0 > m.0 { q } else { m }
                },
            );
    let s = f64::from(sign);
    let local_sign_ok = !bins.is_empty() && bins.iter().all(|b| s * b.slope > 0.0);
    thick.sort_by(f64::total_cmp);
    let thickness = if thick.is_empty() {
        f64::NAN
    } else {
        thick[thick.len() / 2]
    };
    let turning_points = turning_points(pts, sign, thickness, opts.turning_threshold);
    SlopeFit {
        interval: i as u8 + 1,
        expected_sign: sign,
        slope,
        slope_stderr,
        residual_rms,
        sign_ok: s * slope > 0.0,
        bins,
        bin_width: width,
        local_min,
        local_max,
        local_sign_ok,
        thickness,
        turning_points,
    }
}

/// Image extremes that are not at the end where the expected sign puts them (module docs).
fn turning_points(pts: &[(f64, f64)], sign: i8, thickness: f64, factor: f64) -> Vec<TurningPoint> {
    let (first, last) = (pts[0], pts[pts.len() - 1]);
    let scale = pts.iter().map(|p| p.1.abs()).fold(0.0f64, f64::max);
    let floor = 16.0 * f64::EPSILON * scale;
    let thr = if thickness.is_finite() {
        (factor * thickness).max(floor)
    } else {
        floor
    };
    let (imax, pmax) =
        pts.iter().enumerate().fold(
            (0, first),
            |m, (k, p)| if p.1 > m.1.1 { (k, *p) } else { m },
        );
    let (imin, pmin) =
        pts.iter().enumerate().fold(
            (0, first),
            |m, (k, p)| if p.1 < m.1.1 { (k, *p) } else { m },
        );
    let mut out = Vec::new();
    // Increasing: the image is lowest at the left end and highest at the right end.
    let (left, right) = if sign > 0 {
        (
            (imin, pmin, first.1 - pmin.1),
            (imax, pmax, pmax.1 - last.1),
        )
    } else {
        (
            (imax, pmax, pmax.1 - first.1),
            (imin, pmin, last.1 - pmin.1),
        )
    };
    if left.0 != 0 && left.2 > thr {
        out.push(TurningPoint {
            x: left.1.0,
            left_end: true,
            distance: left.1.0 - first.0,
            overshoot: left.2,
        });
    }
    if right.0 != pts.len() - 1 && right.2 > thr {
        out.push(TurningPoint {
            x: right.1.0,
            left_end: false,
            distance: last.0 - right.1.0,
            overshoot: right.2,
        });
    }
    out
}

fn orbit_expansion(
    pairs: &[ReturnPair],
    labels: &[Option<u8>],
    slopes: &[SlopeFit],
) -> OrbitExpansion {
    let slope_at = |k: usize| -> Option<(u8, f64)> {
        labels[k].map(|l| (l, slopes[l as usize - 1].local_slope(pairs[k].x_n)))
    };
    let consecutive = |k: usize, steps: usize| -> bool {
        k + steps < pairs.len() && (0..steps).all(|s| pairs[k + s + 1].n == pairs[k + s].n + 1)
    };
    let mut e = OrbitExpansion {
        through_i1: 0,
        min_i1: (f64::INFINITY, String::new()),
        contracting_i1: 0,
        through_i2: 0,
        min_i2: (f64::INFINITY, String::new()),
        contracting_i2: 0,
        lyapunov_per_return: f64::NAN,
        mean_return_time: f64::NAN,
        lyapunov_per_second: f64::NAN,
    };
    let (mut sum_log, mut n_log) = (0.0, 0usize);
    for k in 0..pairs.len() {
        let Some((l, s0)) = slope_at(k) else {
            continue;
        };
        sum_log += s0.abs().ln();
        n_log += 1;
        let steps = match l {
            1 => 3,
            2 => 2,
            _ => continue,
        };
        if !consecutive(k, steps - 1) {
            continue;
        }
        let mut prod = s0.abs();
        let mut itin = [l, 0, 0];
        let mut ok = true;
        for s in 1..steps {
            match slope_at(k + s) {
                Some((m, sl)) => {
                    prod *= sl.abs();
                    itin[s] = m;
                }
                None => ok = false,
            }
        }
        if !ok {
            continue;
        }
        let (count, min, contracting) = if l == 1 {
            (&mut e.through_i1, &mut e.min_i1, &mut e.contracting_i1)
        } else {
            (&mut e.through_i2, &mut e.min_i2, &mut e.contracting_i2)
        };
        *count += 1;
        if prod <= 1.0 {
            *contracting += 1;
        }
        if prod < min.0 {
            let names: Vec<String> = itin[..steps].iter().map(|m| format!("I{m}")).collect();
            *min = (prod, names.join(" "));
        }
    }
    if n_log > 0 {
        e.lyapunov_per_return = sum_log / n_log as f64;
    }
    let dts: Vec<f64> = pairs
        .windows(2)
        .filter(|w| w[1].n == w[0].n + 1)
        .map(|w| w[1].t_n - w[0].t_n)
        .collect();
    if !dts.is_empty() {
        e.mean_return_time = dts.iter().sum::<f64>() / dts.len() as f64;
        e.lyapunov_per_second = e.lyapunov_per_return / e.mean_return_time;
    }
    e
}

fn transitions(
    pairs: &[ReturnPair],
    labels: &[Option<u8>],
    part: &Partition,
    opts: &FlowSymbolicOptions,
) -> Transitions {
    let mut counts = [[0u64; 5]; 5];
    for k in 0..pairs.len().saturating_sub(1) {
        if pairs[k + 1].n != pairs[k].n + 1 {
            continue;
        }
        if let (Some(i), Some(j)) = (labels[k], labels[k + 1]) {
            counts[i as usize - 1][j as usize - 1] += 1;
        }
    }
    let total = counts.iter().flatten().sum();
    let observed: [[u8; 5]; 5] =
        std::array::from_fn(|i| std::array::from_fn(|j| u8::from(counts[i][j] >= opts.min_count)));
    let iv = &part.intervals;
    let coverage: [[f64; 5]; 5] = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let w = iv[j].width();
            let ov = iv[i].image_hi.min(iv[j].hi) - iv[i].image_lo.max(iv[j].lo);
            if w > 0.0 {
                (ov / w).clamp(0.0, 1.0)
            } else if iv[j].lo >= iv[i].image_lo && iv[j].hi <= iv[i].image_hi {
                1.0
            } else {
                0.0
            }
        })
    });
    let covering: [[u8; 5]; 5] = std::array::from_fn(|i| {
        std::array::from_fn(|j| u8::from(coverage[i][j] >= 1.0 - opts.cover_tolerance))
    });
    let diffs = |m: &[[u8; 5]; 5]| -> Vec<Difference> {
        let mut out = Vec::new();
        for i in 0..5 {
            for j in 0..5 {
                if m[i][j] != PAPER_A[i][j] {
                    out.push(Difference {
                        from: i as u8 + 1,
                        to: j as u8 + 1,
                        paper: PAPER_A[i][j],
                        computed: m[i][j],
                        count: counts[i][j],
                        coverage: coverage[i][j],
                        explanation: explain(i, j, &counts, &coverage, part, opts),
                    });
                }
            }
        }
        out
    };
    let observed_differences = diffs(&observed);
    let covering_differences = diffs(&covering);
    let mut rare = Vec::new();
    for (i, row) in counts.iter().enumerate() {
        for (j, &c) in row.iter().enumerate() {
            if c > 0 && c < opts.min_count {
                rare.push((i as u8 + 1, j as u8 + 1, c));
            }
        }
    }
    Transitions {
        counts,
        total,
        min_count: opts.min_count,
        observed,
        coverage,
        covering,
        paper: PAPER_A,
        observed_equals_paper: observed_differences.is_empty(),
        observed_differences,
        covering_equals_paper: covering_differences.is_empty(),
        covering_differences,
        rare,
    }
}

/// A sentence on the transition `I(i+1) -> I(j+1)` from the counts and hulls.
fn explain(
    i: usize,
    j: usize,
    counts: &[[u64; 5]; 5],
    coverage: &[[f64; 5]; 5],
    part: &Partition,
    opts: &FlowSymbolicOptions,
) -> String {
    let (a, b) = (&part.intervals[i], &part.intervals[j]);
    let c = counts[i][j];
    let cov = coverage[i][j];
    let total_i: u64 = counts[i].iter().sum();
    let hull = format!(
        "f(I{}) = [{:.7e}, {:.7e}], I{} = [{:.7e}, {:.7e}]",
        i + 1,
        a.image_lo,
        a.image_hi,
        j + 1,
        b.lo,
        b.hi
    );
    if PAPER_A[i][j] == 0 {
        let reach = if a.image_lo > b.lo && a.image_lo < b.hi {
            format!(
                "its lower end reaches {:.3e} m into I{} from the right",
                b.hi - a.image_lo,
                j + 1
            )
        } else if a.image_hi > b.lo && a.image_hi < b.hi {
            format!(
                "its upper end reaches {:.3e} m into I{} from the left",
                a.image_hi - b.lo,
                j + 1
            )
        } else if cov > 0.0 {
            format!("it overlaps I{}", j + 1)
        } else {
            "the hulls do not overlap".into()
        };
        format!(
            "seen {c} times ({:.2} % of the transitions from I{}); {hull}: {reach} and covers {:.1} % of it. \
             The paper's A_ij = 1 means f(I_i) covers I_j; a partial overlap makes a transition possible \
             that A excludes (the boundary points are not an exact periodic orbit of f).",
            100.0 * c as f64 / total_i.max(1) as f64,
            i + 1,
            100.0 * cov,
        )
    } else {
        format!(
            "seen {c} times (threshold {}); {hull}: f(I{}) covers {:.1} % of I{}",
            opts.min_count,
            i + 1,
            100.0 * cov,
            j + 1
        )
    }
}

impl fmt::Display for FlowSymbolics {
    /// A plain-text report: partition, slopes, constants, matrices, differences.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.partition;
        writeln!(
            f,
            "{} return pairs, {} labelled by the intervals of figure 14",
            self.pairs, self.labelled
        )?;
        if !self.unlabelled_words.is_empty() {
            let w: Vec<String> = self
                .unlabelled_words
                .iter()
                .map(|(w, c)| format!("{w} x{c}"))
                .collect();
            writeln!(f, "unlabelled contact words: {}", w.join(", "))?;
        }
        writeln!(
            f,
            "partition of the x1 axis ({}):",
            if p.ordered {
                "disjoint, ordered I1 < I2 < I3 < I4 < I5"
            } else {
                "NOT disjoint and ordered"
            }
        )?;
        writeln!(
            f,
            "  {:<3} {:>6}  {:>14} {:>14}  {:>14} {:>14}",
            "", "points", "x1 from", "x1 to", "f from", "f to"
        )?;
        for iv in &p.intervals {
            writeln!(
                f,
                "  I{}  {:>6}  {:>14.8e} {:>14.8e}  {:>14.8e} {:>14.8e}",
                iv.interval, iv.points, iv.lo, iv.hi, iv.image_lo, iv.image_hi
            )?;
        }
        for b in &p.borders {
            writeln!(
                f,
                "  border I{}|I{} at {:.8e}: {} {:.3e} m, {} misplaced points",
                b.left,
                b.left + 1,
                b.at,
                if b.gap > 0.0 { "gap" } else { "OVERLAP" },
                b.gap.abs(),
                b.misplaced
            )?;
        }
        writeln!(
            f,
            "boundary points and their images (paper: the cycle b0 b4 b5 b2 b3 and b1 -> b5):"
        )?;
        for b in &self.boundary_images {
            let side = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.8e}"));
            writeln!(
                f,
                "  b{} = {:.8e}: f from the left {}, from the right {}; paper b{} = {:.8e}, miss {:+.3e} m",
                b.k,
                b.x,
                side(b.image_from_left),
                side(b.image_from_right),
                b.target,
                b.target_x,
                b.miss
            )?;
        }
        writeln!(f, "slopes of the map (least squares; local: bin fits):")?;
        for s in &self.slopes {
            writeln!(
                f,
                "  I{}: f' = {:+.4} +- {:.1e} (rms {:.1e}, sign {} {}), local {:+.4} .. {:+.4} over {} bins of {:.2e} m, thickness {:.1e}",
                s.interval,
                s.slope,
                s.slope_stderr,
                s.residual_rms,
                if s.expected_sign > 0 { "+" } else { "-" },
                if s.sign_ok && s.local_sign_ok {
                    "ok"
                } else if s.sign_ok {
                    "ok overall, not in every bin"
                } else {
                    "WRONG"
                },
                s.local_min.0,
                s.local_max.0,
                s.bins.len(),
                s.bin_width,
                s.thickness
            )?;
            for t in &s.turning_points {
                writeln!(
                    f,
                    "      turning point {:.2e} m from the {} end (x1 = {:.8e}), image overshoot {:.2e} m",
                    t.distance,
                    if t.left_end { "left" } else { "right" },
                    t.x,
                    t.overshoot
                )?;
            }
        }
        writeln!(
            f,
            "constants (lower bounds of the sign-corrected bin slopes):"
        )?;
        for c in &self.constants {
            writeln!(
                f,
                "  {} = {:.4} on I{} (at x1 = {:.6e}); needs {} < {}: {}{}",
                c.name,
                c.value,
                c.interval,
                c.at,
                c.bound,
                c.name,
                if c.holds { "holds" } else { "FAILS" },
                if c.turning_point {
                    " (away from a turning point, where it fails)"
                } else {
                    ""
                }
            )?;
        }
        let prods: Vec<String> = self
            .products
            .iter()
            .map(|q| {
                format!(
                    "{} = {:.4} {}",
                    q.name,
                    q.value,
                    if q.holds { "> 1" } else { "<= 1 FAILS" }
                )
            })
            .collect();
        writeln!(f, "expansion conditions: {}", prods.join(", "))?;
        let e = &self.expansion;
        writeln!(
            f,
            "along the orbit: |(f^3)'| from I1 >= {:.4} ({}; {} of {} <= 1), |(f^2)'| from I2 >= {:.4} ({}; {} of {} <= 1)",
            e.min_i1.0,
            e.min_i1.1,
            e.contracting_i1,
            e.through_i1,
            e.min_i2.0,
            e.min_i2.1,
            e.contracting_i2,
            e.through_i2
        )?;
        writeln!(
            f,
            "Lyapunov exponent of the map <log|f'|> = {:.4} per return, mean return time {:.4} s: {:.4} 1/s",
            e.lyapunov_per_return, e.mean_return_time, e.lyapunov_per_second
        )?;
        let t = &self.transitions;
        writeln!(
            f,
            "transitions (counts; observed matrix: count >= {}; [paper's A]; covering fraction of I_j):",
            t.min_count
        )?;
        for i in 0..5 {
            let cells: Vec<String> = (0..5)
                .map(|j| {
                    format!(
                        "{:>6} {} [{}] {:>5.1}%",
                        t.counts[i][j],
                        t.observed[i][j],
                        t.paper[i][j],
                        100.0 * t.coverage[i][j]
                    )
                })
                .collect();
            writeln!(f, "  I{}: {}", i + 1, cells.join(" |"))?;
        }
        let rows = |m: &[[u8; 5]; 5]| -> String {
            m.iter()
                .map(|r| r.iter().map(|v| v.to_string()).collect::<String>())
                .collect::<Vec<_>>()
                .join(",")
        };
        writeln!(f, "observed matrix  {}", rows(&t.observed))?;
        writeln!(f, "covering matrix  {}", rows(&t.covering))?;
        writeln!(f, "paper's matrix A {}", rows(&t.paper))?;
        for (name, eq, d) in [
            ("observed", t.observed_equals_paper, &t.observed_differences),
            ("covering", t.covering_equals_paper, &t.covering_differences),
        ] {
            if eq {
                writeln!(f, "the {name} matrix equals the paper's")?;
            } else {
                writeln!(f, "the {name} matrix differs from the paper's:")?;
                for x in d {
                    writeln!(
                        f,
                        "  I{} -> I{}: computed {}, paper {}: {}",
                        x.from, x.to, x.computed, x.paper, x.explanation
                    )?;
                }
            }
        }
        for (i, j, c) in &t.rare {
            writeln!(
                f,
                "rare transition I{i} -> I{j}: seen {c} times (below the threshold)"
            )?;
        }
        match (&self.symbolic, &self.symbolic_error) {
            (Some(r), _) => write!(f, "symbolic dynamics of the observed matrix:\n{r}"),
            (None, e) => writeln!(
                f,
                "no symbolic dynamics of the observed matrix: {}",
                e.as_deref().unwrap_or("not computed")
            ),
        }
    }
}

#[cfg(test)]
mod tests;
