//! Dimensions: rational exponents over the seven SI base dimensions.
//!
//! A [`Dim`] is what a quantity is made of, `kg^a m^b s^c A^d K^e mol^f
//! cd^g`, without a scale: `Pa`, `bar` and `N/m^2` have one dimension. The
//! plane angle is dimensionless, as in SI (`rad` is 1). Products add
//! exponents, quotients subtract them, powers scale them; every operation
//! is checked (`None` when an exponent overflows).

use super::rational::Q;
use std::fmt;

/// The base dimensions, by the symbol of their SI unit, in display order.
pub const BASE_SYMBOLS: [&str; 7] = ["kg", "m", "s", "A", "K", "mol", "cd"];

/// The number of base dimensions.
pub const N_BASE: usize = 7;

/// An exponent vector over [`BASE_SYMBOLS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Dim(pub [Q; N_BASE]);

impl Default for Dim {
    fn default() -> Dim {
        Dim::NONE
    }
}

impl Dim {
    /// Dimensionless.
    pub const NONE: Dim = Dim([Q::ZERO; N_BASE]);

    /// The base dimension `index` of [`BASE_SYMBOLS`] to the first power.
    pub const fn base(index: usize) -> Dim {
        let mut e = [Q::ZERO; N_BASE];
        e[index] = Q::ONE;
        Dim(e)
    }

    /// A dimension from integer exponents `[kg, m, s, A, K, mol, cd]`.
    pub const fn of(e: [i64; N_BASE]) -> Dim {
        let mut q = [Q::ZERO; N_BASE];
        let mut i = 0;
        while i < N_BASE {
            q[i] = Q::int(e[i]);
            i += 1;
        }
        Dim(q)
    }

    /// Time, s.
    pub const TIME: Dim = Dim::of([0, 0, 1, 0, 0, 0, 0]);
    /// Power, W = kg m^2/s^3.
    pub const POWER: Dim = Dim::of([1, 2, -3, 0, 0, 0, 0]);

    /// Whether this is the dimension of a pure number (every exponent 0).
    pub fn is_none(&self) -> bool {
        self.0.iter().all(|q| q.is_zero())
    }

    /// Whether every exponent is an integer.
    pub fn is_integral(&self) -> bool {
        self.0.iter().all(|q| q.is_integer())
    }

    /// The dimension of a product.
    pub fn mul(&self, o: &Dim) -> Option<Dim> {
        self.zip(o, Q::plus)
    }

    /// The dimension of a quotient.
    pub fn div(&self, o: &Dim) -> Option<Dim> {
        self.zip(o, Q::minus)
    }

    /// The dimension of a power.
    pub fn pow(&self, k: Q) -> Option<Dim> {
        let mut e = [Q::ZERO; N_BASE];
        for (out, q) in e.iter_mut().zip(&self.0) {
            *out = q.times(k)?;
        }
        Some(Dim(e))
    }

    fn zip(&self, o: &Dim, f: fn(Q, Q) -> Option<Q>) -> Option<Dim> {
        let mut e = [Q::ZERO; N_BASE];
        for i in 0..N_BASE {
            e[i] = f(self.0[i], o.0[i])?;
        }
        Some(Dim(e))
    }
}

/// Writes `sym`, `sym^2` or `sym^(1/2)`.
fn power(out: &mut String, sym: &str, q: Q) {
    out.push_str(sym);
    if q == Q::ONE {
    } else if q.is_integer() {
        out.push('^');
        out.push_str(&q.to_string());
    } else {
        out.push_str(&format!("^({q})"));
    }
}

impl fmt::Display for Dim {
    /// The SI base form: `kg m^2/s^3`, `m^3/s`, `kg/(m s^2)`, `1/s`,
    /// `kg^(1/2) m^(3/2)`; `1` for dimensionless. The text parses back
    /// to the same dimension.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (sym, q) in BASE_SYMBOLS.iter().zip(&self.0) {
            if q.num() > 0 {
                num.push((*sym, *q));
            } else if q.num() < 0 {
                den.push((*sym, q.negated().unwrap_or(*q)));
            }
        }
        let join = |terms: &[(&str, Q)]| {
            let mut s = String::new();
            for (i, (sym, q)) in terms.iter().enumerate() {
                if i > 0 {
                    s.push(' ');
                }
                power(&mut s, sym, *q);
            }
            s
        };
        let top = if num.is_empty() {
            "1".to_string()
        } else {
            join(&num)
        };
        match den.len() {
            0 => f.write_str(&top),
            1 => write!(f, "{top}/{}", join(&den)),
            _ => write!(f, "{top}/({})", join(&den)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_form() {
        assert_eq!(Dim::POWER.to_string(), "kg m^2/s^3");
        assert_eq!(Dim::of([1, -1, -2, 0, 0, 0, 0]).to_string(), "kg/(m s^2)");
        assert_eq!(Dim::of([0, 3, -1, 0, 0, 0, 0]).to_string(), "m^3/s");
        assert_eq!(Dim::of([0, 0, -1, 0, 0, 0, 0]).to_string(), "1/s");
        assert_eq!(Dim::NONE.to_string(), "1");
        let half = Dim::of([1, -1, -2, 0, 0, 0, 0]).pow(Q::HALF).unwrap();
        assert_eq!(half.to_string(), "kg^(1/2)/(m^(1/2) s)");
    }

    #[test]
    fn products_and_powers() {
        let pa = Dim::of([1, -1, -2, 0, 0, 0, 0]);
        let flow = Dim::of([0, 3, -1, 0, 0, 0, 0]);
        assert_eq!(pa.mul(&flow), Some(Dim::POWER));
        assert_eq!(Dim::POWER.div(&flow), Some(pa));
        assert!(pa.pow(Q::HALF).unwrap().pow(Q::int(2)).unwrap() == pa);
    }
}
