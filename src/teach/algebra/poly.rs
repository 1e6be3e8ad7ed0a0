//! Monomials (products of atoms with integer exponents) and polynomials
//! (sums of monomials with their coefficients): products, sums, powers,
//! the content of a sum and exact multivariate division. A sum that
//! cancels to within 1e-12 of its terms is zero.

use super::{Atom, MAX_TERMS};
use std::cmp::Ordering;

/// A product of atoms with integer exponents, sorted by atom, no zero
/// exponent.
pub(super) type Monomial = Vec<(Atom, i32)>;

/// A sum of monomials with their coefficients, sorted by monomial, without
/// zero coefficients.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Poly(pub(super) Vec<(Monomial, f64)>);

pub(super) fn mono_mul(a: &Monomial, b: &Monomial, sign: i32) -> Monomial {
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
pub(super) fn lex(a: &Monomial, b: &Monomial) -> Ordering {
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

pub(super) fn degree(m: &Monomial) -> i32 {
    m.iter().map(|(_, e)| e).sum()
}

impl Poly {
    pub(super) fn zero() -> Poly {
        Poly(Vec::new())
    }

    pub(super) fn constant(c: f64) -> Poly {
        if c == 0.0 {
            Poly::zero()
        } else {
            Poly(vec![(Vec::new(), c)])
        }
    }

    pub(super) fn atom(a: Atom) -> Poly {
        Poly(vec![(vec![(a, 1)], 1.0)])
    }

    pub(super) fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    /// The single term, when there is one.
    pub(super) fn single(&self) -> Option<&(Monomial, f64)> {
        match &self.0[..] {
            [t] => Some(t),
            _ => None,
        }
    }

    pub(super) fn is_one(&self) -> bool {
        matches!(self.single(), Some((m, c)) if m.is_empty() && *c == 1.0)
    }

    /// `self + k * other`; a coefficient that cancels to 1e-12 of what was
    /// added is zero.
    pub(super) fn add_scaled(&self, other: &Poly, k: f64) -> Option<Poly> {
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

    pub(super) fn mul_term(&self, m: &Monomial, c: f64) -> Poly {
        let mut out: Vec<(Monomial, f64)> = self
            .0
            .iter()
            .map(|(n, d)| (mono_mul(n, m, 1), d * c))
            .collect();
        out.sort_by(|x, y| x.0.cmp(&y.0));
        Poly(out)
    }

    pub(super) fn mul(&self, other: &Poly) -> Option<Poly> {
        if self.0.len() * other.0.len() > MAX_TERMS * MAX_TERMS {
            return None;
        }
        let mut out = Poly::zero();
        for (m, c) in &other.0 {
            out = out.add_scaled(&self.mul_term(m, *c), 1.0)?;
        }
        Some(out)
    }

    pub(super) fn pow(&self, k: u32) -> Option<Poly> {
        let mut out = Poly::constant(1.0);
        for _ in 0..k {
            out = out.mul(self)?;
        }
        Some(out)
    }

    /// The lowest exponent of each atom over the terms: the monomial that
    /// divides every term.
    pub(super) fn monomial_content(&self) -> Monomial {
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
    pub(super) fn leading(&self) -> Option<&(Monomial, f64)> {
        self.0.iter().max_by(|x, y| lex(&x.0, &y.0))
    }

    /// `self = unit * primitive`: `unit` one term (the monomial content and
    /// a number), `primitive` with no monomial factor, a positive leading
    /// coefficient and, when its coefficients are whole, no common divisor.
    pub(super) fn split_unit(&self) -> ((Monomial, f64), Poly) {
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
    pub(super) fn divide(&self, divisor: &Poly) -> Option<Poly> {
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
    pub(super) fn has(&self, atom: Atom) -> bool {
        self.0.iter().any(|(m, _)| m.iter().any(|x| x.0 == atom))
    }
}

pub(super) fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}
