//! The abstract syntax tree of a `.bg` file, exactly as written.
//!
//! Nothing here is resolved: names are strings, and a reference may point at
//! nothing. Every node carries the [`Span`] of its text so that later stages
//! can point diagnostics at the source. The parser is the only producer.

pub use crate::diagnostics::Span;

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
    /// `fn name(args) = body`.
    Function(FnDecl),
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

/// `table name = [x, y; ...] method [unit] "description"`, or with
/// `csv("file.csv", column, column)` for the points.
#[derive(Debug, Clone, PartialEq)]
pub struct TableDecl {
    /// The table's name, called as a function of one argument: `name(x)`.
    pub name: Ident,
    /// The points, inline or in a CSV file.
    pub points: TablePoints,
    /// `linear` or `cubic` as written, with its span; `None` is linear.
    pub method: Option<(Interpolation, Span)>,
    /// The unit of the table's values (not of its breakpoints).
    pub unit: Option<UnitText>,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
    /// The whole statement.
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
    /// The breakpoint.
    pub x: f64,
    /// The value at the breakpoint.
    pub y: f64,
    /// The span of the breakpoint's number.
    pub x_span: Span,
    /// The span of the value's number.
    pub y_span: Span,
}

/// `csv("file.csv", x, y)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TableFile {
    /// The path as written, relative to the folder of its file (after
    /// elaboration, relative to the model's folder).
    pub path: String,
    /// The span of the path's string.
    pub path_span: Span,
    /// The column of the breakpoints.
    pub x: Column,
    /// The column of the values.
    pub y: Column,
    /// The whole `csv(...)`.
    pub span: Span,
}

/// A column of a CSV file, as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// The header or the number.
    pub key: ColumnKey,
    /// The span of the column's string or number.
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
    /// The condition: it holds when not zero (a comparison gives 1 or 0).
    pub condition: Expr,
    /// The whole statement.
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
    /// A 0- or a 1-junction.
    pub kind: JunctionKind,
    /// The junction's name.
    pub name: Ident,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
    /// The whole statement.
    pub span: Span,
}

/// The kinds of element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ElementKind {
    /// An effort source: `e` is its value.
    Se,
    /// A flow source: `f` is its value.
    Sf,
    /// A modulated effort source: its value may use signals and graph variables.
    MSe,
    /// A modulated flow source: its value may use signals and graph variables.
    MSf,
    /// A capacitive storage (spring, tank): its state is the displacement `q`,
    /// or `e` under a `der(e)` law.
    C,
    /// An inertial storage (mass, fluid inertia): its state is the momentum
    /// `p`, or `f` under a `der(f)` law.
    I,
    /// A resistor: dissipates power, an algebraic law between `e` and `f`.
    R,
    /// A transformer: `e1 = m e2`, `f2 = m f1`, with a constant modulus `m`.
    TF,
    /// A gyrator: `e1 = r f2`, `e2 = r f1`, with a constant modulus `r`.
    GY,
    /// A modulated transformer: its modulus may use time and signals.
    MTF,
    /// A modulated gyrator: its modulus may use time and signals.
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
    /// What kind of element.
    pub kind: ElementKind,
    /// The element's name.
    pub name: Ident,
    /// The declared port names of a multiport element; empty for a one-port.
    pub ports: Vec<Ident>,
    /// Its value or its laws.
    pub body: ElementBody,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
    /// The whole statement.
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
    /// The port, when the element has declared ports (`h` in `h.e`).
    pub port: Option<Ident>,
    /// Which variable of the port.
    pub var: PortVariable,
    /// Where the variable is written.
    pub span: Span,
}

/// One constitutive law: `target = value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Law {
    /// The variable defined; `derivative` for `der(e) = ...`.
    pub target: PortVar,
    /// `true` for `der(target) = value`: the value is the target's time
    /// derivative.
    pub derivative: bool,
    /// The right-hand side.
    pub value: Expr,
    /// The whole law.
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
    /// The junction, element or instance named.
    pub node: Ident,
    /// The index and the port, if written (most ends write neither): boxed
    /// together, because a bond statement is the most common one (the size
    /// of every [`Item`]). `None` when both are absent; read them with
    /// [`Endpoint::index`] and [`Endpoint::port`].
    pub more: Option<Box<EndpointMore>>,
    /// The whole end, from the node to its port.
    pub span: Span,
}

/// The rarely written parts of an [`Endpoint`]; at least one is `Some`.
#[derive(Debug, Clone, PartialEq)]
pub struct EndpointMore {
    /// The index of an instance of an array: `cell[i]`.
    pub index: Option<IndexExpr>,
    /// The port named: `piston.p_in`.
    pub port: Option<Ident>,
}

impl Endpoint {
    /// An end from its parts, boxing the index and the port only if one is given.
    pub fn new(node: Ident, index: Option<IndexExpr>, port: Option<Ident>, span: Span) -> Self {
        let more =
            (index.is_some() || port.is_some()).then(|| Box::new(EndpointMore { index, port }));
        Endpoint { node, more, span }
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
    /// write none): boxed together, to keep [`Item`] small. `None` when all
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

/// A dotted name: `rho`, `C14.q`, `Rx.h.e`, `cell[3].x`.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// The names between the dots, at least one.
    pub segments: Vec<Ident>,
    /// The indices of segments that name an instance of an array, as
    /// (segment position, index); empty for most paths.
    pub indices: Vec<(usize, IndexExpr)>,
    /// The whole path, indices included.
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
    /// The shape, with the sub-expressions.
    pub kind: ExprKind,
    /// The expression's text.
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
    /// `-a`.
    Neg,
    /// `!a`: 1 when `a` is zero, else 0.
    Not,
}

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `a + b`.
    Add,
    /// `a - b`.
    Sub,
    /// `a * b`.
    Mul,
    /// `a / b`.
    Div,
    /// `a ^ b`.
    Pow,
    /// `a < b`: 1 when true, else 0, as every comparison.
    Lt,
    /// `a <= b`.
    Le,
    /// `a > b`.
    Gt,
    /// `a >= b`.
    Ge,
    /// `a == b`.
    Eq,
    /// `a != b`.
    Ne,
    /// `a && b`: 1 when both are non-zero, else 0.
    And,
    /// `a || b`: 1 when either is non-zero, else 0.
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
    /// A literal number.
    Number(f64),
    /// A name or dotted path.
    Path(Path),
    /// `e[8]` or `f[8]`; `e[piston.8]` for a bond inside an instance.
    BondVar {
        /// Effort or flow (`q` and `p` are not bond variables).
        var: PortVariable,
        /// The bond's number or name as the last segment, after the
        /// instances it lies in.
        bond: Path,
    },
    /// A unary operator applied.
    Unary(UnaryOp, Box<Expr>),
    /// A binary operator applied.
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// `name(args)`: a built-in, a function, or a table.
    Call {
        /// The function called.
        name: Ident,
        /// Its arguments, in order.
        args: Vec<Expr>,
    },
    /// `if cond { then } else { otherwise }`; an `else if` chain nests in `otherwise`.
    If {
        /// The condition: it holds when not zero.
        cond: Box<Expr>,
        /// The value when `cond` holds.
        then: Box<Expr>,
        /// The value otherwise.
        otherwise: Box<Expr>,
    },
}

#[cfg(all(test, target_pointer_width = "64"))]
mod tests {
    use super::*;

    /// A model holds one [`Item`] a statement, and most are bonds and
    /// elements: the rare statements and a bond's rare parts are boxed so
    /// that no variant is larger than an element (issue 15's bytes a bond).
    #[test]
    fn an_item_is_no_larger_than_an_element() {
        use std::mem::size_of;
        assert_eq!(size_of::<Item>(), size_of::<ElementDecl>());
        assert!(size_of::<BondDecl>() <= size_of::<ElementDecl>());
        assert!(size_of::<Item>() <= 168, "{}", size_of::<Item>());
    }
}
