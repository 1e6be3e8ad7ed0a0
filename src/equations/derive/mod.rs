//! Derivation: from the graph and its causality to one IR expression per
//! variable.
//!
//! Each bond variable is computed by exactly one end of its bond (the effort
//! by the end that does not receive it, the flow by the end that does); the
//! computing node's law gives the expression. Expressions are built by
//! recursive substitution with memoisation, so each variable is built once
//! and shared through the IR's hash-consing. A variable met again while its
//! own expression is being built closes an algebraic loop: it becomes a
//! tearing variable (an IR `Tear` leaf) with the residual `tear - value`,
//! and [`super::loops`] groups the tears into loops. Storage in derivative
//! causality gets unknowns too ([`storage`]), and so does a law used in the
//! other causal form that has no closed inverse (a `Law` tear whose
//! residual is the law itself). This module builds expressions only: it
//! evaluates nothing.

mod lower;
mod storage;

use super::ir::{Ir, NodeId, Origin, What};
use super::{
    jacobian, loops, BondVars, Definitions, Equations, NamedValue, ParamInfo, StateVar, TearKind,
};
use crate::causality::invert;
use crate::causality::loops::{junction_setter, Var};
use crate::causality::{Causality, Inverse};
use crate::diagnostics::{Diagnostic, Sink};
use crate::dimensions::{Dimensions, Found};
use crate::graph::{BondGraph, Element, ElementLaw, NodeKind, WrittenUnit};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{JunctionKind, PortVariable, StrokeEnd};
use crate::syntax::Span;
use crate::units::quantity;
use foldhash::{HashMap, HashMapExt};
use std::collections::VecDeque;

/// Derives the equations of a graph whose causality was assigned.
///
/// Call it on a graph and causality built without errors; where they carry
/// errors anyway, the affected variables become NaN. Problems found here
/// (derivative causality this stage cannot solve, initial values of
/// non-states) are pushed into `sink`.
///
/// An output with a unit is computed in that unit (`output P = P.e [bar]`
/// is the pressure divided by 1e5); every other value stays in SI.
pub fn derive(
    graph: &BondGraph,
    causality: &Causality,
    dimensions: &Dimensions,
    sink: &mut Sink,
) -> Equations {
    let mut d = Deriver::new(graph, causality);
    for (state, &(_, _, bond)) in d.states.iter_mut().zip(&d.state_ports) {
        state.unit = dimensions.of_bond(bond, state.var).and_then(si_unit);
    }
    d.plan_derivative_causality();
    let derivatives: Vec<NodeId> = (0..d.states.len()).map(|s| d.state_derivative(s)).collect();
    let outputs = outputs(&mut d, dimensions);
    let bonds = bond_vars(&mut d);
    let signals = signals(&mut d, dimensions);
    let stops = stop_conditions(&mut d);
    d.derivative_residuals(&derivatives);
    let (init, scales) = d.initial_values();
    let mut notes = Vec::new();
    let (tears, mut loops) = loops::group(&mut d.ir, d.tears, &mut notes, &mut d.errors);
    let jacobian = if d.errors.is_empty() {
        jacobian::state_jacobian(&mut d.ir, &derivatives, tears.len(), &mut loops)
    } else {
        // The equations are not used: no Jacobian of loops left unsolved.
        super::Jacobian {
            entries: Vec::new(),
            lower: 0,
            upper: 0,
        }
    };
    for error in d.errors {
        sink.push(error);
    }
    let mut stepped: Vec<NodeId> = derivatives.clone();
    stepped.extend(stops.iter().map(|s| s.condition));
    let tear_residuals: Vec<NodeId> = tears.iter().map(|t| t.residual).collect();
    let periodic = super::periods::angular_rates(&mut d.ir, &stepped, &tear_residuals);
    let definitions = definitions(graph, dimensions);
    Equations {
        name: graph.name.clone(),
        definitions,
        ir: d.ir,
        states: d.states,
        derivatives,
        init,
        scales,
        tears,
        loops,
        jacobian,
        bonds,
        signals,
        outputs,
        tables: graph.tables.clone(),
        time_tables: d.time_tables,
        stops,
        periodic,
        notes,
    }
}

/// The outputs, each in its unit (`output P = P.e [bar]` is the pressure
/// over 1e5), with the origin that names it in a failure.
fn outputs(d: &mut Deriver<'_>, dimensions: &Dimensions) -> Vec<NamedValue> {
    let graph = d.graph;
    graph
        .outputs
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let previous = d.ir.set_origin(Some(Origin {
                name: o.name.as_str().into(),
                what: What::Text(format!("the output `{}`", o.name).into()),
                span: o.span,
            }));
            let mut value = d.lower(&o.value);
            if let Some(w) = &o.unit {
                value = d.in_unit(value, &w.unit.from_si_steps());
            }
            d.ir.restore_origin(previous);
            let found = dimensions.outputs.get(i).copied();
            NamedValue {
                name: o.name.clone(),
                unit: display_unit(o.unit.as_ref(), found),
                quantity: found
                    .filter(|f| f.determined || o.unit.is_some())
                    .and_then(|f| quantity(&f.dim, o.unit.as_ref().map(|w| w.unit.text.as_str())))
                    .map(str::to_string),
                value,
                description: o.description.clone(),
                span: o.span,
                value_span: o.value.span,
            }
        })
        .collect()
}

/// The effort and flow of every bond, in bond order, with its ends' names.
fn bond_vars(d: &mut Deriver<'_>) -> Vec<BondVars> {
    let graph = d.graph;
    let mut bonds = Vec::with_capacity(graph.bond_count());
    for bond in graph.bonds() {
        let effort = d.var(Var::Effort(bond));
        let flow = d.var(Var::Flow(bond));
        let (tail, head) = graph.ends(bond);
        bonds.push(BondVars {
            name: graph[bond].name.clone(),
            effort,
            flow,
            tail: graph[tail].name.clone(),
            head: graph[head].name.clone(),
        });
    }
    bonds
}

/// The signals (`let`, inputs), each SI whatever unit it is written with.
fn signals(d: &mut Deriver<'_>, dimensions: &Dimensions) -> Vec<NamedValue> {
    let graph = d.graph;
    graph
        .signals
        .iter()
        .enumerate()
        .map(|(i, s)| NamedValue {
            name: s.name.clone(),
            unit: dimensions.signals.get(i).and_then(|f| si_unit(*f)),
            quantity: None,
            value: d.var(Var::Signal(crate::graph::SignalId(i))),
            description: s.description.clone(),
            span: s.span,
            value_span: s.value.span,
        })
        .collect()
}

/// The `stop when` conditions, as truth values.
fn stop_conditions(d: &mut Deriver<'_>) -> Vec<super::StopCondition> {
    let graph = d.graph;
    graph
        .stops
        .iter()
        .map(|stop| {
            let previous = d.ir.set_origin(Some(Origin {
                name: "stop when".into(),
                what: What::Text("the stop condition".into()),
                span: stop.span,
            }));
            let condition = d.lower(&stop.condition);
            let condition = d.ir.truth_of(condition);
            d.ir.restore_origin(previous);
            super::StopCondition {
                condition,
                span: stop.span,
            }
        })
        .collect()
}

/// The declarations that are not equations: the parameters (with the SI
/// unit of each where it is not the unit written) and the settings.
fn definitions(graph: &BondGraph, dimensions: &Dimensions) -> Definitions {
    let params = graph
        .params
        .iter()
        .enumerate()
        .map(|(i, p)| ParamInfo {
            name: p.name.clone(),
            value: p.value.clone(),
            unit: p.unit.as_ref().map(|u| u.unit.clone()),
            si_unit: match &p.unit {
                Some(w) if w.unit.is_coherent() => None,
                Some(w) => Some(si_text(&w.unit.dim)),
                None => dimensions.params.get(i).and_then(|f| si_unit(*f)),
            },
            description: p.description.clone(),
            span: p.span,
        })
        .collect();
    Definitions {
        description: graph.description.clone(),
        params,
        param_order: graph.param_order.clone(),
        settings: graph.settings.clone(),
    }
}

/// The SI unit of a dimension the model determines, named (`Pa`) or in
/// base form (`m^3/s`); `None` when it is dimensionless or nothing
/// determines it.
fn si_unit(found: Found) -> Option<String> {
    (found.determined && !found.dim.is_none()).then(|| si_text(&found.dim))
}

fn si_text(dim: &crate::units::Dim) -> String {
    crate::units::si_name(dim).map_or_else(|| dim.to_string(), str::to_string)
}

/// The unit an output is shown in: its own, or the SI form of its
/// dimension when the model determines it.
fn display_unit(written: Option<&WrittenUnit>, found: Option<Found>) -> Option<String> {
    match written {
        Some(w) => Some(w.unit.text.clone()),
        None => found.and_then(si_unit),
    }
}

/// The memo of one variable: 8 bytes with its `Option` (the tear's index
/// is a `u32`, as the IR's `Op::Tear`).
#[derive(Debug, Clone, Copy)]
enum Memo {
    InProgress,
    Done(NodeId),
    Torn(u32),
}

/// The memos of the variables, in one slot each: a bond's effort at
/// `2 b`, its flow at `2 b + 1`, signal `s` after the bonds' (an index, not
/// a hash map: every variable of the graph is looked up several times).
struct Memos {
    slots: Vec<Option<Memo>>,
    bonds: usize,
}

impl Memos {
    fn new(graph: &BondGraph) -> Memos {
        let bonds = graph.bond_count();
        Memos {
            slots: vec![None; 2 * bonds + graph.signals.len()],
            bonds,
        }
    }

    fn slot(&self, v: Var) -> usize {
        match v {
            Var::Effort(b) => 2 * b.index(),
            Var::Flow(b) => 2 * b.index() + 1,
            Var::Signal(s) => 2 * self.bonds + s.0,
        }
    }

    fn get(&self, v: &Var) -> Option<&Memo> {
        self.slots.get(self.slot(*v))?.as_ref()
    }

    fn insert(&mut self, v: Var, memo: Memo) {
        let slot = self.slot(v);
        self.slots[slot] = Some(memo);
    }
}

/// An unknown found during derivation, before it is grouped into a loop.
#[derive(Debug, Clone)]
pub(super) struct PendingTear {
    pub name: String,
    pub kind: TearKind,
    /// The state whose rate this unknown is (state-rate form of derivative causality).
    pub rate_of: Option<usize>,
    pub residual: Option<NodeId>,
    pub element: String,
    pub span: Span,
}

/// A storage port in derivative causality whose output is an unknown,
/// waiting for its residual.
#[derive(Debug, Clone, Copy)]
struct DerivativePort {
    tear: usize,
    node: NodeIndex,
    port: usize,
    bond: EdgeIndex,
}

struct Deriver<'a> {
    graph: &'a BondGraph,
    causality: &'a Causality,
    ir: Ir,
    memo: Memos,
    /// The index of each state by its element and port (`u32`s: 12 bytes
    /// an entry, not 24); read through [`Deriver::state_of`].
    state_index: HashMap<(NodeIndex, u32), u32>,
    state_ports: Vec<(NodeIndex, usize, EdgeIndex)>,
    states: Vec<StateVar>,
    tears: Vec<PendingTear>,
    derivative_ports: Vec<DerivativePort>,
    /// The tables called with time as their argument, once each.
    time_tables: Vec<super::TimeTable>,
    /// In the state-rate form of derivative causality, the unknown rate of
    /// each state involved (see [`storage`]); empty in the port form.
    rates: Vec<Option<NodeId>>,
    /// The states whose rates are unknowns, with their tears.
    rate_tears: Vec<(usize, usize)>,
    /// The energy variable of nonlinear storage in derivative causality
    /// solved by Newton iteration: the tear of each port.
    energy_tears: HashMap<(NodeIndex, usize), usize>,
    /// The differentiation context of derivative causality, made when first needed.
    time_derivative: Option<jacobian::TimeDerivative>,
    errors: Vec<Diagnostic>,
    /// Each junction's setter once found (a hub's variables would look it
    /// up once per bond, each a pass over its bonds).
    setters: HashMap<NodeIndex, Option<EdgeIndex>>,
}

impl<'a> Deriver<'a> {
    fn new(graph: &'a BondGraph, causality: &'a Causality) -> Deriver<'a> {
        let mut d = Deriver {
            graph,
            causality,
            ir: Ir::with_capacity(2 * graph.bond_count() + 64),
            memo: Memos::new(graph),
            state_index: HashMap::new(),
            state_ports: Vec::new(),
            states: Vec::new(),
            tears: Vec::new(),
            derivative_ports: Vec::new(),
            time_tables: Vec::new(),
            rates: Vec::new(),
            rate_tears: Vec::new(),
            energy_tears: HashMap::new(),
            time_derivative: None,
            errors: Vec::new(),
            setters: HashMap::new(),
        };
        let rank = breadth_first_rank(graph);
        let mut ports: Vec<_> = causality
            .storage
            .iter()
            .filter_map(|s| s.state.map(|var| (s.node, s.port, var)))
            .collect();
        ports.sort_by_key(|&(node, port, _)| (rank[node.index()], port));
        d.states.reserve_exact(ports.len());
        d.state_ports.reserve_exact(ports.len());
        for (node, port, var) in ports {
            let Some((kind, bond)) = graph.element(node).and_then(|e| {
                let bond = e.ports.get(port)?.bond?;
                Some((e.kind, bond))
            }) else {
                continue;
            };
            let index = d.states.len();
            d.state_index.insert((node, port as u32), index as u32);
            d.state_ports.push((node, port, bond));
            let element = &graph[node];
            d.states.push(StateVar {
                name: format!("{}.{}", graph.port_label(node, port), var.letter()),
                element: element.name.clone(),
                kind,
                port,
                bond: graph[bond].name.clone(),
                var,
                unit: None,
                description: element.description.as_deref().map(String::from),
                span: element.name_span,
            });
        }
        d
    }

    /// The index of the state of `node`'s port `port`, if it has one.
    fn state_of(&self, node: NodeIndex, port: usize) -> Option<usize> {
        let port = u32::try_from(port).ok()?;
        let state = self.state_index.get(&(node, port))?;
        Some(*state as usize)
    }

    fn nan(&mut self) -> NodeId {
        self.ir.num(f64::NAN)
    }

    /// The expression of a computed variable, built once.
    fn var(&mut self, v: Var) -> NodeId {
        crate::stack::guard(|| self.var_here(v))
    }

    fn var_here(&mut self, v: Var) -> NodeId {
        match self.memo.get(&v).copied() {
            Some(Memo::Done(id)) => return id,
            Some(Memo::Torn(k)) => return self.ir.tear(k as usize),
            Some(Memo::InProgress) => {
                let k = self.tears.len();
                let (element, span) = self.var_owner(v);
                self.tears.push(PendingTear {
                    name: self.var_name(v),
                    kind: TearKind::Algebraic,
                    residual: None,
                    element,
                    span,
                    rate_of: None,
                });
                self.memo.insert(v, Memo::Torn(k as u32));
                return self.ir.tear(k);
            }
            None => {}
        }
        self.memo.insert(v, Memo::InProgress);
        let value = self.compute(v);
        let result = match self.memo.get(&v).copied() {
            Some(Memo::Torn(k)) => {
                let k = k as usize;
                let tear = self.ir.tear(k);
                let previous = self.ir.set_origin(None);
                self.tears[k].residual = Some(self.ir.sub(tear, value));
                self.ir.restore_origin(previous);
                tear
            }
            _ => value,
        };
        self.memo.insert(v, Memo::Done(result));
        result
    }

    fn var_name(&self, v: Var) -> String {
        match v {
            Var::Effort(b) => format!("e[{}]", self.graph[b].name),
            Var::Flow(b) => format!("f[{}]", self.graph[b].name),
            Var::Signal(id) => self.graph.signals[id.0].name.clone(),
        }
    }

    /// The element (or signal) that computes a variable, with its span.
    fn var_owner(&self, v: Var) -> (String, Span) {
        match v {
            Var::Signal(id) => {
                let s = &self.graph.signals[id.0];
                (s.name.clone(), s.span)
            }
            Var::Effort(b) | Var::Flow(b) => match self.computing_node(v, b) {
                Some(node) => (
                    self.graph[node].name.to_string(),
                    self.graph[node].name_span,
                ),
                None => (self.graph.bond_label(b), self.graph[b].arrow_span),
            },
        }
    }

    /// The node that computes the effort or flow of `bond`.
    fn computing_node(&self, v: Var, bond: EdgeIndex) -> Option<NodeIndex> {
        let (tail, head) = self.graph.ends(bond);
        let (receiver, sender) = match self.causality.strokes[bond.index()]? {
            StrokeEnd::Tail => (tail, head),
            StrokeEnd::Head => (head, tail),
        };
        Some(match v {
            Var::Effort(_) => sender,
            _ => receiver,
        })
    }

    fn compute(&mut self, v: Var) -> NodeId {
        match v {
            Var::Signal(id) => {
                let signal = &self.graph.signals[id.0];
                let previous = self.ir.set_origin(Some(Origin {
                    name: signal.name.as_str().into(),
                    what: What::Text(format!("the signal `{}`", signal.name).into()),
                    span: signal.span,
                }));
                let value = self.lower(&signal.value);
                self.ir.restore_origin(previous);
                value
            }
            Var::Effort(bond) | Var::Flow(bond) => {
                let is_effort = matches!(v, Var::Effort(_));
                let Some(node) = self.computing_node(v, bond) else {
                    return self.nan();
                };
                let graph = self.graph;
                let what = What::BondVar {
                    effort: is_effort,
                    bond: graph[bond].name.clone(),
                };
                let span = match graph.element(node).map(|e| &e.law) {
                    Some(ElementLaw::PortLaws(laws)) => {
                        let port = graph.port_of(node, bond);
                        laws.iter()
                            .find(|l| l.port == port)
                            .map_or(graph[node].name_span, |l| l.span)
                    }
                    _ => graph[node].name_span,
                };
                let previous = self.ir.set_origin(Some(Origin {
                    name: graph[node].name.clone(),
                    what,
                    span,
                }));
                let value = match &graph[node].kind {
                    NodeKind::Junction(kind) => self.junction(node, *kind, bond, is_effort),
                    NodeKind::Element(element) => self.element(node, element, bond, is_effort),
                };
                self.ir.restore_origin(previous);
                value
            }
        }
    }

    /// A resistor law used in the causal form it is not written in: its
    /// input computed from its output, in closed form or as a tear solved
    /// by Newton iteration with the law as its residual.
    fn inverted_law(
        &mut self,
        node: NodeIndex,
        port: usize,
        bond: EdgeIndex,
        law: &crate::graph::PortLaw,
        is_effort: bool,
    ) -> NodeId {
        let output = if is_effort {
            Var::Flow(bond)
        } else {
            Var::Effort(bond)
        };
        match self.causality.inverted_law(node, port).map(|l| &l.inverse) {
            Some(Inverse::Symbolic(steps)) => {
                let y = self.var(output);
                invert::apply(steps, y, self)
            }
            Some(Inverse::Newton) => {
                let input = if is_effort {
                    Var::Effort(bond)
                } else {
                    Var::Flow(bond)
                };
                // The law's own input reads the unknown from here on.
                let (k, tear) = self.law_tear(input, node, law.span);
                let value = self.lower(&law.value);
                let y = self.var(output);
                self.set_residual(k, value, y);
                tear
            }
            None => self.nan(),
        }
    }

    /// A resistor law used as written on a loop, solved through its closed
    /// form inverse (`Causality::through_inverse`): its output is a tear,
    /// and the inverse at the tear less the law's input is the residual.
    fn law_through_inverse(
        &mut self,
        node: NodeIndex,
        bond: EdgeIndex,
        law: &crate::graph::PortLaw,
        steps: &[invert::SolveStep],
        is_effort: bool,
    ) -> NodeId {
        let (output, input) = if is_effort {
            (Var::Effort(bond), Var::Flow(bond))
        } else {
            (Var::Flow(bond), Var::Effort(bond))
        };
        // What the loop computes from the law's output reads the unknown.
        let (k, tear) = self.law_tear(output, node, law.span);
        let value = invert::apply(steps, tear, self);
        let x = self.var(input);
        self.set_residual(k, value, x);
        tear
    }

    /// A new `Law` tear for the variable `v` of the law of `node` (written
    /// at `span`): every later read of `v` is the unknown. Its residual is
    /// set by [`Self::set_residual`] once the law is built.
    fn law_tear(&mut self, v: Var, node: NodeIndex, span: Span) -> (usize, NodeId) {
        let k = self.tears.len();
        self.tears.push(PendingTear {
            name: self.var_name(v),
            kind: TearKind::Law,
            residual: None,
            element: self.graph[node].name.to_string(),
            span,
            rate_of: None,
        });
        let tear = self.ir.tear(k);
        self.memo.insert(v, Memo::Done(tear));
        (k, tear)
    }

    /// Sets the residual of tear `k` to `value - target`, built with no
    /// origin (the difference is the loop's, not a law's).
    fn set_residual(&mut self, k: usize, value: NodeId, target: NodeId) {
        let previous = self.ir.set_origin(None);
        self.tears[k].residual = Some(self.ir.sub(value, target));
        self.ir.restore_origin(previous);
    }

    /// A junction's variable: the common one copied, or the setter's signed sum.
    fn junction(
        &mut self,
        node: NodeIndex,
        kind: JunctionKind,
        bond: EdgeIndex,
        is_effort: bool,
    ) -> NodeId {
        let (graph, causality) = (self.graph, self.causality);
        let setter = *self
            .setters
            .entry(node)
            .or_insert_with(|| junction_setter(graph, causality, node));
        let Some(setter) = setter else {
            return self.nan();
        };
        let common_is_effort = kind == JunctionKind::Zero;
        let common = |b| {
            if common_is_effort {
                Var::Effort(b)
            } else {
                Var::Flow(b)
            }
        };
        let summed = |b| {
            if common_is_effort {
                Var::Flow(b)
            } else {
                Var::Effort(b)
            }
        };
        if is_effort == common_is_effort {
            if bond == setter {
                return self.nan();
            }
            return self.var(common(setter));
        }
        if bond != setter {
            return self.nan();
        }
        // Inward sum equals outward sum, solved for the setter's term.
        let setter_in = self.graph.is_inward(node, setter);
        let mut sum: Option<NodeId> = None;
        for other in self.graph.bonds_at(node) {
            if other == setter {
                continue;
            }
            let term = self.var(summed(other));
            let plus = self.graph.is_inward(node, other) != setter_in;
            sum = Some(match (sum, plus) {
                (None, true) => term,
                (None, false) => self.ir.neg(term),
                (Some(s), true) => self.ir.add(s, term),
                (Some(s), false) => self.ir.sub(s, term),
            });
        }
        sum.unwrap_or_else(|| self.ir.num(0.0))
    }

    fn element(
        &mut self,
        node: NodeIndex,
        element: &Element,
        bond: EdgeIndex,
        is_effort: bool,
    ) -> NodeId {
        let port = self.graph.port_of(node, bond);
        let port_bond = |p: usize| element.ports.get(p).and_then(|port| port.bond);
        match &element.law {
            ElementLaw::Source { var, value } => {
                if (*var == PortVariable::Effort) == is_effort {
                    self.lower(value)
                } else {
                    self.nan()
                }
            }
            ElementLaw::LinearR { r } => {
                let r = self.lower(r);
                if is_effort {
                    let f = self.var(Var::Flow(bond));
                    self.ir.mul(r, f)
                } else {
                    let e = self.var(Var::Effort(bond));
                    self.ir.div(e, r)
                }
            }
            ElementLaw::LinearC { c: k } | ElementLaw::LinearI { i: k } => {
                let is_c = matches!(element.law, ElementLaw::LinearC { .. });
                match self.state_of(node, port) {
                    Some(s) if is_effort == is_c => {
                        let x = self.ir.state(s);
                        let k = self.lower(k);
                        self.ir.div(x, k)
                    }
                    None if is_effort != is_c => self.derivative_output(node, port, bond),
                    _ => self.nan(),
                }
            }
            ElementLaw::Transformer { modulus } | ElementLaw::Gyrator { modulus } => {
                let (Some(b1), Some(b2)) = (port_bond(0), port_bond(1)) else {
                    return self.nan();
                };
                let m = self.lower(modulus);
                let first = bond == b1;
                let transformer = matches!(element.law, ElementLaw::Transformer { .. });
                // TF: e1 = m e2, f2 = m f1. GY: e1 = r f2, e2 = r f1.
                let (input, multiply) = match (transformer, first, is_effort) {
                    (true, true, true) => (Var::Effort(b2), true),
                    (true, false, true) => (Var::Effort(b1), false),
                    (true, true, false) => (Var::Flow(b2), false),
                    (true, false, false) => (Var::Flow(b1), true),
                    (false, true, true) => (Var::Flow(b2), true),
                    (false, false, true) => (Var::Flow(b1), true),
                    (false, true, false) => (Var::Effort(b2), false),
                    (false, false, false) => (Var::Effort(b1), false),
                };
                let x = self.var(input);
                if multiply {
                    self.ir.mul(m, x)
                } else {
                    self.ir.div(x, m)
                }
            }
            ElementLaw::PortLaws(laws) => {
                let Some(law) = laws.iter().find(|l| l.port == port) else {
                    return self.nan();
                };
                let defines_effort = law.target == PortVariable::Effort;
                if element.kind.is_storage() {
                    let Some(s) = self.state_of(node, port) else {
                        // Derivative causality: the port gives the other variable.
                        return if is_effort != defines_effort {
                            self.derivative_output(node, port, bond)
                        } else {
                            self.nan()
                        };
                    };
                    let state_var = self.states[s].var;
                    if is_effort != defines_effort {
                        return self.nan();
                    }
                    if matches!(state_var, PortVariable::Effort | PortVariable::Flow) {
                        self.ir.state(s)
                    } else {
                        self.lower(&law.value)
                    }
                } else if defines_effort == is_effort {
                    match self.causality.through_inverse(node, port) {
                        Some(steps) => self.law_through_inverse(node, bond, law, steps, is_effort),
                        None => self.lower(&law.value),
                    }
                } else {
                    self.inverted_law(node, port, bond, law, is_effort)
                }
            }
        }
    }
}

/// The rank of each node in a breadth-first walk of the graph (bonds
/// undirected) from the first element, then from each node not yet reached.
fn breadth_first_rank(graph: &BondGraph) -> Vec<usize> {
    let n = graph.node_count();
    let mut rank = vec![usize::MAX; n];
    let mut next = 0;
    let first_element = graph.nodes().find(|&v| graph.element(v).is_some());
    let starts = first_element.into_iter().chain(graph.nodes());
    let mut queue = VecDeque::new();
    for start in starts {
        if rank[start.index()] != usize::MAX {
            continue;
        }
        rank[start.index()] = next;
        next += 1;
        queue.push_back(start);
        while let Some(v) = queue.pop_front() {
            for bond in graph.bonds_at(v) {
                let (tail, head) = graph.ends(bond);
                let w = if tail == v { head } else { tail };
                if rank[w.index()] == usize::MAX {
                    rank[w.index()] = next;
                    next += 1;
                    queue.push_back(w);
                }
            }
        }
    }
    rank
}
