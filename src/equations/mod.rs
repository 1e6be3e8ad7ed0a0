//! Equations: the stage `BondGraph + Causality -> Equations -> Model`.
//!
//! [`derive()`] turns a graph and its causality into [`Equations`]: one IR
//! expression ([`ir`]) per state derivative, bond effort and flow, signal and
//! output, with the algebraic loops and the derivative-causality system
//! collected as [`Loop`]s to be solved at every evaluation, and the exact
//! symbolic Jacobian. [`Equations::compile`] folds parameter values in and
//! compiles flat register programs (`tape`); the resulting [`Model`]
//! implements the solver's `OdeSystem` ([`system`]).
//!
//! This stage never mutates the graph or the causality, does no I/O, and
//! exposes no petgraph type: elements, bonds and ports are named by strings
//! and spans.

mod derive;
mod hashcons;
mod inputs;
pub mod ir;
mod jacobian;
mod loops;
mod periods;
pub use periods::Periodic;
pub mod system;
pub(crate) mod tape;

pub use derive::derive;
pub use system::{CompileError, LoopFailure, Model, NonFinite, Outputs, GENERAL_HELP};
pub use tape::{Cause, LoopSolveFailure};

use crate::graph::expr::{Expr, ParamId};
use crate::syntax::ast::{ElementKind, PortVariable};
use crate::syntax::Span;
use ir::{Ir, NodeId};

/// The derived equations of a model.
///
/// Invariants: `derivatives`, `init`, `scales` and `states` have one entry per state;
/// every node listed anywhere here is in `ir`; `init` nodes are constant
/// (numbers and parameters only); every `Tear` leaf belongs to exactly one
/// loop of `loops`, and the loops are in dependency order (a loop's
/// residuals use only its own unknowns and those of earlier loops); no
/// algebraic loop is left outside `loops`; every Jacobian entry is wrapped
/// so that it is finite whenever its inputs are.
#[derive(Debug, Clone)]
pub struct Equations {
    /// The model's name (the graph's).
    pub name: String,
    /// What the model declares besides its equations: its parameters and
    /// their expressions, its `sim` block and its description (what
    /// `sim::plan` and code generation read, so that they need no graph).
    pub definitions: Definitions,
    /// The arena of every expression below.
    pub ir: Ir,
    /// The states, ordered by a breadth-first walk of the graph from its
    /// first element (so a chain of elements gives a banded Jacobian).
    pub states: Vec<StateVar>,
    /// `dx_i/dt`, one per state.
    pub derivatives: Vec<NodeId>,
    /// Initial values, one per state (default 0).
    pub init: Vec<NodeId>,
    /// The scale each state's `init` declares (`nominal` or `atol`), one
    /// entry per state; constant nodes.
    pub scales: Vec<Option<StateScaleDecl>>,
    /// The unknowns solved at each evaluation: tearing variables of
    /// algebraic loops and outputs of storage in derivative causality.
    pub tears: Vec<TearVar>,
    /// The unknowns grouped into the systems solved together, in
    /// dependency order.
    pub loops: Vec<Loop>,
    /// The exact symbolic Jacobian of `derivatives` by the states.
    pub jacobian: Jacobian,
    /// Effort and flow of every bond, in bond order.
    pub bonds: Vec<BondVars>,
    /// The named signals (`let`), in the graph's order.
    pub signals: Vec<NamedValue>,
    /// The outputs, in the graph's order: the columns of a run (the
    /// states when there are none).
    pub outputs: Vec<NamedValue>,
    /// The lookup tables, by the index `Op::Table` names (the graph's).
    pub tables: Vec<std::sync::Arc<crate::graph::Table>>,
    /// The tables whose argument is time (plus a constant): their
    /// breakpoints are time events, not switching functions.
    pub time_tables: Vec<TimeTable>,
    /// The `stop when` conditions: truth values, with the true signs.
    pub stops: Vec<StopCondition>,
    /// The periodic functions of time the solver evaluates (`sin`, `cos`,
    /// `tan` of a function of time and parameters), with their angular
    /// rates, which bound the step (see `periods`): those of constant rate
    /// first, then those whose rate changes in time (`Periodic::varies`).
    pub periodic: Vec<Periodic>,
    /// What this stage did beyond the textbook procedure (loops torn,
    /// derivative causality solved), for `bgc check`.
    pub notes: Vec<String>,
}

/// The model's declarations that are not equations, copied from the graph.
///
/// Invariants: `params` are the graph's, in its order (`ParamId(i)` is
/// `params[i]`), their expressions resolved and SI; `param_order` lists
/// every parameter after those its expression uses; `settings` are the
/// `sim` block the graph checked (`graph::settings`).
#[derive(Debug, Clone)]
pub struct Definitions {
    /// The model's description (its leading comment).
    pub description: Option<String>,
    /// The parameters, indexed by [`ParamId`].
    pub params: Vec<ParamInfo>,
    /// The parameters in an order where each comes after those it uses.
    pub param_order: Vec<ParamId>,
    /// The `sim` block: constant expressions of the parameters.
    pub settings: crate::graph::Settings,
}

impl Definitions {
    /// Evaluates every parameter, with `overrides` replacing the values of
    /// the named parameters (their expressions are not evaluated).
    pub fn param_values(
        &self,
        overrides: &[(ParamId, f64)],
    ) -> Result<Vec<f64>, crate::graph::ParamError> {
        let value = |id: ParamId| &self.params[id.0].value;
        crate::graph::param_values(self.params.len(), &self.param_order, value, overrides)
    }

    /// Looks a parameter up by name.
    pub fn param_by_name(&self, name: &str) -> Option<ParamId> {
        self.params.iter().position(|p| p.name == name).map(ParamId)
    }
}

/// A state variable.
#[derive(Debug, Clone, PartialEq)]
pub struct StateVar {
    /// `C14.q`, `C3.e`, `Rx.h.p`.
    pub name: String,
    /// The storage element's name (`C14`, `pilot.C35`), shared with the
    /// graph.
    pub element: std::sync::Arc<str>,
    /// The element's kind (`C`, `I`, a multiport's `C`).
    pub kind: ElementKind,
    /// The port index (0 for a one-port).
    pub port: usize,
    /// The name of the bond at that port, as written (`3`, `push`), shared
    /// with the graph.
    pub bond: std::sync::Arc<str>,
    /// `q` or `p`, or `e`/`f` for the rate form.
    pub var: PortVariable,
    /// The SI unit of its dimension, when the model determines it.
    pub unit: Option<String>,
    /// The element's description, when the model gives one.
    pub description: Option<String>,
    /// The element's name in its declaration.
    pub span: Span,
}

/// What an `init` declares about its state's scale: `nominal v` or `atol v`,
/// converted to the state variable (`q = c e` for a linear C).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateScaleDecl {
    /// Nominal magnitude or absolute tolerance.
    pub kind: crate::syntax::ast::ScaleKind,
    /// A constant node.
    pub value: NodeId,
    /// From the keyword to the end of the value (or of its unit).
    pub span: Span,
}

/// A parameter: its defining expression and its units.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamInfo {
    /// The name as declared (after elaboration, the flat name).
    pub name: String,
    /// Its value, an expression of the parameters before it, in SI.
    pub value: Expr,
    /// The unit as written (the value is SI whatever it is; a `--set`
    /// value is in this unit).
    pub unit: Option<crate::units::Unit>,
    /// The SI unit its value is in, when that is not the unit as written
    /// (`m` for `[mm]`) or no unit is written and the model determines one.
    pub si_unit: Option<String>,
    /// The declaration's quoted text, without its quotes.
    pub description: Option<String>,
    /// The span of the name in its declaration.
    pub span: Span,
}

impl ParamInfo {
    /// Whether the parameter is derived from others (as
    /// [`crate::graph::Param::is_derived`]).
    pub fn is_derived(&self) -> bool {
        self.value.uses_params()
    }
}

/// A named value (signal or output).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedValue {
    /// The signal's or output's name.
    pub name: String,
    /// The unit its value is in: an output's own unit (its value is
    /// converted to it), otherwise the SI form of its dimension when the
    /// model determines one.
    pub unit: Option<String>,
    /// What it measures (`pressure`), for plot axes.
    pub quantity: Option<String>,
    /// Its value, in `unit`.
    pub value: NodeId,
    /// The declaration's description, when the model gives one.
    pub description: Option<String>,
    /// The declaration.
    pub span: Span,
    /// The expression of its value as written.
    pub value_span: Span,
}

/// The effort and flow of a bond.
///
/// The names are shared with the origins of [`ir::Ir`] (one allocation
/// per name, whoever holds it).
#[derive(Debug, Clone, PartialEq)]
pub struct BondVars {
    /// The bond's number or name as written.
    pub name: std::sync::Arc<str>,
    /// The effort, in SI.
    pub effort: NodeId,
    /// The flow, in SI.
    pub flow: NodeId,
    /// The name of the tail node (where the power comes from).
    pub tail: std::sync::Arc<str>,
    /// The name of the head node (where the power goes).
    pub head: std::sync::Arc<str>,
}

/// Why an unknown must be solved for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TearKind {
    /// A tearing variable of an algebraic loop.
    Algebraic,
    /// An unknown of derivative causality: the flow of a C (effort of an I)
    /// in derivative causality, `f = dq/dt` with `q` an expression of the
    /// states, or the rate of a state those expressions use.
    Derivative,
    /// The input of a law used in the other causal form with no closed
    /// inverse (a resistor's effort or flow, a storage law's energy
    /// variable): its residual is the law itself.
    Law,
}

/// An unknown solved at each evaluation, with its residual `r = 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct TearVar {
    /// `e[4]`, `f[7]`, or the signal name.
    pub name: String,
    /// Why it must be solved for.
    pub kind: TearKind,
    /// `tear - value(tears)`; zero at the solution.
    pub residual: NodeId,
    /// The loop it belongs to.
    pub loop_index: usize,
    /// The element the variable belongs to, for messages.
    pub element: String,
    /// Where it comes from in the source: its element's name, the law or
    /// the signal.
    pub span: Span,
    /// The state whose rate this unknown is, in the state-rate form of
    /// derivative causality.
    pub rate_of: Option<usize>,
}

/// A set of unknowns solved together: the tearing variables of one
/// strongly connected component of the dependency graph.
///
/// Invariant: `jac` is `k x k` row-major, `jac[i * k + j] = d residual_i / d tear_j`
/// with `k = tears.len()`; `linear` holds iff no entry of `jac` depends on the
/// loop's own unknowns (then one Newton step is exact).
#[derive(Debug, Clone, PartialEq)]
pub struct Loop {
    /// Indices into [`Equations::tears`].
    pub tears: Vec<usize>,
    /// The residuals of those unknowns, in the same order.
    pub residuals: Vec<NodeId>,
    /// `d residual_i / d tear_j`, row-major (empty for a loop too large
    /// to solve, which was reported).
    pub jac: Vec<NodeId>,
    /// Whether `jac` is free of the loop's own unknowns.
    pub linear: bool,
    /// The elements involved, for messages.
    pub elements: Vec<String>,
    /// The span of its first unknown ([`TearVar::span`]).
    pub span: Span,
    /// `d residual / d state` with the loop's own unknowns fixed, for the
    /// sensitivity `d tear / d state = -jac^-1 * partials`: one entry per
    /// state that appears, each with `k` nodes.
    pub sens: Vec<(usize, Vec<NodeId>)>,
}

/// A table called with time as its argument, `xv(t)`, `xv(t - t0)` or
/// `xv(t + c)`: its breakpoints `x` are crossed at `t = x - shift`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeTable {
    /// Index into [`Equations::tables`].
    pub table: usize,
    /// How the argument differs from time.
    pub shift: TimeShift,
}

/// How a table's argument differs from time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeShift {
    /// `xv(t)`: breakpoint `x` is crossed at `t = x`.
    None,
    /// `xv(t - c)`: at `t = x + c` (`c` a constant node).
    Delay(NodeId),
    /// `xv(t + c)`: at `t = x - c`.
    Advance(NodeId),
}

impl TimeShift {
    /// The constant node of the shift, if any.
    pub fn node(self) -> Option<NodeId> {
        match self {
            TimeShift::None => None,
            TimeShift::Delay(c) | TimeShift::Advance(c) => Some(c),
        }
    }

    /// The time at which breakpoint `x` is crossed, for the shift's value
    /// `c` (the one formula of the interpreter and emitted code).
    pub fn event(self, x: f64, c: f64) -> f64 {
        match self {
            TimeShift::None => x,
            TimeShift::Delay(_) => x + c,
            TimeShift::Advance(_) => x - c,
        }
    }
}

/// A `stop when` condition.
#[derive(Debug, Clone, PartialEq)]
pub struct StopCondition {
    /// Its truth value (1 or 0).
    pub condition: NodeId,
    /// The `stop when` statement.
    pub span: Span,
}

/// The symbolic Jacobian `d derivatives / d states`.
///
/// Invariant: `entries` are sorted by (row, col), without duplicates, and
/// include every structurally nonzero entry; `lower`/`upper` are the largest
/// `row - col` and `col - row` among them.
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobian {
    /// The structurally nonzero entries.
    pub entries: Vec<JacEntry>,
    /// The lower bandwidth: the largest `row - col`.
    pub lower: usize,
    /// The upper bandwidth: the largest `col - row`.
    pub upper: usize,
}

/// One structurally nonzero Jacobian entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JacEntry {
    /// The state whose derivative is differentiated.
    pub row: usize,
    /// The state it is differentiated by.
    pub col: usize,
    /// `d derivatives[row] / d states[col]`, finite whenever its inputs are.
    pub value: NodeId,
}

impl Equations {
    /// The number of states.
    pub fn n_states(&self) -> usize {
        self.states.len()
    }

    /// The columns of a run after `t`: the model's outputs, or its states
    /// when it declares no output. Gives `(names, units)`; a CSV (`bgc
    /// sim`'s and emitted code's) and a trajectory have these columns.
    pub fn columns(&self) -> (Vec<String>, Vec<Option<String>>) {
        if self.outputs.is_empty() {
            let states = self.states.iter();
            (
                states.clone().map(|s| s.name.clone()).collect(),
                states.map(|s| s.unit.clone()).collect(),
            )
        } else {
            let outputs = self.outputs.iter();
            (
                outputs.clone().map(|o| o.name.clone()).collect(),
                outputs.map(|o| o.unit.clone()).collect(),
            )
        }
    }

    /// What each column of [`Equations::columns`] measures, when known (for
    /// plot axes).
    pub fn quantities(&self) -> Vec<Option<String>> {
        if self.outputs.is_empty() {
            vec![None; self.states.len()]
        } else {
            self.outputs.iter().map(|o| o.quantity.clone()).collect()
        }
    }

    /// Looks a state up by name (`C14.q`).
    pub fn state_by_name(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|s| s.name == name)
    }

    /// Looks a bond up by name.
    pub fn bond_by_name(&self, name: &str) -> Option<&BondVars> {
        self.bonds.iter().find(|b| *b.name == *name)
    }

    /// The switching functions whose zero is a time known in advance:
    /// `g = t - c` or `g = c - t` with `c` constant; gives `(switch, Some(c))`,
    /// or `(switch, None)` for `g = t` (an event at `t = 0`).
    pub fn time_event_switches(&self) -> Vec<(usize, Option<NodeId>)> {
        use ir::Op;
        let mut out = Vec::new();
        for (k, s) in self.ir.switches.iter().enumerate() {
            match self.ir.op(s.g) {
                Op::Time => out.push((k, None)),
                Op::Sub(a, c) | Op::Sub(c, a)
                    if self.ir.op(a) == Op::Time && self.ir.node(c).flags.constant =>
                {
                    out.push((k, Some(c)))
                }
                _ => {}
            }
        }
        out
    }
}
