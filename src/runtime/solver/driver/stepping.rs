//! The step loop of the [`Integrator`]: each pass takes one step, from its
//! limit (time events, ends of Zeno holds) and size (a fresh start or the
//! controller's proposal; the remedies when it collapses) to the attempt
//! and, on acceptance, the events at its end, the rows on the way and the
//! state taken.
//!
//! No allocation (only when building an error). This file must not use any
//! external crate, `crate::` path or `unsafe`: it is pasted verbatim into
//! generated code.

use super::super::events::{self, RowBlend};
use super::super::restart::starting_step;
use super::super::{tolerance, Failure, OdeSystem, SolverError, SolverErrorKind, StepOutcome};
use super::{emit, hand_row, Integrator};

impl Integrator {
    /// Advances exactly to `t_end`, calling `output(t, x, blend)` for every time of
    /// `grid` (non-decreasing, within `[t(), t_end]`; a time equal to `t()` is
    /// output with the current state) from the dense output, with exact hits
    /// at step ends. `output` returns `false` to stop the run there (error
    /// kind `Stopped`). On failure the rows already output stay output and the
    /// error carries the last accepted `(t, x)`. At most `max_steps` step
    /// attempts per call. `blend` says how the row combines the sides of the
    /// switching functions on their surface ([`super::super::Eval::row_blend`]; `count`
    /// 0, at the cost of one test, when none is).
    pub fn advance_with_output<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_end: f64,
        grid: &[f64],
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<(), SolverError> {
        self.check_grid(t_end, grid)?;
        let mut gi = 0;
        while gi < grid.len() && grid[gi] == self.t {
            gi += 1;
            if !hand_row(sys, &mut self.ev, &mut self.blend, self.t, &self.x, output) {
                return Err(self.error(SolverErrorKind::Stopped));
            }
        }
        if !self.stopped && sys.stop(self.t, &self.x) {
            return self.finish_stop(sys, grid, gi, output);
        }
        if self.stopped {
            return Ok(());
        }
        let mut attempts = 0usize;
        let mut fails = Failures::none();
        while self.t < t_end {
            // The step's limit and size, shortened to land on a limit
            // near it, or stopped short of a time event.
            let t = self.t;
            let (te, t_lim) = self.step_limit(sys, t_end);
            if !self.size_step(sys, t_lim, &mut fails, grid, &mut gi, output)? {
                continue;
            }
            let landing = t + 1.01 * self.h >= t_lim;
            let time_event = landing && te == Some(t_lim);
            let mut h = if landing { t_lim - t } else { self.h };
            if time_event {
                h = before_event(t, h, t_lim);
                if h <= 0.0 {
                    self.step_over_event(sys, t_lim, grid, &mut gi, output)?;
                    continue;
                }
            }
            if attempts >= self.opts.max_steps {
                return Err(self.error(SolverErrorKind::TooManySteps));
            }
            attempts += 1;
            // The attempt; a failure retries (or recovers) from `t`.
            let outcome = self.methods.step(
                sys,
                &mut self.ev,
                t,
                &self.x,
                h,
                self.opts.rtol,
                &self.opts.atol,
            );
            let (fail, h_next) = failure_of(outcome, h);
            if let Some(fail) = fail {
                self.after_failure(sys, t, h, fail, h_next, &mut fails, grid, &mut gi, output)?;
                continue;
            }
            // Accepted: events at its end cut it short, the terminal
            // condition ends the run; otherwise the step is taken.
            fails = Failures::none();
            let t_new = if landing { t_lim } else { t + h };
            if self.ns > 0 {
                sys.switches(t_new, self.methods.x_new(), &mut self.g_new);
                if self.handle_events(sys, t_new, grid, &mut gi, output)? {
                    self.after_event();
                    if sys.stop(self.t, &self.x) {
                        return self.finish_stop(sys, grid, gi, output);
                    }
                    continue;
                }
            }
            if sys.stop(t_new, self.methods.x_new()) {
                return self.stop_in_step(sys, t, t_new, grid, &mut gi, output);
            }
            self.take_step(sys, t_new, grid, &mut gi, output)?;
            self.h = if landing { h_next.max(self.h) } else { h_next };
            self.after_step(sys, time_event);
        }
        Ok(())
    }

    /// Checks the arguments of [`Integrator::advance_with_output`]: `t_end`
    /// finite and not before `t()`, the grid sorted within `[t(), t_end]`.
    fn check_grid(&self, t_end: f64, grid: &[f64]) -> Result<(), SolverError> {
        if !t_end.is_finite() || t_end < self.t {
            return Err(self.error(SolverErrorKind::InvalidInput(
                "t_end must be finite and >= t",
            )));
        }
        let mut prev = self.t;
        for &tg in grid {
            if !(tg >= prev && tg <= t_end) {
                return Err(self.error(SolverErrorKind::InvalidInput(
                    "output times must be sorted within [t, t_end]",
                )));
            }
            prev = tg;
        }
        Ok(())
    }

    /// The next time event after `t()` (`None`: none left) and the time the
    /// next step may not pass: that event, `t_end`, or the earliest end of a
    /// Zeno hold.
    fn step_limit<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t_end: f64) -> (Option<f64>, f64) {
        let t = self.t;
        let tev = sys.time_events();
        while self.te_idx < tev.len() && tev[self.te_idx] <= t {
            self.te_idx += 1;
        }
        let te = tev.get(self.te_idx).copied();
        let t_lim = te.map_or(t_end, |e| e.min(t_end));
        let t_lim = if self.ns > 0 {
            t_lim.min(self.zeno.next_release().max(t))
        } else {
            t_lim
        };
        (te, t_lim)
    }

    /// Sets the size `h` of the next attempt from `t()` towards `t_lim`:
    /// a fresh start's ([`Integrator::fresh_step`]) when `h` is 0, at most
    /// `h_max`. Where the field is not finite at a fresh start, or `h` fell
    /// below the round-off limit, applies the next remedy
    /// ([`Integrator::recover`], from the first step size that failed) and
    /// gives `false`: the loop starts over. `Err` when no remedy is left.
    fn size_step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_lim: f64,
        fails: &mut Failures,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<bool, SolverError> {
        let h_min = self.h_min(self.t);
        if self.h <= 0.0 {
            match self.fresh_step(sys, t_lim) {
                Ok(h) => self.h = h,
                Err(i) => {
                    fails.last = Failure::NonFinite(i);
                    self.recover(sys, h_min, fails.last, grid, gi, output)
                        .map_err(|kind| self.error(kind))?;
                    return Ok(false);
                }
            }
        }
        self.h = self.h.min(self.opts.h_max);
        if self.varying {
            self.h = self.varying_bound(sys, self.h);
        }
        if self.h.is_nan() || self.h < h_min {
            let first = if fails.h_first.is_nan() {
                h_min
            } else {
                fails.h_first
            };
            self.recover(sys, first, fails.last, grid, gi, output)
                .map_err(|kind| self.error(kind))?;
            *fails = Failures::none();
            return Ok(false);
        }
        Ok(true)
    }

    /// The step `h` from `t()` bounded by the periodic inputs whose rate
    /// changes in time: at most their bound at `t()`, then at most their
    /// bound at the end of the step so bounded. The two ends' bound is the
    /// bound of the whole step wherever the rate is monotone over it (a
    /// sweep: the step then ends where the rate is no higher than at the
    /// end first tried, so its bound holds there too); it costs two
    /// evaluations of the rates and no attempt, where cutting a step
    /// after it was taken would throw an attempt away.
    fn varying_bound<S: OdeSystem + ?Sized>(&self, sys: &mut S, h: f64) -> f64 {
        let h = h.min(sys.varying_step_limit(self.t));
        h.min(sys.varying_step_limit(self.t + h))
    }

    /// The first step size of a fresh start towards `t_lim`: `h0` when it
    /// is pending (given and not used yet), else Hairer's starting step
    /// ([`starting_step`]). `Err(i)`: the field at `(t, x)` is not finite in
    /// component `i`.
    fn fresh_step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t_lim: f64) -> Result<f64, usize> {
        if let Some(h0) = self.h0_pending.take() {
            return Ok(h0.min(self.opts.h_max));
        }
        let t = self.t;
        let limit = self.opts.h_max.min(t_lim - t);
        let floor = 100.0 * self.h_min(t);
        starting_step(
            sys,
            &mut self.ev,
            t,
            &self.x,
            self.opts.rtol,
            &self.opts.atol,
            self.methods.hinit_order(),
            limit,
            floor,
            &mut self.scratch,
        )
    }

    /// Steps over a time event `te` at the next floating-point time after
    /// `t()`: the rows up to it have the state as it is, and the method
    /// restarts there.
    fn step_over_event<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        te: f64,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<(), SolverError> {
        let x = &self.x;
        let same = &mut |_: f64, out: &mut [f64]| out.copy_from_slice(x);
        let (ev, blend) = (&mut self.ev, &mut self.blend);
        let emitted = emit(same, te, x, grid, gi, &mut self.ybuf, &mut |t, x| {
            hand_row(sys, ev, blend, t, x, output)
        });
        self.t = te;
        if let Err(kind) = emitted {
            return Err(self.error(kind));
        }
        self.methods.reset();
        self.h = 0.0;
        Ok(())
    }

    /// [`emit`] on the dense output of the step just accepted, up to `t_hi`,
    /// where the state is the step's end (`at_end`) or `xr`.
    pub(super) fn emit_step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_hi: f64,
        at_end: bool,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<(), SolverErrorKind> {
        // Borrows of the fields alone: emitted code is edition 2015, whose
        // closures capture all of `self`.
        let (ev, blend, methods) = (&mut self.ev, &mut self.blend, &self.methods);
        let x_hi = if at_end { methods.x_new() } else { &self.xr };
        emit(
            &mut |tau, out| methods.dense(tau, out),
            t_hi,
            x_hi,
            grid,
            gi,
            &mut self.ybuf,
            &mut |t, x| hand_row(sys, ev, blend, t, x, output),
        )
    }

    /// Takes the step just accepted, to `t_new`: the rows on the way, then
    /// its end ([`Integrator::accept`]) and the switching functions there
    /// (`g_new`). A step whose rows the output stopped is still taken.
    fn take_step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_new: f64,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<(), SolverError> {
        if let Err(kind) = self.emit_step(sys, t_new, true, grid, gi, output) {
            if kind == SolverErrorKind::Stopped {
                self.accept(t_new);
            }
            return Err(self.error(kind));
        }
        self.accept(t_new);
        self.g.copy_from_slice(&self.g_new);
        Ok(())
    }

    /// Takes the state at the end of the step just accepted (to `t_new`):
    /// the time, the state, the counters, the method log and the tolerances.
    fn accept(&mut self, t_new: f64) {
        self.log.step(self.methods.active(), self.t, t_new);
        self.t = t_new;
        self.x.copy_from_slice(self.methods.x_new());
        self.ev.stats.steps += 1;
        self.grow_tolerances();
    }

    /// Makes `xr` the state, at time `t`.
    pub(super) fn move_to_xr(&mut self, t: f64) {
        self.t = t;
        self.x.copy_from_slice(&self.xr);
    }

    /// Grows each state's absolute tolerance with the magnitude it has
    /// reached ([`tolerance::grow`]).
    pub(super) fn grow_tolerances(&mut self) {
        tolerance::grow(
            &mut self.opts.atol,
            &self.opts.atol_growth,
            &mut self.peak,
            &self.x,
        );
    }

    /// After a step taken: the Zeno holds reviewed
    /// ([`Integrator::release_holds`]); at a time event (`time_event`) the
    /// modes read again; the method restarted when a mode changed or at a
    /// time event; then the end of a fallback and the stiffness test
    /// ([`Integrator::after_accepted`]). A function that left its surface
    /// counts as an event for the chatter test of DOPRI5 (as at a
    /// crossing).
    fn after_step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, time_event: bool) {
        let (mut restart, left) = self.release_holds(sys);
        if time_event {
            for k in 0..self.ns {
                if !self.zeno.is_held(k) {
                    let s = events::sign(self.g[k]);
                    self.ev.set_mode(k, s);
                }
            }
            restart = true;
        }
        if restart {
            self.methods.reset();
            self.h = 0.0;
        }
        self.after_accepted();
        if left {
            self.ev.stats.events += 1;
            self.after_event();
        }
    }
}

/// What failed since the last accepted step: the last failure (what the
/// run reports when every remedy fails) and the first step size that
/// failed (NaN: none yet), where the remedies start.
#[derive(Debug, Clone, Copy)]
pub(super) struct Failures {
    last: Failure,
    h_first: f64,
}

impl Failures {
    /// No failure yet.
    pub(super) fn none() -> Self {
        Failures {
            last: Failure::ErrorTest,
            h_first: f64::NAN,
        }
    }

    /// A failed attempt of step size `h`.
    pub(super) fn record(&mut self, fail: Failure, h: f64) {
        self.last = fail;
        if self.h_first.is_nan() {
            self.h_first = h;
        }
    }
}

/// A step's outcome as the failure it is (`None`: accepted) and the step
/// size to go on with: the method's proposal, or a quarter of `h` after a
/// non-finite value.
fn failure_of(outcome: StepOutcome, h: f64) -> (Option<Failure>, f64) {
    match outcome {
        StepOutcome::Accepted { h_next } => (None, h_next),
        StepOutcome::Rejected { h_next } => (Some(Failure::ErrorTest), h_next),
        StepOutcome::NonFinite { state } => (Some(Failure::NonFinite(state)), 0.25 * h),
        StepOutcome::NewtonFailed { h_next } => (Some(Failure::Newton), h_next),
        StepOutcome::Singular { h_next } => (Some(Failure::Singular), h_next),
    }
}

/// The step from `t` of at most `h` whose stage times all stay strictly
/// before the time event `te`, so that a jump at it (`t >= te`) is not seen
/// by the step that ends there: 0 or less when `te` is the next
/// floating-point time after `t`.
fn before_event(t: f64, mut h: f64, te: f64) -> f64 {
    while h > 0.0 && t + h >= te {
        h = h.next_down();
    }
    h
}
