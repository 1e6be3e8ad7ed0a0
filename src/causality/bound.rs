//! A lower bound on the storage in derivative causality of every valid
//! assignment, from counting equations and unknowns.
//!
//! Some equations hold flows only: the common flow of a 1-junction, the
//! flow balance of a 0-junction, the flow relation of a TF; others efforts
//! only. Each connected group of such equations needs as many unknown flows
//! (efforts) among its variables as it has equations, so it can take at
//! most `variables - equations - sources` known ones. A C in integral
//! causality makes its effort known, an I its flow: the storage ports whose
//! integral causality would make known a variable of a group with too
//! little room cannot all have it. A rigid chain of masses (1-junctions
//! joined by TFs) has room for one momentum; a 0-junction with N
//! compliances for one charge. The bound is computed once, in linear time;
//! when the procedure's first assignment meets it, no search is needed.

use super::problem::{Need, NodeRule, Problem};
use crate::graph::ElementLaw;
use crate::syntax::ast::PortVariable;

/// Union-find over the variables.
struct Groups {
    parent: Vec<u32>,
}

impl Groups {
    fn find(&mut self, mut v: u32) -> u32 {
        while self.parent[v as usize] != v {
            let up = self.parent[self.parent[v as usize] as usize];
            self.parent[v as usize] = up;
            v = up;
        }
        v
    }

    fn join(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            self.parent[a as usize] = b;
        }
    }
}

/// The least number of storage ports in derivative causality of any valid assignment.
pub(super) fn derivative_bound(p: &Problem) -> u32 {
    let n = 2 * p.n_bonds;
    let mut groups = Groups {
        parent: (0..n as u32).collect(),
    };
    // Equations of one kind of variable only, as (variables).
    let mut equations: Vec<Vec<u32>> = Vec::new();
    let var = Problem::var;
    for (node, rule) in p.rule.iter().enumerate() {
        let bonds = &p.bonds_at[node];
        match rule {
            NodeRule::ExactlyOne { special } if !bonds.is_empty() => {
                let element = p.graph.element(petgraph::graph::NodeIndex::new(node));
                if let Some(element) = element {
                    // A TF: one effort and one flow relation.
                    if matches!(element.law, ElementLaw::Transformer { .. }) && bonds.len() == 2 {
                        equations.push(vec![var(bonds[0], true), var(bonds[1], true)]);
                        equations.push(vec![var(bonds[0], false), var(bonds[1], false)]);
                    }
                    continue;
                }
                // A 0-junction: efforts equal, flows balance; a 1-junction the dual.
                let common_effort = *special;
                for pair in bonds.windows(2) {
                    equations.push(vec![var(pair[0], common_effort), var(pair[1], common_effort)]);
                }
                equations.push(bonds.iter().map(|&b| var(b, !common_effort)).collect());
            }
            _ => {}
        }
    }
    for eq in &equations {
        for w in eq.windows(2) {
            groups.join(w[0], w[1]);
        }
    }
    let mut room = vec![0i64; n];
    for v in 0..n as u32 {
        let g = groups.find(v);
        room[g as usize] += 1;
    }
    for eq in &equations {
        let g = groups.find(eq[0]);
        room[g as usize] -= 1;
    }
    // Sources make their variable known.
    let mut want = vec![0i64; n];
    for port in &p.ports {
        match &port.need {
            Need::Fixed { .. } => {
                if let Some(ElementLaw::Source { var: v, .. }) =
                    p.graph.element(port.node).map(|e| &e.law)
                {
                    let g = groups.find(var(port.bond, *v != PortVariable::Flow));
                    room[g as usize] -= 1;
                }
            }
            Need::Storage {
                integral_receives, ..
            } => {
                // Integral: an I (receives the effort) knows its flow, a C its effort.
                let g = groups.find(var(port.bond, !*integral_receives));
                want[g as usize] += 1;
            }
            _ => {}
        }
    }
    (0..n)
        .map(|g| (want[g] - room[g].max(0)).max(0) as u32)
        .sum()
}
