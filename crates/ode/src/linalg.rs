//! Small dense linear algebra on `N x N` arrays: LU decomposition with partial pivoting
//! (`P A = L U`, Doolittle form, the multipliers of `L` stored below the diagonal of `U`) and
//! the corresponding forward and back substitution, used by the stiff methods (no external
//! crate); the matrix product, the infinity norm and the bound
//! `rho(A) <= ||A^k||^(1/k)` (Gelfand's formula: the bound tends to `rho(A)` as `k -> infinity`)
//! used to estimate stiffness.
//!
//! Each operation comes in two forms: one that works in place on caller-owned storage
//! ([`lu_in_place`], [`lu_solve`], [`mat_mul_into`], [`spectral_radius_bound_in`]), for
//! workspaces a method keeps on the heap ([`zero_matrix`]) so that a large `N` neither
//! overflows a thread's stack nor allocates in the step loop, and a by-value convenience form
//! on stack arrays ([`Lu`], [`mat_mul`], [`spectral_radius_bound`]) for small `N`. Both forms
//! perform the same floating-point operations in the same order.

/// An `N x N` matrix of zeros on the heap, built row by row (no `N x N` temporary on the
/// stack).
pub fn zero_matrix<const N: usize>() -> Box<[[f64; N]; N]> {
    let rows: Box<[[f64; N]]> = vec![[0.0; N]; N].into_boxed_slice();
    match rows.try_into() {
        Ok(m) => m,
        Err(_) => unreachable!("a vector of N rows converts to an array of N rows"),
    }
}

/// Factorises `a` in place into `P A = L U` with partial pivoting; `perm[i]` is the row of `A`
/// that became row `i`. `false` (and `a` partly overwritten) if a pivot is zero or not finite.
///
/// Right-looking elimination: at column `k` the first row with the largest `|a_ik|`, `i >= k`,
/// becomes the pivot row, and every row below it is updated by `a_ij -= l_i a_kj`,
/// `l_i = a_ik / a_kk`, `j > k`. The loops run over row slices (no index bounds checks, the
/// `j` loop vectorised); each entry receives the same operations in the same order as the
/// textbook triple loop, so the factors are the same bit for bit.
pub fn lu_in_place<const N: usize>(lu: &mut [[f64; N]; N], perm: &mut [usize; N]) -> bool {
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    for k in 0..N {
        let (p, best) = pivot_row(lu, k);
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        if p != k {
            lu.swap(p, k);
            perm.swap(p, k);
        }
        let (top, below) = lu.split_at_mut(k + 1);
        eliminate_below(&top[k], below, k);
    }
    true
}

/// The first row `p >= k` with the largest `|a_pk|`, and that magnitude.
#[inline]
fn pivot_row<const N: usize>(lu: &[[f64; N]; N], k: usize) -> (usize, f64) {
    let mut p = k;
    let mut best = lu[k][k].abs();
    for (i, row) in lu.iter().enumerate().skip(k + 1) {
        let v = row[k].abs();
        if v > best {
            best = v;
            p = i;
        }
    }
    (p, best)
}

/// One elimination step with pivot row `pivot` at column `k`: for every row of `below`,
/// `l = a_ik / a_kk` is stored at column `k` and `l` times the pivot row is subtracted from
/// the columns after `k`.
#[inline]
fn eliminate_below<const N: usize>(pivot: &[f64; N], below: &mut [[f64; N]], k: usize) {
    let piv = pivot[k];
    let tail = &pivot[k + 1..];
    for row in below {
        let l = row[k] / piv;
        row[k] = l;
        subtract_scaled(&mut row[k + 1..], l, tail);
    }
}

/// `a_j -= l u_j` for every `j`, two components at a time (packed SSE2 operations; each
/// component's arithmetic is unchanged).
#[inline]
fn subtract_scaled(a: &mut [f64], l: f64, u: &[f64]) {
    let mut pairs = a.chunks_exact_mut(2);
    let mut upairs = u.chunks_exact(2);
    for (a, u) in (&mut pairs).zip(&mut upairs) {
        a[0] -= l * u[0];
        a[1] -= l * u[1];
    }
    for (a, u) in pairs.into_remainder().iter_mut().zip(upairs.remainder()) {
        *a -= l * u;
    }
}

/// Solves `A x = b` with the factorisation of [`lu_in_place`]: forward substitution
/// `y_i = b_(perm i) - sum_(j<i) l_ij y_j`, then back substitution
/// `x_i = (y_i - sum_(j>i) u_ij x_j) / u_ii`, each sum subtracted term by term in increasing
/// `j` (over row slices: no index bounds checks).
pub fn lu_solve<const N: usize>(lu: &[[f64; N]; N], perm: &[usize; N], b: &[f64; N]) -> [f64; N] {
    let mut y = [0.0; N];
    for i in 0..N {
        let (done, _) = y.split_at(i);
        y[i] = subtract_dot(b[perm[i]], &lu[i][..i], done);
    }
    for i in (0..N).rev() {
        let (head, tail) = y.split_at(i + 1);
        y[i] = subtract_dot(head[i], &lu[i][i + 1..], tail) / lu[i][i];
    }
    y
}

/// `s - a_0 b_0 - a_1 b_1 - ...`, the terms subtracted one by one in order.
#[inline]
fn subtract_dot(s: f64, a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(s, |s, (a, b)| s - a * b)
}

/// An LU factorisation `P A = L U` of an `N x N` matrix, stored in place.
#[derive(Debug, Clone, Copy)]
pub struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    perm: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factorises `a` (see [`lu_in_place`]); `None` if a pivot is zero or not finite.
    pub fn new(a: &[[f64; N]; N]) -> Option<Self> {
        let mut lu = *a;
        let mut perm = [0usize; N];
        lu_in_place(&mut lu, &mut perm).then_some(Self { lu, perm })
    }

    /// Solves `A x = b`.
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        lu_solve(&self.lu, &self.perm, b)
    }
}

/// The product `a b`.
pub fn mat_mul<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut c = [[0.0; N]; N];
    mat_mul_into(a, b, &mut c);
    c
}

/// Writes the product `a b` into `c` (which must not be `a` or `b`).
pub fn mat_mul_into<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N], c: &mut [[f64; N]; N]) {
    mat_mul_corner(a, b, c, N);
}

/// The product of the leading `n x n` blocks of `a` and `b` into that of `c` (the rest of `c`
/// untouched), in the order of [`mat_mul_into`].
#[inline]
fn mat_mul_corner<const N: usize>(
    a: &[[f64; N]; N],
    b: &[[f64; N]; N],
    c: &mut [[f64; N]; N],
    n: usize,
) {
    for (ci, ai) in c[..n].iter_mut().zip(a) {
        ci[..n].fill(0.0);
        for k in 0..n {
            let aik = ai[k];
            for j in 0..n {
                ci[j] += aik * b[k][j];
            }
        }
    }
}

/// The infinity norm `max_i sum_j |a_ij|` (maximum absolute row sum).
pub fn norm_inf<const N: usize>(a: &[[f64; N]; N]) -> f64 {
    norm_inf_corner(a, N)
}

/// [`norm_inf`] of the leading `n x n` block.
#[inline]
fn norm_inf_corner<const N: usize>(a: &[[f64; N]; N], n: usize) -> f64 {
    a[..n]
        .iter()
        .map(|row| row[..n].iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Upper bound `||A^(2^s)||_inf^(1/2^s) >= rho(A)` on the spectral radius after `s` repeated
/// squarings; it tends to `rho(A)` as `s` grows (Gelfand's formula), the excess factor being
/// about `kappa^(1/2^s)` for a diagonalisable `A` whose eigenvector matrix has condition
/// number `kappa`. Each square is rescaled by its norm so that nothing overflows: with
/// `B_0 = A / s_0`, `B_k = B_(k-1)^2 / s_k` and `s_k = ||B_(k-1)^2||_inf` (in `(0, 1]` for
/// `k >= 1`), `||A^(2^s)||^(1/2^s) = s_0 s_1^(1/2) s_2^(1/4) ... s_s^(1/2^s)`, the roots taken
/// by repeated square roots (no logarithms), the rescalings by products with `1 / s_k`. `NaN` if
/// `a` has a non-finite entry.
pub fn spectral_radius_bound<const N: usize>(a: &[[f64; N]; N], squarings: u32) -> f64 {
    let mut b = [[0.0; N]; N];
    let mut sq = [[0.0; N]; N];
    spectral_radius_bound_in(a, squarings, &mut b, &mut sq)
}

/// [`spectral_radius_bound`] with caller-owned workspaces `b` and `sq` (overwritten), e.g.
/// heap matrices from [`zero_matrix`]: the same operations, the same result.
pub fn spectral_radius_bound_in<const N: usize>(
    a: &[[f64; N]; N],
    squarings: u32,
    b: &mut [[f64; N]; N],
    sq: &mut [[f64; N]; N],
) -> f64 {
    spectral_radius_bound_corner(a, N, squarings, (b, sq))
}

/// [`spectral_radius_bound_in`] of the leading `n x n` block of `a` (`n <= N`), working in
/// the leading blocks of the workspaces. For a block lower-triangular `a` whose diagonal
/// blocks all equal the leading one (the Jacobian of variational equations,
/// [`crate::System::block_triangular`]) the eigenvalues of `a` are those of that block, so
/// this bounds `rho(a)` at `O(n^3)` cost per squaring instead of `O(N^3)`.
pub fn spectral_radius_bound_corner<const N: usize>(
    a: &[[f64; N]; N],
    n: usize,
    squarings: u32,
    (b, sq): (&mut [[f64; N]; N], &mut [[f64; N]; N]),
) -> f64 {
    let s0 = norm_inf_corner(a, n);
    if !s0.is_finite() {
        return f64::NAN;
    }
    if s0 == 0.0 {
        return 0.0;
    }
    scale_corner(a, 1.0 / s0, b, n);
    let mut bound = s0;
    for k in 1..=squarings {
        mat_mul_corner(b, b, sq, n);
        let s = norm_inf_corner(sq, n);
        if s == 0.0 {
            return 0.0;
        }
        let mut root = s;
        for _ in 0..k {
            root = root.sqrt();
        }
        bound *= root;
        scale_corner(sq, 1.0 / s, b, n);
    }
    bound
}

/// Writes `c a` entry by entry into `out`, on the leading `n x n` blocks.
fn scale_corner<const N: usize>(a: &[[f64; N]; N], c: f64, out: &mut [[f64; N]; N], n: usize) {
    for (oi, ai) in out[..n].iter_mut().zip(a) {
        for (o, v) in oi[..n].iter_mut().zip(ai) {
            *o = v * c;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let lu = Lu::new(&a).unwrap();
        let x = lu.solve(&[3.0, 2.0, 4.0]);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| a[i][j] * x[j]).sum();
            assert!((r - [3.0, 2.0, 4.0][i]).abs() < 1e-14);
        }
    }

    #[test]
    fn spectral_radius_bound_tightens_on_a_non_normal_matrix() {
        // Eigenvalues -1 and -2 (rho = 2), a large off-diagonal coupling: ||A|| = 1001.
        let a = [[-1.0, 1000.0], [0.0, -2.0]];
        assert!((norm_inf(&a) - 1001.0).abs() < 1e-12);
        let b0 = spectral_radius_bound(&a, 0);
        let b4 = spectral_radius_bound(&a, 4);
        let b8 = spectral_radius_bound(&a, 8);
        assert!((b0 - 1001.0).abs() < 1e-9);
        assert!((2.0..3.5).contains(&b4), "{b4}");
        assert!((2.0..2.1).contains(&b8), "{b8}");
        // Complex pair +-10 i: rho = 10.
        let r = [[0.0, 10.0], [-10.0, 0.0]];
        assert!((spectral_radius_bound(&r, 4) - 10.0).abs() < 1e-9);
        assert_eq!(spectral_radius_bound(&[[0.0, 1.0], [0.0, 0.0]], 4), 0.0);
    }

    #[test]
    fn mat_mul_matches_hand_computation() {
        let c = mat_mul(&[[1.0, 2.0], [3.0, 4.0]], &[[5.0, 6.0], [7.0, 8.0]]);
        assert_eq!(c, [[19.0, 22.0], [43.0, 50.0]]);
    }

    #[test]
    fn singular_matrix_is_reported() {
        assert!(Lu::new(&[[1.0, 2.0], [2.0, 4.0]]).is_none());
    }
}
