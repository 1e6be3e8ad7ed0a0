//! The warnings about numbers: a number alone beside a quantity that took
//! its dimension in SI units where the model writes a scaled unit
//! (`W0041`), and a parameter or signal without a unit whose use gives it
//! a dimension (`W0040`).

use super::Reporter;
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::dimensions::linear::Form;

impl Reporter<'_, '_> {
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
