//! Causality as a constraint problem: one unknown per bond (which end
//! receives the effort), one rule per node, and the choice points of the
//! procedure in a canonical order.
//!
//! [`Problem::new`] reads the graph once: the rule of every junction, TF and
//! GY, what every element port needs ([`Need`], with the inversion of its
//! law decided by [`super::invert`]), the references of every law (for the
//! dependency graph of [`super::evaluate`]) and the choice points sorted by
//! name, so that nothing later depends on the order of declaration. It
//! reports nothing and assigns nothing.

use super::invert::{self, Inverse, Inverter, NotInvertible};
use crate::graph::{BondGraph, ElementLaw, Expr, ExprKind, NodeKind};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{ElementKind, JunctionKind, PortVariable};

/// "No entry" in the index tables.
pub(super) const NONE: u32 = u32::MAX;

/// The rule a node imposes on the strokes of its bonds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum NodeRule {
    /// Exactly one bond is special: at a 0-junction the one that brings the
    /// effort in (`special = true`: the node receives the effort on it), at
    /// a 1-junction the one that takes it out (`special = false`), at a TF
    /// the one port that receives the effort.
    ExactlyOne { special: bool },
    /// A GY: both ports receive the effort, or neither does.
    Equal,
    /// An element other than TF/GY: each port is constrained by its [`Need`].
    Ports,
}

/// Why a port's causality is fixed.
#[derive(Debug, Clone, PartialEq)]
pub enum FixedWhy {
    /// A source of effort or flow.
    Source,
    /// A law that cannot be solved for its input.
    Law(NotInvertible),
    /// A linear resistor of zero resistance: its effort is zero whatever its flow.
    ZeroResistance,
}

/// What an element port requires or prefers.
#[derive(Debug, Clone, PartialEq)]
pub enum Need {
    /// Must receive the effort (`true`) or impose it (`false`).
    Fixed { receives: bool, why: FixedWhy },
    /// A law written for one causality that can be used in the other too:
    /// it prefers to receive (`true`) or impose the effort as written.
    Written { receives: bool, inverse: Inverse },
    /// A storage port: in integral causality it receives the effort (an I)
    /// or imposes it (a C). `derivative` says whether its law can be used in
    /// derivative causality, and how.
    Storage {
        integral_receives: bool,
        derivative: Result<Option<Inverse>, NotInvertible>,
    },
    /// Either causality, at no cost: a linear resistor.
    Free,
}

/// One element port with its need.
#[derive(Debug, Clone)]
pub(super) struct PortNeed {
    pub node: NodeIndex,
    pub port: usize,
    pub bond: u32,
    pub need: Need,
}

/// The kind of a choice point, in the order the procedure visits them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum ChoiceKind {
    /// A law written in one causal form that could be inverted.
    Written,
    /// A storage port: integral first, derivative second.
    Storage,
    /// A free resistor: it receives the effort first.
    FreeResistor,
    /// Any bond still open: the head receives the effort first.
    Arbitrary,
}

/// A choice point: a bond whose stroke the procedure chooses when it is still open.
#[derive(Debug, Clone, Copy)]
pub(super) struct Choice {
    pub kind: ChoiceKind,
    pub bond: u32,
    /// The port (index into [`Problem::ports`]) for all kinds but `Arbitrary`.
    pub port: u32,
    /// The preferred stroke: `true` when the head receives the effort.
    pub preferred: bool,
}

/// A reference of an expression to a variable computed at each evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Ref {
    /// A bond variable or a signal (see [`Problem::var`]).
    Var(u32),
    /// The common variable of a junction: the variable of its setter.
    Junction(NodeIndex),
    /// `q` of a C or `p` of an I: the state in integral causality, else its
    /// effort (C) or flow (I), of which it is a function.
    Energy(u32),
}

/// A computation of the model, independent of the strokes: who computes
/// what from which references.
#[derive(Debug, Clone)]
pub(super) struct Computation {
    pub node: NodeIndex,
    pub refs: Vec<Ref>,
    pub what: Computes,
}

/// What a computation's references feed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Computes {
    /// The output of a source (its effort or flow variable).
    Source(u32),
    /// The output of port `port` (index into ports) in the causality it gets.
    Port(u32),
    /// Both outputs of a TF/GY.
    TwoPort,
    /// A signal.
    Signal(u32),
}

/// The problem.
pub(super) struct Problem<'g> {
    pub graph: &'g BondGraph,
    pub n_bonds: usize,
    pub tail: Vec<u32>,
    pub head: Vec<u32>,
    pub rule: Vec<NodeRule>,
    /// The bonds at each node, in bond order.
    pub bonds_at: Vec<Vec<u32>>,
    pub ports: Vec<PortNeed>,
    /// For each bond, the port at its tail and at its head ([`NONE`] for a
    /// junction or two-port end).
    pub port_at: Vec<[u32; 2]>,
    pub choices: Vec<Choice>,
    /// The first choice that costs nothing either way (free resistors and
    /// arbitrary bonds): from there on, only feasibility is searched.
    pub first_free: usize,
    pub computations: Vec<Computation>,
    /// The values of the parameters (NaN where they could not be computed).
    pub params: Vec<f64>,
    /// The work the search may spend (strokes placed, a bond's worth per evaluation).
    pub work_limit: u64,
}

impl<'g> Problem<'g> {
    pub fn new(graph: &'g BondGraph) -> Problem<'g> {
        let n_nodes = graph.node_count();
        let n_bonds = graph.bond_count();
        let params = graph
            .param_values(&[])
            .unwrap_or_else(|_| vec![f64::NAN; graph.params.len()]);
        let mut p = Problem {
            graph,
            n_bonds,
            tail: vec![0; n_bonds],
            head: vec![0; n_bonds],
            rule: vec![NodeRule::Ports; n_nodes],
            bonds_at: vec![Vec::new(); n_nodes],
            ports: Vec::new(),
            port_at: vec![[NONE; 2]; n_bonds],
            choices: Vec::new(),
            first_free: 0,
            computations: Vec::new(),
            params,
            work_limit: 30_000_000u64.max(400 * n_bonds as u64),
        };
        for bond in graph.bonds() {
            let (t, h) = graph.ends(bond);
            let b = bond.index();
            p.tail[b] = t.index() as u32;
            p.head[b] = h.index() as u32;
            p.bonds_at[t.index()].push(b as u32);
            p.bonds_at[h.index()].push(b as u32);
        }
        for list in &mut p.bonds_at {
            list.sort_unstable();
        }
        for node in graph.nodes() {
            p.rule[node.index()] = match &graph[node].kind {
                NodeKind::Junction(JunctionKind::Zero) => NodeRule::ExactlyOne { special: true },
                NodeKind::Junction(JunctionKind::One) => NodeRule::ExactlyOne { special: false },
                NodeKind::Element(e) => match e.law {
                    ElementLaw::Transformer { .. } => NodeRule::ExactlyOne { special: true },
                    ElementLaw::Gyrator { .. } => NodeRule::Equal,
                    _ => NodeRule::Ports,
                },
            };
        }
        p.collect_ports();
        p.collect_computations();
        p.collect_choices();
        p
    }

    /// The index of a bond's effort (`2 b`) or flow (`2 b + 1`) variable;
    /// signals follow the bonds.
    pub fn var(bond: u32, effort: bool) -> u32 {
        2 * bond + u32::from(!effort)
    }

    /// The number of variables: two per bond, then the signals.
    pub fn n_vars(&self) -> usize {
        2 * self.n_bonds + self.graph.signals.len()
    }

    /// The stroke value that makes `node` receive the effort on `bond`
    /// (`true`: the head receives).
    pub fn value_for(&self, node: u32, bond: u32, receives: bool) -> bool {
        (self.head[bond as usize] == node) == receives
    }

    /// Whether `node` receives the effort on `bond` under the stroke `head_receives`.
    pub fn receives(&self, node: u32, bond: u32, head_receives: bool) -> bool {
        (self.head[bond as usize] == node) == head_receives
    }

    /// The value of a constant expression (numbers and parameters), if it is one.
    pub fn constant(&self, e: &Expr) -> Option<f64> {
        if !e.is_constant() {
            return None;
        }
        crate::graph::expr::eval_constant(e, &self.params).ok()
    }

    fn collect_ports(&mut self) {
        let graph = self.graph;
        for node in graph.nodes() {
            let Some(element) = graph.element(node) else {
                continue;
            };
            if element.kind.is_two_port() {
                continue;
            }
            for (port, data) in element.ports.iter().enumerate() {
                let Some(bond) = data.bond else { continue };
                let need = self.need(node, port, bond);
                let b = bond.index() as u32;
                let end = usize::from(self.head[b as usize] == node.index() as u32);
                self.port_at[b as usize][end] = self.ports.len() as u32;
                self.ports.push(PortNeed {
                    node,
                    port,
                    bond: b,
                    need,
                });
            }
        }
    }

    /// What a port needs, with its law's inversion decided.
    fn need(&self, node: NodeIndex, port: usize, bond: EdgeIndex) -> Need {
        let element = self.graph.element(node).expect("an element");
        match &element.law {
            ElementLaw::Source { var, .. } => Need::Fixed {
                receives: *var == PortVariable::Flow,
                why: FixedWhy::Source,
            },
            ElementLaw::LinearR { r } => match self.constant(r) {
                Some(0.0) => Need::Fixed {
                    receives: false,
                    why: FixedWhy::ZeroResistance,
                },
                _ => Need::Free,
            },
            ElementLaw::LinearC { .. } => Need::Storage {
                integral_receives: false,
                derivative: Ok(None),
            },
            ElementLaw::LinearI { .. } => Need::Storage {
                integral_receives: true,
                derivative: Ok(None),
            },
            ElementLaw::Transformer { .. } | ElementLaw::Gyrator { .. } => Need::Free,
            ElementLaw::PortLaws(laws) => {
                let Some(law) = laws.iter().find(|l| l.port == port) else {
                    return Need::Free;
                };
                let input = match (element.kind, law.rate, law.target) {
                    (ElementKind::C, false, _) => PortVariable::Displacement,
                    (ElementKind::I, false, _) => PortVariable::Momentum,
                    (_, _, PortVariable::Effort) => PortVariable::Flow,
                    _ => PortVariable::Effort,
                };
                let inverse = self.invert(&law.value, node, port, bond, input);
                match element.kind {
                    ElementKind::C | ElementKind::I => Need::Storage {
                        integral_receives: element.kind == ElementKind::I,
                        derivative: inverse.map(Some),
                    },
                    _ => {
                        let receives = law.target == PortVariable::Flow;
                        match inverse {
                            Ok(inverse) => Need::Written { receives, inverse },
                            Err(why) => Need::Fixed {
                                receives,
                                why: FixedWhy::Law(why),
                            },
                        }
                    }
                }
            }
        }
    }

    /// Decides how a port's law is solved for `input`.
    fn invert(
        &self,
        value: &Expr,
        node: NodeIndex,
        port: usize,
        bond: EdgeIndex,
        input: PortVariable,
    ) -> Result<Inverse, NotInvertible> {
        let is_input = |e: &Expr| match e.kind {
            ExprKind::PortVar {
                node: n,
                port: q,
                var,
            } => n == node && q == port && var == input,
            ExprKind::BondVar { bond: b, var } => {
                b == bond
                    && matches!(input, PortVariable::Effort | PortVariable::Flow)
                    && (var == PortVariable::Flow) == (input == PortVariable::Flow)
            }
            _ => false,
        };
        let constant = |e: &Expr| self.constant(e);
        let name = match self.graph.element(node) {
            Some(e) if e.ports.len() > 1 => format!("{}.{}", e.ports[port].name, input.letter()),
            _ => input.letter().to_string(),
        };
        invert::invert(
            value,
            &Inverter {
                is_input: &is_input,
                constant: &constant,
                input_name: &name,
            },
        )
    }

    /// The references of an expression.
    fn refs(&self, e: &Expr) -> Vec<Ref> {
        let mut out = Vec::new();
        e.walk(&mut |x| match x.kind {
            ExprKind::Signal(id) => out.push(Ref::Var((2 * self.n_bonds + id.0) as u32)),
            ExprKind::BondVar { bond, var } => out.push(Ref::Var(Self::var(
                bond.index() as u32,
                var != PortVariable::Flow,
            ))),
            ExprKind::JunctionVar { node, .. } => out.push(Ref::Junction(node)),
            ExprKind::PortVar { node, port, var } => {
                let Some(bond) = self
                    .graph
                    .element(node)
                    .and_then(|el| el.ports.get(port))
                    .and_then(|p| p.bond)
                else {
                    return;
                };
                let b = bond.index() as u32;
                match var {
                    PortVariable::Effort => out.push(Ref::Var(Self::var(b, true))),
                    PortVariable::Flow => out.push(Ref::Var(Self::var(b, false))),
                    _ => {
                        let end = usize::from(self.head[b as usize] == node.index() as u32);
                        let port = self.port_at[b as usize][end];
                        if port != NONE {
                            out.push(Ref::Energy(port));
                        }
                    }
                }
            }
            _ => {}
        });
        out
    }

    fn collect_computations(&mut self) {
        let graph = self.graph;
        let mut computations = Vec::new();
        for node in graph.nodes() {
            let Some(element) = graph.element(node) else {
                continue;
            };
            let port_index = |p: usize| -> Option<u32> {
                let bond = element.ports.get(p)?.bond?.index() as u32;
                let end = usize::from(self.head[bond as usize] == node.index() as u32);
                let index = self.port_at[bond as usize][end];
                (index != NONE).then_some(index)
            };
            match &element.law {
                ElementLaw::Source { var, value } => {
                    if let Some(bond) = element.ports.first().and_then(|p| p.bond) {
                        let out = Self::var(bond.index() as u32, *var != PortVariable::Flow);
                        computations.push(Computation {
                            node,
                            refs: self.refs(value),
                            what: Computes::Source(out),
                        });
                    }
                }
                ElementLaw::LinearR { r: k } | ElementLaw::LinearC { c: k } => {
                    if let Some(port) = port_index(0) {
                        computations.push(Computation {
                            node,
                            refs: self.refs(k),
                            what: Computes::Port(port),
                        });
                    }
                }
                ElementLaw::LinearI { i: k } => {
                    if let Some(port) = port_index(0) {
                        computations.push(Computation {
                            node,
                            refs: self.refs(k),
                            what: Computes::Port(port),
                        });
                    }
                }
                ElementLaw::Transformer { modulus } | ElementLaw::Gyrator { modulus } => {
                    computations.push(Computation {
                        node,
                        refs: self.refs(modulus),
                        what: Computes::TwoPort,
                    });
                }
                ElementLaw::PortLaws(laws) => {
                    for law in laws {
                        if let Some(port) = port_index(law.port) {
                            computations.push(Computation {
                                node,
                                refs: self.refs(&law.value),
                                what: Computes::Port(port),
                            });
                        }
                    }
                }
            }
        }
        for (i, signal) in graph.signals.iter().enumerate() {
            computations.push(Computation {
                node: NodeIndex::new(0),
                refs: self.refs(&signal.value),
                what: Computes::Signal((2 * self.n_bonds + i) as u32),
            });
        }
        self.computations = computations;
    }

    /// The distance of every node from the nearest source, in bonds
    /// (`u32::MAX` where no source reaches).
    fn source_distance(&self) -> Vec<u32> {
        let mut distance = vec![u32::MAX; self.rule.len()];
        let mut queue = std::collections::VecDeque::new();
        for node in self.graph.nodes() {
            if self.graph.element(node).is_some_and(|e| e.kind.is_source()) {
                distance[node.index()] = 0;
                queue.push_back(node.index() as u32);
            }
        }
        while let Some(n) = queue.pop_front() {
            for &b in &self.bonds_at[n as usize] {
                let (t, h) = (self.tail[b as usize], self.head[b as usize]);
                let other = if t == n { h } else { t };
                if distance[other as usize] == u32::MAX {
                    distance[other as usize] = distance[n as usize] + 1;
                    queue.push_back(other);
                }
            }
        }
        distance
    }

    /// The choice points of each kind, nearest to a source first, then by
    /// element name (and port) or bond name: an order that does not depend
    /// on the order of declaration.
    fn collect_choices(&mut self) {
        let graph = self.graph;
        let distance = self.source_distance();
        // Each choice's key, its place in this list last (so that the
        // unstable sort below gives the order of a stable one), and itself.
        let mut choices: Vec<(ChoiceKind, u32, &str, usize, usize, Choice)> =
            Vec::with_capacity(self.ports.len() + graph.bond_count());
        for (i, p) in self.ports.iter().enumerate() {
            let name = &*graph[p.node].name;
            let near = distance[p.node.index()];
            let (kind, receives) = match &p.need {
                Need::Fixed { .. } => continue,
                Need::Written { receives, .. } => (ChoiceKind::Written, *receives),
                Need::Storage {
                    integral_receives,
                    derivative,
                } => {
                    if derivative.is_err() {
                        continue;
                    }
                    (ChoiceKind::Storage, *integral_receives)
                }
                Need::Free => (ChoiceKind::FreeResistor, true),
            };
            let choice = Choice {
                kind,
                bond: p.bond,
                port: i as u32,
                preferred: self.value_for(p.node.index() as u32, p.bond, receives),
            };
            choices.push((kind, near, name, p.port, choices.len(), choice));
        }
        for bond in graph.bonds() {
            let b = bond.index() as u32;
            let near = distance[self.tail[b as usize] as usize]
                .min(distance[self.head[b as usize] as usize]);
            choices.push((
                ChoiceKind::Arbitrary,
                near,
                &graph[bond].name,
                0,
                choices.len(),
                Choice {
                    kind: ChoiceKind::Arbitrary,
                    bond: b,
                    port: NONE,
                    preferred: true,
                },
            ));
        }
        choices.sort_unstable_by(|a, b| (a.0, a.1, a.2, a.3, a.4).cmp(&(b.0, b.1, b.2, b.3, b.4)));
        self.first_free = choices
            .iter()
            .position(|c| c.0 >= ChoiceKind::FreeResistor)
            .unwrap_or(choices.len());
        self.choices = choices.into_iter().map(|c| c.5).collect();
    }

    /// The forced strokes: sources, laws that cannot be inverted, and storage
    /// whose law cannot be used in derivative causality; as (bond, head receives).
    pub fn forced(&self) -> Vec<(u32, bool)> {
        let mut out = Vec::new();
        for p in &self.ports {
            let node = p.node.index() as u32;
            match &p.need {
                Need::Fixed { receives, .. } => {
                    out.push((p.bond, self.value_for(node, p.bond, *receives)))
                }
                Need::Storage {
                    integral_receives,
                    derivative: Err(_),
                } => out.push((p.bond, self.value_for(node, p.bond, *integral_receives))),
                _ => {}
            }
        }
        out
    }
}
