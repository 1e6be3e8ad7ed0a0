//! Algebraic loops: cycles of instantaneous dependencies between variables.
//!
//! Once every bond has a stroke, each junction, two-port and law computes
//! some variables from others. [`dependencies`] builds that directed graph
//! (petgraph); its strongly connected components with more than one member
//! are algebraic loops. The equations stage uses the same graph to order the
//! computation and to find what Newton iteration must solve.

use super::Causality;
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::graph::{BondGraph, ElementLaw, Expr, ExprKind, NodeKind, SignalId};
use crate::syntax::ast::{JunctionKind, PortVariable};
use petgraph::graph::{DiGraph, EdgeIndex, NodeIndex};

/// A variable that is computed, not integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    Effort(EdgeIndex),
    Flow(EdgeIndex),
    Signal(SignalId),
}

/// One algebraic loop: the variables in it, and the bonds and elements they belong to.
#[derive(Debug, Clone, PartialEq)]
pub struct AlgebraicLoop {
    pub vars: Vec<Var>,
    pub bonds: Vec<EdgeIndex>,
    pub elements: Vec<NodeIndex>,
}

/// The variables in a fixed order: efforts and flows of each bond, then signals.
pub fn all_vars(graph: &BondGraph) -> Vec<Var> {
    let mut vars = Vec::new();
    for bond in graph.graph.edge_indices() {
        vars.push(Var::Effort(bond));
        vars.push(Var::Flow(bond));
    }
    for i in 0..graph.signals.len() {
        vars.push(Var::Signal(SignalId(i)));
    }
    vars
}

/// The bond whose effort (0-junction) or flow (1-junction) sets a junction's common variable.
pub fn junction_setter(
    graph: &BondGraph,
    causality: &Causality,
    node: NodeIndex,
) -> Option<EdgeIndex> {
    let NodeKind::Junction(kind) = &graph.graph[node].kind else {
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

fn refs(graph: &BondGraph, causality: &Causality, expr: &Expr) -> Vec<Var> {
    let mut out = Vec::new();
    expr.walk(&mut |e| {
        if let Some(v) = leaf_var(graph, causality, e) {
            out.push(v);
        }
    });
    out
}

/// Every (input, output) pair of instantaneous dependency.
pub fn dependencies(graph: &BondGraph, causality: &Causality) -> Vec<(Var, Var)> {
    let mut edges = Vec::new();
    let effort_in = |node, bond| causality.effort_in(graph, node, bond);
    for node in graph.graph.node_indices() {
        match &graph.graph[node].kind {
            NodeKind::Junction(kind) => {
                let bonds = graph.bonds_at(node);
                let Some(setter) = junction_setter(graph, causality, node) else {
                    continue;
                };
                for &b in &bonds {
                    if b == setter {
                        continue;
                    }
                    match kind {
                        JunctionKind::Zero => {
                            edges.push((Var::Effort(setter), Var::Effort(b)));
                            edges.push((Var::Flow(b), Var::Flow(setter)));
                        }
                        JunctionKind::One => {
                            edges.push((Var::Flow(setter), Var::Flow(b)));
                            edges.push((Var::Effort(b), Var::Effort(setter)));
                        }
                    }
                }
            }
            NodeKind::Element(element) => {
                let port_bond = |p: usize| element.ports.get(p).and_then(|port| port.bond);
                match &element.law {
                    ElementLaw::Source { var, value } => {
                        let Some(b) = port_bond(0) else { continue };
                        let out = if *var == PortVariable::Flow {
                            Var::Flow(b)
                        } else {
                            Var::Effort(b)
                        };
                        for r in refs(graph, causality, value) {
                            edges.push((r, out));
                        }
                    }
                    ElementLaw::LinearR { r } => {
                        let Some(b) = port_bond(0) else { continue };
                        let (input, out) = if effort_in(node, b) {
                            (Var::Effort(b), Var::Flow(b))
                        } else {
                            (Var::Flow(b), Var::Effort(b))
                        };
                        edges.push((input, out));
                        for r in refs(graph, causality, r) {
                            edges.push((r, out));
                        }
                    }
                    ElementLaw::LinearC { c: k } | ElementLaw::LinearI { i: k } => {
                        let Some(b) = port_bond(0) else { continue };
                        let out = if effort_in(node, b) {
                            Var::Flow(b)
                        } else {
                            Var::Effort(b)
                        };
                        for r in refs(graph, causality, k) {
                            edges.push((r, out));
                        }
                    }
                    ElementLaw::Transformer { modulus } | ElementLaw::Gyrator { modulus } => {
                        let (Some(b1), Some(b2)) = (port_bond(0), port_bond(1)) else {
                            continue;
                        };
                        let transformer = matches!(element.law, ElementLaw::Transformer { .. });
                        let in1 = effort_in(node, b1);
                        let pairs = match (transformer, in1) {
                            (true, true) => [
                                (Var::Effort(b1), Var::Effort(b2)),
                                (Var::Flow(b2), Var::Flow(b1)),
                            ],
                            (true, false) => [
                                (Var::Effort(b2), Var::Effort(b1)),
                                (Var::Flow(b1), Var::Flow(b2)),
                            ],
                            (false, true) => [
                                (Var::Effort(b1), Var::Flow(b2)),
                                (Var::Effort(b2), Var::Flow(b1)),
                            ],
                            (false, false) => [
                                (Var::Flow(b2), Var::Effort(b1)),
                                (Var::Flow(b1), Var::Effort(b2)),
                            ],
                        };
                        let module_refs = refs(graph, causality, modulus);
                        for (input, out) in pairs {
                            edges.push((input, out));
                            for &r in &module_refs {
                                edges.push((r, out));
                            }
                        }
                    }
                    ElementLaw::PortLaws(laws) => {
                        for law in laws {
                            let Some(b) = port_bond(law.port) else {
                                continue;
                            };
                            let out = if law.target == PortVariable::Flow {
                                Var::Flow(b)
                            } else {
                                Var::Effort(b)
                            };
                            // The law's variable in integral causality comes from the state.
                            let storage = causality.storage_port(node, law.port);
                            if law.rate || storage.is_some() {
                                continue;
                            }
                            for r in refs(graph, causality, &law.value) {
                                edges.push((r, out));
                            }
                        }
                    }
                }
            }
        }
    }
    for (i, signal) in graph.signals.iter().enumerate() {
        for r in refs(graph, causality, &signal.value) {
            edges.push((r, Var::Signal(SignalId(i))));
        }
    }
    edges
}

/// Finds the algebraic loops.
pub(super) fn find(graph: &BondGraph, causality: &Causality) -> Vec<AlgebraicLoop> {
    let vars = all_vars(graph);
    let positions: std::collections::HashMap<Var, usize> =
        vars.iter().enumerate().map(|(i, &v)| (v, i)).collect();
    let index = |v: Var| positions.get(&v).copied();
    let mut dep_graph = DiGraph::<Var, ()>::new();
    let nodes: Vec<_> = vars.iter().map(|&v| dep_graph.add_node(v)).collect();
    for (from, to) in dependencies(graph, causality) {
        if let (Some(a), Some(b)) = (index(from), index(to)) {
            dep_graph.add_edge(nodes[a], nodes[b], ());
        }
    }
    let mut loops = Vec::new();
    for component in petgraph::algo::tarjan_scc(&dep_graph) {
        let self_loop = component.len() == 1 && dep_graph.contains_edge(component[0], component[0]);
        if component.len() < 2 && !self_loop {
            continue;
        }
        let mut members: Vec<Var> = component.iter().map(|&n| dep_graph[n]).collect();
        members.sort();
        let mut bonds: Vec<EdgeIndex> = members
            .iter()
            .filter_map(|v| match v {
                Var::Effort(b) | Var::Flow(b) => Some(*b),
                Var::Signal(_) => None,
            })
            .collect();
        bonds.sort();
        bonds.dedup();
        let mut elements: Vec<NodeIndex> = bonds
            .iter()
            .flat_map(|&b| {
                let (t, h) = graph.graph.edge_endpoints(b).expect("bond exists");
                [t, h]
            })
            .filter(|&n| graph.element(n).is_some())
            .collect();
        elements.sort();
        elements.dedup();
        loops.push(AlgebraicLoop {
            vars: members,
            bonds,
            elements,
        });
    }
    loops.sort_by(|a, b| a.bonds.cmp(&b.bonds));
    loops
}

/// Reports each loop as a warning naming its bonds and elements.
pub(super) fn report(graph: &BondGraph, causality: &Causality, sink: &mut Sink) {
    for found in &causality.loops {
        let bond_names: Vec<String> = found
            .bonds
            .iter()
            .map(|&b| graph.graph[b].name.clone())
            .collect();
        let element_names: Vec<String> = found
            .elements
            .iter()
            .map(|&n| format!("`{}`", graph.graph[n].name))
            .collect();
        let Some(&first) = found.bonds.first() else {
            continue;
        };
        let mut d = Diagnostic::warning(
            codes::ALGEBRAIC_LOOP,
            format!("algebraic loop through bonds {}", bond_names.join(", ")),
        )
        .with_primary(graph.graph[first].arrow_span, "the loop passes this bond");
        for &b in found.bonds.iter().skip(1) {
            d = d.with_secondary(graph.graph[b].arrow_span, "and this one");
        }
        let free: Vec<String> = causality
            .steps
            .iter()
            .filter(|s| s.rule == super::Rule::FreeResistor && found.elements.contains(&s.node))
            .map(|s| format!("`{}`", graph.graph[s.node].name))
            .collect();
        if !element_names.is_empty() {
            d = d.with_note(format!("the loop involves {}", element_names.join(", ")));
        }
        if !free.is_empty() {
            d = d.with_note(format!(
                "the causality of {} was free and chosen arbitrarily",
                free.join(", ")
            ));
        }
        d = d
            .with_note("bgc solves the loop at every evaluation (exactly when it is linear, by Newton iteration otherwise)")
            .with_help("to remove the loop, add a small storage element (C or I) where the resistors meet");
        sink.push(d);
    }
}
