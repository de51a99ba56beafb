//! Plausibility of parameters and states: warnings, not errors, where a value is admissible
//! (it passes [`crate::Params::validate`]) but lies outside the range the model was made for.
//!
//! The models are those of a railway wheelset (Knudsen, Feldberg & True 1992, eqs (1)-(14))
//! and of a two-axle bogie with the same laws, built on these assumptions:
//! - small displacements: the kinematics of the creepages (1)-(2) is linearised in the yaw
//!   angle (sin x3 = x3) and the rolling radius varies linearly with the lateral displacement
//!   (r = r0 + lambda x1), which holds within a few centimetres of the centre line; beyond
//!   the flange clearance delta plus a couple of centimetres a real flange climbs the rail;
//! - a quasi-static creep law (Vermeulen-Johnson, eqs (3)-(7), or linear Kalker): creepages
//!   are velocities divided by the speed V, valid for rolling speeds of railway vehicles, not
//!   near standstill (V -> 0) nor at speeds no vehicle runs;
//! - a flange modelled as a stiff spring with a dead band (eq. (8)): k0 of the order of the
//!   lateral contact stiffness of steel wheels and rails, delta a clearance of millimetres;
//! - contact ellipses of millimetres (Hertz contact of steel wheels on steel rails).
//!
//! Each [`Domain`] states a quantity's range and why; [`wheelset_warnings`] and
//! [`bogie_warnings`] check a parameter set and optionally a state against the tables.
//! The ranges are generous (they bound what railway vehicles have, not what the paper
//! uses): a value outside them is almost surely a slip (a 1 m lateral offset, 10 km/s, a
//! flange stiffness of 1e12 N/m with a clearance of a micrometre), not a design.

use std::fmt;

use crate::bogie::params::BogieParams;
use crate::params::Params;
use crate::traits::Parametric;

/// The range a quantity of a model was made for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain {
    /// The parameter's external name or the state component's name.
    pub name: &'static str,
    /// SI unit (`"1"` for dimensionless).
    pub unit: &'static str,
    /// Lower end of the range (of the magnitude, for a state component).
    pub lo: f64,
    /// Upper end of the range (of the magnitude, for a state component).
    pub hi: f64,
    /// Whether 0 is plausible too (a stiffness of 0 removes the element).
    pub zero: bool,
    /// What the range is: the physical reason.
    pub why: &'static str,
}

impl Domain {
    const fn new(name: &'static str, unit: &'static str, lo: f64, hi: f64) -> Self {
        Self {
            name,
            unit,
            lo,
            hi,
            zero: false,
            why: "",
        }
    }

    const fn why(mut self, why: &'static str) -> Self {
        self.why = why;
        self
    }

    const fn or_zero(mut self) -> Self {
        self.zero = true;
        self
    }

    /// Whether `value` lies in the range (or is 0 where 0 is plausible).
    pub fn admits(&self, value: f64) -> bool {
        (self.zero && value == 0.0) || (value >= self.lo && value <= self.hi)
    }
}

/// Whether a warning is about a parameter or a component of the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A model parameter (its absolute value is checked).
    Parameter,
    /// A component of the state (its magnitude is checked).
    State,
}

/// A value outside the range its model was made for.
#[derive(Debug, Clone, PartialEq)]
pub struct PlausibilityWarning {
    /// The model ("wheelset", "bogie").
    pub model: &'static str,
    /// Parameter or state.
    pub quantity: Quantity,
    /// The value given.
    pub value: f64,
    /// The range it lies outside.
    pub domain: Domain,
}

impl fmt::Display for PlausibilityWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = &self.domain;
        let unit = if d.unit == "1" {
            String::new()
        } else {
            format!(" {}", d.unit)
        };
        let (what, range) = match self.quantity {
            Quantity::Parameter => ("parameter", format!("{:e} to {:e}{unit}", d.lo, d.hi)),
            Quantity::State => ("state", format!("|{}| up to {:e}{unit}", d.name, d.hi)),
        };
        let zero = if d.zero { " (or 0)" } else { "" };
        write!(
            f,
            "the {}'s {what} {} = {:e}{unit} lies outside {range}{zero}, the range the model was made for: {}; the results may not describe a railway vehicle",
            self.model, d.name, self.value, d.why
        )
    }
}

const LATERAL: &str = "the creepage kinematics and the rolling radius r0 + lambda x are linear in the displacement, and a flange climbs the rail a few centimetres from the centre";
const YAW: &str = "the creepages (1)-(2) are linearised in the yaw angle (small angles)";
const RATE: &str = "a hunting wheelset moves at most about a metre per second (radian per second) laterally; faster means a start far from any motion of the model";
const SPEED: &str = "the quasi-static creep law divides by V: railway speeds, not standstill, nor speeds no vehicle runs";
const FLANGE_K: &str = "the flange spring stands for the lateral contact stiffness of steel wheels and rails; stiffer makes the equations needlessly stiff, softer is no flange";
const CLEARANCE: &str = "a flange clearance of millimetres to a few centimetres";
const ELLIPSE: &str = "Hertz contact ellipses of steel wheels on rails measure millimetres";
const SHEAR: &str = "shear moduli of solids between soft materials and steel";
const CONICITY: &str = "wheel profiles have equivalent conicities below about 0.5";
const CREEPAGE: &str = "Johnson's creepage coefficients of Hertz contacts are of order 1";
const RADIUS: &str = "railway wheels have radii of 0.2 to 0.8 m";
const GAUGE: &str = "half the distance of the contact points of track gauges from narrow to broad";
const SATURATION: &str =
    "mu N of a wheel: normal loads of 5 to 200 kN with friction coefficients up to 1";
const MASS: &str = "masses and inertias of railway wheelsets and bogie frames";
const SPRING: &str = "suspension stiffnesses and dampings of railway vehicles";
const FRICTION: &str = "friction coefficients of wheel and rail";
const ARM: &str = "the dimensions of a railway vehicle";

/// The range of each wheelset parameter (table 1's names).
pub const WHEELSET_DOMAIN: [Domain; 18] = [
    Domain::new("m", "kg", 100.0, 1e4).why(MASS),
    Domain::new("I", "kg m^2", 10.0, 1e4).why(MASS),
    Domain::new("a", "m", 0.3, 1.0).why(GAUGE),
    Domain::new("d1", "m", 0.0, 3.0).why(ARM),
    Domain::new("G", "N/m^2", 1e8, 1e11).why(SHEAR),
    Domain::new("a_e", "m", 1e-4, 0.05).why(ELLIPSE),
    Domain::new("b_e", "m", 1e-4, 0.05).why(ELLIPSE),
    Domain::new("delta", "m", 1e-3, 0.05).why(CLEARANCE),
    Domain::new("k0", "N/m", 1e5, 1e9).why(FLANGE_K).or_zero(),
    Domain::new("k1", "N/m", 0.0, 1e9).why(SPRING),
    Domain::new("k2", "N/m", 0.0, 1e9).why(SPRING),
    Domain::new("Psi", "1", 0.1, 3.0).why(CREEPAGE),
    Domain::new("Phi", "1", 0.1, 3.0).why(CREEPAGE),
    Domain::new("r0", "m", 0.2, 0.8).why(RADIUS),
    Domain::new("lambda", "1", 0.0, 0.5).why(CONICITY),
    Domain::new("mu", "1", 0.01, 1.0).why(FRICTION),
    Domain::new("muN", "N", 100.0, 2e5).why(SATURATION),
    Domain::new("V", "m/s", 0.5, 150.0).why(SPEED),
];

/// The range of the magnitude of each wheelset state component (x1 \[m\], x2 \[m/s\],
/// x3 \[rad\], x4 \[rad/s\]).
pub const WHEELSET_STATE_DOMAIN: [Domain; 4] = [
    Domain::new("x1", "m", 0.0, 0.05).why(LATERAL),
    Domain::new("x2", "m/s", 0.0, 2.0).why(RATE),
    Domain::new("x3", "rad", 0.0, 0.05).why(YAW),
    Domain::new("x4", "rad/s", 0.0, 2.0).why(RATE),
];

/// The range of the bogie's parameters that have one (the lengths and switches of the
/// frame geometry are left to the user).
pub const BOGIE_DOMAIN: [Domain; 24] = [
    Domain::new("m_w", "kg", 100.0, 1e4).why(MASS),
    Domain::new("I_wz", "kg m^2", 10.0, 1e4).why(MASS),
    Domain::new("m_f", "kg", 100.0, 1e5).why(MASS),
    Domain::new("I_fz", "kg m^2", 10.0, 1e6).why(MASS),
    Domain::new("I_fx", "kg m^2", 10.0, 1e6).why(MASS),
    Domain::new("k_px", "N/m", 0.0, 1e9).why(SPRING),
    Domain::new("k_py", "N/m", 0.0, 1e9).why(SPRING),
    Domain::new("k_sx", "N/m", 0.0, 1e9).why(SPRING),
    Domain::new("k_sy", "N/m", 0.0, 1e9).why(SPRING),
    Domain::new("k_sz", "N/m", 0.0, 1e9).why(SPRING),
    Domain::new("D_sy", "N s/m", 0.0, 1e8).why(SPRING),
    Domain::new("D_sz", "N s/m", 0.0, 1e8).why(SPRING),
    Domain::new("a", "m", 0.3, 1.0).why(GAUGE),
    Domain::new("b", "m", 0.0, 5.0).why(ARM),
    Domain::new("r0", "m", 0.2, 0.8).why(RADIUS),
    Domain::new("lambda", "1", 0.0, 0.5).why(CONICITY),
    Domain::new("Psi", "1", 0.1, 3.0).why(CREEPAGE),
    Domain::new("Phi", "1", 0.1, 3.0).why(CREEPAGE),
    Domain::new("a_e", "m", 1e-4, 0.05).why(ELLIPSE),
    Domain::new("b_e", "m", 1e-4, 0.05).why(ELLIPSE),
    Domain::new("muN", "N", 100.0, 2e5).why(SATURATION),
    Domain::new("delta", "m", 1e-3, 0.05).why(CLEARANCE),
    Domain::new("k0", "N/m", 1e5, 1e9).why(FLANGE_K).or_zero(),
    Domain::new("V", "m/s", 0.5, 150.0).why(SPEED),
];

/// The range of the magnitude of each bogie state component: lateral displacements q1, q3,
/// q5 \[m\], yaw angles q2, q4, q6 and the frame's roll q7 \[rad\], and their rates.
pub const BOGIE_STATE_DOMAIN: [Domain; 14] = [
    Domain::new("q1", "m", 0.0, 0.05).why(LATERAL),
    Domain::new("q2", "rad", 0.0, 0.05).why(YAW),
    Domain::new("q3", "m", 0.0, 0.05).why(LATERAL),
    Domain::new("q4", "rad", 0.0, 0.05).why(YAW),
    Domain::new("q5", "m", 0.0, 0.1).why(LATERAL),
    Domain::new("q6", "rad", 0.0, 0.05).why(YAW),
    Domain::new("q7", "rad", 0.0, 0.1).why("the frame's roll is linearised (small angles)"),
    Domain::new("dq1", "m/s", 0.0, 2.0).why(RATE),
    Domain::new("dq2", "rad/s", 0.0, 2.0).why(RATE),
    Domain::new("dq3", "m/s", 0.0, 2.0).why(RATE),
    Domain::new("dq4", "rad/s", 0.0, 2.0).why(RATE),
    Domain::new("dq5", "m/s", 0.0, 2.0).why(RATE),
    Domain::new("dq6", "rad/s", 0.0, 2.0).why(RATE),
    Domain::new("dq7", "rad/s", 0.0, 2.0).why(RATE),
];

/// The warnings of parameters `p` against `params`, in table order.
fn check_params<P: Parametric>(
    model: &'static str,
    p: &P,
    params: &[Domain],
) -> Vec<PlausibilityWarning> {
    params
        .iter()
        .filter_map(|d| {
            let value = p.get(d.name).ok()?;
            (!d.admits(value.abs())).then_some(PlausibilityWarning {
                model,
                quantity: Quantity::Parameter,
                value,
                domain: *d,
            })
        })
        .collect()
}

/// The warnings of the magnitudes of the state `x` against `domains`, in state order.
fn check_state(model: &'static str, x: &[f64], domains: &[Domain]) -> Vec<PlausibilityWarning> {
    x.iter()
        .zip(domains)
        .filter_map(|(&value, d)| {
            (!d.admits(value.abs())).then_some(PlausibilityWarning {
                model,
                quantity: Quantity::State,
                value,
                domain: *d,
            })
        })
        .collect()
}

/// The plausibility warnings of wheelset parameters `p` and, when given, of a state `x`
/// (a start state): every value outside [`WHEELSET_DOMAIN`] or [`WHEELSET_STATE_DOMAIN`].
pub fn wheelset_warnings(p: &Params, x: Option<&[f64; 4]>) -> Vec<PlausibilityWarning> {
    let mut w = check_params("wheelset", p, &WHEELSET_DOMAIN);
    w.extend(x.map_or_else(Vec::new, wheelset_state_warnings));
    w
}

/// The plausibility warnings of a wheelset state `x`: every component whose magnitude lies
/// outside [`WHEELSET_STATE_DOMAIN`].
pub fn wheelset_state_warnings(x: &[f64; 4]) -> Vec<PlausibilityWarning> {
    check_state("wheelset", x, &WHEELSET_STATE_DOMAIN)
}

/// The plausibility warnings of bogie parameters `p` and, when given, of a state `x`:
/// every value outside [`BOGIE_DOMAIN`] or [`BOGIE_STATE_DOMAIN`].
pub fn bogie_warnings(p: &BogieParams, x: Option<&[f64; 14]>) -> Vec<PlausibilityWarning> {
    let mut w = check_params("bogie", p, &BOGIE_DOMAIN);
    w.extend(x.map_or_else(Vec::new, bogie_state_warnings));
    w
}

/// The plausibility warnings of a bogie state `x`: every component whose magnitude lies
/// outside [`BOGIE_STATE_DOMAIN`].
pub fn bogie_state_warnings(x: &[f64; 14]) -> Vec<PlausibilityWarning> {
    check_state("bogie", x, &BOGIE_STATE_DOMAIN)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::BogieSet;

    #[test]
    fn the_built_in_parameter_sets_are_plausible() {
        let start = [1e-3, 0.0, 0.0, 0.0];
        assert_eq!(wheelset_warnings(&Params::default(), Some(&start)), vec![]);
        for set in BogieSet::ALL {
            let w = bogie_warnings(&set.params(), Some(&[0.0; 14]));
            assert_eq!(w, vec![], "set {}", set.name());
        }
    }

    #[test]
    fn the_issue_s_examples_warn_and_name_the_range() {
        let far = [1.0, 0.0, 0.0, 0.0];
        let w = wheelset_warnings(&Params::default(), Some(&far));
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].quantity, Quantity::State);
        let text = w[0].to_string();
        assert!(
            text.contains("x1 = 1e0 m") && text.contains("up to 5e-2 m"),
            "{text}"
        );

        let fast = Params {
            v: 1e4,
            ..Params::default()
        };
        let w = wheelset_warnings(&fast, None);
        assert_eq!(w.len(), 1);
        assert!(w[0].to_string().contains("V = 1e4 m/s"), "{}", w[0]);
        assert!(w[0].to_string().contains("5e-1 to 1.5e2 m/s"), "{}", w[0]);

        let stiff = Params {
            k0: 1e12,
            delta: 1e-6,
            ..Params::default()
        };
        let names: Vec<&str> = wheelset_warnings(&stiff, None)
            .iter()
            .map(|w| w.domain.name)
            .collect();
        assert_eq!(names, ["delta", "k0"]);
    }

    #[test]
    fn zero_stiffness_and_negative_states_are_judged_by_magnitude() {
        let no_flange = Params {
            k0: 0.0,
            ..Params::default()
        };
        assert_eq!(wheelset_warnings(&no_flange, Some(&[-0.01; 4])), vec![]);
        let w = wheelset_warnings(&no_flange, Some(&[-0.2, 0.0, 0.0, 0.0]));
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].value, -0.2);
    }

    #[test]
    fn a_bogie_far_off_centre_warns() {
        let mut x = [0.0; 14];
        x[2] = 0.5;
        let w = bogie_warnings(&BogieSet::ALL[0].params(), Some(&x));
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].domain.name, "q3");
        assert!(
            w[0].to_string().starts_with("the bogie's state q3"),
            "{}",
            w[0]
        );
    }

    #[test]
    fn every_domain_names_a_parameter_of_its_model() {
        for d in WHEELSET_DOMAIN {
            assert!(Params::default().get(d.name).is_ok(), "{}", d.name);
            assert!(d.lo <= d.hi && !d.why.is_empty());
        }
        let b = BogieSet::ALL[0].params();
        for d in BOGIE_DOMAIN {
            assert!(b.get(d.name).is_ok(), "{}", d.name);
            assert!(d.lo <= d.hi && !d.why.is_empty());
        }
    }
}
