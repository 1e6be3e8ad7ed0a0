//! The run of `bgc sim` over its output grid, the one copy of it: the
//! tolerances and solver options of a run ([`tolerances`], [`options`]),
//! the start of the integrator ([`start`]) and the loop over the grid
//! ([`run`]) that evaluates the columns of every row, refuses a row that is
//! not finite and hands the others on. The interpreter (`sim::run`) and
//! emitted code's `simulate` both call these functions, so they take the
//! same steps and write the same rows.
//!
//! std-only: this file must not use any external crate, `crate::` path or
//! `unsafe`; it is pasted verbatim into emitted code with the solver.

use super::settings::Settings;
use super::solver::events::RowBlend;
use super::solver::tolerance::{options_with, state_tolerances, StateScale, StateTolerances};
use super::solver::{Integrator, Method, OdeSystem, SolverError, SolverOptions};

/// The tolerances of every state of `sys` for a run from `x0` at
/// `settings.t_start` to `settings.t_end` (the rule of
/// [`super::solver::tolerance`], whose response is taken at the start and,
/// for a state at rest there, over the run); `given` is what the model
/// declares per state (empty: nothing).
pub fn tolerances<S: OdeSystem + ?Sized>(
    sys: &mut S,
    settings: &Settings,
    x0: &[f64],
    given: &[StateScale],
) -> StateTolerances {
    state_tolerances(
        sys,
        (settings.t_start, settings.t_end),
        x0,
        settings.atol,
        given,
    )
}

/// The solver options of a run: `method`, the settings' `rtol`, step limit
/// and most step attempts, and the tolerances `tol` (of [`tolerances`]),
/// recovery on.
pub fn options(settings: &Settings, method: Method, tol: &StateTolerances) -> SolverOptions {
    options_with(
        tol,
        method,
        settings.rtol,
        settings.max_step,
        settings.max_steps,
    )
}

/// The integrator of a run of `sys` from `(settings.t_start, x0)` to
/// `settings.t_end` with the options `opts` (of [`options`]), its step
/// limited further by `sys`'s periodic inputs
/// ([`OdeSystem::input_step_limit`]).
pub fn start<S: OdeSystem + ?Sized>(
    sys: &mut S,
    settings: &Settings,
    x0: &[f64],
    opts: &SolverOptions,
) -> Result<Integrator, SolverError> {
    let limit = sys.input_step_limit();
    if limit < opts.h_max {
        let opts = SolverOptions {
            h_max: limit,
            ..opts.clone()
        };
        return Integrator::new(sys, settings.t_start, x0, settings.t_end, &opts);
    }
    Integrator::new(sys, settings.t_start, x0, settings.t_end, opts)
}

/// What evaluates the columns of a row: `columns(t, x, modes, values)`,
/// with the true signs when `modes` is `None`, else in those frozen modes
/// (every switched law on the side its mode says).
pub type Columns<'a> = &'a mut ColumnsFn<'a>;

/// The function behind [`Columns`].
pub type ColumnsFn<'a> = dyn FnMut(f64, &[f64], Option<&[i8]>, &mut [f64]) + 'a;

/// Why [`run`] stopped before the end.
#[derive(Debug, Clone, PartialEq)]
pub enum RunError {
    /// The solver failed, or the row function returned `false` (kind
    /// `Stopped`).
    Solver(SolverError),
    /// Column `column` of the row at `t` is `value`, not finite: that row
    /// was not handed on. `x` is the state then.
    NonFiniteOutput {
        /// The output time of the row \[s\].
        t: f64,
        /// The index of the column among the row's values.
        column: usize,
        /// What it evaluated to (NaN or infinite).
        value: f64,
        /// The state at `t`, one entry per state.
        x: Vec<f64>,
    },
}

/// Integrates `sys` with `integ` (of [`start`]) to `settings.t_end` and
/// hands on every row of the settings' grid: at each output time `t` with
/// the state `x`, the columns are `outputs(t, x, None, values)` (the states
/// themselves when `outputs` is `None`) and, when all are finite,
/// `row(t, values)` gets them; `row` returns `false` to stop. At a row
/// where a switching function is on its surface (a Zeno hold: the solver
/// follows the sliding motion), the columns are Filippov's combination of
/// its sides with the motion's weights ([`RowBlend`], [`blend_columns`]),
/// not the law at its true sign (dry friction at rest reads the force that
/// holds the body, not `Fc sign(v)` of a velocity of `1e-12`). A `stop
/// when` condition of `sys` ends the run early with `Ok` (the integrator
/// says so). On an error the rows before stay handed on, and `values`
/// holds the columns of the row that failed.
pub fn run<S: OdeSystem + ?Sized>(
    integ: &mut Integrator,
    sys: &mut S,
    settings: &Settings,
    outputs: Option<Columns>,
    values: &mut [f64],
    row: &mut dyn FnMut(f64, &[f64]) -> bool,
) -> Result<(), RunError> {
    let grid = settings.grid();
    let mut outputs = outputs;
    let mut bad = None;
    // The blend's workspace (no allocation without switching functions).
    let ns = sys.n_switches();
    let mut modes = vec![0i8; ns];
    let mut corner = if ns > 0 {
        vec![0.0; values.len()]
    } else {
        Vec::new()
    };
    let result = integ.advance_with_output(sys, settings.t_end, &grid, &mut |t, x, blend| {
        match outputs {
            Some(ref mut eval) if blend.count > 0 => {
                blend_columns(&mut **eval, t, x, blend, &mut modes, &mut corner, values)
            }
            Some(ref mut eval) => eval(t, x, None, values),
            None => values.copy_from_slice(x),
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            bad = Some(RunError::NonFiniteOutput {
                t,
                column: i,
                value: values[i],
                x: x.to_vec(),
            });
            return false;
        }
        row(t, values)
    });
    result.map_err(|e| bad.unwrap_or(RunError::Solver(e)))
}

/// The columns at `(t, x)` as Filippov's combination of the sides of the
/// functions of `blend`: the sum over its corners of the corner's weight
/// times the columns in its modes (a corner of weight 0 is not evaluated,
/// so a side whose law is not finite there never spoils the row). `modes`
/// (one per switching function) and `corner` (one per column) are scratch.
pub fn blend_columns(
    eval: &mut ColumnsFn<'_>,
    t: f64,
    x: &[f64],
    blend: &RowBlend,
    modes: &mut [i8],
    corner: &mut [f64],
    values: &mut [f64],
) {
    for v in values.iter_mut() {
        *v = 0.0;
    }
    for c in 0..blend.corners() {
        modes.copy_from_slice(&blend.modes);
        let w = blend.corner(c, modes);
        if w == 0.0 {
            continue;
        }
        eval(t, x, Some(modes), corner);
        for (v, &o) in values.iter_mut().zip(corner.iter()) {
            *v += w * o;
        }
    }
}
