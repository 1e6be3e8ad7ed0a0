//! Text output for the code generator: an indenting line writer, a namer
//! that turns model names into Rust identifiers, and exact float literals.
//!
//! Nothing here knows about models; everything is deterministic (no hash
//! iteration order reaches the output).

use std::collections::BTreeSet;

/// Lines of Rust with an indent level (four spaces per level).
#[derive(Debug, Default)]
pub struct Writer {
    out: String,
    indent: usize,
}

impl Writer {
    /// An empty writer.
    pub fn new() -> Writer {
        Writer::default()
    }

    /// One line at the current indent (an empty line for an empty string).
    pub fn line(&mut self, text: impl AsRef<str>) {
        let text = text.as_ref();
        if !text.is_empty() {
            for _ in 0..self.indent {
                self.out.push_str("    ");
            }
            self.out.push_str(text);
        }
        self.out.push('\n');
    }

    /// A line that opens a block (`... {`): the following lines are indented.
    pub fn open(&mut self, text: impl AsRef<str>) {
        self.line(text);
        self.indent += 1;
    }

    /// Closes a block with `text` (`}`, `};`, `} else {` with [`Writer::open`]).
    pub fn close(&mut self, text: impl AsRef<str>) {
        self.indent = self.indent.saturating_sub(1);
        self.line(text);
    }

    /// Closes a block and opens the next at the same level (`} else {`).
    pub fn reopen(&mut self, text: impl AsRef<str>) {
        self.indent = self.indent.saturating_sub(1);
        self.line(text);
        self.indent += 1;
    }

    /// A `///` doc comment, one line per line of `text` (see [`comment_line`]).
    pub fn doc(&mut self, text: impl AsRef<str>) {
        self.comment_lines("///", text.as_ref());
    }

    /// A documented item a program may leave unused: the doc comment `doc`,
    /// `#[allow(dead_code)]`, and the item's line `text`.
    pub fn item(&mut self, doc: impl AsRef<str>, text: impl AsRef<str>) {
        self.doc(doc);
        self.line("#[allow(dead_code)]");
        self.line(text);
    }

    /// A `//` comment, one line per line of `text` (see [`comment_line`]).
    pub fn comment(&mut self, text: impl AsRef<str>) {
        self.comment_lines("//", text.as_ref());
    }

    fn comment_lines(&mut self, marker: &str, text: &str) {
        for l in text.lines() {
            if l.is_empty() {
                self.line(marker);
            } else {
                self.line(format!("{marker} {}", comment_line(l)));
            }
        }
    }

    /// Text pasted as it is, without indentation (a file included verbatim).
    pub fn verbatim(&mut self, text: &str) {
        self.out.push_str(text);
        if !text.ends_with('\n') {
            self.out.push('\n');
        }
    }

    /// The lines of another writer, indented to the current level.
    pub fn append(&mut self, other: Writer) {
        for l in other.out.lines() {
            self.line(l);
        }
    }

    /// The text written.
    pub fn finish(self) -> String {
        self.out
    }
}

/// One line of comment text that `rustc -D warnings` accepts whatever the
/// model's text: a control character (a bare CR, an escape) and the
/// characters that reorder or hide text (bidirectional controls such as
/// U+202E, zero-width characters, which rustc rejects in comments) are
/// written as `\u{...}`.
pub fn comment_line(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if (c.is_control() && c != '\t') || is_invisible(c) {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

/// Characters that change the direction of text or are not seen: the
/// bidirectional controls, marks and isolates, zero-width characters, the
/// byte-order mark and the line and paragraph separators.
fn is_invisible(c: char) -> bool {
    matches!(
        c,
        '\u{061c}'
            | '\u{200b}'..='\u{200f}'
            | '\u{2028}'..='\u{202e}'
            | '\u{2060}'..='\u{2069}'
            | '\u{feff}'
    )
}

/// Strict and reserved keywords of Rust 2021 (usable as `r#name`).
const KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "do", "dyn",
    "else", "enum", "extern", "false", "final", "fn", "for", "if", "impl", "in", "let", "loop",
    "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref", "return", "static",
    "struct", "trait", "true", "try", "type", "typeof", "unsafe", "unsized", "use", "virtual",
    "where", "while", "yield",
];

/// Keywords that cannot be raw identifiers.
const NOT_RAW: &[&str] = &["self", "Self", "super", "crate", "_"];

/// Hands out unique Rust identifiers for model names, in one namespace.
#[derive(Debug, Default)]
pub struct Namer {
    used: BTreeSet<String>,
}

impl Namer {
    /// An empty namespace.
    pub fn new() -> Namer {
        Namer::default()
    }

    /// A field or variable name for `name` (a `.bg` identifier): the name
    /// itself, `r#name` for a keyword, `name_` where not even that is
    /// allowed, with `_2`, `_3`, ... appended to avoid a name already given.
    pub fn field(&mut self, name: &str) -> String {
        let base = if NOT_RAW.contains(&name) {
            format!("{name}_")
        } else if KEYWORDS.contains(&name) {
            format!("r#{name}")
        } else {
            sanitize(name)
        };
        self.unique(base)
    }

    /// An upper-case constant name for `name` (`C3.e` -> `C3_E`).
    pub fn constant(&mut self, name: &str) -> String {
        let base = sanitize(&name.to_ascii_uppercase());
        self.unique(base)
    }

    fn unique(&mut self, base: String) -> String {
        let mut name = base.clone();
        let mut k = 2;
        while self.used.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        self.used.insert(name.clone());
        name
    }
}

/// Letters, digits and `_`, everything else `_`, never starting with a digit.
fn sanitize(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) || s == "_" {
        s.insert(0, 'N');
    }
    s
}

/// The exact literal of a number: Rust's shortest round-trip form
/// (`0.5`, `1e-5`, `-2.0`), or the `f64` constant for NaN and infinities.
/// A negative number starts with `-`, which binds tighter than any binary
/// operator, so it may stand as an operand of one.
pub fn literal(v: f64) -> String {
    if v.is_nan() {
        "f64::NAN".to_string()
    } else if v == f64::INFINITY {
        "f64::INFINITY".to_string()
    } else if v == f64::NEG_INFINITY {
        "f64::NEG_INFINITY".to_string()
    } else {
        format!("{v:?}")
    }
}

/// A Rust string literal of `s` (quotes and escapes).
pub fn string(s: &str) -> String {
    format!("{s:?}")
}
