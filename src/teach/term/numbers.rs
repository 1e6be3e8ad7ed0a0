//! How a number is shown: as text (the shortest decimal that reads back,
//! scientific notation outside `[1e-3, 1e6)`), as LaTeX (`3.3 \cdot
//! 10^{-4}`), and rounded to the digits a term shows.

/// A number as text: integers without a point, the shortest decimal that
/// reads back to the same value in `[1e-3, 1e6)`, scientific notation outside.
pub fn format_number(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a == 0.0 || (1e-3..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A number as LaTeX: `3.3 \cdot 10^{-4}`, `10^{-5}`.
pub fn latex_number(v: f64) -> String {
    let text = format_number(v);
    match text.split_once('e') {
        Some(("1", exponent)) => format!("10^{{{exponent}}}"),
        Some((mantissa, exponent)) => format!("{mantissa} \\cdot 10^{{{exponent}}}"),
        None if v.is_nan() => "\\mathrm{NaN}".to_string(),
        None if v.is_infinite() => "\\infty".to_string(),
        None => text,
    }
}

/// Significant digits of the numbers in a term: enough for any value
/// written in a model, few enough to hide the last bit of a folded product
/// (`2e-9/1e-9` is `1.9999999999999998`, shown as `2`).
pub(super) const SHOWN_DIGITS: usize = 12;

/// A number rounded to `digits` significant digits.
pub fn rounded(v: f64, digits: usize) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { 0.0 } else { v };
    }
    format!("{:.*e}", digits.saturating_sub(1), v)
        .parse()
        .unwrap_or(v)
}

/// A number rounded to `digits` significant digits, as text.
pub fn format_rounded(v: f64, digits: usize) -> String {
    format_number(rounded(v, digits))
}
