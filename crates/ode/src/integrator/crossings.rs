//! Location of switching-surface crossings (kinks) and user events on an accepted step, and
//! the restart past a surface.
//!
//! ## Switching surfaces
//! After every accepted step each surface `s_i(t, x)` of the system is screened on the cubic
//! Hermite interpolant through `(x0, f0, x1, f1)`. A sign change, or an interior extremum of
//! the sampled values that comes within the step's variation of zero, triggers a search on the
//! method's own dense output: sign changes between samples are bracketed, and interior extrema
//! are refined by golden-section search, so that a grazing pass that enters and leaves the
//! surface within one step (same sign at both ends) is found as two roots (between values of
//! one sign the refinement stops as soon as a curvature bound settles that the extremum keeps
//! that sign). Roots are bracketed to a relative accuracy of `1e-13` in `t`. An affine surface
//! ([`System::surfaces_affine`]) makes an exact cubic along the interpolant, known from four of
//! its values; the screen then first checks the cubic's Bernstein coefficients and skips the
//! sampling where they lie well clear of zero. A coordinate surface `x[k] - level`
//! ([`System::surface_axis`]; likewise an event with [`EventSet::axis`]) is searched on
//! component `k` of the dense output alone, with the same values as on the whole state.
//!
//! When the first crossing lies inside the step, the step is **redone** from its start with
//! the step size that ends on the crossing; the solution is then restarted on the far side of
//! the surface (the right end of the final root bracket), so that every step sees one smooth
//! branch of the vector field, the step-size control never straddles the kink, and the
//! Jacobian used by the variational equations is that of the side the solution is on. The
//! redo costs one attempt per crossing and gives the restart the accuracy of a step rather
//! than that of the long step's dense output, which is of lower order. The redone step ends on
//! the crossing to the accuracy of that dense output, before or after it; where the tangent at
//! its end crosses within `1e-6` of the step (`OVERSHOOT`), the solution restarts just past the
//! crossing on the tangent (`crossing_at_end`: the tangent departs from the solution by
//! `tau^2 |x''| / 2` over the time `tau` to the crossing), without the redone step's own dense
//! output; otherwise that is searched, slightly past its end too.
//!
//! When the system continues its smooth pieces beyond the surfaces
//! ([`System::continues_pieces`]), every stage of a step is evaluated on the piece of the
//! step's start ([`System::rhs_in_mode`]), so a step that runs past a surface integrates a
//! smooth vector field, its error estimate knows nothing of the kink, and it is accepted or
//! rejected on its merits; its dense output, the solution up to the first crossing, locates
//! the crossing, and the redone step (on the same piece, shorter, so accepted) ends there. This
//! is the classical switching-function treatment of discontinuous right-hand sides (Hairer,
//! Norsett & Wanner, *Solving ODEs I*, II.6): no attempt is rejected because of a kink.
//! Otherwise a rejected attempt that straddles a kink is retried up to the kink of its cubic
//! Hermite interpolant, and a kink reached within a time too short for a step is crossed by an
//! Euler step just past it (`snap_across`).
//!
//! ## Events
//! User event functions ([`EventSet`]) are screened and located the same way (affine ones, such
//! as a [`crate::Section`], on their cubic) on the final dense output of each accepted step,
//! after the kink handling; every crossing in the requested direction is passed to the
//! caller's callback in time order, and a terminal one ends the step there.

use super::StepEnd;
use super::SurfaceRecord;
use super::roots::{
    Hermite, affine_cubic, affine_may_cross, extremum_near_zero, may_cross, min_max, search,
};
use super::{EventKind, EventRecord, Integrator, IntegratorError, OVERSHOOT, Restart, SAMPLES};
use crate::System;
use crate::events::EventSet;
use crate::method::Method;

impl<S: System<N>, M: Method<N>, const N: usize> Integrator<S, M, N> {
    /// Ends the accepted step `end` from `(t0, x0)` to `x1` (`f0`, `f1` the field there) on
    /// the first crossing of a switching surface: the step is redone with the step size that
    /// ends there (`x1`, `f1` and `end.h` become its), and `end` says where the solution
    /// restarts past it (`theta_end`, `crossing`, `end_crossing`). Unchanged where no surface
    /// is crossed.
    #[inline(always)]
    pub(super) fn end_on_first_crossing(
        &mut self,
        t0: f64,
        (x0, f0): (&[f64; N], &[f64; N]),
        (x1, f1): (&mut [f64; N], &mut [f64; N]),
        t_end: f64,
        end: &mut StepEnd,
    ) -> Result<(), IntegratorError> {
        let h = end.h;
        // Look slightly past the end too: a step that ends a hair before a surface must
        // not leave the next step to start on the near side of it.
        let reach = if end.reaches_end {
            1.0
        } else {
            1.0 + OVERSHOOT
        };
        let step = Hermite { h, x0, f0, x1, f1 };
        let Some((i, theta, far, rising)) = self.first_surface_crossing_within(t0, &step, reach)
        else {
            return Ok(());
        };
        let negligible = 1e-10 * h + 1e3 * f64::EPSILON * t0.abs();
        if theta * h <= negligible || (1.0 - theta) * h <= negligible {
            // At the very start or end of the step: restart just past it.
            end.theta_end = far;
            end.crossing = Some((i, rising));
            return Ok(());
        }
        let mut h_redo = theta * h;
        self.stats.redone += 1;
        let mut short = false;
        let (rx1, rf1, rerr) = self.attempt_until_accepted(&mut h_redo, &mut short, t_end)?;
        *x1 = rx1;
        *f1 = rf1;
        end.h_next = end
            .h_next
            .min(self.next_step_size(h_redo, rerr, false).max(h_redo));
        end.h = h_redo;
        end.reaches_end = false;
        let h = h_redo;
        // The redone step ends on the crossing up to the accuracy of the first estimate:
        // where the tangent at its end crosses within OVERSHOOT of the step, take the
        // crossing from there. Otherwise look slightly past its end (the dense output
        // extrapolates accurately over such a fraction of a step) so that the restart is on
        // the far side.
        if let Some(tau) = self.crossing_at_end(i, rising, t0 + h, h, x1, f1) {
            end.crossing = Some((i, rising));
            end.end_crossing = Some(tau);
            end.theta_end = 1.0 + tau / h;
        } else if let Some((j, _, far, rising)) =
            self.first_surface_crossing_within(t0, &Hermite { h, x0, f0, x1, f1 }, 1.0 + OVERSHOOT)
        {
            end.theta_end = far;
            end.crossing = Some((j, rising));
        }
        Ok(())
    }

    /// Locates the user events on the final step `end` from `(t0, x0)` to `x1` (`f0`, `f1` the
    /// field there), up to `end.theta_end`, and passes them to `on_event` in time order; the first terminal
    /// one truncates the step there (and cancels a restart on a surface beyond it) and is
    /// returned.
    #[inline(always)]
    pub(super) fn locate_user_events<E: EventSet<N>, F: FnMut(&EventRecord<N, E::Event>)>(
        &mut self,
        t0: f64,
        (x0, f0): (&[f64; N], &[f64; N]),
        (x1, f1): (&[f64; N], &[f64; N]),
        events: &E,
        on_event: &mut F,
        end: &mut StepEnd,
    ) -> Option<EventRecord<N, E::Event>> {
        let (h, theta_end) = (end.h, end.theta_end);
        let step = Hermite { h, x0, f0, x1, f1 };
        let mut terminal: Option<EventRecord<N, E::Event>> = None;
        let mut best: Option<(f64, f64, usize, bool)> = None;
        let mut found = [(0.0f64, 0.0f64, 0usize, false); 2 * SAMPLES + 2];
        let mut nfound = 0;
        for i in 0..events.count() {
            let dir = events.direction(i);
            let axis = events.axis(i);
            let g = |it: &mut Self, th: f64| match axis {
                Some((k, level)) => it.dense_theta_component(th, k) - level,
                None => {
                    let x = it.dense_theta(th);
                    events.value(i, t0 + th * h, &x)
                }
            };
            let mut record = |th: f64, far: f64, rising: bool| {
                if nfound < found.len() {
                    found[nfound] = (th, far, i, rising);
                    nfound += 1;
                }
            };
            let value = |th: f64, x: &[f64; N]| events.value(i, t0 + th * h, x);
            let screened = if events.affine(i) {
                affine_may_cross(
                    &affine_cubic(value, x0, x1, &step.tangent_points()),
                    theta_end,
                )
            } else {
                may_cross(|th| value(th, &step.at(th)), theta_end)
            };
            if screened {
                search(self, &g, theta_end, dir, &mut record);
            }
        }
        found[..nfound].sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(th, far, i, rising) in &found[..nfound] {
            if best.is_some() {
                break;
            }
            let x = self.dense_theta(th);
            let rec = EventRecord {
                kind: EventKind::User(events.event(i)),
                t: t0 + th * h,
                x,
                rising,
            };
            on_event(&rec);
            if events.terminal(i) {
                best = Some((th, far, i, rising));
                terminal = Some(rec);
            }
        }
        if let Some((_, far, _, _)) = best {
            end.theta_end = far.min(theta_end);
            end.crossing = None;
            end.end_crossing = None;
        }
        terminal
    }

    /// Where a step restarts that is truncated inside (at `theta_end`, by a crossing or a
    /// terminal event), or that ends on or strictly past the surface it crosses: `(t, x, the
    /// crossing's surface and record)`; `None` when the step ends as usual. A restart on a
    /// surface moves strictly past it (`theta_end` too).
    pub(super) fn restart_in_step(
        &mut self,
        t0: f64,
        h: f64,
        x1: &[f64; N],
        t_end: Option<f64>,
        theta_end: &mut f64,
        crossing: Option<(usize, bool)>,
    ) -> Option<Restart<N>> {
        // A step that ends on the surface it crosses (a redone step can land on it to the
        // last bit) restarts strictly past it too, as a truncated one does.
        let on_surface = *theta_end == 1.0
            && crossing.is_some_and(|(i, rising)| !self.beyond(i, rising, t0 + h, x1));
        if let Some((i, rising)) = crossing
            && (on_surface || *theta_end != 1.0)
        {
            *theta_end = self.strictly_past(i, rising, t0, h, *theta_end);
        }
        if *theta_end == 1.0 && crossing.is_none() {
            return None;
        }
        // At the end (strictly past the surface): `f1`, from the piece of the step's start,
        // is not the field of the far side, so the step restarts there too.
        let (te, xe) = if *theta_end == 1.0 {
            (t_end.unwrap_or(t0 + h), *x1)
        } else {
            (t0 + *theta_end * h, self.dense_theta(*theta_end))
        };
        let at = crossing.map(|(surface, rising)| SurfaceRecord {
            surface,
            t: te,
            x: xe,
            rising,
        });
        Some((te, xe, at))
    }

    /// Moves `theta` forward until the surface `i` has strictly the sign of its far side, so
    /// that the restart state is never exactly on the surface (where the side, and so the
    /// Jacobian the variational equations see, would be ambiguous).
    fn strictly_past(&mut self, i: usize, rising: bool, t0: f64, h: f64, theta: f64) -> f64 {
        let mut th = theta;
        let mut step = 4.0 * f64::EPSILON * (1.0 + (t0 / h).abs());
        for _ in 0..60 {
            let x = self.dense_theta(th);
            if self.beyond(i, rising, t0 + th * h, &x) || th >= 1.0 + OVERSHOOT {
                break;
            }
            th = (th + step).min(1.0 + OVERSHOOT);
            step *= 2.0;
        }
        th
    }

    /// Where the solution restarts after a redone step that ends at `(t1, x1)`,
    /// `f1 = f(t1, x1)`, within [`OVERSHOOT`] of the step `h` before or after the crossing of
    /// surface `i` (in direction `rising`) that it aimed at: the time `tau` from its end, just
    /// past the crossing along the tangent `x1 + tau f1` (the first such `tau` after a secant
    /// root on the tangent, which is exact for an affine surface); `None` where the tangent
    /// does not cross within that reach.
    ///
    /// The tangent departs from the solution by `tau^2 |x''| / 2`. Where the step ends past
    /// the surface (`tau < 0`), it integrated the near side's smooth piece there instead of
    /// the far side's; going back along the tangent to the crossing drops that part. With
    /// `|tau| <= 1e-6 h` the error lies far below the tolerances (under `5e-15 |x''|` for
    /// steps up to 0.1 s).
    fn crossing_at_end(
        &self,
        i: usize,
        rising: bool,
        t1: f64,
        h: f64,
        x1: &[f64; N],
        f1: &[f64; N],
    ) -> Option<f64> {
        let on_tangent = |tau: f64| {
            let mut x = *x1;
            for n in 0..N {
                x[n] += tau * f1[n];
            }
            self.sys.surface(i, t1 + tau, &x)
        };
        let past = |g: f64| if rising { g > 0.0 } else { g < 0.0 };
        let reach = OVERSHOOT * h;
        let (g_back, g1, g_ahead) = (on_tangent(-reach), on_tangent(0.0), on_tangent(reach));
        if past(g_back) || !past(g_ahead) {
            return None;
        }
        // The bracket on the tangent: its far end is past the surface.
        let (lo, glo, hi, ghi) = if past(g1) {
            (-reach, g_back, 0.0, g1)
        } else {
            (0.0, g1, reach, g_ahead)
        };
        let root = (lo - glo * (hi - lo) / (ghi - glo)).clamp(lo, hi);
        // The first representable tau past the root on the far side (doubling the increment).
        let mut extra = 4.0 * f64::EPSILON * (t1.abs() + h);
        let mut tau = root;
        while !past(on_tangent(tau)) {
            tau = (root + extra).min(hi);
            extra *= 2.0;
        }
        Some(tau)
    }

    /// Whether `(t, x)` lies strictly on the far side of surface `i` crossed in direction
    /// `rising`.
    fn beyond(&self, i: usize, rising: bool, t: f64, x: &[f64; N]) -> bool {
        let g = self.sys.surface(i, t, x);
        if rising { g > 0.0 } else { g < 0.0 }
    }

    /// Where the first switching surface is crossed inside a rejected attempt of size `h`,
    /// from the cubic Hermite interpolant through its ends: `(surface, theta, rising)`.
    pub(super) fn straddled_kink(
        &self,
        h: f64,
        x1: &[f64; N],
        f1: &[f64; N],
    ) -> Option<(usize, f64, bool)> {
        // On a continued piece the kink plays no part in the error estimate.
        if !self.opts.locate_surfaces || self.pieces {
            return None;
        }
        let step = Hermite {
            h,
            x0: &self.x,
            f0: &self.fx,
            x1,
            f1,
        };
        self.first_hermite_crossing(self.t, &step, 0.0, 1.0)
            .filter(|&(_, th, _)| th > 0.0 && th < 1.0)
    }

    /// The first sign change of any switching surface along the cubic Hermite polynomial of
    /// the step `step` from `t0` for `theta` in `[from, to]`, sampled and then bisected:
    /// `(surface, theta just past the crossing, rising)`.
    fn first_hermite_crossing(
        &self,
        t0: f64,
        step: &Hermite<'_, N>,
        from: f64,
        to: f64,
    ) -> Option<(usize, f64, bool)> {
        let h = step.h;
        let width = (to - from) / SAMPLES as f64;
        let mut first: Option<(usize, f64, bool)> = None;
        for i in 0..self.sys.surface_count() {
            let g = |th: f64| self.sys.surface(i, t0 + th * h, &step.at(th));
            let mut ga = g(from);
            for k in 1..=SAMPLES {
                let b = from + width * k as f64;
                let gb = g(b);
                if ga * gb < 0.0 {
                    let (mut lo, mut hi) = (b - width, b);
                    for _ in 0..40 {
                        let mid = 0.5 * (lo + hi);
                        if (g(mid) < 0.0) == (ga < 0.0) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    if first.is_none_or(|(_, f, _)| hi < f) {
                        first = Some((i, hi, ga < 0.0));
                    }
                    break;
                }
                ga = gb;
            }
        }
        first
    }

    /// Crosses surface `i`, which the solution reaches within a time too short for a step, by
    /// an Euler step just past it (its error, of order `tau^2 |f'|`, is far below any
    /// tolerance at such `tau`), and records the crossing for the caller.
    pub(super) fn snap_across(
        &mut self,
        i: usize,
        rising: bool,
        tau0: f64,
    ) -> Result<(), IntegratorError> {
        let mut tau = tau0.max(f64::EPSILON * self.t.abs().max(1e-300));
        for _ in 0..80 {
            let mut x = self.x;
            for k in 0..N {
                x[k] += tau * self.fx[k];
            }
            let t = self.t + tau;
            let g = self.sys.surface(i, t, &x);
            if (rising && g > 0.0) || (!rising && g < 0.0) {
                self.restart(t, x)?;
                self.stats.surface_crossings += 1;
                self.snapped = Some(SurfaceRecord {
                    surface: i,
                    t,
                    x,
                    rising,
                });
                return Ok(());
            }
            tau *= 2.0;
        }
        Err(IntegratorError::StepSizeUnderflow { t: self.t, h: tau })
    }

    /// The first crossing of any switching surface in the last attempted step `step` from
    /// `t0`, searching `theta` in `[0, theta_end]`: `(surface, theta of the root, theta of the
    /// far end of its bracket, rising)`.
    fn first_surface_crossing_within(
        &mut self,
        t0: f64,
        step: &Hermite<'_, N>,
        theta_end: f64,
    ) -> Option<(usize, f64, f64, bool)> {
        let (h, x0, x1) = (step.h, step.x0, step.x1);
        let mut best: Option<(usize, f64, f64, bool)> = None;
        let affine = self.sys.surfaces_affine();
        // The Hermite states at the screen's nodes, shared by all surfaces (unless the
        // surfaces are affine: then their values along the interpolant form the cubic Hermite
        // polynomial of their end values and slopes); the two next to the ends (for the
        // one-sided slopes) only when a surface needs them.
        let mut nodes = [[0.0; N]; SAMPLES + 1];
        if !affine {
            for (k, xk) in nodes.iter_mut().enumerate() {
                *xk = step.at(theta_end * k as f64 / SAMPLES as f64);
            }
        }
        let eps = 1e-7 * theta_end;
        let mut ends: Option<([f64; N], [f64; N])> = None;
        let tangents = if affine {
            step.tangent_points()
        } else {
            ([0.0; N], [0.0; N])
        };
        for i in 0..self.sys.surface_count() {
            let candidate = if affine {
                let s = |th: f64, x: &[f64; N]| self.sys.surface(i, t0 + th * h, x);
                affine_may_cross(&affine_cubic(s, x0, x1, &tangents), theta_end)
            } else {
                let mut v = [0.0; SAMPLES + 1];
                for (k, vk) in v.iter_mut().enumerate() {
                    let th = theta_end * k as f64 / SAMPLES as f64;
                    *vk = self.sys.surface(i, t0 + th * h, &nodes[k]);
                }
                let (lo, hi) = min_max(&v);
                (lo <= 0.0 && hi >= 0.0) || {
                    let (xa, xb) =
                        *ends.get_or_insert_with(|| (step.at(eps), step.at(theta_end - eps)));
                    let ga = self.sys.surface(i, t0 + eps * h, &xa);
                    let gb = self.sys.surface(i, t0 + (theta_end - eps) * h, &xb);
                    extremum_near_zero(&v, ga - v[0], v[SAMPLES] - gb, eps, theta_end)
                }
            };
            if !candidate {
                continue;
            }
            let mut first: Option<(f64, f64, bool)> = None;
            let axis = self.sys.surface_axis(i);
            let g = |it: &mut Self, th: f64| match axis {
                Some((k, level)) => it.dense_theta_component(th, k) - level,
                None => {
                    let x = it.dense_theta(th);
                    it.sys.surface(i, t0 + th * h, &x)
                }
            };
            let mut record = |th: f64, far: f64, rising: bool| {
                if first.is_none_or(|(t, _, _)| th < t) {
                    first = Some((th, far, rising));
                }
            };
            search(self, &g, theta_end, crate::Direction::Both, &mut record);
            if let Some((th, far, rising)) = first
                && best.is_none_or(|(_, t, _, _)| th < t)
            {
                best = Some((i, th, far, rising));
            }
        }
        best
    }
}
