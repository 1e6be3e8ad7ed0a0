//! Units of measure: the text in brackets after a `param`, `let`,
//! `output` or `bond`, understood.
//!
//! [`parse`] turns `kg/m^3`, `L/min`, `N s^2/m^2`, `bar`, `degC` into a
//! [`Unit`]: its [`Dim`] (rational exponents over the seven SI base
//! dimensions, so that a square root can halve them), its [`Scale`] to SI
//! (exact where the definition is) and, for a temperature scale, its
//! offset. [`table`] is the list of symbols and prefixes. This module knows
//! nothing of models: the graph converts values with it and the
//! `dimensions` pass checks models with it.

mod dim;
mod names;
mod parse;
mod rational;
mod scale;
pub mod table;

pub use dim::{Dim, BASE_SYMBOLS, N_BASE};
pub use names::{quantity, si_name};
pub use parse::{parse, UnitError, UnitErrorKind};
pub use rational::Q;
pub use scale::{Scale, Step};

/// A unit: what it measures and how a value in it becomes SI.
///
/// Invariant: `offset` is only set for a temperature scale, which is a unit
/// of its own (never part of a product); then `SI = (x + offset) * scale`.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// The text as written, trimmed: `L/min`.
    pub text: String,
    /// The dimension it measures.
    pub dim: Dim,
    /// Its factor to the SI unit of that dimension.
    pub scale: Scale,
    /// The offset of a temperature scale: `SI = (x + offset) * scale`.
    pub offset: Option<f64>,
}

impl Unit {
    /// A dimensionless unit written `text` (`1`, `-`).
    pub fn dimensionless(text: &str) -> Unit {
        Unit {
            text: text.to_string(),
            dim: Dim::NONE,
            scale: Scale::ONE,
            offset: None,
        }
    }

    /// Whether values in this unit are SI values already (`Pa`, `N s/m`).
    pub fn is_coherent(&self) -> bool {
        self.scale.is_one() && self.offset.is_none()
    }

    /// The steps taking a value in this unit to SI.
    pub fn to_si_steps(&self) -> Vec<Step> {
        let mut steps = Vec::new();
        if let Some(offset) = self.offset {
            steps.push(Step::Add(offset));
        }
        steps.extend(self.scale.to_si_steps());
        steps
    }

    /// The steps taking an SI value to this unit (for display).
    pub fn from_si_steps(&self) -> Vec<Step> {
        let mut steps = self.scale.from_si_steps();
        if let Some(offset) = self.offset {
            steps.push(Step::Sub(offset));
        }
        steps
    }

    /// A value in this unit, in SI: `2.5 [mm]` is 0.0025.
    pub fn to_si(&self, x: f64) -> f64 {
        self.to_si_steps().into_iter().fold(x, |v, s| s.apply(v))
    }

    /// An SI value in this unit: 2e5 Pa is 2 bar.
    pub fn from_si(&self, x: f64) -> f64 {
        self.from_si_steps().into_iter().fold(x, |v, s| s.apply(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(text: &str) -> Unit {
        parse(text).unwrap_or_else(|e| panic!("{text}: {e:?}"))
    }

    #[test]
    fn conversions() {
        assert_eq!(unit("mm").to_si(2.5), 2.5e-3);
        assert_eq!(unit("L/min").to_si(20.0), 20.0 / 60_000.0);
        assert_eq!(unit("deg").to_si(69.0), 69.0 * std::f64::consts::PI / 180.0);
        assert_eq!(unit("bar").to_si(2.0), 2e5);
        assert_eq!(unit("bar").from_si(2e5), 2.0);
        assert_eq!(unit("cm^3").to_si(5.0), 5e-6);
        assert_eq!(unit("degC").to_si(20.0), 293.15);
        assert!((unit("degF").to_si(212.0) - 373.15).abs() < 1e-12);
        assert!((unit("degF").from_si(273.15) - 32.0).abs() < 1e-12);
        assert_eq!(unit("%").to_si(50.0), 0.5);
        assert_eq!(unit("kN s/mm").to_si(1.0), 1e6);
    }

    #[test]
    fn dimensions() {
        let d = |text: &str| unit(text).dim.to_string();
        assert_eq!(d("N s^2/m^2"), "kg/m");
        assert_eq!(d("kg/m^3"), "kg/m^3");
        assert_eq!(d("m^3/(s Pa^0.5)"), "m^(7/2)/kg^(1/2)");
        assert_eq!(d("J/kg/K"), "m^2/(s^2 K)");
        assert_eq!(d("J/(kg K)"), "m^2/(s^2 K)");
        assert_eq!(d("N*m"), "kg m^2/s^2");
        assert_eq!(d("N.m"), "kg m^2/s^2");
        assert_eq!(d("s^-1"), "1/s");
        assert_eq!(d("rad/s"), "1/s");
        assert_eq!(d("rpm"), "1/s");
        assert_eq!(d("1"), "1");
        assert_eq!(d("-"), "1");
        assert_eq!(d("Ω"), "kg m^2/(s^3 A^2)");
    }

    #[test]
    fn errors_point_into_the_text() {
        let e = parse("kg/m^3 s").unwrap_err();
        assert_eq!(e.kind, UnitErrorKind::Malformed);
        assert_eq!(e.range, 3..8);
        let e = parse(" N/mm2").unwrap_err();
        assert_eq!(e.range, 5..6);
        let e = parse("kpa").unwrap_err();
        assert_eq!(e.kind, UnitErrorKind::Unknown);
        assert_eq!(e.help.as_deref(), Some("did you mean `kPa`?"));
        assert_eq!(parse("degC/s").unwrap_err().range, 0..4);
        assert!(parse("").is_err());
        assert!(parse("m^").is_err());
        assert!(parse("(m").is_err());
        assert!(parse("m)").is_err());
        assert!(parse("2 m").is_err());
        assert!(parse("m^99999999999999999").is_err());
        assert!(parse("m$").is_err());
    }
}
