//! `Params` (the model's values as defaults), its `Default`, `Values`
//! (every parameter resolved) and the resolution in dependency order.

use std::fmt::Write as _;

use crate::equations::ParamInfo;
use crate::graph::expr::ParamId;

use super::super::expr;
use super::super::writer::{literal, Writer};
use super::{doc_text, Layout};

/// `Params`, its `Default`, `Values` and the resolution in dependency order.
pub fn emit_params(w: &mut Writer, l: &Layout) {
    let (defs, eq) = (l.defs(), l.eq());
    w.doc(format!(
        "The parameters of `{}`, the model's values as defaults, in SI units\n\
         (a value the model writes in `mm` is here in `m`). A derived\n\
         parameter (its expression uses others) is `None` to compute it from\n\
         its expression, or `Some(value)` to override it (as `bgc sim --set`).\n\
         Pass them to `Model::new`.",
        eq.name
    ));
    w.line("#[derive(Debug, Clone, Copy, PartialEq)]");
    w.line("#[allow(non_snake_case)]");
    w.open("pub struct Params {");
    for (i, p) in defs.params.iter().enumerate() {
        w.doc(param_doc(l, i, p));
        let ty = if l.derived[i] { "Option<f64>" } else { "f64" };
        w.line(format!("pub {}: {ty},", l.fields[i]));
    }
    w.close("}");
    emit_defaults_and_values(w, l);
    emit_resolve(w, l);
    w.line("");
    w.line("#[allow(dead_code)]");
    w.open("impl Values {");
    w.doc("The values in declaration order (as `PARAM_NAMES`).");
    w.open("pub fn to_array(self) -> [f64; N_PARAMS] {");
    let all: Vec<String> = l.fields.iter().map(|f| format!("self.{f}")).collect();
    w.line(format!("[{}]", all.join(", ")));
    w.close("}");
    w.close("}");
}

/// The doc comment of the field of parameter `i`, `p`: its description,
/// unit (SI, and how the model writes it) and definition.
fn param_doc(l: &Layout, i: usize, p: &ParamInfo) -> String {
    let mut doc = String::new();
    if let Some(d) = &p.description {
        doc.push_str(&doc_text(d));
    } else {
        doc.push_str(&format!("`{}`", p.name));
    }
    match (p.unit.as_ref().map(|u| &u.text), &p.si_unit) {
        (Some(written), Some(si)) => {
            let _ = write!(
                doc,
                " \\[{si}\\] (the model writes it in {written}; the value here is SI)"
            );
        }
        (Some(written), None) => {
            let _ = write!(doc, " \\[{written}\\]");
        }
        (None, Some(si)) => {
            let _ = write!(doc, " \\[{si}\\]");
        }
        (None, None) => {}
    }
    let _ = write!(doc, "\n\n`param {} = {}`", p.name, l.text(p.value.span));
    if l.derived[i] {
        doc.push_str("\n\n`None`: computed from this expression.");
    }
    doc
}

/// `impl Default for Params` (the model's values) and `struct Values`.
fn emit_defaults_and_values(w: &mut Writer, l: &Layout) {
    let defs = l.defs();
    let defaults = defs.param_values(&[]).unwrap_or_default();
    w.line("");
    w.open("impl Default for Params {");
    w.doc("The model's values.");
    w.line("#[allow(clippy::approx_constant, clippy::excessive_precision)]");
    w.open("fn default() -> Params {");
    w.open("Params {");
    for (i, _) in defs.params.iter().enumerate() {
        let value = if l.derived[i] {
            "None".to_string()
        } else {
            literal(defaults.get(i).copied().unwrap_or(f64::NAN))
        };
        w.line(format!("{}: {value},", l.fields[i]));
    }
    w.close("}");
    w.close("}");
    w.close("}");
    w.line("");
    w.doc("Every parameter's value, derived ones resolved (`Model::values`).");
    w.line("#[derive(Debug, Clone, Copy, PartialEq)]");
    w.line("#[allow(dead_code, non_snake_case)]");
    w.open("pub struct Values {");
    for (i, p) in defs.params.iter().enumerate() {
        w.doc(format!("`{}`", p.name));
        w.line(format!("pub {}: f64,", l.fields[i]));
    }
    w.close("}");
}

/// `Params::resolve`: every derived parameter computed in dependency order,
/// unless overridden.
fn emit_resolve(w: &mut Writer, l: &Layout) {
    let defs = l.defs();
    w.line("");
    w.line("#[allow(dead_code)]");
    w.open("impl Params {");
    w.doc(
        "Every value: each derived parameter computed, in dependency order,\n\
         from the values before it (as `bgc sim` does), unless overridden.",
    );
    w.line("#[allow(clippy::approx_constant, clippy::eq_op, clippy::excessive_precision)]");
    w.open("pub fn resolve(&self) -> Values {");
    if defs.params.is_empty() {
        w.line("Values {}");
    } else {
        w.open("let mut p = Values {");
        for f in &l.fields {
            w.line(format!("{f}: f64::NAN,"));
        }
        w.close("};");
        let param = |id: ParamId| format!("p.{}", l.fields[id.0]);
        for &id in &defs.param_order {
            let f = &l.fields[id.0];
            if l.derived[id.0] {
                let e = expr::constant(&defs.params[id.0].value, &param);
                w.open(format!("p.{f} = match self.{f} {{"));
                w.line("Some(value) => value,");
                w.line(format!("None => {e},"));
                w.close("};");
            } else {
                w.line(format!("p.{f} = self.{f};"));
            }
        }
        w.line("p");
    }
    w.close("}");
    w.close("}");
}
