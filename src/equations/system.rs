//! The compiled model: [`Equations::compile`] and the solver interface.
//!
//! A [`Model`] holds one tape per job (right-hand side, Jacobian, switching
//! functions, outputs, bond variables), the initial state and the time
//! events, all for one set of parameter values, and implements
//! [`crate::runtime::solver::OdeSystem`]. After a non-finite derivative it can
//! name the law that produced it ([`Model::diagnose`]). It never prints.

use super::ir::Origin;
use super::tape::{mode_of, Cause, Culprit, LoopSolveFailure, Tape};
use super::Equations;
use crate::diagnostics::{codes, number, Diagnostic};
use crate::runtime::model::{input_step_limit, order_events, scatter_band, scatter_dense};
use crate::runtime::solver::linear::band_pays;
use crate::runtime::solver::tolerance::StateScale;
use crate::runtime::solver::OdeSystem;
use crate::syntax::ast::ScaleKind;
use crate::syntax::Span;

/// Why a model could not be compiled.
#[derive(Debug, Clone, PartialEq)]
pub enum CompileError {
    /// A parameter value is infinite or NaN.
    NonFiniteParam {
        /// The parameter's name.
        name: String,
        /// The span of its name in its declaration.
        span: Span,
        /// What it evaluated to.
        value: f64,
    },
    /// An initial value is infinite or NaN.
    NonFiniteInit {
        /// The state's name (`C14.q`).
        state: String,
        /// The state's element in its declaration.
        span: Span,
        /// What it evaluated to.
        value: f64,
    },
    /// A declared `nominal` or `atol` is not a positive number.
    BadScale {
        /// The state's name.
        state: String,
        /// Which of the two was declared.
        kind: ScaleKind,
        /// From the keyword to the end of the value.
        span: Span,
        /// What it evaluated to, in the state's SI unit.
        value: f64,
    },
}

impl CompileError {
    /// The diagnostic.
    pub fn to_diagnostic(&self) -> Diagnostic {
        match self {
            CompileError::NonFiniteParam { name, span, value } => Diagnostic::error(
                codes::NON_FINITE_PARAMETER,
                format!("the parameter `{name}` is {value}"),
            )
            .with_primary(*span, "declared here"),
            CompileError::NonFiniteInit { state, span, value } => Diagnostic::error(
                codes::NON_FINITE_VALUE,
                format!("the initial value of `{state}` is {value}"),
            )
            .with_primary(*span, "this state"),
            CompileError::BadScale {
                state,
                kind,
                span,
                value,
            } => {
                let what = match kind {
                    ScaleKind::Nominal => "nominal value",
                    ScaleKind::Atol => "absolute tolerance",
                };
                Diagnostic::error(
                    codes::BAD_STATE_SCALE,
                    format!("the {what} of `{state}` must be a positive number, not {value}"),
                )
                .with_primary(*span, "not positive")
                .with_note(
                    "a state's scale is a magnitude: positive and finite, of the dimension of the state (shown here in SI)",
                )
            }
        }
    }
}

/// A loop that could not be solved, with what is needed to report it.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopFailure {
    /// What the solve found.
    pub failure: LoopSolveFailure,
    /// The elements on the loop, quoted.
    pub elements: Vec<String>,
    /// The loop's unknowns, quoted (`` `e[4]` ``).
    pub unknowns: Vec<String>,
    /// Where the loop is torn ([`super::Loop::span`]).
    pub span: Span,
}

impl LoopFailure {
    /// The diagnostic (`E0040`).
    pub fn to_diagnostic(&self) -> Diagnostic {
        let f = &self.failure;
        let why = if f.singular {
            "its matrix is singular".to_string()
        } else if f.stuck {
            format!(
                "after {} Newton iterations no step lowers its residual {:e}: the laws are not finite or grow along the whole step",
                f.iterations, f.residual
            )
        } else if f.residual.is_finite() {
            format!(
                "no convergence in {} Newton iterations, residual {:e}",
                f.iterations, f.residual
            )
        } else {
            "its residual is not finite".to_string()
        };
        Diagnostic::error(
            codes::LOOP_NOT_CONVERGED,
            format!(
                "the algebraic loop through {} could not be solved at t = {}",
                self.elements.join(", "),
                number(f.t)
            ),
        )
        .with_primary(self.span, "the loop is torn here")
        .with_note(format!("unknowns {}: {why}", self.unknowns.join(", ")))
        .with_help("check the laws on the loop for a point without solution, or add a small storage element that breaks the loop")
    }
}

/// The first non-finite value of a right-hand-side evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct NonFinite {
    /// The time of the evaluation \[s\].
    pub t: f64,
    /// The value: NaN or infinite.
    pub value: f64,
    /// The element, signal or output whose law produced it, and the law's span.
    pub origin: Option<Origin>,
    /// The operation that produced it and what it was given, when known.
    pub cause: Option<Cause>,
}

impl NonFinite {
    /// The diagnostic (`E0042`), with a note on the operation and a help
    /// for it when the cause is known, a general help otherwise.
    pub fn to_diagnostic(&self) -> Diagnostic {
        let d = self.headline();
        match self.cause.map(explain_cause) {
            Some((note, help)) => d.with_note(note).with_help(help),
            None => d.with_help(GENERAL_HELP),
        }
    }

    fn headline(&self) -> Diagnostic {
        match &self.origin {
            Some(o) => Diagnostic::error(
                codes::NON_FINITE_VALUE,
                format!(
                    "`{}` produced {} at t = {}",
                    o.name,
                    self.value,
                    number(self.t)
                ),
            )
            .with_primary(o.span, format!("while computing {}", o.what)),
            None => Diagnostic::error(
                codes::NON_FINITE_VALUE,
                format!("a derivative is {} at t = {}", self.value, number(self.t)),
            ),
        }
    }
}

/// The help of a non-finite value whose operation is not known.
pub const GENERAL_HELP: &str = "look for a law that divides by a state that reaches zero, or takes the square root or logarithm of a negative value";

/// The note (what the operation was given) and the help (a form of the law
/// that does not fail there) for the operation that failed.
fn explain_cause(cause: Cause) -> (String, &'static str) {
    match cause {
        Cause::Sqrt(a) => (
            format!("it took the square root of {}", number(a)),
            "a square root of a quantity that can cross zero: write `sqrt(max(u, 0))` where the law holds on one side only (an orifice that closes, a tank that empties), or `sign(u)*sqrt(abs(u))` or `ssqrt(u, u_tr)` for a flow that can reverse",
        ),
        Cause::Log(a) => (
            format!("it took the logarithm of {}", number(a)),
            "a logarithm of a quantity that reaches zero: bound its argument (`ln(max(u, u_min))`), or end the run before it (`stop when`)",
        ),
        Cause::Div { num, den } => (
            format!("it divided {} by {}", number(num), number(den)),
            "a division by a quantity that reaches zero (a volume or a gap that closes): bound the divisor (`max(V, V_min)`), add what keeps it away from zero, or end the run before it (`stop when`)",
        ),
        Cause::Pow { base, exp } => (
            format!("it raised {} to the power {}", number(base), number(exp)),
            "a power of a quantity that can cross zero: write `sign(u)*abs(u)^p` for an odd law, or `max(u, 0)^p` where it holds on one side only",
        ),
        Cause::Overflow => (
            "the value grew past the largest double (about 1.8e308)".to_string(),
            "a value that grows without bound (an `exp` of a large argument, a product of large values): check the units and values of the law's parameters",
        ),
    }
}

/// A compiled model for one set of parameter values.
///
/// Invariants: `x0.len() == n_states`; `jac_positions` matches the roots of
/// the Jacobian tape; `time_events` is sorted, finite and without duplicates.
#[derive(Debug, Clone)]
pub struct Model {
    /// The number of states.
    pub n_states: usize,
    /// The number of switching functions (the length of `modes`).
    pub n_switches: usize,
    /// The states' names ([`super::StateVar::name`]), in state order.
    pub state_names: Vec<String>,
    /// The outputs' names, in order.
    pub output_names: Vec<String>,
    /// The initial state, for these parameter values.
    pub x0: Vec<f64>,
    /// What the model declares about each state's scale (`nominal`, `atol`).
    pub state_scales: Vec<StateScale>,
    /// The times known in advance at which a switching function changes
    /// sign (`g = t - c`) or a time table crosses a breakpoint \[s\].
    pub time_events: Vec<f64>,
    /// The angular rate of each of [`super::Equations::periodic`] whose
    /// rate is constant (their prefix) for these parameter values
    /// \[rad/s\]; the step they allow is [`OdeSystem::input_step_limit`].
    pub periodic_rates: Vec<f64>,
    /// `(row, col)` of each Jacobian nonzero.
    pub jac_positions: Vec<(usize, usize)>,
    /// `(lower, upper)` bandwidth of the Jacobian in the state order.
    pub band: (usize, usize),
    rhs: Tape,
    jac: Tape,
    switch_tape: Tape,
    output_tape: Tape,
    /// The outputs in frozen modes, for rows on a surface (empty without
    /// switching functions).
    output_frozen: Tape,
    bond_tape: Tape,
    /// The `stop when` conditions, with the true signs.
    stop_tape: Tape,
    /// The rates of the periodic inputs that vary (`Periodic::varies`),
    /// with the true signs, and their values at the last time asked
    /// ([`OdeSystem::varying_step_limit`]).
    varying_tape: Tape,
    varying_rates: Vec<f64>,
    origins: Origins,
    modes_scratch: Vec<i8>,
}

/// Where each IR node came from and what each loop is, for messages.
#[derive(Debug, Clone)]
struct Origins {
    origins: Vec<Origin>,
    node_origins: Vec<Option<u32>>,
    /// Per loop: its elements and unknowns (quoted) and its span.
    loops: Vec<(Vec<String>, Vec<String>, Span)>,
}

impl Origins {
    fn describe_loop(&self, failure: LoopSolveFailure) -> LoopFailure {
        let (elements, unknowns, span) = self.loops[failure.loop_index].clone();
        LoopFailure {
            failure,
            elements,
            unknowns,
            span,
        }
    }

    fn explain(&self, culprit: Culprit, t: f64) -> Result<NonFinite, LoopFailure> {
        match culprit {
            Culprit::Node { node, value, cause } => {
                let origin = self
                    .node_origins
                    .get(node.index())
                    .copied()
                    .flatten()
                    .and_then(|o| self.origins.get(o as usize).cloned());
                Ok(NonFinite {
                    t,
                    value,
                    origin,
                    cause,
                })
            }
            Culprit::Loop(f) => Err(self.describe_loop(f)),
        }
    }
}

impl Equations {
    /// Compiles the tapes for `params` (one value per [`Definitions::params`](super::Definitions::params),
    /// e.g. from [`crate::graph::BondGraph::param_values`]).
    ///
    /// # Panics
    /// If `params.len()` differs from the number of parameters (a caller bug).
    pub fn compile(&self, params: &[f64]) -> Result<Model, CompileError> {
        self.check_params(params)?;
        let (x0, state_scales) = self.initial_values(params)?;
        let time_events = self.time_events(params);
        let periodic_rates = self.periodic_rates(params);
        let jac_roots: Vec<_> = self.jacobian.entries.iter().map(|e| e.value).collect();
        let switch_roots: Vec<_> = self.ir.switches.iter().map(|s| s.g).collect();
        let output_roots: Vec<_> = self.outputs.iter().map(|o| o.value).collect();
        let bond_roots: Vec<_> = self.bonds.iter().flat_map(|b| [b.effort, b.flow]).collect();
        let stop_roots: Vec<_> = self.stops.iter().map(|s| s.condition).collect();
        let varying_roots = self.periodic_rate_nodes(true);
        Ok(Model {
            n_states: self.states.len(),
            n_switches: self.ir.switches.len(),
            state_names: self.states.iter().map(|s| s.name.clone()).collect(),
            output_names: self.outputs.iter().map(|o| o.name.clone()).collect(),
            x0,
            state_scales,
            time_events,
            periodic_rates,
            jac_positions: self
                .jacobian
                .entries
                .iter()
                .map(|e| (e.row, e.col))
                .collect(),
            band: (self.jacobian.lower, self.jacobian.upper),
            rhs: Tape::compile(self, params, &self.derivatives, true),
            jac: Tape::compile(self, params, &jac_roots, true),
            switch_tape: Tape::compile(self, params, &switch_roots, false),
            output_tape: Tape::compile(self, params, &output_roots, false),
            output_frozen: Tape::compile(
                self,
                params,
                if self.ir.switches.is_empty() {
                    &[]
                } else {
                    &output_roots
                },
                true,
            ),
            bond_tape: Tape::compile(self, params, &bond_roots, false),
            stop_tape: Tape::compile(self, params, &stop_roots, false),
            varying_tape: Tape::compile(self, params, &varying_roots, false),
            varying_rates: vec![0.0; varying_roots.len()],
            origins: self.origins(),
            modes_scratch: vec![0; self.ir.switches.len()],
        })
    }

    /// Every parameter value is finite (`E0014` names the first that is not).
    ///
    /// # Panics
    /// If `params.len()` differs from the number of parameters.
    fn check_params(&self, params: &[f64]) -> Result<(), CompileError> {
        assert_eq!(
            params.len(),
            self.definitions.params.len(),
            "one value per parameter of the model"
        );
        match self
            .definitions
            .params
            .iter()
            .zip(params)
            .find(|(_, v)| !v.is_finite())
        {
            Some((p, &v)) => Err(CompileError::NonFiniteParam {
                name: p.name.clone(),
                span: p.span,
                value: v,
            }),
            None => Ok(()),
        }
    }

    /// The initial state and the declared scale of each state, from one
    /// tape over the `init` expressions followed by the declared `nominal`
    /// and `atol` expressions (in state order). Every initial value is
    /// finite and every declared scale finite and positive, or the first
    /// that is not is the error.
    fn initial_values(&self, params: &[f64]) -> Result<(Vec<f64>, Vec<StateScale>), CompileError> {
        let n = self.states.len();
        let mut constants: Vec<_> = self.init.clone();
        constants.extend(self.scales.iter().flatten().map(|d| d.value));
        let mut init_tape = Tape::compile(self, params, &constants, false);
        init_tape.run(0.0, &vec![0.0; n], &[]);
        let x0: Vec<f64> = (0..n).map(|i| init_tape.root(i)).collect();
        if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
            return Err(CompileError::NonFiniteInit {
                state: self.states[i].name.clone(),
                span: self.states[i].span,
                value: x0[i],
            });
        }
        let mut state_scales = vec![StateScale::Unknown; n];
        let mut next_root = n;
        for (i, decl) in self.scales.iter().enumerate() {
            let Some(decl) = decl else { continue };
            let value = init_tape.root(next_root);
            next_root += 1;
            if !(value > 0.0 && value.is_finite()) {
                return Err(CompileError::BadScale {
                    state: self.states[i].name.clone(),
                    kind: decl.kind,
                    span: decl.span,
                    value,
                });
            }
            state_scales[i] = match decl.kind {
                ScaleKind::Nominal => StateScale::Nominal(value),
                ScaleKind::Atol => StateScale::Atol(value),
            };
        }
        Ok((x0, state_scales))
    }

    /// The times at which the integrator must stop and restart, finite,
    /// sorted and without duplicates ([`order_events`]): one per time-event
    /// switch (0 for `g = t`), then every breakpoint of each time table,
    /// moved by its constant shift. The constants come from one tape: the
    /// switches' times, then the shifts.
    fn time_events(&self, params: &[f64]) -> Vec<f64> {
        let n = self.states.len();
        let events = self.time_event_switches();
        let event_nodes: Vec<_> = events.iter().filter_map(|(_, c)| *c).collect();
        let shift_nodes: Vec<_> = self
            .time_tables
            .iter()
            .filter_map(|tt| tt.shift.node())
            .collect();
        let event_roots: Vec<_> = event_nodes.iter().chain(&shift_nodes).copied().collect();
        let mut event_tape = Tape::compile(self, params, &event_roots, false);
        event_tape.run(0.0, &vec![0.0; n], &[]);
        let mut time_events: Vec<f64> = events
            .iter()
            .map(|(_, c)| c.map_or(0.0, |_| f64::NAN))
            .collect();
        let mut next = 0;
        for (slot, (_, c)) in time_events.iter_mut().zip(&events) {
            if c.is_some() {
                *slot = event_tape.root(next);
                next += 1;
            }
        }
        let mut shift = event_nodes.len();
        for tt in &self.time_tables {
            let c = match tt.shift.node() {
                Some(_) => {
                    shift += 1;
                    event_tape.root(shift - 1)
                }
                None => 0.0,
            };
            let table = &self.tables[tt.table];
            time_events.extend(table.x.iter().map(|&x| tt.shift.event(x, c)));
        }
        order_events(&mut time_events);
        time_events
    }

    /// The angular rates of [`super::Equations::periodic`] of constant
    /// rate for `params`.
    fn periodic_rates(&self, params: &[f64]) -> Vec<f64> {
        let roots = self.periodic_rate_nodes(false);
        if roots.is_empty() {
            return Vec::new();
        }
        let mut tape = Tape::compile(self, params, &roots, false);
        tape.run(0.0, &vec![0.0; self.states.len()], &[]);
        (0..roots.len()).map(|k| tape.root(k)).collect()
    }

    /// What messages need to name the law behind an IR node and the
    /// elements and unknowns of each loop.
    fn origins(&self) -> Origins {
        Origins {
            origins: self.ir.origins.clone(),
            node_origins: self.ir.nodes.iter().map(|n| n.origin).collect(),
            loops: self
                .loops
                .iter()
                .map(|l| {
                    (
                        l.elements.iter().map(|e| format!("`{e}`")).collect(),
                        l.tears
                            .iter()
                            .map(|&t| format!("`{}`", self.tears[t].name))
                            .collect(),
                        l.span,
                    )
                })
                .collect(),
        }
    }
}

impl Model {
    /// The modes that match the true signs of the switching functions at `(t, x)`.
    pub fn true_modes(&mut self, t: f64, x: &[f64]) -> Vec<i8> {
        let mut g = vec![0.0; self.n_switches];
        self.switches(t, x, &mut g);
        g.into_iter().map(mode_of).collect()
    }

    /// The outputs at `(t, x)`, with the true (not frozen) signs.
    pub fn outputs(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        self.output_tape.run(t, x, &[]);
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.output_tape.root(i);
        }
    }

    /// The effort and flow of every bond at `(t, x)`, interleaved
    /// (`out[2b]` effort, `out[2b + 1]` flow), with the true signs.
    pub fn bond_values(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        self.bond_tape.run(t, x, &[]);
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.bond_tape.root(i);
        }
    }

    /// The first `stop when` condition (by its index in
    /// [`Equations::stops`]) that holds at `(t, x)`, with the true signs.
    pub fn stop_reason(&mut self, t: f64, x: &[f64]) -> Option<usize> {
        if self.stop_tape.n_roots() == 0 {
            return None;
        }
        self.stop_tape.run(t, x, &[]);
        (0..self.stop_tape.n_roots()).find(|&i| self.stop_tape.root(i) != 0.0)
    }

    /// The first loop that failed since the last call, if any (cleared).
    pub fn take_loop_failure(&mut self) -> Option<LoopFailure> {
        let failure = self
            .rhs
            .take_failure()
            .or_else(|| self.jac.take_failure())
            .or_else(|| self.output_tape.take_failure())?;
        Some(self.origins.describe_loop(failure))
    }

    /// After a non-finite derivative at `(t, x)` in `modes`: the law that
    /// first produced a non-finite value, or the loop that failed.
    pub fn diagnose(
        &mut self,
        t: f64,
        x: &[f64],
        modes: &[i8],
    ) -> Option<Result<NonFinite, LoopFailure>> {
        let culprit = self.rhs.first_non_finite(t, x, modes)?;
        Some(self.origins.explain(culprit, t))
    }

    /// The right-hand-side program (for the search of a singular law after
    /// a failure: its instructions and which node each register holds).
    pub(crate) fn rhs_tape(&self) -> &Tape {
        &self.rhs
    }

    /// Runs the right-hand side at `(t, x)` in `modes` and copies every
    /// register into `out` (resized to the register count).
    pub fn rhs_registers(&mut self, t: f64, x: &[f64], modes: &[i8], out: &mut Vec<f64>) {
        self.rhs.run(t, x, modes);
        let _ = self.rhs.take_failure();
        out.clear();
        out.extend((0..self.rhs.node_of_reg.len()).map(|r| self.rhs.register(r as u32)));
    }

    /// Where a node of the equations came from (the element and law), if known.
    pub fn origin_of(&self, node: super::ir::NodeId) -> Option<Origin> {
        self.origins
            .node_origins
            .get(node.index())
            .copied()
            .flatten()
            .and_then(|o| self.origins.origins.get(o as usize).cloned())
    }

    /// A copy of the output program that evaluates apart from the model, so
    /// that an output function can run while a solver holds the model.
    pub fn output_evaluator(&self) -> Outputs {
        Outputs {
            tape: self.output_tape.clone(),
            frozen: self.output_frozen.clone(),
            origins: self.origins.clone(),
        }
    }
}

/// The outputs of a compiled model ([`Model::output_evaluator`]).
#[derive(Debug, Clone)]
pub struct Outputs {
    tape: Tape,
    frozen: Tape,
    origins: Origins,
}

impl Outputs {
    /// The outputs at `(t, x)`, with the true signs.
    pub fn eval(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        self.tape.run(t, x, &[]);
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.tape.root(i);
        }
    }

    /// The outputs at `(t, x)`: with the true signs for `modes` `None` (as
    /// [`Outputs::eval`]), else in the frozen `modes` (a side of a
    /// switching function on its surface, for the rows' Filippov blend of
    /// [`crate::runtime::run::run`]).
    pub fn eval_in(&mut self, t: f64, x: &[f64], modes: Option<&[i8]>, out: &mut [f64]) {
        let Some(modes) = modes else {
            return self.eval(t, x, out);
        };
        self.frozen.run(t, x, modes);
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.frozen.root(i);
        }
    }

    /// After a non-finite output at `(t, x)`: the law that produced it, or
    /// the loop that failed.
    pub fn diagnose(&mut self, t: f64, x: &[f64]) -> Option<Result<NonFinite, LoopFailure>> {
        let culprit = self.tape.first_non_finite(t, x, &[])?;
        Some(self.origins.explain(culprit, t))
    }
}

impl OdeSystem for Model {
    fn n_states(&self) -> usize {
        self.n_states
    }

    fn n_switches(&self) -> usize {
        self.n_switches
    }

    fn rhs(&mut self, t: f64, x: &[f64], modes: &[i8], dx: &mut [f64]) {
        self.rhs.run(t, x, modes);
        for (i, d) in dx.iter_mut().enumerate() {
            *d = self.rhs.root(i);
        }
    }

    fn jacobian(&mut self, t: f64, x: &[f64], modes: &[i8], jac: &mut [f64]) {
        self.jac.run(t, x, modes);
        let tape = &self.jac;
        scatter_dense(&self.jac_positions, self.n_states, jac, |k| tape.root(k));
    }

    fn switches(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        self.switch_tape.run(t, x, &self.modes_scratch);
        for (k, v) in g.iter_mut().enumerate() {
            *v = self.switch_tape.root(k);
        }
    }

    fn time_events(&self) -> &[f64] {
        &self.time_events
    }
    fn input_step_limit(&self) -> f64 {
        input_step_limit(&self.periodic_rates)
    }

    fn has_varying_inputs(&self) -> bool {
        !self.varying_rates.is_empty()
    }

    /// The rates read no state (`periods`), so the tape runs without one.
    fn varying_step_limit(&mut self, t: f64) -> f64 {
        self.varying_tape.run(t, &[], &[]);
        for (k, r) in self.varying_rates.iter_mut().enumerate() {
            *r = self.varying_tape.root(k);
        }
        input_step_limit(&self.varying_rates)
    }

    fn stop(&mut self, t: f64, x: &[f64]) -> bool {
        self.stop_reason(t, x).is_some()
    }

    /// Banded when that pays (`linear::band_pays`).
    fn bandwidth(&self) -> Option<(usize, usize)> {
        let (ml, mu) = self.band;
        band_pays(self.n_states, ml, mu).then_some(self.band)
    }

    fn jacobian_band(&mut self, t: f64, x: &[f64], modes: &[i8], band: &mut [f64]) -> bool {
        self.jac.run(t, x, modes);
        let tape = &self.jac;
        scatter_band(&self.jac_positions, self.band, band, |k| tape.root(k));
        true
    }

    fn sparsity(&self) -> Option<&[(usize, usize)]> {
        Some(&self.jac_positions)
    }

    fn jacobian_sparse(&mut self, t: f64, x: &[f64], modes: &[i8], values: &mut [f64]) {
        self.jac.run(t, x, modes);
        for (k, v) in values.iter_mut().enumerate() {
            *v = self.jac.root(k);
        }
    }
}
