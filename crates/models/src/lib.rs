//! Railway vehicle models for `hunting`: the rolling wheelset of Knudsen, Feldberg & True,
//! "Bifurcations and chaos in a model of a rolling railway wheelset", Phil. Trans. R. Soc.
//! Lond. A 338 (1992) 455-469.
//!
//! * [`Wheelset`]: eqs (1)-(14) as a [`hunting_ode::System<4>`] with analytic Jacobian, the two
//!   flange switching surfaces `x1 = +-delta`, the symmetry `x -> -x` and named parameters.
//! * [`Params`]: table 1 in SI units with validation, TOML files and `NAME=VALUE` overrides
//!   ([`params_file`]).
//! * Replaceable parts: [`CreepLaw`] ([`VermeulenJohnson`], eqs (3)-(7); [`LinearKalker`]) and
//!   [`FlangeLaw`] ([`DeadBandSpring`], eq (8)).
//! * [`Bogie`]: a Cooperrider-type two-axle bogie (7 degrees of freedom, a
//!   [`hunting_ode::System<14>`]) with the same laws, four flange switching surfaces, the
//!   symmetry `y -> -y`, named parameters ([`BogieParams`]) and the built-in sets L, M, S
//!   ([`BogieSet`]); a reconstruction ([`RECONSTRUCTION_NOTE`]).
//! * Capabilities the analysis layer is generic over: [`Symmetry`], [`Parametric`].
//! * [`plausibility`]: warnings (not errors) for parameters and states outside the range
//!   the models were made for ([`wheelset_warnings`], [`bogie_warnings`]).

pub mod bogie;
pub mod creep;
pub mod error;
pub mod flange;
pub mod params;
pub mod params_file;
pub mod plausibility;
pub mod traits;
pub mod wheelset;

pub use bogie::params::{
    BOGIE_DERIVED_G, BOGIE_PARAMETER_COUNT, BOGIE_PARAMETER_NAMES, BOGIE_PARAMETERS, BogieParams,
};
pub use bogie::sets::{BOGIE_DEFAULT_SPEED, BogieSet, MPH, RECONSTRUCTION_NOTE, UnknownSet};
pub use bogie::{BOGIE_CONTACTS, BOGIE_STATE_NAMES, BOGIE_STATE_UNITS, Bogie};
pub use creep::{CreepForce, CreepLaw, CreepParams, LinearKalker, VermeulenJohnson};
pub use error::{ParamError, Rule};
pub use flange::{DeadBandSpring, FlangeLaw, FlangeParams};
pub use params::{DEFAULT_SPEED, PARAMETER_COUNT, PARAMETER_NAMES, PARAMETERS, ParamInfo, Params};
pub use plausibility::{
    PlausibilityWarning, bogie_state_warnings, bogie_warnings, wheelset_state_warnings,
    wheelset_warnings,
};
pub use traits::{Parametric, Symmetry};
pub use wheelset::Wheelset;
