//! The model half of the emitted file: the layout constants, `Params`
//! (the model's values as defaults), `Values` (every parameter resolved),
//! and `Model` with its constructor (its evaluation functions are in
//! `functions.rs`).
//!
//! Parameters: `Params` has one field per parameter. A parameter whose
//! value is a plain constant is an `f64` (default: the model's value); a
//! derived one (its expression uses other parameters) is an `Option<f64>`,
//! `None` meaning "computed from its expression", `Some(v)` overriding it
//! as `bgc sim --set` does. `Model::new(params)` resolves them in
//! dependency order ([`crate::equations::Definitions::param_order`]), then
//! computes every constant node of the tapes (the interpreter's parameter
//! fold) into the table `c`, the initial state and the time events, so a
//! changed field changes every quantity that depends on it.

use std::fmt::Write as _;

use crate::equations::ir::{NodeId, Op};
use crate::equations::tape::{instr_for, Tape};
use crate::equations::{Definitions, Equations, ParamInfo, TimeShift};
use crate::graph::expr::ParamId;
use crate::runtime::csv;
use crate::syntax::ast::ScaleKind;

use super::expr;
use super::tape::{self as tape_code, Constants};
use super::writer::{literal, string, Namer, Writer};
use super::Input;

/// What the model half needs, computed once.
pub struct Layout<'a> {
    pub input: &'a Input<'a>,
    /// Rust field names of the parameters, by parameter index.
    pub fields: Vec<String>,
    /// Whether parameter `i` is derived from others.
    pub derived: Vec<bool>,
    pub consts: Constants,
    /// The constant nodes stored in `c`, in arena order (`c[k]` is `stored[k]`).
    pub stored: Vec<NodeId>,
    pub rhs: Tape,
    pub jac: Tape,
    pub switches: Tape,
    pub outputs: Tape,
    /// The outputs in frozen modes (`outputs_in`), when the model has
    /// switching functions and outputs.
    pub outputs_frozen: Option<Tape>,
    pub bonds: Tape,
    /// The `stop when` conditions.
    pub stops: Tape,
    /// Whether any tape solves an algebraic loop.
    pub has_loops: bool,
}

impl<'a> Layout<'a> {
    /// Compiles the tapes and assigns every constant node its text.
    pub fn new(input: &'a Input<'a>) -> Layout<'a> {
        let eq = input.equations;
        let params = &eq.definitions.params;
        let mut namer = Namer::new();
        let fields: Vec<String> = params.iter().map(|p| namer.field(&p.name)).collect();
        let derived: Vec<bool> = params.iter().map(|p| p.is_derived()).collect();
        // The instruction lists do not depend on the parameter values (only
        // the folded registers do, and those are emitted as `c`).
        let dummy = vec![0.0; params.len()];
        let jac_roots: Vec<NodeId> = eq.jacobian.entries.iter().map(|e| e.value).collect();
        let switch_roots: Vec<NodeId> = eq.ir.switches.iter().map(|s| s.g).collect();
        let output_roots: Vec<NodeId> = eq.outputs.iter().map(|o| o.value).collect();
        let bond_roots: Vec<NodeId> = eq.bonds.iter().flat_map(|b| [b.effort, b.flow]).collect();
        let rhs = Tape::compile(eq, &dummy, &eq.derivatives, true);
        let jac = Tape::compile(eq, &dummy, &jac_roots, true);
        let switches = Tape::compile(eq, &dummy, &switch_roots, false);
        let outputs = Tape::compile(eq, &dummy, &output_roots, false);
        let outputs_frozen = (!eq.ir.switches.is_empty() && !output_roots.is_empty())
            .then(|| Tape::compile(eq, &dummy, &output_roots, true));
        let bonds = Tape::compile(eq, &dummy, &bond_roots, false);
        let stop_roots: Vec<NodeId> = eq.stops.iter().map(|s| s.condition).collect();
        let stops = Tape::compile(eq, &dummy, &stop_roots, false);
        // Every constant node some tape, the initial state or a time event reads.
        let mut roots: Vec<NodeId> = eq.init.clone();
        roots.extend(eq.scales.iter().flatten().map(|d| d.value));
        roots.extend(eq.time_event_switches().iter().filter_map(|(_, c)| *c));
        roots.extend(eq.time_tables.iter().filter_map(|tt| tt.shift.node()));
        roots.extend(eq.periodic.iter().map(|p| p.rate));
        for tape in [&rhs, &jac, &switches, &outputs, &bonds, &stops] {
            for &id in tape.node_of_reg.iter().skip(1) {
                if eq.ir.node(id).flags.constant {
                    roots.push(id);
                }
            }
        }
        let needed = eq.ir.needed(roots);
        let mut text = vec![None; eq.ir.len()];
        let mut stored = Vec::new();
        for (i, node) in eq.ir.nodes.iter().enumerate() {
            if !needed[i] || !node.flags.constant {
                continue;
            }
            text[i] = Some(match node.op {
                Op::Const(v) => literal(v.get()),
                Op::Param(p) => format!("p.{}", fields[p as usize]),
                _ => {
                    stored.push(NodeId(i as u32));
                    format!("c[{}]", stored.len() - 1)
                }
            });
        }
        let has_loops = [&rhs, &jac, &switches, &outputs, &bonds, &stops]
            .iter()
            .any(|t| !t.loops.is_empty());
        Layout {
            input,
            fields,
            derived,
            consts: Constants { text },
            stored,
            rhs,
            jac,
            switches,
            outputs,
            outputs_frozen,
            bonds,
            stops,
            has_loops,
        }
    }

    /// The model's parameters and settings.
    pub fn defs(&self) -> &Definitions {
        &self.input.equations.definitions
    }

    pub fn eq(&self) -> &Equations {
        self.input.equations
    }

    /// The source text of a span, on one line.
    fn text(&self, span: crate::syntax::Span) -> String {
        let s = self.input.sources.text(span);
        s.split_whitespace().collect::<Vec<_>>().join(" ")
    }

    /// The tapes with the model fields that keep their loop unknowns.
    pub fn tapes(&self) -> [(&Tape, &'static str); 6] {
        [
            (&self.rhs, "guess_rhs"),
            (&self.jac, "guess_jacobian"),
            (&self.switches, "guess_switches"),
            (&self.outputs, "guess_outputs"),
            (&self.bonds, "guess_bonds"),
            (&self.stops, "guess_stops"),
        ]
    }

    /// Where a state comes from: `the q of the C `C3` (bond 3)`.
    fn state_origin(&self, i: usize) -> String {
        let s = &self.eq().states[i];
        let mut text = format!(
            "`{}`: the {} of the {} `{}` on bond {}",
            s.name,
            var_word(s.var),
            s.kind.keyword(),
            s.element,
            s.bond
        );
        if let Some(d) = &s.description {
            let _ = write!(text, " ({})", doc_text(d));
        }
        text
    }
}

/// The name of a port variable in a sentence.
fn var_word(v: crate::syntax::ast::PortVariable) -> &'static str {
    use crate::syntax::ast::PortVariable::*;
    match v {
        Effort => "effort e (rate form)",
        Flow => "flow f (rate form)",
        Displacement => "displacement q",
        Momentum => "momentum p",
    }
}

/// User text for a doc comment: brackets escaped (units such as `[Pa]`
/// are not links).
pub fn doc_text(s: &str) -> String {
    s.replace('[', "\\[").replace(']', "\\]")
}

/// A list of string literals.
fn names<'s>(items: impl Iterator<Item = &'s str>) -> String {
    items.map(string).collect::<Vec<_>>().join(", ")
}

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

/// `Params`, its `Default`, `Values` and the resolution in dependency order.
pub fn emit_params(w: &mut Writer, l: &Layout) {
    let (defs, eq) = (l.defs(), l.eq());
    w.doc(format!(
        "The parameters of `{}`, the model's values as defaults, in SI units\n\
         (a value the model writes in `mm` is here in `m`). A derived\n\
         parameter (its expression uses others) is `None` to compute it from\n\
         its expression, or `Some(value)` to override it (as `bgc sim --set`).\n\
         Pass them to `Model::new`.",
        eq.name
    ));
    w.line("#[derive(Debug, Clone, Copy, PartialEq)]");
    w.line("#[allow(non_snake_case)]");
    w.open("pub struct Params {");
    for (i, p) in defs.params.iter().enumerate() {
        w.doc(param_doc(l, i, p));
        let ty = if l.derived[i] { "Option<f64>" } else { "f64" };
        w.line(format!("pub {}: {ty},", l.fields[i]));
    }
    w.close("}");
    emit_defaults_and_values(w, l);
    emit_resolve(w, l);
    w.line("");
    w.line("#[allow(dead_code)]");
    w.open("impl Values {");
    w.doc("The values in declaration order (as `PARAM_NAMES`).");
    w.open("pub fn to_array(self) -> [f64; N_PARAMS] {");
    let all: Vec<String> = l.fields.iter().map(|f| format!("self.{f}")).collect();
    w.line(format!("[{}]", all.join(", ")));
    w.close("}");
    w.close("}");
}

/// The doc comment of the field of parameter `i`, `p`: its description,
/// unit (SI, and how the model writes it) and definition.
fn param_doc(l: &Layout, i: usize, p: &ParamInfo) -> String {
    let mut doc = String::new();
    if let Some(d) = &p.description {
        doc.push_str(&doc_text(d));
    } else {
        doc.push_str(&format!("`{}`", p.name));
    }
    match (p.unit.as_ref().map(|u| &u.text), &p.si_unit) {
        (Some(written), Some(si)) => {
            let _ = write!(
                doc,
                " \\[{si}\\] (the model writes it in {written}; the value here is SI)"
            );
        }
        (Some(written), None) => {
            let _ = write!(doc, " \\[{written}\\]");
        }
        (None, Some(si)) => {
            let _ = write!(doc, " \\[{si}\\]");
        }
        (None, None) => {}
    }
    let _ = write!(doc, "\n\n`param {} = {}`", p.name, l.text(p.value.span));
    if l.derived[i] {
        doc.push_str("\n\n`None`: computed from this expression.");
    }
    doc
}

/// `impl Default for Params` (the model's values) and `struct Values`.
fn emit_defaults_and_values(w: &mut Writer, l: &Layout) {
    let defs = l.defs();
    let defaults = defs.param_values(&[]).unwrap_or_default();
    w.line("");
    w.open("impl Default for Params {");
    w.doc("The model's values.");
    w.line("#[allow(clippy::approx_constant, clippy::excessive_precision)]");
    w.open("fn default() -> Params {");
    w.open("Params {");
    for (i, _) in defs.params.iter().enumerate() {
        let value = if l.derived[i] {
            "None".to_string()
        } else {
            literal(defaults.get(i).copied().unwrap_or(f64::NAN))
        };
        w.line(format!("{}: {value},", l.fields[i]));
    }
    w.close("}");
    w.close("}");
    w.close("}");
    w.line("");
    w.doc("Every parameter's value, derived ones resolved (`Model::values`).");
    w.line("#[derive(Debug, Clone, Copy, PartialEq)]");
    w.line("#[allow(dead_code, non_snake_case)]");
    w.open("pub struct Values {");
    for (i, p) in defs.params.iter().enumerate() {
        w.doc(format!("`{}`", p.name));
        w.line(format!("pub {}: f64,", l.fields[i]));
    }
    w.close("}");
}

/// `Params::resolve`: every derived parameter computed in dependency order,
/// unless overridden.
fn emit_resolve(w: &mut Writer, l: &Layout) {
    let defs = l.defs();
    w.line("");
    w.line("#[allow(dead_code)]");
    w.open("impl Params {");
    w.doc(
        "Every value: each derived parameter computed, in dependency order,\n\
         from the values before it (as `bgc sim` does), unless overridden.",
    );
    w.line("#[allow(clippy::approx_constant, clippy::eq_op, clippy::excessive_precision)]");
    w.open("pub fn resolve(&self) -> Values {");
    if defs.params.is_empty() {
        w.line("Values {}");
    } else {
        w.open("let mut p = Values {");
        for f in &l.fields {
            w.line(format!("{f}: f64::NAN,"));
        }
        w.close("};");
        let param = |id: ParamId| format!("p.{}", l.fields[id.0]);
        for &id in &defs.param_order {
            let f = &l.fields[id.0];
            if l.derived[id.0] {
                let e = expr::constant(&defs.params[id.0].value, &param);
                w.open(format!("p.{f} = match self.{f} {{"));
                w.line("Some(value) => value,");
                w.line(format!("None => {e},"));
                w.close("};");
            } else {
                w.line(format!("p.{f} = self.{f};"));
            }
        }
        w.line("p");
    }
    w.close("}");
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

/// The `Model` struct.
pub fn emit_model_struct(w: &mut Writer, l: &Layout) {
    w.doc(
        "The model compiled for one set of parameter values: the constants\n\
         computed from them, the initial state, the time events, and the\n\
         unknowns of algebraic loops kept between calls (the first guess of\n\
         the next solve). With bgc's solver included it implements its\n\
         `OdeSystem`. Cloning gives an independent evaluator.",
    );
    w.line("#[derive(Debug, Clone)]");
    w.comment("`c` may be read by `new` alone, when every constant feeds the stored Jacobian.");
    w.line("#[allow(dead_code)]");
    w.open("pub struct Model {");
    w.line("params: Params,");
    w.line("values: Values,");
    w.doc("The constant nodes of the equations (the interpreter's folded registers).");
    w.line("c: Box<[f64; N_CONSTANTS]>,");
    w.line("x0: [f64; N_STATES],");
    w.doc("The declared scale of each state (see `STATE_SCALE_KIND`; 0 where none).");
    w.line("state_scale: [f64; N_STATES],");
    w.line("time_events: Vec<f64>,");
    w.line("jacobian_values: Box<[f64; N_JACOBIAN]>,");
    for (tape, field) in l.tapes() {
        let k = tape_code::guess_len(tape);
        if k > 0 {
            w.line(format!("{field}: [f64; {k}],"));
        }
    }
    if l.has_loops {
        w.line("failure: Option<LoopFailure>,");
    }
    w.close("}");
}

/// What `Model::new` computes from the parameters, as Rust expressions of
/// `p` (the values) and `c` (the constants, stored first).
struct Computed {
    /// The lines `c[k] = ...;` storing the constants.
    constants: Writer,
    /// The initial state, one expression per state.
    x0: Vec<String>,
    /// The declared scales, one per state (`0.0` where none).
    scales: Vec<String>,
    /// The time events of `step` and `ramp`: their times.
    events: Vec<String>,
    /// The tables in time: the table and its breakpoint `x` moved by the shift.
    table_events: Vec<(u32, String)>,
    /// The Jacobian entries constant in `t` and `x`: their index and value.
    constant_entries: Vec<(usize, String)>,
    /// Whether the expressions besides the constants read `p`.
    reads_p: bool,
}

impl Computed {
    fn of(l: &Layout) -> Computed {
        let (eq, consts) = (l.eq(), &l.consts);
        let mut constants = Writer::new();
        for (k, &id) in l.stored.iter().enumerate() {
            let node = eq.ir.node(id);
            let instr = instr_for(node.op, id.0, &|a: NodeId| a.0, false);
            let text = match instr {
                Some(instr) => tape_code::instr_expr(&instr, &|r| consts.operand(NodeId(r))),
                None => "f64::NAN".to_string(),
            };
            let origin = node
                .origin
                .and_then(|o| eq.ir.origins.get(o as usize))
                .map_or(String::new(), |o| format!(" // {}: {}", o.name, o.what));
            constants.line(format!("c[{k}] = {text};{origin}"));
        }
        let table_events = eq
            .time_tables
            .iter()
            .map(|tt| {
                let c = tt.shift.node().map(|c| consts.operand(c));
                let event = match (tt.shift, c) {
                    (TimeShift::Delay(_), Some(c)) => format!("x + {c}"),
                    (TimeShift::Advance(_), Some(c)) => format!("x - {c}"),
                    _ => "x".to_string(),
                };
                (tt.table as u32, event)
            })
            .collect();
        let computed = Computed {
            x0: eq.init.iter().map(|&id| consts.operand(id)).collect(),
            scales: (eq.scales.iter())
                .map(|d| d.map_or("0.0".to_string(), |d| consts.operand(d.value)))
                .collect(),
            events: (eq.time_event_switches().iter())
                .map(|(_, c)| c.map_or("0.0".to_string(), |c| consts.operand(c)))
                .collect(),
            table_events,
            constant_entries: (eq.jacobian.entries.iter().enumerate())
                .filter_map(|(k, e)| consts.text[e.value.index()].clone().map(|t| (k, t)))
                .collect(),
            reads_p: false,
            constants,
        };
        // The constants are left out: when there are any, `p` is bound anyway.
        let mut texts = (computed.x0.iter())
            .chain(&computed.scales)
            .chain(&computed.events)
            .chain(computed.table_events.iter().map(|(_, t)| t))
            .chain(computed.constant_entries.iter().map(|(_, t)| t));
        let reads_p = texts.any(|t| t.contains("p."));
        Computed {
            reads_p,
            ..computed
        }
    }
}

/// `Model::new` and the accessors of what it computed.
pub fn emit_constructor(w: &mut Writer, l: &Layout) {
    w.doc(
        "Compiles the model for `params`: resolves them, computes every\n\
         constant of the equations, the initial state and the time events.\n\
         Fails, as `bgc sim` does, when a parameter or an initial value is\n\
         not finite.",
    );
    w.line("#[allow(clippy::approx_constant, clippy::eq_op, clippy::excessive_precision)]");
    w.open("pub fn new(params: Params) -> Result<Model, ModelError> {");
    w.line("let values = params.resolve();");
    w.open("for (name, value) in PARAM_NAMES.iter().copied().zip(values.to_array()) {");
    w.open("if !value.is_finite() {");
    w.line("return Err(ModelError::NonFiniteParam { name, value });");
    w.close("}");
    w.close("}");
    let computed = Computed::of(l);
    if computed.reads_p || !l.stored.is_empty() {
        w.line("let p = &values;");
    }
    if l.stored.is_empty() {
        w.line("let c: Box<[f64; N_CONSTANTS]> = Box::new([]);");
    } else {
        boxed_zeros(w, "let mut c", "N_CONSTANTS");
        w.append(computed.constants);
    }
    emit_initial_state(w, l.eq(), &computed.x0, &computed.scales);
    emit_time_events(w, &computed.events, &computed.table_events);
    if computed.constant_entries.is_empty() {
        boxed_zeros(w, "let jacobian_values", "N_JACOBIAN");
    } else {
        w.comment("The Jacobian entries that depend on the parameters alone.");
        boxed_zeros(w, "let mut jacobian_values", "N_JACOBIAN");
        for (k, t) in &computed.constant_entries {
            w.line(format!("jacobian_values[{k}] = {t};"));
        }
    }
    emit_model_value(w, l);
    w.close("}");
    emit_accessors(w);
}

/// `x0` and `state_scale`, each refused when not finite (a scale also
/// when not positive).
fn emit_initial_state(w: &mut Writer, eq: &Equations, x0: &[String], scales: &[String]) {
    w.line(format!("let x0: [f64; N_STATES] = [{}];", x0.join(", ")));
    w.open("for (i, &value) in x0.iter().enumerate() {");
    w.open("if !value.is_finite() {");
    w.line("return Err(ModelError::NonFiniteInit { state: STATE_NAMES[i], value });");
    w.close("}");
    w.close("}");
    w.line(format!(
        "let state_scale: [f64; N_STATES] = [{}];",
        scales.join(", ")
    ));
    if eq.scales.iter().any(Option::is_some) {
        w.open("for (i, &value) in state_scale.iter().enumerate() {");
        w.open("if STATE_SCALE_KIND[i] != 0 && !(value > 0.0 && value.is_finite()) {");
        w.line("return Err(ModelError::BadScale { state: STATE_NAMES[i], value });");
        w.close("}");
        w.close("}");
    }
}

/// `time_events`: the times of `step` and `ramp` and the breakpoints of
/// the tables in time, in order.
fn emit_time_events(w: &mut Writer, events: &[String], table_events: &[(u32, String)]) {
    if events.is_empty() && table_events.is_empty() {
        w.line("let time_events = Vec::new();");
        return;
    }
    w.line(format!(
        "let mut time_events: Vec<f64> = vec![{}];",
        events.join(", ")
    ));
    for (table, event) in table_events {
        w.comment("The breakpoints of a table in time.");
        let x = tape_code::table_const(*table, "X");
        if event == "x" {
            w.line(format!("time_events.extend({x}.iter().copied());"));
        } else {
            w.line(format!("time_events.extend({x}.iter().map(|&x| {event}));"));
        }
    }
    w.line("runtime::model::order_events(&mut time_events);");
}

/// `Ok(Model { ... })`: the fields, with the tapes' registers zeroed.
fn emit_model_value(w: &mut Writer, l: &Layout) {
    w.open("Ok(Model {");
    for field in [
        "params",
        "values",
        "c",
        "x0",
        "state_scale",
        "time_events",
        "jacobian_values",
    ] {
        w.line(format!("{field},"));
    }
    for (tape, field) in l.tapes() {
        let k = tape_code::guess_len(tape);
        if k > 0 {
            w.line(format!("{field}: [0.0; {k}],"));
        }
    }
    if l.has_loops {
        w.line("failure: None,");
    }
    w.close("})");
}

/// The accessors of `Model`'s fields that `new` computed.
fn emit_accessors(w: &mut Writer) {
    let accessors = [
        ("The parameters the model was compiled for.", "params(&self) -> &Params", "params"),
        ("Every parameter's value, derived ones resolved.", "values(&self) -> &Values", "values"),
        (
            "The initial state (the model's `init` lines; 0 where none).",
            "initial_state(&self) -> &[f64; N_STATES]",
            "x0",
        ),
        (
            "The declared scale of each state (`nominal` or `atol` of its `init`, see `STATE_SCALE_KIND`).",
            "state_scale(&self) -> &[f64; N_STATES]",
            "state_scale",
        ),
        (
            "The times where the right-hand side has a kink or a jump in `t`\n\
             alone (`step`, `ramp`, the breakpoints of tables in time), sorted:\n\
             the solver stops exactly at each.",
            "time_events(&self) -> &[f64]",
            "time_events",
        ),
    ];
    for (doc, signature, field) in accessors {
        w.line("");
        w.doc(doc);
        w.open(format!("pub fn {signature} {{"));
        w.line(format!("&self.{field}"));
        w.close("}");
    }
}

/// `LET: Box<[f64; LEN]> = ...` of zeros, built on the heap (no large
/// array on the stack).
fn boxed_zeros(w: &mut Writer, binding: &str, len: &str) {
    w.line(format!(
        "{binding}: Box<[f64; {len}]> = std::convert::TryInto::try_into(vec![0.0; {len}].into_boxed_slice())"
    ));
    w.line(format!("    .expect(\"{len} values\");"));
}
