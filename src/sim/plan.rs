//! The settings of a run ([`Plan`]): the model's `sim` block, the defaults
//! and the command line's overrides, evaluated with the parameter values
//! (including `--set`), checked, and turned into solver options with
//! per-state tolerances. The defaults, the grid and the tolerance rule are
//! the runtime's ([`crate::runtime::settings`], [`crate::runtime::run`]),
//! the same code emitted programs run; this module checks the values and
//! says what is wrong with them.

use crate::diagnostics::{codes, number, Diagnostic};
use crate::equations::Model;
use crate::graph::expr::{eval_constant, EvalError, Expr, ExprKind, ParamId};
use crate::graph::BondGraph;
use crate::runtime::run;
use crate::runtime::settings::{
    Given, Settings, ATOL_RANGE, DEFAULT_INTERVALS, MAX_ROWS, RTOL_RANGE,
};
use crate::runtime::solver::tolerance::StateTolerances;
use crate::runtime::solver::{Method, SolverOptions};

/// Why `value` cannot be the setting `key` (`t_end`, `dt`, `rtol`, `atol`,
/// `max_step`) on its own, if it cannot. Times must be positive normal
/// numbers (below `f64::MIN_POSITIVE`, `k * dt` repeats values and the
/// output times are not distinct), tolerances in their range. The command
/// line refuses such a value as a usage error; the model's `sim` block
/// gets `E0020`.
pub fn setting_error(key: &str, value: f64) -> Option<String> {
    let range = match key {
        "rtol" => Some(RTOL_RANGE),
        "atol" => Some(ATOL_RANGE),
        _ => None,
    };
    if value.is_nan() || value <= 0.0 {
        return Some(format!("must be a positive number, not {}", number(value)));
    }
    if value.is_infinite() && key != "max_step" {
        return Some(format!("must be finite, not {value}"));
    }
    match range {
        Some((lo, hi)) if !(lo..=hi).contains(&value) => Some(format!(
            "must be between {} and {}, not {}",
            number(lo),
            number(hi),
            number(value)
        )),
        None if value < f64::MIN_POSITIVE => Some(format!(
            "must be at least 2.2e-308, the smallest normal number (below, the \
             output times would not be distinct), not {}",
            number(value)
        )),
        _ => None,
    }
}

/// Values given on the command line; each replaces the model's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    pub t_start: Option<f64>,
    pub t_end: Option<f64>,
    pub dt: Option<f64>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub max_step: Option<f64>,
    pub method: Option<Method>,
    pub max_steps: Option<usize>,
    /// `--set NAME=VALUE`, in order (a later one wins); each value is in
    /// the unit the parameter is written in (`--set yo=3` is 3 mm for
    /// `param yo = 2.5 [mm]`).
    pub set: Vec<(String, f64)>,
}

/// The resolved settings of a run.
///
/// Invariants: `settings.t_start` is finite and below `t_end`; `t_end`,
/// `dt`, `rtol`, `atol`, `max_step` are positive (and finite, except
/// `max_step`, which may be infinite), and the grid has at most
/// [`MAX_ROWS`] rows; `params` holds one finite-or-not value per parameter
/// of the graph, in its order (compiling rejects non-finite ones).
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The times, tolerances and limits (`atol` a fraction of each state's
    /// scale, see [`crate::runtime::solver::tolerance`]).
    pub settings: Settings,
    pub method: Method,
    pub params: Vec<f64>,
    /// What the run should say before it starts: a `--set` of a derived
    /// parameter (`W0020`).
    pub warnings: Vec<Diagnostic>,
}

impl Plan {
    /// The output times: from `t_start` every `dt`, the last exactly `t_end`.
    pub fn grid(&self) -> Vec<f64> {
        self.settings.grid()
    }

    /// The tolerances of every state of `model` (compiled for this plan's
    /// parameters) at the start of the run.
    pub fn tolerances(&self, model: &mut Model) -> StateTolerances {
        let x0 = model.x0.clone();
        let given = model.state_scales.clone();
        run::tolerances(model, &self.settings, &x0, &given)
    }

    /// The solver options for `model` (compiled for this plan's parameters).
    pub fn solver_options(&self, model: &mut Model) -> SolverOptions {
        let tol = self.tolerances(model);
        self.options_with(&tol)
    }

    /// The solver options with the tolerances `tol` (of [`Plan::tolerances`]).
    pub fn options_with(&self, tol: &StateTolerances) -> SolverOptions {
        run::options(&self.settings, self.method, tol)
    }
}

/// Resolves the settings of a run of `graph` (built without errors) with
/// the command line's `overrides`.
pub fn plan(graph: &BondGraph, overrides: &Overrides) -> Result<Plan, Vec<Diagnostic>> {
    let (params, warnings) = parameter_values(graph, overrides)?;
    let mut errors = Vec::new();
    let given = given_settings(graph, overrides, &params, &mut errors);
    let settings = given.resolve();
    check_times(graph, overrides, &settings, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    let method = overrides
        .method
        .or(graph.settings.solver.map(|(m, _)| m))
        .unwrap_or(Method::Auto);
    Ok(Plan {
        settings,
        method,
        params,
        warnings,
    })
}

/// The value of every parameter with the `--set` overrides, and the
/// warnings of overridden derived parameters.
fn parameter_values(
    graph: &BondGraph,
    overrides: &Overrides,
) -> Result<(Vec<f64>, Vec<Diagnostic>), Vec<Diagnostic>> {
    let mut errors = Vec::new();
    let mut set = Vec::new();
    let mut warnings = Vec::new();
    for (name, value) in &overrides.set {
        match graph.param_by_name(name) {
            Some(id) => {
                if !set.iter().any(|(p, _)| *p == id) {
                    let flag = format!("--set {name}={}", number(*value));
                    warnings.extend(derived_override(graph, id, &flag));
                }
                // A value given for a parameter is in the parameter's unit.
                let si = graph.params[id.0]
                    .unit
                    .as_ref()
                    .map_or(*value, |w| w.unit.to_si(*value));
                set.retain(|(p, _)| *p != id);
                set.push((id, si));
            }
            None => errors.push(unknown_parameter(graph, "--set", name)),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    match graph.param_values(&set) {
        Ok(values) => Ok((values, warnings)),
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
            Err(vec![d])
        }
    }
}

/// The settings the command line and the model's `sim` block give, each
/// checked: a bad one is reported in `errors` and left out (the run's
/// default stands in for it, so that later checks still have a value).
fn given_settings(
    graph: &BondGraph,
    overrides: &Overrides,
    params: &[f64],
    errors: &mut Vec<Diagnostic>,
) -> Given {
    let s = &graph.settings;
    let t_start = start_time(overrides, &s.t_start, params, errors);
    let mut setting = |key: &str, given: Option<f64>, expr: &Option<Expr>| {
        setting_value(key, given, expr.as_ref(), params, overrides, errors)
    };
    Given {
        t_start: Some(t_start),
        t_end: setting("t_end", overrides.t_end, &s.t_end),
        dt: setting("dt", overrides.dt, &s.dt),
        rtol: setting("rtol", overrides.rtol, &s.rtol),
        atol: setting("atol", overrides.atol, &s.atol),
        max_step: setting("max_step", overrides.max_step, &s.max_step),
        max_steps: overrides.max_steps,
    }
}

/// The setting `key`: the command line's value `given`, else the model's
/// `expr` evaluated with `params`, checked by [`setting_error`]; `None`
/// when neither gives one or the value is refused (with its error in
/// `errors`).
fn setting_value(
    key: &str,
    given: Option<f64>,
    expr: Option<&Expr>,
    params: &[f64],
    overrides: &Overrides,
    errors: &mut Vec<Diagnostic>,
) -> Option<f64> {
    if let Some(v) = given {
        if let Some(why) = setting_error(key, v) {
            errors.push(Diagnostic::error(
                codes::BAD_SETTING,
                format!("`--{}` {why}", flag(key)),
            ));
            return None;
        }
        return Some(v);
    }
    let expr = expr?;
    let d = match eval_constant(expr, params) {
        Ok(v) => {
            let Some(why) = setting_error(key, v) else {
                return Some(v);
            };
            let label = if v > 0.0 {
                "out of range"
            } else {
                "not positive"
            };
            let mut d = Diagnostic::error(codes::BAD_SETTING, format!("`{key}` {why}"))
                .with_primary(expr.span, label);
            if !overrides.set.is_empty() {
                d = d.with_note("with the parameter values given by --set");
            }
            d.with_help(format!("give `--{}` on the command line", flag(key)))
        }
        Err(EvalError::DivisionByZero(span)) => Diagnostic::error(
            codes::DIVISION_BY_ZERO,
            format!("the setting `{key}` divides by zero"),
        )
        .with_primary(span, "this is zero"),
        Err(EvalError::NotConstant(span)) => {
            Diagnostic::error(codes::BAD_SETTING, format!("`{key}` is not a constant"))
                .with_primary(span, "not constant")
        }
    };
    errors.push(d);
    None
}

/// The checks of the resolved times: a default `dt` that is too small, a
/// run that ends before it starts, too many output rows.
fn check_times(
    graph: &BondGraph,
    overrides: &Overrides,
    settings: &Settings,
    errors: &mut Vec<Diagnostic>,
) {
    let s = &graph.settings;
    let (t_start, t_end, dt) = (settings.t_start, settings.t_end, settings.dt);
    // The default interval of a run that ends before it starts is no
    // error of its own: the order of the times is (below).
    let default_dt = overrides.dt.is_none() && s.dt.is_none() && t_end > t_start;
    if let (true, Some(why)) = (default_dt, setting_error("dt", dt)) {
        errors.push(
            Diagnostic::error(
                codes::BAD_SETTING,
                format!("the default `dt = (t_end - t_start)/{DEFAULT_INTERVALS}` {why}"),
            )
            .with_help("give a larger `t_end`, or a `dt`"),
        );
    }
    if errors.is_empty() && t_end <= t_start {
        let mut d = Diagnostic::error(
            codes::BAD_SETTING,
            format!(
                "the run ends at t_end = {} but starts at t_start = {}",
                number(t_end),
                number(t_start)
            ),
        );
        if let (None, Some(expr)) = (overrides.t_end, &s.t_end) {
            d = d.with_primary(expr.span, "not after t_start");
        }
        if let (None, Some(expr)) = (overrides.t_start, &s.t_start) {
            d = d.with_secondary(expr.span, "the start");
        }
        errors.push(d.with_help(
            "`t_end` is a time, not a duration: make it larger than `t_start` (`--t-end`)",
        ));
    }
    if errors.is_empty() && (t_end - t_start) / dt > MAX_ROWS {
        let mut d = Diagnostic::error(
            codes::BAD_SETTING,
            format!(
                "`dt = {}` gives {:.3e} output rows up to t_end = {}; at most {MAX_ROWS:e} are written",
                number(dt),
                (t_end - t_start) / dt + 1.0,
                number(t_end)
            ),
        );
        if let (None, Some(expr)) = (overrides.dt, &s.dt) {
            d = d.with_primary(expr.span, "too small for this t_end");
        }
        errors.push(d.with_help(format!(
            "choose `dt` of at least {} (`--dt`)",
            number((t_end - t_start) / MAX_ROWS)
        )));
    }
}

/// The warning for an override (`--set tau=...`, `--param tau=...`, named
/// by `flag`) of a derived parameter (`param tau = R*C`): the override
/// replaces the parameter's value alone, as a `Some` does in the `Params`
/// of emitted code; what the parameter is computed from keeps its value.
pub fn derived_override(graph: &BondGraph, id: ParamId, flag: &str) -> Option<Diagnostic> {
    let param = &graph.params[id.0];
    if !param.is_derived() {
        return None;
    }
    let mut from = Vec::new();
    param.value.walk(&mut |e| {
        if let ExprKind::Param(p) = e.kind {
            let name = format!("`{}`", graph.params[p.0].name);
            if !from.contains(&name) {
                from.push(name);
            }
        }
    });
    let (last, first) = from.split_last()?;
    let (names, alternatives, keep) = if first.is_empty() {
        (last.clone(), last.clone(), "keeps its value")
    } else {
        (
            format!("{} and {last}", first.join(", ")),
            format!("{} or {last}", first.join(", ")),
            "keep their values",
        )
    };
    Some(
        Diagnostic::warning(
            codes::DERIVED_OVERRIDE,
            format!("`{flag}` replaces the derived parameter `{}`", param.name),
        )
        .with_primary(param.value.span, "this definition is not used in the run")
        .with_note(format!(
            "{names} {keep}; everything that uses `{}` follows the new value",
            param.name
        ))
        .with_help(format!(
            "to change `{}` through its definition, set {alternatives} instead",
            param.name
        )),
    )
}

/// `t_start`: the command line's, the model's (a finite constant of any
/// sign) or 0.
fn start_time(
    overrides: &Overrides,
    expr: &Option<Expr>,
    params: &[f64],
    errors: &mut Vec<Diagnostic>,
) -> f64 {
    if let Some(v) = overrides.t_start {
        return v;
    }
    let Some(expr) = expr else { return 0.0 };
    let d = match eval_constant(expr, params) {
        Ok(v) if v.is_finite() => return v,
        Ok(v) => Diagnostic::error(codes::BAD_SETTING, format!("`t_start` is {v}"))
            .with_primary(expr.span, "not a finite number"),
        Err(EvalError::DivisionByZero(span)) => Diagnostic::error(
            codes::DIVISION_BY_ZERO,
            "the setting `t_start` divides by zero",
        )
        .with_primary(span, "this is zero"),
        Err(EvalError::NotConstant(span)) => {
            Diagnostic::error(codes::BAD_SETTING, "`t_start` is not a constant")
                .with_primary(span, "not constant")
        }
    };
    errors.push(d);
    0.0
}

fn flag(key: &str) -> String {
    key.replace('_', "-")
}

/// `E0043` for `flag NAME=...` (`--set`, `--param`) naming no parameter.
pub fn unknown_parameter(graph: &BondGraph, flag: &str, name: &str) -> Diagnostic {
    let mut d = Diagnostic::error(
        codes::UNKNOWN_PARAMETER,
        format!("`{flag} {name}=...`: the model has no parameter `{name}`"),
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
