//! `bgc explain model.bg`: the causality assignment told as a textbook
//! would, step by step.
//!
//! Each [`Step`](crate::causality::Step) of the procedure becomes a
//! numbered sentence: which rule fired, which bonds got strokes and at
//! which end, and what that did to the elements at the other end. Steps
//! that follow from another (through a junction, TF or GY) are numbered
//! under it (`3.1`, `3.1.1`), following
//! [`Step::parent`](crate::causality::Step::parent). A conflict, a storage
//! element pushed into derivative causality and an algebraic loop are told
//! at the step where they arise,
//! with the chain of steps that led there ([`Causality::chain`]). The
//! explanation ends with the strokes, the states and the loops.
//! This module builds text only; it never prints.
//!
//! `mod.rs` holds the explanation's types, its order and the words for
//! nodes, ports and bonds; `steps.rs` tells one step and what it
//! propagated; `notes.rs` the chains behind a conflict, a derivative
//! causality or a loop; `summary.rs` the closing strokes, states and loops.

use crate::causality::{Causality, StoragePort};
use crate::graph::{BondGraph, NodeKind};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{JunctionKind, StrokeEnd};
use std::collections::HashMap;
use std::fmt::Write;

mod notes;
mod steps;
mod summary;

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

    /// The names of `nodes`, as a list (`R1, R2 and C3`).
    fn names(&self, nodes: &[NodeIndex]) -> String {
        let names: Vec<String> = nodes.iter().map(|&n| self.name(n).to_string()).collect();
        list(&names)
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
}
