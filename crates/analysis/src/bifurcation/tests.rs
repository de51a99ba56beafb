//! Tests of the classification and branch switching on systems with known answers.

use super::*;
use crate::continuation::Stop;
use hunting_models::ParamError;

/// A period doubling with a known answer: a circle of radius `R` rotating at unit angular
/// speed, with the transverse coordinates `(u, v) = (rho - R, z)` turned by half the angle
/// along the orbit (a Moebius band): in the frame `(a, b) = Rot(-theta/2) (u, v)`,
/// `a' = lambda a - a^3`, `b' = -b`. After one turn `Rot(pi) = -I`, so the base orbit
/// `rho = R, z = 0` (period `2 pi`) has the multipliers `-exp(2 pi lambda)` and
/// `-exp(-2 pi)`: a period doubling at `lambda = 0` exactly, onto the orbit `a = sqrt(lambda),
/// b = 0` of period `4 pi` with multipliers `exp(-8 pi lambda)` and `exp(-4 pi)`.
#[derive(Debug, Clone)]
struct Moebius {
    lambda: f64,
}

const R: f64 = 1.0;

impl System<3> for Moebius {
    fn rhs(&self, _t: f64, x: &[f64; 3], dx: &mut [f64; 3]) {
        let rho = x[0].hypot(x[1]);
        let (ct, st) = (x[0] / rho, x[1] / rho);
        let (c2, s2, cs) = (0.5 * (1.0 + ct), 0.5 * (1.0 - ct), 0.5 * st);
        let (u, v) = (rho - R, x[2]);
        let l = self.lambda;
        let a2 = c2 * u * u + 2.0 * cs * u * v + s2 * v * v;
        let (ac, as_) = (c2 * u + cs * v, cs * u + s2 * v);
        let du = (l * c2 - s2) * u + (l + 1.0) * cs * v - a2 * ac - 0.5 * v;
        let dv = (l + 1.0) * cs * u + (l * s2 - c2) * v - a2 * as_ + 0.5 * u;
        dx[0] = du * ct - rho * st;
        dx[1] = du * st + rho * ct;
        dx[2] = dv;
    }

    /// Central differences with a step on the scale of the orbit (the default forward
    /// difference scales its step with |x_j|, which is zero for z on the orbit).
    fn jacobian(&self, t: f64, x: &[f64; 3], jac: &mut [[f64; 3]; 3]) {
        let h = 1e-5;
        for j in 0..3 {
            let (mut xp, mut xm) = (*x, *x);
            xp[j] += h;
            xm[j] -= h;
            let (mut fp, mut fm) = ([0.0; 3], [0.0; 3]);
            self.rhs(t, &xp, &mut fp);
            self.rhs(t, &xm, &mut fm);
            for i in 0..3 {
                jac[i][j] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
    }
}

impl Parametric for Moebius {
    fn parameter_names(&self) -> &'static [&'static str] {
        &["lambda"]
    }
    fn get(&self, name: &str) -> Result<f64, ParamError> {
        match name {
            "lambda" => Ok(self.lambda),
            _ => Err(ParamError::UnknownName {
                name: name.into(),
                valid: "lambda".into(),
            }),
        }
    }
    fn set(&mut self, name: &str, v: f64) -> Result<(), ParamError> {
        match name {
            "lambda" => {
                self.lambda = v;
                Ok(())
            }
            _ => Err(ParamError::UnknownName {
                name: name.into(),
                valid: "lambda".into(),
            }),
        }
    }
}

#[test]
fn period_doubling_located_and_switched() {
    let two_pi = 2.0 * std::f64::consts::PI;
    let sys = Moebius { lambda: -0.05 };
    let x0 = [R, 0.0, 0.0];
    for segments in [1, 3] {
        let mut prob = PeriodicProblem::<_, 3, 12>::new(
            sys.clone(),
            "lambda",
            &x0,
            two_pi,
            segments,
            None,
            Integration::default(),
        )
        .unwrap();
        // Scales: the orbit has size R in x, y; z is zero on it: give it the scale 0.1.
        let prof = crate::periodic::Profile::from_sizes(vec![R, R, 0.1], vec![-R, -R, -0.1]);
        prob.set_scales(&prof, two_pi);
        let u0 = prob.initial_guess(&x0, two_pi).unwrap();
        let n = u0.len();
        let mut normal = vec![0.0; n + 1];
        normal[n] = 1.0;
        let settings = Settings {
            p_min: -0.06,
            p_max: 0.05,
            ds: 0.01,
            ds_max: 0.02,
            locate_tol: 1e-9,
            ..Settings::default()
        };
        let mut c = Continuation::new(prob, settings);
        let first = c.first_point(&u0, -0.05, &normal, &normal).unwrap();
        let m = &first.info.multipliers;
        assert!((m[0].re + (-0.05 * two_pi).exp()).abs() < 1e-8, "{m:?}");
        assert!((m[1].re + (-two_pi).exp()).abs() < 1e-8, "{m:?}");
        let br = c.follow(first);
        assert!(matches!(br.stop, Stop::ParameterBound), "{:?}", br.stop);
        let sps = classify(&br, false, |_, _| None);
        assert_eq!(sps.len(), 1, "{sps:?}");
        let pd = &sps[0];
        assert_eq!(pd.kind, Kind::PeriodDoubling);
        assert!(pd.value.abs() < 1e-8, "PD at lambda = {}", pd.value);
        assert!((pd.multiplier.unwrap().re + 1.0).abs() < 1e-6);

        // Switch onto the doubled orbit and follow it.
        let start = switch_branch(
            &mut c.problem,
            pd,
            0.02,
            Settings {
                p_min: -0.01,
                ..settings
            },
        )
        .unwrap();
        let mut eng = start.engine;
        let br2 = eng.follow(start.first);
        assert!(matches!(br2.stop, Stop::ParameterBound), "{:?}", br2.stop);
        assert!(br2.points.len() > 3);
        for pt in br2.points.iter().filter(|p| p.p > 1e-3) {
            let l = pt.p;
            assert!(
                (pt.info.period - 2.0 * two_pi).abs() < 1e-8,
                "T = {}",
                pt.info.period
            );
            // The doubled orbit has |rho - R| = sqrt(lambda) where z = 0, in the plane z = 0.
            let want = [(-4.0 * two_pi * l).exp(), (-2.0 * two_pi).exp()];
            for (g, w) in pt.info.multipliers.iter().zip(want) {
                assert!(
                    (g.re - w).abs() < 1e-7 && g.im.abs() < 1e-7,
                    "lambda {l}: {g:?} vs {w}"
                );
            }
            assert!(pt.info.trivial_error < 1e-7);
            assert!(pt.info.stable);
        }
    }
}
