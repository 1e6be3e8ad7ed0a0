//! The dimension of an expression, stating on the way the rules of its
//! parts: the operands of a sum or a comparison are one dimension, an
//! exponent and the argument of a function like `exp` are dimensionless.
//!
//! Every node's form is kept in its item's memo, for the help lines of a
//! failed rule.

use super::{RuleKind, Rules, MAX_EXPONENT_DEN};
use crate::diagnostics::{codes, Diagnostic};
use crate::dimensions::linear::Form;
use crate::graph::expr::eval_constant;
use crate::graph::{Builtin, Expr, ExprKind};
use crate::syntax::ast::{BinaryOp, PortVariable, UnaryOp};
use crate::units::{Dim, Q};

impl<'g> Rules<'g> {
    /// The dimension of an expression, stating the rules of its parts.
    pub(super) fn dim(&mut self, item: usize, e: &'g Expr) -> Form {
        self.stack.push(e.span);
        let form = self.dim_of(item, e);
        self.stack.pop();
        self.items[item].memo.push((e as *const Expr, form.clone()));
        form
    }

    fn dim_of(&mut self, item: usize, e: &'g Expr) -> Form {
        match &e.kind {
            ExprKind::Number(v) if *v == 0.0 => self.fresh("0".to_string()),
            ExprKind::Number(_) => Form::known(Dim::NONE),
            ExprKind::Param(id) => self.params[id.0].clone(),
            ExprKind::Signal(id) => self.signals[id.0].clone(),
            ExprKind::Time => Form::known(Dim::TIME),
            ExprKind::PortVar { node, port, var } => match self.port_bond(*node, *port) {
                Some(bond) => self.bond_var(bond, *var),
                None => self.fresh("a port without a bond".to_string()),
            },
            ExprKind::JunctionVar { node, var } => {
                match self.classes.junction_class[node.index()] {
                    Some(class) if *var == PortVariable::Effort => {
                        Form::var(self.classes.efforts[class])
                    }
                    Some(class) => Form::var(self.classes.flows[class]),
                    None => self.fresh("a junction without bonds".to_string()),
                }
            }
            ExprKind::BondVar { bond, var } => self.bond_var(self.named(*bond), *var),
            ExprKind::Unary(UnaryOp::Neg, a) => self.dim(item, a),
            ExprKind::Unary(UnaryOp::Not, a) => {
                self.dim(item, a);
                Form::known(Dim::NONE)
            }
            ExprKind::Binary(op, a, b) => self.binary(item, e, *op, a, b),
            ExprKind::Call(builtin, args) => self.call(item, e, *builtin, args),
            // A table's argument may be anything (its breakpoints carry no
            // unit); its value has the table's unit, or is free without one.
            ExprKind::Table(id, arg) => {
                self.dim(item, arg);
                match &self.graph.tables[id.0].unit {
                    Some(w) => Form::known(w.unit.dim),
                    None => self.fresh(format!("the table `{}`", self.graph.tables[id.0].name)),
                }
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                self.dim(item, cond);
                let t = self.dim(item, then);
                let o = self.dim(item, otherwise);
                self.same(item, "the two branches of `if`", then, t, otherwise, o)
            }
        }
    }

    /// `a` and `b` have one dimension; gives `a`'s. A number written alone
    /// on one side (`t - 0.1`, `x > 0.002`, `max(p, 1e5)`) takes the other
    /// side's dimension, in SI units: the rule holds, and the number is
    /// kept for the warning of a model that writes that dimension in a
    /// scaled unit. Two numbers are dimensionless, as in a product.
    fn same(
        &mut self,
        item: usize,
        what: &str,
        a: &'g Expr,
        fa: Form,
        b: &'g Expr,
        fb: Form,
    ) -> Form {
        match (a.is_numbers_only(), b.is_numbers_only()) {
            (false, true) => return self.adopt(b, fa),
            (true, false) => return self.adopt(a, fb),
            _ => {}
        }
        let kind = RuleKind::Same {
            what: what.to_string(),
            a,
            b,
        };
        self.push(item, false, fa.clone(), fb, b.span, kind);
        fa
    }

    /// A number that takes the dimension `form` of the value beside it.
    fn adopt(&mut self, number: &'g Expr, form: Form) -> Form {
        let zero = eval_constant(number, &[]).is_ok_and(|v| v == 0.0);
        if !zero {
            self.literals.push((number, form.clone()));
        }
        form
    }

    fn dimensionless(&mut self, item: usize, what: &str, arg: &'g Expr, form: Form) {
        let kind = RuleKind::Dimensionless {
            what: what.to_string(),
            arg,
        };
        self.push(item, false, form, Form::known(Dim::NONE), arg.span, kind);
    }

    fn binary(&mut self, item: usize, e: &'g Expr, op: BinaryOp, a: &'g Expr, b: &'g Expr) -> Form {
        let fa = self.dim(item, a);
        let fb = self.dim(item, b);
        let sides = || format!("the two sides of `{}`", op.symbol());
        let result = match op {
            BinaryOp::Add | BinaryOp::Sub => Some(self.same(item, &sides(), a, fa, b, fb)),
            BinaryOp::Mul => fa.mul(&fb),
            BinaryOp::Div => fa.div(&fb),
            BinaryOp::Pow => return self.raised(item, e, a, fa, b, fb),
            BinaryOp::Lt
            | BinaryOp::Le
            | BinaryOp::Gt
            | BinaryOp::Ge
            | BinaryOp::Eq
            | BinaryOp::Ne => {
                self.same(item, &sides(), a, fa, b, fb);
                Some(Form::known(Dim::NONE))
            }
            BinaryOp::And | BinaryOp::Or => Some(Form::known(Dim::NONE)),
        };
        result.unwrap_or_else(|| self.too_complex(e))
    }

    fn raised(
        &mut self,
        item: usize,
        e: &'g Expr,
        a: &'g Expr,
        fa: Form,
        b: &'g Expr,
        fb: Form,
    ) -> Form {
        self.dimensionless(item, "an exponent", b, fb);
        let exponent = b
            .is_numbers_only()
            .then(|| eval_constant(b, &[]).ok())
            .flatten()
            .and_then(|k| Q::from_f64(k, MAX_EXPONENT_DEN));
        if let Some(k) = exponent {
            return fa.pow(k).unwrap_or_else(|| self.too_complex(e));
        }
        let kind = RuleKind::PowerBase {
            base: a,
            exponent: b,
        };
        self.push(item, false, fa, Form::known(Dim::NONE), a.span, kind);
        Form::known(Dim::NONE)
    }

    fn call(&mut self, item: usize, e: &'g Expr, builtin: Builtin, args: &'g [Expr]) -> Form {
        let forms: Vec<Form> = args.iter().map(|a| self.dim(item, a)).collect();
        let none = Form::known(Dim::NONE);
        let name = builtin.name();
        let pair = |i: usize, j: usize| (&args[i], forms[i].clone(), &args[j], forms[j].clone());
        match builtin {
            Builtin::Sqrt => forms[0].pow(Q::HALF).unwrap_or_else(|| self.too_complex(e)),
            Builtin::Abs => forms[0].clone(),
            Builtin::Sign => none,
            Builtin::Min | Builtin::Max | Builtin::Atan2 => {
                let (a, fa, b, fb) = pair(0, 1);
                let x = self.same(
                    item,
                    &format!("the two arguments of `{name}`"),
                    a,
                    fa,
                    b,
                    fb,
                );
                if builtin == Builtin::Atan2 {
                    none
                } else {
                    x
                }
            }
            Builtin::Exp
            | Builtin::Ln
            | Builtin::Log10
            | Builtin::Sin
            | Builtin::Cos
            | Builtin::Tan
            | Builtin::Atan
            | Builtin::Tanh => {
                self.dimensionless(item, &format!("`{name}`"), &args[0], forms[0].clone());
                none
            }
            Builtin::Step | Builtin::Ramp => {
                // Switching times are times; written as numbers alone, they are seconds.
                for (a, fa) in args.iter().zip(&forms) {
                    if !a.is_numbers_only() {
                        let kind = RuleKind::Same {
                            what: format!("the time `t` and the argument of `{name}`"),
                            a: e,
                            b: a,
                        };
                        self.push(
                            item,
                            false,
                            Form::known(Dim::TIME),
                            fa.clone(),
                            a.span,
                            kind,
                        );
                    }
                }
                if builtin == Builtin::Ramp && args.len() == 1 {
                    Form::known(Dim::TIME)
                } else {
                    none
                }
            }
            Builtin::Ssqrt => {
                let (a, fa, b, fb) = pair(0, 1);
                let x = self.same(item, "the two arguments of `ssqrt`", a, fa, b, fb);
                x.pow(Q::HALF).unwrap_or_else(|| self.too_complex(e))
            }
            Builtin::Stribeck => {
                let (v, fv, vs, fvs) = pair(0, 3);
                self.same(
                    item,
                    "the speed `v` and the Stribeck speed `vs` of `stribeck`",
                    v,
                    fv.clone(),
                    vs,
                    fvs,
                );
                let (_, _, eps, feps) = pair(0, 4);
                self.same(
                    item,
                    "the speed `v` and the band `v_eps` of `stribeck`",
                    v,
                    fv,
                    eps,
                    feps,
                );
                let (fc, ffc, fs, ffs) = pair(1, 2);
                self.same(
                    item,
                    "the two friction forces `Fc` and `Fs` of `stribeck`",
                    fc,
                    ffc,
                    fs,
                    ffs,
                )
            }
        }
    }

    /// Reports an expression whose exponents overflow; gives an unknown.
    fn too_complex(&mut self, e: &Expr) -> Form {
        self.errors.push(
            Diagnostic::error(
                codes::POWER_EXPONENT,
                "the dimension of this expression is too complex to follow",
            )
            .with_primary(e.span, "its exponents overflow")
            .with_note("bgc follows exponents as fractions of 64-bit integers"),
        );
        self.fresh("a value in error".to_string())
    }
}
