//! The periodic inputs of a model: every `sin`, `cos` or `tan` whose
//! argument is a function of time and parameters alone (`sin(w*t)`,
//! `cos(2*pi*f*(t - t0))`, a chirp `sin(k*t^2)`, an FM source `sin(w*t +
//! b*sin(wm*t))`), found in what the solver evaluates, and the angular
//! rate of each, `d arg/dt`, as a node: a constant node when the argument
//! is linear in time, else a node of time and parameters (the input
//! *varies*). Only what the steps evaluate counts (the derivatives,
//! switching functions and `stop when` conditions): an output is evaluated
//! exactly at its rows.
//!
//! Why: a step longer than such an input's period can step over a whole
//! feature of it with no stage inside, and no error estimate sees what no
//! stage sampled: a diode conducting near the crests of a sine, a square
//! wave `if sin(w*t) > 0 { V } else { -V }` whose two sign changes fall in
//! one step. The rates bound the step
//! (`crate::runtime::model::input_step_limit`): the constant ones once for
//! the run, the varying ones at both ends of every step (the driver's
//! `OdeSystem::varying_step_limit`), since a chirp's step grows while its
//! frequency is low.
//!
//! An argument that also depends on a state (`sin(theta)` of a pendulum)
//! is the solver's to follow, as any state.

use super::ir::{Fn1, Ir, NodeId, Op};
use super::jacobian::Diff;
use super::Equations;

/// One periodic input of the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periodic {
    /// Its angular rate \[rad/s\], `d arg/dt` (doubled for `tan`): a
    /// constant node unless `varies`, else a node of time and parameters
    /// (no state, no loop unknown).
    pub rate: NodeId,
    /// Whether the rate changes in time (the argument is not linear in
    /// time).
    pub varies: bool,
    /// Where the `sin`, `cos` or `tan` comes from (an index into
    /// [`Ir::origins`]), for messages.
    pub origin: Option<u32>,
}

impl Equations {
    /// The rate nodes of the periodic inputs whose rate changes in time
    /// (`varies`) or is constant (`!varies`), in the order of
    /// [`Equations::periodic`].
    pub fn periodic_rate_nodes(&self, varies: bool) -> Vec<NodeId> {
        self.periodic
            .iter()
            .filter(|p| p.varies == varies)
            .map(|p| p.rate)
            .collect()
    }
}

/// The angular rate \[rad/s\] of every periodic function of time that the
/// nodes `roots` (the derivatives and stop conditions) and the switching
/// functions use, through the loops they solve (a tear used brings in its
/// residual, `residuals[t]`: a diode bridge's mains are read only inside its
/// loop): one node per distinct rate, `d arg/dt`, doubled for `tan` (whose
/// period is `pi`). Those of constant rate come first, in the order found
/// (the compiled model's constant rates are that prefix).
pub(super) fn angular_rates(ir: &mut Ir, roots: &[NodeId], residuals: &[NodeId]) -> Vec<Periodic> {
    let mut all: Vec<NodeId> = roots.to_vec();
    all.extend(ir.switches.iter().map(|s| s.g));
    let mut needed = ir.needed(all);
    let mut brought = vec![false; residuals.len()];
    loop {
        let more: Vec<NodeId> = (0..needed.len())
            .filter_map(|i| match ir.op(NodeId(i as u32)) {
                Op::Tear(t) if needed[i] && !brought[t as usize] => {
                    brought[t as usize] = true;
                    Some(residuals[t as usize])
                }
                _ => None,
            })
            .collect();
        if more.is_empty() {
            break;
        }
        for (mask, add) in needed.iter_mut().zip(ir.needed(more)) {
            *mask |= add;
        }
    }
    let timed = time_only(ir, &needed);
    let mut calls = Vec::new();
    for (i, &used) in needed.iter().enumerate() {
        if let (true, Op::Call1(f @ (Fn1::Sin | Fn1::Cos | Fn1::Tan), a)) =
            (used, ir.op(NodeId(i as u32)))
        {
            if timed[a.index()] {
                calls.push((f, a, ir.node(NodeId(i as u32)).origin));
            }
        }
    }
    let mut diff = Diff::new(Box::new(|ir: &mut Ir, op: Op| match op {
        Op::Time => vec![(0, ir.num(1.0))],
        _ => Vec::new(),
    }));
    let mut rates: Vec<Periodic> = Vec::new();
    for (f, a, origin) in calls {
        let grad = diff.grad(ir, a);
        let Some(&(_, slope)) = grad.first() else {
            continue;
        };
        let rate = match f {
            Fn1::Tan => {
                let two = ir.num(2.0);
                ir.mul(two, slope)
            }
            _ => slope,
        };
        if rates.iter().all(|p| p.rate != rate) {
            let varies = !ir.node(rate).flags.constant;
            rates.push(Periodic {
                rate,
                varies,
                origin,
            });
        }
    }
    // Stable: the constant rates keep the order they were found in.
    rates.sort_by_key(|p| p.varies);
    rates
}

/// Per node (where `needed`): whether its value depends on time and on
/// nothing but time, parameters and numbers (no state, no loop unknown).
/// The arena is in topological order, so one pass forward suffices.
fn time_only(ir: &Ir, needed: &[bool]) -> Vec<bool> {
    let n = needed.len();
    let mut uses_time = vec![false; n];
    let mut uses_other = vec![false; n];
    for i in 0..n {
        if !needed[i] {
            continue;
        }
        let op = ir.op(NodeId(i as u32));
        match op {
            Op::Time => uses_time[i] = true,
            Op::State(_) | Op::Tear(_) | Op::TearSens { .. } => uses_other[i] = true,
            _ => {
                for a in op.args() {
                    uses_time[i] |= uses_time[a.index()];
                    uses_other[i] |= uses_other[a.index()];
                }
            }
        }
    }
    (0..n).map(|i| uses_time[i] && !uses_other[i]).collect()
}
