//! Lookup tables: the points of a `table` statement, from the model or from
//! two columns of a CSV file, checked and ready to interpolate.
//!
//! The library does no I/O: a table's file is read through the
//! [`DataFiles`] the caller supplies (the command line reads it relative to
//! the model's folder; [`NoFiles`] refuses). A table of a submodel in an
//! imported file names its file relative to that file: elaboration has
//! made the path relative to the model's folder. Every problem of the data is
//! a diagnostic on the statement: breakpoints that do not increase
//! (`E0095`), a value that is not a finite number (`E0096`), a file that
//! cannot be read (`E0097`), a column it does not have (`E0098`), fewer
//! than two points (`E0099`). Interpolation itself is in
//! [`crate::runtime::kernels`], shared with emitted code.

use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::runtime::kernels;
use crate::syntax::ast::{self, Column, ColumnKey, Interpolation, TablePoints};
use crate::syntax::Span;

/// Reads the files that tables name. Implemented by the command line
/// (relative to the model's folder) and by tests.
pub trait DataFiles {
    /// The text of the file `path`, as written in the model, or why it
    /// cannot be read (a phrase such as "no such file").
    fn read(&mut self, path: &str) -> Result<String, String>;
}

/// No files: a model given as text cannot read any.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoFiles;

impl DataFiles for NoFiles {
    fn read(&mut self, _path: &str) -> Result<String, String> {
        Err("the model was given as text, without a folder to read files from".to_string())
    }
}

/// A lookup table `y(x)`.
///
/// Invariants: `x.len() == y.len() >= 2`; `x` strictly increasing; every
/// number finite; `slopes` has one entry per point for a cubic table and
/// none for a linear one. (A table whose data had errors keeps two NaN
/// points; the graph then carries those errors and goes no further.)
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The name, called as a function of one argument: `name(x)`.
    pub name: String,
    /// The span of the name in its declaration.
    pub span: Span,
    /// Linear or monotone cubic between the points.
    pub method: Interpolation,
    /// The breakpoints, as written (the table's unit is its values').
    pub x: Vec<f64>,
    /// The values at the breakpoints, in SI.
    pub y: Vec<f64>,
    /// The derivative at each point, for the cubic.
    pub slopes: Vec<f64>,
    /// The unit the values were written in; `y` holds them in SI.
    pub unit: Option<super::WrittenUnit>,
    /// The declaration's quoted text, without its quotes.
    pub description: Option<String>,
    /// Where the points come from: `inline` or `xv.csv, columns "t" and "xv"`.
    pub origin: String,
}

impl Table {
    /// The value (`order` 0) or a derivative (1 to 3) at `u`; the end
    /// values are held outside the breakpoints.
    pub fn eval(&self, u: f64, order: u8) -> f64 {
        kernels::table(&self.x, &self.y, &self.slopes, u, order)
    }

    /// The switching function whose sign changes at every breakpoint.
    pub fn switch(&self, u: f64) -> f64 {
        kernels::table_switch(&self.x, u)
    }
}

/// The table of a `table` statement, its data read and checked; errors
/// are pushed into `sink`.
pub(super) fn build_table(
    decl: &ast::TableDecl,
    files: &mut dyn DataFiles,
    sink: &mut Sink,
) -> Table {
    let method = decl.method.map_or(Interpolation::Linear, |(m, _)| m);
    let (points, origin) = match &decl.points {
        TablePoints::Inline(points) => (inline(decl, points, sink), "inline".to_string()),
        TablePoints::File(file) => {
            let origin = format!(
                "{}, columns {} and {}",
                file.path,
                column_name(&file.x),
                column_name(&file.y)
            );
            (from_file(decl, file, files, sink), origin)
        }
    };
    let (x, mut y) = points.unwrap_or_else(|| (vec![0.0, 1.0], vec![f64::NAN; 2]));
    let unit = decl
        .unit
        .as_ref()
        .and_then(|text| super::units::read_unit(text, sink));
    if let Some(w) = &unit {
        for v in &mut y {
            *v = w.unit.to_si(*v);
        }
    }
    let slopes = match method {
        Interpolation::Linear => Vec::new(),
        Interpolation::Cubic => kernels::monotone_slopes(&x, &y),
    };
    Table {
        name: decl.name.name.clone(),
        span: decl.name.span,
        method,
        x,
        y,
        slopes,
        unit,
        description: decl.description.clone(),
        origin,
    }
}

fn column_name(column: &Column) -> String {
    match &column.key {
        ColumnKey::Header(h) => format!("\"{h}\""),
        ColumnKey::Number(n) => n.to_string(),
    }
}

type Points = Option<(Vec<f64>, Vec<f64>)>;

/// The points written in the model. Non-finite numbers are `E0002`
/// already (a literal out of range): nothing more is said about them.
fn inline(decl: &ast::TableDecl, points: &[ast::TablePoint], sink: &mut Sink) -> Points {
    if points.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
        return None;
    }
    if points.len() < 2 {
        sink.push(too_few(decl, points.len(), decl.span));
        return None;
    }
    for pair in points.windows(2) {
        if pair[1].x <= pair[0].x {
            sink.push(
                unsorted(decl, pair[0].x, pair[1].x)
                    .with_primary(pair[1].x_span, "not after the breakpoint before it")
                    .with_secondary(pair[0].x_span, "the breakpoint before"),
            );
            return None;
        }
    }
    Some((
        points.iter().map(|p| p.x).collect(),
        points.iter().map(|p| p.y).collect(),
    ))
}

fn too_few(decl: &ast::TableDecl, n: usize, span: Span) -> Diagnostic {
    Diagnostic::error(
        codes::TABLE_TOO_SHORT,
        format!(
            "the table `{}` has {n} point{}",
            decl.name.name,
            if n == 1 { "" } else { "s" }
        ),
    )
    .with_primary(span, "needs at least two points")
    .with_note("a table interpolates between its points; a constant is a `param`")
}

fn unsorted(decl: &ast::TableDecl, before: f64, after: f64) -> Diagnostic {
    let what = if after == before {
        format!("the breakpoint {after} is given twice")
    } else {
        format!("the breakpoint {after} comes after {before}")
    };
    Diagnostic::error(
        codes::TABLE_UNSORTED,
        format!(
            "the breakpoints of the table `{}` do not increase: {what}",
            decl.name.name
        ),
    )
    .with_note("a table's breakpoints (its first column) must increase strictly")
    .with_help(
        "sort the points by breakpoint; a jump needs two distinct breakpoints, however close",
    )
}

/// The points of a `csv(...)` table, from the file's two columns.
fn from_file(
    decl: &ast::TableDecl,
    file: &ast::TableFile,
    files: &mut dyn DataFiles,
    sink: &mut Sink,
) -> Points {
    let text = match files.read(&file.path) {
        Ok(text) => text,
        Err(reason) => {
            sink.push(
                Diagnostic::error(
                    codes::TABLE_FILE,
                    format!("cannot read the table file `{}`: {reason}", file.path),
                )
                .with_primary(file.path_span, "named here")
                .with_note("the path is relative to the folder of the file that declares the table")
                .with_help("check the file name, or give the points in the model: `[x, y; x, y]`"),
            );
            return None;
        }
    };
    let csv = Csv::parse(&text);
    let x = resolve_column(file, &file.x, &csv, sink);
    let y = resolve_column(file, &file.y, &csv, sink);
    let (Some(xc), Some(yc)) = (x, y) else {
        return None;
    };
    let mut xs = Vec::with_capacity(csv.rows.len());
    let mut ys = Vec::with_capacity(csv.rows.len());
    for row in &csv.rows {
        for (column, index, out) in [(&file.x, xc, &mut xs), (&file.y, yc, &mut ys)] {
            match value(row, index) {
                Ok(v) => out.push(v),
                Err(shown) => {
                    sink.push(
                        Diagnostic::error(
                            codes::TABLE_VALUE,
                            format!(
                                "the table file `{}` has {shown} on line {} in column {}",
                                file.path,
                                row.line,
                                column_name(column)
                            ),
                        )
                        .with_primary(column.span, "this column")
                        .with_secondary(file.path_span, "in this file")
                        .with_note("every value of a table must be a finite number")
                        .with_help("fix or remove that line of the file (lines starting with `#` are comments)"),
                    );
                    return None;
                }
            }
        }
    }
    if xs.len() < 2 {
        sink.push(too_few(decl, xs.len(), file.span).with_note(format!(
            "`{}` has {} data line{}",
            file.path,
            xs.len(),
            if xs.len() == 1 { "" } else { "s" }
        )));
        return None;
    }
    for (k, pair) in xs.windows(2).enumerate() {
        if pair[1] <= pair[0] {
            let lines = (csv.rows[k].line, csv.rows[k + 1].line);
            sink.push(
                unsorted(decl, pair[0], pair[1])
                    .with_primary(file.x.span, "the breakpoints")
                    .with_secondary(file.path_span, "in this file")
                    .with_note(format!(
                        "lines {} and {} of `{}`",
                        lines.0, lines.1, file.path
                    )),
            );
            return None;
        }
    }
    Some((xs, ys))
}

/// The value of a cell, or how to show what is there instead.
fn value(row: &Row, index: usize) -> Result<f64, String> {
    let Some(cell) = row.cells.get(index) else {
        return Err("no value".to_string());
    };
    if cell.is_empty() {
        return Err("an empty cell".to_string());
    }
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("`{}`", shorten(cell))),
    }
}

fn shorten(text: &str) -> String {
    let clean: String = text.chars().filter(|c| !c.is_control()).take(24).collect();
    if clean.chars().count() < text.chars().count() {
        format!("{clean}...")
    } else {
        clean
    }
}

/// The index of a column in the file, or `E0098`.
fn resolve_column(
    file: &ast::TableFile,
    column: &Column,
    csv: &Csv,
    sink: &mut Sink,
) -> Option<usize> {
    let width = csv
        .header
        .as_ref()
        .map(|h| h.len())
        .or_else(|| csv.rows.first().map(|r| r.cells.len()))
        .unwrap_or(0);
    let missing = |message: String| {
        Diagnostic::error(codes::TABLE_COLUMN, message)
            .with_primary(column.span, "no such column")
            .with_secondary(file.path_span, "in this file")
    };
    let d = match &column.key {
        ColumnKey::Number(n) if (1..=width).contains(n) => return Some(n - 1),
        ColumnKey::Number(n) => {
            missing(format!("the table file `{}` has no column {n}", file.path)).with_note(format!(
                "its lines have {width} column{}, numbered from 1",
                if width == 1 { "" } else { "s" }
            ))
        }
        ColumnKey::Header(name) => {
            let Some(header) = &csv.header else {
                sink.push(
                    missing(format!(
                        "the table file `{}` has no header line to find the column \"{name}\" in",
                        file.path
                    ))
                    .with_note("its first line holds numbers only")
                    .with_help("name the column by its number, from 1: `csv(\"file.csv\", 1, 2)`"),
                );
                return None;
            };
            if let Some(i) = header.iter().position(|h| h == name) {
                return Some(i);
            }
            let mut d = missing(format!(
                "the table file `{}` has no column \"{name}\"",
                file.path
            ))
            .with_note(format!(
                "its columns are {}",
                header
                    .iter()
                    .map(|h| format!("\"{}\"", shorten(h)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            if let Some(s) = super::resolve::suggest(name, header.iter()) {
                d = d.with_help(format!("did you mean \"{s}\"?"));
            }
            d
        }
    };
    sink.push(d);
    None
}

/// A data line of a CSV file: its number (from 1) and its cells.
#[derive(Debug)]
struct Row {
    line: usize,
    cells: Vec<String>,
}

/// A CSV file split into cells: the separator is the first of `,`, `;`
/// and tab found on the first line, else blanks; cells are trimmed and
/// unquoted; blank lines and lines starting with `#` are skipped; the
/// first line is a header when one of its cells is not a number.
#[derive(Debug)]
struct Csv {
    header: Option<Vec<String>>,
    rows: Vec<Row>,
}

impl Csv {
    fn parse(text: &str) -> Csv {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
            .peekable();
        let separator = lines
            .peek()
            .and_then(|(_, first)| [',', ';', '\t'].into_iter().find(|c| first.contains(*c)));
        let split = |line: &str| -> Vec<String> {
            let cells: Vec<&str> = match separator {
                Some(c) => line.split(c).collect(),
                None => line.split_whitespace().collect(),
            };
            cells
                .into_iter()
                .map(|c| {
                    let c = c.trim();
                    c.strip_prefix('"')
                        .and_then(|c| c.strip_suffix('"'))
                        .unwrap_or(c)
                        .trim()
                        .to_string()
                })
                .collect()
        };
        let mut header = None;
        let mut rows = Vec::new();
        for (i, (line, text)) in lines.enumerate() {
            let cells = split(text);
            if i == 0 && cells.iter().any(|c| c.parse::<f64>().is_err()) {
                header = Some(cells);
            } else {
                rows.push(Row { line, cells });
            }
        }
        Csv { header, rows }
    }
}
