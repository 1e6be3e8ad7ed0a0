//! The integration driver: the reusable [`Integrator`] (state kept between
//! calls, for a real-time loop) and [`integrate`] on a time grid built on it.
//! It owns time, step limits, tolerances, time events, switching events, the
//! Zeno guard, the choice of method and the recovery from failures, and
//! output; the methods only attempt single steps.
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
//!
//! Failure policy: when the step size falls below the round-off limit, the
//! remedies of [`super::recovery`] are tried before the run reports the
//! failure. `auto` starts on [`choose_method`]'s method and, on DOPRI5,
//! switches to its stiff method when Hairer's test finds the problem stiff.
//!
//! Terminal condition ([`OdeSystem::stop`]): checked at the start, after
//! each event and at each step end; when it first holds at a step end, the
//! first time it holds is located on the dense output (bisection of its
//! truth, to the same tolerance as a crossing). The run ends there, with a
//! last row at that time ([`Integrator::stopped`]).
//!
//! No allocation in the step loop (only when building an error). This file
//! must not use any external crate, `crate::` path or `unsafe`: it is pasted
//! verbatim into generated code.

use super::events::{self, RowBlend, Zeno};
use super::linear::{Structure, TooLarge};
use super::methods::Methods;
use super::recovery::{MethodLog, Recovery, RecoveryStats, Stiffness};
use super::restart::{starting_step, surface_restart, Scratch};
use super::{
    choose_method, stiff_method, tolerance, Eval, Failure, Method, OdeSystem, SolverError,
    SolverErrorKind, SolverOptions, Stats, StepOutcome,
};

/// Failures on a non-finite value at one point before a switching function
/// that sits on its surface is put on hold.
const NONFINITE_HOLD: u32 = 3;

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

    /// Makes `m` the method in use from a fresh start.
    fn switch_method(&mut self, m: Method) {
        if self.methods.switch_to(m) {
            self.stiffness.reset();
            self.h = 0.0;
            self.h0_pending = None;
        }
    }

    /// The remedies of [`super::recovery`] at a point where the step size
    /// collapsed (`h_fail`: the first step size that failed there). `Err`:
    /// every remedy has been tried; the run reports `last`.
    fn recover<S: OdeSystem + ?Sized>(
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
    /// state within `s_max`: on success the state is at the crossing, the
    /// modes set there (through the Zeno guard) and the method restarted.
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
        // The rows on the way: the restart's Euler line `x + (tau - t) f0`
        // (within the tolerance by its error test) to the surface, then the
        // move off it along the new modes' field `f1`. The next step starts
        // at `t_c`; its dense output does not reach back before it.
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
        if let Err(kind) = emit(
            line,
            t_c,
            &self.xr,
            grid,
            gi,
            &mut self.ybuf,
            &mut |t, x| hand_row(sys, ev, blend, t, x, output),
        ) {
            if kind == SolverErrorKind::Stopped {
                self.t = t_c;
                self.x.copy_from_slice(&self.xr);
            }
            return Err(kind);
        }
        self.log.step(self.methods.active(), self.t, t_c);
        self.t = t_c;
        self.x.copy_from_slice(&self.xr);
        tolerance::grow(
            &mut self.opts.atol,
            &self.opts.atol_growth,
            &mut self.peak,
            &self.x,
        );
        self.g.copy_from_slice(&self.g_tmp);
        let event = self.ev.stats.events;
        for k in 0..self.ns {
            let new = self.scratch.new_modes[k];
            if new == self.ev.modes[k] {
                continue;
            }
            // A restart that sends a function straight back to the mode it
            // left at the event just before: the two modes hand the state
            // to each other on the surface (a side's law undefined beside
            // it). Hold the function there instead of looping.
            let back = new == self.left_mode[k] && self.left_event[k].wrapping_add(1) == event;
            if back && !self.zeno.is_held(k) {
                self.zeno.hold(k, t_c);
                self.ev.set_mode(k, 0);
                self.ev.stats.zeno_holds += 1;
                self.recovery.surface_holds += 1;
                self.left_event[k] = usize::MAX;
                self.looped[k] = true;
            } else {
                self.set_mode(k, new, t_c);
            }
        }
        self.methods.reset();
        self.h = 0.0;
        Ok(true)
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
                self.zeno.hold(k, t);
                self.ev.set_mode(k, 0);
                self.ev.stats.zeno_holds += 1;
                self.recovery.surface_holds += 1;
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
    fn after_accepted(&mut self) {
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
    fn after_event(&mut self) {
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
        let mut last_fail = Failure::ErrorTest;
        // The first step size that failed since the last accepted step.
        let mut h_fail = f64::NAN;
        while self.t < t_end {
            let t = self.t;
            let te = {
                let tev = sys.time_events();
                while self.te_idx < tev.len() && tev[self.te_idx] <= t {
                    self.te_idx += 1;
                }
                tev.get(self.te_idx).copied()
            };
            let t_lim = te.map_or(t_end, |e| e.min(t_end));
            let t_lim = if self.ns > 0 {
                t_lim.min(self.zeno.next_release().max(t))
            } else {
                t_lim
            };
            let h_min = self.h_min(t);
            if self.h <= 0.0 {
                let limit = self.opts.h_max.min(t_lim - t);
                self.h = match self.h0_pending.take() {
                    Some(h0) => h0.min(self.opts.h_max),
                    None => match starting_step(
                        sys,
                        &mut self.ev,
                        t,
                        &self.x,
                        self.opts.rtol,
                        &self.opts.atol,
                        self.methods.hinit_order(),
                        limit,
                        100.0 * h_min,
                        &mut self.scratch,
                    ) {
                        Ok(h) => h,
                        Err(i) => {
                            last_fail = Failure::NonFinite(i);
                            match self.recover(sys, h_min, last_fail, grid, &mut gi, output) {
                                Ok(()) => continue,
                                Err(kind) => return Err(self.error(kind)),
                            }
                        }
                    },
                };
            }
            self.h = self.h.min(self.opts.h_max);
            if self.h.is_nan() || self.h < h_min {
                let first = if h_fail.is_nan() { h_min } else { h_fail };
                match self.recover(sys, first, last_fail, grid, &mut gi, output) {
                    Ok(()) => {
                        h_fail = f64::NAN;
                        last_fail = Failure::ErrorTest;
                        continue;
                    }
                    Err(kind) => return Err(self.error(kind)),
                }
            }
            let landing = t + 1.01 * self.h >= t_lim;
            let mut h = if landing { t_lim - t } else { self.h };
            if landing && te == Some(t_lim) {
                // Stage times stay strictly before a time event, so that a jump
                // at it (`t >= te`) is not seen by the step that ends there.
                while h > 0.0 && t + h >= t_lim {
                    h = h.next_down();
                }
                if h <= 0.0 {
                    // The event is the next floating-point time: step over it
                    // (a row there has the state as it is).
                    let x = &self.x;
                    let same = &mut |_: f64, out: &mut [f64]| out.copy_from_slice(x);
                    let (ev, blend) = (&mut self.ev, &mut self.blend);
                    let emitted = emit(
                        same,
                        t_lim,
                        x,
                        grid,
                        &mut gi,
                        &mut self.ybuf,
                        &mut |t, x| hand_row(sys, ev, blend, t, x, output),
                    );
                    self.t = t_lim;
                    if let Err(kind) = emitted {
                        return Err(self.error(kind));
                    }
                    self.methods.reset();
                    self.h = 0.0;
                    continue;
                }
            }
            if attempts >= self.opts.max_steps {
                return Err(self.error(SolverErrorKind::TooManySteps));
            }
            attempts += 1;
            let outcome = self.methods.step(
                sys,
                &mut self.ev,
                t,
                &self.x,
                h,
                self.opts.rtol,
                &self.opts.atol,
            );
            let (fail, h_retry) = match outcome {
                StepOutcome::Accepted { h_next } => (None, h_next),
                StepOutcome::Rejected { h_next } => (Some(Failure::ErrorTest), h_next),
                StepOutcome::NonFinite { state } => (Some(Failure::NonFinite(state)), 0.25 * h),
                StepOutcome::NewtonFailed { h_next } => (Some(Failure::Newton), h_next),
                StepOutcome::Singular { h_next } => (Some(Failure::Singular), h_next),
            };
            if let Some(fail) = fail {
                self.ev.stats.rejected += 1;
                last_fail = fail;
                if h_fail.is_nan() {
                    h_fail = h;
                }
                self.h = h_retry;
                // A law undefined past its switch in the frozen mode: step
                // to the switching point instead of shrinking towards it.
                let recover = self.opts.recover || self.auto;
                if matches!(fail, Failure::NonFinite(_)) && self.ns > 0 && recover {
                    let repeated = self.rec.nonfinite_at(t, self.span) >= NONFINITE_HOLD;
                    let restarted = match self.restart_at_surface(sys, h, grid, &mut gi, output) {
                        Ok(r) => r,
                        Err(kind) => return Err(self.error(kind)),
                    };
                    if restarted || (repeated && self.hold_at_surface(sys, h)) {
                        last_fail = Failure::ErrorTest;
                        h_fail = f64::NAN;
                    }
                }
                continue;
            }
            let h_next = h_retry;
            last_fail = Failure::ErrorTest;
            h_fail = f64::NAN;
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
                let t_s = self.locate_stop(sys, t, t_new)?;
                // A borrow of the field alone: emitted code is edition 2015, whose
                // closures capture all of `self`.
                let (ev, blend) = (&mut self.ev, &mut self.blend);
                let methods = &self.methods;
                if let Err(kind) = emit(
                    &mut |tau, out| methods.dense(tau, out),
                    t_s,
                    &self.xr,
                    grid,
                    &mut gi,
                    &mut self.ybuf,
                    &mut |t, x| hand_row(sys, ev, blend, t, x, output),
                ) {
                    return Err(self.error(kind));
                }
                self.log.step(self.methods.active(), self.t, t_s);
                self.t = t_s;
                self.x.copy_from_slice(&self.xr);
                self.ev.stats.steps += 1;
                return self.finish_stop(sys, grid, gi, output);
            }
            let (ev, blend) = (&mut self.ev, &mut self.blend);
            let methods = &self.methods;
            let emitted = emit(
                &mut |tau, out| methods.dense(tau, out),
                t_new,
                self.methods.x_new(),
                grid,
                &mut gi,
                &mut self.ybuf,
                &mut |t, x| hand_row(sys, ev, blend, t, x, output),
            );
            if let Err(kind) = emitted {
                if kind == SolverErrorKind::Stopped {
                    self.accept(t_new);
                }
                return Err(self.error(kind));
            }
            self.accept(t_new);
            self.g.copy_from_slice(&self.g_new);
            self.h = if landing { h_next.max(self.h) } else { h_next };
            // Zeno holds that ended, or whose function left its surface
            // (see [`Integrator::leaves_surface`]): back to the true sign, so
            // that its crossings are located again. A hold that ends while
            // its function still slides is renewed instead: released there,
            // the mode would chatter across the surface until held again. An early end counts as
            // an event for the chatter test of DOPRI5 (the function left its
            // surface as at a crossing).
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
            // A time event: stop, re-read the modes, restart.
            if landing && te == Some(t_lim) {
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
        Ok(())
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

    /// Takes the state at the end of the step just accepted (to `t_new`):
    /// the time, the state, the counters, the method log and the tolerances.
    fn accept(&mut self, t_new: f64) {
        self.log.step(self.methods.active(), self.t, t_new);
        self.t = t_new;
        self.x.copy_from_slice(self.methods.x_new());
        self.ev.stats.steps += 1;
        tolerance::grow(
            &mut self.opts.atol,
            &self.opts.atol_growth,
            &mut self.peak,
            &self.x,
        );
    }

    /// Checks the signs at the end of the step just accepted by the method
    /// (`g_new` at `t_new`). Returns `Ok(true)` if an event was handled (the
    /// step was discarded or cut short and the method restarted).
    fn handle_events<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_new: f64,
        grid: &[f64],
        gi: &mut usize,
        output: &mut dyn FnMut(f64, &[f64], &RowBlend) -> bool,
    ) -> Result<bool, SolverError> {
        let ns = self.ns;
        let mut any = false;
        let mut from_zero = false;
        for k in 0..ns {
            if !self.zeno.is_held(k) && events::crossed(self.ev.modes[k], self.g_new[k]) {
                any = true;
                from_zero |= self.ev.modes[k] == 0;
            }
        }
        if !any {
            return Ok(false);
        }
        self.ev.stats.events += 1;
        let t_a = self.t;
        if from_zero {
            // Mode 0 at the step start and non-zero now: an event at t_a.
            for k in 0..ns {
                if !self.zeno.is_held(k) && self.ev.modes[k] == 0 {
                    let s = events::sign(self.g_new[k]);
                    if s != 0 {
                        self.set_mode(k, s, t_a);
                    }
                }
            }
            self.methods.reset();
            self.h = 0.0;
            return Ok(true);
        }
        // The earliest crossing among the mismatched functions.
        let tol = events::root_tolerance(t_a, t_new);
        let mut t_r = t_new;
        for k in 0..ns {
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
        // The state at t_r: the accepted step end, or interpolated.
        if t_r == t_new {
            self.xr.copy_from_slice(self.methods.x_new());
        } else {
            self.methods.dense(t_r, &mut self.xr);
        }
        if let Some(i) = self.xr.iter().position(|v| !v.is_finite()) {
            return Err(self.error(SolverErrorKind::NonFinite { state: i }));
        }
        let stepped = t_r > t_a;
        if stepped {
            let (ev, blend) = (&mut self.ev, &mut self.blend);
            let methods = &self.methods;
            if let Err(kind) = emit(
                &mut |tau, out| methods.dense(tau, out),
                t_r,
                &self.xr,
                grid,
                gi,
                &mut self.ybuf,
                &mut |t, x| hand_row(sys, ev, blend, t, x, output),
            ) {
                if kind == SolverErrorKind::Stopped {
                    self.t = t_r;
                    self.x.copy_from_slice(&self.xr);
                }
                return Err(self.error(kind));
            }
            self.ev.stats.steps += 1;
            self.log.step(self.methods.active(), t_a, t_r);
        }
        self.t = t_r;
        self.x.copy_from_slice(&self.xr);
        tolerance::grow(
            &mut self.opts.atol,
            &self.opts.atol_growth,
            &mut self.peak,
            &self.x,
        );
        sys.switches(t_r, &self.x, &mut self.g);
        for k in 0..ns {
            let mode = self.ev.modes[k];
            if self.zeno.is_held(k) {
                continue;
            }
            // The side at t_r, or, for a function exactly 0 there, the side
            // the step went on to.
            let s = if events::crossed(mode, self.g[k]) {
                events::sign(self.g[k])
            } else if self.g[k] == 0.0 && events::crossed(mode, self.g_new[k]) {
                events::sign(self.g_new[k])
            } else {
                continue;
            };
            self.set_mode(k, s, t_r);
        }
        self.methods.reset();
        self.h = 0.0;
        if stepped {
            self.after_accepted();
        }
        Ok(true)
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
        if t_s == t_b {
            self.xr.copy_from_slice(self.methods.x_new());
        } else {
            self.methods.dense(t_s, &mut self.xr);
        }
        match self.xr.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(self.error(SolverErrorKind::NonFinite { state: i })),
            None => Ok(t_s),
        }
    }

    /// Ends the run at the current `(t, x)` for the terminal condition: a
    /// last row there unless the grid's last row is there already.
    fn finish_stop<S: OdeSystem + ?Sized>(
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

    /// Sets mode `k` to `s` at an event at time `t`, through the Zeno guard.
    fn set_mode(&mut self, k: usize, s: i8, t: f64) {
        self.left_mode[k] = self.ev.modes[k];
        self.left_event[k] = self.ev.stats.events;
        if self.zeno.record(k, t) {
            self.ev.set_mode(k, 0);
            self.ev.stats.zeno_holds += 1;
        } else {
            self.ev.set_mode(k, s);
        }
    }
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
