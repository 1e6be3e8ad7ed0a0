//! The integration driver: the reusable [`Integrator`] (state kept between
//! calls, for a real-time loop) and [`integrate`] on a time grid built on it.
//! It owns time, step limits, tolerances, time events, switching events, the
//! Zeno guard, the choice of method and the recovery from failures, and
//! output; the methods only attempt single steps.
//!
//! The step loop ([`Integrator::advance_with_output`]) reads as its steps:
//! the limit of the next step (time events, ends of Zeno holds), its size
//! (a fresh start or the controller's proposal; the remedies when it
//! collapses), the attempt, and on acceptance the events at its end
//! ([`crossings`]), the rows on the way and the state taken. Events and
//! the terminal condition are in [`crossings`], the recovery from failures
//! (the failure policy) in [`remedies`].
//!
//! No allocation in the step loop (only when building an error). These files
//! must not use any external crate, `crate::` path or `unsafe`: they are
//! pasted verbatim into generated code.

pub mod crossings;
pub mod remedies;

use super::events::{self, RowBlend, Zeno};
use super::linear::{Structure, TooLarge};
use super::methods::Methods;
use super::recovery::{MethodLog, Recovery, RecoveryStats, Stiffness};
use super::restart::{starting_step, Scratch};
use super::{
    choose_method, stiff_method, tolerance, Eval, Failure, Method, OdeSystem, SolverError,
    SolverErrorKind, SolverOptions, Stats, StepOutcome,
};

/// A reusable integrator: the current `(t, x)`, modes, method workspaces and
/// step-size proposal persist between calls of [`Integrator::advance_to`].
///
/// Invariants: `x` is the accepted state at `t` (always finite); `g` holds the
/// switching functions at `(t, x)`; `ev.modes` the frozen modes, which equal
/// `sign(g)` except for functions on Zeno hold (mode 0); `h == 0` means "fresh
/// start" (the next step size comes from `h0` or the starting heuristic);
/// `opts.atol[i]` is state `i`'s current absolute tolerance (it only grows).
#[derive(Debug, Clone)]
pub struct Integrator {
    n: usize,
    ns: usize,
    opts: SolverOptions,
    /// The linear algebra of the implicit methods (`linear::Structure::name`),
    /// `none` without one.
    linear_algebra: &'static str,
    /// `Auto` was asked for: the stiffness switch is allowed.
    auto: bool,
    stiff_choice: Method,
    methods: Methods,
    rec: Recovery,
    stiffness: Stiffness,
    /// Where a DOPRI5 run the caller chose was first found stiff: the time
    /// and the state that carried the stiffness.
    stiff_found: Option<(f64, usize)>,
    log: MethodLog,
    recovery: RecoveryStats,
    t: f64,
    x: Vec<f64>,
    /// The largest magnitude of each state so far.
    peak: Vec<f64>,
    h: f64,
    h0_pending: Option<f64>,
    ev: Eval,
    g: Vec<f64>,
    g_new: Vec<f64>,
    g_tmp: Vec<f64>,
    xr: Vec<f64>,
    ybuf: Vec<f64>,
    /// The blend of the row being handed on ([`Eval::row_blend`]).
    blend: RowBlend,
    scratch: Scratch,
    zeno: Zeno,
    /// Per switching function: the mode its last change left and the event
    /// (`ev.stats.events`) of that change (see [`Integrator::restart_at_surface`]).
    left_mode: Vec<i8>,
    left_event: Vec<usize>,
    /// Per switching function: on a hold placed by a restart loop, which
    /// a side's non-finite field does not end (see [`Integrator::leaves_surface`]).
    looped: Vec<bool>,
    span: f64,
    te_idx: usize,
    stopped: bool,
}

fn invalid(what: &'static str, t: f64, x: &[f64]) -> SolverError {
    SolverError {
        kind: SolverErrorKind::InvalidInput(what),
        t,
        x: x.to_vec(),
        stats: Stats::default(),
    }
}

/// Emits every grid time in `(.., t_hi]` from `grid[*gi..]`, by the dense
/// output `dense` of the stretch that ends at `t_hi` (`x_hi` exactly at
/// `t_hi`). The caller guarantees that the stretch starts at or before
/// `grid[*gi]` (see [`Integrator`]'s invariant on `t`: every grid time up to
/// it has been emitted). Errors: component `i` of an interpolated state is
/// not finite (nothing is emitted for that time), or the output function
/// returned `false` (the time was emitted).
fn emit(
    dense: &mut dyn FnMut(f64, &mut [f64]),
    t_hi: f64,
    x_hi: &[f64],
    grid: &[f64],
    gi: &mut usize,
    ybuf: &mut [f64],
    row: &mut dyn FnMut(f64, &[f64]) -> bool,
) -> Result<(), SolverErrorKind> {
    while *gi < grid.len() && grid[*gi] <= t_hi {
        let tg = grid[*gi];
        let go_on = if tg == t_hi {
            row(tg, x_hi)
        } else {
            dense(tg, ybuf);
            if let Some(i) = ybuf.iter().position(|v| !v.is_finite()) {
                return Err(SolverErrorKind::NonFinite { state: i });
            }
            row(tg, ybuf)
        };
        *gi += 1;
        if !go_on {
            return Err(SolverErrorKind::Stopped);
        }
    }
    Ok(())
}

/// Hands on the row at `(t, x)`: its blend ([`Eval::row_blend`]), then
/// `output(t, x, blend)`.
fn hand_row<S: OdeSystem + ?Sized>(
    sys: &mut S,
    ev: &mut Eval,
    blend: &mut RowBlend,
    t: f64,
    x: &[f64],
    output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
) -> bool {
    ev.row_blend(sys, t, x, blend);
    output(t, x, blend)
}

/// Checks the arguments of [`Integrator::new`]: `x0` and the tolerances of
/// length `n`, finite and positive where they must be, and `t0 <= t_end`
/// both finite.
fn check_start(
    n: usize,
    t0: f64,
    x0: &[f64],
    t_end: f64,
    opts: &SolverOptions,
) -> Result<(), SolverError> {
    if x0.len() != n {
        return Err(invalid("x0 length differs from n_states()", t0, x0));
    }
    if opts.atol.len() != n {
        return Err(invalid("atol length differs from n_states()", t0, x0));
    }
    if !(opts.atol_growth.is_empty() || opts.atol_growth.len() == n) {
        return Err(invalid(
            "atol_growth must be empty or of length n_states()",
            t0,
            x0,
        ));
    }
    if !(opts.rtol > 0.0 && opts.rtol.is_finite()) {
        return Err(invalid("rtol must be positive and finite", t0, x0));
    }
    if opts.atol.iter().any(|a| !(a.is_finite() && *a >= 0.0))
        || opts
            .atol_growth
            .iter()
            .any(|a| !(a.is_finite() && *a >= 0.0))
    {
        return Err(invalid("atol entries must be finite and >= 0", t0, x0));
    }
    if opts.h_max.is_nan() || opts.h_max <= 0.0 || opts.max_steps == 0 {
        return Err(invalid("h_max and max_steps must be positive", t0, x0));
    }
    // One condition, not a nested `if let`: emitted code is linted
    // under edition 2024 too, where clippy wants that collapsed into a
    // let chain, which edition 2021 does not have.
    if opts.h0.is_some_and(|h0| !(h0 > 0.0 && h0.is_finite())) {
        return Err(invalid("h0 must be positive and finite", t0, x0));
    }
    if !t0.is_finite() || !t_end.is_finite() || t_end < t0 {
        return Err(invalid(
            "t0 and t_end must be finite with t_end >= t0",
            t0,
            x0,
        ));
    }
    if x0.iter().any(|v| !v.is_finite()) {
        return Err(invalid("x0 must be finite", t0, x0));
    }
    Ok(())
}

impl Integrator {
    /// Prepares an integration from `(t0, x0)`. `t_end` is the intended end
    /// (it sizes the Auto stiffness test, the Zeno window `1e-9 * (t_end -
    /// t0)` and the failure window of the recovery; later calls may go beyond
    /// it). Evaluates the switching functions at `(t0, x0)` and sets the modes
    /// to their signs; for `Method::Auto` runs [`choose_method`].
    pub fn new<S: OdeSystem + ?Sized>(
        sys: &mut S,
        t0: f64,
        x0: &[f64],
        t_end: f64,
        opts: &SolverOptions,
    ) -> Result<Self, SolverError> {
        let n = sys.n_states();
        let ns = sys.n_switches();
        check_start(n, t0, x0, t_end, opts)?;
        let mut g = vec![0.0; ns];
        if ns > 0 {
            sys.switches(t0, x0, &mut g);
        }
        let modes: Vec<i8> = g.iter().map(|&v| events::sign(v)).collect();
        let span = if t_end > t0 {
            t_end - t0
        } else {
            t0.abs().max(1.0)
        };
        // The implicit methods' linear algebra, when the run may use one:
        // asked for, `auto`, or a fallback of the recovery.
        let structure = if opts.method == Method::Dopri5 && !opts.recover {
            Err(TooLarge { n })
        } else {
            Structure::of(sys)
        };
        let method = match opts.method {
            Method::Auto => choose_method(sys, t0, x0, &modes, span, &structure),
            m => m,
        };
        if let (Method::Radau5 | Method::Rodas4, Err(too_large)) = (method, &structure) {
            return Err(SolverError {
                kind: SolverErrorKind::TooLarge { n: too_large.n },
                t: t0,
                x: x0.to_vec(),
                stats: Stats::default(),
            });
        }
        let mut opts = opts.clone();
        let auto = opts.method == Method::Auto;
        opts.method = method;
        let fallbacks = opts.recover || auto;
        let log = MethodLog::new();
        let methods = Methods::new(sys, &structure, method, fallbacks);
        let linear_algebra = match &structure {
            Ok(s) if methods.has(Method::Radau5) || methods.has(Method::Rodas4) => s.name(),
            _ => "none",
        };
        Ok(Integrator {
            n,
            ns,
            h0_pending: opts.h0,
            auto,
            stiff_choice: stiff_method(n, &structure),
            linear_algebra,
            methods,
            rec: Recovery::new(method),
            stiffness: Stiffness::default(),
            stiff_found: None,
            log,
            recovery: RecoveryStats::default(),
            opts,
            t: t0,
            x: x0.to_vec(),
            peak: x0.iter().map(|v| v.abs()).collect(),
            h: 0.0,
            ev: Eval::new(modes, n, span),
            g,
            g_new: vec![0.0; ns],
            g_tmp: vec![0.0; ns],
            xr: vec![0.0; n],
            ybuf: vec![0.0; n],
            blend: RowBlend::new(ns),
            scratch: Scratch::new(n, ns),
            zeno: Zeno::new(ns, span),
            left_mode: vec![0; ns],
            left_event: vec![usize::MAX; ns],
            looped: vec![false; ns],
            span,
            te_idx: 0,
            stopped: false,
        })
    }

    /// The current time.
    pub fn t(&self) -> f64 {
        self.t
    }
    /// The state at the current time.
    pub fn x(&self) -> &[f64] {
        &self.x
    }
    /// The frozen modes.
    pub fn modes(&self) -> &[i8] {
        &self.ev.modes
    }
    /// Cumulative work counters.
    pub fn stats(&self) -> &Stats {
        &self.ev.stats
    }
    /// The method in use now (never `Auto`).
    pub fn method(&self) -> Method {
        self.methods.active()
    }
    /// Which method covered which span of time so far.
    pub fn method_log(&self) -> &MethodLog {
        &self.log
    }
    /// Where a run on DOPRI5 that the caller chose (not `auto`, which
    /// switches instead) was first found stiff, by Hairer's test (its steps
    /// held back by stability, not accuracy) or by stepping from one
    /// switching event to the next: the time and the state that carried
    /// the stiffness ([`super::Dopri5::stiff_state`]).
    pub fn stiff_found(&self) -> Option<(f64, usize)> {
        self.stiff_found
    }
    /// What the recovery from failures did so far.
    pub fn recovery_stats(&self) -> RecoveryStats {
        self.recovery
    }
    /// The largest magnitude each state has reached so far.
    pub fn peak(&self) -> &[f64] {
        &self.peak
    }
    /// The current absolute tolerance of each state.
    pub fn atol(&self) -> &[f64] {
        &self.opts.atol
    }
    /// The linear algebra of the method: `dense`, `banded`, `sparse`, or
    /// `none` (DOPRI5).
    pub fn linear_algebra(&self) -> &'static str {
        self.linear_algebra
    }
    /// The step size proposed for the next step (0: fresh start pending).
    pub fn step_size(&self) -> f64 {
        self.h
    }
    /// Whether the run ended at `t()` because the system's terminal
    /// condition holds ([`OdeSystem::stop`]); later calls do not advance.
    pub fn stopped(&self) -> bool {
        self.stopped
    }

    /// Replaces the state (e.g. an outside reset in a real-time loop):
    /// switching functions re-evaluated, modes set to their signs (Zeno holds
    /// kept), the method restarted.
    pub fn set_state<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
    ) -> Result<(), SolverError> {
        if x.len() != self.n || !t.is_finite() || x.iter().any(|v| !v.is_finite()) {
            return Err(invalid("set_state needs a finite state of length n", t, x));
        }
        self.t = t;
        self.x.copy_from_slice(x);
        if self.ns > 0 {
            sys.switches(t, x, &mut self.g);
        }
        for k in 0..self.ns {
            let m = if self.zeno.is_held(k) {
                0
            } else {
                events::sign(self.g[k])
            };
            self.ev.set_mode(k, m);
        }
        self.methods.reset();
        self.h = 0.0;
        self.te_idx = 0;
        self.stopped = false;
        Ok(())
    }

    fn error(&self, kind: SolverErrorKind) -> SolverError {
        SolverError {
            kind,
            t: self.t,
            x: self.x.clone(),
            stats: self.ev.stats.clone(),
        }
    }

    /// Advances exactly to `t_target` (the last step is shortened to land on
    /// it): afterwards `t() == t_target`.
    pub fn advance_to<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_target: f64,
    ) -> Result<(), SolverError> {
        self.advance_with_output(sys, t_target, &[], &mut |_, _, _| true)
    }

    /// The round-off limit of the step size at time `t`.
    fn h_min(&self, t: f64) -> f64 {
        1e-14 * t.abs().max(self.span)
    }

    /// Advances exactly to `t_end`, calling `output(t, x, blend)` for every time of
    /// `grid` (non-decreasing, within `[t(), t_end]`; a time equal to `t()` is
    /// output with the current state) from the dense output, with exact hits
    /// at step ends. `output` returns `false` to stop the run there (error
    /// kind `Stopped`). On failure the rows already output stay output and the
    /// error carries the last accepted `(t, x)`. At most `max_steps` step
    /// attempts per call. `blend` says how the row combines the sides of the
    /// switching functions on their surface ([`Eval::row_blend`]; `count`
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
    fn emit_step<S: OdeSystem + ?Sized>(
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
    fn move_to_xr(&mut self, t: f64) {
        self.t = t;
        self.x.copy_from_slice(&self.xr);
    }

    /// Grows each state's absolute tolerance with the magnitude it has
    /// reached ([`tolerance::grow`]).
    fn grow_tolerances(&mut self) {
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
struct Failures {
    last: Failure,
    h_first: f64,
}

impl Failures {
    /// No failure yet.
    fn none() -> Self {
        Failures {
            last: Failure::ErrorTest,
            h_first: f64::NAN,
        }
    }

    /// A failed attempt of step size `h`.
    fn record(&mut self, fail: Failure, h: f64) {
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

/// Integrates from `(t0, x0)` and calls `output(t, x)` at every time of
/// `t_out` (non-decreasing, `t_out[0] == t0`, last = `t_end`) from the dense
/// output: a row at exactly each grid time, the first with `x0`, the last at
/// exactly `t_end`. On failure the rows already output stay output; the error
/// carries the last accepted `(t, x)` and the work done.
pub fn integrate<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t0: f64,
    x0: &[f64],
    t_out: &[f64],
    opts: &SolverOptions,
    output: &mut dyn FnMut(f64, &[f64]) -> bool,
) -> Result<Stats, SolverError> {
    if t_out.first() != Some(&t0) {
        return Err(invalid("t_out must start at t0", t0, x0));
    }
    let t_end = t_out[t_out.len() - 1];
    let mut integ = Integrator::new(sys, t0, x0, t_end, opts)?;
    integ.advance_with_output(sys, t_end, t_out, &mut |t, x, _| output(t, x))?;
    Ok(integ.ev.stats.clone())
}
