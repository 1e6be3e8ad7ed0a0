//! The sequential causality assignment procedure, told step by step.
//!
//! [`run`] places the strokes in the textbook order: sources, laws that fix
//! their causality, laws written in one causal form, storage ports, free
//! resistors, then any bond left; each in the canonical order of
//! [`Problem::choices`]. Each placement queues the nodes at both ends, and
//! junctions, transformers and gyrators force strokes on their other bonds
//! until nothing more follows. Every placement is recorded as part of a
//! [`Step`], so that explanations and conflicts can name the chain behind
//! a stroke. Given the search's solution, each choice takes the solution's
//! stroke, and a step that takes the other stroke than the procedure
//! prefers carries the reason the preferred one was undone; without one
//! (no valid assignment exists), every choice takes the preferred stroke
//! and the conflicts met are reported ([`super::report`]).

use super::problem::{ChoiceKind, FixedWhy, Need, NodeRule, Problem};
use super::search::{Solution, Why};
use super::{Causality, Rule, Step, StepBonds, StoragePort, Undone};
use crate::diagnostics::Sink;
use crate::diagnostics::{codes, Diagnostic};
use crate::graph::{BondGraph, ElementLaw, NodeKind};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{ElementKind, JunctionKind, PortVariable, StrokeEnd};
use foldhash::{HashSet, HashSetExt};
use std::collections::VecDeque;

pub(super) struct Scap<'a, 'g, 's> {
    pub p: &'a Problem<'g>,
    pub graph: &'g BondGraph,
    pub sink: &'s mut Sink,
    pub strokes: Vec<Option<StrokeEnd>>,
    pub placed_by: Vec<Option<usize>>,
    pub steps: Vec<Step>,
    queue: VecDeque<(NodeIndex, usize, EdgeIndex)>,
    pub reported: HashSet<NodeIndex>,
    /// Per node: bonds placed as the special one, and bonds still open.
    special: Vec<u32>,
    open: Vec<u32>,
    /// Whether the search for a valid assignment finished.
    pub search_complete: bool,
}

/// One placement the procedure makes, in its order.
struct Item {
    rule: Rule,
    port: u32,
    bond: u32,
    /// The stroke the procedure prefers (`true`: the head receives).
    preferred: bool,
    /// The index into the problem's choices, for a choice point.
    choice: Option<usize>,
}

/// The procedure's placements in order.
fn items(p: &Problem) -> Vec<Item> {
    let name = |i: u32| {
        let port = &p.ports[i as usize];
        (&*p.graph[port.node].name, port.port)
    };
    let mut fixed: Vec<(bool, u32)> = Vec::new();
    let mut storage: Vec<(u32, Option<usize>)> = Vec::new();
    for (i, port) in p.ports.iter().enumerate() {
        match &port.need {
            Need::Fixed { why, .. } => fixed.push((*why != FixedWhy::Source, i as u32)),
            Need::Storage {
                derivative: Err(_), ..
            } => storage.push((i as u32, None)),
            _ => {}
        }
    }
    fixed.sort_by(|a, b| (a.0, name(a.1)).cmp(&(b.0, name(b.1))));
    let mut out: Vec<Item> = fixed
        .iter()
        .map(|&(law, i)| {
            let port = &p.ports[i as usize];
            let Need::Fixed { receives, .. } = port.need else {
                unreachable!("fixed ports only")
            };
            Item {
                rule: if law { Rule::FixedPort } else { Rule::Source },
                port: i,
                bond: port.bond,
                preferred: p.value_for(port.node.index() as u32, port.bond, receives),
                choice: None,
            }
        })
        .collect();
    for (k, c) in p.choices.iter().enumerate() {
        if c.kind == ChoiceKind::Storage {
            storage.push((c.port, Some(k)));
        }
    }
    // The storage ports whose law fixes them integral go first, then the
    // choices in their canonical order.
    storage.sort_by(|a, b| (a.1.is_some(), a.1, name(a.0)).cmp(&(b.1.is_some(), b.1, name(b.0))));
    let storage_items = storage.iter().map(|&(i, choice)| {
        let port = &p.ports[i as usize];
        let Need::Storage {
            integral_receives, ..
        } = port.need
        else {
            unreachable!("storage ports only")
        };
        Item {
            rule: Rule::IntegralStorage,
            port: i,
            bond: port.bond,
            preferred: p.value_for(port.node.index() as u32, port.bond, integral_receives),
            choice,
        }
    });
    let choice_item = |k: usize| {
        let c = p.choices[k];
        Item {
            rule: match c.kind {
                ChoiceKind::Written => Rule::FixedPort,
                ChoiceKind::Storage => Rule::IntegralStorage,
                ChoiceKind::FreeResistor => Rule::FreeResistor,
                ChoiceKind::Arbitrary => Rule::Arbitrary,
            },
            port: c.port,
            bond: c.bond,
            preferred: c.preferred,
            choice: Some(k),
        }
    };
    let kinds = |kind: ChoiceKind| {
        (0..p.choices.len())
            .filter(move |&k| p.choices[k].kind == kind)
            .map(choice_item)
    };
    let written: Vec<Item> = kinds(ChoiceKind::Written).collect();
    let later: Vec<Item> = kinds(ChoiceKind::FreeResistor)
        .chain(kinds(ChoiceKind::Arbitrary))
        .collect();
    out.extend(written);
    out.extend(storage_items);
    out.extend(later);
    out
}

/// The reason a choice's preferred stroke was undone, in graph terms.
fn undone(why: Why) -> Undone {
    match why {
        Why::Conflict { node } => Undone::Conflict(NodeIndex::new(node as usize)),
        Why::Singular => Undone::Singular,
        Why::Costlier(cost) => Undone::Costlier { preferred: cost },
        Why::Bound => Undone::NotBetter,
    }
}

/// Runs the procedure: with the search's solution, or greedily (reporting
/// the conflicts met) when there is none.
pub(super) fn run(
    p: &Problem,
    solution: Option<&Solution>,
    search_complete: bool,
    wrong_strokes: &mut dyn FnMut(&[bool]) -> Vec<EdgeIndex>,
    sink: &mut Sink,
) -> Causality {
    let graph = p.graph;
    let n_bonds = p.n_bonds;
    let mut scap = Scap {
        p,
        graph,
        sink,
        strokes: vec![None; n_bonds],
        placed_by: vec![None; n_bonds],
        steps: Vec::new(),
        queue: VecDeque::new(),
        reported: HashSet::new(),
        special: vec![0; p.rule.len()],
        open: p.bonds_at.iter().map(|b| b.len() as u32).collect(),
        search_complete,
    };
    // A junction with a single bond forces it at once.
    for node in graph.nodes() {
        if p.bonds_at[node.index()].len() == 1 && graph.element(node).is_none() {
            scap.examine(node, None, None);
            scap.propagate();
        }
    }
    for item in items(p) {
        let bond = EdgeIndex::new(item.bond as usize);
        let port = &p.ports.get(item.port as usize);
        let node = match port {
            Some(port) => port.node,
            None => graph.ends(bond).1,
        };
        let value = solution.map_or(item.preferred, |s| s.values[item.bond as usize]);
        let receiver = |v: bool| {
            let (tail, head) = graph.ends(bond);
            if v {
                head
            } else {
                tail
            }
        };
        match scap.strokes[bond.index()] {
            None => {
                let why = (value != item.preferred)
                    .then(|| {
                        let undone_list = solution.map(|s| s.undone.as_slice()).unwrap_or(&[]);
                        let found = undone_list.iter().find(|u| Some(u.choice) == item.choice);
                        found.map(|u| undone(u.why))
                    })
                    .flatten();
                scap.start_step(item.rule, node, bond, receiver(value), why);
            }
            Some(_) if item.choice.is_none() && item.rule != Rule::IntegralStorage => {
                let current = scap.strokes[bond.index()] == Some(StrokeEnd::Head);
                if current != item.preferred {
                    let port = port.expect("a fixed port");
                    let receives = p.receives(node.index() as u32, item.bond, item.preferred);
                    scap.fixed_conflict(node, port.port, bond, receives);
                }
            }
            Some(_) => {}
        }
    }
    for node in graph.nodes() {
        scap.examine(node, None, None);
    }
    let storage = scap.storage();
    let placed: Vec<bool> = scap
        .strokes
        .iter()
        .map(|s| *s == Some(StrokeEnd::Head))
        .collect();
    for bond in wrong_strokes(&placed) {
        scap.wrong_stroke(bond);
    }
    Causality {
        strokes: scap.strokes,
        placed_by: scap.placed_by,
        storage,
        steps: scap.steps,
        loops: Vec::new(),
        inverted: Vec::new(),
        through_inverse: Vec::new(),
        search: Default::default(),
        grade: Default::default(),
        setters: Vec::new(),
        fixed: Vec::new(),
    }
}

pub(super) fn other_end(graph: &BondGraph, bond: EdgeIndex, node: NodeIndex) -> NodeIndex {
    let (tail, head) = graph.ends(bond);
    if tail == node {
        head
    } else {
        tail
    }
}

pub(super) fn junction_word(kind: JunctionKind) -> &'static str {
    match kind {
        JunctionKind::Zero => "0-junction",
        JunctionKind::One => "1-junction",
    }
}

impl Scap<'_, '_, '_> {
    pub(super) fn effort_in(&self, node: NodeIndex, bond: EdgeIndex) -> Option<bool> {
        let (tail, _) = self.graph.ends(bond);
        self.strokes[bond.index()].map(|end| match end {
            StrokeEnd::Tail => tail == node,
            StrokeEnd::Head => tail != node,
        })
    }

    /// Places the stroke of `bond` so that `receiver` receives the effort, as
    /// part of step `step`, and queues both ends.
    fn place(&mut self, bond: EdgeIndex, receiver: NodeIndex, step: usize) {
        let (tail, head) = self.graph.ends(bond);
        self.strokes[bond.index()] = Some(if receiver == tail {
            StrokeEnd::Tail
        } else {
            StrokeEnd::Head
        });
        for node in [tail, head] {
            if let NodeRule::ExactlyOne { special } = self.p.rule[node.index()] {
                self.open[node.index()] -= 1;
                if (receiver == node) == special {
                    self.special[node.index()] += 1;
                }
            }
        }
        self.placed_by[bond.index()] = Some(step);
        self.steps[step].bonds.push(bond);
        self.queue.push_back((tail, step, bond));
        self.queue.push_back((head, step, bond));
    }

    fn new_step(
        &mut self,
        rule: Rule,
        node: NodeIndex,
        trigger: Option<EdgeIndex>,
        parent: Option<usize>,
    ) -> usize {
        let (origin, depth) = match parent {
            Some(p) => (self.steps[p].origin, self.steps[p].depth + 1),
            None => (self.steps.len(), 0),
        };
        self.steps.push(Step {
            rule,
            node,
            trigger,
            bonds: StepBonds::default(),
            parent,
            conflict: false,
            undone: None,
            origin,
            depth,
        });
        self.steps.len() - 1
    }

    /// Starts a step at an element port and propagates it to the end.
    fn start_step(
        &mut self,
        rule: Rule,
        node: NodeIndex,
        bond: EdgeIndex,
        receiver: NodeIndex,
        undone: Option<Undone>,
    ) {
        let step = self.new_step(rule, node, None, None);
        self.steps[step].undone = undone;
        self.place(bond, receiver, step);
        self.propagate();
    }

    fn propagate(&mut self) {
        while let Some((node, step, trigger)) = self.queue.pop_front() {
            self.examine(node, Some(step), Some(trigger));
        }
    }

    /// The bonds at a junction that are special (set its common variable).
    pub(super) fn special_bonds(&self, node: NodeIndex, kind: JunctionKind) -> Vec<EdgeIndex> {
        let special_in = kind == JunctionKind::Zero;
        self.p.bonds_at[node.index()]
            .iter()
            .map(|&b| EdgeIndex::new(b as usize))
            .filter(|&b| self.effort_in(node, b) == Some(special_in))
            .collect()
    }

    /// Applies the rule of a junction, TF or GY to its bonds.
    fn examine(&mut self, node: NodeIndex, parent: Option<usize>, trigger: Option<EdgeIndex>) {
        let graph = self.graph;
        match &graph[node].kind {
            NodeKind::Junction(kind) => {
                // At a 0-junction exactly one bond brings the effort in; at a
                // 1-junction exactly one bond takes the effort out (sets the flow).
                let special_in = *kind == JunctionKind::Zero;
                let (special, open) = (self.special[node.index()], self.open[node.index()]);
                let total = self.p.bonds_at[node.index()].len();
                if special >= 2 {
                    let list = self.special_bonds(node, *kind);
                    self.junction_conflict(node, *kind, &list);
                } else if open > 0 && (special == 1 || open == 1) {
                    let step = self.new_step(Rule::Propagation, node, trigger, parent);
                    let open_bonds: Vec<EdgeIndex> = self.p.bonds_at[node.index()]
                        .iter()
                        .map(|&b| EdgeIndex::new(b as usize))
                        .filter(|&b| self.strokes[b.index()].is_none())
                        .collect();
                    // With the setter known, every open bond takes the common
                    // variable; without it, the last open bond must set it.
                    let set_it = special == 0;
                    for bond in open_bonds {
                        let receives = special_in == set_it;
                        let receiver = if receives {
                            node
                        } else {
                            other_end(graph, bond, node)
                        };
                        self.place(bond, receiver, step);
                    }
                } else if special == 0 && open == 0 && total > 0 {
                    self.junction_conflict(node, *kind, &[]);
                }
            }
            NodeKind::Element(element) if element.kind.is_two_port() => {
                let (Some(b1), Some(b2)) = (element.ports[0].bond, element.ports[1].bond) else {
                    return;
                };
                let transformer = matches!(element.kind, ElementKind::TF | ElementKind::MTF);
                match (self.effort_in(node, b1), self.effort_in(node, b2)) {
                    (Some(in1), None) | (None, Some(in1)) => {
                        let open = if self.effort_in(node, b1).is_some() {
                            b2
                        } else {
                            b1
                        };
                        // A TF passes effort through: one bond in, one out. A GY
                        // turns effort into flow: both in or both out.
                        let receive = if transformer { !in1 } else { in1 };
                        let receiver = if receive {
                            node
                        } else {
                            other_end(graph, open, node)
                        };
                        let step = self.new_step(Rule::Propagation, node, trigger, parent);
                        self.place(open, receiver, step);
                    }
                    (Some(in1), Some(in2)) => {
                        let consistent = if transformer { in1 != in2 } else { in1 == in2 };
                        if !consistent {
                            self.two_port_conflict(node, b1, b2, transformer);
                        }
                    }
                    (None, None) => {}
                }
            }
            NodeKind::Element(_) => {}
        }
    }

    pub(super) fn mark_conflict(&mut self, bond: Option<EdgeIndex>) {
        if let Some(step) = bond.and_then(|b| self.placed_by[b.index()]) {
            self.steps[step].conflict = true;
        }
    }

    /// The causality of every storage port, with derivative causality reported.
    fn storage(&mut self) -> Vec<StoragePort> {
        let graph = self.graph;
        let mut storage = Vec::new();
        for i in 0..self.p.ports.len() {
            let port = &self.p.ports[i];
            let Need::Storage {
                integral_receives,
                derivative,
            } = &port.need
            else {
                continue;
            };
            let (node, index) = (port.node, port.port);
            let bond = EdgeIndex::new(port.bond as usize);
            let element = graph.element(node).expect("an element");
            let integral = self.effort_in(node, bond) == Some(*integral_receives);
            let state = match &element.law {
                ElementLaw::LinearC { .. } => PortVariable::Displacement,
                ElementLaw::LinearI { .. } => PortVariable::Momentum,
                ElementLaw::PortLaws(laws) => {
                    let rate = laws
                        .iter()
                        .find(|l| l.port == index)
                        .is_some_and(|l| l.rate);
                    match (element.kind, rate) {
                        (ElementKind::C, false) => PortVariable::Displacement,
                        (ElementKind::C, true) => PortVariable::Effort,
                        (_, false) => PortVariable::Momentum,
                        (_, true) => PortVariable::Flow,
                    }
                }
                _ => continue,
            };
            if !integral {
                let derivative = derivative.clone();
                self.derivative(node, index, bond, derivative);
            }
            storage.push(StoragePort {
                node,
                port: index,
                integral,
                state: integral.then_some(state),
            });
        }
        storage.sort_by_key(|s| (s.node, s.port));
        storage
    }

    /// `E0033` for a written stroke that no valid assignment keeps.
    fn wrong_stroke(&mut self, bond: EdgeIndex) {
        let graph = self.graph;
        let data = &graph[bond];
        let (Some(written), Some(placed)) = (data.stroke, self.strokes[bond.index()]) else {
            return;
        };
        if written == placed {
            return;
        }
        {
            let (tail, head) = graph.ends(bond);
            let receiver = |end: StrokeEnd| match end {
                StrokeEnd::Tail => &graph[tail].name,
                StrokeEnd::Head => &graph[head].name,
            };
            let arrow = match placed {
                StrokeEnd::Tail => "|->",
                StrokeEnd::Head => "->|",
            };
            let (chain, _) = self.chain_text(bond);
            let mut d = Diagnostic::error(
                codes::STROKE_MISMATCH,
                format!(
                    "the causal stroke of bond {} is at the other end",
                    data.name
                ),
            )
            .with_primary(
                data.arrow_span,
                format!("written with the stroke at `{}`", receiver(written)),
            )
            .with_note(format!(
                "the procedure puts the stroke at `{}`, which receives the effort: {}",
                receiver(placed),
                self.origin_phrase(bond)
            ));
            if !chain.is_empty() {
                d = d.with_note(format!("the stroke was forced along {chain}"));
            }
            d = d.with_help(format!(
                "write `{arrow}`, or leave the stroke out and let bgc place it"
            ));
            self.sink.push(d);
        }
    }
}
