//! The rules of a graph: one walk states every dimension rule as an
//! equation between two [`Form`]s, with what to say if it fails.
//!
//! Nothing is solved here. The rules come in a fixed order, which is the
//! order they are trusted in ([`super::solve`]): the written units of bonds,
//! the power of each bond, the parameters (in their order of definition),
//! the signals, the elements, the outputs, the initial values and the
//! settings. Inside a value, the rules of its parts come before the rule of
//! the whole (its `whole` rule), so a wrong part is reported where it is.

use super::bonds::{At, Classes};
use super::linear::{Form, Var};
use crate::diagnostics::{codes, Code, Diagnostic};
use crate::graph::expr::eval_constant;
use crate::graph::{
    BondGraph, Builtin, ElementLaw, Expr, ExprKind, InitScale, NodeKind, PortLaw, WrittenUnit,
};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{BinaryOp, PortVariable, ScaleKind, UnaryOp};
use crate::syntax::Span;
use crate::units::{Dim, Q};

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

    // ------------------------------------------------------------ definitions

    /// The dimension of a definition, with the rule of its unit.
    fn definition(
        &mut self,
        what: &str,
        name: &str,
        span: Span,
        value: &'g Expr,
        unit: &'g Option<WrittenUnit>,
        declared: &'g Option<WrittenUnit>,
    ) -> Form {
        let mut whole_span = span.to(value.span);
        if let Some(w) = unit {
            whole_span = whole_span.to(w.span);
        }
        let item = self.begin(whole_span);
        if let (Some(given), Some(declared)) = (unit, declared) {
            let kind = RuleKind::GivenUnit {
                name: name.to_string(),
                given,
                declared,
            };
            let (a, b) = (Form::known(given.unit.dim), Form::known(declared.unit.dim));
            self.push(item, false, a, b, given.span, kind);
        }
        match unit {
            Some(w) => {
                let dim = Form::known(w.unit.dim);
                // Given in the instance's unit, the value has the dimension
                // the submodel declares, which its laws rely on.
                let declared_dim = declared.as_ref().map(|d| Form::known(d.unit.dim));
                let message = format!(
                    "the value of the {what} `{name}` does not have the dimension of its unit"
                );
                let its = format!("its unit `{}` is", w.unit.text);
                self.whole(
                    item,
                    codes::DECLARED_UNIT,
                    message,
                    value,
                    dim.clone(),
                    its,
                    Some(w.span),
                );
                declared_dim.unwrap_or(dim)
            }
            None if value.is_numbers_only() => self.fresh(format!("`{name}`")),
            None => self.dim(item, value),
        }
    }

    fn param(&mut self, i: usize) {
        let p = &self.graph.params[i];
        let form = self.definition("parameter", &p.name, p.span, &p.value, &p.unit, &p.declared);
        if p.unit.is_none() && p.value.is_numbers_only() {
            self.numbers.push((true, i, form.terms[0].0));
        }
        self.params[i] = form;
    }

    fn signal(&mut self, i: usize) {
        let s = &self.graph.signals[i];
        let form = self.definition("signal", &s.name, s.span, &s.value, &s.unit, &s.declared);
        if s.unit.is_none() && s.value.is_numbers_only() {
            self.numbers.push((false, i, form.terms[0].0));
        }
        self.signals[i] = form;
    }

    fn output(&mut self, i: usize) {
        let o = &self.graph.outputs[i];
        let form = self.definition("output", &o.name, o.span, &o.value, &o.unit, &None);
        self.outputs.push(form);
    }

    // ------------------------------------------------------------ elements

    fn element(&mut self, node: NodeIndex) {
        let graph = self.graph;
        let NodeKind::Element(element) = &graph[node].kind else {
            return;
        };
        let name = &graph[node].name;
        let bonds: Vec<Option<At>> = (0..element.ports.len())
            .map(|p| self.port_bond(node, p))
            .collect();
        let label = |b: At| graph.bond_label(b.bond);
        let item = self.begin(graph[node].span);
        use PortVariable::{Displacement, Effort, Flow, Momentum};
        match (&element.law, bonds.first().copied().flatten()) {
            (ElementLaw::Source { var, value }, Some(b)) => {
                let w = word(*var);
                let expected = self.bond_var(b, *var);
                let message = format!("the value of `{name}` is not the {w} of its bond");
                let what = format!("the {w} of {} is", label(b));
                let code = codes::ELEMENT_DIMENSION;
                if !value.is_numbers_only() {
                    let actual = self.dim(item, value);
                    if actual == Form::known(Dim::NONE) {
                        self.bare_sources
                            .push((self.rules.len(), name.to_string(), *var));
                    }
                    self.whole_of(item, code, message, value, actual, expected, what, None);
                }
            }
            (ElementLaw::LinearR { r }, Some(b)) => {
                let noun = ("resistance", "a resistance", "its effort over its flow");
                self.linear(item, name, b, r, (Effort, Flow), noun);
            }
            (ElementLaw::LinearC { c }, Some(b)) => {
                let noun = (
                    "capacitance",
                    "a capacitance",
                    "its displacement over its effort",
                );
                self.linear(item, name, b, c, (Displacement, Effort), noun);
            }
            (ElementLaw::LinearI { i }, Some(b)) => {
                let noun = ("inertance", "an inertance", "its momentum over its flow");
                self.linear(item, name, b, i, (Momentum, Flow), noun);
            }
            (ElementLaw::Transformer { modulus } | ElementLaw::Gyrator { modulus }, Some(b1)) => {
                if let Some(b2) = bonds.get(1).copied().flatten() {
                    let gyrator = matches!(element.law, ElementLaw::Gyrator { .. });
                    self.two_port(item, name, modulus, (b1, b2), gyrator);
                }
            }
            (ElementLaw::PortLaws(laws), _) => self.port_laws(node, laws, &bonds),
            _ => {}
        }
    }

    /// The rule of a linear one-port on bond `b`: its parameter `value` is
    /// the ratio `vars.0 / vars.1` of the bond's variables; `noun` names
    /// it (alone, with its article, and as that ratio).
    fn linear(
        &mut self,
        item: usize,
        name: &str,
        b: At,
        value: &'g Expr,
        vars: (PortVariable, PortVariable),
        noun: (&str, &str, &str),
    ) {
        let expected = self.ratio((b, vars.0), (b, vars.1));
        let message = format!("the {} of `{name}` does not fit its bond", noun.0);
        let label = self.graph.bond_label(b.bond);
        let what = format!("{} on {label}, {}, is", noun.1, noun.2);
        let code = codes::ELEMENT_DIMENSION;
        self.whole(item, code, message, value, expected, what, None);
    }

    /// The two rules of a TF (`e1 = m e2`, `f2 = m f1`) or a GY (`e1 = r
    /// f2`, `e2 = r f1`) on `bonds`: its modulus is each ratio.
    fn two_port(
        &mut self,
        item: usize,
        name: &str,
        modulus: &'g Expr,
        (b1, b2): (At, At),
        gyrator: bool,
    ) {
        use PortVariable::{Effort, Flow};
        let pairs = if gyrator {
            [((b1, Effort), (b2, Flow)), ((b2, Effort), (b1, Flow))]
        } else {
            [((b1, Effort), (b2, Effort)), ((b2, Flow), (b1, Flow))]
        };
        if modulus.is_numbers_only() {
            return;
        }
        let actual = self.dim(item, modulus);
        let label = |b: At| self.graph.bond_label(b.bond);
        for (num, den) in pairs {
            let expected = self.ratio(num, den);
            let what = format!(
                "the {} of {} over the {} of {} is",
                word(num.1),
                label(num.0),
                word(den.1),
                label(den.0)
            );
            let message = format!("the modulus of `{name}` does not fit its bonds");
            let code = codes::ELEMENT_DIMENSION;
            self.whole_of(
                item,
                code,
                message,
                modulus,
                actual.clone(),
                expected,
                what,
                None,
            );
        }
    }

    /// The rules of the laws written at an element's ports: each side of
    /// a law has the dimension of its target (over a time for a rate law).
    fn port_laws(&mut self, node: NodeIndex, laws: &'g [PortLaw], bonds: &[Option<At>]) {
        let graph = self.graph;
        for law in laws {
            let Some(b) = bonds.get(law.port).copied().flatten() else {
                continue;
            };
            let port = graph.port_label(node, law.port);
            let item = self.begin(law.span.to(law.value.span));
            let w = word(law.target);
            let label = graph.bond_label(b.bond);
            let mut expected = self.bond_var(b, law.target);
            let mut what = format!("the {w} of {label} is");
            if law.rate {
                expected = expected.div(&Form::known(Dim::TIME)).unwrap_or(expected);
                what = format!("the rate of change of the {w} of {label} is");
            }
            let message = format!("the two sides of the law of `{port}` have different dimensions");
            self.whole(
                item,
                codes::LAW_DIMENSION,
                message,
                &law.value,
                expected,
                what,
                None,
            );
        }
    }

    /// `num / den` of bond variables.
    fn ratio(&self, num: (At, PortVariable), den: (At, PortVariable)) -> Form {
        let n = self.bond_var(num.0, num.1);
        n.div(&self.bond_var(den.0, den.1)).unwrap_or(n)
    }

    fn inits(&mut self) {
        let graph = self.graph;
        for init in &graph.inits {
            let Some(bond) = self.port_bond(init.node, init.port) else {
                continue;
            };
            let state = format!(
                "{}.{}",
                graph.port_label(init.node, init.port),
                init.var.letter()
            );
            let item = self.begin(init.span);
            let expected = self.bond_var(bond, init.var);
            let message = format!("the initial value of `{state}` does not have its dimension");
            self.whole(
                item,
                codes::DECLARED_UNIT,
                message,
                &init.value,
                expected.clone(),
                format!("`{state}` is"),
                None,
            );
            if let Some(scale) = &init.scale {
                self.init_scale(scale, &state, expected);
            }
        }
    }

    /// `nominal v` or `atol v` of an `init`: in the dimension of its state,
    /// and of its unit when it has one.
    fn init_scale(&mut self, scale: &'g InitScale, state: &str, expected: Form) {
        let what = match scale.kind {
            ScaleKind::Nominal => "nominal value",
            ScaleKind::Atol => "absolute tolerance",
        };
        let item = self.begin(scale.span);
        let message = format!("the {what} of `{state}` does not have its dimension");
        let Some(w) = &scale.unit else {
            let its = format!("`{state}` is");
            self.whole(
                item,
                codes::DECLARED_UNIT,
                message,
                &scale.value,
                expected,
                its,
                None,
            );
            return;
        };
        let dim = Form::known(w.unit.dim);
        self.whole(
            item,
            codes::DECLARED_UNIT,
            format!("the {what} of `{state}` does not have the dimension of its unit"),
            &scale.value,
            dim.clone(),
            format!("its unit `{}` is", w.unit.text),
            Some(w.span),
        );
        // The value in its unit against the state: labelled on the value.
        let its = format!("`{state}` is");
        self.whole_of(
            item,
            codes::DECLARED_UNIT,
            message,
            &scale.value,
            dim,
            expected,
            its,
            None,
        );
    }

    fn settings(&mut self) {
        let s = &self.graph.settings;
        for (key, setting, dim) in [
            ("t_start", &s.t_start, Dim::TIME),
            ("t_end", &s.t_end, Dim::TIME),
            ("dt", &s.dt, Dim::TIME),
            ("max_step", &s.max_step, Dim::TIME),
            ("rtol", &s.rtol, Dim::NONE),
            ("atol", &s.atol, Dim::NONE),
        ] {
            let Some(value) = setting else { continue };
            let item = self.begin(value.span);
            let message = format!("the setting `{key}` does not have its dimension");
            self.whole(
                item,
                codes::DECLARED_UNIT,
                message,
                value,
                Form::known(dim),
                format!("`{key}` is"),
                None,
            );
        }
    }

    /// A `stop when` condition is a truth value: its comparisons join values
    /// of one dimension, like any other.
    fn stops(&mut self) {
        for stop in &self.graph.stops {
            let item = self.begin(stop.span);
            self.dim(item, &stop.condition);
        }
    }

    // ------------------------------------------------------------ expressions

    /// The dimension of an expression, stating the rules of its parts.
    fn dim(&mut self, item: usize, e: &'g Expr) -> Form {
        self.stack.push(e.span);
        let form = self.dim_of(item, e);
        self.stack.pop();
        self.items[item].memo.push((e as *const Expr, form.clone()));
        form
    }

    fn dim_of(&mut self, item: usize, e: &'g Expr) -> Form {
        match &e.kind {
            ExprKind::Number(v) if *v == 0.0 => self.fresh("0".to_string()),
            ExprKind::Number(_) => Form::known(Dim::NONE),
            ExprKind::Param(id) => self.params[id.0].clone(),
            ExprKind::Signal(id) => self.signals[id.0].clone(),
            ExprKind::Time => Form::known(Dim::TIME),
            ExprKind::PortVar { node, port, var } => match self.port_bond(*node, *port) {
                Some(bond) => self.bond_var(bond, *var),
                None => self.fresh("a port without a bond".to_string()),
            },
            ExprKind::JunctionVar { node, var } => {
                match self.classes.junction_class[node.index()] {
                    Some(class) if *var == PortVariable::Effort => {
                        Form::var(self.classes.efforts[class])
                    }
                    Some(class) => Form::var(self.classes.flows[class]),
                    None => self.fresh("a junction without bonds".to_string()),
                }
            }
            ExprKind::BondVar { bond, var } => self.bond_var(self.named(*bond), *var),
            ExprKind::Unary(UnaryOp::Neg, a) => self.dim(item, a),
            ExprKind::Unary(UnaryOp::Not, a) => {
                self.dim(item, a);
                Form::known(Dim::NONE)
            }
            ExprKind::Binary(op, a, b) => self.binary(item, e, *op, a, b),
            ExprKind::Call(builtin, args) => self.call(item, e, *builtin, args),
            // A table's argument may be anything (its breakpoints carry no
            // unit); its value has the table's unit, or is free without one.
            ExprKind::Table(id, arg) => {
                self.dim(item, arg);
                match &self.graph.tables[id.0].unit {
                    Some(w) => Form::known(w.unit.dim),
                    None => self.fresh(format!("the table `{}`", self.graph.tables[id.0].name)),
                }
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                self.dim(item, cond);
                let t = self.dim(item, then);
                let o = self.dim(item, otherwise);
                self.same(item, "the two branches of `if`", then, t, otherwise, o)
            }
        }
    }

    /// `a` and `b` have one dimension; gives `a`'s. A number written alone
    /// on one side (`t - 0.1`, `x > 0.002`, `max(p, 1e5)`) takes the other
    /// side's dimension, in SI units: the rule holds, and the number is
    /// kept for the warning of a model that writes that dimension in a
    /// scaled unit. Two numbers are dimensionless, as in a product.
    fn same(
        &mut self,
        item: usize,
        what: &str,
        a: &'g Expr,
        fa: Form,
        b: &'g Expr,
        fb: Form,
    ) -> Form {
        match (a.is_numbers_only(), b.is_numbers_only()) {
            (false, true) => return self.adopt(b, fa),
            (true, false) => return self.adopt(a, fb),
            _ => {}
        }
        let kind = RuleKind::Same {
            what: what.to_string(),
            a,
            b,
        };
        self.push(item, false, fa.clone(), fb, b.span, kind);
        fa
    }

    /// A number that takes the dimension `form` of the value beside it.
    fn adopt(&mut self, number: &'g Expr, form: Form) -> Form {
        let zero = eval_constant(number, &[]).is_ok_and(|v| v == 0.0);
        if !zero {
            self.literals.push((number, form.clone()));
        }
        form
    }

    fn dimensionless(&mut self, item: usize, what: &str, arg: &'g Expr, form: Form) {
        let kind = RuleKind::Dimensionless {
            what: what.to_string(),
            arg,
        };
        self.push(item, false, form, Form::known(Dim::NONE), arg.span, kind);
    }

    fn binary(&mut self, item: usize, e: &'g Expr, op: BinaryOp, a: &'g Expr, b: &'g Expr) -> Form {
        let fa = self.dim(item, a);
        let fb = self.dim(item, b);
        let sides = || format!("the two sides of `{}`", op.symbol());
        let result = match op {
            BinaryOp::Add | BinaryOp::Sub => Some(self.same(item, &sides(), a, fa, b, fb)),
            BinaryOp::Mul => fa.mul(&fb),
            BinaryOp::Div => fa.div(&fb),
            BinaryOp::Pow => return self.raised(item, e, a, fa, b, fb),
            BinaryOp::Lt
            | BinaryOp::Le
            | BinaryOp::Gt
            | BinaryOp::Ge
            | BinaryOp::Eq
            | BinaryOp::Ne => {
                self.same(item, &sides(), a, fa, b, fb);
                Some(Form::known(Dim::NONE))
            }
            BinaryOp::And | BinaryOp::Or => Some(Form::known(Dim::NONE)),
        };
        result.unwrap_or_else(|| self.too_complex(e))
    }

    fn raised(
        &mut self,
        item: usize,
        e: &'g Expr,
        a: &'g Expr,
        fa: Form,
        b: &'g Expr,
        fb: Form,
    ) -> Form {
        self.dimensionless(item, "an exponent", b, fb);
        let exponent = b
            .is_numbers_only()
            .then(|| eval_constant(b, &[]).ok())
            .flatten()
            .and_then(|k| Q::from_f64(k, MAX_EXPONENT_DEN));
        if let Some(k) = exponent {
            return fa.pow(k).unwrap_or_else(|| self.too_complex(e));
        }
        let kind = RuleKind::PowerBase {
            base: a,
            exponent: b,
        };
        self.push(item, false, fa, Form::known(Dim::NONE), a.span, kind);
        Form::known(Dim::NONE)
    }

    fn call(&mut self, item: usize, e: &'g Expr, builtin: Builtin, args: &'g [Expr]) -> Form {
        let forms: Vec<Form> = args.iter().map(|a| self.dim(item, a)).collect();
        let none = Form::known(Dim::NONE);
        let name = builtin.name();
        let pair = |i: usize, j: usize| (&args[i], forms[i].clone(), &args[j], forms[j].clone());
        match builtin {
            Builtin::Sqrt => forms[0].pow(Q::HALF).unwrap_or_else(|| self.too_complex(e)),
            Builtin::Abs => forms[0].clone(),
            Builtin::Sign => none,
            Builtin::Min | Builtin::Max | Builtin::Atan2 => {
                let (a, fa, b, fb) = pair(0, 1);
                let x = self.same(
                    item,
                    &format!("the two arguments of `{name}`"),
                    a,
                    fa,
                    b,
                    fb,
                );
                if builtin == Builtin::Atan2 {
                    none
                } else {
                    x
                }
            }
            Builtin::Exp
            | Builtin::Ln
            | Builtin::Log10
            | Builtin::Sin
            | Builtin::Cos
            | Builtin::Tan
            | Builtin::Atan
            | Builtin::Tanh => {
                self.dimensionless(item, &format!("`{name}`"), &args[0], forms[0].clone());
                none
            }
            Builtin::Step | Builtin::Ramp => {
                // Switching times are times; written as numbers alone, they are seconds.
                for (a, fa) in args.iter().zip(&forms) {
                    if !a.is_numbers_only() {
                        let kind = RuleKind::Same {
                            what: format!("the time `t` and the argument of `{name}`"),
                            a: e,
                            b: a,
                        };
                        self.push(
                            item,
                            false,
                            Form::known(Dim::TIME),
                            fa.clone(),
                            a.span,
                            kind,
                        );
                    }
                }
                if builtin == Builtin::Ramp && args.len() == 1 {
                    Form::known(Dim::TIME)
                } else {
                    none
                }
            }
            Builtin::Ssqrt => {
                let (a, fa, b, fb) = pair(0, 1);
                let x = self.same(item, "the two arguments of `ssqrt`", a, fa, b, fb);
                x.pow(Q::HALF).unwrap_or_else(|| self.too_complex(e))
            }
            Builtin::Stribeck => {
                let (v, fv, vs, fvs) = pair(0, 3);
                self.same(
                    item,
                    "the speed `v` and the Stribeck speed `vs` of `stribeck`",
                    v,
                    fv.clone(),
                    vs,
                    fvs,
                );
                let (_, _, eps, feps) = pair(0, 4);
                self.same(
                    item,
                    "the speed `v` and the band `v_eps` of `stribeck`",
                    v,
                    fv,
                    eps,
                    feps,
                );
                let (fc, ffc, fs, ffs) = pair(1, 2);
                self.same(
                    item,
                    "the two friction forces `Fc` and `Fs` of `stribeck`",
                    fc,
                    ffc,
                    fs,
                    ffs,
                )
            }
        }
    }

    /// Reports an expression whose exponents overflow; gives an unknown.
    fn too_complex(&mut self, e: &Expr) -> Form {
        self.errors.push(
            Diagnostic::error(
                codes::POWER_EXPONENT,
                "the dimension of this expression is too complex to follow",
            )
            .with_primary(e.span, "its exponents overflow")
            .with_note("bgc follows exponents as fractions of 64-bit integers"),
        );
        self.fresh("a value in error".to_string())
    }
}
