//! The laws an assignment uses in the causal form they are not written in:
//! which they are, how each is solved (closed form or Newton, or whole on
//! a loop), and the warning for a resistor law used inverted.

use super::invert::{self, Inverse};
use super::problem::{Need, Problem};
use super::{AlgebraicLoop, Causality, InvertedLaw};
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::graph::BondGraph;
use crate::graph::NodeIndex;
use crate::syntax::ast::PortVariable;

/// The laws the strokes use in the other causal form.
pub(super) fn inverted_laws(p: &Problem, values: &[bool]) -> Vec<InvertedLaw> {
    let graph = p.graph;
    let mut out = Vec::new();
    for port in &p.ports {
        let node = port.node.index() as u32;
        let receives = p.receives(node, port.bond, values[port.bond as usize]);
        let Some(element) = graph.element(port.node) else {
            continue;
        };
        let law = match &element.law {
            crate::graph::ElementLaw::PortLaws(laws) => laws.iter().find(|l| l.port == port.port),
            _ => None,
        };
        let Some(law) = law else { continue };
        let (inverse, solve_for) = match &port.need {
            Need::Written {
                receives: written,
                inverse,
            } if *written != receives => (
                inverse,
                if law.target == PortVariable::Effort {
                    PortVariable::Flow
                } else {
                    PortVariable::Effort
                },
            ),
            Need::Storage {
                integral_receives,
                derivative: Ok(Some(inverse)),
            } if *integral_receives != receives => {
                let solve_for = match (element.kind, law.rate) {
                    (crate::syntax::ast::ElementKind::C, false) => PortVariable::Displacement,
                    (crate::syntax::ast::ElementKind::C, true) => PortVariable::Flow,
                    (_, false) => PortVariable::Momentum,
                    (_, true) => PortVariable::Effort,
                };
                (inverse, solve_for)
            }
            _ => continue,
        };
        out.push(InvertedLaw {
            node: port.node,
            port: port.port,
            solve_for,
            inverse: inverse.clone(),
        });
    }
    out.sort_by_key(|l| (l.node, l.port));
    out
}

/// On an algebraic loop, each resistor law is solved in its total form,
/// the direction that is defined for every value the loop's iterates may
/// take. A law whose closed-form inverse is undefined somewhere while the
/// law is not (a Shockley diode `f = Is*(exp(e/Vt) - 1)` used to give `e`:
/// `Vt*ln(1 + f/Is)` is NaN for `f <= -Is`) is solved as written, by Newton
/// iteration with the loop (`inverted`'s entry becomes [`Inverse::Newton`]).
/// A law used as written that is undefined somewhere while its closed-form
/// inverse is not (`e = Vt*ln(1 + f/Is)` used to give `e`) is returned:
/// the equations make its output the loop's unknown and its inverse the
/// residual. Either way the unknown is the law's effort (or flow) on the
/// side where it is finite, as circuit simulators take node voltages. Off a
/// loop a law is evaluated once at values the model gives, and keeps its form.
pub(super) fn total_forms_on_loops(
    p: &Problem,
    values: &[bool],
    loops: &[AlgebraicLoop],
    inverted: &mut [InvertedLaw],
) -> Vec<InvertedLaw> {
    let graph = p.graph;
    let mut on_loop = vec![false; graph.bond_count()];
    for l in loops {
        for b in &l.bonds {
            on_loop[b.index()] = true;
        }
    }
    let resistor_on_loop = |node: NodeIndex, port: usize| {
        graph.element(node).is_some_and(|e| {
            !e.kind.is_storage()
                && e.ports
                    .get(port)
                    .and_then(|p| p.bond)
                    .is_some_and(|b| on_loop[b.index()])
        })
    };
    let partial = |steps: &[invert::SolveStep]| invert::any_fn(steps, &invert::InverseFn::partial);
    let undoes =
        |steps: &[invert::SolveStep]| invert::any_fn(steps, &invert::InverseFn::undoes_partial);
    for law in inverted.iter_mut() {
        if let Inverse::Symbolic(steps) = &law.inverse {
            if resistor_on_loop(law.node, law.port) && partial(steps) && !undoes(steps) {
                law.inverse = Inverse::Newton;
            }
        }
    }
    let mut out = Vec::new();
    for port in &p.ports {
        let Need::Written {
            receives: written,
            inverse: Inverse::Symbolic(steps),
        } = &port.need
        else {
            continue;
        };
        let receives = p.receives(
            port.node.index() as u32,
            port.bond,
            values[port.bond as usize],
        );
        if *written == receives
            && resistor_on_loop(port.node, port.port)
            && undoes(steps)
            && !partial(steps)
        {
            out.push(InvertedLaw {
                node: port.node,
                port: port.port,
                solve_for: if receives {
                    PortVariable::Effort
                } else {
                    PortVariable::Flow
                },
                inverse: Inverse::Symbolic(steps.clone()),
            });
        }
    }
    out.sort_by_key(|l| (l.node, l.port));
    out
}

/// A warning for each resistor law used in the causal form it is not written in.
pub(super) fn report_inverted(graph: &BondGraph, causality: &Causality, sink: &mut Sink) {
    for law in &causality.inverted {
        let Some(element) = graph.element(law.node) else {
            continue;
        };
        if element.kind.is_storage() {
            continue;
        }
        let Some(bond) = element.ports.get(law.port).and_then(|p| p.bond) else {
            continue;
        };
        let name = graph.port_label(law.node, law.port);
        let span = match &element.law {
            crate::graph::ElementLaw::PortLaws(laws) => laws
                .iter()
                .find(|l| l.port == law.port)
                .map_or(graph[law.node].name_span, |l| l.span),
            _ => graph[law.node].name_span,
        };
        let (written, input) = if law.solve_for == PortVariable::Effort {
            ("f", "e")
        } else {
            ("e", "f")
        };
        let how = match law.inverse {
            Inverse::Symbolic(_) => format!("bgc solves it for `{input}` in closed form"),
            Inverse::Newton => {
                format!("bgc solves it for `{input}` by Newton iteration at each evaluation")
            }
        };
        let origin =
            causality.placed_by[bond.index()].map(|s| &causality.steps[causality.steps[s].origin]);
        let mut d = Diagnostic::warning(
            codes::INVERTED_LAW,
            format!("the law of `{name}` is used in the other causal form"),
        )
        .with_primary(
            span,
            format!("written for `{written}`, used to compute `{input}`"),
        )
        .with_secondary(
            graph[bond].arrow_span,
            "the causality of this bond needs it",
        )
        .with_note(how);
        if let Some(origin) = origin {
            if origin.node != law.node {
                d = d.with_note(format!(
                    "the stroke comes from `{}`",
                    graph[origin.node].name
                ));
            }
        }
        d = d.with_help(format!(
            "write the law as `{input} = ...` to use it as it is written"
        ));
        sink.push(d);
    }
}
