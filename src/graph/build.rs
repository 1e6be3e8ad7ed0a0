//! Building the [`BondGraph`] from the AST: namespaces, nodes, bonds, laws.
//!
//! The builder reports every problem it finds into the sink and keeps going
//! with what it could resolve, so one run lists every error of the stage.

use super::expr::{eval_constant, EvalError, Expr, ExprKind, ParamId, SignalId};
use super::resolve::{suggest, Context, Names, Resolver, ValueDef};
use super::*;
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::syntax::ast::{self, Item};
use std::collections::HashMap;

/// Resolves a parsed model into a bond graph, reporting into `sink`.
pub fn build(model: &ast::Model, sink: &mut Sink) -> BondGraph {
    Builder::default().run(model, sink)
}

#[derive(Default)]
struct Builder {
    values: HashMap<String, ValueDef>,
    value_spans: HashMap<ValueDef, Span>,
    nodes: HashMap<String, NodeIndex>,
    bonds: HashMap<String, EdgeIndex>,
}

fn duplicate(sink: &mut Sink, what: &str, name: &ast::Ident, first: Span) {
    sink.push(
        Diagnostic::error(
            codes::DUPLICATE_NAME,
            format!("the {what} `{}` is defined twice", name.name),
        )
        .with_primary(name.span, "defined again here")
        .with_secondary(first, "first defined here")
        .with_help("rename one of them"),
    );
}

impl Builder {
    fn run(mut self, model: &ast::Model, sink: &mut Sink) -> BondGraph {
        let mut graph = DiGraph::<Node, Bond>::new();
        let mut name = String::from("model");
        let mut description = None;
        let mut params_ast = Vec::new();
        let mut signals_ast = Vec::new();
        let mut functions: Vec<ast::FnDecl> = Vec::new();
        let mut element_decls = Vec::new();
        let mut bond_decls = Vec::new();
        let mut outputs_ast = Vec::new();
        let mut inits_ast = Vec::new();
        let mut sims = Vec::new();
        let mut model_span: Option<Span> = None;

        // Pass 1: namespaces and nodes.
        for item in &model.items {
            match item {
                Item::Model(decl) => {
                    if let Some(first) = model_span {
                        sink.push(
                            Diagnostic::error(codes::DUPLICATE_NAME, "the model is named twice")
                                .with_primary(decl.span, "second `model` statement")
                                .with_secondary(first, "first named here"),
                        );
                    }
                    model_span = Some(decl.span);
                    name = decl.name.name.clone();
                    description = decl.description.clone();
                }
                Item::Param(decl) => {
                    let def = ValueDef::Param(ParamId(params_ast.len()));
                    if self.declare_value(sink, "parameter", &decl.name, def) {
                        params_ast.push(decl);
                    }
                }
                Item::Let(decl) => {
                    let def = ValueDef::Signal(SignalId(signals_ast.len()));
                    if self.declare_value(sink, "signal", &decl.name, def) {
                        signals_ast.push(decl);
                    }
                }
                Item::Function(decl) => {
                    let def = ValueDef::Function(functions.len());
                    if self.declare_value(sink, "function", &decl.name, def) {
                        functions.push(decl.clone());
                    }
                }
                Item::Junction(decl) => {
                    if let Some(&first) = self.nodes.get(&decl.name.name) {
                        duplicate(sink, "node", &decl.name, graph[first].name_span);
                        continue;
                    }
                    let index = graph.add_node(Node {
                        name: decl.name.name.clone(),
                        name_span: decl.name.span,
                        span: decl.span,
                        description: decl.description.clone(),
                        kind: NodeKind::Junction(decl.kind),
                    });
                    self.nodes.insert(decl.name.name.clone(), index);
                }
                Item::Element(decl) => {
                    if let Some(&first) = self.nodes.get(&decl.name.name) {
                        duplicate(sink, "node", &decl.name, graph[first].name_span);
                        continue;
                    }
                    let ports = element_ports(decl, sink);
                    let index = graph.add_node(Node {
                        name: decl.name.name.clone(),
                        name_span: decl.name.span,
                        span: decl.span,
                        description: decl.description.clone(),
                        kind: NodeKind::Element(Element {
                            kind: decl.kind,
                            ports,
                            law: ElementLaw::LinearR {
                                r: Expr {
                                    kind: ExprKind::Number(f64::NAN),
                                    span: decl.span,
                                },
                            },
                        }),
                    });
                    self.nodes.insert(decl.name.name.clone(), index);
                    element_decls.push((index, decl));
                }
                Item::Bond(decl) => bond_decls.push(decl),
                Item::Init(decl) => inits_ast.push(decl),
                Item::Output(decl) => outputs_ast.push(decl),
                Item::Sim(decl) => sims.push(decl),
                Item::Submodel(decl) => sink.push(
                    Diagnostic::error(codes::UNSUPPORTED, "submodels are not supported yet")
                        .with_primary(decl.name.span, "submodel declared here")
                        .with_note("the grammar reserves `submodel` and `use` for reusable fragments; this version of bgc does not expand them")
                        .with_help("write the fragment's junctions, elements and bonds into the model itself, with a name prefix per instance"),
                ),
                Item::Use(decl) => sink.push(
                    Diagnostic::error(codes::UNSUPPORTED, "submodel instances are not supported yet")
                        .with_primary(decl.span, "instance declared here")
                        .with_help("write the fragment's junctions, elements and bonds into the model itself"),
                ),
            }
        }

        // Pass 2: bonds.
        let incomplete = self.add_bonds(&mut graph, &bond_decls, sink);
        check_bond_counts(&mut graph, &incomplete, sink);
        check_power_directions(&graph, sink);

        // Pass 3: expressions.
        let values = std::mem::take(&mut self.values);
        let nodes = std::mem::take(&mut self.nodes);
        let bonds = std::mem::take(&mut self.bonds);
        let graph_for_names = graph.clone();
        let mut resolver = Resolver::new(
            Names {
                values: &values,
                nodes: &nodes,
                bonds: &bonds,
                graph: &graph_for_names,
                functions: &functions,
            },
            sink,
        );

        let mut params = Vec::new();
        let mut param_deps = Vec::new();
        for decl in &params_ast {
            resolver.what = "a parameter";
            resolver.param_deps.clear();
            let value = resolver.resolve(&decl.value, Context::Constant);
            param_deps.push(
                std::mem::take(&mut resolver.param_deps)
                    .into_iter()
                    .map(|p| p.0)
                    .collect::<Vec<_>>(),
            );
            params.push(Param {
                name: decl.name.name.clone(),
                span: decl.name.span,
                value,
                unit: decl.unit.clone(),
                description: decl.description.clone(),
            });
        }
        let param_spans: Vec<Span> = params.iter().map(|p| p.span).collect();
        let param_names: Vec<String> = params.iter().map(|p| p.name.clone()).collect();
        let param_order = order_definitions(
            &param_deps,
            &param_names,
            &param_spans,
            "parameter",
            resolver.sink,
        )
        .into_iter()
        .map(ParamId)
        .collect();

        let mut signals = Vec::new();
        let mut signal_deps = Vec::new();
        for decl in &signals_ast {
            resolver.what = "a signal";
            resolver.signal_deps.clear();
            let value = resolver.resolve(&decl.value, Context::Signal);
            signal_deps.push(
                std::mem::take(&mut resolver.signal_deps)
                    .into_iter()
                    .map(|s| s.0)
                    .collect::<Vec<_>>(),
            );
            signals.push(Signal {
                name: decl.name.name.clone(),
                span: decl.name.span,
                value,
                unit: decl.unit.clone(),
                description: decl.description.clone(),
            });
        }
        let signal_spans: Vec<Span> = signals.iter().map(|s| s.span).collect();
        let signal_names: Vec<String> = signals.iter().map(|s| s.name.clone()).collect();
        let signal_order = order_definitions(
            &signal_deps,
            &signal_names,
            &signal_spans,
            "signal",
            resolver.sink,
        )
        .into_iter()
        .map(SignalId)
        .collect();

        for (index, decl) in &element_decls {
            let law = super::laws::resolve_law(&mut resolver, &graph_for_names, *index, decl);
            if let NodeKind::Element(element) = &mut graph[*index].kind {
                element.law = law;
            }
        }

        let mut outputs: Vec<Output> = Vec::new();
        for decl in &outputs_ast {
            if let Some(first) = outputs.iter().find(|o| o.name == decl.name.name) {
                duplicate(resolver.sink, "output", &decl.name, first.span);
                continue;
            }
            resolver.what = "an output";
            let value = resolver.resolve(&decl.value, Context::Signal);
            outputs.push(Output {
                name: decl.name.name.clone(),
                span: decl.name.span,
                value,
                unit: decl.unit.clone(),
                description: decl.description.clone(),
            });
        }

        let inits = resolve_inits(&mut resolver, &graph, &nodes, &inits_ast);
        let settings = resolve_settings(&mut resolver, &sims);

        // Unused definitions.
        let used = std::mem::take(&mut resolver.used);
        let sink = resolver.sink;
        for (name, def) in &values {
            if !used.contains(def) {
                let what = match def {
                    ValueDef::Param(_) => "parameter",
                    ValueDef::Signal(_) => "signal",
                    ValueDef::Function(_) => "function",
                };
                let span = self.value_spans[def];
                sink.push(
                    Diagnostic::warning(
                        codes::UNUSED,
                        format!("the {what} `{name}` is never used"),
                    )
                    .with_primary(span, "defined here")
                    .with_help("remove it, or use it in a law, a signal or an output"),
                );
            }
        }

        let bond_graph = BondGraph {
            name,
            description,
            graph,
            params,
            param_order,
            signals,
            signal_order,
            outputs,
            inits,
            settings,
        };
        check_param_values(&bond_graph, sink);
        bond_graph
    }

    fn declare_value(
        &mut self,
        sink: &mut Sink,
        what: &str,
        name: &ast::Ident,
        def: ValueDef,
    ) -> bool {
        if matches!(name.name.as_str(), "t" | "pi") {
            sink.push(
                Diagnostic::error(
                    codes::DUPLICATE_NAME,
                    format!("`{}` is a built-in name and cannot be redefined", name.name),
                )
                .with_primary(name.span, "redefines a built-in")
                .with_note("`t` is the simulation time and `pi` is 3.14159...")
                .with_help("choose another name"),
            );
            return false;
        }
        if let Some(first) = self.values.get(&name.name) {
            duplicate(sink, what, name, self.value_spans[first]);
            return false;
        }
        self.values.insert(name.name.clone(), def);
        self.value_spans.insert(def, name.span);
        true
    }

    fn add_bonds(
        &mut self,
        graph: &mut DiGraph<Node, Bond>,
        decls: &[&ast::BondDecl],
        sink: &mut Sink,
    ) -> std::collections::HashSet<NodeIndex> {
        // (node, port) -> the bond that took it.
        let mut taken: HashMap<(NodeIndex, usize), Span> = HashMap::new();
        for decl in decls {
            if let Some(&first) = self.bonds.get(&decl.id.name) {
                sink.push(
                    Diagnostic::error(
                        codes::BAD_BOND,
                        format!("bond {} is declared twice", decl.id.name),
                    )
                    .with_primary(decl.id.span, "declared again here")
                    .with_secondary(graph[first].name_span, "first declared here")
                    .with_help("give every bond its own number or name"),
                );
                continue;
            }
            let tail = self.endpoint(graph, &decl.tail, sink);
            let head = self.endpoint(graph, &decl.head, sink);
            let (Some((tail, tail_port)), Some((head, head_port))) = (tail, head) else {
                continue;
            };
            if tail == head {
                sink.push(
                    Diagnostic::error(
                        codes::BAD_BOND,
                        format!(
                            "bond {} connects `{}` to itself",
                            decl.id.name, graph[tail].name
                        ),
                    )
                    .with_primary(decl.head.span, "the same node as the tail")
                    .with_help("a bond joins two different junctions or elements"),
                );
                continue;
            }
            let mut ok = true;
            for (node, port, endpoint) in
                [(tail, tail_port, &decl.tail), (head, head_port, &decl.head)]
            {
                let NodeKind::Element(element) = &graph[node].kind else {
                    continue;
                };
                let Some(port) = port else { continue };
                if let Some(&first) = taken.get(&(node, port)) {
                    let label = if element.ports.len() > 1 {
                        format!(
                            "port `{}` of `{}`",
                            element.ports[port].name, graph[node].name
                        )
                    } else {
                        format!("`{}`", graph[node].name)
                    };
                    sink.push(
                        Diagnostic::error(
                            codes::PORT_REUSED,
                            format!("{label} is connected by two bonds"),
                        )
                        .with_primary(endpoint.span, "second bond on this port")
                        .with_secondary(first, "first bond on this port")
                        .with_help(if element.ports.len() > 1 {
                            "each port takes exactly one bond; connect the other bond to another port or put a junction in between"
                        } else {
                            "a one-port element takes exactly one bond; put a junction in between to share it"
                        }),
                    );
                    ok = false;
                } else {
                    taken.insert((node, port), endpoint.span);
                }
            }
            if !ok {
                continue;
            }
            let bond = graph.add_edge(
                tail,
                head,
                Bond {
                    name: decl.id.name.clone(),
                    name_span: decl.id.span,
                    span: decl.span,
                    tail_port: tail_port.unwrap_or(usize::MAX),
                    head_port: head_port.unwrap_or(usize::MAX),
                    stroke: decl.stroke,
                    arrow_span: decl.arrow_span,
                    tail_span: decl.tail.span,
                    head_span: decl.head.span,
                    description: decl.description.clone(),
                },
            );
            for (node, port) in [(tail, tail_port), (head, head_port)] {
                if let (NodeKind::Element(element), Some(port)) = (&mut graph[node].kind, port) {
                    element.ports[port].bond = Some(bond);
                }
            }
            self.bonds.insert(decl.id.name.clone(), bond);
        }
        assign_two_ports(graph, sink);
        // The nodes at the ends of bonds that were reported and left out:
        // their bond counts would only repeat that error.
        let mut incomplete = std::collections::HashSet::new();
        for decl in decls {
            let added = self
                .bonds
                .get(&decl.id.name)
                .is_some_and(|&bond| graph[bond].span == decl.span);
            if !added {
                for end in [&decl.tail, &decl.head] {
                    if let Some(&node) = self.nodes.get(&end.node.name) {
                        incomplete.insert(node);
                    }
                }
            }
        }
        incomplete
    }

    /// Resolves a bond end: the node, and the port if it is decided already
    /// (`None` for junctions and for TF/GY ports left to the power direction).
    fn endpoint(
        &self,
        graph: &DiGraph<Node, Bond>,
        endpoint: &ast::Endpoint,
        sink: &mut Sink,
    ) -> Option<(NodeIndex, Option<usize>)> {
        let Some(&node) = self.nodes.get(&endpoint.node.name) else {
            let mut d = Diagnostic::error(
                codes::MISSING_NODE,
                format!("there is no junction or element `{}`", endpoint.node.name),
            )
            .with_primary(endpoint.node.span, "not declared");
            if let Some(s) = suggest(&endpoint.node.name, self.nodes.keys()) {
                d = d.with_help(format!("did you mean `{s}`?"));
            } else {
                d = d.with_help(format!(
                    "declare it first, e.g. `0 {}` for a junction or `R {} = 1` for an element",
                    endpoint.node.name, endpoint.node.name
                ));
            }
            sink.push(d);
            return None;
        };
        match (&graph[node].kind, &endpoint.port) {
            (NodeKind::Junction(_), None) => Some((node, None)),
            (NodeKind::Junction(_), Some(port)) => {
                sink.push(
                    Diagnostic::error(
                        codes::UNKNOWN_PORT,
                        format!("junction `{}` has no named ports", endpoint.node.name),
                    )
                    .with_primary(
                        port.span,
                        "a junction takes any number of bonds without ports",
                    )
                    .with_help(format!("write `{}` alone", endpoint.node.name)),
                );
                None
            }
            (NodeKind::Element(element), port) => {
                let names: Vec<String> = element.ports.iter().map(|p| p.name.clone()).collect();
                match port {
                    None if element.ports.len() == 1 => Some((node, Some(0))),
                    None if element.kind.is_two_port() => Some((node, None)),
                    None => {
                        sink.push(
                            Diagnostic::error(
                                codes::UNKNOWN_PORT,
                                format!(
                                    "`{}` is a multiport: the bond must name a port",
                                    endpoint.node.name
                                ),
                            )
                            .with_primary(endpoint.span, "which port?")
                            .with_help(format!(
                                "write one of {}",
                                names
                                    .iter()
                                    .map(|n| format!("`{}.{}`", endpoint.node.name, n))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            )),
                        );
                        None
                    }
                    Some(port) if element.kind.is_two_port() => {
                        sink.push(
                            Diagnostic::error(
                                codes::UNKNOWN_PORT,
                                format!("the ports of the {} `{}` are not named on bonds", element.kind.keyword(), endpoint.node.name),
                            )
                            .with_primary(port.span, "port given here")
                            .with_note("port 1 is the bond whose power flows in, port 2 the bond whose power flows out")
                            .with_help(format!("write `{}` alone and orient the bonds", endpoint.node.name)),
                        );
                        None
                    }
                    Some(port) => match names.iter().position(|n| *n == port.name) {
                        Some(index) if element.ports.len() > 1 => Some((node, Some(index))),
                        _ => {
                            let help = if element.ports.len() == 1 {
                                format!(
                                    "`{}` is a one-port element: write `{}` alone",
                                    endpoint.node.name, endpoint.node.name
                                )
                            } else {
                                format!(
                                    "the ports of `{}` are {}",
                                    endpoint.node.name,
                                    names
                                        .iter()
                                        .map(|n| format!("`{n}`"))
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                )
                            };
                            sink.push(
                                Diagnostic::error(
                                    codes::UNKNOWN_PORT,
                                    format!("`{}` has no port `{}`", endpoint.node.name, port.name),
                                )
                                .with_primary(port.span, "no such port")
                                .with_help(help),
                            );
                            None
                        }
                    },
                }
            }
        }
    }
}

/// The ports of an element as declared (or implied by its kind).
fn element_ports(decl: &ast::ElementDecl, sink: &mut Sink) -> Vec<Port> {
    if decl.kind.is_two_port() {
        if !decl.ports.is_empty() {
            sink.push(
                Diagnostic::error(
                    codes::UNKNOWN_PORT,
                    format!("a {} has the fixed ports `1` and `2`", decl.kind.keyword()),
                )
                .with_primary(decl.ports[0].span.to(decl.ports[decl.ports.len() - 1].span), "port list not allowed here")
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
    if decl.ports.is_empty() || decl.kind.is_source() {
        if !decl.ports.is_empty() {
            sink.push(
                Diagnostic::error(
                    codes::UNKNOWN_PORT,
                    format!("a {} is a one-port element", decl.kind.keyword()),
                )
                .with_primary(decl.ports[0].span, "port list not allowed here")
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
    for port in &decl.ports {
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
fn assign_two_ports(graph: &mut DiGraph<Node, Bond>, sink: &mut Sink) {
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
fn check_power_directions(graph: &DiGraph<Node, Bond>, sink: &mut Sink) {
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
            .with_help(format!("reverse the bond: `bond {}: {other} -> {name}`", data.name)),
        );
    }
}

/// Every element port needs one bond; a junction needs some.
fn check_bond_counts(
    graph: &mut DiGraph<Node, Bond>,
    incomplete: &std::collections::HashSet<NodeIndex>,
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

/// Orders definitions so that each follows those it uses; reports cycles.
fn order_definitions(
    deps: &[Vec<usize>],
    names: &[String],
    spans: &[Span],
    what: &str,
    sink: &mut Sink,
) -> Vec<usize> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Active,
        Done,
    }
    let n = deps.len();
    let mut marks = vec![Mark::New; n];
    let mut order = Vec::with_capacity(n);
    let mut reported = vec![false; n];
    for root in 0..n {
        if marks[root] != Mark::New {
            continue;
        }
        // Iterative depth-first search; `stack` holds (node, next dependency).
        let mut stack = vec![(root, 0usize)];
        marks[root] = Mark::Active;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            if *next < deps[node].len() {
                let dep = deps[node][*next];
                *next += 1;
                match marks[dep] {
                    Mark::New => {
                        marks[dep] = Mark::Active;
                        stack.push((dep, 0));
                    }
                    Mark::Active => {
                        let start = stack.iter().position(|(s, _)| *s == dep).unwrap_or(0);
                        let cycle: Vec<usize> = stack[start..].iter().map(|(s, _)| *s).collect();
                        if cycle.iter().all(|&c| !reported[c]) {
                            for &c in &cycle {
                                reported[c] = true;
                            }
                            let chain: Vec<String> = cycle
                                .iter()
                                .chain(std::iter::once(&dep))
                                .map(|&c| format!("`{}`", names[c]))
                                .collect();
                            let mut d = Diagnostic::error(
                                codes::DEFINITION_CYCLE,
                                format!(
                                    "the {what} `{}` is defined in terms of itself",
                                    names[dep]
                                ),
                            )
                            .with_primary(spans[dep], "part of a cycle")
                            .with_note(format!("the cycle: {}", chain.join(" uses ")));
                            for &c in cycle.iter().skip(1) {
                                d = d.with_secondary(spans[c], "also in the cycle");
                            }
                            sink.push(d.with_help(
                                "give one of them a value that does not depend on the others",
                            ));
                        }
                    }
                    Mark::Done => {}
                }
            } else {
                marks[node] = Mark::Done;
                order.push(node);
                stack.pop();
            }
        }
    }
    order
}

fn resolve_inits(
    resolver: &mut Resolver,
    graph: &DiGraph<Node, Bond>,
    nodes: &HashMap<String, NodeIndex>,
    decls: &[&ast::InitDecl],
) -> Vec<Init> {
    let mut inits: Vec<Init> = Vec::new();
    for decl in decls {
        resolver.what = "an initial value";
        let value = resolver.resolve(&decl.value, Context::Constant);
        let segments = &decl.target.segments;
        let target_span = decl.target.span;
        let Some(&node) = nodes.get(&segments[0].name) else {
            let mut d = Diagnostic::error(
                codes::BAD_INIT,
                format!("there is no storage element `{}`", segments[0].name),
            )
            .with_primary(segments[0].span, "not declared");
            if let Some(s) = suggest(&segments[0].name, nodes.keys()) {
                d = d.with_help(format!("did you mean `{s}`?"));
            }
            resolver.sink.push(d);
            continue;
        };
        let element = match &graph[node].kind {
            NodeKind::Element(e) if e.kind.is_storage() => e,
            _ => {
                resolver.sink.push(
                    Diagnostic::error(
                        codes::BAD_INIT,
                        format!("`{}` is not a storage element", segments[0].name),
                    )
                    .with_primary(target_span, "has no state")
                    .with_note("only C and I elements carry states")
                    .with_help("give the initial value to a C (`init C1.q = ...`) or an I (`init I1.p = ...`)"),
                );
                continue;
            }
        };
        let (port, letter) = match segments.len() {
            2 if element.ports.len() == 1 => (Some(0), &segments[1]),
            3 => (
                element
                    .ports
                    .iter()
                    .position(|p| p.name == segments[1].name),
                &segments[2],
            ),
            _ => (None, &segments[segments.len() - 1]),
        };
        let var = PortVariable::from_letter(&letter.name);
        let allowed = port.map_or(Vec::new(), |port| init_variables(element, port));
        let (Some(port), Some(var)) = (port, var.filter(|v| allowed.contains(v))) else {
            let first =
                allowed
                    .first()
                    .copied()
                    .unwrap_or(if element.kind == ast::ElementKind::C {
                        PortVariable::Displacement
                    } else {
                        PortVariable::Momentum
                    });
            let state = first.letter();
            let prefix = if element.ports.len() == 1 {
                segments[0].name.clone()
            } else {
                format!("{}.{}", segments[0].name, element.ports[0].name)
            };
            resolver.sink.push(
                Diagnostic::error(
                    codes::BAD_INIT,
                    format!("`{}` is not a state variable", decl.target.text()),
                )
                .with_primary(target_span, "not a state")
                .with_help(if allowed.len() > 1 {
                    format!(
                        "write `init {prefix}.{state} = ...` (or `{prefix}.{}` for this linear element)",
                        allowed[1].letter()
                    )
                } else {
                    format!("the state of this element is `{prefix}.{state}`: write `init {prefix}.{state} = ...`")
                }),
            );
            continue;
        };
        if let Some(first) = inits.iter().find(|i| i.node == node && i.port == port) {
            resolver.sink.push(
                Diagnostic::error(
                    codes::BAD_INIT,
                    format!("`{}` is initialised twice", decl.target.text()),
                )
                .with_primary(decl.span, "second initial value")
                .with_secondary(first.span, "first initial value"),
            );
            continue;
        }
        inits.push(Init {
            node,
            port,
            var,
            value,
            span: decl.span,
        });
    }
    inits
}

/// The variables an `init` may set on a storage port: the state of its law's
/// form, and for a linear element also the co-energy variable (q = C e, p = I f).
fn init_variables(element: &Element, port: usize) -> Vec<PortVariable> {
    use PortVariable::*;
    match &element.law {
        ElementLaw::LinearC { .. } => vec![Displacement, Effort],
        ElementLaw::LinearI { .. } => vec![Momentum, Flow],
        ElementLaw::PortLaws(laws) => {
            let rate = laws.iter().find(|l| l.port == port).is_some_and(|l| l.rate);
            match (element.kind, rate) {
                (ast::ElementKind::C, false) => vec![Displacement],
                (ast::ElementKind::C, true) => vec![Effort],
                (_, false) => vec![Momentum],
                (_, true) => vec![Flow],
            }
        }
        _ => Vec::new(),
    }
}

fn resolve_settings(resolver: &mut Resolver, sims: &[&ast::SimDecl]) -> Settings {
    let mut settings = Settings::default();
    let mut seen: HashMap<String, Span> = HashMap::new();
    for sim in sims {
        for setting in &sim.settings {
            let key = setting.key.text();
            if let Some(&first) = seen.get(&key) {
                resolver.sink.push(
                    Diagnostic::error(
                        codes::BAD_SETTING,
                        format!("the setting `{key}` is given twice"),
                    )
                    .with_primary(setting.key.span, "given again here")
                    .with_secondary(first, "first given here"),
                );
                continue;
            }
            seen.insert(key.clone(), setting.key.span);
            if key == "solver" {
                let name = match &setting.value.kind {
                    ast::ExprKind::Path(p) if p.segments.len() == 1 => {
                        Some(p.segments[0].name.clone())
                    }
                    _ => None,
                };
                match name.as_deref().and_then(SolverChoice::from_name) {
                    Some(choice) => settings.solver = Some((choice, setting.value.span)),
                    None => {
                        let names: Vec<&str> = SolverChoice::ALL.iter().map(|(_, n)| *n).collect();
                        resolver.sink.push(
                            Diagnostic::error(codes::BAD_SETTING, "unknown solver")
                                .with_primary(setting.value.span, "not a solver of bgc")
                                .with_help(format!("choose one of {}", names.join(", "))),
                        );
                    }
                }
                continue;
            }
            resolver.what = "a simulation setting";
            let value = resolver.resolve(&setting.value, Context::Constant);
            let slot = match key.as_str() {
                "t_end" => &mut settings.t_end,
                "dt" => &mut settings.dt,
                "rtol" => &mut settings.rtol,
                "atol" => &mut settings.atol,
                "max_step" => &mut settings.max_step,
                _ => {
                    resolver.sink.push(
                        Diagnostic::error(
                            codes::BAD_SETTING,
                            format!("unknown simulation setting `{key}`"),
                        )
                        .with_primary(setting.key.span, "not a setting")
                        .with_help("the settings are t_end, dt, rtol, atol, max_step and solver"),
                    );
                    continue;
                }
            };
            *slot = Some(value);
        }
    }
    settings
}

/// Evaluates the parameters and settings once with their own values, to
/// report division by zero and values that are not finite.
fn check_param_values(graph: &BondGraph, sink: &mut Sink) {
    let mut values = vec![f64::NAN; graph.params.len()];
    for &id in &graph.param_order {
        let param = &graph.params[id.0];
        match eval_constant(&param.value, &values) {
            Ok(v) if v.is_finite() => values[id.0] = v,
            Ok(v) => {
                if !expression_has_nan_literal(&param.value)
                    && param_inputs_finite(&param.value, &values)
                {
                    sink.push(
                        Diagnostic::error(
                            codes::NON_FINITE_PARAMETER,
                            format!("the parameter `{}` evaluates to {}", param.name, v),
                        )
                        .with_primary(param.value.span, "not a finite number")
                        .with_help("check for the square root or logarithm of a negative number, or an overflow"),
                    );
                }
                values[id.0] = v;
            }
            Err(EvalError::DivisionByZero(span)) => {
                sink.push(
                    Diagnostic::error(
                        codes::DIVISION_BY_ZERO,
                        format!("the parameter `{}` divides by zero", param.name),
                    )
                    .with_primary(span, "this is zero")
                    .with_secondary(param.span, "in this parameter"),
                );
                values[id.0] = f64::NAN;
            }
            Err(EvalError::NotConstant(_)) => values[id.0] = f64::NAN,
        }
    }
    let settings = [
        ("t_end", &graph.settings.t_end),
        ("dt", &graph.settings.dt),
        ("rtol", &graph.settings.rtol),
        ("atol", &graph.settings.atol),
        ("max_step", &graph.settings.max_step),
    ];
    for (key, setting) in settings {
        let Some(expr) = setting else { continue };
        match eval_constant(expr, &values) {
            Ok(v) if v.is_finite() && v > 0.0 => {}
            Ok(v)
                if v.is_nan()
                    && (!param_inputs_finite(expr, &values)
                        || expression_has_nan_literal(expr)) => {}
            Ok(v) => sink.push(
                Diagnostic::error(
                    codes::BAD_SETTING,
                    format!("`{key}` must be a positive number, not {v}"),
                )
                .with_primary(expr.span, "not positive"),
            ),
            Err(EvalError::DivisionByZero(span)) => sink.push(
                Diagnostic::error(
                    codes::DIVISION_BY_ZERO,
                    format!("the setting `{key}` divides by zero"),
                )
                .with_primary(span, "this is zero"),
            ),
            Err(EvalError::NotConstant(_)) => {}
        }
    }
}

fn expression_has_nan_literal(expr: &Expr) -> bool {
    let mut found = false;
    expr.walk(&mut |e| {
        if let ExprKind::Number(v) = e.kind {
            if v.is_nan() {
                found = true;
            }
        }
    });
    found
}

/// Whether every parameter the expression uses has a finite value, so that
/// a non-finite result is this expression's own fault.
fn param_inputs_finite(expr: &Expr, values: &[f64]) -> bool {
    let mut finite = true;
    expr.walk(&mut |e| {
        if let ExprKind::Param(id) = e.kind {
            if !values[id.0].is_finite() {
                finite = false;
            }
        }
    });
    finite
}
