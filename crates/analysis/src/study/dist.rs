//! The distributions of a study's parameters, each a map from a uniform `u` in `(0, 1)` to a
//! parameter value by its quantile function (inverse transform sampling), so that Monte Carlo
//! and quasi Monte Carlo designs share one mapping:
//! - uniform on `[a, b]`: `x = a + u (b - a)`;
//! - log-uniform on `[a, b]` (`0 < a < b`): `x = a (b / a)^u`, i.e. `ln x` uniform;
//! - normal `N(mu, sigma^2)` truncated to `[lo, hi]` (by default the parameter's admissible
//!   range): `x = mu + sigma Phi^-1(Phi(alpha) + u (Phi(beta) - Phi(alpha)))` with
//!   `alpha = (lo - mu) / sigma`, `beta = (hi - mu) / sigma`;
//! - a grid of listed values: value `floor(u n)` of the `n` values (a discrete uniform; the
//!   grid design takes every combination instead).
//!
//! `Phi` is the standard normal distribution function: Marsaglia's series
//! `Phi(x) = 1/2 + phi(x) (x + x^3/3 + x^5/(3 5) + ...)` for `|x| < 6` (absolute error about
//! `1e-16`) and the continued fraction of the Mills ratio beyond; its inverse starts from
//! Acklam's rational approximation (relative error `1.2e-9`) and takes two Newton steps.

use serde::{Deserialize, Serialize};

/// A parameter's distribution (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "distribution", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform on `[low, high]`.
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Log-uniform on `[low, high]`, `0 < low < high`.
    LogUniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Normal with mean `mean` and standard deviation `sd`, truncated to `[low, high]`.
    Normal {
        /// Mean of the untruncated normal.
        mean: f64,
        /// Standard deviation of the untruncated normal.
        sd: f64,
        /// Lower truncation (default: the lower end of the admissible range).
        #[serde(default = "neg_inf")]
        low: f64,
        /// Upper truncation (default: the upper end of the admissible range).
        #[serde(default = "pos_inf")]
        high: f64,
    },
    /// The listed values.
    Grid {
        /// The values, in order.
        values: Vec<f64>,
    },
}

fn neg_inf() -> f64 {
    f64::NEG_INFINITY
}

fn pos_inf() -> f64 {
    f64::INFINITY
}

/// The standard normal density.
pub fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// The upper tail `Q(x) = 1 - Phi(x)` for `x >= 6`: the Mills ratio by its continued fraction
/// `Q(x) = phi(x) / (x + 1/(x + 2/(x + 3/(x + ...))))`, evaluated from the back.
fn upper_tail(x: f64) -> f64 {
    let mut f = x;
    for k in (1..=60).rev() {
        f = x + f64::from(k) / f;
    }
    normal_pdf(x) / f
}

/// The standard normal distribution function `Phi(x)`.
pub fn normal_cdf(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x >= 6.0 {
        return 1.0 - upper_tail(x);
    }
    if x <= -6.0 {
        return upper_tail(-x);
    }
    let (mut term, mut sum, x2) = (x, x, x * x);
    let mut k = 1.0;
    while term.abs() > 1e-18 * sum.abs().max(1e-300) {
        k += 2.0;
        term *= x2 / k;
        sum += term;
    }
    0.5 + normal_pdf(x) * sum
}

/// Acklam's rational approximation of `Phi^-1(p)`, `0 < p < 1`.
fn acklam(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let tail = |q: f64| {
        let r = (-2.0 * q.ln()).sqrt();
        (((((C[0] * r + C[1]) * r + C[2]) * r + C[3]) * r + C[4]) * r + C[5])
            / ((((D[0] * r + D[1]) * r + D[2]) * r + D[3]) * r + 1.0)
    };
    if p < 0.02425 {
        tail(p)
    } else if p > 1.0 - 0.02425 {
        -tail(1.0 - p)
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The standard normal quantile `Phi^-1(p)` for `0 < p < 1` (`-inf`, `+inf` at 0 and 1).
pub fn normal_quantile(p: f64) -> f64 {
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    let mut x = acklam(p);
    for _ in 0..2 {
        let d = normal_pdf(x);
        if d > 0.0 {
            // Newton on Phi(x) - p, in the tail on the smaller side to keep the digits.
            let err = if p < 0.5 {
                normal_cdf(x) - p
            } else {
                (1.0 - p) - (1.0 - normal_cdf(x))
            };
            x -= err / d;
        }
    }
    x
}

impl Distribution {
    /// The value at uniform `u` in `(0, 1)` (the quantile function).
    pub fn quantile(&self, u: f64) -> f64 {
        match self {
            Self::Uniform { low, high } => low + u * (high - low),
            Self::LogUniform { low, high } => low * (high / low).powf(u),
            Self::Normal {
                mean,
                sd,
                low,
                high,
            } => {
                let pa = normal_cdf((low - mean) / sd);
                let pb = normal_cdf((high - mean) / sd);
                (mean + sd * normal_quantile(pa + u * (pb - pa))).clamp(*low, *high)
            }
            Self::Grid { values } => {
                let k = ((u * values.len() as f64) as usize).min(values.len() - 1);
                values[k]
            }
        }
    }

    /// The mean of the distribution (closed forms; the truncated normal's is
    /// `mu + sigma (phi(alpha) - phi(beta)) / (Phi(beta) - Phi(alpha))`).
    pub fn mean(&self) -> f64 {
        match self {
            Self::Uniform { low, high } => 0.5 * (low + high),
            Self::LogUniform { low, high } => (high - low) / (high / low).ln(),
            Self::Normal {
                mean: mu,
                sd: sigma,
                low,
                high,
            } => {
                let (alpha, beta) = ((low - mu) / sigma, (high - mu) / sigma);
                let z = normal_cdf(beta) - normal_cdf(alpha);
                mu + sigma * (normal_pdf(alpha) - normal_pdf(beta)) / z
            }
            Self::Grid { values } => values.iter().sum::<f64>() / values.len() as f64,
        }
    }

    /// The smallest and the largest value the distribution takes.
    pub fn support(&self) -> (f64, f64) {
        match self {
            Self::Uniform { low, high }
            | Self::LogUniform { low, high }
            | Self::Normal { low, high, .. } => (*low, *high),
            Self::Grid { values } => values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                }),
        }
    }

    /// The number of grid values (`None` for a continuous distribution).
    pub fn levels(&self) -> Option<usize> {
        match self {
            Self::Grid { values } => Some(values.len()),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_cdf_and_quantile_match_known_values() {
        // Phi(1.959963984540054) = 0.975, Phi(-1) = 0.15865525393145707,
        // Phi(-8) = 6.22096057427178e-16 (tables of the normal integral).
        assert!((normal_cdf(1.959_963_984_540_054) - 0.975).abs() < 1e-15);
        assert!((normal_cdf(-1.0) - 0.158_655_253_931_457_07).abs() < 1e-15);
        assert!((normal_cdf(-8.0) / 6.220_960_574_271_78e-16 - 1.0).abs() < 1e-10);
        for p in [1e-12, 1e-3, 0.02, 0.3, 0.5, 0.7, 0.98, 0.999_999] {
            let x = normal_quantile(p);
            let back = if p < 0.5 {
                normal_cdf(x) / p
            } else {
                (1.0 - normal_cdf(x)) / (1.0 - p)
            };
            assert!((back - 1.0).abs() < 1e-9, "p = {p}: x = {x}, back {back}");
        }
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-12);
    }

    /// Mean and variance of the distribution's values at the points `(k + 1/2) / n`
    /// (the midpoint rule of `E f(X) = int_0^1 f(Q(u)) du`).
    fn moments(d: &Distribution, n: usize) -> (f64, f64) {
        let x: Vec<f64> = (0..n)
            .map(|k| d.quantile((k as f64 + 0.5) / n as f64))
            .collect();
        let m = x.iter().sum::<f64>() / n as f64;
        (m, x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n as f64)
    }

    #[test]
    fn distributions_have_their_moments() {
        let n = 200_000;
        let u = Distribution::Uniform {
            low: 2.0,
            high: 5.0,
        };
        let (m, v) = moments(&u, n);
        assert!(
            (m - 3.5).abs() < 1e-9 && (v - 9.0 / 12.0).abs() < 1e-9,
            "{m} {v}"
        );
        // ln X uniform on [ln 1, ln 100]: E X = (b - a) / ln(b / a), E X^2 = (b^2 - a^2) / (2 ln(b / a)).
        let l = Distribution::LogUniform {
            low: 1.0,
            high: 100.0,
        };
        let (m, v) = moments(&l, n);
        let ln = 100f64.ln();
        let var = (1e4 - 1.0) / (2.0 * ln) - (99.0 / ln).powi(2);
        assert!(
            (m / (99.0 / ln) - 1.0).abs() < 1e-6 && (v / var - 1.0).abs() < 1e-6,
            "{m} {v}"
        );
        assert!((l.mean() - 99.0 / ln).abs() < 1e-12);
        // N(1, 2^2) truncated to [0, inf): the closed-form mean and variance
        // sigma^2 (1 + alpha phi(alpha) / Z - (phi(alpha) / Z)^2), alpha = -1/2.
        let t = Distribution::Normal {
            mean: 1.0,
            sd: 2.0,
            low: 0.0,
            high: f64::INFINITY,
        };
        let (m, v) = moments(&t, n);
        let a = -0.5;
        let z = 1.0 - normal_cdf(a);
        let mean = 1.0 + 2.0 * normal_pdf(a) / z;
        let var = 4.0 * (1.0 + a * normal_pdf(a) / z - (normal_pdf(a) / z).powi(2));
        assert!((t.mean() - mean).abs() < 1e-14);
        assert!(
            (m - mean).abs() < 1e-4 && (v / var - 1.0).abs() < 1e-3,
            "{m} {mean} {v} {var}"
        );
        assert!(t.quantile(1e-9) >= 0.0);
        let g = Distribution::Grid {
            values: vec![1.0, 2.0, 4.0],
        };
        assert_eq!(
            [g.quantile(0.1), g.quantile(0.5), g.quantile(0.99)],
            [1.0, 2.0, 4.0]
        );
        assert_eq!(g.support(), (1.0, 4.0));
    }
}
