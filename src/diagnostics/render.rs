//! Turning diagnostics into text: codespan-reporting for people, JSON for tools.
//!
//! This is the only place that knows about codespan-reporting. It writes to
//! the writer or string it is given and never decides exit codes.

use super::{Diagnostic, Label, Severity};
use crate::syntax::SourceMap;
use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term;

fn to_codespan(map: &SourceMap, diagnostic: &Diagnostic) -> cs::Diagnostic<usize> {
    let base = match diagnostic.severity {
        Severity::Error => cs::Diagnostic::error(),
        Severity::Warning => cs::Diagnostic::warning(),
    };
    let labels = diagnostic
        .labels
        .iter()
        .filter_map(|label| {
            let style = if label.primary {
                cs::LabelStyle::Primary
            } else {
                cs::LabelStyle::Secondary
            };
            let (file, range) = map.locate(label.span)?;
            Some(cs::Label::new(style, file.0, range).with_message(label.message.clone()))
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

/// A diagnostic whose primary label lies in an instance of a submodel, with
/// the instance told: a note with its path and submodel, and a secondary
/// label at the statement that made the instance.
pub fn annotate(map: &SourceMap, diagnostic: &Diagnostic) -> Diagnostic {
    let mut annotated = diagnostic.clone();
    let Some(label) = diagnostic
        .labels
        .iter()
        .find(|l| l.primary)
        .or(diagnostic.labels.first())
    else {
        return annotated;
    };
    let chain = map.instances_of(label.span);
    let Some(innermost) = chain.first() else {
        return annotated;
    };
    let defined = map
        .position(innermost.target)
        .map(|(file, line, _)| format!(", defined at {}:{line}", map.file(file).name))
        .unwrap_or_default();
    annotated.notes.push(format!(
        "in instance `{}` of `{}`{defined}",
        innermost.instance, innermost.submodel
    ));
    annotated.labels.push(Label {
        span: innermost.use_span,
        message: format!("in this instance (`{}`)", innermost.instance),
        primary: false,
    });
    annotated
}

fn files(map: &SourceMap) -> SimpleFiles<&str, &str> {
    let mut files = SimpleFiles::new();
    for file in map.files() {
        files.add(file.name.as_str(), file.text.as_str());
    }
    files
}

/// Renders diagnostics as plain text, the way `bgc` prints them without colour.
pub fn render_plain(file_name: &str, source: &str, diagnostics: &[Diagnostic]) -> String {
    render_plain_map(&SourceMap::single(file_name, source), diagnostics)
}

/// Renders diagnostics whose spans lie in the files of `map` as plain text.
pub fn render_plain_map(map: &SourceMap, diagnostics: &[Diagnostic]) -> String {
    let files = files(map);
    let config = term::Config::default();
    let mut out = String::new();
    for diagnostic in diagnostics {
        let diagnostic = annotate(map, diagnostic);
        if term::emit_to_string(&mut out, &config, &files, &to_codespan(map, &diagnostic)).is_err()
        {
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
    map: &SourceMap,
    diagnostics: &[Diagnostic],
) {
    let files = files(map);
    let config = term::Config::default();
    for diagnostic in diagnostics {
        let diagnostic = annotate(map, diagnostic);
        // A failure to write to the terminal leaves nothing better to do.
        let _ = term::emit_to_write_style(stream, &config, &files, &to_codespan(map, &diagnostic));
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

/// One diagnostic as a JSON value for editors and scripts (a model of one file).
pub fn to_json(source: &str, diagnostic: &Diagnostic) -> serde_json::Value {
    to_json_map(&SourceMap::single("", source), diagnostic)
}

/// One diagnostic as a JSON value: each label with its file, its line and
/// column, and its byte offsets in that file.
pub fn to_json_map(map: &SourceMap, diagnostic: &Diagnostic) -> serde_json::Value {
    let diagnostic = annotate(map, diagnostic);
    let labels: Vec<serde_json::Value> = diagnostic
        .labels
        .iter()
        .filter_map(|label| {
            let (file, range) = map.locate(label.span)?;
            let (_, line, column) = map.position(label.span.start)?;
            Some(serde_json::json!({
                "file": map.file(file).name,
                "start": range.start,
                "end": range.end,
                "line": line,
                "column": column,
                "message": label.message,
                "primary": label.primary,
            }))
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
