//! Turning diagnostics into text: codespan-reporting for people, JSON for tools.
//!
//! This is the only place that knows about codespan-reporting. It writes to
//! the writer or string it is given and never decides exit codes.

use super::{Diagnostic, Severity};
use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;

fn to_codespan(diagnostic: &Diagnostic) -> cs::Diagnostic<()> {
    let base = match diagnostic.severity {
        Severity::Error => cs::Diagnostic::error(),
        Severity::Warning => cs::Diagnostic::warning(),
    };
    let labels = diagnostic
        .labels
        .iter()
        .map(|label| {
            let style = if label.primary {
                cs::LabelStyle::Primary
            } else {
                cs::LabelStyle::Secondary
            };
            cs::Label::new(style, (), label.span.range()).with_message(label.message.clone())
        })
        .collect();
    let mut notes: Vec<String> = diagnostic
        .notes
        .iter()
        .map(|note| format!("note: {note}"))
        .collect();
    notes.extend(diagnostic.help.iter().map(|help| format!("help: {help}")));
    base.with_code(diagnostic.code.as_str())
        .with_message(diagnostic.message.clone())
        .with_labels(labels)
        .with_notes(notes)
}

fn clamp_spans(diagnostic: &Diagnostic, source_len: usize) -> Diagnostic {
    let mut clamped = diagnostic.clone();
    for label in &mut clamped.labels {
        label.span.start = label.span.start.min(source_len);
        label.span.end = label.span.end.clamp(label.span.start, source_len);
    }
    clamped
}

/// Renders diagnostics as plain text, the way `bgc` prints them without colour.
pub fn render_plain(file_name: &str, source: &str, diagnostics: &[Diagnostic]) -> String {
    let file = SimpleFile::new(file_name, source);
    let config = term::Config::default();
    let mut out = String::new();
    for diagnostic in diagnostics {
        let diagnostic = clamp_spans(diagnostic, source.len());
        if term::emit_to_string(&mut out, &config, &file, &to_codespan(&diagnostic)).is_err() {
            out.push_str(&format!(
                "{}[{}]: {}\n",
                severity_word(diagnostic.severity),
                diagnostic.code,
                diagnostic.message
            ));
        }
    }
    out
}

/// Renders diagnostics with colour to a terminal stream.
pub fn render_color(
    stream: &mut term::termcolor::StandardStream,
    file_name: &str,
    source: &str,
    diagnostics: &[Diagnostic],
) {
    let file = SimpleFile::new(file_name, source);
    let config = term::Config::default();
    for diagnostic in diagnostics {
        let diagnostic = clamp_spans(diagnostic, source.len());
        // A failure to write to the terminal leaves nothing better to do.
        let _ = term::emit_to_write_style(stream, &config, &file, &to_codespan(&diagnostic));
    }
}

fn severity_word(severity: Severity) -> &'static str {
    match severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

/// The 1-based line and column of a byte offset.
pub fn line_column(source: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(source.len());
    let before = &source[..floor_char_boundary(source, offset)];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, column)
}

fn floor_char_boundary(source: &str, mut offset: usize) -> usize {
    while offset > 0 && !source.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// One diagnostic as a JSON value for editors and scripts.
pub fn to_json(source: &str, diagnostic: &Diagnostic) -> serde_json::Value {
    let labels: Vec<serde_json::Value> = diagnostic
        .labels
        .iter()
        .map(|label| {
            let (line, column) = line_column(source, label.span.start);
            serde_json::json!({
                "start": label.span.start,
                "end": label.span.end,
                "line": line,
                "column": column,
                "message": label.message,
                "primary": label.primary,
            })
        })
        .collect();
    serde_json::json!({
        "code": diagnostic.code.as_str(),
        "severity": severity_word(diagnostic.severity),
        "message": diagnostic.message,
        "labels": labels,
        "notes": diagnostic.notes,
        "help": diagnostic.help,
    })
}
