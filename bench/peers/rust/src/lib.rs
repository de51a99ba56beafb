//! The wheelset of Knudsen, Feldberg & True (1992) for the peer benchmarks, written from the
//! paper, eqs (1)-(14) and table 1 (see `bench/peers/python/wheelset_peers.py` for the
//! formulas), as an `ODE` of the crate `differential-equations` and a `System` of the crate
//! `ode_solvers`; `F_R / xi_R` is evaluated as `C (1 - u/3 + u^2/27)` below saturation, which
//! is its limit `C` at `xi_R = 0`. Shared by the binaries `wheelset-rust-peers` (issue 2: one
//! trajectory) and `sweep` (issue 3: the figure-4 sweep), with timing helpers.

pub mod bogie;

use differential_equations::prelude::ODE;
use ode_solvers::{SVector, System};

// Table 1 (SI units).
pub const M: f64 = 1022.0;
pub const INERTIA: f64 = 678.0;
pub const A: f64 = 0.716;
pub const D1: f64 = 0.620;
pub const G: f64 = 808e6;
pub const A_E: f64 = 6.578e-3;
pub const B_E: f64 = 3.934e-3;
pub const DELTA: f64 = 9.1e-3;
pub const K0: f64 = 14.60e6;
pub const K1: f64 = 1.823e4;
pub const K2: f64 = 0.0;
pub const PSI: f64 = 0.54219;
pub const PHI: f64 = 0.60252;
pub const R0: f64 = 0.4572;
pub const LAMBDA: f64 = 0.05;
pub const MU_N: f64 = 10e3;

/// The wheelset at speed `v` (m/s).
#[derive(Clone, Copy)]
pub struct Wheelset {
    /// Speed (m/s).
    pub v: f64,
}

impl Wheelset {
    /// Eqs (1)-(14).
    #[inline]
    pub fn f(&self, x: &[f64; 4]) -> [f64; 4] {
        let c = G * std::f64::consts::PI * A_E * B_E;
        let xi_sat = 3.0 * MU_N / c;
        let p = (x[1] / self.v - x[2]) / PSI;
        let q = (A * x[3] / self.v + LAMBDA * x[0] / R0) / PHI;
        let xi = (p * p + q * q).sqrt();
        let g = if xi < xi_sat {
            let u = c / MU_N * xi;
            c * (1.0 - u / 3.0 + u * u / 27.0)
        } else {
            MU_N / xi
        };
        let ft = if x[0] > DELTA {
            K0 * (x[0] - DELTA)
        } else if x[0] < -DELTA {
            K0 * (x[0] + DELTA)
        } else {
            0.0
        };
        [
            x[1],
            -2.0 * K1 / M * x[0] - 2.0 / M * p * g - ft / M,
            x[3],
            -2.0 * K2 * D1 * D1 / INERTIA * x[2] - 2.0 * A / INERTIA * q * g,
        ]
    }
}

impl ODE<f64, [f64; 4]> for Wheelset {
    fn diff(&self, _t: f64, y: &[f64; 4], dydt: &mut [f64; 4]) {
        *dydt = self.f(y);
    }
}

/// The state type of `ode_solvers`.
pub type State = SVector<f64, 4>;

impl System<f64, State> for Wheelset {
    fn system(&self, _t: f64, y: &State, dy: &mut State) {
        let d = self.f(&[y[0], y[1], y[2], y[3]]);
        for i in 0..4 {
            dy[i] = d[i];
        }
    }
}

/// The median of `v` (sorted in place), `None` when empty.
pub fn median(v: &mut [f64]) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

/// CPU time of this thread in ns from `/proc/thread-self/schedstat` (Linux), as in hunting's
/// `bench_table` example; the yield brings the running task's account up to date.
pub fn cpu_ns() -> Option<u64> {
    std::thread::yield_now();
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    (ns > 0).then_some(ns)
}
