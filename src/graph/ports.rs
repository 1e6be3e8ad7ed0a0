//! The ports of elements and the checks of the finished graph: two-port
//! directions (TF, GY, multiports), power directions and bond counts.

use super::build::duplicate;
use super::*;
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::syntax::ast;

/// The ports of an element as declared (or implied by its kind).
pub(super) fn element_ports(decl: &ast::ElementDecl, sink: &mut Sink) -> Vec<Port> {
    if decl.kind.is_two_port() {
        if !decl.ports().is_empty() {
            sink.push(
                Diagnostic::error(
                    codes::UNKNOWN_PORT,
                    format!("a {} has the fixed ports `1` and `2`", decl.kind.keyword()),
                )
                .with_primary(decl.ports()[0].span.to(decl.ports()[decl.ports().len() - 1].span), "port list not allowed here")
                .with_help("remove the port list; port 1 is the bond whose power flows in, port 2 the bond whose power flows out"),
            );
        }
        return ["1", "2"]
            .iter()
            .map(|n| Port {
                name: n.to_string(),
                span: decl.name.span,
                bond: None,
            })
            .collect();
    }
    if decl.ports().is_empty() || decl.kind.is_source() {
        if !decl.ports().is_empty() {
            sink.push(
                Diagnostic::error(
                    codes::UNKNOWN_PORT,
                    format!("a {} is a one-port element", decl.kind.keyword()),
                )
                .with_primary(decl.ports()[0].span, "port list not allowed here")
                .with_help("only C, I and R may have several ports; remove the port list"),
            );
        }
        return vec![Port {
            name: String::new(),
            span: decl.name.span,
            bond: None,
        }];
    }
    let mut ports: Vec<Port> = Vec::new();
    for port in decl.ports() {
        if let Some(first) = ports.iter().find(|p| p.name == port.name) {
            duplicate(sink, "port", port, first.span);
            continue;
        }
        ports.push(Port {
            name: port.name.clone(),
            span: port.span,
            bond: None,
        });
    }
    ports
}

/// Decides the ports of TF/GY elements from the power directions: port 1 is
/// the inward bond, port 2 the outward one.
pub(super) fn assign_two_ports(graph: &mut DiGraph<Node, Bond>, sink: &mut Sink) {
    let nodes: Vec<NodeIndex> = graph.node_indices().collect();
    for node in nodes {
        let NodeKind::Element(element) = &graph[node].kind else {
            continue;
        };
        if !element.kind.is_two_port() {
            continue;
        }
        let incoming: Vec<EdgeIndex> = graph
            .edges_directed(node, petgraph::Direction::Incoming)
            .map(|e| petgraph::visit::EdgeRef::id(&e))
            .collect();
        let outgoing: Vec<EdgeIndex> = graph
            .edges_directed(node, petgraph::Direction::Outgoing)
            .map(|e| petgraph::visit::EdgeRef::id(&e))
            .collect();
        if incoming.len() + outgoing.len() != 2 {
            continue; // Reported by the bond count check.
        }
        if incoming.len() != 1 {
            let bonds: Vec<EdgeIndex> = incoming.iter().chain(&outgoing).copied().collect();
            let direction = if incoming.len() == 2 {
                "into"
            } else {
                "out of"
            };
            let kind = element.kind.keyword();
            let name = graph[node].name.clone();
            let first = &graph[bonds[0]];
            let second = &graph[bonds[1]];
            sink.push(
                Diagnostic::error(
                    codes::TWO_PORT_DIRECTION,
                    format!("both bonds of the {kind} `{name}` point {direction} it"),
                )
                .with_primary(graph[node].name_span, format!("{kind} declared here"))
                .with_secondary(first.arrow_span, format!("bond {}", first.name))
                .with_secondary(second.arrow_span, format!("bond {}", second.name))
                .with_note("a transformer or gyrator passes power through: one bond brings it in (port 1), the other takes it out (port 2)")
                .with_help("reverse one of the two bonds"),
            );
            continue;
        }
        let (inward, outward) = (incoming[0], outgoing[0]);
        graph[inward].head_port = 0;
        graph[outward].tail_port = 1;
        if let NodeKind::Element(element) = &mut graph[node].kind {
            element.ports[0].bond = Some(inward);
            element.ports[1].bond = Some(outward);
        }
    }
}

/// Warns when the half-arrow of a one-port C, I or R bond points away from
/// the element: by convention power flows into storage and dissipation, so
/// that stored energy and dissipated power read positive.
pub(super) fn check_power_directions(graph: &DiGraph<Node, Bond>, sink: &mut Sink) {
    for bond in graph.edge_indices() {
        let Some((tail, head)) = graph.edge_endpoints(bond) else {
            continue;
        };
        let NodeKind::Element(element) = &graph[tail].kind else {
            continue;
        };
        let kind = element.kind;
        if element.ports.len() != 1
            || !matches!(
                kind,
                ast::ElementKind::C | ast::ElementKind::I | ast::ElementKind::R
            )
        {
            continue;
        }
        let data = &graph[bond];
        let name = &graph[tail].name;
        let other = &graph[head].name;
        let what = match kind {
            ast::ElementKind::R => "the power it dissipates",
            _ => "the energy it stores",
        };
        sink.push(
            Diagnostic::warning(
                codes::REVERSED_POWER,
                format!("the half-arrow of bond {} points away from the {} `{name}`", data.name, kind.keyword()),
            )
            .with_primary(data.arrow_span, format!("power flows out of `{name}` here"))
            .with_secondary(graph[tail].name_span, format!("the {} `{name}`", kind.keyword()))
            .with_note(format!(
                "by convention the half-arrow of a C, I or R bond points into the element, so that {what} counts as positive"
            ))
            .with_help(reversal_help(graph, head, &data.name, name, other)),
        );
    }
}

/// The fix of a half-arrow that points away from the one-port `name`:
/// reverse the bond, or, when `other` at its head is a one-port C, I or R
/// as well (reversing would only move the warning to it), join the two at
/// a 0-junction with a bond into each.
fn reversal_help(
    graph: &DiGraph<Node, Bond>,
    head: NodeIndex,
    bond: &str,
    name: &str,
    other: &str,
) -> String {
    match &graph[head].kind {
        NodeKind::Element(e)
            if e.ports.len() == 1
                && matches!(
                    e.kind,
                    ast::ElementKind::C | ast::ElementKind::I | ast::ElementKind::R
                ) =>
        {
            let article = if e.kind == ast::ElementKind::C {
                "a"
            } else {
                "an"
            };
            format!(
                "`{other}` is {article} {} as well, so reversing the bond only moves the warning to it: join the two at a 0-junction, with a bond into each: `0 J`, `bond {bond}: J -> {name}`, and a new bond `J -> {other}`",
                e.kind.keyword()
            )
        }
        _ => format!("reverse the bond: `bond {bond}: {other} -> {name}`"),
    }
}

/// Every element port needs one bond; a junction needs some.
pub(super) fn check_bond_counts(
    graph: &mut DiGraph<Node, Bond>,
    incomplete: &foldhash::HashSet<NodeIndex>,
    sink: &mut Sink,
) {
    for node in graph.node_indices() {
        if incomplete.contains(&node) {
            continue;
        }
        let n_bonds = graph
            .edges_directed(node, petgraph::Direction::Incoming)
            .count()
            + graph
                .edges_directed(node, petgraph::Direction::Outgoing)
                .count();
        let data = &graph[node];
        match &data.kind {
            NodeKind::Junction(_) => {
                if n_bonds == 0 {
                    sink.push(
                        Diagnostic::error(
                            codes::BOND_COUNT,
                            format!("junction `{}` is not connected", data.name),
                        )
                        .with_primary(data.name_span, "no bond attaches here")
                        .with_help("connect it with `bond N: ...`, or remove it"),
                    );
                } else if n_bonds == 1 {
                    sink.push(
                        Diagnostic::warning(
                            codes::DANGLING_JUNCTION,
                            format!("junction `{}` has a single bond", data.name),
                        )
                        .with_primary(data.name_span, "only one bond attaches here")
                        .with_note("a junction with one bond forces that bond's flow (0-junction) or effort (1-junction) to zero")
                        .with_help("connect the bonds it was meant to join, or remove it and its bond"),
                    );
                }
            }
            NodeKind::Element(element) => {
                if element.kind.is_two_port() {
                    if n_bonds != 2 {
                        sink.push(
                            Diagnostic::error(
                                codes::BOND_COUNT,
                                format!(
                                    "the {} `{}` has {} bond{}, but needs 2",
                                    element.kind.keyword(),
                                    data.name,
                                    n_bonds,
                                    if n_bonds == 1 { "" } else { "s" }
                                ),
                            )
                            .with_primary(data.name_span, "needs one bond in and one bond out")
                            .with_help("a transformer or gyrator sits between two bonds"),
                        );
                    }
                    continue;
                }
                let missing: Vec<&Port> =
                    element.ports.iter().filter(|p| p.bond.is_none()).collect();
                if missing.is_empty() {
                    continue;
                }
                let message = if element.ports.len() == 1 {
                    format!("element `{}` is not connected", data.name)
                } else {
                    format!(
                        "port{} {} of `{}` {} no bond",
                        if missing.len() == 1 { "" } else { "s" },
                        missing
                            .iter()
                            .map(|p| format!("`{}`", p.name))
                            .collect::<Vec<_>>()
                            .join(", "),
                        data.name,
                        if missing.len() == 1 { "has" } else { "have" }
                    )
                };
                let mut d = Diagnostic::error(codes::BOND_COUNT, message)
                    .with_primary(data.name_span, "declared here");
                if element.ports.len() == 1 {
                    d = d.with_help(format!(
                        "connect it to a junction: `bond N: J -> {}`",
                        data.name
                    ));
                } else {
                    for port in missing {
                        d = d.with_secondary(port.span, "this port has no bond");
                    }
                    d = d.with_help("every port of a multiport takes exactly one bond");
                }
                sink.push(d);
            }
        }
    }
}
