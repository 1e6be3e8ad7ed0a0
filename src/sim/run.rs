//! One simulation run: the settings resolved from the model and the command
//! line ([`Plan`]), the model compiled for its parameter values, integrated
//! on the output grid, and each row of outputs handed on as soon as it is
//! computed.
//!
//! A run never writes a non-finite value: a row whose outputs are not all
//! finite stops the run with `E0042` naming the law, and every failure of
//! the solver becomes a diagnostic with the time, the state and the element
//! involved. The rows before the failure have been handed on already.

use std::io;

use super::solver::{
    output_grid, Integrator, Method, OdeSystem, SolverError, SolverErrorKind, SolverOptions, Stats,
};
use crate::diagnostics::{codes, number, Diagnostic};
use crate::equations::{Equations, Model};
use crate::graph::expr::{eval_constant, EvalError, Expr};
use crate::graph::{BondGraph, SolverChoice};

/// The end time when the model gives none [s].
pub const DEFAULT_T_END: f64 = 10.0;
/// The number of output intervals when the model gives no `dt`.
pub const DEFAULT_INTERVALS: f64 = 1000.0;
/// Relative tolerance when the model gives none.
pub const DEFAULT_RTOL: f64 = 1e-6;
/// Base absolute tolerance when the model gives none.
pub const DEFAULT_ATOL: f64 = 1e-8;
/// The most output rows of one run (`t_end / dt + 1`).
pub const MAX_ROWS: f64 = 1e7;
/// Step attempts allowed when the command line gives no limit.
pub const DEFAULT_MAX_STEPS: usize = 5_000_000;

/// Values given on the command line; each replaces the model's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    pub t_end: Option<f64>,
    pub dt: Option<f64>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub max_step: Option<f64>,
    pub method: Option<Method>,
    pub max_steps: Option<usize>,
    /// `--set NAME=VALUE`, in order (a later one wins).
    pub set: Vec<(String, f64)>,
}

/// The resolved settings of a run.
///
/// Invariants: `t_end`, `dt`, `rtol`, `atol`, `max_step` are positive (and
/// finite, except `max_step`, which may be infinite); `params` holds one
/// finite-or-not value per parameter of the graph, in its order (compiling
/// rejects non-finite ones).
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub t_end: f64,
    pub dt: f64,
    pub rtol: f64,
    /// The base absolute tolerance; state `i` gets `atol * max(1, |x0_i|)`.
    pub atol: f64,
    pub max_step: f64,
    pub method: Method,
    pub max_steps: usize,
    pub params: Vec<f64>,
}

impl Plan {
    /// The output times: from 0 every `dt`, the last exactly `t_end`.
    pub fn grid(&self) -> Vec<f64> {
        output_grid(0.0, self.t_end, self.dt)
    }

    /// The solver options for a model with initial state `x0`.
    pub fn solver_options(&self, x0: &[f64]) -> SolverOptions {
        let mut opts = SolverOptions::new(x0.len());
        opts.method = self.method;
        opts.rtol = self.rtol;
        opts.atol = scaled_atol(self.atol, x0);
        opts.h_max = self.max_step;
        opts.max_steps = self.max_steps;
        opts
    }
}

/// Per-state absolute tolerances: `atol * max(1, |x0_i|)`, so that a
/// pressure of 1e7 Pa and a displacement of 1e-3 m are each controlled in
/// proportion to their size.
pub fn scaled_atol(atol: f64, x0: &[f64]) -> Vec<f64> {
    x0.iter().map(|v| atol * v.abs().max(1.0)).collect()
}

/// The solver method of a `solver = ...` setting.
pub fn method_of(choice: SolverChoice) -> Method {
    match choice {
        SolverChoice::Auto => Method::Auto,
        SolverChoice::Dopri5 => Method::Dopri5,
        SolverChoice::Radau5 => Method::Radau5,
        SolverChoice::Rodas4 => Method::Rodas4,
    }
}

/// Resolves the settings of a run of `graph` (built without errors) with
/// the command line's `overrides`.
pub fn plan(graph: &BondGraph, overrides: &Overrides) -> Result<Plan, Vec<Diagnostic>> {
    let mut errors = Vec::new();
    let mut set = Vec::new();
    for (name, value) in &overrides.set {
        match graph.param_by_name(name) {
            Some(id) => {
                set.retain(|(p, _)| *p != id);
                set.push((id, *value));
            }
            None => errors.push(unknown_parameter(graph, name)),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let params = match graph.param_values(&set) {
        Ok(values) => values,
        Err(e) => {
            let param = &graph.params[e.param.0];
            let d = match e.reason {
                EvalError::DivisionByZero(span) => Diagnostic::error(
                    codes::DIVISION_BY_ZERO,
                    format!("the parameter `{}` divides by zero", param.name),
                )
                .with_primary(span, "this is zero")
                .with_secondary(param.span, "in this parameter")
                .with_note("with the values given by --set"),
                EvalError::NotConstant(span) => Diagnostic::error(
                    codes::NON_FINITE_PARAMETER,
                    format!("the parameter `{}` is not a constant", param.name),
                )
                .with_primary(span, "not constant"),
            };
            return Err(vec![d]);
        }
    };
    let s = &graph.settings;
    let mut setting = |key: &str, given: Option<f64>, expr: &Option<Expr>, default: f64| {
        if let Some(v) = given {
            return v;
        }
        let Some(expr) = expr else { return default };
        match eval_constant(expr, &params) {
            Ok(v) if v > 0.0 && !v.is_nan() => v,
            Ok(v) => {
                let mut d = Diagnostic::error(
                    codes::BAD_SETTING,
                    format!("`{key}` must be a positive number, not {v}"),
                )
                .with_primary(expr.span, "not positive");
                if !overrides.set.is_empty() {
                    d = d.with_note("with the parameter values given by --set");
                }
                errors.push(d.with_help(format!("give `--{}` on the command line", flag(key))));
                default
            }
            Err(EvalError::DivisionByZero(span)) => {
                errors.push(
                    Diagnostic::error(
                        codes::DIVISION_BY_ZERO,
                        format!("the setting `{key}` divides by zero"),
                    )
                    .with_primary(span, "this is zero"),
                );
                default
            }
            Err(EvalError::NotConstant(span)) => {
                errors.push(
                    Diagnostic::error(codes::BAD_SETTING, format!("`{key}` is not a constant"))
                        .with_primary(span, "not constant"),
                );
                default
            }
        }
    };
    let t_end = setting("t_end", overrides.t_end, &s.t_end, DEFAULT_T_END);
    let dt = setting("dt", overrides.dt, &s.dt, t_end / DEFAULT_INTERVALS);
    let rtol = setting("rtol", overrides.rtol, &s.rtol, DEFAULT_RTOL);
    let atol = setting("atol", overrides.atol, &s.atol, DEFAULT_ATOL);
    let max_step = setting("max_step", overrides.max_step, &s.max_step, f64::INFINITY);
    for (key, v) in [("t_end", t_end), ("dt", dt), ("rtol", rtol), ("atol", atol)] {
        if !v.is_finite() {
            errors.push(
                Diagnostic::error(codes::BAD_SETTING, format!("`{key}` is {v}"))
                    .with_help(format!("give a finite `--{}`", flag(key))),
            );
        }
    }
    if errors.is_empty() && t_end / dt > MAX_ROWS {
        let mut d = Diagnostic::error(
            codes::BAD_SETTING,
            format!(
                "`dt = {}` gives {:.3e} output rows up to t_end = {}; at most {MAX_ROWS:e} are written",
                number(dt),
                t_end / dt + 1.0,
                number(t_end)
            ),
        );
        if let (None, Some(expr)) = (overrides.dt, &s.dt) {
            d = d.with_primary(expr.span, "too small for this t_end");
        }
        errors.push(d.with_help(format!(
            "choose `dt` of at least {} (`--dt`)",
            number(t_end / MAX_ROWS)
        )));
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let method = overrides
        .method
        .or(s.solver.map(|(c, _)| method_of(c)))
        .unwrap_or(Method::Auto);
    Ok(Plan {
        t_end,
        dt,
        rtol,
        atol,
        max_step,
        method,
        max_steps: overrides.max_steps.unwrap_or(DEFAULT_MAX_STEPS),
        params,
    })
}

fn flag(key: &str) -> String {
    key.replace('_', "-")
}

fn unknown_parameter(graph: &BondGraph, name: &str) -> Diagnostic {
    let mut d = Diagnostic::error(
        codes::UNKNOWN_PARAMETER,
        format!("`--set {name}=...`: the model has no parameter `{name}`"),
    );
    let best = graph
        .params
        .iter()
        .map(|p| p.name.as_str())
        .filter_map(|p| {
            let other_initial = p.chars().next() != name.chars().next();
            distance(p, name).map(|d| (d, other_initial, p))
        })
        .min();
    if let Some((_, _, best)) = best {
        d = d.with_help(format!("a parameter with a similar name exists: `{best}`"));
    }
    let all: Vec<&str> = graph.params.iter().map(|p| p.name.as_str()).collect();
    if all.is_empty() {
        d.with_note("the model declares no parameters")
    } else {
        d.with_note(format!("the parameters are: {}", all.join(", ")))
    }
}

/// The edit distance of two names when they are alike: 0 when equal
/// ignoring case, else at most one edit (two for long names); one-letter
/// names are alike only by case.
fn distance(a: &str, b: &str) -> Option<usize> {
    if a.eq_ignore_ascii_case(b) {
        return Some(0);
    }
    let shortest = a.len().min(b.len());
    if shortest < 2 {
        return None;
    }
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    let d = prev[b.len()];
    (d <= 1 + usize::from(shortest > 6)).then_some(d)
}

/// The columns of a run after `t`: the model's outputs, or its states when
/// it declares no output. Gives `(names, units)`.
pub fn columns(eqs: &Equations) -> (Vec<String>, Vec<Option<String>>) {
    if eqs.outputs.is_empty() {
        (
            eqs.states.iter().map(|s| s.name.clone()).collect(),
            vec![None; eqs.states.len()],
        )
    } else {
        (
            eqs.outputs.iter().map(|o| o.name.clone()).collect(),
            eqs.outputs.iter().map(|o| o.unit.clone()).collect(),
        )
    }
}

/// What a run did, whether it reached the end or not.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The method used (never `Auto`), when the integrator could start.
    pub method: Option<Method>,
    pub stats: Stats,
    /// Rows handed on.
    pub rows: usize,
    /// The last time reached by the solver.
    pub t_reached: f64,
}

/// Why a run stopped early.
#[derive(Debug)]
pub enum RunError {
    /// The model could not be compiled or integrated; the diagnostic says
    /// why (`E0014`, `E0040`, `E0041`, `E0042`).
    Model(Diagnostic),
    /// The row function failed (e.g. writing to a closed pipe).
    Io(io::Error),
}

/// Compiles `eqs` for the plan's parameters and integrates it, calling
/// `row(t, values)` for every output time, in order (values are the
/// [`columns`], all finite). On failure the rows handed on so far stay
/// handed on.
pub fn simulate(
    eqs: &Equations,
    plan: &Plan,
    row: &mut dyn FnMut(f64, &[f64]) -> io::Result<()>,
) -> (Report, Result<(), RunError>) {
    let mut report = Report {
        method: None,
        stats: Stats::default(),
        rows: 0,
        t_reached: 0.0,
    };
    let mut model = match eqs.compile(&plan.params) {
        Ok(model) => model,
        Err(e) => return (report, Err(RunError::Model(e.to_diagnostic()))),
    };
    let x0 = model.x0.clone();
    let opts = plan.solver_options(&x0);
    let grid = plan.grid();
    let mut integ = match Integrator::new(&mut model, 0.0, &x0, plan.t_end, &opts) {
        Ok(integ) => integ,
        Err(e) => {
            let d = solver_failure(eqs, &mut model, &opts, &e, &[]);
            return (report, Err(RunError::Model(d)));
        }
    };
    report.method = Some(integ.method());
    let mut outputs = model.output_evaluator();
    let use_outputs = !eqs.outputs.is_empty();
    let mut values = vec![
        0.0;
        if use_outputs {
            eqs.outputs.len()
        } else {
            x0.len()
        }
    ];
    let mut stop: Option<RunError> = None;
    let mut rows = 0usize;
    let mut last_t = f64::NAN;
    let result = integ.advance_with_output(&mut model, plan.t_end, &grid, &mut |t, x| {
        if use_outputs {
            outputs.eval(t, x, &mut values);
        } else {
            values.copy_from_slice(x);
        }
        if values.iter().any(|v| !v.is_finite()) {
            stop = Some(RunError::Model(output_failure(
                eqs,
                &mut outputs,
                t,
                x,
                &values,
            )));
            return false;
        }
        if let Err(e) = row(t, &values) {
            stop = Some(RunError::Io(e));
            return false;
        }
        rows += 1;
        last_t = t;
        true
    });
    report.rows = rows;
    report.stats = integ.stats().clone();
    report.t_reached = integ.t();
    let outcome = match result {
        Ok(()) => Ok(()),
        Err(e) if e.kind == SolverErrorKind::Stopped => {
            Err(stop.unwrap_or_else(|| RunError::Io(io::Error::other("stopped"))))
        }
        Err(e) => {
            let modes = integ.modes().to_vec();
            Err(RunError::Model(solver_failure(
                eqs, &mut model, &opts, &e, &modes,
            )))
        }
    };
    let outcome = outcome.map_err(|e| match e {
        RunError::Model(d) if rows > 0 => RunError::Model(d.with_note(format!(
            "the {rows} row{} up to t = {} {} kept; nothing later was written",
            if rows == 1 { "" } else { "s" },
            number(last_t),
            if rows == 1 { "is" } else { "are" },
        ))),
        e => e,
    });
    (report, outcome)
}

/// The diagnostic of a non-finite output value at `(t, x)`.
fn output_failure(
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
fn solver_failure(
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
