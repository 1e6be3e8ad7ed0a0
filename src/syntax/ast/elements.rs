//! Junctions and elements: their kinds, with the keywords and ports of
//! each, and the bodies of elements (a value or a block of laws on port
//! variables).

use super::{Expr, Ident, Span};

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
    /// Its value or its laws.
    pub body: ElementBody,
    /// The declared ports and the description, if written (most elements
    /// write neither): boxed together, because an element is the largest
    /// common statement (the size of every [`Item`](super::Item)). `None`
    /// when both are absent; read them with [`ElementDecl::ports`] and
    /// [`ElementDecl::description`].
    pub more: Option<Box<ElementMore>>,
    /// The whole statement.
    pub span: Span,
}

/// The rarely written parts of an [`ElementDecl`]; at least one is not
/// empty.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementMore {
    /// The declared port names of a multiport element.
    pub ports: Vec<Ident>,
    /// The quoted text at the end, without its quotes.
    pub description: Option<String>,
}

impl ElementMore {
    /// The box of the given parts, or `None` if both are absent.
    pub fn boxed(ports: Vec<Ident>, description: Option<String>) -> Option<Box<ElementMore>> {
        let any = !ports.is_empty() || description.is_some();
        any.then(|| Box::new(ElementMore { ports, description }))
    }
}

impl ElementDecl {
    /// The declared port names of a multiport element; empty for a one-port.
    pub fn ports(&self) -> &[Ident] {
        self.more.as_ref().map_or(&[], |m| &m.ports)
    }

    /// The declared port names, to be changed in place (renamed, shifted).
    pub fn ports_mut(&mut self) -> &mut [Ident] {
        self.more.as_mut().map_or(&mut [], |m| &mut m.ports)
    }

    /// The description, if given.
    pub fn description(&self) -> Option<&String> {
        self.more.as_ref()?.description.as_ref()
    }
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
