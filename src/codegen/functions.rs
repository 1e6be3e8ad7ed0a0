//! The evaluation functions of the emitted `Model`: the right-hand side,
//! the exact Jacobian, the switching functions, the outputs and the bond
//! variables, each written from the same tape the interpreter runs (see
//! `tape.rs`), with the slice-to-array conversions and the inputs each one
//! reads; plus `true_modes`, `derivatives`, `take_loop_failure` and, for
//! a model with `stop when`, `stop_conditions` and `stop`.

use crate::equations::tape::Tape;

use super::model::Layout;
use super::tape::{self as tape_code, Job};
use super::writer::Writer;

/// What one evaluation function is.
struct Function<'a> {
    doc: &'a str,
    /// `pub fn rhs(&mut self, t: f64, x: &[f64], modes: &[i8], dx: &mut [f64])`.
    signature: &'a str,
    tape: &'a Tape,
    guess: &'a str,
    /// The output parameter, its length constant, and how root `i` is stored.
    out: Option<(&'a str, &'a str)>,
    dest: &'a dyn Fn(usize) -> String,
    note: &'a dyn Fn(usize) -> String,
    frozen: bool,
    /// Constant roots are stored by `Model::new` and not recomputed.
    skip_constant_roots: bool,
}

fn emit_function(w: &mut Writer, l: &Layout, f: &Function) {
    let mut body = Writer::new();
    let job = Job {
        tape: f.tape,
        dest: f.dest,
        note: f.note,
        guess: f.guess,
        skip_constant_roots: f.skip_constant_roots,
    };
    let uses = tape_code::emit(&mut body, l.eq(), &l.consts, &job);
    w.doc(f.doc);
    w.line("#[allow(clippy::approx_constant, clippy::eq_op, clippy::excessive_precision)]");
    w.open(format!("{} {{", f.signature));
    let mut unused = Vec::new();
    if !uses.t {
        unused.push("t");
    }
    if uses.x {
        w.line("let x: &[f64; N_STATES] = std::convert::TryInto::try_into(x).expect(\"x has N_STATES values\");");
    } else {
        unused.push("x");
    }
    if f.frozen {
        if uses.modes {
            w.line(
                "let modes: &[i8; N_SWITCHES] = std::convert::TryInto::try_into(modes).expect(\"modes has N_SWITCHES values\");",
            );
        } else {
            unused.push("modes");
        }
    }
    match f.out {
        Some((name, len)) if !f.tape.roots.is_empty() => {
            w.line(format!(
                "let {name}: &mut [f64; {len}] = std::convert::TryInto::try_into({name}).expect(\"{name} has {len} values\");"
            ));
        }
        Some((name, _)) => unused.push(name),
        None => {}
    }
    if !unused.is_empty() {
        if unused.len() == 1 {
            w.line(format!("let _ = {};", unused[0]));
        } else {
            w.line(format!("let _ = ({});", unused.join(", ")));
        }
    }
    if uses.p {
        w.line("let p = &self.values;");
    }
    if uses.c {
        w.line("let c = &*self.c;");
    }
    if f.out.is_none() && uses.out {
        w.line("let out = &mut *self.jacobian_values;");
    }
    w.append(body);
    w.close("}");
}

/// The evaluation functions of `impl Model`.
pub fn emit_evaluation(w: &mut Writer, l: &Layout) {
    emit_rhs_and_jacobian(w, l);
    emit_switches(w, l);
    emit_observers(w, l);
    emit_stops(w, l);
    if l.has_loops {
        w.line("");
        w.doc(
            "The first algebraic loop that could not be solved since the last\n\
             call (cleared): the values computed then are NaN.",
        );
        w.open("pub fn take_loop_failure(&mut self) -> Option<LoopFailure> {");
        w.line("self.failure.take()");
        w.close("}");
    }
}

/// `rhs` (frozen modes) and the Jacobian: `eval_jacobian` into the model's
/// storage, `jacobian_entries` and the dense `jacobian`.
fn emit_rhs_and_jacobian(w: &mut Writer, l: &Layout) {
    let eq = l.eq();
    let state = |i: usize| eq.states[i].name.clone();
    w.line("");
    emit_function(
        w,
        l,
        &Function {
            doc: "The right-hand side `dx = f(t, x)`, every discontinuous choice frozen\n\
                  at `modes` (the signs of the switching functions; see `true_modes`).\n\
                  No allocation.\n\n\
                  # Panics\n\
                  If `x` or `dx` has not `N_STATES` values, or `modes` not `N_SWITCHES`.",
            signature: "pub fn rhs(&mut self, t: f64, x: &[f64], modes: &[i8], dx: &mut [f64])",
            tape: &l.rhs,
            guess: "guess_rhs",
            out: Some(("dx", "N_STATES")),
            dest: &|i| format!("dx[{i}]"),
            note: &|i| format!("d {}/dt", state(i)),
            frozen: true,
            skip_constant_roots: false,
        },
    );
    w.line("");
    let entry = |k: usize| {
        let e = &eq.jacobian.entries[k];
        format!("d (d {}/dt) / d {}", state(e.row), state(e.col))
    };
    emit_function(
        w,
        l,
        &Function {
            doc: "Computes the exact Jacobian entries (`JACOBIAN_POSITIONS`) into\n\
                  `self.jacobian_values`, in the frozen `modes`. No allocation.\n\
                  Entries that depend on the parameters alone were stored by `new`.",
            signature: "fn eval_jacobian(&mut self, t: f64, x: &[f64], modes: &[i8])",
            tape: &l.jac,
            guess: "guess_jacobian",
            out: None,
            dest: &|k| format!("out[{k}]"),
            note: &entry,
            frozen: true,
            skip_constant_roots: true,
        },
    );
    w.line("");
    w.doc(
        "The exact Jacobian entries `d dx[row] / d x[column]` at\n\
         `JACOBIAN_POSITIONS`, in the frozen `modes`. No allocation.",
    );
    w.open("pub fn jacobian_entries(&mut self, t: f64, x: &[f64], modes: &[i8]) -> &[f64; N_JACOBIAN] {");
    w.line("self.eval_jacobian(t, x, modes);");
    w.line("&self.jacobian_values");
    w.close("}");
    w.line("");
    w.doc(
        "The exact Jacobian, dense and row-major: `jac[i * N_STATES + j] = d dx[i] / d x[j]`.\n\
         No allocation.\n\n\
         # Panics\n\
         If `jac` has not `N_STATES * N_STATES` values.",
    );
    w.open("pub fn jacobian(&mut self, t: f64, x: &[f64], modes: &[i8], jac: &mut [f64]) {");
    w.line("assert_eq!(jac.len(), N_STATES * N_STATES, \"jac has N_STATES^2 values\");");
    w.line("self.eval_jacobian(t, x, modes);");
    w.line("let values = &self.jacobian_values;");
    w.line("runtime::model::scatter_dense(&JACOBIAN_POSITIONS, N_STATES, jac, |k| values[k]);");
    w.close("}");
}

/// `switches` (the true switching functions), `true_modes` and
/// `derivatives` with the true modes.
fn emit_switches(w: &mut Writer, l: &Layout) {
    w.line("");
    emit_function(
        w,
        l,
        &Function {
            doc: "The switching functions `g` (true values, not frozen); the solver\n\
                  locates their sign changes. No allocation.\n\n\
                  # Panics\n\
                  If `x` has not `N_STATES` values or `g` not `N_SWITCHES`.",
            signature: "pub fn switches(&mut self, t: f64, x: &[f64], g: &mut [f64])",
            tape: &l.switches,
            guess: "guess_switches",
            out: Some(("g", "N_SWITCHES")),
            dest: &|k| format!("g[{k}]"),
            note: &|k| format!("switch {k}"),
            frozen: false,
            skip_constant_roots: false,
        },
    );
    w.line("");
    w.doc(
        "The modes that match the true signs of the switching functions at\n\
         `(t, x)`: what `rhs` needs outside a solver.",
    );
    w.open("pub fn true_modes(&mut self, t: f64, x: &[f64]) -> [i8; N_SWITCHES] {");
    w.line("let mut g = [0.0; N_SWITCHES];");
    w.line("self.switches(t, x, &mut g);");
    w.line("g.map(|v| kernels::sign(v) as i8)");
    w.close("}");
    w.line("");
    w.doc("`dx = f(t, x)` with the true modes (`true_modes`, then `rhs`).");
    w.open("pub fn derivatives(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {");
    w.line("let modes = self.true_modes(t, x);");
    w.line("self.rhs(t, x, &modes, dx);");
    w.close("}");
    w.line("");
}

/// `outputs` and `bond_values`, with the true signs.
fn emit_observers(w: &mut Writer, l: &Layout) {
    let eq = l.eq();
    let output = |i: usize| eq.outputs[i].name.clone();
    emit_function(
        w,
        l,
        &Function {
            doc: "The outputs at `(t, x)` (see the module `output`), with the true\n\
                  signs. No allocation.\n\n\
                  # Panics\n\
                  If `x` has not `N_STATES` values or `out` not `N_OUTPUTS`.",
            signature: "pub fn outputs(&mut self, t: f64, x: &[f64], out: &mut [f64])",
            tape: &l.outputs,
            guess: "guess_outputs",
            out: Some(("out", "N_OUTPUTS")),
            dest: &|i| format!("out[{i}]"),
            note: &output,
            frozen: false,
            skip_constant_roots: false,
        },
    );
    if let Some(frozen) = &l.outputs_frozen {
        w.line("");
        emit_function(
            w,
            l,
            &Function {
                doc: "The outputs at `(t, x)` in the frozen `modes` (the sides of a row's\n\
                      Filippov blend on a switching surface; see `runtime::run::run`).\n\
                      No allocation.\n\n\
                      # Panics\n\
                      If `x` has not `N_STATES` values, `modes` not `N_SWITCHES` or `out`\n\
                      not `N_OUTPUTS`.",
                signature:
                    "pub fn outputs_in(&mut self, t: f64, x: &[f64], modes: &[i8], out: &mut [f64])",
                tape: frozen,
                guess: "guess_outputs",
                out: Some(("out", "N_OUTPUTS")),
                dest: &|i| format!("out[{i}]"),
                note: &output,
                frozen: true,
                skip_constant_roots: false,
            },
        );
    }
    w.line("");
    let bond = |i: usize| {
        let b = &eq.bonds[i / 2];
        format!(
            "{} of bond {} ({} -> {})",
            if i.is_multiple_of(2) {
                "effort"
            } else {
                "flow"
            },
            b.name,
            b.tail,
            b.head
        )
    };
    emit_function(
        w,
        l,
        &Function {
            doc: "The effort and flow of every bond at `(t, x)` (see `BOND_NAMES`):\n\
                  `out[2 b]` the effort of bond `b`, `out[2 b + 1]` its flow, with\n\
                  the true signs. No allocation.\n\n\
                  # Panics\n\
                  If `x` has not `N_STATES` values or `out` not `2 * N_BONDS`.",
            signature: "pub fn bond_values(&mut self, t: f64, x: &[f64], out: &mut [f64])",
            tape: &l.bonds,
            guess: "guess_bonds",
            out: Some(("out", "2 * N_BONDS")),
            dest: &|i| format!("out[{i}]"),
            note: &bond,
            frozen: false,
            skip_constant_roots: false,
        },
    );
}

/// `stop_conditions` and `stop`, when the model has `stop when`.
fn emit_stops(w: &mut Writer, l: &Layout) {
    let eq = l.eq();
    if !eq.stops.is_empty() {
        let stop = |i: usize| format!("stop condition {i}");
        w.line("");
        emit_function(
            w,
            l,
            &Function {
                doc: "The truth (1 or 0) of each `stop when` condition at `(t, x)`, with\n\
                      the true signs. No allocation.\n\n\
                      # Panics\n\
                      If `x` has not `N_STATES` values or `out` not `N_STOPS`.",
                signature: "pub fn stop_conditions(&mut self, t: f64, x: &[f64], out: &mut [f64])",
                tape: &l.stops,
                guess: "guess_stops",
                out: Some(("out", "N_STOPS")),
                dest: &|i| format!("out[{i}]"),
                note: &stop,
                frozen: false,
                skip_constant_roots: false,
            },
        );
        w.line("");
        w.doc("Whether a `stop when` condition holds at `(t, x)`: the run ends there.");
        w.open("pub fn stop(&mut self, t: f64, x: &[f64]) -> bool {");
        w.line("let mut holds = [0.0; N_STOPS];");
        w.line("self.stop_conditions(t, x, &mut holds);");
        w.line("holds.iter().any(|&v| v != 0.0)");
        w.close("}");
    }
}
