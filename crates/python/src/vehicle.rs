//! The vehicle of a call (`model="wheelset"` or `"bogie"`), its parameters and its state.
//!
//! Parameters are read as the command line reads them: the model's defaults (the wheelset:
//! table 1 of Knudsen, Feldberg & True 1992 with `V = 12 m/s`; the bogie: the built-in set
//! `set_name`, default `L`), then the given `NAME: value` pairs in SI units, then the call's
//! own speed; each value is checked against its admissible range. [`on_vehicle!`] is the one
//! `match` from the model name to the types (`N` states, `D = N (N + 1)` components of the
//! variational equations).

use std::collections::HashMap;

use hunting_analysis::section::{ContactRule, ContactSurface};
use hunting_models::{
    BOGIE_CONTACTS, BOGIE_PARAMETERS, BOGIE_STATE_NAMES, BOGIE_STATE_UNITS, Bogie, BogieParams,
    BogieSet, PARAMETERS, ParamInfo, Parametric, Params, Symmetry, Wheelset,
};
use hunting_ode::{MethodKind, Options, System};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::{self, value_error};

/// What every analysis needs of a model.
pub trait Model<const N: usize>:
    System<N> + Parametric + Symmetry<N> + Clone + Send + Sync + std::fmt::Debug + 'static
{
}
impl<S, const N: usize> Model<N> for S where
    S: System<N> + Parametric + Symmetry<N> + Clone + Send + Sync + std::fmt::Debug + 'static
{
}

/// A built model.
#[derive(Debug, Clone)]
pub enum Vehicle {
    /// The 1992 wheelset (4 states: `x1` m, `x2` m/s, `x3` rad, `x4` rad/s).
    Wheelset(Box<Wheelset>),
    /// The two-axle bogie (14 states: `q1..q7`, `dq1..dq7`), a reconstruction.
    Bogie(Box<Bogie>),
}

/// Runs `$f::<_, N, D>(&model, $args...)` for the model in `$vehicle`.
macro_rules! on_vehicle {
    ($vehicle:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        match $vehicle {
            $crate::vehicle::Vehicle::Wheelset(m) => $f::<_, 4, 20>(&**m, $($arg),*),
            $crate::vehicle::Vehicle::Bogie(m) => $f::<_, 14, 210>(&**m, $($arg),*),
        }
    };
}
pub(crate) use on_vehicle;

/// Sets every `NAME: value` of `values` on `target`.
fn apply<P: Parametric>(target: &mut P, values: &HashMap<String, f64>) -> PyResult<()> {
    let mut names: Vec<&String> = values.keys().collect();
    names.sort();
    for name in names {
        target
            .set(name, values[name])
            .map_err(|e| value_error(format!("parameter {name}: {e}")))?;
    }
    Ok(())
}

/// The bogie's built-in set named `name` (default `L`).
fn bogie_set(name: Option<&str>) -> PyResult<BogieSet> {
    name.unwrap_or("L")
        .parse()
        .map_err(|e: hunting_models::UnknownSet| value_error(e.to_string()))
}

/// The model `model` with parameters `values` over its defaults and then `speed`.
///
/// # Errors
/// `ValueError` for an unknown model, set or parameter name, or an inadmissible value.
pub fn build(
    model: &str,
    values: &HashMap<String, f64>,
    set_name: Option<&str>,
    speed: Option<f64>,
) -> PyResult<Vehicle> {
    let speed_map: HashMap<String, f64> = speed.map(|v| ("V".to_string(), v)).into_iter().collect();
    match model {
        "wheelset" => {
            if let Some(name) = set_name {
                return Err(value_error(format!(
                    "set_name={name:?}: the wheelset has no named parameter sets (its default is table 1)"
                )));
            }
            let mut p = Params::default();
            apply(&mut p, values)?;
            apply(&mut p, &speed_map)?;
            Ok(Vehicle::Wheelset(Box::new(
                Wheelset::new(p).map_err(errors::param)?,
            )))
        }
        "bogie" => {
            let mut p: BogieParams = bogie_set(set_name)?.params();
            apply(&mut p, values)?;
            apply(&mut p, &speed_map)?;
            Ok(Vehicle::Bogie(Box::new(
                Bogie::new(p).map_err(errors::param)?,
            )))
        }
        other => Err(value_error(format!(
            "unknown model {other:?}; choose \"wheelset\" or \"bogie\""
        ))),
    }
}

/// The parameters of `m` by name, in the order of the model's table.
fn values_of<P: Parametric>(m: &P) -> PyResult<Vec<(&'static str, f64)>> {
    m.parameter_names()
        .iter()
        .map(|n| Ok((*n, m.get(n).map_err(errors::param)?)))
        .collect()
}

impl Vehicle {
    /// The parameters by name, in the order of the model's table.
    pub fn values(&self) -> PyResult<Vec<(&'static str, f64)>> {
        match self {
            Vehicle::Wheelset(m) => values_of(&**m),
            Vehicle::Bogie(m) => values_of(&**m),
        }
    }

    /// The speed `V` [m/s].
    pub fn speed(&self) -> f64 {
        match self {
            Vehicle::Wheelset(m) => m.get("V").unwrap_or(f64::NAN),
            Vehicle::Bogie(m) => m.get("V").unwrap_or(f64::NAN),
        }
    }
}

/// The section of the Poincare functions: `x[index] = 0` crossed falling at the maxima of
/// `x[measure]` (the wheelset: `x2 = 0`, maxima of `x1`; the bogie: `dq1 = 0`, maxima of
/// `q1`).
pub fn section_index<const N: usize>() -> usize {
    if N == 4 { 1 } else { 7 }
}

/// Which switching-surface crossings are flange contacts, and their letters (the wheelset:
/// `R` at `x1 = delta`, `L` at `x1 = -delta`; the bogie: `R`, `L` for the leading wheelset,
/// `r`, `l` for the trailing one).
pub fn contacts<const N: usize>() -> PyResult<ContactRule> {
    if N == 4 {
        return Ok(ContactRule::flanges());
    }
    ContactRule::new(
        &BOGIE_CONTACTS.map(|(enter_rising, symbol)| ContactSurface {
            enter_rising,
            symbol,
        }),
    )
    .map_err(errors::analysis)
}

/// The state of `x0` (`N` values), or `first` in the first coordinate and zeros elsewhere.
///
/// # Errors
/// `ValueError` for a wrong count or a value that is not finite.
pub fn state<const N: usize>(x0: Option<Vec<f64>>, first: f64) -> PyResult<[f64; N]> {
    let mut x = [0.0; N];
    match x0 {
        None => x[0] = first,
        Some(v) => {
            if v.len() != N {
                return Err(value_error(format!(
                    "x0 has {} values; the model has {N} states",
                    v.len()
                )));
            }
            if v.iter().any(|c| !c.is_finite()) {
                return Err(value_error(format!("x0 = {v:?} is not finite")));
            }
            x.copy_from_slice(&v);
        }
    }
    Ok(x)
}

/// The method named `name` (`verner65`, `dop853`, `stiff`, `auto`).
pub fn method(name: &str) -> PyResult<MethodKind> {
    MethodKind::parse(name).ok_or_else(|| {
        let names: Vec<&str> = MethodKind::ALL.iter().map(|k| k.name()).collect();
        value_error(format!(
            "unknown method {name:?}; choose one of {}",
            names.join(", ")
        ))
    })
}

/// The integrator options: `0 < rtol < 1`, `atol > 0`, at most `max_steps` step attempts.
pub fn options(rtol: f64, atol: f64, max_steps: u64) -> PyResult<Options> {
    if !(rtol > 0.0 && rtol < 1.0) {
        return Err(value_error(format!(
            "rtol = {rtol} must lie in (0, 1): a relative tolerance of 1 or more allows errors as large as the solution"
        )));
    }
    if !(atol > 0.0 && atol.is_finite()) {
        return Err(value_error(format!(
            "atol = {atol} must be positive and finite"
        )));
    }
    Ok(Options {
        max_steps,
        ..Options::with_tol(rtol, atol)
    })
}

/// Fails unless `v` is positive and finite; `what` names it with its unit.
pub fn positive(what: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(value_error(format!(
            "{what} = {v} must be positive and finite"
        )))
    }
}

/// Fails unless `v` is finite and not negative.
pub fn non_negative(what: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(value_error(format!(
            "{what} = {v} must be finite and not negative"
        )))
    }
}

/// The model of a native call as the Python layer passes it, one tuple
/// `(model, values, set_name)`: the vehicle's name (`"wheelset"` or `"bogie"`), the parameter
/// overrides `{name: value}` in SI units and the built-in set (`None`: the model's default).
/// The members are read when they are used, so that one of the wrong type is the `TypeError`
/// of the argument by its own name, as when the three were separate arguments.
#[derive(Debug, FromPyObject)]
pub struct Choice(Py<PyTuple>);

impl Choice {
    /// The model's name.
    ///
    /// # Errors
    /// Not a string.
    pub fn model(&self) -> PyResult<String> {
        Python::with_gil(|py| errors::argument("model", &self.0.bind(py).get_item(0)?))
    }

    /// The vehicle at `speed` (`None`: the parameters' own), as [`build`] makes it.
    ///
    /// # Errors
    /// A member of the wrong type; as [`build`].
    pub fn build(&self, speed: Option<f64>) -> PyResult<Vehicle> {
        let model = self.model()?;
        let (values, set_name): (HashMap<String, f64>, Option<String>) = Python::with_gil(|py| {
            let t = self.0.bind(py);
            Ok::<_, PyErr>((
                errors::argument("values", &t.get_item(1)?)?,
                errors::argument("set_name", &t.get_item(2)?)?,
            ))
        })?;
        build(&model, &values, set_name.as_deref(), speed)
    }
}

/// `params(model="wheelset", values={}, set_name=None)`: the parameters of the model after the
/// overrides, validated, as a dict `{name: value}` in SI units.
#[pyfunction]
#[pyo3(signature = (model="wheelset", values=HashMap::new(), set_name=None))]
pub fn params(
    model: &str,
    values: HashMap<String, f64>,
    set_name: Option<&str>,
) -> PyResult<Vec<(&'static str, f64)>> {
    build(model, &values, set_name, None)?.values()
}

/// `parameter_info(model)`: `(name, unit, meaning)` of every parameter of the model.
#[pyfunction]
#[pyo3(signature = (model="wheelset"))]
pub fn parameter_info(model: &str) -> PyResult<Vec<(&'static str, &'static str, &'static str)>> {
    let infos: &[ParamInfo] = match model {
        "wheelset" => &PARAMETERS,
        "bogie" => &BOGIE_PARAMETERS,
        other => return Err(value_error(format!("unknown model {other:?}"))),
    };
    Ok(infos.iter().map(|i| (i.name, i.unit, i.meaning)).collect())
}

/// `state_names(model)`: the names and units of the model's state coordinates.
#[pyfunction]
#[pyo3(signature = (model="wheelset"))]
pub fn state_names(model: &str) -> PyResult<(Vec<&'static str>, Vec<&'static str>)> {
    match model {
        "wheelset" => Ok((
            vec!["x1", "x2", "x3", "x4"],
            vec!["m", "m/s", "rad", "rad/s"],
        )),
        "bogie" => Ok((BOGIE_STATE_NAMES.to_vec(), BOGIE_STATE_UNITS.to_vec())),
        other => Err(value_error(format!("unknown model {other:?}"))),
    }
}
