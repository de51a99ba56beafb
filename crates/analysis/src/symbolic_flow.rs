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

use serde::Serialize;

use crate::section::ReturnPair;
use crate::symbolic::{SymbolicError, SymbolicReport, TransitionMatrix};

/// The structure the paper gives the return map (section 6): which transitions the five
/// intervals admit, the sign of `f'` and the bound of the constant `a..e` on each interval,
/// the expansion conditions, and the images of the boundary points. The caller supplies it
/// (the paper's is `hunting_paper::claims::INTERVAL_MODEL`); the analysis measures the map
/// against it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntervalModel {
    /// The transition matrix `A` (rows and columns `I1..I5`): `A_ij = 1` iff `f(I_i)`
    /// covers `I_j`.
    pub matrix: [[u8; 5]; 5],
    /// The sign of `f'` required on `I1..I5`.
    pub signs: [i8; 5],
    /// The bound each of `a..e` must exceed.
    pub bounds: [f64; 5],
    /// The expansion conditions as products of the constants (0-based: `a = 0`), each
    /// required to exceed 1.
    pub products: [(&'static str, &'static [usize]); 5],
    /// The images of the boundary points that make `matrix` exact (a Markov partition):
    /// `f(b_k) = b_{boundary_cycle[k]}`.
    pub boundary_cycle: [usize; 6],
}

const NAMES: [char; 5] = ['a', 'b', 'c', 'd', 'e'];

/// What went wrong in [`analyse`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlowSymbolicError {
    /// An option is out of range.
    #[error("invalid option: {0}")]
    InvalidOptions(#[from] OptionFault),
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
        "the return map has fewer than five intervals: {}; the symbolic dynamics of section 6 needs all of I1..I5 (a periodic attractor visits only a few, a chaotic one may not reach all)",
        missing_summary(counts, *unlabelled, words)
    )]
    MissingIntervals {
        /// Points per interval `I1..I5`.
        counts: [usize; 5],
        /// Pairs without an interval label.
        unlabelled: usize,
        /// The most frequent contact words of the pairs (at most six) with their counts,
        /// most frequent first.
        words: Vec<(String, usize)>,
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

/// The words of [`FlowSymbolicError::MissingIntervals`]: the intervals seen and missing, the
/// unlabelled pairs and the contact words seen.
fn missing_summary(counts: &[usize; 5], unlabelled: usize, words: &[(String, usize)]) -> String {
    let labelled: usize = counts.iter().sum();
    let seen: Vec<String> = (0..5)
        .filter(|&i| counts[i] > 0)
        .map(|i| format!("I{} ({} points)", i + 1, counts[i]))
        .collect();
    let missing: Vec<String> = (0..5)
        .filter(|&i| counts[i] == 0)
        .map(|i| format!("I{}", i + 1))
        .collect();
    let words: Vec<String> = words.iter().map(|(w, c)| format!("{w} x{c}")).collect();
    format!(
        "{} of {} pairs show {} of the five ({}), never {}; {} pairs unlabelled; contact words seen: {}",
        labelled,
        labelled + unlabelled,
        seen.len(),
        if seen.is_empty() {
            "none".into()
        } else {
            seen.join(", ")
        },
        missing.join(", "),
        unlabelled,
        words.join(", ")
    )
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
        let fault = if self.min_count == 0 {
            OptionFault::MinCount
        } else if self.max_bins == 0 || self.points_per_bin == 0 {
            OptionFault::Bins
        } else if self.min_bin_points < 3 {
            OptionFault::MinBinPoints(self.min_bin_points)
        } else if !(self.cover_tolerance >= 0.0 && self.cover_tolerance < 1.0) {
            OptionFault::CoverTolerance(self.cover_tolerance)
        } else if !(self.turning_threshold.is_finite() && self.turning_threshold > 0.0) {
            OptionFault::TurningThreshold(self.turning_threshold)
        } else {
            return Ok(());
        };
        Err(fault.into())
    }
}

/// Which option of [`FlowSymbolicOptions`] is out of range, with its value.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum OptionFault {
    /// `min_count` is 0.
    #[error("min_count must be at least 1")]
    MinCount,
    /// `max_bins` or `points_per_bin` is 0.
    #[error("max_bins and points_per_bin must be at least 1")]
    Bins,
    /// `min_bin_points` is below 3.
    #[error("min_bin_points {0} must be at least 3")]
    MinBinPoints(usize),
    /// `cover_tolerance` lies outside `[0, 1)`.
    #[error("cover_tolerance {0} must lie in [0, 1)")]
    CoverTolerance(f64),
    /// `turning_threshold` is not positive (or not finite).
    #[error("turning_threshold {0} must be positive")]
    TurningThreshold(f64),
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
    /// The boundary point the model's matrix requires as the image
    /// ([`IntervalModel::boundary_cycle`]).
    pub target: usize,
    /// `b_target`.
    pub target_x: f64,
    /// Mean of the one-sided images minus `b_target`.
    pub miss: f64,
}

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
    /// The images of the six boundary points against [`IntervalModel::boundary_cycle`].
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
    /// `min_count`); serialised as its text.
    #[serde(serialize_with = "crate::error::text_or_null")]
    pub symbolic_error: Option<SymbolicError>,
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
    model: &IntervalModel,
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
    let sorted = sort_into_intervals(pairs, &labels)?;
    let pts = sorted.points;
    let partition = partition(&pts);
    let boundary_images = boundary_images(&pts, &partition, model);
    let slopes: Vec<SlopeFit> = (0..5)
        .map(|i| slopes::fit_interval(i, &pts[i], opts, model.signs[i]))
        .collect();
    let constants = slope_constants(&slopes, model);
    let products = product_checks(&constants, model);
    let expansion = orbit_expansion(pairs, &labels, &slopes);
    let transitions = transitions::transitions(pairs, &labels, &partition, opts, &model.matrix);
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
        Err(e) => (None, Some(e)),
    };
    Ok(FlowSymbolics {
        options: *opts,
        pairs: pairs.len(),
        labelled: sorted.labelled,
        unlabelled_words: sorted.unlabelled_words,
        partition,
        interval_words: sorted.interval_words,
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

/// The pairs sorted into the five intervals of the symbols 1..5, with their contact words.
struct Sorted {
    /// `(x_n, x_n+1)` of the pairs labelled `i + 1`, sorted by `x_n`.
    points: [Vec<(f64, f64)>; 5],
    /// How many pairs carry a label.
    labelled: usize,
    /// The contact words of the unlabelled pairs, with their counts.
    unlabelled_words: BTreeMap<String, usize>,
    /// The contact words of each interval, with their counts.
    interval_words: Vec<BTreeMap<String, usize>>,
}

/// Sorts the labelled pairs into their intervals.
///
/// # Errors
/// An interval never observed ([`FlowSymbolicError::MissingIntervals`], with the six most
/// frequent contact words of all pairs) or with fewer than [`MIN_INTERVAL_POINTS`] points.
fn sort_into_intervals(
    pairs: &[ReturnPair],
    labels: &[Option<u8>],
) -> Result<Sorted, FlowSymbolicError> {
    let mut points: [Vec<(f64, f64)>; 5] = Default::default();
    let mut unlabelled_words = BTreeMap::new();
    let mut interval_words = vec![BTreeMap::new(); 5];
    for (p, l) in pairs.iter().zip(labels) {
        match l {
            Some(i) => {
                points[*i as usize - 1].push((p.x_n, p.x_next));
                *interval_words[*i as usize - 1]
                    .entry(p.contacts.to_string())
                    .or_insert(0) += 1;
            }
            None => *unlabelled_words.entry(p.contacts.to_string()).or_insert(0) += 1,
        }
    }
    let counts: [usize; 5] = std::array::from_fn(|i| points[i].len());
    let labelled: usize = counts.iter().sum();
    if counts.contains(&0) {
        return Err(FlowSymbolicError::MissingIntervals {
            counts,
            unlabelled: pairs.len() - labelled,
            words: most_frequent_words(pairs, 6),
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
    for v in &mut points {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    Ok(Sorted {
        points,
        labelled,
        unlabelled_words,
        interval_words,
    })
}

/// The `most` most frequent contact words of all pairs, most frequent first (ties by word).
fn most_frequent_words(pairs: &[ReturnPair], most: usize) -> Vec<(String, usize)> {
    let mut words: Vec<(String, usize)> = pairs
        .iter()
        .fold(BTreeMap::<String, usize>::new(), |mut m, p| {
            *m.entry(p.contacts.to_string()).or_insert(0) += 1;
            m
        })
        .into_iter()
        .collect();
    words.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    words.truncate(most);
    words
}

/// The images of the six interval boundaries, from the interval on either side, against the
/// boundary the model's cycle sends them to.
fn boundary_images(
    pts: &[Vec<(f64, f64)>; 5],
    partition: &Partition,
    model: &IntervalModel,
) -> [BoundaryImage; 6] {
    std::array::from_fn(|k| {
        let left = (k >= 1).then(|| pts[k - 1][pts[k - 1].len() - 1].1);
        let right = (k <= 4).then(|| pts[k][0].1);
        let target = model.boundary_cycle[k];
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
    })
}

/// Each interval's slope constant: the least signed slope over its bins, against the model's
/// bound.
fn slope_constants(slopes: &[SlopeFit], model: &IntervalModel) -> [SlopeConstant; 5] {
    std::array::from_fn(|i| {
        let s = &slopes[i];
        let sign = f64::from(model.signs[i]);
        let (value, at) =
            s.bins
                .iter()
                .map(|b| (sign * b.slope, b.x))
                .fold(
                    (f64::INFINITY, f64::NAN),
                    |m, q| if q.0 < m.0 { q } else { m },
                );
        SlopeConstant {
            name: NAMES[i],
            interval: i as u8 + 1,
            value,
            at,
            bound: model.bounds[i],
            holds: value > model.bounds[i],
            turning_point: !s.turning_points.is_empty(),
        }
    })
}

/// The model's products of slope constants, each checked against 1.
fn product_checks(constants: &[SlopeConstant; 5], model: &IntervalModel) -> Vec<ProductCheck> {
    model
        .products
        .iter()
        .map(|(name, idx)| {
            let value: f64 = idx.iter().map(|&k| constants[k].value).product();
            ProductCheck {
                name: (*name).into(),
                value,
                holds: value > 1.0,
            }
        })
        .collect()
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

mod slopes;
#[cfg(test)]
mod tests;
mod transitions;
