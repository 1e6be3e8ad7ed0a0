//! The abstract syntax tree of a `.bg` file, exactly as written.
//!
//! Nothing here is resolved: names are strings, and a reference may point at
//! nothing. Every node carries the [`Span`] of its text so that later stages
//! can point diagnostics at the source. The parser is the only producer.

pub use crate::diagnostics::Span;

/// A name as written, with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// The text of a unit in brackets, `[kg/m^3]`, trimmed, with the span of
/// that text (inside the brackets). `crate::units` reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitText {
    pub text: String,
    pub span: Span,
}

/// A parsed `.bg` file: its statements in source order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Model {
    pub items: Vec<Item>,
}

/// One statement.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Model(ModelDecl),
    Param(ParamDecl),
    Function(FnDecl),
    Let(LetDecl),
    Table(Box<TableDecl>),
    Junction(JunctionDecl),
    Element(ElementDecl),
    Bond(BondDecl),
    Init(Box<InitDecl>),
    Output(OutputDecl),
    Sim(SimDecl),
    Stop(StopDecl),
    Submodel(SubmodelDecl),
    Use(UseDecl),
    Import(ImportDecl),
    Input(InputDecl),
    Instance(InstanceDecl),
    For(ForDecl),
}

/// `model name "description"`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDecl {
    pub name: Ident,
    pub description: Option<String>,
    pub span: Span,
}

/// `param name = value [unit] "description"`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDecl {
    pub name: Ident,
    /// `None` for a submodel's parameter without a default (`param V [m^3]`).
    pub value: Option<Expr>,
    pub unit: Option<UnitText>,
    /// The submodel's own unit when an instance gave the value in another
    /// (`d = 2.5 [mm]`): then `unit` is the instance's, which the value is
    /// in, and this one a claim on its dimension. Never written in a file.
    pub declared: Option<UnitText>,
    pub description: Option<String>,
    pub span: Span,
}

/// `fn name(a, b) = body`.
#[derive(Debug, Clone, PartialEq)]
pub struct FnDecl {
    pub name: Ident,
    pub params: Vec<Ident>,
    pub body: Expr,
    pub description: Option<String>,
    pub span: Span,
}

/// `let name = value [unit] "description"`: a named signal.
#[derive(Debug, Clone, PartialEq)]
pub struct LetDecl {
    pub name: Ident,
    pub value: Expr,
    pub unit: Option<UnitText>,
    /// As [`ParamDecl::declared`], for an input given in another unit.
    pub declared: Option<UnitText>,
    pub description: Option<String>,
    pub span: Span,
}

/// `table name = [x, y; ...] method [unit] "description"`, or with
/// `csv("file.csv", column, column)` for the points.
#[derive(Debug, Clone, PartialEq)]
pub struct TableDecl {
    pub name: Ident,
    pub points: TablePoints,
    /// `linear` or `cubic` as written, with its span; `None` is linear.
    pub method: Option<(Interpolation, Span)>,
    /// The unit of the table's values (not of its breakpoints).
    pub unit: Option<UnitText>,
    pub description: Option<String>,
    pub span: Span,
}

/// Where a table's points are.
#[derive(Debug, Clone, PartialEq)]
pub enum TablePoints {
    /// `[x, y; x, y]`, in the model.
    Inline(Vec<TablePoint>),
    /// `csv("file.csv", "t", "xv")`: two columns of a file.
    File(TableFile),
}

/// One point `x, y` of an inline table.
#[derive(Debug, Clone, PartialEq)]
pub struct TablePoint {
    pub x: f64,
    pub y: f64,
    pub x_span: Span,
    pub y_span: Span,
}

/// `csv("file.csv", x, y)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TableFile {
    /// The path as written, relative to the folder of its file (after
    /// elaboration, relative to the model's folder).
    pub path: String,
    pub path_span: Span,
    /// The column of the breakpoints.
    pub x: Column,
    /// The column of the values.
    pub y: Column,
    pub span: Span,
}

/// A column of a CSV file, as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub key: ColumnKey,
    pub span: Span,
}

/// How a column is named.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ColumnKey {
    /// By its header: `"xv"`.
    Header(String),
    /// By its number, from 1.
    Number(usize),
}

/// How a table interpolates between its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Interpolation {
    /// Straight lines between the points.
    Linear,
    /// The monotone piecewise cubic of Fritsch and Carlson (slopes by
    /// Fritsch and Butland's harmonic mean, as in PCHIP).
    Cubic,
}

impl Interpolation {
    /// The word as written.
    pub fn keyword(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Cubic => "cubic",
        }
    }
}

/// `stop when condition`: a run ends at the first time the condition holds.
#[derive(Debug, Clone, PartialEq)]
pub struct StopDecl {
    pub condition: Expr,
    pub span: Span,
}

/// The two kinds of junction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JunctionKind {
    /// A 0-junction: common effort, flows sum to zero.
    Zero,
    /// A 1-junction: common flow, efforts sum to zero.
    One,
}

/// `0 name "description"` or `1 name`.
#[derive(Debug, Clone, PartialEq)]
pub struct JunctionDecl {
    pub kind: JunctionKind,
    pub name: Ident,
    pub description: Option<String>,
    pub span: Span,
}

/// The kinds of element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ElementKind {
    Se,
    Sf,
    MSe,
    MSf,
    C,
    I,
    R,
    TF,
    GY,
    MTF,
    MGY,
}

impl ElementKind {
    /// The keyword as written in a model.
    pub fn keyword(self) -> &'static str {
        match self {
            ElementKind::Se => "Se",
            ElementKind::Sf => "Sf",
            ElementKind::MSe => "MSe",
            ElementKind::MSf => "MSf",
            ElementKind::C => "C",
            ElementKind::I => "I",
            ElementKind::R => "R",
            ElementKind::TF => "TF",
            ElementKind::GY => "GY",
            ElementKind::MTF => "MTF",
            ElementKind::MGY => "MGY",
        }
    }

    /// Parses a keyword.
    pub fn from_keyword(text: &str) -> Option<ElementKind> {
        Some(match text {
            "Se" => ElementKind::Se,
            "Sf" => ElementKind::Sf,
            "MSe" => ElementKind::MSe,
            "MSf" => ElementKind::MSf,
            "C" => ElementKind::C,
            "I" => ElementKind::I,
            "R" => ElementKind::R,
            "TF" => ElementKind::TF,
            "GY" => ElementKind::GY,
            "MTF" => ElementKind::MTF,
            "MGY" => ElementKind::MGY,
            _ => return None,
        })
    }

    /// Sources of effort or flow, modulated or not.
    pub fn is_source(self) -> bool {
        matches!(
            self,
            ElementKind::Se | ElementKind::Sf | ElementKind::MSe | ElementKind::MSf
        )
    }

    /// Transformers and gyrators, modulated or not: the two-port elements.
    pub fn is_two_port(self) -> bool {
        matches!(
            self,
            ElementKind::TF | ElementKind::GY | ElementKind::MTF | ElementKind::MGY
        )
    }

    /// Storage elements.
    pub fn is_storage(self) -> bool {
        matches!(self, ElementKind::C | ElementKind::I)
    }
}

/// An element declaration.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementDecl {
    pub kind: ElementKind,
    pub name: Ident,
    /// The declared port names of a multiport element; empty for a one-port.
    pub ports: Vec<Ident>,
    pub body: ElementBody,
    pub description: Option<String>,
    pub span: Span,
}

/// What follows an element's name.
#[derive(Debug, Clone, PartialEq)]
pub enum ElementBody {
    /// `= expr`: a linear coefficient (R, C, I), a source value, or a modulus.
    Value(Expr),
    /// `{ law* }`: constitutive laws.
    Laws(Vec<Law>),
}

/// The port variables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PortVariable {
    /// Effort `e`.
    Effort,
    /// Flow `f`.
    Flow,
    /// Displacement `q`, the integral of flow (a C's energy variable).
    Displacement,
    /// Momentum `p`, the integral of effort (an I's energy variable).
    Momentum,
}

impl PortVariable {
    /// The letter as written.
    pub fn letter(self) -> &'static str {
        match self {
            PortVariable::Effort => "e",
            PortVariable::Flow => "f",
            PortVariable::Displacement => "q",
            PortVariable::Momentum => "p",
        }
    }

    /// Parses a letter.
    pub fn from_letter(text: &str) -> Option<PortVariable> {
        Some(match text {
            "e" => PortVariable::Effort,
            "f" => PortVariable::Flow,
            "q" => PortVariable::Displacement,
            "p" => PortVariable::Momentum,
            _ => return None,
        })
    }
}

/// `port.e`, or `e` on a one-port element.
#[derive(Debug, Clone, PartialEq)]
pub struct PortVar {
    pub port: Option<Ident>,
    pub var: PortVariable,
    pub span: Span,
}

/// One constitutive law: `target = value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Law {
    /// The variable defined; `derivative` for `der(e) = ...`.
    pub target: PortVar,
    pub derivative: bool,
    pub value: Expr,
    pub span: Span,
}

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
    pub node: Ident,
    /// The index of an instance of an array: `cell[i]`.
    pub index: Option<Box<IndexExpr>>,
    /// Boxed: most ends name no port, and a bond statement is the most
    /// common one (the size of every [`Item`]).
    pub port: Option<Box<Ident>>,
    pub span: Span,
}

/// `bond id: tail -> head "description"`.
#[derive(Debug, Clone, PartialEq)]
pub struct BondDecl {
    /// The bond's number or name.
    pub id: Ident,
    /// The index of a bond written in a `for` loop: `bond c[i]: ...`.
    pub index: Option<Box<IndexExpr>>,
    /// Where the power comes from.
    pub tail: Endpoint,
    /// Where the power goes.
    pub head: Endpoint,
    /// The causal stroke the author expects, if given.
    pub stroke: Option<StrokeEnd>,
    /// The span of the arrow.
    pub arrow_span: Span,
    /// `[Pa, m^3/s]`: the units of the bond's effort and flow, if given.
    pub unit: Option<Box<UnitText>>,
    pub description: Option<String>,
    pub span: Span,
}

/// `init path = value`, optionally `nominal v` or `atol v` after it.
#[derive(Debug, Clone, PartialEq)]
pub struct InitDecl {
    pub target: Path,
    pub value: Expr,
    pub scale: Option<ScaleDecl>,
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
    pub kind: ScaleKind,
    pub value: Expr,
    /// The unit the value is written in: `nominal 1 [mm^3]`.
    pub unit: Option<UnitText>,
    /// From the keyword to the end of the value (or of its unit).
    pub span: Span,
}

/// `output name = value [unit] "description"`.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputDecl {
    pub name: Ident,
    pub value: Expr,
    pub unit: Option<UnitText>,
    pub description: Option<String>,
    pub span: Span,
}

/// `sim { key = value ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct SimDecl {
    pub settings: Vec<Setting>,
    pub span: Span,
}

/// One `key = value` of a `sim` block.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    pub key: Path,
    pub value: Expr,
    pub span: Span,
}

/// `submodel Name(ports) "description" { items }`: a reusable part.
#[derive(Debug, Clone, PartialEq)]
pub struct SubmodelDecl {
    pub name: Ident,
    /// The power ports.
    pub ports: Vec<Ident>,
    pub description: Option<String>,
    pub items: Vec<Item>,
    pub span: Span,
}

/// `input name = default [unit] "description"`: a signal a submodel takes
/// from its instance.
#[derive(Debug, Clone, PartialEq)]
pub struct InputDecl {
    pub name: Ident,
    pub default: Option<Expr>,
    pub unit: Option<UnitText>,
    pub description: Option<String>,
    pub span: Span,
}

/// `Submodel name(arg = value, ...) "description"`, `Submodel name[1..10]`.
#[derive(Debug, Clone, PartialEq)]
pub struct InstanceDecl {
    pub submodel: Ident,
    pub name: Ident,
    pub index: Option<InstanceIndex>,
    pub args: Vec<Arg>,
    pub description: Option<String>,
    pub span: Span,
}

/// The index of an instance of an array: one (`cell[i]`) or a range (`cell[1..10]`).
#[derive(Debug, Clone, PartialEq)]
pub enum InstanceIndex {
    One(IndexExpr),
    Range(IndexExpr, IndexExpr),
}

/// `name = value` in an instance: a parameter or an input of the submodel.
#[derive(Debug, Clone, PartialEq)]
pub struct Arg {
    pub name: Ident,
    pub value: Expr,
    /// `[mm]` in `d = 2.5 [mm]`: the unit the value is in.
    pub unit: Option<UnitText>,
    pub span: Span,
}

/// `for var in from..to { items }`, both ends included.
#[derive(Debug, Clone, PartialEq)]
pub struct ForDecl {
    pub var: Ident,
    pub from: IndexExpr,
    pub to: IndexExpr,
    pub items: Vec<Item>,
    pub span: Span,
}

/// `import "file.bg"` or `import std.hydraulics`.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportDecl {
    pub target: ImportTarget,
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
    pub kind: IndexKind,
    pub span: Span,
}

/// The shapes of index expression. Sums and products are lists, not
/// trees, so that only parentheses nest (and the parser bounds those).
#[derive(Debug, Clone, PartialEq)]
pub enum IndexKind {
    Int(i64),
    /// A loop variable.
    Var(Ident),
    /// `a + b - c`: the terms, each `true` when it is subtracted.
    Sum(Vec<(bool, IndexExpr)>),
    /// `a * b * c`.
    Product(Vec<IndexExpr>),
}

/// `use Submodel as instance` (reserved: an instance is written `Submodel instance(...)`).
#[derive(Debug, Clone, PartialEq)]
pub struct UseDecl {
    pub submodel: Ident,
    pub instance: Ident,
    pub span: Span,
}

/// A dotted name: `rho`, `C14.q`, `Rx.h.e`, `cell[3].x`.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    pub segments: Vec<Ident>,
    /// The indices of segments that name an instance of an array, as
    /// (segment position, index); empty for most paths.
    pub indices: Vec<(usize, IndexExpr)>,
    pub span: Span,
}

impl Path {
    /// The path as written, segments joined by dots.
    pub fn text(&self) -> String {
        let names: Vec<&str> = self.segments.iter().map(|s| s.name.as_str()).collect();
        names.join(".")
    }
}

/// An expression with its span.
///
/// Trees may be deep (a flat `1 + 1 + ...` is left-deep), so `Clone` and
/// `Drop` recurse through [`crate::stack::guard`].
#[derive(Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

impl Clone for Expr {
    fn clone(&self) -> Expr {
        crate::stack::guard(|| Expr {
            kind: self.kind.clone(),
            span: self.span,
        })
    }
}

impl Drop for Expr {
    fn drop(&mut self) {
        if !matches!(
            self.kind,
            ExprKind::Number(_) | ExprKind::Path(_) | ExprKind::BondVar { .. }
        ) {
            let kind = std::mem::replace(&mut self.kind, ExprKind::Number(0.0));
            crate::stack::guard(move || drop(kind));
        }
    }
}

impl Expr {
    /// Moves the kind out, leaving a number behind (`Expr` implements `Drop`).
    pub fn take_kind(&mut self) -> ExprKind {
        std::mem::replace(&mut self.kind, ExprKind::Number(0.0))
    }
}

/// Unary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    Neg,
    Not,
}

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
}

impl BinaryOp {
    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
            BinaryOp::Pow => "^",
            BinaryOp::Lt => "<",
            BinaryOp::Le => "<=",
            BinaryOp::Gt => ">",
            BinaryOp::Ge => ">=",
            BinaryOp::Eq => "==",
            BinaryOp::Ne => "!=",
            BinaryOp::And => "&&",
            BinaryOp::Or => "||",
        }
    }
}

/// The shapes of expression.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    Number(f64),
    /// A name or dotted path.
    Path(Path),
    /// `e[8]` or `f[8]`; `e[piston.8]` for a bond inside an instance.
    BondVar {
        var: PortVariable,
        /// The bond's number or name as the last segment, after the
        /// instances it lies in.
        bond: Path,
    },
    Unary(UnaryOp, Box<Expr>),
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    Call {
        name: Ident,
        args: Vec<Expr>,
    },
    If {
        cond: Box<Expr>,
        then: Box<Expr>,
        otherwise: Box<Expr>,
    },
}
