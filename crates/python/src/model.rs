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
use crate::vehicle::{Vehicle, build};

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

fn rhs_of<S: System<N>, const N: usize>(m: &S, t: f64, x: [f64; N]) -> Vec<f64> {
    let mut dx = [0.0; N];
    m.rhs(t, &x, &mut dx);
    dx.to_vec()
}

fn jac_of<S: System<N>, const N: usize>(m: &S, t: f64, x: [f64; N]) -> Vec<[f64; N]> {
    let mut j = [[0.0; N]; N];
    m.jacobian(t, &x, &mut j);
    j.to_vec()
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
        py: Python<'py>,
        t: f64,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dx = match &self.vehicle {
            Vehicle::Wheelset(m) => rhs_of(&**m, t, array::<4>(&x)?),
            Vehicle::Bogie(m) => rhs_of(&**m, t, array::<14>(&x)?),
        };
        Ok(vector(py, dx))
    }

    /// `jacobian(t, x)`: the matrix `df/dx` at `(t, x)`.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        match &self.vehicle {
            Vehicle::Wheelset(m) => matrix(py, jac_of(&**m, t, array::<4>(&x)?)),
            Vehicle::Bogie(m) => matrix(py, jac_of(&**m, t, array::<14>(&x)?)),
        }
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
