//! The pest parser and the conversion of its pairs into the AST.
//!
//! A valid file parses in one pass, a batch of statements at a time. A
//! file with errors is parsed statement by statement in windows
//! (`recovery.rs`): a statement that fails to parse is reported (`E0001`,
//! with the message built by `expected.rs`) and skipped up to the next
//! line that starts a statement, so later statements are still checked.
//! The pairs become AST nodes in a `Converter`: its leaves (names, paths,
//! indices, units) in `names.rs`, statements in `statements.rs`, elements,
//! tables and bonds in `elements.rs`, expressions in `expr.rs`.
//!
//! No module outside this folder sees a pest pair; every span a
//! converter gives is a file offset.

use super::ast::*;
use crate::diagnostics::Sink;
use pest::iterators::Pairs;
use pest::Parser;
use std::sync::{Mutex, PoisonError};

mod elements;
mod expr;
mod names;
mod recovery;
mod statements;

use recovery::parse_with_recovery;

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/bg.pest"]
struct BgParser;

/// Parses a whole file. Every syntax error is pushed into `sink`; the returned
/// model holds every statement that parsed.
pub fn parse(source: &str, sink: &mut Sink) -> Model {
    // A byte order mark is not part of the model; spans stay file offsets.
    let start = if source.starts_with('\u{feff}') { 3 } else { 0 };
    let scan = super::lexical::scan(source, start, sink);
    let text = scan.text.as_deref().unwrap_or(source);
    // A valid file parses in one pass.
    if scan.flagged.is_empty() {
        if let Some(model) = parse_valid(text, start, sink) {
            return model;
        }
    }
    parse_with_recovery(text, start, &scan.flagged, sink)
}

/// Parses a file without syntax errors in one pass, a batch of up to 32
/// statements at a time (`item_batch` at each), so that the pest pairs of
/// one batch are alive at a time, not those of the whole file (which took
/// more memory than the AST made of them), and a parser state is set up once
/// per batch, not per statement. Gives `None`, with `sink` untouched, at
/// the first statement that does not parse: the file then goes through
/// [`parse_with_recovery`] from its start.
///
/// This reads the file as `file = { SOI ~ item* ~ EOI }` does: no rule of
/// a statement looks behind its start, and between statements there are
/// only blanks and comments (`skip_blank` skips what pest's `WHITESPACE`
/// and `COMMENT` do).
fn parse_valid(text: &str, start: usize, sink: &mut Sink) -> Option<Model> {
    let mut model = Model::default();
    let mut found = Sink::new();
    let mut pos = skip_blank(text, start);
    while pos < text.len() {
        let mut pairs = parse_rule(Rule::item_batch, &text[pos..], false).ok()?;
        let statement = pairs.next()?;
        let stop = statement.as_span().end();
        if stop == 0 {
            return None;
        }
        let mut converter = Converter {
            base: pos,
            sink: &mut found,
        };
        for pair in statement.into_inner() {
            model.items.extend(converter.item(pair));
        }
        pos = skip_blank(text, pos + stop);
    }
    sink.append(found);
    model.items.shrink_to_fit();
    Some(model)
}

/// Held while pest's error-detail switch is set and a parse reads it.
static DETAIL: Mutex<()> = Mutex::new(());

/// Parses `text` as `rule`, with pest's error detail (which tokens were
/// expected at the furthest position: slower) or without.
///
/// The detail is a process-wide switch of pest, read when a parse starts:
/// the lock keeps two threads that check models at once (the tests, a
/// library user) from switching it under each other's parse, which would
/// make a message depend on timing. The switch is off again when this
/// returns, so that no later parse (of this file or the next) runs in the
/// slower mode.
fn parse_rule(rule: Rule, text: &str, detail: bool) -> Result<Pairs<'_, Rule>, PestError> {
    let _held = DETAIL.lock().unwrap_or_else(PoisonError::into_inner);
    pest::set_error_detail(detail);
    let parsed = BgParser::parse(rule, text);
    pest::set_error_detail(false);
    parsed
}

type PestError = pest::error::Error<Rule>;

/// The byte offset of a pest error, relative to the parsed slice.
pub(super) fn error_offset(error: &pest::error::Error<Rule>) -> usize {
    match error.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((start, _)) => start,
    }
}

/// The position after the blanks and comments at `from`.
pub(super) fn skip_blank(text: &str, from: usize) -> usize {
    let bytes = text.as_bytes();
    let mut i = from;
    while i < bytes.len() {
        match bytes[i] {
            b' ' | b'\t' | b'\r' | b'\n' => i += 1,
            b'#' => i = text[i..].find('\n').map_or(text.len(), |n| i + n),
            _ => break,
        }
    }
    i
}

/// Converts pairs to AST nodes, shifting spans by `base` (the offset of the
/// statement being parsed in the file).
struct Converter<'s> {
    base: usize,
    sink: &'s mut Sink,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// After a file with errors (whose messages take pest's error detail),
    /// pest is back in its fast mode: an error it gives carries no record
    /// of parse attempts.
    #[test]
    fn a_file_with_errors_leaves_pest_in_its_fast_mode() {
        let mut sink = Sink::new();
        parse("R r = \nC c = 1\n", &mut sink);
        assert!(sink.has_errors());
        let _held = DETAIL.lock().unwrap_or_else(PoisonError::into_inner);
        let error = BgParser::parse(Rule::item_start, "R r = ").unwrap_err();
        assert!(error.parse_attempts().is_none(), "pest left in detail mode");
    }
}
