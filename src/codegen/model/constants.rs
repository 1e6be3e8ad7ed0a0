//! The layout constants of the emitted file: `MODEL_NAME`, the sizes
//! `N_*`, the lookup tables' data, the name lists, the bonds and the
//! Jacobian's positions, and the index modules `state` and `output`.

use std::fmt::Write as _;

use crate::equations::Equations;
use crate::runtime::csv;
use crate::syntax::ast::ScaleKind;

use super::super::tape as tape_code;
use super::super::writer::{literal, string, Namer, Writer};
use super::{doc_text, names, Layout};

/// The layout constants and the index modules `state` and `output`.
pub fn emit_layout(w: &mut Writer, l: &Layout) {
    let eq = l.eq();
    w.item(
        format!("The model's name, `{}`.", eq.name),
        format!("pub const MODEL_NAME: &str = {};", string(&eq.name)),
    );
    for (name, value, doc) in counts(l) {
        w.item(doc, format!("pub const {name}: usize = {value};"));
    }
    emit_tables(w, l);
    emit_name_lists(w, l);
    emit_bonds_and_jacobian(w, eq);
    emit_index_modules(w, l);
}

/// The sizes of the model's arrays: `(name, value, doc)` of each `N_*`.
fn counts(l: &Layout) -> [(&'static str, String, String); 9] {
    let (defs, eq) = (l.defs(), l.eq());
    let (columns, of) = if eq.outputs.is_empty() {
        ("N_STATES", "states (the model has no outputs)")
    } else {
        ("N_OUTPUTS", "outputs")
    };
    [
        (
            "N_STATES",
            eq.states.len().to_string(),
            "The number of states (the length of `x`).".into(),
        ),
        (
            "N_SWITCHES",
            eq.ir.switches.len().to_string(),
            "The number of switching functions (the length of `modes`).".into(),
        ),
        (
            "N_OUTPUTS",
            eq.outputs.len().to_string(),
            "The number of outputs.".into(),
        ),
        (
            "N_BONDS",
            eq.bonds.len().to_string(),
            "The number of bonds.".into(),
        ),
        (
            "N_PARAMS",
            defs.params.len().to_string(),
            "The number of parameters.".into(),
        ),
        (
            "N_JACOBIAN",
            eq.jacobian.entries.len().to_string(),
            "The number of structurally nonzero entries of the Jacobian.".into(),
        ),
        (
            "N_COLUMNS",
            columns.to_string(),
            format!("The number of CSV columns after `t`: the {of}."),
        ),
        (
            "N_CONSTANTS",
            l.stored.len().to_string(),
            "The number of constants computed from the parameters (the table `c`).".into(),
        ),
        (
            "N_STOPS",
            eq.stops.len().to_string(),
            "The number of `stop when` conditions.".into(),
        ),
    ]
}
/// The name lists: states (with what their `init` declares of their
/// scale), outputs, the CSV's columns and header, parameters.
fn emit_name_lists(w: &mut Writer, l: &Layout) {
    let (defs, eq) = (l.defs(), l.eq());
    w.item(
        "The states in the order of `x` (see the module `state`).",
        format!(
            "pub const STATE_NAMES: [&str; N_STATES] = [{}];",
            names(eq.states.iter().map(|s| s.name.as_str()))
        ),
    );
    let kinds: Vec<&str> = eq
        .scales
        .iter()
        .map(|d| match d.map(|d| d.kind) {
            None => "0",
            Some(ScaleKind::Nominal) => "1",
            Some(ScaleKind::Atol) => "2",
        })
        .collect();
    w.item(
        "What each state's `init` declares about its scale: 0 nothing, 1 a\n\
         `nominal` value, 2 an `atol` (the value is `Model::state_scale`).",
        format!(
            "pub const STATE_SCALE_KIND: [u8; N_STATES] = [{}];",
            kinds.join(", ")
        ),
    );
    w.item(
        "The outputs in order (see the module `output`).",
        format!(
            "pub const OUTPUT_NAMES: [&str; N_OUTPUTS] = [{}];",
            names(eq.outputs.iter().map(|o| o.name.as_str()))
        ),
    );
    let listed = if eq.outputs.is_empty() {
        "STATE_NAMES"
    } else {
        "OUTPUT_NAMES"
    };
    w.item(
        "The CSV header after `t`, as `bgc sim` writes it.",
        format!("pub const COLUMN_NAMES: [&str; N_COLUMNS] = {listed};"),
    );
    let (columns, units) = eq.columns();
    let header = csv::header_line(&csv::fields(&columns, &units)).unwrap_or_default();
    w.item(
        "The CSV header line, with the columns' units, as `bgc sim` writes it.",
        format!("pub const CSV_HEADER: &str = {};", string(&header)),
    );
    w.item(
        "The parameters in declaration order (the fields of `Params`).",
        format!(
            "pub const PARAM_NAMES: [&str; N_PARAMS] = [{}];",
            names(defs.params.iter().map(|p| p.name.as_str()))
        ),
    );
}

/// The bonds' names, the Jacobian's positions (documented with the
/// switching functions) and its band.
fn emit_bonds_and_jacobian(w: &mut Writer, eq: &Equations) {
    let mut doc = String::from(
        "The bonds in order: `bond_values` gives the effort of bond `b` at `2 b`\nand its flow at `2 b + 1`.\n",
    );
    for (b, bond) in eq.bonds.iter().enumerate() {
        let _ = write!(
            doc,
            "\n- {b}: bond `{}`, `{}` -> `{}`",
            bond.name, bond.tail, bond.head
        );
    }
    w.item(
        doc,
        format!(
            "pub const BOND_NAMES: [&str; N_BONDS] = [{}];",
            names(eq.bonds.iter().map(|b| &*b.name))
        ),
    );
    let mut doc = String::from(
        "`(row, column)` of each Jacobian entry, sorted: entry `k` is\n`d dx[row] / d x[column]`.",
    );
    if !eq.ir.switches.is_empty() {
        doc.push_str("\n\nThe switching functions (`modes[k]` is the sign of `g[k]`):\n");
        for (k, s) in eq.ir.switches.iter().enumerate() {
            let what = s
                .origin
                .and_then(|o| eq.ir.origins.get(o as usize))
                .map_or("the model".to_string(), |o| {
                    format!("`{}`, {}", o.name, o.what)
                });
            let _ = write!(doc, "\n- {k}: in {what}");
        }
    }
    let positions: Vec<String> = eq
        .jacobian
        .entries
        .iter()
        .map(|e| format!("({}, {})", e.row, e.col))
        .collect();
    w.item(
        doc,
        format!(
            "pub const JACOBIAN_POSITIONS: [(usize, usize); N_JACOBIAN] = [{}];",
            positions.join(", ")
        ),
    );
    w.item(
        "`(lower, upper)` bandwidth of the Jacobian in the state order.",
        format!(
            "pub const JACOBIAN_BAND: (usize, usize) = ({}, {});",
            eq.jacobian.lower, eq.jacobian.upper
        ),
    );
}

/// The modules `state` and `output`: a constant per index, named after the
/// state or output and documented with where it comes from.
fn emit_index_modules(w: &mut Writer, l: &Layout) {
    let eq = l.eq();
    w.line("");
    w.doc("Indices of the states in `x`.");
    w.line("#[allow(dead_code)]");
    w.open("pub mod state {");
    let mut namer = Namer::new();
    for (i, s) in eq.states.iter().enumerate() {
        w.doc(l.state_origin(i));
        w.line(format!(
            "pub const {}: usize = {i};",
            namer.constant(&s.name)
        ));
    }
    w.close("}");
    w.line("");
    w.doc("Indices of the outputs (in `Model::outputs`).");
    w.line("#[allow(dead_code)]");
    w.open("pub mod output {");
    let mut namer = Namer::new();
    for (i, o) in eq.outputs.iter().enumerate() {
        let mut doc = format!("`{}`", o.name);
        if let Some(unit) = &o.unit {
            let _ = write!(doc, " \\[{unit}\\]");
        }
        if let Some(d) = &o.description {
            let _ = write!(doc, ": {}", doc_text(d));
        }
        let _ = write!(doc, "\n\n`output {} = {}`", o.name, l.text(o.value_span));
        w.doc(doc);
        w.line(format!(
            "pub const {}: usize = {i};",
            namer.constant(&o.name)
        ));
    }
    w.close("}");
}

/// The data of every lookup table as constants: `TABLE_k_X` (the
/// breakpoints), `TABLE_k_Y` (the values), `TABLE_k_SLOPES` (the slopes of
/// a cubic, empty for a linear table), exactly the interpreter's numbers.
fn emit_tables(w: &mut Writer, l: &Layout) {
    for (k, table) in l.eq().tables.iter().enumerate() {
        let parts: [(&str, &[f64], String); 3] = [
            ("X", &table.x, "breakpoints".to_string()),
            ("Y", &table.y, "values".to_string()),
            (
                "SLOPES",
                &table.slopes,
                "slopes at the breakpoints (empty: linear)".to_string(),
            ),
        ];
        for (part, data, what) in parts {
            w.doc(format!(
                "The {what} of the table `{}` ({}, {}).",
                table.name,
                doc_text(&table.origin),
                table.method.keyword()
            ));
            w.line("#[allow(dead_code, clippy::approx_constant, clippy::excessive_precision)]");
            let name = tape_code::table_const(k as u32, part);
            if data.is_empty() {
                w.line(format!("pub const {name}: [f64; 0] = [];"));
                continue;
            }
            w.open(format!("pub const {name}: [f64; {}] = [", data.len()));
            for chunk in data.chunks(6) {
                let items: Vec<String> = chunk.iter().map(|&v| literal(v)).collect();
                w.line(format!("{},", items.join(", ")));
            }
            w.close("];");
        }
    }
}
