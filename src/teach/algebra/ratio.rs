//! [`Ratio`]: a polynomial over a product of primitive factors, its
//! arithmetic (common denominators, cancelling), solving for one atom,
//! and its printing as a [`Term`] (whole, or collected by variable).

use super::poly::{degree, lex, Monomial, Poly};
use super::Atom;
use crate::teach::term::Term;

/// `num / (f1^k1 * f2^k2 * ...)`, each factor a primitive sum of at least
/// two terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Ratio {
    num: Poly,
    den: Vec<(Poly, u32)>,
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

    pub(super) fn scaled(mut self, k: f64) -> Ratio {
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
