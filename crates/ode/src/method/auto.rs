//! Automatic switching between an explicit and a stiff method, in the spirit of LSODA
//! (Petzold, *SIAM J. Sci. Stat. Comput.* 4 (1983) 136-148): [`Verner65`] while the problem
//! is non-stiff, the Rosenbrock method [`Rodas4`] while it is stiff, decided after every
//! accepted step by Hairer's stiffness test (Hairer & Wanner, *Solving ODEs II*, IV.2) in one
//! direction and a bound on `h rho(J)` from the Rosenbrock Jacobian in the other. The
//! criteria and thresholds, and the tests that support them, are documented on [`Auto`].
//! Like [`Rodas4`], [`Auto`] requires the system's analytic Jacobian
//! ([`crate::System::has_analytic_jacobian`]).

use super::{AttemptResult, Evaluations, Family, Method, Rodas4, StepRequest, Verner65};
use crate::System;

/// Consecutive qualifying accepted steps before a switch (both directions).
pub const N_SWITCH: u32 = 15;
/// Consecutive non-stiff steps that cancel the explicit mode's stiff count (Hairer's 6).
pub const N_FORGIVE: u32 = 6;
/// Fraction of the explicit stability boundary above which an explicit step counts as stiff.
pub const TO_STIFF_FRACTION: f64 = 0.7;
/// Fraction of the explicit stability boundary below which a stiff step counts as non-stiff.
pub const TO_EXPLICIT_FRACTION: f64 = 0.5;

/// The switching thresholds; [`SwitchPolicy::default`] holds the documented values
/// ([`N_SWITCH`], [`N_FORGIVE`], [`TO_STIFF_FRACTION`], [`TO_EXPLICIT_FRACTION`]). Keep
/// `to_explicit < to_stiff`, or the modes may alternate every `n_switch` steps.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SwitchPolicy {
    /// Qualifying accepted steps before a switch.
    pub n_switch: u32,
    /// Consecutive non-stiff explicit steps that cancel the stiff count.
    pub n_forgive: u32,
    /// Explicit -> stiff above `to_stiff * beta_R` (fraction of the stability boundary).
    pub to_stiff: f64,
    /// Stiff -> explicit below `to_explicit * beta_R`.
    pub to_explicit: f64,
}

impl Default for SwitchPolicy {
    fn default() -> Self {
        Self {
            n_switch: N_SWITCH,
            n_forgive: N_FORGIVE,
            to_stiff: TO_STIFF_FRACTION,
            to_explicit: TO_EXPLICIT_FRACTION,
        }
    }
}

/// LSODA-like automatic stiff/non-stiff method: [`Verner65`] and [`Rodas4`], switched by
/// stiffness detection after every accepted step.
///
/// Notation: `beta_R = 4.0648` is the explicit method's stability boundary on the negative
/// real axis ([`Verner65::STABILITY_BOUNDARY`], `R(-beta_R) = -1`), `rho` the spectral radius
/// of the Jacobian. Defaults of `SwitchPolicy` (see [`Auto::with_policy`]):
///
/// **Explicit -> stiff** (Hairer's test of DOPRI5/DOP853, *Solving ODEs II*, IV.2): the
/// explicit method estimates `h rho` from its two stages at `c = 1`
/// ([`Method::stiffness_estimate`]). An accepted step counts as *stiff* when the estimate
/// exceeds `to_stiff = 0.7` of `beta_R` (`h rho > 2.85`): the step is held by stability,
/// not accuracy. After `n_switch = 15` stiff steps the stiff method takes over; as in
/// Hairer's codes the stiff count is cancelled only by `n_forgive = 6` consecutive non-stiff
/// steps, because a controller working at the stability limit oscillates around it.
///
/// The fraction is lower than Hairer's for DOPRI5 (3.25 against its boundary 3.3) because
/// the controlled DVERK steps on a stiff problem hold `h rho` between about `3.2` and
/// `beta_R`, not at `beta_R`: measured on `x' = lambda (x - cos t) - sin t` (test
/// `explicit_controller_holds_h_rho_above_the_switch_threshold`), `h rho ~ 4.04-4.06` while
/// `rtol lambda^2 >= 10` and `~3.23` at `rtol lambda^2 = 1`, where the embedded order-5
/// formula's stability function reaches `R^(-3.19) = 1`. At tighter tolerances the stiff
/// components' error (order reduction) limits the explicit step first and `h rho` drops
/// (`2.23` at `rtol lambda^2 = 1e-1`, `1.56` at `1e-2`): the test does not fire there, where
/// neither method has a clear advantage per step (RODAS: 6 right-hand sides, a Jacobian and
/// an LU per step; Verner65: 8 right-hand sides).
///
/// **Stiff -> explicit**: after each accepted stiff step, `h rho` is bounded above with the
/// Jacobian the Rosenbrock step already has, `rho(J) <= ||J^16||_inf^(1/16)` (four rescaled
/// squarings, [`crate::linalg::spectral_radius_bound`]: an upper bound, so the test errs
/// towards staying stiff, and far tighter than `||J||_inf` for strongly non-normal Jacobians;
/// for the variational equations of an `n`-dimensional system, [`System::block_triangular`],
/// on the base system's `n x n` Jacobian, whose spectrum is that of `J`:
/// [`Rodas4::spectral_radius_estimate`]). When it stays below `to_explicit = 0.5` of `beta_R` (`h rho < 2.03`) on `n_switch = 15`
/// consecutive accepted steps (any step above resets the count), the explicit method would be
/// stable at the step size accuracy already allows, with a margin (its error estimate
/// amplifies a stiff component by `|R - R^| = 0.06` there, `0.53` at the other threshold),
/// and is cheaper per step: it takes over. The gap between the thresholds and the counts make
/// the switching hysteretic.
///
/// Both tests look at real eigenvalues, the wheelset's stiff case (creep damping at low
/// speed). On the imaginary axis DVERK is stable only up to `h rho ~ 1.3`; there the back
/// switch does not guarantee stability and the explicit controller simply takes smaller steps.
///
/// The step size is handed over unchanged; [`Method::error_exponent`], the dense output and
/// [`Method::family`] refer to the method that made the last attempt, [`Auto::mode`] to the
/// one that makes the next. Evaluation counts are the sums of both methods'.
#[derive(Debug, Clone)]
pub struct Auto<const N: usize> {
    explicit: Verner65<N>,
    stiff: Rodas4<N>,
    policy: SwitchPolicy,
    mode: Family,
    last: Family,
    switches: u64,
    explicit_steps: u64,
    stiff_steps: u64,
    stiff_count: u32,
    nonstiff_count: u32,
    calm_count: u32,
}

impl<const N: usize> Default for Auto<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Auto<N> {
    /// Starts in the explicit mode, for non-autonomous systems.
    pub fn new() -> Self {
        Self {
            explicit: Verner65::default(),
            stiff: Rodas4::new(),
            policy: SwitchPolicy::default(),
            mode: Family::Explicit,
            last: Family::Explicit,
            switches: 0,
            explicit_steps: 0,
            stiff_steps: 0,
            stiff_count: 0,
            nonstiff_count: 0,
            calm_count: 0,
        }
    }

    /// Declares the system autonomous, which saves the stiff method's numerical `df/dt`
    /// (see [`Rodas4::with_autonomous`]).
    pub fn with_autonomous(mut self, autonomous: bool) -> Self {
        self.stiff = self.stiff.with_autonomous(autonomous);
        self
    }

    /// Replaces the switching thresholds.
    pub fn with_policy(mut self, policy: SwitchPolicy) -> Self {
        self.policy = policy;
        self
    }

    /// The switching thresholds in use.
    pub fn policy(&self) -> SwitchPolicy {
        self.policy
    }

    /// Chooses the mode of the first step (explicit by default).
    pub fn with_mode(mut self, mode: Family) -> Self {
        self.mode = mode;
        self.last = mode;
        self
    }

    /// The mode that makes the next attempt.
    pub fn mode(&self) -> Family {
        self.mode
    }

    /// Number of mode switches so far.
    pub fn switches(&self) -> u64 {
        self.switches
    }

    /// Accepted steps taken in the given mode.
    pub fn steps_in(&self, family: Family) -> u64 {
        match family {
            Family::Explicit => self.explicit_steps,
            Family::Stiff => self.stiff_steps,
        }
    }

    /// The explicit method.
    pub fn explicit_method(&self) -> &Verner65<N> {
        &self.explicit
    }

    /// The stiff method.
    pub fn stiff_method(&self) -> &Rodas4<N> {
        &self.stiff
    }

    /// Stability boundary `beta_R` of the explicit method on the negative real axis.
    fn boundary() -> f64 {
        Verner65::<N>::STABILITY_BOUNDARY
    }

    fn switch_to(&mut self, mode: Family) {
        self.mode = mode;
        self.switches += 1;
        self.stiff_count = 0;
        self.nonstiff_count = 0;
        self.calm_count = 0;
        match mode {
            Family::Explicit => self.explicit.reset(),
            Family::Stiff => self.stiff.reset(),
        }
    }
}

impl<const N: usize> Method<N> for Auto<N> {
    fn name(&self) -> &'static str {
        "auto"
    }

    /// The exponent of the method that made the last attempt (the one whose error the driver
    /// is about to use).
    fn error_exponent(&self) -> f64 {
        match self.last {
            Family::Explicit => self.explicit.error_exponent(),
            Family::Stiff => self.stiff.error_exponent(),
        }
    }

    fn attempt<S: System<N>>(&mut self, sys: &S, at: &StepRequest<'_, N>) -> AttemptResult<N> {
        self.last = self.mode;
        match self.mode {
            Family::Explicit => self.explicit.attempt(sys, at),
            Family::Stiff => self.stiff.attempt(sys, at),
        }
    }

    fn prepare_dense<S: System<N>>(&mut self, sys: &S) {
        match self.last {
            Family::Explicit => self.explicit.prepare_dense(sys),
            Family::Stiff => self.stiff.prepare_dense(sys),
        }
    }

    fn dense(&self, theta: f64, out: &mut [f64; N]) {
        match self.last {
            Family::Explicit => self.explicit.dense(theta, out),
            Family::Stiff => self.stiff.dense(theta, out),
        }
    }

    fn dense_component(&self, theta: f64, k: usize) -> f64 {
        match self.last {
            Family::Explicit => self.explicit.dense_component(theta, k),
            Family::Stiff => self.stiff.dense_component(theta, k),
        }
    }

    fn dense_order(&self) -> usize {
        match self.last {
            Family::Explicit => self.explicit.dense_order(),
            Family::Stiff => self.stiff.dense_order(),
        }
    }

    fn stiffness_estimate(&self) -> Option<f64> {
        match self.last {
            Family::Explicit => self.explicit.stiffness_estimate(),
            Family::Stiff => self.stiff.stiffness_estimate(),
        }
    }

    /// Passes the acceptance on, counts the step and applies the switching tests.
    fn accepted(&mut self) {
        let boundary = Self::boundary();
        let p = self.policy;
        match self.last {
            Family::Explicit => {
                self.explicit.accepted();
                self.explicit_steps += 1;
                if self.mode != Family::Explicit {
                    return;
                }
                let stiff = self
                    .explicit
                    .stiffness_estimate()
                    .is_some_and(|hr| hr > p.to_stiff * boundary);
                if stiff {
                    self.nonstiff_count = 0;
                    self.stiff_count += 1;
                    if self.stiff_count >= p.n_switch {
                        self.switch_to(Family::Stiff);
                    }
                } else {
                    self.nonstiff_count += 1;
                    if self.nonstiff_count >= p.n_forgive {
                        self.stiff_count = 0;
                    }
                }
            }
            Family::Stiff => {
                self.stiff.accepted();
                self.stiff_steps += 1;
                if self.mode != Family::Stiff {
                    return;
                }
                let calm = self
                    .stiff
                    .stiffness_estimate()
                    .is_some_and(|hr| hr < p.to_explicit * boundary);
                if calm {
                    self.calm_count += 1;
                    if self.calm_count >= p.n_switch {
                        self.switch_to(Family::Explicit);
                    }
                } else {
                    self.calm_count = 0;
                }
            }
        }
    }

    /// Resets both methods and the switching counters; the mode is kept (a restart at a kink
    /// does not change how stiff the problem is).
    fn reset(&mut self) {
        self.explicit.reset();
        self.stiff.reset();
        self.stiff_count = 0;
        self.nonstiff_count = 0;
        self.calm_count = 0;
    }

    /// The stiff mode is [`Rodas4`], which needs it.
    fn requires_analytic_jacobian(&self) -> bool {
        true
    }

    fn family(&self) -> Family {
        self.last
    }

    fn switches(&self) -> u64 {
        self.switches
    }

    fn evaluations(&self) -> Evaluations {
        let (a, b) = (self.explicit.evaluations(), self.stiff.evaluations());
        Evaluations {
            rhs: a.rhs + b.rhs,
            jacobian: a.jacobian + b.jacobian,
            lu: a.lu + b.lu,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Tolerances;

    /// `x' = lambda(t) (x - cos t) - sin t`, solution `cos t` for every `lambda(t)`:
    /// `lambda = -1` on `[0, 1]`, a smooth (log-scale smoothstep) ramp to `-1e4` on `[1, 2]`,
    /// `-1e4` on `[2, 3]`, a ramp back on `[3, 4]`, `-1` after.
    struct Ramp;
    impl Ramp {
        fn lambda(t: f64) -> f64 {
            let smooth = |s: f64| {
                let s = s.clamp(0.0, 1.0);
                s * s * (3.0 - 2.0 * s)
            };
            let up = smooth(t - 1.0) - smooth(t - 3.0);
            -(10f64).powf(4.0 * up)
        }
    }
    impl System<1> for Ramp {
        fn rhs(&self, t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
            dx[0] = Self::lambda(t) * (x[0] - t.cos()) - t.sin();
        }
        fn jacobian(&self, t: f64, _x: &[f64; 1], j: &mut [[f64; 1]; 1]) {
            j[0][0] = Self::lambda(t);
        }
    }

    /// Prothero-Robinson `x' = lambda (x - cos t) - sin t`.
    struct ProtheroRobinson(f64);
    impl System<1> for ProtheroRobinson {
        fn rhs(&self, t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
            dx[0] = self.0 * (x[0] - t.cos()) - t.sin();
        }
    }

    /// Harmonic oscillator `x'' = -x`.
    struct Harmonic;
    impl System<2> for Harmonic {
        fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
            *dx = [x[1], -x[0]];
        }
        fn jacobian(&self, _t: f64, _x: &[f64; 2], j: &mut [[f64; 2]; 2]) {
            *j = [[0.0, 1.0], [-1.0, 0.0]];
        }
    }

    struct Run<const N: usize> {
        x: [f64; N],
        accepted: u64,
        /// `(t, h rho estimate)` of every accepted step.
        estimates: Vec<(f64, f64)>,
        /// `(t, new mode)` at every switch.
        switch_times: Vec<(f64, Family)>,
    }

    /// Test-only controller: accept if `err <= 1`,
    /// `h *= clamp(0.9 err^(-1/q), 0.2, 5)`.
    fn drive<M: Method<N>, S: System<N>, const N: usize>(
        m: &mut M,
        sys: &S,
        x0: [f64; N],
        t_end: f64,
        tol: &Tolerances,
        mode: impl Fn(&M) -> Option<Family>,
    ) -> Run<N> {
        let (mut t, mut x, mut h) = (0.0, x0, 1e-4_f64);
        let mut fx = [0.0; N];
        sys.rhs(t, &x, &mut fx);
        let mut run = Run {
            x,
            accepted: 0,
            estimates: Vec::new(),
            switch_times: Vec::new(),
        };
        let mut current = mode(m);
        while t < t_end {
            h = h.min(t_end - t);
            let (err, q) = match m.attempt(sys, &StepRequest::new(t, &x, &fx, h, tol)) {
                Ok(a) => {
                    let q = m.error_exponent();
                    if a.error <= 1.0 {
                        t += h;
                        x = a.x1;
                        fx = a.f1;
                        if let Some(e) = m.stiffness_estimate() {
                            run.estimates.push((t, e));
                        }
                        m.accepted();
                        run.accepted += 1;
                        let now = mode(m);
                        if now != current {
                            run.switch_times.push((t, now.unwrap()));
                            current = now;
                        }
                    }
                    (a.error, q)
                }
                Err(_) => (1e10, 1.0),
            };
            h *= (0.9 * err.powf(-1.0 / q)).clamp(0.2, 5.0);
            assert!(run.accepted < 1_000_000 && h > 1e-14, "stuck at t = {t}");
        }
        run.x = x;
        run
    }

    #[test]
    fn switches_into_the_stiff_mode_and_back() {
        for rtol in [1e-5, 1e-8] {
            let tol = Tolerances::new(rtol, rtol);
            let t_end = 8.0;
            let mut auto = Auto::new();
            let run = drive(&mut auto, &Ramp, [1.0], t_end, &tol, |m| Some(m.mode()));
            let err = (run.x[0] - t_end.cos()).abs();
            let (ne, ns) = (
                auto.steps_in(Family::Explicit),
                auto.steps_in(Family::Stiff),
            );
            eprintln!(
                "auto rtol {rtol:e}: switches {:?}, {ne} explicit + {ns} stiff steps, \
                 error {err:e}, {:?}",
                run.switch_times,
                auto.evaluations()
            );
            assert_eq!(auto.switches(), 2, "{:?}", run.switch_times);
            let (t1, m1) = run.switch_times[0];
            let (t2, m2) = run.switch_times[1];
            assert_eq!((m1, m2), (Family::Stiff, Family::Explicit));
            // Into stiff mode while lambda ramps up or sits at -1e4, back once it has come
            // down.
            assert!((1.0..3.0).contains(&t1), "switch to stiff at {t1}");
            assert!((3.0..t_end).contains(&t2), "switch to explicit at {t2}");
            assert_eq!(auto.mode(), Family::Explicit);
            assert_eq!(ne + ns, run.accepted);
            assert!(ne > 0 && ns >= N_SWITCH as u64);
            assert!(err < 100.0 * rtol, "error {err:e}");

            // The explicit method alone is held at h ~ 3.2 / 1e4 over the stiff stretch
            // (measured: 3384 and 4376 steps against 76 and 906 for Auto).
            let mut alone = Verner65::default();
            let run_alone = drive(&mut alone, &Ramp, [1.0], t_end, &tol, |_| None);
            eprintln!("verner65 alone: {} steps", run_alone.accepted);
            assert!(
                run_alone.accepted > 3 * run.accepted,
                "{} vs {}",
                run_alone.accepted,
                run.accepted
            );
        }
    }

    #[test]
    fn explicit_controller_holds_h_rho_above_the_switch_threshold() {
        // The premise of TO_STIFF_FRACTION: where the explicit steps on a stiff problem are
        // held by stability (rtol lambda^2 >= 1), the controlled h rho sits between
        // 0.7 beta_R and beta_R; at tighter tolerances (order reduction) it drops below the
        // threshold, as documented on `Auto`.
        let beta = Verner65::<1>::STABILITY_BOUNDARY;
        let cases = [
            (-1e4, 1e-4, true),
            (-1e4, 1e-7, true),
            (-1e4, 1e-8, true),
            (-1e5, 1e-10, true),
            (-1e4, 1e-10, false),
            (-1e5, 1e-12, false),
        ];
        for (lam, rtol, stability_held) in cases {
            let tol = Tolerances::new(rtol, rtol);
            let mut m = Verner65::default();
            let run = drive(&mut m, &ProtheroRobinson(lam), [1.0], 0.5, &tol, |_| None);
            let mut late: Vec<f64> = run
                .estimates
                .iter()
                .filter(|(t, _)| *t > 0.1)
                .map(|&(_, e)| e)
                .collect();
            late.sort_by(f64::total_cmp);
            let (lo, med) = (late[late.len() / 10], late[late.len() / 2]);
            eprintln!("lambda {lam:e} rtol {rtol:e}: h rho 10% quantile {lo:.3}, median {med:.3}");
            if stability_held {
                assert!(
                    lo > TO_STIFF_FRACTION * beta && med < 1.01 * beta,
                    "{lo} {med}"
                );
            } else {
                assert!(med < TO_EXPLICIT_FRACTION * beta, "{lo} {med}");
            }
        }
    }

    #[test]
    fn stays_explicit_on_a_non_stiff_problem() {
        for rtol in [1e-1, 1e-2, 1e-3, 1e-6, 1e-10] {
            let tol = Tolerances::new(rtol, rtol);
            let t_end = 30.0;
            let mut auto = Auto::new();
            let run = drive(&mut auto, &Harmonic, [1.0, 0.0], t_end, &tol, |m| {
                Some(m.mode())
            });
            // Accuracy-limited: h rho stays below the stiff threshold (measured maxima 2.53,
            // 1.73, 1.21, 0.38, 0.083 for these tolerances).
            let max_est = run.estimates.iter().map(|e| e.1).fold(0.0, f64::max);
            assert!(max_est < TO_STIFF_FRACTION * Verner65::<2>::STABILITY_BOUNDARY);
            assert_eq!(auto.switches(), 0, "rtol {rtol:e}");
            assert_eq!(auto.steps_in(Family::Stiff), 0);
            assert_eq!(auto.steps_in(Family::Explicit), run.accepted);
            assert_eq!(auto.evaluations().jacobian, 0);
            assert!((run.x[0] - t_end.cos()).abs() < 1e3 * rtol);
        }
    }

    #[test]
    fn starting_stiff_on_a_non_stiff_problem_switches_to_explicit() {
        let tol = Tolerances::new(1e-8, 1e-10);
        let mut auto = Auto::new().with_autonomous(true).with_mode(Family::Stiff);
        let run = drive(&mut auto, &Harmonic, [1.0, 0.0], 30.0, &tol, |m| {
            Some(m.mode())
        });
        assert_eq!(auto.switches(), 1);
        assert_eq!(auto.steps_in(Family::Stiff), N_SWITCH as u64);
        assert_eq!(run.switch_times[0].1, Family::Explicit);
    }
}
