//! Parameters, signals, outputs and functions: their resolution (units to
//! SI), their order of definition (each after what it uses, cycles
//! reported) and the check of the parameters' values.

use super::build::duplicate;
use super::expr::{eval_constant, Builtin, EvalError, Expr, ExprKind};
use super::expr::{ParamId, SignalId};
use super::resolve::{Context, Resolver};
use super::settings::{has_nan_literal, param_inputs_finite};
use super::units;
use super::*;
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::syntax::ast;

/// The parameters, resolved (their values in SI), and an order in which
/// each comes after those it uses.
pub(super) fn resolve_params(
    resolver: &mut Resolver,
    decls: &[&ast::ParamDecl],
) -> (Vec<Param>, Vec<ParamId>) {
    let mut params = Vec::new();
    let mut deps = Vec::new();
    for decl in decls {
        resolver.what = "a parameter";
        resolver.param_deps.clear();
        // A parameter without a value only reaches here from a model whose
        // elaboration reported it; NaN stands in.
        let value = match &decl.value {
            Some(value) => resolver.resolve(value, Context::Constant),
            None => Expr {
                kind: ExprKind::Number(f64::NAN),
                span: decl.name.span,
            },
        };
        let (value, unit, declared) = in_si(resolver, value, &decl.unit, &decl.declared);
        deps.push(resolver.param_deps.drain(..).map(|p| p.0).collect());
        params.push(Param {
            name: decl.name.name.clone(),
            span: decl.name.span,
            value,
            unit,
            declared,
            description: decl.description.clone(),
        });
    }
    let named = params.iter().map(|p| (p.name.clone(), p.span));
    let order = order_of(&deps, named, "parameter", resolver.sink);
    (params, order.into_iter().map(ParamId).collect())
}

/// The signals, resolved (their values in SI), and an order in which each
/// comes after those it uses.
pub(super) fn resolve_signals(
    resolver: &mut Resolver,
    decls: &[&ast::LetDecl],
) -> (Vec<Signal>, Vec<SignalId>) {
    let mut signals = Vec::new();
    let mut deps = Vec::new();
    for decl in decls {
        resolver.what = "a signal";
        resolver.signal_deps.clear();
        let value = resolver.resolve(&decl.value, Context::Signal);
        let (value, unit, declared) = in_si(resolver, value, &decl.unit, &decl.declared);
        deps.push(resolver.signal_deps.drain(..).map(|s| s.0).collect());
        signals.push(Signal {
            name: decl.name.name.clone(),
            span: decl.name.span,
            value,
            unit,
            declared,
            description: decl.description.clone(),
        });
    }
    let named = signals.iter().map(|s| (s.name.clone(), s.span));
    let order = order_of(&deps, named, "signal", resolver.sink);
    (signals, order.into_iter().map(SignalId).collect())
}

/// A definition's value converted to SI from the unit it is written in,
/// with that unit and the unit it is declared in (a submodel's parameter
/// given in another unit).
fn in_si(
    resolver: &mut Resolver,
    value: Expr,
    unit: &Option<ast::UnitText>,
    declared: &Option<ast::UnitText>,
) -> (Expr, Option<WrittenUnit>, Option<WrittenUnit>) {
    let unit = unit
        .as_ref()
        .and_then(|u| units::read_unit(u, resolver.sink));
    let value = units::to_si(value, unit.as_ref());
    let declared = declared
        .as_ref()
        .and_then(|u| units::read_unit(u, resolver.sink));
    (value, unit, declared)
}

/// [`order_definitions`] of the `named` definitions (name, span) with the
/// dependencies `deps`.
fn order_of(
    deps: &[Vec<usize>],
    named: impl Iterator<Item = (String, Span)>,
    what: &str,
    sink: &mut Sink,
) -> Vec<usize> {
    let (names, spans): (Vec<String>, Vec<Span>) = named.unzip();
    order_definitions(deps, &names, &spans, what, sink)
}

/// The outputs, resolved (their values in SI); a second output of a name
/// is reported and left out.
pub(super) fn resolve_outputs(resolver: &mut Resolver, decls: &[&ast::OutputDecl]) -> Vec<Output> {
    let mut outputs: Vec<Output> = Vec::new();
    for decl in decls {
        if let Some(first) = outputs.iter().find(|o| o.name == decl.name.name) {
            duplicate(resolver.sink, "output", &decl.name, first.span);
            continue;
        }
        resolver.what = "an output";
        let value = resolver.resolve(&decl.value, Context::Signal);
        let (value, unit, _) = in_si(resolver, value, &decl.unit, &None);
        outputs.push(Output {
            name: decl.name.name.clone(),
            span: decl.name.span,
            value,
            unit,
            description: decl.description.clone(),
        });
    }
    outputs
}

/// Orders definitions so that each follows those it uses; reports cycles.
pub(super) fn order_definitions(
    deps: &[Vec<usize>],
    names: &[String],
    spans: &[Span],
    what: &str,
    sink: &mut Sink,
) -> Vec<usize> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Active,
        Done,
    }
    let n = deps.len();
    let mut marks = vec![Mark::New; n];
    let mut order = Vec::with_capacity(n);
    let mut reported = vec![false; n];
    for root in 0..n {
        if marks[root] != Mark::New {
            continue;
        }
        // Iterative depth-first search; `stack` holds (node, next dependency).
        let mut stack = vec![(root, 0usize)];
        marks[root] = Mark::Active;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            if *next < deps[node].len() {
                let dep = deps[node][*next];
                *next += 1;
                match marks[dep] {
                    Mark::New => {
                        marks[dep] = Mark::Active;
                        stack.push((dep, 0));
                    }
                    Mark::Active => {
                        let start = stack.iter().position(|(s, _)| *s == dep).unwrap_or(0);
                        let cycle: Vec<usize> = stack[start..].iter().map(|(s, _)| *s).collect();
                        if cycle.iter().all(|&c| !reported[c]) {
                            for &c in &cycle {
                                reported[c] = true;
                            }
                            let chain: Vec<String> = cycle
                                .iter()
                                .chain(std::iter::once(&dep))
                                .map(|&c| format!("`{}`", names[c]))
                                .collect();
                            let mut d = Diagnostic::error(
                                codes::DEFINITION_CYCLE,
                                format!(
                                    "the {what} `{}` is defined in terms of itself",
                                    names[dep]
                                ),
                            )
                            .with_primary(spans[dep], "part of a cycle")
                            .with_note(format!("the cycle: {}", chain.join(" uses ")));
                            for &c in cycle.iter().skip(1) {
                                d = d.with_secondary(spans[c], "also in the cycle");
                            }
                            sink.push(d.with_help(
                                "give one of them a value that does not depend on the others",
                            ));
                        }
                    }
                    Mark::Done => {}
                }
            } else {
                marks[node] = Mark::Done;
                order.push(node);
                stack.pop();
            }
        }
    }
    order
}

/// Evaluates the parameters once with their own values, to report division
/// by zero and values that are not finite, then checks the ramps' durations
/// and the settings with these values.
pub(super) fn check_param_values(graph: &BondGraph, sink: &mut Sink) {
    let mut values = vec![f64::NAN; graph.params.len()];
    for &id in &graph.param_order {
        let param = &graph.params[id.0];
        match eval_constant(&param.value, &values) {
            Ok(v) if v.is_finite() => values[id.0] = v,
            Ok(v) => {
                if !has_nan_literal(&param.value) && param_inputs_finite(&param.value, &values) {
                    sink.push(
                        Diagnostic::error(
                            codes::NON_FINITE_PARAMETER,
                            format!("the parameter `{}` evaluates to {}", param.name, v),
                        )
                        .with_primary(param.value.span, "not a finite number")
                        .with_help("check for the square root or logarithm of a negative number, or an overflow"),
                    );
                }
                values[id.0] = v;
            }
            Err(EvalError::DivisionByZero(span)) => {
                sink.push(
                    Diagnostic::error(
                        codes::DIVISION_BY_ZERO,
                        format!("the parameter `{}` divides by zero", param.name),
                    )
                    .with_primary(span, "this is zero")
                    .with_secondary(param.span, "in this parameter"),
                );
                values[id.0] = f64::NAN;
            }
            Err(EvalError::NotConstant(_)) => values[id.0] = f64::NAN,
        }
    }
    check_ramp_durations(graph, &values, sink);
    super::settings::check_model(&graph.settings, &values, sink);
}

/// Every expression of the graph: parameters, signals, outputs, initial
/// values and the elements' laws.
fn expressions(graph: &BondGraph) -> Vec<&Expr> {
    let mut all: Vec<&Expr> = Vec::new();
    all.extend(graph.params.iter().map(|p| &p.value));
    all.extend(graph.signals.iter().map(|s| &s.value));
    all.extend(graph.outputs.iter().map(|o| &o.value));
    all.extend(graph.inits.iter().map(|i| &i.value));
    for node in graph.graph.node_indices() {
        let Some(element) = graph.element(node) else {
            continue;
        };
        match &element.law {
            ElementLaw::Source { value: e, .. }
            | ElementLaw::LinearR { r: e }
            | ElementLaw::LinearC { c: e }
            | ElementLaw::LinearI { i: e }
            | ElementLaw::Transformer { modulus: e }
            | ElementLaw::Gyrator { modulus: e } => all.push(e),
            ElementLaw::PortLaws(laws) => all.extend(laws.iter().map(|l| &l.value)),
        }
    }
    all
}

/// `ramp(t0, d)` rises over the duration `d`, which must be positive: with
/// `d = 0` it divides by zero at `t0`, with `d < 0` it never rises. A
/// duration that is a constant expression is checked here (`E0026`).
fn check_ramp_durations(graph: &BondGraph, values: &[f64], sink: &mut Sink) {
    for expr in expressions(graph) {
        expr.walk(&mut |e| {
            let ExprKind::Call(Builtin::Ramp, args) = &e.kind else {
                return;
            };
            let Some(duration) = args.get(1) else {
                return;
            };
            if !duration.is_constant() {
                return;
            }
            match eval_constant(duration, values) {
                Ok(d) if d > 0.0 && d.is_finite() => {}
                Ok(d) if d.is_nan() => {}
                Ok(d) => sink.push(
                    Diagnostic::error(
                        codes::BAD_ARGUMENT,
                        format!(
                            "the duration of `ramp` must be positive, not {}",
                            crate::diagnostics::number(d)
                        ),
                    )
                    .with_primary(duration.span, "the time the ramp takes to rise from 0 to 1")
                    .with_note("`ramp(t0, d)` is 0 before `t0`, rises to 1 over `d`, then stays 1")
                    .with_help("for a jump at `t0` write `step(t0)`; for a ramp without end write `ramp(t0)`"),
                ),
                Err(_) => {}
            }
        });
    }
}
