//! Constitutive laws: checking each element's body against its kind.
//!
//! A law is written in one causal form (`f = g(e)` for a resistor that takes
//! effort, `e = g(q)` for a compliance, `der(e) = ...` for the rate form);
//! this module checks that the form fits the element (`E0015`), that every
//! port has exactly one law (`E0016`), and resolves the expressions.

use super::expr::{Expr, ExprKind};
use super::resolve::{Context, Resolver};
use super::{Bond, ElementLaw, Node, NodeKind, PortLaw};
use crate::diagnostics::{codes, Diagnostic};
use crate::syntax::ast::{self, ElementBody, ElementKind, PortVariable};
use petgraph::graph::{DiGraph, NodeIndex};

/// The resolved laws of the elements while the graph is built, in the
/// order of their nodes (each node at most once, their indices rising:
/// the elements' statements are read in the order their nodes were made).
/// A sorted vector, not a hash map: it is alive beside the graph at the
/// builder's peak, and a map of a large model's laws takes a third more.
pub(super) struct Laws(pub(super) Vec<(NodeIndex, ElementLaw)>);

impl Laws {
    /// The law of `node`, if it is an element whose law was resolved.
    pub(super) fn get(&self, node: NodeIndex) -> Option<&ElementLaw> {
        let i = self.0.binary_search_by_key(&node, |(n, _)| *n).ok()?;
        Some(&self.0[i].1)
    }
}

/// Resolves the body of an element into its law.
pub(super) fn resolve_law(
    resolver: &mut Resolver,
    graph: &DiGraph<Node, Bond>,
    node: NodeIndex,
    decl: &ast::ElementDecl,
) -> ElementLaw {
    let NodeKind::Element(element) = &graph[node].kind else {
        unreachable!("laws are resolved for elements only");
    };
    match &decl.body {
        ElementBody::Value(value) => value_law(resolver, element, node, decl, value),
        ElementBody::Laws(laws) => law_block(resolver, element, node, decl, laws),
    }
}

/// The law of an element written `= value`: a source value, a modulus or a
/// linear coefficient, by the element's kind (`E0016` on a multiport).
fn value_law(
    resolver: &mut Resolver,
    element: &super::Element,
    node: NodeIndex,
    decl: &ast::ElementDecl,
    value: &ast::Expr,
) -> ElementLaw {
    let kind = decl.kind;
    let (context, what) = match kind {
        ElementKind::Se | ElementKind::Sf => {
            (Context::Unmodulated { time: true }, "a source value")
        }
        ElementKind::TF | ElementKind::GY => (Context::Unmodulated { time: false }, "a modulus"),
        ElementKind::MSe | ElementKind::MSf => (Context::Signal, "a source value"),
        ElementKind::MTF | ElementKind::MGY => (Context::Signal, "a modulus"),
        _ => (Context::Signal, "a linear coefficient"),
    };
    resolver.what = what;
    let value = resolver.resolve(value, context);
    reject_own_ports(resolver, node, &value, what);
    if element.ports.len() > 1 && !kind.is_two_port() {
        let keyword = kind.keyword();
        resolver.sink.push(
            Diagnostic::error(
                codes::LAW_COUNT,
                format!(
                    "the multiport {keyword} `{}` needs one law per port",
                    decl.name.name
                ),
            )
            .with_primary(decl.name.span, "a single value cannot define several ports")
            .with_help(format!(
                "write a law block: `{keyword} {}({}) {{ ... }}`",
                decl.name.name,
                decl.ports()
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        );
    }
    match kind {
        ElementKind::Se | ElementKind::MSe => ElementLaw::Source {
            var: PortVariable::Effort,
            value,
        },
        ElementKind::Sf | ElementKind::MSf => ElementLaw::Source {
            var: PortVariable::Flow,
            value,
        },
        ElementKind::R => ElementLaw::LinearR { r: value },
        ElementKind::C => ElementLaw::LinearC { c: value },
        ElementKind::I => ElementLaw::LinearI { i: value },
        ElementKind::TF | ElementKind::MTF => ElementLaw::Transformer { modulus: value },
        ElementKind::GY | ElementKind::MGY => ElementLaw::Gyrator { modulus: value },
    }
}

/// The law of an element written as a block of port laws: each law checked
/// against its port and the element's kind, each port given exactly one.
fn law_block(
    resolver: &mut Resolver,
    element: &super::Element,
    node: NodeIndex,
    decl: &ast::ElementDecl,
    laws: &[ast::Law],
) -> ElementLaw {
    let kind = decl.kind;
    if kind.is_two_port() {
        let keyword = kind.keyword();
        resolver.sink.push(
            Diagnostic::error(
                codes::BAD_LAW_TARGET,
                format!("a {keyword} is defined by its modulus, not by laws"),
            )
            .with_primary(decl.name.span, "law block not allowed here")
            .with_help(format!(
                "write `{keyword} {} = m` (e1 = m*e2, f2 = m*f1 for a TF)",
                decl.name.name
            )),
        );
        return ElementLaw::Transformer {
            modulus: nan(decl.span),
        };
    }
    let mut port_laws: Vec<PortLaw> = Vec::new();
    // A law reported as malformed may have been meant for any port, so
    // "no law" would only repeat that error.
    let mut rejected = false;
    for law in laws {
        let Some(port) = law_port(resolver, element, decl, law) else {
            rejected = true;
            continue;
        };
        if !target_allowed(resolver, kind, law) {
            rejected = true;
            continue;
        }
        if let Some(first) = port_laws.iter().find(|l| l.port == port) {
            resolver.sink.push(
                Diagnostic::error(
                    codes::LAW_COUNT,
                    format!("{} has two laws", port_name(decl, element, port)),
                )
                .with_primary(law.target.span, "second law")
                .with_secondary(first.span, "first law")
                .with_note("each port has exactly one law, written in one causal form"),
            );
            continue;
        }
        port_laws.push(resolve_port_law(resolver, kind, node, port, law));
    }
    if !rejected {
        report_missing_laws(resolver, element, decl, &port_laws);
    }
    if kind.is_source() {
        return match port_laws.into_iter().next() {
            Some(law) => ElementLaw::Source {
                var: law.target,
                value: law.value,
            },
            None => ElementLaw::Source {
                var: PortVariable::Effort,
                value: nan(decl.span),
            },
        };
    }
    ElementLaw::PortLaws(port_laws)
}

/// One law of a block, resolved in its kind's context and its variables
/// checked.
fn resolve_port_law(
    resolver: &mut Resolver,
    kind: ElementKind,
    node: NodeIndex,
    port: usize,
    law: &ast::Law,
) -> PortLaw {
    resolver.what = "a law";
    let context = match kind {
        ElementKind::Se | ElementKind::Sf => Context::Unmodulated { time: true },
        ElementKind::MSe | ElementKind::MSf => Context::Signal,
        _ => Context::Law(node),
    };
    let value = resolver.resolve(&law.value, context);
    check_law_variables(resolver, kind, law, node, port, &value);
    PortLaw {
        port,
        target: law.target.var,
        rate: law.derivative,
        value,
        span: law.target.span,
    }
}

/// `E0016` for every port of the element that no law defines, with
/// example laws of its kind.
fn report_missing_laws(
    resolver: &mut Resolver,
    element: &super::Element,
    decl: &ast::ElementDecl,
    port_laws: &[PortLaw],
) {
    for (index, port) in element.ports.iter().enumerate() {
        if port_laws.iter().any(|l| l.port == index) {
            continue;
        }
        let examples: &[&str] = match decl.kind {
            ElementKind::C => &["e = q/C", "der(e) = f/C"],
            ElementKind::I => &["f = p/m", "der(f) = e/m"],
            ElementKind::R => &["f = g(e)", "e = g(f)"],
            ElementKind::Se | ElementKind::MSe => &["e = value"],
            _ => &["f = value"],
        };
        let one_port = element.ports.len() == 1;
        let target = examples
            .iter()
            .map(|e| {
                let e = if one_port {
                    e.to_string()
                } else {
                    with_port(e, &port.name)
                };
                format!("`{e}`")
            })
            .collect::<Vec<_>>()
            .join(" or ");
        resolver.sink.push(
            Diagnostic::error(
                codes::LAW_COUNT,
                format!("{} has no law", port_name(decl, element, index)),
            )
            .with_primary(
                if one_port { decl.name.span } else { port.span },
                "no law defines this port",
            )
            .with_help(format!("add a law such as {target}")),
        );
    }
}

/// An example law with its port variables named on a multiport's `port`
/// (`e = q/C` on `a` reads `a.e = a.q/C`).
fn with_port(example: &str, port: &str) -> String {
    let mut out = String::new();
    let mut previous = ' ';
    for c in example.chars() {
        if matches!(c, 'e' | 'f' | 'q' | 'p') && !previous.is_alphanumeric() {
            out.push_str(port);
            out.push('.');
        }
        out.push(c);
        previous = c;
    }
    out
}

fn nan(span: crate::syntax::Span) -> Expr {
    Expr {
        kind: ExprKind::Number(f64::NAN),
        span,
    }
}

fn port_name(decl: &ast::ElementDecl, element: &super::Element, port: usize) -> String {
    if element.ports.len() == 1 {
        format!("`{}`", decl.name.name)
    } else {
        format!(
            "port `{}` of `{}`",
            element.ports[port].name, decl.name.name
        )
    }
}

/// The port a law defines, or `None` after reporting why there is none.
fn law_port(
    resolver: &mut Resolver,
    element: &super::Element,
    decl: &ast::ElementDecl,
    law: &ast::Law,
) -> Option<usize> {
    match &law.target.port {
        None if element.ports.len() == 1 => Some(0),
        None => {
            resolver.sink.push(
                Diagnostic::error(
                    codes::BAD_LAW_TARGET,
                    format!("which port of `{}` does this law define?", decl.name.name),
                )
                .with_primary(law.target.span, "no port named")
                .with_help(format!(
                    "name the port: {}",
                    element
                        .ports
                        .iter()
                        .map(|p| format!("`{}.{}`", p.name, law.target.var.letter()))
                        .collect::<Vec<_>>()
                        .join(" or ")
                )),
            );
            None
        }
        Some(port) => {
            let index = element
                .ports
                .iter()
                .position(|p| p.name == port.name && element.ports.len() > 1);
            if index.is_none() {
                let help = if element.ports.len() == 1 {
                    format!(
                        "`{}` is a one-port element: write `{} = ...`",
                        decl.name.name,
                        law.target.var.letter()
                    )
                } else {
                    format!(
                        "the ports of `{}` are {}",
                        decl.name.name,
                        element
                            .ports
                            .iter()
                            .map(|p| format!("`{}`", p.name))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                };
                resolver.sink.push(
                    Diagnostic::error(
                        codes::UNKNOWN_PORT,
                        format!("`{}` has no port `{}`", decl.name.name, port.name),
                    )
                    .with_primary(port.span, "no such port")
                    .with_help(help),
                );
            }
            index
        }
    }
}

/// Whether the law's target variable and form fit the element kind.
fn target_allowed(resolver: &mut Resolver, kind: ElementKind, law: &ast::Law) -> bool {
    use PortVariable::*;
    let var = law.target.var;
    let ok = match kind {
        ElementKind::Se | ElementKind::MSe => var == Effort && !law.derivative,
        ElementKind::Sf | ElementKind::MSf => var == Flow && !law.derivative,
        ElementKind::R => matches!(var, Effort | Flow) && !law.derivative,
        ElementKind::C => var == Effort,
        ElementKind::I => var == Flow,
        _ => false,
    };
    if ok {
        return true;
    }
    let (note, help) = match kind {
        ElementKind::Se | ElementKind::MSe => {
            ("a source of effort defines its effort", "write `e = value`")
        }
        ElementKind::Sf | ElementKind::MSf => {
            ("a source of flow defines its flow", "write `f = value`")
        }
        ElementKind::R => (
            "a resistor relates effort and flow without a state",
            "write `f = g(e)` (effort in) or `e = g(f)` (flow in)",
        ),
        ElementKind::C => (
            "a compliance defines its effort, from its displacement q or in rate form",
            "write `e = g(q)` or `der(e) = g(f)`",
        ),
        ElementKind::I => (
            "an inertia defines its flow, from its momentum p or in rate form",
            "write `f = g(p)` or `der(f) = g(e)`",
        ),
        _ => ("", ""),
    };
    let written = if law.derivative {
        format!("der({})", var.letter())
    } else {
        var.letter().to_string()
    };
    resolver.sink.push(
        Diagnostic::error(
            codes::BAD_LAW_TARGET,
            format!("a {} cannot define `{}`", kind.keyword(), written),
        )
        .with_primary(law.target.span, "not a variable this element defines")
        .with_note(note)
        .with_help(help),
    );
    false
}

/// Checks that a law does not use its own output, nor the energy variable
/// of the form it is not written in.
fn check_law_variables(
    resolver: &mut Resolver,
    kind: ElementKind,
    law: &ast::Law,
    node: NodeIndex,
    port: usize,
    value: &Expr,
) {
    let node_of_law = |e: &Expr| match e.kind {
        ExprKind::PortVar {
            node: n,
            port: p,
            var,
        } if n == node => Some((p, var)),
        _ => None,
    };
    let mut problems = Vec::new();
    value.walk(&mut |e| {
        let Some((p, var)) = node_of_law(e) else { return };
        if p != port {
            return;
        }
        let uses_own_output = var == law.target.var && !law.derivative;
        let rate_uses_energy = law.derivative && matches!(var, PortVariable::Displacement | PortVariable::Momentum);
        if uses_own_output {
            let written = match &law.target.port {
                Some(p) => format!("{}.{}", p.name, var.letter()),
                None => var.letter().to_string(),
            };
            problems.push((e.span, format!("the law of `{written}` uses `{written}` itself"), "a law computes its variable from the others; solve it for that variable"));
        } else if rate_uses_energy {
            problems.push((
                e.span,
                format!("`{}` is not defined in rate form", var.letter()),
                if kind == ElementKind::C {
                    "in rate form the state of a C is its effort `e`; write the law with `e` and `f`"
                } else {
                    "in rate form the state of an I is its flow `f`; write the law with `e` and `f`"
                },
            ));
        }
    });
    // Only the node's own ports matter here; other elements' variables are signals.
    for (span, message, help) in problems {
        resolver.sink.push(
            Diagnostic::error(codes::INVISIBLE_VARIABLE, message)
                .with_primary(span, "not visible in this law")
                .with_help(help),
        );
    }
}

/// A linear coefficient, a source value or a modulus may not use the
/// element's own port variables: that would make it a law, not a value.
fn reject_own_ports(resolver: &mut Resolver, node: NodeIndex, value: &Expr, what: &str) {
    let mut spans = Vec::new();
    value.walk(&mut |e| {
        if let ExprKind::PortVar { node: n, .. } = e.kind {
            if n == node {
                spans.push(e.span);
            }
        }
    });
    for span in spans {
        resolver.sink.push(
            Diagnostic::error(
                codes::INVISIBLE_VARIABLE,
                format!("{what} cannot use the element's own port variables"),
            )
            .with_primary(span, "a port variable of this element")
            .with_help(
                "write the relation as a law instead: `R r { e = g(f) }`, `C c { e = g(q) }`",
            ),
        );
    }
}
