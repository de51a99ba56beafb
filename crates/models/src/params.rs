//! The parameters of the wheelset of Knudsen, Feldberg & True (1992), table 1.
//!
//! [`Params`] holds every constant of table 1 as a named field in SI units, plus the speed `V`,
//! the control parameter of the paper. [`Params::default`] is table 1 exactly. Each parameter has
//! an external name (used in TOML files, `--set NAME=VALUE` overrides and
//! [`Parametric::set`]), a unit, a meaning and an admissible range, listed in [`PARAMETERS`];
//! [`Params::validate`] enforces the ranges.
//!
//! Two remarks on table 1:
//! * `G = 808 MN/m^2` is about 100 times smaller than the shear modulus of steel (about 80 GPa).
//!   The value is inherited from earlier bogie papers; the default keeps it because it reproduces
//!   the paper's figures. A realistic wheel-rail contact is a parameter change
//!   (`--set G=8.08e10`), which moves the creep coefficient `C = G pi a_e b_e` and with it every
//!   critical speed.
//! * The friction coefficient `mu` does not enter equations (1)-(14) except through the product
//!   `muN = mu N`, which table 1 gives directly (10 kN). Changing `mu` alone therefore changes
//!   nothing; to model a different friction coefficient change `muN`. `mu` is kept (and
//!   validated) so that parameter files carry all of table 1.

use serde::{Deserialize, Serialize};

use crate::creep::CreepParams;
use crate::error::{ParamError, Rule};
use crate::flange::FlangeParams;
use crate::traits::Parametric;

/// Metadata of one parameter: external name, unit, meaning and admissible range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParamInfo {
    /// External name (TOML key, `--set` name, [`Parametric`] name).
    pub name: &'static str,
    /// SI unit (`"1"` for dimensionless).
    pub unit: &'static str,
    /// What the parameter is (table 1 of the paper).
    pub meaning: &'static str,
    /// Admissible range.
    pub rule: Rule,
    /// Why the range is what it is.
    pub reason: &'static str,
}

impl ParamInfo {
    /// `Ok` where [`ParamInfo::rule`] admits `value`, else [`ParamError::Invalid`] naming
    /// this parameter, its rule and reason.
    pub(crate) fn check(&self, value: f64) -> Result<(), ParamError> {
        if self.rule.admits(value) {
            Ok(())
        } else {
            Err(ParamError::Invalid {
                name: self.name,
                value,
                rule: self.rule,
                reason: self.reason,
            })
        }
    }
}

/// Number of parameters.
pub const PARAMETER_COUNT: usize = 18;

/// All parameters in the order of table 1, followed by the speed `V`.
pub const PARAMETERS: [ParamInfo; PARAMETER_COUNT] = [
    ParamInfo {
        name: "m",
        unit: "kg",
        meaning: "mass of the wheel axle",
        rule: Rule::Positive,
        reason: "the mass divides the lateral forces in (12)",
    },
    ParamInfo {
        name: "I",
        unit: "kg m^2",
        meaning: "moment of inertia of the wheelset about the vertical axis",
        rule: Rule::Positive,
        reason: "the moment of inertia divides the yaw moments in (14)",
    },
    ParamInfo {
        name: "a",
        unit: "m",
        meaning: "half of the track gauge",
        rule: Rule::Positive,
        reason: "a half gauge is a positive length; it is the lever arm of the creep forces",
    },
    ParamInfo {
        name: "d1",
        unit: "m",
        meaning: "distance from the centre of gravity to the yaw spring k2",
        rule: Rule::NonNegative,
        reason: "a distance; 0 is admissible since it only enters as k2 d1^2",
    },
    ParamInfo {
        name: "G",
        unit: "N/m^2",
        meaning: "shear modulus (808 MN/m^2 in the paper, ~100x below steel's 80 GPa)",
        rule: Rule::Positive,
        reason: "the creep coefficient C = G pi a_e b_e must be positive",
    },
    ParamInfo {
        name: "a_e",
        unit: "m",
        meaning: "major semiaxis of the contact ellipse",
        rule: Rule::Positive,
        reason: "a semiaxis is a positive length; it enters C = G pi a_e b_e",
    },
    ParamInfo {
        name: "b_e",
        unit: "m",
        meaning: "minor semiaxis of the contact ellipse",
        rule: Rule::Positive,
        reason: "a semiaxis is a positive length; it enters C = G pi a_e b_e",
    },
    ParamInfo {
        name: "delta",
        unit: "m",
        meaning: "flange dead band (half clearance)",
        rule: Rule::Positive,
        reason: "delta = 0 would put both switching surfaces |x1| = delta on the trivial solution",
    },
    ParamInfo {
        name: "k0",
        unit: "N/m",
        meaning: "flange spring constant",
        rule: Rule::NonNegative,
        reason: "a stiffness; 0 removes flange contact, a negative one would push the flange over",
    },
    ParamInfo {
        name: "k1",
        unit: "N/m",
        meaning: "lateral spring constant",
        rule: Rule::NonNegative,
        reason: "a stiffness; 0 (no lateral spring) is admissible, a negative one is not a spring",
    },
    ParamInfo {
        name: "k2",
        unit: "N/m",
        meaning: "yaw spring constant (0 in the paper)",
        rule: Rule::NonNegative,
        reason: "a stiffness; 0 (no yaw stiffness) is the paper's case",
    },
    ParamInfo {
        name: "Psi",
        unit: "1",
        meaning: "lateral creepage coefficient (Johnson's formula, Hertz contact)",
        rule: Rule::Positive,
        reason: "it divides the lateral creepage in (3)-(4)",
    },
    ParamInfo {
        name: "Phi",
        unit: "1",
        meaning: "longitudinal creepage coefficient (Johnson's formula, Hertz contact)",
        rule: Rule::Positive,
        reason: "it divides the longitudinal creepage in (3), (5)",
    },
    ParamInfo {
        name: "r0",
        unit: "m",
        meaning: "centred wheel rolling radius",
        rule: Rule::Positive,
        reason: "a radius; it divides lambda x in (2)",
    },
    ParamInfo {
        name: "lambda",
        unit: "1",
        meaning: "wheel conicity (slope of the cone)",
        rule: Rule::NonNegative,
        reason: "0 is a cylindrical wheel; a negative slope (inverted cone) is outside the model",
    },
    ParamInfo {
        name: "mu",
        unit: "1",
        meaning: "coefficient of friction (unused by (1)-(14) except through muN)",
        rule: Rule::Positive,
        reason: "a friction coefficient is positive",
    },
    ParamInfo {
        name: "muN",
        unit: "N",
        meaning: "saturation creep force mu N, N the vertical wheel-rail force",
        rule: Rule::Positive,
        reason: "it divides the creepage in (6) and bounds the creep force in (7)",
    },
    ParamInfo {
        name: "V",
        unit: "m/s",
        meaning: "forward speed (the control parameter)",
        rule: Rule::Positive,
        reason: "the speed divides the velocities in the creepages (1)-(2)",
    },
];

/// The external parameter names, in the order of [`PARAMETERS`].
pub const PARAMETER_NAMES: [&str; PARAMETER_COUNT] = names_of(&PARAMETERS);

/// The external names of a parameter table, in its order (for the `*_NAMES` constants).
pub(crate) const fn names_of<const N: usize>(table: &[ParamInfo; N]) -> [&'static str; N] {
    let mut names = [""; N];
    let mut i = 0;
    while i < N {
        names[i] = table[i].name;
        i += 1;
    }
    names
}

/// Default speed `V` in m/s: above the Hopf bifurcation (10.050 m/s), the speed of the paper's
/// figure 5 time series, where a symmetric periodic oscillation with flange contact is stable.
pub const DEFAULT_SPEED: f64 = 12.0;

/// The wheelset's physical parameters and its speed, in SI units.
///
/// `Default` is table 1 of Knudsen, Feldberg & True (1992) with `V` = [`DEFAULT_SPEED`].
/// Construct freely, then [`Params::validate`] (or let [`crate::Wheelset::new`] do it). Serde
/// uses the external names of [`PARAMETERS`]; deserialising does not validate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// `m`: mass of the wheel axle, kg (table 1: 1022).
    pub m: f64,
    /// `I`: moment of inertia about the vertical axis, kg m^2 (table 1: 678).
    #[serde(rename = "I")]
    pub inertia: f64,
    /// `a`: half of the track gauge, m (table 1: 0.716).
    pub a: f64,
    /// `d1`: distance from the centre of gravity to the yaw spring `k2`, m (table 1: 0.620).
    pub d1: f64,
    /// `G`: shear modulus, N/m^2 (table 1: 808e6; see the module docs: ~100x below steel).
    #[serde(rename = "G")]
    pub g: f64,
    /// `a_e`: major semiaxis of the contact ellipse, m (table 1: 6.578e-3).
    pub a_e: f64,
    /// `b_e`: minor semiaxis of the contact ellipse, m (table 1: 3.934e-3).
    pub b_e: f64,
    /// `delta`: flange dead band, m (table 1: 9.1e-3).
    pub delta: f64,
    /// `k0`: flange spring constant, N/m (table 1: 14.60e6).
    pub k0: f64,
    /// `k1`: lateral spring constant, N/m (table 1: 1.823e4).
    pub k1: f64,
    /// `k2`: yaw spring constant, N/m (table 1: 0).
    pub k2: f64,
    /// `Psi`: lateral creepage coefficient, dimensionless (table 1: 0.54219).
    #[serde(rename = "Psi")]
    pub psi: f64,
    /// `Phi`: longitudinal creepage coefficient, dimensionless (table 1: 0.60252).
    #[serde(rename = "Phi")]
    pub phi: f64,
    /// `r0`: centred wheel rolling radius, m (table 1: 0.4572).
    pub r0: f64,
    /// `lambda`: wheel conicity, dimensionless (table 1: 0.05).
    pub lambda: f64,
    /// `mu`: coefficient of friction, dimensionless (table 1: 0.15). Not used by the equations
    /// of motion except through `mu_n`, which is given directly.
    pub mu: f64,
    /// `muN`: saturation creep force `mu N`, N (table 1: 10e3).
    #[serde(rename = "muN")]
    pub mu_n: f64,
    /// `V`: forward speed, m/s (not in table 1; default [`DEFAULT_SPEED`]).
    #[serde(rename = "V")]
    pub v: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            m: 1022.0,
            inertia: 678.0,
            a: 0.716,
            d1: 0.620,
            g: 808e6,
            a_e: 6.578e-3,
            b_e: 3.934e-3,
            delta: 9.1e-3,
            k0: 14.60e6,
            k1: 1.823e4,
            k2: 0.0,
            psi: 0.54219,
            phi: 0.60252,
            r0: 0.4572,
            lambda: 0.05,
            mu: 0.15,
            mu_n: 10e3,
            v: DEFAULT_SPEED,
        }
    }
}

/// Index of parameter `name` in [`PARAMETERS`].
///
/// # Errors
/// [`ParamError::UnknownName`] listing the valid names.
pub fn parameter_index(name: &str) -> Result<usize, ParamError> {
    PARAMETER_NAMES
        .iter()
        .position(|&n| n == name)
        .ok_or_else(|| ParamError::UnknownName {
            name: name.to_string(),
            valid: PARAMETER_NAMES.join(", "),
        })
}

/// Checks `value` against the rule of parameter `index`.
pub(crate) fn check(index: usize, value: f64) -> Result<(), ParamError> {
    PARAMETERS[index].check(value)
}

impl Params {
    /// The creep coefficient `C = G pi a_e b_e` (N): the slope of the creep force law at zero
    /// creepage, `F_R / xi_R -> C` as `xi_R -> 0` (eqs (6)-(7)).
    pub fn creep_coefficient(&self) -> f64 {
        self.g * std::f64::consts::PI * self.a_e * self.b_e
    }

    /// The parameters of the creep law: `C = G pi a_e b_e` and `muN`.
    pub fn creep_params(&self) -> CreepParams {
        CreepParams {
            creep_coefficient: self.creep_coefficient(),
            mu_n: self.mu_n,
        }
    }

    /// The parameters of the flange law: `k0` and `delta`.
    pub fn flange_params(&self) -> FlangeParams {
        FlangeParams {
            k0: self.k0,
            delta: self.delta,
        }
    }

    /// The value of parameter number `index` (order of [`PARAMETERS`]).
    ///
    /// # Panics
    /// If `index >= PARAMETER_COUNT` (a programmer error).
    pub fn value(&self, index: usize) -> f64 {
        let p = self;
        [
            p.m, p.inertia, p.a, p.d1, p.g, p.a_e, p.b_e, p.delta, p.k0, p.k1, p.k2, p.psi, p.phi,
            p.r0, p.lambda, p.mu, p.mu_n, p.v,
        ][index]
    }

    fn slot(&mut self, index: usize) -> &mut f64 {
        match index {
            0 => &mut self.m,
            1 => &mut self.inertia,
            2 => &mut self.a,
            3 => &mut self.d1,
            4 => &mut self.g,
            5 => &mut self.a_e,
            6 => &mut self.b_e,
            7 => &mut self.delta,
            8 => &mut self.k0,
            9 => &mut self.k1,
            10 => &mut self.k2,
            11 => &mut self.psi,
            12 => &mut self.phi,
            13 => &mut self.r0,
            14 => &mut self.lambda,
            15 => &mut self.mu,
            16 => &mut self.mu_n,
            17 => &mut self.v,
            _ => panic!("parameter index {index} out of range (< {PARAMETER_COUNT})"),
        }
    }

    /// Sets parameter number `index` after checking its rule; on error nothing changes.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] naming the parameter and its rule.
    ///
    /// # Panics
    /// If `index >= PARAMETER_COUNT` (a programmer error).
    pub fn set_value(&mut self, index: usize, value: f64) -> Result<(), ParamError> {
        check(index, value)?;
        *self.slot(index) = value;
        Ok(())
    }

    /// Checks every parameter against its rule (see [`PARAMETERS`]); reports the first
    /// violation in the order of table 1.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] naming the parameter, the value and the rule.
    pub fn validate(&self) -> Result<(), ParamError> {
        (0..PARAMETER_COUNT).try_for_each(|i| check(i, self.value(i)))
    }
}

impl Parametric for Params {
    fn parameter_names(&self) -> &'static [&'static str] {
        &PARAMETER_NAMES
    }

    fn get(&self, name: &str) -> Result<f64, ParamError> {
        Ok(self.value(parameter_index(name)?))
    }

    fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        self.set_value(parameter_index(name)?, value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_table_1_and_valid() {
        let p = Params::default();
        p.validate().unwrap();
        assert_eq!(p.get("m").unwrap(), 1022.0);
        assert_eq!(p.get("I").unwrap(), 678.0);
        assert_eq!(p.get("G").unwrap(), 808e6);
        assert_eq!(p.get("muN").unwrap(), 10e3);
        assert_eq!(p.get("k2").unwrap(), 0.0);
        let c = p.creep_coefficient();
        assert!((c - 808e6 * std::f64::consts::PI * 6.578e-3 * 3.934e-3).abs() < 1e-9 * c);
    }

    #[test]
    fn names_and_slots_agree() {
        let mut p = Params::default();
        for (i, name) in PARAMETER_NAMES.iter().enumerate() {
            let v = 1.0 + i as f64;
            p.set(name, v).unwrap();
            assert_eq!(p.value(i), v);
            assert_eq!(p.get(name).unwrap(), v);
        }
        // Every field was written exactly once: all distinct.
        let vals: Vec<f64> = (0..PARAMETER_COUNT).map(|i| p.value(i)).collect();
        for i in 0..PARAMETER_COUNT {
            assert_eq!(vals[i], 1.0 + i as f64);
        }
    }

    #[test]
    fn serde_names_are_the_external_names() {
        let text = toml::to_string(&Params::default()).unwrap();
        let keys: Vec<&str> = text
            .lines()
            .filter_map(|l| l.split_once(" = ").map(|(k, _)| k))
            .collect();
        assert_eq!(keys, PARAMETER_NAMES);
        let back: Params = toml::from_str(&text).unwrap();
        assert_eq!(back, Params::default());
    }

    #[test]
    fn errors_name_the_parameter() {
        let mut p = Params::default();
        let e = p.set("m", -1.0).unwrap_err();
        assert!(matches!(e, ParamError::Invalid { name: "m", .. }));
        assert!(e.to_string().contains("`m`") && e.to_string().contains("> 0"));
        assert_eq!(p.m, 1022.0, "a rejected set changes nothing");
        let e = p.set("V", f64::NAN).unwrap_err();
        assert!(e.to_string().contains("`V`"), "{e}");
        let e = p.set("k2", f64::INFINITY).unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
        p.set("k2", 0.0).unwrap();
        assert!(p.set("k2", -1e-300).is_err());
        let e = p.set("mass", 1.0).unwrap_err();
        assert!(e.to_string().contains("unknown parameter `mass`"), "{e}");
        assert!(e.to_string().contains("muN, V"), "{e}");
        let bad = Params {
            psi: 0.0,
            ..Params::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(ParamError::Invalid { name: "Psi", .. })
        ));
    }
}
