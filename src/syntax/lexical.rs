//! The characters of a model file and its nesting, checked before parsing.
//!
//! Two things are decided on the text alone, before pest sees it:
//!
//! - **Characters** (`E0025`). A model may hold tabs, line feeds and the
//!   carriage return of a CR LF pair, but no other control character (they
//!   corrupt terminals, and a bare CR hides the rest of a line from a
//!   reader: a file with old Mac line endings would read as one comment),
//!   and no bidirectional control (U+202A-U+202E, U+2066-U+2069, U+200E,
//!   U+200F, U+061C) anywhere, comments and descriptions included: they make
//!   the text display in another order than the one bgc reads, and rustc
//!   rejects them in emitted code. Other non-ASCII characters may stand in
//!   comments, descriptions and units only: names, numbers and operators
//!   are ASCII. A UTF-8 byte order mark at the very start is skipped by the
//!   parser, not reported.
//! - **Nesting** (`E0023`): parentheses, braces and `if` conditions inside
//!   one another, deeper than [`MAX_NESTING`]. pest parses them by
//!   recursion, so the limit keeps the parser's stack bounded and its result
//!   independent of the stack it runs on.
//!
//! Both report the exact character and return its position, so that the
//! parser skips the statement that holds it instead of reporting it again
//! with a vaguer message. The scan is one pass, linear in the text.

use super::Span;
use crate::diagnostics::{codes, is_bidi, Diagnostic, Sink};

/// The deepest nesting of parentheses, braces and `if` conditions.
pub const MAX_NESTING: usize = 256;

/// What the scan found: the positions the parser must not parse, and the
/// text it parses instead of the file (bare carriage returns made line
/// feeds, so that the statements keep their lines; same byte length).
pub(super) struct Scan {
    pub flagged: Vec<usize>,
    pub text: Option<String>,
}

/// Where the scan stands.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    Code,
    Comment,
    /// A description in quotes.
    Quoted,
    /// A unit or a bond index in brackets.
    Bracketed,
}

/// What one level of nesting is.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Open {
    Paren,
    Brace,
    /// The condition of an `if`, until its `{`.
    Condition,
}

/// Whether `c` may never appear in a model (tab and line feed may; a
/// carriage return only before a line feed, which the scan decides).
pub fn is_forbidden(c: char) -> bool {
    // ASCII (almost every character of a model) without the Unicode tables.
    if c.is_ascii() {
        return c.is_ascii_control() && c != '\t' && c != '\n';
    }
    c.is_control() || is_bidi(c)
}

/// A character as a message shows it: printable ones in backticks,
/// the others by their code point.
pub fn describe_char(c: char) -> String {
    if is_forbidden(c) || c == '\r' {
        format!("U+{:04X}", c as u32)
    } else {
        format!("`{c}`")
    }
}

/// Scans `source` from byte `start` (after a byte order mark).
pub(super) fn scan(source: &str, start: usize, sink: &mut Sink) -> Scan {
    let mut scanner = Scanner {
        source,
        sink,
        flagged: Vec::new(),
        bare_cr: Vec::new(),
        stack: Vec::new(),
        reported_depth: false,
        after_else: false,
        word_start: None,
    };
    scanner.run(start);
    let text = (!scanner.bare_cr.is_empty()).then(|| {
        let mut bytes = source.as_bytes().to_vec();
        for &i in &scanner.bare_cr {
            bytes[i] = b'\n';
        }
        String::from_utf8(bytes).expect("a CR byte replaced by a LF byte")
    });
    scanner.report_bare_cr();
    let mut flagged = scanner.flagged;
    flagged.sort_unstable();
    Scan { flagged, text }
}

struct Scanner<'a, 's> {
    source: &'a str,
    sink: &'s mut Sink,
    flagged: Vec<usize>,
    bare_cr: Vec<usize>,
    stack: Vec<Open>,
    reported_depth: bool,
    /// The last token of code was the keyword `else`.
    after_else: bool,
    /// The start of the word being read, in code.
    word_start: Option<usize>,
}

impl Scanner<'_, '_> {
    fn run(&mut self, start: usize) {
        let source = self.source;
        let mut mode = Mode::Code;
        let mut line_start = true;
        let mut i = start;
        while let Some(c) = source[i..].chars().next() {
            let next = i + c.len_utf8();
            if c == '\r' && !source[i + 1..].starts_with('\n') {
                self.bare_cr.push(i);
                self.flagged.push(i);
            } else if is_forbidden(c) && c != '\r' {
                self.forbidden(i, c);
            }
            if c == '\n' || (c == '\r' && !source[i + 1..].starts_with('\n')) {
                self.end_word(i);
                mode = Mode::Code;
                line_start = true;
                i = next;
                continue;
            }
            if line_start && mode == Mode::Code && !c.is_whitespace() {
                line_start = false;
                // A new statement resets the count, so that one broken
                // statement cannot make the rest of the file look deep.
                if starts_statement(&source[i..]) {
                    self.stack.clear();
                    self.reported_depth = false;
                }
            }
            match mode {
                Mode::Comment => {}
                Mode::Quoted => {
                    if c == '"' {
                        mode = Mode::Code;
                    }
                }
                Mode::Bracketed => {
                    if c == ']' {
                        mode = Mode::Code;
                    }
                }
                Mode::Code => mode = self.code(i, c),
            }
            i = inert_end(source.as_bytes(), next, mode, self.word_start.is_some());
        }
        self.end_word(source.len());
    }

    /// One character of code; returns the mode after it.
    fn code(&mut self, i: usize, c: char) -> Mode {
        if c.is_ascii_alphanumeric() || c == '_' {
            if self.word_start.is_none() {
                self.word_start = Some(i);
            }
            return Mode::Code;
        }
        self.end_word(i);
        match c {
            '#' => return Mode::Comment,
            '"' => return Mode::Quoted,
            '[' => return Mode::Bracketed,
            '(' => self.open(i, Open::Paren),
            '{' => {
                if !self.after_else && self.stack.last() == Some(&Open::Condition) {
                    self.stack.pop();
                }
                self.open(i, Open::Brace);
            }
            ')' => self.close(Open::Paren),
            '}' => self.close(Open::Brace),
            _ if c.is_whitespace() => return Mode::Code,
            _ if !c.is_ascii() && !is_forbidden(c) => self.non_ascii(i, c),
            _ => {}
        }
        self.after_else = false;
        Mode::Code
    }

    fn end_word(&mut self, end: usize) {
        let Some(start) = self.word_start.take() else {
            return;
        };
        let word = &self.source[start..end];
        if word == "if" {
            self.open(start, Open::Condition);
        }
        self.after_else = word == "else";
    }

    fn open(&mut self, i: usize, open: Open) {
        self.stack.push(open);
        if self.stack.len() > MAX_NESTING && !self.reported_depth {
            self.reported_depth = true;
            self.flagged.push(i);
            let what = match open {
                Open::Paren => "`(`",
                Open::Brace => "`{`",
                Open::Condition => "`if`",
            };
            let len = if open == Open::Condition { 2 } else { 1 };
            self.sink.push(
                Diagnostic::error(
                    codes::TOO_DEEP,
                    format!("expression nested deeper than {MAX_NESTING} levels"),
                )
                .with_primary(
                    Span::new(i, i + len),
                    format!("this {what} is level {}", self.stack.len()),
                )
                .with_note(format!(
                    "bgc reads at most {MAX_NESTING} parentheses, braces and `if` conditions inside one another"
                ))
                .with_help("give an inner part a name with `let` or `param`, and use the name"),
            );
        }
    }

    fn close(&mut self, open: Open) {
        while let Some(top) = self.stack.pop() {
            if top == open {
                break;
            }
        }
    }

    fn forbidden(&mut self, i: usize, c: char) {
        self.flagged.push(i);
        let span = Span::new(i, i + c.len_utf8());
        let diagnostic = if is_bidi(c) {
            Diagnostic::error(
                codes::BAD_CHARACTER,
                format!(
                    "bidirectional control character {} in the model",
                    describe_char(c)
                ),
            )
            .with_primary(span, "not allowed, even in a comment or a description")
            .with_note("it makes the text display in another order than the one bgc reads")
        } else {
            Diagnostic::error(
                codes::BAD_CHARACTER,
                format!("control character {} in the model", describe_char(c)),
            )
            .with_primary(span, "not allowed")
            .with_note("a model may hold tabs and line breaks, but no other control character")
        };
        self.sink.push(diagnostic.with_help("delete it"));
    }

    fn non_ascii(&mut self, i: usize, c: char) {
        self.flagged.push(i);
        let span = Span::new(i, i + c.len_utf8());
        let in_name = {
            let before = self.source[..i].chars().next_back();
            let after = self.source[i + c.len_utf8()..].chars().next();
            let name_char = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
            c.is_alphanumeric() && (name_char(before) || name_char(after))
        };
        let (message, label) = if in_name {
            (
                format!("`{c}` cannot be part of a name"),
                "not an ASCII letter, digit or `_`",
            )
        } else {
            (format!("unexpected character `{c}`"), "not allowed here")
        };
        let mut diagnostic = Diagnostic::error(codes::BAD_CHARACTER, message)
            .with_primary(span, label)
            .with_note("names, numbers and operators are ASCII; other characters may stand in comments, descriptions and units");
        diagnostic = match c {
            '→' => diagnostic.with_help("a bond's half-arrow is written `->`"),
            '−' | '–' | '—' => diagnostic.with_help("write the minus sign as `-`"),
            '×' | '·' => diagnostic.with_help("write multiplication as `*`"),
            '“' | '”' => {
                diagnostic.with_help("a description is written between straight quotes `\"`")
            }
            _ if in_name => diagnostic.with_help("spell the name with ASCII letters only"),
            _ => diagnostic.with_help("delete it, or put it in a comment"),
        };
        self.sink.push(diagnostic);
    }

    /// One diagnostic for all bare carriage returns: a file has them all
    /// (old Mac line endings) or a stray one.
    fn report_bare_cr(&mut self) {
        let Some(&first) = self.bare_cr.first() else {
            return;
        };
        let n = self.bare_cr.len();
        let mut diagnostic = Diagnostic::error(
            codes::BAD_CHARACTER,
            "carriage return without a line feed".to_string(),
        )
        .with_primary(Span::new(first, first + 1), "a bare CR (U+000D)")
        .with_note("bgc reads lines that end in LF or CR LF; a bare CR would hide what follows it on the line");
        if n > 1 {
            diagnostic = diagnostic.with_note(format!(
                "the file has {n} bare carriage returns: it uses old Mac line endings"
            ));
        }
        self.sink.push(
            diagnostic.with_help("save the file with LF (Unix) or CR LF (Windows) line endings"),
        );
    }
}

/// The end of the run of bytes from `i` that the scan passes over without
/// effect in `mode` (the rest of a name in code, the printable ASCII and
/// tabs of a comment, a description or a unit up to its end): skipped in
/// one loop, not decoded and tested character by character. None of them
/// is a line break, a control or a non-ASCII character, and `line_start`
/// is false inside a name, a comment, a description or a unit.
fn inert_end(bytes: &[u8], mut i: usize, mode: Mode, in_word: bool) -> usize {
    let printable = |b: u8| b == b'\t' || (b' '..=b'~').contains(&b);
    let inert = |b: u8| match mode {
        Mode::Code => in_word && (b.is_ascii_alphanumeric() || b == b'_'),
        Mode::Comment => printable(b),
        Mode::Quoted => printable(b) && b != b'"',
        Mode::Bracketed => printable(b) && b != b']',
    };
    while i < bytes.len() && inert(bytes[i]) {
        i += 1;
    }
    i
}

/// The words that start a statement at the beginning of a line.
pub(super) fn starts_statement(line: &str) -> bool {
    let end = line
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(line.len());
    let word = &line[..end];
    matches!(
        word,
        "model"
            | "param"
            | "fn"
            | "let"
            | "bond"
            | "init"
            | "output"
            | "sim"
            | "submodel"
            | "use"
            | "import"
            | "input"
            | "for"
            | "table"
            | "stop"
            | "0"
            | "1"
    ) || super::ast::ElementKind::from_keyword(word).is_some()
        || starts_instance(line, word)
}

/// Whether a line starts like an instance of a submodel: a capitalised
/// name, blanks, another name (`Chamber line(V0 = 1e-3)`).
fn starts_instance(line: &str, word: &str) -> bool {
    word.starts_with(|c: char| c.is_ascii_uppercase()) && two_names(line, word)
}

/// Whether `line`, which starts with the name `word`, goes on with blanks
/// and another name (`tank t1(C = 1e-9)`).
pub(super) fn two_names(line: &str, word: &str) -> bool {
    let rest = &line[word.len()..];
    let after = rest.trim_start_matches([' ', '\t']);
    after.len() < rest.len() && after.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
}

/// A name with its first letter capitalised (`tank` -> `Tank`).
pub fn capitalised(name: &str) -> String {
    let mut chars = name.chars();
    chars.next().map_or(String::new(), |c| {
        c.to_ascii_uppercase().to_string() + chars.as_str()
    })
}
