//! Laws in either causality: solving a constitutive law for its input.
//!
//! A law is written in one causal form, `y = g(x, ...)` (`f = g(e)` for a
//! resistor that takes the effort, `e = g(q)` for a compliance). When the
//! assignment needs the other form, [`invert`] decides how `x` follows from
//! `y`: in closed form ([`Inverse::Symbolic`], a list of [`SolveStep`]s that
//! undo the law from the outside in), by Newton iteration at each
//! evaluation when the law is strictly monotonic in `x` but has no closed
//! inverse ([`Inverse::Newton`]), or not at all ([`NotInvertible`], with the
//! reason). [`apply`] builds the inverse through a [`Builder`], so the
//! equations stage (IR nodes) and the teaching commands (expressions) share
//! one description of it.
//!
//! What is solved in closed form: laws linear in `x` (`a x + b` with `a`,
//! `b` free of `x`), and a single occurrence of `x` under `+ - * /` by
//! terms free of `x`, odd and fractional powers, `sqrt`, `exp`, `ln`,
//! `log10`, `atan`, `tanh`, `c^x`, the signed roots `sign(u)*sqrt(abs(u))`
//! and `sign(u)*abs(u)^p`, and `if` whose condition does not involve `x`.
//! A monotonic law with no closed form (`ssqrt`, a sum of two increasing
//! terms) is solved by Newton. Anything else is not proven monotonic and
//! keeps its causality. Inverses keep the domain of the law: the inverse of
//! `sqrt` is NaN for a negative argument, as no `x` gives it, so a model
//! that needs it fails with a diagnostic instead of running on a wrong root.
//! This module reads expressions and builds new ones; it evaluates nothing
//! but constants.

use crate::graph::{Builtin, Expr, ExprKind};
use crate::syntax::ast::{BinaryOp, UnaryOp};
use crate::syntax::Span;

/// How a law is solved for its input.
#[derive(Debug, Clone, PartialEq)]
pub enum Inverse {
    /// In closed form: the steps, applied in order to the law's output, give the input.
    Symbolic(Vec<SolveStep>),
    /// Strictly monotonic in the input: solved by Newton iteration at each evaluation.
    Newton,
}

/// Why a law cannot be used in the other causal form.
#[derive(Debug, Clone, PartialEq)]
pub struct NotInvertible {
    /// A clause about the law: `it does not depend on `e``.
    pub reason: String,
}

/// One step of a closed-form inverse, acting on the value `y` computed so far.
#[derive(Debug, Clone, PartialEq)]
pub enum SolveStep {
    /// `y <- (y - b) / a`.
    Affine {
        /// The coefficient of the input, free of it.
        a: Expr,
        /// The term free of the input.
        b: Expr,
    },
    /// `y <- y + c`.
    Add(Expr),
    /// `y <- y - c`.
    Sub(Expr),
    /// `y <- c - y`.
    SubFrom(Expr),
    /// `y <- y * c`.
    Mul(Expr),
    /// `y <- y / c`.
    Div(Expr),
    /// `y <- c / y`.
    DivInto(Expr),
    /// `y <- -y`.
    Neg,
    /// `y <- g(y)` for the inverse `g` of a monotonic function.
    Apply(InverseFn),
    /// `y <- if cond { then(y) } else { otherwise(y) }` (the last step).
    Branch {
        /// The law's condition, which does not involve the input.
        cond: Expr,
        /// The steps that undo the law's `then` branch.
        then: Vec<SolveStep>,
        /// The steps that undo its `else` branch.
        otherwise: Vec<SolveStep>,
    },
}

/// The inverses of the monotonic functions.
#[derive(Debug, Clone, PartialEq)]
pub enum InverseFn {
    /// Of `sqrt`: `y^2`, NaN for `y < 0`.
    Square,
    /// Of `ln`: `exp(y)`.
    Exp,
    /// Of `exp`: `ln(y)`.
    Ln,
    /// Of `log10`: `10^y`.
    Exp10,
    /// Of `atan`: `tan(y)`, NaN outside `(-pi/2, pi/2)`.
    Tan,
    /// Of `tanh`: `ln((1 + y)/(1 - y))/2`.
    Atanh,
    /// Of `sign(u)*sqrt(abs(u))`: `sign(y)*y^2`.
    SignedSquare,
    /// Of `sign(u)*abs(u)^p` and of an odd power `u^p`: `sign(y)*abs(y)^(1/p)`.
    SignedRoot(Expr),
    /// Of `u^p` with `p` not an integer: `y^(1/p)`.
    Root(Expr),
    /// Of `c^u`: `ln(y)/ln(c)`.
    LogBase(Expr),
}

impl InverseFn {
    /// Whether the inverse is undefined (NaN) for some finite value of the
    /// law's output: `ln` of a non-positive value, `tan` outside
    /// `(-pi/2, pi/2)`, `atanh` outside `(-1, 1)`, the square of a negative
    /// root, a root of a negative value.
    pub fn partial(&self) -> bool {
        matches!(
            self,
            InverseFn::Square
                | InverseFn::Ln
                | InverseFn::Tan
                | InverseFn::Atanh
                | InverseFn::Root(_)
                | InverseFn::LogBase(_)
        )
    }

    /// Whether the function this one undoes is undefined for some finite
    /// value of the law's input (`sqrt`, `ln`, `log10`, a fractional power).
    pub fn undoes_partial(&self) -> bool {
        matches!(
            self,
            InverseFn::Square | InverseFn::Exp | InverseFn::Exp10 | InverseFn::Root(_)
        )
    }
}

/// Whether any inverse function in `steps` (branches included) satisfies `test`.
pub fn any_fn(steps: &[SolveStep], test: &dyn Fn(&InverseFn) -> bool) -> bool {
    steps.iter().any(|step| match step {
        SolveStep::Apply(f) => test(f),
        SolveStep::Branch {
            then, otherwise, ..
        } => any_fn(then, test) || any_fn(otherwise, test),
        _ => false,
    })
}

/// What the inverse is built of: IR nodes in the equations stage, expressions in teaching.
pub trait Builder {
    /// What is built: an IR node, an expression.
    type Value: Clone;
    /// A subexpression of the law that does not involve the input.
    fn lower(&mut self, expr: &Expr) -> Self::Value;
    /// A number.
    fn num(&mut self, value: f64) -> Self::Value;
    /// `a op b`.
    fn binary(&mut self, op: BinaryOp, a: Self::Value, b: Self::Value) -> Self::Value;
    /// `-a`.
    fn neg(&mut self, a: Self::Value) -> Self::Value;
    /// A built-in applied to its arguments.
    fn call(&mut self, f: Builtin, args: Vec<Self::Value>) -> Self::Value;
    /// `if cond { then } else { otherwise }`, `cond` true when not zero.
    fn select(
        &mut self,
        cond: Self::Value,
        then: Self::Value,
        otherwise: Self::Value,
    ) -> Self::Value;
    /// Whether to keep the inverse NaN outside the law's range (as the
    /// equations must); a printed inverse may leave the guard out.
    fn guards(&self) -> bool {
        true
    }
}

/// Builds the input of a law from its output `y`, following `steps`.
pub fn apply<B: Builder>(steps: &[SolveStep], y: B::Value, b: &mut B) -> B::Value {
    let mut y = y;
    for step in steps {
        y = match step {
            SolveStep::Affine { a, b: offset } => {
                let shifted = if is_number(offset, 0.0) {
                    y
                } else {
                    let offset = b.lower(offset);
                    b.binary(BinaryOp::Sub, y, offset)
                };
                if is_number(a, 1.0) {
                    shifted
                } else if is_number(a, -1.0) {
                    b.neg(shifted)
                } else {
                    let a = b.lower(a);
                    b.binary(BinaryOp::Div, shifted, a)
                }
            }
            SolveStep::Add(c) => {
                let c = b.lower(c);
                b.binary(BinaryOp::Add, y, c)
            }
            SolveStep::Sub(c) => {
                let c = b.lower(c);
                b.binary(BinaryOp::Sub, y, c)
            }
            SolveStep::SubFrom(c) => {
                let c = b.lower(c);
                b.binary(BinaryOp::Sub, c, y)
            }
            SolveStep::Mul(c) => {
                let c = b.lower(c);
                b.binary(BinaryOp::Mul, y, c)
            }
            SolveStep::Div(c) => {
                let c = b.lower(c);
                b.binary(BinaryOp::Div, y, c)
            }
            SolveStep::DivInto(c) => {
                let c = b.lower(c);
                b.binary(BinaryOp::Div, c, y)
            }
            SolveStep::Neg => b.neg(y),
            SolveStep::Apply(f) => apply_fn(f, y, b),
            SolveStep::Branch {
                cond,
                then,
                otherwise,
            } => {
                let c = b.lower(cond);
                let a = apply(then, y.clone(), b);
                let o = apply(otherwise, y, b);
                b.select(c, a, o)
            }
        };
    }
    y
}

fn is_number(e: &Expr, v: f64) -> bool {
    matches!(e.kind, ExprKind::Number(x) if x == v)
}

/// `value + 0*sqrt(guard)`: the value where `guard >= 0`, NaN elsewhere.
fn guarded<B: Builder>(value: B::Value, guard: B::Value, b: &mut B) -> B::Value {
    if !b.guards() {
        return value;
    }
    let root = b.call(Builtin::Sqrt, vec![guard]);
    let zero = b.num(0.0);
    let nothing = b.binary(BinaryOp::Mul, zero, root);
    b.binary(BinaryOp::Add, value, nothing)
}

fn apply_fn<B: Builder>(f: &InverseFn, y: B::Value, b: &mut B) -> B::Value {
    let two = b.num(2.0);
    match f {
        InverseFn::Square => {
            let square = b.binary(BinaryOp::Pow, y.clone(), two);
            guarded(square, y, b)
        }
        InverseFn::Exp => b.call(Builtin::Exp, vec![y]),
        InverseFn::Ln => b.call(Builtin::Ln, vec![y]),
        InverseFn::Exp10 => {
            let ten = b.num(10.0);
            b.binary(BinaryOp::Pow, ten, y)
        }
        InverseFn::Tan => {
            let tan = b.call(Builtin::Tan, vec![y.clone()]);
            let quarter = b.num(std::f64::consts::PI * std::f64::consts::PI / 4.0);
            let square = b.binary(BinaryOp::Pow, y, two);
            let room = b.binary(BinaryOp::Sub, quarter, square);
            guarded(tan, room, b)
        }
        InverseFn::Atanh => {
            let one = b.num(1.0);
            let up = b.binary(BinaryOp::Add, one.clone(), y.clone());
            let down = b.binary(BinaryOp::Sub, one, y);
            let ratio = b.binary(BinaryOp::Div, up, down);
            let ln = b.call(Builtin::Ln, vec![ratio]);
            b.binary(BinaryOp::Div, ln, two)
        }
        InverseFn::SignedSquare => {
            let sign = b.call(Builtin::Sign, vec![y.clone()]);
            let square = b.binary(BinaryOp::Pow, y, two);
            b.binary(BinaryOp::Mul, sign, square)
        }
        InverseFn::SignedRoot(p) => {
            let p = b.lower(p);
            let sign = b.call(Builtin::Sign, vec![y.clone()]);
            let magnitude = b.call(Builtin::Abs, vec![y]);
            let one = b.num(1.0);
            let exponent = b.binary(BinaryOp::Div, one, p);
            let root = b.binary(BinaryOp::Pow, magnitude, exponent);
            b.binary(BinaryOp::Mul, sign, root)
        }
        InverseFn::Root(p) => {
            let p = b.lower(p);
            let one = b.num(1.0);
            let exponent = b.binary(BinaryOp::Div, one, p);
            b.binary(BinaryOp::Pow, y, exponent)
        }
        InverseFn::LogBase(c) => {
            let c = b.lower(c);
            let ln_y = b.call(Builtin::Ln, vec![y]);
            let ln_c = b.call(Builtin::Ln, vec![c]);
            b.binary(BinaryOp::Div, ln_y, ln_c)
        }
    }
}

/// The expressions of a law, as a [`Builder`]: the inverse as an [`Expr`]
/// for printing it (without the guards of the law's range), with the law's
/// span on every new node.
pub struct ExprBuilder {
    /// The law's span, given to every node built.
    pub span: Span,
}

impl ExprBuilder {
    fn make(&self, kind: ExprKind) -> Expr {
        Expr {
            kind,
            span: self.span,
        }
    }
}

impl Builder for ExprBuilder {
    type Value = Expr;
    fn lower(&mut self, expr: &Expr) -> Expr {
        expr.clone()
    }
    fn num(&mut self, value: f64) -> Expr {
        self.make(ExprKind::Number(value))
    }
    fn binary(&mut self, op: BinaryOp, a: Expr, b: Expr) -> Expr {
        self.make(ExprKind::Binary(op, Box::new(a), Box::new(b)))
    }
    fn neg(&mut self, a: Expr) -> Expr {
        self.make(ExprKind::Unary(UnaryOp::Neg, Box::new(a)))
    }
    fn call(&mut self, f: Builtin, args: Vec<Expr>) -> Expr {
        self.make(ExprKind::Call(f, args))
    }
    fn select(&mut self, cond: Expr, then: Expr, otherwise: Expr) -> Expr {
        self.make(ExprKind::If {
            cond: Box::new(cond),
            then: Box::new(then),
            otherwise: Box::new(otherwise),
        })
    }
    fn guards(&self) -> bool {
        false
    }
}

/// The context of one inversion: which leaf is the input, and the values of constants.
pub struct Inverter<'a> {
    /// Whether an expression leaf is the input `x` being solved for.
    pub is_input: &'a dyn Fn(&Expr) -> bool,
    /// The value of an expression of numbers and parameters, if it is one.
    pub constant: &'a dyn Fn(&Expr) -> Option<f64>,
    /// The input's letter, for the reasons given (`e`, `q`).
    pub input_name: &'a str,
}

/// How the law `y = value` is solved for its input.
pub fn invert(value: &Expr, cx: &Inverter) -> Result<Inverse, NotInvertible> {
    let name = cx.input_name;
    if !cx.depends(value) {
        return Err(NotInvertible {
            reason: format!("it does not depend on `{name}`"),
        });
    }
    if let Some((a, b)) = cx.linear(value) {
        if cx.constant(&a) == Some(0.0) {
            return Err(NotInvertible {
                reason: format!("its coefficient of `{name}` is zero"),
            });
        }
        return Ok(Inverse::Symbolic(vec![SolveStep::Affine { a, b }]));
    }
    let mut steps = Vec::new();
    if cx.peel(value, &mut steps) {
        return Ok(Inverse::Symbolic(steps));
    }
    match cx.mono(value) {
        Mono::Increasing | Mono::Decreasing | Mono::Strict => Ok(Inverse::Newton),
        Mono::Constant | Mono::Other => Err(NotInvertible {
            reason: format!(
                "it has no unique inverse for `{name}` (bgc cannot show it strictly monotonic in `{name}`)"
            ),
        }),
    }
}

/// How an expression varies with the input, every other variable fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mono {
    /// Does not depend on the input.
    Constant,
    Increasing,
    Decreasing,
    /// Strictly monotonic, in a direction that depends on other variables.
    Strict,
    /// Not proven monotonic.
    Other,
}

impl Mono {
    fn flip(self) -> Mono {
        match self {
            Mono::Increasing => Mono::Decreasing,
            Mono::Decreasing => Mono::Increasing,
            other => other,
        }
    }

    fn plus(self, other: Mono) -> Mono {
        match (self, other) {
            (Mono::Constant, m) | (m, Mono::Constant) => m,
            (Mono::Increasing, Mono::Increasing) => Mono::Increasing,
            (Mono::Decreasing, Mono::Decreasing) => Mono::Decreasing,
            _ => Mono::Other,
        }
    }

    /// Multiplied by a factor of known (`Some`) or unknown sign.
    fn scaled(self, sign: Option<f64>) -> Mono {
        match (self, sign) {
            (Mono::Constant, _) => Mono::Constant,
            (m, Some(s)) if s > 0.0 => m,
            (m, Some(s)) if s < 0.0 => m.flip(),
            (_, Some(_)) => Mono::Other,
            (Mono::Other, None) => Mono::Other,
            (_, None) => Mono::Strict,
        }
    }

    /// Both branches of an `if`.
    fn either(self, other: Mono) -> Mono {
        match (self, other) {
            (a, b) if a == b && a != Mono::Constant => a,
            (Mono::Other | Mono::Constant, _) | (_, Mono::Other | Mono::Constant) => Mono::Other,
            _ => Mono::Strict,
        }
    }
}

/// A product with its factors free of the input, and those that are not.
struct Factors<'e> {
    /// `(factor, divides)`.
    constant: Vec<(&'e Expr, bool)>,
    varying: Vec<&'e Expr>,
}

/// The signed power `sign(u) * abs(u)^p` found among a product's factors.
struct SignedPower<'e> {
    u: &'e Expr,
    /// `None` for a square root (`p = 1/2`), else the exponent.
    power: Option<&'e Expr>,
    /// Factors free of the input inside a square root: `sqrt(k*abs(u))`.
    inner: Vec<(&'e Expr, bool)>,
}

impl Inverter<'_> {
    fn depends(&self, e: &Expr) -> bool {
        let mut found = false;
        e.walk(&mut |x| found |= (self.is_input)(x));
        found
    }

    fn constant(&self, e: &Expr) -> Option<f64> {
        (self.constant)(e)
    }

    /// The sign of a factor free of the input, when it is a constant.
    fn sign_of(&self, e: &Expr) -> Option<f64> {
        self.constant(e).map(|v| if v.is_nan() { 0.0 } else { v })
    }

    fn make(&self, kind: ExprKind, span: Span) -> Expr {
        Expr { kind, span }
    }

    fn number(&self, v: f64, span: Span) -> Expr {
        self.make(ExprKind::Number(v), span)
    }

    fn add(&self, a: Expr, b: Expr) -> Expr {
        if is_number(&a, 0.0) {
            return b;
        }
        if is_number(&b, 0.0) {
            return a;
        }
        let span = a.span;
        self.make(
            ExprKind::Binary(BinaryOp::Add, Box::new(a), Box::new(b)),
            span,
        )
    }

    fn sub(&self, a: Expr, b: Expr) -> Expr {
        if is_number(&b, 0.0) {
            return a;
        }
        let span = a.span;
        if is_number(&a, 0.0) {
            return self.neg(b);
        }
        self.make(
            ExprKind::Binary(BinaryOp::Sub, Box::new(a), Box::new(b)),
            span,
        )
    }

    fn neg(&self, mut a: Expr) -> Expr {
        if let ExprKind::Number(v) = a.kind {
            return self.number(-v, a.span);
        }
        if matches!(a.kind, ExprKind::Unary(UnaryOp::Neg, _)) {
            // `Expr` drops its children itself: take them out first.
            if let ExprKind::Unary(_, inner) = std::mem::replace(&mut a.kind, ExprKind::Number(0.0))
            {
                return *inner;
            }
        }
        let span = a.span;
        self.make(ExprKind::Unary(UnaryOp::Neg, Box::new(a)), span)
    }

    fn mul(&self, a: Expr, b: Expr) -> Expr {
        if is_number(&a, 0.0) || is_number(&b, 1.0) {
            return a;
        }
        if is_number(&b, 0.0) || is_number(&a, 1.0) {
            return b;
        }
        let span = a.span;
        self.make(
            ExprKind::Binary(BinaryOp::Mul, Box::new(a), Box::new(b)),
            span,
        )
    }

    fn div(&self, a: Expr, b: Expr) -> Expr {
        if is_number(&a, 0.0) || is_number(&b, 1.0) {
            return a;
        }
        let span = a.span;
        self.make(
            ExprKind::Binary(BinaryOp::Div, Box::new(a), Box::new(b)),
            span,
        )
    }

    /// `value = a x + b` with `a` and `b` free of the input `x`.
    fn linear(&self, e: &Expr) -> Option<(Expr, Expr)> {
        crate::stack::guard(|| {
            if !self.depends(e) {
                return Some((self.number(0.0, e.span), e.clone()));
            }
            if (self.is_input)(e) {
                return Some((self.number(1.0, e.span), self.number(0.0, e.span)));
            }
            match &e.kind {
                ExprKind::Unary(UnaryOp::Neg, a) => {
                    let (ca, cb) = self.linear(a)?;
                    Some((self.neg(ca), self.neg(cb)))
                }
                ExprKind::Binary(op @ (BinaryOp::Add | BinaryOp::Sub), a, b) => {
                    let (a1, b1) = self.linear(a)?;
                    let (a2, b2) = self.linear(b)?;
                    Some(if *op == BinaryOp::Add {
                        (self.add(a1, a2), self.add(b1, b2))
                    } else {
                        (self.sub(a1, a2), self.sub(b1, b2))
                    })
                }
                ExprKind::Binary(BinaryOp::Mul, a, b) => {
                    let (factor, rest) = if !self.depends(a) {
                        (a, b)
                    } else if !self.depends(b) {
                        (b, a)
                    } else {
                        return None;
                    };
                    let (ca, cb) = self.linear(rest)?;
                    Some((
                        self.mul((**factor).clone(), ca),
                        self.mul((**factor).clone(), cb),
                    ))
                }
                ExprKind::Binary(BinaryOp::Div, a, b) if !self.depends(b) => {
                    let (ca, cb) = self.linear(a)?;
                    Some((self.div(ca, (**b).clone()), self.div(cb, (**b).clone())))
                }
                ExprKind::If {
                    cond,
                    then,
                    otherwise,
                } if !self.depends(cond) => {
                    let (a1, b1) = self.linear(then)?;
                    let (a2, b2) = self.linear(otherwise)?;
                    let branch = |x: Expr, y: Expr| {
                        self.make(
                            ExprKind::If {
                                cond: cond.clone(),
                                then: Box::new(x),
                                otherwise: Box::new(y),
                            },
                            e.span,
                        )
                    };
                    // A branch that does not depend on the input makes the law
                    // constant there: no inverse.
                    if self.constant(&a1) == Some(0.0) || self.constant(&a2) == Some(0.0) {
                        return None;
                    }
                    Some((branch(a1, a2), branch(b1, b2)))
                }
                _ => None,
            }
        })
    }

    /// Flattens a product (through `*` and `/` by factors free of the input).
    fn factors<'e>(&self, e: &'e Expr, divides: bool, out: &mut Factors<'e>) {
        crate::stack::guard(|| match &e.kind {
            ExprKind::Binary(BinaryOp::Mul, a, b) => {
                self.factors(a, divides, out);
                self.factors(b, divides, out);
            }
            ExprKind::Binary(BinaryOp::Div, a, b) if !self.depends(b) => {
                self.factors(a, divides, out);
                out.constant.push((b, !divides));
            }
            _ if !self.depends(e) => out.constant.push((e, divides)),
            _ => out.varying.push(e),
        })
    }

    /// `sign(u) * sqrt(k*abs(u))` or `sign(u) * abs(u)^p` among the varying factors.
    fn signed_power<'e>(&self, varying: &[&'e Expr]) -> Option<SignedPower<'e>> {
        crate::stack::guard(|| {
            let [a, b] = varying else { return None };
            let (sign, other) = match (&a.kind, &b.kind) {
                (ExprKind::Call(Builtin::Sign, _), _) => (*a, *b),
                (_, ExprKind::Call(Builtin::Sign, _)) => (*b, *a),
                _ => return None,
            };
            let ExprKind::Call(Builtin::Sign, args) = &sign.kind else {
                return None;
            };
            let u = args.first()?;
            let abs_of_u = |e: &Expr| match &e.kind {
                ExprKind::Call(Builtin::Abs, args) => args.first().is_some_and(|x| same(x, u)),
                _ => false,
            };
            match &other.kind {
                ExprKind::Call(Builtin::Sqrt, args) => {
                    let mut inner = Factors {
                        constant: Vec::new(),
                        varying: Vec::new(),
                    };
                    self.factors(args.first()?, false, &mut inner);
                    let positive = inner
                        .constant
                        .iter()
                        .all(|(c, _)| self.sign_of(c).is_some_and(|s| s > 0.0));
                    (inner.varying.len() == 1 && abs_of_u(inner.varying[0]) && positive).then_some(
                        SignedPower {
                            u,
                            power: None,
                            inner: inner.constant,
                        },
                    )
                }
                ExprKind::Binary(BinaryOp::Pow, base, p)
                    if abs_of_u(base) && self.sign_of(p).is_some_and(|s| s > 0.0) =>
                {
                    Some(SignedPower {
                        u,
                        power: Some(p),
                        inner: Vec::new(),
                    })
                }
                _ => None,
            }
        })
    }

    /// The product of factors (dividing where marked), or `None` for none.
    fn product(&self, factors: &[(&Expr, bool)], span: Span) -> Option<Expr> {
        let mut out: Option<Expr> = None;
        for &(f, divides) in factors {
            out = Some(match (out, divides) {
                (None, false) => f.clone(),
                (None, true) => self.div(self.number(1.0, span), f.clone()),
                (Some(p), false) => self.mul(p, f.clone()),
                (Some(p), true) => self.div(p, f.clone()),
            });
        }
        out
    }

    /// Undoes the law from the outside in, where the input occurs once (or
    /// as a signed root); pushes the steps. Returns whether it succeeded.
    /// Each step undoes the outermost operation of what is left, and the
    /// steps of a branch free of the input are two peelings of their own.
    fn peel(&self, e: &Expr, steps: &mut Vec<SolveStep>) -> bool {
        crate::stack::guard(|| {
            if (self.is_input)(e) {
                return true;
            }
            if let ExprKind::If {
                cond,
                then,
                otherwise,
            } = &e.kind
            {
                return self.free(cond) && self.peel_branches(cond, then, otherwise, steps);
            }
            match self.undo_outer(e, steps) {
                Some(inner) => self.peel(inner, steps),
                None => false,
            }
        })
    }

    /// `e` does not depend on the input.
    fn free(&self, e: &Expr) -> bool {
        !self.depends(e)
    }

    /// `e` is not the constant zero (it may be unknown until run time).
    fn nonzero(&self, e: &Expr) -> bool {
        self.constant(e) != Some(0.0)
    }

    /// Pushes the steps that undo the outermost operation of `e` (not a
    /// branch) and returns the operand that holds the input; `None` (with
    /// nothing pushed) when that operation cannot be undone.
    fn undo_outer<'e>(&self, e: &'e Expr, steps: &mut Vec<SolveStep>) -> Option<&'e Expr> {
        if let Some((step, inner)) = self.undo_arithmetic(e) {
            steps.push(step);
            return Some(inner);
        }
        let (step, inner) = match &e.kind {
            ExprKind::Binary(BinaryOp::Mul | BinaryOp::Div, ..) => {
                return self.undo_signed_power(e, steps);
            }
            ExprKind::Binary(BinaryOp::Pow, a, p) => self.undo_power(a, p)?,
            ExprKind::Call(f, args) if args.len() == 1 => {
                let inverse = match f {
                    Builtin::Sqrt => InverseFn::Square,
                    Builtin::Exp => InverseFn::Ln,
                    Builtin::Ln => InverseFn::Exp,
                    Builtin::Log10 => InverseFn::Exp10,
                    Builtin::Atan => InverseFn::Tan,
                    Builtin::Tanh => InverseFn::Atanh,
                    _ => return None,
                };
                (SolveStep::Apply(inverse), &args[0])
            }
            _ => return None,
        };
        steps.push(step);
        Some(inner)
    }

    /// The step that undoes a negation, or a sum, difference, product or
    /// quotient with one operand free of the input (a factor or divisor
    /// that is not the constant zero), and the other operand.
    fn undo_arithmetic<'e>(&self, e: &'e Expr) -> Option<(SolveStep, &'e Expr)> {
        let free = |x: &Expr| self.free(x);
        let nonzero = |x: &Expr| self.nonzero(x);
        Some(match &e.kind {
            ExprKind::Unary(UnaryOp::Neg, a) => (SolveStep::Neg, a),
            ExprKind::Binary(BinaryOp::Add, a, b) if free(b) => (SolveStep::Sub((**b).clone()), a),
            ExprKind::Binary(BinaryOp::Add, a, b) if free(a) => (SolveStep::Sub((**a).clone()), b),
            ExprKind::Binary(BinaryOp::Sub, a, b) if free(b) => (SolveStep::Add((**b).clone()), a),
            ExprKind::Binary(BinaryOp::Sub, a, b) if free(a) => {
                (SolveStep::SubFrom((**a).clone()), b)
            }
            ExprKind::Binary(BinaryOp::Mul, a, b) if free(b) && nonzero(b) => {
                (SolveStep::Div((**b).clone()), a)
            }
            ExprKind::Binary(BinaryOp::Mul, a, b) if free(a) && nonzero(a) => {
                (SolveStep::Div((**a).clone()), b)
            }
            ExprKind::Binary(BinaryOp::Div, a, b) if free(b) => (SolveStep::Mul((**b).clone()), a),
            ExprKind::Binary(BinaryOp::Div, a, b) if free(a) && nonzero(a) => {
                (SolveStep::DivInto((**a).clone()), b)
            }
            _ => return None,
        })
    }

    /// Undoes a product or quotient whose varying factors make a signed
    /// power of the input (`u*abs(u)`, `sign(u)*sqrt(abs(u))`, ...): divides
    /// by the constant factors (all nonzero), then applies the inverse
    /// signed power. Returns the `u` inside.
    fn undo_signed_power<'e>(&self, e: &'e Expr, steps: &mut Vec<SolveStep>) -> Option<&'e Expr> {
        let mut factors = Factors {
            constant: Vec::new(),
            varying: Vec::new(),
        };
        self.factors(e, false, &mut factors);
        let signed = self.signed_power(&factors.varying)?;
        if factors.constant.iter().any(|(c, _)| !self.nonzero(c)) {
            return None;
        }
        let mut scale = self.product(&factors.constant, e.span);
        if let Some(inner) = self.product(&signed.inner, e.span) {
            // sqrt(k*abs(u)) = sqrt(k)*sqrt(abs(u)).
            let root = self.make(ExprKind::Call(Builtin::Sqrt, vec![inner]), e.span);
            scale = Some(match scale {
                Some(k) => self.mul(k, root),
                None => root,
            });
        }
        if let Some(k) = scale {
            steps.push(SolveStep::Div(k));
        }
        steps.push(SolveStep::Apply(match signed.power {
            None => InverseFn::SignedSquare,
            Some(p) => InverseFn::SignedRoot(p.clone()),
        }));
        Some(signed.u)
    }

    /// The step that undoes `a ^ p`: with `p` free of the input, a root
    /// (signed for an odd integer; an even, zero or negative integer power
    /// has none); with `a` free, a logarithm of base `a` (positive, finite,
    /// not 1). Returns the operand that holds the input.
    fn undo_power<'e>(&self, a: &'e Expr, p: &'e Expr) -> Option<(SolveStep, &'e Expr)> {
        if self.free(p) {
            let n = self.constant(p)?;
            let odd = n.fract() == 0.0 && (n as i64) % 2 != 0;
            if n == 0.0 || (n.fract() == 0.0 && !odd) || (n < 0.0 && n.fract() == 0.0) {
                return None;
            }
            let root = if odd {
                InverseFn::SignedRoot(p.clone())
            } else {
                InverseFn::Root(p.clone())
            };
            Some((SolveStep::Apply(root), a))
        } else if self.free(a) {
            let base = self.constant(a)?;
            if base <= 0.0 || base == 1.0 || !base.is_finite() {
                return None;
            }
            Some((SolveStep::Apply(InverseFn::LogBase(a.clone())), p))
        } else {
            None
        }
    }

    /// Peels both arms of `if cond then ... else ...` (`cond` free of the
    /// input) into one branch step.
    fn peel_branches(
        &self,
        cond: &Expr,
        then: &Expr,
        otherwise: &Expr,
        steps: &mut Vec<SolveStep>,
    ) -> bool {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        if !self.peel(then, &mut a) || !self.peel(otherwise, &mut b) {
            return false;
        }
        steps.push(SolveStep::Branch {
            cond: cond.clone(),
            then: a,
            otherwise: b,
        });
        true
    }

    /// How `e` varies with the input.
    fn mono(&self, e: &Expr) -> Mono {
        crate::stack::guard(|| {
            if !self.depends(e) {
                return Mono::Constant;
            }
            if (self.is_input)(e) {
                return Mono::Increasing;
            }
            match &e.kind {
                ExprKind::Unary(UnaryOp::Neg, a) => self.mono(a).flip(),
                ExprKind::Binary(BinaryOp::Add, a, b) => self.mono(a).plus(self.mono(b)),
                ExprKind::Binary(BinaryOp::Sub, a, b) => self.mono(a).plus(self.mono(b).flip()),
                ExprKind::Binary(BinaryOp::Mul | BinaryOp::Div, ..) => {
                    let mut factors = Factors {
                        constant: Vec::new(),
                        varying: Vec::new(),
                    };
                    self.factors(e, false, &mut factors);
                    let inner = match factors.varying.as_slice() {
                        // A quotient by a varying divisor is not split: not proven.
                        [one] if std::ptr::eq(*one, e) => return Mono::Other,
                        [one] => self.mono(one),
                        more => match self.signed_power(more) {
                            Some(signed) => self.mono(signed.u),
                            None => return Mono::Other,
                        },
                    };
                    // A factor of unknown sign (one that varies in time) keeps the
                    // law strictly monotonic while it is not zero.
                    factors
                        .constant
                        .iter()
                        .fold(inner, |m, (c, _)| m.scaled(self.sign_of(c)))
                }
                ExprKind::Binary(BinaryOp::Pow, a, p) if !self.depends(p) => {
                    let Some(n) = self.constant(p) else {
                        return Mono::Other;
                    };
                    let odd = n.fract() == 0.0 && (n as i64) % 2 != 0;
                    if n > 0.0 && (odd || n.fract() != 0.0) {
                        self.mono(a)
                    } else if n < 0.0 && n.fract() != 0.0 {
                        self.mono(a).flip()
                    } else {
                        Mono::Other
                    }
                }
                ExprKind::Binary(BinaryOp::Pow, c, a) if !self.depends(c) => match self.constant(c)
                {
                    Some(base) if base > 1.0 && base.is_finite() => self.mono(a),
                    Some(base) if base > 0.0 && base < 1.0 => self.mono(a).flip(),
                    _ => Mono::Other,
                },
                ExprKind::Call(
                    Builtin::Sqrt
                    | Builtin::Exp
                    | Builtin::Ln
                    | Builtin::Log10
                    | Builtin::Atan
                    | Builtin::Tanh,
                    args,
                ) if args.len() == 1 => self.mono(&args[0]),
                ExprKind::Call(Builtin::Ssqrt, args)
                    if args.len() == 2 && !self.depends(&args[1]) =>
                {
                    self.mono(&args[0])
                }
                ExprKind::If {
                    cond,
                    then,
                    otherwise,
                } if !self.depends(cond) => self.mono(then).either(self.mono(otherwise)),
                _ => Mono::Other,
            }
        })
    }
}

/// Structural equality of expressions, spans aside.
pub fn same(a: &Expr, b: &Expr) -> bool {
    crate::stack::guard(|| match (&a.kind, &b.kind) {
        (ExprKind::Number(x), ExprKind::Number(y)) => x.to_bits() == y.to_bits(),
        (ExprKind::Unary(o1, a1), ExprKind::Unary(o2, a2)) => o1 == o2 && same(a1, a2),
        (ExprKind::Binary(o1, a1, b1), ExprKind::Binary(o2, a2, b2)) => {
            o1 == o2 && same(a1, a2) && same(b1, b2)
        }
        (ExprKind::Call(f1, x1), ExprKind::Call(f2, x2)) => {
            f1 == f2 && x1.len() == x2.len() && x1.iter().zip(x2).all(|(p, q)| same(p, q))
        }
        (
            ExprKind::If {
                cond: c1,
                then: t1,
                otherwise: o1,
            },
            ExprKind::If {
                cond: c2,
                then: t2,
                otherwise: o2,
            },
        ) => same(c1, c2) && same(t1, t2) && same(o1, o2),
        (x, y) => x == y,
    })
}
