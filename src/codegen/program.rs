//! The program half of the emitted file: the error types, the simulation
//! settings of the model's `sim` block, the `solver::OdeSystem` impl with
//! the interpreter's choices (band heuristic, banded Jacobian), `simulate`
//! (the run of `bgc sim`: same grid, tolerances, method and output
//! evaluation), the optional `main` that prints `bgc sim`'s CSV, and the
//! runtime modules pasted verbatim (`runtime`, `solver`).

use crate::equations::tape::Tape;
use crate::graph::expr::{Expr, ParamId};
use crate::runtime::solver::Method;

use super::expr;
use super::model::Layout;
use super::tape::{self as tape_code, Job};
use super::writer::Writer;

/// `ModelError` and, for models with algebraic loops, `LoopFailure`.
pub fn emit_errors(w: &mut Writer, l: &Layout) {
    w.doc("Why `Model::new` refused a set of parameters.");
    w.line("#[derive(Debug, Clone, PartialEq)]");
    w.line("#[allow(dead_code)]");
    w.open("pub enum ModelError {");
    w.doc("A parameter value is infinite or NaN.");
    w.line("NonFiniteParam { name: &'static str, value: f64 },");
    w.doc("An initial value is infinite or NaN.");
    w.line("NonFiniteInit { state: &'static str, value: f64 },");
    w.doc("A declared `nominal` or `atol` of a state is not a positive number.");
    w.line("BadScale { state: &'static str, value: f64 },");
    w.close("}");
    w.line("");
    w.open("impl std::fmt::Display for ModelError {");
    w.open("fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {");
    w.open("match self {");
    w.line("ModelError::NonFiniteParam { name, value } => write!(f, \"the parameter `{name}` is {value}\"),");
    w.line("ModelError::NonFiniteInit { state, value } => write!(f, \"the initial value of `{state}` is {value}\"),");
    w.line("ModelError::BadScale { state, value } => write!(f, \"the declared scale of `{state}` must be a positive number, not {value}\"),");
    w.close("}");
    w.close("}");
    w.close("}");
    w.line("");
    w.line("impl std::error::Error for ModelError {}");
    if l.has_loops {
        w.line("");
        w.doc(
            "An algebraic loop that Newton's method could not solve (singular\n\
             matrix, non-finite residual, or no convergence).",
        );
        w.line("#[derive(Debug, Clone, Copy, PartialEq)]");
        w.line("#[allow(dead_code)]");
        w.open("pub struct LoopFailure {");
        w.doc("The loop, by its number in the comments of the generated code.");
        w.line("pub loop_index: usize,");
        w.line("pub t: f64,");
        w.doc("The largest absolute residual at the last iterate.");
        w.line("pub residual: f64,");
        w.doc("The matrix `d residual / d unknown` was singular.");
        w.line("pub singular: bool,");
        w.close("}");
    }
}

/// `Settings` (with the solver: also its grid and solver options).
pub fn emit_settings(w: &mut Writer, l: &Layout, with_solver: bool) {
    let s = &l.defs().settings;
    let fields: &[(&str, &str, &Option<Expr>)] = &[
        (
            "t_start",
            "Start time \\[s\\] (`t_start`): the initial state is the state then.",
            &s.t_start,
        ),
        ("t_end", "End time \\[s\\] (`t_end`).", &s.t_end),
        ("dt", "Interval between output rows \\[s\\] (`dt`).", &s.dt),
        ("rtol", "Relative tolerance (`rtol`).", &s.rtol),
        (
            "atol",
            "Absolute tolerance as a fraction of each state's scale (`atol`): see\n\
             `bgc sim`'s tolerance rule in docs/language.md.",
            &s.atol,
        ),
        (
            "max_step",
            "Largest solver step \\[s\\] (`max_step`).",
            &s.max_step,
        ),
    ];
    w.doc(
        "The settings of a run: the model's `sim` block evaluated for the\n\
         parameter values, and `bgc sim`'s defaults for what it leaves out\n\
         (`runtime::settings`, the same code).",
    );
    w.line("#[derive(Debug, Clone, Copy, PartialEq)]");
    w.line("#[allow(dead_code)]");
    w.open("pub struct Settings {");
    for (name, doc, _) in fields {
        w.doc(*doc);
        w.line(format!("pub {name}: f64,"));
    }
    if with_solver {
        w.doc("The method (`solver`; `Auto` chooses from the stiffness at the start).");
        w.line("pub method: solver::Method,");
    }
    w.doc("Most step attempts before the solver gives up.");
    w.line("pub max_steps: usize,");
    w.close("}");
    w.line("");
    w.line("#[allow(dead_code)]");
    w.open("impl Settings {");
    emit_settings_new(w, l, fields, with_solver);
    if with_solver {
        emit_settings_run(w, fields);
    }
    w.close("}");
}

/// The settings' fields: name, documentation and the model's expression.
type Fields<'a> = [(&'a str, &'a str, &'a Option<Expr>)];

/// `Settings::new`: the `sim` block's expressions for the parameter
/// values, resolved by `runtime::settings::Given::resolve`.
fn emit_settings_new(w: &mut Writer, l: &Layout, fields: &Fields, with_solver: bool) {
    w.doc("The settings for the parameter values `p` (`Model::values`).");
    w.line("#[allow(clippy::approx_constant, clippy::eq_op, clippy::excessive_precision)]");
    w.open("pub fn new(p: &Values) -> Settings {");
    let param = |id: ParamId| format!("p.{}", l.fields[id.0]);
    let mut uses_p = false;
    let mut lines = Vec::new();
    for (name, _, e) in fields {
        let text = match e {
            Some(e) => {
                let text = expr::constant(e, &param);
                uses_p |= text.contains("p.");
                format!("Some({text})")
            }
            None => "None".to_string(),
        };
        lines.push(format!("{name}: {text},"));
    }
    if !uses_p {
        w.line("let _ = p;");
    }
    w.open("let s = runtime::settings::Given {");
    for line in lines {
        w.line(line);
    }
    w.line("max_steps: None,");
    w.close("}");
    w.line(".resolve();");
    w.open("Settings {");
    copy_fields(w, fields, "s");
    if with_solver {
        // The variant's name in the pasted solver is its `Debug` form.
        let method = l.defs().settings.solver.map_or(Method::Auto, |(m, _)| m);
        w.line(format!("method: solver::Method::{method:?},"));
    }
    w.line("max_steps: s.max_steps,");
    w.close("}");
    w.close("}");
}

/// The settings' fields of a struct expression, each from the same field
/// of `from` (the emitted `Settings` and the runtime's have the same
/// fields, the method and `max_steps` apart).
fn copy_fields(w: &mut Writer, fields: &Fields, from: &str) {
    for (name, _, _) in fields {
        w.line(format!("{name}: {from}.{name},"));
    }
}

/// `Settings::run`, `grid` and `solver_options`: the runtime's form of
/// the settings and the runtime's rules on it.
fn emit_settings_run(w: &mut Writer, fields: &Fields) {
    w.line("");
    w.doc("These settings as the runtime takes them (`runtime::settings`), the method apart.");
    w.open("pub fn run(&self) -> runtime::settings::Settings {");
    w.open("runtime::settings::Settings {");
    copy_fields(w, fields, "self");
    w.line("max_steps: self.max_steps,");
    w.close("}");
    w.close("}");
    w.line("");
    w.doc("The output times: from `t_start` every `dt`, the last exactly `t_end`.");
    w.open("pub fn grid(&self) -> Vec<f64> {");
    w.line("self.run().grid()");
    w.close("}");
    w.line("");
    w.doc(
        "The solver options for a run of `model` from its initial state: the\n\
         tolerance rule of `bgc sim` (`runtime::run::tolerances`, the same code).",
    );
    w.open("pub fn solver_options(&self, model: &mut Model) -> solver::SolverOptions {");
    w.line("let x0 = model.initial_state().to_vec();");
    w.line("let given: Vec<solver::tolerance::StateScale> = (0..N_STATES)");
    w.line("    .map(|i| solver::tolerance::StateScale::from_kind(STATE_SCALE_KIND[i], model.state_scale()[i]))");
    w.line("    .collect();");
    w.line("let run = self.run();");
    w.line("let tol = runtime::run::tolerances(model, &run, &x0, &given);");
    w.line("runtime::run::options(&run, self.method, &tol)");
    w.close("}");
}

/// `impl solver::OdeSystem for Model`, with `Model`'s choices of the interpreter.
pub fn emit_ode_system(w: &mut Writer, l: &Layout) {
    let eq = l.input.equations;
    w.open("impl solver::OdeSystem for Model {");
    w.open("fn n_states(&self) -> usize {");
    w.line("N_STATES");
    w.close("}");
    w.open("fn n_switches(&self) -> usize {");
    w.line("N_SWITCHES");
    w.close("}");
    w.open("fn rhs(&mut self, t: f64, x: &[f64], modes: &[i8], dx: &mut [f64]) {");
    w.line("Model::rhs(self, t, x, modes, dx);");
    w.close("}");
    w.open("fn jacobian(&mut self, t: f64, x: &[f64], modes: &[i8], jac: &mut [f64]) {");
    w.line("Model::jacobian(self, t, x, modes, jac);");
    w.close("}");
    w.open("fn switches(&mut self, t: f64, x: &[f64], g: &mut [f64]) {");
    w.line("Model::switches(self, t, x, g);");
    w.close("}");
    w.open("fn time_events(&self) -> &[f64] {");
    w.line("&self.time_events");
    w.close("}");
    emit_input_step_limit(w, l);
    emit_varying_step_limit(w, l);
    if !eq.stops.is_empty() {
        w.open("fn stop(&mut self, t: f64, x: &[f64]) -> bool {");
        w.line("Model::stop(self, t, x)");
        w.close("}");
    }
    w.comment("Banded when that pays, as bgc's interpreter decides (`linear::band_pays`).");
    w.open("fn bandwidth(&self) -> Option<(usize, usize)> {");
    w.line("let (ml, mu) = JACOBIAN_BAND;");
    w.line("solver::linear::band_pays(N_STATES, ml, mu).then_some(JACOBIAN_BAND)");
    w.close("}");
    w.open(
        "fn jacobian_band(&mut self, t: f64, x: &[f64], modes: &[i8], band: &mut [f64]) -> bool {",
    );
    w.line("self.eval_jacobian(t, x, modes);");
    w.line("let values = &self.jacobian_values;");
    w.line(
        "runtime::model::scatter_band(&JACOBIAN_POSITIONS, JACOBIAN_BAND, band, |k| values[k]);",
    );
    w.line("true");
    w.close("}");
    w.open("fn sparsity(&self) -> Option<&[(usize, usize)]> {");
    w.line("Some(&JACOBIAN_POSITIONS)");
    w.close("}");
    w.open("fn jacobian_sparse(&mut self, t: f64, x: &[f64], modes: &[i8], values: &mut [f64]) {");
    w.line("self.eval_jacobian(t, x, modes);");
    w.line("values.copy_from_slice(&self.jacobian_values[..]);");
    w.close("}");
    w.close("}");
}

/// `input_step_limit` when the model has periodic inputs of constant rate
/// (else the trait's default, no limit): the runtime's rule on their rates
/// (of `Equations::periodic`), for the parameter values.
fn emit_input_step_limit(w: &mut Writer, l: &Layout) {
    let rates: Vec<String> = l
        .input
        .equations
        .periodic_rate_nodes(false)
        .into_iter()
        .map(|rate| l.consts.operand(rate))
        .collect();
    if rates.is_empty() {
        return;
    }
    w.open("fn input_step_limit(&self) -> f64 {");
    if rates.iter().any(|t| t.contains("p.")) {
        w.line("let p = &self.values;");
    }
    if rates.iter().any(|t| t.contains("c[")) {
        w.line("let c = &self.c;");
    }
    w.line(format!(
        "runtime::model::input_step_limit(&[{}])",
        rates.join(", ")
    ));
    w.close("}");
}

/// `has_varying_inputs` and `varying_step_limit` when the model has
/// periodic inputs whose rate changes in time (else the trait's defaults):
/// their rates at `t` from the tape the interpreter runs (true signs, no
/// state), under the runtime's rule.
fn emit_varying_step_limit(w: &mut Writer, l: &Layout) {
    let eq = l.input.equations;
    let roots = eq.periodic_rate_nodes(true);
    if roots.is_empty() {
        return;
    }
    // The instructions do not depend on the parameter values (see `Layout`).
    let tape = Tape::compile(eq, &vec![0.0; eq.definitions.params.len()], &roots, false);
    let mut body = Writer::new();
    let job = Job {
        tape: &tape,
        dest: &|i| format!("rates[{i}]"),
        note: &|i| format!("the angular rate of varying input {i} [rad/s]"),
        guess: "",
        skip_constant_roots: false,
    };
    let uses = tape_code::emit(&mut body, eq, &l.consts, &job);
    w.open("fn has_varying_inputs(&self) -> bool {");
    w.line("true");
    w.close("}");
    w.line("#[allow(clippy::approx_constant, clippy::eq_op, clippy::excessive_precision)]");
    w.open("fn varying_step_limit(&mut self, t: f64) -> f64 {");
    if !uses.t {
        w.line("let _ = t;");
    }
    if uses.p {
        w.line("let p = &self.values;");
    }
    if uses.c {
        w.line("let c = &*self.c;");
    }
    w.line(format!("let mut rates = [0.0; {}];", roots.len()));
    w.append(body);
    w.line("runtime::model::input_step_limit(&rates)");
    w.close("}");
}

/// `SimError` and `simulate`.
pub fn emit_simulate(w: &mut Writer, l: &Layout) {
    let eq = l.input.equations;
    w.doc("Why `simulate` stopped early.");
    w.line("#[derive(Debug, Clone, PartialEq)]");
    w.line("#[allow(dead_code)]");
    w.open("pub enum SimError {");
    w.doc("The solver failed, or `row` returned `false` (kind `Stopped`).");
    w.line("Solver(solver::SolverError),");
    w.doc("A column is not finite at `t`: that row was not handed on.");
    w.line("NonFiniteOutput { t: f64, column: &'static str, value: f64 },");
    w.close("}");
    w.line("");
    w.open("impl std::fmt::Display for SimError {");
    w.open("fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {");
    w.open("match self {");
    w.line("SimError::Solver(e) => write!(f, \"{e}\"),");
    w.line("SimError::NonFiniteOutput { t, column, value } => write!(f, \"the output `{column}` is {value} at t = {t}\"),");
    w.close("}");
    w.close("}");
    w.close("}");
    w.line("");
    w.line("impl std::error::Error for SimError {}");
    w.line("");
    w.doc("What a run of `simulate` found on its way.");
    w.line("#[derive(Debug, Clone, PartialEq)]");
    w.line("#[allow(dead_code)]");
    w.open("pub struct Report {");
    w.doc("The solver's work counters.");
    w.line("pub stats: solver::Stats,");
    w.doc(
        "Where a DOPRI5 run (`solver = dopri5` in the model's `sim` block) was\n\
         first found stiff: the time and the state (an index of `STATE_NAMES`)\n\
         that carried the stiffness. `bgc sim` warns of it (`W0017`).",
    );
    w.line("pub stiff: Option<(f64, usize)>,");
    w.close("}");
    w.line("");
    w.doc(
        "The run of `bgc sim`: integrates `model` from its initial state with\n\
         the settings' method and tolerances, and calls `row(t, columns)` at\n\
         every time of the settings' grid (`COLUMN_NAMES`, all finite);\n\
         `row` returns `false` to stop. A `stop when` condition ends the run\n\
         with a last row at the time it first holds. Same steps, same numbers\n\
         as the interpreter. Gives the solver's work counters and where an\n\
         explicit run was found stiff.",
    );
    w.line("#[allow(dead_code)]");
    w.open("pub fn simulate(");
    w.line("model: &mut Model,");
    w.line("settings: &Settings,");
    w.line("row: &mut dyn FnMut(f64, &[f64]) -> bool,");
    w.reopen(") -> Result<Report, SimError> {");
    w.line("let x0 = model.initial_state().to_vec();");
    w.line("let opts = settings.solver_options(model);");
    w.line("let run = settings.run();");
    w.line("let mut integrator = runtime::run::start(model, &run, &x0, &opts).map_err(SimError::Solver)?;");
    let outputs = if eq.outputs.is_empty() {
        "None"
    } else {
        w.comment("A separate evaluator, as the interpreter's `output_evaluator`.");
        w.line("let mut outputs = model.clone();");
        if l.outputs_frozen.is_some() {
            "Some(&mut |t: f64, x: &[f64], modes: Option<&[i8]>, v: &mut [f64]| match modes { Some(m) => outputs.outputs_in(t, x, m, v), None => outputs.outputs(t, x, v) })"
        } else {
            "Some(&mut |t: f64, x: &[f64], _: Option<&[i8]>, v: &mut [f64]| outputs.outputs(t, x, v))"
        }
    };
    w.line("let mut values = [0.0; N_COLUMNS];");
    w.line(format!(
        "let result = runtime::run::run(&mut integrator, model, &run, {outputs}, &mut values, row);"
    ));
    w.open("match result {");
    w.line("Ok(()) => Ok(Report { stats: integrator.stats().clone(), stiff: integrator.stiff_found() }),");
    w.line("Err(runtime::run::RunError::Solver(e)) => Err(SimError::Solver(e)),");
    w.open("Err(runtime::run::RunError::NonFiniteOutput { t, column, value, .. }) => {");
    w.line("Err(SimError::NonFiniteOutput { t, column: COLUMN_NAMES[column], value })");
    w.close("}");
    w.close("}");
    w.close("}");
}

/// `main`: `bgc sim`'s CSV of the default run on stdout.
pub fn emit_main(w: &mut Writer, file: &str) {
    w.doc(
        "Prints the CSV of `bgc sim` for the model's default run: the header\n\
         `CSV_HEADER`, then one row per output time (`runtime::csv::push_row`).\n\
         Exit code 1 when the run fails (the rows before stay printed); a\n\
         solver failure also prints the last state, by name. A DOPRI5 run\n\
         found stiff warns as `bgc sim` does (`W0017`). A closed stdout\n\
         ends the run quietly (the reader has what it wanted); a closed\n\
         stderr is ignored (no panic).",
    );
    w.open("fn main() {");
    w.line("use std::io::Write as _;");
    w.open("let mut model = match Model::new(Params::default()) {");
    w.line("Ok(model) => model,");
    w.open("Err(e) => {");
    w.line("let _ = writeln!(std::io::stderr(), \"error: {e}\");");
    w.line("std::process::exit(1);");
    w.close("}");
    w.close("};");
    w.line("let settings = Settings::new(model.values());");
    w.line("let stdout = std::io::stdout();");
    w.line("let mut out = std::io::BufWriter::new(stdout.lock());");
    w.line("let mut line = String::from(CSV_HEADER);");
    w.line("let mut io_error = out.write_all(line.as_bytes()).err();");
    w.open("let result = simulate(&mut model, &settings, &mut |t, values| {");
    w.line("line.clear();");
    w.line("runtime::csv::push_row(&mut line, t, values);");
    w.open("match out.write_all(line.as_bytes()) {");
    w.line("Ok(()) => io_error.is_none(),");
    w.open("Err(e) => {");
    w.line("io_error = Some(e);");
    w.line("false");
    w.close("}");
    w.close("}");
    w.close("});");
    w.open("if let Err(e) = out.flush() {");
    w.line("io_error = io_error.or(Some(e));");
    w.close("}");
    w.open("if let Some(e) = io_error {");
    w.open("if e.kind() != std::io::ErrorKind::BrokenPipe {");
    w.line("let _ = writeln!(std::io::stderr(), \"error: cannot write the CSV: {e}\");");
    w.line("std::process::exit(2);");
    w.close("}");
    w.line("return;");
    w.close("}");
    w.open("let e = match result {");
    w.open("Ok(report) => {");
    w.open("if let Some((t, i)) = report.stiff {");
    w.comment("`bgc sim`'s W0017, in its words.");
    w.line("let _ = writeln!(std::io::stderr(), \"warning[W0017]: the model is stiff for `solver = dopri5`: from t = {t} its steps were held back by stability, not accuracy\");");
    w.line("let _ = writeln!(std::io::stderr(), \"  the stiffness is in the state `{}`\", STATE_NAMES[i]);");
    w.line("let _ = writeln!(std::io::stderr(), \"  help: `solver = auto` (or no `solver`) switches to a stiff method when the run becomes stiff; or choose one: `solver = radau5`\");");
    w.close("}");
    w.line("return;");
    w.close("}");
    w.line("Err(e) => e,");
    w.close("};");
    w.line("let _ = writeln!(std::io::stderr(), \"error: {e}\");");
    w.open("if let SimError::Solver(s) = &e {");
    w.comment("The last accepted state, by name, as `bgc sim`'s note gives it.");
    w.line("let state: Vec<String> = STATE_NAMES.iter().zip(&s.x).map(|(n, v)| format!(\"{n} = {v}\")).collect();");
    w.open("if !state.is_empty() {");
    w.line("let _ = writeln!(std::io::stderr(), \"  the state at t = {}: {}\", s.t, state.join(\", \"));");
    w.close("}");
    w.line(format!(
        "let _ = writeln!(std::io::stderr(), \"  `bgc sim {}` names the law that caused it\");",
        file.escape_default()
            .to_string()
            .replace('{', "{{")
            .replace('}', "}}")
    ));
    w.close("}");
    w.line("std::process::exit(1);");
    w.close("}");
}
