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
pub mod eval;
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
pub use self::eval::{sanitize, Eval};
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
    /// Whether the model has periodic inputs whose rate changes in time
    /// (a chirp `sin(k*t^2)`): then the driver asks
    /// [`OdeSystem::varying_step_limit`] at both ends of every step.
    /// Default: none.
    fn has_varying_inputs(&self) -> bool {
        false
    }
    /// The longest step the periodic inputs whose rate changes in time
    /// allow at time `t` (`runtime::model::input_step_limit` of their
    /// rates at `t`). The driver bounds a step from `t` of size `h` by
    /// this at `t` and at `t + h`. Default: no limit.
    fn varying_step_limit(&mut self, _t: f64) -> f64 {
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
