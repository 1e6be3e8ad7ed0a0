//! Expressions for people: a small display tree, printed as plain text or
//! LaTeX with as few parentheses as the precedence of the operators allows.
//!
//! A [`Term`] is built from the graph's expressions (the laws as written)
//! or from the equations IR (the derived state equations), see
//! [`super::lower`]. The smart constructors ([`Term::add`], [`Term::mul`],
//! ...) apply only rewrites that are exact in real arithmetic and make the
//! text read like a textbook (`a + -b` is `a - b`, `1*x` is `x`,
//! `a/(1/b)` is `b*a`); they never change the value of the expression, so
//! [`Term::eval`] of a printed term equals the value of what it came from.
//! Numbers are shown to 12 significant digits.
//! This module knows nothing of bond graphs.
//!
//! Its parts: this file the [`Symbol`], the [`Term`] tree, its smart
//! constructors and its evaluation; `print.rs` the text and LaTeX
//! writers (precedence and parentheses); `numbers.rs` how a number is
//! shown.

mod numbers;
mod print;

pub use numbers::{format_number, format_rounded, latex_number, rounded};

use crate::equations::ir::CmpOp;
use crate::graph::expr::{pow, Builtin};
use crate::graph::Table;

/// A name in an expression, with its text and LaTeX spellings.
///
/// Invariant: `latex_base` is one LaTeX atom (a letter, a Greek letter
/// command or `\mathit{..}`); `latex_sub` is the subscript without braces.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Symbol {
    /// The plain-text spelling: `q_C3`.
    pub text: String,
    /// The LaTeX of the letter: `q`, `\alpha`.
    pub latex_base: String,
    /// The LaTeX subscript, if any: `C3`.
    pub latex_sub: Option<String>,
}

impl Symbol {
    /// The LaTeX of the symbol: `q_{C3}`.
    pub fn latex(&self) -> String {
        match &self.latex_sub {
            Some(sub) => format!("{}_{{{}}}", self.latex_base, sub),
            None => self.latex_base.clone(),
        }
    }

    /// The LaTeX of its time derivative: `\dot{q}_{C3}`.
    pub fn latex_dot(&self) -> String {
        match &self.latex_sub {
            Some(sub) => format!("\\dot{{{}}}_{{{}}}", self.latex_base, sub),
            None => format!("\\dot{{{}}}", self.latex_base),
        }
    }

    /// The text of its time derivative: `dq_C3/dt`.
    pub fn text_dot(&self) -> String {
        format!("d{}/dt", self.text)
    }
}

/// An expression to print.
#[derive(Debug, Clone, PartialEq)]
pub enum Term {
    /// A number, never negative (a negative number is `Neg(Num)`).
    Num(f64),
    /// A name.
    Sym(Symbol),
    /// The time derivative of a symbol, `dx/dt`.
    Dot(Symbol),
    /// `-a`.
    Neg(Box<Term>),
    /// `a + b`.
    Add(Box<Term>, Box<Term>),
    /// `a - b`.
    Sub(Box<Term>, Box<Term>),
    /// `a*b` in text, `a \, b` in LaTeX.
    Mul(Box<Term>, Box<Term>),
    /// `a/b` in text, a `\frac` in LaTeX.
    Div(Box<Term>, Box<Term>),
    /// `a ^ b`.
    Pow(Box<Term>, Box<Term>),
    /// A built-in function applied to its arguments.
    Call(Builtin, Vec<Term>),
    /// A lookup table (or its derivative of `order`) at its argument:
    /// `xv(t)`, `xv'(x)`.
    Table {
        /// The table, for its name.
        table: std::sync::Arc<Table>,
        /// 0 for the table itself, 1 for its slope, ...
        order: u8,
        /// Where it is read.
        arg: Box<Term>,
    },
    /// A comparison: `a < b`.
    Cmp(CmpOp, Box<Term>, Box<Term>),
    /// `a && b`.
    And(Box<Term>, Box<Term>),
    /// `a || b`.
    Or(Box<Term>, Box<Term>),
    /// `!a`.
    Not(Box<Term>),
    /// `if cond { then } else { otherwise }`, in that order.
    If(Box<Term>, Box<Term>, Box<Term>),
}

impl Term {
    /// A number; negative numbers become `Neg(Num)`.
    pub fn num(value: f64) -> Term {
        if value < 0.0 {
            Term::Neg(Box::new(Term::Num(-value)))
        } else if value == 0.0 {
            Term::Num(0.0)
        } else {
            Term::Num(value)
        }
    }

    /// `a * b` with a number or a name moved in front of a compound factor
    /// (`K*p/L` rather than `p/L*K`): for operands whose order means nothing,
    /// such as the IR's, which sorts them by node.
    pub fn mul_simple_first(a: Term, b: Term) -> Term {
        let simple = |t: &Term| matches!(t, Term::Num(_) | Term::Sym(_));
        if simple(&b) && !simple(&a) {
            Term::mul(b, a)
        } else {
            Term::mul(a, b)
        }
    }

    fn is_num(&self, value: f64) -> bool {
        matches!(self, Term::Num(v) if *v == value)
    }

    /// `-a`; `--a` is `a`.
    #[allow(clippy::should_implement_trait)]
    pub fn neg(a: Term) -> Term {
        match a {
            Term::Neg(x) => *x,
            Term::Num(0.0) => Term::Num(0.0),
            a => Term::Neg(Box::new(a)),
        }
    }

    /// `a + b`; `a + -b` is `a - b`; `0 + b` is `b`.
    #[allow(clippy::should_implement_trait)]
    pub fn add(a: Term, b: Term) -> Term {
        if a.is_num(0.0) {
            return b;
        }
        if b.is_num(0.0) {
            return a;
        }
        match b {
            Term::Neg(nb) => Term::sub(a, *nb),
            b => Term::Add(Box::new(a), Box::new(b)),
        }
    }

    /// `a - b`; `a - -b` is `a + b`; `0 - b` is `-b`.
    #[allow(clippy::should_implement_trait)]
    pub fn sub(a: Term, b: Term) -> Term {
        if b.is_num(0.0) {
            return a;
        }
        if a.is_num(0.0) {
            return Term::neg(b);
        }
        match b {
            Term::Neg(nb) => Term::add(a, *nb),
            b => Term::Sub(Box::new(a), Box::new(b)),
        }
    }

    /// `a * b`; signs are pulled out in front, `1*x` is `x`, `x*(1/y)` is `x/y`.
    #[allow(clippy::should_implement_trait)]
    pub fn mul(a: Term, b: Term) -> Term {
        match (a, b) {
            (Term::Neg(a), b) => Term::neg(Term::mul(*a, b)),
            (a, Term::Neg(b)) => Term::neg(Term::mul(a, *b)),
            (a, b) if a.is_num(1.0) => b,
            (a, b) if b.is_num(1.0) => a,
            (a, Term::Div(n, d)) if n.is_num(1.0) => Term::div(a, *d),
            (Term::Div(n, d), b) if n.is_num(1.0) => Term::div(b, *d),
            (a, b) => Term::Mul(Box::new(a), Box::new(b)),
        }
    }

    /// `a / b`; signs are pulled out in front, `x/1` is `x`, `x/(n/d)` is
    /// `d*x/n` (`x/(1/y)` is `y*x`), `x/b/c` is `x/(b*c)`.
    #[allow(clippy::should_implement_trait)]
    pub fn div(a: Term, b: Term) -> Term {
        match (a, b) {
            (Term::Neg(a), b) => Term::neg(Term::div(*a, b)),
            (a, Term::Neg(b)) => Term::neg(Term::div(a, *b)),
            (a, b) if b.is_num(1.0) => a,
            (a, Term::Div(n, d)) => Term::div(Term::mul(*d, a), *n),
            (Term::Div(a, b), c) => Term::div(*a, Term::mul(*b, c)),
            (a, b) => Term::Div(Box::new(a), Box::new(b)),
        }
    }

    /// `a ^ b`.
    pub fn pow(a: Term, b: Term) -> Term {
        Term::Pow(Box::new(a), Box::new(b))
    }

    /// A call of a built-in function.
    pub fn call(f: Builtin, args: Vec<Term>) -> Term {
        Term::Call(f, args)
    }

    /// A table, or its derivative of `order`, at `arg`.
    pub fn table(table: std::sync::Arc<Table>, order: u8, arg: Term) -> Term {
        Term::Table {
            table,
            order,
            arg: Box::new(arg),
        }
    }

    /// `a op b`.
    pub fn cmp(op: CmpOp, a: Term, b: Term) -> Term {
        Term::Cmp(op, Box::new(a), Box::new(b))
    }

    /// `a && b`.
    pub fn and(a: Term, b: Term) -> Term {
        Term::And(Box::new(a), Box::new(b))
    }

    /// `a || b`.
    pub fn or(a: Term, b: Term) -> Term {
        Term::Or(Box::new(a), Box::new(b))
    }

    /// `!a`.
    #[allow(clippy::should_implement_trait)]
    pub fn not(a: Term) -> Term {
        Term::Not(Box::new(a))
    }

    /// `if c { a } else { b }`.
    pub fn if_else(c: Term, a: Term, b: Term) -> Term {
        Term::If(Box::new(c), Box::new(a), Box::new(b))
    }

    /// A symbol.
    pub fn sym(s: &Symbol) -> Term {
        Term::Sym(s.clone())
    }

    /// Drops the tree without recursion (a junction's sum of 30000 flows is
    /// a tree that deep).
    pub fn dismantle(self) {
        let mut stack = vec![self];
        let take = |t: &mut Box<Term>| std::mem::replace(&mut **t, Term::Num(0.0));
        while let Some(mut t) = stack.pop() {
            match &mut t {
                Term::Num(_) | Term::Sym(_) | Term::Dot(_) => {}
                Term::Neg(a) | Term::Not(a) | Term::Table { arg: a, .. } => stack.push(take(a)),
                Term::Add(a, b)
                | Term::Sub(a, b)
                | Term::Mul(a, b)
                | Term::Div(a, b)
                | Term::Pow(a, b)
                | Term::Cmp(_, a, b)
                | Term::And(a, b)
                | Term::Or(a, b) => stack.extend([take(a), take(b)]),
                Term::Call(_, args) => stack.append(args),
                Term::If(c, a, b) => stack.extend([take(c), take(a), take(b)]),
            }
        }
    }

    /// The number of nodes of the tree.
    pub fn size(&self) -> usize {
        crate::stack::guard(|| self.size_here())
    }

    fn size_here(&self) -> usize {
        1 + self.children().iter().map(|c| c.size()).sum::<usize>()
    }

    fn children(&self) -> Vec<&Term> {
        match self {
            Term::Num(_) | Term::Sym(_) | Term::Dot(_) => Vec::new(),
            Term::Neg(a) | Term::Not(a) | Term::Table { arg: a, .. } => vec![a],
            Term::Add(a, b)
            | Term::Sub(a, b)
            | Term::Mul(a, b)
            | Term::Div(a, b)
            | Term::Pow(a, b)
            | Term::Cmp(_, a, b)
            | Term::And(a, b)
            | Term::Or(a, b) => vec![a, b],
            Term::Call(_, args) => args.iter().collect(),
            Term::If(c, a, b) => vec![c, a, b],
        }
    }

    /// Evaluates the term, with `value` giving each symbol (and `t`, the time).
    pub fn eval(&self, value: &dyn Fn(&Symbol) -> f64, t: f64) -> f64 {
        crate::stack::guard(|| self.eval_here(value, t))
    }

    fn eval_here(&self, value: &dyn Fn(&Symbol) -> f64, t: f64) -> f64 {
        let truth = |c: bool| if c { 1.0 } else { 0.0 };
        match self {
            Term::Num(v) => *v,
            Term::Sym(s) => value(s),
            Term::Dot(_) => f64::NAN,
            Term::Neg(a) => -a.eval(value, t),
            Term::Add(a, b) => a.eval(value, t) + b.eval(value, t),
            Term::Sub(a, b) => a.eval(value, t) - b.eval(value, t),
            Term::Mul(a, b) => a.eval(value, t) * b.eval(value, t),
            Term::Div(a, b) => a.eval(value, t) / b.eval(value, t),
            Term::Pow(a, b) => pow(a.eval(value, t), b.eval(value, t)),
            Term::Call(f, args) => {
                let args: Vec<f64> = args.iter().map(|a| a.eval(value, t)).collect();
                f.eval(&args, t)
            }
            Term::Table { table, order, arg } => table.eval(arg.eval(value, t), *order),
            Term::Cmp(op, a, b) => truth(op.holds(a.eval(value, t), b.eval(value, t))),
            Term::And(a, b) => truth(a.eval(value, t) != 0.0 && b.eval(value, t) != 0.0),
            Term::Or(a, b) => truth(a.eval(value, t) != 0.0 || b.eval(value, t) != 0.0),
            Term::Not(a) => truth(a.eval(value, t) == 0.0),
            Term::If(c, a, b) => {
                if c.eval(value, t) != 0.0 {
                    a.eval(value, t)
                } else {
                    b.eval(value, t)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(name: &str) -> Term {
        Term::Sym(Symbol {
            text: name.to_string(),
            latex_base: name.to_string(),
            latex_sub: None,
        })
    }

    #[test]
    fn parentheses_only_where_precedence_needs_them() {
        let (a, b, c) = (s("a"), s("b"), s("c"));
        let sum = Term::add(a.clone(), b.clone());
        assert_eq!(Term::mul(sum.clone(), c.clone()).text(), "(a + b)*c");
        assert_eq!(Term::sub(c.clone(), sum.clone()).text(), "c - (a + b)");
        assert_eq!(Term::add(c.clone(), sum.clone()).text(), "c + a + b");
        let product = Term::Mul(Box::new(a.clone()), Box::new(b.clone()));
        assert_eq!(Term::div(c.clone(), product.clone()).text(), "c/(a*b)");
        assert_eq!(Term::div(product.clone(), c.clone()).text(), "a*b/c");
        assert_eq!(
            Term::mul(c.clone(), Term::div(a.clone(), b.clone())).text(),
            "c*a/b"
        );
        assert_eq!(
            Term::sub(a.clone(), Term::div(b.clone(), c.clone())).text(),
            "a - b/c"
        );
        assert_eq!(
            Term::div(c.clone(), Term::div(a.clone(), b.clone())).text(),
            "b*c/a"
        );
        assert_eq!(
            Term::div(Term::div(a.clone(), b.clone()), c.clone()).text(),
            "a/(b*c)"
        );
        assert_eq!(Term::neg(sum.clone()).text(), "-(a + b)");
        assert_eq!(Term::neg(product.clone()).text(), "-a*b");
        assert_eq!(
            Term::pow(Term::neg(a.clone()), Term::num(2.0)).text(),
            "(-a)^2"
        );
        assert_eq!(Term::pow(a.clone(), Term::num(-1.0)).text(), "a^(-1)");
        assert_eq!(Term::pow(sum.clone(), Term::num(0.5)).text(), "(a + b)^0.5");
        assert_eq!(Term::mul(a.clone(), Term::neg(b.clone())).text(), "-a*b");
        assert_eq!(Term::add(a.clone(), Term::neg(b.clone())).text(), "a - b");
        assert_eq!(Term::sub(a.clone(), Term::neg(b.clone())).text(), "a + b");
        assert_eq!(
            Term::div(a.clone(), Term::div(Term::num(1.0), b.clone())).text(),
            "b*a"
        );
    }

    #[test]
    fn latex_uses_fractions_and_roots() {
        let (a, b) = (s("a"), s("b"));
        let frac = Term::div(Term::add(a.clone(), b.clone()), b.clone());
        assert_eq!(frac.latex(), "\\frac{a + b}{b}");
        assert_eq!(
            Term::pow(frac.clone(), Term::num(2.0)).latex(),
            "\\left(\\frac{a + b}{b}\\right)^{2}"
        );
        assert_eq!(
            Term::call(Builtin::Sqrt, vec![a.clone()]).latex(),
            "\\sqrt{a}"
        );
        assert_eq!(Term::mul(Term::num(2.0), a.clone()).latex(), "2 \\, a");
        assert_eq!(Term::mul(a.clone(), Term::num(2.0)).latex(), "a \\cdot 2");
        assert_eq!(latex_number(1e-5), "10^{-5}");
        assert_eq!(latex_number(3.5e7), "3.5 \\cdot 10^{7}");
    }

    #[test]
    fn numbers_read_back() {
        assert_eq!(format_number(0.4), "0.4");
        assert_eq!(format_number(2.0), "2");
        assert_eq!(format_number(1e-5), "1e-5");
        assert_eq!(format_rounded(0.39999999999999997, 6), "0.4");
        assert_eq!(format_rounded(-974.338941234, 6), "-974.339");
    }

    #[test]
    fn rewrites_keep_the_value() {
        let (a, b) = (s("a"), s("b"));
        let value = |sym: &Symbol| if sym.text == "a" { 3.0 } else { -2.0 };
        let terms = [
            Term::div(a.clone(), Term::div(Term::num(1.0), b.clone())),
            Term::mul(Term::neg(a.clone()), Term::neg(b.clone())),
            Term::sub(a.clone(), Term::neg(b.clone())),
            Term::div(a.clone(), Term::div(b.clone(), Term::num(4.0))),
            Term::div(Term::div(a.clone(), b.clone()), Term::num(4.0)),
        ];
        let expected = [-6.0, -6.0, 1.0, -6.0, -0.375];
        for (t, e) in terms.iter().zip(expected) {
            assert_eq!(t.eval(&value, 0.0), e, "{}", t.text());
        }
    }
}
