//! The pest parser and the conversion of its pairs into the AST.
//!
//! A valid file parses in one pass, a statement at a time. A file with
//! errors is parsed statement by statement in windows: a statement that
//! fails to parse is reported (`E0001`, with the message built by
//! `expected.rs`) and skipped up to the next line that starts a statement,
//! so later statements are still checked. No other module sees a pest pair.

use super::ast::*;
use crate::diagnostics::{codes, Diagnostic, Sink};
use pest::iterators::{Pair, Pairs};
use pest::Parser;
use std::sync::{Mutex, PoisonError};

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

/// Parses statement by statement, reporting each syntax error and resuming
/// at the next line that starts a statement. Statements that hold a
/// position the lexical scan flagged (a bad character, too deep a nesting)
/// are skipped: their error is reported already.
///
/// Each statement is parsed in a window that ends at the next line that
/// starts a statement, widened (doubling) only while the parse reaches the
/// window's end, so that the cost stays linear in the file (a pest error
/// scans its whole input).
fn parse_with_recovery(text: &str, start: usize, flagged: &[usize], sink: &mut Sink) -> Model {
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
        let last = super::expected::last_token_start(window);
        let reaches_end = |at: usize| end < text.len() && at >= last;
        match parse_rule(Rule::item_start, window, false) {
            Ok(mut pairs) => {
                let start = pairs.next().expect("item_start always yields a pair");
                let stop = start.as_span().end();
                let taken = super::expected::last_token_end(window, 0, stop);
                let whole = taken == super::expected::last_token_end(window, 0, window.len());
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
                let furthest = super::expected::furthest(&error);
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
                    super::hints::hint(text, pos, pos + offset)
                        .unwrap_or_else(|| super::expected::diagnostic(text, pos, &error, None))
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
    (continues && !super::lexical::starts_statement(&text[at..])).then_some(at)
}

/// The statement at `pos` ran on into the line at `boundary`, which starts
/// a statement, and went wrong at `at`: it is cut short at `boundary`
/// (unless a hint knows better: an unclosed `(`, an operator at the end of
/// the line).
fn ran_on(text: &str, pos: usize, boundary: usize, at: usize) -> Diagnostic {
    super::hints::hint(text, pos, at).unwrap_or_else(|| alone(text, pos, boundary, at, false))
}

/// The statement at `pos` parsed, but `junk` follows it on its line: the
/// error is where pest got furthest with the statement and its line alone
/// (`2**x` stops after `2`, but fails at the second `*`).
fn leaves(text: &str, pos: usize, junk: usize) -> Diagnostic {
    if let Some(hint) = super::hints::hint(text, pos, junk) {
        return hint;
    }
    if let Some(slip) = super::expected::after_complete(text, junk) {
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
        Err(error) => super::expected::diagnostic(text, pos, &error, ends.then_some(junk)),
        Ok(_) => super::expected::left_over(text, junk),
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
        if super::lexical::starts_statement(trimmed) {
            return line_start + (line.len() - trimmed.len());
        }
        match line.find('\n') {
            Some(i) => line_start += i + 1,
            None => return text.len(),
        }
    }
}

/// Converts pairs to AST nodes, shifting spans by `base` (the offset of the
/// statement being parsed in the file).
struct Converter<'s> {
    base: usize,
    sink: &'s mut Sink,
}

impl Converter<'_> {
    /// The span of a pair, without the blanks and comments pest lets a
    /// repetition swallow at its end (`init x = 1` would otherwise reach
    /// into the next line).
    fn span(&self, pair: &Pair<Rule>) -> Span {
        let span = pair.as_span();
        let len = trimmed_len(pair.as_str());
        Span::new(self.base + span.start(), self.base + span.start() + len)
    }

    fn ident(&self, pair: Pair<Rule>) -> Ident {
        Ident {
            name: pair.as_str().to_string(),
            span: self.span(&pair),
        }
    }

    fn string(pair: Pair<Rule>) -> String {
        pair.into_inner()
            .next()
            .map_or(String::new(), |p| p.as_str().to_string())
    }

    fn unit(&self, pair: Pair<Rule>) -> UnitText {
        let Some(text) = pair.into_inner().next() else {
            return UnitText {
                text: String::new(),
                span: Span::default(),
            };
        };
        let raw = text.as_str();
        let start = self.span(&text).start() + (raw.len() - raw.trim_start().len());
        let trimmed = raw.trim();
        UnitText {
            text: trimmed.to_string(),
            span: Span::new(start, start + trimmed.len()),
        }
    }

    /// Unit and description that may follow a definition.
    fn trailing<'i>(
        &self,
        pairs: impl Iterator<Item = Pair<'i, Rule>>,
    ) -> (Option<UnitText>, Option<String>) {
        let mut unit = None;
        let mut description = None;
        for pair in pairs {
            match pair.as_rule() {
                Rule::unit => unit = Some(self.unit(pair)),
                Rule::string => description = Some(Self::string(pair)),
                _ => {}
            }
        }
        (unit, description)
    }

    fn item(&mut self, pair: Pair<Rule>) -> Option<Item> {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let mut inner = pair.into_inner().filter(|p| !is_keyword(p.as_rule()));
        Some(match rule {
            Rule::model_decl => {
                let name = self.ident(inner.next()?);
                let description = inner.next().map(Self::string);
                Item::Model(ModelDecl {
                    name,
                    description,
                    span,
                })
            }
            Rule::param_decl => {
                let name = self.ident(inner.next()?);
                let (value, unit, description) = self.optional_value(inner);
                Item::Param(Box::new(ParamDecl {
                    name,
                    value,
                    unit,
                    declared: None,
                    description,
                    span,
                }))
            }
            Rule::input_decl => {
                let name = self.ident(inner.next()?);
                let (default, unit, description) = self.optional_value(inner);
                Item::Input(Box::new(InputDecl {
                    name,
                    default,
                    unit,
                    description,
                    span,
                }))
            }
            Rule::import_decl => self.import(inner, span)?,
            Rule::instance_decl => self.instance(inner, span)?,
            Rule::for_decl => self.for_loop(inner, span)?,
            Rule::let_decl => self.let_signal(inner, span)?,
            Rule::fn_decl => self.function(inner, span)?,
            Rule::junction_decl => self.junction(inner, span)?,
            Rule::table_decl => self.table(inner, span)?,
            Rule::stop_decl => Item::Stop(StopDecl {
                condition: self.expr(inner.next()?),
                span,
            }),
            Rule::element_decl => self.element(inner, span)?,
            Rule::bond_decl => self.bond(inner, span)?,
            Rule::init_decl => self.init(inner, span)?,
            Rule::output_decl => {
                let name = self.ident(inner.next()?);
                let value = self.expr(inner.next()?);
                let (unit, description) = self.trailing(inner);
                Item::Output(Box::new(OutputDecl {
                    name,
                    value,
                    unit,
                    description,
                    span,
                }))
            }
            Rule::sim_decl => self.sim(inner, span)?,
            Rule::submodel_decl => self.submodel(inner, span)?,
            Rule::use_decl => {
                let submodel = self.ident(inner.next()?);
                let instance = self.ident(inner.next()?);
                Item::Use(UseDecl {
                    submodel,
                    instance,
                    span,
                })
            }
            _ => return None,
        })
    }

    /// An optional `= value`, then a unit and a description.
    fn optional_value<'i>(
        &mut self,
        pairs: impl Iterator<Item = Pair<'i, Rule>>,
    ) -> (Option<Expr>, Option<UnitText>, Option<String>) {
        let mut value = None;
        let mut unit = None;
        let mut description = None;
        for pair in pairs {
            match pair.as_rule() {
                Rule::expr => value = Some(self.expr(pair)),
                Rule::unit => unit = Some(self.unit(pair)),
                Rule::string => description = Some(Self::string(pair)),
                _ => {}
            }
        }
        (value, unit, description)
    }

    /// `0 name` or `1 name`, with a description.
    fn junction<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let kind = match inner.next()?.as_str() {
            "0" => JunctionKind::Zero,
            _ => JunctionKind::One,
        };
        let name = self.ident(inner.next()?);
        let description = inner.next().map(Self::string);
        Some(Item::Junction(JunctionDecl {
            kind,
            name,
            description,
            span,
        }))
    }

    /// `init path = value`, with a scale.
    fn init<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let target = self.path(inner.next()?);
        let value = self.expr(inner.next()?);
        let scale = inner.next().and_then(|p| self.scale(p));
        Some(Item::Init(Box::new(InitDecl {
            target,
            value,
            scale,
            span,
        })))
    }

    /// `let name = value [unit] "description"`.
    fn let_signal<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let name = self.ident(inner.next()?);
        let value = self.expr(inner.next()?);
        let (unit, description) = self.trailing(inner);
        Some(Item::Let(Box::new(LetDecl {
            name,
            value,
            unit,
            declared: None,
            description,
            span,
        })))
    }

    /// `import "file"` or `import std.module`.
    fn import<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let target = inner.next()?;
        let target = match target.as_rule() {
            Rule::string => {
                let string_span = self.span(&target);
                ImportTarget::File(Self::string(target), string_span)
            }
            _ => ImportTarget::Module(self.path(target)),
        };
        Some(Item::Import(ImportDecl { target, span }))
    }

    /// `for i in a..b { ... }`: the items of its body.
    fn for_loop<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let var = self.ident(inner.next()?);
        let from = self.index_expr(inner.next()?);
        let to = self.index_expr(inner.next()?);
        let items = inner.filter_map(|pair| self.item(pair)).collect();
        Some(Item::For(ForDecl {
            var,
            from,
            to,
            items,
            span,
        }))
    }

    /// `fn name(args) = body`.
    fn function<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let name = self.ident(inner.next()?);
        let mut params = Vec::new();
        let mut body = None;
        let mut description = None;
        for pair in inner {
            match pair.as_rule() {
                Rule::fn_params => {
                    params = pair.into_inner().map(|p| self.ident(p)).collect();
                }
                Rule::expr => body = Some(self.expr(pair)),
                Rule::string => description = Some(Self::string(pair)),
                _ => {}
            }
        }
        Some(Item::Function(FnDecl {
            name,
            params,
            body: body?,
            description,
            span,
        }))
    }

    /// `sim { key = value; ... }`.
    fn sim<'i>(&mut self, inner: impl Iterator<Item = Pair<'i, Rule>>, span: Span) -> Option<Item> {
        let mut settings = Vec::new();
        for setting in inner {
            let setting_span = self.span(&setting);
            let mut parts = setting.into_inner();
            let key = self.path(parts.next()?);
            let value = self.expr(parts.next()?);
            settings.push(Setting {
                key,
                value,
                span: setting_span,
            });
        }
        Some(Item::Sim(SimDecl { settings, span }))
    }

    /// `submodel Name(ports) "description" { ... }`.
    fn submodel<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let name = self.ident(inner.next()?);
        let mut ports = Vec::new();
        let mut description = None;
        let mut items = Vec::new();
        for pair in inner {
            match pair.as_rule() {
                Rule::port_list => {
                    ports = pair.into_inner().map(|p| self.ident(p)).collect();
                }
                Rule::string => description = Some(Self::string(pair)),
                _ => items.extend(self.item(pair)),
            }
        }
        Some(Item::Submodel(SubmodelDecl {
            name,
            ports,
            description,
            items,
            span,
        }))
    }

    fn instance<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let submodel = self.ident(inner.next()?);
        let mut name_parts = inner.next()?.into_inner();
        let name = self.ident(name_parts.next()?);
        let index = name_parts.next().map(|pair| {
            let rule = pair.as_rule();
            let mut bounds = pair.into_inner().map(|p| self.index_expr(p));
            let first = bounds.next();
            let second = bounds.next();
            match (rule, first, second) {
                (Rule::range, Some(from), Some(to)) => InstanceIndex::Range(from, to),
                (_, Some(one), _) => InstanceIndex::One(one),
                _ => InstanceIndex::One(IndexExpr {
                    kind: IndexKind::Int(0),
                    span: name.span,
                }),
            }
        });
        let mut args = Vec::new();
        let mut description = None;
        for pair in inner {
            match pair.as_rule() {
                Rule::instance_args => {
                    for arg in pair.into_inner() {
                        let arg_span = self.span(&arg);
                        let mut parts = arg.into_inner();
                        let name = self.ident(parts.next()?);
                        let value = self.expr(parts.next()?);
                        let unit = parts.next().map(|u| self.unit(u));
                        args.push(Arg {
                            name,
                            value,
                            unit,
                            span: arg_span,
                        });
                    }
                }
                Rule::string => description = Some(Self::string(pair)),
                _ => {}
            }
        }
        Some(Item::Instance(Box::new(InstanceDecl {
            submodel,
            name,
            index,
            args,
            description,
            span,
        })))
    }

    /// An index expression (`index_expr`, or the `index` around one), with
    /// `*` binding tighter than `+` and `-`.
    fn index_expr(&self, pair: Pair<Rule>) -> IndexExpr {
        let span = self.span(&pair);
        if pair.as_rule() == Rule::index {
            return match pair.into_inner().next() {
                Some(inner) => self.index_expr(inner),
                None => IndexExpr {
                    kind: IndexKind::Int(0),
                    span,
                },
            };
        }
        // A sum of products, each a list.
        let mut sum: Vec<(bool, IndexExpr)> = Vec::new();
        let mut product: Vec<IndexExpr> = Vec::new();
        let mut negative = false;
        let close =
            |sum: &mut Vec<(bool, IndexExpr)>, product: &mut Vec<IndexExpr>, negative: bool| {
                let term = match product.len() {
                    1 => product.pop().expect("one factor"),
                    _ => {
                        let factors = std::mem::take(product);
                        let at = factors
                            .first()
                            .zip(factors.last())
                            .map_or(span, |(a, b)| a.span.to(b.span));
                        IndexExpr {
                            kind: IndexKind::Product(factors),
                            span: at,
                        }
                    }
                };
                sum.push((negative, term));
            };
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::index_op => match part.as_str() {
                    "*" => {}
                    op => {
                        close(&mut sum, &mut product, negative);
                        negative = op == "-";
                    }
                },
                Rule::index_int => {
                    let part_span = self.span(&part);
                    product.push(IndexExpr {
                        // A literal too large for an index is caught by the
                        // elaborator's range checks.
                        kind: IndexKind::Int(part.as_str().parse().unwrap_or(i64::MAX)),
                        span: part_span,
                    });
                }
                Rule::ident => {
                    let ident = self.ident(part);
                    product.push(IndexExpr {
                        span: ident.span,
                        kind: IndexKind::Var(ident),
                    });
                }
                _ => product.push(self.index_expr(part)),
            }
        }
        if product.is_empty() {
            return IndexExpr {
                kind: IndexKind::Int(0),
                span,
            };
        }
        close(&mut sum, &mut product, negative);
        if sum.len() == 1 && !sum[0].0 {
            return sum.pop().expect("one term").1;
        }
        IndexExpr {
            kind: IndexKind::Sum(sum),
            span,
        }
    }

    fn element<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let kind = ElementKind::from_keyword(inner.next()?.as_str())?;
        let name = self.ident(inner.next()?);
        let mut ports = Vec::new();
        let mut body = None;
        let mut description = None;
        for pair in inner {
            match pair.as_rule() {
                Rule::port_list => ports = pair.into_inner().map(|p| self.ident(p)).collect(),
                Rule::element_value => {
                    body = Some(ElementBody::Value(self.expr(pair.into_inner().next()?)));
                }
                Rule::law_block => {
                    let mut laws = Vec::new();
                    for law in pair.into_inner() {
                        if let Some(law) = self.law(law) {
                            laws.push(law);
                        }
                    }
                    body = Some(ElementBody::Laws(laws));
                }
                Rule::string => description = Some(Self::string(pair)),
                _ => {}
            }
        }
        Some(Item::Element(ElementDecl {
            kind,
            name,
            ports,
            body: body?,
            description,
            span,
        }))
    }

    fn table<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let name = self.ident(inner.next()?);
        let mut points = None;
        let mut method = None;
        let mut unit = None;
        let mut description = None;
        for pair in inner {
            match pair.as_rule() {
                Rule::table_points => {
                    let mut list = Vec::new();
                    for point in pair.into_inner() {
                        let mut numbers = point.into_inner();
                        let (x, x_span) = self.signed_number(numbers.next()?);
                        let (y, y_span) = self.signed_number(numbers.next()?);
                        list.push(TablePoint {
                            x,
                            y,
                            x_span,
                            y_span,
                        });
                    }
                    points = Some(TablePoints::Inline(list));
                }
                Rule::table_file => {
                    let file_span = self.span(&pair);
                    let mut parts = pair.into_inner().filter(|p| !is_keyword(p.as_rule()));
                    let path_pair = parts.next()?;
                    let path_span = self.span(&path_pair);
                    let path = Self::string(path_pair);
                    let x = self.column(parts.next()?)?;
                    let y = self.column(parts.next()?)?;
                    points = Some(TablePoints::File(TableFile {
                        path,
                        path_span,
                        x,
                        y,
                        span: file_span,
                    }));
                }
                Rule::table_method => {
                    let m = if pair.as_str() == "cubic" {
                        Interpolation::Cubic
                    } else {
                        Interpolation::Linear
                    };
                    method = Some((m, self.span(&pair)));
                }
                Rule::unit => unit = Some(self.unit(pair)),
                Rule::string => description = Some(Self::string(pair)),
                _ => {}
            }
        }
        Some(Item::Table(Box::new(TableDecl {
            name,
            points: points?,
            method,
            unit,
            description,
            span,
        })))
    }

    /// `-0.5`: a number of a table, with its span.
    fn signed_number(&mut self, pair: Pair<Rule>) -> (f64, Span) {
        let span = self.span(&pair);
        let text = pair.as_str();
        let negative = text.starts_with('-');
        let digits = pair.into_inner().next().map_or(span, |p| self.span(&p));
        let body = text.trim_start_matches('-').trim_start();
        let value = self.number(body, digits);
        (if negative { -value } else { value }, span)
    }

    /// A column of a table's file: `"xv"` or `2`.
    fn column(&self, pair: Pair<Rule>) -> Option<Column> {
        let span = self.span(&pair);
        let part = pair.into_inner().next()?;
        let key = match part.as_rule() {
            Rule::column_number => ColumnKey::Number(part.as_str().parse().unwrap_or(usize::MAX)),
            _ => ColumnKey::Header(Self::string(part)),
        };
        Some(Column { key, span })
    }

    fn law(&mut self, pair: Pair<Rule>) -> Option<Law> {
        let span = self.span(&pair);
        let mut inner = pair.into_inner();
        let target_pair = inner.next()?;
        let (target, derivative) = match target_pair.as_rule() {
            Rule::der_target => {
                let port_var = target_pair
                    .into_inner()
                    .find(|p| p.as_rule() == Rule::port_var)?;
                (self.port_var(port_var)?, true)
            }
            _ => (self.port_var(target_pair)?, false),
        };
        let value = self.expr(inner.next()?);
        Some(Law {
            target,
            derivative,
            value,
            span,
        })
    }

    fn port_var(&mut self, pair: Pair<Rule>) -> Option<PortVar> {
        let span = self.span(&pair);
        let mut port = None;
        let mut var = None;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::ident => port = Some(self.ident(part)),
                Rule::var_letter => var = PortVariable::from_letter(part.as_str()),
                _ => {}
            }
        }
        Some(PortVar {
            port,
            var: var?,
            span,
        })
    }

    fn bond<'i>(
        &mut self,
        mut inner: impl Iterator<Item = Pair<'i, Rule>>,
        span: Span,
    ) -> Option<Item> {
        let mut name_parts = inner.next()?.into_inner();
        let id = self.bond_id(name_parts.next()?);
        let index = name_parts.next().map(|p| self.index_expr(p));
        let tail = self.endpoint(inner.next()?)?;
        let arrow = inner.next()?;
        let arrow_span = self.span(&arrow);
        let stroke = match arrow.into_inner().next()?.as_rule() {
            Rule::stroke_tail => Some(StrokeEnd::Tail),
            Rule::stroke_head => Some(StrokeEnd::Head),
            _ => None,
        };
        let head = self.endpoint(inner.next()?)?;
        let (unit, description) = self.trailing(inner);
        Some(Item::Bond(BondDecl {
            id,
            tail,
            head,
            stroke,
            arrow_span,
            more: BondMore::boxed(index, unit, description),
            span,
        }))
    }

    fn endpoint(&mut self, pair: Pair<Rule>) -> Option<Endpoint> {
        let span = self.span(&pair);
        let mut node = None;
        let mut index = None;
        let mut port = None;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::index => index = Some(self.index_expr(part)),
                Rule::port_name => port = Some(self.ident(part)),
                _ => node = Some(self.ident(part)),
            }
        }
        Some(Endpoint::new(node?, index, port, span))
    }

    /// `nominal v` or `atol v` of an `init`.
    fn scale(&mut self, pair: Pair<Rule>) -> Option<ScaleDecl> {
        let span = self.span(&pair);
        let mut inner = pair.into_inner();
        let kind = match inner.next()?.as_rule() {
            Rule::kw_atol => ScaleKind::Atol,
            _ => ScaleKind::Nominal,
        };
        let value = self.expr(inner.next()?);
        let unit = inner.next().map(|p| self.unit(p));
        Some(ScaleDecl {
            kind,
            value,
            unit,
            span,
        })
    }

    /// A dotted name whose segments are names (or bond ids) and indices.
    fn path(&self, pair: Pair<Rule>) -> Path {
        let span = self.span(&pair);
        // Most paths are one name: room for one, not the four a first
        // push makes (a path is kept in the AST until the graph is built).
        let mut segments = Vec::with_capacity(1);
        let mut indices = Vec::new();
        for part in pair.into_inner() {
            if part.as_rule() == Rule::index {
                if let Some(last) = segments.len().checked_sub(1) {
                    indices.push((last, self.index_expr(part)));
                }
            } else {
                segments.push(self.ident(part));
            }
        }
        Path {
            segments,
            indices,
            span,
        }
    }

    /// An expression from its flat pair sequence `prefix* primary (infix
    /// prefix* primary)*`, by operator precedence without recursion (a
    /// flat sum of any length, or a long run of prefix operators, costs no
    /// stack); only a parenthesis, a call or an `if` recurses, and the
    /// lexical scan bounds their nesting.
    fn expr(&mut self, pair: Pair<Rule>) -> Expr {
        crate::stack::guard(|| self.expr_here(pair))
    }

    fn expr_here(&mut self, pair: Pair<Rule>) -> Expr {
        let span = self.span(&pair);
        let mut operands: Vec<Expr> = Vec::new();
        let mut operators: Vec<Pending> = Vec::new();
        for part in pair.into_inner() {
            let rule = part.as_rule();
            if let Some(op) = prefix_op(rule) {
                let start = self.base + part.as_span().start();
                operators.push(Pending::Prefix(op, start));
            } else if let Some((op, precedence, right)) = infix_op(rule) {
                while let Some(top) = operators.last() {
                    let top_precedence = top.precedence();
                    if top_precedence > precedence || (top_precedence == precedence && !right) {
                        let top = operators.pop().expect("just seen");
                        apply(top, &mut operands);
                    } else {
                        break;
                    }
                }
                operators.push(Pending::Infix(op, precedence));
            } else {
                operands.push(self.primary(part));
            }
        }
        while let Some(top) = operators.pop() {
            apply(top, &mut operands);
        }
        match operands.pop() {
            Some(mut result) if operands.is_empty() => Expr {
                kind: result.take_kind(),
                span: if result.span == Span::default() {
                    span
                } else {
                    result.span
                },
            },
            _ => Expr {
                kind: ExprKind::Number(f64::NAN),
                span,
            },
        }
    }

    fn primary(&mut self, pair: Pair<Rule>) -> Expr {
        let span = self.span(&pair);
        let kind = match pair.as_rule() {
            Rule::number => ExprKind::Number(self.number(pair.as_str(), span)),
            Rule::path => ExprKind::Path(self.path(pair)),
            Rule::bond_var => {
                let mut inner = pair.into_inner();
                let letter = inner.next().map_or("e", |p| p.as_str());
                let var = if letter == "f" {
                    PortVariable::Flow
                } else {
                    PortVariable::Effort
                };
                let bond = match inner.next() {
                    Some(bond_ref) => self.bond_path(bond_ref),
                    None => Path {
                        segments: vec![Ident {
                            name: String::new(),
                            span,
                        }],
                        indices: Vec::new(),
                        span,
                    },
                };
                ExprKind::BondVar { var, bond }
            }
            Rule::call => {
                let mut inner = pair.into_inner();
                let name = inner.next().map_or(
                    Ident {
                        name: String::new(),
                        span,
                    },
                    |p| self.ident(p),
                );
                let args = inner.map(|p| self.expr(p)).collect();
                ExprKind::Call { name, args }
            }
            Rule::if_expr => return self.if_chain(pair),
            Rule::expr => {
                let mut inner = self.expr(pair);
                return Expr {
                    kind: inner.take_kind(),
                    span,
                };
            }
            _ => ExprKind::Number(f64::NAN),
        };
        Expr { kind, span }
    }

    /// `if c1 { a1 } else if c2 { a2 } ... else { b }`: the chain is a flat
    /// repetition in the grammar; it nests in the AST from the end.
    fn if_chain(&mut self, pair: Pair<Rule>) -> Expr {
        let span = self.span(&pair);
        let end = span.end();
        let mut branches = Vec::new();
        let mut start = span.start();
        let mut pending: Option<Expr> = None;
        let mut otherwise = None;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::kw_if => start = self.base + part.as_span().start(),
                Rule::kw_else => {}
                _ => {
                    let value = self.expr(part);
                    match pending.take() {
                        None => pending = Some(value),
                        Some(cond) => branches.push((start, cond, value)),
                    }
                }
            }
        }
        // What remains pending is the final `else` block.
        if let Some(value) = pending {
            otherwise = Some(value);
        }
        let mut result = otherwise.unwrap_or(Expr {
            kind: ExprKind::Number(f64::NAN),
            span,
        });
        while let Some((start, cond, then)) = branches.pop() {
            result = Expr {
                kind: ExprKind::If {
                    cond: Box::new(cond),
                    then: Box::new(then),
                    otherwise: Box::new(result),
                },
                span: Span::new(start, end),
            };
        }
        result
    }

    /// A number literal's value; a literal that overflows to infinity or
    /// underflows to zero is `E0002`.
    fn number(&mut self, text: &str, span: Span) -> f64 {
        let value: f64 = text.parse().unwrap_or(f64::INFINITY);
        let nonzero_digits = text
            .split(['e', 'E'])
            .next()
            .is_some_and(|mantissa| mantissa.bytes().any(|b| (b'1'..=b'9').contains(&b)));
        if !value.is_finite() {
            self.sink.push(
                Diagnostic::error(codes::BAD_NUMBER, "number literal is out of range")
                    .with_primary(span, "too large for a 64-bit float")
                    .with_note("numbers must be finite: at most about 1.8e308"),
            );
        } else if value == 0.0 && nonzero_digits {
            self.sink.push(
                Diagnostic::error(codes::BAD_NUMBER, "number literal is out of range")
                    .with_primary(span, "too small for a 64-bit float: it would be 0")
                    .with_note("the smallest positive 64-bit float is about 4.9e-324")
                    .with_help("write 0 if zero is meant"),
            );
        }
        value
    }

    /// A bond's number or name. A number is read as a number: `01` is bond
    /// `1` (the span keeps what was written).
    /// A bond's name after the instances it lies in (`piston.8`, `c[3]`),
    /// its number read as a number.
    fn bond_path(&self, pair: Pair<Rule>) -> Path {
        let span = self.span(&pair);
        let mut segments = Vec::new();
        let mut indices = Vec::new();
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::index => {
                    if let Some(last) = segments.len().checked_sub(1) {
                        indices.push((last, self.index_expr(part)));
                    }
                }
                Rule::bond_id => segments.push(self.bond_id(part)),
                _ => segments.push(self.ident(part)),
            }
        }
        Path {
            segments,
            indices,
            span,
        }
    }

    fn bond_id(&self, pair: Pair<Rule>) -> Ident {
        let text = pair.as_str();
        let name = if text.bytes().all(|b| b.is_ascii_digit()) {
            let trimmed = text.trim_start_matches('0');
            if trimmed.is_empty() { "0" } else { trimmed }.to_string()
        } else {
            text.to_string()
        };
        Ident {
            name,
            span: self.span(&pair),
        }
    }
}

/// An operator waiting for its right operand.
#[derive(Clone, Copy)]
enum Pending {
    /// A prefix operator and the start of its text.
    Prefix(UnaryOp, usize),
    /// An infix operator and its precedence.
    Infix(BinaryOp, u8),
}

/// Unary minus and not bind tighter than every infix operator but `^`.
const PREFIX_PRECEDENCE: u8 = 7;

impl Pending {
    fn precedence(self) -> u8 {
        match self {
            Pending::Prefix(..) => PREFIX_PRECEDENCE,
            Pending::Infix(_, p) => p,
        }
    }
}

fn prefix_op(rule: Rule) -> Option<UnaryOp> {
    match rule {
        Rule::neg => Some(UnaryOp::Neg),
        Rule::not => Some(UnaryOp::Not),
        _ => None,
    }
}

/// An infix operator, its precedence and whether it is right associative.
fn infix_op(rule: Rule) -> Option<(BinaryOp, u8, bool)> {
    Some(match rule {
        Rule::or => (BinaryOp::Or, 1, false),
        Rule::and => (BinaryOp::And, 2, false),
        Rule::eq => (BinaryOp::Eq, 3, false),
        Rule::ne => (BinaryOp::Ne, 3, false),
        Rule::lt => (BinaryOp::Lt, 4, false),
        Rule::le => (BinaryOp::Le, 4, false),
        Rule::gt => (BinaryOp::Gt, 4, false),
        Rule::ge => (BinaryOp::Ge, 4, false),
        Rule::add => (BinaryOp::Add, 5, false),
        Rule::sub => (BinaryOp::Sub, 5, false),
        Rule::mul => (BinaryOp::Mul, 6, false),
        Rule::div => (BinaryOp::Div, 6, false),
        Rule::pow => (BinaryOp::Pow, 8, true),
        _ => return None,
    })
}

/// Applies an operator to the operands on top of the stack.
fn apply(op: Pending, operands: &mut Vec<Expr>) {
    let nan = || Expr {
        kind: ExprKind::Number(f64::NAN),
        span: Span::default(),
    };
    let expr = match op {
        Pending::Prefix(op, start) => {
            let operand = operands.pop().unwrap_or_else(nan);
            Expr {
                span: Span::new(start, operand.span.end().max(start)),
                kind: ExprKind::Unary(op, Box::new(operand)),
            }
        }
        Pending::Infix(op, _) => {
            let rhs = operands.pop().unwrap_or_else(nan);
            let lhs = operands.pop().unwrap_or_else(nan);
            Expr {
                span: lhs.span.to(rhs.span),
                kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)),
            }
        }
    };
    operands.push(expr);
}

/// The length of `text` without trailing blanks and comments. A `#` inside a
/// description in quotes or a unit in brackets does not start a comment.
fn trimmed_len(text: &str) -> usize {
    let mut end = text.trim_end().len();
    if !text.contains('#') {
        return end;
    }
    loop {
        let line_start = text[..end].rfind('\n').map_or(0, |i| i + 1);
        let mut in_string = false;
        let mut in_unit = false;
        let mut comment = None;
        for (i, c) in text[line_start..end].char_indices() {
            match c {
                '"' if !in_unit => in_string = !in_string,
                '[' if !in_string => in_unit = true,
                ']' if !in_string => in_unit = false,
                '#' if !in_string && !in_unit => {
                    comment = Some(line_start + i);
                    break;
                }
                _ => {}
            }
        }
        match comment {
            Some(start) => end = text[..start].trim_end().len(),
            None => return end,
        }
    }
}

fn is_keyword(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::kw_model
            | Rule::kw_param
            | Rule::kw_fn
            | Rule::kw_let
            | Rule::kw_bond
            | Rule::kw_init
            | Rule::kw_output
            | Rule::kw_sim
            | Rule::kw_submodel
            | Rule::kw_use
            | Rule::kw_as
            | Rule::kw_if
            | Rule::kw_else
            | Rule::kw_der
            | Rule::kw_import
            | Rule::kw_input
            | Rule::kw_for
            | Rule::kw_in
            | Rule::kw_table
            | Rule::kw_stop
            | Rule::kw_when
            | Rule::kw_csv
    )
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
