//! Which bonds break a causality rule: the bonds a drawing marks in red.
//!
//! This is a local check of the finished assignment, node by node; it
//! reports nothing (the procedure in `scap` already did) and only reads the
//! strokes.

use super::problem::{Need, Problem};
use super::Causality;
use crate::graph::{BondGraph, NodeKind};
use crate::syntax::ast::{ElementKind, JunctionKind};

impl Causality {
    /// For each bond, indexed by `EdgeIndex::index()`, whether its stroke
    /// breaks a rule at one of its ends: a 0-junction where not exactly one
    /// bond brings the effort in, a 1-junction where not exactly one bond
    /// takes it out (every bond of a junction without such a bond, or every
    /// bond that competes), a TF whose bonds do not pass the effort through
    /// or a GY whose bonds do not both receive or both impose it (both
    /// bonds), a source or a port whose law cannot be inverted with the
    /// stroke the other way, and a stroke the author wrote that no valid
    /// assignment keeps (`E0033`).
    pub fn conflicting_bonds(&self, graph: &BondGraph) -> Vec<bool> {
        let mut conflict = vec![false; graph.bond_count()];
        // Written strokes that differ but that a valid assignment keeps
        // (W0011, or an equal alternative) are no conflict.
        if let super::StrokeGrade::Invalid { wrong, .. } = &self.grade {
            for bond in wrong {
                conflict[bond.index()] = true;
            }
        }
        for node in graph.nodes() {
            let bonds = graph.bonds_at(node);
            if bonds.iter().any(|b| self.strokes[b.index()].is_none()) {
                continue;
            }
            match &graph[node].kind {
                NodeKind::Junction(kind) => {
                    // The bonds that set the junction's common variable.
                    let setter_receives = *kind == JunctionKind::Zero;
                    let setters: Vec<_> = bonds
                        .iter()
                        .filter(|&&b| self.effort_in(graph, node, b) == setter_receives)
                        .collect();
                    match setters.len() {
                        1 => {}
                        0 => bonds.iter().for_each(|b| conflict[b.index()] = true),
                        _ => setters.iter().for_each(|b| conflict[b.index()] = true),
                    }
                }
                NodeKind::Element(element) if element.kind.is_two_port() => {
                    let (Some(b1), Some(b2)) = (element.ports[0].bond, element.ports[1].bond)
                    else {
                        continue;
                    };
                    let in1 = self.effort_in(graph, node, b1);
                    let in2 = self.effort_in(graph, node, b2);
                    let transformer = matches!(element.kind, ElementKind::TF | ElementKind::MTF);
                    if (in1 != in2) != transformer {
                        conflict[b1.index()] = true;
                        conflict[b2.index()] = true;
                    }
                }
                NodeKind::Element(_) => {}
            }
        }
        // Sources and laws that cannot be inverted, with the stroke the other way.
        for port in &Problem::new(graph).ports {
            if let Need::Fixed { receives, .. } = port.need {
                let bond = crate::graph::EdgeIndex::new(port.bond as usize);
                if self.strokes[bond.index()].is_some()
                    && self.effort_in(graph, port.node, bond) != receives
                {
                    conflict[bond.index()] = true;
                }
            }
        }
        conflict
    }
}
