//! The diagnostics of a run that stopped early: the law that produced a
//! non-finite value (`E0042`), the law whose value or slope grows without
//! bound where the step size collapsed (`E0045`, found by
//! [`super::singular`]), the loop that failed (`E0040`), or the state that
//! changes fastest when the solver gave up (`E0041`), each with the time and
//! the state. The help never suggests a method the run already tried.

use super::singular::{singular_law, Blowup, Operation, Singularity};
use crate::diagnostics::{codes, number, Diagnostic};
use crate::equations::{Equations, Model, GENERAL_HELP};
use crate::runtime::solver::linear::{DENSE_MAX, MAX_FILL};
use crate::runtime::solver::recovery::MethodLog;
use crate::runtime::solver::{Method, OdeSystem, SolverError, SolverErrorKind, SolverOptions};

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
    with_state(d, eqs, t, x)
}

/// `d` with a note listing the state at `t` (none for a model without
/// states).
fn with_state(d: Diagnostic, eqs: &Equations, t: f64, x: &[f64]) -> Diagnostic {
    if eqs.states.is_empty() {
        return d;
    }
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

/// What the run knew when the solver gave up: its length and the methods
/// it used (and so tried), for the help.
pub(super) struct Context<'a> {
    pub span: f64,
    pub methods: &'a MethodLog,
}

/// The diagnostic of a solver failure: the law that produced a non-finite
/// value, the loop that failed, the law that is singular there, or the
/// state that changes fastest.
pub(super) fn solver_failure(
    eqs: &Equations,
    model: &mut Model,
    opts: &SolverOptions,
    e: &SolverError,
    modes: &[i8],
    cx: &Context,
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
    let here = model.diagnose(t, x, &modes);
    let collapsed = matches!(
        e.kind,
        SolverErrorKind::StepSizeTooSmall
            | SolverErrorKind::NewtonFailed
            | SolverErrorKind::SingularMatrix
    );
    if here.is_none() && collapsed {
        if let Some(found) = singular_law(eqs, model, t, x, &modes, cx.span) {
            return with_state(singular_diagnostic(&found, t), eqs, t, x);
        }
    }
    let found = here.or_else(|| probe(model, t, x, &modes));
    if let (None, Some(lf)) = (&found, stale_loop) {
        return with_state(lf.to_diagnostic(), eqs, t, x);
    }
    if let Some(Err(lf)) = found {
        return with_state(lf.to_diagnostic(), eqs, t, x);
    }
    if let SolverErrorKind::NonFinite { state } = e.kind {
        let d = match found {
            Some(Ok(nf)) => nf.to_diagnostic(),
            Some(Err(lf)) => lf.to_diagnostic(),
            None => {
                if let Some(found) = singular_law(eqs, model, t, x, &modes, cx.span) {
                    return with_state(singular_diagnostic(&found, t), eqs, t, x);
                }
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
                .with_help(GENERAL_HELP)
            }
        };
        return with_state(d, eqs, t, x);
    }
    stopped(eqs, model, opts, e, &modes, cx)
}

/// `E0041` when no law is to blame: why the solver stopped, the state
/// that changes fastest, the methods tried, and the help that fits (the
/// bound of a periodic input, a stiff solver, looser tolerances).
fn stopped(
    eqs: &Equations,
    model: &mut Model,
    opts: &SolverOptions,
    e: &SolverError,
    modes: &[i8],
    cx: &Context,
) -> Diagnostic {
    let (t, x) = (e.t, &e.x);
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
    if let Some(i) = fastest_state(model, opts, t, x, modes) {
        let s = &eqs.states[i];
        d = d.with_primary(
            s.span,
            format!(
                "`{}` changes fastest here (relative to its tolerance)",
                s.name
            ),
        );
    }
    d = with_state(d, eqs, t, x);
    let tried = tried_methods(cx.methods);
    if e.kind != SolverErrorKind::TooManySteps && !tried.is_empty() {
        d = d.with_note(format!(
            "before giving up, the solver restarted there and tried {}",
            tried.join(", ")
        ));
    }
    if e.kind == SolverErrorKind::TooManySteps {
        if let Some(d) = bounded_by_input(d.clone(), eqs, model, opts, cx.span) {
            return d;
        }
    }
    let used_stiff = [Method::Radau5, Method::Rodas4]
        .iter()
        .any(|m| tried_method(cx.methods, *m));
    match e.kind {
        SolverErrorKind::TooManySteps if !used_stiff => d.with_help(
            "a stiff model needs a stiff solver: try `--solver radau5`; or raise `--max-steps`",
        ),
        SolverErrorKind::TooManySteps => d.with_help(
            "raise `--max-steps`, loosen the tolerances (`--rtol 1e-4`), or look for a law that switches back and forth at a high rate",
        ),
        _ => d.with_help(
            "loosen the tolerances (`--rtol 1e-4`), or write the law that changes fastest in a smooth form (`ssqrt` for an orifice)",
        ),
    }
}

/// When the step bound of the periodic inputs alone asks for more than
/// half the steps allowed, `d` with the help that says so (and the
/// fastest input labelled): a stiff solver or looser tolerances cannot
/// help then.
fn bounded_by_input(
    d: Diagnostic,
    eqs: &Equations,
    model: &Model,
    opts: &SolverOptions,
    span: f64,
) -> Option<Diagnostic> {
    let limit = OdeSystem::input_step_limit(model);
    let needed = span / limit;
    if !(limit.is_finite() && needed > 0.5 * opts.max_steps as f64) {
        return None;
    }
    let fastest = (0..model.periodic_rates.len()).max_by(|&a, &b| {
        model.periodic_rates[a]
            .abs()
            .total_cmp(&model.periodic_rates[b].abs())
    })?;
    let period = 2.0 * std::f64::consts::PI / model.periodic_rates[fastest].abs();
    let mut d = d.with_note(format!(
        "no step is longer than a twentieth of the period of the fastest periodic input \
         ({} s): this run needs at least {} steps",
        number(period),
        number(needed.ceil())
    ));
    let origin = eqs.periodic[fastest].origin;
    if let Some(o) = origin.and_then(|o| eqs.ir.origins.get(o as usize)) {
        d = d.with_secondary(
            o.span,
            format!("`{}` has a period of {} s", o.name, number(period)),
        );
    }
    Some(d.with_help(format!(
        "raise `--max-steps` above {}, or shorten the run (`--t-end`)",
        number(needed.ceil())
    )))
}

/// The methods that took steps in the run, by name.
fn tried_methods(log: &MethodLog) -> Vec<&'static str> {
    [
        (Method::Dopri5, "dopri5"),
        (Method::Radau5, "radau5"),
        (Method::Rodas4, "rodas4"),
    ]
    .iter()
    .filter(|(m, _)| tried_method(log, *m))
    .map(|(_, name)| *name)
    .collect()
}

fn tried_method(log: &MethodLog, m: Method) -> bool {
    let i = match m {
        Method::Radau5 => 1,
        Method::Rodas4 => 2,
        _ => 0,
    };
    log.totals[i].1 > 0
}

/// `E0045`: the law that is singular where the run stopped.
fn singular_diagnostic(found: &Singularity, t: f64) -> Diagnostic {
    let name = found
        .origin
        .as_ref()
        .map_or("a law".to_string(), |o| format!("`{}`", o.name));
    let (why, help) = match (found.operation, found.blowup) {
        (Operation::Division, _) if found.time_only => (
            "it divides by a quantity of time that reaches zero (a pole in time)".to_string(),
            format!("end the run before the pole (`--t-end` below {}), or write the law so that it stays finite", number(t)),
        ),
        (Operation::Division, _) => (
            "it divides by a quantity that reaches zero".to_string(),
            "keep the divisor away from zero where the physics does (a stop or a seat contact, a minimum gap or volume), or write the law in a form that stays finite".to_string(),
        ),
        (Operation::Root | Operation::Power, Blowup::Slope) => (
            "its slope is infinite where the argument of its root reaches zero".to_string(),
            "use the smooth form `ssqrt(x, x_tr)` (linear within `x_tr` of zero) for a signed square root, or keep the argument away from zero".to_string(),
        ),
        (Operation::Logarithm, _) => (
            "it takes the logarithm of a quantity that reaches zero".to_string(),
            "keep the argument of the logarithm away from zero".to_string(),
        ),
        (Operation::Tangent, _) => (
            "it takes the tangent near a pole".to_string(),
            "keep the argument of `tan` away from an odd multiple of pi/2".to_string(),
        ),
        (_, Blowup::Value) => (
            "its value grows without bound".to_string(),
            "write the law so that it stays finite where the run goes".to_string(),
        ),
        (_, Blowup::Slope) => (
            "its slope grows without bound".to_string(),
            "write the law in a smooth form near this point".to_string(),
        ),
    };
    let mut d = Diagnostic::error(
        codes::SINGULAR_LAW,
        format!("{name} is singular at t = {}: {why}", number(t)),
    );
    if let Some(o) = &found.origin {
        d = d.with_primary(o.span, format!("while computing {}", o.what));
    }
    d.with_note(format!(
        "the step size collapsed as the run approached this point (the value there is {})",
        number(found.value)
    ))
    .with_help(help)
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
