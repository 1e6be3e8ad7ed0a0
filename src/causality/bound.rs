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

use super::decompose::Region;
use super::problem::{Need, NodeRule, Problem};
use crate::graph::ElementLaw;
use crate::syntax::ast::PortVariable;

/// Union-find over the variables.
struct Union {
    parent: Vec<u32>,
}

impl Union {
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

/// The groups of equations of one kind, with the room each has for known
/// variables and the storage ports that would make one of theirs known.
pub(super) struct Groups {
    /// For each group root, its room: variables minus equations minus sources.
    room: Vec<i64>,
    /// Each storage port (index into the problem's ports) with its group.
    storage: Vec<(u32, u32)>,
}

impl Groups {
    pub(super) fn new(p: &Problem) -> Groups {
        let n = 2 * p.n_bonds;
        let mut groups = Union {
            parent: (0..n as u32).collect(),
        };
        // Equations of one kind of variable only, as (variables).
        let mut equations: Vec<Vec<u32>> = Vec::new();
        let var = Problem::var;
        for (node, rule) in p.rule.iter().enumerate() {
            let bonds = &p.bonds_at[node];
            let NodeRule::ExactlyOne { special } = rule else {
                continue;
            };
            if bonds.is_empty() {
                continue;
            }
            if let Some(element) = p.graph.element(crate::graph::NodeIndex::new(node)) {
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
                equations.push(vec![
                    var(pair[0], common_effort),
                    var(pair[1], common_effort),
                ]);
            }
            equations.push(bonds.iter().map(|&b| var(b, !common_effort)).collect());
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
        let mut storage = Vec::new();
        for (i, port) in p.ports.iter().enumerate() {
            match &port.need {
                // Sources make their variable known.
                Need::Fixed { .. } => {
                    if let Some(ElementLaw::Source { var: v, .. }) =
                        p.graph.element(port.node).map(|e| &e.law)
                    {
                        let g = groups.find(var(port.bond, *v != PortVariable::Flow));
                        room[g as usize] -= 1;
                    }
                }
                // Integral: an I (receives the effort) knows its flow, a C its effort.
                Need::Storage {
                    integral_receives, ..
                } => storage.push((i as u32, groups.find(var(port.bond, !*integral_receives)))),
                _ => {}
            }
        }
        Groups { room, storage }
    }

    /// The bound for the storage ports `keep` accepts.
    fn count(&self, keep: &dyn Fn(u32) -> bool) -> u32 {
        let mut want: Vec<(u32, i64)> = self
            .storage
            .iter()
            .filter(|(i, _)| keep(*i))
            .map(|&(_, g)| (g, 1))
            .collect();
        want.sort_unstable();
        let mut total = 0;
        let mut k = 0;
        while k < want.len() {
            let g = want[k].0;
            let mut n = 0;
            while k < want.len() && want[k].0 == g {
                n += want[k].1;
                k += 1;
            }
            total += (n - self.room[g as usize].max(0)).max(0) as u32;
        }
        total
    }

    /// The least number of storage ports in derivative causality of any valid assignment.
    pub(super) fn total(&self) -> u32 {
        self.count(&|_| true)
    }

    /// The least number among the storage ports of a region (whatever the
    /// other regions do).
    pub(super) fn region(&self, p: &Problem, region: &Region) -> u32 {
        self.count(&|i| {
            region
                .bonds
                .binary_search(&p.ports[i as usize].bond)
                .is_ok()
        })
    }
}
