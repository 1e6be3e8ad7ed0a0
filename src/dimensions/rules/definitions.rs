//! The rules of the definitions and statements: parameters, signals and
//! outputs (a written unit against the value), initial values and their
//! scales, the run's settings and `stop` conditions.
//!
//! A value of numbers alone states no rule of its own: it takes the
//! dimension its use gives it.

use super::{RuleKind, Rules};
use crate::diagnostics::codes;
use crate::dimensions::linear::Form;
use crate::graph::{Expr, InitScale, WrittenUnit};
use crate::syntax::ast::ScaleKind;
use crate::syntax::Span;
use crate::units::Dim;

impl<'g> Rules<'g> {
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

    pub(super) fn param(&mut self, i: usize) {
        let p = &self.graph.params[i];
        let form = self.definition("parameter", &p.name, p.span, &p.value, &p.unit, &p.declared);
        if p.unit.is_none() && p.value.is_numbers_only() {
            self.numbers.push((true, i, form.terms[0].0));
        }
        self.params[i] = form;
    }

    pub(super) fn signal(&mut self, i: usize) {
        let s = &self.graph.signals[i];
        let form = self.definition("signal", &s.name, s.span, &s.value, &s.unit, &s.declared);
        if s.unit.is_none() && s.value.is_numbers_only() {
            self.numbers.push((false, i, form.terms[0].0));
        }
        self.signals[i] = form;
    }

    pub(super) fn output(&mut self, i: usize) {
        let o = &self.graph.outputs[i];
        let form = self.definition("output", &o.name, o.span, &o.value, &o.unit, &None);
        self.outputs.push(form);
    }

    pub(super) fn inits(&mut self) {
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

    pub(super) fn settings(&mut self) {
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
    pub(super) fn stops(&mut self) {
        for stop in &self.graph.stops {
            let item = self.begin(stop.span);
            self.dim(item, &stop.condition);
        }
    }
}
