//! Expressions by operator precedence, without recursion but for a
//! parenthesis, a call or an `if` (whose nesting the lexical scan
//! bounds); number literals and their range (`E0002`).
//!
//! An expression whose pairs are not of the grammar's shape becomes NaN
//! (the parser has reported it already).

use super::{Converter, Rule};
use crate::diagnostics::{codes, Diagnostic};
use crate::syntax::ast::*;
use pest::iterators::Pair;

impl Converter<'_> {
    /// An expression from its flat pair sequence `prefix* primary (infix
    /// prefix* primary)*`, by operator precedence without recursion (a
    /// flat sum of any length, or a long run of prefix operators, costs no
    /// stack); only a parenthesis, a call or an `if` recurses, and the
    /// lexical scan bounds their nesting.
    pub(super) fn expr(&mut self, pair: Pair<Rule>) -> Expr {
        crate::stack::guard(|| self.expr_here(pair))
    }

    fn expr_here(&mut self, pair: Pair<Rule>) -> Expr {
        let span = self.span(&pair);
        let mut operands: Vec<Expr> = Vec::new();
        let mut operators: Vec<Pending> = Vec::new();
        for part in pair.into_inner() {
            let rule = part.as_rule();
            if let Some(op) = prefix_op(rule) {
                let start = self.base + part.as_span().start();
                operators.push(Pending::Prefix(op, start));
            } else if let Some((op, precedence, right)) = infix_op(rule) {
                while let Some(top) = operators.last() {
                    let top_precedence = top.precedence();
                    if top_precedence > precedence || (top_precedence == precedence && !right) {
                        let top = operators.pop().expect("just seen");
                        apply(top, &mut operands);
                    } else {
                        break;
                    }
                }
                operators.push(Pending::Infix(op, precedence));
            } else {
                operands.push(self.primary(part));
            }
        }
        while let Some(top) = operators.pop() {
            apply(top, &mut operands);
        }
        match operands.pop() {
            Some(mut result) if operands.is_empty() => Expr {
                kind: result.take_kind(),
                span: if result.span == Span::default() {
                    span
                } else {
                    result.span
                },
            },
            _ => Expr {
                kind: ExprKind::Number(f64::NAN),
                span,
            },
        }
    }

    fn primary(&mut self, pair: Pair<Rule>) -> Expr {
        let span = self.span(&pair);
        let kind = match pair.as_rule() {
            Rule::number => ExprKind::Number(self.number(pair.as_str(), span)),
            Rule::path => ExprKind::Path(self.path(pair)),
            Rule::bond_var => {
                let mut inner = pair.into_inner();
                let letter = inner.next().map_or("e", |p| p.as_str());
                let var = if letter == "f" {
                    PortVariable::Flow
                } else {
                    PortVariable::Effort
                };
                let bond = match inner.next() {
                    Some(bond_ref) => self.path(bond_ref),
                    None => Path {
                        segments: vec![Ident {
                            name: String::new(),
                            span,
                        }],
                        indices: Vec::new(),
                        span,
                    },
                };
                ExprKind::BondVar { var, bond }
            }
            Rule::call => {
                let mut inner = pair.into_inner();
                let name = inner.next().map_or(
                    Ident {
                        name: String::new(),
                        span,
                    },
                    |p| self.ident(p),
                );
                let args = inner.map(|p| self.expr(p)).collect();
                ExprKind::Call { name, args }
            }
            Rule::if_expr => return self.if_chain(pair),
            Rule::expr => {
                let mut inner = self.expr(pair);
                return Expr {
                    kind: inner.take_kind(),
                    span,
                };
            }
            _ => ExprKind::Number(f64::NAN),
        };
        Expr { kind, span }
    }

    /// `if c1 { a1 } else if c2 { a2 } ... else { b }`: the chain is a flat
    /// repetition in the grammar; it nests in the AST from the end.
    fn if_chain(&mut self, pair: Pair<Rule>) -> Expr {
        let span = self.span(&pair);
        let end = span.end();
        let mut branches = Vec::new();
        let mut start = span.start();
        let mut pending: Option<Expr> = None;
        let mut otherwise = None;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::kw_if => start = self.base + part.as_span().start(),
                Rule::kw_else => {}
                _ => {
                    let value = self.expr(part);
                    match pending.take() {
                        None => pending = Some(value),
                        Some(cond) => branches.push((start, cond, value)),
                    }
                }
            }
        }
        // What remains pending is the final `else` block.
        if let Some(value) = pending {
            otherwise = Some(value);
        }
        let mut result = otherwise.unwrap_or(Expr {
            kind: ExprKind::Number(f64::NAN),
            span,
        });
        while let Some((start, cond, then)) = branches.pop() {
            result = Expr {
                kind: ExprKind::If {
                    cond: Box::new(cond),
                    then: Box::new(then),
                    otherwise: Box::new(result),
                },
                span: Span::new(start, end),
            };
        }
        result
    }

    /// A number literal's value; a literal that overflows to infinity or
    /// underflows to zero is `E0002`.
    pub(super) fn number(&mut self, text: &str, span: Span) -> f64 {
        let value: f64 = text.parse().unwrap_or(f64::INFINITY);
        let nonzero_digits = text
            .split(['e', 'E'])
            .next()
            .is_some_and(|mantissa| mantissa.bytes().any(|b| (b'1'..=b'9').contains(&b)));
        if !value.is_finite() {
            self.sink.push(
                Diagnostic::error(codes::BAD_NUMBER, "number literal is out of range")
                    .with_primary(span, "too large for a 64-bit float")
                    .with_note("numbers must be finite: at most about 1.8e308"),
            );
        } else if value == 0.0 && nonzero_digits {
            self.sink.push(
                Diagnostic::error(codes::BAD_NUMBER, "number literal is out of range")
                    .with_primary(span, "too small for a 64-bit float: it would be 0")
                    .with_note("the smallest positive 64-bit float is about 4.9e-324")
                    .with_help("write 0 if zero is meant"),
            );
        }
        value
    }
}

/// An operator waiting for its right operand.
#[derive(Clone, Copy)]
enum Pending {
    /// A prefix operator and the start of its text.
    Prefix(UnaryOp, usize),
    /// An infix operator and its precedence.
    Infix(BinaryOp, u8),
}

/// Unary minus and not bind tighter than every infix operator but `^`.
const PREFIX_PRECEDENCE: u8 = 7;

impl Pending {
    fn precedence(self) -> u8 {
        match self {
            Pending::Prefix(..) => PREFIX_PRECEDENCE,
            Pending::Infix(_, p) => p,
        }
    }
}

fn prefix_op(rule: Rule) -> Option<UnaryOp> {
    match rule {
        Rule::neg => Some(UnaryOp::Neg),
        Rule::not => Some(UnaryOp::Not),
        _ => None,
    }
}

/// An infix operator, its precedence and whether it is right associative.
fn infix_op(rule: Rule) -> Option<(BinaryOp, u8, bool)> {
    Some(match rule {
        Rule::or => (BinaryOp::Or, 1, false),
        Rule::and => (BinaryOp::And, 2, false),
        Rule::eq => (BinaryOp::Eq, 3, false),
        Rule::ne => (BinaryOp::Ne, 3, false),
        Rule::lt => (BinaryOp::Lt, 4, false),
        Rule::le => (BinaryOp::Le, 4, false),
        Rule::gt => (BinaryOp::Gt, 4, false),
        Rule::ge => (BinaryOp::Ge, 4, false),
        Rule::add => (BinaryOp::Add, 5, false),
        Rule::sub => (BinaryOp::Sub, 5, false),
        Rule::mul => (BinaryOp::Mul, 6, false),
        Rule::div => (BinaryOp::Div, 6, false),
        Rule::pow => (BinaryOp::Pow, 8, true),
        _ => return None,
    })
}

/// Applies an operator to the operands on top of the stack.
fn apply(op: Pending, operands: &mut Vec<Expr>) {
    let nan = || Expr {
        kind: ExprKind::Number(f64::NAN),
        span: Span::default(),
    };
    let expr = match op {
        Pending::Prefix(op, start) => {
            let operand = operands.pop().unwrap_or_else(nan);
            Expr {
                span: Span::new(start, operand.span.end().max(start)),
                kind: ExprKind::Unary(op, Box::new(operand)),
            }
        }
        Pending::Infix(op, _) => {
            let rhs = operands.pop().unwrap_or_else(nan);
            let lhs = operands.pop().unwrap_or_else(nan);
            Expr {
                span: lhs.span.to(rhs.span),
                kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)),
            }
        }
    };
    operands.push(expr);
}
