//! The rules of a graph: one walk states every dimension rule as an
//! equation between two [`Form`]s, with what to say if it fails.
//!
//! Nothing is solved here. The rules come in a fixed order, which is the
//! order they are trusted in ([`super::solve`]): the written units of bonds,
//! the power of each bond, the parameters (in their order of definition),
//! the signals, the elements, the outputs, the initial values and the
//! settings. Inside a value, the rules of its parts come before the rule of
//! the whole (its `whole` rule), so a wrong part is reported where it is.
//!
//! `mod.rs` holds the rule types and the walk's order (`Rules::of`);
//! `definitions.rs` states the rules of parameters, signals, outputs,
//! initial values, settings and `stop` conditions; `elements.rs` those of
//! elements; `expressions.rs` the dimension of an expression, with the
//! rules of its parts.

use super::bonds::Classes;
use super::linear::{Form, Var};
use crate::diagnostics::{Code, Diagnostic};
use crate::graph::EdgeIndex;
use crate::graph::{BondGraph, Expr, WrittenUnit};
use crate::syntax::ast::PortVariable;
use crate::syntax::Span;
use crate::units::Dim;

mod definitions;
mod elements;
mod expressions;

/// The largest denominator of an exponent the check follows (`x^(1/4)`).
pub const MAX_EXPONENT_DEN: i64 = 1000;

/// One rule: `a` and `b` are one dimension.
pub struct Rule<'g> {
    pub a: Form,
    pub b: Form,
    /// The declaration (element, law, parameter...) the rule belongs to.
    pub item: usize,
    /// The rule of a whole value, skipped when a rule of one of its parts
    /// failed (the part is reported, not the whole again).
    pub whole: bool,
    /// Where the rule is stated, for "this makes it ..." labels.
    pub span: Span,
    pub kind: RuleKind<'g>,
}

/// What a rule is, for its diagnostic.
pub enum RuleKind<'g> {
    /// `e*f` of a bond is a power.
    Power,
    /// A bond's written unit (`effort` or flow).
    BondUnit { bond: EdgeIndex, effort: bool },
    /// The two sides of a port a bond crosses: their efforts (then their
    /// flows, `effort` false) agree. `others` are the forms of the other
    /// variable on the two sides, for the message (boxed: they are the
    /// largest part of any rule, and few rules are crossings).
    Crossing {
        bond: EdgeIndex,
        crossing: usize,
        effort: bool,
        others: Box<(Form, Form)>,
    },
    /// Two operands of one dimension (`+`, `min`, the branches of `if`).
    Same {
        what: String,
        a: &'g Expr,
        b: &'g Expr,
    },
    /// The unit an instance gives a value in (`d = 2.5 [mm]`) against the
    /// submodel's unit for it.
    GivenUnit {
        name: String,
        given: &'g WrittenUnit,
        declared: &'g WrittenUnit,
    },
    /// A dimensionless argument (`tanh`, an exponent).
    Dimensionless { what: String, arg: &'g Expr },
    /// The base of a power whose exponent is not a number.
    PowerBase { base: &'g Expr, exponent: &'g Expr },
    /// A whole value against what its place needs.
    Whole {
        code: Code,
        message: String,
        value: &'g Expr,
        /// `the flow of bond 13 is`, `its unit `m^2` is`.
        what: String,
        /// Where the expected dimension is written, if it is.
        anchor: Option<Span>,
    },
}

impl RuleKind<'_> {
    /// Whether the rule states a written unit or the power of a bond, which
    /// are trusted over every other rule.
    pub fn is_written(&self) -> bool {
        matches!(self, RuleKind::Power | RuleKind::BondUnit { .. })
            || matches!(
                self,
                RuleKind::Whole {
                    anchor: Some(_),
                    ..
                }
            )
    }
}

/// A declaration whose rules are stated together.
pub struct Item {
    pub span: Span,
    /// The forms of the nodes of its values, for the help lines.
    pub memo: Vec<(*const Expr, Form)>,
    /// For each rule of a part of a value, the call it was inlined from
    /// when it sits in a function body.
    pub calls: Vec<(usize, Span)>,
}

/// Every rule of a graph, and the unknowns they use.
pub struct Rules<'g> {
    pub graph: &'g BondGraph,
    /// A name for each unknown, for messages.
    pub names: Vec<String>,
    pub classes: Classes,
    pub params: Vec<Form>,
    pub signals: Vec<Form>,
    pub outputs: Vec<Form>,
    /// Numbers without a unit that stand for a parameter (`true`) or a
    /// signal: their index and unknown.
    pub numbers: Vec<(bool, usize, Var)>,
    /// Numbers written in an expression that took the dimension of the
    /// value they are added to, compared with or chosen against (not
    /// zeros), with that value's dimension.
    pub literals: Vec<(&'g Expr, Form)>,
    pub rules: Vec<Rule<'g>>,
    pub items: Vec<Item>,
    /// The rules of sources whose value is dimensionless although it is not
    /// a number alone (`11 + 2*sin(w*t)`: numbers and functions of
    /// dimensionless arguments), with the source's name and variable: such a
    /// value makes its bond's effort (or flow) dimensionless, the mark of
    /// numbers written without their unit.
    pub bare_sources: Vec<(usize, String, PortVariable)>,
    /// Diagnostics of the walk itself (exponents that overflow).
    pub errors: Vec<Diagnostic>,
    stack: Vec<Span>,
}

pub fn within(inner: Span, outer: Span) -> bool {
    inner.start >= outer.start && inner.end <= outer.end
}

pub(super) fn word(var: PortVariable) -> &'static str {
    match var {
        PortVariable::Effort => "effort",
        PortVariable::Flow => "flow",
        PortVariable::Displacement => "displacement",
        PortVariable::Momentum => "momentum",
    }
}

impl<'g> Rules<'g> {
    /// States every rule of `graph`.
    pub fn of(graph: &'g BondGraph) -> Rules<'g> {
        let mut rules = Rules {
            graph,
            names: Vec::new(),
            classes: Classes {
                first_part: Vec::new(),
                class_of: Vec::new(),
                junction_class: Vec::new(),
                efforts: Vec::new(),
                flows: Vec::new(),
                pseudo: Vec::new(),
            },
            params: vec![Form::known(Dim::NONE); graph.params.len()],
            signals: vec![Form::known(Dim::NONE); graph.signals.len()],
            outputs: Vec::new(),
            numbers: Vec::new(),
            literals: Vec::new(),
            bare_sources: Vec::new(),
            rules: Vec::new(),
            items: Vec::new(),
            errors: Vec::new(),
            stack: Vec::new(),
        };
        rules.classes();
        rules.bond_units();
        rules.power_of_bonds();
        for &id in &graph.param_order {
            rules.param(id.0);
        }
        for &id in &graph.signal_order {
            rules.signal(id.0);
        }
        for node in graph.nodes() {
            rules.element(node);
        }
        rules.crossings();
        for i in 0..graph.outputs.len() {
            rules.output(i);
        }
        rules.inits();
        rules.settings();
        rules.stops();
        rules
    }

    pub(super) fn fresh(&mut self, name: String) -> Form {
        self.names.push(name);
        Form::var((self.names.len() - 1) as Var)
    }

    // ------------------------------------------------------------ items

    pub(super) fn begin(&mut self, span: Span) -> usize {
        self.items.push(Item {
            span,
            memo: Vec::new(),
            calls: Vec::new(),
        });
        self.stack.clear();
        self.items.len() - 1
    }

    pub(super) fn push(
        &mut self,
        item: usize,
        whole: bool,
        a: Form,
        b: Form,
        span: Span,
        kind: RuleKind<'g>,
    ) {
        if !whole {
            let outer = self.items[item].span;
            if !within(span, outer) {
                if let Some(&call) = self.stack.iter().rev().find(|s| within(**s, outer)) {
                    let index = self.rules.len();
                    self.items[item].calls.push((index, call));
                }
            }
        }
        self.rules.push(Rule {
            a,
            b,
            item,
            whole,
            span,
            kind,
        });
    }

    /// The rule of a whole value: a value of numbers alone fits anything.
    fn whole(
        &mut self,
        item: usize,
        code: Code,
        message: String,
        value: &'g Expr,
        expected: Form,
        what: String,
        anchor: Option<Span>,
    ) {
        if value.is_numbers_only() {
            return;
        }
        let actual = self.dim(item, value);
        self.whole_of(item, code, message, value, actual, expected, what, anchor);
    }

    /// The rule of a whole value whose dimension is `actual`.
    fn whole_of(
        &mut self,
        item: usize,
        code: Code,
        message: String,
        value: &'g Expr,
        actual: Form,
        expected: Form,
        what: String,
        anchor: Option<Span>,
    ) {
        let span = anchor.unwrap_or(value.span);
        self.push(
            item,
            true,
            actual,
            expected,
            span,
            RuleKind::Whole {
                code,
                message,
                value,
                what,
                anchor,
            },
        );
    }
}
