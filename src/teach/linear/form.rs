//! The linear form of a model's equations: the sources that are inputs,
//! a copy of the graph that reads them from new parameters, every state
//! derivative's row of coefficients, and whether the model is linear
//! time-invariant with piecewise-constant inputs (`check_lti`).

use super::extract::{reads_graph, Extract, Lin};
use super::{Input, NotLinear};
use crate::causality::Causality;
use crate::diagnostics::Sink;
use crate::equations::{derive, Equations};
use crate::graph::{BondGraph, ElementLaw, Expr, ExprKind, NodeKind, Param, ParamId};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::PortVariable;
use crate::teach::lower;
use crate::teach::names;
use crate::teach::term::Symbol;
use std::rc::Rc;

/// The sources whose value is an input: `(node, element, law variable,
/// value, bond)` for every `Se`, `Sf` and unmodulated `MSe`/`MSf` whose
/// value reads nothing of the graph.
fn input_sources(
    graph: &BondGraph,
) -> Vec<(
    NodeIndex,
    &crate::graph::Element,
    PortVariable,
    &Expr,
    EdgeIndex,
)> {
    let mut sources = Vec::new();
    for node in graph.nodes() {
        let NodeKind::Element(element) = &graph[node].kind else {
            continue;
        };
        let ElementLaw::Source { var, value } = &element.law else {
            continue;
        };
        if reads_graph(value) {
            continue;
        }
        let Some(bond) = element.ports.first().and_then(|p| p.bond) else {
            continue;
        };
        sources.push((node, &**element, *var, value, bond));
    }
    sources
}

/// The linear form of the equations: every state derivative (and loop
/// residual) as constant coefficients times states, inputs and loop
/// unknowns, the outputs that are linear, and what is needed to print or
/// evaluate them.
pub(super) struct Form {
    pub(super) copy: BondGraph,
    pub(super) eq: Equations,
    pub(super) first_input: usize,
    pub(super) inputs: Vec<Input>,
    pub(super) ex: Extract,
    pub(super) rows: Vec<Rc<Lin>>,
    pub(super) out_rows: Vec<(usize, Rc<Lin>)>,
    pub(super) outputs: Vec<Symbol>,
    pub(super) left_out: Vec<String>,
}

/// The linear form, or what is not linear.
pub(super) fn linear_form(
    graph: &BondGraph,
    causality: &Causality,
    state_symbols: &[Symbol],
) -> Result<Form, NotLinear> {
    if state_symbols.is_empty() {
        return Err(NotLinear::new("the model has no states".to_string(), None));
    }
    let first_input = graph.params.len();
    let (copy, inputs) = with_inputs(graph, causality);
    let mut sink = Sink::new();
    let dimensions = crate::dimensions::check(&copy, &mut Sink::new());
    let eq = derive(&copy, causality, &dimensions, &mut sink);
    if sink.has_errors() {
        return Err(NotLinear::new(
            "the equations could not be derived".to_string(),
            None,
        ));
    }
    let mut ex = Extract::new(eq.ir.clone(), first_input);
    let rows = state_rows(&mut ex, &eq, state_symbols)?;
    let mut out_rows = Vec::new();
    let mut outputs = Vec::new();
    let mut left_out = Vec::new();
    for (k, o) in eq.outputs.iter().enumerate() {
        match ex.lin(o.value) {
            Some(lin) if ex.ir.number(lin.constant) == Some(0.0) => {
                out_rows.push((k, lin));
                outputs.push(names::named(&o.name));
            }
            _ => left_out.push(o.name.clone()),
        }
    }
    Ok(Form {
        copy,
        eq,
        first_input,
        inputs,
        ex,
        rows,
        out_rows,
        outputs,
        left_out,
    })
}

/// A copy of the graph whose sources take their values from new
/// parameters, one input each (numbered after the model's parameters),
/// and those inputs.
fn with_inputs(graph: &BondGraph, causality: &Causality) -> (BondGraph, Vec<Input>) {
    let mut copy = graph.clone();
    let mut inputs = Vec::new();
    for (node, element, var, value, bond) in input_sources(graph) {
        let k = inputs.len();
        let id = ParamId(copy.params.len());
        copy.params.push(Param {
            name: names::input(k).text,
            span: value.span,
            value: Expr {
                kind: ExprKind::Number(0.0),
                span: value.span,
            },
            unit: None,
            declared: None,
            description: None,
        });
        copy.param_order.push(id);
        if let NodeKind::Element(e) = &mut copy[node].kind {
            e.law = ElementLaw::Source {
                var,
                value: Expr {
                    kind: ExprKind::Param(id),
                    span: value.span,
                },
            };
        }
        inputs.push(Input {
            symbol: names::input(k),
            source: format!("{} {}", element.kind.keyword(), graph[node].name),
            variable: names::bond(graph, bond, var == PortVariable::Effort),
            value: lower::expr(graph, causality, value),
        });
    }
    (copy, inputs)
}

/// The rows of the state derivatives, linear in the states and inputs with
/// no constant term, with every loop equation linear too; or what is not.
fn state_rows(
    ex: &mut Extract,
    eq: &Equations,
    state_symbols: &[Symbol],
) -> Result<Vec<Rc<Lin>>, NotLinear> {
    let state = |i: usize| {
        state_symbols
            .get(i)
            .map_or("?".to_string(), |s| s.text_dot())
    };
    let at_state = |i: usize| eq.states.get(i).map(|s| s.span);
    let mut rows = Vec::new();
    for (i, &d) in eq.derivatives.iter().enumerate() {
        let lin = ex.lin(d).ok_or_else(|| {
            NotLinear::new(
                format!("`{}` is not linear in the states and inputs", state(i)),
                at_state(i),
            )
        })?;
        rows.push(lin);
    }
    for tear in &eq.tears {
        match ex.lin(tear.residual) {
            None => {
                return Err(NotLinear::new(
                    format!("the loop equation of `{}` is not linear", tear.name),
                    Some(tear.span),
                ))
            }
            Some(lin) if ex.ir.number(lin.constant) != Some(0.0) => {
                return Err(NotLinear::new(
                    format!(
                        "the loop equation of `{}` has a constant term: the equations are affine, not linear",
                        tear.name
                    ),
                    Some(tear.span),
                ))
            }
            Some(_) => {}
        }
    }
    for (i, lin) in rows.iter().enumerate() {
        if ex.ir.number(lin.constant) != Some(0.0) {
            return Err(NotLinear::new(
                format!(
                    "`{}` has a constant term: the equations are affine, not linear",
                    state(i)
                ),
                at_state(i),
            ));
        }
    }
    Ok(rows)
}

/// Whether a model is linear time-invariant with inputs that are constant
/// between times known in advance (steps, `if` on `t` against a constant),
/// as `bgc sim --solver exact` needs: `Ok`, or what is not.
pub fn check_lti(
    graph: &BondGraph,
    causality: &Causality,
    equations: &Equations,
) -> Result<(), NotLinear> {
    if let Some(stop) = graph.stops.first() {
        return Err(NotLinear::new(
            "the exact solver runs to `t_end` and does not stop at a `stop when` condition"
                .to_string(),
            Some(stop.span),
        ));
    }
    let states = crate::teach::derivation::state_symbols(graph, equations);
    linear_form(graph, causality, &states)?;
    for (node, element, _, value, _) in input_sources(graph) {
        if !piecewise_constant(value) {
            return Err(NotLinear::new(
                format!(
                    "the value of `{} {}` is not constant between known times (only constants, `step(t0)` and `if` on `t` against a constant are)",
                    element.kind.keyword(),
                    graph[node].name
                ),
                Some(value.span),
            ));
        }
    }
    Ok(())
}

/// Whether an expression of time is constant between times known in
/// advance: it uses `t` only in `step(c)` and in comparisons of `t` with a
/// constant, which are the switching functions of time events.
fn piecewise_constant(expr: &Expr) -> bool {
    use crate::graph::expr::Builtin;
    use crate::syntax::ast::BinaryOp;
    let compares_time = |a: &Expr, b: &Expr| {
        (matches!(a.kind, ExprKind::Time) && b.is_constant())
            || (matches!(b.kind, ExprKind::Time) && a.is_constant())
    };
    match &expr.kind {
        ExprKind::Number(_) | ExprKind::Param(_) => true,
        ExprKind::Call(Builtin::Step, args) => args.iter().all(Expr::is_constant),
        ExprKind::Call(Builtin::Ramp, _) => false,
        ExprKind::Call(_, args) => args.iter().all(piecewise_constant),
        ExprKind::Unary(_, a) => piecewise_constant(a),
        ExprKind::Binary(
            BinaryOp::Lt | BinaryOp::Le | BinaryOp::Gt | BinaryOp::Ge | BinaryOp::Eq | BinaryOp::Ne,
            a,
            b,
        ) => compares_time(a, b) || (a.is_constant() && b.is_constant()),
        ExprKind::Binary(_, a, b) => piecewise_constant(a) && piecewise_constant(b),
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => piecewise_constant(cond) && piecewise_constant(then) && piecewise_constant(otherwise),
        _ => false,
    }
}
