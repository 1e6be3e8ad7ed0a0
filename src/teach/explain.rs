//! `bgc explain model.bg`: the causality assignment told as a textbook
//! would, step by step.
//!
//! Each [`Step`] of the procedure becomes a numbered sentence: which rule
//! fired, which bonds got strokes and at which end, and what that did to
//! the elements at the other end. Steps that follow from another (through a
//! junction, TF or GY) are numbered under it (`3.1`, `3.1.1`), following
//! [`Step::parent`]. A conflict, a storage element pushed into derivative
//! causality and an algebraic loop are told at the step where they arise,
//! with the chain of steps that led there ([`Causality::chain`]). The
//! explanation ends with the strokes, the states and the loops.
//! This module builds text only; it never prints.

use crate::causality::{describe, Causality, ChainLink, Rule, Step, StoragePort, Undone};
use crate::graph::{BondGraph, Element, ElementLaw, NodeKind};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{ElementKind, JunctionKind, PortVariable, StrokeEnd};
use std::collections::HashMap;
use std::fmt::Write;

/// One explained step.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplainedStep {
    /// `3`, `3.1`, `3.1.2`.
    pub number: String,
    /// 0 for a step that starts a chain, 1 for what it forces, and so on.
    pub depth: usize,
    /// The index into [`Causality::steps`].
    pub step: usize,
    /// The step told as a sentence.
    pub text: String,
    /// Consequences, conflicts, derivative causality and loops found here.
    pub notes: Vec<String>,
}

/// The explanation of a causality assignment.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// The model's name.
    pub model: String,
    /// The steps in the order of the tree: each step followed by what it forced.
    pub steps: Vec<ExplainedStep>,
    /// The strokes of the bonds, in `.bg` notation (`bond 1: source ->| loop`).
    pub strokes: Vec<String>,
    /// States, derivative causality, loops, conflicts.
    pub summary: Vec<String>,
}

/// Explains how the causality of `graph` was assigned.
pub fn explain(graph: &BondGraph, causality: &Causality) -> Explanation {
    let teller = Teller {
        graph,
        causality,
        storage: causality
            .storage
            .iter()
            .map(|s| ((s.node, s.port), s))
            .collect(),
    };
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); causality.steps.len()];
    let mut roots = Vec::new();
    for (i, step) in causality.steps.iter().enumerate() {
        match step.parent {
            Some(p) if p < i => children[p].push(i),
            _ => roots.push(i),
        }
    }
    let mut steps = Vec::new();
    let mut stack: Vec<(usize, String, usize)> = roots
        .iter()
        .enumerate()
        .rev()
        .map(|(k, &s)| (s, format!("{}.", k + 1), 0))
        .collect();
    while let Some((s, number, depth)) = stack.pop() {
        for (k, &c) in children[s].iter().enumerate().rev() {
            let parent = number.trim_end_matches('.');
            stack.push((c, format!("{parent}.{}", k + 1), depth + 1));
        }
        steps.push(ExplainedStep {
            number,
            depth,
            step: s,
            text: teller.sentence(s),
            notes: teller.notes(s),
        });
    }
    Explanation {
        model: graph.name.clone(),
        steps,
        strokes: teller.strokes(),
        summary: teller.summary(),
    }
}

impl Explanation {
    /// The explanation as text, one step per line, forced steps indented.
    pub fn text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "Causality of {}, step by step", self.model);
        let _ = writeln!(out);
        if self.steps.is_empty() {
            let _ = writeln!(out, "The model has no bonds: nothing to assign.");
        }
        // A forced step starts where its parent's sentence starts.
        let mut column: Vec<usize> = Vec::new();
        for step in &self.steps {
            column.truncate(step.depth);
            let indent = column.last().copied().unwrap_or(0);
            let _ = writeln!(out, "{}{} {}", " ".repeat(indent), step.number, step.text);
            let text_column = indent + step.number.len() + 1;
            for note in &step.notes {
                let _ = writeln!(out, "{}- {note}", " ".repeat(text_column));
            }
            column.push(text_column);
        }
        let _ = writeln!(out);
        let _ = writeln!(out, "Causal strokes:");
        for line in &self.strokes {
            let _ = writeln!(out, "  {line}");
        }
        let _ = writeln!(out);
        for line in &self.summary {
            let _ = writeln!(out, "{line}");
        }
        out
    }
}

struct Teller<'a> {
    graph: &'a BondGraph,
    causality: &'a Causality,
    storage: HashMap<(NodeIndex, usize), &'a StoragePort>,
}

fn list(items: &[String]) -> String {
    match items.len() {
        0 => String::new(),
        1 => items[0].clone(),
        n => format!("{} and {}", items[..n - 1].join(", "), items[n - 1]),
    }
}

impl Teller<'_> {
    fn name(&self, node: NodeIndex) -> &str {
        &self.graph[node].name
    }

    /// `C C3`, `0-junction P`.
    fn desc(&self, node: NodeIndex) -> String {
        match &self.graph[node].kind {
            NodeKind::Junction(JunctionKind::Zero) => format!("0-junction {}", self.name(node)),
            NodeKind::Junction(JunctionKind::One) => format!("1-junction {}", self.name(node)),
            NodeKind::Element(e) => format!("{} {}", e.kind.keyword(), self.name(node)),
        }
    }

    /// `C C3`, or `R Rx (port h11)` for a port of a multiport.
    fn port_desc(&self, node: NodeIndex, bond: EdgeIndex) -> String {
        match self.graph.element(node) {
            Some(e) if e.ports.len() > 1 && !e.kind.is_two_port() => {
                let port = self.graph.port_of(node, bond);
                format!("{} (port {})", self.desc(node), e.ports[port].name)
            }
            _ => self.desc(node),
        }
    }

    fn bond(&self, bond: EdgeIndex) -> &str {
        &self.graph[bond].name
    }

    fn bonds(&self, bonds: &[EdgeIndex]) -> String {
        let names: Vec<String> = bonds.iter().map(|&b| self.bond(b).to_string()).collect();
        let word = if names.len() == 1 { "bond" } else { "bonds" };
        format!("{word} {}", list(&names))
    }

    fn other_end(&self, bond: EdgeIndex, node: NodeIndex) -> NodeIndex {
        let (tail, head) = self.graph.ends(bond);
        if tail == node {
            head
        } else {
            tail
        }
    }

    /// The node at the stroke end of a bond: the one that receives the effort.
    fn receiver(&self, bond: EdgeIndex) -> Option<NodeIndex> {
        let (tail, head) = self.graph.ends(bond);
        Some(match self.causality.strokes[bond.index()]? {
            StrokeEnd::Tail => tail,
            StrokeEnd::Head => head,
        })
    }

    fn is_junction(&self, node: NodeIndex) -> bool {
        matches!(self.graph[node].kind, NodeKind::Junction(_))
    }

    /// Where the stroke of `bond` is, seen from `actor`: `the junction end`,
    /// `its own end`, `the R1 end`.
    fn end(&self, bond: EdgeIndex, actor: NodeIndex) -> String {
        let Some(receiver) = self.receiver(bond) else {
            return "no end".to_string();
        };
        if receiver == actor {
            if self.is_junction(actor) {
                "the junction end".to_string()
            } else {
                "its own end".to_string()
            }
        } else if self.is_junction(receiver) && !self.is_junction(actor) {
            "the junction end".to_string()
        } else {
            format!("the {} end", self.name(receiver))
        }
    }

    /// Why a step's preferred stroke was undone, as a clause.
    fn why(&self, undone: &Undone) -> String {
        match undone {
            Undone::Conflict(node) => format!(
                "every assignment that keeps it runs into a conflict, the first at the {}",
                self.desc(*node)
            ),
            Undone::Singular => {
                "every assignment that keeps it leaves a flow or an effort undetermined".to_string()
            }
            Undone::Costlier { preferred } => match self.causality.search.cost {
                Some(chosen) => format!(
                    "the best assignment that keeps it has {}, where the one kept has {}",
                    describe(preferred),
                    describe(&chosen)
                ),
                None => format!(
                    "the best assignment that keeps it has {}",
                    describe(preferred)
                ),
            },
            Undone::NotBetter => {
                "no assignment that keeps it does as well as the one kept".to_string()
            }
        }
    }

    fn sentence(&self, s: usize) -> String {
        let step = &self.causality.steps[s];
        let node = step.node;
        let Some(&first) = step.bonds.first() else {
            return format!("{}: no bond placed", self.desc(node));
        };
        let kind = self.graph.element(node).map(|e| e.kind);
        let undone = step.undone.as_ref().map(|u| self.why(u));
        match step.rule {
            Rule::Source => {
                let desc = self.desc(node);
                match kind {
                    Some(ElementKind::Sf | ElementKind::MSf) => format!(
                        "{desc} imposes the flow on bond {}, so the effort comes back to it: stroke at {}",
                        self.bond(first),
                        self.end(first, node)
                    ),
                    _ => format!(
                        "{desc} imposes the effort on bond {} (the effort is its output): stroke at {}",
                        self.bond(first),
                        self.end(first, node)
                    ),
                }
            }
            Rule::FixedPort => self.fixed_port_sentence(node, first, undone),
            Rule::IntegralStorage => {
                let desc = self.port_desc(node, first);
                if let Some(why) = undone {
                    return format!(
                        "{desc} would take integral causality on bond {}, but {why}: bgc undoes that choice and puts it in derivative causality: stroke at {}",
                        self.bond(first),
                        self.end(first, node)
                    );
                }
                let what = if kind == Some(ElementKind::I) {
                    "the effort is its input, the flow its output"
                } else {
                    "the effort is its output"
                };
                format!(
                    "{desc} takes integral causality on bond {} ({what}): stroke at {}",
                    self.bond(first),
                    self.end(first, node)
                )
            }
            Rule::FreeResistor => match undone {
                Some(why) => format!(
                    "{} still has free causality: the procedure would give it the effort, but {why}; so bgc gives it the flow on bond {} (it computes its effort from it): stroke at {}",
                    self.port_desc(node, first),
                    self.bond(first),
                    self.end(first, node)
                ),
                None => format!(
                    "{} still has free causality: bgc chooses to give it the effort on bond {} (it computes its flow from it): stroke at {}",
                    self.port_desc(node, first),
                    self.bond(first),
                    self.end(first, node)
                ),
            },
            Rule::Arbitrary => match undone {
                Some(why) => format!(
                    "bond {} is still open: the procedure would place its stroke at the other end, but {why}; so bgc places it at {}",
                    self.bond(first),
                    self.end(first, node)
                ),
                None => format!(
                    "bond {} is still open: bgc places its stroke arbitrarily, at {}",
                    self.bond(first),
                    self.end(first, node)
                ),
            },
            Rule::Propagation => self.propagation(step),
        }
    }

    fn propagation(&self, step: &Step) -> String {
        match &self.graph[step.node].kind {
            NodeKind::Junction(kind) => self.junction_propagation(step, *kind),
            NodeKind::Element(element) => self.element_propagation(step, element),
        }
    }

    /// A junction passes strokes on: the bonds it placed take the effort
    /// (or flow) that one bond sets.
    fn junction_propagation(&self, step: &Step, kind: JunctionKind) -> String {
        let node = step.node;
        let desc = self.desc(node);
        let placed = self.bonds(&step.bonds);
        let zero = kind == JunctionKind::Zero;
        let (var, setter_receives) = if zero {
            ("effort", true)
        } else {
            ("flow", false)
        };
        let sets = |b: EdgeIndex| (self.receiver(b) == Some(node)) == setter_receives;
        let forced_setter = step.bonds.len() == 1 && sets(step.bonds[0]);
        if forced_setter {
            let b = step.bonds[0];
            return format!(
                "{desc}: every other bond takes the {var} from it, so bond {} must set the {var}: stroke at {}",
                self.bond(b),
                self.end(b, node)
            );
        }
        let setter = self
            .graph
            .bonds_at(node)
            .into_iter()
            .filter(|b| !step.bonds.contains(b) && sets(*b))
            .min_by_key(|b| self.causality.placed_by[b.index()]);
        let by = setter.map_or(String::new(), |s| {
            format!("bond {} sets the {var}; ", self.bond(s))
        });
        let take = if step.bonds.len() == 1 {
            "takes"
        } else {
            "take"
        };
        let strokes = if step.bonds.len() == 1 {
            "stroke"
        } else {
            "strokes"
        };
        if zero {
            let mut ends: Vec<String> = Vec::new();
            for &b in &step.bonds {
                let end = self.end(b, node);
                if !ends.contains(&end) {
                    ends.push(end);
                }
            }
            let ends = if ends.len() > 1
                && step.bonds.iter().all(|&b| {
                    !self.is_junction(self.other_end(b, node)) && self.receiver(b) != Some(node)
                }) {
                "the element ends".to_string()
            } else {
                list(&ends)
            };
            format!("{desc}: {by}{placed} {take} the effort from it: {strokes} at {ends}")
        } else {
            let give = if step.bonds.len() == 1 {
                "gives its effort"
            } else {
                "give their efforts"
            };
            format!(
                "{desc}: {by}{placed} {take} the flow from it and {give} to it: {strokes} at the junction end"
            )
        }
    }

    /// A TF, GY or multiport passes a stroke on from its other bond.
    fn element_propagation(&self, step: &Step, element: &Element) -> String {
        let node = step.node;
        let desc = self.desc(node);
        let Some(&b) = step.bonds.first() else {
            return desc;
        };
        let transformer = matches!(element.law, ElementLaw::Transformer { .. });
        let other = element
            .ports
            .iter()
            .filter_map(|p| p.bond)
            .find(|&o| o != b);
        let way = |x: EdgeIndex| {
            if self.receiver(x) == Some(node) {
                format!("comes in on bond {}", self.bond(x))
            } else {
                format!("goes out on bond {}", self.bond(x))
            }
        };
        let what = if transformer {
            "passes the effort through"
        } else {
            "turns flow into effort"
        };
        let also = if transformer { "" } else { " as well" };
        match other {
            Some(o) => format!(
                "{desc} {what}: the effort {}, so it {}{also}: stroke at {}",
                way(o),
                way(b),
                self.end(b, node)
            ),
            None => format!(
                "{desc} {what}: the effort {}: stroke at {}",
                way(b),
                self.end(b, node)
            ),
        }
    }

    /// A port whose law fixes its causality: as written, or solved the
    /// other way when keeping it fails (`undone`), or not invertible.
    fn fixed_port_sentence(
        &self,
        node: NodeIndex,
        first: EdgeIndex,
        undone: Option<String>,
    ) -> String {
        let desc = self.port_desc(node, first);
        let port = self.graph.port_of(node, first);
        let receives = self.receiver(first) == Some(node);
        let inverted = self.causality.inverted_law(node, port).is_some();
        let written_receives = receives != inverted;
        let form = if written_receives {
            "f = g(e)"
        } else {
            "e = g(f)"
        };
        if let Some(why) = undone {
            let does = if receives {
                "receive the effort"
            } else {
                "impose the effort"
            };
            format!(
                "{desc} has its law written as {form}, but {why}; so it must {does} on bond {}, with its law solved for {}: stroke at {}",
                self.bond(first),
                if receives { "f" } else { "e" },
                self.end(first, node)
            )
        } else if let Some(fixed) = self.causality.fixed_law(node, port) {
            let does = if receives {
                "receive the effort"
            } else {
                "impose the effort"
            };
            format!(
                "{desc} has its law written as {form}, which bgc cannot use the other way, because {}: it must {does} on bond {}: stroke at {}",
                fixed.reason,
                self.bond(first),
                self.end(first, node)
            )
        } else {
            let does = if receives {
                "receives the effort"
            } else {
                "imposes the effort"
            };
            format!(
                "{desc} has its law written as {form}: it {does} on bond {}, as written: stroke at {}",
                self.bond(first),
                self.end(first, node)
            )
        }
    }

    /// What a source or a law bgc cannot invert needs: `Some(true)` to
    /// receive the effort.
    fn fixed_need(&self, node: NodeIndex, bond: EdgeIndex) -> Option<bool> {
        let element = self.graph.element(node)?;
        let port = self.graph.port_of(node, bond);
        match &element.law {
            ElementLaw::Source { var, .. } => Some(*var == PortVariable::Flow),
            _ => self.causality.fixed_law(node, port).map(|f| f.receives),
        }
    }

    /// For a resistor law that bgc may use either way: whether it is written
    /// to receive the effort.
    fn written_need(&self, node: NodeIndex, bond: EdgeIndex) -> Option<bool> {
        let element = self.graph.element(node)?;
        let ElementLaw::PortLaws(laws) = &element.law else {
            return None;
        };
        if element.kind.is_storage() {
            return None;
        }
        let port = self.graph.port_of(node, bond);
        laws.iter()
            .find(|l| l.port == port)
            .map(|l| l.target == PortVariable::Flow)
    }

    /// The chain of steps that led to step `s`, ending with `bond`.
    fn chain(&self, s: usize, bond: EdgeIndex) -> String {
        let mut parts = Vec::new();
        for (i, link) in self.causality.chain(s).into_iter().enumerate() {
            let c = match link {
                ChainLink::Step(c) => c,
                ChainLink::Skipped(n) => {
                    parts.push(format!("... ({n} more steps)"));
                    continue;
                }
            };
            let step = &self.causality.steps[c];
            if i > 0 {
                if let Some(t) = step.trigger {
                    parts.push(format!("bond {}", self.bond(t)));
                }
            }
            parts.push(self.desc(step.node));
        }
        parts.push(format!("bond {}", self.bond(bond)));
        parts.join(" -> ")
    }

    /// What the step did to the element at the far end of each bond it
    /// placed, and the conflicts, derivative causality and loops found there.
    fn notes(&self, s: usize) -> Vec<String> {
        let step = &self.causality.steps[s];
        let mut notes: Vec<String> = (step.bonds.iter())
            .filter_map(|&b| self.far_note(s, b))
            .collect();
        if step.conflict {
            for line in self.conflicts(s) {
                if !notes.contains(&line) {
                    notes.push(line);
                }
            }
            if !notes.iter().any(|n| n.starts_with("conflict")) {
                notes.push("conflict: the strokes placed here clash with the causality already assigned around them".to_string());
            }
        }
        for found in &self.causality.loops {
            let last = found
                .bonds
                .iter()
                .filter_map(|b| self.causality.placed_by[b.index()])
                .max();
            if last == Some(s) {
                let elements: Vec<String> = found
                    .elements
                    .iter()
                    .map(|&n| self.name(n).to_string())
                    .collect();
                notes.push(format!(
                    "this closes an algebraic loop: the variables of {} depend on each other at the same instant (through {}); bgc solves them at each evaluation",
                    self.bonds(&found.bonds),
                    list(&elements)
                ));
            }
        }
        notes
    }

    /// What step `s` did to the element at the far end of bond `b`.
    fn far_note(&self, s: usize, b: EdgeIndex) -> Option<String> {
        let far = self.other_end(b, self.causality.steps[s].node);
        let element = self.graph.element(far)?;
        if element.kind.is_two_port() {
            return None;
        }
        let receives = self.receiver(b) == Some(far);
        let does = if receives { "receives" } else { "imposes" };
        let desc = self.port_desc(far, b);
        let port = self.graph.port_of(far, b);
        if let Some(storage) = self.storage.get(&(far, port)) {
            return Some(if storage.integral {
                let var = storage.state.map_or("", |v| v.letter());
                format!(
                    "{desc} {does} the effort: integral causality, as it prefers (state {}.{var})",
                    self.graph.port_label(far, port)
                )
            } else {
                format!(
                    "{desc} {does} the effort: derivative causality, it has no state of its own (forced along {})",
                    self.chain(s, b)
                )
            });
        }
        if let (None, Some(written)) = (self.fixed_need(far, b), self.written_need(far, b)) {
            return Some(if written == receives {
                format!("{desc} {does} the effort, as its law is written")
            } else {
                format!(
                    "{desc} {does} the effort: its law, written the other way, is solved for {} (W0010)",
                    if receives { "f" } else { "e" }
                )
            });
        }
        if let Some(need) = self.fixed_need(far, b) {
            return Some(if need == receives {
                format!("{desc} {does} the effort, as its law wants")
            } else {
                let must = if need { "receive" } else { "impose" };
                format!(
                    "conflict: {desc} must {must} the effort on bond {}, but the stroke was forced the other way, along {}",
                    self.bond(b),
                    self.chain(s, b)
                )
            });
        }
        matches!(element.law, ElementLaw::LinearR { .. }).then(|| {
            if receives {
                format!(
                    "{desc} receives the effort and gives the flow f = e/R (conductance causality)"
                )
            } else {
                format!(
                    "{desc} receives the flow and gives the effort e = R f (resistance causality)"
                )
            }
        })
    }

    /// The conflicts at the junctions and two-ports touched by step `s`.
    fn conflicts(&self, s: usize) -> Vec<String> {
        let step = &self.causality.steps[s];
        let mut out = Vec::new();
        let mut seen = Vec::new();
        for &b in &step.bonds {
            let (tail, head) = self.graph.ends(b);
            for node in [tail, head] {
                if seen.contains(&node) {
                    continue;
                }
                seen.push(node);
                match &self.graph[node].kind {
                    NodeKind::Junction(kind) => {
                        let zero = *kind == JunctionKind::Zero;
                        let bonds = self.graph.bonds_at(node);
                        let setters: Vec<EdgeIndex> = bonds
                            .iter()
                            .copied()
                            .filter(|&x| {
                                self.causality.strokes[x.index()].is_some()
                                    && (self.receiver(x) == Some(node)) == zero
                            })
                            .collect();
                        let var = if zero { "effort" } else { "flow" };
                        if setters.len() >= 2 {
                            out.push(format!(
                                "conflict: {} all set the {var} of the {}, which can have only one (along {})",
                                self.bonds(&setters),
                                self.desc(node),
                                self.chain(s, b)
                            ));
                        } else if setters.is_empty()
                            && bonds
                                .iter()
                                .all(|x| self.causality.strokes[x.index()].is_some())
                        {
                            out.push(format!(
                                "conflict: no bond sets the {var} of the {}",
                                self.desc(node)
                            ));
                        }
                    }
                    NodeKind::Element(e) if e.kind.is_two_port() => {
                        let (Some(b1), Some(b2)) = (e.ports[0].bond, e.ports[1].bond) else {
                            continue;
                        };
                        let (in1, in2) = (
                            self.receiver(b1) == Some(node),
                            self.receiver(b2) == Some(node),
                        );
                        let transformer = matches!(e.law, ElementLaw::Transformer { .. });
                        let consistent = if transformer { in1 != in2 } else { in1 == in2 };
                        if !consistent {
                            out.push(format!(
                                "conflict: the {} gets {} on bonds {} and {} (along {})",
                                self.desc(node),
                                if transformer {
                                    if in1 {
                                        "the effort from both sides"
                                    } else {
                                        "no effort from either side"
                                    }
                                } else {
                                    "the effort on one side only"
                                },
                                self.bond(b1),
                                self.bond(b2),
                                self.chain(s, b)
                            ));
                        }
                    }
                    NodeKind::Element(_) => {}
                }
            }
        }
        out
    }

    fn strokes(&self) -> Vec<String> {
        self.graph
            .bonds()
            .map(|b| {
                let (tail, head) = self.graph.ends(b);
                let arrow = match self.causality.strokes[b.index()] {
                    Some(StrokeEnd::Tail) => "|->",
                    Some(StrokeEnd::Head) => "->|",
                    None => "->",
                };
                let label = |n: NodeIndex| self.graph.port_label(n, self.graph.port_of(n, b));
                format!(
                    "bond {}: {} {arrow} {}",
                    self.bond(b),
                    label(tail),
                    label(head)
                )
            })
            .collect()
    }

    fn summary(&self) -> Vec<String> {
        let mut out = self.states_lines();
        let derivative: Vec<String> = self
            .causality
            .storage
            .iter()
            .filter(|s| !s.integral)
            .map(|s| self.graph.port_label(s.node, s.port))
            .collect();
        if !derivative.is_empty() {
            out.push(format!(
                "Derivative causality: {} (no state of its own: it follows the other storage elements)",
                list(&derivative)
            ));
        }
        if self.causality.loops.is_empty() {
            out.push("Algebraic loops: none".to_string());
        } else {
            out.push(format!("Algebraic loops: {}", self.causality.loops.len()));
            for found in &self.causality.loops {
                let elements: Vec<String> = found
                    .elements
                    .iter()
                    .map(|&n| self.name(n).to_string())
                    .collect();
                out.push(format!(
                    "  {} (through {})",
                    self.bonds(&found.bonds),
                    list(&elements)
                ));
            }
        }
        let inverted: Vec<String> = self
            .causality
            .inverted
            .iter()
            .map(|l| {
                format!(
                    "{} (solved for {} {})",
                    self.graph.port_label(l.node, l.port),
                    l.solve_for.letter(),
                    match l.inverse {
                        crate::causality::Inverse::Symbolic(_) => "in closed form",
                        crate::causality::Inverse::Newton => "by Newton iteration",
                    }
                )
            })
            .collect();
        if !inverted.is_empty() {
            out.push(format!(
                "Laws used in the other causal form: {}",
                list(&inverted)
            ));
        }
        let undone = self
            .causality
            .steps
            .iter()
            .filter(|s| s.undone.is_some())
            .count();
        if undone > 0 {
            out.push(format!(
                "Choices undone: {undone} (the procedure's first choice led to a conflict or to a costlier assignment)"
            ));
        }
        let conflicts = self.causality.steps.iter().filter(|s| s.conflict).count();
        if conflicts > 0 {
            out.push(format!(
                "Conflicts: {conflicts} (the diagnostics say how to fix them)"
            ));
        }
        out
    }

    /// The summary's lines of the states: how many, and each with its
    /// element and bond.
    fn states_lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        let states: Vec<String> = self
            .causality
            .storage
            .iter()
            .filter_map(|s| {
                let var = s.state?;
                let bond = self.graph.element(s.node)?.ports[s.port].bond?;
                Some(format!(
                    "{}.{} ({}, bond {})",
                    self.graph.port_label(s.node, s.port),
                    var.letter(),
                    self.desc(s.node),
                    self.bond(bond)
                ))
            })
            .collect();
        let n = states.len();
        out.push(format!(
            "States: {n} ({} in integral causality){}",
            if n == 1 {
                "one storage port"
            } else {
                "storage ports"
            },
            if n == 0 { "" } else { ":" }
        ));
        for s in states {
            out.push(format!("  {s}"));
        }
        out
    }
}
