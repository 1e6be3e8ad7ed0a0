//! Rational functions of a model's symbols, to print derived expressions
//! the way a textbook does: `1 - C2/(C1*(1 + C2/C1))` is `C1/(C1 + C2)`.
//!
//! An IR node that is built from its leaves (parameters, states, loop
//! unknowns, time) by `+ - * /` and integer powers is a [`Ratio`]: an
//! expanded numerator over a product of factors. Anything else (`sqrt`,
//! `step`, `sign`, ...) is an opaque [`Atom`], kept whole. Monomials may
//! have negative exponents (`C2/C1` is one monomial); a factor of a
//! denominator is a sum, made primitive (no monomial and no numeric factor
//! of its own) so that equal sums compare equal. Sums are brought to a
//! common denominator (the least common multiple of the factors), and a
//! factor that divides the numerator exactly is cancelled (multivariate
//! division). Coefficients are floating-point numbers; a sum that cancels
//! to within 1e-12 of its terms is zero.
//!
//! Everything here is exact rewriting: the result equals the input for
//! every value of the symbols where both are defined (`tests/teach.rs`
//! evaluates each printed form against the compiled model). What grows
//! past [`MAX_TERMS`] terms is given up (`None`), and the caller prints the
//! expression as derived.
//!
//! Its parts: `poly.rs` monomials and polynomials (products, sums,
//! multivariate division); `ratio.rs` the [`Ratio`] built on them and its
//! printing as a `Term`; this file the [`Atom`]s and the [`Algebra`]
//! that turns IR nodes into ratios.

mod poly;
mod ratio;

pub use ratio::Ratio;

use crate::equations::ir::{Fn1, Ir, NodeId, Op};
use std::collections::HashMap;

/// The most terms a numerator or a factor may have.
pub const MAX_TERMS: usize = 48;

/// A symbol of the algebra: an IR leaf or an opaque subexpression. Atoms
/// are ordered parameters first (in declaration order), then states, loop
/// unknowns, time and opaque subexpressions: the order of the factors of a
/// product as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Atom {
    rank: (u8, u32),
    pub node: NodeId,
}

/// IR nodes as ratios, memoised; loop unknowns with a known solution are
/// replaced by it.
pub struct Algebra<'a> {
    ir: &'a Ir,
    /// Solutions of loop unknowns, by tear index.
    pub solved: HashMap<u32, Ratio>,
    memo: HashMap<NodeId, Option<Ratio>>,
}

impl<'a> Algebra<'a> {
    pub fn new(ir: &'a Ir) -> Algebra<'a> {
        Algebra {
            ir,
            solved: HashMap::new(),
            memo: HashMap::new(),
        }
    }

    /// The atom of a node.
    pub fn atom(&self, node: NodeId) -> Atom {
        let rank = match self.ir.op(node) {
            Op::Param(p) => (0, p),
            Op::State(s) => (1, s),
            Op::Tear(k) => (2, k),
            Op::Time => (3, 0),
            _ => (4, node.0),
        };
        Atom { rank, node }
    }

    /// The ratio of a node, or `None` when it grows too large.
    pub fn ratio(&mut self, id: NodeId) -> Option<Ratio> {
        if let Some(done) = self.memo.get(&id) {
            return done.clone();
        }
        let result = crate::stack::guard(|| self.compute(id));
        self.memo.insert(id, result.clone());
        result
    }

    fn compute(&mut self, id: NodeId) -> Option<Ratio> {
        Some(match self.ir.op(id) {
            Op::Const(n) => Ratio::constant(n.get()),
            Op::Tear(k) if self.solved.contains_key(&k) => self.solved[&k].clone(),
            Op::Add(a, b) => self.ratio(a)?.add(&self.ratio(b)?, 1.0)?,
            Op::Sub(a, b) => self.ratio(a)?.add(&self.ratio(b)?, -1.0)?,
            Op::Mul(a, b) => self.ratio(a)?.mul(&self.ratio(b)?)?,
            Op::Div(a, b) => self.ratio(a)?.div(&self.ratio(b)?)?,
            Op::Neg(a) => self.ratio(a)?.scaled(-1.0),
            Op::Pow(a, b) => match self.ir.number(b) {
                Some(k) if k.fract() == 0.0 && k.abs() <= 6.0 => self.ratio(a)?.pow(k as i32)?,
                _ => Ratio::atom(self.atom(id)),
            },
            Op::Call1(Fn1::Finite0, a) => self.ratio(a)?,
            Op::Call1(Fn1::SafeRecip, a) => self.ratio(a)?.inverse()?,
            _ => Ratio::atom(self.atom(id)),
        })
    }

    /// Whether an atom varies in a run: a state, a loop unknown, time, or
    /// a subexpression of them (not a parameter or a constant).
    pub fn is_variable(&self, a: Atom) -> bool {
        !self.ir.node(a.node).flags.constant
    }

    /// Whether a node depends on loop unknown `k` (through any operation).
    pub fn depends_on_tear(&self, node: NodeId, k: u32) -> bool {
        self.depends_on(node, |j| j == k)
    }

    /// Whether a node depends on a loop unknown solved for (one walk, not
    /// one per unknown).
    pub fn depends_on_solved(&self, node: NodeId) -> bool {
        !self.solved.is_empty() && self.depends_on(node, |k| self.solved.contains_key(&k))
    }

    /// Whether a node depends on a loop unknown `k` with `wanted(k)`.
    fn depends_on(&self, node: NodeId, wanted: impl Fn(u32) -> bool) -> bool {
        let mut stack = vec![node];
        let mut seen = std::collections::HashSet::new();
        while let Some(n) = stack.pop() {
            if !seen.insert(n) {
                continue;
            }
            let op = self.ir.op(n);
            if let Op::Tear(k) = op {
                if wanted(k) {
                    return true;
                }
            }
            stack.extend(op.args());
        }
        false
    }

    /// Solves `residual = 0` for loop unknown `k`, when it is linear in it
    /// (and no opaque subexpression hides it); records the solution.
    pub fn solve_tear(&mut self, k: u32, tear: NodeId, residual: NodeId) -> Option<Ratio> {
        let r = self.ratio(residual)?;
        let z = self.atom(tear);
        let hidden = r
            .atoms()
            .into_iter()
            .any(|a| a != z && self.depends_on_tear(a.node, k));
        if hidden {
            return None;
        }
        let solution = r.solve_for(z)?;
        self.solved.insert(k, solution.clone());
        // What was computed with the unknown as a symbol is stale.
        self.memo.clear();
        Some(solution)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::teach::names;
    use crate::teach::term::Term;

    /// An IR with parameters `C1`, `C2`, and a printer naming them.
    fn params(names_: &[&str]) -> (Ir, Vec<NodeId>) {
        let mut ir = Ir::default();
        let ids = (0..names_.len()).map(|p| ir.param(p)).collect();
        (ir, ids)
    }

    fn text(ir: &Ir, r: &Ratio, names_: &[&str]) -> String {
        r.term(&mut |a: Atom| match ir.op(a.node) {
            Op::Param(p) => Term::Sym(names::named(names_[p as usize])),
            _ => Term::Sym(names::named("?")),
        })
        .text()
    }

    #[test]
    fn the_issue_example_reads_like_a_textbook() {
        let n = ["C1", "C2"];
        let (mut ir, p) = params(&n);
        // 1 - C2/(C1*(1 + C2/C1))
        let one = ir.num(1.0);
        let q = ir.div(p[1], p[0]);
        let s = ir.add(one, q);
        let d = ir.mul(p[0], s);
        let f = ir.div(p[1], d);
        let e = ir.sub(one, f);
        let mut alg = Algebra::new(&ir);
        let r = alg.ratio(e).unwrap();
        assert_eq!(text(&ir, &r, &n), "C1/(C1 + C2)");
    }

    #[test]
    fn common_denominators_and_cancelling() {
        let n = ["a", "b"];
        let (mut ir, p) = params(&n);
        let (a, b) = (p[0], p[1]);
        // (a^2 - b^2)/(a - b) = a + b
        let two = ir.num(2.0);
        let a2 = ir.pow(a, two);
        let b2 = ir.pow(b, two);
        let top = ir.sub(a2, b2);
        let bottom = ir.sub(a, b);
        let e = ir.div(top, bottom);
        let mut alg = Algebra::new(&ir);
        assert_eq!(text(&ir, &alg.ratio(e).unwrap(), &n), "a + b");
        // 1/a + 1/b = (a + b)/(a*b)
        let one = ir.num(1.0);
        let ia = ir.div(one, a);
        let ib = ir.div(one, b);
        let e = ir.add(ia, ib);
        let mut alg = Algebra::new(&ir);
        assert_eq!(text(&ir, &alg.ratio(e).unwrap(), &n), "(a + b)/(a*b)");
        // -b/(2*a + 2*b): the numeric factor of the sum goes out.
        let s = ir.add(a, b);
        let s2 = ir.mul(two, s);
        let nb = ir.neg(b);
        let e = ir.div(nb, s2);
        let mut alg = Algebra::new(&ir);
        assert_eq!(text(&ir, &alg.ratio(e).unwrap(), &n), "-b/(2*(a + b))");
    }
}
