//! Elements with their values or laws, tables (inline or from a file)
//! and bonds with their endpoints, into AST items.

use super::names::is_keyword;
use super::{Converter, Rule};
use crate::syntax::ast::*;
use pest::iterators::Pair;

impl Converter<'_> {
    pub(super) fn element<'i>(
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
            body: body?,
            more: ElementMore::boxed(ports, description),
            span,
        }))
    }

    pub(super) fn table<'i>(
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

    pub(super) fn bond<'i>(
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
    pub(super) fn scale(&mut self, pair: Pair<Rule>) -> Option<ScaleDecl> {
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
}
