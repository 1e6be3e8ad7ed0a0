//! Storage ports: the state derivatives, derivative causality, energy
//! variables and initial values.
//!
//! A storage port in integral causality gives its state's derivative
//! (`dq/dt = f` into a C, the rate law in rate form). One in derivative
//! causality has its energy variable imposed (`q = c e` for a linear C,
//! `q = g^-1(e)` for a law in closed form or solved by Newton iteration),
//! and its output is that variable's time derivative, found by the chain
//! rule through the derivatives of the states, which may depend on the
//! output itself. The unknowns of that system are the outputs of the ports
//! (the port form: `f3 = (Q - f3)*C2/C1`), or, when fewer, the rates of the
//! states the energy variables use (the state-rate form: a 0-junction with
//! N compliances has one such rate, where the port form has N - 1 unknowns
//! coupled by a dense matrix). [`Deriver::plan_derivative_causality`]
//! chooses before anything is derived. This module builds expressions only.

use super::{jacobian, DerivativePort, Deriver, PendingTear, Var};
use crate::causality::{invert, Inverse};
use crate::diagnostics::{codes, Diagnostic};
use crate::equations::ir::{Fn1, Ir, NodeId, Op, Origin, What};
use crate::equations::{StateScaleDecl, TearKind};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::graph::{ElementLaw, PortLaw};
use crate::syntax::ast::{ElementKind, PortVariable};

/// The output of a storage port in derivative causality.
enum Output {
    /// Its value.
    Value(NodeId),
    /// A residual that is zero at the value of the port's unknown output.
    Residual(NodeId),
    /// Not computable (reported).
    Failed,
}

impl Deriver<'_> {
    /// The storage ports in derivative causality, as (node, port, bond).
    fn derivative_ports_of_causality(&self) -> Vec<(NodeIndex, usize, EdgeIndex)> {
        self.causality
            .storage
            .iter()
            .filter(|s| !s.integral)
            .filter_map(|s| {
                let bond = self.graph.element(s.node)?.ports.get(s.port)?.bond?;
                Some((s.node, s.port, bond))
            })
            .collect()
    }

    /// The law of a storage port, when it is written as one.
    fn storage_law(&self, node: NodeIndex, port: usize) -> Option<&PortLaw> {
        match &self.graph.element(node)?.law {
            ElementLaw::PortLaws(laws) => laws.iter().find(|l| l.port == port),
            _ => None,
        }
    }

    /// The variable imposed on a storage port: the effort of a C, the flow of an I.
    fn imposed(&mut self, node: NodeIndex, bond: EdgeIndex) -> NodeId {
        let is_c = self
            .graph
            .element(node)
            .is_some_and(|e| e.kind == ElementKind::C);
        self.var(if is_c {
            Var::Effort(bond)
        } else {
            Var::Flow(bond)
        })
    }

    /// Chooses the unknowns of derivative causality: the ports' outputs, or
    /// the rates of the states their imposed variables use, whichever are
    /// fewer (the ports on a tie).
    pub(super) fn plan_derivative_causality(&mut self) {
        let ports = self.derivative_ports_of_causality();
        if ports.is_empty() {
            return;
        }
        let mut used = vec![false; self.states.len()];
        let mut seen = foldhash::HashSet::default();
        let mut tears = false;
        for &(node, _, bond) in &ports {
            let imposed = self.imposed(node, bond);
            let mut stack = vec![imposed];
            while let Some(id) = stack.pop() {
                if !seen.insert(id) || self.ir.node(id).flags.constant {
                    continue;
                }
                match self.ir.op(id) {
                    Op::State(s) => used[s as usize] = true,
                    Op::Tear(_) => tears = true,
                    op => stack.extend(op.args()),
                }
            }
        }
        let n_used = used.iter().filter(|&&u| u).count();
        if tears || n_used >= ports.len() {
            return;
        }
        self.rates = vec![None; self.states.len()];
        for (s, _) in used.iter().enumerate().filter(|(_, &u)| u) {
            let k = self.tears.len();
            let state = &self.states[s];
            self.tears.push(PendingTear {
                name: format!("d{}/dt", state.name),
                kind: TearKind::Derivative,
                residual: None,
                element: state.element.to_string(),
                span: state.span,
                rate_of: Some(s),
            });
            self.rates[s] = Some(self.ir.tear(k));
            self.rate_tears.push((s, k));
        }
    }

    /// Whether the port's output must be an unknown even in the state-rate
    /// form: a rate law solved for its output by Newton iteration.
    fn needs_port_unknown(&self, node: NodeIndex, port: usize) -> bool {
        let rate = self.storage_law(node, port).is_some_and(|l| l.rate);
        let newton = matches!(
            self.causality.inverted_law(node, port).map(|l| &l.inverse),
            Some(Inverse::Newton)
        );
        self.rates.is_empty() || (rate && newton)
    }

    /// The output of a storage port in derivative causality: the flow of a
    /// C, the effort of an I.
    pub(super) fn derivative_output(
        &mut self,
        node: NodeIndex,
        port: usize,
        bond: EdgeIndex,
    ) -> NodeId {
        if self.needs_port_unknown(node, port) {
            return self.derivative_tear(node, port, bond);
        }
        let rates: Vec<NodeId> = (0..self.rates.len())
            .map(|s| self.rates[s].unwrap_or_else(|| self.ir.num(f64::NAN)))
            .collect();
        match self.derivative_law(node, port, bond, &rates) {
            Output::Value(v) => v,
            Output::Residual(_) | Output::Failed => self.nan(),
        }
    }

    /// The unknown output of a storage port in derivative causality.
    fn derivative_tear(&mut self, node: NodeIndex, port: usize, bond: EdgeIndex) -> NodeId {
        let k = self.tears.len();
        let is_c = self
            .graph
            .element(node)
            .is_some_and(|e| e.kind == ElementKind::C);
        let name = format!(
            "{}.{}",
            self.graph.port_label(node, port),
            if is_c { "f" } else { "e" }
        );
        self.tears.push(PendingTear {
            name,
            kind: TearKind::Derivative,
            residual: None,
            element: self.graph[node].name.to_string(),
            span: self.graph[node].name_span,
            rate_of: None,
        });
        self.derivative_ports.push(DerivativePort {
            tear: k,
            node,
            port,
            bond,
        });
        self.ir.tear(k)
    }

    /// `x` or `-x` by the direction of the bond: a storage law's energy
    /// variable grows with the flow (effort) into the element.
    fn toward_element(&mut self, node: NodeIndex, bond: EdgeIndex, x: NodeId) -> NodeId {
        if self.graph.is_inward(node, bond) {
            x
        } else {
            self.ir.neg(x)
        }
    }

    /// The output of a storage port in derivative causality from the rates
    /// of the states (`rates[s]`: the derivative of state `s`, or its unknown).
    fn derivative_law(
        &mut self,
        node: NodeIndex,
        port: usize,
        bond: EdgeIndex,
        rates: &[NodeId],
    ) -> Output {
        let graph = self.graph;
        let element = graph.element(node).expect("an element");
        let imposed = self.imposed(node, bond);
        if self.ir.node(imposed).flags.uses_tear {
            self.errors.push(
                Diagnostic::error(
                    codes::UNSUPPORTED,
                    format!(
                        "the derivative causality of `{}` goes through an algebraic loop or another storage element in derivative causality",
                        graph[node].name
                    ),
                )
                .with_primary(graph[node].name_span, "its energy variable depends on a loop")
                .with_note("bgc solves derivative causality only when the element's effort (flow for an I) is an expression of the states")
                .with_help("add a small storage element or a resistor that decouples it"),
            );
            return Output::Failed;
        }
        let rate_of = |d: &mut Self, x: NodeId| {
            let mut td = d
                .time_derivative
                .take()
                .unwrap_or_else(|| jacobian::TimeDerivative::new(d.states.len()));
            let rate = td.of(&mut d.ir, x, rates);
            d.time_derivative = Some(td);
            rate
        };
        match &element.law {
            ElementLaw::LinearC { c: k } | ElementLaw::LinearI { i: k } => {
                let k = self.lower(k);
                let energy = self.ir.mul(k, imposed);
                let rate = rate_of(self, energy);
                Output::Value(self.toward_element(node, bond, rate))
            }
            ElementLaw::PortLaws(_) => {
                let Some(law) = self.storage_law(node, port).cloned() else {
                    return Output::Failed;
                };
                let inverse = self
                    .causality
                    .inverted_law(node, port)
                    .map(|l| l.inverse.clone());
                match (law.rate, inverse) {
                    // e = g(q): q = g^-1(e), the output its rate.
                    (false, Some(Inverse::Symbolic(steps))) => {
                        let energy = invert::apply(&steps, imposed, self);
                        let rate = rate_of(self, energy);
                        Output::Value(self.toward_element(node, bond, rate))
                    }
                    (false, Some(Inverse::Newton)) => {
                        // dq/dt = (de/dt) / g'(q), q the unknown solving g(q) = e.
                        let q = self.energy_tear(node, port, bond);
                        let Op::Tear(k) = self.ir.op(q) else {
                            return Output::Failed;
                        };
                        let g = self.lower(&law.value);
                        let slope = jacobian::partial(&mut self.ir, g, k as usize);
                        let imposed_rate = rate_of(self, imposed);
                        let inverse = self.ir.call1(Fn1::SafeRecip, slope);
                        let rate = self.ir.mul(imposed_rate, inverse);
                        Output::Value(self.toward_element(node, bond, rate))
                    }
                    // der(e) = g(e, f): the output solves g(e, f) = de/dt.
                    (true, Some(Inverse::Symbolic(steps))) => {
                        let y = rate_of(self, imposed);
                        Output::Value(invert::apply(&steps, y, self))
                    }
                    (true, Some(Inverse::Newton)) => {
                        let y = rate_of(self, imposed);
                        let g = self.lower(&law.value);
                        Output::Residual(self.ir.sub(g, y))
                    }
                    (_, None) => Output::Failed,
                }
            }
            _ => Output::Failed,
        }
    }

    /// The energy variable of a nonlinear storage port in derivative
    /// causality whose law is solved by Newton iteration: a tear with the
    /// law as its residual, `g(q) - e`.
    fn energy_tear(&mut self, node: NodeIndex, port: usize, bond: EdgeIndex) -> NodeId {
        if let Some(&k) = self.energy_tears.get(&(node, port)) {
            return self.ir.tear(k);
        }
        let k = self.tears.len();
        let element = self.graph.element(node).expect("an element");
        let letter = if element.kind == ElementKind::C {
            "q"
        } else {
            "p"
        };
        let span = self
            .storage_law(node, port)
            .map_or(self.graph[node].name_span, |l| l.span);
        self.tears.push(PendingTear {
            name: format!("{}.{letter}", self.graph.port_label(node, port)),
            kind: TearKind::Law,
            residual: None,
            element: self.graph[node].name.to_string(),
            span,
            rate_of: None,
        });
        self.energy_tears.insert((node, port), k);
        let tear = self.ir.tear(k);
        if let Some(law) = self.storage_law(node, port).cloned() {
            let g = self.lower(&law.value);
            let imposed = self.imposed(node, bond);
            let previous = self.ir.set_origin(None);
            self.tears[k].residual = Some(self.ir.sub(g, imposed));
            self.ir.restore_origin(previous);
        }
        tear
    }

    /// `dx_s/dt` for state `s`.
    pub(super) fn state_derivative(&mut self, s: usize) -> NodeId {
        let (node, port, bond) = self.state_ports[s];
        let graph = self.graph;
        let element = graph.element(node).expect("states belong to elements");
        let rate_law = match &element.law {
            ElementLaw::PortLaws(laws) => laws.iter().find(|l| l.port == port && l.rate),
            _ => None,
        };
        let previous = self.ir.set_origin(Some(Origin {
            name: graph[node].name.clone(),
            what: What::Derivative(self.states[s].name.as_str().into()),
            span: rate_law.map_or(graph[node].name_span, |l| l.span),
        }));
        let value = match rate_law {
            Some(law) => self.lower(&law.value),
            None => {
                // dq/dt = f into a C, dp/dt = e into an I.
                let v = if element.kind == ElementKind::C {
                    Var::Flow(bond)
                } else {
                    Var::Effort(bond)
                };
                let x = self.var(v);
                self.toward_element(node, bond, x)
            }
        };
        self.ir.restore_origin(previous);
        value
    }

    /// The residuals of derivative causality: in the port form, each
    /// port's unknown minus its output computed from the state derivatives
    /// (which contain the unknowns); in the state-rate form, each rate
    /// unknown minus its state's derivative. The system is linear in the
    /// unknowns when the elements between are linear.
    pub(super) fn derivative_residuals(&mut self, derivatives: &[NodeId]) {
        for (s, k) in self.rate_tears.clone() {
            let tear = self.ir.tear(k);
            self.tears[k].residual = Some(self.ir.sub(tear, derivatives[s]));
        }
        let rates: Vec<NodeId> = if self.rates.is_empty() {
            derivatives.to_vec()
        } else {
            (0..self.rates.len())
                .map(|s| self.rates[s].unwrap_or(derivatives[s]))
                .collect()
        };
        for port in self.derivative_ports.clone() {
            let graph = self.graph;
            let previous = self.ir.set_origin(Some(Origin {
                name: graph[port.node].name.clone(),
                what: What::Text(
                    format!("the derivative causality of `{}`", graph[port.node].name).into(),
                ),
                span: graph[port.node].name_span,
            }));
            let tear = self.ir.tear(port.tear);
            let residual = match self.derivative_law(port.node, port.port, port.bond, &rates) {
                Output::Value(v) => self.ir.sub(tear, v),
                Output::Residual(r) => r,
                Output::Failed => {
                    let nan = self.nan();
                    self.ir.sub(tear, nan)
                }
            };
            self.tears[port.tear].residual = Some(residual);
            self.ir.restore_origin(previous);
        }
    }

    /// The initial value of each state: `init`, converted from `e` or `f`
    /// for a linear element (`q = c e`, `p = i f`), default 0; and the
    /// declared scale of each state, converted the same way.
    pub(super) fn initial_values(&mut self) -> (Vec<NodeId>, Vec<Option<StateScaleDecl>>) {
        let graph = self.graph;
        let mut init: Vec<NodeId> = (0..self.states.len()).map(|_| self.ir.num(0.0)).collect();
        let mut scales = vec![None; self.states.len()];
        for given in &graph.inits {
            let previous = self.ir.set_origin(Some(Origin {
                name: graph[given.node].name.clone(),
                what: What::Text("an initial value".into()),
                span: given.span,
            }));
            let Some(s) = self.state_of(given.node, given.port) else {
                if given.default {
                    // A submodel's start value, for when it has a state.
                    self.ir.restore_origin(previous);
                    continue;
                }
                self.errors.push(
                    Diagnostic::error(
                        codes::BAD_INIT,
                        format!("`{}` has no state of its own", graph.port_label(given.node, given.port)),
                    )
                    .with_primary(given.span, "not a state")
                    .with_note("the element is in derivative causality: its energy variable follows the others"),
                );
                continue;
            };
            let value = self.lower(&given.value);
            let scale = given.scale.as_ref().map(|sc| (sc, self.lower(&sc.value)));
            let state_var = self.states[s].var;
            // `q = c e`, `p = i f`: the factor from the given variable to the state.
            let factor = if given.var == state_var {
                Some(None)
            } else {
                match graph.element(given.node).map(|e| &e.law) {
                    Some(ElementLaw::LinearC { c: k }) | Some(ElementLaw::LinearI { i: k }) => {
                        Some(Some(self.lower(k)))
                    }
                    _ => None,
                }
            };
            let convert = |ir: &mut Ir, v: NodeId, k: Option<NodeId>| match k {
                Some(k) => ir.mul(k, v),
                None => v,
            };
            match factor {
                Some(k) => {
                    init[s] = convert(&mut self.ir, value, k);
                    scales[s] = scale.map(|(sc, v)| StateScaleDecl {
                        kind: sc.kind,
                        value: convert(&mut self.ir, v, k),
                        span: sc.span,
                    });
                }
                None => self.errors.push(
                    Diagnostic::error(
                        codes::BAD_INIT,
                        format!(
                            "the state of `{}` is `{}`, which cannot be computed from `{}`",
                            graph.port_label(given.node, given.port),
                            state_var.letter(),
                            given.var.letter()
                        ),
                    )
                    .with_primary(given.span, "not the state variable")
                    .with_note(
                        "only a linear element converts between its effort (flow) and its state",
                    )
                    .with_help(format!("give `{}` instead", self.states[s].name)),
                ),
            }
            self.ir.restore_origin(previous);
        }
        (init, scales)
    }

    /// `q` of a C or `p` of an I: the state, or, in derivative causality,
    /// `c e` / `i f` for a linear element and the law solved for it for a
    /// nonlinear one.
    pub(super) fn energy_variable(
        &mut self,
        node: NodeIndex,
        port: usize,
        var: PortVariable,
    ) -> NodeId {
        if let Some(s) = self.state_of(node, port) {
            if self.states[s].var == var {
                return self.ir.state(s);
            }
        }
        let Some(element) = self.graph.element(node) else {
            return self.nan();
        };
        let Some(bond) = element.ports.get(port).and_then(|p| p.bond) else {
            return self.nan();
        };
        if self.state_of(node, port).is_some() {
            // Integral causality in rate form: no energy variable.
            return self.nan();
        }
        match (&element.law, var) {
            (ElementLaw::LinearC { c: k }, PortVariable::Displacement)
            | (ElementLaw::LinearI { i: k }, PortVariable::Momentum) => {
                let k = self.lower(k);
                let x = self.imposed(node, bond);
                self.ir.mul(k, x)
            }
            (ElementLaw::PortLaws(_), PortVariable::Displacement | PortVariable::Momentum) => {
                match self.causality.inverted_law(node, port).map(|l| &l.inverse) {
                    Some(Inverse::Symbolic(steps)) => {
                        let steps = steps.clone();
                        let x = self.imposed(node, bond);
                        invert::apply(&steps, x, self)
                    }
                    Some(Inverse::Newton) => self.energy_tear(node, port, bond),
                    None => self.nan(),
                }
            }
            _ => self.nan(),
        }
    }
}
