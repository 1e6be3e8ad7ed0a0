//! The settings of a run, `bgc sim`'s defaults for what a model leaves
//! out, and the output grid: the one copy of these rules. The interpreter
//! (`sim::plan`) resolves its settings with [`Given::resolve`] after
//! checking them; emitted code's `Settings::new` calls the same function
//! on its `sim` block evaluated for the parameter values.
//!
//! Pasted into emitted code with or without the solver, so this file uses
//! nothing but `std` (no external crate, `crate::` path, `unsafe`, nor any
//! other module of the runtime).

/// The end time when the model gives none: `t_start + DEFAULT_T_END` \[s\].
pub const DEFAULT_T_END: f64 = 10.0;
/// The number of output intervals when the model gives no `dt`.
pub const DEFAULT_INTERVALS: f64 = 1000.0;
/// Relative tolerance when the model gives none.
pub const DEFAULT_RTOL: f64 = 1e-6;
/// Absolute tolerance, as a fraction of each state's scale, when the model
/// gives none and its `rtol` is the default or looser (see [`default_atol`]).
pub const DEFAULT_ATOL: f64 = 1e-8;
/// The default absolute tolerance over the relative one it goes with: the
/// ratio of the defaults, kept when `rtol` is tightened.
pub const ATOL_PER_RTOL: f64 = DEFAULT_ATOL / DEFAULT_RTOL;
/// The tightest default absolute tolerance, whatever `rtol`: a state
/// that starts on the infinite slope of a square root at zero (an orifice
/// at rest) cannot be started by any step above the round-off limit once
/// its absolute tolerance is far below this.
pub const MIN_DEFAULT_ATOL: f64 = 1e-10;
/// Step attempts allowed when nothing gives a limit.
pub const DEFAULT_MAX_STEPS: usize = 5_000_000;
/// The most output rows of one run (`(t_end - t_start) / dt + 1`).
pub const MAX_ROWS: f64 = 1e7;
/// The relative tolerances a run accepts: from about 45 machine epsilons
/// (below, no step can meet it) to 10 % (above, the answer is wrong by
/// more than the tolerance says).
pub const RTOL_RANGE: (f64, f64) = (1e-14, 0.1);
/// The absolute tolerances a run accepts, as fractions of each state's
/// scale: above 10 %, a state is not controlled; below 1e-100, an error
/// estimate divided by it overflows.
pub const ATOL_RANGE: (f64, f64) = (1e-100, 0.1);

/// What a model's `sim` block (or a command line) gives of a run's
/// settings, `None` where it says nothing. The values are taken as they
/// are: checking them is the caller's business (the interpreter refuses
/// bad ones with diagnostics before it resolves).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Given {
    /// Start time \[s\] (`t_start`; default 0).
    pub t_start: Option<f64>,
    /// End time \[s\] (`t_end`; default `t_start + DEFAULT_T_END`).
    pub t_end: Option<f64>,
    /// Interval between output rows \[s\] (`dt`; default the span over
    /// `DEFAULT_INTERVALS`).
    pub dt: Option<f64>,
    /// Relative tolerance (`rtol`; default `DEFAULT_RTOL`).
    pub rtol: Option<f64>,
    /// Absolute tolerance as a fraction of each state's scale (`atol`;
    /// default [`default_atol`] of the run's `rtol`).
    pub atol: Option<f64>,
    /// Largest solver step \[s\] (`max_step`; default no limit).
    pub max_step: Option<f64>,
    /// Most step attempts (`max_steps`; default `DEFAULT_MAX_STEPS`).
    pub max_steps: Option<usize>,
}

/// The resolved settings of a run (the method apart, which belongs to the
/// solver).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Start time \[s\]: the initial state is the state then.
    pub t_start: f64,
    /// End time \[s\].
    pub t_end: f64,
    /// Interval between output rows \[s\].
    pub dt: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance as a fraction of each state's scale.
    pub atol: f64,
    /// Largest solver step \[s\] (infinite: no limit).
    pub max_step: f64,
    /// Most step attempts before the solver gives up.
    pub max_steps: usize,
}

impl Given {
    /// The settings with `bgc sim`'s defaults for what is not given:
    /// `t_start` 0, `t_end = t_start + DEFAULT_T_END`, `dt = (t_end -
    /// t_start) / DEFAULT_INTERVALS`, `DEFAULT_RTOL`, [`default_atol`], no
    /// step limit, `DEFAULT_MAX_STEPS`.
    pub fn resolve(&self) -> Settings {
        let t_start = self.t_start.unwrap_or(0.0);
        let t_end = self.t_end.unwrap_or(t_start + DEFAULT_T_END);
        let dt = self.dt.unwrap_or(default_dt(t_start, t_end));
        let rtol = self.rtol.unwrap_or(DEFAULT_RTOL);
        Settings {
            t_start,
            t_end,
            dt,
            rtol,
            atol: self.atol.unwrap_or(default_atol(rtol)),
            max_step: self.max_step.unwrap_or(f64::INFINITY),
            max_steps: self.max_steps.unwrap_or(DEFAULT_MAX_STEPS),
        }
    }
}

/// The absolute tolerance when none is given: `DEFAULT_ATOL`, or
/// `ATOL_PER_RTOL * rtol` when `rtol` is tighter than the default, down to
/// `MIN_DEFAULT_ATOL`. A
/// fixed `atol` would stop the error falling with `rtol`: a state whose
/// scale is near its magnitude is held to `rtol |x| + atol scale`, and
/// below `rtol = 1e-8` the second term would be all of it (a damped
/// oscillator run at `rtol = 1e-10` was 1e-7 off with every method).
pub fn default_atol(rtol: f64) -> f64 {
    (ATOL_PER_RTOL * rtol).clamp(MIN_DEFAULT_ATOL, DEFAULT_ATOL)
}

/// The interval between output rows when none is given.
fn default_dt(t_start: f64, t_end: f64) -> f64 {
    (t_end - t_start) / DEFAULT_INTERVALS
}

impl Settings {
    /// The output times: from `t_start` every `dt`, the last exactly `t_end`.
    pub fn grid(&self) -> Vec<f64> {
        output_grid(self.t_start, self.t_end, self.dt)
    }
}

/// The output times of a run: `t0`, then `t0 + k * dt` (computed as a
/// product, so the times do not drift from a sum of rounded increments)
/// for every `k` with `t0 + k * dt < t_end - 1e-9 * dt`, then `t_end`
/// exactly. Invalid arguments (non-finite, `dt <= 0`, `t_end < t0`) give
/// `[t0]`.
pub fn output_grid(t0: f64, t_end: f64, dt: f64) -> Vec<f64> {
    let mut grid = vec![t0];
    if !(t0.is_finite() && t_end.is_finite() && dt > 0.0 && dt.is_finite() && t_end > t0) {
        return grid;
    }
    let mut k = 1.0;
    loop {
        let t = t0 + k * dt;
        if t >= t_end - 1e-9 * dt {
            break;
        }
        grid.push(t);
        k += 1.0;
    }
    grid.push(t_end);
    grid
}
