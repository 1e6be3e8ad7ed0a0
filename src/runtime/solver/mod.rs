//! The numerical ODE solver core of bgc: the [`OdeSystem`] interface, options,
//! statistics and errors, the tolerance rule ([`tolerance`]), and the driver
//! ([`Integrator`], [`integrate`]) that runs the one-step methods (DOPRI5,
//! Radau5, Rodas4) with time events, switching-function events, the Zeno
//! guard, and the recovery from failures ([`recovery`]).
//!
//! These files use std only: no external crate, no `crate::` path, no
//! `unsafe`, no test modules; siblings are reached through `super::`. The code
//! generator pastes them verbatim into generated Rust as nested inline
//! modules, so they must compile with plain `rustc -D warnings` (editions
//! 2015 to 2024).
//! Nothing in the step loop allocates, hashes or looks up names: all
//! workspaces are allocated when the [`Integrator`] is created.

pub mod dopri5;
pub mod driver;
pub mod events;
pub mod linear;
pub mod methods;
pub mod radau5;
pub mod recovery;
pub mod restart;
pub mod rodas4;
pub mod sparse;
pub mod tolerance;

pub use self::dopri5::Dopri5;
pub use self::driver::{integrate, Integrator};
pub use self::radau5::Radau5;
pub use self::rodas4::Rodas4;
/// The dense and banded LU of the runtime ([`super::lu`]), which the
/// implicit methods use.
pub use super::lu;

use std::fmt;

/// What the solvers need from a model. Implemented by bgc's interpreter (a
/// compiled tape) and by emitted code.
///
/// Modes: `modes[k]` is `-1`, `0` or `+1`, the sign of switching function `k`
/// in the current mode. The solver sets it to the sign of `g_k` at the start
/// and after each event, and keeps it frozen in between, so that `rhs` and
/// `jacobian` are smooth in `x` between events.
pub trait OdeSystem {
    /// Number of states `n`.
    fn n_states(&self) -> usize;
    /// Number of switching functions: the conditions of if/else, comparisons,
    /// sign, abs, min, max in the model's laws.
    fn n_switches(&self) -> usize;
    /// `dx = f(t, x)` with every discontinuous choice frozen at `modes`.
    fn rhs(&mut self, t: f64, x: &[f64], modes: &[i8], dx: &mut [f64]);
    /// The exact Jacobian `df/dx` in the same frozen modes, **row-major**:
    /// `jac[i * n + j] = d f_i / d x_j`. Non-finite entries are replaced by 0
    /// by the solver (an infinite slope such as `d sqrt|P| / dP` at `P = 0` is
    /// a singular point whose secant slope over any step is finite).
    fn jacobian(&mut self, t: f64, x: &[f64], modes: &[i8], jac: &mut [f64]);
    /// The current (true, not frozen) values of all switching functions.
    fn switches(&mut self, t: f64, x: &[f64], g: &mut [f64]);
    /// Times where the right-hand side has a kink or jump in `t` alone (ramp
    /// corners, steps), sorted increasing; the solver stops exactly at each
    /// and restarts there.
    fn time_events(&self) -> &[f64];
    /// The longest step the model's periodic inputs allow
    /// (`runtime::model::input_step_limit`); the run takes the smaller of
    /// it and `max_step`. Default: no limit.
    fn input_step_limit(&self) -> f64 {
        f64::INFINITY
    }
    /// Whether the run must end at `(t, x)`: a terminal condition holds
    /// (with the true signs, like [`OdeSystem::switches`]). The driver asks
    /// at the start, after every step and at every event, and locates the
    /// first time it holds on the dense output. Default: never.
    fn stop(&mut self, _t: f64, _x: &[f64]) -> bool {
        false
    }
    /// Optional band structure `(lower, upper)` of the Jacobian; `None` = dense.
    fn bandwidth(&self) -> Option<(usize, usize)> {
        None
    }
    /// The banded Jacobian for `bandwidth() == Some((ml, mu))`: entry `(i, j)`
    /// (with `i - ml <= j <= i + mu`) at `band[i * (ml + mu + 1) + (j + ml - i)]`.
    /// Return `false` (the default) to let the solver approximate it by
    /// grouped finite differences (`ml + mu + 1` evaluations of `rhs`).
    fn jacobian_band(&mut self, _t: f64, _x: &[f64], _modes: &[i8], _band: &mut [f64]) -> bool {
        false
    }
    /// Optional sparsity pattern of the Jacobian: the `(row, col)` of every
    /// entry that may be nonzero, each once; `None` (the default) = unknown.
    /// A system that gives one must also give [`OdeSystem::jacobian_sparse`].
    fn sparsity(&self) -> Option<&[(usize, usize)]> {
        None
    }
    /// The Jacobian's entries at the positions of `sparsity()`, in its order.
    fn jacobian_sparse(&mut self, _t: f64, _x: &[f64], _modes: &[i8], _values: &mut [f64]) {}
}

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Dormand-Prince 5(4), explicit, for non-stiff systems.
    Dopri5,
    /// Radau IIA order 5, implicit (dense, banded or sparse linear algebra).
    Radau5,
    /// Rodas4, Rosenbrock 4(3), linearly implicit (dense, banded or sparse).
    Rodas4,
    /// Chosen at creation by [`choose_method`].
    Auto,
}

impl Method {
    /// Every method with its name (in models, on the command line), `auto`
    /// first.
    pub const ALL: &'static [(Method, &'static str)] = &[
        (Method::Auto, "auto"),
        (Method::Dopri5, "dopri5"),
        (Method::Radau5, "radau5"),
        (Method::Rodas4, "rodas4"),
    ];

    /// Looks a method up by name.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(m, _)| *m)
    }

    /// The name.
    pub fn name(self) -> &'static str {
        Method::ALL
            .iter()
            .find(|(m, _)| *m == self)
            .map_or("auto", |(_, n)| n)
    }
}

/// Solver options. Invariants checked at creation: `rtol > 0`, `atol.len() ==
/// n` with every entry finite and `>= 0`, `atol_growth` empty or of length
/// `n` with entries finite and `>= 0`, `h_max > 0`, `max_steps > 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverOptions {
    /// The method.
    pub method: Method,
    /// Relative tolerance (scalar).
    pub rtol: f64,
    /// Absolute tolerance, one per state (at the start: see `atol_growth`).
    pub atol: Vec<f64>,
    /// Per state, the factor of the largest magnitude seen: after every
    /// accepted step `atol[i] = max(atol[i], atol_growth[i] * |x_i|)`. Empty
    /// (or 0 for a state): the absolute tolerance stays as given.
    /// [`tolerance::state_tolerances`] fills both.
    pub atol_growth: Vec<f64>,
    /// First step; `None` = Hairer's starting-step heuristic.
    pub h0: Option<f64>,
    /// Largest step.
    pub h_max: f64,
    /// Most step attempts (accepted + rejected) in one run before `TooManySteps`.
    pub max_steps: usize,
    /// Try the remedies of [`recovery`] (a restart at a switching point, a
    /// fresh start, another method for a stretch) before reporting a
    /// collapse of the step size. `Auto` always recovers.
    pub recover: bool,
}

impl SolverOptions {
    /// Defaults for `n` states: Auto, `rtol = 1e-6`, `atol = 1e-8` (fixed),
    /// no step limit, 500 000 step attempts, recovery on.
    pub fn new(n: usize) -> Self {
        SolverOptions {
            method: Method::Auto,
            rtol: 1e-6,
            atol: vec![1e-8; n],
            atol_growth: Vec::new(),
            h0: None,
            h_max: f64::INFINITY,
            max_steps: 500_000,
            recover: true,
        }
    }
}

/// Work counters, cumulative over the life of an [`Integrator`].
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps (including steps cut short at an event).
    pub steps: usize,
    /// Rejected step attempts (error test, Newton failure, singular matrix, non-finite values).
    pub rejected: usize,
    /// Evaluations of `rhs`.
    pub rhs_evals: usize,
    /// Evaluations of the Jacobian.
    pub jac_evals: usize,
    /// LU factorisations (Radau5 counts its real and complex ones separately).
    pub lu_decomps: usize,
    /// Located switching events (one per event time, however many modes flip).
    pub events: usize,
    /// Times a chattering switching function was put on hold by the Zeno guard.
    pub zeno_holds: usize,
}

/// Why an integration failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SolverErrorKind {
    /// Inconsistent arguments (sizes, tolerances, unsorted or non-finite times).
    InvalidInput(&'static str),
    /// The step size fell below `1e-14 * max(|t|, span)` after repeated error-test failures.
    StepSizeTooSmall,
    /// The derivative (or an interpolated state) of `state` stayed non-finite
    /// down to the smallest step.
    NonFinite {
        /// Index of the first non-finite component.
        state: usize,
    },
    /// Radau5's Newton iteration kept failing down to the smallest step.
    NewtonFailed,
    /// The iteration matrix stayed singular down to the smallest step.
    SingularMatrix,
    /// More than `max_steps` step attempts.
    TooManySteps,
    /// An implicit method was asked for (or needed) but no linear algebra
    /// fits the system's `n` states (see `linear::Structure::of`).
    TooLarge {
        /// The number of states.
        n: usize,
    },
    /// The output function asked to stop (returned `false`).
    Stopped,
}

/// A failed integration: where it stopped, with the last accepted state.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverError {
    /// The reason.
    pub kind: SolverErrorKind,
    /// The time of the last accepted state.
    pub t: f64,
    /// The last accepted state.
    pub x: Vec<f64>,
    /// Work done until then.
    pub stats: Stats,
}

impl fmt::Display for SolverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            SolverErrorKind::InvalidInput(what) => write!(f, "invalid solver input: {what}"),
            SolverErrorKind::StepSizeTooSmall => write!(f, "step size too small at t = {}", self.t),
            SolverErrorKind::NonFinite { state } => {
                write!(
                    f,
                    "non-finite derivative of state {state} at t = {}",
                    self.t
                )
            }
            SolverErrorKind::NewtonFailed => {
                write!(f, "Newton iteration failed at t = {}", self.t)
            }
            SolverErrorKind::SingularMatrix => {
                write!(f, "singular iteration matrix at t = {}", self.t)
            }
            SolverErrorKind::TooManySteps => write!(f, "too many steps, stopped at t = {}", self.t),
            SolverErrorKind::TooLarge { n } => write!(
                f,
                "no linear algebra fits the {n} states: the Jacobian is neither banded nor sparse enough, and too large for a dense one"
            ),
            SolverErrorKind::Stopped => write!(f, "stopped by the output at t = {}", self.t),
        }
    }
}

impl std::error::Error for SolverError {}

/// The outcome of one step attempt of a method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// The step is accepted; the method holds the new state and dense output.
    Accepted {
        /// Proposed next step.
        h_next: f64,
    },
    /// The error test failed.
    Rejected {
        /// Proposed retry step.
        h_next: f64,
    },
    /// A stage derivative (or the new state) of `state` was NaN or infinite.
    NonFinite {
        /// First non-finite component.
        state: usize,
    },
    /// Newton did not converge even with a fresh Jacobian.
    NewtonFailed {
        /// Proposed retry step.
        h_next: f64,
    },
    /// The iteration matrix was singular.
    Singular {
        /// Proposed retry step.
        h_next: f64,
    },
}

impl StepOutcome {
    /// A step whose new state `y` (or its error estimate) is not finite:
    /// `NonFinite` at `y`'s first non-finite component (0 if `y` is
    /// finite and only the error norm overflowed).
    pub fn non_finite_in(y: &[f64]) -> Self {
        StepOutcome::NonFinite {
            state: y.iter().position(|v| !v.is_finite()).unwrap_or(0),
        }
    }
}

/// The frozen modes plus the work counters: every evaluation of the model by
/// a method goes through here. A switching function in mode 0 (on Zeno hold,
/// or exactly 0 when its mode was set) is evaluated as Filippov's convex
/// combination of its two sides ([`events::Filippov`]), in the right-hand
/// side and the Jacobian alike, so that a held surface gives the sliding
/// motion, not the law's middle value.
///
/// Invariant: `held` is at least the number of modes that are 0 (exactly
/// that number outside a Filippov evaluation, which sets a held mode to
/// `-1` and `+1` for a while), so that an evaluation with no function on
/// its surface, the common case, does not scan the modes. Change a mode
/// with [`Eval::set_mode`], or call [`Eval::recount`] after writing
/// `modes` directly.
#[derive(Debug, Clone)]
pub struct Eval {
    /// The frozen mode of each switching function (see the invariant).
    pub modes: Vec<i8>,
    held: usize,
    /// Work counters.
    pub stats: Stats,
    /// The workspace of the Filippov evaluation.
    pub filippov: events::Filippov,
}

impl Eval {
    /// Modes `modes` for `n` states, over an integration span `span`.
    pub fn new(modes: Vec<i8>, n: usize, span: f64) -> Self {
        let ns = modes.len();
        let mut ev = Eval {
            modes,
            held: 0,
            stats: Stats::default(),
            filippov: events::Filippov::new(n, ns, span),
        };
        ev.recount();
        ev
    }

    /// Sets the mode of switching function `k` to `m`, keeping the count of
    /// held modes.
    pub fn set_mode(&mut self, k: usize, m: i8) {
        let old = self.modes[k];
        if old == 0 && m != 0 {
            self.held -= 1;
        } else if old != 0 && m == 0 {
            self.held += 1;
        }
        self.modes[k] = m;
    }

    /// Counts the held modes again (after `modes` was written directly).
    pub fn recount(&mut self) {
        self.held = self.modes.iter().filter(|&&m| m == 0).count();
    }

    /// Whether some switching function may be in mode 0.
    fn any_held(&self) -> bool {
        self.held > 0
    }

    /// `dx = f(t, x)` in the frozen modes; `Err(i)`: `dx[i]` is the first
    /// non-finite component.
    pub fn rhs<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
    ) -> Result<(), usize> {
        if !self.any_held() || self.filippov.select(&self.modes) == 0 {
            sys.rhs(t, x, &self.modes, dx);
            self.stats.rhs_evals += 1;
        } else {
            sys.switches(t, x, &mut self.filippov.g0);
            self.field(sys, t, x, dx, 0);
        }
        match dx.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(i),
            None => Ok(()),
        }
    }

    /// The field with the blended functions from `level` on blended (see
    /// [`events::Filippov`]); `filippov.g0` holds the switching functions at
    /// `(t, x)`.
    fn field<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        out: &mut [f64],
        level: usize,
    ) {
        if level == self.filippov.count {
            sys.rhs(t, x, &self.modes, out);
            self.stats.rhs_evals += 1;
            return;
        }
        let (w, _, _) = self.corners(sys, t, x, level);
        let (lo, hi) = (&self.filippov.lo[level], &self.filippov.hi[level]);
        for i in 0..out.len() {
            out[i] = if w == 0.0 {
                lo[i]
            } else if w == 1.0 {
                hi[i]
            } else {
                lo[i] + w * (hi[i] - lo[i])
            };
        }
    }

    /// The fields of the two sides of the function blended at `level` (in
    /// `filippov.lo[level]`, `filippov.hi[level]`), its Filippov weight, and
    /// its rates along the two sides' fields (see [`Eval::side_rates`]).
    fn corners<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        level: usize,
    ) -> (f64, Option<f64>, Option<f64>) {
        let k = self.filippov.which[level];
        let mut lo = std::mem::take(&mut self.filippov.lo[level]);
        let mut hi = std::mem::take(&mut self.filippov.hi[level]);
        self.modes[k] = -1;
        self.field(sys, t, x, &mut lo, level + 1);
        self.modes[k] = 1;
        self.field(sys, t, x, &mut hi, level + 1);
        self.modes[k] = 0;
        let a = self.rate(sys, t, x, &lo, k);
        let b = self.rate(sys, t, x, &hi, k);
        self.filippov.lo[level] = lo;
        self.filippov.hi[level] = hi;
        (events::filippov_weight(self.filippov.g0[k], a, b), a, b)
    }

    /// The rates `dg_k/dt` of switching function `k` (in mode 0) at `(t,
    /// x)` along the field of its `-1` side and of its `+1` side (`None`:
    /// that field is not finite there), where the switching functions are
    /// `g` (the other functions in mode 0 as they stand). The function
    /// slides when both push towards its surface ([`events::sliding`]).
    pub fn side_rates<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        g: &[f64],
        k: usize,
    ) -> (Option<f64>, Option<f64>) {
        self.filippov.g0.copy_from_slice(g);
        self.filippov.which[0] = k;
        self.filippov.count = 1;
        let (_, a, b) = self.corners(sys, t, x, 0);
        (a, b)
    }

    /// `dg_k/dt` along the field `f` at `(t, x)` (a forward difference of
    /// the switching function), `None` if `f` is not finite.
    fn rate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        f: &[f64],
        k: usize,
    ) -> Option<f64> {
        if f.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let fl = &mut self.filippov;
        let d = fl.delta;
        for i in 0..x.len() {
            fl.y[i] = x[i] + d * f[i];
        }
        sys.switches(t + d, &fl.y, &mut fl.g1);
        let rate = (fl.g1[k] - fl.g0[k]) / d;
        rate.is_finite().then_some(rate)
    }

    /// The blend of a row at `(t, x)` (see [`events::RowBlend`]): the
    /// functions in mode 0 and their Filippov weights, computed as the
    /// field's are ([`Eval::corners`] at every level and side). Nothing
    /// (`count == 0`) when no function is in mode 0, at the cost of one test.
    /// The model evaluations are not counted in the work counters (they are
    /// the rows', not the solver's).
    pub fn row_blend<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        blend: &mut events::RowBlend,
    ) {
        blend.count = 0;
        if !self.any_held() || self.filippov.select(&self.modes) == 0 {
            return;
        }
        let counted = self.stats.rhs_evals;
        sys.switches(t, x, &mut self.filippov.g0);
        self.blend_weights(sys, t, x, 0, 0, &mut blend.weights);
        self.stats.rhs_evals = counted;
        blend.count = self.filippov.count;
        blend.which = self.filippov.which;
        blend.modes.copy_from_slice(&self.modes);
    }

    /// The weights of the blend from `level` on at tree node `node`.
    fn blend_weights<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        level: usize,
        node: usize,
        weights: &mut [f64],
    ) {
        if level == self.filippov.count {
            return;
        }
        let (w, _, _) = self.corners(sys, t, x, level);
        weights[node] = w;
        let k = self.filippov.which[level];
        for (child, m) in [(1, -1), (2, 1)] {
            self.modes[k] = m;
            self.blend_weights(sys, t, x, level + 1, 2 * node + child, weights);
        }
        self.modes[k] = 0;
    }

    /// For a Jacobian at `(t, x)`: the first function in mode 0, its mode set
    /// to the side of the larger Filippov weight, the weight `w` of the `+1`
    /// side, and the fields of both sides in `filippov.lo[0]`, `hi[0]`.
    /// `None`: no function is in mode 0.
    fn jacobian_blend<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
    ) -> Option<(usize, f64)> {
        if !self.any_held() || self.filippov.select(&self.modes) == 0 {
            return None;
        }
        sys.switches(t, x, &mut self.filippov.g0);
        let (w, _, _) = self.corners(sys, t, x, 0);
        Some((self.filippov.which[0], w))
    }

    /// The dense row-major Jacobian, non-finite entries replaced by 0.
    pub fn jacobian<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        jac: &mut [f64],
    ) {
        sys.jacobian(t, x, &self.modes, jac);
        self.stats.jac_evals += 1;
        sanitize(jac);
    }

    /// The banded Jacobian (layout of [`OdeSystem::jacobian_band`]) from the
    /// system or, if it has none, by grouped forward differences around
    /// `f0 = f(t, x)` using the scratch vectors `y` and `fy`. Non-finite
    /// entries are replaced by 0.
    pub fn jacobian_band<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        ml: usize,
        mu: usize,
        f0: &[f64],
        band: &mut [f64],
        y: &mut [f64],
        fy: &mut [f64],
    ) {
        self.stats.jac_evals += 1;
        if !sys.jacobian_band(t, x, &self.modes, band) {
            let n = x.len();
            let w = ml + mu + 1;
            band.iter_mut().for_each(|v| *v = 0.0);
            for group in 0..w.min(n) {
                y.copy_from_slice(x);
                let mut j = group;
                while j < n {
                    y[j] += (f64::EPSILON * x[j].abs().max(1e-5)).sqrt();
                    j += w;
                }
                sys.rhs(t, y, &self.modes, fy);
                self.stats.rhs_evals += 1;
                let mut j = group;
                while j < n {
                    let d = y[j] - x[j];
                    for i in j.saturating_sub(mu)..=(j + ml).min(n - 1) {
                        band[i * w + (j + ml - i)] = (fy[i] - f0[i]) / d;
                    }
                    j += w;
                }
            }
        }
        sanitize(band);
    }

    /// The Jacobian's entries at the system's sparsity pattern, non-finite
    /// ones replaced by 0.
    pub fn jacobian_sparse<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        values: &mut [f64],
    ) {
        sys.jacobian_sparse(t, x, &self.modes, values);
        self.stats.jac_evals += 1;
        sanitize(values);
    }
}

/// Replaces every non-finite entry by 0; returns how many there were.
pub fn sanitize(v: &mut [f64]) -> usize {
    let mut count = 0;
    for e in v.iter_mut() {
        if !e.is_finite() {
            *e = 0.0;
            count += 1;
        }
    }
    count
}

/// Hairer's error norm: the RMS over `i` of
/// `err_i / (atol_i + rtol * max(|x0_i|, |x1_i|))`.
pub fn err_norm(err: &[f64], x0: &[f64], x1: &[f64], atol: &[f64], rtol: f64) -> f64 {
    let mut sum = 0.0;
    for i in 0..err.len() {
        let sk = atol[i] + rtol * x0[i].abs().max(x1[i].abs());
        let r = err[i] / sk;
        sum += r * r;
    }
    (sum / err.len().max(1) as f64).sqrt()
}

/// The stiffness above which `auto` starts on a stiff method: the fastest
/// decay rate of a state at the start times the span. DOPRI5's stability
/// interval on the negative real axis is about `h |lambda| <= 3.3`, so
/// above it DOPRI5 would need more than about 300 steps for the stability
/// of that mode alone.
pub const STIFF: f64 = 1000.0;

/// Chooses the method for [`Method::Auto`] by stiffness, not by size: a
/// stiff method ([`stiff_method`]) when the model is clearly
/// dissipative-stiff at `(t0, x0)`, that is when the fastest rate at which
/// a state relaxes on its own, `-df_i/dx_i` ([`linear::Jacobian::fastest_decay`]),
/// times `span = t_end - t0` exceeds [`STIFF`]; DOPRI5 otherwise, and
/// always when no linear algebra fits the system (`structure` is `Err`)
/// and it gives no sparsity pattern to measure with. An oscillation, stiff
/// or not, has imaginary eigenvalues and no decay of its own: a spring
/// chain is not stiff however large `k/m`, and DOPRI5 integrates it (its
/// steps must resolve the oscillation anyway). A run that starts on
/// DOPRI5 switches to the stiff method when Hairer's test finds it stiff
/// later (`driver/remedies.rs`), so a stiffness that appears during the run, or that
/// this estimate misses, costs a few stability-limited steps. Costs one
/// Jacobian evaluation (and a few `rhs` calls for a banded system without
/// one).
pub fn choose_method<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t0: f64,
    x0: &[f64],
    modes: &[i8],
    span: f64,
    structure: &Result<linear::Structure, linear::TooLarge>,
) -> Method {
    let n = x0.len();
    let jac = match structure {
        Ok(s) => Some(linear::Jacobian::new(sys, s)),
        Err(_) => linear::Jacobian::sparse(sys),
    };
    let decay = match jac {
        Some(mut jac) => {
            let mut ev = Eval::new(modes.to_vec(), n, span);
            let mut f0 = vec![0.0; n];
            let banded = matches!(structure, Ok(linear::Structure::Band { .. }));
            if banded && ev.rhs(sys, t0, x0, &mut f0).is_err() {
                return stiff_method(n, structure);
            }
            jac.evaluate(sys, &mut ev, t0, x0, &f0);
            jac.fastest_decay()
        }
        None => 0.0,
    };
    if decay * span.abs() <= STIFF {
        Method::Dopri5
    } else {
        stiff_method(n, structure)
    }
}

/// The stiff method of `auto` for `n` states with the given structure:
/// Rodas4 for a banded system or more than 200 states, else Radau5.
pub fn stiff_method(n: usize, structure: &Result<linear::Structure, linear::TooLarge>) -> Method {
    let banded = matches!(structure, Ok(linear::Structure::Band { .. }));
    if banded || n > 200 {
        Method::Rodas4
    } else {
        Method::Radau5
    }
}

/// Why the last step attempt failed (to name the error when `h` underflows).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Failure {
    ErrorTest,
    NonFinite(usize),
    Newton,
    Singular,
}

impl Failure {
    /// The error reported when the run gives up after this failure.
    fn kind(self) -> SolverErrorKind {
        match self {
            Failure::ErrorTest => SolverErrorKind::StepSizeTooSmall,
            Failure::NonFinite(i) => SolverErrorKind::NonFinite { state: i },
            Failure::Newton => SolverErrorKind::NewtonFailed,
            Failure::Singular => SolverErrorKind::SingularMatrix,
        }
    }
}
