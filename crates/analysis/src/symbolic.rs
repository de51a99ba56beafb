//! # Symbolic dynamics of a subshift of finite type
//!
//! Section 6 of Knudsen, Feldberg & True (1992) conjugates the first return map of the wheelset
//! at V = 10.125 m/s (their figure 14) to the subshift of finite type `sigma_A` on the sequence
//! space `Sigma_A` of a 0/1 transition matrix `A`: `A_ij = 1` when `f(I_i)` covers `I_j`, and an
//! itinerary `s_0 s_1 s_2 ...` is allowed when `A_{s_i s_{i+1}} = 1` for every `i`
//! (Wiggins 1988, pp. 101-108). The paper's matrix is `hunting_paper::claims::transition_matrix()`.
//!
//! This module computes, for any such matrix:
//!
//! * **Periodic points.** The number of points with `sigma_A^k(s) = s` is `tr(A^k)` (a closed
//!   path of length `k` in the graph of `A` is a periodic itinerary). Traces are computed exactly:
//!   the powers `A^k` are formed in `u128` with checked arithmetic and, at the first overflow of
//!   an entry or of the trace, the computation continues in [`BigUint`]. Results are [`Exact`]
//!   integers, never wrapped.
//! * **Prime periodic orbits.** `tr(A^k) = sum_{d | k} d N(d)`, hence the paper's formula
//!   `N(k) = (tr(A^k) - sum_{i | k, i < k} i N(i)) / k` (the Moebius inversion of the above);
//!   the subtraction must stay non-negative and the division exact, and both are checked (a
//!   failure would be a bug and is reported as [`SymbolicError::Internal`]).
//! * **Characteristic polynomial** `p(x) = det(xI - A) = x^n + c_1 x^{n-1} + ... + c_n`, with
//!   integer coefficients from Newton's identities on the exact power sums `p_k = tr(A^k)`:
//!   `k c_k = -sum_{i=1}^{k} c_{k-i} p_i` (the Faddeev-LeVerrier recursion written on traces;
//!   every division is checked to be exact). Writing `p(x) = x^m q(x)` with `q(0) != 0`,
//!   `d = n - m`, Cayley-Hamilton gives the trace recursion
//!   `tr(A^k) = -c_1 tr(A^{k-1}) - ... - c_d tr(A^{k-d})`, valid for `k > d` (for `k >= 1`
//!   the zero eigenvalues contribute nothing to `tr(A^k)`, but they do to `tr(A^0) = n`). For
//!   the paper's matrix `p(x) = x^5 - 3x^4 + x^3 - 3x^2 + x` and this is the paper's recursion
//!   `tr(A^k) = 3 tr(A^{k-1}) - tr(A^{k-2}) + 3 tr(A^{k-3}) - tr(A^{k-4})`, `k > 4`.
//! * **Topological entropy** `h = log rho(A)`, the spectral radius being the Perron root
//!   (Perron-Frobenius). `rho(A)` is the largest Perron root of the irreducible diagonal blocks
//!   (strongly connected components); on each block the power iteration on the primitive matrix
//!   `I + A_C` is bracketed by the Collatz-Wielandt bounds
//!   `min_i (Bx)_i / x_i <= rho(B) <= max_i (Bx)_i / x_i` (valid for every positive `x`) and is
//!   stopped when the bracket is a few ulps wide. The paper's closed form is
//!   `h = log((3 + sqrt 13 + sqrt(6 (1 + sqrt 13))) / 4) = 1.0870701...`.
//! * **Irreducibility and period.** `A` is irreducible when its graph is strongly connected; the
//!   period is the gcd of all cycle lengths (per strongly connected component, the gcd of
//!   `dist(u) + 1 - dist(v)` over its edges `u -> v`, `dist` a BFS distance from any vertex of the
//!   component); aperiodic means period 1, primitive means irreducible and aperiodic (Lind &
//!   Marcus 1995, ch. 4).
//! * **Prime periodic itineraries.** One representative per periodic orbit of prime period `k`:
//!   the Lyndon words of length `k` (lexicographically least rotation, not a power of a shorter
//!   word) that are cyclically admissible, generated in lexicographic order by the
//!   Fredricksen-Kessler-Maiorana algorithm restricted to admissible transitions.
//!
//! Conventions: in the API, symbols are 0-based indices (`0` is the paper's `I_1`); in error
//! messages and in the printed itineraries they are 1-based as in the paper. Input validation:
//! the matrix must be non-empty, square, with entries 0 or 1, and every row must contain a 1
//! (a symbol without successor cannot occur in an infinite itinerary). A zero *column* is
//! allowed: such a symbol has no predecessor and can only be the first symbol `s_0` of an
//! itinerary; it lies on no periodic orbit and makes the matrix reducible.
//!
//! Limits: at most [`MAX_SYMBOLS`] symbols; periods up to [`TransitionMatrix::max_period`]
//! (at most [`MAX_PERIOD`], less for large dense matrices whose exact traces would cost too much
//! work or memory); at most [`MAX_ITINERARIES`] enumerated itineraries. Beyond them the
//! functions return an error that says so.

use std::fmt;
use std::str::FromStr;

use num_bigint::{BigInt, BigUint};
use thiserror::Error;

/// Largest number of symbols accepted (the graph algorithms use one `u64` bit set per row).
pub const MAX_SYMBOLS: usize = 64;

/// Largest period `k` for which traces and orbit counts are ever computed.
pub const MAX_PERIOD: usize = 10_000;

/// Largest number of prime periodic itineraries that [`TransitionMatrix::admissible_itineraries`]
/// enumerates.
pub const MAX_ITINERARIES: usize = 1 << 22;

/// Estimated 64-bit word operations allowed for an exact trace computation.
const WORK_BUDGET: f64 = 2.0e9;
/// Estimated bytes allowed for the exact traces and orbit counts up to the requested period.
const MEMORY_BUDGET: f64 = 1.28e8;
/// Iteration cap of the Collatz-Wielandt power iteration (the bracket stays valid if reached).
const MAX_POWER_ITERATIONS: usize = 200_000;

/// What went wrong in the symbolic-dynamics computations. Rows and columns are numbered from 1.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum SymbolicError {
    /// The matrix has no rows.
    #[error("the transition matrix is empty")]
    Empty,
    /// A row has a different length than the number of rows.
    #[error(
        "the transition matrix is not square: row {row} has {len} entries, expected {expected}"
    )]
    NotSquare {
        /// Row number (from 1).
        row: usize,
        /// Number of entries in that row.
        len: usize,
        /// Number of rows, the expected length.
        expected: usize,
    },
    /// An entry is neither 0 nor 1.
    #[error("transition matrix entry ({row}, {col}) is {value}, expected 0 or 1")]
    NotBinary {
        /// Row number (from 1).
        row: usize,
        /// Column number (from 1).
        col: usize,
        /// The offending value.
        value: u8,
    },
    /// A character in the textual form is not `0` or `1`.
    #[error("transition matrix row {row}, column {col}: found {found:?}, expected '0' or '1'")]
    BadCharacter {
        /// Row number (from 1).
        row: usize,
        /// Column number (from 1, counting entries, whitespace skipped).
        col: usize,
        /// The offending character.
        found: char,
    },
    /// A row has no 1: that symbol has no successor.
    #[error("row {row} of the transition matrix is zero: symbol {row} has no successor")]
    ZeroRow {
        /// Row number (from 1).
        row: usize,
    },
    /// More symbols than [`MAX_SYMBOLS`].
    #[error("the transition matrix has {n} symbols, at most {max} are supported")]
    TooManySymbols {
        /// Number of symbols given.
        n: usize,
        /// The supported maximum.
        max: usize,
    },
    /// A period of 0 was requested.
    #[error("the period k must be at least 1")]
    ZeroPeriod,
    /// The requested period exceeds what can be computed exactly within the work bounds.
    #[error(
        "period {k} exceeds the largest computable period {max} for this {n}-symbol matrix \
         (exact traces grow like k log2(rho) bits)"
    )]
    PeriodTooLarge {
        /// Requested period.
        k: usize,
        /// Largest allowed period for this matrix.
        max: usize,
        /// Number of symbols.
        n: usize,
    },
    /// Too many itineraries to enumerate.
    #[error(
        "there are {count} prime periodic itineraries of length {k}, more than the enumeration \
         limit {limit}"
    )]
    TooManyItineraries {
        /// Requested length.
        k: usize,
        /// The exact number N(k).
        count: Exact,
        /// The limit [`MAX_ITINERARIES`].
        limit: usize,
    },
    /// An arithmetic identity that must hold failed (this indicates a bug).
    #[error("internal inconsistency in the symbolic dynamics: {0}")]
    Internal(#[from] Inconsistency),
}

/// An arithmetic identity of the exact computations that failed, with the numbers
/// ([`SymbolicError::Internal`]; impossible for a genuine transition matrix).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum Inconsistency {
    /// The power `A^k` was asked for with `k = 0`.
    #[error("empty power")]
    EmptyPower,
    /// Newton's identity `k c_k = -sum c_{k-i} p_i` gave a sum not divisible by `k`.
    #[error("Newton identity: {sum} not divisible by {k}")]
    NewtonIdentity {
        /// The sum `-k c_k`.
        sum: BigInt,
        /// The index `k`.
        k: usize,
    },
    /// The enumeration of prime itineraries found another number than `N(k)`.
    #[error("enumerated {found} prime itineraries of length {k}, but N({k}) = {expected}")]
    ItineraryCount {
        /// Itineraries enumerated.
        found: usize,
        /// Their length.
        k: usize,
        /// `N(k)`.
        expected: usize,
    },
    /// A trace is smaller than the orbits of the divisor periods account for.
    #[error("tr(A^{k}) = {trace} is smaller than sum_(i|k, i<k) i N(i) = {divisors}")]
    TraceTooSmall {
        /// The period.
        k: usize,
        /// `tr(A^k)`.
        trace: BigUint,
        /// `sum_(i|k, i<k) i N(i)`.
        divisors: BigUint,
    },
    /// `tr(A^k) - sum_(i|k, i<k) i N(i)` is not divisible by `k`.
    #[error("tr(A^{k}) - sum_(i|k, i<k) i N(i) = {difference} is not divisible by {k}")]
    NotDivisible {
        /// The period.
        k: usize,
        /// The difference.
        difference: BigUint,
    },
}

// ---------------------------------------------------------------------------------------------
// The transition matrix
// ---------------------------------------------------------------------------------------------

/// A validated 0/1 transition matrix: square, at most [`MAX_SYMBOLS`] symbols, no zero row.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TransitionMatrix {
    n: usize,
    /// Row-major entries, 0 or 1.
    a: Vec<u8>,
    /// `succ[i]`: the symbols `j` with `A_ij = 1`, increasing.
    succ: Vec<Vec<u8>>,
    /// `pred[j]`: the symbols `i` with `A_ij = 1`, increasing.
    pred: Vec<Vec<u8>>,
}

impl TransitionMatrix {
    /// Validates the rows of a 0/1 matrix (see the module docs for the rules).
    pub fn new(rows: Vec<Vec<u8>>) -> Result<Self, SymbolicError> {
        let n = rows.len();
        if n == 0 {
            return Err(SymbolicError::Empty);
        }
        if n > MAX_SYMBOLS {
            return Err(SymbolicError::TooManySymbols {
                n,
                max: MAX_SYMBOLS,
            });
        }
        for (i, row) in rows.iter().enumerate() {
            if row.len() != n {
                return Err(SymbolicError::NotSquare {
                    row: i + 1,
                    len: row.len(),
                    expected: n,
                });
            }
        }
        let mut a = Vec::with_capacity(n * n);
        for (i, row) in rows.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                if v > 1 {
                    return Err(SymbolicError::NotBinary {
                        row: i + 1,
                        col: j + 1,
                        value: v,
                    });
                }
            }
            if row.iter().all(|&v| v == 0) {
                return Err(SymbolicError::ZeroRow { row: i + 1 });
            }
            a.extend_from_slice(row);
        }
        let mut succ = vec![Vec::new(); n];
        let mut pred = vec![Vec::new(); n];
        for i in 0..n {
            for j in 0..n {
                if a[i * n + j] == 1 {
                    succ[i].push(j as u8);
                    pred[j].push(i as u8);
                }
            }
        }
        Ok(Self { n, a, succ, pred })
    }

    /// Parses rows of `0`/`1` characters separated by `,`, `;` or newlines, e.g.
    /// `"00001,00011,11100,11111,00111"`. Spaces and tabs inside a row are ignored; any other
    /// character is an error, as is an empty row (a trailing separator).
    pub fn parse(text: &str) -> Result<Self, SymbolicError> {
        let text = text.trim();
        if text.is_empty() {
            return Err(SymbolicError::Empty);
        }
        let mut rows = Vec::new();
        for (i, part) in text.split([',', ';', '\n']).enumerate() {
            let mut row = Vec::new();
            for ch in part.chars() {
                match ch {
                    '0' => row.push(0),
                    '1' => row.push(1),
                    ' ' | '\t' | '\r' => {}
                    other => {
                        return Err(SymbolicError::BadCharacter {
                            row: i + 1,
                            col: row.len() + 1,
                            found: other,
                        });
                    }
                }
            }
            rows.push(row);
        }
        Self::new(rows)
    }

    /// Number of symbols `n`.
    pub fn size(&self) -> usize {
        self.n
    }

    /// Whether the transition `i -> j` is allowed (0-based symbols); `None` when out of range.
    pub fn get(&self, i: usize, j: usize) -> Option<bool> {
        (i < self.n && j < self.n).then(|| self.a[i * self.n + j] == 1)
    }

    /// The rows as 0/1 vectors.
    pub fn rows(&self) -> Vec<Vec<u8>> {
        self.a.chunks(self.n).map(<[u8]>::to_vec).collect()
    }

    /// Number of allowed transitions (ones in the matrix).
    pub fn transitions(&self) -> usize {
        self.a.iter().filter(|&&v| v == 1).count()
    }

    /// Whether the word is a closed path: every `w_i -> w_{i+1}` and `w_{k-1} -> w_0` allowed,
    /// i.e. the periodic itinerary `(w)^infinity` is in `Sigma_A`. False for an empty word or
    /// out-of-range symbols.
    pub fn admits_cycle(&self, word: &[u8]) -> bool {
        if word.is_empty() || word.iter().any(|&s| usize::from(s) >= self.n) {
            return false;
        }
        let k = word.len();
        (0..k).all(|t| self.a[usize::from(word[t]) * self.n + usize::from(word[(t + 1) % k])] == 1)
    }

    /// Largest period `k` accepted by [`traces`](Self::traces), [`trace`](Self::trace),
    /// [`prime_orbit_counts`](Self::prime_orbit_counts) and the itinerary enumeration.
    ///
    /// The entries of `A^k` are at most `r^(k-1)`, `r` the largest row sum, so they need about
    /// `k log2 r` bits; computing all traces up to `K` costs about
    /// `n nnz K^2 log2(r) / 128` word additions and storing them and the orbit counts
    /// `K^2 log2(r) / 8` bytes. `K` is the largest value within a few seconds of work and
    /// 128 MB, capped at [`MAX_PERIOD`] (10 000 for the paper's matrix).
    pub fn max_period(&self) -> usize {
        let r = self.succ.iter().map(Vec::len).max().unwrap_or(1);
        let bits = (r as f64).log2().max(1.0);
        let work = (self.n * self.transitions()) as f64;
        let k_work = (WORK_BUDGET * 128.0 / (work * bits)).sqrt();
        let k_mem = (MEMORY_BUDGET * 8.0 / bits).sqrt();
        let k = k_work.min(k_mem).floor();
        if k >= MAX_PERIOD as f64 {
            MAX_PERIOD
        } else {
            (k as usize).max(1)
        }
    }

    fn check_period(&self, k: usize) -> Result<(), SymbolicError> {
        if k == 0 {
            return Err(SymbolicError::ZeroPeriod);
        }
        let max = self.max_period();
        if k > max {
            return Err(SymbolicError::PeriodTooLarge { k, max, n: self.n });
        }
        Ok(())
    }

    /// The exact traces `tr(A^k)` for `k = 1 ..= up_to` (element `k - 1` is `tr(A^k)`).
    pub fn traces(&self, up_to: usize) -> Result<Vec<Exact>, SymbolicError> {
        self.check_period(up_to)?;
        Ok(self.traces_unchecked(up_to))
    }

    /// The traces without the period limit (used for `k <= n` by the characteristic polynomial).
    fn traces_unchecked(&self, up_to: usize) -> Vec<Exact> {
        let n = self.n;
        let mut out = Vec::with_capacity(up_to);
        if up_to == 0 {
            return out;
        }
        // u128 phase: p = A^k, q = A^{k+1} = p A, (pA)_ij = sum_{l in pred(j)} p_il.
        let mut p: Vec<u128> = self.a.iter().map(|&v| u128::from(v)).collect();
        let mut q = vec![0u128; n * n];
        out.push(Exact::from((0..n).map(|i| p[i * n + i]).sum::<u128>()));
        let mut k = 1;
        while k < up_to {
            match self.step_u128(&p, &mut q) {
                Some(tr) => {
                    std::mem::swap(&mut p, &mut q);
                    k += 1;
                    out.push(Exact::from(tr));
                }
                None => break,
            }
        }
        if k < up_to {
            // Big-integer phase, continuing from the exact p = A^k.
            let mut pb: Vec<BigUint> = p.iter().map(|&v| BigUint::from(v)).collect();
            let mut qb = vec![BigUint::ZERO; n * n];
            while k < up_to {
                for i in 0..n {
                    for j in 0..n {
                        let mut acc = BigUint::ZERO;
                        for &l in &self.pred[j] {
                            acc += &pb[i * n + usize::from(l)];
                        }
                        qb[i * n + j] = acc;
                    }
                }
                std::mem::swap(&mut pb, &mut qb);
                k += 1;
                let mut tr = BigUint::ZERO;
                for i in 0..n {
                    tr += &pb[i * n + i];
                }
                out.push(Exact::from(tr));
            }
        }
        out
    }

    /// One step `q = p A` in checked `u128`; returns `tr(q)`, or `None` on any overflow (then
    /// `q` is garbage and `p` untouched).
    fn step_u128(&self, p: &[u128], q: &mut [u128]) -> Option<u128> {
        let n = self.n;
        let mut tr: u128 = 0;
        for i in 0..n {
            for j in 0..n {
                let mut acc: u128 = 0;
                for &l in &self.pred[j] {
                    acc = acc.checked_add(p[i * n + usize::from(l)])?;
                }
                q[i * n + j] = acc;
                if i == j {
                    tr = tr.checked_add(acc)?;
                }
            }
        }
        Some(tr)
    }

    /// The exact trace `tr(A^k)` for one `k`, by repeated squaring in big integers
    /// (`O(n^3 log k)` big-integer products).
    pub fn trace(&self, k: usize) -> Result<Exact, SymbolicError> {
        self.check_period(k)?;
        let n = self.n;
        let mul = |x: &[BigUint], y: &[BigUint]| -> Vec<BigUint> {
            let mut z = vec![BigUint::ZERO; n * n];
            for i in 0..n {
                for l in 0..n {
                    let xil = &x[i * n + l];
                    if *xil == BigUint::ZERO {
                        continue;
                    }
                    for j in 0..n {
                        let ylj = &y[l * n + j];
                        if *ylj != BigUint::ZERO {
                            z[i * n + j] += xil * ylj;
                        }
                    }
                }
            }
            z
        };
        let mut base: Vec<BigUint> = self.a.iter().map(|&v| BigUint::from(v)).collect();
        let mut result: Option<Vec<BigUint>> = None;
        let mut e = k;
        loop {
            if e & 1 == 1 {
                result = Some(match result {
                    None => base.clone(),
                    Some(r) => mul(&r, &base),
                });
            }
            e >>= 1;
            if e == 0 {
                break;
            }
            base = mul(&base, &base);
        }
        let r = result.ok_or(Inconsistency::EmptyPower)?;
        let mut tr = BigUint::ZERO;
        for i in 0..n {
            tr += &r[i * n + i];
        }
        Ok(Exact::from(tr))
    }

    /// The exact numbers `N(k)` of periodic orbits of prime period `k`, `k = 1 ..= up_to`
    /// (element `k - 1` is `N(k)`).
    ///
    /// For the paper's matrix `A` these are the first numbers of table 2, from the traces
    /// `tr(A^k)` by Moebius inversion:
    ///
    /// ```
    /// use hunting_analysis::symbolic::{Exact, TransitionMatrix};
    ///
    /// // The matrix of section 6 of the paper, rows I_1 .. I_5.
    /// let a = TransitionMatrix::parse("00001,00011,11100,11111,00111").unwrap();
    /// let n: Vec<Exact> = a.prime_orbit_counts(3).unwrap();
    /// assert_eq!(n, [3u64, 2, 8].map(Exact::from));
    /// ```
    pub fn prime_orbit_counts(&self, up_to: usize) -> Result<Vec<Exact>, SymbolicError> {
        prime_orbit_counts_from_traces(&self.traces(up_to)?)
    }

    /// The characteristic polynomial `det(xI - A)` with exact integer coefficients.
    pub fn characteristic_polynomial(&self) -> Result<CharPoly, SymbolicError> {
        let n = self.n;
        let p: Vec<BigInt> = self
            .traces_unchecked(n)
            .into_iter()
            .map(|t| BigInt::from(BigUint::from(t)))
            .collect();
        // Newton's identities: k c_k = -sum_{i=1}^{k} c_{k-i} p_i, c_0 = 1.
        let mut c: Vec<BigInt> = Vec::with_capacity(n + 1);
        c.push(BigInt::from(1));
        for k in 1..=n {
            let mut s = BigInt::ZERO;
            for i in 1..=k {
                s += &c[k - i] * &p[i - 1];
            }
            let kk = BigInt::from(k);
            if &s % &kk != BigInt::ZERO {
                return Err(Inconsistency::NewtonIdentity { sum: s, k }.into());
            }
            c.push(-(s / kk));
        }
        Ok(CharPoly { coefficients: c })
    }

    /// Bit sets: `reach[i]` has bit `j` set when there is a path of length >= 1 from `i` to `j`
    /// (Warshall's transitive closure).
    fn reachability(&self) -> Vec<u64> {
        let n = self.n;
        let mut r: Vec<u64> = self
            .succ
            .iter()
            .map(|s| s.iter().fold(0u64, |m, &j| m | (1u64 << j)))
            .collect();
        for k in 0..n {
            for i in 0..n {
                if (r[i] >> k) & 1 == 1 {
                    r[i] |= r[k];
                }
            }
        }
        r
    }

    /// The strongly connected component of each symbol: component ids `0, 1, ...` in order of
    /// the first symbol of each component.
    pub fn components(&self) -> Vec<usize> {
        let n = self.n;
        let r = self.reachability();
        let mut id = vec![usize::MAX; n];
        let mut next = 0;
        for i in 0..n {
            if id[i] != usize::MAX {
                continue;
            }
            for j in i..n {
                let mutual = (r[i] >> j) & 1 == 1 && (r[j] >> i) & 1 == 1;
                if j == i || mutual {
                    id[j] = next;
                }
            }
            next += 1;
        }
        id
    }

    /// Whether the graph of `A` is strongly connected (every symbol reaches every symbol).
    pub fn is_irreducible(&self) -> bool {
        let full = if self.n == 64 {
            u64::MAX
        } else {
            (1u64 << self.n) - 1
        };
        self.reachability().iter().all(|&m| m == full)
    }

    /// Members of each component that carries a cycle (non-trivial components).
    fn cyclic_components(&self) -> Vec<Vec<usize>> {
        let r = self.reachability();
        let id = self.components();
        let count = id.iter().copied().max().map_or(0, |m| m + 1);
        let mut members = vec![Vec::new(); count];
        for (i, &c) in id.iter().enumerate() {
            members[c].push(i);
        }
        members
            .into_iter()
            .filter(|m| (r[m[0]] >> m[0]) & 1 == 1)
            .collect()
    }

    /// The period: the gcd of the lengths of all cycles of the graph (there is at least one,
    /// since no row is zero). For an irreducible matrix this is the usual period; for a
    /// reducible one it is the gcd over the components, so period 1 does not imply primitivity.
    pub fn period(&self) -> usize {
        let id = self.components();
        let mut g = 0;
        for members in self.cyclic_components() {
            let c = id[members[0]];
            let mut dist = vec![usize::MAX; self.n];
            let mut queue = std::collections::VecDeque::new();
            dist[members[0]] = 0;
            queue.push_back(members[0]);
            while let Some(u) = queue.pop_front() {
                for &v in &self.succ[u] {
                    let v = usize::from(v);
                    if id[v] == c && dist[v] == usize::MAX {
                        dist[v] = dist[u] + 1;
                        queue.push_back(v);
                    }
                }
            }
            for &u in &members {
                for &v in &self.succ[u] {
                    let v = usize::from(v);
                    if id[v] == c {
                        g = gcd(g, (dist[u] + 1).abs_diff(dist[v]));
                    }
                }
            }
        }
        g
    }

    /// Whether the period is 1.
    pub fn is_aperiodic(&self) -> bool {
        self.period() == 1
    }

    /// Whether `A` is primitive (irreducible and aperiodic: some power of `A` is positive).
    pub fn is_primitive(&self) -> bool {
        self.is_irreducible() && self.is_aperiodic()
    }

    /// Bounds `(lower, upper)` on the spectral radius `rho(A)` from the Collatz-Wielandt
    /// iteration on each irreducible block (see the module docs). They are rigorous up to
    /// floating-point rounding and normally a few ulps apart.
    pub fn spectral_radius_bounds(&self) -> (f64, f64) {
        let id = self.components();
        let mut best = (0.0f64, 0.0f64);
        for members in self.cyclic_components() {
            let c = id[members[0]];
            let m = members.len();
            let mut local = vec![usize::MAX; self.n];
            for (t, &i) in members.iter().enumerate() {
                local[i] = t;
            }
            let succ: Vec<Vec<usize>> = members
                .iter()
                .map(|&i| {
                    self.succ[i]
                        .iter()
                        .map(|&j| usize::from(j))
                        .filter(|&j| id[j] == c)
                        .map(|j| local[j])
                        .collect()
                })
                .collect();
            let mut x = vec![1.0f64; m];
            let mut y = vec![0.0f64; m];
            let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
            for _ in 0..MAX_POWER_ITERATIONS {
                let (mut l, mut h, mut ymax) = (f64::INFINITY, 0.0f64, 0.0f64);
                for t in 0..m {
                    let s = x[t] + succ[t].iter().map(|&u| x[u]).sum::<f64>();
                    y[t] = s;
                    let ratio = s / x[t];
                    l = l.min(ratio);
                    h = h.max(ratio);
                    ymax = ymax.max(s);
                }
                lo = lo.max(l);
                hi = hi.min(h);
                if hi - lo <= 4.0 * f64::EPSILON * hi {
                    break;
                }
                for t in 0..m {
                    x[t] = y[t] / ymax;
                }
            }
            // rho(A_C) = rho(I + A_C) - 1.
            best.0 = best.0.max(lo - 1.0);
            best.1 = best.1.max(hi - 1.0);
        }
        best
    }

    /// The spectral radius `rho(A)` (midpoint of [`spectral_radius_bounds`](Self::spectral_radius_bounds)).
    pub fn spectral_radius(&self) -> f64 {
        let (lo, hi) = self.spectral_radius_bounds();
        0.5 * (lo + hi)
    }

    /// The topological entropy `log rho(A)` (natural logarithm) of the subshift.
    pub fn entropy(&self) -> f64 {
        self.spectral_radius().ln()
    }

    /// The prime periodic itineraries of length `k`: one word per periodic orbit of prime
    /// period `k`, the lexicographically least rotation (a Lyndon word), cyclically admissible,
    /// in lexicographic order. Their number is `N(k)`; it is checked before enumerating (error
    /// beyond [`MAX_ITINERARIES`]) and after (an internal error if the two disagree).
    pub fn admissible_itineraries(&self, k: usize) -> Result<Vec<Itinerary>, SymbolicError> {
        let counts = self.prime_orbit_counts(k)?;
        let count = counts[k - 1].clone();
        let expected = match count.as_u128() {
            Some(c) if c <= MAX_ITINERARIES as u128 => c as usize,
            _ => {
                return Err(SymbolicError::TooManyItineraries {
                    k,
                    count,
                    limit: MAX_ITINERARIES,
                });
            }
        };
        let n = self.n;
        let id = self.components();
        let mut out = Vec::with_capacity(expected);
        // Iterative FKM: w[1..=k] the word (w[0] = 0 a sentinel), per[t] the period of the
        // prenecklace w[1..=t] (per[0] = 1), next[t] the next candidate symbol at position t.
        let mut w = vec![0u8; k + 1];
        let mut per = vec![1usize; k + 1];
        let mut next = vec![0usize; k + 2];
        let mut t = 1;
        next[1] = 0;
        while t >= 1 {
            let mut a = next[t];
            while a < n
                && t > 1
                && !(self.a[usize::from(w[t - 1]) * n + a] == 1 && id[a] == id[usize::from(w[1])])
            {
                a += 1;
            }
            if a >= n {
                t -= 1;
                continue;
            }
            next[t] = a + 1;
            let p = per[t - 1];
            w[t] = a as u8;
            per[t] = if w[t] == w[t - p] { p } else { t };
            if t == k {
                if per[k] == k && self.a[usize::from(w[k]) * n + usize::from(w[1])] == 1 {
                    out.push(Itinerary {
                        symbols: w[1..=k].to_vec(),
                    });
                }
            } else {
                t += 1;
                next[t] = usize::from(w[t - per[t - 1]]);
            }
        }
        if out.len() != expected {
            return Err(Inconsistency::ItineraryCount {
                found: out.len(),
                k,
                expected,
            }
            .into());
        }
        Ok(out)
    }

    /// Everything in one serialisable report, with the table of `tr(A^k)` and `N(k)` for
    /// `k = 1 ..= up_to` (the paper's table 2 is `up_to = 20` for its matrix).
    pub fn report(&self, up_to: usize) -> Result<SymbolicReport, SymbolicError> {
        let traces = self.traces(up_to)?;
        let counts = prime_orbit_counts_from_traces(&traces)?;
        let poly = self.characteristic_polynomial()?;
        let (lo, hi) = self.spectral_radius_bounds();
        let rho = 0.5 * (lo + hi);
        let period = self.period();
        let irreducible = self.is_irreducible();
        Ok(SymbolicReport {
            matrix: self.to_string(),
            symbols: self.n,
            irreducible,
            period,
            aperiodic: period == 1,
            primitive: irreducible && period == 1,
            characteristic_polynomial: poly.to_string(),
            characteristic_coefficients: poly.coefficients.iter().map(|c| c.to_string()).collect(),
            recursion: poly.recursion().to_string(),
            spectral_radius: rho,
            spectral_radius_bounds: [lo, hi],
            entropy: rho.ln(),
            rows: traces
                .into_iter()
                .zip(counts)
                .enumerate()
                .map(|(i, (trace, prime_orbits))| PeriodRow {
                    k: i + 1,
                    trace,
                    prime_orbits,
                })
                .collect(),
        })
    }
}

impl fmt::Display for TransitionMatrix {
    /// The rows as `0`/`1` strings joined by commas (the form [`TransitionMatrix::parse`] reads).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, row) in self.a.chunks(self.n).enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            for &v in row {
                f.write_str(if v == 1 { "1" } else { "0" })?;
            }
        }
        Ok(())
    }
}

impl FromStr for TransitionMatrix {
    type Err = SymbolicError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::parse(s)
    }
}

fn gcd(mut a: usize, mut b: usize) -> usize {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// `N(k)` for `k = 1 ..= traces.len()` from the traces (`traces[k - 1] = tr(A^k)`) by
/// `N(k) = (tr(A^k) - sum_{i | k, i < k} i N(i)) / k`; errors if a difference is negative or a
/// division is not exact (impossible for genuine traces).
pub fn prime_orbit_counts_from_traces(traces: &[Exact]) -> Result<Vec<Exact>, SymbolicError> {
    let kmax = traces.len();
    // acc[k] = sum_{i | k, i < k} i N(i), filled as the N(i) become known.
    let mut acc = vec![BigUint::ZERO; kmax + 1];
    let mut out = Vec::with_capacity(kmax);
    for k in 1..=kmax {
        let tr = traces[k - 1].to_biguint();
        if tr < acc[k] {
            return Err(Inconsistency::TraceTooSmall {
                k,
                trace: tr,
                divisors: acc[k].clone(),
            }
            .into());
        }
        let diff = tr - &acc[k];
        let kk = BigUint::from(k);
        if &diff % &kk != BigUint::ZERO {
            return Err(Inconsistency::NotDivisible {
                k,
                difference: diff,
            }
            .into());
        }
        let nk = diff / &kk;
        let weighted = &nk * &kk;
        for m in (2 * k..=kmax).step_by(k) {
            acc[m] += &weighted;
        }
        out.push(Exact::from(nk));
    }
    Ok(out)
}

mod exact;
mod poly;
mod report;

pub use exact::Exact;
pub use poly::{CharPoly, TraceRecursion};
pub use report::{Itinerary, PeriodRow, SymbolicReport};

#[cfg(test)]
mod tests;
