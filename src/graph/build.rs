//! Building the [`BondGraph`] from the AST: namespaces, nodes, bonds, laws.
//!
//! The builder reports every problem it finds into the sink and keeps going
//! with what it could resolve, so one run lists every error of the stage.

use super::expr::{Expr, ExprKind, ParamId, SignalId, TableId};
use super::resolve::{node_names, suggest, ByName, Context, Names, Resolver, ValueDef};
use super::*;
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::elaborate::FlatModel;
use crate::syntax::ast::{self, Item};
use foldhash::{HashMap, HashMapExt};

use super::definitions::{check_param_values, resolve_outputs, resolve_params, resolve_signals};
use super::ports::{assign_two_ports, check_bond_counts, check_power_directions, element_ports};
use super::statements::{resolve_inits, resolve_settings};
use super::units;

/// Resolves a flat model into a bond graph, reporting into `sink`. A
/// table's file cannot be read (see [`build_with`]).
pub fn build(model: &FlatModel, sink: &mut Sink) -> BondGraph {
    build_with(model, &mut super::NoFiles, sink)
}

/// [`build`], reading the files of tables through `files`.
pub fn build_with(model: &FlatModel, files: &mut dyn DataFiles, sink: &mut Sink) -> BondGraph {
    Builder::default().run(model, files, sink)
}

/// The namespaces of the model: the values keyed by names borrowed from
/// its statements (a String per name would be a heap block each), the
/// nodes and bonds by the names the graph holds.
#[derive(Default)]
struct Builder<'a> {
    values: HashMap<&'a str, ValueDef>,
    value_spans: HashMap<ValueDef, Span>,
    nodes: ByName,
    bonds: ByName,
}

pub(super) fn duplicate(sink: &mut Sink, what: &str, name: &ast::Ident, first: Span) {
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

/// The statements of a flat model sorted by kind (pass 1), each kept only
/// when its name was new; the elements with the node each became.
struct Declarations<'a> {
    name: String,
    description: Option<String>,
    model_span: Option<Span>,
    params: Vec<&'a ast::ParamDecl>,
    signals: Vec<&'a ast::LetDecl>,
    functions: Vec<ast::FnDecl>,
    tables: Vec<&'a ast::TableDecl>,
    elements: Vec<(NodeIndex, &'a ast::ElementDecl)>,
    bonds: Vec<&'a ast::BondDecl>,
    outputs: Vec<&'a ast::OutputDecl>,
    inits: Vec<&'a ast::InitDecl>,
    sims: Vec<&'a ast::SimDecl>,
    stops: Vec<&'a ast::StopDecl>,
}

impl<'a> Builder<'a> {
    fn run(
        mut self,
        model: &'a FlatModel,
        files: &mut dyn DataFiles,
        sink: &mut Sink,
    ) -> BondGraph {
        let mut graph = self.sized_graph(model);
        let decls = self.declare(model, &mut graph, sink);
        self.connect(model, &mut graph, &decls.bonds, sink);
        // The tables' data, before the expressions that call them.
        let tables: Vec<std::sync::Arc<Table>> = decls
            .tables
            .iter()
            .map(|decl| std::sync::Arc::new(super::tables::build_table(decl, files, sink)))
            .collect();
        self.resolve_expressions(model, graph, decls, tables, sink)
    }

    /// An empty graph (and namespaces) sized once for the model's nodes and
    /// bonds: a graph grown by doubling holds up to twice its bonds.
    fn sized_graph(&mut self, model: &FlatModel) -> DiGraph<Node, Bond> {
        let nodes = model
            .items
            .iter()
            .filter(|i| matches!(i, Item::Junction(_) | Item::Element(_)));
        let bonds = model
            .items
            .iter()
            .filter(|i| matches!(i, Item::Bond(_)))
            .count();
        let nodes = nodes.count();
        self.nodes = ByName::with_capacity(nodes);
        self.bonds = ByName::with_capacity(bonds);
        DiGraph::<Node, Bond>::with_capacity(nodes, bonds)
    }

    /// Pass 1: the namespaces and the nodes; every other statement sorted
    /// by kind for the passes after.
    fn declare(
        &mut self,
        model: &'a FlatModel,
        graph: &mut DiGraph<Node, Bond>,
        sink: &mut Sink,
    ) -> Declarations<'a> {
        let mut decls = Declarations {
            name: String::from("model"),
            description: None,
            model_span: None,
            params: Vec::new(),
            signals: Vec::new(),
            functions: Vec::new(),
            tables: Vec::new(),
            elements: Vec::new(),
            bonds: Vec::new(),
            outputs: Vec::new(),
            inits: Vec::new(),
            sims: Vec::new(),
            stops: Vec::new(),
        };
        for item in &model.items {
            match item {
                Item::Model(decl) => decls.name_model(decl, sink),
                Item::Param(decl) => {
                    let def = ValueDef::Param(ParamId(decls.params.len()));
                    if self.declare_value(sink, "parameter", &decl.name, def) {
                        decls.params.push(decl);
                    }
                }
                Item::Let(decl) => {
                    let def = ValueDef::Signal(SignalId(decls.signals.len()));
                    if self.declare_value(sink, "signal", &decl.name, def) {
                        decls.signals.push(decl);
                    }
                }
                Item::Table(decl) => {
                    let def = ValueDef::Table(TableId(decls.tables.len()));
                    if self.declare_value(sink, "table", &decl.name, def) {
                        decls.tables.push(decl);
                    }
                }
                Item::Stop(decl) => decls.stops.push(decl),
                Item::Function(decl) => self.declare_function(decl, &mut decls.functions, sink),
                Item::Junction(decl) => {
                    let kind = |_: &mut Sink| NodeKind::Junction(decl.kind);
                    self.add_node(
                        graph,
                        &decl.name,
                        decl.span,
                        decl.description.as_ref(),
                        kind,
                        sink,
                    );
                }
                Item::Element(decl) => {
                    let kind = |sink: &mut Sink| new_element(decl, sink);
                    let node =
                        self.add_node(graph, &decl.name, decl.span, decl.description(), kind, sink);
                    if let Some(index) = node {
                        decls.elements.push((index, decl));
                    }
                }
                Item::Bond(decl) => decls.bonds.push(decl),
                Item::Init(decl) => decls.inits.push(&**decl),
                Item::Output(decl) => decls.outputs.push(decl),
                Item::Sim(decl) => decls.sims.push(decl),
                // Elaboration leaves none of these in a flat model.
                Item::Submodel(_)
                | Item::Use(_)
                | Item::Import(_)
                | Item::Input(_)
                | Item::Instance(_)
                | Item::For(_) => {}
            }
        }
        decls
    }

    /// A function declared (its arguments each named once).
    fn declare_function(
        &mut self,
        decl: &'a ast::FnDecl,
        functions: &mut Vec<ast::FnDecl>,
        sink: &mut Sink,
    ) {
        for (i, param) in decl.params.iter().enumerate() {
            if let Some(first) = decl.params[..i].iter().find(|p| p.name == param.name) {
                duplicate(sink, "argument", param, first.span);
            }
        }
        let def = ValueDef::Function(functions.len());
        if self.declare_value(sink, "function", &decl.name, def) {
            functions.push(decl.clone());
        }
    }

    /// A junction or element added as a node, unless its name is taken;
    /// `kind` is made only for a new name.
    fn add_node(
        &mut self,
        graph: &mut DiGraph<Node, Bond>,
        name: &'a ast::Ident,
        span: Span,
        description: Option<&String>,
        kind: impl FnOnce(&mut Sink) -> NodeKind,
        sink: &mut Sink,
    ) -> Option<NodeIndex> {
        if let Some(first) = self.nodes.node(graph, &name.name) {
            duplicate(sink, "node", name, graph[first].name_span);
            return None;
        }
        let kind = kind(sink);
        let index = graph.add_node(Node {
            name: name.name.as_str().into(),
            name_span: name.span,
            span,
            description: description.cloned().map(Box::new),
            kind,
        });
        self.nodes.add_node(graph, index);
        Some(index)
    }

    /// Pass 2: the bonds, then the bond count of every node and the power
    /// directions.
    fn connect(
        &mut self,
        model: &FlatModel,
        graph: &mut DiGraph<Node, Bond>,
        bond_decls: &[&'a ast::BondDecl],
        sink: &mut Sink,
    ) {
        let mut incomplete = self.add_bonds(graph, bond_decls, &model.bond_parts, sink);
        incomplete.extend(
            model
                .incomplete_nodes
                .iter()
                .filter_map(|name| self.nodes.node(graph, name)),
        );
        check_bond_counts(graph, &incomplete, sink);
        check_power_directions(graph, sink);
    }

    /// Pass 3: every expression resolved (parameters, signals, laws,
    /// outputs, stop conditions, inits, settings), the laws put in the
    /// graph, the unused definitions warned of and the parameter values
    /// checked.
    fn resolve_expressions(
        &mut self,
        model: &FlatModel,
        mut graph: DiGraph<Node, Bond>,
        decls: Declarations<'a>,
        tables: Vec<std::sync::Arc<Table>>,
        sink: &mut Sink,
    ) -> BondGraph {
        let table_spans: Vec<Span> = tables.iter().map(|t| t.span).collect();
        let values = std::mem::take(&mut self.values);
        let nodes = std::mem::take(&mut self.nodes);
        let bonds = std::mem::take(&mut self.bonds);
        let names = Names {
            values: &values,
            nodes: &nodes,
            bonds: &bonds,
            graph: &graph,
            functions: &decls.functions,
            tables: &table_spans,
        };
        let mut resolver = Resolver::new(names, sink);
        let (params, param_order) = resolve_params(&mut resolver, &decls.params);
        let (signals, signal_order) = resolve_signals(&mut resolver, &decls.signals);
        // The laws go into the graph once the resolver, which reads its
        // names and ports (never its laws), is done with it; the `init`s
        // read them from here before.
        let laws = resolve_laws(&mut resolver, &graph, &decls.elements);
        let outputs = resolve_outputs(&mut resolver, &decls.outputs);
        let stops = resolve_stops(&mut resolver, &decls.stops);
        let defaults = &model.default_inits;
        let inits = resolve_inits(&mut resolver, &graph, &laws, &nodes, &decls.inits, defaults);
        let settings = resolve_settings(&mut resolver, &decls.sims);

        // Unused definitions.
        let used = std::mem::take(&mut resolver.used);
        let sink = resolver.sink;
        for (node, law) in laws.0 {
            if let NodeKind::Element(element) = &mut graph[node].kind {
                element.law = law;
            }
        }
        self.warn_unused(&values, &used, &model.quiet_values, sink);

        let bond_graph = BondGraph {
            name: decls.name,
            description: decls.description,
            graph,
            params,
            param_order,
            signals,
            signal_order,
            outputs,
            tables,
            stops,
            inits,
            settings,
        };
        check_param_values(&bond_graph, sink);
        bond_graph
    }

    /// `W0005` for every parameter, signal, function and table that no
    /// expression uses (but those `quiet`: a submodel's, unused by design).
    fn warn_unused(
        &self,
        values: &HashMap<&str, ValueDef>,
        used: &foldhash::HashSet<ValueDef>,
        quiet: &foldhash::HashSet<String>,
        sink: &mut Sink,
    ) {
        for (name, def) in values {
            if !used.contains(def) && !quiet.contains(*name) {
                let what = match def {
                    ValueDef::Param(_) => "parameter",
                    ValueDef::Signal(_) => "signal",
                    ValueDef::Function(_) => "function",
                    ValueDef::Table(_) => "table",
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
    }

    fn declare_value(
        &mut self,
        sink: &mut Sink,
        what: &str,
        name: &'a ast::Ident,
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
        if let Some(first) = self.values.get(name.name.as_str()) {
            duplicate(sink, what, name, self.value_spans[first]);
            return false;
        }
        self.values.insert(&name.name, def);
        self.value_spans.insert(def, name.span);
        true
    }

    /// Pass 2's bonds, each added with its ports (two-ports assigned after);
    /// the nodes whose bond counts would only repeat an error reported here.
    fn add_bonds(
        &mut self,
        graph: &mut DiGraph<Node, Bond>,
        decls: &[&'a ast::BondDecl],
        bond_parts: &HashMap<String, crate::elaborate::BondParts>,
        sink: &mut Sink,
    ) -> foldhash::HashSet<NodeIndex> {
        // (node, port) -> the bond that took it.
        let mut taken: HashMap<(NodeIndex, usize), Span> = HashMap::new();
        for decl in decls {
            self.add_bond(graph, decl, bond_parts, &mut taken, sink);
        }
        assign_two_ports(graph, sink);
        self.incomplete_ends(graph, decls)
    }

    /// One bond added, unless its name is taken, an end is unknown, it
    /// joins a node to itself or a port it needs has a bond already.
    fn add_bond(
        &mut self,
        graph: &mut DiGraph<Node, Bond>,
        decl: &'a ast::BondDecl,
        bond_parts: &HashMap<String, crate::elaborate::BondParts>,
        taken: &mut HashMap<(NodeIndex, usize), Span>,
        sink: &mut Sink,
    ) {
        if let Some(first) = self.bonds.bond(graph, &decl.id.name) {
            sink.push(
                Diagnostic::error(
                    codes::BAD_BOND,
                    format!("bond {} is declared twice", decl.id.name),
                )
                .with_primary(decl.id.span, "declared again here")
                .with_secondary(graph[first].name_span, "first declared here")
                .with_help("give every bond its own number or name"),
            );
            return;
        }
        let tail = self.endpoint(graph, &decl.tail, sink);
        let head = self.endpoint(graph, &decl.head, sink);
        let (Some((tail, tail_port)), Some((head, head_port))) = (tail, head) else {
            return;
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
                .with_primary(decl.head.span(), "the same node as the tail")
                .with_help("a bond joins two different junctions or elements"),
            );
            return;
        }
        let ends = [(tail, tail_port, &decl.tail), (head, head_port, &decl.head)];
        if !take_ports(graph, &ends, taken, sink) {
            return;
        }
        // A bond joined at ports: the units of each of its parts.
        let parts = bond_parts.get(&decl.id.name).map(|p| {
            Box::new(super::Parts {
                crossings: p.crossings.clone(),
                units: p
                    .units
                    .iter()
                    .map(|u| u.as_ref().and_then(|u| units::read_bond_units(u, sink)))
                    .collect(),
                named: p.named,
            })
        });
        let bond = graph.add_edge(
            tail,
            head,
            new_bond(decl, tail_port, head_port, parts, sink),
        );
        for (node, port) in [(tail, tail_port), (head, head_port)] {
            if let (NodeKind::Element(element), Some(port)) = (&mut graph[node].kind, port) {
                element.ports[port].bond = Some(bond);
            }
        }
        self.bonds.add_bond(graph, bond);
    }

    /// The nodes at the ends of bonds that were reported and left out.
    fn incomplete_ends(
        &self,
        graph: &DiGraph<Node, Bond>,
        decls: &[&'a ast::BondDecl],
    ) -> foldhash::HashSet<NodeIndex> {
        // The nodes at the ends of bonds that were reported and left out:
        // their bond counts would only repeat that error. A misspelt end
        // counts for the node it was suggested to mean (`sprin` for
        // `spring`), which would otherwise be reported as unconnected.
        let mut incomplete = foldhash::HashSet::default();
        for decl in decls {
            let added = self
                .bonds
                .bond(graph, &decl.id.name)
                .is_some_and(|bond| graph[bond].span == decl.span);
            if !added {
                for end in [&decl.tail, &decl.head] {
                    let meant = match self.nodes.node(graph, &end.node.name) {
                        Some(node) => Some(node),
                        None => suggest(&end.node.name, node_names(graph))
                            .and_then(|s| self.nodes.node(graph, &s)),
                    };
                    incomplete.extend(meant);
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
        let Some(node) = self.nodes.node(graph, &endpoint.node.name) else {
            let mut d = Diagnostic::error(
                codes::MISSING_NODE,
                format!("there is no junction or element `{}`", endpoint.node.name),
            )
            .with_primary(endpoint.node.span, "not declared");
            if let Some(s) = suggest(&endpoint.node.name, node_names(graph)) {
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
        match (&graph[node].kind, endpoint.port()) {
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
            (NodeKind::Element(element), _) => {
                element_port(element, endpoint, sink).map(|port| (node, port))
            }
        }
    }
}

/// The port of `element` a bond end names: the only port of a one-port
/// element, `None` (left to the power direction) for a TF or GY, the named
/// port of a multiport; the error `E0008` for a
/// multiport without a port, a port named on a TF or GY, or a port the
/// element does not have (`None` returned).
fn element_port(
    element: &Element,
    endpoint: &ast::Endpoint,
    sink: &mut Sink,
) -> Option<Option<usize>> {
    let names: Vec<String> = element.ports.iter().map(|p| p.name.clone()).collect();
    let node = &endpoint.node.name;
    match endpoint.port() {
        None if element.ports.len() == 1 => Some(Some(0)),
        None if element.kind.is_two_port() => Some(None),
        None => {
            sink.push(
                Diagnostic::error(
                    codes::UNKNOWN_PORT,
                    format!("`{node}` is a multiport: the bond must name a port"),
                )
                .with_primary(endpoint.span(), "which port?")
                .with_help(format!(
                    "write one of {}",
                    names
                        .iter()
                        .map(|n| format!("`{node}.{n}`"))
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
                    format!(
                        "the ports of the {} `{node}` are not named on bonds",
                        element.kind.keyword()
                    ),
                )
                .with_primary(port.span, "port given here")
                .with_note(
                    "port 1 is the bond whose power flows in, port 2 the bond whose power flows out",
                )
                .with_help(format!("write `{node}` alone and orient the bonds")),
            );
            None
        }
        Some(port) => match names.iter().position(|n| *n == port.name) {
            Some(index) if element.ports.len() > 1 => Some(Some(index)),
            _ => {
                let help = if element.ports.len() == 1 {
                    format!("`{node}` is a one-port element: write `{node}` alone")
                } else {
                    format!(
                        "the ports of `{node}` are {}",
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
                        format!("`{node}` has no port `{}`", port.name),
                    )
                    .with_primary(port.span, "no such port")
                    .with_help(help),
                );
                None
            }
        },
    }
}

impl<'a> Declarations<'a> {
    /// The `model` statement's name and description (`E0004` when the
    /// model is named twice).
    fn name_model(&mut self, decl: &ast::ModelDecl, sink: &mut Sink) {
        if let Some(first) = self.model_span {
            sink.push(
                Diagnostic::error(codes::DUPLICATE_NAME, "the model is named twice")
                    .with_primary(decl.span, "second `model` statement")
                    .with_secondary(first, "first named here"),
            );
        }
        self.model_span = Some(decl.span);
        self.name = decl.name.name.clone();
        self.description = decl.description.clone();
    }
}

/// An element's node kind with its ports and a placeholder law (replaced
/// once the laws are resolved).
fn new_element(decl: &ast::ElementDecl, sink: &mut Sink) -> NodeKind {
    let ports = element_ports(decl, sink).into_boxed_slice();
    NodeKind::Element(Box::new(Element {
        kind: decl.kind,
        ports,
        law: ElementLaw::LinearR {
            r: Expr {
                kind: ExprKind::Number(f64::NAN),
                span: decl.span,
            },
        },
    }))
}

/// Every element's law, resolved against its kind.
fn resolve_laws(
    resolver: &mut Resolver,
    graph: &DiGraph<Node, Bond>,
    elements: &[(NodeIndex, &ast::ElementDecl)],
) -> super::laws::Laws {
    let mut laws = Vec::with_capacity(elements.len());
    for (index, decl) in elements {
        let law = super::laws::resolve_law(resolver, graph, *index, decl);
        laws.push((*index, law));
    }
    super::laws::Laws(laws)
}

/// The `stop when` conditions, resolved as signals.
fn resolve_stops(resolver: &mut Resolver, decls: &[&ast::StopDecl]) -> Vec<Stop> {
    decls
        .iter()
        .map(|decl| {
            resolver.what = "a stop condition";
            Stop {
                condition: resolver.resolve(&decl.condition, Context::Signal),
                span: decl.span,
            }
        })
        .collect()
}

/// The element ports a bond's two ends take, recorded in `taken`; false
/// (with `E0010`) when one has a bond already.
fn take_ports(
    graph: &DiGraph<Node, Bond>,
    ends: &[(NodeIndex, Option<usize>, &ast::Endpoint); 2],
    taken: &mut HashMap<(NodeIndex, usize), Span>,
    sink: &mut Sink,
) -> bool {
    let mut ok = true;
    for &(node, port, endpoint) in ends {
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
                    .with_primary(endpoint.span(), "second bond on this port")
                    .with_secondary(first, "first bond on this port")
                    .with_help(if element.ports.len() > 1 {
                        "each port takes exactly one bond; connect the other bond to another port or put a junction in between"
                    } else {
                        "a one-port element takes exactly one bond; put a junction in between to share it"
                    }),
                );
            ok = false;
        } else {
            taken.insert((node, port), endpoint.span());
        }
    }
    ok
}

/// The bond of a declaration, its units read (those of a joined bond's
/// first part that has any).
fn new_bond(
    decl: &ast::BondDecl,
    tail_port: Option<usize>,
    head_port: Option<usize>,
    parts: Option<Box<super::Parts>>,
    sink: &mut Sink,
) -> Bond {
    Bond {
        name: decl.id.name.as_str().into(),
        name_span: decl.id.span,
        span: decl.span,
        tail_port: port_index(tail_port),
        head_port: port_index(head_port),
        stroke: decl.stroke,
        arrow_span: decl.arrow_span,
        tail_span: decl.tail.span(),
        head_span: decl.head.span(),
        units: match &parts {
            Some(p) => p.units.iter().flatten().next().cloned(),
            None => decl.unit().and_then(|u| units::read_bond_units(u, sink)),
        }
        .map(Box::new),
        parts,
    }
}

/// A port's index as a bond keeps it: `u32::MAX` for none (a model has
/// fewer than 2^32 ports on an element: its text would not fit in memory).
fn port_index(port: Option<usize>) -> u32 {
    port.and_then(|p| u32::try_from(p).ok()).unwrap_or(u32::MAX)
}
