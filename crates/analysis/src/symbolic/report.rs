//! Prime periodic itineraries of a subshift and the report of its symbolic dynamics (table 2
//! of Knudsen et al. 1992: the number of periodic orbits of each period).

use std::fmt;

use serde::{Deserialize, Serialize};

use super::Exact;

/// A prime periodic itinerary: the repeating block of a periodic orbit, as 0-based symbols
/// (`0` is the paper's `I_1`), in its lexicographically least rotation.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Itinerary {
    /// The symbols `s_0 .. s_{k-1}`, 0-based.
    pub symbols: Vec<u8>,
}

impl Itinerary {
    /// The length (prime period) `k`.
    pub fn len(&self) -> usize {
        self.symbols.len()
    }

    /// Whether the itinerary is empty (never for enumerated itineraries).
    pub fn is_empty(&self) -> bool {
        self.symbols.is_empty()
    }
}

impl fmt::Display for Itinerary {
    /// 1-based symbols as in the paper, concatenated (`"245"`) when all are single digits,
    /// otherwise separated by dots (`"3.10.12"`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let digits = self.symbols.iter().all(|&s| s < 9);
        for (i, &s) in self.symbols.iter().enumerate() {
            if i > 0 && !digits {
                f.write_str(".")?;
            }
            write!(f, "{}", u32::from(s) + 1)?;
        }
        Ok(())
    }
}

/// One row of table 2: `k`, `tr(A^k)` and `N(k)` (exact; serialised as decimal strings).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PeriodRow {
    /// The period `k`.
    pub k: usize,
    /// `tr(A^k)`, the number of points of period `k` (not necessarily prime).
    pub trace: Exact,
    /// `N(k)`, the number of periodic orbits of prime period `k`.
    pub prime_orbits: Exact,
}

/// The symbolic-dynamics summary of a transition matrix, for JSON/CSV output.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SymbolicReport {
    /// The matrix as comma-separated rows.
    pub matrix: String,
    /// Number of symbols.
    pub symbols: usize,
    /// Whether the graph is strongly connected.
    pub irreducible: bool,
    /// The gcd of the cycle lengths.
    pub period: usize,
    /// Whether the period is 1.
    pub aperiodic: bool,
    /// Irreducible and aperiodic.
    pub primitive: bool,
    /// `det(xI - A)`, printed (e.g. `x^5 - 3x^4 + x^3 - 3x^2 + x`).
    pub characteristic_polynomial: String,
    /// `c_0 .. c_n` as decimal strings.
    pub characteristic_coefficients: Vec<String>,
    /// The trace recursion, printed as in the paper.
    pub recursion: String,
    /// `rho(A)`.
    pub spectral_radius: f64,
    /// Collatz-Wielandt bounds `[lower, upper]` on `rho(A)`.
    pub spectral_radius_bounds: [f64; 2],
    /// Topological entropy `log rho(A)`.
    pub entropy: f64,
    /// `k, tr(A^k), N(k)` for `k = 1 .. up_to`.
    pub rows: Vec<PeriodRow>,
}

impl SymbolicReport {
    /// The table as CSV with the header `k,trace,prime_orbits`.
    pub fn table_csv(&self) -> String {
        let mut s = String::from("k,trace,prime_orbits\n");
        for r in &self.rows {
            s.push_str(&format!("{},{},{}\n", r.k, r.trace, r.prime_orbits));
        }
        s
    }
}

impl fmt::Display for SymbolicReport {
    /// A plain-text summary followed by the table (table 2 of the paper for its matrix).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "transition matrix   {}", self.matrix)?;
        writeln!(
            f,
            "irreducible {}, period {}, primitive {}",
            self.irreducible, self.period, self.primitive
        )?;
        writeln!(f, "det(xI - A)         {}", self.characteristic_polynomial)?;
        writeln!(f, "recursion           {}", self.recursion)?;
        writeln!(
            f,
            "spectral radius     {:.15} (bounds {:.15} .. {:.15})",
            self.spectral_radius, self.spectral_radius_bounds[0], self.spectral_radius_bounds[1]
        )?;
        writeln!(f, "entropy log(rho)    {:.15}", self.entropy)?;
        let wt = self
            .rows
            .iter()
            .map(|r| r.trace.to_string().len())
            .max()
            .unwrap_or(0)
            .max(8);
        let wn = self
            .rows
            .iter()
            .map(|r| r.prime_orbits.to_string().len())
            .max()
            .unwrap_or(0)
            .max(4);
        writeln!(f, "{:>4}  {:>wt$}  {:>wn$}", "k", "tr(A^k)", "N(k)")?;
        for r in &self.rows {
            writeln!(f, "{:>4}  {:>wt$}  {:>wn$}", r.k, r.trace, r.prime_orbits)?;
        }
        Ok(())
    }
}
