//! A plain-text listing of a bond graph, for `--dump graph` and golden tests.

use super::{BondGraph, Element, ElementLaw, NodeIndex, NodeKind};
use crate::syntax::ast::JunctionKind;
use std::fmt::Write;

/// Lists the nodes and bonds of a graph, one per line, in declaration order:
/// the counts, each node (junctions with their bonds, elements with their
/// ports and laws), each bond with its ends, the tables and the stop
/// conditions.
pub fn dump(graph: &BondGraph) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "model {}", graph.name);
    let (bonds, junctions, elements) = graph.counts();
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
        let line = match &data.kind {
            NodeKind::Junction(kind) => junction(graph, node, *kind),
            NodeKind::Element(element) => format!(
                "element {} {} [{}] {}",
                element.kind.keyword(),
                data.name,
                ports(graph, element),
                law(element)
            ),
        };
        let _ = writeln!(out, "{line}");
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

/// `n word`, with an `s` unless `n` is 1.
fn plural(n: usize, word: &str) -> String {
    format!("{n} {word}{}", if n == 1 { "" } else { "s" })
}

/// `junction 0 name [b1:in, b2:out]`: a junction and its bonds, each
/// inward or outward.
fn junction(graph: &BondGraph, node: NodeIndex, kind: JunctionKind) -> String {
    let digit = if kind == JunctionKind::Zero { 0 } else { 1 };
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
    format!(
        "junction {digit} {} [{}]",
        graph.graph[node].name,
        bonds.join(", ")
    )
}

/// An element's ports and their bonds: `bond b1` for a port without a
/// name, `p: bond b1` otherwise, `-` for a port without a bond.
fn ports(graph: &BondGraph, element: &Element) -> String {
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
    ports.join(", ")
}

/// What an element's law is: a source of effort or flow, linear, a
/// transformer or gyrator, or the port variables its laws give (`der(q)`
/// for a rate, prefixed by the port's name on a multiport) `by law`.
fn law(element: &Element) -> String {
    match &element.law {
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
    }
}
