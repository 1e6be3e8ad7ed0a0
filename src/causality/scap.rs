//! The sequential causality assignment procedure itself.
//!
//! Strokes are placed one bond at a time; each placement queues the nodes at
//! both ends, and junctions, transformers and gyrators force strokes on
//! their other bonds until nothing more follows. Every placement is recorded
//! as part of a [`Step`], so a conflict can name the chain that caused it.

use super::{Causality, Rule, Step, StoragePort};
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::graph::{BondGraph, ElementLaw, NodeKind};
use crate::syntax::ast::{ElementKind, JunctionKind, PortVariable, StrokeEnd};
use petgraph::graph::{EdgeIndex, NodeIndex};
use std::collections::{HashSet, VecDeque};

struct Scap<'g, 's> {
    graph: &'g BondGraph,
    sink: &'s mut Sink,
    strokes: Vec<Option<StrokeEnd>>,
    placed_by: Vec<Option<usize>>,
    steps: Vec<Step>,
    queue: VecDeque<(NodeIndex, usize, EdgeIndex)>,
    reported: HashSet<NodeIndex>,
}

/// What a port of an element requires, prefers or leaves free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Need {
    /// The element must receive effort on this port (`true`) or impose it (`false`).
    Fixed(bool),
    /// A storage port that prefers to receive (`true`) or impose (`false`) effort.
    Preferred(bool),
    /// Either causality works.
    Free,
}

pub(super) fn need(graph: &BondGraph, node: NodeIndex, port: usize) -> Option<Need> {
    let element = graph.element(node)?;
    Some(match (&element.law, element.kind) {
        (ElementLaw::Source { var, .. }, _) => Need::Fixed(*var == PortVariable::Flow),
        (ElementLaw::LinearR { .. }, _) => Need::Free,
        (ElementLaw::LinearC { .. }, _) => Need::Preferred(false),
        (ElementLaw::LinearI { .. }, _) => Need::Preferred(true),
        (ElementLaw::Transformer { .. } | ElementLaw::Gyrator { .. }, _) => return None,
        (ElementLaw::PortLaws(laws), kind) => {
            let law = laws.iter().find(|l| l.port == port);
            match kind {
                ElementKind::C => Need::Preferred(false),
                ElementKind::I => Need::Preferred(true),
                _ => match law {
                    Some(law) => Need::Fixed(law.target == PortVariable::Flow),
                    None => Need::Free,
                },
            }
        }
    })
}

pub(super) fn run(graph: &BondGraph, sink: &mut Sink) -> Causality {
    let n_bonds = graph.graph.edge_count();
    let mut scap = Scap {
        graph,
        sink,
        strokes: vec![None; n_bonds],
        placed_by: vec![None; n_bonds],
        steps: Vec::new(),
        queue: VecDeque::new(),
        reported: HashSet::new(),
    };
    let elements: Vec<NodeIndex> = graph
        .graph
        .node_indices()
        .filter(|&n| graph.element(n).is_some())
        .collect();
    // 1. Sources, then 2. ports whose law fixes their causality.
    for pass in [Rule::Source, Rule::FixedPort] {
        for &node in &elements {
            let is_source = graph.element(node).is_some_and(|e| e.kind.is_source());
            if (pass == Rule::Source) != is_source {
                continue;
            }
            scap.fixed_ports(node, pass);
        }
    }
    // 3. Preferred integral causality of storage, one port at a time.
    for &node in &elements {
        let Some(element) = graph.element(node) else {
            continue;
        };
        for (port, data) in element.ports.iter().enumerate() {
            let (Some(bond), Some(Need::Preferred(receive))) = (data.bond, need(graph, node, port))
            else {
                continue;
            };
            if scap.strokes[bond.index()].is_none() {
                let receiver = if receive {
                    node
                } else {
                    other_end(graph, bond, node)
                };
                scap.start_step(Rule::IntegralStorage, node, bond, receiver);
            }
        }
    }
    // 4. Resistor ports left free.
    for &node in &elements {
        let Some(element) = graph.element(node) else {
            continue;
        };
        for (port, data) in element.ports.iter().enumerate() {
            let (Some(bond), Some(Need::Free)) = (data.bond, need(graph, node, port)) else {
                continue;
            };
            if scap.strokes[bond.index()].is_none() {
                scap.start_step(Rule::FreeResistor, node, bond, node);
            }
        }
    }
    // 5. Whatever is left (a junction structure without elements).
    for bond in graph.graph.edge_indices() {
        if scap.strokes[bond.index()].is_none() {
            let (_, head) = graph.graph.edge_endpoints(bond).expect("bond exists");
            scap.start_step(Rule::Arbitrary, head, bond, head);
        }
    }
    // Final check of every junction and two-port with all strokes placed.
    for node in graph.graph.node_indices() {
        scap.examine(node, None, None);
    }
    let storage = scap.storage();
    scap.check_author_strokes();
    Causality {
        strokes: scap.strokes,
        placed_by: scap.placed_by,
        storage,
        steps: scap.steps,
        loops: Vec::new(),
    }
}

fn other_end(graph: &BondGraph, bond: EdgeIndex, node: NodeIndex) -> NodeIndex {
    let (tail, head) = graph.graph.edge_endpoints(bond).expect("bond exists");
    if tail == node {
        head
    } else {
        tail
    }
}

fn junction_word(kind: JunctionKind) -> &'static str {
    match kind {
        JunctionKind::Zero => "0-junction",
        JunctionKind::One => "1-junction",
    }
}

impl Scap<'_, '_> {
    fn effort_in(&self, node: NodeIndex, bond: EdgeIndex) -> Option<bool> {
        let (tail, _) = self.graph.graph.edge_endpoints(bond).expect("bond exists");
        self.strokes[bond.index()].map(|end| match end {
            StrokeEnd::Tail => tail == node,
            StrokeEnd::Head => tail != node,
        })
    }

    /// Places the stroke of `bond` so that `receiver` receives the effort, as
    /// part of step `step`, and queues both ends.
    fn place(&mut self, bond: EdgeIndex, receiver: NodeIndex, step: usize) {
        let (tail, head) = self.graph.graph.edge_endpoints(bond).expect("bond exists");
        self.strokes[bond.index()] = Some(if receiver == tail {
            StrokeEnd::Tail
        } else {
            StrokeEnd::Head
        });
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
        self.steps.push(Step {
            rule,
            node,
            trigger,
            bonds: Vec::new(),
            parent,
            conflict: false,
        });
        self.steps.len() - 1
    }

    /// Starts a step at an element port and propagates it to the end.
    fn start_step(&mut self, rule: Rule, node: NodeIndex, bond: EdgeIndex, receiver: NodeIndex) {
        let step = self.new_step(rule, node, None, None);
        self.place(bond, receiver, step);
        self.propagate();
    }

    /// The fixed ports of an element: sources, and resistor laws in one causal form.
    fn fixed_ports(&mut self, node: NodeIndex, rule: Rule) {
        let Some(element) = self.graph.element(node) else {
            return;
        };
        for (port, data) in element.ports.iter().enumerate() {
            let (Some(bond), Some(Need::Fixed(receive))) =
                (data.bond, need(self.graph, node, port))
            else {
                continue;
            };
            match self.effort_in(node, bond) {
                None => {
                    let receiver = if receive {
                        node
                    } else {
                        other_end(self.graph, bond, node)
                    };
                    self.start_step(rule, node, bond, receiver);
                }
                Some(current) if current != receive => {
                    self.fixed_conflict(node, port, bond, receive)
                }
                Some(_) => {}
            }
        }
    }

    fn propagate(&mut self) {
        while let Some((node, step, trigger)) = self.queue.pop_front() {
            self.examine(node, Some(step), Some(trigger));
        }
    }

    /// Applies the rule of a junction, TF or GY to its bonds.
    fn examine(&mut self, node: NodeIndex, parent: Option<usize>, trigger: Option<EdgeIndex>) {
        let graph = self.graph;
        match &graph.graph[node].kind {
            NodeKind::Junction(kind) => {
                let bonds = graph.bonds_at(node);
                // At a 0-junction exactly one bond brings the effort in; at a
                // 1-junction exactly one bond takes the effort out (sets the flow).
                let special_in = *kind == JunctionKind::Zero;
                let special: Vec<EdgeIndex> = bonds
                    .iter()
                    .copied()
                    .filter(|&b| self.effort_in(node, b) == Some(special_in))
                    .collect();
                let open: Vec<EdgeIndex> = bonds
                    .iter()
                    .copied()
                    .filter(|&b| self.effort_in(node, b).is_none())
                    .collect();
                if special.len() >= 2 {
                    self.junction_conflict(node, *kind, &special);
                } else if special.len() == 1 && !open.is_empty() {
                    let step = self.new_step(Rule::Propagation, node, trigger, parent);
                    for bond in open {
                        let receiver = if special_in {
                            other_end(graph, bond, node)
                        } else {
                            node
                        };
                        self.place(bond, receiver, step);
                    }
                } else if special.is_empty() && open.len() == 1 {
                    let step = self.new_step(Rule::Propagation, node, trigger, parent);
                    let bond = open[0];
                    let receiver = if special_in {
                        node
                    } else {
                        other_end(graph, bond, node)
                    };
                    self.place(bond, receiver, step);
                } else if special.is_empty() && open.is_empty() && !bonds.is_empty() {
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

    fn mark_conflict(&mut self, bond: Option<EdgeIndex>) {
        if let Some(step) = bond.and_then(|b| self.placed_by[b.index()]) {
            self.steps[step].conflict = true;
        }
    }

    fn origin_phrase(&self, bond: EdgeIndex) -> String {
        let graph = self.graph;
        let Some(step) = self.placed_by[bond.index()] else {
            return String::new();
        };
        let chain = self.chain_of(step);
        let first = &self.steps[chain[0]];
        let origin = &graph.graph[first.node].name;
        match first.rule {
            Rule::Source => format!("forced by the source `{origin}`"),
            Rule::FixedPort => format!("forced by the law of `{origin}`"),
            Rule::IntegralStorage => format!("forced by the integral causality of `{origin}`"),
            Rule::FreeResistor => format!("from the causality chosen for `{origin}`"),
            Rule::Arbitrary | Rule::Propagation => "chosen arbitrarily".to_string(),
        }
    }

    fn chain_of(&self, step: usize) -> Vec<usize> {
        let mut chain = vec![step];
        let mut current = step;
        while let Some(parent) = self.steps[current].parent {
            if chain.contains(&parent) {
                break;
            }
            chain.push(parent);
            current = parent;
        }
        chain.reverse();
        chain
    }

    /// The chain of bonds and nodes that led to `bond`'s stroke, as text and labels.
    fn chain_text(&self, bond: EdgeIndex) -> (String, Vec<(crate::syntax::Span, String)>) {
        let graph = self.graph;
        let Some(step) = self.placed_by[bond.index()] else {
            return (String::new(), Vec::new());
        };
        let chain = self.chain_of(step);
        let mut parts = Vec::new();
        let mut labels = Vec::new();
        for (i, &s) in chain.iter().enumerate() {
            let data = &self.steps[s];
            let name = &graph.graph[data.node].name;
            if data.rule == Rule::Propagation {
                let what = match &graph.graph[data.node].kind {
                    NodeKind::Junction(kind) => format!("{} `{name}`", junction_word(*kind)),
                    NodeKind::Element(e) => format!("{} `{name}`", e.kind.keyword()),
                };
                labels.push((
                    graph.graph[data.node].name_span,
                    format!("{}: the {what} passes it on", i + 1),
                ));
                parts.push(what);
            } else {
                labels.push((
                    graph.graph[data.node].name_span,
                    format!("{}: the chain starts at `{name}`", i + 1),
                ));
                parts.push(format!("`{name}`"));
            }
            let next_bond = match chain.get(i + 1) {
                Some(&next) => self.steps[next].trigger,
                None => Some(bond),
            };
            if let Some(b) = next_bond {
                parts.push(format!("bond {}", graph.graph[b].name));
            }
        }
        (parts.join(" -> "), labels)
    }

    fn fixed_conflict(&mut self, node: NodeIndex, port: usize, bond: EdgeIndex, receive: bool) {
        let graph = self.graph;
        self.mark_conflict(Some(bond));
        let element = graph.element(node).expect("an element");
        let name = graph.port_label(node, port);
        let placed_by = self.placed_by[bond.index()];
        // Forced directly by a junction: two parties impose the same variable there.
        if let Some(step) = placed_by {
            let data = &self.steps[step];
            // The junction may instead have made this bond the one that sets
            // its variable, because no other bond could: that is no clash of
            // two parties, and the chain below explains it.
            let forced_setter = |kind: &JunctionKind| {
                self.effort_in(data.node, bond) == Some(*kind == JunctionKind::Zero)
            };
            if let (Rule::Propagation, NodeKind::Junction(kind)) =
                (data.rule, &graph.graph[data.node].kind)
            {
                if forced_setter(kind) {
                    return self.forced_against(node, port, bond, receive);
                }
                let junction = data.node;
                let variable = if *kind == JunctionKind::Zero {
                    "effort"
                } else {
                    "flow"
                };
                let first = data.trigger;
                let mut d = Diagnostic::error(
                    codes::JUNCTION_CONFLICT,
                    format!(
                        "causal conflict: two bonds impose {variable} on the {} `{}`",
                        junction_word(*kind),
                        graph.graph[junction].name
                    ),
                )
                .with_primary(
                    graph.graph[bond].arrow_span,
                    format!("`{name}` also imposes {variable} here"),
                );
                if let Some(first) = first {
                    let origin = self.origin_phrase(first);
                    d = d.with_secondary(
                        graph.graph[first].arrow_span,
                        format!(
                            "{variable} already imposed by bond {} ({origin})",
                            graph.graph[first].name
                        ),
                    );
                }
                d = d
                    .with_secondary(graph.graph[junction].name_span, format!("the {} here", junction_word(*kind)))
                    .with_note(if *kind == JunctionKind::Zero {
                        "all bonds of a 0-junction share one effort, so exactly one of them may set it"
                    } else {
                        "all bonds of a 1-junction share one flow, so exactly one of them may set it"
                    })
                    .with_help(match element.kind {
                        ElementKind::Se | ElementKind::MSe | ElementKind::Sf | ElementKind::MSf => {
                            "two ideal sources cannot drive one junction: remove one, or put a resistor between them"
                        }
                        _ => "change the law of one of them to the other causal form, or put a storage element or resistor in between",
                    });
                self.reported.insert(junction);
                self.sink.push(d);
                return;
            }
        }
        self.forced_against(node, port, bond, receive);
    }

    /// A fixed-causality port whose stroke was forced the other way along a chain.
    fn forced_against(&mut self, node: NodeIndex, port: usize, bond: EdgeIndex, receive: bool) {
        let graph = self.graph;
        let element = graph.element(node).expect("an element");
        let name = graph.port_label(node, port);
        let (chain, labels) = self.chain_text(bond);
        let what = if element.kind.is_source() {
            format!("the source `{name}`")
        } else {
            format!("the port `{name}`, whose law fixes its causality,")
        };
        let wanted = if receive {
            "receive the effort"
        } else {
            "impose the effort"
        };
        let mut d = Diagnostic::error(
            codes::SOURCE_CONFLICT,
            format!("causal conflict: {what} is forced against its causality"),
        )
        .with_primary(
            graph.graph[bond].arrow_span,
            format!("`{name}` must {wanted} on this bond"),
        );
        for (span, label) in labels {
            d = d.with_secondary(span, label);
        }
        if !chain.is_empty() {
            d = d.with_note(format!("the stroke was forced along {chain}"));
        }
        d = d.with_help(if element.kind.is_source() {
            "a source's causality is fixed; check the source kind (Se or Sf) and what it drives"
        } else {
            "write the law in the other causal form (`e = g(f)` instead of `f = g(e)`, or the reverse)"
        });
        self.sink.push(d);
    }

    fn junction_conflict(&mut self, node: NodeIndex, kind: JunctionKind, special: &[EdgeIndex]) {
        if !self.reported.insert(node) {
            return;
        }
        let graph = self.graph;
        let name = &graph.graph[node].name;
        let variable = if kind == JunctionKind::Zero {
            "effort"
        } else {
            "flow"
        };
        let mut d = if special.is_empty() {
            self.mark_conflict(graph.bonds_at(node).first().copied());
            Diagnostic::error(
                codes::JUNCTION_CONFLICT,
                format!(
                    "causal conflict: no bond sets the {variable} of the {} `{name}`",
                    junction_word(kind)
                ),
            )
            .with_primary(
                graph.graph[node].name_span,
                format!("every bond here expects the junction to give it the {variable}"),
            )
            .with_note(format!(
                "exactly one bond of a {} sets its common {variable}",
                junction_word(kind)
            ))
        } else {
            self.mark_conflict(special.last().copied());
            let mut d = Diagnostic::error(
                codes::JUNCTION_CONFLICT,
                format!(
                    "causal conflict: two bonds impose {variable} on the {} `{name}`",
                    junction_word(kind)
                ),
            )
            .with_primary(
                graph.graph[special[special.len() - 1]].arrow_span,
                format!(
                    "{variable} imposed again here ({})",
                    self.origin_phrase(special[special.len() - 1])
                ),
            );
            for &bond in &special[..special.len() - 1] {
                d = d.with_secondary(
                    graph.graph[bond].arrow_span,
                    format!(
                        "{variable} already imposed here ({})",
                        self.origin_phrase(bond)
                    ),
                );
            }
            d.with_secondary(
                graph.graph[node].name_span,
                format!("the {} here", junction_word(kind)),
            )
            .with_note(format!(
                "all bonds of a {} share one {variable}, so exactly one of them may set it",
                junction_word(kind)
            ))
        };
        d = d.with_help(if special.is_empty() {
            format!("attach what sets the {variable} here (a source or a storage element), or remove the junction if it is left over")
        } else {
            "put a storage element or a resistor between the parties, or change one source to the other kind".to_string()
        });
        self.sink.push(d);
    }

    fn two_port_conflict(
        &mut self,
        node: NodeIndex,
        b1: EdgeIndex,
        b2: EdgeIndex,
        transformer: bool,
    ) {
        if !self.reported.insert(node) {
            return;
        }
        self.mark_conflict(Some(b2));
        let graph = self.graph;
        let element = graph.element(node).expect("an element");
        let name = &graph.graph[node].name;
        let d = Diagnostic::error(
            codes::TWO_PORT_CONFLICT,
            format!("causal conflict at the {} `{name}`", element.kind.keyword()),
        )
        .with_primary(graph.graph[b2].arrow_span, format!("bond {} ({})", graph.graph[b2].name, self.origin_phrase(b2)))
        .with_secondary(graph.graph[b1].arrow_span, format!("bond {} ({})", graph.graph[b1].name, self.origin_phrase(b1)))
        .with_secondary(graph.graph[node].name_span, "here")
        .with_note(if transformer {
            "a transformer passes effort through: one of its bonds brings the effort in, the other takes it out"
        } else {
            "a gyrator turns effort into flow: it receives the effort on both bonds or imposes it on both"
        })
        .with_help("the two sides are driven by incompatible elements: change one of them or add a storage element");
        self.sink.push(d);
    }

    /// The causality of every storage port, with derivative causality reported.
    fn storage(&mut self) -> Vec<StoragePort> {
        let graph = self.graph;
        let mut storage = Vec::new();
        for node in graph.graph.node_indices() {
            let Some(element) = graph.element(node) else {
                continue;
            };
            if !element.kind.is_storage() {
                continue;
            }
            for (port, data) in element.ports.iter().enumerate() {
                let Some(bond) = data.bond else { continue };
                let Some(Need::Preferred(receive)) = need(graph, node, port) else {
                    continue;
                };
                let integral = self.effort_in(node, bond) == Some(receive);
                let (state, linear) = match &element.law {
                    ElementLaw::LinearC { .. } => (PortVariable::Displacement, true),
                    ElementLaw::LinearI { .. } => (PortVariable::Momentum, true),
                    ElementLaw::PortLaws(laws) => {
                        let rate = laws.iter().find(|l| l.port == port).is_some_and(|l| l.rate);
                        let var = match (element.kind, rate) {
                            (ElementKind::C, false) => PortVariable::Displacement,
                            (ElementKind::C, true) => PortVariable::Effort,
                            (_, false) => PortVariable::Momentum,
                            (_, true) => PortVariable::Flow,
                        };
                        (var, false)
                    }
                    _ => continue,
                };
                if !integral {
                    self.derivative(node, port, bond, linear);
                }
                storage.push(StoragePort {
                    node,
                    port,
                    integral,
                    state: integral.then_some(state),
                });
            }
        }
        storage
    }

    fn derivative(&mut self, node: NodeIndex, port: usize, bond: EdgeIndex, linear: bool) {
        let graph = self.graph;
        let name = graph.port_label(node, port);
        let kind = graph.element(node).map_or("", |e| e.kind.keyword());
        let (chain, labels) = self.chain_text(bond);
        let mut d = if linear {
            Diagnostic::warning(
                codes::DERIVATIVE_CAUSALITY,
                format!("the {kind} `{name}` is in derivative causality"),
            )
        } else {
            Diagnostic::error(
                codes::NONLINEAR_DERIVATIVE,
                format!("the nonlinear {kind} `{name}` is forced into derivative causality"),
            )
        };
        d = d.with_primary(
            graph.graph[node].name_span,
            "no state of its own: its energy variable follows the others",
        );
        d = d.with_secondary(
            graph.graph[bond].arrow_span,
            format!("stroke {}", self.origin_phrase(bond)),
        );
        for (span, label) in labels {
            d = d.with_secondary(span, label);
        }
        if !chain.is_empty() {
            d = d.with_note(format!("the stroke was forced along {chain}"));
        }
        d = if linear {
            d.with_note("a storage element in derivative causality depends on another storage element or a source: the model has fewer states than storage elements")
                .with_help("add the compliance or inertia that decouples them (a small C, or a small I), or merge the dependent elements into one")
        } else {
            d.with_help("bgc can only move a linear storage element into derivative causality; make the law linear or add a decoupling element")
        };
        self.sink.push(d);
    }

    fn check_author_strokes(&mut self) {
        let graph = self.graph;
        for bond in graph.graph.edge_indices() {
            let data = &graph.graph[bond];
            let (Some(written), Some(placed)) = (data.stroke, self.strokes[bond.index()]) else {
                continue;
            };
            if written == placed {
                continue;
            }
            let (tail, head) = graph.graph.edge_endpoints(bond).expect("bond exists");
            let receiver = |end: StrokeEnd| match end {
                StrokeEnd::Tail => &graph.graph[tail].name,
                StrokeEnd::Head => &graph.graph[head].name,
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
