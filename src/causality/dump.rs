//! Plain-text listings of a causality assignment: `--dump causality` and the summary.

use super::{Causality, Rule};
use crate::graph::BondGraph;
use crate::syntax::ast::{PortVariable, StrokeEnd};
use std::fmt::Write;

/// The name of a storage port's state: `C3.e`, `C14.q`, `F.a.q`.
pub fn state_name(
    graph: &BondGraph,
    node: crate::graph::NodeIndex,
    port: usize,
    var: PortVariable,
) -> String {
    format!("{}.{}", graph.port_label(node, port), var.letter())
}

/// Lists every bond with its stroke, the storage causality and the steps.
pub fn dump(graph: &BondGraph, causality: &Causality) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "bonds:");
    for bond in graph.bonds() {
        let (tail, head) = graph.ends(bond);
        let arrow = match causality.strokes[bond.index()] {
            Some(StrokeEnd::Tail) => "|->",
            Some(StrokeEnd::Head) => "->|",
            None => "->",
        };
        let receiver = match causality.strokes[bond.index()] {
            Some(StrokeEnd::Tail) => graph[tail].name.as_ref(),
            Some(StrokeEnd::Head) => graph[head].name.as_ref(),
            None => "?",
        };
        let _ = writeln!(
            out,
            "  {:>4}: {} {} {}   effort into {}",
            graph[bond].name,
            graph.port_label(tail, graph.port_of(tail, bond)),
            arrow,
            graph.port_label(head, graph.port_of(head, bond)),
            receiver
        );
    }
    let _ = writeln!(out, "storage:");
    for storage in &causality.storage {
        let label = graph.port_label(storage.node, storage.port);
        match storage.state {
            Some(var) => {
                let _ = writeln!(
                    out,
                    "  {label}: integral, state {}",
                    state_name(graph, storage.node, storage.port, var)
                );
            }
            None => {
                let _ = writeln!(out, "  {label}: derivative");
            }
        }
    }
    let _ = writeln!(out, "steps:");
    for (i, step) in causality.steps.iter().enumerate() {
        let rule = match step.rule {
            Rule::Source => "source",
            Rule::FixedPort => "fixed port",
            Rule::IntegralStorage => "integral storage",
            Rule::FreeResistor => "free resistor",
            Rule::Arbitrary => "arbitrary",
            Rule::Propagation => "propagation",
        };
        let bonds: Vec<&str> = step.bonds.iter().map(|&b| &*graph[b].name).collect();
        let parent = step
            .parent
            .map_or(String::new(), |p| format!(" (from step {})", p + 1));
        let conflict = if step.conflict { " CONFLICT" } else { "" };
        let _ = writeln!(
            out,
            "  {:>3}. {rule} at {}: bonds {}{parent}{conflict}",
            i + 1,
            graph[step.node].name,
            bonds.join(", ")
        );
    }
    if !causality.loops.is_empty() {
        let _ = writeln!(out, "algebraic loops:");
        for found in &causality.loops {
            let bonds: Vec<&str> = found.bonds.iter().map(|&b| &*graph[b].name).collect();
            let _ = writeln!(out, "  bonds {}", bonds.join(", "));
        }
    }
    out
}
