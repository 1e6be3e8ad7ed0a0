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

use super::term::Term;
use crate::equations::ir::{Fn1, Ir, NodeId, Op};
use std::cmp::Ordering;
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

/// A product of atoms with integer exponents, sorted by atom, no zero
/// exponent.
type Monomial = Vec<(Atom, i32)>;

/// A sum of monomials with their coefficients, sorted by monomial, without
/// zero coefficients.
#[derive(Debug, Clone, PartialEq)]
struct Poly(Vec<(Monomial, f64)>);

/// `num / (f1^k1 * f2^k2 * ...)`, each factor a primitive sum of at least
/// two terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Ratio {
    num: Poly,
    den: Vec<(Poly, u32)>,
}

fn mono_mul(a: &Monomial, b: &Monomial, sign: i32) -> Monomial {
    let mut out: Monomial = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let next = match (a.get(i), b.get(j)) {
            (Some(x), Some(y)) if x.0 == y.0 => {
                i += 1;
                j += 1;
                (x.0, x.1 + sign * y.1)
            }
            (Some(x), Some(y)) if x.0 < y.0 => {
                i += 1;
                *x
            }
            (Some(x), None) => {
                i += 1;
                *x
            }
            (_, Some(y)) => {
                j += 1;
                (y.0, sign * y.1)
            }
            (None, None) => break,
        };
        if next.1 != 0 {
            out.push(next);
        }
    }
    out
}

/// Lexicographic order on exponents: the monomial order of division.
fn lex(a: &Monomial, b: &Monomial) -> Ordering {
    let (mut i, mut j) = (0, 0);
    loop {
        match (a.get(i), b.get(j)) {
            (None, None) => return Ordering::Equal,
            (Some(x), Some(y)) if x.0 == y.0 => {
                if x.1 != y.1 {
                    return x.1.cmp(&y.1);
                }
                i += 1;
                j += 1;
            }
            (Some(x), Some(y)) if x.0 < y.0 => return x.1.cmp(&0),
            (Some(x), None) => return x.1.cmp(&0),
            (_, Some(y)) => return 0.cmp(&y.1),
        }
    }
}

fn degree(m: &Monomial) -> i32 {
    m.iter().map(|(_, e)| e).sum()
}

impl Poly {
    fn zero() -> Poly {
        Poly(Vec::new())
    }

    fn constant(c: f64) -> Poly {
        if c == 0.0 {
            Poly::zero()
        } else {
            Poly(vec![(Vec::new(), c)])
        }
    }

    fn atom(a: Atom) -> Poly {
        Poly(vec![(vec![(a, 1)], 1.0)])
    }

    fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    /// The single term, when there is one.
    fn single(&self) -> Option<&(Monomial, f64)> {
        match &self.0[..] {
            [t] => Some(t),
            _ => None,
        }
    }

    fn is_one(&self) -> bool {
        matches!(self.single(), Some((m, c)) if m.is_empty() && *c == 1.0)
    }

    /// `self + k * other`; a coefficient that cancels to 1e-12 of what was
    /// added is zero.
    fn add_scaled(&self, other: &Poly, k: f64) -> Option<Poly> {
        let mut out = Vec::with_capacity(self.0.len() + other.0.len());
        let (a, b) = (&self.0, &other.0);
        let (mut i, mut j) = (0, 0);
        while i < a.len() || j < b.len() {
            let order = match (a.get(i), b.get(j)) {
                (Some(x), Some(y)) => x.0.cmp(&y.0),
                (Some(_), None) => Ordering::Less,
                _ => Ordering::Greater,
            };
            match order {
                Ordering::Less => {
                    out.push(a[i].clone());
                    i += 1;
                }
                Ordering::Greater => {
                    out.push((b[j].0.clone(), k * b[j].1));
                    j += 1;
                }
                Ordering::Equal => {
                    let (x, y) = (a[i].1, k * b[j].1);
                    let sum = x + y;
                    if sum.abs() > 1e-12 * x.abs().max(y.abs()) {
                        out.push((a[i].0.clone(), sum));
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        (out.len() <= MAX_TERMS).then_some(Poly(out))
    }

    fn mul_term(&self, m: &Monomial, c: f64) -> Poly {
        let mut out: Vec<(Monomial, f64)> = self
            .0
            .iter()
            .map(|(n, d)| (mono_mul(n, m, 1), d * c))
            .collect();
        out.sort_by(|x, y| x.0.cmp(&y.0));
        Poly(out)
    }

    fn mul(&self, other: &Poly) -> Option<Poly> {
        if self.0.len() * other.0.len() > MAX_TERMS * MAX_TERMS {
            return None;
        }
        let mut out = Poly::zero();
        for (m, c) in &other.0 {
            out = out.add_scaled(&self.mul_term(m, *c), 1.0)?;
        }
        Some(out)
    }

    fn pow(&self, k: u32) -> Option<Poly> {
        let mut out = Poly::constant(1.0);
        for _ in 0..k {
            out = out.mul(self)?;
        }
        Some(out)
    }

    /// The lowest exponent of each atom over the terms: the monomial that
    /// divides every term.
    fn monomial_content(&self) -> Monomial {
        let mut atoms: Vec<Atom> = self
            .0
            .iter()
            .flat_map(|(m, _)| m.iter().map(|a| a.0))
            .collect();
        atoms.sort();
        atoms.dedup();
        atoms
            .into_iter()
            .map(|a| {
                let exp = |m: &Monomial| m.iter().find(|x| x.0 == a).map_or(0, |x| x.1);
                (a, self.0.iter().map(|(m, _)| exp(m)).min().unwrap_or(0))
            })
            .filter(|x| x.1 != 0)
            .collect()
    }

    /// The term that leads in the lexicographic order.
    fn leading(&self) -> Option<&(Monomial, f64)> {
        self.0.iter().max_by(|x, y| lex(&x.0, &y.0))
    }

    /// `self = unit * primitive`: `unit` one term (the monomial content and
    /// a number), `primitive` with no monomial factor, a positive leading
    /// coefficient and, when its coefficients are whole, no common divisor.
    fn split_unit(&self) -> ((Monomial, f64), Poly) {
        let content = self.monomial_content();
        let inverse: Monomial = content.iter().map(|&(a, e)| (a, -e)).collect();
        let reduced = self.mul_term(&inverse, 1.0);
        let lead = reduced.leading().map_or(1.0, |t| t.1);
        let whole = reduced
            .0
            .iter()
            .all(|(_, c)| c.abs() < 1e15 && (c - c.round()).abs() < 1e-9 * c.abs().max(1.0));
        let mut scale = lead;
        if whole {
            let g = reduced
                .0
                .iter()
                .fold(0u64, |g, (_, c)| gcd(g, c.round().abs() as u64));
            if g > 0 {
                scale = (g as f64).copysign(lead);
            }
        }
        let primitive = reduced.mul_term(&Vec::new(), 1.0 / scale);
        ((content, scale), primitive)
    }

    /// `self / divisor` when it divides exactly (both with non-negative
    /// exponents after a shift by monomials), else `None`.
    fn divide(&self, divisor: &Poly) -> Option<Poly> {
        if divisor.0.len() < 2 {
            let (m, c) = divisor.single()?;
            let inverse: Monomial = m.iter().map(|&(a, e)| (a, -e)).collect();
            return Some(self.mul_term(&inverse, 1.0 / c));
        }
        let shift: Monomial = self
            .monomial_content()
            .iter()
            .map(|&(a, e)| (a, -e))
            .collect();
        let mut rest = self.mul_term(&shift, 1.0);
        let dshift: Monomial = divisor
            .monomial_content()
            .iter()
            .map(|&(a, e)| (a, -e))
            .collect();
        let divisor = divisor.mul_term(&dshift, 1.0);
        let (lm, lc) = divisor.leading()?.clone();
        let mut quotient = Poly::zero();
        for _ in 0..4 * MAX_TERMS {
            let Some((m, c)) = rest.leading().cloned() else {
                // quotient * divisor == self * shift / dshift.
                let back = mono_mul(&dshift, &shift, -1);
                return Some(quotient.mul_term(&back, 1.0));
            };
            let m = mono_mul(&m, &lm, -1);
            if m.iter().any(|&(_, e)| e < 0) {
                return None;
            }
            let k = c / lc;
            quotient = quotient.add_scaled(&Poly(vec![(m.clone(), k)]), 1.0)?;
            rest = rest.add_scaled(&divisor.mul_term(&m, k), -1.0)?;
        }
        None
    }

    /// Whether an atom occurs.
    fn has(&self, atom: Atom) -> bool {
        self.0.iter().any(|(m, _)| m.iter().any(|x| x.0 == atom))
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

impl Ratio {
    fn poly(num: Poly) -> Ratio {
        Ratio {
            num,
            den: Vec::new(),
        }
    }

    pub fn constant(c: f64) -> Ratio {
        Ratio::poly(Poly::constant(c))
    }

    pub fn atom(a: Atom) -> Ratio {
        Ratio::poly(Poly::atom(a))
    }

    fn expanded_den(&self) -> Option<Poly> {
        let mut out = Poly::constant(1.0);
        for (f, k) in &self.den {
            out = out.mul(&f.pow(*k)?)?;
        }
        Some(out)
    }

    /// Cancels the factors that divide the numerator.
    fn cancel(mut self) -> Ratio {
        if self.num.is_zero() {
            self.den.clear();
            return self;
        }
        for (f, k) in &mut self.den {
            while *k > 0 {
                match self.num.divide(f) {
                    Some(q) => {
                        self.num = q;
                        *k -= 1;
                    }
                    None => break,
                }
            }
        }
        self.den.retain(|(_, k)| *k > 0);
        self
    }

    fn exponent_of(&self, f: &Poly) -> u32 {
        self.den.iter().find(|(g, _)| g == f).map_or(0, |x| x.1)
    }

    pub fn add(&self, other: &Ratio, k: f64) -> Option<Ratio> {
        let mut den = self.den.clone();
        for (f, e) in &other.den {
            match den.iter_mut().find(|(g, _)| g == f) {
                Some((_, d)) => *d = (*d).max(*e),
                None => den.push((f.clone(), *e)),
            }
        }
        let lift = |r: &Ratio| -> Option<Poly> {
            let mut num = r.num.clone();
            for (f, e) in &den {
                num = num.mul(&f.pow(e - r.exponent_of(f))?)?;
            }
            Some(num)
        };
        let num = lift(self)?.add_scaled(&lift(other)?, k)?;
        Some(Ratio { num, den }.cancel())
    }

    pub fn mul(&self, other: &Ratio) -> Option<Ratio> {
        let mut den = self.den.clone();
        for (f, e) in &other.den {
            match den.iter_mut().find(|(g, _)| g == f) {
                Some((_, d)) => *d += e,
                None => den.push((f.clone(), *e)),
            }
        }
        let num = self.num.mul(&other.num)?;
        Some(Ratio { num, den }.cancel())
    }

    pub fn inverse(&self) -> Option<Ratio> {
        if self.num.is_zero() {
            return None;
        }
        let ((content, scale), primitive) = self.num.split_unit();
        let inverse: Monomial = content.iter().map(|&(a, e)| (a, -e)).collect();
        let num = self.expanded_den()?.mul_term(&inverse, 1.0 / scale);
        let den = if primitive.is_one() {
            Vec::new()
        } else {
            vec![(primitive, 1)]
        };
        Some(Ratio { num, den }.cancel())
    }

    pub fn div(&self, other: &Ratio) -> Option<Ratio> {
        self.mul(&other.inverse()?)
    }

    pub fn pow(&self, k: i32) -> Option<Ratio> {
        let mut out = Ratio::constant(1.0);
        for _ in 0..k.unsigned_abs() {
            out = out.mul(self)?;
        }
        if k < 0 {
            out.inverse()
        } else {
            Some(out)
        }
    }

    /// The atoms that occur.
    pub fn atoms(&self) -> Vec<Atom> {
        let mut atoms: Vec<Atom> = std::iter::once(&self.num)
            .chain(self.den.iter().map(|(f, _)| f))
            .flat_map(|p| p.0.iter().flat_map(|(m, _)| m.iter().map(|x| x.0)))
            .collect();
        atoms.sort();
        atoms.dedup();
        atoms
    }

    /// For `self = 0` linear in `atom` (`a*atom + b = 0`, with `a` and `b`
    /// free of it): the solution `-b/a`. `None` when it is not linear.
    pub fn solve_for(&self, atom: Atom) -> Option<Ratio> {
        if self.den.iter().any(|(f, _)| f.has(atom)) {
            return None;
        }
        let (mut a, mut b) = (Poly::zero(), Poly::zero());
        for (m, c) in &self.num.0 {
            let exp = m.iter().find(|x| x.0 == atom).map_or(0, |x| x.1);
            let rest: Monomial = m.iter().copied().filter(|x| x.0 != atom).collect();
            let term = Poly(vec![(rest, *c)]);
            match exp {
                0 => b = b.add_scaled(&term, 1.0)?,
                1 => a = a.add_scaled(&term, 1.0)?,
                _ => return None,
            }
        }
        if a.is_zero() {
            return None;
        }
        Ratio::poly(b).div(&Ratio::poly(a)).map(|r| r.scaled(-1.0))
    }

    fn scaled(mut self, k: f64) -> Ratio {
        self.num = self.num.mul_term(&Vec::new(), k);
        self
    }

    /// The ratio as a term: the numerator's terms by decreasing degree,
    /// over the monomials that carry negative exponents times the factors.
    pub fn term(&self, atom: &mut dyn FnMut(Atom) -> Term) -> Term {
        // Clear negative exponents: multiply above and below by `lift`.
        let lift: Monomial = self
            .num
            .monomial_content()
            .into_iter()
            .filter(|x| x.1 < 0)
            .map(|(a, e)| (a, -e))
            .collect();
        // Fractions of a small whole number go below too: `b/(2*(a + b))`.
        let whole = |k: f64| {
            self.num
                .0
                .iter()
                .all(|(_, c)| ((c * k) - (c * k).round()).abs() < 1e-9 * (c * k).abs().max(1.0))
        };
        let below = (1..=100).map(f64::from).find(|&k| whole(k)).unwrap_or(1.0);
        let num = self.num.mul_term(&lift, below);
        let mut terms = num.0.clone();
        terms.sort_by(|x, y| degree(&y.0).cmp(&degree(&x.0)).then(lex(&y.0, &x.0)));
        // A numerator whose terms are all negative is written `-(...)`.
        let negative = !terms.is_empty() && terms.iter().all(|t| t.1 < 0.0);
        let mut top: Option<Term> = None;
        for (m, c) in &terms {
            let c = if negative { -c } else { *c };
            let t = monomial_term(m, c.abs(), atom);
            top = Some(match (top, c < 0.0) {
                (None, false) => t,
                (None, true) => Term::neg(t),
                (Some(s), false) => Term::add(s, t),
                (Some(s), true) => Term::sub(s, t),
            });
        }
        let mut top = top.unwrap_or(Term::num(0.0));
        // A monomial common to the terms of a sum is written in front:
        // `J2*(N^2*J1*T - b2*p)`.
        let common = num.monomial_content();
        if terms.len() > 1 && !common.is_empty() {
            let inverse: Monomial = common.iter().map(|&(a, e)| (a, -e)).collect();
            let rest = Ratio::poly(num.mul_term(&inverse, if negative { -1.0 } else { 1.0 }));
            top = Term::mul(monomial_term(&common, 1.0, atom), rest.term(atom));
        }
        let mut bottom: Option<Term> =
            (!lift.is_empty() || below != 1.0).then(|| monomial_term(&lift, below, atom));
        for (f, k) in &self.den {
            let ratio = Ratio::poly(f.clone());
            let mut t = ratio.term(atom);
            if *k > 1 {
                t = Term::pow(t, Term::num(f64::from(*k)));
            }
            bottom = Some(match bottom {
                None => t,
                Some(b) => Term::mul(b, t),
            });
        }
        let whole = match bottom {
            None => top,
            Some(b) => Term::div(top, b),
        };
        if negative {
            Term::neg(whole)
        } else {
            whole
        }
    }
}

impl Ratio {
    /// The ratio as a sum over its variables, each with its coefficient
    /// simplified on its own (`a*x + b*y`, the way `x' = A x + B u` reads):
    /// the numerator's terms are grouped by their part in the atoms for
    /// which `variable` holds, the rest of each group over the denominator
    /// is one coefficient. Terms without a variable come first.
    pub fn collected(
        &self,
        variable: &dyn Fn(Atom) -> bool,
        atom: &mut dyn FnMut(Atom) -> Term,
    ) -> Term {
        let mut groups: Vec<(Monomial, Poly)> = Vec::new();
        for (m, c) in &self.num.0 {
            let (vars, coef): (Monomial, Monomial) = m.iter().partition(|x| variable(x.0));
            let term = Poly(vec![(coef, *c)]);
            match groups.iter_mut().find(|g| g.0 == vars) {
                Some(g) => match g.1.add_scaled(&term, 1.0) {
                    Some(sum) => g.1 = sum,
                    None => return self.term(atom),
                },
                None => groups.push((vars, term)),
            }
        }
        if groups.len() < 2 {
            return self.term(atom);
        }
        groups.sort_by(|x, y| degree(&x.0).cmp(&degree(&y.0)).then(x.0.cmp(&y.0)));
        let mut total: Option<Term> = None;
        for (vars, coef) in groups {
            let coef = Ratio {
                num: coef,
                den: self.den.clone(),
            }
            .cancel();
            let (negative, magnitude) = match coef.term(atom) {
                Term::Neg(t) => (true, *t),
                t => (false, t),
            };
            let t = if vars.is_empty() {
                magnitude
            } else {
                Term::mul(magnitude, monomial_term(&vars, 1.0, atom))
            };
            total = Some(match (total, negative) {
                (None, false) => t,
                (None, true) => Term::neg(t),
                (Some(s), false) => Term::add(s, t),
                (Some(s), true) => Term::sub(s, t),
            });
        }
        total.unwrap_or(Term::num(0.0))
    }
}

fn monomial_term(m: &Monomial, c: f64, atom: &mut dyn FnMut(Atom) -> Term) -> Term {
    let mut above: Option<Term> = (c != 1.0 || m.is_empty()).then(|| Term::num(c));
    let mut below: Option<Term> = None;
    for &(a, e) in m {
        let base = atom(a);
        let t = if e.abs() == 1 {
            base
        } else {
            Term::pow(base, Term::num(f64::from(e.abs())))
        };
        let side = if e > 0 { &mut above } else { &mut below };
        *side = Some(match side.take() {
            None => t,
            Some(s) => Term::mul(s, t),
        });
    }
    let above = above.unwrap_or(Term::num(1.0));
    match below {
        None => above,
        Some(b) => Term::div(above, b),
    }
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
