//! Dotted paths and expressions with their operators.
//!
//! An expression tree may be deep (a flat sum is left-deep): cloning and
//! dropping one recurse through `crate::stack::guard`, never the stack alone.

use super::{Ident, IndexExpr, PortVariable, Span};

/// A dotted name: `rho`, `C14.q`, `Rx.h.e`, `cell[3].x`.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// The names between the dots, at least one.
    pub segments: Vec<Ident>,
    /// The indices of segments that name an instance of an array, as
    /// (segment position, index); empty for most paths.
    pub indices: Vec<(usize, IndexExpr)>,
    /// The whole path, indices included.
    pub span: Span,
}

impl Path {
    /// The path as written, segments joined by dots.
    pub fn text(&self) -> String {
        let names: Vec<&str> = self.segments.iter().map(|s| s.name.as_str()).collect();
        names.join(".")
    }
}

/// An expression with its span.
///
/// Trees may be deep (a flat `1 + 1 + ...` is left-deep), so `Clone` and
/// `Drop` recurse through [`crate::stack::guard`].
#[derive(Debug, PartialEq)]
pub struct Expr {
    /// The shape, with the sub-expressions.
    pub kind: ExprKind,
    /// The expression's text.
    pub span: Span,
}

impl Clone for Expr {
    fn clone(&self) -> Expr {
        crate::stack::guard(|| Expr {
            kind: self.kind.clone(),
            span: self.span,
        })
    }
}

impl Drop for Expr {
    fn drop(&mut self) {
        if !matches!(
            self.kind,
            ExprKind::Number(_) | ExprKind::Path(_) | ExprKind::BondVar { .. }
        ) {
            let kind = std::mem::replace(&mut self.kind, ExprKind::Number(0.0));
            crate::stack::guard(move || drop(kind));
        }
    }
}

impl Expr {
    /// Moves the kind out, leaving a number behind (`Expr` implements `Drop`).
    pub fn take_kind(&mut self) -> ExprKind {
        std::mem::replace(&mut self.kind, ExprKind::Number(0.0))
    }
}

/// Unary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `-a`.
    Neg,
    /// `!a`: 1 when `a` is zero, else 0.
    Not,
}

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `a + b`.
    Add,
    /// `a - b`.
    Sub,
    /// `a * b`.
    Mul,
    /// `a / b`.
    Div,
    /// `a ^ b`.
    Pow,
    /// `a < b`: 1 when true, else 0, as every comparison.
    Lt,
    /// `a <= b`.
    Le,
    /// `a > b`.
    Gt,
    /// `a >= b`.
    Ge,
    /// `a == b`.
    Eq,
    /// `a != b`.
    Ne,
    /// `a && b`: 1 when both are non-zero, else 0.
    And,
    /// `a || b`: 1 when either is non-zero, else 0.
    Or,
}

impl BinaryOp {
    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
            BinaryOp::Pow => "^",
            BinaryOp::Lt => "<",
            BinaryOp::Le => "<=",
            BinaryOp::Gt => ">",
            BinaryOp::Ge => ">=",
            BinaryOp::Eq => "==",
            BinaryOp::Ne => "!=",
            BinaryOp::And => "&&",
            BinaryOp::Or => "||",
        }
    }
}

/// The shapes of expression.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A literal number.
    Number(f64),
    /// A name or dotted path.
    Path(Path),
    /// `e[8]` or `f[8]`; `e[piston.8]` for a bond inside an instance.
    BondVar {
        /// Effort or flow (`q` and `p` are not bond variables).
        var: PortVariable,
        /// The bond's number or name as the last segment, after the
        /// instances it lies in.
        bond: Path,
    },
    /// A unary operator applied.
    Unary(UnaryOp, Box<Expr>),
    /// A binary operator applied.
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// `name(args)`: a built-in, a function, or a table.
    Call {
        /// The function called.
        name: Ident,
        /// Its arguments, in order.
        args: Vec<Expr>,
    },
    /// `if cond { then } else { otherwise }`; an `else if` chain nests in `otherwise`.
    If {
        /// The condition: it holds when not zero.
        cond: Box<Expr>,
        /// The value when `cond` holds.
        then: Box<Expr>,
        /// The value otherwise.
        otherwise: Box<Expr>,
    },
}
