//! The sample points of a design, by index: point `i` is a function of the spec and `i`
//! alone, so any subset of the points (a shard's) is computed exactly as in the whole design.
//!
//! - Monte Carlo: point `i` maps `d` uniforms of the generator stream `(seed, i)` through the
//!   parameters' quantile functions.
//! - Sobol: point `i` of the `d`-dimensional Sobol sequence scrambled with `seed`.
//! - Saltelli (2010): base point `j` of a `2d`-dimensional scrambled Sobol sequence gives the
//!   rows `A_j` (its first `d` coordinates) and `B_j` (its last `d`), and `AB_i,j` is `A_j`
//!   with coordinate `i` from `B_j`. The evaluations are ordered by base point:
//!   index `j (d + 2) + k` is `A_j` for `k = 0`, `B_j` for `k = 1` and `AB_(k-1),j` beyond.
//! - Grid: every combination of the grid values, the last parameter varying fastest.

use serde::{Deserialize, Serialize};

use super::StudyError;
use super::dist::Distribution;
use super::rng::Rng;
use super::sobol::Sobol;
use super::spec::{DesignKind, StudySpec};

/// Which matrix of the design a point belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Block {
    /// A point of a Monte Carlo, Sobol or grid design.
    Sample,
    /// A row of Saltelli's matrix A.
    A,
    /// A row of Saltelli's matrix B.
    B,
    /// A row of `AB_i` (0-based parameter `i`).
    AB(usize),
}

impl Block {
    /// The label in the rows: `sample`, `A`, `B`, `AB1` .. `ABd` (1-based).
    pub fn label(self) -> String {
        match self {
            Self::Sample => "sample".into(),
            Self::A => "A".into(),
            Self::B => "B".into(),
            Self::AB(i) => format!("AB{}", i + 1),
        }
    }

    /// The block of a label.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "sample" => Some(Self::Sample),
            "A" => Some(Self::A),
            "B" => Some(Self::B),
            _ => s
                .strip_prefix("AB")?
                .parse::<usize>()
                .ok()
                .filter(|&i| i >= 1)
                .map(|i| Self::AB(i - 1)),
        }
    }
}

/// One point of the design.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Its index in the design.
    pub index: usize,
    /// Its block.
    pub block: Block,
    /// The parameter values, in the order of the spec.
    pub x: Vec<f64>,
}

/// The design of a spec, ready to give points by index.
#[derive(Debug, Clone)]
pub struct Plan {
    kind: DesignKind,
    seed: u64,
    dists: Vec<Distribution>,
    sobol: Option<Sobol>,
    len: usize,
}

impl Plan {
    /// The design of `spec`.
    ///
    /// # Errors
    /// More parameters than the Sobol generator has dimensions.
    pub fn new(spec: &StudySpec) -> Result<Self, StudyError> {
        let d = spec.parameters.len();
        let seed = spec.design.seed;
        let sobol = match spec.design.kind {
            DesignKind::Sobol => Some(Sobol::scrambled(d, seed)?),
            DesignKind::Saltelli => Some(Sobol::scrambled(2 * d, seed)?),
            DesignKind::MonteCarlo | DesignKind::Grid => None,
        };
        Ok(Self {
            kind: spec.design.kind,
            seed,
            dists: spec
                .parameters
                .iter()
                .map(|p| p.distribution.clone())
                .collect(),
            sobol,
            len: spec.evaluations(),
        })
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the design has no point.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The number of parameters.
    pub fn dims(&self) -> usize {
        self.dists.len()
    }

    fn map(&self, u: &[f64]) -> Vec<f64> {
        self.dists
            .iter()
            .zip(u)
            .map(|(d, &u)| d.quantile(u))
            .collect()
    }

    /// Point `index` (`index < len()`).
    pub fn point(&self, index: usize) -> Point {
        let d = self.dims();
        let (block, x) = match (self.kind, &self.sobol) {
            (DesignKind::Saltelli, Some(s)) => {
                let (j, k) = (index / (d + 2), index % (d + 2));
                let u = s.point(j as u32);
                let (a, b) = u.split_at(d);
                match k {
                    0 => (Block::A, self.map(a)),
                    1 => (Block::B, self.map(b)),
                    _ => {
                        let mut ab = a.to_vec();
                        ab[k - 2] = b[k - 2];
                        (Block::AB(k - 2), self.map(&ab))
                    }
                }
            }
            (_, Some(s)) => (Block::Sample, self.map(&s.point(index as u32))),
            (DesignKind::Grid, None) => (Block::Sample, self.grid_point(index)),
            (_, None) => {
                let mut rng = Rng::stream(self.seed, index as u64);
                // Never exactly 0: the quantile functions take (0, 1).
                let u: Vec<f64> = (0..d)
                    .map(|_| rng.uniform().max(f64::MIN_POSITIVE))
                    .collect();
                (Block::Sample, self.map(&u))
            }
        };
        Point { index, block, x }
    }

    fn grid_point(&self, index: usize) -> Vec<f64> {
        let mut rest = index;
        let mut x = vec![0.0; self.dims()];
        for (xi, dist) in x.iter_mut().zip(&self.dists).rev() {
            if let Distribution::Grid { values } = dist {
                *xi = values[rest % values.len()];
                rest /= values.len();
            }
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(kind: &str, params: &str) -> StudySpec {
        StudySpec::from_toml(&format!(
            "quantities = [\"V_L\"]\n[design]\nkind = \"{kind}\"\nsamples = 8\nseed = 3\n{params}"
        ))
        .unwrap()
    }

    const TWO: &str = "[[parameter]]\nname = \"a\"\ndistribution = \"uniform\"\nlow = 0.0\nhigh = 2.0\n[[parameter]]\nname = \"b\"\ndistribution = \"log-uniform\"\nlow = 1.0\nhigh = 100.0\n";

    #[test]
    fn saltelli_rows_share_their_base_point() {
        let plan = Plan::new(&spec("saltelli", TWO)).unwrap();
        assert_eq!(plan.len(), 8 * 4);
        let p: Vec<Point> = (4..8).map(|i| plan.point(i)).collect();
        let blocks: Vec<Block> = p.iter().map(|p| p.block).collect();
        assert_eq!(blocks, [Block::A, Block::B, Block::AB(0), Block::AB(1)]);
        assert_eq!(p[2].x, vec![p[1].x[0], p[0].x[1]]);
        assert_eq!(p[3].x, vec![p[0].x[0], p[1].x[1]]);
        assert!(
            p.iter()
                .all(|p| (0.0..=2.0).contains(&p.x[0]) && (1.0..=100.0).contains(&p.x[1]))
        );
        for b in blocks {
            assert_eq!(Block::parse(&b.label()), Some(b));
        }
    }

    #[test]
    fn points_do_not_depend_on_what_else_is_computed() {
        for kind in ["monte-carlo", "sobol", "saltelli"] {
            let plan = Plan::new(&spec(kind, TWO)).unwrap();
            let again = Plan::new(&spec(kind, TWO)).unwrap();
            assert_eq!(plan.point(5), again.point(5), "{kind}");
            assert_ne!(plan.point(5).x, plan.point(6).x, "{kind}");
        }
    }

    #[test]
    fn the_grid_takes_every_combination() {
        let g = "[[parameter]]\nname = \"a\"\ndistribution = \"grid\"\nvalues = [1.0, 2.0]\n[[parameter]]\nname = \"b\"\ndistribution = \"grid\"\nvalues = [10.0, 20.0, 30.0]\n";
        let plan = Plan::new(&spec("grid", g)).unwrap();
        let pts: Vec<Vec<f64>> = (0..plan.len()).map(|i| plan.point(i).x).collect();
        assert_eq!(pts.len(), 6);
        assert_eq!(pts[0], [1.0, 10.0]);
        assert_eq!(pts[1], [1.0, 20.0]);
        assert_eq!(pts[5], [2.0, 30.0]);
    }
}
