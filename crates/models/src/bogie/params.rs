//! The parameters of the Cooperrider-type bogie (`reference/bogie-model.md`, table
//! "Parameters"), in SI units, with their names, units, meanings and admissible ranges.
//!
//! [`BogieParams`] holds every entry of the table as a named field, plus the speed `V` and the
//! contact-ellipse semi-axes `a_e`, `b_e`. The creep stiffness scale `G pi a_e b_e` (the
//! product printed by Kaas-Petersen, 6.563e6 N) is the stored parameter `GpiAeBe`; the shear
//! modulus `G` is accepted as a derived name: `G = GpiAeBe / (pi a_e b_e)`, and setting `G`
//! sets `GpiAeBe = G pi a_e b_e` with the semi-axes kept, while setting `a_e` or `b_e` keeps
//! `G` (so a file giving `G`, `a_e` and `b_e` yields `G pi a_e b_e` in any order; a later
//! `GpiAeBe` or `G` replaces an earlier one, and a semi-axis given after `GpiAeBe` rescales it). The semi-axes default to the 1992 wheelset's
//! (6.578e-3 m, 3.934e-3 m), with which the default product means `G` = 8.07e10 N/m^2, the
//! shear modulus of steel: Kaas-Petersen's printed `G` = 8.08e8 N/m^2 is 100 times too small
//! for it (Hassard). The flange law reads `k0`, `delta`; the creep law `GpiAeBe`, `muN`
//! ([`BogieParams::creep_params`], [`BogieParams::flange_params`]).

use serde::{Deserialize, Serialize};

use crate::creep::CreepParams;
use crate::error::{ParamError, Rule};
use crate::flange::FlangeParams;
use crate::params::{ParamInfo, names_of};
use crate::traits::Parametric;

/// Number of stored bogie parameters (the names of [`BOGIE_PARAMETERS`]).
pub const BOGIE_PARAMETER_COUNT: usize = 31;

const fn info(
    name: &'static str,
    unit: &'static str,
    meaning: &'static str,
    rule: Rule,
    reason: &'static str,
) -> ParamInfo {
    ParamInfo {
        name,
        unit,
        meaning,
        rule,
        reason,
    }
}

const MASS: &str = "it divides the forces of its equation of motion";
const STIFFNESS: &str = "a stiffness or damping constant; 0 removes the element, a negative one is not a spring or damper";
const LENGTH: &str =
    "a length that only multiplies (its sign is the switch s1 or s2 where there is one)";

/// Every stored parameter, in the order of the reference's table, with `a_e`, `b_e` before
/// `GpiAeBe` (so that a file written in this order reads back bit for bit: see
/// [`BogieParams::set_value`]) and the speed `V` last.
pub const BOGIE_PARAMETERS: [ParamInfo; BOGIE_PARAMETER_COUNT] = [
    info("m_w", "kg", "wheelset mass", Rule::Positive, MASS),
    info(
        "I_wz",
        "kg m^2",
        "wheelset yaw inertia",
        Rule::Positive,
        MASS,
    ),
    info("m_f", "kg", "frame mass", Rule::Positive, MASS),
    info("I_fz", "kg m^2", "frame yaw inertia", Rule::Positive, MASS),
    info("I_fx", "kg m^2", "frame roll inertia", Rule::Positive, MASS),
    info(
        "k_px",
        "N/m",
        "primary longitudinal spring, per side, at +-d1",
        Rule::NonNegative,
        STIFFNESS,
    ),
    info(
        "k_py",
        "N/m",
        "primary lateral spring, per side",
        Rule::NonNegative,
        STIFFNESS,
    ),
    info(
        "k_sx",
        "N/m",
        "secondary yaw restraint of the frame, per side at +-d2 (in no source; a switch)",
        Rule::NonNegative,
        STIFFNESS,
    ),
    info(
        "k_sy",
        "N/m",
        "secondary lateral spring, per side",
        Rule::NonNegative,
        STIFFNESS,
    ),
    info(
        "k_sz",
        "N/m",
        "secondary vertical spring, per side, at +-d2",
        Rule::NonNegative,
        STIFFNESS,
    ),
    info(
        "D_sy",
        "N s/m",
        "secondary lateral damper, per side",
        Rule::NonNegative,
        STIFFNESS,
    ),
    info(
        "D_sz",
        "N s/m",
        "secondary vertical damper, per side, at +-d2",
        Rule::NonNegative,
        STIFFNESS,
    ),
    info(
        "a",
        "m",
        "half distance between the contact points",
        Rule::Positive,
        "the lever arm of the longitudinal creep forces; a wheelset has two contact points",
    ),
    info("b", "m", "half wheelbase", Rule::NonNegative, LENGTH),
    info(
        "d1",
        "m",
        "lateral semi-spacing of the primary longitudinal springs",
        Rule::NonNegative,
        LENGTH,
    ),
    info(
        "d2",
        "m",
        "lateral semi-spacing of the secondary vertical springs",
        Rule::NonNegative,
        LENGTH,
    ),
    info(
        "h1",
        "m",
        "frame centre above the primary lateral springs",
        Rule::NonNegative,
        LENGTH,
    ),
    info(
        "h2",
        "m",
        "secondary lateral springs above the frame centre",
        Rule::NonNegative,
        LENGTH,
    ),
    info(
        "r0",
        "m",
        "centred rolling radius",
        Rule::Positive,
        "a radius; it divides lambda q in the longitudinal creepage",
    ),
    info(
        "lambda",
        "1",
        "conicity",
        Rule::NonNegative,
        "0 is a cylindrical wheel; a negative slope (inverted cone) is outside the model",
    ),
    info(
        "Psi",
        "1",
        "Vermeulen-Johnson coefficient, lateral",
        Rule::Positive,
        "it divides the lateral creepage",
    ),
    info(
        "Phi",
        "1",
        "Vermeulen-Johnson coefficient, longitudinal",
        Rule::Positive,
        "it divides the longitudinal creepage",
    ),
    info(
        "a_e",
        "m",
        "major semi-axis of the contact ellipse (only defines G = GpiAeBe / (pi a_e b_e))",
        Rule::Positive,
        "a semi-axis is a positive length",
    ),
    info(
        "b_e",
        "m",
        "minor semi-axis of the contact ellipse (only defines G = GpiAeBe / (pi a_e b_e))",
        Rule::Positive,
        "a semi-axis is a positive length",
    ),
    info(
        "GpiAeBe",
        "N",
        "creep stiffness scale G pi a_e b_e (Kaas-Petersen's printed product)",
        Rule::Positive,
        "the slope of the creep law at zero creepage must be positive",
    ),
    info(
        "muN",
        "N",
        "friction coefficient times wheel load",
        Rule::Positive,
        "it divides the creepage in u and bounds the creep force",
    ),
    info(
        "delta",
        "m",
        "flange clearance",
        Rule::Positive,
        "delta = 0 would put all four switching surfaces on the trivial solution",
    ),
    info(
        "k0",
        "N/m",
        "flange (rail) lateral stiffness",
        Rule::NonNegative,
        "a stiffness; 0 removes flange contact, a negative one would push the flange over",
    ),
    info(
        "s1",
        "1",
        "roll sign switch of the primary lateral springs (+1: below the frame centre)",
        Rule::Sign,
        "a sign switch",
    ),
    info(
        "s2",
        "1",
        "roll sign switch of the secondary lateral springs (-1: above the frame centre)",
        Rule::Sign,
        "a sign switch",
    ),
    info(
        "V",
        "m/s",
        "forward speed (the control parameter)",
        Rule::Positive,
        "the speed divides the velocities in the creepages",
    ),
];

/// The derived name `G` (shear modulus, N/m^2): `G = GpiAeBe / (pi a_e b_e)`.
pub const BOGIE_DERIVED_G: ParamInfo = info(
    "G",
    "N/m^2",
    "shear modulus, derived: GpiAeBe / (pi a_e b_e)",
    Rule::Positive,
    "the creep stiffness scale G pi a_e b_e must be positive",
);

/// The stored parameter names, in the order of [`BOGIE_PARAMETERS`].
pub const BOGIE_PARAMETER_NAMES: [&str; BOGIE_PARAMETER_COUNT] = names_of(&BOGIE_PARAMETERS);

/// Indices of the stored parameters `a_e`, `b_e` and `GpiAeBe`.
const A_E_INDEX: usize = 22;
const B_E_INDEX: usize = 23;
const C_INDEX: usize = 24;

/// The bogie's physical parameters and its speed, in SI units.
///
/// `Default` is set L ([`crate::BogieSet::L`]). Construct freely, then
/// [`BogieParams::validate`] (or let [`crate::Bogie::new`] do it). Serde uses the external names
/// of [`BOGIE_PARAMETERS`]; deserialising does not validate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BogieParams {
    /// `m_w`: wheelset mass, kg.
    #[serde(rename = "m_w")]
    pub m_w: f64,
    /// `I_wz`: wheelset yaw inertia, kg m^2.
    #[serde(rename = "I_wz")]
    pub i_wz: f64,
    /// `m_f`: frame mass, kg.
    pub m_f: f64,
    /// `I_fz`: frame yaw inertia, kg m^2.
    #[serde(rename = "I_fz")]
    pub i_fz: f64,
    /// `I_fx`: frame roll inertia, kg m^2.
    #[serde(rename = "I_fx")]
    pub i_fx: f64,
    /// `k_px`: primary longitudinal spring, per side, at `+-d1`, N/m.
    pub k_px: f64,
    /// `k_py`: primary lateral spring, per side, N/m.
    pub k_py: f64,
    /// `k_sx`: secondary yaw restraint of the frame, per side at `+-d2`, N/m (0: in no source).
    pub k_sx: f64,
    /// `k_sy`: secondary lateral spring, per side, N/m.
    pub k_sy: f64,
    /// `k_sz`: secondary vertical spring, per side, at `+-d2`, N/m.
    pub k_sz: f64,
    /// `D_sy`: secondary lateral damper, per side, N s/m.
    #[serde(rename = "D_sy")]
    pub d_sy: f64,
    /// `D_sz`: secondary vertical damper, per side, at `+-d2`, N s/m.
    #[serde(rename = "D_sz")]
    pub d_sz: f64,
    /// `a`: half distance between the contact points, m.
    pub a: f64,
    /// `b`: half wheelbase, m.
    pub b: f64,
    /// `d1`: lateral semi-spacing of the primary longitudinal springs, m.
    pub d1: f64,
    /// `d2`: lateral semi-spacing of the secondary vertical springs, m.
    pub d2: f64,
    /// `h1`: frame centre above the primary lateral springs, m.
    pub h1: f64,
    /// `h2`: secondary lateral springs above the frame centre, m.
    pub h2: f64,
    /// `r0`: centred rolling radius, m.
    pub r0: f64,
    /// `lambda`: conicity, 1.
    pub lambda: f64,
    /// `Psi`: Vermeulen-Johnson coefficient of the lateral creepage, 1.
    #[serde(rename = "Psi")]
    pub psi: f64,
    /// `Phi`: Vermeulen-Johnson coefficient of the longitudinal creepage, 1.
    #[serde(rename = "Phi")]
    pub phi: f64,
    /// `a_e`: major semi-axis of the contact ellipse, m (defines `G` only).
    pub a_e: f64,
    /// `b_e`: minor semi-axis of the contact ellipse, m (defines `G` only).
    pub b_e: f64,
    /// `GpiAeBe`: creep stiffness scale `G pi a_e b_e`, N.
    #[serde(rename = "GpiAeBe")]
    pub g_pi_ae_be: f64,
    /// `muN`: friction coefficient times wheel load, N.
    #[serde(rename = "muN")]
    pub mu_n: f64,
    /// `delta`: flange clearance, m.
    pub delta: f64,
    /// `k0`: flange (rail) lateral stiffness, N/m.
    pub k0: f64,
    /// `s1`: roll sign switch of the primary lateral springs (+1: below the frame centre).
    pub s1: f64,
    /// `s2`: roll sign switch of the secondary lateral springs (-1: above the frame centre).
    pub s2: f64,
    /// `V`: forward speed, m/s.
    #[serde(rename = "V")]
    pub v: f64,
}

impl Default for BogieParams {
    /// Set L.
    fn default() -> Self {
        crate::bogie::sets::set_l()
    }
}

/// Index of stored parameter `name` in [`BOGIE_PARAMETERS`].
fn stored_index(name: &str) -> Option<usize> {
    BOGIE_PARAMETER_NAMES.iter().position(|&n| n == name)
}

fn unknown(name: &str) -> ParamError {
    ParamError::UnknownName {
        name: name.to_string(),
        valid: format!(
            "{} (and the derived {})",
            BOGIE_PARAMETER_NAMES.join(", "),
            BOGIE_DERIVED_G.name
        ),
    }
}

impl BogieParams {
    /// The value of stored parameter number `index` (order of [`BOGIE_PARAMETERS`]).
    ///
    /// # Panics
    /// If `index >= BOGIE_PARAMETER_COUNT` (a programmer error).
    pub fn value(&self, index: usize) -> f64 {
        let p = self;
        [
            p.m_w,
            p.i_wz,
            p.m_f,
            p.i_fz,
            p.i_fx,
            p.k_px,
            p.k_py,
            p.k_sx,
            p.k_sy,
            p.k_sz,
            p.d_sy,
            p.d_sz,
            p.a,
            p.b,
            p.d1,
            p.d2,
            p.h1,
            p.h2,
            p.r0,
            p.lambda,
            p.psi,
            p.phi,
            p.a_e,
            p.b_e,
            p.g_pi_ae_be,
            p.mu_n,
            p.delta,
            p.k0,
            p.s1,
            p.s2,
            p.v,
        ][index]
    }

    /// All stored values, in the order of [`BOGIE_PARAMETERS`].
    pub fn values(&self) -> [f64; BOGIE_PARAMETER_COUNT] {
        std::array::from_fn(|i| self.value(i))
    }

    fn slot(&mut self, index: usize) -> &mut f64 {
        let p = self;
        let slots: [&mut f64; BOGIE_PARAMETER_COUNT] = [
            &mut p.m_w,
            &mut p.i_wz,
            &mut p.m_f,
            &mut p.i_fz,
            &mut p.i_fx,
            &mut p.k_px,
            &mut p.k_py,
            &mut p.k_sx,
            &mut p.k_sy,
            &mut p.k_sz,
            &mut p.d_sy,
            &mut p.d_sz,
            &mut p.a,
            &mut p.b,
            &mut p.d1,
            &mut p.d2,
            &mut p.h1,
            &mut p.h2,
            &mut p.r0,
            &mut p.lambda,
            &mut p.psi,
            &mut p.phi,
            &mut p.a_e,
            &mut p.b_e,
            &mut p.g_pi_ae_be,
            &mut p.mu_n,
            &mut p.delta,
            &mut p.k0,
            &mut p.s1,
            &mut p.s2,
            &mut p.v,
        ];
        slots.into_iter().nth(index).unwrap_or_else(|| {
            panic!("bogie parameter index {index} out of range (< {BOGIE_PARAMETER_COUNT})")
        })
    }

    /// The shear modulus `G = GpiAeBe / (pi a_e b_e)`, N/m^2 (derived).
    pub fn shear_modulus(&self) -> f64 {
        self.g_pi_ae_be / (std::f64::consts::PI * self.a_e * self.b_e)
    }

    /// The parameters of the creep law: `C = GpiAeBe` and `muN`.
    pub fn creep_params(&self) -> CreepParams {
        CreepParams {
            creep_coefficient: self.g_pi_ae_be,
            mu_n: self.mu_n,
        }
    }

    /// The parameters of the flange law (the same for both wheelsets): `k0` and `delta`.
    pub fn flange_params(&self) -> FlangeParams {
        FlangeParams {
            k0: self.k0,
            delta: self.delta,
        }
    }

    /// Sets stored parameter number `index` after checking its rule. A new semi-axis `a_e` or
    /// `b_e` keeps `G`: it rescales `GpiAeBe` by `new / old` (exactly unchanged when the value
    /// is the old one). On error nothing changes.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] naming the parameter and its rule (or `GpiAeBe` where a
    /// semi-axis would make it non-finite or zero).
    ///
    /// # Panics
    /// If `index >= BOGIE_PARAMETER_COUNT` (a programmer error).
    pub fn set_value(&mut self, index: usize, value: f64) -> Result<(), ParamError> {
        BOGIE_PARAMETERS[index].check(value)?;
        let mut next = *self;
        let old = std::mem::replace(next.slot(index), value);
        if (index == A_E_INDEX || index == B_E_INDEX) && value != old {
            next.g_pi_ae_be = self.g_pi_ae_be * (value / old);
            BOGIE_PARAMETERS[C_INDEX].check(next.g_pi_ae_be)?;
        }
        *self = next;
        Ok(())
    }

    /// Sets the derived shear modulus `G` (N/m^2): `GpiAeBe = G pi a_e b_e`, the semi-axes kept.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] for a `G` that is not finite and positive, or one whose product
    /// overflows.
    pub fn set_shear_modulus(&mut self, g: f64) -> Result<(), ParamError> {
        BOGIE_DERIVED_G.check(g)?;
        let c = g * std::f64::consts::PI * self.a_e * self.b_e;
        BOGIE_PARAMETERS[C_INDEX].check(c)?;
        self.g_pi_ae_be = c;
        Ok(())
    }

    /// Checks every stored parameter against its rule (see [`BOGIE_PARAMETERS`]); reports the
    /// first violation in the table's order.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] naming the parameter, the value and the rule.
    pub fn validate(&self) -> Result<(), ParamError> {
        BOGIE_PARAMETERS
            .iter()
            .enumerate()
            .try_for_each(|(i, info)| info.check(self.value(i)))
    }

    /// Reads a (possibly partial) TOML parameter file on top of set L (the default) and
    /// validates it; see [`crate::params_file::read_toml_onto`] for the rules and errors.
    ///
    /// # Errors
    /// As [`crate::params_file::read_toml_onto`].
    pub fn from_toml_str(src: &str) -> Result<Self, ParamError> {
        crate::params_file::read_toml_onto(src, Self::default())
    }

    /// Applies a command-line override `NAME=VALUE` (also `G=...`); on error nothing changes.
    ///
    /// # Errors
    /// As [`crate::params_file::apply_override_to`].
    pub fn apply_override(&mut self, assignment: &str) -> Result<(), ParamError> {
        crate::params_file::apply_override_to(self, assignment)
    }

    /// A complete TOML file of these values, one comment per line, headed by `header` (comment
    /// lines); [`BogieParams::from_toml_str`] reads it back to `self` bit for bit.
    pub fn to_commented_toml(&self, header: &str) -> String {
        crate::params_file::commented_toml(header, &BOGIE_PARAMETERS, &self.values())
    }
}

impl Parametric for BogieParams {
    fn parameter_names(&self) -> &'static [&'static str] {
        &BOGIE_PARAMETER_NAMES
    }

    /// A stored parameter, or the derived `G`.
    fn get(&self, name: &str) -> Result<f64, ParamError> {
        match stored_index(name) {
            Some(i) => Ok(self.value(i)),
            None if name == BOGIE_DERIVED_G.name => Ok(self.shear_modulus()),
            None => Err(unknown(name)),
        }
    }

    fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        match stored_index(name) {
            Some(i) => self.set_value(i, value),
            None if name == BOGIE_DERIVED_G.name => self.set_shear_modulus(value),
            None => Err(unknown(name)),
        }
    }
}
