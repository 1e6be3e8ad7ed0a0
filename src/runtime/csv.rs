//! The text of a CSV row, the one copy of bgc's number format: `bgc sim`'s
//! writer (`sim::csv`) and the `main` of emitted code both write with
//! [`push_row`], so their CSVs are the same bytes.
//!
//! std-only: this file must not use any external crate, `crate::` path or
//! `unsafe`; it is pasted verbatim into emitted code.

use std::fmt::Write;

/// Appends the text of `v` to `line`, without allocating: `{:.10e}` (e.g.
/// `3.3333333333e-4`, `1.0000000000e0`, `-2.5000000000e7`; `NaN`, `inf`
/// and `-inf` for non-finite values), with `-0` written as `0`.
pub fn push_number(line: &mut String, v: f64) {
    let v = if v == 0.0 { 0.0 } else { v };
    let _ = write!(line, "{:.10e}", v);
}

/// Appends one CSV row to `line`: `t`, then every value, separated by
/// commas, and a line break.
pub fn push_row(line: &mut String, t: f64, values: &[f64]) {
    push_number(line, t);
    for &v in values {
        line.push(',');
        push_number(line, v);
    }
    line.push('\n');
}
