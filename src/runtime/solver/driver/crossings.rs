//! The events at the end of an accepted step, and the terminal condition.
//!
//! Event policy: after each accepted step the signs of the switching functions
//! at the step end are compared with the frozen modes ([`events::crossed`]: a
//! function that only touches 0 has not crossed). On a crossing the
//! earliest crossing is located on the dense output (Illinois) to
//! `1e-12 * |t|`; the step is cut there and the *interpolated* state at the
//! right end of the final bracket (where the sign has already changed) is
//! accepted; the modes are set to the signs there and the method restarts
//! (fresh starting step, Jacobian recomputed). A function whose mode is 0 and
//! whose value became non-zero is an event at the step start (the step is
//! discarded). Crossings of an even number inside one step are not seen.
//! After each step taken, the Zeno holds are reviewed: ended, renewed, or
//! released when their function left its surface.
//!
//! Terminal condition ([`OdeSystem::stop`]): checked at the start, after
//! each event and at each step end; when it first holds at a step end, the
//! first time it holds is located on the dense output (bisection of its
//! truth, to the same tolerance as a crossing). The run ends there, with a
//! last row at that time ([`Integrator::stopped`]).
//!
//! No allocation. This file must not use any external crate, `crate::` path
//! or `unsafe`: it is pasted verbatim into generated code.

use super::super::events::{self, RowBlend};
use super::super::{OdeSystem, SolverError, SolverErrorKind};
use super::{hand_row, Integrator};

impl Integrator {
    /// Checks the signs at the end of the step just accepted by the method
    /// (`g_new` at `t_new`). Returns `Ok(true)` if an event was handled (the
    /// step was discarded or cut short and the method restarted).
    pub(super) fn handle_events<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_new: f64,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<bool, SolverError> {
        let Some(from_zero) = self.crossing() else {
            return Ok(false);
        };
        self.ev.stats.events += 1;
        let t_a = self.t;
        if from_zero {
            self.leave_zero(t_a);
            self.methods.reset();
            self.h = 0.0;
            return Ok(true);
        }
        let t_r = self.earliest_crossing(sys, t_new);
        self.state_at(t_r, t_new)?;
        let stepped = t_r > t_a;
        if stepped {
            if let Err(kind) = self.emit_step(sys, t_r, false, grid, gi, output) {
                if kind == SolverErrorKind::Stopped {
                    self.move_to_xr(t_r);
                }
                return Err(self.error(kind));
            }
            self.ev.stats.steps += 1;
            self.log.step(self.methods.active(), t_a, t_r);
        }
        self.move_to_xr(t_r);
        self.grow_tolerances();
        sys.switches(t_r, &self.x, &mut self.g);
        self.modes_past(t_r);
        self.methods.reset();
        self.h = 0.0;
        if stepped {
            self.after_accepted();
        }
        Ok(true)
    }

    /// Whether a switching function that is not on hold has crossed at the
    /// step end (`g_new`): `None` if none has, `Some(true)` if one of them
    /// had mode 0 (an event at the step start).
    fn crossing(&self) -> Option<bool> {
        let mut any = false;
        let mut from_zero = false;
        for k in 0..self.ns {
            if !self.zeno.is_held(k) && events::crossed(self.ev.modes[k], self.g_new[k]) {
                any = true;
                from_zero |= self.ev.modes[k] == 0;
            }
        }
        if any {
            Some(from_zero)
        } else {
            None
        }
    }

    /// Mode 0 at the step start `t_a` and non-zero at its end: each such
    /// function takes the side it went to, at `t_a` (the step is discarded).
    fn leave_zero(&mut self, t_a: f64) {
        for k in 0..self.ns {
            if !self.zeno.is_held(k) && self.ev.modes[k] == 0 {
                let s = events::sign(self.g_new[k]);
                if s != 0 {
                    self.set_mode(k, s, t_a);
                }
            }
        }
    }

    /// The earliest crossing among the functions that crossed in the step
    /// just accepted, from `t()` to `t_new`: located on the dense output to
    /// [`events::root_tolerance`]; `t()` itself when a function that crossed
    /// has no valid value on its side there.
    fn earliest_crossing<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t_new: f64) -> f64 {
        let t_a = self.t;
        let tol = events::root_tolerance(t_a, t_new);
        let mut t_r = t_new;
        for k in 0..self.ns {
            let m = self.ev.modes[k] as f64;
            if self.zeno.is_held(k) || !events::crossed(self.ev.modes[k], self.g_new[k]) {
                continue;
            }
            let phi_a = m * self.g[k];
            let phi_r = if t_r == t_new {
                m * self.g_new[k]
            } else {
                self.methods.dense(t_r, &mut self.xr);
                sys.switches(t_r, &self.xr, &mut self.g_tmp);
                m * self.g_tmp[k]
            };
            if phi_r > 0.0 {
                continue; // crosses only after the current earliest one
            }
            if phi_a.is_nan() || phi_a <= 0.0 {
                t_r = t_a;
                break;
            }
            let core = &self.methods;
            let xr = &mut self.xr;
            let g_tmp = &mut self.g_tmp;
            t_r = events::locate(
                |tau| {
                    core.dense(tau, xr);
                    sys.switches(tau, xr, g_tmp);
                    m * g_tmp[k]
                },
                t_a,
                phi_a,
                t_r,
                phi_r,
                tol,
            );
        }
        t_r
    }

    /// The modes past a crossing at `t_r` (`g` there): for each function
    /// not on hold, the side at `t_r`, or, for a function exactly 0 there,
    /// the side the step went on to (`g_new`).
    fn modes_past(&mut self, t_r: f64) {
        for k in 0..self.ns {
            let mode = self.ev.modes[k];
            if self.zeno.is_held(k) {
                continue;
            }
            let s = if events::crossed(mode, self.g[k]) {
                events::sign(self.g[k])
            } else if self.g[k] == 0.0 && events::crossed(mode, self.g_new[k]) {
                events::sign(self.g_new[k])
            } else {
                continue;
            };
            self.set_mode(k, s, t_r);
        }
    }

    /// Puts the state at `t` into `xr`: the end of the step just accepted
    /// when `t` is its end `t_end`, else the step's dense output there.
    /// Errors when a component is not finite.
    fn state_at(&mut self, t: f64, t_end: f64) -> Result<(), SolverError> {
        if t == t_end {
            self.xr.copy_from_slice(self.methods.x_new());
        } else {
            self.methods.dense(t, &mut self.xr);
        }
        match self.xr.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(self.error(SolverErrorKind::NonFinite { state: i })),
            None => Ok(()),
        }
    }

    /// Sets mode `k` to `s` at an event at time `t`, through the Zeno guard.
    pub(super) fn set_mode(&mut self, k: usize, s: i8, t: f64) {
        self.left_mode[k] = self.ev.modes[k];
        self.left_event[k] = self.ev.stats.events;
        if self.zeno.record(k, t) {
            self.ev.set_mode(k, 0);
            self.ev.stats.zeno_holds += 1;
        } else {
            self.ev.set_mode(k, s);
        }
    }

    /// Reviews the Zeno holds after a step taken: holds that ended, or whose
    /// function left its surface ([`Integrator::leaves_surface`]), go back
    /// to the true sign, so that their crossings are located again. A hold
    /// that ends while its function still slides is renewed instead:
    /// released there, the mode would chatter across the surface until held
    /// again. Gives whether a mode changed (the method must restart) and
    /// whether a function left its surface before its hold ended (an event
    /// for the chatter test of DOPRI5: it left as at a crossing).
    pub(super) fn release_holds<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) -> (bool, bool) {
        let mut restart = false;
        let mut left = false;
        for k in 0..self.ns {
            if !self.zeno.is_held(k) {
                continue;
            }
            let expired = self.zeno.expired(k, self.t);
            if expired && self.zeno.renews(k) && self.still_sliding(sys, k) {
                self.zeno.renew(k, self.t);
                continue;
            }
            let leaves = !expired && self.leaves_surface(sys, k);
            left |= leaves;
            if expired || leaves {
                self.zeno.release(k);
                self.looped[k] = false;
                let s = events::sign(self.g[k]);
                restart |= s != self.ev.modes[k];
                self.ev.set_mode(k, s);
            }
        }
        (restart, left)
    }

    /// Whether held switching function `k` has left its surface at the
    /// current `(t, x)`: it no longer slides (both sides' fields do not push
    /// towards the surface), unless both sides' fields are finite and `g_k`
    /// is still within what a change of the state within its tolerance makes
    /// of it ([`Integrator::within_tolerance`]). That keeps the hold at a
    /// point the state cannot be told apart from the surface, where the
    /// sliding test is decided by round-off (a check valve whose flow
    /// balances a leak `1e-7` Pa past its cracking pressure), so the run
    /// does not release and re-hold it at every step. Where one side's field
    /// is not finite (a law undefined past its switch in the frozen mode:
    /// `sqrt(abs(e))` at `e = 0`), the test cannot tell a sliding point from
    /// a trajectory passing through the surface, and held there the Newton
    /// iteration of the implicit methods fails at nearly every step: the
    /// hold ends.
    fn leaves_surface<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, k: usize) -> bool {
        let (a, b) = self.ev.side_rates(sys, self.t, &self.x, &self.g, k);
        match (a, b) {
            (Some(a), Some(b)) => !events::sliding(a, b) && !self.within_tolerance(sys, k),
            // A hold placed on a restart loop stays while the finite side
            // pushes towards the surface and the state is within tolerance.
            (Some(a), None) => !(self.looped[k] && a > 0.0 && self.within_tolerance(sys, k)),
            (None, Some(b)) => !(self.looped[k] && b < 0.0 && self.within_tolerance(sys, k)),
            _ => true,
        }
    }

    /// Whether held switching function `k` still slides at the current
    /// `(t, x)`: both sides' fields are finite and push towards its surface
    /// ([`events::sliding`]).
    fn still_sliding<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, k: usize) -> bool {
        let (a, b) = self.ev.side_rates(sys, self.t, &self.x, &self.g, k);
        matches!((a, b), (Some(a), Some(b)) if events::sliding(a, b))
            && self.within_tolerance(sys, k)
    }

    /// Whether switching function `k` is within its tolerance of its
    /// surface at the current `(t, x)`: `|g_k|` is at most the change of
    /// `g_k` that moving every state by its tolerance `atol_i + rtol |x_i|`
    /// makes (probed all of one sign, then of alternating signs).
    fn within_tolerance<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, k: usize) -> bool {
        let (t, x) = (self.t, &self.x);
        let mut g_tol = 0.0f64;
        for pass in 0..2 {
            for i in 0..self.n {
                let s = self.opts.atol[i] + self.opts.rtol * x[i].abs();
                let flip = pass == 1 && i % 2 == 1;
                self.scratch.y[i] = if flip { x[i] - s } else { x[i] + s };
            }
            sys.switches(t, &self.scratch.y, &mut self.g_tmp);
            g_tol = g_tol.max((self.g_tmp[k] - self.g[k]).abs());
        }
        self.g[k].abs() <= g_tol
    }

    /// The terminal condition holds at the end `t_new` of the step from `t`
    /// just accepted: the run ends at the first time it holds
    /// ([`Integrator::locate_stop`]), with the rows up to there.
    pub(super) fn stop_in_step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        t_new: f64,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<(), SolverError> {
        let t_s = self.locate_stop(sys, t, t_new)?;
        if let Err(kind) = self.emit_step(sys, t_s, false, grid, gi, output) {
            return Err(self.error(kind));
        }
        self.log.step(self.methods.active(), self.t, t_s);
        self.move_to_xr(t_s);
        self.ev.stats.steps += 1;
        self.finish_stop(sys, grid, *gi, output)
    }

    /// The first time in `(t_a, t_b]` where the terminal condition holds
    /// (it holds at `t_b`), by bisection of its truth on the dense output
    /// of the step just accepted; the state there is left in `xr`.
    fn locate_stop<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_a: f64,
        t_b: f64,
    ) -> Result<f64, SolverError> {
        let core = &self.methods;
        let xr = &mut self.xr;
        let t_s = events::locate(
            |tau| {
                core.dense(tau, xr);
                if sys.stop(tau, xr) {
                    -1.0
                } else {
                    1.0
                }
            },
            t_a,
            1.0,
            t_b,
            -1.0,
            events::root_tolerance(t_a, t_b),
        );
        self.state_at(t_s, t_b)?;
        Ok(t_s)
    }

    /// Ends the run at the current `(t, x)` for the terminal condition: a
    /// last row there unless the grid's last row is there already.
    pub(super) fn finish_stop<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        grid: &[f64],
        gi: usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<(), SolverError> {
        self.stopped = true;
        let on_grid = gi > 0 && grid[gi - 1] == self.t;
        if !on_grid && !hand_row(sys, &mut self.ev, &mut self.blend, self.t, &self.x, output) {
            return Err(self.error(SolverErrorKind::Stopped));
        }
        Ok(())
    }
}
