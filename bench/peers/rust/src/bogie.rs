//! The two-axle bogie of `shared/reference/bogie-model.md` (a Cooperrider-type bogie, 7 degrees
//! of freedom, 14 first-order equations) for the peer benchmarks, written from that reference's
//! equations as an `ODE` of the crate `differential-equations`: the same field as hunting's
//! `Bogie` (Vermeulen-Johnson creep with `C = G pi a_e b_e`, the dead-band flange spring on each
//! wheelset), here with the parameter sets L, M and S as plain numbers.
//!
//! State `y = (q1..q7, q1'..q7')`: leading wheelset lateral, yaw; trailing lateral, yaw; frame
//! lateral, yaw, roll. Deflections `e1 = q1 - q5 - b q6 - s1 h1 q7`,
//! `e3 = q3 - q5 + b q6 - s1 h1 q7`, `w2 = q2 - q6`, `w4 = q4 - q6`, `es = q5 + s2 h2 q7`.

use differential_equations::prelude::ODE;

/// The parameters the field needs (SI units; per-side springs and dampers).
#[derive(Clone, Copy, Debug)]
pub struct BogieParams {
    pub m_w: f64,
    pub i_wz: f64,
    pub m_f: f64,
    pub i_fz: f64,
    pub i_fx: f64,
    pub k_px: f64,
    pub k_py: f64,
    pub k_sx: f64,
    pub k_sy: f64,
    pub k_sz: f64,
    pub d_sy: f64,
    pub d_sz: f64,
    pub a: f64,
    pub b: f64,
    pub d1: f64,
    pub d2: f64,
    pub h1: f64,
    pub h2: f64,
    pub r0: f64,
    pub lambda: f64,
    pub psi: f64,
    pub phi: f64,
    pub c: f64,
    pub mu_n: f64,
    pub delta: f64,
    pub k0: f64,
    pub s1: f64,
    pub s2: f64,
}

impl BogieParams {
    /// Set L of the reference (the roles as in DTU's code).
    pub const L: BogieParams = BogieParams {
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
        c: 6.563e6,
        mu_n: 1.0e4,
        delta: 9.1e-3,
        k0: 1.46e7,
        s1: 1.0,
        s2: -1.0,
    };

    /// Set M: L with the primary stiffnesses and the secondary dampers swapped.
    pub const M: BogieParams = BogieParams {
        k_px: 1.823e6,
        k_py: 3.646e6,
        d_sy: 2.0e4,
        d_sz: 2.92e4,
        ..Self::L
    };

    /// Set S: M with `k_py = 3.646e5` N/m.
    pub const S: BogieParams = BogieParams {
        k_py: 3.646e5,
        ..Self::M
    };

    /// The set named `L`, `M` or `S`.
    pub fn named(name: &str) -> Option<BogieParams> {
        match name {
            "L" => Some(Self::L),
            "M" => Some(Self::M),
            "S" => Some(Self::S),
            _ => None,
        }
    }
}

/// The bogie at speed `v` (m/s).
#[derive(Clone, Copy, Debug)]
pub struct PeerBogie {
    pub p: BogieParams,
    pub v: f64,
}

impl PeerBogie {
    /// The creep forces `(F_lat, F_long)` of one wheel for a wheelset `(q, psi)` with rates
    /// `(dq, dpsi)`: Vermeulen-Johnson on the normalised creepages, eqs (1)-(7) of the paper.
    #[inline]
    fn creep(&self, q: f64, psi: f64, dq: f64, dpsi: f64) -> (f64, f64) {
        let p = &self.p;
        let lat = (dq / self.v - psi) / p.psi;
        let long = (p.a * dpsi / self.v + p.lambda * q / p.r0) / p.phi;
        let xi = (lat * lat + long * long).sqrt();
        let u = p.c / p.mu_n * xi;
        let g = if u < 3.0 {
            p.c * (1.0 - u / 3.0 + u * u / 27.0)
        } else {
            p.mu_n / xi
        };
        (lat * g, long * g)
    }

    /// The dead-band flange spring.
    #[inline]
    fn flange(&self, q: f64) -> f64 {
        let p = &self.p;
        if q > p.delta {
            p.k0 * (q - p.delta)
        } else if q < -p.delta {
            p.k0 * (q + p.delta)
        } else {
            0.0
        }
    }

    /// The field of the reference's equations of motion.
    #[inline]
    pub fn f(&self, y: &[f64; 14]) -> [f64; 14] {
        let p = &self.p;
        let [q1, q2, q3, q4, q5, q6, q7] = [y[0], y[1], y[2], y[3], y[4], y[5], y[6]];
        let e1 = q1 - q5 - p.b * q6 - p.s1 * p.h1 * q7;
        let e3 = q3 - q5 + p.b * q6 - p.s1 * p.h1 * q7;
        let w2 = q2 - q6;
        let w4 = q4 - q6;
        let es = q5 + p.s2 * p.h2 * q7;
        let des = y[11] + p.s2 * p.h2 * y[13];
        let (lat1, long1) = self.creep(q1, q2, y[7], y[8]);
        let (lat3, long3) = self.creep(q3, q4, y[9], y[10]);
        let kpx = 2.0 * p.k_px * p.d1 * p.d1;
        let ksec = 2.0 * p.k_sy * es + 2.0 * p.d_sy * des;
        let mut dy = [0.0; 14];
        dy[..7].copy_from_slice(&y[7..]);
        dy[7] = (-2.0 * p.k_py * e1 - 2.0 * lat1 - self.flange(q1)) / p.m_w;
        dy[8] = (-kpx * w2 - 2.0 * p.a * long1) / p.i_wz;
        dy[9] = (-2.0 * p.k_py * e3 - 2.0 * lat3 - self.flange(q3)) / p.m_w;
        dy[10] = (-kpx * w4 - 2.0 * p.a * long3) / p.i_wz;
        dy[11] = (2.0 * p.k_py * (e1 + e3) - ksec) / p.m_f;
        dy[12] = (2.0 * p.b * p.k_py * (e1 - e3) + kpx * (w2 + w4)
            - 2.0 * p.k_sx * p.d2 * p.d2 * q6)
            / p.i_fz;
        dy[13] = (2.0 * p.s1 * p.h1 * p.k_py * (e1 + e3)
            - p.s2 * p.h2 * ksec
            - 2.0 * p.k_sz * p.d2 * p.d2 * q7
            - 2.0 * p.d_sz * p.d2 * p.d2 * y[13])
            / p.i_fx;
        dy
    }
}

impl ODE<f64, [f64; 14]> for PeerBogie {
    fn diff(&self, _t: f64, y: &[f64; 14], dydt: &mut [f64; 14]) {
        *dydt = self.f(y);
    }
}
