//! The paper's claims, each defined once: every printed value of Knudsen, Feldberg & True
//! (1992) that the toolkit checks (the list is /work/shared/reference/paper-claims.md, section
//! numbers are the paper's).
//!
//! * Section 5: the trivial solution loses stability at the supercritical Hopf point
//!   `V = 10.050 m/s` with period `1.64 s`; the special points of the periodic branches
//!   ([`SPECIAL_POINTS`]), printed to 3-4 digits, hence compared to `+-0.01 m/s`.
//! * Section 6: the transition matrix `A` of the five intervals `I1..I5` of the first return
//!   map (figure 14, `V = 10.125 m/s`), the slope signs and bounds `0 < a < f'(I1)`,
//!   `0 < b < -f'(I2)`, `1 < c < -f'(I3)`, `1 < d < f'(I4)`, `1 < e < -f'(I5)`, the expansion
//!   conditions `aec, aed, aee, bd, eb > 1`, table 2 (`tr(A^k)` and the prime orbit counts
//!   `N(k) = (tr(A^k) - sum_{i | k, i < k} i N(i)) / k`), the trace recursion
//!   `tr(A^k) = 3 tr(A^{k-1}) - tr(A^{k-2}) + 3 tr(A^{k-3}) - tr(A^{k-4})` and the topological
//!   entropy `h = log((3 + sqrt 13 + sqrt(6 (1 + sqrt 13))) / 4)`.

use hunting_analysis::bifurcation::Kind;
use hunting_analysis::symbolic::TransitionMatrix;
use hunting_analysis::symbolic_flow::IntervalModel;

/// Speed where the trivial solution loses stability (section 5) (m/s).
pub const HOPF_SPEED: f64 = 10.050;
/// [`HOPF_SPEED`] as printed.
pub const HOPF_SPEED_TEXT: &str = "10.050";
/// Half a unit in the last printed digit of [`HOPF_SPEED`] (m/s).
pub const HOPF_SPEED_TOLERANCE: f64 = 0.0005;
/// Period of the bifurcating periodic solution (section 5) (s).
pub const HOPF_PERIOD: f64 = 1.64;
/// [`HOPF_PERIOD`] as printed.
pub const HOPF_PERIOD_TEXT: &str = "1.64";
/// Half a unit in the last printed digit of [`HOPF_PERIOD`] (s).
pub const HOPF_PERIOD_TOLERANCE: f64 = 0.005;

/// Agreement of a special point of the periodic branches with the paper: the printed
/// precision of section 5 (3-4 significant digits) (m/s).
pub const SPECIAL_POINT_TOLERANCE: f64 = 0.01;

/// A special point of the periodic branches named in section 5.
#[derive(Debug, Clone, Copy)]
pub struct SpecialPointClaim {
    /// The paper's speed (m/s).
    pub speed: f64,
    /// The kinds of located point that match it (the paper names the multiplier and the
    /// direction, not always the kind of bifurcation).
    pub kinds: &'static [Kind],
    /// What the paper says happens there.
    pub words: &'static str,
}

/// The special points of section 5, in the order of the paper.
pub const SPECIAL_POINTS: [SpecialPointClaim; 12] = [
    claim(
        10.050,
        &[Kind::Hopf],
        "supercritical Hopf bifurcation, period 1.64 s",
    ),
    claim(10.056, &[Kind::Grazing], "the flange hits the rail"),
    claim(
        10.32,
        &[Kind::PeriodDoubling],
        "reverse period doubling of the asymmetric oscillations (-1)",
    ),
    claim(
        10.59,
        &[Kind::SymmetryBreaking],
        "reverse symmetry breaking (+1)",
    ),
    claim(
        13.81,
        &[Kind::PeriodDoubling, Kind::SymmetryBreaking, Kind::Grazing],
        "another flange contact; a multiplier tends to -1",
    ),
    claim(
        14.33,
        &[Kind::SymmetryBreaking, Kind::Fold, Kind::BranchPoint],
        "decreasing V: +1, the orbit splits into two asymmetric ones",
    ),
    claim(
        14.38,
        &[Kind::Fold, Kind::SymmetryBreaking, Kind::BranchPoint],
        "increasing V: +1, flange contact, broad-band chaos",
    ),
    claim(
        14.83,
        &[Kind::PeriodDoubling],
        "decreasing V: -1, period doubling",
    ),
    claim(
        17.23,
        &[Kind::SymmetryBreaking],
        "reverse symmetry breaking of the asymmetric pair",
    ),
    claim(
        35.20,
        &[Kind::Fold, Kind::BranchPoint],
        "+1, explosive chaos (intermittency)",
    ),
    claim(
        39.78,
        &[Kind::PeriodDoubling],
        "decreasing V: -1, period-doubling sequence",
    ),
    claim(
        40.58,
        &[Kind::Fold, Kind::BranchPoint],
        "increasing V: +1, explosive chaos",
    ),
];

const fn claim(speed: f64, kinds: &'static [Kind], words: &'static str) -> SpecialPointClaim {
    SpecialPointClaim {
        speed,
        kinds,
        words,
    }
}

/// The speed of figure 14 and of the symbolic dynamics of section 6 (m/s).
pub const SYMBOLIC_SPEED: f64 = 10.125;

/// The transition matrix `A` of section 6 (rows and columns `I1..I5`): `A_ij = 1` iff
/// `f(I_i)` covers `I_j`.
pub const TRANSITION_MATRIX: [[u8; 5]; 5] = [
    [0, 0, 0, 0, 1],
    [0, 0, 0, 1, 1],
    [1, 1, 1, 0, 0],
    [1, 1, 1, 1, 1],
    [0, 0, 1, 1, 1],
];

/// [`TRANSITION_MATRIX`] as rows of digits separated by commas (the `--matrix` syntax).
pub const TRANSITION_MATRIX_TEXT: &str = "00001,00011,11100,11111,00111";

/// [`TRANSITION_MATRIX`] as the analysis takes it.
pub fn transition_matrix() -> TransitionMatrix {
    TransitionMatrix::new(TRANSITION_MATRIX.iter().map(|r| r.to_vec()).collect())
        .unwrap_or_else(|_| unreachable!("the paper's matrix is a valid 0/1 matrix"))
}

/// The sign of `f'` the paper requires on `I1..I5`.
pub const SLOPE_SIGNS: [i8; 5] = [1, -1, -1, 1, -1];

/// The bound each of the constants `a..e` must exceed (`0 < a`, `0 < b`, `1 < c`, `1 < d`,
/// `1 < e`).
pub const SLOPE_BOUNDS: [f64; 5] = [0.0, 0.0, 1.0, 1.0, 1.0];

/// The expansion conditions of section 6 as products of the constants (0-based: `a = 0`).
pub const EXPANSION_PRODUCTS: [(&str, &[usize]); 5] = [
    ("aec", &[0, 4, 2]),
    ("aed", &[0, 4, 3]),
    ("aee", &[0, 4, 4]),
    ("bd", &[1, 3]),
    ("eb", &[4, 1]),
];

/// The images of the six boundary points `b0..b5` of the partition that make `A` exact (a
/// Markov partition), `f(b_k) = b_{BOUNDARY_CYCLE[k]}`: `f(b0) = b4`, `f(b1) = b5`,
/// `f(b2) = b3`, `f(b3) = b0`, `f(b4) = b5`, `f(b5) = b2` (the paper's five-cycle
/// `b0 b4 b5 b2 b3`, and `b1 -> b5`).
pub const BOUNDARY_CYCLE: [usize; 6] = [4, 5, 3, 0, 5, 2];

/// The section-6 structure of the return map (all of the above), as the analysis takes it.
pub const INTERVAL_MODEL: IntervalModel = IntervalModel {
    matrix: TRANSITION_MATRIX,
    signs: SLOPE_SIGNS,
    bounds: SLOPE_BOUNDS,
    products: EXPANSION_PRODUCTS,
    boundary_cycle: BOUNDARY_CYCLE,
};

/// The paper's description of each interval (text under figure 14): contact at the first
/// maximum, at the minimum, at the next maximum.
pub const INTERVAL_WORDS: [&str; 5] = [
    "no / no / yes (either below 10.107 m/s)",
    "no / yes / yes",
    "no / yes / no",
    "yes / yes / either",
    "yes / no / either",
];

/// The paper's covering relations (section 6).
pub const COVERING: [&str; 5] = ["I5", "I4 u I5", "I1 u I2 u I3", "I", "I3 u I4 u I5"];

/// Table 2: `tr(A^k)`, `k = 1..20`.
pub const TABLE2_TRACES: [u64; 20] = [
    3, 7, 27, 79, 228, 679, 2019, 5983, 17739, 52612, 156027, 462703, 1372179, 4069303, 12067812,
    35787967, 106131819, 314741623, 933389139, 2768033284,
];

/// Table 2: the prime periodic orbit counts `N(k)`, `k = 1..20`.
pub const TABLE2_PRIME_ORBITS: [u64; 20] = [
    3, 2, 8, 18, 45, 108, 288, 738, 1968, 5238, 14184, 38496, 105552, 290520, 804504, 2236374,
    6243048, 17484624, 49125744, 138399030,
];

/// The trace recursion of section 6, as the analysis prints it.
pub const TRACE_RECURSION: &str = "3 tr(A^{k-1}) - tr(A^{k-2}) + 3 tr(A^{k-3}) - tr(A^{k-4})";
/// The coefficients of [`TRACE_RECURSION`] as printed in the validation table.
pub const TRACE_RECURSION_COEFFICIENTS: &str = "3,-1,3,-1";

/// The topological entropy of section 6, to the digits the toolkit prints it.
pub const ENTROPY: f64 = 1.0870701;
/// [`ENTROPY`] as printed.
pub const ENTROPY_TEXT: &str = "1.0870701";
/// Half a unit in the last digit of [`ENTROPY`].
pub const ENTROPY_TOLERANCE: f64 = 5e-8;

/// The rows of a 0/1 matrix joined by `sep` (`"00001,00011,..."`).
pub fn matrix_text(m: &[[u8; 5]; 5], sep: &str) -> String {
    m.iter()
        .map(|r| r.iter().map(|v| v.to_string()).collect::<String>())
        .collect::<Vec<_>>()
        .join(sep)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_texts_are_the_values() {
        assert_eq!(HOPF_SPEED_TEXT.parse::<f64>(), Ok(HOPF_SPEED));
        assert_eq!(HOPF_PERIOD_TEXT.parse::<f64>(), Ok(HOPF_PERIOD));
        assert_eq!(ENTROPY_TEXT.parse::<f64>(), Ok(ENTROPY));
        assert_eq!(SPECIAL_POINTS[0].speed, HOPF_SPEED);
        assert_eq!(matrix_text(&TRANSITION_MATRIX, ","), TRANSITION_MATRIX_TEXT);
        assert_eq!(transition_matrix().to_string(), TRANSITION_MATRIX_TEXT);
    }

    #[test]
    fn table2_obeys_the_prime_orbit_formula() {
        // N(k) = (tr(A^k) - sum_{i | k, i < k} i N(i)) / k.
        for k in 1..=20usize {
            let s: u64 = (1..k)
                .filter(|i| k % i == 0)
                .map(|i| i as u64 * TABLE2_PRIME_ORBITS[i - 1])
                .sum();
            assert_eq!(
                (TABLE2_TRACES[k - 1] - s) / k as u64,
                TABLE2_PRIME_ORBITS[k - 1]
            );
        }
    }
}
