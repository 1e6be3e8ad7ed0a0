//! A plain-text listing of a bond graph, for `--dump graph` and golden tests.

use super::{BondGraph, ElementLaw, NodeKind};
use crate::syntax::ast::JunctionKind;
use std::fmt::Write;

/// Lists the nodes and bonds of a graph, one per line, in declaration order.
pub fn dump(graph: &BondGraph) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "model {}", graph.name);
    let (bonds, junctions, elements) = graph.counts();
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    let _ = writeln!(
        out,
        "{}, {}, {}, {}, {}",
        plural(bonds, "bond"),
        plural(junctions, "junction"),
        plural(elements, "element"),
        plural(graph.params.len(), "parameter"),
        plural(graph.signals.len(), "signal")
    );
    for node in graph.graph.node_indices() {
        let data = &graph.graph[node];
        match &data.kind {
            NodeKind::Junction(kind) => {
                let digit = if *kind == JunctionKind::Zero { 0 } else { 1 };
                let bonds: Vec<String> = graph
                    .bonds_at(node)
                    .iter()
                    .map(|&b| {
                        let arrow = if graph.is_inward(node, b) {
                            "in"
                        } else {
                            "out"
                        };
                        format!("{}:{}", graph.graph[b].name, arrow)
                    })
                    .collect();
                let _ = writeln!(out, "junction {digit} {} [{}]", data.name, bonds.join(", "));
            }
            NodeKind::Element(element) => {
                let ports: Vec<String> = element
                    .ports
                    .iter()
                    .map(|p| {
                        let bond = p
                            .bond
                            .map_or("-".to_string(), |b| graph.graph[b].name.to_string());
                        if p.name.is_empty() {
                            format!("bond {bond}")
                        } else {
                            format!("{}: bond {bond}", p.name)
                        }
                    })
                    .collect();
                let law = match &element.law {
                    ElementLaw::Source { var, .. } => format!(
                        "source of {}",
                        if var.letter() == "e" {
                            "effort"
                        } else {
                            "flow"
                        }
                    ),
                    ElementLaw::LinearR { .. } => "linear".to_string(),
                    ElementLaw::LinearC { .. } => "linear".to_string(),
                    ElementLaw::LinearI { .. } => "linear".to_string(),
                    ElementLaw::Transformer { .. } => "transformer".to_string(),
                    ElementLaw::Gyrator { .. } => "gyrator".to_string(),
                    ElementLaw::PortLaws(laws) => {
                        laws.iter()
                            .map(|l| {
                                let port = &element.ports[l.port].name;
                                let prefix = if port.is_empty() {
                                    String::new()
                                } else {
                                    format!("{port}.")
                                };
                                if l.rate {
                                    format!("der({prefix}{})", l.target.letter())
                                } else {
                                    format!("{prefix}{}", l.target.letter())
                                }
                            })
                            .collect::<Vec<_>>()
                            .join(", ")
                            + " by law"
                    }
                };
                let _ = writeln!(
                    out,
                    "element {} {} [{}] {}",
                    element.kind.keyword(),
                    data.name,
                    ports.join(", "),
                    law
                );
            }
        }
    }
    for bond in graph.graph.edge_indices() {
        let (tail, head) = graph.graph.edge_endpoints(bond).expect("bond exists");
        let _ = writeln!(
            out,
            "bond {}: {} -> {}",
            graph.graph[bond].name,
            graph.port_label(tail, graph.port_of(tail, bond)),
            graph.port_label(head, graph.port_of(head, bond))
        );
    }
    for table in &graph.tables {
        let (first, last) = (table.x[0], table.x[table.x.len() - 1]);
        let _ = writeln!(
            out,
            "table {} {}, {} points from {first} to {last} ({})",
            table.name,
            table.method.keyword(),
            table.x.len(),
            table.origin
        );
    }
    if !graph.stops.is_empty() {
        let _ = writeln!(out, "{}", plural(graph.stops.len(), "stop condition"));
    }
    out
}
