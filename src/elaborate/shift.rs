//! Moving every span of a piece of syntax by one offset: an imported file's
//! statements into its place in the [`SourceMap`](crate::syntax::SourceMap),
//! an instance's copy of a submodel's body into its expansion.

use crate::syntax::ast::*;
use crate::syntax::Span;

fn span(s: &mut Span, delta: usize) {
    *s = s.shifted(delta);
}

fn ident(i: &mut Ident, delta: usize) {
    span(&mut i.span, delta);
}

fn unit(u: &mut Option<UnitText>, delta: usize) {
    if let Some(u) = u {
        span(&mut u.span, delta);
    }
}

fn opt_expr(e: &mut Option<Expr>, delta: usize) {
    if let Some(e) = e {
        expr(e, delta);
    }
}

/// Shifts an index expression.
pub(super) fn index(e: &mut IndexExpr, delta: usize) {
    crate::stack::guard(|| index_here(e, delta));
}

fn index_here(e: &mut IndexExpr, delta: usize) {
    span(&mut e.span, delta);
    match &mut e.kind {
        IndexKind::Int(_) => {}
        IndexKind::Var(v) => ident(v, delta),
        IndexKind::Sum(terms) => terms.iter_mut().for_each(|(_, t)| index(t, delta)),
        IndexKind::Product(factors) => factors.iter_mut().for_each(|f| index(f, delta)),
    }
}

/// Shifts a path.
pub(super) fn path(p: &mut Path, delta: usize) {
    span(&mut p.span, delta);
    p.segments.iter_mut().for_each(|s| ident(s, delta));
    p.indices.iter_mut().for_each(|(_, i)| index(i, delta));
}

/// Shifts an expression (guarded: a long sum is a deep tree).
pub(super) fn expr(e: &mut Expr, delta: usize) {
    crate::stack::guard(|| expr_here(e, delta));
}

fn expr_here(e: &mut Expr, delta: usize) {
    span(&mut e.span, delta);
    match &mut e.kind {
        ExprKind::Number(_) => {}
        ExprKind::Path(p) => path(p, delta),
        ExprKind::BondVar { bond, .. } => path(bond, delta),
        ExprKind::Unary(_, a) => expr(a, delta),
        ExprKind::Binary(_, a, b) => {
            expr(a, delta);
            expr(b, delta);
        }
        ExprKind::Call { name, args } => {
            ident(name, delta);
            args.iter_mut().for_each(|a| expr(a, delta));
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            expr(cond, delta);
            expr(then, delta);
            expr(otherwise, delta);
        }
    }
}

fn endpoint(e: &mut Endpoint, delta: usize) {
    ident(&mut e.node, delta);
    if let Some(more) = e.more.as_deref_mut() {
        span(&mut more.span, delta);
        if let Some(i) = &mut more.index {
            index(i, delta);
        }
        if let Some(p) = &mut more.port {
            ident(p, delta);
        }
    }
}

/// Shifts a statement and everything in it.
pub(super) fn item(it: &mut Item, delta: usize) {
    if delta == 0 {
        return;
    }
    match it {
        Item::Model(d) => {
            ident(&mut d.name, delta);
            span(&mut d.span, delta);
        }
        Item::Param(d) => {
            ident(&mut d.name, delta);
            opt_expr(&mut d.value, delta);
            unit(&mut d.unit, delta);
            span(&mut d.span, delta);
        }
        Item::Input(d) => {
            ident(&mut d.name, delta);
            opt_expr(&mut d.default, delta);
            unit(&mut d.unit, delta);
            span(&mut d.span, delta);
        }
        Item::Function(d) => {
            ident(&mut d.name, delta);
            d.params.iter_mut().for_each(|p| ident(p, delta));
            expr(&mut d.body, delta);
            span(&mut d.span, delta);
        }
        Item::Let(d) => {
            ident(&mut d.name, delta);
            expr(&mut d.value, delta);
            unit(&mut d.unit, delta);
            span(&mut d.span, delta);
        }
        Item::Junction(d) => {
            ident(&mut d.name, delta);
            span(&mut d.span, delta);
        }
        Item::Element(d) => element(d, delta),
        Item::Bond(d) => bond(d, delta),
        Item::Init(d) => {
            path(&mut d.target, delta);
            expr(&mut d.value, delta);
            if let Some(sc) = &mut d.scale {
                expr(&mut sc.value, delta);
                unit(&mut sc.unit, delta);
                span(&mut sc.span, delta);
            }
            span(&mut d.span, delta);
        }
        Item::Output(d) => {
            ident(&mut d.name, delta);
            expr(&mut d.value, delta);
            unit(&mut d.unit, delta);
            span(&mut d.span, delta);
        }
        Item::Table(d) => table(d, delta),
        Item::Stop(d) => {
            expr(&mut d.condition, delta);
            span(&mut d.span, delta);
        }
        Item::Sim(d) => {
            for s in &mut d.settings {
                path(&mut s.key, delta);
                expr(&mut s.value, delta);
                span(&mut s.span, delta);
            }
            span(&mut d.span, delta);
        }
        Item::Submodel(d) => {
            ident(&mut d.name, delta);
            d.ports.iter_mut().for_each(|p| ident(p, delta));
            d.items.iter_mut().for_each(|i| item(i, delta));
            span(&mut d.span, delta);
        }
        Item::Use(d) => {
            ident(&mut d.submodel, delta);
            ident(&mut d.instance, delta);
            span(&mut d.span, delta);
        }
        Item::Import(d) => {
            match &mut d.target {
                ImportTarget::File(_, s) => span(s, delta),
                ImportTarget::Module(p) => path(p, delta),
            }
            span(&mut d.span, delta);
        }
        Item::Instance(d) => instance(d, delta),
        Item::For(d) => {
            ident(&mut d.var, delta);
            index(&mut d.from, delta);
            index(&mut d.to, delta);
            d.items.iter_mut().for_each(|i| item(i, delta));
            span(&mut d.span, delta);
        }
    }
}

fn element(d: &mut ElementDecl, delta: usize) {
    ident(&mut d.name, delta);
    d.ports_mut().iter_mut().for_each(|p| ident(p, delta));
    match &mut d.body {
        ElementBody::Value(e) => expr(e, delta),
        ElementBody::Laws(laws) => {
            for law in laws {
                span(&mut law.target.span, delta);
                if let Some(p) = &mut law.target.port {
                    ident(p, delta);
                }
                expr(&mut law.value, delta);
                span(&mut law.span, delta);
            }
        }
    }
    span(&mut d.span, delta);
}

fn bond(d: &mut BondDecl, delta: usize) {
    ident(&mut d.id, delta);
    if let Some(more) = d.more.as_deref_mut() {
        if let Some(i) = &mut more.index {
            index(i, delta);
        }
        if let Some(u) = &mut more.unit {
            span(&mut u.span, delta);
        }
    }
    endpoint(&mut d.tail, delta);
    endpoint(&mut d.head, delta);
    span(&mut d.arrow_span, delta);
    span(&mut d.span, delta);
}

fn table(d: &mut TableDecl, delta: usize) {
    ident(&mut d.name, delta);
    match &mut d.points {
        TablePoints::Inline(points) => {
            for p in points {
                span(&mut p.x_span, delta);
                span(&mut p.y_span, delta);
            }
        }
        TablePoints::File(file) => {
            span(&mut file.path_span, delta);
            span(&mut file.x.span, delta);
            span(&mut file.y.span, delta);
            span(&mut file.span, delta);
        }
    }
    if let Some((_, s)) = &mut d.method {
        span(s, delta);
    }
    unit(&mut d.unit, delta);
    span(&mut d.span, delta);
}

fn instance(d: &mut InstanceDecl, delta: usize) {
    ident(&mut d.submodel, delta);
    ident(&mut d.name, delta);
    match &mut d.index {
        Some(InstanceIndex::One(i)) => index(i, delta),
        Some(InstanceIndex::Range(a, b)) => {
            index(a, delta);
            index(b, delta);
        }
        None => {}
    }
    for a in &mut d.args {
        ident(&mut a.name, delta);
        expr(&mut a.value, delta);
        unit(&mut a.unit, delta);
        span(&mut a.span, delta);
    }
    span(&mut d.span, delta);
}
