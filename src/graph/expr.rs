//! Resolved expressions: every name replaced by what it denotes.
//!
//! A [`Expr`] no longer holds strings: parameters, signals and graph
//! variables are indices into the [`super::BondGraph`], user functions have
//! been inlined, and calls name a [`Builtin`]. Spans are kept so that later
//! stages can point at the source.

use crate::syntax::ast::{BinaryOp, PortVariable, UnaryOp};
use crate::syntax::Span;
use petgraph::graph::{EdgeIndex, NodeIndex};

/// Index of a parameter in [`super::BondGraph::params`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ParamId(pub usize);

/// Index of a named signal (`let`) in [`super::BondGraph::signals`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SignalId(pub usize);

/// Index of a lookup table in [`super::BondGraph::tables`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TableId(pub usize);

/// A resolved expression with the span of its source text.
///
/// Trees may be deep, so `Clone`, `Drop` and [`Expr::walk`] recurse
/// through [`crate::stack::guard`].
#[derive(Debug, PartialEq)]
pub struct Expr {
    /// What the expression is.
    pub kind: ExprKind,
    /// The span of its source text (the result of an inlined function
    /// spans the call).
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
        if matches!(
            self.kind,
            ExprKind::Unary(..)
                | ExprKind::Binary(..)
                | ExprKind::Call(..)
                | ExprKind::Table(..)
                | ExprKind::If { .. }
        ) {
            let kind = std::mem::replace(&mut self.kind, ExprKind::Number(0.0));
            crate::stack::guard(move || drop(kind));
        }
    }
}

/// The shapes of resolved expression.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A literal number.
    Number(f64),
    /// A parameter's value.
    Param(ParamId),
    /// A named signal's value.
    Signal(SignalId),
    /// Simulation time `t`.
    Time,
    /// A port variable of an element: `e`, `C14.q`, `Rx.h.e`.
    PortVar {
        /// The element.
        node: NodeIndex,
        /// The index of the port in its [`super::Element::ports`].
        port: usize,
        /// The variable: `e`, `f`, `q` or `p`.
        var: PortVariable,
    },
    /// The common variable of a junction: `P.e` on a 0-junction, `xdot.f` on a 1-junction.
    JunctionVar {
        /// The junction.
        node: NodeIndex,
        /// Its common variable: effort of a 0-, flow of a 1-junction.
        var: PortVariable,
    },
    /// The effort or flow of a bond: `e[8]`.
    BondVar {
        /// The bond.
        bond: EdgeIndex,
        /// Effort or flow.
        var: PortVariable,
    },
    /// A unary operator applied ([`apply_unary`]).
    Unary(UnaryOp, Box<Expr>),
    /// A binary operator applied ([`apply_binary`]).
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// A built-in function called with its arguments, in order.
    Call(Builtin, Vec<Expr>),
    /// `xv(t)`: a lookup table at its argument (visible where time is).
    Table(TableId, Box<Expr>),
    /// `if cond { then } else { otherwise }`.
    If {
        /// The condition: it holds when not zero.
        cond: Box<Expr>,
        /// The value when `cond` holds.
        then: Box<Expr>,
        /// The value otherwise.
        otherwise: Box<Expr>,
    },
}

impl Expr {
    /// Whether the expression uses a parameter.
    pub fn uses_params(&self) -> bool {
        let mut uses = false;
        self.walk(&mut |e| uses |= matches!(e.kind, ExprKind::Param(_)));
        uses
    }

    /// Calls `visit` on this expression and every subexpression, parents first.
    pub fn walk(&self, visit: &mut dyn FnMut(&Expr)) {
        crate::stack::guard(|| self.walk_here(visit));
    }

    fn walk_here(&self, visit: &mut dyn FnMut(&Expr)) {
        visit(self);
        match &self.kind {
            ExprKind::Unary(_, a) | ExprKind::Table(_, a) => a.walk(visit),
            ExprKind::Binary(_, a, b) => {
                a.walk(visit);
                b.walk(visit);
            }
            ExprKind::Call(_, args) => args.iter().for_each(|a| a.walk(visit)),
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                cond.walk(visit);
                then.walk(visit);
                otherwise.walk(visit);
            }
            _ => {}
        }
    }

    /// Whether the expression uses anything but numbers and parameters
    /// (a table counts as varying: tables stand where time is visible).
    pub fn is_constant(&self) -> bool {
        let mut constant = true;
        self.walk(&mut |e| {
            if !matches!(
                e.kind,
                ExprKind::Number(_)
                    | ExprKind::Param(_)
                    | ExprKind::Unary(..)
                    | ExprKind::Binary(..)
                    | ExprKind::Call(..)
                    | ExprKind::If { .. }
            ) {
                constant = false;
            }
            if let ExprKind::Call(b, _) = e.kind {
                if b.is_time_function() {
                    constant = false;
                }
            }
        });
        constant
    }

    /// Whether the expression is made of numbers alone (`2.5`, `1/4e3`,
    /// `69*pi/180`, `0.5*(1 - step(3))`): no parameter, signal, time `t` or
    /// graph variable; `step` and `ramp` of numbers are numbers too. Such a
    /// value stands for a quantity in the unit its place gives it.
    pub fn is_numbers_only(&self) -> bool {
        let mut numbers = true;
        self.walk(&mut |e| match &e.kind {
            ExprKind::Number(_)
            | ExprKind::Unary(..)
            | ExprKind::Binary(..)
            | ExprKind::Call(..)
            | ExprKind::If { .. } => {}
            _ => numbers = false,
        });
        numbers
    }

    /// Whether the expression uses graph variables or signals (not only parameters and time).
    pub fn uses_graph(&self) -> bool {
        let mut uses = false;
        self.walk(&mut |e| {
            if matches!(
                e.kind,
                ExprKind::Signal(_)
                    | ExprKind::PortVar { .. }
                    | ExprKind::JunctionVar { .. }
                    | ExprKind::BondVar { .. }
            ) {
                uses = true;
            }
        });
        uses
    }
}

pub use crate::syntax::Builtin;

pub use crate::runtime::kernels::{pow, sign};

/// Applies a binary operator to numbers; comparisons and logic give 1 or 0.
pub fn apply_binary(op: BinaryOp, a: f64, b: f64) -> f64 {
    let truth = |c: bool| if c { 1.0 } else { 0.0 };
    match op {
        BinaryOp::Add => a + b,
        BinaryOp::Sub => a - b,
        BinaryOp::Mul => a * b,
        BinaryOp::Div => a / b,
        BinaryOp::Pow => pow(a, b),
        BinaryOp::Lt => truth(a < b),
        BinaryOp::Le => truth(a <= b),
        BinaryOp::Gt => truth(a > b),
        BinaryOp::Ge => truth(a >= b),
        BinaryOp::Eq => truth(a == b),
        BinaryOp::Ne => truth(a != b),
        BinaryOp::And => truth(a != 0.0 && b != 0.0),
        BinaryOp::Or => truth(a != 0.0 || b != 0.0),
    }
}

/// Applies a unary operator to a number.
pub fn apply_unary(op: UnaryOp, a: f64) -> f64 {
    match op {
        UnaryOp::Neg => -a,
        UnaryOp::Not => {
            if a == 0.0 {
                1.0
            } else {
                0.0
            }
        }
    }
}

/// Why a constant expression could not be evaluated.
#[derive(Debug, Clone, PartialEq)]
pub enum EvalError {
    /// Division by a value that is exactly zero; the span is the divisor.
    DivisionByZero(Span),
    /// The expression uses something that is not a constant.
    NotConstant(Span),
}

/// Evaluates an expression of numbers and parameters, given the parameter values.
pub fn eval_constant(expr: &Expr, params: &[f64]) -> Result<f64, EvalError> {
    crate::stack::guard(|| eval_here(expr, params))
}

fn eval_here(expr: &Expr, params: &[f64]) -> Result<f64, EvalError> {
    Ok(match &expr.kind {
        ExprKind::Number(v) => *v,
        ExprKind::Param(id) => params.get(id.0).copied().unwrap_or(f64::NAN),
        ExprKind::Unary(op, a) => apply_unary(*op, eval_constant(a, params)?),
        ExprKind::Binary(op, a, b) => {
            let x = eval_constant(a, params)?;
            let y = eval_constant(b, params)?;
            if *op == BinaryOp::Div && y == 0.0 {
                return Err(EvalError::DivisionByZero(b.span));
            }
            apply_binary(*op, x, y)
        }
        ExprKind::Call(builtin, args) => {
            if builtin.is_time_function() {
                return Err(EvalError::NotConstant(expr.span));
            }
            let mut values = Vec::with_capacity(args.len());
            for arg in args {
                values.push(eval_constant(arg, params)?);
            }
            builtin.eval(&values, 0.0)
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            if eval_constant(cond, params)? != 0.0 {
                eval_constant(then, params)?
            } else {
                eval_constant(otherwise, params)?
            }
        }
        _ => return Err(EvalError::NotConstant(expr.span)),
    })
}
