//! How the check reports a failed rule, and the fixes it can suggest.
//!
//! A dimension is shown in the units the model itself writes, then in the
//! SI base form: `Pa (kg/(m s^2))`, `N s/m (kg/s)`, `m^3/s`. A failure
//! shows the value's dimension and the expected one, and where the
//! expected one came from. The help lines recognise the usual slips: a
//! square root too few or too many, a length where an area is meant (or an
//! area missing), a number with a unit written inline.

//!
//! Its parts: this file the [`Reporter`] and the failure of each kind of
//! rule; `book.rs` the [`UnitBook`] (how a dimension is shown); `help.rs`
//! the help lines (a square root, an area, a pseudo bond graph);
//! `numbers.rs` the warnings about numbers written without a unit.

mod book;
mod help;
mod numbers;

pub use book::UnitBook;
use help::article;

use super::linear::Form;
use super::rules::{RuleKind, Rules};
use super::solve::{trace, Pass};
use crate::diagnostics::{codes, Code, Diagnostic, Sink};
use crate::graph::{EdgeIndex, Expr, ExprKind};
use crate::syntax::ast::{PortVariable, UnaryOp};
use crate::syntax::Span;
use crate::units::{quantity, Dim};
use std::collections::HashSet;

/// Builds the diagnostics of a pass's failures.
pub(super) struct Reporter<'r, 'g> {
    rules: &'r Rules<'g>,
    book: &'r UnitBook,
    pass: &'r mut Pass,
    /// How many more failures may be traced.
    traces: usize,
    reported: HashSet<(Code, Span, String)>,
    /// Whether the model writes units on a bond (then no failure is read
    /// as a pseudo bond graph written without them).
    bond_units: bool,
}

impl<'r, 'g> Reporter<'r, 'g> {
    pub fn new(
        rules: &'r Rules<'g>,
        book: &'r UnitBook,
        pass: &'r mut Pass,
        traces: usize,
    ) -> Self {
        Reporter {
            rules,
            book,
            pass,
            traces,
            reported: HashSet::new(),
            bond_units: rules.graph.bonds().any(|b| rules.graph[b].units.is_some()),
        }
    }

    /// A dimension as a message shows it.
    fn show(&mut self, form: &Form) -> String {
        match self.pass.solver.resolve(form) {
            Some(f) if f.terms.is_empty() => self.book.show(&f.constant),
            Some(f) => {
                let unknowns: Vec<&str> = f
                    .terms
                    .iter()
                    .map(|(v, _)| self.rules.names[*v as usize].as_str())
                    .collect();
                let known = if f.constant.is_none() {
                    String::new()
                } else {
                    format!("{} times ", self.book.show(&f.constant))
                };
                format!(
                    "{known}a power of the dimension of {}, which nothing fixes",
                    unknowns.join(" and ")
                )
            }
            None => "too complex to follow".to_string(),
        }
    }

    fn known(&mut self, form: &Form) -> Option<Dim> {
        self.pass.solver.known(form)
    }

    /// Where the accepted rule that fixed `form` is stated (the call, for
    /// a rule inside a function body), while traces are left.
    fn origin(&mut self, form: &Form) -> Option<(Span, bool)> {
        self.origin_rule(form).map(|(span, power, _)| (span, power))
    }

    /// [`Self::origin`], with the index of the rule.
    fn origin_rule(&mut self, form: &Form) -> Option<(Span, bool, usize)> {
        if self.traces == 0 || form.terms.is_empty() {
            return None;
        }
        self.traces -= 1;
        let i = trace(self.rules, &self.pass.accepted, form)?;
        let rule = &self.rules.rules[i];
        let span = self.call_of(i).unwrap_or(rule.span);
        Some((span, matches!(rule.kind, RuleKind::Power), i))
    }

    /// The help for a failure whose dimension came from the rule `i` of a
    /// source whose value is dimensionless without being a number alone
    /// (`Se v = 11 + 2*sin(w*t)`): its numbers were written without their
    /// unit, and a reference value or a unit elsewhere would not fix it.
    fn bare_source_help(&self, i: usize) -> Option<String> {
        let (_, name, var) = self.rules.bare_sources.iter().find(|(r, ..)| *r == i)?;
        let (what, example) = if *var == PortVariable::Flow {
            ("flow", "`param Q0 = 1 [m^3/s]` for a volume flow (`[A]` for a current, `[m/s]` for a velocity)")
        } else {
            (
                "effort",
                "`param V0 = 1 [V]` for a voltage (`[Pa]` for a pressure, `[N]` for a force)",
            )
        };
        Some(format!(
            "the value of `{name}` is numbers and functions of dimensionless arguments alone, so it is dimensionless, and so is the {what} of its bond: give its numbers their unit through named parameters, such as {example}, and write the value with them"
        ))
    }

    /// The call a rule inside a function body was inlined from.
    fn call_of(&self, i: usize) -> Option<Span> {
        let item = &self.rules.items[self.rules.rules[i].item];
        item.calls
            .iter()
            .find(|(r, _)| *r == i)
            .map(|&(_, call)| call)
    }

    fn push(&mut self, sink: &mut Sink, d: Diagnostic) {
        let primary = d.labels.iter().find(|l| l.primary);
        let key = (
            d.code,
            primary.map_or(Span::default(), |l| l.span),
            primary.map_or(String::new(), |l| l.message.clone()),
        );
        if self.reported.insert(key) {
            sink.push(d);
        }
    }

    /// Reports every failed rule of the pass.
    pub fn report_failures(&mut self, sink: &mut Sink) {
        for i in self.pass.failed.clone() {
            let d = self.failure(i);
            let d = match self.call_of(i) {
                Some(call) => d.with_secondary(call, "in this call"),
                None => d,
            };
            self.push(sink, d);
        }
        for i in self.pass.overflowed.clone() {
            let d = Diagnostic::error(
                codes::POWER_EXPONENT,
                "the dimension of this expression is too complex to follow",
            )
            .with_primary(self.rules.rules[i].span, "its exponents overflow")
            .with_note("bgc follows exponents as fractions of 64-bit integers");
            self.push(sink, d);
        }
    }

    fn failure(&mut self, i: usize) -> Diagnostic {
        let rule = &self.rules.rules[i];
        let (a, b) = (rule.a.clone(), rule.b.clone());
        let (sa, sb) = (self.show(&a), self.show(&b));
        match &rule.kind {
            RuleKind::Power => Diagnostic::error(codes::BOND_UNITS, "the effort times the flow of this bond is not a power")
                .with_primary(rule.span, format!("this is {sa}")),
            RuleKind::BondUnit { bond, effort } => {
                let what = if *effort { "effort" } else { "flow" };
                let mut d = Diagnostic::error(
                    codes::BOND_UNITS,
                    format!("{} is written with another {what} than the bonds it meets", self.rules.graph.bond_label(*bond)),
                )
                .with_primary(rule.span, format!("this {what} is {sb}"));
                if let Some((span, _)) = self.origin(&a) {
                    d = d.with_secondary(span, format!("the {what} there is {sa}"));
                }
                d.with_note("all bonds on a junction carry one effort and one flow dimension")
            }
            RuleKind::Crossing { bond, crossing, effort, others } => {
                self.crossing_failure((*bond, *crossing), *effort, (&a, &b), others)
            }
            RuleKind::GivenUnit { name, given, declared } => {
                let (g, d) = (&given.unit, &declared.unit);
                Diagnostic::error(codes::DECLARED_UNIT, format!("the unit given to `{name}` is not of the dimension of its unit in the submodel"))
                    .with_primary(given.span, format!("`{}` is {sa}", g.text))
                    .with_secondary(declared.span, format!("the submodel's unit `{}` is {sb}", d.text))
                    .with_help(format!("give the value in a unit of {sb}, such as `[{}]`", d.text))
            }
            RuleKind::Same { what, a: ea, b: eb } => {
                let mut d = Diagnostic::error(codes::MIXED_DIMENSIONS, format!("{what} have different dimensions"))
                    .with_primary(eb.span, format!("this is {sb}"));
                if !within(eb.span, ea.span) && !within(ea.span, eb.span) {
                    d = d.with_secondary(ea.span, format!("this is {sa}"));
                } else {
                    d = d.with_note(format!("the other side is {sa}"));
                }
                d
            }
            RuleKind::Dimensionless { what, arg } => {
                let help = match self.known(&a) {
                    Some(d) if d == Dim::TIME => "multiply the time by an angular frequency or divide it by a time constant: `sin(w*t)` with `param w = 2*pi [rad/s]`, `exp(-t/tau)` with `param tau = 1 [s]`".to_string(),
                    Some(d) => format!("divide it by a reference value of the same dimension: `x/x_ref` with `param x_ref = 1 [{}]`", self.book.unit_text(&d)),
                    None => "divide it by a reference value of the same dimension".to_string(),
                };
                let mut d = Diagnostic::error(codes::DIMENSIONLESS_ARGUMENT, format!("{what} needs a dimensionless value"))
                    .with_primary(arg.span, format!("this is {sa}"));
                let mut help = help;
                // Where the dimension came from, when a rule elsewhere fixed
                // it: a source whose value of numbers alone is
                // dimensionless makes the efforts of its junctions so.
                if let Some((span, power, i)) = self.origin_rule(&a) {
                    if let Some(bare) = self.bare_source_help(i) {
                        help = bare;
                    }
                    if !within(span, arg.span) {
                        let label = if power {
                            "`e*f` of this bond is a power: its dimension comes from here".to_string()
                        } else {
                            "its dimension comes from here".to_string()
                        };
                        d = d.with_secondary(span, label);
                    }
                }
                d.with_help(help)
            }
            RuleKind::PowerBase { base, exponent } => Diagnostic::error(codes::POWER_EXPONENT, "a quantity with a dimension is raised to a power that is not a number")
                .with_primary(exponent.span, "this exponent is not a number")
                .with_secondary(base.span, format!("this is {sa}"))
                .with_note(format!("the dimension of `x^n` depends on n: a quantity with a dimension takes a number as its exponent (`2`, `-1`, `1/4`, a fraction with a denominator up to {})", super::rules::MAX_EXPONENT_DEN))
                .with_help("raise a dimensionless ratio instead, such as `(x/x_ref)^n` with `x_ref` of the dimension of `x`"),
            RuleKind::Whole { code, message, value, what, anchor } => {
                let d = Diagnostic::error(*code, message.clone());
                let sides = [(&a, sa.as_str()), (&b, sb.as_str())];
                self.whole_failure(d, rule.item, value, what, *anchor, sides)
            }
        }
    }

    /// The diagnostic of a bond whose dimension changes where it crosses
    /// the port `crossing` of a submodel: `ab` is the variable (effort if
    /// `effort`) outside and inside, `others` the other variable's.
    fn crossing_failure(
        &mut self,
        (bond, crossing): (EdgeIndex, usize),
        effort: bool,
        (a, b): (&Form, &Form),
        others: &(Form, Form),
    ) -> Diagnostic {
        let c = &self.rules.graph[bond]
            .parts
            .as_ref()
            .expect("a bond that crosses a port has parts")
            .crossings[crossing];
        // The effort and the flow of the parts before and after the port.
        let (before, after) = if effort {
            ((a.clone(), others.0.clone()), (b.clone(), others.1.clone()))
        } else {
            ((others.0.clone(), a.clone()), (others.1.clone(), b.clone()))
        };
        let (outside, inside) = if c.outer_first {
            (before, after)
        } else {
            (after, before)
        };
        let side = |r: &mut Self, (e, f): &(Form, Form)| {
            format!("effort {}, flow {}", r.show(e), r.show(f))
        };
        let (so, si) = (side(self, &outside), side(self, &inside));
        let (_, port) = c.port.rsplit_once('.').unwrap_or(("", &c.port));
        let d = Diagnostic::error(
            codes::PORT_DIMENSION,
            format!("the port `{}` of `{}` is joined to a bond of another dimension", c.port, c.submodel),
        )
        .with_primary(c.outer, format!("outside: {so}"))
        .with_secondary(c.inner, format!("inside: {si}"))
        .with_secondary(c.definition, format!("the port `{port}` of `{}`", c.submodel))
        .with_note("a port joins the bond outside and the bond inside into one bond, with one effort and one flow");
        let (Some(e), Some(f)) = (self.known(&inside.0), self.known(&inside.1)) else {
            return d;
        };
        let name = |dim: &Dim| match quantity(dim, None) {
            Some(q) => format!("{} {q}", article(q)),
            None => self.book.unit_text(dim),
        };
        d.with_help(format!(
            "connect `{}` to a junction of {} and {}, or convert between the two with a TF or a GY (a piston's area, a lever's ratio, a motor's constant)",
            c.port,
            name(&e),
            name(&f)
        ))
    }

    /// The diagnostic `d` of a value (`value`, of item `item`) whose
    /// dimension `a` (shown as `sa`) is not `b` (`sb`), the one `what`
    /// says it must have: `sides` is `[(a, sa), (b, sb)]`.
    fn whole_failure(
        &mut self,
        d: Diagnostic,
        item: usize,
        value: &Expr,
        what: &str,
        anchor: Option<Span>,
        [(a, sa), (b, sb)]: [(&Form, &str); 2],
    ) -> Diagnostic {
        let primary = narrow(value);
        let mut d = d.with_primary(primary.span, format!("this is {sa}, {what} {sb}"));
        if let Some(anchor) = anchor {
            d = d.with_secondary(anchor, format!("{sb} here"));
        }
        let mut bare = None;
        if let Some((span, power, i)) = self.origin_rule(b) {
            bare = self.bare_source_help(i);
            if span != primary.span && Some(span) != anchor {
                let label = if power {
                    format!("`e*f` of this bond is a power, which makes it {sb}")
                } else {
                    format!("this makes it {sb}")
                };
                d = d.with_secondary(span, label);
            }
        }
        if bare.is_none() && !self.rules.bare_sources.is_empty() {
            // The value's own dimension may come from such a source too
            // (an output that reads its junction's effort). Traced only
            // when there is such a source: each trace spends one of the
            // budget that gives later failures their "this makes it" labels.
            bare = self
                .origin_rule(a)
                .and_then(|(.., i)| self.bare_source_help(i));
        }
        if let Some(help) = bare {
            return d.with_help(help);
        }
        match (self.known(a), self.known(b)) {
            (Some(actual), Some(expected)) => match self.pseudo_help(&actual, &expected) {
                Some(help) => d.with_help(help),
                None => self.fix_help(d, item, primary, &actual, &expected),
            },
            _ => d,
        }
    }
}

fn within(inner: Span, outer: Span) -> bool {
    super::rules::within(inner, outer)
}

/// The part of a value to point at: through a unary minus, and through an
/// `if` to the branch that is not a zero.
fn narrow(value: &Expr) -> &Expr {
    match &value.kind {
        ExprKind::Unary(UnaryOp::Neg, a) => narrow(a),
        ExprKind::If {
            then, otherwise, ..
        } => {
            let zero = |e: &Expr| matches!(e.kind, ExprKind::Number(v) if v == 0.0);
            match (zero(then), zero(otherwise)) {
                (true, false) => narrow(otherwise),
                (false, true) => narrow(then),
                _ => value,
            }
        }
        _ => value,
    }
}
