//! Statements into AST items: the dispatch on a statement's rule
//! (`item`), declarations (`param`, `input`, `let`, `fn`, `init`,
//! junctions), imports, `for` loops, `sim`, submodels and instances.
//!
//! A statement whose pairs are not of the grammar's shape gives no item
//! (the parser has reported it already).

use super::names::is_keyword;
use super::{Converter, Rule};
use crate::syntax::ast::*;
use pest::iterators::Pair;

impl Converter<'_> {
    pub(super) fn item(&mut self, pair: Pair<Rule>) -> Option<Item> {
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
        Some(Item::Function(Box::new(FnDecl {
            name,
            params,
            body: body?,
            description,
            span,
        })))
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
}
