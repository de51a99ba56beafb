//! The bogie's named parameter sets L, M and S (`reference/bogie-model.md`) and the statement,
//! for every output, that the model is a reconstruction.
//!
//! Kaas-Petersen's (1986) parameter table and equations are not available; the model is
//! Cooperrider's structure with the 1992 wheelset's laws and parameter values of the same
//! lineage, and no set taken from a source reproduces the published Hopf speed of 68.66 mph.
//! Hence three sets:
//!
//! * **L** (the default): the roles of the stiffnesses and dampers as in DTU's code.
//! * **M**: L with the roles of the primary stiffnesses (`k_px <-> k_py`) and of the secondary
//!   dampers (`D_sy <-> D_sz`) swapped, as the values are usually quoted for Kaas-Petersen's
//!   table.
//! * **S**: M with `k_py = 3.646e5` N/m, a conjectured decade slip that brings the Hopf speed
//!   near 68.66 mph: a fit, not a source.
//!
//! The built-in values are [`BogieSet::params`]; the same sets are shipped as TOML files
//! (`crates/models/sets/bogie_{L,M,S}.toml`, written by [`BogieSet::to_toml`]).

use std::fmt;
use std::str::FromStr;

use crate::bogie::params::{BOGIE_PARAMETER_COUNT, BOGIE_PARAMETER_NAMES, BogieParams};

/// What every output that uses the bogie must say.
pub const RECONSTRUCTION_NOTE: &str = "the bogie is a reconstruction, not the published model: \
     Cooperrider's two-axle structure (7 degrees of freedom) with the 1992 wheelset's creep and \
     flange laws; Kaas-Petersen's (1986) parameter table and equations are not available, and no \
     parameter set from a source reproduces the published Hopf speed of 68.66 mph";

/// Default speed of the bogie: 70 mph = 31.2928 m/s, where the sources report a stable hunting
/// orbit from `y1(0) = 0.1`.
pub const BOGIE_DEFAULT_SPEED: f64 = 70.0 * MPH;

/// One mile per hour in m/s (exact).
pub const MPH: f64 = 0.44704;

/// A named, built-in parameter set of the bogie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BogieSet {
    /// The roles of the stiffnesses and dampers as in DTU's code (the default).
    L,
    /// L with the primary stiffnesses and the secondary dampers swapped (the values as usually
    /// quoted for Kaas-Petersen's table).
    M,
    /// M with `k_py = 3.646e5` N/m: a fit to the published 68.66 mph, not a source.
    S,
}

/// The error of [`BogieSet::from_str`]: a name that is not `L`, `M` or `S`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown bogie parameter set `{0}`; the sets are L, M and S")]
pub struct UnknownSet(pub String);

impl BogieSet {
    /// All sets, in the order L, M, S.
    pub const ALL: [BogieSet; 3] = [BogieSet::L, BogieSet::M, BogieSet::S];

    /// The set's name (`"L"`, `"M"`, `"S"`).
    pub fn name(self) -> &'static str {
        match self {
            BogieSet::L => "L",
            BogieSet::M => "M",
            BogieSet::S => "S",
        }
    }

    /// Where the set's values come from, in one line.
    pub fn origin(self) -> &'static str {
        match self {
            BogieSet::L => "the roles of the stiffnesses and dampers as in DTU's code",
            BogieSet::M => {
                "L with k_px <-> k_py and D_sy <-> D_sz swapped, as the values are usually quoted for Kaas-Petersen's table"
            }
            BogieSet::S => {
                "M with k_py = 3.646e5 N/m, a conjectured decade slip fitted to come near the published 68.66 mph (a fit, not a source)"
            }
        }
    }

    /// The set's values, with `V` = [`BOGIE_DEFAULT_SPEED`].
    pub fn params(self) -> BogieParams {
        let l = set_l();
        match self {
            BogieSet::L => l,
            BogieSet::M => BogieParams {
                k_px: l.k_py,
                k_py: l.k_px,
                d_sy: l.d_sz,
                d_sz: l.d_sy,
                ..l
            },
            BogieSet::S => BogieParams {
                k_py: 3.646e5,
                ..BogieSet::M.params()
            },
        }
    }

    /// The set as a complete, commented TOML file (the content of
    /// `crates/models/sets/bogie_<name>.toml`).
    pub fn to_toml(self) -> String {
        let text = format!(
            "Bogie parameter set {}: {}. Note: {}. SI units; V = 70 mph. Every key is optional: \
             a missing key keeps set L's value. G (shear modulus) is also accepted: GpiAeBe = G \
             pi a_e b_e.",
            self.name(),
            self.origin(),
            RECONSTRUCTION_NOTE
        );
        self.params().to_commented_toml(&comment_lines(&text, 96))
    }
}

/// `text` as TOML comment lines (`# ...`) of at most `width` characters where its words allow.
fn comment_lines(text: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.len() > 1 && line.len() + 1 + word.len() > width {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
    out
}

impl fmt::Display for BogieSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for BogieSet {
    type Err = UnknownSet;

    /// `L`, `M` or `S` (case-insensitive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        BogieSet::ALL
            .into_iter()
            .find(|set| set.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| UnknownSet(s.to_string()))
    }
}

/// Set L, the table's first column.
pub(crate) fn set_l() -> BogieParams {
    BogieParams {
        m_w: 1022.0,
        i_wz: 678.0,
        m_f: 2918.9,
        i_fz: 6780.0,
        i_fx: 6780.0,
        k_px: 3.646e6,
        k_py: 1.823e6,
        k_sx: 0.0,
        k_sy: 1.823e5,
        k_sz: 3.333e5,
        d_sy: 2.92e4,
        d_sz: 2.0e4,
        a: 0.716,
        b: 1.074,
        d1: 0.620,
        d2: 0.680,
        h1: 0.0762,
        h2: 0.6584,
        r0: 0.4572,
        lambda: 0.05,
        psi: 0.54219,
        phi: 0.60252,
        a_e: 6.578e-3,
        b_e: 3.934e-3,
        g_pi_ae_be: 6.563e6,
        mu_n: 1.0e4,
        delta: 9.1e-3,
        k0: 1.46e7,
        s1: 1.0,
        s2: -1.0,
        v: BOGIE_DEFAULT_SPEED,
    }
}

impl BogieParams {
    /// The built-in set closest to these values (fewest differing parameters, `V` not counted;
    /// ties to the earlier of L, M, S) and the names of the parameters that differ from it.
    pub fn closest_set(&self) -> (BogieSet, Vec<&'static str>) {
        let differing = |set: BogieSet| -> Vec<&'static str> {
            let base = set.params();
            (0..BOGIE_PARAMETER_COUNT)
                .filter(|&i| BOGIE_PARAMETER_NAMES[i] != "V")
                .filter(|&i| self.value(i).to_bits() != base.value(i).to_bits())
                .map(|i| BOGIE_PARAMETER_NAMES[i])
                .collect()
        };
        BogieSet::ALL
            .into_iter()
            .map(|set| (set, differing(set)))
            .min_by_key(|(_, d)| d.len())
            .unwrap_or((BogieSet::L, Vec::new()))
    }

    /// One line for outputs: which set these values are (or which parameters differ from the
    /// closest set), followed by [`RECONSTRUCTION_NOTE`].
    pub fn provenance(&self) -> String {
        let (set, changed) = self.closest_set();
        let which = if changed.is_empty() {
            format!("parameter set {set} ({})", set.origin())
        } else {
            format!(
                "parameter set {set} ({}) with {} changed",
                set.origin(),
                changed.join(", ")
            )
        };
        format!("{which}; {RECONSTRUCTION_NOTE}")
    }
}
