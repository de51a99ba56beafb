//! Estimators of a study: the sample statistics of a quantity and its Sobol indices.
//!
//! ## Statistics
//! Over the `n` finite values `y_j`: the mean, the standard deviation with `n - 1`, and
//! quantiles by linear interpolation between order statistics (Hyndman & Fan's type 7:
//! `Q(p) = y_(h) + (h - floor h)(y_(h+1) - y_(h))`, `h = (n - 1) p`, 0-based); the standard
//! error of the mean is `sd / sqrt(n)`.
//!
//! ## Sobol indices
//! From Saltelli's matrices, with `f_A`, `f_B`, `f_ABi` the model at their `N` rows and the
//! variance `V` of `f_A` and `f_B` together (Saltelli et al. 2010, table 2):
//! - first order (Saltelli 2010, (b)): `S_i = (1/N) sum_j (f_B,j - f0) (f_ABi,j - f_A,j) / V`,
//!   with `f` centred on the mean `f0` of `f_A` and `f_B`: subtracting a constant leaves the
//!   estimator's expectation unchanged (`E[f_ABi - f_A] = 0`) and removes the variance that a
//!   large mean adds (a critical speed of 18 m/s varying by 5 m/s: the uncentred form's
//!   bootstrap interval for N = 64 was about 3 wide);
//! - total (Jansen 1999, (f)): `S_Ti = (1/(2N)) sum_j (f_A,j - f_ABi,j)^2 / V`.
//!
//! Confidence intervals by the bootstrap (Archer, Saltelli & Sobol 1997): the `N` base rows
//! are resampled with replacement `R` times (seeded), the indices recomputed on each
//! resample, and the interval is the percentile interval of level `c` (the `(1-c)/2` and
//! `(1+c)/2` quantiles of the `R` values).

use serde::{Deserialize, Serialize};

use super::rng::Rng;

/// Sample statistics of one quantity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The number of finite values.
    pub count: usize,
    /// Their mean.
    pub mean: f64,
    /// Their standard deviation (with `n - 1`; 0 for one value).
    pub sd: f64,
    /// The standard error of the mean, `sd / sqrt(n)`.
    pub mean_error: f64,
    /// The smallest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
    /// `(p, Q(p))` for the requested probabilities.
    pub quantiles: Vec<(f64, f64)>,
}

/// The type-7 quantile of sorted `y` at `p`.
fn quantile_sorted(y: &[f64], p: f64) -> f64 {
    let h = (y.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(y.len() - 1);
    y[lo] + (h - lo as f64) * (y[hi] - y[lo])
}

/// The statistics of the finite values of `values` (`None` when there is none).
pub fn summary(values: &[f64], probabilities: &[f64]) -> Option<Summary> {
    let mut y: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if y.is_empty() {
        return None;
    }
    y.sort_by(f64::total_cmp);
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let sd = if y.len() > 1 {
        (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    Some(Summary {
        count: y.len(),
        mean,
        sd,
        mean_error: sd / n.sqrt(),
        min: y[0],
        max: y[y.len() - 1],
        quantiles: probabilities
            .iter()
            .map(|&p| (p, quantile_sorted(&y, p)))
            .collect(),
    })
}

/// The Sobol indices of one parameter, with bootstrap intervals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SobolIndex {
    /// First-order index `S_i`.
    pub first: f64,
    /// Its confidence interval.
    pub first_ci: (f64, f64),
    /// Total index `S_Ti`.
    pub total: f64,
    /// Its confidence interval.
    pub total_ci: (f64, f64),
}

/// The model values at Saltelli's matrices: `a[j]`, `b[j]` and `ab[i][j]` for base row `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliValues {
    /// `f(A_j)`.
    pub a: Vec<f64>,
    /// `f(B_j)`.
    pub b: Vec<f64>,
    /// `f(AB_i,j)`, one vector per parameter.
    pub ab: Vec<Vec<f64>>,
}

/// Settings of the bootstrap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// The number of resamples.
    pub resamples: usize,
    /// The level of the intervals.
    pub confidence: f64,
    /// The seed of the resampling.
    pub seed: u64,
}

/// `(S_i, S_Ti)` for every parameter over the base rows `rows`.
fn indices_on(v: &SaltelliValues, rows: &[usize]) -> Vec<(f64, f64)> {
    let n = rows.len() as f64;
    let mean = rows.iter().map(|&j| v.a[j] + v.b[j]).sum::<f64>() / (2.0 * n);
    let var = rows
        .iter()
        .map(|&j| (v.a[j] - mean).powi(2) + (v.b[j] - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n);
    v.ab.iter()
        .map(|ab| {
            let (mut first, mut total) = (0.0, 0.0);
            for &j in rows {
                first += (v.b[j] - mean) * (ab[j] - v.a[j]);
                total += (v.a[j] - ab[j]).powi(2);
            }
            (first / n / var, total / (2.0 * n) / var)
        })
        .collect()
}

/// The percentile interval of level `c` of `x` (sorted in place).
fn percentile_interval(x: &mut [f64], c: f64) -> (f64, f64) {
    x.sort_by(f64::total_cmp);
    (
        quantile_sorted(x, 0.5 * (1.0 - c)),
        quantile_sorted(x, 0.5 * (1.0 + c)),
    )
}

/// First-order and total Sobol indices with bootstrap intervals (see the module docs); `None`
/// with fewer than two base rows or a zero variance.
pub fn sobol_indices(v: &SaltelliValues, boot: Bootstrap) -> Option<Vec<SobolIndex>> {
    let n = v.a.len();
    let all: Vec<usize> = (0..n).collect();
    let point = indices_on(v, &all);
    if n < 2 || point.iter().any(|(s, t)| !s.is_finite() || !t.is_finite()) {
        return None;
    }
    let mut rng = Rng::new(boot.seed);
    let mut firsts = vec![Vec::with_capacity(boot.resamples); v.ab.len()];
    let mut totals = firsts.clone();
    let mut rows = vec![0; n];
    for _ in 0..boot.resamples {
        rows.iter_mut().for_each(|r| *r = rng.below(n));
        for (i, (s, t)) in indices_on(v, &rows).into_iter().enumerate() {
            firsts[i].push(s);
            totals[i].push(t);
        }
    }
    Some(
        point
            .into_iter()
            .enumerate()
            .map(|(i, (first, total))| {
                let ci = |x: &mut Vec<f64>| {
                    x.retain(|v| v.is_finite());
                    if x.is_empty() {
                        (f64::NAN, f64::NAN)
                    } else {
                        percentile_interval(x, boot.confidence)
                    }
                };
                SobolIndex {
                    first,
                    first_ci: ci(&mut firsts[i]),
                    total,
                    total_ci: ci(&mut totals[i]),
                }
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_values() {
        let s = summary(&[3.0, 1.0, f64::NAN, 2.0, 4.0], &[0.0, 0.5, 0.25, 1.0]).unwrap();
        assert_eq!(s.count, 4);
        assert_eq!(s.mean, 2.5);
        assert!((s.sd - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(
            s.quantiles,
            vec![(0.0, 1.0), (0.5, 2.5), (0.25, 1.75), (1.0, 4.0)]
        );
        assert!(summary(&[f64::NAN], &[0.5]).is_none());
    }

    #[test]
    fn additive_model_has_indices_of_its_variance_shares() {
        // f = x1 + 2 x2 with independent uniforms: S1 = ST1 = 1/5, S2 = ST2 = 4/5. With the
        // same rows in A, B and AB this checks the formulas, not the sampling.
        let mut rng = Rng::new(11);
        let n = 16_000;
        let (a1, a2): (Vec<f64>, Vec<f64>) = (0..n).map(|_| (rng.uniform(), rng.uniform())).unzip();
        let (b1, b2): (Vec<f64>, Vec<f64>) = (0..n).map(|_| (rng.uniform(), rng.uniform())).unzip();
        let f = |x1: f64, x2: f64| x1 + 2.0 * x2;
        let v = SaltelliValues {
            a: (0..n).map(|j| f(a1[j], a2[j])).collect(),
            b: (0..n).map(|j| f(b1[j], b2[j])).collect(),
            ab: vec![
                (0..n).map(|j| f(b1[j], a2[j])).collect(),
                (0..n).map(|j| f(a1[j], b2[j])).collect(),
            ],
        };
        let boot = Bootstrap {
            resamples: 300,
            confidence: 0.99,
            seed: 1,
        };
        let s = sobol_indices(&v, boot).unwrap();
        for (si, want) in s.iter().zip([0.2, 0.8]) {
            assert!(si.first_ci.0 <= want && want <= si.first_ci.1, "{si:?}");
            assert!(si.total_ci.0 <= want && want <= si.total_ci.1, "{si:?}");
            assert!(si.first_ci.1 - si.first_ci.0 < 0.1, "{si:?}");
        }
        assert_eq!(
            sobol_indices(&v, boot),
            Some(s.clone()),
            "seeded: the same intervals again"
        );
        // Centred: a constant added to f (a large mean) changes nothing but rounding.
        let shift = |x: &[f64]| x.iter().map(|y| y + 1000.0).collect::<Vec<f64>>();
        let w = SaltelliValues {
            a: shift(&v.a),
            b: shift(&v.b),
            ab: v.ab.iter().map(|x| shift(x)).collect(),
        };
        for (p, q) in s.iter().zip(sobol_indices(&w, boot).unwrap()) {
            assert!(
                (p.first - q.first).abs() < 1e-9 && (p.first_ci.1 - q.first_ci.1).abs() < 1e-9,
                "{p:?} {q:?}"
            );
        }
    }
}
