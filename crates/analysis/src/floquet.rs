//! Floquet multipliers from a product of matrices, evaluated in product form.
//!
//! The monodromy matrix of a periodic orbit computed by multiple shooting is a product
//! `M = A_m ... A_2 A_1` of segment matrices (the fundamental matrices of the variational
//! equations `Phi' = J(x(t)) Phi` over each segment). Forming `M` explicitly and computing its
//! eigenvalues loses every multiplier smaller than `eps ||M||` in modulus; for the unstable
//! orbits of the chaotic range (multipliers up to 1e3-1e6) that is all the contracting ones.
//! The product eigenvalue problem is solved here in the manner of the periodic QR / periodic
//! Schur algorithm (Bojanczyk, Golub & Van Dooren, *The periodic Schur decomposition*, SPIE
//! 1770 (1992); Lust, *Improved numerical Floquet multipliers*, Int. J. Bifurc. Chaos 11 (2001)
//! 2389-2410): orthogonal `Q_1, ..., Q_m` are found such that every
//! `R_j = Q_{j+1}^T A_j Q_j` (`Q_{m+1} = Q_1`) is upper (quasi-)triangular, and each
//! multiplier is the product of the corresponding diagonal entries (or the eigenvalues of the
//! product of the corresponding 2 x 2 diagonal blocks for a complex pair), so that each one is
//! computed with a relative accuracy independent of the others' sizes.
//!
//! The orthogonal factors are found by periodic orthogonal (subspace) iteration
//! `Q_{j+1} R_j = A_j Q_j` started from the real Schur vectors of the explicit product, which
//! are already accurate for the dominant invariant subspaces; the iteration is repeated until
//! the part of `R_m` below its block diagonal is negligible (`schur_defect`, reported).
//!
//! [`deflated_multipliers`] first removes the known eigenvector of a periodic orbit, the flow
//! direction `f(x(t_j))` at the segment boundaries (`A_j f(x_j) = f(x_{j+1})`), by an
//! orthogonal change of basis whose first vector is `f(x_j) / |f(x_j)|`: the trailing
//! `(n-1) x (n-1)` blocks are the Jacobians of the maps between the local sections normal to
//! the flow, whose product is the Jacobian of the Poincare map projected on the section. Their
//! product eigenvalues are the nontrivial multipliers; the remaining eigenvalue of the full
//! product is the trivial multiplier, whose distance from 1 is an accuracy diagnostic.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// A complex multiplier `re + i im`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Multiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Multiplier {
    /// Modulus.
    pub fn abs(&self) -> f64 {
        self.re.hypot(self.im)
    }

    /// A real multiplier.
    pub fn real(re: f64) -> Self {
        Self { re, im: 0.0 }
    }

    /// Distance to the complex number `(re, im)`.
    pub fn dist(&self, re: f64, im: f64) -> f64 {
        (self.re - re).hypot(self.im - im)
    }

    /// The square `mu^2`.
    pub fn square(&self) -> Self {
        Self {
            re: self.re * self.re - self.im * self.im,
            im: 2.0 * self.re * self.im,
        }
    }
}

/// Eigenvalues of a matrix product computed in product form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProductEigen {
    /// The eigenvalues, sorted by decreasing modulus.
    pub values: Vec<Multiplier>,
    /// Largest entry below the block diagonal of the last factor, relative to its norm, after
    /// the iteration: how far the computed periodic Schur form is from exact.
    pub schur_defect: f64,
    /// Cycles of periodic orthogonal iteration used.
    pub cycles: usize,
}

/// Blocks (start, size) of a real quasi-triangular matrix: 2 where the subdiagonal entry is
/// not negligible.
fn blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        if i + 1 < n {
            let scale = t[(i, i)].abs() + t[(i + 1, i + 1)].abs() + f64::MIN_POSITIVE;
            if t[(i + 1, i)].abs() > 1e-12 * scale {
                out.push((i, 2));
                i += 2;
                continue;
            }
        }
        out.push((i, 1));
        i += 1;
    }
    out
}

fn eig2(a: f64, b: f64, c: f64, d: f64) -> [Multiplier; 2] {
    let tr = 0.5 * (a + d);
    let det = a * d - b * c;
    let disc = tr * tr - det;
    if disc >= 0.0 {
        let s = disc.sqrt();
        // Stable formula: the larger root first, the other from the determinant.
        let l1 = if tr >= 0.0 { tr + s } else { tr - s };
        let l2 = if l1 != 0.0 { det / l1 } else { tr - (l1 - tr) };
        [Multiplier::real(l1), Multiplier::real(l2)]
    } else {
        let s = (-disc).sqrt();
        [Multiplier { re: tr, im: s }, Multiplier { re: tr, im: -s }]
    }
}

/// QR of a square matrix with nalgebra's Householder QR.
fn qr(a: DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let q = a.qr();
    (q.q(), q.r())
}

/// Eigenvalues of `factors[m-1] * ... * factors[1] * factors[0]` (the first factor is applied
/// first), all square of the same size, computed in product form (see the module docs).
///
/// Returns `None` for an empty list, non-square or mismatched factors, or non-finite entries.
pub fn product_eigenvalues(factors: &[DMatrix<f64>]) -> Option<ProductEigen> {
    let m = factors.len();
    let n = factors.first()?.nrows();
    if n == 0
        || factors
            .iter()
            .any(|f| f.nrows() != n || f.ncols() != n || f.iter().any(|v| !v.is_finite()))
    {
        return None;
    }
    let mut prod = factors[0].clone();
    for f in &factors[1..] {
        prod = f * prod;
    }
    let schur = nalgebra::linalg::Schur::try_new(prod, f64::EPSILON, 10_000)?;
    let (z, t) = schur.unpack();
    let blk = blocks(&t);
    let mut q0 = z;
    let mut rs: Vec<DMatrix<f64>> = vec![DMatrix::zeros(n, n); m];
    let mut defect = f64::INFINITY;
    let mut cycles = 0;
    let max_cycles = if m == 1 { 1 } else { 40 };
    for _ in 0..max_cycles {
        cycles += 1;
        let mut q = q0.clone();
        for j in 0..m - 1 {
            let (qn, r) = qr(&factors[j] * &q);
            rs[j] = r;
            q = qn;
        }
        let last = &factors[m - 1] * &q;
        rs[m - 1] = q0.transpose() * &last;
        let norm = rs[m - 1].norm().max(f64::MIN_POSITIVE);
        let mut below = 0.0f64;
        for &(s, sz) in &blk {
            for i in s + sz..n {
                for k in s..s + sz {
                    below = below.max(rs[m - 1][(i, k)].abs());
                }
            }
        }
        defect = below / norm;
        if defect < 1e-14 {
            break;
        }
        let (qn, _) = qr(last);
        q0 = qn;
    }
    let mut values = Vec::with_capacity(n);
    for &(s, sz) in &blk {
        if sz == 1 {
            let mut v = 1.0;
            for r in &rs {
                v *= r[(s, s)];
            }
            values.push(Multiplier::real(v));
        } else {
            let mut p = DMatrix::<f64>::identity(2, 2);
            for r in &rs {
                p = r.view((s, s), (2, 2)) * p;
            }
            values.extend(eig2(p[(0, 0)], p[(0, 1)], p[(1, 0)], p[(1, 1)]));
        }
    }
    values.sort_by(|a, b| b.abs().total_cmp(&a.abs()));
    Some(ProductEigen {
        values,
        schur_defect: defect,
        cycles,
    })
}

/// An orthogonal matrix whose first column is `v / |v|` (a Householder reflector).
pub fn orthonormal_completion(v: &DVector<f64>) -> DMatrix<f64> {
    let n = v.len();
    let norm = v.norm();
    if norm == 0.0 {
        return DMatrix::identity(n, n);
    }
    let e = v / norm;
    // H = I - 2 w w^T with w = (e - s e_1)/|e - s e_1|, s = -sign(e_1): H e_1 = e up to sign.
    let s = if e[0] >= 0.0 { -1.0 } else { 1.0 };
    let mut w = e.clone();
    w[0] -= s;
    let wn = w.norm();
    let mut h = DMatrix::identity(n, n);
    if wn > 0.0 {
        let w = w / wn;
        h -= 2.0 * &w * w.transpose();
    }
    // H maps e_1 to s e; flip the first column so that it equals e.
    let mut first = h.column_mut(0);
    first *= s;
    h
}

/// The multipliers of a periodic orbit from its segment matrices in product form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Deflated {
    /// The nontrivial multipliers (eigenvalues of the projected Poincare map), by decreasing
    /// modulus.
    pub nontrivial: Vec<Multiplier>,
    /// The trivial multiplier: the eigenvalue of the full product left after matching the
    /// nontrivial ones (exactly 1 for an exact orbit and exact matrices).
    pub trivial: Multiplier,
    /// `|trivial - 1|`: the accuracy diagnostic.
    pub trivial_error: f64,
    /// The larger of the two product-form Schur defects.
    pub schur_defect: f64,
}

/// Multipliers of a periodic orbit from the segment matrices `a[j]` (mapping perturbations at
/// the start of segment `j` to its end) and the flow vectors `f[j] = f(x_j)` at the segment
/// starts (`f[m]` is not needed: the last segment ends where the first begins).
///
/// Returns `None` on mismatched sizes, zero flow vectors or non-finite data.
pub fn deflated_multipliers(a: &[DMatrix<f64>], f: &[DVector<f64>]) -> Option<Deflated> {
    let m = a.len();
    if m == 0 || f.len() != m {
        return None;
    }
    let n = a[0].nrows();
    if n < 2 || f.iter().any(|v| v.len() != n || v.norm() == 0.0) {
        return None;
    }
    let q: Vec<DMatrix<f64>> = f.iter().map(orthonormal_completion).collect();
    let mut b = Vec::with_capacity(m);
    let mut c = Vec::with_capacity(m);
    for j in 0..m {
        let qn = &q[(j + 1) % m];
        let bj = qn.transpose() * &a[j] * &q[j];
        c.push(bj.view((1, 1), (n - 1, n - 1)).into_owned());
        b.push(bj);
    }
    let full = product_eigenvalues(&b)?;
    let red = product_eigenvalues(&c)?;
    // Remove from the full set the closest match of each nontrivial multiplier.
    let mut left: Vec<Multiplier> = full.values.clone();
    for mu in &red.values {
        let scale = mu.abs().max(1.0);
        let (k, _) = left
            .iter()
            .enumerate()
            .map(|(k, l)| (k, l.dist(mu.re, mu.im) / scale))
            .min_by(|x, y| x.1.total_cmp(&y.1))?;
        left.remove(k);
    }
    let trivial = *left.first()?;
    Some(Deflated {
        nontrivial: red.values,
        trivial,
        trivial_error: trivial.dist(1.0, 0.0),
        schur_defect: full.schur_defect.max(red.schur_defect),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot(a: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[a.cos(), -a.sin(), a.sin(), a.cos()])
    }

    #[test]
    fn product_of_diagonals_keeps_tiny_multipliers() {
        // M = Q3 D3 Q2^T * Q2 D2 Q1^T * Q1 D1 Q3^T with diagonal D's: eigenvalues are the
        // products of the diagonals, spread over 1e6 .. 1e-12; the explicit product cannot
        // resolve the smallest.
        let qs = [
            nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner(),
            nalgebra::Rotation3::from_euler_angles(-1.2, 0.4, 0.2).into_inner(),
            nalgebra::Rotation3::from_euler_angles(0.9, 1.3, -0.5).into_inner(),
        ];
        let d = [[100.0, 1.0, 1e-4], [100.0, 0.5, 1e-4], [100.0, 3.0, 1e-4]];
        let q = |k: usize| DMatrix::from_fn(3, 3, |i, j| qs[k][(i, j)]);
        let f: Vec<DMatrix<f64>> = (0..3)
            .map(|j| {
                let dj = DMatrix::from_diagonal(&DVector::from_row_slice(&d[j]));
                q((j + 1) % 3) * dj * q(j).transpose()
            })
            .collect();
        let e = product_eigenvalues(&f).unwrap();
        let want = [1e6, 1.5, 1e-12];
        for (got, w) in e.values.iter().zip(want) {
            assert!(got.im == 0.0);
            assert!((got.re - w).abs() <= 1e-10 * w, "{} vs {w}", got.re);
        }
        assert!(e.schur_defect < 1e-12);
    }

    #[test]
    fn complex_pair_of_a_rotation_product() {
        let f = vec![rot(0.3) * 2.0, rot(0.5) * 0.25];
        let e = product_eigenvalues(&f).unwrap();
        assert_eq!(e.values.len(), 2);
        for v in &e.values {
            assert!((v.abs() - 0.5).abs() < 1e-14);
            assert!((v.im.abs() - 0.5 * 0.8f64.sin()).abs() < 1e-14);
        }
    }

    #[test]
    fn deflation_splits_off_the_flow_direction() {
        // A linear "orbit" model: segment maps fixing the direction f_j -> f_{j+1}.
        let f0 = DVector::from_row_slice(&[1.0, 2.0, 0.5]);
        let f1 = DVector::from_row_slice(&[-0.3, 1.0, 2.0]);
        let q0 = orthonormal_completion(&f0);
        let q1 = orthonormal_completion(&f1);
        assert!((q0.column(0) - &f0 / f0.norm()).norm() < 1e-15);
        assert!((q0.transpose() * &q0 - DMatrix::identity(3, 3)).norm() < 1e-14);
        let r0 = DMatrix::from_row_slice(
            3,
            3,
            &[
                f1.norm() / f0.norm(),
                0.3,
                -1.0,
                0.0,
                3.0,
                1.0,
                0.0,
                0.0,
                0.1,
            ],
        );
        let r1 = DMatrix::from_row_slice(
            3,
            3,
            &[
                f0.norm() / f1.norm(),
                2.0,
                0.5,
                0.0,
                0.5,
                0.0,
                0.0,
                0.7,
                -0.2,
            ],
        );
        let a0 = &q1 * r0 * q0.transpose();
        let a1 = &q0 * r1 * q1.transpose();
        let d = deflated_multipliers(&[a0, a1], &[f0, f1]).unwrap();
        assert!(d.trivial_error < 1e-13, "{d:?}");
        // Nontrivial: eig([[0.5,0],[0.7,-0.2]] * [[3,1],[0,0.1]]) = eig([[1.5,0.5],[2.1,0.68]]).
        let want = eig2(1.5, 0.5, 2.1, 0.68);
        for w in want {
            assert!(
                d.nontrivial.iter().any(|g| g.dist(w.re, w.im) < 1e-13),
                "{d:?}"
            );
        }
    }
}
