//! The `Model` struct and `Model::new`: the constants computed from the
//! parameters, the initial state, the time events, the Jacobian entries
//! constant in `t` and `x`, and the accessors.

use crate::equations::ir::NodeId;
use crate::equations::tape::instr_for;
use crate::equations::{Equations, TimeShift};

use super::super::tape as tape_code;
use super::super::writer::Writer;
use super::Layout;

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
