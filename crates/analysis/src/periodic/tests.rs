//! Tests of the shooting problem on systems with periodic orbits known in closed form.

use super::*;
use crate::continuation::{Continuation, Settings, Stop};
use hunting_models::ParamError;

/// Hopf normal form with a third, decoupled stable direction:
/// `x' = mu x - w y - x r^2`, `y' = w x + mu y - y r^2`, `z' = -z`. For `mu > 0` the circle
/// `r = sqrt(mu)` of period `2 pi / w` is stable, with multipliers `exp(-2 mu T)` (radial)
/// and `exp(-T)` (z). The field is odd, and the circle satisfies `x(t + T/2) = -x(t)`.
#[derive(Debug, Clone)]
pub(crate) struct HopfNormalForm {
    pub mu: f64,
    pub w: f64,
}

impl System<3> for HopfNormalForm {
    fn rhs(&self, _t: f64, x: &[f64; 3], dx: &mut [f64; 3]) {
        let r2 = x[0] * x[0] + x[1] * x[1];
        dx[0] = self.mu * x[0] - self.w * x[1] - x[0] * r2;
        dx[1] = self.w * x[0] + self.mu * x[1] - x[1] * r2;
        dx[2] = -x[2];
    }
    fn jacobian(&self, _t: f64, x: &[f64; 3], j: &mut [[f64; 3]; 3]) {
        let (a, b) = (x[0], x[1]);
        let r2 = a * a + b * b;
        *j = [
            [self.mu - r2 - 2.0 * a * a, -self.w - 2.0 * a * b, 0.0],
            [self.w - 2.0 * a * b, self.mu - r2 - 2.0 * b * b, 0.0],
            [0.0, 0.0, -1.0],
        ];
    }
}

impl Parametric for HopfNormalForm {
    fn parameter_names(&self) -> &'static [&'static str] {
        &["mu"]
    }
    fn get(&self, name: &str) -> Result<f64, ParamError> {
        match name {
            "mu" => Ok(self.mu),
            _ => Err(ParamError::UnknownName {
                name: name.to_string(),
                valid: "mu".into(),
            }),
        }
    }
    fn set(&mut self, name: &str, v: f64) -> Result<(), ParamError> {
        match name {
            "mu" => {
                self.mu = v;
                Ok(())
            }
            _ => Err(ParamError::UnknownName {
                name: name.to_string(),
                valid: "mu".into(),
            }),
        }
    }
}

fn minus_identity<const N: usize>() -> [[f64; N]; N] {
    matrix_of(|x: &[f64; N]| x.map(|v| -v))
}

fn solve_at(mu: f64, segments: usize, symmetric: bool) -> crate::continuation::Point<OrbitInfo> {
    let sys = HopfNormalForm { mu, w: 2.0 };
    let x0 = [0.8 * mu.sqrt(), 0.1, 0.05];
    let sym = symmetric.then(minus_identity::<3>);
    let prob = PeriodicProblem::<_, 3, 12>::new(
        sys,
        "mu",
        &x0,
        3.0,
        segments,
        sym,
        Integration::default(),
    )
    .unwrap();
    let u0 = prob.initial_guess(&x0, 3.0).unwrap();
    let n = u0.len();
    let mut normal = vec![0.0; n + 1];
    normal[n] = 1.0;
    let mut c = Continuation::new(prob, Settings::default());
    c.first_point(&u0, mu, &normal, &normal).unwrap()
}

#[test]
fn hopf_normal_form_orbit_and_multipliers() {
    let mu = 0.3;
    let period = std::f64::consts::PI;
    for (segments, symmetric) in [(1, false), (4, false), (1, true), (3, true)] {
        let pt = solve_at(mu, segments, symmetric);
        let info = &pt.info;
        assert!(
            (info.period - period).abs() < 1e-9,
            "{segments} {symmetric}: T = {}",
            info.period
        );
        let r = info.x0[0].hypot(info.x0[1]);
        assert!((r - mu.sqrt()).abs() < 1e-9, "r = {r}");
        assert!(info.x0[2].abs() < 1e-9);
        assert!(info.residual < 1e-9, "residual {}", info.residual);
        assert!(info.trivial_error < 1e-8, "trivial {}", info.trivial_error);
        assert!(info.stable);
        let want = [(-2.0 * mu * period).exp(), (-period).exp()];
        assert_eq!(info.multipliers.len(), 2);
        for (got, w) in info.multipliers.iter().zip(want) {
            assert!(
                got.im.abs() < 1e-9 && (got.re - w).abs() < 1e-8 * w.max(1e-3),
                "{got:?} vs {w}"
            );
        }
        if symmetric {
            // S = -I keeps the radial direction and flips z.
            let g = [(-mu * period).exp(), -(-0.5 * period).exp()];
            for (got, w) in info.map_multipliers.iter().zip(g) {
                assert!((got.re - w).abs() < 1e-8, "{got:?} vs {w}");
            }
        }
        assert_eq!(info.profile.maxima.len(), 1);
        assert!((info.profile.max[0] - mu.sqrt()).abs() < 1e-9);
    }
}

#[test]
fn hopf_normal_form_branch_from_the_hopf_point() {
    // Linearisation at 0 with mu = 0: eigenvalues +-2i, -1.
    let sys = HopfNormalForm { mu: 0.0, w: 2.0 };
    let mut jac = [[0.0; 3]; 3];
    sys.jacobian(0.0, &[0.0; 3], &mut jac);
    let amplitude = 1e-3;
    let (a, _b) = hopf_orbit(&jac, 2.0, 0, amplitude);
    assert!((a[0] - amplitude).abs() < 1e-15);
    let period = std::f64::consts::PI;
    let prob = PeriodicProblem::<_, 3, 12>::new(
        sys,
        "mu",
        &a,
        period,
        1,
        Some(minus_identity::<3>()),
        Integration::default(),
    )
    .unwrap();
    let u0 = prob.initial_guess(&a, period).unwrap();
    let n = u0.len();
    let mut normal = vec![0.0; n + 1];
    normal[0] = 1.0;
    let settings = Settings {
        p_min: -1.0,
        p_max: 1.0,
        ds: 0.1,
        ds_max: 0.3,
        ..Settings::default()
    };
    let mut c = Continuation::new(prob, settings);
    let first = c.first_point(&u0, 0.0, &normal, &normal).unwrap();
    // mu = r^2 on the branch: the branch goes to mu > 0 (supercritical).
    assert!(
        (first.p - amplitude * amplitude).abs() < 1e-12,
        "mu = {}",
        first.p
    );
    let br = c.follow(first);
    assert!(matches!(br.stop, Stop::ParameterBound), "{:?}", br.stop);
    assert!(br.points.len() > 10);
    for pt in &br.points {
        let r = pt.info.profile.max[0];
        // A relative residual e fixes mu only to about e / T: absolute bound plus relative.
        assert!(
            (r * r - pt.p).abs() < 1e-10 + 1e-9 * pt.p,
            "mu = {}, r = {r}",
            pt.p
        );
        assert!((pt.info.period - period).abs() < 1e-9);
        assert!(pt.info.trivial_error < 1e-7);
        assert!(pt.info.stable);
    }
    assert!(
        br.special.is_empty(),
        "{:?}",
        br.special.iter().map(|s| s.point.p).collect::<Vec<_>>()
    );
}
