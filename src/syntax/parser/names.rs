//! The leaves of the AST: spans, names, strings, units, index
//! expressions and dotted paths (bond paths among them).
//!
//! A span never takes in the blanks and comments pest lets a repetition
//! swallow at its end.

use super::{Converter, Rule};
use crate::syntax::ast::*;
use pest::iterators::Pair;

impl Converter<'_> {
    /// The span of a pair, without the blanks and comments pest lets a
    /// repetition swallow at its end (`init x = 1` would otherwise reach
    /// into the next line).
    pub(super) fn span(&self, pair: &Pair<Rule>) -> Span {
        let span = pair.as_span();
        let len = trimmed_len(pair.as_str());
        Span::new(self.base + span.start(), self.base + span.start() + len)
    }

    pub(super) fn ident(&self, pair: Pair<Rule>) -> Ident {
        Ident {
            name: pair.as_str().to_string(),
            span: self.span(&pair),
        }
    }

    pub(super) fn string(pair: Pair<Rule>) -> String {
        pair.into_inner()
            .next()
            .map_or(String::new(), |p| p.as_str().to_string())
    }

    pub(super) fn unit(&self, pair: Pair<Rule>) -> UnitText {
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
    pub(super) fn trailing<'i>(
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

    /// An index expression (`index_expr`, or the `index` around one), with
    /// `*` binding tighter than `+` and `-`.
    pub(super) fn index_expr(&self, pair: Pair<Rule>) -> IndexExpr {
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

    /// A dotted name whose segments are names and indices; in a bond's
    /// path (`piston.8`, `c[3].b`, a `bond_ref`) the last segment is a
    /// bond's number or name (`bond_id`).
    pub(super) fn path(&self, pair: Pair<Rule>) -> Path {
        let span = self.span(&pair);
        // Most paths are one name: room for one, not the four a first
        // push makes (a path is kept in the AST until the graph is built).
        let mut segments = Vec::with_capacity(1);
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

    /// A bond's number or name. A number is read as a number: `01` is bond
    /// `1` (the span keeps what was written).
    pub(super) fn bond_id(&self, pair: Pair<Rule>) -> Ident {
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

pub(super) fn is_keyword(rule: Rule) -> bool {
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
