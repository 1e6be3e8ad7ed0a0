//! The diagnostics of a run that stopped early: the law that produced a
//! non-finite value (`E0042`), the loop that failed (`E0040`), or the state
//! that changes fastest when the solver gave up (`E0041`), each with the
//! time and the state.

use super::solver::linear::{DENSE_MAX, MAX_FILL};
use super::solver::{OdeSystem, SolverError, SolverErrorKind, SolverOptions};
use crate::diagnostics::{codes, number, Diagnostic};
use crate::equations::{Equations, Model};

/// The diagnostic of a non-finite output value at `(t, x)`.
pub(super) fn output_failure(
    eqs: &Equations,
    outputs: &mut crate::equations::Outputs,
    t: f64,
    x: &[f64],
    values: &[f64],
) -> Diagnostic {
    let d = match outputs.diagnose(t, x) {
        Some(Ok(nf)) => nf.to_diagnostic(),
        Some(Err(lf)) => lf.to_diagnostic(),
        None => {
            let i = values.iter().position(|v| !v.is_finite()).unwrap_or(0);
            let o = &eqs.outputs[i.min(eqs.outputs.len() - 1)];
            Diagnostic::error(
                codes::NON_FINITE_VALUE,
                format!(
                    "the output `{}` is {} at t = {}",
                    o.name,
                    values[i],
                    number(t)
                ),
            )
            .with_primary(o.span, "this output")
        }
    };
    d.with_note(state_note(eqs, t, x))
}

/// A note listing the state at `t`.
fn state_note(eqs: &Equations, t: f64, x: &[f64]) -> String {
    let values: Vec<String> = eqs
        .states
        .iter()
        .zip(x)
        .map(|(s, v)| format!("{} = {}", s.name, number(*v)))
        .collect();
    format!("the state at t = {}: {}", number(t), values.join(", "))
}

/// The diagnostic of a solver failure: the law that produced a non-finite
/// value, the loop that failed, or the state that changes fastest.
pub(super) fn solver_failure(
    eqs: &Equations,
    model: &mut Model,
    opts: &SolverOptions,
    e: &SolverError,
    modes: &[i8],
) -> Diagnostic {
    if let SolverErrorKind::InvalidInput(what) = e.kind {
        return Diagnostic::error(
            codes::SOLVER_FAILED,
            format!("the solver cannot start: {what}"),
        );
    }
    if let SolverErrorKind::TooLarge { n } = e.kind {
        return too_large(n, eqs);
    }
    let (t, x) = (e.t, &e.x);
    let modes: Vec<i8> = if modes.len() == model.n_switches {
        modes.to_vec()
    } else {
        model.true_modes(t, x)
    };
    let stale_loop = model.take_loop_failure();
    let found = model
        .diagnose(t, x, &modes)
        .or_else(|| probe(model, t, x, &modes));
    if let (None, Some(lf)) = (&found, stale_loop) {
        return lf.to_diagnostic().with_note(state_note(eqs, t, x));
    }
    if let Some(Err(lf)) = found {
        return lf.to_diagnostic().with_note(state_note(eqs, t, x));
    }
    if let SolverErrorKind::NonFinite { state } = e.kind {
        let d = match found {
            Some(Ok(nf)) => nf.to_diagnostic(),
            Some(Err(lf)) => lf.to_diagnostic(),
            None => {
                let s = &eqs.states[state.min(eqs.states.len().saturating_sub(1))];
                Diagnostic::error(
                    codes::NON_FINITE_VALUE,
                    format!(
                        "the derivative of `{}` is not finite after t = {}",
                        s.name,
                        number(t)
                    ),
                )
                .with_primary(s.span, "this state")
            }
        };
        return d
            .with_note(state_note(eqs, t, x))
            .with_help("look for a law that divides by a state that reaches zero, or takes the square root or logarithm of a negative value");
    }
    let why = match e.kind {
        SolverErrorKind::StepSizeTooSmall => "the step size fell below the round-off limit",
        SolverErrorKind::NewtonFailed => "the Newton iteration of the implicit method kept failing",
        SolverErrorKind::SingularMatrix => "the iteration matrix stayed singular",
        SolverErrorKind::TooManySteps => "it took the maximum number of steps",
        _ => "it failed",
    };
    let mut d = Diagnostic::error(
        codes::SOLVER_FAILED,
        format!("the solver stopped at t = {}: {why}", number(t)),
    );
    if let Some(i) = fastest_state(model, opts, t, x, &modes) {
        let s = &eqs.states[i];
        d = d.with_primary(
            s.span,
            format!(
                "`{}` changes fastest here (relative to its tolerance)",
                s.name
            ),
        );
    }
    d = d.with_note(state_note(eqs, t, x));
    match e.kind {
        SolverErrorKind::TooManySteps => d
            .with_help("a stiff model needs a stiff solver: try `--solver radau5`; or raise `--max-steps`"),
        _ => d.with_help(
            "try a stiff solver (`--solver radau5`), looser tolerances (`--rtol 1e-4`), or a smooth form of the law that changes fastest (`ssqrt` for an orifice)",
        ),
    }
}

/// When the last accepted state is still fine but every step beyond it is
/// not: follows the derivative forward (`x + s dx` for growing `s`) to the
/// first point where a law fails, and names that law.
fn probe(
    model: &mut Model,
    t: f64,
    x: &[f64],
    modes: &[i8],
) -> Option<Result<crate::equations::NonFinite, crate::equations::LoopFailure>> {
    let mut dx = vec![0.0; x.len()];
    model.rhs(t, x, modes, &mut dx);
    let _ = model.take_loop_failure();
    if dx.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut xs = x.to_vec();
    let mut s = 1e-12 * t.abs().max(1e-3);
    for _ in 0..40 {
        for i in 0..x.len() {
            xs[i] = x[i] + s * dx[i];
        }
        if let Some(found) = model.diagnose(t + s, &xs, modes) {
            let _ = model.take_loop_failure();
            return Some(found);
        }
        s *= 4.0;
    }
    None
}

/// The state whose derivative is largest relative to its tolerance at `(t, x)`.
fn fastest_state(
    model: &mut Model,
    opts: &SolverOptions,
    t: f64,
    x: &[f64],
    modes: &[i8],
) -> Option<usize> {
    let mut dx = vec![0.0; x.len()];
    model.rhs(t, x, modes, &mut dx);
    let _ = model.take_loop_failure();
    (0..x.len())
        .filter(|&i| dx[i].is_finite())
        .map(|i| (i, dx[i].abs() / (opts.atol[i] + opts.rtol * x[i].abs())))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// No linear algebra of the implicit solvers fits the model (`E0041`).
fn too_large(n: usize, eqs: &Equations) -> Diagnostic {
    Diagnostic::error(
        codes::SOLVER_FAILED,
        format!("the solver cannot start: the implicit methods cannot factor the Jacobian of these {n} states"),
    )
    .with_note(format!(
        "it is not banded, a sparse factorisation would fill more than {} entries, \
         and a dense one is limited to {} states ({} Jacobian entries here)",
        number(MAX_FILL as f64),
        DENSE_MAX,
        eqs.jacobian.entries.len()
    ))
    .with_help(
        "if the model is not stiff, `--solver dopri5` needs no Jacobian; otherwise split it \
         into smaller models, or couple its states through fewer shared junctions",
    )
}
