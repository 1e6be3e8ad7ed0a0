//! The abstract syntax tree of a `.bg` file, exactly as written.
//!
//! Nothing here is resolved: names are strings, and a reference may point at
//! nothing. Every node carries the [`Span`] of its text so that later stages
//! can point diagnostics at the source. The parser is the only producer.
//!
//! The types are in files by what they describe: `decls.rs` the
//! definitions and settings of a model, `tables.rs` tables, `elements.rs`
//! junctions, elements and their laws, `bonds.rs` bonds and their ends,
//! `submodels.rs` submodels, instances, loops and imports with their
//! index expressions, `expr.rs` paths and expressions. All are re-exported
//! here: `ast::X` names every one.

pub use crate::diagnostics::Span;

mod bonds;
mod decls;
mod elements;
mod expr;
mod submodels;
mod tables;

pub use bonds::*;
pub use decls::*;
pub use elements::*;
pub use expr::*;
pub use submodels::*;
pub use tables::*;

/// A name as written, with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The text: as written, or after elaboration the flat name it denotes
    /// (`pilot.C35`).
    pub name: String,
    /// Where the name is written.
    pub span: Span,
}

/// The text of a unit in brackets, `[kg/m^3]`, trimmed, with the span of
/// that text (inside the brackets). `crate::units` reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitText {
    /// The text between the brackets, trimmed of spaces.
    pub text: String,
    /// The span of `text`, inside the brackets.
    pub span: Span,
}

/// A parsed `.bg` file: its statements in source order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Model {
    /// The statements, in source order.
    pub items: Vec<Item>,
}

/// One statement.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `model name "description"`.
    Model(ModelDecl),
    /// `param name = value`; boxed, to keep [`Item`] small.
    Param(Box<ParamDecl>),
    /// `fn name(args) = body`; boxed, to keep [`Item`] small.
    Function(Box<FnDecl>),
    /// `let name = value`; boxed, to keep [`Item`] small.
    Let(Box<LetDecl>),
    /// `table name = ...`; boxed, to keep [`Item`] small.
    Table(Box<TableDecl>),
    /// `0 name` or `1 name`.
    Junction(JunctionDecl),
    /// `R name = value`, `C name { laws }`, ...
    Element(ElementDecl),
    /// `bond id: tail -> head`.
    Bond(BondDecl),
    /// `init path = value`; boxed, to keep [`Item`] small.
    Init(Box<InitDecl>),
    /// `output name = value`; boxed, to keep [`Item`] small.
    Output(Box<OutputDecl>),
    /// `sim { ... }`.
    Sim(SimDecl),
    /// `stop when condition`.
    Stop(StopDecl),
    /// `submodel Name(ports) { items }`.
    Submodel(SubmodelDecl),
    /// `use Submodel as instance` (reserved).
    Use(UseDecl),
    /// `import "file.bg"` or `import std.module`.
    Import(ImportDecl),
    /// `input name = default`, in a submodel; boxed, to keep [`Item`] small.
    Input(Box<InputDecl>),
    /// `Submodel name(args)`: an instance of a submodel; boxed, to keep
    /// [`Item`] small.
    Instance(Box<InstanceDecl>),
    /// `for var in from..to { items }`.
    For(ForDecl),
}

#[cfg(all(test, target_pointer_width = "64"))]
mod tests {
    use super::*;

    /// A model holds one [`Item`] a statement, and most are bonds and
    /// elements: the rare statements and the rare parts of bonds, their
    /// ends and elements are boxed so that no variant is larger than a bond
    /// (issue 15's bytes a bond).
    #[test]
    fn an_item_is_no_larger_than_a_bond() {
        use std::mem::size_of;
        // A bond and its tag: the variants leave no niche for it.
        assert!(size_of::<Item>() <= size_of::<BondDecl>() + 8);
        assert!(size_of::<ElementDecl>() <= size_of::<BondDecl>());
        assert!(size_of::<Item>() <= 152, "{}", size_of::<Item>());
    }
}
