//! A diagnostic as JSON for editors and scripts: each label with its file,
//! its line and column, and its byte offsets in that file.

use super::{annotate, severity_word};
use crate::diagnostics::{Diagnostic, SourceMap};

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
            let (_, line, column) = map.position(label.span.start())?;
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
