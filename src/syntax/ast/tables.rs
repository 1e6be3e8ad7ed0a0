//! `table` statements: inline points, or two columns of a CSV file, and
//! the interpolation between them, as written (nothing is read here).

use super::{Ident, Span, UnitText};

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
