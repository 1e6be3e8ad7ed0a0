//! Tapes: the IR compiled, parameter values folded in, into flat register
//! programs.
//!
//! A [`Tape`] computes a list of root nodes from `(t, x, modes)`. Every node
//! it needs gets one register; nodes of numbers and parameters are evaluated
//! once, at compile time, into their registers (the parameter fold), and
//! the rest become [`Instr`]s, evaluated by one loop over a `match`: no
//! allocation, hashing, name look-up or tree walk per call. An algebraic
//! loop is one [`Instr::SolveLoop`] that runs its body (the instructions
//! depending on its unknowns) inside Newton's method, with the previous
//! solution, kept in the registers, as the first guess; its sensitivity
//! `d tear / d x = -A^-1 dr/dx` is an [`Instr::Sensitivity`].
//!
//! A frozen tape reads `modes` for signs, comparisons, `abs`, `min` and
//! `max` (each branch of a kink is smooth between events); an unfrozen one
//! (switching functions, outputs, bond variables) uses the true values.
//! What depends on an algebraic loop's unknowns always uses the true values:
//! Newton's iterates may cross a sign change that the modes do not know of.

use super::ir::{eval_fn1, eval_fn2, CmpOp, Fn1, Fn2, NodeId, Op};
use super::Equations;
use crate::graph::Table;
use crate::runtime::kernels::{abs_in, max_in, min_in, pow, sign, truth};
use crate::runtime::lu::{dense_factor, dense_solve};
use crate::runtime::newton::{limited_exp, limited_pow, newton, work_len, Pass};
use std::sync::Arc;

/// A register index.
pub type Reg = u32;

/// One instruction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Instr {
    State {
        dst: Reg,
        index: u32,
    },
    Time {
        dst: Reg,
    },
    Add {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Sub {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Mul {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Div {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Pow {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Neg {
        dst: Reg,
        a: Reg,
    },
    Call1 {
        dst: Reg,
        f: Fn1,
        a: Reg,
    },
    Call2 {
        dst: Reg,
        f: Fn2,
        a: Reg,
        b: Reg,
    },
    /// `modes[switch]` as a number.
    SignMode {
        dst: Reg,
        switch: u32,
    },
    Abs {
        dst: Reg,
        a: Reg,
    },
    /// `abs(a)` in `modes[switch]` ([`abs_in`]).
    AbsMode {
        dst: Reg,
        a: Reg,
        switch: u32,
    },
    /// `min(a, b)` in `modes[switch]` ([`min_in`]).
    MinMode {
        dst: Reg,
        a: Reg,
        b: Reg,
        switch: u32,
    },
    /// `max(a, b)` in `modes[switch]` ([`max_in`]).
    MaxMode {
        dst: Reg,
        a: Reg,
        b: Reg,
        switch: u32,
    },
    Min {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Max {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    /// The comparison from `modes[switch]`.
    CmpMode {
        dst: Reg,
        op: CmpOp,
        switch: u32,
    },
    /// The comparison from the true values.
    CmpTrue {
        dst: Reg,
        op: CmpOp,
        a: Reg,
        b: Reg,
    },
    And {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Or {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Not {
        dst: Reg,
        a: Reg,
    },
    Select {
        dst: Reg,
        cond: Reg,
        then: Reg,
        otherwise: Reg,
    },
    /// Table `table` (or its derivative of `order`) at `a`.
    Table {
        dst: Reg,
        table: u32,
        a: Reg,
        order: u8,
    },
    /// The switching function of table `table` at `a`.
    TableSwitch {
        dst: Reg,
        table: u32,
        a: Reg,
    },
    /// Solves loop `index` of [`Tape::loops`].
    SolveLoop {
        index: u32,
    },
    /// Computes the sensitivities of loop `index`.
    Sensitivity {
        index: u32,
    },
}

impl Instr {
    /// The register written, if one.
    pub fn dst(&self) -> Option<Reg> {
        use Instr::*;
        match *self {
            State { dst, .. }
            | Time { dst }
            | Add { dst, .. }
            | Sub { dst, .. }
            | Mul { dst, .. }
            | Div { dst, .. }
            | Pow { dst, .. }
            | Neg { dst, .. }
            | Call1 { dst, .. }
            | Call2 { dst, .. }
            | SignMode { dst, .. }
            | Abs { dst, .. }
            | Min { dst, .. }
            | Max { dst, .. }
            | AbsMode { dst, .. }
            | MinMode { dst, .. }
            | MaxMode { dst, .. }
            | CmpMode { dst, .. }
            | CmpTrue { dst, .. }
            | And { dst, .. }
            | Or { dst, .. }
            | Not { dst, .. }
            | Table { dst, .. }
            | TableSwitch { dst, .. }
            | Select { dst, .. } => Some(dst),
            SolveLoop { .. } | Sensitivity { .. } => None,
        }
    }

    /// The registers read (up to three).
    pub fn srcs(&self) -> ([Reg; 3], usize) {
        use Instr::*;
        match *self {
            State { .. } | Time { .. } | SignMode { .. } | CmpMode { .. } => ([0; 3], 0),
            SolveLoop { .. } | Sensitivity { .. } => ([0; 3], 0),
            Neg { a, .. }
            | Call1 { a, .. }
            | Abs { a, .. }
            | AbsMode { a, .. }
            | Not { a, .. }
            | Table { a, .. }
            | TableSwitch { a, .. } => ([a, 0, 0], 1),
            Add { a, b, .. }
            | Sub { a, b, .. }
            | Mul { a, b, .. }
            | Div { a, b, .. }
            | Pow { a, b, .. }
            | Call2 { a, b, .. }
            | Min { a, b, .. }
            | Max { a, b, .. }
            | MinMode { a, b, .. }
            | MaxMode { a, b, .. }
            | CmpTrue { a, b, .. }
            | And { a, b, .. }
            | Or { a, b, .. } => ([a, b, 0], 2),
            Select {
                cond,
                then,
                otherwise,
                ..
            } => ([cond, then, otherwise], 3),
        }
    }
}

/// A loop's program.
#[derive(Debug, Clone)]
pub struct TapeLoop {
    /// Index into [`Equations::loops`].
    pub loop_index: usize,
    pub tears: Vec<Reg>,
    pub residuals: Vec<Reg>,
    /// `k x k` row-major.
    pub jac: Vec<Reg>,
    pub linear: bool,
    /// The instructions that depend on the unknowns and feed the residuals or the matrix.
    pub body: Vec<Instr>,
    /// The exponentials of `body`, by index into it, in order: each `exp`
    /// (`Call1` of `Fn1::Exp`), which Newton's limited passes evaluate by
    /// [`limited_exp`], and each `Pow` whose base the body does not write
    /// (`10^(e/V10)`: the exponential of an unknown exponent), evaluated
    /// by [`limited_pow`].
    pub exps: Vec<u32>,
    /// Per sensitivity state, `k` registers of partials `d r_i / d x_s`.
    pub sens_partials: Vec<Reg>,
    /// Per sensitivity state, `k` registers for `d tear_j / d x_s`.
    pub sens_out: Vec<Reg>,
}

/// Why a loop solve failed.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSolveFailure {
    /// Index into [`Equations::loops`].
    pub loop_index: usize,
    /// The time of the evaluation \[s\].
    pub t: f64,
    /// The Newton iterations taken.
    pub iterations: usize,
    /// The largest absolute residual at the last iterate.
    pub residual: f64,
    /// The matrix `d r / d tear` was singular.
    pub singular: bool,
    /// No halving of the last Newton step gave a finite, smaller residual.
    pub stuck: bool,
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    lu: Vec<f64>,
    piv: Vec<usize>,
    v: Vec<f64>,
    /// The unknowns of a loop solve.
    u: Vec<f64>,
    /// The workspace of [`newton`].
    work: Vec<f64>,
    /// Two values per exponential of a loop body ([`limited_exp`]).
    exps: Vec<f64>,
}

/// A compiled program computing `roots` from `(t, x, modes)`.
///
/// Invariants: every register read by an instruction is written earlier in
/// the program, by a loop instruction, or holds a folded constant; the body
/// of a loop never contains a loop instruction; every register is below
/// `node_of_reg.len()`, and the register file is that long rounded up to a
/// power of two.
#[derive(Debug, Clone)]
pub struct Tape {
    pub instrs: Vec<Instr>,
    pub loops: Vec<TapeLoop>,
    /// The register of each root, in order.
    pub roots: Vec<Reg>,
    /// The node each register holds (register 0 is scratch).
    pub node_of_reg: Vec<NodeId>,
    /// The tables its instructions read (shared with the equations).
    tables: Vec<Arc<Table>>,
    regs: Vec<f64>,
    scratch: Scratch,
    /// The first loop failure since [`Tape::take_failure`].
    failure: Option<LoopSolveFailure>,
    /// The first folded constant that is not finite, with its value.
    bad_constant: Option<(NodeId, f64)>,
}

impl Tape {
    /// Compiles the computation of `roots`, with `params` folded in.
    pub fn compile(eq: &Equations, params: &[f64], roots: &[NodeId], frozen: bool) -> Tape {
        let (mask, solve, sens) = mark_needed(eq, roots);
        let level = levels(eq, &mask);
        let (reg_of, node_of_reg) = allocate(&mask);
        let plan = Plan {
            eq,
            mask,
            solve,
            sens,
            level,
            reg_of,
            frozen,
        };
        // A power-of-two register file: see `exec_one`.
        let mut regs = vec![0.0; node_of_reg.len().next_power_of_two()];
        let tables = eq.tables.clone();
        let bad_constant = plan.fold_constants(params, &mut regs, &tables);
        let (instrs, loops) = plan.emit();
        let k = eq.loops.iter().map(|l| l.tears.len()).max().unwrap_or(0);
        let exps = loops.iter().map(|l| l.exps.len()).max().unwrap_or(0);
        Tape {
            instrs,
            loops,
            roots: roots.iter().map(|&r| plan.reg(r)).collect(),
            node_of_reg,
            tables,
            regs,
            scratch: Scratch {
                lu: vec![0.0; k * k],
                piv: vec![0; k],
                v: vec![0.0; k],
                u: vec![0.0; k],
                work: vec![0.0; work_len(k)],
                exps: vec![0.0; 2 * exps],
            },
            failure: None,
            bad_constant,
        }
    }

    /// Runs the program; the roots' values are then in [`Tape::root`].
    pub fn run(&mut self, t: f64, x: &[f64], modes: &[i8]) {
        let Tape {
            instrs,
            loops,
            tables,
            regs,
            scratch,
            failure,
            ..
        } = self;
        if loops.is_empty() {
            // No loop instruction: one dispatch per instruction.
            exec_all(instrs, regs, t, x, modes, tables);
            return;
        }
        for instr in instrs.iter() {
            match *instr {
                Instr::SolveLoop { index } => {
                    let lp = &loops[index as usize];
                    if let Err(f) = solve_loop(lp, regs, scratch, t, x, modes, tables) {
                        if failure.is_none() {
                            *failure = Some(f);
                        }
                    }
                }
                Instr::Sensitivity { index } => sensitivity(&loops[index as usize], regs, scratch),
                _ => exec_one(instr, regs, t, x, modes, tables),
            }
        }
    }

    /// The value of root `i` after [`Tape::run`].
    pub fn root(&self, i: usize) -> f64 {
        self.regs[self.roots[i] as usize]
    }

    /// The number of roots.
    pub fn n_roots(&self) -> usize {
        self.roots.len()
    }

    /// The value of a register after [`Tape::run`].
    pub fn register(&self, reg: Reg) -> f64 {
        self.regs[reg as usize]
    }

    /// The first loop failure since the last call, cleared.
    pub fn take_failure(&mut self) -> Option<LoopSolveFailure> {
        self.failure.take()
    }

    /// Runs the program checking every instruction, and returns the node of
    /// the first one that produced a non-finite value from finite operands
    /// (or a non-finite folded constant), or the failing loop.
    pub fn first_non_finite(&mut self, t: f64, x: &[f64], modes: &[i8]) -> Option<Culprit> {
        if let Some((node, value)) = self.bad_constant {
            return Some(Culprit::Node {
                node,
                value,
                cause: None,
            });
        }
        self.failure = None;
        let instrs = self.instrs.clone();
        for instr in &instrs {
            match *instr {
                Instr::SolveLoop { index } => {
                    let lp = &self.loops[index as usize];
                    let solved = solve_loop(
                        lp,
                        &mut self.regs,
                        &mut self.scratch,
                        t,
                        x,
                        modes,
                        &self.tables,
                    );
                    if let Err(f) = solved {
                        return Some(Culprit::Loop(f));
                    }
                }
                Instr::Sensitivity { index } => sensitivity(
                    &self.loops[index as usize],
                    &mut self.regs,
                    &mut self.scratch,
                ),
                _ => {
                    exec_one(instr, &mut self.regs, t, x, modes, &self.tables);
                    let dst = instr.dst().expect("a plain instruction") as usize;
                    let (srcs, k) = instr.srcs();
                    let inputs_finite =
                        srcs[..k].iter().all(|&s| self.regs[s as usize].is_finite());
                    if !self.regs[dst].is_finite() && inputs_finite {
                        return Some(Culprit::Node {
                            node: self.node_of_reg[dst],
                            value: self.regs[dst],
                            cause: Cause::of(instr, &self.regs),
                        });
                    }
                }
            }
        }
        None
    }
}

/// What [`Tape::first_non_finite`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum Culprit {
    /// The node whose operation first produced a non-finite value, and
    /// what that operation was given, when it says why.
    Node {
        node: NodeId,
        value: f64,
        cause: Option<Cause>,
    },
    /// A loop that could not be solved.
    Loop(LoopSolveFailure),
}

/// The operation that turned finite values into a non-finite one, with the
/// values it was given: what a failure's help is tailored to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cause {
    /// `sqrt(a)` of a negative `a`.
    Sqrt(f64),
    /// `ln(a)` or `log10(a)` of an `a` at or below zero.
    Log(f64),
    /// `a/b` with `b` zero (or so small that the quotient overflows).
    Div {
        /// The numerator.
        num: f64,
        /// The denominator.
        den: f64,
    },
    /// `a^b` with a negative base and a fractional exponent, or zero to a
    /// negative power.
    Pow {
        /// The base.
        base: f64,
        /// The exponent.
        exp: f64,
    },
    /// A finite result too large for a double (`exp` of a large argument).
    Overflow,
}

impl Cause {
    /// What `instr`, run on `regs`, was given, if that explains its result.
    fn of(instr: &Instr, regs: &[f64]) -> Option<Cause> {
        let r = |reg: Reg| regs[reg as usize];
        let result = r(instr.dst()?);
        Some(match *instr {
            Instr::Call1 {
                f: Fn1::Sqrt, a, ..
            } => Cause::Sqrt(r(a)),
            Instr::Call1 {
                f: Fn1::Ln | Fn1::Log10,
                a,
                ..
            } => Cause::Log(r(a)),
            Instr::Div { a, b, .. } => Cause::Div {
                num: r(a),
                den: r(b),
            },
            Instr::Pow { a, b, .. } if r(a) <= 0.0 => Cause::Pow {
                base: r(a),
                exp: r(b),
            },
            _ if result.is_infinite() => Cause::Overflow,
            _ => return None,
        })
    }
}

fn mark(ir: &super::ir::Ir, mask: &mut [bool], roots: impl IntoIterator<Item = NodeId>) {
    let mut stack: Vec<NodeId> = roots.into_iter().collect();
    while let Some(id) = stack.pop() {
        if mask[id.index()] {
            continue;
        }
        mask[id.index()] = true;
        stack.extend(ir.op(id).args());
    }
}

/// The instruction computing `op` into `dst`; `None` for leaves written by loops.
///
/// A `frozen` tape (the one the solver steps with) reads a switched
/// operation's mode instead of the sign of its argument, so the function
/// stays smooth within a step; any other tape computes it as written.
pub(crate) fn instr_for(
    op: Op,
    dst: Reg,
    reg: &dyn Fn(NodeId) -> Reg,
    frozen: bool,
) -> Option<Instr> {
    match frozen.then(|| mode_instr(op, dst, reg)).flatten() {
        Some(instr) => Some(instr),
        None => plain_instr(op, dst, reg),
    }
}

/// The instruction of a switched operation (`sign`, `abs`, `min`, `max`, a
/// comparison, with its switch) that reads the switch's mode; `None` for
/// any other operation.
fn mode_instr(op: Op, dst: Reg, reg: &dyn Fn(NodeId) -> Reg) -> Option<Instr> {
    Some(match op {
        Op::Sign {
            switch: Some(switch),
            ..
        } => Instr::SignMode { dst, switch },
        Op::Abs {
            arg,
            switch: Some(switch),
        } => Instr::AbsMode {
            dst,
            a: reg(arg),
            switch,
        },
        Op::Min {
            a,
            b,
            switch: Some(switch),
        } => Instr::MinMode {
            dst,
            a: reg(a),
            b: reg(b),
            switch,
        },
        Op::Max {
            a,
            b,
            switch: Some(switch),
        } => Instr::MaxMode {
            dst,
            a: reg(a),
            b: reg(b),
            switch,
        },
        Op::Cmp {
            op,
            switch: Some(switch),
            ..
        } => Instr::CmpMode { dst, op, switch },
        _ => return None,
    })
}

/// The instruction computing `op` as written, from its arguments' values;
/// `None` for leaves written by loops.
fn plain_instr(op: Op, dst: Reg, reg: &dyn Fn(NodeId) -> Reg) -> Option<Instr> {
    Some(match op {
        Op::Const(_) | Op::Param(_) | Op::Tear(_) | Op::TearSens { .. } => return None,
        Op::State(index) => Instr::State { dst, index },
        Op::Time => Instr::Time { dst },
        Op::Add(a, b) => Instr::Add {
            dst,
            a: reg(a),
            b: reg(b),
        },
        Op::Sub(a, b) => Instr::Sub {
            dst,
            a: reg(a),
            b: reg(b),
        },
        Op::Mul(a, b) => Instr::Mul {
            dst,
            a: reg(a),
            b: reg(b),
        },
        Op::Div(a, b) => Instr::Div {
            dst,
            a: reg(a),
            b: reg(b),
        },
        Op::Pow(a, b) => Instr::Pow {
            dst,
            a: reg(a),
            b: reg(b),
        },
        Op::Neg(a) => Instr::Neg { dst, a: reg(a) },
        Op::Call1(f, a) => Instr::Call1 { dst, f, a: reg(a) },
        Op::Call2(f, a, b) => Instr::Call2 {
            dst,
            f,
            a: reg(a),
            b: reg(b),
        },
        Op::Sign { arg, .. } => Instr::Call1 {
            dst,
            f: Fn1::SignOf,
            a: reg(arg),
        },
        Op::Abs { arg, .. } => Instr::Abs { dst, a: reg(arg) },
        Op::Min { a, b, .. } => Instr::Min {
            dst,
            a: reg(a),
            b: reg(b),
        },
        Op::Max { a, b, .. } => Instr::Max {
            dst,
            a: reg(a),
            b: reg(b),
        },
        Op::Cmp { op, a, b, .. } => Instr::CmpTrue {
            dst,
            op,
            a: reg(a),
            b: reg(b),
        },
        Op::And(a, b) => Instr::And {
            dst,
            a: reg(a),
            b: reg(b),
        },
        Op::Or(a, b) => Instr::Or {
            dst,
            a: reg(a),
            b: reg(b),
        },
        Op::Not(a) => Instr::Not { dst, a: reg(a) },
        Op::Select {
            cond,
            then,
            otherwise,
        } => Instr::Select {
            dst,
            cond: reg(cond),
            then: reg(then),
            otherwise: reg(otherwise),
        },
        Op::Table { table, arg, order } => Instr::Table {
            dst,
            table,
            a: reg(arg),
            order,
        },
        Op::TableSwitch { table, arg } => Instr::TableSwitch {
            dst,
            table,
            a: reg(arg),
        },
    })
}

/// Executes one plain instruction.
///
/// `r` is a register file of a power-of-two length (see [`Tape`]), so
/// masking a register with `r.len() - 1` leaves it as it is, and lets the
/// compiler drop the bounds checks of the hot loop: about a quarter of the
/// machine instructions of a dispatched operation.
#[inline(always)]
fn exec_one(instr: &Instr, r: &mut [f64], t: f64, x: &[f64], modes: &[i8], tables: &[Arc<Table>]) {
    debug_assert!(r.len().is_power_of_two());
    let mask = r.len().wrapping_sub(1);
    let v = |i: Reg| r[i as usize & mask];
    let (dst, value) = match *instr {
        Instr::State { dst, index } => (dst, x[index as usize]),
        Instr::Time { dst } => (dst, t),
        Instr::Add { dst, a, b } => (dst, v(a) + v(b)),
        Instr::Sub { dst, a, b } => (dst, v(a) - v(b)),
        Instr::Mul { dst, a, b } => (dst, v(a) * v(b)),
        Instr::Div { dst, a, b } => (dst, v(a) / v(b)),
        Instr::Pow { dst, a, b } => (dst, pow(v(a), v(b))),
        Instr::Neg { dst, a } => (dst, -v(a)),
        Instr::Call1 { dst, f, a } => (dst, eval_fn1(f, v(a))),
        Instr::Call2 { dst, f, a, b } => (dst, eval_fn2(f, v(a), v(b))),
        Instr::SignMode { dst, switch } => (dst, f64::from(modes[switch as usize])),
        Instr::Abs { dst, a } => (dst, v(a).abs()),
        Instr::Min { dst, a, b } => (dst, v(a).min(v(b))),
        Instr::Max { dst, a, b } => (dst, v(a).max(v(b))),
        Instr::AbsMode { dst, a, switch } => (dst, abs_in(modes[switch as usize], v(a))),
        Instr::MinMode { dst, a, b, switch } => (dst, min_in(modes[switch as usize], v(a), v(b))),
        Instr::MaxMode { dst, a, b, switch } => (dst, max_in(modes[switch as usize], v(a), v(b))),
        Instr::CmpMode { dst, op, switch } => {
            (dst, truth(op.holds_in_mode(modes[switch as usize])))
        }
        Instr::CmpTrue { dst, op, a, b } => (dst, truth(op.holds(v(a), v(b)))),
        Instr::And { dst, a, b } => (dst, truth(v(a) != 0.0 && v(b) != 0.0)),
        Instr::Or { dst, a, b } => (dst, truth(v(a) != 0.0 || v(b) != 0.0)),
        Instr::Not { dst, a } => (dst, truth(v(a) == 0.0)),
        Instr::Select {
            dst,
            cond,
            then,
            otherwise,
        } => (
            dst,
            if v(cond) != 0.0 {
                v(then)
            } else {
                v(otherwise)
            },
        ),
        Instr::Table {
            dst,
            table,
            a,
            order,
        } => (dst, tables[table as usize].eval(v(a), order)),
        Instr::TableSwitch { dst, table, a } => (dst, tables[table as usize].switch(v(a))),
        Instr::SolveLoop { .. } | Instr::Sensitivity { .. } => return,
    };
    r[dst as usize & mask] = value;
}

fn exec_all(
    instrs: &[Instr],
    r: &mut [f64],
    t: f64,
    x: &[f64],
    modes: &[i8],
    tables: &[Arc<Table>],
) {
    for instr in instrs {
        exec_one(instr, r, t, x, modes, tables);
    }
}

/// Executes a loop body in one of Newton's limited passes: its
/// exponential `j` ([`TapeLoop::exps`]) by [`limited_exp`] or
/// [`limited_pow`] with `exps[2j..2j + 2]`, the rest as [`exec_one`] does.
#[allow(clippy::too_many_arguments)]
fn exec_limited(
    lp: &TapeLoop,
    r: &mut [f64],
    t: f64,
    x: &[f64],
    modes: &[i8],
    tables: &[Arc<Table>],
    pass: Pass,
    exps: &mut [f64],
) {
    let mut points = lp.exps.iter().zip(exps.chunks_mut(2)).peekable();
    for (i, instr) in lp.body.iter().enumerate() {
        let Some((_, point)) = points.next_if(|(&j, _)| j as usize == i) else {
            exec_one(instr, r, t, x, modes, tables);
            continue;
        };
        match *instr {
            Instr::Call1 { dst, a, .. } => {
                r[dst as usize] = limited_exp(pass, r[a as usize], point);
            }
            Instr::Pow { dst, a, b } => {
                r[dst as usize] = limited_pow(pass, r[a as usize], r[b as usize], point);
            }
            _ => unreachable!("an exponential is an exp or a power"),
        }
    }
}

/// Solves the loop with [`newton`], from the unknowns' previous values (in
/// their registers); on return the body's registers hold its values at the
/// solution (NaN unknowns on failure).
fn solve_loop(
    lp: &TapeLoop,
    r: &mut [f64],
    s: &mut Scratch,
    t: f64,
    x: &[f64],
    modes: &[i8],
    tables: &[Arc<Table>],
) -> Result<(), LoopSolveFailure> {
    let k = lp.tears.len();
    let u = &mut s.u[..k];
    for (uj, &tr) in u.iter_mut().zip(&lp.tears) {
        *uj = r[tr as usize];
    }
    let solved = newton(
        u,
        lp.linear,
        &mut s.work,
        &mut s.piv,
        &mut s.exps[..2 * lp.exps.len()],
        |u, res, jac, pass, exps| {
            for (&tr, &uj) in lp.tears.iter().zip(u) {
                r[tr as usize] = uj;
            }
            if pass.is_limited() {
                exec_limited(lp, r, t, x, modes, tables, pass, exps);
            } else {
                exec_all(&lp.body, r, t, x, modes, tables);
            }
            if pass != Pass::Final {
                for (ri, &i) in res.iter_mut().zip(&lp.residuals) {
                    *ri = r[i as usize];
                }
            }
            if pass.writes_jacobian() {
                for (slot, &a) in jac.iter_mut().zip(&lp.jac) {
                    *slot = r[a as usize];
                }
            }
        },
    );
    solved.map_err(|f| LoopSolveFailure {
        loop_index: lp.loop_index,
        t,
        iterations: f.iterations,
        residual: f.residual,
        singular: f.singular,
        stuck: f.stuck,
    })
}

/// The exponentials of a loop body, by index into it ([`TapeLoop::exps`]):
/// each `exp`, and each power whose base is neither an unknown (in
/// `tears`) nor written by the body. The body is what depends on the
/// unknowns, so such a power's exponent depends on them and its base is
/// a constant of the solve: `10^(e/V10)` is `exp(e/V10 * ln 10)`.
fn exponentials(body: &[Instr], tears: &[Reg]) -> Vec<u32> {
    let written = body.iter().filter_map(Instr::dst);
    let n = written
        .chain(tears.iter().copied())
        .max()
        .map_or(0, |r| r as usize + 1);
    let mut varies = vec![false; n];
    for &t in tears {
        varies[t as usize] = true;
    }
    let mut exps = Vec::new();
    for (i, instr) in body.iter().enumerate() {
        match *instr {
            Instr::Call1 { f: Fn1::Exp, .. } => exps.push(i as u32),
            Instr::Pow { a, .. } if !varies.get(a as usize).copied().unwrap_or(false) => {
                exps.push(i as u32)
            }
            _ => {}
        }
        if let Some(d) = instr.dst() {
            varies[d as usize] = true;
        }
    }
    exps
}

/// `d tear / d x_s = -A^-1 (d r / d x_s)` at the solved point.
fn sensitivity(lp: &TapeLoop, r: &mut [f64], s: &mut Scratch) {
    let k = lp.tears.len();
    for (slot, &a) in s.lu[..k * k].iter_mut().zip(&lp.jac) {
        *slot = r[a as usize];
    }
    let ok = dense_factor(&mut s.lu[..k * k], k, &mut s.piv[..k]).is_ok();
    for (partials, out) in lp.sens_partials.chunks(k).zip(lp.sens_out.chunks(k)) {
        for i in 0..k {
            s.v[i] = r[partials[i] as usize];
        }
        if ok {
            dense_solve(&s.lu[..k * k], k, &s.piv[..k], &mut s.v[..k]);
        }
        for j in 0..k {
            r[out[j] as usize] = if ok { -s.v[j] } else { 0.0 };
        }
    }
}

/// The true sign of a switching function as a mode.
pub fn mode_of(g: f64) -> i8 {
    sign(g) as i8
}

/// The IR node of tear variable `t`, if the derivation made one.
fn tear_node(ir: &super::ir::Ir, t: usize) -> Option<NodeId> {
    ir.find(&Op::Tear(t as u32))
}

/// The IR node of the sensitivity of tear `t` to state `s`, if any.
fn sens_node(ir: &super::ir::Ir, t: usize, s: usize) -> Option<NodeId> {
    ir.find(&Op::TearSens {
        tear: t as u32,
        state: s as u32,
    })
}

/// The nodes `roots` need (with the residuals and Jacobians of the loops
/// they depend on, and the partials of the sensitivities they read), which
/// loops the tape solves and which loops' sensitivities it computes.
fn mark_needed(eq: &Equations, roots: &[NodeId]) -> (Vec<bool>, Vec<bool>, Vec<bool>) {
    let ir = &eq.ir;
    let mut mask = vec![false; ir.len()];
    mark(ir, &mut mask, roots.iter().copied());
    let mut solve = vec![false; eq.loops.len()];
    let mut sens = vec![false; eq.loops.len()];
    for (l, lp) in eq.loops.iter().enumerate().rev() {
        let sens_used = lp.tears.iter().any(|&t| {
            lp.sens
                .iter()
                .any(|(s, _)| sens_node(ir, t, *s).is_some_and(|id| mask[id.index()]))
        });
        if sens_used {
            sens[l] = true;
            let partials: Vec<NodeId> = lp
                .sens
                .iter()
                .flat_map(|(_, p)| p.iter().copied())
                .collect();
            mark(ir, &mut mask, partials);
        }
        let used = lp
            .tears
            .iter()
            .any(|&t| tear_node(ir, t).is_some_and(|id| mask[id.index()]));
        if used || sens_used {
            solve[l] = true;
            mark(ir, &mut mask, lp.residuals.iter().chain(&lp.jac).copied());
        }
    }
    (mask, solve, sens)
}

/// The level of every needed node: 0 for what depends on no loop, 2l+1
/// for what depends on loop l's unknowns, 2l+2 on its sensitivities.
fn levels(eq: &Equations, mask: &[bool]) -> Vec<usize> {
    let ir = &eq.ir;
    let mut level = vec![0usize; ir.len()];
    for i in 0..ir.len() {
        if !mask[i] {
            continue;
        }
        let op = ir.nodes[i].op;
        level[i] = match op {
            Op::Tear(t) => 2 * eq.tears[t as usize].loop_index + 1,
            Op::TearSens { tear, .. } => 2 * eq.tears[tear as usize].loop_index + 2,
            _ => op.args().map(|a| level[a.index()]).max().unwrap_or(0),
        };
    }
    level
}

/// A register for every needed node, in arena order (register 0 is the
/// sink of values nobody reads): the register of each node and the node
/// of each register.
fn allocate(mask: &[bool]) -> (Vec<Reg>, Vec<NodeId>) {
    let mut reg_of = vec![u32::MAX; mask.len()];
    let mut node_of_reg = vec![NodeId(0)];
    for (i, _) in mask.iter().enumerate().filter(|(_, &m)| m) {
        reg_of[i] = node_of_reg.len() as Reg;
        node_of_reg.push(NodeId(i as u32));
    }
    (reg_of, node_of_reg)
}

/// What a tape computes and where: the needed nodes, the loops solved and
/// those whose sensitivities are computed, each node's level and register.
struct Plan<'a> {
    eq: &'a Equations,
    mask: Vec<bool>,
    solve: Vec<bool>,
    sens: Vec<bool>,
    level: Vec<usize>,
    reg_of: Vec<Reg>,
    frozen: bool,
}

impl Plan<'_> {
    fn reg(&self, id: NodeId) -> Reg {
        self.reg_of[id.index()]
    }

    /// Register 0 for a node the derivation did not make.
    fn sink_reg(&self, id: Option<NodeId>) -> Reg {
        id.map_or(0, |id| self.reg(id))
    }

    /// The constants folded into `regs`, in arena order; the first one that
    /// is not finite, with its value.
    fn fold_constants(
        &self,
        params: &[f64],
        regs: &mut [f64],
        tables: &[Arc<Table>],
    ) -> Option<(NodeId, f64)> {
        let ir = &self.eq.ir;
        let constant = |i: usize| self.mask[i] && ir.nodes[i].flags.constant;
        for i in (0..ir.len()).filter(|&i| constant(i)) {
            let r = self.reg_of[i] as usize;
            regs[r] = match ir.nodes[i].op {
                Op::Const(v) => v.get(),
                Op::Param(p) => params.get(p as usize).copied().unwrap_or(f64::NAN),
                op => {
                    let reg = |id: NodeId| self.reg(id);
                    let instr = instr_for(op, self.reg_of[i], &reg, false).expect("an operation");
                    exec_one(&instr, regs, 0.0, &[], &[], tables);
                    regs[r]
                }
            };
        }
        (0..ir.len())
            .find(|&i| constant(i) && !regs[self.reg_of[i] as usize].is_finite())
            .map(|i| (NodeId(i as u32), regs[self.reg_of[i] as usize]))
    }

    /// The instruction of node `i`, if it needs one. What depends on a
    /// loop's unknowns is emitted with `frozen` false, the true signs: with
    /// a frozen sign, `sign(e)*sqrt(abs(e))` would be `sqrt(abs(e))` for
    /// the Newton iterates past zero, a law with no root where the true one
    /// has one. The switching functions still stop the solver there.
    fn push(&self, i: usize, frozen: bool, out: &mut Vec<Instr>) {
        let reg = |id: NodeId| self.reg(id);
        if let Some(instr) = instr_for(self.eq.ir.nodes[i].op, self.reg_of[i], &reg, frozen) {
            out.push(instr);
        }
    }

    /// The program: the nodes of level 0, then for each loop its solve (and
    /// sensitivities) and what depends on them, level by level.
    fn emit(&self) -> (Vec<Instr>, Vec<TapeLoop>) {
        let ir = &self.eq.ir;
        let mut by_level: Vec<Vec<usize>> = vec![Vec::new(); 2 * self.eq.loops.len() + 1];
        for i in 0..ir.len() {
            if self.mask[i] && !ir.nodes[i].flags.constant {
                by_level[self.level[i]].push(i);
            }
        }
        let mut instrs = Vec::new();
        let mut loops = Vec::new();
        for &i in &by_level[0] {
            self.push(i, self.frozen, &mut instrs);
        }
        for l in 0..self.eq.loops.len() {
            if self.solve[l] {
                let index = loops.len() as u32;
                loops.push(self.emit_loop(l, &by_level[2 * l + 1], index, &mut instrs));
            }
            for &i in &by_level[2 * l + 2] {
                self.push(i, false, &mut instrs);
            }
        }
        (instrs, loops)
    }

    /// Loop `l` (the `index`th the tape solves): its body (the nodes of
    /// level 2l+1 its residuals and Jacobian read), the solve, the other
    /// nodes of its level, and its sensitivities when needed.
    fn emit_loop(
        &self,
        l: usize,
        nodes: &[usize],
        index: u32,
        instrs: &mut Vec<Instr>,
    ) -> TapeLoop {
        let (ir, lp) = (&self.eq.ir, &self.eq.loops[l]);
        let target = 2 * l + 1;
        let mut in_body = vec![false; ir.len()];
        let mut stack: Vec<NodeId> = lp.residuals.iter().chain(&lp.jac).copied().collect();
        while let Some(id) = stack.pop() {
            let i = id.index();
            if in_body[i] || self.level[i] != target || ir.nodes[i].flags.constant {
                continue;
            }
            in_body[i] = true;
            stack.extend(ir.nodes[i].op.args());
        }
        let mut body = Vec::new();
        for &i in nodes.iter().filter(|&&i| in_body[i]) {
            self.push(i, false, &mut body);
        }
        instrs.push(Instr::SolveLoop { index });
        for &i in nodes.iter().filter(|&&i| !in_body[i]) {
            self.push(i, false, instrs);
        }
        let (mut sens_partials, mut sens_out) = (Vec::new(), Vec::new());
        if self.sens[l] {
            for (s, partials) in &lp.sens {
                sens_partials.extend(partials.iter().map(|&p| self.reg(p)));
                sens_out.extend(
                    lp.tears
                        .iter()
                        .map(|&t| self.sink_reg(sens_node(ir, t, *s))),
                );
            }
            instrs.push(Instr::Sensitivity { index });
        }
        let tears: Vec<Reg> = lp
            .tears
            .iter()
            .map(|&t| self.sink_reg(tear_node(ir, t)))
            .collect();
        TapeLoop {
            loop_index: l,
            exps: exponentials(&body, &tears),
            tears,
            residuals: lp.residuals.iter().map(|&r| self.reg(r)).collect(),
            jac: lp.jac.iter().map(|&a| self.reg(a)).collect(),
            linear: lp.linear,
            body,
            sens_partials,
            sens_out,
        }
    }
}
