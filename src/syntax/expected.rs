//! The message of a syntax error: what was expected, and where.
//!
//! pest reports, for the furthest position it reached, the literal tokens
//! it tried there (error detail is on while a file with errors is parsed).
//! [`diagnostic`] names them in the words of the language reference (`:`,
//! `=`, a name, a number, an operator, `->`, a statement), leaving out the
//! characters that would only continue the word before the position, and
//! points at the character where the statement went wrong:
//!
//! - when that position is the first word of a later line that starts a
//!   statement, or the end of the file, the statement was cut short: the
//!   label goes right after its last token (`bond 1: v ->` on a line of its
//!   own), and the next statement is named as a secondary label;
//! - known slips get their own message: a reserved word where a name was
//!   expected (`param as = 1`), a statement word in the wrong case or
//!   misspelt (`c spring`, `parm`), a unit or description never closed
//!   (`[N/m`), a hexadecimal number (`0x10`), something after a complete
//!   statement.
//!
//! Errors that pest reports far from their cause (an unclosed `(`, an
//! operator at the end of a line) are recognised first by `hints.rs`.

use super::lexical::{capitalised, describe_char, starts_statement, two_names};
use super::parser::{error_offset, Rule};
use super::Span;
use crate::diagnostics::{codes, Diagnostic};
use pest::error::{Error, ErrorVariant};

/// The reserved words of the language.
pub const RESERVED: &[&str] = &[
    "model", "param", "fn", "let", "bond", "init", "output", "sim", "submodel", "input", "import",
    "for", "use", "as", "if", "else", "der",
];

/// The words that may start a statement.
const STATEMENT_WORDS: &[&str] = &[
    "model", "param", "fn", "let", "bond", "init", "output", "sim", "submodel", "use", "import",
    "input", "for", "table", "stop", "Se", "Sf", "MSe", "MSf", "C", "I", "R", "TF", "GY", "MTF",
    "MGY",
];

/// The furthest position of a pest error, relative to the parsed slice.
pub(super) fn furthest(error: &Error<Rule>) -> usize {
    let offset = error_offset(error);
    error
        .parse_attempts()
        .map_or(offset, |a| a.max_position.max(offset))
}

/// The diagnostic of a syntax error in the statement that starts at byte
/// `stmt` of `text`; `ends` is where the statement was complete, when it
/// was parsed with what follows it on its line (`item_alone`): there, the
/// end of the statement was expected too.
pub(super) fn diagnostic(
    text: &str,
    stmt: usize,
    error: &Error<Rule>,
    ends: Option<usize>,
) -> Diagnostic {
    let furthest = stmt + furthest(error).min(text.len() - stmt);
    let at = at_word_start(text, stmt, furthest, wants_more(error));
    if let ErrorVariant::CustomError { message } = &error.variant {
        // pest's own guards: its stack or its call budget ran out.
        return Diagnostic::error(codes::TOO_DEEP, "expression nested too deeply to parse")
            .with_primary(Span::new(at, at), message.clone())
            .with_help("give an inner part a name with `let` or `param`, and use the name");
    }
    let mut expected = expected_list(text, furthest, error);
    if ends.is_some_and(|e| skip_blanks(text, e) == furthest) {
        expected.push("the end of the statement");
    }
    let found = Found::at(text, at);
    let list = join(&expected);
    let last = last_token_end(text, stmt, at);
    let cut = text[last..at].contains('\n')
        && (found.word.is_empty() && found.end == text.len() || starts_statement(&text[at..]));
    if cut && last > stmt {
        let before = token_before(text, last);
        let mut d = Diagnostic::error(codes::SYNTAX, format!("expected {list} after `{before}`"))
            .with_primary(Span::new(last, last), format!("expected {list} here"));
        if at < text.len() {
            d = d
                .with_secondary(
                    Span::new(at, found.end),
                    format!("{} starts the next statement", found.text),
                )
                .with_note("a statement may continue on the next line, but not into a line that starts a statement");
        }
        return d;
    }
    if at > stmt && text[at..].starts_with([' ', '\t']) {
        // Inside a token that takes no blank: `C1. q`, `e [3]`.
        let before = token_before(text, at);
        return Diagnostic::error(codes::SYNTAX, format!("expected {list} after `{before}`"))
            .with_primary(Span::new(at, at), format!("expected {list} here"))
            .with_note(
                "a dotted name (`C1.q`) is written without blanks, and a bond variable (`e[3]`, `e[ 3 ]`) without one before its `[`",
            );
    }
    if let Some(d) = slip(text, stmt, at, &expected, &found) {
        return d;
    }
    let mut d = Diagnostic::error(
        codes::SYNTAX,
        format!("expected {list}, found {}", found.text),
    )
    .with_primary(Span::new(at, found.end), format!("expected {list}"));
    if let Some(help) = help_at(&text[at..], &expected) {
        d = d.with_help(help);
    }
    d
}

/// The start of the word that `at` is in, when pest stopped inside it: a
/// reserved word is matched to be refused (`ident` starts with
/// `!keyword`), which takes pest's furthest position past it (`param as`),
/// and a keyword, an element kind or a junction is matched as a prefix
/// (`10` tried as the junction `1`). The statement's own first word, which
/// pest took whole (`bond:`), stays behind `at`, and so does a keyword used
/// inside a statement, and so does a reserved word that pest took as a
/// keyword (`taken`: what it expected after the word is not more of it).
fn at_word_start(text: &str, stmt: usize, at: usize, taken: bool) -> usize {
    let is_word = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let bytes = text.as_bytes();
    let mut start = at;
    while start > stmt && is_word(bytes[start - 1]) {
        start -= 1;
    }
    let mut end = at;
    while end < bytes.len() && is_word(bytes[end]) {
        end += 1;
    }
    let word = &text[start..end];
    let inside = start < at && at < end;
    // `if`, `else` and `der` are keywords inside a statement: touching
    // what follows (`if[`), pest took them as such and failed after them.
    let keyword = matches!(word, "if" | "else" | "der")
        && text[at..].starts_with(|c: char| !c.is_whitespace())
        || at == end && taken;
    let reserved = start > stmt && RESERVED.contains(&word) && !keyword;
    if inside || reserved {
        start
    } else {
        at
    }
}

/// Whether pest expected at its furthest position something other than
/// more of a word (a blank, a `(`): a word that ends there was taken
/// whole, as a keyword (`use Pipe as` at the end of the file), not refused
/// as a name (`param as`, where only a longer word would do).
fn wants_more(error: &Error<Rule>) -> bool {
    error.parse_attempts().is_some_and(|a| {
        a.expected_tokens()
            .iter()
            .any(|t| !matches!(t.to_string().as_str(), "_" | "0..9" | "a..z" | "A..Z"))
    })
}

/// What stands at the error: its description and the end of its label.
struct Found {
    text: String,
    word: String,
    end: usize,
}

impl Found {
    fn at(text: &str, at: usize) -> Found {
        let rest = &text[at..];
        let word: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        let (description, len) = match rest.chars().next() {
            None => ("end of file".to_string(), 0),
            Some('\n') | Some('\r') => ("end of line".to_string(), 0),
            Some(_) if !word.is_empty() => {
                let shown: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == '.')
                    .take(40)
                    .collect();
                (format!("`{}`", shown.trim_end_matches('.')), word.len())
            }
            Some(c) => (describe_char(c), c.len_utf8()),
        };
        Found {
            text: description,
            word,
            end: at + len,
        }
    }
}

/// The end of the last token before `at` in the statement (blanks and
/// comments skipped backwards).
pub(super) fn last_token_end(text: &str, stmt: usize, at: usize) -> usize {
    let mut end = at;
    loop {
        let trimmed = text[stmt..end].trim_end().len() + stmt;
        // A comment at the end of the line before: drop it and look again.
        let line_start = text[..trimmed].rfind('\n').map_or(0, |i| i + 1).max(stmt);
        match code_comment_start(&text[line_start..trimmed]) {
            Some(i) if line_start + i < trimmed => end = line_start + i,
            _ => return trimmed,
        }
    }
}

/// The position after the spaces and tabs at `at`.
fn skip_blanks(text: &str, at: usize) -> usize {
    let rest = &text[at..];
    at + rest.len() - rest.trim_start_matches([' ', '\t']).len()
}

/// The start of the last token of `text` (blanks and comments skipped).
pub(super) fn last_token_start(text: &str) -> usize {
    let end = last_token_end(text, 0, text.len());
    end - token_before(text, end).len()
}

/// Where a comment starts on a line, outside quotes and brackets.
fn code_comment_start(line: &str) -> Option<usize> {
    let mut quoted = false;
    let mut bracketed = false;
    for (i, c) in line.char_indices() {
        match c {
            '"' if !bracketed => quoted = !quoted,
            '[' if !quoted => bracketed = true,
            ']' if !quoted => bracketed = false,
            '#' if !quoted && !bracketed => return Some(i),
            _ => {}
        }
    }
    None
}

/// The token that ends at `end`: a word or a run of punctuation.
fn token_before(text: &str, end: usize) -> String {
    let before = &text[..end];
    let is_word = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let last = before.chars().next_back().unwrap_or(' ');
    let token: String = if is_word(last) {
        before.chars().rev().take_while(|&c| is_word(c)).collect()
    } else {
        before
            .chars()
            .rev()
            .take_while(|&c| !is_word(c) && !c.is_whitespace())
            .take(3)
            .collect()
    };
    token.chars().rev().collect()
}

/// The names of what was expected at `at`.
/// What a table's `=` is followed by.
const TABLE_POINTS: &str = "the points `[x, y; ...]` or `csv(\"file.csv\", ...)`";

fn expected_list(text: &str, at: usize, error: &Error<Rule>) -> Vec<&'static str> {
    let previous = text[..at].chars().next_back();
    let continues_word = previous.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_');
    let continues_number = previous.is_some_and(|c| c.is_ascii_digit() || c == '.');
    let mut names: Vec<&'static str> = Vec::new();
    let mut statements = 0;
    let mut operand = false;
    if let Some(attempts) = error.parse_attempts() {
        for token in attempts.expected_tokens() {
            // pest does not export its token type; its display is the
            // literal, or `a..z` for a range of characters.
            let token = token.to_string();
            let name = match token.as_str() {
                " " | "\t" | "\n" | "\r" | "#" | "!" | "." | "-" | "E" | "BUILTIN_RULE" => None,
                ":" => Some("`:`"),
                "=" => Some("`=`"),
                "," => Some("`,`"),
                ";" => Some("`;`"),
                ")" => Some("`)`"),
                "}" => Some("`}`"),
                "]" => Some("`]`"),
                "{" => Some("`{`"),
                "(" => Some("`(`"),
                "if" => {
                    operand = true;
                    None
                }
                "[" if continues_word => None,
                "[" => Some("a unit in brackets"),
                "\"" => Some("a description in quotes"),
                "->" | "|->" | "->|" => Some("`->`, `|->` or `->|`"),
                "||" | "&&" | "==" | "!=" | "<=" | ">=" | "<" | ">" | "+" | "*" | "/" | "^" => {
                    Some("an operator")
                }
                "else" => Some("`else`"),
                "as" => Some("`as`"),
                "when" => Some("`when`"),
                "csv" => Some(TABLE_POINTS),
                "linear" | "cubic" => Some("`linear` or `cubic`"),
                "der" | "e" | "f" | "q" | "p" => Some("a law such as `f = ...`"),
                "0..9" if continues_word || continues_number => None,
                "0..9" => {
                    operand = true;
                    None
                }
                "a..z" | "A..Z" | "_" if continues_word => None,
                "a..z" | "A..Z" | "_" => Some("a name"),
                word if STATEMENT_WORDS.contains(&word) || word == "0" || word == "1" => {
                    statements += 1;
                    None
                }
                _ => None,
            };
            if let Some(name) = name {
                names.push(name);
            }
        }
    }
    if operand {
        names.retain(|n| *n != "a name" && *n != "`(`" && !n.starts_with("a law"));
        names.push("an expression");
    }
    // A law starts with a name (`h.f = ...`): "a name" says no more.
    if names.iter().any(|n| n.starts_with("a law")) {
        names.retain(|n| *n != "a name");
    }
    // A table's `[` opens its points, not a unit.
    if names.contains(&TABLE_POINTS) {
        names.retain(|n| *n != "a unit in brackets");
    }
    if statements >= 3 {
        // A name there is an instance's submodel: a statement too.
        names.retain(|n| *n != "a name");
        names.push("a statement");
    }
    names.sort_unstable();
    names.dedup();
    if names.is_empty() {
        if let ErrorVariant::ParsingError { positives, .. } = &error.variant {
            names = positives.iter().filter_map(|r| friendly(*r)).collect();
            names.sort_unstable();
            names.dedup();
        }
    }
    names
}

/// `a`, `a or b`, `a, b or c`; "something else" for nothing.
fn join(names: &[&str]) -> String {
    match names {
        [] => "something else".to_string(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// The known slips, each with its own message.
fn slip(
    text: &str,
    stmt: usize,
    at: usize,
    expected: &[&str],
    found: &Found,
) -> Option<Diagnostic> {
    let word = found.word.as_str();
    let wants_name = expected.iter().any(|e| {
        matches!(
            *e,
            "a name" | "an expression" | "a bond number or name" | "a junction or element name"
        )
    });
    if wants_name && RESERVED.contains(&word) && word != "if" {
        return Some(
            Diagnostic::error(
                codes::SYNTAX,
                format!("`{word}` is a reserved word and cannot be a name"),
            )
            .with_primary(Span::new(at, found.end), "reserved word")
            .with_note(format!("the reserved words are {}", RESERVED.join(" ")))
            .with_help(format!("choose another name, such as `{word}_`")),
        );
    }
    if at != stmt {
        return None;
    }
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let after_statement = !text[line_start..at].trim().is_empty();
    let rest = &text[at..];
    if after_statement {
        if let Some(d) = after_complete(text, at) {
            return Some(d);
        }
    }
    if let Some(d) = never_closed(text, at) {
        return Some(d);
    }
    if after_statement && !word.is_empty() {
        return Some(left_over(text, at));
    }
    if !word.is_empty() && !starts_statement(rest) {
        let mut d = Diagnostic::error(
            codes::SYNTAX,
            format!("expected a statement, found {}", found.text),
        )
        .with_primary(Span::new(at, found.end), "not a statement");
        if let Some(suggestion) = statement_word_like(word) {
            d = d.with_help(format!("did you mean `{suggestion}`?"));
            if suggestion.eq_ignore_ascii_case(word) {
                d = d.with_note("keywords and element kinds are case-sensitive");
            }
        } else {
            d = d.with_note(
                "a statement starts with a keyword (`param`, `bond`, ...), an element kind (`R`, `C`, ...) or a junction (`0`, `1`)",
            );
            if two_names(rest, word) {
                d = d.with_help(format!(
                    "an instance starts with its submodel's name, and that starts with a capital letter: `{}`",
                    capitalised(word)
                ));
            }
        }
        return Some(d);
    }
    None
}

/// The known slips of what follows a complete statement on its line, at
/// `at`: a hexadecimal number (`0x10` reads as `0` then `x10`), a unit or a
/// description never closed.
pub(super) fn after_complete(text: &str, at: usize) -> Option<Diagnostic> {
    let found = Found::at(text, at);
    let word = found.word.as_str();
    if matches!(word.chars().next(), Some('x' | 'X')) && text[..at].ends_with('0') {
        let digits = word[1..].to_string();
        let mut d = Diagnostic::error(codes::SYNTAX, format!("`0{word}` is not a decimal number"))
            .with_primary(Span::new(at - 1, found.end), "hexadecimal")
            .with_note("numbers are decimal: `16`, `0.5`, `2.5e3`");
        if let Ok(value) = u64::from_str_radix(&digits, 16) {
            d = d.with_help(format!("write `{value}`"));
        }
        return Some(d);
    }
    never_closed(text, at)
}

/// A unit or a description at `at` that its line never closes.
pub(super) fn never_closed(text: &str, at: usize) -> Option<Diagnostic> {
    let rest = &text[at..];
    let line = &rest[..rest.find('\n').unwrap_or(rest.len())];
    if line.starts_with('[') && !line.contains(']') {
        let unit = line[1..].trim_end();
        return Some(
            Diagnostic::error(codes::SYNTAX, "this unit is never closed")
                .with_primary(Span::new(at, at + 1), "the unit starts here")
                .with_secondary(
                    Span::new(at + 1 + unit.len(), at + 1 + unit.len()),
                    "expected `]` here",
                )
                .with_note("a unit ends on the line where it starts")
                .with_help(format!("close it: `[{unit}]`")),
        );
    }
    if line.starts_with('"') && !line[1..].contains('"') {
        let description = line[1..].trim_end();
        return Some(
            Diagnostic::error(codes::SYNTAX, "this description is never closed")
                .with_primary(Span::new(at, at + 1), "the description starts here")
                .with_secondary(
                    Span::new(at + 1 + description.len(), at + 1 + description.len()),
                    "expected `\"` here",
                )
                .with_note("a description ends on the line where it starts")
                .with_help(format!("close it: `\"{description}\"`")),
        );
    }
    None
}

/// Something after a complete statement on its line, at `at`.
pub(super) fn left_over(text: &str, at: usize) -> Diagnostic {
    let found = Found::at(text, at);
    Diagnostic::error(
        codes::SYNTAX,
        format!("expected the end of the statement, found {}", found.text),
    )
    .with_primary(Span::new(at, found.end), "not part of the statement before")
    .with_help("start each statement on a line of its own")
}

/// The statement word `word` was probably meant to be: the same in another
/// case, or one or two edits away (for words of three letters or more).
fn statement_word_like(word: &str) -> Option<&'static str> {
    if let Some(same) = STATEMENT_WORDS
        .iter()
        .find(|w| w.eq_ignore_ascii_case(word))
    {
        return Some(same);
    }
    if word.len() < 3 {
        return None;
    }
    let limit = if word.len() < 5 { 1 } else { 2 };
    STATEMENT_WORDS
        .iter()
        .filter(|w| w.len() >= 3)
        .map(|w| (edit_distance(word, w), *w))
        .filter(|&(d, _)| d <= limit)
        .min()
        .map(|(_, w)| w)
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

/// Help for a wrong token that looks like a known mistake (a `[` where
/// an operand was expected is no unit).
fn help_at(at: &str, expected: &[&str]) -> Option<&'static str> {
    if at.starts_with("<-") {
        Some("bonds are written in the direction of power: swap the two ends and write `->`")
    } else if at.starts_with("=>") || at.starts_with("-->") {
        Some("a bond's half-arrow is written `->`, with `|->` or `->|` for a causal stroke")
    } else if at.starts_with('[') && !expected.contains(&"an expression") {
        Some(
            "a unit follows the value of a `param`, `let`, `input`, `table` or `output`, a value \
             an instance gives, a bond's ends, or an `init`'s `nominal` or `atol`; give the value \
             a name: `param V = 12 [V]`",
        )
    } else if at.starts_with('{') {
        Some("a law block follows the element's name (and port list): `R name { f = ... }`")
    } else {
        None
    }
}

/// A name for each rule a user may be told was expected (when pest gives
/// no tokens).
fn friendly(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::item | Rule::item_start | Rule::item_batch => "a statement",
        Rule::ident | Rule::call_name | Rule::path => "a name",
        Rule::string => "a description in quotes",
        Rule::unit => "a unit in brackets",
        Rule::expr | Rule::neg | Rule::not => "an expression",
        Rule::number => "a number",
        Rule::bond_var => "a bond variable like `e[3]`",
        Rule::port_list => "a port list",
        Rule::element_value => "`=`",
        Rule::law_block => "`{`",
        Rule::law | Rule::der_target | Rule::port_var => "a law such as `f = ...`",
        Rule::var_letter => "`e`, `f`, `q` or `p`",
        Rule::bond_id => "a bond number or name",
        Rule::endpoint => "a junction or element name",
        Rule::port_name => "a port name",
        Rule::arrow | Rule::stroke_head | Rule::stroke_tail | Rule::plain_arrow => "`->`",
        Rule::setting => "a setting such as `t_end = 1`",
        Rule::fn_params => "an argument name",
        Rule::kw_else => "`else`",
        Rule::kw_as => "`as`",
        Rule::kw_in => "`in`",
        Rule::instance_decl | Rule::instance_name | Rule::instance_start => "a statement",
        Rule::instance_args | Rule::instance_arg => "a parameter such as `V = 1e-3`",
        Rule::index | Rule::range | Rule::index_expr | Rule::index_int => "an index",
        Rule::module_path => "a module such as `std.hydraulics`",
        Rule::kw_when => "`when`",
        Rule::table_points | Rule::table_file => TABLE_POINTS,
        Rule::table_point => "a point `x, y`",
        Rule::signed_number => "a number",
        Rule::table_column => "a column: its header in quotes or its number",
        Rule::table_method => "`linear` or `cubic`",
        Rule::EOI => "end of file",
        _ => return None,
    })
}
