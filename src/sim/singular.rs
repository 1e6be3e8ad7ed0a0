//! After the solver gave up: the law whose value or slope grows without
//! bound where the run stopped (a division by a quantity that reaches zero,
//! a pole in time, the infinite slope of a square root at zero).
//!
//! The search walks back from the last accepted state along the derivative,
//! `(t - s, x - s f)` for `s` from the round-off limit of the step upwards by
//! octaves, and evaluates every register of the right-hand side there. Along
//! a straight line every function of the language is smooth except at its
//! singular points, so a difference quotient that keeps growing octave after
//! octave towards the failure point marks a node approaching one. The law
//! responsible is the first such node (in evaluation order) whose operands
//! do not grow: `1/(q - 0.5)` and not everything computed from it.
//! Allocation is fine here: this runs once, after a failure.

use crate::equations::ir::{Fn1, NodeId, Op, Origin};
use crate::equations::{Equations, Model};

/// The most octaves the search walks back.
const OCTAVES: usize = 48;
/// Consecutive octaves of growth that make a node singular.
const RUN: usize = 4;
/// The growth of the difference quotient per octave that counts (a square
/// root's slope grows by `sqrt(2)`, a pole's by 4).
const GROWTH: f64 = 1.25;

/// What grows without bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blowup {
    /// The value itself (a pole).
    Value,
    /// The slope, the value staying finite (a square root at zero).
    Slope,
}

/// The operation of the singular node, for the message and the help.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Operation {
    Division,
    Root,
    Logarithm,
    Power,
    Tangent,
    Other,
}

/// A law found singular where the run stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct Singularity {
    pub node: NodeId,
    pub origin: Option<Origin>,
    pub blowup: Blowup,
    pub operation: Operation,
    /// The node depends on time alone (a pole in time), not on the states.
    pub time_only: bool,
    /// Its value at the failure point.
    pub value: f64,
}

/// Searches the law that is singular at `(t, x)` (the last accepted state)
/// in `modes`; `span` is the run's length (it sets the round-off limit of
/// the step, where the search starts).
pub fn singular_law(
    eqs: &Equations,
    model: &mut Model,
    t: f64,
    x: &[f64],
    modes: &[i8],
    span: f64,
) -> Option<Singularity> {
    let mut dx = vec![0.0; x.len()];
    crate::runtime::solver::OdeSystem::rhs(model, t, x, modes, &mut dx);
    if dx.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut samples: Vec<Vec<f64>> = Vec::new();
    let mut steps: Vec<f64> = Vec::new();
    let mut regs = Vec::new();
    let mut xs = x.to_vec();
    let s0 = 1e-14 * t.abs().max(span);
    for j in 0..OCTAVES {
        let s = s0 * 2f64.powi(j as i32);
        if s > t.abs().max(s0) {
            break;
        }
        for i in 0..x.len() {
            xs[i] = x[i] - s * dx[i];
        }
        model.rhs_registers(t - s, &xs, modes, &mut regs);
        if regs.iter().any(|v| v.is_nan()) {
            break;
        }
        samples.push(regs.clone());
        steps.push(s);
    }
    if samples.len() < RUN + 2 {
        return None;
    }
    let tape = model.rhs_tape();
    let n_regs = tape.node_of_reg.len();
    let blowup: Vec<Option<Blowup>> = (0..n_regs).map(|r| grows(&samples, &steps, r)).collect();
    let culprit = tape.instrs.iter().find_map(|instr| {
        let dst = instr.dst()? as usize;
        blowup[dst]?;
        let (srcs, k) = instr.srcs();
        srcs[..k]
            .iter()
            .all(|&s| blowup[s as usize].is_none())
            .then_some(dst)
    })?;
    let node = tape.node_of_reg[culprit];
    Some(Singularity {
        node,
        origin: model.origin_of(node),
        blowup: blowup[culprit]?,
        operation: operation(eqs, node),
        time_only: time_only(eqs, node),
        value: samples[0][culprit],
    })
}

/// Whether register `r` grows towards the failure point: from the failure
/// outwards, its difference quotient stays flat (or below round-off) and
/// then shrinks by `GROWTH` at least for `RUN` octaves in a row, that is,
/// grows towards the failure point (a singular point at or just ahead of
/// it). A quotient that grows outwards first belongs to something else.
/// `Value` when the value grows with it.
fn grows(samples: &[Vec<f64>], steps: &[f64], r: usize) -> Option<Blowup> {
    let v = |j: usize| samples[j][r];
    let quotient = |j: usize| {
        let d = v(j) - v(j + 1);
        let significant = d.abs() > 1e-9 * v(j).abs().max(v(j + 1).abs()) && d.is_finite();
        significant.then(|| d.abs() / (steps[j + 1] - steps[j]))
    };
    let (mut run, mut value_run) = (0, 0);
    for j in 0..samples.len() - 2 {
        let (Some(q0), Some(q1)) = (quotient(j), quotient(j + 1)) else {
            run = 0;
            value_run = 0;
            continue;
        };
        if q0 >= GROWTH * q1 {
            run += 1;
            let growing = v(j).abs() >= GROWTH.sqrt() * v(j + 1).abs();
            value_run = if growing { value_run + 1 } else { 0 };
            if run >= RUN {
                return Some(if value_run >= RUN {
                    Blowup::Value
                } else {
                    Blowup::Slope
                });
            }
        } else if q1 >= GROWTH * q0 && run == 0 {
            return None;
        } else {
            run = 0;
            value_run = 0;
        }
    }
    None
}

fn operation(eqs: &Equations, node: NodeId) -> Operation {
    match eqs.ir.op(node) {
        Op::Div(..) => Operation::Division,
        Op::Call1(Fn1::Sqrt, _) => Operation::Root,
        Op::Call1(Fn1::Ln | Fn1::Log10, _) => Operation::Logarithm,
        Op::Call1(Fn1::Tan, _) => Operation::Tangent,
        Op::Pow(..) => Operation::Power,
        _ => Operation::Other,
    }
}

/// Whether `node` depends on time and on no state (nor loop unknown).
fn time_only(eqs: &Equations, node: NodeId) -> bool {
    let mut stack = vec![node];
    let mut seen = vec![false; eqs.ir.nodes.len()];
    let mut time = false;
    while let Some(id) = stack.pop() {
        if std::mem::replace(&mut seen[id.index()], true) {
            continue;
        }
        match eqs.ir.op(id) {
            Op::State(_) | Op::Tear(_) | Op::TearSens { .. } => return false,
            Op::Time => time = true,
            op => stack.extend(op.args()),
        }
    }
    time
}
