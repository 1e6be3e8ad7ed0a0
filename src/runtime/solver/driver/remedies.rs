//! What the driver does when a step fails, and when the method in use
//! should change.
//!
//! Failure policy: when the step size falls below the round-off limit, the
//! remedies of [`super::super::recovery`] are tried before the run reports
//! the failure. A step that meets a non-finite value at a switching point
//! (a law undefined past its switch in the frozen mode) restarts there
//! ([`Integrator::restart_at_surface`]) instead of shrinking towards it.
//! `auto` starts on [`super::super::choose_method`]'s method and, on DOPRI5,
//! switches to its stiff method when Hairer's test finds the problem stiff.
//!
//! No allocation. This file must not use any external crate, `crate::` path
//! or `unsafe`: it is pasted verbatim into generated code.

use super::super::events::RowBlend;
use super::super::restart::surface_restart;
use super::super::{Failure, Method, OdeSystem, SolverError, SolverErrorKind};
use super::stepping::Failures;
use super::{emit, hand_row, Integrator};

/// Failures on a non-finite value at one point before a switching function
/// that sits on its surface is put on hold.
const NONFINITE_HOLD: u32 = 3;

impl Integrator {
    /// After an attempt of size `h` from `t` failed with `fail`: counted,
    /// recorded in `fails`, and `h_retry` the next proposal. On a
    /// non-finite value in a run with switching functions that recovers,
    /// the run steps to the switching point instead of shrinking towards it
    /// ([`Integrator::restart_at_surface`]), or, when the failure repeats at
    /// one point, holds the functions that sit on their surface
    /// ([`Integrator::hold_at_surface`]); either clears `fails`.
    pub(super) fn after_failure<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        fail: Failure,
        h_retry: f64,
        fails: &mut Failures,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<(), SolverError> {
        self.ev.stats.rejected += 1;
        fails.record(fail, h);
        self.h = h_retry;
        let recover = self.opts.recover || self.auto;
        if matches!(fail, Failure::NonFinite(_)) && self.ns > 0 && recover {
            let repeated = self.rec.nonfinite_at(t, self.span) >= NONFINITE_HOLD;
            let restarted = self
                .restart_at_surface(sys, h, grid, gi, output)
                .map_err(|kind| self.error(kind))?;
            if restarted || (repeated && self.hold_at_surface(sys, h)) {
                *fails = Failures::none();
            }
        }
        Ok(())
    }

    /// Makes `m` the method in use from a fresh start.
    pub(super) fn switch_method(&mut self, m: Method) {
        if self.methods.switch_to(m) {
            self.stiffness.reset();
            self.h = 0.0;
            self.h0_pending = None;
        }
    }

    /// The remedies of [`super::super::recovery`] at a point where the step size
    /// collapsed (`h_fail`: the first step size that failed there). `Err`:
    /// every remedy has been tried; the run reports `last`.
    pub(super) fn recover<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        h_fail: f64,
        last: Failure,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<(), SolverErrorKind> {
        let kind = last.kind();
        if !(self.opts.recover || self.auto) {
            return Err(kind);
        }
        self.rec.fail_at(self.t, self.span, self.methods.active());
        if self.ns > 0 && self.rec.take_surface() {
            let s_max = h_fail.max(1e3 * self.h_min(self.t));
            if self.restart_at_surface(sys, s_max, grid, gi, output)? {
                return Ok(());
            }
        }
        if self.rec.take_fresh() {
            self.recovery.fresh_restarts += 1;
            self.methods.reset();
            self.h = 0.0;
            self.h0_pending = None;
            return Ok(());
        }
        let methods = &self.methods;
        match self.rec.next_method(methods.active(), |m| methods.has(m)) {
            Some(m) => {
                self.recovery.fallbacks += 1;
                if self.methods.active() == self.rec.primary {
                    self.rec.start_fallback();
                }
                self.switch_method(m);
                if m == self.rec.primary {
                    self.rec.end_fallback();
                }
                Ok(())
            }
            None => Err(kind),
        }
    }

    /// The switching-point restart of [`surface_restart`] from the current
    /// state within `s_max`: on success the state is at the crossing (the
    /// rows on the way emitted), the modes set there (through the Zeno
    /// guard) and the method restarted.
    fn restart_at_surface<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        s_max: f64,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<bool, SolverErrorKind> {
        let found = surface_restart(
            sys,
            &mut self.ev,
            self.t,
            &self.x,
            s_max,
            self.opts.rtol,
            &self.opts.atol,
            &self.g,
            &mut self.g_tmp,
            &self.zeno,
            &mut self.scratch,
            &mut self.xr,
        );
        let Some((s, d)) = found else {
            return Ok(false);
        };
        self.recovery.surface_restarts += 1;
        self.ev.stats.events += 1;
        let t_c = self.t + s + d;
        if let Err(kind) = self.emit_restart(sys, s, t_c, grid, gi, output) {
            if kind == SolverErrorKind::Stopped {
                self.move_to_xr(t_c);
            }
            return Err(kind);
        }
        self.log.step(self.methods.active(), self.t, t_c);
        self.move_to_xr(t_c);
        self.grow_tolerances();
        self.g.copy_from_slice(&self.g_tmp);
        self.modes_after_restart(t_c);
        self.methods.reset();
        self.h = 0.0;
        Ok(true)
    }

    /// The rows on the way of a switching-point restart that reached the
    /// surface at `t() + s` and ends at `t_c` (state `xr`): the restart's
    /// Euler line `x + (tau - t) f0` (within the tolerance by its error
    /// test) to the surface, then the move off it along the new modes'
    /// field `f1`. The next step starts at `t_c`; its dense output does not
    /// reach back before it.
    fn emit_restart<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        s: f64,
        t_c: f64,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<(), SolverErrorKind> {
        let (t, x, sc) = (self.t, &self.x, &self.scratch);
        let line = &mut |tau: f64, out: &mut [f64]| {
            for i in 0..out.len() {
                out[i] = if tau <= t + s {
                    x[i] + (tau - t) * sc.f0[i]
                } else {
                    sc.x_c[i] + (tau - t - s) * sc.f1[i]
                };
            }
        };
        let (ev, blend) = (&mut self.ev, &mut self.blend);
        emit(
            line,
            t_c,
            &self.xr,
            grid,
            gi,
            &mut self.ybuf,
            &mut |t, x| hand_row(sys, ev, blend, t, x, output),
        )
    }

    /// The modes a switching-point restart found (`scratch.new_modes`),
    /// set at `t_c` through the Zeno guard. A restart that sends a function
    /// straight back to the mode it left at the event just before: the two
    /// modes hand the state to each other on the surface (a side's law
    /// undefined beside it). The function is held there instead of looping.
    fn modes_after_restart(&mut self, t_c: f64) {
        let event = self.ev.stats.events;
        for k in 0..self.ns {
            let new = self.scratch.new_modes[k];
            if new == self.ev.modes[k] {
                continue;
            }
            let back = new == self.left_mode[k] && self.left_event[k].wrapping_add(1) == event;
            if back && !self.zeno.is_held(k) {
                self.hold_on_surface(k, t_c);
                self.left_event[k] = usize::MAX;
                self.looped[k] = true;
            } else {
                self.set_mode(k, new, t_c);
            }
        }
    }

    /// Puts on Zeno hold every switching function that sits on its surface:
    /// `|g_k|` at most its change along the Euler line over `h` (also when
    /// both are 0). `true` if one was held (the method is then restarted).
    fn hold_at_surface<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, h: f64) -> bool {
        let t = self.t;
        if self.ev.rhs(sys, t, &self.x, &mut self.scratch.f0).is_err() {
            return false;
        }
        for i in 0..self.n {
            self.scratch.y[i] = self.x[i] + h * self.scratch.f0[i];
        }
        sys.switches(t + h, &self.scratch.y, &mut self.g_tmp);
        let mut held = false;
        for k in 0..self.ns {
            let on_surface = self.g[k].abs() <= (self.g_tmp[k] - self.g[k]).abs();
            if !self.zeno.is_held(k) && self.ev.modes[k] != 0 && on_surface {
                self.hold_on_surface(k, t);
                held = true;
            }
        }
        if held {
            self.methods.reset();
            self.h = 0.0;
        }
        held
    }

    /// After an accepted step of the method in use: the end of a fallback
    /// stretch, and the stiffness test of DOPRI5.
    pub(super) fn after_accepted(&mut self) {
        let active = self.methods.active();
        let on_primary = active == self.rec.primary;
        if self.rec.accepted(on_primary) {
            let primary = self.rec.primary;
            self.switch_method(primary);
            return;
        }
        let Some(h_lambda) = self.methods.stiffness() else {
            return;
        };
        if self.stiffness.check(h_lambda) {
            self.found_stiff(false);
        }
    }

    /// After an event: DOPRI5 stepping from crossing to crossing has found
    /// the problem stiff (see [`Stiffness`]).
    pub(super) fn after_event(&mut self) {
        if self.methods.stiffness().is_some() && self.stiffness.event() {
            self.found_stiff(true);
        }
    }

    /// DOPRI5 found the problem stiff: from a fallback stretch back to the
    /// run's method; under `auto`, to its stiff method for good; and when it
    /// chatters (`chatter`) on a run of DOPRI5 with recovery on, to a stiff
    /// method for a stretch.
    fn found_stiff(&mut self, chatter: bool) {
        let chosen = !self.auto && self.rec.primary == Method::Dopri5;
        if chosen && self.stiff_found.is_none() {
            let state = self.methods.stiff_state(self.opts.rtol, &self.opts.atol);
            self.stiff_found = state.map(|i| (self.t, i));
        }
        if self.methods.active() != self.rec.primary {
            self.rec.end_fallback();
            let primary = self.rec.primary;
            self.switch_method(primary);
        } else if self.auto && self.methods.has(self.stiff_choice) {
            self.recovery.stiffness_switches += 1;
            self.rec.primary = self.stiff_choice;
            let m = self.stiff_choice;
            self.switch_method(m);
        } else if chatter && self.opts.recover {
            self.rec.fail_at(self.t, self.span, Method::Dopri5);
            let methods = &self.methods;
            if let Some(m) = self.rec.next_method(Method::Dopri5, |m| methods.has(m)) {
                self.recovery.fallbacks += 1;
                self.rec.start_fallback();
                self.switch_method(m);
            }
        }
    }

    /// Puts switching function `k` on Zeno hold at `t` for the recovery
    /// (mode 0: Filippov's motion on its surface), counted.
    fn hold_on_surface(&mut self, k: usize, t: f64) {
        self.zeno.hold(k, t);
        self.ev.set_mode(k, 0);
        self.ev.stats.zeno_holds += 1;
        self.recovery.surface_holds += 1;
    }
}
