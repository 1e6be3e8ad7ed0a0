//! The constitutive laws in their causal form: each element's law solved
//! for the variable its causality makes it give (a resistor's effort or
//! flow, a storage element's derivative or its co-energy variable, a
//! transformer's or gyrator's two ports, a law block's laws).

use super::{Block, Relation};
use crate::causality::invert;
use crate::causality::{Causality, Inverse, StoragePort};
use crate::graph::{BondGraph, Element, ElementLaw};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{ElementKind, PortVariable};
use crate::teach::lower;
use crate::teach::names;
use crate::teach::term::Term;
use std::collections::HashMap;

/// The law of a resistor port in its causal form: as written, solved for
/// its input in closed form, or as written with the note that it is solved
/// by Newton iteration. A law that the equations solve by iteration, on a
/// loop or alone, gets a second relation: the residual driven to zero and
/// the unknown iterated on, as `bgc sim` solves it (see [`residual`]).
fn resistor_law(
    graph: &BondGraph,
    causality: &Causality,
    node: NodeIndex,
    b: EdgeIndex,
    law: &crate::graph::PortLaw,
    relations: &mut Vec<Relation>,
) {
    let target = law.target == PortVariable::Effort;
    let var = |effort: bool| Term::Sym(names::bond(graph, b, effort));
    let expr = |x| lower::expr(graph, causality, x);
    let solve = |steps| {
        let y = own_var(node, law.port, law.target, law.span);
        invert::apply(steps, y, &mut invert::ExprBuilder { span: law.span })
    };
    match causality.inverted_law(node, law.port).map(|l| &l.inverse) {
        None => match causality.through_inverse(node, law.port) {
            None => relations.push(Relation::new(
                vec![var(target), expr(&law.value)],
                Some(if target {
                    "flow in, effort out: as the law is written"
                } else {
                    "effort in, flow out: as the law is written"
                }),
            )),
            Some(steps) => {
                relations.push(Relation::new(
                    vec![var(target), expr(&law.value)],
                    Some(if target {
                        "flow in, effort out: as written, solved on the loop through its inverse"
                    } else {
                        "effort in, flow out: as written, solved on the loop through its inverse"
                    }),
                ));
                let inverse = expr(&solve(steps));
                relations.push(residual(inverse, var(!target), &var(target)));
            }
        },
        Some(Inverse::Symbolic(steps)) => relations.push(Relation::new(
            vec![var(!target), expr(&solve(steps))],
            Some(if target {
                "effort in, flow out: the law solved for the flow"
            } else {
                "flow in, effort out: the law solved for the effort"
            }),
        )),
        Some(Inverse::Newton) => {
            relations.push(Relation::new(
                vec![var(target), expr(&law.value)],
                Some(if target {
                    "effort in, flow out: solved for the flow by Newton iteration"
                } else {
                    "flow in, effort out: solved for the effort by Newton iteration"
                }),
            ));
            relations.push(residual(expr(&law.value), var(target), &var(!target)));
        }
    }
}

/// `0 = value - known`, the residual of a law that Newton's method drives
/// to zero by iterating on `unknown`: the law as written less its output
/// when it is solved for its input (`Inverse::Newton`), or its closed
/// inverse less its input when a loop solves it through the inverse
/// (`Causality::through_inverse`). It is the residual of the law's
/// unknown in part (c) (`equations::derive`'s `inverted_law` and
/// `law_through_inverse` build the same difference).
fn residual(value: Term, known: Term, unknown: &Term) -> Relation {
    let note = format!("iterated on {}: driven to zero", unknown.text());
    Relation::new(vec![Term::num(0.0), Term::sub(value, known)], Some(&note))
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

    pub(super) fn expr(&self, x: &crate::graph::Expr) -> Term {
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
            _ => resistor_law(graph, causality, node, b, law, relations),
        }
    }
}

pub(super) fn element_laws(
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
