//! `Model`: the right-hand side `dx/dt = f(t, x)` and its Jacobian as Python callables, for
//! Python's own integrators (`scipy.integrate.solve_ivp(m.rhs, ...)`); the benchmark's SciPy
//! comparison uses it. The model's vector field is that of the library (the wheelset: eqs
//! (1)-(14) of the paper), so only the integrator differs.

use std::collections::HashMap;

use hunting_ode::System;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::convert::{matrix, vector};
use crate::errors::value_error;
use crate::vehicle::{Vehicle, build, on_vehicle};

/// A built model: `Model(model="wheelset", values={}, set_name=None, speed=None)`.
#[pyclass(frozen, name = "Model", module = "hunting._native")]
pub struct PyModel {
    vehicle: Vehicle,
}

fn array<const N: usize>(x: &PyReadonlyArray1<'_, f64>) -> PyResult<[f64; N]> {
    let s = x.as_slice().map_err(|e| value_error(e.to_string()))?;
    s.try_into().map_err(|_| {
        value_error(format!(
            "x has {} values; the model has {N} states",
            s.len()
        ))
    })
}

/// `dx/dt` of `m` at `(t, x)`, as a numpy vector.
fn rhs_of<'py, S: System<N>, const N: usize, const D: usize>(
    m: &S,
    t: f64,
    x: &PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut dx = [0.0; N];
    m.rhs(t, &array::<N>(x)?, &mut dx);
    Ok(vector(x.py(), dx.to_vec()))
}

/// The Jacobian `df/dx` of `m` at `(t, x)`, as a numpy matrix.
fn jac_of<'py, S: System<N>, const N: usize, const D: usize>(
    m: &S,
    t: f64,
    x: &PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut j = [[0.0; N]; N];
    m.jacobian(t, &array::<N>(x)?, &mut j);
    matrix(x.py(), j.to_vec())
}

#[pymethods]
impl PyModel {
    #[new]
    #[pyo3(signature = (model="wheelset", values=HashMap::new(), set_name=None, speed=None))]
    fn new(
        model: &str,
        values: HashMap<String, f64>,
        set_name: Option<&str>,
        speed: Option<f64>,
    ) -> PyResult<Self> {
        Ok(Self {
            vehicle: build(model, &values, set_name, speed)?,
        })
    }

    /// `rhs(t, x)`: `dx/dt` at time `t` [s] and state `x` (SI units).
    fn rhs<'py>(
        &self,
        t: f64,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        on_vehicle!(&self.vehicle, rhs_of(t, &x))
    }

    /// `jacobian(t, x)`: the matrix `df/dx` at `(t, x)`.
    fn jacobian<'py>(
        &self,
        t: f64,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        on_vehicle!(&self.vehicle, jac_of(t, &x))
    }

    /// The number of states.
    #[getter]
    fn dim(&self) -> usize {
        match &self.vehicle {
            Vehicle::Wheelset(_) => 4,
            Vehicle::Bogie(_) => 14,
        }
    }

    /// The speed `V` [m/s].
    #[getter]
    fn speed(&self) -> f64 {
        self.vehicle.speed()
    }
}
