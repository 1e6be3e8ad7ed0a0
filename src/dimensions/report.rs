//! How the check reports a failed rule, and the fixes it can suggest.
//!
//! A dimension is shown in the units the model itself writes, then in the
//! SI base form: `Pa (kg/(m s^2))`, `N s/m (kg/s)`, `m^3/s`. A failure
//! shows the value's dimension and the expected one, and where the
//! expected one came from. The help lines recognise the usual slips: a
//! square root too few or too many, a length where an area is meant (or an
//! area missing), a number with a unit written inline.

use super::linear::Form;
use super::rules::{RuleKind, Rules};
use super::solve::{trace, Pass};
use crate::diagnostics::{codes, Code, Diagnostic, Sink};
use crate::graph::{BondGraph, Builtin, EdgeIndex, Expr, ExprKind};
use crate::syntax::ast::{BinaryOp, PortVariable, UnaryOp};
use crate::syntax::Span;
use crate::units::{quantity, si_name, Dim, Q};
use std::collections::{HashMap, HashSet};

/// The units a model writes, by dimension: the names its author uses.
#[derive(Debug, Clone, Default)]
pub struct UnitBook {
    names: HashMap<Dim, String>,
    /// The first scaled unit (`mm`, `bar`) the model writes for a dimension.
    pub scaled: HashMap<Dim, String>,
    /// Whether the model writes a unit on a parameter, a signal or a bond
    /// (units on outputs alone only choose how they are shown).
    pub any: bool,
}

impl UnitBook {
    /// The coherent units of a model (those whose values are SI, `Pa`,
    /// `N s/m`), first written first.
    pub fn of(graph: &BondGraph) -> UnitBook {
        let mut book = UnitBook::default();
        let written = graph
            .params
            .iter()
            .map(|p| &p.unit)
            .chain(graph.signals.iter().map(|s| &s.unit))
            .flatten()
            .map(|w| &w.unit);
        let bonds: Vec<&crate::units::Unit> = graph
            .bonds()
            .filter_map(|b| graph[b].units.as_ref())
            .flat_map(|u| [&u.effort.unit, &u.flow.unit])
            .collect();
        let outputs = graph
            .outputs
            .iter()
            .filter_map(|o| o.unit.as_ref())
            .map(|w| &w.unit);
        book.any = written.clone().next().is_some() || !bonds.is_empty();
        let n_values = written.clone().count() + bonds.len();
        for (i, unit) in written.chain(bonds).chain(outputs).enumerate() {
            if unit.dim.is_none() {
                continue;
            }
            // An output's unit only shows a value: it says nothing of the
            // units the model's numbers are in.
            let names = match unit.is_coherent() {
                true => &mut book.names,
                false if i < n_values => &mut book.scaled,
                false => continue,
            };
            names.entry(unit.dim).or_insert_with(|| unit.text.clone());
        }
        book
    }

    /// The name of a dimension: the model's unit, or the named SI unit, or
    /// the SI base form, followed by the base form when it differs.
    pub fn show(&self, dim: &Dim) -> String {
        if dim.is_none() {
            return "dimensionless".to_string();
        }
        let base = dim.to_string();
        let name = self
            .names
            .get(dim)
            .map(String::as_str)
            .or_else(|| si_name(dim));
        match name {
            Some(n) if n != base => format!("{n} ({base})"),
            _ => base,
        }
    }

    /// What a dimension is, for a sentence: `length`, `pressure`, or
    /// `values in m^2/s`.
    pub fn what(&self, dim: &Dim) -> String {
        match quantity(dim, None) {
            Some(q) => q.to_string(),
            None => format!("values in {}", self.unit_text(dim)),
        }
    }

    /// The model's own name for a dimension, or its SI name, for examples
    /// in help lines (`[mm]`-style suggestions use this unit).
    pub fn unit_text(&self, dim: &Dim) -> String {
        if dim.is_none() {
            return "1".to_string();
        }
        self.names
            .get(dim)
            .cloned()
            .or_else(|| si_name(dim).map(str::to_string))
            .unwrap_or_else(|| dim.to_string())
    }
}

const LENGTH: Dim = Dim::of([0, 1, 0, 0, 0, 0, 0]);
const AREA: Dim = Dim::of([0, 2, 0, 0, 0, 0, 0]);

/// A help line for an expression of dimension `actual` where `expected` is
/// needed, from the ratio between them: a length where an area is meant, a
/// missing area. `factors` are the dimensions of the expression's factors;
/// `single` says the expression is one name or call (no product).
pub fn ratio_help(
    book: &UnitBook,
    actual: &Dim,
    expected: &Dim,
    factors: &[Dim],
    single: bool,
) -> Option<String> {
    let missing = expected.div(actual)?;
    let extra = actual.div(expected)?;
    if missing == LENGTH && factors.contains(&LENGTH) {
        return Some(
            "the two differ by a length: is a length (a diameter, a stroke) written where an area is meant?"
                .to_string(),
        );
    }
    if extra == LENGTH && factors.contains(&AREA) {
        return Some(
            "the two differ by a length: is an area written where a length is meant?".to_string(),
        );
    }
    if !missing.is_integral() || missing.is_none() {
        return None;
    }
    if single {
        if let Some(what) = quantity(&missing, None) {
            return Some(format!(
                "the two differ by a factor of {}: is a multiplication by {} {what} missing?",
                book.show(&missing),
                article(what)
            ));
        }
        let what = quantity(&extra, None)?;
        return Some(format!(
            "the two differ by a factor of {}: is a division by {} {what} missing?",
            book.show(&extra),
            article(what)
        ));
    }
    if let Some(what) = quantity(&missing, None) {
        return Some(format!(
            "the expression lacks a factor of {}: {} {what} may be missing",
            book.show(&missing),
            article(what)
        ));
    }
    let what = quantity(&extra, None)?;
    Some(format!(
        "the expression has a factor of {} too many: {} {what} may be extra",
        book.show(&extra),
        article(what)
    ))
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// Whether replacing a factor of dimension `factor` (with sign `sign`: 1 in
/// the numerator, -1 in the denominator) by its square root turns `actual`
/// into `expected`.
pub fn root_would_fix(actual: &Dim, expected: &Dim, factor: &Dim, sign: i64) -> bool {
    let half = factor.pow(Q::new(i128::from(sign), 2).unwrap_or(Q::HALF));
    half.and_then(|h| actual.div(&h)).as_ref() == Some(expected)
}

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

    /// The help for a model that writes no units on its bonds, where a
    /// value misses its place by a power of a temperature or of an amount
    /// of substance alone: the mark of a thermal or chemical pseudo bond
    /// graph (temperature and heat flow) read as a power bond graph, in
    /// which every bond's `e*f` is a power.
    fn pseudo_help(&self, actual: &Dim, expected: &Dim) -> Option<&'static str> {
        const TEMPERATURE: usize = 4;
        const AMOUNT: usize = 5;
        let ratio = actual.div(expected)?;
        let only = |base: usize| {
            ratio.0[base] != Q::ZERO
                && (0..ratio.0.len()).all(|j| j == base || ratio.0[j] == Q::ZERO)
        };
        if self.bond_units {
            return None;
        }
        if only(TEMPERATURE) {
            Some("every bond's effort times flow is taken as a power: for a thermal pseudo bond graph (a temperature and a heat flow), write the units on one bond, `bond 1: a -> b [K, W]`, and the bonds joined to it may carry any product")
        } else if only(AMOUNT) {
            Some("every bond's effort times flow is taken as a power: for a chemical pseudo bond graph (a concentration and a molar flow), write the units on one bond, `bond 1: a -> b [mol/m^3, mol/s]`, and the bonds joined to it may carry any product")
        } else {
            None
        }
    }

    /// Warns about numbers written alone beside a quantity (`x > 2`) that
    /// took its dimension in SI units, where the model writes that
    /// dimension in a scaled unit (`[mm]`): the number may be meant in it.
    pub fn adopted_numbers(&mut self, sink: &mut Sink) {
        for (number, form) in &self.rules.literals {
            let Some(dim) = self.known(form).filter(|d| !d.is_none()) else {
                continue;
            };
            let Some(scaled) = self.book.scaled.get(&dim).cloned() else {
                continue;
            };
            let Ok(v) = crate::graph::expr::eval_constant(number, &[]) else {
                continue;
            };
            let v = crate::diagnostics::number(v);
            let si = self.book.unit_text(&dim);
            let d = Diagnostic::warning(
                codes::ADOPTED_NUMBER,
                format!("the number `{v}` is read as {v} {si}, and this model writes {} in `{scaled}`", self.book.what(&dim)),
            )
            .with_primary(number.span, format!("read as {v} {si}"))
            .with_note("a number added to, compared with or chosen against a quantity takes its dimension, in SI units")
            .with_help(format!("name it with the unit it is in: `param x_ref = {v} [{si}]`, or `[{scaled}]` if it is in {scaled}"));
            self.push(sink, d);
        }
    }

    fn memo_dim(&mut self, item: usize, node: &Expr) -> Option<Dim> {
        let form = self.rules.items[item]
            .memo
            .iter()
            .rev()
            .find(|(p, _)| std::ptr::eq(*p, node))
            .map(|(_, f)| f.clone())?;
        self.known(&form)
    }

    /// The help lines of a whole value of dimension `actual` where
    /// `expected` is needed: a square root missing or extra, an area for a
    /// length.
    fn fix_help(
        &mut self,
        d: Diagnostic,
        item: usize,
        value: &Expr,
        actual: &Dim,
        expected: &Dim,
    ) -> Diagnostic {
        let mut factors = Vec::new();
        collect_factors(value, 1, &mut factors);
        let mut dims = Vec::new();
        let mut leaves = Vec::new();
        for &(node, sign) in &factors {
            let Some(dim) = self.memo_dim(item, node) else {
                continue;
            };
            if node.is_numbers_only() || dim.is_none() {
                continue;
            }
            if root_would_fix(actual, expected, &dim, sign) {
                let shown = self.book.show(&dim);
                return d
                    .with_secondary(node.span, format!("the square root of this ({shown})?"))
                    .with_help("a square root may be missing: with the square root of the marked factor the two sides agree");
            }
            if let ExprKind::Call(Builtin::Sqrt, args) = &node.kind {
                if let Some(inner) = self.memo_dim(item, &args[0]) {
                    if root_would_fix(actual, expected, &inner, -sign) {
                        return d
                            .with_secondary(node.span, "this square root")
                            .with_help("a square root may be one too many: without the marked one the two sides agree");
                    }
                }
            }
            if !matches!(
                node.kind,
                ExprKind::Binary(BinaryOp::Mul | BinaryOp::Div, ..) | ExprKind::Unary(..)
            ) {
                leaves.push((node, sign, dim));
            }
            dims.push(dim);
        }
        if let Some((marked, under)) = root_of_product(actual, expected, &leaves) {
            let shown = self.book.show(&under);
            let d = marked.iter().fold(d, |d, node| {
                d.with_secondary(node.span, "under the square root?")
            });
            return d.with_help(format!(
                "a square root may be missing: with the square root of the product of the marked factors ({shown}) the two sides agree"
            ));
        }
        // A single name or call has no factor to drop: the help then says
        // what it would take to multiply or divide it by.
        let single = factors.len() == 1;
        match ratio_help(self.book, actual, expected, &dims, single) {
            Some(help) => d.with_help(help),
            None => d,
        }
    }

    /// Warns about numbers without a unit whose use gives them a dimension,
    /// in a model that writes units.
    pub fn unwritten_numbers(&mut self, sink: &mut Sink) {
        if !self.book.any {
            return;
        }
        for &(is_param, index, var) in &self.rules.numbers {
            let form = Form::var(var);
            let Some(dim) = self.known(&form).filter(|d| !d.is_none()) else {
                continue;
            };
            let graph = self.rules.graph;
            let (what, name, value) = if is_param {
                let p = &graph.params[index];
                ("parameter", &p.name, &p.value)
            } else {
                let s = &graph.signals[index];
                ("signal", &s.name, &s.value)
            };
            let shown = self.book.show(&dim);
            let unit = self.book.unit_text(&dim);
            let mut d = Diagnostic::warning(
                codes::INFERRED_UNIT,
                format!("the {what} `{name}` has no unit, and its use makes it {shown}"),
            )
            .with_primary(value.span, format!("read as {unit}"));
            if let Some((span, _)) = self.origin(&form) {
                d = d.with_secondary(span, format!("this use makes it {shown}"));
            }
            let d = d.with_help(format!(
                "write the unit its number is in: `[{unit}]`, or a scaled unit such as `[mm]` or `[bar]` if that is what the number means"
            ));
            self.push(sink, d);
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

/// Products of at most this many leaf factors are searched for a missing
/// square root (every subset is tried: 2^12 at most).
const MAX_LEAVES: usize = 12;

/// The smallest set of at least two leaf factors (with their sign and
/// dimension) whose product under one square root turns `actual` into
/// `expected`: `Cd*A*2*dp/rho` where `Cd*A*sqrt(2*dp/rho)` was meant marks
/// `dp` and `rho`. Returns the factors and the dimension of their product.
fn root_of_product<'e>(
    actual: &Dim,
    expected: &Dim,
    leaves: &[(&'e Expr, i64, Dim)],
) -> Option<(Vec<&'e Expr>, Dim)> {
    let n = leaves.len();
    if !(2..=MAX_LEAVES).contains(&n) {
        return None;
    }
    let want = actual.div(expected)?.pow(Q::int(2))?;
    let product = |mask: u32| {
        let mut dim = Some(Dim::NONE);
        for (i, (_, sign, d)) in leaves.iter().enumerate() {
            if mask & (1 << i) != 0 {
                dim = dim.and_then(|p| if *sign > 0 { p.mul(d) } else { p.div(d) });
            }
        }
        dim
    };
    let mut masks: Vec<u32> = (1u32..1 << n).filter(|m| m.count_ones() >= 2).collect();
    masks.sort_by_key(|m| m.count_ones());
    let mask = masks
        .into_iter()
        .find(|&m| product(m).as_ref() == Some(&want))?;
    let marked = (0..n).filter(|i| mask & (1 << i) != 0).map(|i| leaves[i].0);
    Some((marked.collect(), want))
}

/// The factors of a product or quotient, parents first, with their sign
/// (1 in the numerator, -1 in the denominator).
fn collect_factors<'e>(e: &'e Expr, sign: i64, out: &mut Vec<(&'e Expr, i64)>) {
    out.push((e, sign));
    match &e.kind {
        ExprKind::Binary(BinaryOp::Mul, a, b) => {
            collect_factors(a, sign, out);
            collect_factors(b, sign, out);
        }
        ExprKind::Binary(BinaryOp::Div, a, b) => {
            collect_factors(a, sign, out);
            collect_factors(b, -sign, out);
        }
        ExprKind::Unary(UnaryOp::Neg, a) => collect_factors(a, sign, out),
        _ => {}
    }
}
