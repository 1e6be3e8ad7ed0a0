//! Conversion factors to SI, kept exact where they can be.
//!
//! A [`Scale`] is the factor a value in a unit is multiplied by to be in
//! SI. Most factors are rationals times a power of pi (`mm` is 1/1000, `deg`
//! pi/180, `psi` 0.45359237 * 9.80665 / 0.0254^2), and they are applied as a
//! multiplication by the numerator and a division by the denominator, so
//! that `2.5 [mm]` is the float nearest to 0.0025, exactly the `2.5e-3` an
//! author would have written in SI. Factors that are not rational (a
//! fractional power of a scaled unit) fall back to a float.

use super::rational::Q;

/// A factor to SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// `num/den * pi^pi`, reduced, `den > 0`.
    Exact {
        /// The numerator.
        num: i128,
        /// The denominator, positive.
        den: i128,
        /// The power of pi.
        pi: i32,
    },
    /// A factor that is not a rational times a power of pi.
    Float(f64),
}

/// One arithmetic step of a conversion, applied in order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// Adds the value.
    Add(f64),
    /// Subtracts the value.
    Sub(f64),
    /// Multiplies by the value.
    Mul(f64),
    /// Divides by the value.
    Div(f64),
}

impl Step {
    /// Applies the step to a number.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Step::Add(c) => x + c,
            Step::Sub(c) => x - c,
            Step::Mul(c) => x * c,
            Step::Div(c) => x / c,
        }
    }
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a.max(1)
}

impl Scale {
    /// The factor 1.
    pub const ONE: Scale = Scale::Exact {
        num: 1,
        den: 1,
        pi: 0,
    };

    /// `num/den` (not reduced; used for the table's constants).
    pub const fn ratio(num: i128, den: i128) -> Scale {
        Scale::Exact { num, den, pi: 0 }
    }

    /// `num/den * pi`.
    pub const fn pi_ratio(num: i128, den: i128) -> Scale {
        Scale::Exact { num, den, pi: 1 }
    }

    /// The factor as a float.
    pub fn value(self) -> f64 {
        match self {
            Scale::Exact { num, den, pi } => {
                num as f64 / den as f64 * std::f64::consts::PI.powi(pi)
            }
            Scale::Float(f) => f,
        }
    }

    /// Whether the factor is exactly 1.
    pub fn is_one(self) -> bool {
        match self {
            Scale::Exact { num, den, pi } => num == den && pi == 0,
            Scale::Float(f) => f == 1.0,
        }
    }

    fn exact(num: Option<i128>, den: Option<i128>, pi: Option<i32>, fallback: f64) -> Scale {
        match (num, den, pi) {
            (Some(num), Some(den), Some(pi)) if den != 0 => {
                let g = gcd(num, den);
                let (num, den) = if den < 0 {
                    (-num / g, -den / g)
                } else {
                    (num / g, den / g)
                };
                Scale::Exact { num, den, pi }
            }
            _ => Scale::Float(fallback),
        }
    }

    /// The product of two factors.
    pub fn times(self, o: Scale) -> Scale {
        let fallback = self.value() * o.value();
        match (self, o) {
            (
                Scale::Exact { num, den, pi },
                Scale::Exact {
                    num: n2,
                    den: d2,
                    pi: p2,
                },
            ) => {
                // Cross-reduce first to keep the numbers small.
                let g1 = gcd(num, d2);
                let g2 = gcd(n2, den);
                Scale::exact(
                    (num / g1).checked_mul(n2 / g2),
                    (den / g2).checked_mul(d2 / g1),
                    pi.checked_add(p2),
                    fallback,
                )
            }
            _ => Scale::Float(fallback),
        }
    }

    /// The reciprocal.
    pub fn recip(self) -> Scale {
        match self {
            Scale::Exact { num, den, pi } => {
                Scale::exact(Some(den), Some(num), pi.checked_neg(), 1.0 / self.value())
            }
            Scale::Float(f) => Scale::Float(1.0 / f),
        }
    }

    /// The factor to the power `k`: exact for integer powers.
    pub fn pow(self, k: Q) -> Scale {
        let fallback = self.value().powf(k.to_f64());
        if !k.is_integer() {
            return if self.is_one() {
                Scale::ONE
            } else {
                Scale::Float(fallback)
            };
        }
        let (base, n) = if k.num() < 0 {
            (self.recip(), k.num().unsigned_abs())
        } else {
            (self, k.num().unsigned_abs())
        };
        let mut out = Scale::ONE;
        for _ in 0..n.min(64) {
            out = out.times(base);
        }
        if n > 64 {
            Scale::Float(fallback)
        } else {
            out
        }
    }

    /// The steps that take a value in the unit to SI: a multiplication by
    /// pi, by the numerator, a division by the denominator (those that are
    /// not 1), so that `69 [deg]` is computed as `69*pi/180`.
    pub fn to_si_steps(self) -> Vec<Step> {
        use std::f64::consts::PI;
        match self {
            Scale::Exact { num, den, pi } => {
                let mut steps = Vec::new();
                if pi > 0 {
                    steps.push(Step::Mul(PI.powi(pi)));
                }
                if num != 1 {
                    steps.push(Step::Mul(num as f64));
                }
                if den != 1 {
                    steps.push(Step::Div(den as f64));
                }
                if pi < 0 {
                    steps.push(Step::Div(PI.powi(-pi)));
                }
                steps
            }
            Scale::Float(1.0) => Vec::new(),
            Scale::Float(f) => vec![Step::Mul(f)],
        }
    }

    /// The steps that take an SI value to the unit: the inverse of
    /// [`Scale::to_si_steps`], in reverse order.
    pub fn from_si_steps(self) -> Vec<Step> {
        self.to_si_steps()
            .into_iter()
            .rev()
            .map(|s| match s {
                Step::Mul(c) => Step::Div(c),
                Step::Div(c) => Step::Mul(c),
                Step::Add(c) => Step::Sub(c),
                Step::Sub(c) => Step::Add(c),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn to_si(s: Scale, x: f64) -> f64 {
        s.to_si_steps().into_iter().fold(x, |v, st| st.apply(v))
    }

    #[test]
    fn exact_products() {
        let milli = Scale::ratio(1, 1000);
        let kilo = Scale::ratio(1000, 1);
        assert!(milli.times(kilo).is_one());
        assert_eq!(milli.pow(Q::int(3)), Scale::ratio(1, 1_000_000_000));
        assert_eq!(to_si(milli, 2.5), 2.5e-3);
        assert_eq!(
            to_si(Scale::pi_ratio(1, 180), 69.0),
            69.0 * std::f64::consts::PI / 180.0
        );
    }

    #[test]
    fn fractional_powers_of_scaled_units_are_floats() {
        let milli = Scale::ratio(1, 1000);
        assert!(matches!(milli.pow(Q::HALF), Scale::Float(_)));
        assert!(Scale::ONE.pow(Q::HALF).is_one());
    }
}
