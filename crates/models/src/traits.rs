//! Capabilities a model offers beyond its vector field.
//!
//! * [`Symmetry`]: a linear involution `S` (`S^2 = I`) of the state space that maps solutions to
//!   solutions, i.e. the vector field is equivariant, `f(S x) = S f(x)`. For the wheelset of
//!   Knudsen, Feldberg & True (1992) it is `S x = -x` (the track is symmetric and the creep and
//!   flange laws (3)-(8) are odd). Symmetric periodic orbits satisfy `x(t + T/2) = S x(t)`; the
//!   analysis layer uses `S` to detect symmetry-breaking bifurcations.
//! * [`Parametric`]: read and change named parameters, e.g. the speed `V` during continuation.
//!   `set` validates, so a model never holds an inadmissible parameter set.

use crate::error::ParamError;

/// A linear involution `S` of `R^N` under which the vector field is equivariant:
/// `f(S x) = S f(x)`, so `S` maps solutions to solutions.
pub trait Symmetry<const N: usize> {
    /// Returns `S x`.
    fn symmetry(&self, x: &[f64; N]) -> [f64; N];
}

/// Named, validated, real parameters.
pub trait Parametric {
    /// The external names of all parameters, in a fixed order.
    fn parameter_names(&self) -> &'static [&'static str];

    /// The value of parameter `name`.
    ///
    /// # Errors
    /// [`ParamError::UnknownName`] if `name` is not one of [`Parametric::parameter_names`].
    fn get(&self, name: &str) -> Result<f64, ParamError>;

    /// Sets parameter `name` to `value` after checking it; on error nothing changes.
    ///
    /// # Errors
    /// [`ParamError::UnknownName`] for an unknown name, [`ParamError::Invalid`] for a value
    /// outside the parameter's admissible range.
    fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError>;
}
