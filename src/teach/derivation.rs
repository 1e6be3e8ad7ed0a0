//! The derivation of the state equations as a student writes it by hand:
//! the junction equations, the constitutive laws in their causal form, the
//! state equations, and for a linear model the matrices `A`, `B`, `C`, `D`.
//!
//! [`derivation`] reads the graph, its causality and the derived
//! [`Equations`] and returns a [`Derivation`], which [`super::render`]
//! prints as text or LaTeX. The junction equations and the laws are built
//! from the graph (the bond variables `e_N`, `f_N` of the paper's Eqs.
//! (23)-(27)); the state equations are the IR's, with parameters by name.

use super::algebra::Algebra;
use super::linear::{self, StateSpace};
use super::lower::{self, IrTerms, Leaves};
use super::names;
use super::term::{Symbol, Term};
use crate::causality::invert;
use crate::causality::loops::junction_setter;
use crate::causality::{Causality, Inverse, StoragePort};
use crate::equations::ir::{NodeId, Op};
use crate::equations::{Equations, TearKind};
use crate::graph::{BondGraph, Element, ElementLaw, NodeKind};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{ElementKind, JunctionKind, PortVariable};
use std::collections::HashMap;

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
    let title = match first.kind {
        TearKind::Algebraic => {
            format!("algebraic loop through {} ({how})", l.elements.join(", "))
        }
        TearKind::Derivative => format!(
            "derivative causality of {} ({how})",
            l.tears
                .iter()
                .map(|&t| equations.tears[t].element.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        TearKind::Law => format!(
            "the law of {} used in the other causal form ({how})",
            l.elements.join(", ")
        ),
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

/// The most terms of a junction's sum written out; a longer sum keeps its
/// first terms and its last, with `...` between.
const MAX_SUM: usize = 100;

/// The signed sum of `terms` (`true`: added), at most [`MAX_SUM`] of them
/// written out.
fn sum(terms: impl IntoIterator<Item = (Term, bool)>) -> Term {
    let mut terms: Vec<(Term, bool)> = terms.into_iter().collect();
    if terms.len() > MAX_SUM {
        let last = terms.pop();
        terms.truncate(MAX_SUM - 2);
        terms.push((Term::Sym(lower::ellipsis()), true));
        terms.extend(last);
    }
    let mut total: Option<Term> = None;
    for (t, plus) in terms {
        total = Some(match (total, plus) {
            (None, true) => t,
            (None, false) => Term::neg(t),
            (Some(s), true) => Term::Add(Box::new(s), Box::new(t)),
            (Some(s), false) => Term::sub(s, t),
        });
    }
    total.unwrap_or(Term::num(0.0))
}

fn junction(
    graph: &BondGraph,
    causality: &Causality,
    node: NodeIndex,
    kind: JunctionKind,
) -> Block {
    let zero = kind == JunctionKind::Zero;
    let (common, summed) = if zero {
        ("effort", "flows")
    } else {
        ("flow", "efforts")
    };
    let bonds = graph.bonds_at(node);
    let var = |b: EdgeIndex, effort: bool| Term::Sym(names::bond(graph, b, effort));
    let setter = junction_setter(graph, causality, node);
    let word = if zero { "0-junction" } else { "1-junction" };
    let title = match setter {
        Some(s) => format!(
            "{word} {}: one {common}, set by bond {}",
            graph[node].name, graph[s].name
        ),
        None => format!("{word} {}: one {common}", graph[node].name),
    };
    let mut relations = Vec::new();
    if bonds.len() > 1 {
        relations.push(Relation::new(
            bonds.iter().map(|&b| var(b, zero)).collect(),
            Some(&format!("the common {common}")),
        ));
    }
    let inward: Vec<(Term, bool)> = bonds
        .iter()
        .filter(|&&b| graph.is_inward(node, b))
        .map(|&b| (var(b, !zero), true))
        .collect();
    let outward: Vec<(Term, bool)> = bonds
        .iter()
        .filter(|&&b| !graph.is_inward(node, b))
        .map(|&b| (var(b, !zero), true))
        .collect();
    relations.push(Relation::new(
        vec![sum(inward), sum(outward)],
        Some(&format!("{summed} in = {summed} out")),
    ));
    if let Some(s) = setter {
        if bonds.len() > 1 {
            let setter_in = graph.is_inward(node, s);
            let others = bonds
                .iter()
                .filter(|&&b| b != s)
                .map(|&b| (var(b, !zero), graph.is_inward(node, b) != setter_in));
            relations.push(Relation::new(
                vec![var(s, !zero), sum(others)],
                Some(&format!("solved for bond {}", graph[s].name)),
            ));
        }
    }
    Block { title, relations }
}

/// The law of a resistor port in its causal form: as written, solved for
/// its input in closed form, or as written with the note that it is solved
/// by Newton iteration.
fn resistor_law(
    graph: &BondGraph,
    causality: &Causality,
    node: NodeIndex,
    b: EdgeIndex,
    law: &crate::graph::PortLaw,
) -> Relation {
    let target = law.target == PortVariable::Effort;
    let var = |effort: bool| Term::Sym(names::bond(graph, b, effort));
    let expr = |x| lower::expr(graph, causality, x);
    match causality.inverted_law(node, law.port).map(|l| &l.inverse) {
        None => Relation::new(
            vec![var(target), expr(&law.value)],
            Some(if target {
                "flow in, effort out: as the law is written"
            } else {
                "effort in, flow out: as the law is written"
            }),
        ),
        Some(Inverse::Symbolic(steps)) => {
            let y = own_var(node, law.port, law.target, law.span);
            let inverse = invert::apply(steps, y, &mut invert::ExprBuilder { span: law.span });
            Relation::new(
                vec![var(!target), expr(&inverse)],
                Some(if target {
                    "effort in, flow out: the law solved for the flow"
                } else {
                    "flow in, effort out: the law solved for the effort"
                }),
            )
        }
        Some(Inverse::Newton) => Relation::new(
            vec![var(target), expr(&law.value)],
            Some(if target {
                "effort in, flow out: solved for the flow by Newton iteration"
            } else {
                "flow in, effort out: solved for the effort by Newton iteration"
            }),
        ),
    }
}

/// The expression of an element's own port variable.
fn own_var(
    node: NodeIndex,
    port: usize,
    var: PortVariable,
    span: crate::syntax::Span,
) -> crate::graph::Expr {
    crate::graph::Expr {
        kind: crate::graph::ExprKind::PortVar { node, port, var },
        span,
    }
}

/// The law of a nonlinear storage port in derivative causality: its
/// energy variable from the imposed variable, and its output the energy
/// variable's rate; or, in rate form, the law the output solves.
fn derivative_law(
    graph: &BondGraph,
    causality: &Causality,
    node: NodeIndex,
    b: EdgeIndex,
    law: &crate::graph::PortLaw,
    relations: &mut Vec<Relation>,
) {
    let Some(element) = graph.element(node) else {
        return;
    };
    let is_c = element.kind == ElementKind::C;
    let expr = |x| lower::expr(graph, causality, x);
    let inverse = causality.inverted_law(node, law.port).map(|l| &l.inverse);
    if law.rate {
        // der(e) = g(e, f): the output solves it, with de/dt from the states.
        let note = match inverse {
            Some(Inverse::Newton) => {
                "derivative causality: the output solves the rate law, by Newton iteration"
            }
            _ => "derivative causality: the output solves the rate law",
        };
        relations.push(Relation::new(
            vec![Term::Dot(names::bond(graph, b, is_c)), expr(&law.value)],
            Some(note),
        ));
        return;
    }
    let imposed = Term::Sym(names::bond(graph, b, is_c));
    let output = Term::Sym(names::bond(graph, b, !is_c));
    let energy = if is_c {
        PortVariable::Displacement
    } else {
        PortVariable::Momentum
    };
    let x = names::state(graph, node, law.port, energy);
    match inverse {
        Some(Inverse::Symbolic(steps)) => {
            let y = own_var(node, law.port, law.target, law.span);
            let solved = invert::apply(steps, y, &mut invert::ExprBuilder { span: law.span });
            relations.push(Relation::new(
                vec![Term::Sym(x.clone()), expr(&solved)],
                Some("derivative causality: the law solved for the energy variable"),
            ));
        }
        _ => relations.push(Relation::new(
            vec![imposed, expr(&law.value)],
            Some("derivative causality: solved for the energy variable by Newton iteration"),
        )),
    }
    relations.push(Relation::new(
        vec![output, into(graph, node, b, Term::Dot(x))],
        None,
    ));
}

/// `x` when the bond points into the node, `-x` when it points out.
fn into(graph: &BondGraph, node: NodeIndex, bond: EdgeIndex, x: Term) -> Term {
    if graph.is_inward(node, bond) {
        x
    } else {
        Term::neg(x)
    }
}

/// What the laws of one element are derived from.
struct Laws<'l> {
    graph: &'l BondGraph,
    causality: &'l Causality,
    storage: &'l HashMap<(NodeIndex, usize), &'l StoragePort>,
    node: NodeIndex,
    element: &'l Element,
}

impl Laws<'_> {
    fn port_bond(&self, p: usize) -> Option<EdgeIndex> {
        self.element.ports.get(p).and_then(|port| port.bond)
    }

    fn e(&self, b: EdgeIndex) -> Term {
        Term::Sym(names::bond(self.graph, b, true))
    }

    fn f(&self, b: EdgeIndex) -> Term {
        Term::Sym(names::bond(self.graph, b, false))
    }

    fn expr(&self, x: &crate::graph::Expr) -> Term {
        lower::expr(self.graph, self.causality, x)
    }

    /// `R r, bond 3`, `TF t, bonds 4 and 5`, `C c (a: bond 1, b: bond 2)`.
    fn title(&self) -> String {
        let (graph, element) = (self.graph, self.element);
        let name = &graph[self.node].name;
        let bonds: Vec<String> = element
            .ports
            .iter()
            .filter_map(|port| {
                let bond = &graph[port.bond?].name;
                Some(if element.ports.len() > 1 && !element.kind.is_two_port() {
                    format!("{}: bond {bond}", port.name)
                } else {
                    bond.to_string()
                })
            })
            .collect();
        let on = match bonds.len() {
            0 => String::new(),
            1 => format!(", bond {}", bonds[0]),
            _ if element.kind.is_two_port() => format!(", bonds {}", bonds.join(" and ")),
            _ => format!(" ({})", bonds.join(", ")),
        };
        format!("{} {name}{on}", element.kind.keyword())
    }

    fn relations(&self) -> Vec<Relation> {
        let mut relations = Vec::new();
        match &self.element.law {
            ElementLaw::Source { var, value } => {
                if let Some(b) = self.port_bond(0) {
                    let (lhs, note) = if *var == PortVariable::Effort {
                        (self.e(b), "effort source")
                    } else {
                        (self.f(b), "flow source")
                    };
                    relations.push(Relation::new(vec![lhs, self.expr(value)], Some(note)));
                }
            }
            ElementLaw::LinearR { r } => {
                if let Some(b) = self.port_bond(0) {
                    relations.push(self.linear_r(b, r));
                }
            }
            ElementLaw::LinearC { c: k } | ElementLaw::LinearI { i: k } => {
                if let Some(b) = self.port_bond(0) {
                    self.linear_storage(b, k, &mut relations);
                }
            }
            ElementLaw::Transformer { modulus } | ElementLaw::Gyrator { modulus } => {
                if let (Some(b1), Some(b2)) = (self.port_bond(0), self.port_bond(1)) {
                    self.two_port(b1, b2, modulus, &mut relations);
                }
            }
            ElementLaw::PortLaws(port_laws) => {
                for law in port_laws {
                    if let Some(b) = self.port_bond(law.port) {
                        self.port_law(b, law, &mut relations);
                    }
                }
            }
        }
        relations
    }

    fn linear_r(&self, b: EdgeIndex, r: &crate::graph::Expr) -> Relation {
        if self.causality.effort_in(self.graph, self.node, b) {
            Relation::new(
                vec![self.f(b), Term::div(self.e(b), self.expr(r))],
                Some("effort in, flow out: conductance causality"),
            )
        } else {
            Relation::new(
                vec![self.e(b), Term::mul(self.expr(r), self.f(b))],
                Some("flow in, effort out: resistance causality"),
            )
        }
    }

    /// A linear C or I: `dq/dt = f, e = q/C` in integral causality,
    /// `q = C e, f = dq/dt` in derivative causality.
    fn linear_storage(&self, b: EdgeIndex, k: &crate::graph::Expr, relations: &mut Vec<Relation>) {
        let (graph, node) = (self.graph, self.node);
        let is_c = self.element.kind == ElementKind::C;
        let energy = if is_c {
            PortVariable::Displacement
        } else {
            PortVariable::Momentum
        };
        let x = names::state(graph, node, 0, energy);
        let integral = self.storage.get(&(node, 0)).is_some_and(|s| s.integral);
        let (rate, out) = if is_c {
            (self.f(b), self.e(b))
        } else {
            (self.e(b), self.f(b))
        };
        if integral {
            relations.push(Relation::new(
                vec![Term::Dot(x.clone()), into(graph, node, b, rate)],
                Some("integral causality"),
            ));
            relations.push(Relation::new(
                vec![out, Term::div(Term::Sym(x), self.expr(k))],
                None,
            ));
        } else {
            relations.push(Relation::new(
                vec![Term::Sym(x.clone()), Term::mul(self.expr(k), out)],
                Some("derivative causality: no state of its own"),
            ));
            relations.push(Relation::new(
                vec![rate, into(graph, node, b, Term::Dot(x))],
                None,
            ));
        }
    }

    /// A TF (`e1 = m e2, f2 = m f1`) or a GY (`e1 = r f2, e2 = r f1`),
    /// solved for what its causality makes it compute.
    fn two_port(
        &self,
        b1: EdgeIndex,
        b2: EdgeIndex,
        modulus: &crate::graph::Expr,
        relations: &mut Vec<Relation>,
    ) {
        let (e, f) = (|b| self.e(b), |b| self.f(b));
        let m = self.expr(modulus);
        let in1 = self.causality.effort_in(self.graph, self.node, b1);
        let transformer = matches!(self.element.law, ElementLaw::Transformer { .. });
        let pairs = match (transformer, in1) {
            (true, true) => [
                (e(b2), Term::div(e(b1), m.clone())),
                (f(b1), Term::div(f(b2), m)),
            ],
            (true, false) => [
                (e(b1), Term::mul(m.clone(), e(b2))),
                (f(b2), Term::mul(m, f(b1))),
            ],
            (false, true) => [
                (f(b2), Term::div(e(b1), m.clone())),
                (f(b1), Term::div(e(b2), m)),
            ],
            (false, false) => [
                (e(b1), Term::mul(m.clone(), f(b2))),
                (e(b2), Term::mul(m, f(b1))),
            ],
        };
        let (n1, n2) = (&self.graph[b1].name, &self.graph[b2].name);
        let note = match (transformer, in1) {
            (true, true) => format!("the effort comes in on bond {n1}, goes out on bond {n2}"),
            (true, false) => format!("the effort comes in on bond {n2}, goes out on bond {n1}"),
            (false, true) => format!("efforts in on bonds {n1} and {n2}: flows out"),
            (false, false) => format!("flows in on bonds {n1} and {n2}: efforts out"),
        };
        let [first, second] = pairs;
        relations.push(Relation::new(vec![first.0, first.1], Some(&note)));
        relations.push(Relation::new(vec![second.0, second.1], None));
    }

    /// One law of an element written with laws (`f = ...`, `der(e) = ...`).
    fn port_law(&self, b: EdgeIndex, law: &crate::graph::PortLaw, relations: &mut Vec<Relation>) {
        let (graph, causality, node) = (self.graph, self.causality, self.node);
        let kind = self.element.kind;
        let lhs = if law.target == PortVariable::Effort {
            self.e(b)
        } else {
            self.f(b)
        };
        let storage = self.storage.get(&(node, law.port));
        match (kind, storage.and_then(|s| s.state)) {
            (ElementKind::C | ElementKind::I, Some(state)) => {
                let x = names::state(graph, node, law.port, state);
                if law.rate {
                    relations.push(Relation::new(
                        vec![Term::Dot(x.clone()), self.expr(&law.value)],
                        Some("integral causality, rate form"),
                    ));
                    relations.push(Relation::new(vec![lhs, Term::Sym(x)], None));
                } else {
                    let rate = if kind == ElementKind::C {
                        self.f(b)
                    } else {
                        self.e(b)
                    };
                    relations.push(Relation::new(
                        vec![Term::Dot(x), into(graph, node, b, rate)],
                        Some("integral causality"),
                    ));
                    relations.push(Relation::new(vec![lhs, self.expr(&law.value)], None));
                }
            }
            (ElementKind::C | ElementKind::I, None) => {
                derivative_law(graph, causality, node, b, law, relations)
            }
            _ => relations.push(resistor_law(graph, causality, node, b, law)),
        }
    }
}

fn element_laws(
    graph: &BondGraph,
    causality: &Causality,
    storage: &HashMap<(NodeIndex, usize), &StoragePort>,
    node: NodeIndex,
    element: &Element,
) -> Block {
    let laws = Laws {
        graph,
        causality,
        storage,
        node,
        element,
    };
    Block {
        title: laws.title(),
        relations: laws.relations(),
    }
}
