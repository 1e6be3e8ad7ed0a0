//! A compiled [`Tape`] as straight-line Rust: one `let` per register, in
//! the tape's order, each computing the same floating-point operation as
//! the interpreter's instruction (so emitted code and `bgc sim` agree to
//! the last bit). An algebraic loop becomes the same Newton iteration as
//! the tape's `SolveLoop`, written out with the loop's body inside a Rust
//! `loop`, and its unknowns kept in a model field between calls as the
//! interpreter keeps them in its registers; a `Sensitivity` becomes the
//! same LU solve.
//!
//! Constant nodes (numbers and parameter expressions) are not computed
//! here: they are literals, fields of the parameter values (`p.name`) or
//! entries of the model's constant table (`c[k]`), see [`Constants`].

use crate::equations::ir::{CmpOp, Fn1, Fn2, NodeId, Op};
use crate::equations::tape::{Instr, Reg, Tape, TapeLoop};
use crate::equations::Equations;

use super::writer::Writer;

/// The Rust text of every constant node the tapes read.
#[derive(Debug, Clone)]
pub struct Constants {
    /// Per IR node: `Some(text)` for a constant node (a literal, `p.name`
    /// or `c[k]`), `None` for a node computed at run time.
    pub text: Vec<Option<String>>,
}

impl Constants {
    /// The operand text of a node: its constant text or its variable `vN`.
    pub fn operand(&self, id: NodeId) -> String {
        match &self.text[id.index()] {
            Some(text) => text.clone(),
            None => var(id),
        }
    }
}

/// The variable of a computed node.
pub fn var(id: NodeId) -> String {
    format!("v{}", id.0)
}

/// Which inputs a piece of generated code reads.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Uses {
    pub t: bool,
    pub x: bool,
    pub modes: bool,
    /// Parameter values `p`.
    pub p: bool,
    /// The constant table `c`.
    pub c: bool,
    /// The loop-unknown field and the failure field of the model.
    pub loops: bool,
    /// Some root is stored.
    pub out: bool,
}

impl Uses {
    fn operand(&mut self, text: &str) {
        self.p |= text.starts_with("p.");
        self.c |= text.starts_with("c[");
    }
}

/// The Rust expression of a plain instruction whose operands are `operand(reg)`.
pub fn instr_expr(instr: &Instr, operand: &dyn Fn(Reg) -> String) -> String {
    let is_literal =
        |s: &str| s.starts_with(|c: char| c.is_ascii_digit() || c == '-') || s.starts_with("f64::");
    // A method call on an operand, or the same function by path for a literal.
    let method = |name: &str, a: Reg, b: Option<Reg>| {
        let ta = operand(a);
        let rest = b.map(operand);
        match (is_literal(&ta), rest) {
            (false, None) => format!("{ta}.{name}()"),
            (false, Some(tb)) => format!("{ta}.{name}({tb})"),
            (true, None) => format!("f64::{name}({ta})"),
            (true, Some(tb)) => format!("f64::{name}({ta}, {tb})"),
        }
    };
    let bin = |a: Reg, sym: &str, b: Reg| format!("{} {sym} {}", operand(a), operand(b));
    let both = |op: &str, a: Reg, b: Reg| {
        format!(
            "kernels::truth({} != 0.0 {op} {} != 0.0)",
            operand(a),
            operand(b)
        )
    };
    let in_mode = |kernel: &str, switch: u32, a: Reg, b: Reg| {
        format!(
            "kernels::{kernel}(modes[{switch}], {}, {})",
            operand(a),
            operand(b)
        )
    };
    match *instr {
        Instr::State { index, .. } => format!("x[{index}]"),
        Instr::Time { .. } => "t".to_string(),
        Instr::Add { a, b, .. } => bin(a, "+", b),
        Instr::Sub { a, b, .. } => bin(a, "-", b),
        Instr::Mul { a, b, .. } => bin(a, "*", b),
        Instr::Div { a, b, .. } => bin(a, "/", b),
        Instr::Pow { a, b, .. } => format!("kernels::pow({}, {})", operand(a), operand(b)),
        Instr::Neg { a, .. } => {
            let ta = operand(a);
            if ta.starts_with('-') {
                format!("-({ta})")
            } else {
                format!("-{ta}")
            }
        }
        Instr::Call1 { f, a, .. } => match call1(f) {
            Ok(name) => method(name, a, None),
            Err(kernel) => format!("kernels::{kernel}({})", operand(a)),
        },
        Instr::Call2 { f, a, b, .. } => match f {
            Fn2::Atan2 => method("atan2", a, Some(b)),
            Fn2::Ssqrt => format!("kernels::ssqrt({}, {})", operand(a), operand(b)),
        },
        Instr::SignMode { switch, .. } => format!("f64::from(modes[{switch}])"),
        Instr::Abs { a, .. } => method("abs", a, None),
        Instr::Min { a, b, .. } => method("min", a, Some(b)),
        Instr::Max { a, b, .. } => method("max", a, Some(b)),
        Instr::AbsMode { a, switch, .. } => {
            format!("kernels::abs_in(modes[{switch}], {})", operand(a))
        }
        Instr::MinMode { a, b, switch, .. } => in_mode("min_in", switch, a, b),
        Instr::MaxMode { a, b, switch, .. } => in_mode("max_in", switch, a, b),
        Instr::CmpMode { op, switch, .. } => {
            // `CmpOp::holds_in_mode`: the sign of `a - b` against zero.
            format!("kernels::truth(modes[{switch}] {} 0)", op.symbol())
        }
        Instr::CmpTrue { op, a, b, .. } => {
            format!("kernels::truth({})", bin(a, cmp_symbol(op), b))
        }
        Instr::And { a, b, .. } => both("&&", a, b),
        Instr::Or { a, b, .. } => both("||", a, b),
        Instr::Not { a, .. } => format!("kernels::truth({} == 0.0)", operand(a)),
        Instr::Select {
            cond,
            then,
            otherwise,
            ..
        } => format!(
            "if {} != 0.0 {{ {} }} else {{ {} }}",
            operand(cond),
            operand(then),
            operand(otherwise)
        ),
        Instr::Table {
            table, a, order, ..
        } => format!(
            "kernels::table(&{}, &{}, &{}, {}, {order})",
            table_const(table, "X"),
            table_const(table, "Y"),
            table_const(table, "SLOPES"),
            operand(a)
        ),
        Instr::TableSwitch { table, a, .. } => format!(
            "kernels::table_switch(&{}, {})",
            table_const(table, "X"),
            operand(a)
        ),
        Instr::SolveLoop { .. } | Instr::Sensitivity { .. } => "f64::NAN".to_string(),
    }
}

/// How a one-argument function is called: `Ok` the name of an `f64`
/// method, `Err` the name of a kernel (`kernels::sign`).
fn call1(f: Fn1) -> Result<&'static str, &'static str> {
    match f {
        Fn1::Sqrt => Ok("sqrt"),
        Fn1::Exp => Ok("exp"),
        Fn1::Ln => Ok("ln"),
        Fn1::Log10 => Ok("log10"),
        Fn1::Sin => Ok("sin"),
        Fn1::Cos => Ok("cos"),
        Fn1::Tan => Ok("tan"),
        Fn1::Atan => Ok("atan"),
        Fn1::Tanh => Ok("tanh"),
        Fn1::SignOf => Err("sign"),
        Fn1::SafeRecip => Err("safe_recip"),
        Fn1::Finite0 => Err("finite0"),
    }
}

/// The name of a table's constant array: `TABLE_0_X` (breakpoints), `_Y`
/// (values), `_SLOPES` (the cubic's slopes; empty for a linear table).
pub fn table_const(table: u32, part: &str) -> String {
    format!("TABLE_{table}_{part}")
}

fn cmp_symbol(op: CmpOp) -> &'static str {
    op.symbol()
}

/// One tape to write as a function body.
pub struct Job<'a> {
    pub tape: &'a Tape,
    /// Where root `i` is stored (`dx[0]`).
    pub dest: &'a dyn Fn(usize) -> String,
    /// A comment for root `i` (what it is).
    pub note: &'a dyn Fn(usize) -> String,
    /// The model field (`[f64; K]`) that keeps this tape's loop unknowns.
    pub guess: &'a str,
    /// Leave out the roots that are constants (stored once by the caller).
    pub skip_constant_roots: bool,
}

/// The number of loop unknowns a tape keeps between calls.
pub fn guess_len(tape: &Tape) -> usize {
    tape.loops.iter().map(|l| l.tears.len()).sum()
}

/// Writes the statements of `job` (computation, then the roots into their
/// destinations) at the writer's indent, and says which inputs they read.
pub fn emit(w: &mut Writer, eq: &Equations, consts: &Constants, job: &Job) -> Uses {
    let tape = job.tape;
    let mut uses = Uses::default();
    let node = |r: Reg| tape.node_of_reg[r as usize];
    let operand = |r: Reg| consts.operand(node(r));
    let mut last_origin = None;
    let origin_comment = |w: &mut Writer, id: NodeId, last: &mut Option<u32>| {
        let origin = eq.ir.node(id).origin;
        if origin != *last {
            *last = origin;
            if let Some(o) = origin.and_then(|o| eq.ir.origins.get(o as usize)) {
                w.comment(format!("{}: {}", o.name, o.what));
            }
        }
    };
    let live = live_registers(tape);
    let mut guess_at = 0;
    for instr in &tape.instrs {
        match *instr {
            Instr::SolveLoop { index } => {
                let lp = &tape.loops[index as usize];
                uses.loops = true;
                uses.t = true;
                emit_loop(w, eq, consts, tape, lp, job.guess, guess_at, &mut uses);
                guess_at += lp.tears.len();
                last_origin = None;
            }
            Instr::Sensitivity { index } => {
                let lp = &tape.loops[index as usize];
                emit_sensitivity(w, eq, consts, tape, lp, index as usize, &mut uses);
                last_origin = None;
            }
            _ => {
                let dst = instr.dst().expect("a plain instruction");
                if !live[dst as usize] {
                    continue;
                }
                origin_comment(w, node(dst), &mut last_origin);
                let text = instr_expr(instr, &operand);
                note_instr(instr, tape, consts, &mut uses);
                w.line(format!("let {} = {text};", var(node(dst))));
            }
        }
    }
    for (i, &r) in tape.roots.iter().enumerate() {
        if job.skip_constant_roots && consts.text[node(r).index()].is_some() {
            continue;
        }
        let text = operand(r);
        uses.operand(&text);
        uses.out = true;
        w.line(format!("{} = {text}; // {}", (job.dest)(i), (job.note)(i)));
    }
    uses
}

/// The registers whose values are read: by the roots, a loop, or a live
/// instruction. A frozen comparison reads its mode, not its operands, so
/// the tape may compute values nobody reads; emitted code leaves them out
/// (values are unchanged: instructions have no side effects).
fn live_registers(tape: &Tape) -> Vec<bool> {
    let mut live = vec![false; tape.node_of_reg.len()];
    for &r in &tape.roots {
        live[r as usize] = true;
    }
    let mark_srcs = |instr: &Instr, live: &mut Vec<bool>| {
        let (srcs, n) = instr.srcs();
        for &r in &srcs[..n] {
            live[r as usize] = true;
        }
    };
    for instr in tape.instrs.iter().rev() {
        match *instr {
            Instr::SolveLoop { index } => {
                let lp = &tape.loops[index as usize];
                for body in &lp.body {
                    mark_srcs(body, &mut live);
                }
                for &r in lp.residuals.iter().chain(&lp.jac) {
                    live[r as usize] = true;
                }
            }
            Instr::Sensitivity { index } => {
                let lp = &tape.loops[index as usize];
                for &r in lp.sens_partials.iter().chain(&lp.jac) {
                    live[r as usize] = true;
                }
            }
            _ => {
                if instr.dst().is_some_and(|d| live[d as usize]) {
                    mark_srcs(instr, &mut live);
                }
            }
        }
    }
    live
}

/// Records what a plain instruction reads: its inputs and constant operands.
fn note_instr(instr: &Instr, tape: &Tape, consts: &Constants, uses: &mut Uses) {
    match instr {
        Instr::State { .. } => uses.x = true,
        Instr::Time { .. } => uses.t = true,
        Instr::SignMode { .. }
        | Instr::CmpMode { .. }
        | Instr::AbsMode { .. }
        | Instr::MinMode { .. }
        | Instr::MaxMode { .. } => uses.modes = true,
        _ => {}
    }
    let (srcs, n) = instr.srcs();
    for &r in &srcs[..n] {
        uses.operand(&consts.operand(tape.node_of_reg[r as usize]));
    }
}

/// The variable of loop unknown `j`: its tear node's, `None` when the tear
/// has no node (only Newton's `u` holds it).
fn tear_var(tape: &Tape, lp: &TapeLoop, j: usize) -> Option<String> {
    match lp.tears[j] {
        0 => None,
        r => Some(var(tape.node_of_reg[r as usize])),
    }
}

/// `SolveLoop`: a call of the runtime's `newton::newton` (the tape's
/// `solve_loop` calls the same function), the loop's body its closure.
#[allow(clippy::too_many_arguments)]
fn emit_loop(
    w: &mut Writer,
    eq: &Equations,
    consts: &Constants,
    tape: &Tape,
    lp: &TapeLoop,
    guess: &str,
    at: usize,
    uses: &mut Uses,
) {
    let k = lp.tears.len();
    let l = lp.loop_index;
    let node = |r: Reg| tape.node_of_reg[r as usize];
    let operand = |r: Reg| consts.operand(node(r));
    let source = &eq.loops[l];
    let unknowns: Vec<String> = source
        .tears
        .iter()
        .map(|&t| format!("`{}`", eq.tears[t].name))
        .collect();
    w.comment(format!(
        "Algebraic loop {l} through {}: unknowns {}, solved by Newton's method{}.",
        source.elements.join(", "),
        unknowns.join(", "),
        if lp.linear {
            " (linear: one exact step)"
        } else {
            ""
        }
    ));
    let tears: Vec<Option<String>> = (0..k).map(|j| tear_var(tape, lp, j)).collect();
    // The body's values, written by the closure and read after the loop.
    for t in tears.iter().flatten() {
        w.line(format!("let mut {t} = 0.0_f64;"));
    }
    for instr in &lp.body {
        let dst = instr.dst().expect("a plain instruction");
        w.line(format!("let mut {} = 0.0_f64;", var(node(dst))));
    }
    let residuals: Vec<String> = lp.residuals.iter().map(|&r| operand(r)).collect();
    let jac: Vec<String> = lp.jac.iter().map(|&r| operand(r)).collect();
    for text in residuals.iter().chain(&jac) {
        uses.operand(text);
    }
    let guesses: Vec<String> = (0..k)
        .map(|j| format!("self.{guess}[{}]", at + j))
        .collect();
    w.open("{");
    w.line(format!("let mut u = [{}];", guesses.join(", ")));
    w.line(format!("let mut work = [0.0; newton::work_len({k})];"));
    w.line(format!("let mut piv = [0usize; {k}];"));
    w.line(format!("let mut exps = [0.0; {}];", 2 * lp.exps.len()));
    // The body reads `exps` only in its limited branch (see `emit_loop_body`).
    let exps = if !lp.linear && !lp.exps.is_empty() {
        "exps"
    } else {
        "_exps"
    };
    w.open(format!(
        "let solved = newton::newton(&mut u, {}, &mut work, &mut piv, &mut exps, |u, res, jac, pass, {exps}| {{",
        lp.linear
    ));
    for (j, t) in tears.iter().enumerate() {
        if let Some(t) = t {
            w.line(format!("{t} = u[{j}];"));
        }
    }
    emit_loop_body(w, consts, tape, lp, uses);
    for (i, r) in residuals.iter().enumerate() {
        w.line(format!("res[{i}] = {r};"));
    }
    w.open("if pass.writes_jacobian() {");
    for (i, a) in jac.iter().enumerate() {
        w.line(format!("jac[{i}] = {a};"));
    }
    w.close("}");
    w.close("});");
    w.open("if let Err(f) = solved {");
    w.open("if self.failure.is_none() {");
    w.line(format!(
        "self.failure = Some(LoopFailure {{ loop_index: {l}, t, residual: f.residual, singular: f.singular }});"
    ));
    w.close("}");
    w.close("}");
    for j in 0..k {
        w.line(format!("self.{guess}[{}] = u[{j}];", at + j));
    }
    w.close("}");
}

/// The statements of a loop's body inside its Newton closure: all of them,
/// or for a trial point of a nonlinear loop's line search only those the
/// residuals read (the rest is computed at the next Newton or final pass),
/// or in a limited pass all of them with the exponentials
/// ([`TapeLoop::exps`]) by `newton::limited_exp` or `newton::limited_pow`
/// (as the tape's `exec_limited`).
fn emit_loop_body(w: &mut Writer, consts: &Constants, tape: &Tape, lp: &TapeLoop, uses: &mut Uses) {
    let node = |r: Reg| tape.node_of_reg[r as usize];
    let operand = |r: Reg| consts.operand(node(r));
    let body_lines = |w: &mut Writer, body: &[&Instr], uses: Option<&mut Uses>, limited: bool| {
        let mut uses = uses;
        let mut exps = lp.exps.iter().enumerate().peekable();
        for (i, instr) in body.iter().enumerate() {
            let dst = instr.dst().expect("a plain instruction");
            if let Some(uses) = uses.as_deref_mut() {
                note_instr(instr, tape, consts, uses);
            }
            let exp = exps.next_if(|(_, &at)| limited && at as usize == i);
            let expr = match (exp, **instr) {
                (Some((j, _)), Instr::Call1 { a, .. }) => format!(
                    "newton::limited_exp(pass, {}, &mut exps[{}..{}])",
                    operand(a),
                    2 * j,
                    2 * j + 2
                ),
                (Some((j, _)), Instr::Pow { a, b, .. }) => format!(
                    "newton::limited_pow(pass, {}, {}, &mut exps[{}..{}])",
                    operand(a),
                    operand(b),
                    2 * j,
                    2 * j + 2
                ),
                _ => instr_expr(instr, &operand),
            };
            w.line(format!("{} = {expr};", var(node(dst))));
        }
    };
    let all: Vec<&Instr> = lp.body.iter().collect();
    if lp.linear {
        body_lines(w, &all, Some(uses), false);
    } else {
        // A trial point of the line search needs only what the residuals
        // read; the rest is computed at the next Newton or final pass.
        let mut needed: std::collections::BTreeSet<Reg> = lp.residuals.iter().copied().collect();
        let mut trial = Vec::new();
        for instr in lp.body.iter().rev() {
            let dst = instr.dst().expect("a plain instruction");
            if needed.contains(&dst) {
                let (srcs, n) = instr.srcs();
                needed.extend(srcs[..n].iter().copied());
                trial.push(instr);
            }
        }
        trial.reverse();
        w.open("if pass == newton::Pass::Trial {");
        body_lines(w, &trial, None, false);
        if !lp.exps.is_empty() {
            w.reopen("} else if pass.is_limited() {");
            body_lines(w, &all, None, true);
        }
        w.reopen("} else {");
        body_lines(w, &all, Some(uses), false);
        w.close("}");
    }
}

/// `Sensitivity`: `d tear / d x_s = -A^-1 (d r / d x_s)` at the solution.
fn emit_sensitivity(
    w: &mut Writer,
    eq: &Equations,
    consts: &Constants,
    tape: &Tape,
    lp: &TapeLoop,
    index: usize,
    uses: &mut Uses,
) {
    let k = lp.tears.len();
    let node = |r: Reg| tape.node_of_reg[r as usize];
    let operand = |r: Reg| consts.operand(node(r));
    w.comment(format!(
        "Sensitivities of algebraic loop {}: d unknown / d state = -A^-1 d residual / d state.",
        lp.loop_index
    ));
    let jac: Vec<String> = lp.jac.iter().map(|&r| operand(r)).collect();
    jac.iter().for_each(|t| uses.operand(t));
    let (lu, piv, ok) = (
        format!("sens_lu_{index}"),
        format!("sens_piv_{index}"),
        format!("sens_ok_{index}"),
    );
    w.line(format!("let mut {lu} = [{}];", jac.join(", ")));
    w.line(format!("let mut {piv} = [0usize; {k}];"));
    w.line(format!(
        "let {ok} = lu::dense_factor(&mut {lu}, {k}, &mut {piv}).is_ok();"
    ));
    let states = eq.loops[lp.loop_index].sens.iter().map(|(s, _)| *s);
    for ((partials, out), s) in lp
        .sens_partials
        .chunks(k)
        .zip(lp.sens_out.chunks(k))
        .zip(states)
    {
        if out.iter().all(|&r| r == 0) {
            continue;
        }
        let v = format!("sens_{index}_{s}");
        let texts: Vec<String> = partials.iter().map(|&r| operand(r)).collect();
        texts.iter().for_each(|t| uses.operand(t));
        w.line(format!(
            "let mut {v} = [{}]; // d residual / d {}",
            texts.join(", "),
            eq.states[s].name
        ));
        w.open(format!("if {ok} {{"));
        w.line(format!("lu::dense_solve(&{lu}, {k}, &{piv}, &mut {v});"));
        w.close("}");
        for (j, &r) in out.iter().enumerate() {
            if r == 0 {
                continue;
            }
            let target = node(r);
            debug_assert!(matches!(eq.ir.op(target), Op::TearSens { .. }));
            w.line(format!(
                "let {} = if {ok} {{ -{v}[{j}] }} else {{ 0.0 }};",
                var(target)
            ));
        }
    }
}
