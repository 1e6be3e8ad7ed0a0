//! Parsing a file with syntax errors: statement by statement, each in a
//! window that ends at the next line that starts a statement, so that
//! every error is reported and the cost stays linear in the file.
//!
//! A failed statement is reported once and skipped up to the next line
//! that starts a statement; the closing braces of a block whose statement
//! failed are skipped, not reported again.

use super::{error_offset, parse_rule, skip_blank, Converter, Rule};
use crate::diagnostics::{Diagnostic, Sink};
use crate::syntax::ast::Model;
use crate::syntax::{expected, hints, lexical};

/// Parses statement by statement, reporting each syntax error and resuming
/// at the next line that starts a statement. Statements that hold a
/// position the lexical scan flagged (a bad character, too deep a nesting)
/// are skipped: their error is reported already.
///
/// Each statement is parsed in a window that ends at the next line that
/// starts a statement, widened (doubling) only while the parse reaches the
/// window's end, so that the cost stays linear in the file (a pest error
/// scans its whole input).
pub(super) fn parse_with_recovery(
    text: &str,
    start: usize,
    flagged: &[usize],
    sink: &mut Sink,
) -> Model {
    let mut model = Model::default();
    let mut pos = skip_blank(text, start);
    // Blocks (`submodel`, `for`) whose statement failed while open: their
    // closing braces are skipped, not reported again.
    let mut open_blocks = 0usize;
    while pos < text.len() {
        if open_blocks > 0 && text[pos..].starts_with('}') {
            open_blocks -= 1;
            pos = skip_blank(text, pos + 1);
            continue;
        }
        let boundary = next_statement_line(text, pos);
        let first_flag = flagged.partition_point(|&f| f < pos);
        if flagged.get(first_flag).is_some_and(|&f| f < boundary) {
            pos = skip_blank(text, boundary);
            continue;
        }
        pos = parse_one(text, pos, boundary, &mut model, &mut open_blocks, sink);
        pos = skip_blank(text, pos);
    }
    model
}

/// Parses the statement at `pos`, first in `text[pos..boundary]`, where
/// `boundary` is the next line that starts a statement; returns where
/// parsing goes on.
///
/// A statement that runs on past `boundary` and then fails, or leaves
/// something on its last line that starts no statement, took the first
/// word of that line as its own (`R r =` before `MSe push ...` reads
/// `R r = MSe`): it is reported as cut short at `boundary`. A statement
/// that parses but leaves something on its own line is reported where it
/// went wrong (`ran_on`, `left_over`).
fn parse_one(
    text: &str,
    pos: usize,
    boundary: usize,
    model: &mut Model,
    open_blocks: &mut usize,
    sink: &mut Sink,
) -> usize {
    let mut end = boundary;
    loop {
        let window = &text[pos..end];
        // A failure at the window's last token may be for want of what
        // follows the window; so may a statement that parses but leaves
        // part of the window (`a +` cut before its operand). A statement
        // that takes the whole window is complete: no rule goes on into a
        // line that starts a statement.
        let last = expected::last_token_start(window);
        let reaches_end = |at: usize| end < text.len() && at >= last;
        match parse_rule(Rule::item_start, window, false) {
            Ok(mut pairs) => {
                let start = pairs.next().expect("item_start always yields a pair");
                let stop = start.as_span().end();
                let taken = expected::last_token_end(window, 0, stop);
                let whole = taken == expected::last_token_end(window, 0, window.len());
                if !whole && reaches_end(stop) {
                    end = widen(text, pos, end);
                    continue;
                }
                // The `}` of a block whose statement failed is no junk.
                let closes_failed_block =
                    |junk: usize| *open_blocks > 0 && text[junk..].starts_with('}');
                if let Some(junk) =
                    left_over(text, pos + taken).filter(|&junk| !closes_failed_block(junk))
                {
                    let d = if pos + taken > boundary {
                        ran_on(text, pos, boundary, junk)
                    } else {
                        leaves(text, pos, junk)
                    };
                    sink.push(d);
                    return next_statement_line(text, junk);
                }
                let mut converter = Converter { base: pos, sink };
                for pair in start.into_inner() {
                    if let Some(item) = converter.item(pair) {
                        model.items.push(item);
                    }
                }
                return pos + stop.max(1);
            }
            Err(error) => {
                // Parse again with pest's error detail (slower): which
                // tokens were expected at the furthest position.
                let error = parse_rule(Rule::item_start, window, true)
                    .err()
                    .unwrap_or(error);
                let furthest = expected::furthest(&error);
                if reaches_end(furthest) {
                    end = widen(text, pos, end);
                    continue;
                }
                let offset = error_offset(&error);
                if opens_block(&window[..offset.min(window.len())]) {
                    *open_blocks += 1;
                }
                let d = if pos + furthest > boundary {
                    ran_on(text, pos, boundary, pos + offset)
                } else {
                    hints::hint(text, pos, pos + offset)
                        .unwrap_or_else(|| expected::diagnostic(text, pos, &error, None))
                };
                sink.push(d);
                // Skip at least the character at the error (a whole one: it
                // may take several bytes).
                let skip = window[offset.min(window.len())..]
                    .chars()
                    .next()
                    .map_or(1, char::len_utf8);
                return next_statement_line(
                    text,
                    pos + offset + if offset == 0 { skip } else { 0 },
                );
            }
        }
    }
}

/// Whether a statement that failed to parse opened a block before failing:
/// `submodel Name(...) {` or `for i in 1..3 {`.
fn opens_block(before_error: &str) -> bool {
    let word: String = before_error
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect();
    matches!(word.as_str(), "submodel" | "for") && before_error.contains('{')
}

/// What follows a statement that ends at `end`, when it starts no
/// statement: anything on the statement's last line (but a comment), or a
/// closing `)`, `]` or `}` on a later line (after a block that was already
/// closed). Anything else on a later line is read as a statement, so that
/// a misspelt keyword is reported as one.
fn left_over(text: &str, end: usize) -> Option<usize> {
    let at = skip_blank(text, end);
    let c = text[at..].chars().next()?;
    let same_line = !text[end..at].contains('\n');
    let continues = same_line || matches!(c, ')' | ']' | '}');
    (continues && !lexical::starts_statement(&text[at..])).then_some(at)
}

/// The statement at `pos` ran on into the line at `boundary`, which starts
/// a statement, and went wrong at `at`: it is cut short at `boundary`
/// (unless a hint knows better: an unclosed `(`, an operator at the end of
/// the line).
fn ran_on(text: &str, pos: usize, boundary: usize, at: usize) -> Diagnostic {
    hints::hint(text, pos, at).unwrap_or_else(|| alone(text, pos, boundary, at, false))
}

/// The statement at `pos` parsed, but `junk` follows it on its line: the
/// error is where pest got furthest with the statement and its line alone
/// (`2**x` stops after `2`, but fails at the second `*`).
fn leaves(text: &str, pos: usize, junk: usize) -> Diagnostic {
    if let Some(hint) = hints::hint(text, pos, junk) {
        return hint;
    }
    if let Some(slip) = expected::after_complete(text, junk) {
        return slip;
    }
    let line_end = text[junk..].find('\n').map_or(text.len(), |i| junk + i);
    alone(text, pos, line_end, junk, true)
}

/// The diagnostic of the statement at `pos` parsed alone in
/// `text[pos..end]`; `junk` is where it was left (where it could end, if
/// `ends`), and what is reported if that parse succeeds.
fn alone(text: &str, pos: usize, end: usize, junk: usize, ends: bool) -> Diagnostic {
    match parse_rule(Rule::item_alone, &text[pos..end], true) {
        Err(error) => expected::diagnostic(text, pos, &error, ends.then_some(junk)),
        Ok(_) => expected::left_over(text, junk),
    }
}

/// A window end about twice as far from `pos` as `end`, where a statement
/// starts (or the end of the text).
fn widen(text: &str, pos: usize, end: usize) -> usize {
    let target = end + (end - pos).max(64);
    let mut next = end;
    while next < text.len() && next < target {
        next = next_statement_line(text, next);
    }
    next
}
/// The first word of the first line after the one holding `from` that
/// starts a statement, or the end of the text.
fn next_statement_line(text: &str, from: usize) -> usize {
    let mut line_start = match text[from.min(text.len())..].find('\n') {
        Some(i) => from + i + 1,
        None => return text.len(),
    };
    loop {
        let line = &text[line_start..];
        let trimmed = line.trim_start_matches([' ', '\t']);
        if lexical::starts_statement(trimmed) {
            return line_start + (line.len() - trimmed.len());
        }
        match line.find('\n') {
            Some(i) => line_start += i + 1,
            None => return text.len(),
        }
    }
}
