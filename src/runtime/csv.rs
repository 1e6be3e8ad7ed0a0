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
///
/// The common case does not go through `fmt` ([`push_scientific`]); where
/// that cannot be sure of the rounding, `write!` decides, so the text is
/// always `{:.10e}`'s.
pub fn push_number(line: &mut String, v: f64) {
    let v = if v == 0.0 { 0.0 } else { v };
    if !push_scientific(line, v) {
        let _ = write!(line, "{:.10e}", v);
    }
}

/// The powers of ten that are exact in `f64`.
const EXACT_POWERS: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Appends `v` as `{:.10e}` does and returns true, or appends nothing and
/// returns false when `v` is zero, not finite, outside `1e-12 ..= 1e32` in
/// magnitude, or within `1e-4` of a tie between two 11-digit roundings.
///
/// Why it is exact: `|v|` is scaled by an exact power of ten `10^k` into
/// `[1e10, 1e11)` with one rounded multiplication or division, so the
/// scaled value is off by at most half an ulp of `2^37`, under `2e-5`.
/// Outside the tie window the nearest integer of the scaled value is then
/// that of the exact one: the 11 significant digits `{:.10e}` prints.
pub fn push_scientific(line: &mut String, v: f64) -> bool {
    let a = v.abs();
    if !(1e-12..=1e32).contains(&a) {
        return false;
    }
    let mut e = a.log10().floor() as i32;
    let mut scaled = scale(a, 10 - e);
    if scaled < 1e10 {
        e -= 1;
        scaled = scale(a, 10 - e);
    } else if scaled >= 1e11 {
        e += 1;
        scaled = scale(a, 10 - e);
    }
    let whole = scaled.floor();
    let frac = scaled - whole;
    if (frac - 0.5).abs() < 1e-4 || !(1e10..1e11).contains(&whole) {
        return false;
    }
    let mut digits = whole as u64 + u64::from(frac > 0.5);
    if digits == 100_000_000_000 {
        digits = 10_000_000_000;
        e += 1;
    }
    let mut text = [0u8; 24];
    let mut at = 0;
    if v < 0.0 {
        text[0] = b'-';
        at = 1;
    }
    let mut place = 10_000_000_000;
    for i in 0..11 {
        text[at] = b'0' + (digits / place % 10) as u8;
        at += 1;
        place /= 10;
        if i == 0 {
            text[at] = b'.';
            at += 1;
        }
    }
    text[at] = b'e';
    at += 1;
    if e < 0 {
        text[at] = b'-';
        at += 1;
    }
    let magnitude = e.unsigned_abs();
    if magnitude >= 10 {
        text[at] = b'0' + (magnitude / 10) as u8;
        at += 1;
    }
    text[at] = b'0' + (magnitude % 10) as u8;
    at += 1;
    match std::str::from_utf8(&text[..at]) {
        Ok(s) => line.push_str(s),
        Err(_) => return false,
    }
    true
}

/// `a * 10^k` with one rounding, for `-22 <= k <= 22`.
fn scale(a: f64, k: i32) -> f64 {
    if k >= 0 {
        a * EXACT_POWERS[k.min(22) as usize]
    } else {
        a / EXACT_POWERS[(-k).min(22) as usize]
    }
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
