//! The bonds of the check: their parts, the classes junctions join them
//! into, and the rules of their written units, of their power and of the
//! ports they cross.
//!
//! A bond written in one body is one part. A bond joined at ports (`bond
//! 3: v -> t.p` outside, `bond 1: p -> oil` inside `Tank`) is one bond of
//! the graph but has a part on each side of every port it crosses, each
//! with its own effort and flow: the rules of each side (its junction, its
//! element, its written units) fix each part's dimensions, and the rule of
//! the port, that the two sides agree, comes after the elements. So a port
//! joined to a junction of another dimension is reported at the port, with
//! both sides, and not as a law of the part that happens to come last.

use super::linear::{Form, Var};
use super::rules::{RuleKind, Rules};
use crate::graph::{BondUnits, NodeKind};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::PortVariable;
use crate::units::Dim;

/// One part of a bond: the bond, and which of its parts (0 for a bond
/// written in one body).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct At {
    pub bond: EdgeIndex,
    pub part: usize,
}

/// Parts joined by junctions share a class, and its effort and flow.
pub struct Classes {
    /// The index of each bond's first part among all parts.
    pub first_part: Vec<usize>,
    /// The class of each part.
    pub class_of: Vec<usize>,
    pub junction_class: Vec<Option<usize>>,
    pub efforts: Vec<Var>,
    pub flows: Vec<Var>,
    /// Classes whose written units are not a power: a pseudo bond graph.
    pub pseudo: Vec<bool>,
}

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

impl<'g> Rules<'g> {
    /// How many parts a bond has.
    fn n_parts(&self, bond: EdgeIndex) -> usize {
        self.graph[bond]
            .parts
            .as_ref()
            .map_or(1, |p| p.crossings.len() + 1)
    }

    /// The part of `bond` that its name stands for (`e[3]`): the part of
    /// the outermost statement.
    pub fn named(&self, bond: EdgeIndex) -> At {
        let part = self.graph[bond].parts.as_ref().map_or(0, |p| p.named);
        At { bond, part }
    }

    /// The part of `bond` at its end on `node`.
    fn at_node(&self, bond: EdgeIndex, node: NodeIndex) -> At {
        let (tail, _) = self.graph.ends(bond);
        let part = if tail == node {
            0
        } else {
            self.n_parts(bond) - 1
        };
        At { bond, part }
    }

    /// The part of the bond on an element's port.
    pub(super) fn port_bond(&self, node: NodeIndex, port: usize) -> Option<At> {
        let bond = self.graph.element(node)?.ports.get(port)?.bond?;
        Some(self.at_node(bond, node))
    }

    /// The units written on a part.
    fn units_of(&self, at: At) -> Option<&'g BondUnits> {
        let bond = &self.graph[at.bond];
        match &bond.parts {
            Some(parts) => parts.units.get(at.part)?.as_ref(),
            None => bond.units.as_deref(),
        }
    }

    pub(super) fn classes(&mut self) {
        let graph = self.graph;
        let mut first_part = Vec::with_capacity(graph.bond_count());
        let mut n_parts = 0;
        for bond in graph.bonds() {
            first_part.push(n_parts);
            n_parts += self.n_parts(bond);
        }
        let index = |at: At| first_part[at.bond.index()] + at.part;
        let mut parent: Vec<usize> = (0..n_parts).collect();
        let mut junction_root = vec![None; graph.node_count()];
        for node in graph.nodes() {
            if !matches!(graph[node].kind, NodeKind::Junction(_)) {
                continue;
            }
            let parts: Vec<usize> = graph
                .bonds_at(node)
                .into_iter()
                .map(|b| index(self.at_node(b, node)))
                .collect();
            if let Some(&first) = parts.first() {
                for &p in &parts[1..] {
                    let (x, y) = (find(&mut parent, first), find(&mut parent, p));
                    parent[y] = x;
                }
                junction_root[node.index()] = Some(first);
            }
        }
        let mut index_of_root = vec![usize::MAX; n_parts];
        let mut class_of = vec![0; n_parts];
        for bond in graph.bonds() {
            for part in 0..self.n_parts(bond) {
                let p = index(At { bond, part });
                let root = find(&mut parent, p);
                if index_of_root[root] == usize::MAX {
                    index_of_root[root] = self.classes.efforts.len();
                    let label = graph.bond_label(bond);
                    let e = self.fresh(format!("the effort of {label}"));
                    let f = self.fresh(format!("the flow of {label}"));
                    self.classes.efforts.push(e.terms[0].0);
                    self.classes.flows.push(f.terms[0].0);
                }
                class_of[p] = index_of_root[root];
            }
        }
        self.classes.junction_class = junction_root
            .iter()
            .map(|r| r.map(|p| class_of[p]))
            .collect();
        self.classes.pseudo = vec![false; self.classes.efforts.len()];
        self.classes.class_of = class_of;
        self.classes.first_part = first_part;
    }

    pub(super) fn class(&self, at: At) -> usize {
        self.classes.class_of[self.classes.first_part[at.bond.index()] + at.part]
    }

    /// The form of a bond variable of a part: `e`, `f`, or their integrals
    /// `p`, `q`.
    pub fn bond_var(&self, at: At, var: PortVariable) -> Form {
        let class = self.class(at);
        let (e, f) = (self.classes.efforts[class], self.classes.flows[class]);
        let integral = |v: Var| {
            Form::var(v)
                .mul(&Form::known(Dim::TIME))
                .unwrap_or(Form::var(v))
        };
        match var {
            PortVariable::Effort => Form::var(e),
            PortVariable::Flow => Form::var(f),
            PortVariable::Displacement => integral(f),
            PortVariable::Momentum => integral(e),
        }
    }

    /// Every part of every bond.
    fn parts(&self) -> Vec<At> {
        self.graph
            .bonds()
            .flat_map(|bond| (0..self.n_parts(bond)).map(move |part| At { bond, part }))
            .collect()
    }

    pub(super) fn bond_units(&mut self) {
        let graph = self.graph;
        for at in self.parts() {
            let Some(units) = self.units_of(at) else {
                continue;
            };
            if units.effort.unit.dim.mul(&units.flow.unit.dim) != Some(Dim::POWER) {
                let class = self.class(at);
                self.classes.pseudo[class] = true;
            }
            let item = self.begin(graph[at.bond].span);
            for (var, written) in [
                (PortVariable::Effort, &units.effort),
                (PortVariable::Flow, &units.flow),
            ] {
                let a = self.bond_var(at, var);
                self.push(
                    item,
                    true,
                    a,
                    Form::known(written.unit.dim),
                    written.span,
                    RuleKind::BondUnit {
                        bond: at.bond,
                        effort: var == PortVariable::Effort,
                    },
                );
            }
        }
    }

    pub(super) fn power_of_bonds(&mut self) {
        let graph = self.graph;
        let mut done = vec![false; self.classes.efforts.len()];
        for at in self.parts() {
            let class = self.class(at);
            if done[class] || self.classes.pseudo[class] {
                continue;
            }
            done[class] = true;
            let (e, f) = (self.classes.efforts[class], self.classes.flows[class]);
            if let Some(product) = Form::var(e).mul(&Form::var(f)) {
                let span = graph[at.bond].span;
                let item = self.begin(span);
                self.push(
                    item,
                    true,
                    product,
                    Form::known(Dim::POWER),
                    span,
                    RuleKind::Power,
                );
            }
        }
    }

    /// The rules of the ports bonds cross: the effort and the flow of the
    /// part before a port are those of the part after it. The deepest
    /// ports come first: a part is trusted over the body that uses it, so
    /// a bond through nested ports is reported where the body that holds
    /// the mismatch writes it.
    pub(super) fn crossings(&mut self) {
        let graph = self.graph;
        let mut all: Vec<(usize, EdgeIndex, usize)> = Vec::new();
        for bond in graph.bonds() {
            if let Some(parts) = &graph[bond].parts {
                all.extend((0..parts.crossings.len()).map(|i| (parts.crossings[i].depth, bond, i)));
            }
        }
        all.sort_by_key(|&(depth, _, _)| std::cmp::Reverse(depth));
        for (_, bond, i) in all {
            let Some(parts) = &graph[bond].parts else {
                continue;
            };
            {
                let crossing = &parts.crossings[i];
                let before = At { bond, part: i };
                let after = At { bond, part: i + 1 };
                let item = self.begin(crossing.outer);
                let [(e1, e2), (f1, f2)] = [PortVariable::Effort, PortVariable::Flow]
                    .map(|var| (self.bond_var(before, var), self.bond_var(after, var)));
                for (effort, (a, b), others) in [
                    (true, (e1.clone(), e2.clone()), (f1.clone(), f2.clone())),
                    (false, (f1, f2), (e1, e2)),
                ] {
                    let kind = RuleKind::Crossing {
                        bond,
                        crossing: i,
                        effort,
                        others: Box::new(others),
                    };
                    // The flows are not compared again once the efforts differ.
                    self.push(item, !effort, a, b, crossing.outer, kind);
                }
            }
        }
    }
}
