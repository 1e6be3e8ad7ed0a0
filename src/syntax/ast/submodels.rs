//! Submodels and what builds models from them: instances (one, or an
//! array over an index range), `for` loops, `use` and `import`, and the
//! integer index expressions they take.

use super::{Expr, Ident, Item, Path, Span, UnitText};

/// `submodel Name(ports) "description" { items }`: a reusable part.
#[derive(Debug, Clone, PartialEq)]
pub struct SubmodelDecl {
    /// The submodel's name, which instances write before theirs.
    pub name: Ident,
    /// The power ports.
    pub ports: Vec<Ident>,
    /// The quoted text after the ports, without its quotes.
    pub description: Option<String>,
    /// Its body, expanded once per instance.
    pub items: Vec<Item>,
    /// The whole definition, from `submodel` to the closing brace.
    pub span: Span,
}

/// `Submodel name(arg = value, ...) "description"`, `Submodel name[1..10]`.
#[derive(Debug, Clone, PartialEq)]
pub struct InstanceDecl {
    /// The submodel instantiated.
    pub submodel: Ident,
    /// The instance's name, which prefixes the names of its parts.
    pub name: Ident,
    /// `[i]` for one instance of an array, `[1..10]` for the whole array.
    pub index: Option<InstanceIndex>,
    /// The values given to parameters and inputs, in source order.
    pub args: Vec<Arg>,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
    /// The whole statement.
    pub span: Span,
}

/// The index of an instance of an array: one (`cell[i]`) or a range (`cell[1..10]`).
#[derive(Debug, Clone, PartialEq)]
pub enum InstanceIndex {
    /// `[i]`: one instance of an array, in a loop or by number.
    One(IndexExpr),
    /// `[from..to]`: the instances `from` to `to`, both included.
    Range(IndexExpr, IndexExpr),
}

/// `name = value` in an instance: a parameter or an input of the submodel.
#[derive(Debug, Clone, PartialEq)]
pub struct Arg {
    /// The parameter or input set.
    pub name: Ident,
    /// The value, written in the scope of the instance's parent.
    pub value: Expr,
    /// `[mm]` in `d = 2.5 [mm]`: the unit the value is in.
    pub unit: Option<UnitText>,
    /// The whole argument.
    pub span: Span,
}

/// `for var in from..to { items }`, both ends included.
#[derive(Debug, Clone, PartialEq)]
pub struct ForDecl {
    /// The loop variable.
    pub var: Ident,
    /// The first value.
    pub from: IndexExpr,
    /// The last value, included.
    pub to: IndexExpr,
    /// The body, expanded once per value.
    pub items: Vec<Item>,
    /// The whole loop.
    pub span: Span,
}

/// `use Submodel as instance` (reserved: an instance is written `Submodel instance(...)`).
#[derive(Debug, Clone, PartialEq)]
pub struct UseDecl {
    /// The submodel named.
    pub submodel: Ident,
    /// The instance's name.
    pub instance: Ident,
    /// The whole statement.
    pub span: Span,
}

/// `import "file.bg"` or `import std.hydraulics`.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportDecl {
    /// The file or the library module.
    pub target: ImportTarget,
    /// The whole statement.
    pub span: Span,
}

/// What an import names.
#[derive(Debug, Clone, PartialEq)]
pub enum ImportTarget {
    /// A file, relative to the importing file: the path as written and the
    /// span of the string.
    File(String, Span),
    /// A module of the built-in library: `std.hydraulics`.
    Module(Path),
}

/// An integer expression of numbers and loop variables: an index or a
/// bound of a range.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexExpr {
    /// The shape.
    pub kind: IndexKind,
    /// The expression's text.
    pub span: Span,
}

/// The shapes of index expression. Sums and products are lists, not
/// trees, so that only parentheses nest (and the parser bounds those).
#[derive(Debug, Clone, PartialEq)]
pub enum IndexKind {
    /// An integer literal.
    Int(i64),
    /// A loop variable.
    Var(Ident),
    /// `a + b - c`: the terms, each `true` when it is subtracted.
    Sum(Vec<(bool, IndexExpr)>),
    /// `a * b * c`.
    Product(Vec<IndexExpr>),
}
