//! The definitions of a model (`model`, `param`, `input`, `fn`, `let`,
//! `output`), its `init` and `stop` statements and its `sim` settings, as
//! written: values are expressions, units are text.

use super::{Expr, Ident, Path, Span, UnitText};

/// `model name "description"`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDecl {
    /// The model's name.
    pub name: Ident,
    /// The quoted text after the name, without its quotes.
    pub description: Option<String>,
    /// The whole statement.
    pub span: Span,
}

/// `param name = value [unit] "description"`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDecl {
    /// The parameter's name.
    pub name: Ident,
    /// `None` for a submodel's parameter without a default (`param V [m^3]`).
    pub value: Option<Expr>,
    /// `[unit]`: the unit the value is written in.
    pub unit: Option<UnitText>,
    /// The submodel's own unit when an instance gave the value in another
    /// (`d = 2.5 [mm]`): then `unit` is the instance's, which the value is
    /// in, and this one a claim on its dimension. Never written in a file.
    pub declared: Option<UnitText>,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
    /// The whole statement.
    pub span: Span,
}

/// `input name = default [unit] "description"`: a signal a submodel takes
/// from its instance.
#[derive(Debug, Clone, PartialEq)]
pub struct InputDecl {
    /// The input's name.
    pub name: Ident,
    /// The value when the instance gives none; without one, an instance must.
    pub default: Option<Expr>,
    /// `[unit]`: the unit the value is in.
    pub unit: Option<UnitText>,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
    /// The whole statement.
    pub span: Span,
}

/// `fn name(a, b) = body`.
#[derive(Debug, Clone, PartialEq)]
pub struct FnDecl {
    /// The function's name.
    pub name: Ident,
    /// The names of its arguments, in order.
    pub params: Vec<Ident>,
    /// The body, inlined at each call with the arguments substituted.
    pub body: Expr,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
    /// The whole statement.
    pub span: Span,
}

/// `let name = value [unit] "description"`: a named signal.
#[derive(Debug, Clone, PartialEq)]
pub struct LetDecl {
    /// The signal's name.
    pub name: Ident,
    /// The signal's value: an expression of time, parameters, signals and
    /// graph variables.
    pub value: Expr,
    /// `[unit]`: the unit the value is in.
    pub unit: Option<UnitText>,
    /// As [`ParamDecl::declared`], for an input given in another unit.
    pub declared: Option<UnitText>,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
    /// The whole statement.
    pub span: Span,
}

/// `output name = value [unit] "description"`.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputDecl {
    /// The column's name in the simulation's result (outputs have their own
    /// namespace).
    pub name: Ident,
    /// The value; it sees what a signal sees.
    pub value: Expr,
    /// `[unit]`: the unit the column is converted into, from SI.
    pub unit: Option<UnitText>,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
    /// The whole statement.
    pub span: Span,
}

/// `init path = value`, optionally `nominal v` or `atol v` after it.
#[derive(Debug, Clone, PartialEq)]
pub struct InitDecl {
    /// The state's port variable: `tank.q`, `mass.p`, `chamber.e`.
    pub target: Path,
    /// The state's value at the start of the run (`t_start`, 0 unless the
    /// `sim` block sets it).
    pub value: Expr,
    /// `nominal v` or `atol v`, if written.
    pub scale: Option<ScaleDecl>,
    /// The whole statement.
    pub span: Span,
}

/// What an `init` says about the scale of its state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScaleKind {
    /// `nominal v`: the state's typical magnitude.
    Nominal,
    /// `atol v`: the state's absolute tolerance.
    Atol,
}

/// `nominal 1e-9` or `atol 1e-17` in an `init`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleDecl {
    /// Nominal magnitude or absolute tolerance.
    pub kind: ScaleKind,
    /// The magnitude or tolerance, in the unit of the state's variable (or `unit`).
    pub value: Expr,
    /// The unit the value is written in: `nominal 1 [mm^3]`.
    pub unit: Option<UnitText>,
    /// From the keyword to the end of the value (or of its unit).
    pub span: Span,
}

/// `stop when condition`: a run ends at the first time the condition holds.
#[derive(Debug, Clone, PartialEq)]
pub struct StopDecl {
    /// The condition: it holds when not zero (a comparison gives 1 or 0).
    pub condition: Expr,
    /// The whole statement.
    pub span: Span,
}

/// `sim { key = value ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct SimDecl {
    /// The settings, in source order.
    pub settings: Vec<Setting>,
    /// The whole block.
    pub span: Span,
}

/// One `key = value` of a `sim` block.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The setting's name: `t_end`, `dt`, `solver`, ...
    pub key: Path,
    /// The value: an expression of parameters (`5*tau`), or a word (`auto`).
    pub value: Expr,
    /// The whole setting.
    pub span: Span,
}
