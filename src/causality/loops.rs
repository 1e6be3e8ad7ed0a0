//! Algebraic loops: cycles of instantaneous dependencies between variables.
//!
//! Once every bond has a stroke, each junction, two-port and law computes
//! some variables from others; the strongly connected components of that
//! dependency graph are the algebraic loops (found in `evaluate.rs`).
//! This module holds their description, the warning that reports them, and
//! how an expression's leaves and a junction's common variable map to the
//! variables computed, which the equations stage shares.

use super::Causality;
use crate::diagnostics::{codes, shortened, Diagnostic, Sink};
use crate::graph::{BondGraph, Expr, ExprKind, NodeKind, SignalId};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{JunctionKind, PortVariable};
use foldhash::HashSet;

/// A variable that is computed, not integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    /// The effort of a bond.
    Effort(EdgeIndex),
    /// The flow of a bond.
    Flow(EdgeIndex),
    /// A signal (`let`).
    Signal(SignalId),
}

/// One algebraic loop: the variables in it, and the bonds and elements they belong to.
#[derive(Debug, Clone, PartialEq)]
pub struct AlgebraicLoop {
    /// The variables that depend on each other around the loop.
    pub vars: Vec<Var>,
    /// The bonds whose effort or flow is in `vars`, sorted.
    pub bonds: Vec<EdgeIndex>,
    /// The elements at the ends of those bonds, sorted.
    pub elements: Vec<NodeIndex>,
}

/// The bond whose effort (0-junction) or flow (1-junction) sets a junction's common variable.
pub fn junction_setter(
    graph: &BondGraph,
    causality: &Causality,
    node: NodeIndex,
) -> Option<EdgeIndex> {
    if let Some(setter) = causality.setters.get(node.index()) {
        return *setter;
    }
    let NodeKind::Junction(kind) = &graph[node].kind else {
        return None;
    };
    let want_in = *kind == JunctionKind::Zero;
    graph
        .bonds_at(node)
        .into_iter()
        .find(|&b| causality.effort_in(graph, node, b) == want_in)
}

/// The computed variable an expression leaf stands for, if any.
pub fn leaf_var(graph: &BondGraph, causality: &Causality, expr: &Expr) -> Option<Var> {
    match expr.kind {
        ExprKind::Signal(id) => Some(Var::Signal(id)),
        ExprKind::BondVar { bond, var } => Some(match var {
            PortVariable::Flow => Var::Flow(bond),
            _ => Var::Effort(bond),
        }),
        ExprKind::PortVar { node, port, var } => {
            let bond = graph.element(node)?.ports.get(port)?.bond?;
            match var {
                PortVariable::Effort => Some(Var::Effort(bond)),
                PortVariable::Flow => Some(Var::Flow(bond)),
                _ => None,
            }
        }
        ExprKind::JunctionVar { node, var } => {
            let bond = junction_setter(graph, causality, node)?;
            Some(match var {
                PortVariable::Flow => Var::Flow(bond),
                _ => Var::Effort(bond),
            })
        }
        _ => None,
    }
}

/// The most bonds of one loop its warning marks in the source.
const MAX_MARKED: usize = 20;

/// Reports each loop of `loops` as a warning naming its bonds and elements
/// (the middle of a long list left out).
pub(super) fn report(
    graph: &BondGraph,
    causality: &Causality,
    loops: &[AlgebraicLoop],
    sink: &mut Sink,
) {
    for found in loops {
        let bond_names: Vec<String> = found.bonds.iter().map(|&b| graph[b].name.clone()).collect();
        let element_names: Vec<String> = found
            .elements
            .iter()
            .map(|&n| format!("`{}`", graph[n].name))
            .collect();
        let Some(&first) = found.bonds.first() else {
            continue;
        };
        let mut d = Diagnostic::warning(
            codes::ALGEBRAIC_LOOP,
            format!("algebraic loop through bonds {}", shortened(&bond_names)),
        )
        .with_primary(graph[first].arrow_span, "the loop passes this bond");
        // A long loop's first bonds show where it is; all of them would
        // print the model.
        for &b in found.bonds.iter().skip(1).take(MAX_MARKED) {
            d = d.with_secondary(graph[b].arrow_span, "and this one");
        }
        let in_loop: HashSet<_> = found.elements.iter().collect();
        let free: Vec<String> = causality
            .steps
            .iter()
            .filter(|s| s.rule == super::Rule::FreeResistor && in_loop.contains(&s.node))
            .map(|s| format!("`{}`", graph[s.node].name))
            .collect();
        if !element_names.is_empty() {
            d = d.with_note(format!("the loop involves {}", shortened(&element_names)));
        }
        if !free.is_empty() {
            d = d.with_note(format!(
                "the causality of {} was free and chosen arbitrarily",
                shortened(&free)
            ));
        }
        d = d
            .with_note("bgc solves the loop at every evaluation (exactly when it is linear, by Newton iteration otherwise)")
            .with_help("to remove the loop, add a small storage element (C or I) where the resistors meet");
        sink.push(d);
    }
}
