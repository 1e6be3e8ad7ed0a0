//! Exact rational numbers for the exponents of dimensions.
//!
//! A dimension's exponents are rationals so that a square root can halve
//! them (`sqrt(Pa)` is `Pa^(1/2)`). Every operation is checked: a result
//! that does not fit an `i64` numerator and denominator gives `None`, which
//! the callers report as a dimension too complex to follow, never a panic.

use std::fmt;

/// A reduced fraction `num/den` with `den > 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Q {
    num: i64,
    den: i64,
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Q {
    /// Zero.
    pub const ZERO: Q = Q { num: 0, den: 1 };
    /// One.
    pub const ONE: Q = Q { num: 1, den: 1 };
    /// One half.
    pub const HALF: Q = Q { num: 1, den: 2 };

    /// The integer `n`.
    pub const fn int(n: i64) -> Q {
        Q { num: n, den: 1 }
    }

    /// `num/den`, reduced; `None` when `den` is zero or the result overflows.
    pub fn new(num: i128, den: i128) -> Option<Q> {
        if den == 0 {
            return None;
        }
        let g = gcd(num, den).max(1);
        let (mut n, mut d) = (num / g, den / g);
        if d < 0 {
            n = n.checked_neg()?;
            d = d.checked_neg()?;
        }
        Some(Q {
            num: i64::try_from(n).ok()?,
            den: i64::try_from(d).ok()?,
        })
    }

    /// The numerator (the sign is here).
    pub fn num(self) -> i64 {
        self.num
    }

    /// The denominator, positive.
    pub fn den(self) -> i64 {
        self.den
    }

    /// Whether it is 0.
    pub fn is_zero(self) -> bool {
        self.num == 0
    }

    /// Whether it is an integer (the denominator is 1).
    pub fn is_integer(self) -> bool {
        self.den == 1
    }

    /// The sum; `None` on overflow.
    pub fn plus(self, o: Q) -> Option<Q> {
        let (a, b, c, d) = (
            self.num as i128,
            self.den as i128,
            o.num as i128,
            o.den as i128,
        );
        Q::new(a.checked_mul(d)?.checked_add(c.checked_mul(b)?)?, b * d)
    }

    /// The difference; `None` on overflow.
    pub fn minus(self, o: Q) -> Option<Q> {
        self.plus(o.negated()?)
    }

    /// The product; `None` on overflow.
    pub fn times(self, o: Q) -> Option<Q> {
        Q::new(
            (self.num as i128).checked_mul(o.num as i128)?,
            (self.den as i128).checked_mul(o.den as i128)?,
        )
    }

    /// The quotient; `None` on overflow or a zero divisor.
    pub fn over(self, o: Q) -> Option<Q> {
        Q::new(
            (self.num as i128).checked_mul(o.den as i128)?,
            (self.den as i128).checked_mul(o.num as i128)?,
        )
    }

    /// The opposite; `None` on overflow.
    pub fn negated(self) -> Option<Q> {
        Some(Q {
            num: self.num.checked_neg()?,
            den: self.den,
        })
    }

    /// The value as a float.
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// The simple fraction a float is exactly, if its denominator is at
    /// most `max_den` (`0.25` is 1/4, `1.5` is 3/2; `0.1` is 1/10 only if
    /// `0.1` is what the float prints as): the exponent literals of a model.
    pub fn from_f64(v: f64, max_den: i64) -> Option<Q> {
        if !v.is_finite() || v.abs() > 1e6 {
            return None;
        }
        for den in 1..=max_den {
            let num = (v * den as f64).round();
            if num / den as f64 == v {
                return Q::new(num as i128, den as i128);
            }
        }
        None
    }
}

impl fmt::Display for Q {
    /// `2`, `-1`, `1/2`, `-3/2`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_is_exact_and_reduced() {
        let third = Q::new(1, 3).unwrap();
        let sixth = Q::new(2, 12).unwrap();
        assert_eq!(sixth, Q::new(1, 6).unwrap());
        assert_eq!(third.plus(sixth).unwrap(), Q::HALF);
        assert_eq!(Q::HALF.times(Q::int(3)).unwrap(), Q::new(3, 2).unwrap());
        assert_eq!(Q::int(1).over(Q::int(-2)).unwrap(), Q::new(-1, 2).unwrap());
        assert_eq!(Q::new(-1, 2).unwrap().to_string(), "-1/2");
    }

    #[test]
    fn overflow_is_none() {
        let big = Q::int(i64::MAX);
        assert!(big.plus(Q::ONE).is_none());
        assert!(big.times(Q::int(2)).is_none());
        assert!(Q::new(1, 0).is_none());
    }

    #[test]
    fn floats_to_simple_fractions() {
        assert_eq!(Q::from_f64(0.25, 100), Q::new(1, 4));
        assert_eq!(Q::from_f64(-1.5, 100), Q::new(-3, 2));
        assert_eq!(Q::from_f64(1.0 / 3.0, 100), Q::new(1, 3));
        assert_eq!(Q::from_f64(std::f64::consts::PI, 100), None);
    }
}
