//! The text in brackets, parsed into a [`Unit`].
//!
//! ```text
//! unit     = "1" | "-" | quotient
//! quotient = product ("/" factor)*
//! product  = factor (("*" | "." | "·" | " ") factor)*
//! factor   = atom ("^" exponent)?
//! atom     = symbol | "(" quotient ")"
//! exponent = integer | decimal | "(" fraction ")"    (each may be negative)
//! ```
//!
//! `N s^2/m^2`, `m^3/(s Pa^0.5)`, `J/kg/K`, `kg m^-3` are units; `W/m K` is
//! refused as ambiguous (is it `W/(m K)` or `W K/m`?). A temperature scale
//! (`degC`, `degF`) stands alone. Errors carry the byte range of the
//! offending text within the unit, so the caller can point at it.

use super::dim::Dim;
use super::rational::Q;
use super::scale::Scale;
use super::table;
use super::Unit;
use std::ops::Range;

/// Why a unit could not be read.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitError {
    /// What kind of mistake.
    pub kind: UnitErrorKind,
    /// The offending bytes of the unit text.
    pub range: Range<usize>,
    /// The diagnostic's message.
    pub message: String,
    /// The label on `range`.
    pub label: String,
    /// How to fix it, when known.
    pub help: Option<String>,
}

/// The two kinds of unit error, which have their own codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnitErrorKind {
    /// A symbol that is not in the table (`E0080`).
    Unknown,
    /// Text that is not a unit expression (`E0081`).
    Malformed,
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Symbol(String),
    Number(String),
    Mul,
    Div,
    Pow,
    Open,
    Close,
    Minus,
    /// Blanks between two factors: a product.
    Space,
}

fn symbol_char(c: char) -> bool {
    c.is_alphabetic() || matches!(c, '%' | '°' | 'µ' | 'Ω' | '_')
}

fn tokens(text: &str) -> Result<Vec<(Tok, Range<usize>)>, UnitError> {
    let mut out = Vec::new();
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        let single = |t: Tok| (t, i..i + c.len_utf8());
        match c {
            ' ' | '\t' => {
                let mut end = i + 1;
                while let Some(&(j, ' ' | '\t')) = chars.peek() {
                    end = j + 1;
                    chars.next();
                }
                out.push((Tok::Space, i..end));
            }
            '*' | '.' | '·' => out.push(single(Tok::Mul)),
            '/' => out.push(single(Tok::Div)),
            '^' => out.push(single(Tok::Pow)),
            '(' => out.push(single(Tok::Open)),
            ')' => out.push(single(Tok::Close)),
            '-' => out.push(single(Tok::Minus)),
            c if c.is_ascii_digit() => {
                let mut end = i + 1;
                while let Some(&(j, d)) = chars.peek() {
                    if d.is_ascii_digit() || d == '.' {
                        end = j + 1;
                        chars.next();
                    } else {
                        break;
                    }
                }
                out.push((Tok::Number(text[i..end].to_string()), i..end));
            }
            c if symbol_char(c) => {
                let mut end = i + c.len_utf8();
                while let Some(&(j, d)) = chars.peek() {
                    if symbol_char(d) {
                        end = j + d.len_utf8();
                        chars.next();
                    } else {
                        break;
                    }
                }
                out.push((Tok::Symbol(text[i..end].to_string()), i..end));
            }
            other => {
                return Err(malformed(
                    i..i + other.len_utf8(),
                    format!("`{other}` cannot appear in a unit"),
                    "not part of a unit",
                    Some("a unit is made of symbols, `*` or a blank between them, `/` and `^`: `N s/m`, `kg/m^3`"),
                ))
            }
        }
    }
    // Blanks next to an operator or a parenthesis, or at either end, mean nothing.
    let mut cleaned: Vec<(Tok, Range<usize>)> = Vec::new();
    for (k, (tok, range)) in out.iter().enumerate() {
        if *tok == Tok::Space {
            let before = cleaned.last().map(|t| &t.0);
            let after = out.get(k + 1).map(|t| &t.0);
            let joins = matches!(before, Some(Tok::Symbol(_) | Tok::Number(_) | Tok::Close))
                && matches!(after, Some(Tok::Symbol(_) | Tok::Open | Tok::Number(_)));
            if !joins {
                continue;
            }
        }
        cleaned.push((tok.clone(), range.clone()));
    }
    Ok(cleaned)
}

fn malformed(
    range: Range<usize>,
    message: impl Into<String>,
    label: impl Into<String>,
    help: Option<&str>,
) -> UnitError {
    UnitError {
        kind: UnitErrorKind::Malformed,
        range,
        message: message.into(),
        label: label.into(),
        help: help.map(str::to_string),
    }
}

/// A partly parsed unit: its dimension and factor, and whether it is a
/// temperature scale (which must stand alone).
#[derive(Debug, Clone)]
struct Value {
    dim: Dim,
    scale: Scale,
    affine: Option<(f64, Range<usize>)>,
}

struct Parser<'t> {
    tokens: &'t [(Tok, Range<usize>)],
    pos: usize,
    len: usize,
}

fn too_complex(range: Range<usize>) -> UnitError {
    malformed(
        range,
        "this unit's exponents are too large",
        "too large",
        None,
    )
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Tok> {
        self.tokens.get(self.pos).map(|t| &t.0)
    }

    fn range(&self) -> Range<usize> {
        self.tokens
            .get(self.pos)
            .map_or(self.len..self.len, |t| t.1.clone())
    }

    fn quotient(&mut self) -> Result<Value, UnitError> {
        let mut value = self.product()?;
        while self.peek() == Some(&Tok::Div) {
            self.pos += 1;
            let start = self.range().start;
            let divisor = self.factor()?;
            if matches!(self.peek(), Some(Tok::Mul | Tok::Space)) {
                let end = self.tokens[self.pos + 1..]
                    .iter()
                    .take_while(|t| !matches!(t.0, Tok::Div | Tok::Close))
                    .last()
                    .map_or(self.range().end, |t| t.1.end);
                return Err(malformed(
                    start..end,
                    "a product after `/` is ambiguous",
                    "is this all below the line?",
                    Some("write the denominator in parentheses, `W/(m K)`, or divide by each factor, `W/m/K`"),
                ));
            }
            value = combine(value, divisor, false, start..self.range().start)?;
        }
        Ok(value)
    }

    fn product(&mut self) -> Result<Value, UnitError> {
        let start = self.range().start;
        let mut value = self.factor()?;
        while matches!(self.peek(), Some(Tok::Mul | Tok::Space)) {
            self.pos += 1;
            let factor = self.factor()?;
            value = combine(value, factor, true, start..self.range().start)?;
        }
        Ok(value)
    }

    fn factor(&mut self) -> Result<Value, UnitError> {
        let start = self.range().start;
        let atom = self.atom()?;
        if self.peek() != Some(&Tok::Pow) {
            return Ok(atom);
        }
        self.pos += 1;
        let k = self.exponent()?;
        let range = start..self.range().start;
        if let Some((_, r)) = &atom.affine {
            return Err(affine_alone(r.clone()));
        }
        Ok(Value {
            dim: atom.dim.pow(k).ok_or_else(|| too_complex(range))?,
            scale: atom.scale.pow(k),
            affine: None,
        })
    }

    fn atom(&mut self) -> Result<Value, UnitError> {
        let range = self.range();
        match self.peek().cloned() {
            Some(Tok::Symbol(symbol)) => {
                self.pos += 1;
                if let Some(Tok::Number(n)) = self.peek() {
                    let help = format!("write powers with `^`: `{symbol}^{n}`");
                    return Err(malformed(
                        self.range(),
                        format!("a number follows `{symbol}`"),
                        "a power?",
                        Some(&help),
                    ));
                }
                let found =
                    table::lookup(&symbol).ok_or_else(|| unknown(&symbol, range.clone()))?;
                Ok(Value {
                    dim: found.entry.dim,
                    scale: found.scale,
                    affine: found.entry.offset.map(|o| (o, range)),
                })
            }
            Some(Tok::Open) => {
                self.pos += 1;
                let inner = self.quotient()?;
                if self.peek() != Some(&Tok::Close) {
                    return Err(malformed(
                        self.range(),
                        "this parenthesis is not closed",
                        "expected `)`",
                        None,
                    ));
                }
                self.pos += 1;
                Ok(inner)
            }
            Some(Tok::Number(n)) if n == "1" => {
                self.pos += 1;
                Ok(Value {
                    dim: Dim::NONE,
                    scale: Scale::ONE,
                    affine: None,
                })
            }
            Some(Tok::Number(n)) => {
                let help = format!("a unit holds no number; write the number into the value (`{n}` times it), or use a prefix: `mm`, `kPa`");
                Err(malformed(
                    range,
                    "a unit cannot hold a number",
                    "a number",
                    Some(&help),
                ))
            }
            _ => Err(malformed(
                range,
                "a unit symbol is missing here",
                "expected a unit such as `m`, `Pa` or `(...)`",
                None,
            )),
        }
    }

    fn integer_or_decimal(&mut self, negative: bool) -> Result<Q, UnitError> {
        let range = self.range();
        let Some(Tok::Number(text)) = self.peek().cloned() else {
            return Err(malformed(
                range,
                "an exponent is missing",
                "expected a number",
                Some("write `m^2`, `s^-1` or `Pa^(1/2)`"),
            ));
        };
        self.pos += 1;
        let value = decimal(&text).ok_or_else(|| {
            malformed(range.clone(), format!("`{text}` is not an exponent bgc can use"), "not a simple number", Some("an exponent is an integer, a decimal such as `0.5`, or a fraction such as `(1/3)`"))
        })?;
        if negative {
            value.negated().ok_or_else(|| too_complex(range))
        } else {
            Ok(value)
        }
    }

    fn exponent(&mut self) -> Result<Q, UnitError> {
        let parenthesised = self.peek() == Some(&Tok::Open);
        if parenthesised {
            self.pos += 1;
        }
        let negative = self.peek() == Some(&Tok::Minus);
        if negative {
            self.pos += 1;
        }
        let mut k = self.integer_or_decimal(negative)?;
        if parenthesised {
            if self.peek() == Some(&Tok::Div) {
                self.pos += 1;
                let range = self.range();
                let den = self.integer_or_decimal(false)?;
                k = k
                    .over(den)
                    .ok_or_else(|| malformed(range, "an exponent divides by zero", "zero", None))?;
            }
            if self.peek() != Some(&Tok::Close) {
                return Err(malformed(
                    self.range(),
                    "this parenthesis is not closed",
                    "expected `)`",
                    None,
                ));
            }
            self.pos += 1;
        }
        Ok(k)
    }
}

/// An exact decimal `12`, `0.5`, `1.25` as a fraction.
fn decimal(text: &str) -> Option<Q> {
    let (int, frac) = text.split_once('.').unwrap_or((text, ""));
    if frac.contains('.') || int.len() + frac.len() > 12 || (int.is_empty() && frac.is_empty()) {
        return None;
    }
    let digits: i128 = format!("{int}{frac}").parse().ok()?;
    Q::new(digits, 10i128.pow(frac.len() as u32))
}

fn combine(a: Value, b: Value, multiply: bool, range: Range<usize>) -> Result<Value, UnitError> {
    if let Some((_, r)) = a.affine.or(b.affine) {
        return Err(affine_alone(r));
    }
    let (dim, scale) = if multiply {
        (a.dim.mul(&b.dim), a.scale.times(b.scale))
    } else {
        (a.dim.div(&b.dim), a.scale.times(b.scale.recip()))
    };
    Ok(Value {
        dim: dim.ok_or_else(|| too_complex(range))?,
        scale,
        affine: None,
    })
}

fn affine_alone(range: Range<usize>) -> UnitError {
    malformed(
        range,
        "a temperature scale cannot be combined with other units",
        "degrees Celsius or Fahrenheit stand alone",
        Some("in a product, a quotient or a power write kelvin: a difference of 1 degC is 1 K (and of 1 degF is 1 degR)"),
    )
}

fn unknown(symbol: &str, range: Range<usize>) -> UnitError {
    UnitError {
        kind: UnitErrorKind::Unknown,
        range,
        message: format!("`{symbol}` is not a unit bgc knows"),
        label: "unknown unit".to_string(),
        help: table::suggest(symbol).map(|s| format!("did you mean `{s}`?")),
    }
}

/// Parses the text of a unit (without its brackets).
pub fn parse(text: &str) -> Result<Unit, UnitError> {
    let trimmed = text.trim();
    let lead = text.len() - text.trim_start().len();
    let shift = |mut e: UnitError| {
        e.range = e.range.start + lead..e.range.end + lead;
        e
    };
    if trimmed.is_empty() {
        return Err(malformed(
            0..text.len(),
            "the unit is empty",
            "no unit between the brackets",
            Some("write `[1]` for a dimensionless value, or leave the brackets out"),
        ));
    }
    if trimmed == "-" || trimmed == "1" {
        return Ok(Unit::dimensionless(trimmed));
    }
    let toks = tokens(trimmed).map_err(shift)?;
    let mut parser = Parser {
        tokens: &toks,
        pos: 0,
        len: trimmed.len(),
    };
    let value = parser.quotient().map_err(shift)?;
    if parser.pos < toks.len() {
        let range = parser.range();
        let (message, help) = if parser.peek() == Some(&Tok::Close) {
            ("this parenthesis closes nothing", None)
        } else {
            (
                "the unit goes on after its end",
                Some("join the symbols of a product with a blank or `*`: `N s`"),
            )
        };
        return Err(shift(malformed(range, message, "unexpected", help)));
    }
    Ok(Unit {
        text: trimmed.to_string(),
        dim: value.dim,
        scale: value.scale,
        offset: value.affine.map(|(o, _)| o),
    })
}
