//! Classification of an attractor from its returns to a Poincare section.
//!
//! Input: the states at consecutive maxima `m_0, m_1, ...` (falling crossings of the section
//! `x2 = 0`, Knudsen, Feldberg & True 1992, section 4) and at the minima `n_0, n_1, ...`
//! recorded after a transient, and the model's symmetry `S` (for the wheelset `S x = -x`, which
//! maps solutions to solutions and maxima of `x1` to minima).
//!
//! Distances are scaled per component: `d(a, b) = max_i |a_i - b_i| / s_i` with `s_i` the
//! largest `|x_i|` over all recorded returns; the section component (identically zero up to
//! round-off on the section) and components with `s_i = 0` are left out.
//!
//! - **Equilibrium**: no return was recorded (the motion settled without oscillating), or
//!   every recorded value of the measured component `x1` lies below the floor (default 1e-9 m):
//!   an oscillation that has died down to the level of the integration's absolute tolerance,
//!   where the returns are rounding noise and say nothing but "at rest".
//! - **Decaying**: the amplitude `|m_n|` decreases at every return and has lost at least 5 %
//!   over the record: an oscillation dying out towards an equilibrium (below the Hopf speed
//!   10.050 m/s the trivial solution attracts, and close to it the decay is slow).
//! - **Periodic** with `p` returns per period: the smallest `p <= K/2` with
//!   `d(m_n, m_{n+p}) <= tol` for every `n` of the record (`K` maxima). The orbit is a fixed
//!   point of the `p`-th iterate of the return map; its period is `T = (t_{jp} - t_0) / j` for
//!   the largest `j`, and the number of distinct maxima counts the distinct values of the
//!   measured component (`x1`) among `m_0..m_{p-1}` (the paper's "k maxima per period"). It is
//!   **symmetric** when `S` maps the orbit onto itself, which for a periodic orbit means
//!   `x(t + T/2) = S x(t)` and hence that every `S m_i` is one of the recorded minima (within
//!   `tol`); otherwise it is one of a pair of asymmetric orbits `{x(t)}` and `{S x(t)}`.
//! - **Not periodic** (chaotic or quasi-periodic): no such `p`. Symmetry of a chaotic attractor
//!   is a statement about its invariant measure; here it is judged by the Kolmogorov-Smirnov
//!   distance `D = sup_u |F_max(u) - F_Smin(u)|` between the empirical distribution of the
//!   measured component at the maxima and that of `S` applied to the minima. `D` is reported;
//!   the attractor is called symmetric when `D` is below a threshold (default 0.15: for
//!   independent samples of 300 points the 1 % critical value is 0.13; consecutive returns of a
//!   chaotic orbit are correlated, so the threshold is a heuristic, not a test level).
//!
//! A tolerance `tol = 1e-6` suits integrations at `rtol ~ 1e-9` whose transients have died
//! out: the returns of a stable periodic orbit then repeat to about the integration accuracy.
//! Near a bifurcation, where a multiplier approaches the unit circle, the transient may not
//! have died out and a periodic orbit can be reported as not periodic (or decaying); the
//! classification says what the record shows, not what the limit is.

use hunting_models::Symmetry;
use serde::Serialize;

use crate::section::{Extremum, Return};

/// Options of [`classify`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClassifyOptions {
    /// Relative tolerance of the scaled distance for "the same state".
    pub tol: f64,
    /// Largest period tried, in returns (0: half the record).
    pub max_period: usize,
    /// The section component, left out of distances.
    pub section_index: usize,
    /// The component whose distinct values count as distinct maxima (0: `x1`).
    pub measure: usize,
    /// Threshold on the Kolmogorov-Smirnov distance below which a non-periodic attractor is
    /// called symmetric.
    pub symmetry_threshold: f64,
    /// Amplitude of the measured component below which the record counts as an equilibrium
    /// (set it well above the integrator's absolute tolerance).
    pub floor: f64,
}

impl Default for ClassifyOptions {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            max_period: 0,
            section_index: 1,
            measure: 0,
            symmetry_threshold: 0.15,
            floor: 1e-9,
        }
    }
}

impl ClassifyOptions {
    /// The defaults for the section `x[index] = 0` recording the maxima of `x[measure]` (the
    /// wheelset: `x2 = 0` and `x1`, the defaults; the bogie: `dq1 = 0` and `q1`). The section
    /// component must be left out of the distances: it is zero on the section only up to
    /// round-off, and scaled by its own largest value that round-off is of order one.
    pub fn on_section(index: usize, measure: usize) -> Self {
        Self {
            section_index: index,
            measure,
            ..Self::default()
        }
    }
}

/// What kind of attractor the record shows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "class")]
pub enum Attractor {
    /// No return to the section, or returns below the floor: at rest.
    Equilibrium,
    /// The amplitude decreases at every return.
    Decaying {
        /// Mean ratio of consecutive amplitudes `|m_{n+1}| / |m_n|`.
        ratio: f64,
    },
    /// A periodic orbit.
    Periodic {
        /// Returns (maxima) per period.
        returns_per_period: usize,
        /// Distinct values of the measured component among the maxima of one period.
        distinct_maxima: usize,
        /// Period (s).
        period: f64,
        /// Whether `S` maps the orbit onto itself.
        symmetric: bool,
        /// Largest scaled distance `d(m_n, m_{n+p})` over the record (the periodicity
        /// residual).
        residual: f64,
    },
    /// Chaotic or quasi-periodic.
    NotPeriodic {
        /// Whether the symmetry distance is below the threshold.
        symmetric: bool,
        /// Kolmogorov-Smirnov distance between the maxima and the mirrored minima.
        symmetry_distance: f64,
    },
}

impl Attractor {
    /// A short name: `equilibrium`, `decaying`, `periodic`, `not-periodic`.
    pub fn name(&self) -> &'static str {
        match self {
            Attractor::Equilibrium => "equilibrium",
            Attractor::Decaying { .. } => "decaying",
            Attractor::Periodic { .. } => "periodic",
            Attractor::NotPeriodic { .. } => "not-periodic",
        }
    }

    /// Whether the attractor is symmetric (`None` for equilibria and decaying motions, which
    /// tend to the symmetric trivial solution but say nothing more).
    pub fn symmetric(&self) -> Option<bool> {
        match self {
            Attractor::Periodic { symmetric, .. } | Attractor::NotPeriodic { symmetric, .. } => {
                Some(*symmetric)
            }
            _ => None,
        }
    }
}

/// Per-component scales over `states`, zero for the section component.
fn scales<const N: usize>(states: impl Iterator<Item = [f64; N]>, skip: usize) -> [f64; N] {
    let mut s = [0.0f64; N];
    for x in states {
        for i in 0..N {
            s[i] = s[i].max(x[i].abs());
        }
    }
    if skip < N {
        s[skip] = 0.0;
    }
    s
}

/// The scaled distance `max_i |a_i - b_i| / s_i` over components with `s_i > 0`.
fn dist<const N: usize>(a: &[f64; N], b: &[f64; N], s: &[f64; N]) -> f64 {
    let mut d = 0.0f64;
    for i in 0..N {
        if s[i] > 0.0 {
            d = d.max((a[i] - b[i]).abs() / s[i]);
        }
    }
    d
}

/// Classifies the attractor from the recorded returns (maxima and minima in any order; only
/// returns of a record without gaps should be passed).
pub fn classify<Sym: Symmetry<N>, const N: usize>(
    sym: &Sym,
    returns: &[Return<N>],
    opts: &ClassifyOptions,
) -> Attractor {
    let maxima: Vec<&Return<N>> = returns
        .iter()
        .filter(|r| r.extremum == Extremum::Maximum)
        .collect();
    let minima: Vec<&Return<N>> = returns
        .iter()
        .filter(|r| r.extremum == Extremum::Minimum)
        .collect();
    let k = maxima.len();
    if k == 0 {
        return Attractor::Equilibrium;
    }
    let m = opts.measure.min(N - 1);
    if returns.iter().all(|r| r.x[m].abs() < opts.floor) {
        return Attractor::Equilibrium;
    }
    let s = scales(returns.iter().map(|r| r.x), opts.section_index);
    let amp = |r: &Return<N>| r.x.iter().map(|v| v * v).sum::<f64>().sqrt();

    // Periodic?
    let pmax = if opts.max_period == 0 {
        k / 2
    } else {
        opts.max_period.min(k / 2)
    };
    for p in 1..=pmax {
        let mut residual = 0.0f64;
        let mut ok = true;
        for n in 0..k - p {
            let d = dist(&maxima[n].x, &maxima[n + p].x, &s);
            residual = residual.max(d);
            if d > opts.tol {
                ok = false;
                break;
            }
        }
        if !ok {
            continue;
        }
        let j = (k - 1) / p;
        let period = (maxima[j * p].t - maxima[0].t) / j as f64;
        let scale_m = s[m].max(f64::MIN_POSITIVE);
        let mut distinct: Vec<f64> = Vec::with_capacity(p);
        for r in &maxima[..p] {
            let v = r.x[m];
            if distinct.iter().all(|&u| (u - v).abs() > opts.tol * scale_m) {
                distinct.push(v);
            }
        }
        let symmetric = !minima.is_empty()
            && maxima[..p].iter().all(|r| {
                let sx = sym.symmetry(&r.x);
                minima.iter().any(|q| dist(&sx, &q.x, &s) <= opts.tol)
            });
        return Attractor::Periodic {
            returns_per_period: p,
            distinct_maxima: distinct.len(),
            period,
            symmetric,
            residual,
        };
    }

    // Decaying towards an equilibrium?
    if k >= 3 {
        let decreasing = maxima.windows(2).all(|w| amp(w[1]) < amp(w[0]));
        let (a0, a1) = (amp(maxima[0]), amp(maxima[k - 1]));
        if decreasing && a1 <= 0.95 * a0 && a0 > 0.0 {
            let ratio = (a1 / a0).powf(1.0 / (k - 1) as f64);
            return Attractor::Decaying { ratio };
        }
    }

    let mut a: Vec<f64> = maxima.iter().map(|r| r.x[m]).collect();
    let mut b: Vec<f64> = minima.iter().map(|r| sym.symmetry(&r.x)[m]).collect();
    let d = ks_distance(&mut a, &mut b);
    Attractor::NotPeriodic {
        symmetric: d < opts.symmetry_threshold,
        symmetry_distance: d,
    }
}

/// The two-sample Kolmogorov-Smirnov distance `sup |F_a - F_b|` (1 when one sample is empty);
/// sorts both slices.
pub fn ks_distance(a: &mut [f64], b: &mut [f64]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return 1.0;
    }
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j) = (0usize, 0usize);
    let mut d = 0.0f64;
    while i < a.len() && j < b.len() {
        let v = a[i].min(b[j]);
        while i < a.len() && a[i] <= v {
            i += 1;
        }
        while j < b.len() && b[j] <= v {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::section::ContactWord;

    struct Neg;
    impl Symmetry<2> for Neg {
        fn symmetry(&self, x: &[f64; 2]) -> [f64; 2] {
            [-x[0], -x[1]]
        }
    }

    fn ret(ext: Extremum, index: usize, t: f64, x1: f64) -> Return<2> {
        Return {
            index,
            extremum: ext,
            t,
            x: [x1, 0.0],
            contacts: ContactWord::empty(),
        }
    }

    /// Returns of a record: maxima `max[n % len]`, minima `min[n % len]`, one per second.
    fn record(max: &[f64], min: &[f64], k: usize) -> Vec<Return<2>> {
        let mut v = Vec::new();
        for n in 0..k {
            v.push(ret(Extremum::Maximum, n, n as f64, max[n % max.len()]));
            v.push(ret(
                Extremum::Minimum,
                n,
                n as f64 + 0.5,
                min[n % min.len()],
            ));
        }
        v
    }

    #[test]
    fn period_and_symmetry_of_synthetic_records() {
        let o = ClassifyOptions::default();
        let sym = record(&[1.0, 0.5], &[-1.0, -0.5], 40);
        match classify(&Neg, &sym, &o) {
            Attractor::Periodic {
                returns_per_period,
                distinct_maxima,
                period,
                symmetric,
                ..
            } => {
                assert_eq!((returns_per_period, distinct_maxima), (2, 2));
                assert!((period - 2.0).abs() < 1e-12);
                assert!(symmetric);
            }
            other => panic!("{other:?}"),
        }
        let asym = record(&[1.0, 0.5], &[-0.9, -0.5], 40);
        assert_eq!(classify(&Neg, &asym, &o).symmetric(), Some(false));
        // A drift of 1e-3 per return is not periodic.
        let drift: Vec<Return<2>> = (0..40)
            .map(|n| ret(Extremum::Maximum, n, n as f64, 1.0 + 1e-3 * n as f64))
            .collect();
        assert_eq!(classify(&Neg, &drift, &o).name(), "not-periodic");
        let decay: Vec<Return<2>> = (0..40)
            .map(|n| ret(Extremum::Maximum, n, n as f64, 0.9f64.powi(n as i32)))
            .collect();
        match classify(&Neg, &decay, &o) {
            Attractor::Decaying { ratio } => assert!((ratio - 0.9).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
        assert_eq!(classify(&Neg, &[], &o), Attractor::Equilibrium);
    }

    struct Neg3;
    impl Symmetry<3> for Neg3 {
        fn symmetry(&self, x: &[f64; 3]) -> [f64; 3] {
            [-x[0], -x[1], -x[2]]
        }
    }

    /// A periodic record whose section component (index 2, as the bogie's `dq1` at 7) is
    /// zero only up to round-off: periodic when that component is left out, as
    /// [`ClassifyOptions::on_section`] does, and not periodic when it is scaled by its own
    /// largest value like the others (the default section index 1 leaves out another one).
    #[test]
    fn round_off_in_the_section_component_is_left_out() {
        let returns: Vec<Return<3>> = (0..40)
            .map(|n| Return {
                index: n,
                extremum: Extremum::Maximum,
                t: n as f64,
                // Round-off that never repeats: no period fits it.
                x: [0.0097, 3.5e-4, 1e-18 * (1.7 * n as f64).sin()],
                contacts: ContactWord::empty(),
            })
            .collect();
        let on = ClassifyOptions::on_section(2, 0);
        assert_eq!(classify(&Neg3, &returns, &on).name(), "periodic");
        let off = ClassifyOptions::default();
        assert_eq!(classify(&Neg3, &returns, &off).name(), "not-periodic");
    }

    #[test]
    fn ks_distance_of_known_samples() {
        let mut a = [1.0, 2.0, 3.0, 4.0];
        let mut b = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(ks_distance(&mut a, &mut b), 0.0);
        let mut c = [5.0, 6.0];
        assert_eq!(ks_distance(&mut a, &mut c), 1.0);
        let mut d = [2.5, 3.5];
        // F_a - F_d peaks at u in [2, 2.5): 0.5 - 0.
        assert!((ks_distance(&mut a, &mut d) - 0.5).abs() < 1e-15);
    }
}
