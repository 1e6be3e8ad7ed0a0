//! A [`Term`] written as `.bg` text or as LaTeX math, with as few
//! parentheses as the precedence of the operators allows: one walk for
//! both notations where they agree, one writer each where they differ.

use super::numbers::{format_rounded, latex_number, rounded, SHOWN_DIGITS};
use super::Term;
use crate::equations::ir::CmpOp;
use crate::graph::expr::Builtin;
use std::fmt::Write;

/// The LaTeX of a comparison operator.
fn cmp_latex(op: CmpOp) -> &'static str {
    match op {
        CmpOp::Lt => "<",
        CmpOp::Le => "\\le",
        CmpOp::Gt => ">",
        CmpOp::Ge => "\\ge",
        CmpOp::Eq => "=",
        CmpOp::Ne => "\\ne",
    }
}

// Precedence levels, loosest first.
const P_IF: u8 = 0;
const P_OR: u8 = 1;
const P_AND: u8 = 2;
const P_CMP: u8 = 3;
const P_ADD: u8 = 4;
const P_MUL: u8 = 5;
const P_NEG: u8 = 6;
const P_POW: u8 = 7;
const P_ATOM: u8 = 8;

impl Term {
    fn precedence(&self) -> u8 {
        match self {
            Term::Num(_) | Term::Sym(_) | Term::Dot(_) | Term::Call(..) | Term::Table { .. } => {
                P_ATOM
            }
            Term::Neg(_) | Term::Not(_) => P_NEG,
            Term::Add(..) | Term::Sub(..) => P_ADD,
            Term::Mul(..) | Term::Div(..) => P_MUL,
            Term::Pow(..) => P_POW,
            Term::Cmp(..) => P_CMP,
            Term::And(..) => P_AND,
            Term::Or(..) => P_OR,
            Term::If(..) => P_IF,
        }
    }

    /// The term as plain text, in the syntax of `.bg` expressions.
    pub fn text(&self) -> String {
        let mut out = String::new();
        self.write_text(&mut out);
        out
    }

    /// The term written in notation `n`.
    fn write_in(&self, n: Notation, out: &mut String) {
        match n {
            Notation::Text => self.write_text(out),
            Notation::Latex => self.write_latex(out),
        }
    }

    /// The term in parentheses (`\left(` and `\right)` in LaTeX).
    fn parenthesized(&self, n: Notation, out: &mut String) {
        let (open, close) = match n {
            Notation::Text => ("(", ")"),
            Notation::Latex => ("\\left(", "\\right)"),
        };
        out.push_str(open);
        self.write_in(n, out);
        out.push_str(close);
    }

    /// An operand of an operator that needs at least precedence `min`
    /// (as notation `n` sees it): in parentheses when it binds less.
    fn operand(&self, n: Notation, min: u8, out: &mut String) {
        let precedence = match n {
            Notation::Text => self.precedence(),
            Notation::Latex => self.latex_precedence(),
        };
        if precedence < min {
            self.parenthesized(n, out);
        } else {
            self.write_in(n, out);
        }
    }

    /// A right operand of a binary operator: a leading minus needs parentheses.
    fn right(&self, n: Notation, min: u8, out: &mut String) {
        if matches!(self, Term::Neg(_)) {
            self.parenthesized(n, out);
        } else {
            self.operand(n, min, out);
        }
    }

    fn write_text(&self, out: &mut String) {
        crate::stack::guard(|| self.write_text_here(out))
    }

    fn write_text_here(&self, out: &mut String) {
        match self {
            Term::Num(v) if *v == std::f64::consts::PI => out.push_str("pi"),
            Term::Num(v) => out.push_str(&format_rounded(*v, SHOWN_DIGITS)),
            Term::Sym(s) => out.push_str(&s.text),
            Term::Dot(s) => out.push_str(&s.text_dot()),
            Term::Neg(a) => prefix("-", a, P_MUL, TEXT, out),
            Term::Not(a) => prefix("!", a, P_NEG, TEXT, out),
            Term::Add(a, b) => infix(a, P_ADD, " + ", b, Right(P_ADD), TEXT, out),
            Term::Sub(a, b) => infix(a, P_ADD, " - ", b, Right(P_MUL), TEXT, out),
            Term::Mul(a, b) => infix(a, P_MUL, "*", b, Right(P_MUL), TEXT, out),
            Term::Div(a, b) => infix(a, P_MUL, "/", b, Right(P_NEG), TEXT, out),
            Term::Pow(a, b) => infix(a, P_ATOM, "^", b, Operand(P_ATOM), TEXT, out),
            Term::Call(f, args) => {
                out.push_str(f.name());
                out.push('(');
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    a.write_text(out);
                }
                out.push(')');
            }
            Term::Table { table, order, arg } => {
                out.push_str(&table.name);
                out.push_str(&"'".repeat(*order as usize));
                out.push('(');
                arg.write_text(out);
                out.push(')');
            }
            Term::Cmp(op, a, b) => {
                let op = format!(" {} ", op.symbol());
                infix(a, P_ADD, &op, b, Operand(P_ADD), TEXT, out);
            }
            Term::And(a, b) => infix(a, P_AND, " && ", b, Operand(P_CMP), TEXT, out),
            Term::Or(a, b) => infix(a, P_OR, " || ", b, Operand(P_AND), TEXT, out),
            Term::If(c, a, b) => {
                out.push_str("if ");
                c.write_text(out);
                out.push_str(" { ");
                a.write_text(out);
                out.push_str(" } else { ");
                b.write_text(out);
                out.push_str(" }");
            }
        }
    }

    /// The term as LaTeX math (no surrounding `$`).
    pub fn latex(&self) -> String {
        let mut out = String::new();
        self.write_latex(&mut out);
        out
    }

    /// The precedence as LaTeX sees it: a fraction or a `cases` block is
    /// delimited by itself, so it needs parentheses only as a power's base.
    fn latex_precedence(&self) -> u8 {
        match self {
            Term::Div(..) => P_POW,
            Term::If(..) => P_POW,
            other => other.precedence(),
        }
    }

    fn starts_with_number(&self) -> bool {
        match self {
            Term::Num(_) => true,
            Term::Mul(a, _) | Term::Pow(a, _) => a.starts_with_number(),
            _ => false,
        }
    }

    fn write_latex(&self, out: &mut String) {
        crate::stack::guard(|| self.write_latex_here(out))
    }

    fn write_latex_here(&self, out: &mut String) {
        match self {
            Term::Num(v) if *v == std::f64::consts::PI => out.push_str("\\pi"),
            Term::Num(v) => out.push_str(&latex_number(rounded(*v, SHOWN_DIGITS))),
            Term::Sym(s) => out.push_str(&s.latex()),
            Term::Dot(s) => out.push_str(&s.latex_dot()),
            Term::Neg(a) => prefix("-", a, P_MUL, LATEX, out),
            Term::Not(a) => prefix("\\lnot ", a, P_NEG, LATEX, out),
            Term::Add(a, b) => infix(a, P_ADD, " + ", b, Right(P_ADD), LATEX, out),
            Term::Sub(a, b) => infix(a, P_ADD, " - ", b, Right(P_MUL), LATEX, out),
            Term::Mul(a, b) => {
                let number_next = b.starts_with_number() && b.latex_precedence() >= P_MUL;
                let op = if number_next { " \\cdot " } else { " \\, " };
                infix(a, P_MUL, op, b, Right(P_MUL), LATEX, out);
            }
            Term::Div(a, b) => {
                out.push_str("\\frac{");
                a.write_latex(out);
                out.push_str("}{");
                b.write_latex(out);
                out.push('}');
            }
            Term::Pow(a, b) => {
                if matches!(**a, Term::Call(..) | Term::Table { .. }) {
                    a.parenthesized(LATEX, out);
                } else {
                    a.operand(LATEX, P_ATOM, out);
                }
                out.push_str("^{");
                b.write_latex(out);
                out.push('}');
            }
            Term::Call(f, args) => write_latex_call(*f, args, out),
            Term::Table { table, order, arg } => {
                let _ = write!(
                    out,
                    "\\operatorname{{{}}}{}\\left(",
                    table.name.replace('_', "\\_"),
                    "'".repeat(*order as usize)
                );
                arg.write_latex(out);
                out.push_str("\\right)");
            }
            Term::Cmp(op, a, b) => {
                let op = format!(" {} ", cmp_latex(*op));
                infix(a, P_ADD, &op, b, Operand(P_ADD), LATEX, out);
            }
            Term::And(a, b) => infix(a, P_AND, " \\land ", b, Operand(P_CMP), LATEX, out),
            Term::Or(a, b) => infix(a, P_OR, " \\lor ", b, Operand(P_AND), LATEX, out),
            Term::If(c, a, b) => {
                out.push_str("\\begin{cases} ");
                a.write_latex(out);
                out.push_str(" & \\text{if } ");
                c.write_latex(out);
                out.push_str(" \\\\ ");
                b.write_latex(out);
                out.push_str(" & \\text{otherwise} \\end{cases}");
            }
        }
    }
}

/// The two notations a term is written in: `.bg` text and LaTeX math.
#[derive(Debug, Clone, Copy)]
enum Notation {
    Text,
    Latex,
}

const TEXT: Notation = Notation::Text;
const LATEX: Notation = Notation::Latex;

/// How the right operand of an operator is written: as any operand
/// ([`Term::operand`]), or with a leading minus in parentheses too
/// ([`Term::right`]); with the least precedence it needs.
#[derive(Debug, Clone, Copy)]
enum RightOperand {
    Operand(u8),
    Right(u8),
}
use RightOperand::{Operand, Right};

/// `op a`, with `a` needing precedence `min`.
fn prefix(op: &str, a: &Term, min: u8, n: Notation, out: &mut String) {
    out.push_str(op);
    a.operand(n, min, out);
}

/// `a op b`, with `a` needing precedence `left`.
fn infix(
    a: &Term,
    left: u8,
    op: &str,
    b: &Term,
    right: RightOperand,
    n: Notation,
    out: &mut String,
) {
    a.operand(n, left, out);
    out.push_str(op);
    match right {
        Operand(min) => b.operand(n, min, out),
        Right(min) => b.right(n, min, out),
    }
}

fn write_latex_call(f: Builtin, args: &[Term], out: &mut String) {
    let list = |out: &mut String| {
        for (i, a) in args.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            a.write_latex(out);
        }
    };
    match f {
        Builtin::Sqrt => {
            out.push_str("\\sqrt{");
            list(out);
            out.push('}');
        }
        Builtin::Abs => {
            out.push_str("\\left|");
            list(out);
            out.push_str("\\right|");
        }
        _ => {
            let name = match f {
                Builtin::Exp => "\\exp",
                Builtin::Ln => "\\ln",
                Builtin::Log10 => "\\log_{10}",
                Builtin::Sin => "\\sin",
                Builtin::Cos => "\\cos",
                Builtin::Tan => "\\tan",
                Builtin::Atan => "\\arctan",
                Builtin::Tanh => "\\tanh",
                Builtin::Min => "\\min",
                Builtin::Max => "\\max",
                Builtin::Sign => "\\operatorname{sign}",
                Builtin::Atan2 => "\\operatorname{atan2}",
                Builtin::Step => "\\operatorname{step}",
                Builtin::Ramp => "\\operatorname{ramp}",
                Builtin::Ssqrt => "\\operatorname{ssqrt}",
                Builtin::Stribeck => "\\operatorname{stribeck}",
                Builtin::Sqrt | Builtin::Abs => "",
            };
            out.push_str(name);
            out.push_str("\\left(");
            list(out);
            out.push_str("\\right)");
        }
    }
}
