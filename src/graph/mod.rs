//! The bond graph: names resolved, nodes and bonds on petgraph.
//!
//! [`build`] turns a [`FlatModel`](crate::elaborate::FlatModel) into a
//! [`BondGraph`]. Invariants of a `BondGraph` returned without errors:
//! every bond joins two distinct nodes; every element port has exactly one
//! bond; a TF/GY has its port 1 on the inward bond and port 2 on the outward
//! one; every expression is resolved (no names left, user functions inlined);
//! parameters are listed with an evaluation order free of cycles.
//! Later stages never mutate it: analyses return side tables.

mod build;
mod definitions;
pub mod dump;
pub mod expr;
mod laws;
mod ports;
mod resolve;
pub mod settings;
mod statements;
pub mod tables;
pub mod units;

pub use build::{build, build_with};
pub use expr::{Builtin, Expr, ExprKind, ParamId, SignalId, TableId};
pub use resolve::suggest;
pub use tables::{DataFiles, NoFiles, Table};

use crate::runtime::solver::Method;
use crate::syntax::ast::{ElementKind, JunctionKind, PortVariable, StrokeEnd};
use crate::syntax::Span;
use petgraph::graph::DiGraph;
/// A bond's and a node's index: side tables of later stages are indexed
/// by `index()`.
pub use petgraph::graph::{EdgeIndex, NodeIndex};

/// How messages name a bond: `bond 3`, `bond push`.
pub struct BondLabel<'a>(pub &'a str);

impl std::fmt::Display for BondLabel<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "bond {}", self.0)
    }
}

/// A resolved model: the graph, its parameters, signals, outputs and settings.
#[derive(Debug, Clone)]
pub struct BondGraph {
    /// The name of the `model` statement (`model` when there is none).
    pub name: String,
    /// The `model` statement's quoted text, without its quotes.
    pub description: Option<String>,
    /// Nodes are junctions and elements; edges are bonds, directed along the
    /// half-arrow (from where power comes to where it goes). Private: the
    /// other stages use the domain API below, never petgraph.
    graph: DiGraph<Node, Bond>,
    /// The parameters in source order, indexed by [`ParamId`].
    pub params: Vec<Param>,
    /// The parameters in an order where each comes after those it uses.
    pub param_order: Vec<ParamId>,
    /// The named signals (`let`) in source order, indexed by [`SignalId`].
    pub signals: Vec<Signal>,
    /// The signals in an order where each comes after the signals it uses.
    pub signal_order: Vec<SignalId>,
    /// The `output` statements in source order, a name at most once.
    pub outputs: Vec<Output>,
    /// The lookup tables, their data read and checked (shared, read-only,
    /// with the equations and the teaching terms).
    pub tables: Vec<std::sync::Arc<Table>>,
    /// The `stop when` conditions, in source order.
    pub stops: Vec<Stop>,
    /// The `init` statements that name a state, at most one per port.
    pub inits: Vec<Init>,
    /// The model's `sim` block, resolved.
    pub settings: Settings,
}

/// `stop when condition`: the run ends at the first time it holds.
#[derive(Debug, Clone)]
pub struct Stop {
    /// The condition, resolved as a signal: it holds when not zero.
    pub condition: Expr,
    /// The whole statement.
    pub span: Span,
}

/// A junction or an element.
#[derive(Debug, Clone)]
pub struct Node {
    /// The name as declared (after elaboration, the flat name:
    /// `pilot.C35`), shared with the derivation's origins.
    pub name: std::sync::Arc<str>,
    /// The span of the name in its declaration.
    pub name_span: Span,
    /// The span of the whole declaration.
    pub span: Span,
    /// The declaration's quoted text, without its quotes (boxed twice, in
    /// 8 bytes: most nodes have none).
    pub description: Option<Box<String>>,
    /// A junction or an element.
    pub kind: NodeKind,
}

/// What a node is.
#[derive(Debug, Clone)]
pub enum NodeKind {
    /// A 0- or 1-junction: its bonds share an effort or a flow.
    Junction(JunctionKind),
    /// An element, with its ports and law (boxed: a junction, a third of a
    /// chain's nodes, would carry an element's size for nothing).
    Element(Box<Element>),
}

/// An element: its kind, ports and constitutive law.
#[derive(Debug, Clone)]
pub struct Element {
    /// The keyword it is declared with (`C`, `MTF`, ...).
    pub kind: ElementKind,
    /// One port for one-port elements; ports `1` and `2` for TF/GY; the
    /// declared ports of a multiport (a boxed slice: 16 bytes, not a
    /// `Vec`'s 24).
    pub ports: Box<[Port]>,
    /// The constitutive law, resolved.
    pub law: ElementLaw,
}

/// One port of an element.
#[derive(Debug, Clone)]
pub struct Port {
    /// Empty for a one-port element.
    pub name: String,
    /// The port's name in the element's port list; for a one-port element
    /// and a TF/GY (ports `1` and `2`), the element's name.
    pub span: Span,
    /// The bond attached to this port.
    pub bond: Option<EdgeIndex>,
}

/// A constitutive law, resolved and checked against the element's kind.
#[derive(Debug, Clone)]
pub enum ElementLaw {
    /// Se, MSe: `e = value`; Sf, MSf: `f = value`.
    Source {
        /// The variable the source imposes (`e` or `f`).
        var: PortVariable,
        /// Its value: of numbers, parameters and time; for MSe and MSf
        /// also of signals and graph variables.
        value: Expr,
    },
    /// A linear resistor `e = r f`: free causality.
    LinearR {
        /// The resistance: it may use parameters, time, signals and graph
        /// variables.
        r: Expr,
    },
    /// A linear compliance `e = q / c`.
    LinearC {
        /// The compliance: it may use parameters, time, signals and graph
        /// variables.
        c: Expr,
    },
    /// A linear inertia `f = p / i`.
    LinearI {
        /// The inertance: it may use parameters, time, signals and graph
        /// variables.
        i: Expr,
    },
    /// TF, MTF with modulus m: `e1 = m e2`, `f2 = m f1`.
    Transformer {
        /// `m`: of numbers and parameters for a TF; an MTF's may also use
        /// time, signals and graph variables.
        modulus: Expr,
    },
    /// GY, MGY with modulus r: `e1 = r f2`, `e2 = r f1`.
    Gyrator {
        /// `r`: of numbers and parameters for a GY; an MGY's may also use
        /// time, signals and graph variables.
        modulus: Expr,
    },
    /// One law per port, each written in one causal form.
    PortLaws(Vec<PortLaw>),
}

/// One port's law of a nonlinear or multiport element.
#[derive(Debug, Clone)]
pub struct PortLaw {
    /// The index of the port in [`Element::ports`].
    pub port: usize,
    /// The variable the law defines (`e` or `f`).
    pub target: PortVariable,
    /// `der(target) = value`: the rate form of a C (state e) or an I (state f).
    pub rate: bool,
    /// The right-hand side, resolved.
    pub value: Expr,
    /// Where the law's target variable is written (`e`, `h.f`).
    pub span: Span,
}

/// A bond.
#[derive(Debug, Clone)]
pub struct Bond {
    /// The bond's number or name as written, shared with the derivation's
    /// origins.
    pub name: std::sync::Arc<str>,
    /// The span of the number or name.
    pub name_span: Span,
    /// The whole declaration.
    pub span: Span,
    /// The port index at the tail node (0 for junctions and one-ports;
    /// `u32::MAX` in a graph with errors, when no port of a multiport
    /// could take the bond); read through [`BondGraph::port_of`].
    pub(crate) tail_port: u32,
    /// The port index at the head node (as `tail_port`).
    pub(crate) head_port: u32,
    /// The causal stroke the author wrote, if any.
    pub stroke: Option<StrokeEnd>,
    /// The span of the arrow.
    pub arrow_span: Span,
    /// Where the declaration names the tail (where the power comes from).
    pub tail_span: Span,
    /// Where the declaration names the head (where the power goes).
    pub head_span: Span,
    /// The units of the effort and flow, when the model writes them (boxed:
    /// they are about 440 bytes and most bonds have none).
    pub units: Option<Box<BondUnits>>,
    /// For a bond joined from bonds written in several bodies, its parts
    /// and the ports between them.
    pub parts: Option<Box<Parts>>,
}

/// The parts of a bond joined at ports, from its tail to its head: part
/// `i` lies before `crossings[i]` and part `i + 1` after it.
#[derive(Debug, Clone, PartialEq)]
pub struct Parts {
    /// The ports crossed, from the tail to the head (one fewer than the
    /// parts).
    pub crossings: Vec<crate::elaborate::Crossing>,
    /// The units written on each part (the bond's `units` are the first
    /// of them written).
    pub units: Vec<Option<BondUnits>>,
    /// The part whose statement names the bond.
    pub named: usize,
}

/// A unit written in the model, understood: `[mm]` on a parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct WrittenUnit {
    /// The unit read: its dimension and its factor to SI.
    pub unit: crate::units::Unit,
    /// The unit's text in the source (inside the brackets).
    pub span: Span,
}

/// The units written on a bond, `[Pa, m^3/s]`: its effort's and its flow's.
#[derive(Debug, Clone, PartialEq)]
pub struct BondUnits {
    /// The effort's unit (the first of the pair).
    pub effort: WrittenUnit,
    /// The flow's unit (the second of the pair).
    pub flow: WrittenUnit,
}

/// A parameter. Its value is in SI: a value of numbers alone written with a
/// unit was converted when the graph was built (see [`units`]).
#[derive(Debug, Clone)]
pub struct Param {
    /// The name as declared (after elaboration, the flat name).
    pub name: String,
    /// The span of the name in its declaration.
    pub span: Span,
    /// The value: a constant expression of numbers and other parameters
    /// (NaN for a parameter without a value, which was reported).
    pub value: Expr,
    /// The unit the value is written in (an instance's, when it gives one).
    pub unit: Option<WrittenUnit>,
    /// The submodel's unit, when an instance gave the value in its own:
    /// a claim on the value's dimension.
    pub declared: Option<WrittenUnit>,
    /// The declaration's quoted text, without its quotes.
    pub description: Option<String>,
}

impl Param {
    /// Whether the parameter is derived from others (its expression uses
    /// another parameter): a `--set` then replaces its value alone, and
    /// emitted code makes it an `Option<f64>` override.
    pub fn is_derived(&self) -> bool {
        self.value.uses_params()
    }
}

/// A named signal (`let`).
#[derive(Debug, Clone)]
pub struct Signal {
    /// The name as declared (after elaboration, the flat name).
    pub name: String,
    /// The span of the name in its declaration.
    pub span: Span,
    /// The value, in SI: an expression of time, parameters, tables, other
    /// signals and graph variables.
    pub value: Expr,
    /// The unit the value is written in.
    pub unit: Option<WrittenUnit>,
    /// As [`Param::declared`].
    pub declared: Option<WrittenUnit>,
    /// The declaration's quoted text, without its quotes.
    pub description: Option<String>,
}

/// A named output.
#[derive(Debug, Clone)]
pub struct Output {
    /// The column's name in a run's result (outputs have their own
    /// namespace).
    pub name: String,
    /// The span of the name in its declaration.
    pub span: Span,
    /// The value, in SI: an expression as a signal's.
    pub value: Expr,
    /// The unit the value is written in.
    pub unit: Option<WrittenUnit>,
    /// The declaration's quoted text, without its quotes.
    pub description: Option<String>,
}

/// An initial value: `init C3.e = P0`, with the state's scale if given
/// (`nominal v` or `atol v`, in the unit of `var`).
#[derive(Debug, Clone)]
pub struct Init {
    /// The storage element.
    pub node: NodeIndex,
    /// The index of the state's port in [`Element::ports`].
    pub port: usize,
    /// The variable given: the port's state, or for a linear element also
    /// its co-energy variable (`e` of a C, `f` of an I).
    pub var: PortVariable,
    /// The value at the start, a constant expression (numbers and
    /// parameters).
    pub value: Expr,
    /// `nominal v` or `atol v`, if written.
    pub scale: Option<InitScale>,
    /// The whole statement.
    pub span: Span,
    /// Written in a submodel: the start of the state when the element has
    /// one, dropped when the model puts it in derivative causality.
    pub default: bool,
}

/// `nominal v` or `atol v` of an `init`: a constant expression, in SI (a
/// value of numbers alone written with a unit was converted).
#[derive(Debug, Clone)]
pub struct InitScale {
    /// Nominal magnitude or absolute tolerance.
    pub kind: crate::syntax::ast::ScaleKind,
    /// The magnitude or tolerance, in SI.
    pub value: Expr,
    /// The unit the value is written in: `nominal 1 [mm^3]`.
    pub unit: Option<WrittenUnit>,
    /// From the keyword to the end of the value (or of its unit).
    pub span: Span,
}

/// Default simulation settings from the model's `sim` block; each is a
/// constant expression of the parameters.
#[derive(Debug, Clone, Default)]
pub struct Settings {
    /// `t_start`: the start time \[s\].
    pub t_start: Option<Expr>,
    /// `t_end`: the end time \[s\].
    pub t_end: Option<Expr>,
    /// `dt`: the interval between output rows \[s\].
    pub dt: Option<Expr>,
    /// `rtol`: the relative tolerance.
    pub rtol: Option<Expr>,
    /// `atol`: the absolute tolerance, a fraction of each state's scale.
    pub atol: Option<Expr>,
    /// `max_step`: the largest solver step \[s\].
    pub max_step: Option<Expr>,
    /// `solver`: the method named, with the span of its name.
    pub solver: Option<(Method, Span)>,
}

impl std::ops::Index<NodeIndex> for BondGraph {
    type Output = Node;
    fn index(&self, node: NodeIndex) -> &Node {
        &self.graph[node]
    }
}

/// For a changed copy of a graph (`teach::linear` replaces sources' values).
impl std::ops::IndexMut<NodeIndex> for BondGraph {
    fn index_mut(&mut self, node: NodeIndex) -> &mut Node {
        &mut self.graph[node]
    }
}

impl std::ops::Index<EdgeIndex> for BondGraph {
    type Output = Bond;
    fn index(&self, bond: EdgeIndex) -> &Bond {
        &self.graph[bond]
    }
}

/// The domain API the stages after the graph use (`graph[node]`,
/// `graph[bond]` and these): no stage outside `graph` reaches petgraph.
impl BondGraph {
    /// The bonds, in declaration order.
    pub fn bonds(&self) -> impl Iterator<Item = EdgeIndex> + '_ {
        self.graph.edge_indices()
    }

    /// The nodes (junctions and elements), in declaration order.
    pub fn nodes(&self) -> impl Iterator<Item = NodeIndex> + '_ {
        self.graph.node_indices()
    }

    /// The number of bonds.
    pub fn bond_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// The number of nodes.
    pub fn node_count(&self) -> usize {
        self.graph.node_count()
    }

    /// A bond's ends, `(tail, head)`: power flows from the tail to the head.
    pub fn ends(&self, bond: EdgeIndex) -> (NodeIndex, NodeIndex) {
        self.graph
            .edge_endpoints(bond)
            .expect("a bond of this graph")
    }

    /// The node's element, if it is one.
    pub fn element(&self, node: NodeIndex) -> Option<&Element> {
        match &self.graph[node].kind {
            NodeKind::Element(element) => Some(element),
            NodeKind::Junction(_) => None,
        }
    }

    /// A bond's display name: `bond 4`.
    pub fn bond_label(&self, bond: EdgeIndex) -> String {
        BondLabel(&self.graph[bond].name).to_string()
    }

    /// The port of `node` that `bond` attaches to (`usize::MAX` in a graph
    /// with errors, when no port of a multiport could take the bond).
    pub fn port_of(&self, node: NodeIndex, bond: EdgeIndex) -> usize {
        let (tail, _) = self.ends(bond);
        let port = if tail == node {
            self.graph[bond].tail_port
        } else {
            self.graph[bond].head_port
        };
        match port {
            u32::MAX => usize::MAX,
            port => port as usize,
        }
    }

    /// The bonds at a node, in declaration order.
    pub fn bonds_at(&self, node: NodeIndex) -> Vec<EdgeIndex> {
        let mut bonds: Vec<EdgeIndex> = self
            .graph
            .edges_directed(node, petgraph::Direction::Outgoing)
            .chain(
                self.graph
                    .edges_directed(node, petgraph::Direction::Incoming),
            )
            .map(|e| petgraph::visit::EdgeRef::id(&e))
            .collect();
        bonds.sort();
        bonds
    }

    /// Whether `bond` points into `node` (node is the head).
    pub fn is_inward(&self, node: NodeIndex, bond: EdgeIndex) -> bool {
        self.graph
            .edge_endpoints(bond)
            .is_some_and(|(_, head)| head == node)
    }

    /// A port's display name: `Rx.h`, or the element name for a one-port;
    /// `TF1.?` for a bond no port of a multiport could take (a graph with
    /// errors, as `bgc check --dump graph` shows it).
    pub fn port_label(&self, node: NodeIndex, port: usize) -> String {
        let name = &self.graph[node].name;
        match self.element(node) {
            Some(element) if element.ports.len() > 1 => match element.ports.get(port) {
                Some(p) => format!("{}.{}", name, p.name),
                None => format!("{name}.?"),
            },
            _ => name.to_string(),
        }
    }

    /// Evaluates every parameter, with `overrides` replacing the values of
    /// the named parameters (their expressions are not evaluated).
    pub fn param_values(&self, overrides: &[(ParamId, f64)]) -> Result<Vec<f64>, ParamError> {
        let value = |id: ParamId| &self.params[id.0].value;
        param_values(self.params.len(), &self.param_order, value, overrides)
    }

    /// Looks a parameter up by name.
    pub fn param_by_name(&self, name: &str) -> Option<ParamId> {
        self.params.iter().position(|p| p.name == name).map(ParamId)
    }

    /// Looks a node up by name.
    pub fn node_by_name(&self, name: &str) -> Option<NodeIndex> {
        self.graph
            .node_indices()
            .find(|&n| *self.graph[n].name == *name)
    }

    /// Looks a bond up by name.
    pub fn bond_by_name(&self, name: &str) -> Option<EdgeIndex> {
        self.graph
            .edge_indices()
            .find(|&b| *self.graph[b].name == *name)
    }

    /// Counts of bonds, junctions and elements.
    pub fn counts(&self) -> (usize, usize, usize) {
        let junctions = self
            .graph
            .node_weights()
            .filter(|n| matches!(n.kind, NodeKind::Junction(_)))
            .count();
        (
            self.graph.edge_count(),
            junctions,
            self.graph.node_count() - junctions,
        )
    }
}

/// Evaluates `count` parameters whose expressions `value` gives, each
/// after those it uses (`order`), with `overrides`
/// replacing the values of the named parameters (their expressions are
/// not evaluated): the one evaluation of the graph's and the equations'
/// parameters.
pub fn param_values<'a>(
    count: usize,
    order: &[ParamId],
    value: impl Fn(ParamId) -> &'a Expr,
    overrides: &[(ParamId, f64)],
) -> Result<Vec<f64>, ParamError> {
    let mut values = vec![f64::NAN; count];
    for &id in order {
        if let Some((_, v)) = overrides.iter().find(|(o, _)| *o == id) {
            values[id.0] = *v;
            continue;
        }
        values[id.0] = expr::eval_constant(value(id), &values).map_err(|e| ParamError {
            param: id,
            reason: e,
        })?;
    }
    Ok(values)
}

/// A parameter that could not be evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// The parameter whose value failed.
    pub param: ParamId,
    /// Why its expression has no value.
    pub reason: expr::EvalError,
}
