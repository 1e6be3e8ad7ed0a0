//! Diagnostics: the one type every stage reports problems with.
//!
//! A [`Diagnostic`] has a stable [`Code`] from the registry in [`codes`], a
//! severity, a message, labelled spans and `help:`/`note:` lines. Stages build
//! diagnostics and push them into a [`Sink`]; only [`render`] turns them into
//! text. Nothing here does I/O except writing to the writer it is handed.

pub mod codes;
pub mod instances;
pub mod render;
pub mod source_map;
pub mod span;

pub use codes::Code;
pub use render::is_bidi;
pub use source_map::{FileId, SourceMap};
pub use span::Span;

/// A number as messages print it: plain for moderate magnitudes
/// (`0.4844294106`), scientific otherwise (`1.5660433589e-7`), with at most
/// ten significant digits.
pub fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let digits = (9 - a.log10().floor() as i32).clamp(0, 12) as usize;
        let s = format!("{v:.digits$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        s
    } else {
        let s = format!("{v:.9e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
}

/// A list of names for a message, its middle left out when it is long (so
/// that a loop through ten thousand bonds is one line, not a page).
pub fn shortened(names: &[String]) -> String {
    const SHOWN: usize = 6;
    if names.len() <= SHOWN {
        return names.join(", ");
    }
    format!(
        "{}, ... ({} more), {}",
        names[..SHOWN - 1].join(", "),
        names.len() - SHOWN,
        names[names.len() - 1]
    )
}

/// The closest name by edit distance, if close enough to be a likely typo.
pub fn suggest<'n, S: AsRef<str> + ?Sized + 'n>(
    name: &str,
    candidates: impl Iterator<Item = &'n S>,
) -> Option<String> {
    let mut best: Option<(usize, &str)> = None;
    for candidate in candidates {
        let candidate = candidate.as_ref();
        let distance = edit_distance(name, candidate);
        // Ties go to the name that sorts first, so that the suggestion does
        // not depend on the iteration order of a hash map.
        if distance <= (name.len().max(2) / 3).max(1)
            && best.is_none_or(|(d, b)| distance < d || (distance == d && candidate < b))
        {
            best = Some((distance, candidate));
        }
    }
    best.map(|(_, s)| s.to_string())
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut current = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            current[j] = (previous[j] + 1)
                .min(current[j - 1] + 1)
                .min(previous[j - 1] + cost);
        }
        previous = current;
    }
    previous[b.len()]
}

/// How bad a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// The model is usable; the author may want to know.
    Warning,
    /// The model cannot go on to the next stage.
    Error,
}

/// A labelled span: the primary label is on the offending text, secondary
/// labels on the other party.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// The text it covers.
    pub span: Span,
    /// What the label says of that text.
    pub message: String,
    /// Whether it marks the offending text (`^`) rather than the other party (`-`).
    pub primary: bool,
}

/// One reported problem.
///
/// Invariant: at least one label is primary whenever the problem has a place
/// in the source; messages are lowercase and carry no trailing period.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// The stable code (`E0030`), listed in [`codes`].
    pub code: Code,
    /// Error or warning.
    pub severity: Severity,
    /// What is wrong, lowercase, without a trailing period.
    pub message: String,
    /// The labelled spans: the primary first, then the other parties.
    pub labels: Vec<Label>,
    /// The rule broken (`note:` lines).
    pub notes: Vec<String>,
    /// How to fix it (`help:` lines).
    pub help: Vec<String>,
    /// The other instances of a submodel where the same problem was found,
    /// by path (filled by [`instances::fold`]; the render names them).
    pub also_in: Vec<String>,
}

impl Diagnostic {
    /// An error with the given code and message.
    pub fn error(code: Code, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            code,
            severity: Severity::Error,
            message: message.into(),
            labels: Vec::new(),
            notes: Vec::new(),
            help: Vec::new(),
            also_in: Vec::new(),
        }
    }

    /// A warning with the given code and message.
    pub fn warning(code: Code, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, message)
        }
    }

    /// Adds the primary label.
    pub fn with_primary(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.labels.push(Label {
            span,
            message: message.into(),
            primary: true,
        });
        self
    }

    /// Adds a secondary label.
    pub fn with_secondary(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.labels.push(Label {
            span,
            message: message.into(),
            primary: false,
        });
        self
    }

    /// Adds a `note:` line (the rule that was broken).
    pub fn with_note(mut self, note: impl Into<String>) -> Diagnostic {
        self.notes.push(note.into());
        self
    }

    /// Adds a `help:` line (how to fix it).
    pub fn with_help(mut self, help: impl Into<String>) -> Diagnostic {
        self.help.push(help.into());
        self
    }

    /// Whether this is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// The start of the primary label, for sorting.
    pub fn position(&self) -> usize {
        self.labels
            .iter()
            .find(|label| label.primary)
            .or(self.labels.first())
            .map_or(usize::MAX, |label| label.span.start())
    }
}

/// The most diagnostics a [`Sink`] keeps; past that it only counts them, so
/// that a file of a million bad lines cannot exhaust memory.
pub const MAX_KEPT: usize = 1000;

/// Collects the diagnostics of a stage, so that it can report every problem
/// it finds rather than stopping at the first.
///
/// Invariant: at most [`MAX_KEPT`] diagnostics are kept; the others are
/// counted in `omitted_errors` and `omitted_warnings` (and
/// [`Sink::into_sorted`] says so in a note on the last one kept).
#[derive(Debug, Default, Clone)]
pub struct Sink {
    diagnostics: Vec<Diagnostic>,
    omitted_errors: usize,
    omitted_warnings: usize,
}

impl Sink {
    /// An empty sink.
    pub fn new() -> Sink {
        Sink::default()
    }

    /// Records a diagnostic.
    pub fn push(&mut self, diagnostic: Diagnostic) {
        if self.diagnostics.len() < MAX_KEPT {
            self.diagnostics.push(diagnostic);
        } else if diagnostic.is_error() {
            self.omitted_errors += 1;
        } else {
            self.omitted_warnings += 1;
        }
    }

    /// Whether any error was recorded.
    pub fn has_errors(&self) -> bool {
        self.omitted_errors > 0 || self.diagnostics.iter().any(Diagnostic::is_error)
    }

    /// The number of errors recorded.
    pub fn error_count(&self) -> usize {
        self.omitted_errors + self.diagnostics.iter().filter(|d| d.is_error()).count()
    }

    /// The diagnostics kept so far.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.diagnostics
    }

    /// Moves every diagnostic of `other` into this sink.
    pub fn extend(&mut self, other: Vec<Diagnostic>) {
        for diagnostic in other {
            self.push(diagnostic);
        }
    }

    /// Moves every diagnostic of `other` into this sink, and its counts of
    /// the diagnostics it left out.
    pub fn append(&mut self, other: Sink) {
        self.extend(other.diagnostics);
        self.omitted_errors += other.omitted_errors;
        self.omitted_warnings += other.omitted_warnings;
    }

    /// The diagnostics, ordered by source position (stable for equal positions).
    pub fn into_sorted(mut self) -> Vec<Diagnostic> {
        self.diagnostics.sort_by_key(Diagnostic::position);
        let omitted = self.omitted_errors + self.omitted_warnings;
        if omitted > 0 {
            if let Some(last) = self.diagnostics.last_mut() {
                last.notes.push(format!(
                    "bgc keeps the first {MAX_KEPT} diagnostics; {} more error{} and {} more warning{} were found",
                    self.omitted_errors,
                    if self.omitted_errors == 1 { "" } else { "s" },
                    self.omitted_warnings,
                    if self.omitted_warnings == 1 { "" } else { "s" },
                ));
            }
        }
        self.diagnostics
    }
}
