//! The integration driver: the reusable [`Integrator`] (state kept between
//! calls, for a real-time loop) and [`integrate`] on a time grid built on it.
//! It owns time, step limits, tolerances, time events, switching events, the
//! Zeno guard, the choice of method and the recovery from failures, and
//! output; the methods only attempt single steps.
//!
//! The step loop ([`Integrator::advance_with_output`]) is in [`stepping`],
//! the events at a step's end and the terminal condition in [`crossings`],
//! the recovery from failures and the stiffness switch (the failure
//! policy) in [`remedies`]; this file has the integrator's state, its
//! start and what it tells.
//!
//! No allocation in the step loop (only when building an error). These files
//! must not use any external crate, `crate::` path or `unsafe`: they are
//! pasted verbatim into generated code.

pub mod crossings;
pub mod remedies;
pub mod stepping;

use super::events::{self, RowBlend, Zeno};
use super::linear::{Structure, TooLarge};
use super::methods::Methods;
use super::recovery::{MethodLog, Recovery, RecoveryStats, Stiffness};
use super::restart::Scratch;
use super::{
    choose_method, stiff_method, Eval, Method, OdeSystem, SolverError, SolverErrorKind,
    SolverOptions, Stats,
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
    /// The system has periodic inputs whose rate changes in time: every
    /// step is bounded by [`OdeSystem::varying_step_limit`] at both ends.
    varying: bool,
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
            varying: sys.has_varying_inputs(),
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
