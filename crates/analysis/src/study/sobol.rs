//! The Sobol low-discrepancy sequence (Sobol 1967) in base 2 with the direction numbers of
//! Joe & Kuo (2008, file `new-joe-kuo-6.21201`, dimensions 1-33), and its seeded linear matrix
//! scrambling with a digital shift (Matoušek 1998).
//!
//! ## Construction
//! Dimension `j` has a primitive polynomial of degree `s` with coefficients `a` and initial
//! odd integers `m_1 .. m_s` (`m_k < 2^k`). Its direction numbers, as 32-bit fractions, are
//! `v_k = m_k 2^(32-k)` for `k <= s` and, beyond,
//! `v_k = v_(k-s) XOR (v_(k-s) >> s) XOR sum_(l=1)^(s-1) a_l v_(k-l)` (the bits `a_l` of `a`,
//! highest first). The first dimension is the van der Corput sequence, `v_k = 2^(32-k)`.
//! Point `i` (from 0) is `x_i = XOR_k g_k v_k` over the bits `g_k` of the Gray code
//! `g = i XOR (i >> 1)`: Antonov & Saleev's order, computed by random access so that any
//! subset of the points (a shard's) is the same as in the whole sequence.
//!
//! ## Scrambling
//! Each dimension gets a random lower-triangular binary matrix `L` with unit diagonal and a
//! random digital shift `e`: `y = L x XOR e` on the digit vectors (first digit first). `L` is
//! linear over GF(2), so it is applied once to the direction numbers. The scrambled sequence
//! keeps the net property of the unscrambled one (every elementary interval of the first
//! `2^m` points holds the same number of points) and its points are uniform on `[0, 1)^d`.
//! A point is returned as the midpoint of its 32-digit cell, `(y + 1/2) 2^-32`, so it is never
//! exactly 0 or 1.

use super::StudyError;
use super::rng::Rng;

/// Joe-Kuo direction numbers for dimensions 2.. as (s, a, m_1..m_s).
const JOE_KUO: [(u32, u32, &[u32]); 32] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
    (7, 7, &[1, 1, 3, 13, 7, 35, 63]),
    (7, 8, &[1, 3, 5, 9, 1, 25, 53]),
    (7, 14, &[1, 3, 1, 13, 9, 35, 107]),
    (7, 19, &[1, 3, 1, 5, 27, 61, 31]),
    (7, 21, &[1, 1, 5, 11, 19, 41, 61]),
    (7, 28, &[1, 3, 5, 3, 3, 13, 69]),
    (7, 31, &[1, 1, 7, 13, 1, 19, 1]),
    (7, 32, &[1, 3, 7, 5, 13, 19, 59]),
    (7, 37, &[1, 1, 3, 9, 25, 29, 41]),
    (7, 41, &[1, 3, 5, 13, 23, 1, 55]),
    (7, 42, &[1, 3, 7, 3, 13, 59, 17]),
    (7, 50, &[1, 3, 1, 3, 5, 53, 69]),
];

/// The most dimensions the generator supports.
pub const MAX_DIMENSIONS: usize = JOE_KUO.len() + 1;

/// Bits per coordinate.
const BITS: usize = 32;

/// A (possibly scrambled) Sobol sequence in a fixed number of dimensions.
#[derive(Debug, Clone, PartialEq)]
pub struct Sobol {
    /// Direction numbers `v_k` per dimension (scrambled when a seed was given).
    directions: Vec<[u32; BITS]>,
    /// The digital shift per dimension (0 unscrambled).
    shifts: Vec<u32>,
}

/// The direction numbers of dimension `j` (0-based).
fn directions(j: usize) -> [u32; BITS] {
    let mut v = [0u32; BITS];
    if j == 0 {
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = 1 << (BITS - 1 - k);
        }
        return v;
    }
    let (s, a, m) = JOE_KUO[j - 1];
    let s = s as usize;
    for k in 0..s.min(BITS) {
        v[k] = m[k] << (BITS - 1 - k);
    }
    for k in s..BITS {
        let mut x = v[k - s] ^ (v[k - s] >> s);
        for l in 1..s {
            if (a >> (s - 1 - l)) & 1 == 1 {
                x ^= v[k - l];
            }
        }
        v[k] = x;
    }
    v
}

/// A random lower-triangular matrix with unit diagonal, as the images of the unit digit
/// vectors: column `c` (digit `c`, first digit = bit 31) maps to `cols[c]`.
fn random_lower_triangular(rng: &mut Rng) -> [u32; BITS] {
    let mut cols = [0u32; BITS];
    for (c, col) in cols.iter_mut().enumerate() {
        let diag = 1u32 << (BITS - 1 - c);
        // Digits below c (less significant bits) are random.
        let below = if c + 1 < BITS { diag - 1 } else { 0 };
        *col = diag | (rng.next_u64() as u32 & below);
    }
    cols
}

/// `L x` for the matrix of [`random_lower_triangular`].
fn apply(cols: &[u32; BITS], x: u32) -> u32 {
    (0..BITS)
        .filter(|&c| (x >> (BITS - 1 - c)) & 1 == 1)
        .fold(0, |y, c| y ^ cols[c])
}

impl Sobol {
    /// The unscrambled sequence in `dims` dimensions.
    ///
    /// # Errors
    /// [`StudyError::Dimensions`] for 0 or more than [`MAX_DIMENSIONS`] dimensions.
    pub fn new(dims: usize) -> Result<Self, StudyError> {
        if dims == 0 || dims > MAX_DIMENSIONS {
            return Err(StudyError::Dimensions {
                dims,
                max: MAX_DIMENSIONS,
            });
        }
        Ok(Self {
            directions: (0..dims).map(directions).collect(),
            shifts: vec![0; dims],
        })
    }

    /// The sequence scrambled by a random linear matrix and digital shift per dimension,
    /// drawn from `seed` (see the module docs).
    ///
    /// # Errors
    /// As [`Sobol::new`].
    pub fn scrambled(dims: usize, seed: u64) -> Result<Self, StudyError> {
        let mut s = Self::new(dims)?;
        for (j, (v, e)) in s.directions.iter_mut().zip(&mut s.shifts).enumerate() {
            let mut rng = Rng::stream(seed, j as u64);
            let l = random_lower_triangular(&mut rng);
            for vk in v.iter_mut() {
                *vk = apply(&l, *vk);
            }
            *e = rng.next_u64() as u32;
        }
        Ok(s)
    }

    /// The number of dimensions.
    pub fn dims(&self) -> usize {
        self.directions.len()
    }

    /// Point `index` as 32-bit digit words (the coordinate is the word times `2^-32`).
    pub fn bits(&self, index: u32) -> Vec<u32> {
        let g = index ^ (index >> 1);
        self.directions
            .iter()
            .zip(&self.shifts)
            .map(|(v, &e)| {
                (0..BITS)
                    .filter(|&k| (g >> k) & 1 == 1)
                    .fold(e, |x, k| x ^ v[k])
            })
            .collect()
    }

    /// Point `index` in `(0, 1)^d`: the midpoints of the cells of [`Sobol::bits`].
    pub fn point(&self, index: u32) -> Vec<f64> {
        self.bits(index)
            .into_iter()
            .map(|b| (f64::from(b) + 0.5) * (1.0 / 4_294_967_296.0))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unscrambled coordinates as fractions of 8.
    fn eighths(s: &Sobol, i: u32) -> Vec<u32> {
        s.bits(i).into_iter().map(|b| b >> 29).collect()
    }

    #[test]
    fn first_points_are_the_known_ones() {
        // The first 8 points of the unscrambled 3-dimensional sequence (Joe-Kuo numbers, Gray
        // code order), in eighths: 0; 1/2; (3/4, 1/4, 1/4); ... (e.g. scipy's Sobol with
        // scramble=False gives the same).
        let s = Sobol::new(3).unwrap();
        let want = [
            [0, 0, 0],
            [4, 4, 4],
            [6, 2, 2],
            [2, 6, 6],
            [3, 3, 5],
            [7, 7, 1],
            [5, 1, 7],
            [1, 5, 3],
        ];
        for (i, w) in want.iter().enumerate() {
            assert_eq!(eighths(&s, i as u32), w, "point {i}");
            // Exactly multiples of 1/8: no lower bits.
            assert!(s.bits(i as u32).iter().all(|b| b & ((1 << 29) - 1) == 0));
        }
    }

    /// The first `a` digits of `x`.
    fn top(x: u32, a: u32) -> u32 {
        if a == 0 { 0 } else { x >> (32 - a) }
    }

    /// Whether the first 2^m points of dimension pair (j, k) form a (t, m, 2)-net: every
    /// box of 2^a x 2^b cells with a + b = m - t holds 2^t points.
    fn is_net(s: &Sobol, j: usize, k: usize, m: u32, t: u32) -> bool {
        let pts: Vec<Vec<u32>> = (0..1u32 << m).map(|i| s.bits(i)).collect();
        (0..=m - t).all(|a| {
            let b = m - t - a;
            let mut count = vec![0u32; 1 << (m - t)];
            for p in &pts {
                count[((top(p[j], a) << b) | top(p[k], b)) as usize] += 1;
            }
            count.iter().all(|&c| c == 1 << t)
        })
    }

    #[test]
    fn every_dimension_is_stratified_and_the_first_two_are_a_net() {
        for seed in [None, Some(5)] {
            let s = match seed {
                None => Sobol::new(MAX_DIMENSIONS).unwrap(),
                Some(sd) => Sobol::scrambled(MAX_DIMENSIONS, sd).unwrap(),
            };
            for j in 0..MAX_DIMENSIONS {
                // One point in each of the 256 intervals [k/256, (k+1)/256).
                let mut seen = [false; 256];
                for i in 0..256 {
                    seen[(s.bits(i)[j] >> 24) as usize] = true;
                }
                assert!(seen.iter().all(|&b| b), "dimension {j}, seed {seed:?}");
            }
            assert!(is_net(&s, 0, 1, 8, 0), "seed {seed:?}");
        }
    }

    #[test]
    fn scrambling_is_seeded_and_changes_the_points() {
        let a = Sobol::scrambled(4, 1).unwrap();
        let b = Sobol::scrambled(4, 1).unwrap();
        let c = Sobol::scrambled(4, 2).unwrap();
        assert_eq!(a.point(17), b.point(17));
        assert_ne!(a.point(17), c.point(17));
        assert!(a.point(0).iter().all(|&u| u > 0.0 && u < 1.0));
        assert!(matches!(Sobol::new(0), Err(StudyError::Dimensions { .. })));
        assert!(Sobol::new(MAX_DIMENSIONS + 1).is_err());
    }
}
