//! The derivation of the state equations as a student writes it by hand:
//! the junction equations, the constitutive laws in their causal form, the
//! state equations, and for a linear model the matrices `A`, `B`, `C`, `D`.
//!
//! [`derivation`] reads the graph, its causality and the derived
//! [`Equations`] and returns a [`Derivation`], which [`super::render`]
//! prints as text or LaTeX. The junction equations and the laws are built
//! from the graph (the bond variables `e_N`, `f_N` of the paper's Eqs.
//! (23)-(27)); the state equations are the IR's, with parameters by name.
//!
//! `mod.rs` holds the derivation's types and its order (`derivation`, the
//! blocks of loops); `junctions.rs` the junction equations; `laws.rs` the
//! constitutive laws in their causal form.

use super::algebra::Algebra;
use super::linear::{self, StateSpace};
use super::lower::{self, IrTerms, Leaves};
use super::names;
use super::term::{Symbol, Term};
use crate::causality::{Causality, StoragePort};
use crate::equations::ir::{NodeId, Op};
use crate::equations::{Equations, TearKind};
use crate::graph::NodeIndex;
use crate::graph::{BondGraph, NodeKind};
use crate::syntax::ast::PortVariable;
use std::collections::HashMap;

mod junctions;
mod laws;

use junctions::{junction, MAX_SUM};
use laws::element_laws;

/// A chain of equal sides, `a = b = c`, with an optional remark.
#[derive(Debug, Clone, PartialEq)]
pub struct Relation {
    /// The sides, left to right.
    pub sides: Vec<Term>,
    /// A remark printed beside the chain (`x collected on the left`), if any.
    pub note: Option<String>,
}

impl Drop for Relation {
    fn drop(&mut self) {
        for side in self.sides.drain(..) {
            side.dismantle();
        }
    }
}

impl Relation {
    fn new(sides: Vec<Term>, note: Option<&str>) -> Relation {
        Relation {
            sides,
            note: note.map(str::to_string),
        }
    }
}

/// A titled group of relations: one junction, one element, one loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// What the block is about: the junction, element or loop.
    pub title: String,
    /// Its relations, in the order derived.
    pub relations: Vec<Relation>,
}

/// The whole derivation.
#[derive(Debug, Clone, PartialEq)]
pub struct Derivation {
    /// The model's name.
    pub model: String,
    /// One block per junction, in declaration order.
    pub junctions: Vec<Block>,
    /// One block per element, in declaration order.
    pub laws: Vec<Block>,
    /// The model's signals (`let`), as written.
    pub signals: Vec<Relation>,
    /// `dx/dt = ...`, one per state, in the state order.
    pub states: Vec<Relation>,
    /// The algebraic loops and derivative-causality systems solved at each evaluation.
    pub loops: Vec<Block>,
    /// `name = ...`, one per `output`.
    pub outputs: Vec<Relation>,
    /// The state-space form, or why the model is not linear.
    pub linear: Result<StateSpace, String>,
    /// Whether some expression was too long to write out and was cut (`...`).
    pub cut: bool,
}

/// The symbols of the states, in the order of [`Equations::states`].
pub fn state_symbols(graph: &BondGraph, equations: &Equations) -> Vec<Symbol> {
    let nodes = node_names(graph);
    equations
        .states
        .iter()
        .map(|s| match nodes.get(&*s.element).copied() {
            Some(node) => names::state(graph, node, s.port, s.var),
            None => names::named(&s.name),
        })
        .collect()
}

/// The nodes by name.
fn node_names(graph: &BondGraph) -> HashMap<&str, NodeIndex> {
    graph.nodes().map(|n| (&*graph[n].name, n)).collect()
}

/// The term of a loop unknown: the bond variable it is (`e4`), the
/// signal, a storage element's energy variable (`q_C3`), or the rate of a
/// state (`dq_C3/dt`).
fn tear_term(
    graph: &BondGraph,
    nodes: &HashMap<&str, NodeIndex>,
    states: &[Symbol],
    tear: &crate::equations::TearVar,
) -> Term {
    if let Some(s) = tear.rate_of {
        return Term::Dot(states[s].clone());
    }
    let name = tear.name.as_str();
    if matches!(tear.kind, TearKind::Algebraic | TearKind::Law) {
        for (prefix, effort) in [("e[", true), ("f[", false)] {
            if let Some(bond) = name.strip_prefix(prefix).and_then(|r| r.strip_suffix(']')) {
                return Term::Sym(names::bond_var(bond, effort));
            }
        }
    }
    // `label.f` of a C, `label.e` of an I in derivative causality;
    // `label.q`, `label.p` of one whose law is solved by Newton iteration.
    if let (Some(&node), Some((label, letter))) =
        (nodes.get(tear.element.as_str()), name.rsplit_once('.'))
    {
        if let Some(element) = graph.element(node) {
            for (port, data) in element.ports.iter().enumerate() {
                if graph.port_label(node, port) == label {
                    let Some(bond) = data.bond else { continue };
                    return Term::Sym(match letter {
                        "q" => names::state(graph, node, port, PortVariable::Displacement),
                        "p" => names::state(graph, node, port, PortVariable::Momentum),
                        _ => names::bond(graph, bond, letter == "e"),
                    });
                }
            }
        }
    }
    Term::Sym(names::named(name))
}

/// Builds the derivation of a model whose causality and equations were derived.
pub fn derivation(graph: &BondGraph, causality: &Causality, equations: &Equations) -> Derivation {
    let states = state_symbols(graph, equations);
    let nodes = node_names(graph);
    let storage: HashMap<(NodeIndex, usize), &StoragePort> = causality
        .storage
        .iter()
        .map(|s| ((s.node, s.port), s))
        .collect();
    let params: Vec<Symbol> = graph.params.iter().map(|p| names::named(&p.name)).collect();
    let leaves = Leaves {
        params: params.clone(),
        states: states.clone(),
        tears: equations
            .tears
            .iter()
            .map(|t| tear_term(graph, &nodes, &states, t))
            .collect(),
        tables: equations.tables.clone(),
    };
    let named = equations
        .signals
        .iter()
        .map(|s| (s.value, names::named(&s.name)))
        .collect();
    let mut terms = IrTerms::new(&equations.ir, &leaves, named);
    // Loops of one unknown that is linear are solved for it, as by hand.
    let mut algebra = Algebra::new(&equations.ir);
    let loops = equations
        .loops
        .iter()
        .map(|l| loop_block(equations, l, &leaves, &mut terms, &mut algebra))
        .collect();
    let mut relation = |left: Term, id: NodeId| {
        let mut sides = vec![left, terms.root(id)];
        // With the unknowns solved for, an equation in the states alone.
        let uses_solved = algebra.depends_on_solved(id);
        if let Some(r) = algebra.ratio(id).filter(|_| uses_solved) {
            let variable = |a| algebra.is_variable(a);
            sides.push(r.collected(&variable, &mut |a| terms.term(a.node)));
        }
        Relation::new(sides, None)
    };
    let state_equations = equations
        .derivatives
        .iter()
        .zip(&states)
        .map(|(&d, s)| relation(Term::Dot(s.clone()), d))
        .collect();
    let outputs = equations
        .outputs
        .iter()
        .map(|o| relation(Term::Sym(names::named(&o.name)), o.value))
        .collect();
    let signals = graph
        .signal_order
        .iter()
        .map(|&id| {
            let s = &graph.signals[id.0];
            Relation::new(
                vec![
                    Term::Sym(names::named(&s.name)),
                    lower::expr(graph, causality, &s.value),
                ],
                None,
            )
        })
        .collect();
    let mut junctions = Vec::new();
    let mut laws = Vec::new();
    for node in graph.nodes() {
        match &graph[node].kind {
            NodeKind::Junction(kind) => junctions.push(junction(graph, causality, node, *kind)),
            NodeKind::Element(element) => {
                laws.push(element_laws(graph, causality, &storage, node, element))
            }
        }
    }
    let long_junction = graph.nodes().any(|node| {
        matches!(graph[node].kind, NodeKind::Junction(_)) && graph.bonds_at(node).len() > MAX_SUM
    });
    let cut = terms.cut || long_junction;
    Derivation {
        cut,
        model: graph.name.clone(),
        junctions,
        laws,
        signals,
        states: state_equations,
        loops,
        outputs,
        linear: linear::state_space(graph, causality, &states, &params),
    }
}

/// The block of one loop: each unknown's equation as derived and, for a
/// loop of one unknown that it is linear in, the equation solved for it
/// (recorded in `algebra` for the state equations).
fn loop_block(
    equations: &Equations,
    l: &crate::equations::Loop,
    leaves: &Leaves,
    terms: &mut IrTerms,
    algebra: &mut Algebra,
) -> Block {
    let first = &equations.tears[l.tears[0]];
    let solved = match l.tears[..] {
        [k] => {
            let tear = &equations.tears[k];
            let node = equations.ir.find(&Op::Tear(k as u32));
            node.and_then(|z| algebra.solve_tear(k as u32, z, tear.residual))
        }
        _ => None,
    };
    let how = match (&solved, l.linear) {
        (Some(_), _) => format!(
            "linear in {}: solved for it",
            leaves.tears[l.tears[0]].text()
        ),
        (None, true) => "linear: solved exactly at each evaluation".to_string(),
        (None, false) => "solved by Newton iteration at each evaluation".to_string(),
    };
    // A law solved through its inverse or for its input is a loop's first
    // unknown as often as a junction's variable: a loop through more
    // than the law's own element is named as the loop it is.
    let title = match first.kind {
        TearKind::Derivative => format!(
            "derivative causality of {} ({how})",
            l.tears
                .iter()
                .map(|&t| equations.tears[t].element.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        TearKind::Law if l.elements.len() == 1 => format!(
            "the law of {} used in the other causal form ({how})",
            l.elements[0]
        ),
        TearKind::Algebraic | TearKind::Law => {
            format!("algebraic loop through {} ({how})", l.elements.join(", "))
        }
    };
    let mut relations: Vec<Relation> = l
        .tears
        .iter()
        .map(|&t| {
            let tear = &equations.tears[t];
            let symbol = leaves.tears[t].clone();
            match equations.ir.op(tear.residual) {
                Op::Sub(a, v) if equations.ir.op(a) == Op::Tear(t as u32) => {
                    Relation::new(vec![symbol, terms.term(v)], None)
                }
                _ => Relation::new(
                    vec![Term::num(0.0), terms.root(tear.residual)],
                    Some(&format!("solved for {}", symbol.text())),
                ),
            }
        })
        .collect();
    if let Some(solution) = solved {
        let symbol = leaves.tears[l.tears[0]].clone();
        let variable = |a| algebra.is_variable(a);
        let value = solution.collected(&variable, &mut |a| terms.term(a.node));
        let note = format!("{} collected on the left", symbol.text());
        relations.push(Relation::new(vec![symbol, value], Some(&note)));
    }
    Block { title, relations }
}
