//! Bonds: their two ends, the causal stroke and the rare parts (an index,
//! a unit, a description) boxed apart so that a bond stays small.

use super::{Ident, IndexExpr, Span, UnitText};

/// Where a causal stroke was written on a bond.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StrokeEnd {
    /// `|->`: the tail receives the effort.
    Tail,
    /// `->|`: the head receives the effort.
    Head,
}

/// One end of a bond: a junction, an element, an element's port, or a
/// port of an instance (`piston.p_in`, `cell[i].left`).
#[derive(Debug, Clone, PartialEq)]
pub struct Endpoint {
    /// The junction, element or instance named.
    pub node: Ident,
    /// The index, the port and the span of the whole end, if an index or a
    /// port is written (most ends write neither) or the end's span is not
    /// its node's: boxed together, because a bond statement is the most
    /// common one (the size of every [`Item`](super::Item)). `None` when
    /// the end is its node's name alone; read them with [`Endpoint::index`],
    /// [`Endpoint::port`] and [`Endpoint::span`].
    pub more: Option<Box<EndpointMore>>,
}

/// The rarely written parts of an [`Endpoint`].
#[derive(Debug, Clone, PartialEq)]
pub struct EndpointMore {
    /// The index of an instance of an array: `cell[i]`.
    pub index: Option<IndexExpr>,
    /// The port named: `piston.p_in`.
    pub port: Option<Ident>,
    /// The whole end, from the node to its port.
    pub span: Span,
}

impl Endpoint {
    /// An end from its parts, boxing the index, the port and the span only
    /// if an index or a port is given or `span` is not the node's.
    pub fn new(node: Ident, index: Option<IndexExpr>, port: Option<Ident>, span: Span) -> Self {
        let more = (index.is_some() || port.is_some() || span != node.span)
            .then(|| Box::new(EndpointMore { index, port, span }));
        Endpoint { node, more }
    }

    /// The whole end, from the node to its port.
    pub fn span(&self) -> Span {
        self.more.as_ref().map_or(self.node.span, |m| m.span)
    }

    /// The index of an instance of an array: `cell[i]`.
    pub fn index(&self) -> Option<&IndexExpr> {
        self.more.as_ref()?.index.as_ref()
    }

    /// The port named, if any.
    pub fn port(&self) -> Option<&Ident> {
        self.more.as_ref()?.port.as_ref()
    }
}

/// `bond id: tail -> head "description"`.
#[derive(Debug, Clone, PartialEq)]
pub struct BondDecl {
    /// The bond's number or name.
    pub id: Ident,
    /// Where the power comes from.
    pub tail: Endpoint,
    /// Where the power goes.
    pub head: Endpoint,
    /// The causal stroke the author expects, if given.
    pub stroke: Option<StrokeEnd>,
    /// The span of the arrow.
    pub arrow_span: Span,
    /// The index, the units and the description, if written (most bonds
    /// write none): boxed together, to keep [`Item`](super::Item) small. `None` when all
    /// three are absent; read them with [`BondDecl::index`],
    /// [`BondDecl::unit`] and [`BondDecl::description`].
    pub more: Option<Box<BondMore>>,
    /// The whole statement.
    pub span: Span,
}

/// The rarely written parts of a [`BondDecl`]; at least one is `Some`.
#[derive(Debug, Clone, PartialEq)]
pub struct BondMore {
    /// The index of a bond written in a `for` loop: `bond c[i]: ...`.
    pub index: Option<IndexExpr>,
    /// `[Pa, m^3/s]`: the units of the bond's effort and flow.
    pub unit: Option<UnitText>,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
}

impl BondMore {
    /// The box of the given parts, or `None` if all three are absent.
    pub fn boxed(
        index: Option<IndexExpr>,
        unit: Option<UnitText>,
        description: Option<String>,
    ) -> Option<Box<BondMore>> {
        let any = index.is_some() || unit.is_some() || description.is_some();
        any.then(|| {
            Box::new(BondMore {
                index,
                unit,
                description,
            })
        })
    }
}

impl BondDecl {
    /// The index of a bond written in a `for` loop.
    pub fn index(&self) -> Option<&IndexExpr> {
        self.more.as_ref()?.index.as_ref()
    }

    /// The units of the bond's effort and flow, if given.
    pub fn unit(&self) -> Option<&UnitText> {
        self.more.as_ref()?.unit.as_ref()
    }

    /// The description, if given.
    pub fn description(&self) -> Option<&String> {
        self.more.as_ref()?.description.as_ref()
    }
}
