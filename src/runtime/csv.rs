//! The text of a CSV header and row, the one copy of bgc's CSV format:
//! `bgc sim`'s writer (`sim::csv`) and the `main` of emitted code both head
//! their CSV with [`header_line`] and write its rows with [`push_row`], so
//! their CSVs are the same bytes.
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

/// The header field of the time column.
pub const TIME_FIELD: &str = "t [s]";

/// The header field of a column: `P [bar]`, or the name alone when it has
/// no unit (or is dimensionless).
pub fn field(name: &str, unit: Option<&str>) -> String {
    match unit {
        Some(u) if !u.is_empty() && u != "1" && u != "-" => format!("{name} [{u}]"),
        _ => name.to_string(),
    }
}

/// The header fields of columns with their units.
pub fn fields(names: &[String], units: &[Option<String>]) -> Vec<String> {
    names
        .iter()
        .enumerate()
        .map(|(i, n)| field(n, units.get(i).and_then(|u| u.as_deref())))
        .collect()
}

/// The header line, `t [s],<fields...>` and a line break; `None` when a
/// field holds a comma, a quote or a line break (it would break the
/// unquoted header).
pub fn header_line(fields: &[String]) -> Option<String> {
    let mut line = String::from(TIME_FIELD);
    for f in fields {
        if f.contains([',', '"', '\n', '\r']) {
            return None;
        }
        line.push(',');
        line.push_str(f);
    }
    line.push('\n');
    Some(line)
}
