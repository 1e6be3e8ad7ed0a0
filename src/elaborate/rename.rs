//! Names made full paths: every name an expression of a body uses is
//! rewritten to the flat name it denotes (`C35.q` in the instance `pilot`
//! becomes `pilot.C35.q`, `piston.x` at the top the signal `piston.x`),
//! and the loop variables become numbers.
//!
//! What a name denotes is decided here, by the scopes of the bodies; what
//! it may see (a parameter cannot use a signal, ...) is still the graph
//! builder's check, on the flat names.

use super::codes;
use super::expand::{Expander, Frame};
use super::index::{self, indexed, Bindings};
use super::plan::Plan;
use crate::diagnostics::Diagnostic;
use crate::syntax::ast::{self, Expr, ExprKind, Ident, Path, PortVariable};
use crate::syntax::Builtin;
use std::rc::Rc;

/// Where an expression stands.
#[derive(Clone, Copy)]
pub(super) struct Ctx<'c> {
    pub frame: &'c Frame<'c>,
    pub loops: &'c Bindings,
    /// In a law of an element: its declared ports (empty for a one-port),
    /// whose variables (`e`, `h.e`) are the element's own.
    pub law_ports: Option<&'c [Ident]>,
    /// In a function's body: its arguments.
    pub fn_args: &'c [Ident],
}

impl<'c> Ctx<'c> {
    pub fn new(frame: &'c Frame<'c>, loops: &'c Bindings) -> Ctx<'c> {
        Ctx {
            frame,
            loops,
            law_ports: None,
            fn_args: &[],
        }
    }
}

/// A path resolved: what to put in its place.
enum Resolved {
    /// The path, its leading names replaced by one full name.
    Path(Path),
    /// A loop variable's value.
    Number(f64),
    /// Left as written.
    Same,
}

impl Expander<'_> {
    /// Rewrites an expression in place.
    pub(super) fn rename_expr(&mut self, expr: &mut Expr, ctx: Ctx) {
        crate::stack::guard(|| self.rename_here(expr, ctx));
    }

    fn rename_here(&mut self, expr: &mut Expr, ctx: Ctx) {
        match &mut expr.kind {
            ExprKind::Number(_) => {}
            ExprKind::Path(path) => match self.resolve_path(path, ctx, false) {
                Resolved::Path(p) => *path = p,
                Resolved::Number(v) => expr.kind = ExprKind::Number(v),
                Resolved::Same => {}
            },
            ExprKind::BondVar { bond, .. } => {
                if let Some(name) = self.bond_name(bond, ctx) {
                    let span = bond.span;
                    *bond = single(name, span);
                }
            }
            ExprKind::Unary(_, a) => self.rename_expr(a, ctx),
            ExprKind::Binary(_, a, b) => {
                self.rename_expr(a, ctx);
                self.rename_expr(b, ctx);
            }
            ExprKind::Call { name, args } => {
                if !ctx.frame.prefix.is_empty() && Builtin::from_name(&name.name).is_none() {
                    name.name = format!("{}{}", ctx.frame.prefix, name.name);
                }
                for arg in args {
                    self.rename_expr(arg, ctx);
                }
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                self.rename_expr(cond, ctx);
                self.rename_expr(then, ctx);
                self.rename_expr(otherwise, ctx);
            }
        }
    }

    /// Rewrites a path that names a node's variable or a state (`init`).
    pub(super) fn rename_path(&mut self, path: &mut Path, ctx: Ctx) {
        if let Resolved::Path(p) = self.resolve_path(path, ctx, true) {
            *path = p;
        }
    }

    fn resolve_path(&mut self, path: &Path, ctx: Ctx, target: bool) -> Resolved {
        let segments = &path.segments;
        let first = &segments[0];
        let unindexed = path.indices.is_empty();
        if segments.len() == 1 && unindexed && !target {
            if let Some((_, v)) = ctx.loops.iter().rev().find(|(v, _)| *v == first.name) {
                return Resolved::Number(*v as f64);
            }
            if ctx.fn_args.iter().any(|a| a.name == first.name)
                || matches!(first.name.as_str(), "t" | "pi")
                || (ctx.law_ports.is_some() && PortVariable::from_letter(&first.name).is_some())
            {
                return Resolved::Same;
            }
        }
        if let Some(ports) = ctx.law_ports {
            if segments.len() == 2
                && unindexed
                && ports.iter().any(|p| p.name == first.name)
                && PortVariable::from_letter(&segments[1].name).is_some()
            {
                return Resolved::Same;
            }
        }
        let Some((prefix, taken)) = self.walk_instances(path, segments.len() - 1, ctx) else {
            return Resolved::Same;
        };
        if prefix.is_empty() && taken == 0 && unindexed {
            return Resolved::Same;
        }
        let head = &segments[taken];
        let span = first.span.to(head.span);
        let mut rest = vec![Ident {
            name: format!("{prefix}{}", head.name),
            span,
        }];
        rest.extend(segments[taken + 1..].iter().cloned());
        Resolved::Path(Path {
            segments: rest,
            indices: Vec::new(),
            span: path.span,
        })
    }

    /// Follows the leading segments of `path` that name instances (at most
    /// `limit` of them): the flat prefix they make and how many they are.
    /// `None` when an index was wrong (reported).
    fn walk_instances(&mut self, path: &Path, limit: usize, ctx: Ctx) -> Option<(String, usize)> {
        let mut prefix = ctx.frame.prefix.clone();
        let mut plan: Rc<Plan> = ctx.frame.plan.clone();
        let mut taken = 0;
        while taken < limit {
            let segment = &path.segments[taken];
            let Some(entry) = plan.locals.instances.get(&segment.name) else {
                break;
            };
            // An instance whose declaration failed was reported there.
            let def = entry.def?;
            let given = path
                .indices
                .iter()
                .find(|(k, _)| *k == taken)
                .map(|(_, i)| i);
            let index = self.check_index(
                &segment.name,
                entry.indices.as_ref(),
                given,
                segment.span,
                ctx.loops,
            )?;
            prefix = format!("{prefix}{}.", indexed(&segment.name, index));
            plan = self.plan_of(def);
            taken += 1;
        }
        if let Some((k, i)) = path.indices.iter().find(|(k, _)| *k >= taken) {
            self.sink.push(
                Diagnostic::error(
                    codes::BAD_INDEX,
                    format!("`{}` is not an array of instances", path.segments[*k].name),
                )
                .with_primary(i.span, "an index here")
                .with_note("only the instances of an array are indexed"),
            );
            return None;
        }
        Some((prefix, taken))
    }

    /// The flat name of the bond a bond variable names (`e[8]`, `e[piston.8]`,
    /// `f[c[i]]`), before ports join bonds.
    fn bond_name(&mut self, bond: &Path, ctx: Ctx) -> Option<String> {
        let last = bond.segments.len() - 1;
        let (prefix, taken) = self.walk_instances(
            &Path {
                segments: bond.segments.clone(),
                indices: bond
                    .indices
                    .iter()
                    .filter(|(k, _)| *k < last)
                    .cloned()
                    .collect(),
                span: bond.span,
            },
            last,
            ctx,
        )?;
        if taken < last {
            let segment = &bond.segments[taken];
            self.sink.push(
                Diagnostic::error(
                    codes::UNDEFINED_NAME,
                    format!("there is no instance `{}`", segment.name),
                )
                .with_primary(segment.span, "not an instance here")
                .with_help("a bond inside an instance is named after it: `e[piston.8]`"),
            );
            return None;
        }
        let id = &bond.segments[last];
        let index = match bond.indices.iter().find(|(k, _)| *k == last) {
            Some((_, i)) => match index::eval(i, ctx.loops) {
                Ok(v) => Some(v),
                Err(d) => {
                    self.sink.push(*d);
                    return None;
                }
            },
            None => None,
        };
        if prefix.is_empty() && index.is_none() {
            return None;
        }
        Some(format!("{prefix}{}", indexed(&id.name, index)))
    }

    /// The index of an instance named in `locals`, checked against the
    /// array (or its absence); `None` inside `Some` for one instance.
    pub(super) fn check_index(
        &mut self,
        name: &str,
        indices: Option<&foldhash::HashSet<i64>>,
        given: Option<&ast::IndexExpr>,
        span: crate::syntax::Span,
        loops: &Bindings,
    ) -> Option<Option<i64>> {
        match (indices, given) {
            (None, None) => Some(None),
            (None, Some(i)) => {
                self.sink.push(
                    Diagnostic::error(
                        codes::BAD_INDEX,
                        format!("`{name}` is one instance, not an array"),
                    )
                    .with_primary(i.span, "an index here")
                    .with_help(format!("write `{name}` without an index")),
                );
                None
            }
            (Some(_), None) => {
                self.sink.push(
                    Diagnostic::error(
                        codes::BAD_INDEX,
                        format!("`{name}` is an array of instances"),
                    )
                    .with_primary(span, "which one?")
                    .with_help(format!("name one of them with its index: `{name}[1]`")),
                );
                None
            }
            (Some(set), Some(i)) => match index::eval(i, loops) {
                Ok(v) if set.contains(&v) => Some(Some(v)),
                Ok(v) => {
                    let (lo, hi) = (set.iter().min(), set.iter().max());
                    let mut d = Diagnostic::error(
                        codes::BAD_INDEX,
                        format!("`{name}` has no instance {v}"),
                    )
                    .with_primary(i.span, format!("`{name}[{v}]` is not declared"));
                    if let (Some(lo), Some(hi)) = (lo, hi) {
                        d = d.with_note(format!("the indices of `{name}` run from {lo} to {hi}"));
                    }
                    self.sink.push(d);
                    None
                }
                Err(d) => {
                    self.sink.push(*d);
                    None
                }
            },
        }
    }
}

/// A path of one segment.
pub(super) fn single(name: String, span: crate::syntax::Span) -> Path {
    Path {
        segments: vec![Ident { name, span }],
        indices: Vec::new(),
        span,
    }
}
