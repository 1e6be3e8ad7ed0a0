//! Symbolic differentiation of the IR: forward mode over the DAG with sparse
//! derivative vectors, memoised per node, so the cost stays linear in the
//! size of the graph (a chain of 10000 masses gives a few nonzeros per node).
//!
//! Derivatives are taken in the frozen modes: `sign`, comparisons and logic
//! have derivative zero; a `Select` differentiates the branch its frozen
//! condition picks; `min`/`max` the branch the mode of their switching
//! function picks; `abs` uses the true sign of its argument (it is continuous).
//! Derivatives that are infinite at a point are capped, never NaN or inf:
//! every `1/u` of a derivative rule is `SafeRecip(u)` (0 where `1/u` is not
//! finite: `d sqrt(u)` at `u = 0`, `d ln(u)` at 0, `d (a/b)` at `b = 0`,
//! `d ssqrt` at `x = x_tr = 0`), and every state-Jacobian entry is wrapped in
//! `Finite0` (the value if finite, else 0: e.g. `d u^0.3` at 0). A table's
//! derivative is the slope of its segment at the true argument. This
//! module only builds nodes.

use super::ir::{CmpOp, Fn1, Fn2, Ir, NodeId, Op};
use super::{JacEntry, Jacobian, Loop};
use std::collections::HashSet;
use std::rc::Rc;

/// A sparse derivative: `(variable, d node / d variable)`, sorted by variable.
pub(super) type Grad = Vec<(u32, NodeId)>;

/// The derivative of a leaf (`State`, `Time`, `Tear`, `TearSens`).
pub(super) type LeafRule<'a> = Box<dyn FnMut(&mut Ir, Op) -> Grad + 'a>;

/// One differentiation context: what the leaves' derivatives are, and the memo.
///
/// Invariant, once [`Diff::counting_uses`] has run: `uses[n]` is the number
/// of reads of node `n`'s memo still to come (one per argument slot of each
/// node whose derivative is still to be taken, one per root not yet
/// [`released`](Diff::release)); a memo whose count falls to zero is
/// dropped, so that only the derivatives still to be read stay in memory.
/// The derivatives taken, and the nodes they make, are the same either way.
pub(super) struct Diff<'a> {
    memo: Vec<Option<Rc<Grad>>>,
    uses: Vec<u32>,
    /// The derivative of the constants, shared (most nodes have it).
    zero: Rc<Grad>,
    leaf: LeafRule<'a>,
}

enum Coef {
    One,
    MinusOne,
    Node(NodeId),
}

impl<'a> Diff<'a> {
    pub(super) fn new(leaf: LeafRule<'a>) -> Diff<'a> {
        Diff {
            memo: Vec::new(),
            uses: Vec::new(),
            zero: Rc::new(Vec::new()),
            leaf,
        }
    }

    /// This context, counting the reads of each memo that taking the
    /// derivatives of `roots` (each then released) will make.
    pub(super) fn counting_uses(mut self, ir: &Ir, roots: &[NodeId]) -> Diff<'a> {
        let mut uses = vec![0u32; ir.nodes.len()];
        let mut seen = vec![false; ir.nodes.len()];
        let mut stack = Vec::new();
        for &root in roots {
            uses[root.index()] += 1;
            if !std::mem::replace(&mut seen[root.index()], true) {
                stack.push(root);
            }
            // As `grad` walks: a constant's arguments are never read.
            while let Some(id) = stack.pop() {
                if ir.node(id).flags.constant {
                    continue;
                }
                for a in ir.op(id).args() {
                    uses[a.index()] += 1;
                    if !std::mem::replace(&mut seen[a.index()], true) {
                        stack.push(a);
                    }
                }
            }
        }
        self.uses = uses;
        self
    }

    /// One read of `id`'s memo done: the memo is dropped after its last.
    fn used(&mut self, id: NodeId) {
        if let Some(n) = self.uses.get_mut(id.index()) {
            *n -= 1;
            if *n == 0 {
                self.memo[id.index()] = None;
            }
        }
    }

    /// The caller is done with the derivative of `root` that
    /// [`Diff::grad`] gave.
    pub(super) fn release(&mut self, root: NodeId) {
        self.used(root);
    }

    fn get(&self, id: NodeId) -> Option<Rc<Grad>> {
        self.memo.get(id.index()).cloned().flatten()
    }

    fn set(&mut self, id: NodeId, grad: Grad) {
        if self.memo.len() <= id.index() {
            self.memo.resize(id.index() + 1, None);
        }
        self.memo[id.index()] = Some(if grad.is_empty() {
            self.zero.clone()
        } else {
            Rc::new(grad)
        });
    }

    /// The derivative of `root` (iterative post-order: no recursion).
    pub(super) fn grad(&mut self, ir: &mut Ir, root: NodeId) -> Rc<Grad> {
        let mut stack = vec![(root, false)];
        while let Some((id, expanded)) = stack.pop() {
            if self.get(id).is_some() {
                continue;
            }
            if ir.node(id).flags.constant {
                self.set(id, Vec::new());
                continue;
            }
            if expanded {
                let grad = self.rule(ir, id);
                self.set(id, grad);
                for a in ir.op(id).args() {
                    self.used(a);
                }
            } else {
                stack.push((id, true));
                for a in ir.op(id).args() {
                    if self.get(a).is_none() {
                        stack.push((a, false));
                    }
                }
            }
        }
        self.get(root).expect("computed above")
    }

    fn rule(&mut self, ir: &mut Ir, id: NodeId) -> Grad {
        let g = |d: &Self, x: NodeId| d.get(x).expect("children first");
        match ir.op(id) {
            Op::Const(_) | Op::Param(_) => Vec::new(),
            op @ (Op::State(_) | Op::Time | Op::Tear(_) | Op::TearSens { .. }) => {
                (self.leaf)(ir, op)
            }
            Op::Add(a, b) => lin(ir, &[(Coef::One, &g(self, a)), (Coef::One, &g(self, b))]),
            Op::Sub(a, b) => lin(
                ir,
                &[(Coef::One, &g(self, a)), (Coef::MinusOne, &g(self, b))],
            ),
            Op::Neg(a) => lin(ir, &[(Coef::MinusOne, &g(self, a))]),
            Op::Mul(a, b) => lin(
                ir,
                &[(Coef::Node(b), &g(self, a)), (Coef::Node(a), &g(self, b))],
            ),
            Op::Div(a, b) => {
                let r = ir.call1(Fn1::SafeRecip, b);
                let qr = ir.mul(id, r);
                let nqr = ir.neg(qr);
                lin(
                    ir,
                    &[(Coef::Node(r), &g(self, a)), (Coef::Node(nqr), &g(self, b))],
                )
            }
            Op::Pow(a, b) => {
                let one = ir.num(1.0);
                let bm1 = ir.sub(b, one);
                let p = ir.pow(a, bm1);
                let ca = ir.mul(b, p);
                let gb = g(self, b);
                if gb.is_empty() {
                    lin(ir, &[(Coef::Node(ca), &g(self, a))])
                } else {
                    let ln = ir.call1(Fn1::Ln, a);
                    let cb = ir.mul(id, ln);
                    lin(ir, &[(Coef::Node(ca), &g(self, a)), (Coef::Node(cb), &gb)])
                }
            }
            Op::Call1(f, a) => {
                let c = fn1_derivative(ir, f, id, a);
                match c {
                    Some(c) => lin(ir, &[(Coef::Node(c), &g(self, a))]),
                    None => Vec::new(),
                }
            }
            Op::Call2(Fn2::Atan2, y, x) => {
                let (cy, cx) = atan2_partials(ir, y, x);
                lin(
                    ir,
                    &[(Coef::Node(cy), &g(self, y)), (Coef::Node(cx), &g(self, x))],
                )
            }
            Op::Call2(Fn2::Ssqrt, a, b) => {
                let (ca, cb) = ssqrt_partials(ir, a, b);
                lin(
                    ir,
                    &[(Coef::Node(ca), &g(self, a)), (Coef::Node(cb), &g(self, b))],
                )
            }
            Op::Sign { .. } | Op::Cmp { .. } | Op::And(..) | Op::Or(..) | Op::Not(_) => Vec::new(),
            Op::Abs { arg, .. } => {
                let s = ir.call1(Fn1::SignOf, arg);
                lin(ir, &[(Coef::Node(s), &g(self, arg))])
            }
            Op::Min { a, b, switch } => {
                let c = ir.cmp_with(CmpOp::Lt, a, b, switch);
                choose(ir, c, &g(self, a), &g(self, b))
            }
            Op::Max { a, b, switch } => {
                let c = ir.cmp_with(CmpOp::Gt, a, b, switch);
                choose(ir, c, &g(self, a), &g(self, b))
            }
            Op::Select {
                cond,
                then,
                otherwise,
            } => choose(ir, cond, &g(self, then), &g(self, otherwise)),
            // A table's derivative is the table's next derivative (the
            // third is the last a cubic has: its fourth is zero).
            Op::Table { table, arg, order } if order < 3 => {
                let d = ir.table(table as usize, arg, order + 1);
                lin(ir, &[(Coef::Node(d), &g(self, arg))])
            }
            // Switching functions are never differentiated.
            Op::Table { .. } | Op::TableSwitch { .. } => Vec::new(),
        }
    }
}

/// The derivative of `f` at `a`, `id` being `f(a)`; `None` where it is
/// zero (the sign, piecewise constant).
fn fn1_derivative(ir: &mut Ir, f: Fn1, id: NodeId, a: NodeId) -> Option<NodeId> {
    match f {
        Fn1::Sqrt => {
            let r = ir.call1(Fn1::SafeRecip, id);
            let half = ir.num(0.5);
            Some(ir.mul(half, r))
        }
        Fn1::Exp => Some(id),
        Fn1::Ln => Some(ir.call1(Fn1::SafeRecip, a)),
        Fn1::Log10 => {
            let r = ir.call1(Fn1::SafeRecip, a);
            let k = ir.num(std::f64::consts::LOG10_E);
            Some(ir.mul(k, r))
        }
        Fn1::Sin => Some(ir.call1(Fn1::Cos, a)),
        Fn1::Cos => {
            let s = ir.call1(Fn1::Sin, a);
            Some(ir.neg(s))
        }
        Fn1::Tan => {
            let one = ir.num(1.0);
            let sq = ir.mul(id, id);
            Some(ir.add(one, sq))
        }
        Fn1::Atan => {
            let one = ir.num(1.0);
            let sq = ir.mul(a, a);
            let den = ir.add(one, sq);
            Some(ir.call1(Fn1::SafeRecip, den))
        }
        Fn1::Tanh => {
            let one = ir.num(1.0);
            let sq = ir.mul(id, id);
            Some(ir.sub(one, sq))
        }
        Fn1::SignOf => None,
        Fn1::SafeRecip => {
            let sq = ir.mul(id, id);
            Some(ir.neg(sq))
        }
        Fn1::Finite0 => Some(ir.num(1.0)),
    }
}

/// The partials of `atan2(y, x)` in `y` and in `x`.
fn atan2_partials(ir: &mut Ir, y: NodeId, x: NodeId) -> (NodeId, NodeId) {
    let xx = ir.mul(x, x);
    let yy = ir.mul(y, y);
    let w = ir.add(xx, yy);
    let d = ir.call1(Fn1::SafeRecip, w);
    let cy = ir.mul(x, d);
    let yd = ir.mul(y, d);
    let cx = ir.neg(yd);
    (cy, cx)
}

/// The partials of `ssqrt(a, b)` in `a` and in `b`.
fn ssqrt_partials(ir: &mut Ir, a: NodeId, b: NodeId) -> (NodeId, NodeId) {
    // f = a w^(-1/4), w = a^2 + b^2:
    // df/da = w^(-1/4) (1 - a^2/(2w)), df/db = -a b w^(-1/4) / (2w).
    let aa = ir.mul(a, a);
    let bb = ir.mul(b, b);
    let w = ir.add(aa, bb);
    let s = ir.call1(Fn1::Sqrt, w);
    let s = ir.call1(Fn1::Sqrt, s);
    let rs = ir.call1(Fn1::SafeRecip, s);
    let rw = ir.call1(Fn1::SafeRecip, w);
    let half = ir.num(0.5);
    let one = ir.num(1.0);
    let t = ir.mul(aa, rw);
    let t = ir.mul(half, t);
    let t = ir.sub(one, t);
    let ca = ir.mul(rs, t);
    let ab = ir.mul(a, b);
    let u = ir.mul(rs, rw);
    let u = ir.mul(ab, u);
    let u = ir.mul(half, u);
    let cb = ir.neg(u);
    (ca, cb)
}

/// `sum_i coef_i * grad_i`.
fn lin(ir: &mut Ir, terms: &[(Coef, &Grad)]) -> Grad {
    let mut products: Vec<(u32, NodeId)> = Vec::new();
    for (coef, grad) in terms {
        for &(v, d) in grad.iter() {
            let p = match coef {
                Coef::One => d,
                Coef::MinusOne => ir.neg(d),
                Coef::Node(c) => ir.mul(*c, d),
            };
            products.push((v, p));
        }
    }
    products.sort_by_key(|&(v, _)| v);
    let mut out: Grad = Vec::with_capacity(products.len());
    for (v, p) in products {
        match out.last_mut() {
            Some((w, sum)) if *w == v => *sum = ir.add(*sum, p),
            _ => out.push((v, p)),
        }
    }
    out
}

/// `select(cond, a_v, b_v)` for every variable of either.
fn choose(ir: &mut Ir, cond: NodeId, a: &Grad, b: &Grad) -> Grad {
    let zero = ir.num(0.0);
    let (mut i, mut j) = (0, 0);
    let mut out = Vec::new();
    while i < a.len() || j < b.len() {
        let va = a.get(i).map_or(u32::MAX, |x| x.0);
        let vb = b.get(j).map_or(u32::MAX, |x| x.0);
        let v = va.min(vb);
        let da = if va == v {
            i += 1;
            a[i - 1].1
        } else {
            zero
        };
        let db = if vb == v {
            j += 1;
            b[j - 1].1
        } else {
            zero
        };
        out.push((v, ir.select(cond, da, db)));
    }
    out
}

/// Time derivatives along the trajectory, `d e/dt = sum_s (d e/d x_s)
/// dx_s/dt + d e/d t`, for expressions of states, time and parameters (no tears);
/// one context for many expressions, so that what they share is
/// differentiated once.
pub(super) struct TimeDerivative {
    diff: Diff<'static>,
    n_states: u32,
}

impl TimeDerivative {
    pub(super) fn new(n_states: usize) -> TimeDerivative {
        let n = n_states as u32;
        TimeDerivative {
            diff: Diff::new(Box::new(move |ir: &mut Ir, op: Op| match op {
                Op::State(s) => vec![(s, ir.num(1.0))],
                Op::Time => vec![(n, ir.num(1.0))],
                _ => Vec::new(),
            })),
            n_states: n,
        }
    }

    /// `d e/dt`, with `rates[s]` standing for `dx_s/dt`.
    pub(super) fn of(&mut self, ir: &mut Ir, e: NodeId, rates: &[NodeId]) -> NodeId {
        let grad = self.diff.grad(ir, e);
        let mut sum = ir.num(0.0);
        for &(v, d) in grad.iter() {
            let term = if v == self.n_states {
                d
            } else {
                ir.mul(d, rates[v as usize])
            };
            sum = ir.add(sum, term);
        }
        sum
    }
}

/// `d e / d tear_k`, the other tears held fixed.
pub(super) fn partial(ir: &mut Ir, e: NodeId, tear: usize) -> NodeId {
    let k = tear as u32;
    let mut diff = Diff::new(Box::new(move |ir: &mut Ir, op: Op| match op {
        Op::Tear(t) if t == k => vec![(0, ir.num(1.0))],
        _ => Vec::new(),
    }));
    let grad = diff.grad(ir, e);
    grad.first().map_or_else(|| ir.num(0.0), |&(_, d)| d)
}

/// `d residual_i / d tear_j` of one loop, row-major, each entry finite-guarded.
pub(super) fn loop_matrix(ir: &mut Ir, residuals: &[NodeId], tears: &[usize]) -> Vec<NodeId> {
    let own: Vec<u32> = tears.iter().map(|&t| t as u32).collect();
    let k = tears.len();
    let own_rule = own.clone();
    let mut diff = Diff::new(Box::new(move |ir: &mut Ir, op: Op| match op {
        Op::Tear(t) => match own_rule.iter().position(|&o| o == t) {
            Some(j) => vec![(j as u32, ir.num(1.0))],
            None => Vec::new(),
        },
        _ => Vec::new(),
    }));
    let zero = ir.num(0.0);
    let mut jac = vec![zero; k * k];
    for (i, &r) in residuals.iter().enumerate() {
        let grad = diff.grad(ir, r);
        for &(j, d) in grad.iter() {
            jac[i * k + j as usize] = ir.call1(Fn1::Finite0, d);
        }
    }
    jac
}

/// The state Jacobian, and each loop's sensitivity partials (`Loop::sens`).
/// A tear's derivative with respect to state `s` is the `TearSens` leaf,
/// which the tape computes from the loop's matrix and partials.
pub(super) fn state_jacobian(
    ir: &mut Ir,
    derivatives: &[NodeId],
    n_tears: usize,
    loops: &mut [Loop],
) -> Jacobian {
    let mut support: Vec<Vec<u32>> = vec![Vec::new(); n_tears];
    for lp in loops.iter_mut() {
        let own: HashSet<u32> = lp.tears.iter().map(|&t| t as u32).collect();
        let snapshot = &support;
        let mut diff = Diff::new(Box::new(|ir: &mut Ir, op: Op| match op {
            Op::State(s) => vec![(s, ir.num(1.0))],
            Op::Tear(t) if own.contains(&t) => Vec::new(),
            Op::Tear(t) => snapshot[t as usize]
                .iter()
                .map(|&s| (s, ir.tear_sens(t as usize, s as usize)))
                .collect(),
            _ => Vec::new(),
        }));
        let grads: Vec<Rc<Grad>> = lp.residuals.iter().map(|&r| diff.grad(ir, r)).collect();
        drop(diff);
        let mut states: Vec<u32> = grads.iter().flat_map(|g| g.iter().map(|x| x.0)).collect();
        states.sort_unstable();
        states.dedup();
        let zero = ir.num(0.0);
        lp.sens = states
            .iter()
            .map(|&s| {
                let partials = grads
                    .iter()
                    .map(|g| match g.binary_search_by_key(&s, |x| x.0) {
                        Ok(i) => ir.call1(Fn1::Finite0, g[i].1),
                        Err(_) => zero,
                    })
                    .collect();
                (s as usize, partials)
            })
            .collect();
        for &t in &lp.tears {
            support[t] = states.clone();
        }
    }
    let support = &support;
    let diff = Diff::new(Box::new(move |ir: &mut Ir, op: Op| match op {
        Op::State(s) => vec![(s, ir.num(1.0))],
        Op::Tear(t) => support[t as usize]
            .iter()
            .map(|&s| (s, ir.tear_sens(t as usize, s as usize)))
            .collect(),
        _ => Vec::new(),
    }));
    // A chain's rows share few nodes: each memo is dropped after its last
    // read, not held to the end (issue 15: memory per bond).
    let mut diff = diff.counting_uses(ir, derivatives);
    let mut entries = Vec::new();
    let (mut lower, mut upper) = (0, 0);
    for (row, &d) in derivatives.iter().enumerate() {
        let grad = diff.grad(ir, d);
        for &(col, value) in grad.iter() {
            let col = col as usize;
            let value = ir.call1(Fn1::Finite0, value);
            if ir.number(value) == Some(0.0) {
                continue;
            }
            lower = lower.max(row.saturating_sub(col));
            upper = upper.max(col.saturating_sub(row));
            entries.push(JacEntry { row, col, value });
        }
        diff.release(d);
    }
    Jacobian {
        entries,
        lower,
        upper,
    }
}
