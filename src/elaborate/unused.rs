//! Parameters, inputs, functions and tables a submodel declares but never uses,
//! warned about once, at the definition (not once per instance). A
//! submodel's signals are what its users may read, so they are never
//! warned about.

use super::plan::{Plan, Value};
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::syntax::ast::{self, ElementBody, Expr, ExprKind, Item};
use foldhash::{HashSet, HashSetExt};

/// Warns about the unused parameters, inputs and functions of a definition.
pub(super) fn check(decl: &ast::SubmodelDecl, plan: &Plan, sink: &mut Sink) {
    let mut used = HashSet::new();
    walk_items(&decl.items, &mut used);
    let mut unused: Vec<_> = plan
        .locals
        .values
        .iter()
        .filter(|(name, (value, _))| *value != Value::Signal && !used.contains(name.as_str()))
        .collect();
    unused.sort_by_key(|(_, (_, span))| *span);
    for (name, (value, span)) in unused {
        let what = match value {
            Value::Param { .. } => "parameter",
            Value::Input { .. } => "input",
            Value::Table => "table",
            _ => "function",
        };
        sink.push(
            Diagnostic::warning(
                codes::UNUSED,
                format!("the {what} `{name}` of `{}` is never used", decl.name.name),
            )
            .with_primary(*span, "defined here")
            .with_help("remove it, or use it in a law, a signal or an output of the submodel"),
        );
    }
}

fn walk_items(items: &[Item], used: &mut HashSet<String>) {
    for item in items {
        match item {
            Item::Param(d) => opt(&d.value, used),
            Item::Input(d) => opt(&d.default, used),
            Item::Function(d) => expr(&d.body, used),
            Item::Let(d) => expr(&d.value, used),
            Item::Element(d) => match &d.body {
                ElementBody::Value(e) => expr(e, used),
                ElementBody::Laws(laws) => laws.iter().for_each(|l| expr(&l.value, used)),
            },
            Item::Init(d) => {
                expr(&d.value, used);
                if let Some(sc) = &d.scale {
                    expr(&sc.value, used);
                }
            }
            Item::Output(d) => expr(&d.value, used),
            Item::Instance(d) => d.args.iter().for_each(|a| expr(&a.value, used)),
            Item::For(d) => walk_items(&d.items, used),
            _ => {}
        }
    }
}

fn opt(e: &Option<Expr>, used: &mut HashSet<String>) {
    if let Some(e) = e {
        expr(e, used);
    }
}

fn expr(e: &Expr, used: &mut HashSet<String>) {
    crate::stack::guard(|| expr_here(e, used));
}

fn expr_here(e: &Expr, used: &mut HashSet<String>) {
    match &e.kind {
        ExprKind::Number(_) | ExprKind::BondVar { .. } => {}
        ExprKind::Path(p) => {
            used.insert(p.segments[0].name.clone());
        }
        ExprKind::Unary(_, a) => expr(a, used),
        ExprKind::Binary(_, a, b) => {
            expr(a, used);
            expr(b, used);
        }
        ExprKind::Call { name, args } => {
            used.insert(name.name.clone());
            args.iter().for_each(|a| expr(a, used));
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            expr(cond, used);
            expr(then, used);
            expr(otherwise, used);
        }
    }
}
