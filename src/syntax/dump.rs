//! The `--dump ast` listing: one line per statement, expressions written
//! as fully parenthesised S-expressions with byte spans.
//!
//! The listing is linear in the size of the tree (a pretty `Debug` print
//! indents every level of a deep tree, which is cubic for a long sum).

use super::ast::*;
use std::fmt::Write;

/// The listing of a parsed model.
pub fn dump(model: &Model) -> String {
    let mut out = String::new();
    for item in &model.items {
        item_line(&mut out, item, 0);
    }
    out
}

fn span(s: Span) -> String {
    format!("@{}..{}", s.start, s.end)
}

fn item_line(out: &mut String, item: &Item, indent: usize) {
    let pad = "  ".repeat(indent);
    let _ = match item {
        Item::Model(d) => writeln!(out, "{pad}model {} {}", d.name.name, span(d.span)),
        Item::Param(d) => {
            let _ = write!(out, "{pad}param {} {}", d.name.name, span(d.span));
            if let Some(value) = &d.value {
                out.push_str(" = ");
                expr(out, value);
            }
            trailing(out, d.unit.as_ref(), &d.description)
        }
        Item::Input(d) => {
            let _ = write!(out, "{pad}input {} {}", d.name.name, span(d.span));
            if let Some(value) = &d.default {
                out.push_str(" = ");
                expr(out, value);
            }
            trailing(out, d.unit.as_ref(), &d.description)
        }
        Item::Import(d) => match &d.target {
            ImportTarget::File(path, _) => writeln!(out, "{pad}import {path:?} {}", span(d.span)),
            ImportTarget::Module(path) => {
                writeln!(out, "{pad}import {} {}", path.text(), span(d.span))
            }
        },
        Item::Instance(d) => instance_line(out, d, &pad),
        Item::For(d) => {
            let _ = writeln!(
                out,
                "{pad}for {} in {}..{} {}",
                d.var.name,
                index(&d.from),
                index(&d.to),
                span(d.span)
            );
            for item in &d.items {
                item_line(out, item, indent + 1);
            }
            Ok(())
        }
        Item::Let(d) => {
            let _ = write!(out, "{pad}let {} {} = ", d.name.name, span(d.span));
            expr(out, &d.value);
            trailing(out, d.unit.as_ref(), &d.description)
        }
        Item::Output(d) => {
            let _ = write!(out, "{pad}output {} {} = ", d.name.name, span(d.span));
            expr(out, &d.value);
            trailing(out, d.unit.as_ref(), &d.description)
        }
        Item::Function(d) => function_line(out, d, &pad),
        Item::Junction(d) => {
            let kind = if d.kind == JunctionKind::Zero { 0 } else { 1 };
            writeln!(out, "{pad}{kind} {} {}", d.name.name, span(d.span))
        }
        Item::Element(d) => element_line(out, d, &pad),
        Item::Bond(d) => bond_line(out, d, &pad),
        Item::Init(d) => init_line(out, d, &pad),
        Item::Sim(d) => sim_lines(out, d, &pad),
        Item::Table(d) => table_line(out, d, &pad),
        Item::Stop(d) => {
            let _ = write!(out, "{pad}stop when {} ", span(d.span));
            expr(out, &d.condition);
            out.push('\n');
            Ok(())
        }
        Item::Submodel(d) => {
            let ports: Vec<&str> = d.ports.iter().map(|p| p.name.as_str()).collect();
            let _ = writeln!(
                out,
                "{pad}submodel {}({}) {}",
                d.name.name,
                ports.join(", "),
                span(d.span)
            );
            for item in &d.items {
                item_line(out, item, indent + 1);
            }
            Ok(())
        }
        Item::Use(d) => writeln!(
            out,
            "{pad}use {} as {} {}",
            d.submodel.name,
            d.instance.name,
            span(d.span)
        ),
    };
}

/// Writes the line of an instance.
fn instance_line(out: &mut String, d: &InstanceDecl, pad: &str) -> std::fmt::Result {
    let index = match &d.index {
        Some(InstanceIndex::One(i)) => format!("[{}]", index(i)),
        Some(InstanceIndex::Range(a, b)) => format!("[{}..{}]", index(a), index(b)),
        None => String::new(),
    };
    let _ = write!(
        out,
        "{pad}{} {}{index} {}",
        d.submodel.name,
        d.name.name,
        span(d.span)
    );
    for arg in &d.args {
        let _ = write!(out, " {} = ", arg.name.name);
        expr(out, &arg.value);
        if let Some(unit) = &arg.unit {
            let _ = write!(out, " [{}]", unit.text);
        }
    }
    trailing(out, None, &d.description)
}

/// Writes the line of an element, its laws in braces.
fn element_line(out: &mut String, d: &ElementDecl, pad: &str) -> std::fmt::Result {
    let ports: Vec<&str> = d.ports().iter().map(|p| p.name.as_str()).collect();
    let _ = write!(out, "{pad}{} {}", d.kind.keyword(), d.name.name);
    if !ports.is_empty() {
        let _ = write!(out, "({})", ports.join(", "));
    }
    let _ = write!(out, " {}", span(d.span));
    match &d.body {
        ElementBody::Value(v) => {
            out.push_str(" = ");
            expr(out, v);
        }
        ElementBody::Laws(laws) => {
            for law in laws {
                let port = law
                    .target
                    .port
                    .as_ref()
                    .map_or(String::new(), |p| format!("{}.", p.name));
                let target = format!("{port}{}", law.target.var.letter());
                let target = if law.derivative {
                    format!("der({target})")
                } else {
                    target
                };
                let _ = write!(out, " {{ {target} = ");
                expr(out, &law.value);
                out.push_str(" }");
            }
        }
    }
    trailing(out, None, &d.description().cloned())
}

/// Writes the line of a bond.
fn bond_line(out: &mut String, d: &BondDecl, pad: &str) -> std::fmt::Result {
    let end = |e: &Endpoint| {
        let node = match e.index() {
            Some(i) => format!("{}[{}]", e.node.name, index(i)),
            None => e.node.name.clone(),
        };
        match e.port() {
            Some(p) => format!("{node}.{}", p.name),
            None => node,
        }
    };
    let arrow = match d.stroke {
        Some(StrokeEnd::Tail) => "|->",
        Some(StrokeEnd::Head) => "->|",
        None => "->",
    };
    let _ = write!(
        out,
        "{pad}bond {}{} {}: {} {arrow} {}",
        d.id.name,
        d.index()
            .map_or(String::new(), |i| format!("[{}]", index(i))),
        span(d.span),
        end(&d.tail),
        end(&d.head)
    );
    trailing(out, d.unit(), &d.description().cloned())
}

/// Writes the line of an `init`, with its scale.
fn init_line(out: &mut String, d: &InitDecl, pad: &str) -> std::fmt::Result {
    let _ = write!(out, "{pad}init {} {} = ", d.target.text(), span(d.span));
    expr(out, &d.value);
    if let Some(sc) = &d.scale {
        let keyword = match sc.kind {
            ScaleKind::Nominal => "nominal",
            ScaleKind::Atol => "atol",
        };
        let _ = write!(out, " {keyword} {} ", span(sc.span));
        expr(out, &sc.value);
        if let Some(u) = &sc.unit {
            let _ = write!(out, " [{}]", u.text);
        }
    }
    out.push('\n');
    Ok(())
}

/// Writes the line of a table, its points or its file.
fn table_line(out: &mut String, d: &TableDecl, pad: &str) -> std::fmt::Result {
    let method = d.method.map_or("linear", |(m, _)| m.keyword());
    let _ = write!(out, "{pad}table {} {} {method} ", d.name.name, span(d.span));
    match &d.points {
        TablePoints::Inline(points) => {
            let list: Vec<String> = points
                .iter()
                .map(|p| format!("{:?}, {:?}", p.x, p.y))
                .collect();
            let _ = write!(out, "[{}]", list.join("; "));
        }
        TablePoints::File(f) => {
            let column = |c: &Column| match &c.key {
                ColumnKey::Header(h) => format!("{h:?}"),
                ColumnKey::Number(n) => n.to_string(),
            };
            let _ = write!(out, "csv({:?}, {}, {})", f.path, column(&f.x), column(&f.y));
        }
    }
    trailing(out, d.unit.as_ref(), &d.description)
}

/// Writes the line of a function.
fn function_line(out: &mut String, d: &FnDecl, pad: &str) -> std::fmt::Result {
    let params: Vec<&str> = d.params.iter().map(|p| p.name.as_str()).collect();
    let _ = write!(
        out,
        "{pad}fn {}({}) {} = ",
        d.name.name,
        params.join(", "),
        span(d.span)
    );
    expr(out, &d.body);
    trailing(out, None, &d.description)
}

/// Writes a `sim` block, a line per setting.
fn sim_lines(out: &mut String, d: &SimDecl, pad: &str) -> std::fmt::Result {
    let _ = writeln!(out, "{pad}sim {}", span(d.span));
    for setting in &d.settings {
        let _ = write!(out, "{pad}  {} = ", setting.key.text());
        expr(out, &setting.value);
        out.push('\n');
    }
    Ok(())
}

fn trailing(
    out: &mut String,
    unit: Option<&UnitText>,
    description: &Option<String>,
) -> std::fmt::Result {
    if let Some(unit) = unit {
        let _ = write!(out, " [{}]", unit.text);
    }
    if let Some(description) = description {
        let _ = write!(out, " {description:?}");
    }
    out.push('\n');
    Ok(())
}

/// An index expression, fully parenthesised.
fn index(e: &IndexExpr) -> String {
    crate::stack::guard(|| match &e.kind {
        IndexKind::Int(v) => v.to_string(),
        IndexKind::Var(v) => v.name.clone(),
        IndexKind::Sum(terms) => {
            let parts: Vec<String> = terms
                .iter()
                .map(|(negative, t)| format!("{} {}", if *negative { "-" } else { "+" }, index(t)))
                .collect();
            format!("(sum {})", parts.join(" "))
        }
        IndexKind::Product(factors) => {
            let parts: Vec<String> = factors.iter().map(index).collect();
            format!("(* {})", parts.join(" "))
        }
    })
}

/// An expression as `(op @span operands...)`.
fn expr(out: &mut String, e: &Expr) {
    crate::stack::guard(|| expr_here(out, e));
}

fn expr_here(out: &mut String, e: &Expr) {
    let at = span(e.span);
    match &e.kind {
        ExprKind::Number(v) => {
            let _ = write!(out, "{v:?}");
        }
        ExprKind::Path(p) => out.push_str(&p.text()),
        ExprKind::BondVar { var, bond } => {
            let _ = write!(out, "{}[{}]", var.letter(), bond.text());
        }
        ExprKind::Unary(op, a) => {
            let symbol = if *op == UnaryOp::Neg { "neg" } else { "!" };
            let _ = write!(out, "({symbol} {at} ");
            expr(out, a);
            out.push(')');
        }
        ExprKind::Binary(op, a, b) => {
            let _ = write!(out, "({} {at} ", op.symbol());
            expr(out, a);
            out.push(' ');
            expr(out, b);
            out.push(')');
        }
        ExprKind::Call { name, args } => {
            let _ = write!(out, "({} {at}", name.name);
            for arg in args {
                out.push(' ');
                expr(out, arg);
            }
            out.push(')');
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            let _ = write!(out, "(if {at} ");
            expr(out, cond);
            out.push(' ');
            expr(out, then);
            out.push(' ');
            expr(out, otherwise);
            out.push(')');
        }
    }
}
