//! The settings of a run ([`Plan`]): the parameter values with `--set`,
//! the model's `sim` block, the defaults and the command line's overrides,
//! resolved and checked by [`crate::graph::settings::resolve`] (the rules
//! the model's own check applies), and turned into solver options with
//! per-state tolerances. The defaults, the grid and the tolerance rule are
//! the runtime's ([`crate::runtime::settings`], [`crate::runtime::run`]),
//! the same code emitted programs run.

use crate::diagnostics::{codes, number, Diagnostic, Span};
use crate::equations::{Definitions, Equations, Model, ParamInfo};
use crate::graph::expr::{EvalError, ExprKind, ParamId};
use crate::graph::settings::{self, Asker};
use crate::runtime::run;
use crate::runtime::settings::{Given, Settings};
use crate::runtime::solver::tolerance::StateTolerances;
use crate::runtime::solver::{Method, SolverOptions};
use crate::units::{Dim, Unit};

/// Values given on the command line; each replaces the model's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// The times, tolerances and step limit (`--t-end`, `--rtol`, ...).
    pub given: Given,
    /// The integration method (`--solver`), instead of the model's.
    pub method: Option<Method>,
    /// `--set NAME=VALUE`, in order (a later one wins).
    pub set: Vec<SetValue>,
}

/// A value given to a parameter from outside the model (`--set
/// NAME=VALUE`): in the unit `unit` when there is one (`--set p=80 [bar]`),
/// else in the unit the parameter is written in (`--set yo=3` is 3 mm for
/// `param yo = 2.5 [mm]`).
#[derive(Debug, Clone, PartialEq)]
pub struct SetValue {
    /// The parameter's name (a path for a parameter of an instance).
    pub name: String,
    /// The value, in `unit` or in the parameter's own unit.
    pub value: f64,
    /// The unit the value is written in, if it is.
    pub unit: Option<Unit>,
}

impl SetValue {
    /// `name` given `value` in the parameter's own unit.
    pub fn new(name: &str, value: f64) -> Self {
        SetValue {
            name: name.to_string(),
            value,
            unit: None,
        }
    }

    /// The value as the command line writes it: `3`, `80 [bar]`.
    pub fn shown(&self) -> String {
        match &self.unit {
            Some(u) => format!("{} [{}]", number(self.value), u.text),
            None => number(self.value),
        }
    }
}

/// `text` without the unit in brackets it ends with (`80 [bar]`), and that
/// unit read, or why it cannot be read: the values a command line gives
/// parameters (`--set`, `--param`).
pub fn split_unit(text: &str) -> Result<(&str, Option<Unit>), String> {
    let trimmed = text.trim_end();
    let Some(open) = trimmed.rfind('[') else {
        return Ok((text, None));
    };
    let Some(inner) = trimmed[open + 1..].strip_suffix(']') else {
        return Err(format!(
            "`{}`: a unit is written in brackets at the end: `80 [bar]`",
            text.trim()
        ));
    };
    match crate::units::parse(inner) {
        Ok(unit) => Ok((&trimmed[..open], Some(unit))),
        Err(e) => Err(match e.help {
            Some(help) => format!("{}: {help}", e.message),
            None => e.message,
        }),
    }
}

impl Overrides {
    /// Gives the parameter `name` the value `value`, in the unit the
    /// parameter is written in (`--set name=value`); a later one wins.
    pub fn with_param(mut self, name: &str, value: f64) -> Self {
        self.set.push(SetValue::new(name, value));
        self
    }

    /// Gives the parameter `name` the value `value` in `unit` (`--set
    /// name=value [unit]`): converted to the parameter's unit, which must be
    /// of the same dimension (`E0085` from [`plan`] otherwise).
    pub fn with_param_in(mut self, name: &str, value: f64, unit: Unit) -> Self {
        self.set.push(SetValue {
            unit: Some(unit),
            ..SetValue::new(name, value)
        });
        self
    }

    /// The start time \[s\] (`--t-start`).
    pub fn t_start(mut self, t: f64) -> Self {
        self.given.t_start = Some(t);
        self
    }

    /// The end time \[s\] (`--t-end`).
    pub fn t_end(mut self, t: f64) -> Self {
        self.given.t_end = Some(t);
        self
    }

    /// The interval between output rows \[s\] (`--dt`).
    pub fn dt(mut self, dt: f64) -> Self {
        self.given.dt = Some(dt);
        self
    }

    /// The relative tolerance (`--rtol`).
    pub fn rtol(mut self, rtol: f64) -> Self {
        self.given.rtol = Some(rtol);
        self
    }

    /// The absolute tolerance, a fraction of each state's scale (`--atol`).
    pub fn atol(mut self, atol: f64) -> Self {
        self.given.atol = Some(atol);
        self
    }

    /// The integration method (`--solver`).
    pub fn solver(mut self, method: Method) -> Self {
        self.method = Some(method);
        self
    }
}

impl From<Given> for Overrides {
    /// The settings `given`, with the model's method and parameter values.
    fn from(given: Given) -> Overrides {
        Overrides {
            given,
            ..Overrides::default()
        }
    }
}

/// The resolved settings of a run.
///
/// Invariants: `settings.t_start` is finite and below `t_end`; `t_end`,
/// `dt`, `rtol`, `atol`, `max_step` are positive (and finite, except
/// `max_step`, which may be infinite), and the grid has at most
/// [`crate::runtime::settings::MAX_ROWS`] rows; `params` holds one finite-or-not value per parameter
/// of the model, in its order (compiling rejects non-finite ones).
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The times, tolerances and limits (`atol` a fraction of each state's
    /// scale, see [`crate::runtime::solver::tolerance`]).
    pub settings: Settings,
    /// The integration method the run starts with (`auto` chooses by
    /// stiffness at the start, and may switch during the run).
    pub method: Method,
    /// Where the model's `sim` block chose `method`; `None` when it came
    /// from the command line or is the default.
    pub method_span: Option<Span>,
    /// The value of every parameter, in SI units, in the model's order.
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

/// Resolves the settings of a run of `eqs` (derived without errors) with
/// the command line's `overrides`.
pub fn plan(eqs: &Equations, overrides: &Overrides) -> Result<Plan, Vec<Diagnostic>> {
    let defs = &eqs.definitions;
    let (params, warnings) = parameter_values(eqs, overrides)?;
    let asker = Asker::Run {
        given: &overrides.given,
        set: !overrides.set.is_empty(),
    };
    let settings = settings::resolve(&defs.settings, &params, asker)?;
    let from_model = defs.settings.solver.filter(|_| overrides.method.is_none());
    let method = overrides
        .method
        .or(from_model.map(|(m, _)| m))
        .unwrap_or(Method::Auto);
    Ok(Plan {
        settings,
        method,
        method_span: from_model.map(|(_, span)| span),
        params,
        warnings,
    })
}

/// The value of every parameter with the `--set` overrides, and the
/// warnings of overridden derived parameters.
fn parameter_values(
    eqs: &Equations,
    overrides: &Overrides,
) -> Result<(Vec<f64>, Vec<Diagnostic>), Vec<Diagnostic>> {
    let defs = &eqs.definitions;
    let mut errors = Vec::new();
    let mut set = Vec::new();
    let mut warnings = Vec::new();
    for given in &overrides.set {
        let name = &given.name;
        match defs.param_by_name(name) {
            Some(id) => {
                let flag = format!("--set {name}={}", given.shown());
                let own = match in_own_unit(
                    &defs.params[id.0],
                    given.value,
                    given.unit.as_ref(),
                    &flag,
                ) {
                    Ok(own) => own,
                    Err(d) => {
                        errors.push(*d);
                        continue;
                    }
                };
                if !set.iter().any(|(p, _)| *p == id) {
                    warnings.extend(derived_override(defs, id, &flag));
                }
                let si = defs.params[id.0]
                    .unit
                    .as_ref()
                    .map_or(own, |u| u.to_si(own));
                set.retain(|(p, _)| *p != id);
                set.push((id, si));
            }
            None => errors.push(unknown_parameter(eqs, "--set", name)),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    match defs.param_values(&set) {
        Ok(values) => Ok((values, warnings)),
        Err(e) => {
            let param = &defs.params[e.param.0];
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

/// `value`, written in `unit` (`None`: in the parameter's own unit), in the
/// unit `param` is written in (SI when it has none), for the option `flag`
/// (`--set p=80 [bar]`); `E0085` when the unit is not of the parameter's
/// dimension (its written unit's, or the one the model determines for it).
pub fn in_own_unit(
    param: &ParamInfo,
    value: f64,
    unit: Option<&Unit>,
    flag: &str,
) -> Result<f64, Box<Diagnostic>> {
    let Some(unit) = unit else {
        return Ok(value);
    };
    let own = param.unit.clone().or_else(|| {
        param
            .si_unit
            .as_deref()
            .and_then(|u| crate::units::parse(u).ok())
    });
    let si = unit.to_si(value);
    let dim = own.as_ref().map_or(Dim::NONE, |u| u.dim);
    if unit.dim == dim {
        return Ok(own.map_or(si, |u| u.from_si(si)));
    }
    let (written, example) = match &own {
        Some(u) => (
            format!("`{}` is in `{}`", param.name, u.text),
            format!("`[{}]`", u.text),
        ),
        None => (
            format!("`{}` is dimensionless", param.name),
            "`[1]`".to_string(),
        ),
    };
    Err(Box::new(
        Diagnostic::error(
            codes::DECLARED_UNIT,
            format!("`{flag}`: `{}` is not of the dimension of `{}`", unit.text, param.name),
        )
        .with_primary(param.span, written)
        .with_help(format!(
            "give the value in a unit of that dimension, such as {example}, or as a number alone, in the parameter's own unit"
        )),
    ))
}

/// The warning for an override (`--set tau=...`, `--param tau=...`, named
/// by `flag`) of a derived parameter (`param tau = R*C`): the override
/// replaces the parameter's value alone, as a `Some` does in the `Params`
/// of emitted code; what the parameter is computed from keeps its value.
pub fn derived_override(defs: &Definitions, id: ParamId, flag: &str) -> Option<Diagnostic> {
    let param = &defs.params[id.0];
    if !param.is_derived() {
        return None;
    }
    let mut from = Vec::new();
    param.value.walk(&mut |e| {
        if let ExprKind::Param(p) = e.kind {
            let name = format!("`{}`", defs.params[p.0].name);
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

/// `E0043` for `flag NAME=...` (`--set`, `--param`) naming no parameter.
/// When `NAME` is a signal (a `let`, or an input a part's instance gives),
/// the error points at its value and names the parameters it is computed
/// from, which can be set.
pub fn unknown_parameter(eqs: &Equations, flag: &str, name: &str) -> Diagnostic {
    let defs = &eqs.definitions;
    let d = Diagnostic::error(
        codes::UNKNOWN_PARAMETER,
        format!("`{flag} {name}=...`: the model has no parameter `{name}`"),
    );
    if let Some(signal) = eqs.signals.iter().find(|s| s.name == name) {
        return signal_not_parameter(eqs, d, signal, flag);
    }
    let mut d = d;
    let best = defs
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
    let all: Vec<&str> = defs.params.iter().map(|p| p.name.as_str()).collect();
    if all.is_empty() {
        d.with_note("the model declares no parameters")
    } else {
        d.with_note(format!("the parameters are: {}", all.join(", ")))
    }
}

/// `E0043`'s label and help when the name is the signal `signal`: its value
/// is computed, and the parameters it uses are what can be set.
fn signal_not_parameter(
    eqs: &Equations,
    d: Diagnostic,
    signal: &crate::equations::NamedValue,
    flag: &str,
) -> Diagnostic {
    let needed = eqs.ir.needed([signal.value]);
    let used: Vec<String> = (0..eqs.ir.len())
        .filter(|&i| needed[i])
        .filter_map(
            |i| match eqs.ir.op(crate::equations::ir::NodeId(i as u32)) {
                crate::equations::ir::Op::Param(p) => {
                    Some(&eqs.definitions.params[p as usize].name)
                }
                _ => None,
            },
        )
        .map(|p| format!("`{flag} {p}=...`"))
        .collect();
    let d = d.with_primary(
        signal.value_span,
        format!("`{}` is a signal, computed from this", signal.name),
    );
    match used.as_slice() {
        [] => d.with_help("its value uses no parameter: change it in the model"),
        [one] => d.with_help(format!("set the parameter it uses instead: {one}")),
        _ => d.with_help(format!(
            "set a parameter it uses instead: {}",
            used.join(", ")
        )),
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
