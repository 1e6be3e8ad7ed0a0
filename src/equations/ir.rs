//! The expression IR: a hash-consed DAG arena of scalar operations.
//!
//! Every node is created through [`Ir`]'s constructors, which fold numbers,
//! apply the exact simplifications listed on [`Ir::add`] and friends, and
//! share structurally equal nodes (common subexpressions are found here, at
//! construction, never at evaluation). A child always has a smaller
//! [`NodeId`] than its parent, so the arena order is a topological order.
//!
//! Parameters stay symbolic (`Op::Param`): folding them to values is the
//! tape compiler's job. Every discontinuous operation whose argument is not
//! constant registers a switching function [`Switch`]; evaluation then reads
//! the frozen mode `modes[k]` instead of the true sign (see [`Op`]). This
//! module knows nothing of bond graphs; it must not evaluate anything but
//! numbers.

use crate::runtime::kernels::{finite0, pow, safe_recip, sign, ssqrt};
use foldhash::HashMap;

/// Index of a node in [`Ir::nodes`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    /// The index into the arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A number stored by its bits, so that nodes can be hashed and `0.0` and
/// `-0.0` (or two NaNs) are never merged with each other incorrectly. The
/// bits are two `u32` halves, so that an [`Op`] is aligned to 4 bytes and a
/// [`Node`] takes 32 bytes, not 40.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Num([u32; 2]);

impl Num {
    /// Wraps a number.
    pub fn new(value: f64) -> Num {
        let bits = value.to_bits();
        Num([bits as u32, (bits >> 32) as u32])
    }
    /// The number.
    pub fn get(self) -> f64 {
        f64::from_bits(u64::from(self.0[0]) | (u64::from(self.0[1]) << 32))
    }
}

/// Smooth (or internally guarded) functions of one argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fn1 {
    /// `sqrt(x)` (NaN below 0).
    Sqrt,
    /// `exp(x)`.
    Exp,
    /// The natural logarithm `ln(x)` (NaN below 0, `-inf` at 0).
    Ln,
    /// `log10(x)`, as `Ln`.
    Log10,
    /// `sin(x)`, `x` in radians.
    Sin,
    /// `cos(x)`, `x` in radians.
    Cos,
    /// `tan(x)`, `x` in radians.
    Tan,
    /// `atan(x)`, in radians.
    Atan,
    /// `tanh(x)`.
    Tanh,
    /// The true sign (`sign(0) = 0`), never frozen: only derivatives of `abs` use it.
    SignOf,
    /// `1/x`, or 0 where that is not finite: caps derivatives such as `0.5/sqrt(u)` at `u = 0`.
    SafeRecip,
    /// `x` if finite, else 0: the last guard on every Jacobian entry.
    Finite0,
}

/// Smooth functions of two arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fn2 {
    /// `atan2(y, x)`: the angle of the point `(x, y)` in radians, in
    /// `[-pi, pi]`.
    Atan2,
    /// `ssqrt(x, x_tr) = x / (x^2 + x_tr^2)^(1/4)`.
    Ssqrt,
}

/// Comparison operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CmpOp {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `==`
    Eq,
    /// `!=`
    Ne,
}

impl CmpOp {
    /// The truth of `a op b` from the true values.
    pub fn holds(self, a: f64, b: f64) -> bool {
        match self {
            CmpOp::Lt => a < b,
            CmpOp::Le => a <= b,
            CmpOp::Gt => a > b,
            CmpOp::Ge => a >= b,
            CmpOp::Eq => a == b,
            CmpOp::Ne => a != b,
        }
    }

    /// The truth of `a op b` from the frozen mode of `g = a - b`.
    pub fn holds_in_mode(self, mode: i8) -> bool {
        match self {
            CmpOp::Lt => mode < 0,
            CmpOp::Le => mode <= 0,
            CmpOp::Gt => mode > 0,
            CmpOp::Ge => mode >= 0,
            CmpOp::Eq => mode == 0,
            CmpOp::Ne => mode != 0,
        }
    }

    /// The comparison a binary operator of the language stands for, if any.
    pub fn of(op: crate::syntax::ast::BinaryOp) -> Option<CmpOp> {
        use crate::syntax::ast::BinaryOp;
        Some(match op {
            BinaryOp::Lt => CmpOp::Lt,
            BinaryOp::Le => CmpOp::Le,
            BinaryOp::Gt => CmpOp::Gt,
            BinaryOp::Ge => CmpOp::Ge,
            BinaryOp::Eq => CmpOp::Eq,
            BinaryOp::Ne => CmpOp::Ne,
            _ => return None,
        })
    }

    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
            CmpOp::Eq => "==",
            CmpOp::Ne => "!=",
        }
    }
}

/// One operation. `switch: Some(k)` means the operation reads `modes[k]`
/// in a frozen tape (`Abs`, `Min`, `Max` take the branch of the mode, so
/// that each side of the kink is smooth between events, like an `if`);
/// `None` means the argument is constant in a run and the true value is
/// used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Op {
    /// A number.
    Const(Num),
    /// A parameter, by index into the graph's parameters.
    Param(u32),
    /// A state, by index into [`super::Equations::states`].
    State(u32),
    /// Simulation time `t`.
    Time,
    /// An unknown of an algebraic loop (or of the derivative-causality
    /// system), by index into [`super::Equations::tears`].
    Tear(u32),
    /// `d tear / d state`, computed by the loop's sensitivity solve.
    TearSens {
        /// The unknown, by index into [`super::Equations::tears`].
        tear: u32,
        /// The state, by index into [`super::Equations::states`].
        state: u32,
    },
    /// `a + b`.
    Add(NodeId, NodeId),
    /// `a - b`.
    Sub(NodeId, NodeId),
    /// `a * b`.
    Mul(NodeId, NodeId),
    /// `a / b`.
    Div(NodeId, NodeId),
    /// `a^b` with [`crate::runtime::kernels::pow`]'s semantics.
    Pow(NodeId, NodeId),
    /// `-a`.
    Neg(NodeId),
    /// A function of one argument.
    Call1(Fn1, NodeId),
    /// A function of two arguments, in order.
    Call2(Fn2, NodeId, NodeId),
    /// `sign(a)`: `modes[k]` when switched.
    Sign {
        /// The argument.
        arg: NodeId,
        /// Its switching function (the sign of `arg`), if not constant.
        switch: Option<u32>,
    },
    /// `abs(a)`: `a` or `-a` by `modes[k]` when switched (the true value in mode 0).
    Abs {
        /// The argument.
        arg: NodeId,
        /// Its switching function (the sign of `arg`), if not constant.
        switch: Option<u32>,
    },
    /// `min(a, b)`: `b` or `a` by the mode of `a - b` when switched.
    Min {
        /// The first argument.
        a: NodeId,
        /// The second argument.
        b: NodeId,
        /// The switching function `a - b`, if not constant.
        switch: Option<u32>,
    },
    /// `max(a, b)`: `a` or `b` by the mode of `a - b` when switched.
    Max {
        /// The first argument.
        a: NodeId,
        /// The second argument.
        b: NodeId,
        /// The switching function `a - b`, if not constant.
        switch: Option<u32>,
    },
    /// `a op b` as 1 or 0, from `modes[k]` (the sign of `a - b`) when switched.
    Cmp {
        /// The comparison.
        op: CmpOp,
        /// The left operand.
        a: NodeId,
        /// The right operand.
        b: NodeId,
        /// The switching function `a - b`, if not constant.
        switch: Option<u32>,
    },
    /// Logic on truth values (nonzero is true; results are 1 or 0): `a
    /// and b`, 1 when both are nonzero.
    And(NodeId, NodeId),
    /// `a or b`: 1 when either is nonzero.
    Or(NodeId, NodeId),
    /// `not a`: 1 when `a` is zero.
    Not(NodeId),
    /// `if cond != 0 { then } else { otherwise }`.
    Select {
        /// The condition: it holds when nonzero.
        cond: NodeId,
        /// The value when `cond` holds.
        then: NodeId,
        /// The value otherwise.
        otherwise: NodeId,
    },
    /// Table `table` of [`super::Equations::tables`] at `arg` (`order` 0),
    /// or its derivative of order 1 to 3: the true value, continuous; a
    /// [`Op::TableSwitch`] or time events mark the breakpoints.
    Table {
        /// The table, by index into [`super::Equations::tables`].
        table: u32,
        /// The argument.
        arg: NodeId,
        /// 0 for the value, 1 to 3 for a derivative.
        order: u8,
    },
    /// The switching function of a table at `arg`: its sign changes at
    /// every breakpoint ([`crate::runtime::kernels::table_switch`]).
    TableSwitch {
        /// The table, by index into [`super::Equations::tables`].
        table: u32,
        /// The argument.
        arg: NodeId,
    },
}

impl Op {
    /// The operands, in order.
    pub fn args(&self) -> ArgIter {
        let (a, n) = match *self {
            Op::Const(_) | Op::Param(_) | Op::State(_) | Op::Time | Op::Tear(_) => {
                ([NodeId(0); 3], 0)
            }
            Op::TearSens { .. } => ([NodeId(0); 3], 0),
            Op::Neg(x) | Op::Call1(_, x) | Op::Not(x) => ([x, x, x], 1),
            Op::Sign { arg, .. }
            | Op::Abs { arg, .. }
            | Op::Table { arg, .. }
            | Op::TableSwitch { arg, .. } => ([arg, arg, arg], 1),
            Op::Add(a, b)
            | Op::Sub(a, b)
            | Op::Mul(a, b)
            | Op::Div(a, b)
            | Op::Pow(a, b)
            | Op::Call2(_, a, b)
            | Op::And(a, b)
            | Op::Or(a, b)
            | Op::Min { a, b, .. }
            | Op::Max { a, b, .. }
            | Op::Cmp { a, b, .. } => ([a, b, b], 2),
            Op::Select {
                cond,
                then,
                otherwise,
            } => ([cond, then, otherwise], 3),
        };
        ArgIter { args: a, n, i: 0 }
    }
}

/// The operands of an [`Op`], without allocation.
#[derive(Debug, Clone)]
pub struct ArgIter {
    args: [NodeId; 3],
    n: usize,
    i: usize,
}

impl Iterator for ArgIter {
    type Item = NodeId;
    fn next(&mut self) -> Option<NodeId> {
        if self.i < self.n {
            self.i += 1;
            Some(self.args[self.i - 1])
        } else {
            None
        }
    }
}

/// What a node's value may depend on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Flags {
    /// Depends on nothing but numbers and parameters: folded by the tape compiler.
    pub constant: bool,
    /// Finite whenever the parameters are: `x * 0 -> 0` is allowed for such `x`.
    pub finite_safe: bool,
    /// Depends on `Tear` or `TearSens` leaves.
    pub uses_tear: bool,
}

/// A node: its operation, flags, and the origin that first created it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// The operation; its operands are earlier nodes.
    pub op: Op,
    /// What its value may depend on.
    pub flags: Flags,
    /// Index into [`Ir::origins`] of the element or law being derived when
    /// the node was first built (later sharers keep the first origin).
    pub origin: Option<u32>,
}

/// Where a computation came from, for runtime errors.
#[derive(Debug, Clone, PartialEq)]
pub struct Origin {
    /// The element (or signal, output) name, shared by every origin of
    /// that element (a model has more origins than bonds).
    pub name: std::sync::Arc<str>,
    /// What was being derived: "the law of R2", "the effort of bond 3".
    pub what: What,
    /// The source text the computation comes from: the law, the element's
    /// name or the definition.
    pub span: crate::syntax::Span,
}

/// What was being derived, put into words only when shown (`Display`):
/// the derivation makes one for every effort and flow it computes, and
/// few are ever shown.
#[derive(Debug, Clone, PartialEq)]
pub enum What {
    /// Already in words: "the output `x`", "an initial value".
    Text(Box<str>),
    /// The effort (`effort`) or the flow of the bond of this name.
    BondVar {
        /// `true` for the effort, `false` for the flow.
        effort: bool,
        /// The bond's name as written.
        bond: std::sync::Arc<str>,
    },
    /// The derivative of the state of this name.
    Derivative(Box<str>),
}

impl std::fmt::Display for What {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            What::Text(text) => f.write_str(text),
            What::BondVar { effort, bond } => {
                let var = if *effort { "effort" } else { "flow" };
                write!(f, "the {var} of {}", crate::graph::BondLabel(bond))
            }
            What::Derivative(state) => write!(f, "the derivative of `{state}`"),
        }
    }
}

/// A switching function `g`: the solver locates its sign changes and freezes
/// its sign as `modes[k]` in between.
#[derive(Debug, Clone, PartialEq)]
pub struct Switch {
    /// The node of `g`.
    pub g: NodeId,
    /// Index into [`Ir::origins`] of what was being derived when the
    /// function was made.
    pub origin: Option<u32>,
}

/// The arena.
///
/// Invariants: `nodes[i]`'s operands are all `< i`; no two nodes have equal
/// `op`; each switching function node appears once in `switches`.
#[derive(Debug, Clone, Default)]
pub struct Ir {
    /// The nodes, operands before their users, indexed by [`NodeId`].
    pub nodes: Vec<Node>,
    /// The switching functions; `modes[k]` is the frozen sign of
    /// `switches[k]`.
    pub switches: Vec<Switch>,
    /// The origins of nodes and switching functions, in the order the
    /// derivation made them.
    pub origins: Vec<Origin>,
    lookup: super::hashcons::HashCons,
    switch_of: HashMap<NodeId, u32>,
    current_origin: Option<u32>,
    /// Whether a node or a switching function took `current_origin`.
    origin_taken: bool,
}

/// What [`Ir::set_origin`] replaced, for [`Ir::restore_origin`].
#[derive(Debug, Clone, Copy)]
pub struct OriginScope {
    previous: Option<u32>,
    previous_taken: bool,
}

impl Ir {
    /// An empty arena.
    pub fn new() -> Ir {
        Ir::default()
    }

    /// An empty arena with room for `nodes` nodes and as many origins (a
    /// derivation makes about two nodes and fewer origins a bond): sized
    /// once, the arena is not copied as it grows, nor left behind in holes.
    pub fn with_capacity(nodes: usize) -> Ir {
        Ir {
            nodes: Vec::with_capacity(nodes),
            origins: Vec::with_capacity(nodes),
            lookup: super::hashcons::HashCons::with_capacity(nodes),
            ..Ir::default()
        }
    }

    /// The node.
    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.index()]
    }

    /// The operation of a node.
    pub fn op(&self, id: NodeId) -> Op {
        self.nodes[id.index()].op
    }

    /// The node with this exact operation, if it was built.
    pub fn find(&self, op: &Op) -> Option<NodeId> {
        self.lookup.find(op, &self.nodes)
    }

    /// The number a node holds, if it is a constant number.
    pub fn number(&self, id: NodeId) -> Option<f64> {
        match self.op(id) {
            Op::Const(n) => Some(n.get()),
            _ => None,
        }
    }

    /// Nodes created from now on record `origin` (until changed).
    pub fn set_origin(&mut self, origin: Option<Origin>) -> OriginScope {
        let scope = OriginScope {
            previous: self.current_origin,
            previous_taken: self.origin_taken,
        };
        self.current_origin = origin.map(|o| {
            self.origins.push(o);
            (self.origins.len() - 1) as u32
        });
        self.origin_taken = false;
        scope
    }

    /// Restores the origin [`Ir::set_origin`] replaced. The origin it set
    /// is dropped again when nothing took it and it is still the last one:
    /// most efforts and flows the derivation computes are passed on by a
    /// junction and make no node, and their origins were most of `origins`.
    pub fn restore_origin(&mut self, scope: OriginScope) {
        if let Some(o) = self.current_origin {
            if !self.origin_taken && o as usize + 1 == self.origins.len() {
                self.origins.pop();
            }
        }
        self.current_origin = scope.previous;
        self.origin_taken = scope.previous_taken;
    }

    fn intern(&mut self, op: Op) -> NodeId {
        if let Some(id) = self.lookup.find(&op, &self.nodes) {
            return id;
        }
        let flags = self.flags_of(&op);
        let id = NodeId(self.nodes.len() as u32);
        self.origin_taken |= self.current_origin.is_some();
        self.nodes.push(Node {
            op,
            flags,
            origin: self.current_origin,
        });
        self.lookup.insert(id, &self.nodes);
        id
    }

    fn flags_of(&self, op: &Op) -> Flags {
        let mut constant = true;
        let mut uses_tear = false;
        let mut all_safe = true;
        for a in op.args() {
            let f = self.nodes[a.index()].flags;
            constant &= f.constant;
            uses_tear |= f.uses_tear;
            all_safe &= f.finite_safe;
        }
        let (constant, finite_safe) = match *op {
            Op::Const(n) => (true, n.get().is_finite()),
            Op::Param(_) => (true, true),
            Op::State(_) => (false, false),
            Op::Time => (false, true),
            Op::Tear(_) | Op::TearSens { .. } => {
                uses_tear = true;
                (false, false)
            }
            Op::Sign { .. } | Op::Cmp { .. } | Op::And(..) | Op::Or(..) | Op::Not(_) => {
                (constant, true)
            }
            Op::Call1(Fn1::SafeRecip | Fn1::Finite0, _) => (constant, true),
            Op::Call1(Fn1::Sin | Fn1::Cos | Fn1::Tanh | Fn1::Atan | Fn1::SignOf, _)
            | Op::Neg(_)
            | Op::Table { .. }
            | Op::TableSwitch { .. } => (constant, all_safe),
            Op::Select {
                then, otherwise, ..
            } => (
                constant,
                self.nodes[then.index()].flags.finite_safe
                    && self.nodes[otherwise.index()].flags.finite_safe,
            ),
            _ => (constant, false),
        };
        Flags {
            constant,
            finite_safe,
            uses_tear,
        }
    }

    /// A number.
    pub fn num(&mut self, value: f64) -> NodeId {
        self.intern(Op::Const(Num::new(value)))
    }

    /// A parameter.
    pub fn param(&mut self, index: usize) -> NodeId {
        self.intern(Op::Param(index as u32))
    }

    /// A state.
    pub fn state(&mut self, index: usize) -> NodeId {
        self.intern(Op::State(index as u32))
    }

    /// Time `t`.
    pub fn time(&mut self) -> NodeId {
        self.intern(Op::Time)
    }

    /// The unknown `tear` of a loop.
    pub fn tear(&mut self, tear: usize) -> NodeId {
        self.intern(Op::Tear(tear as u32))
    }

    /// `d tear / d state`.
    pub fn tear_sens(&mut self, tear: usize, state: usize) -> NodeId {
        self.intern(Op::TearSens {
            tear: tear as u32,
            state: state as u32,
        })
    }

    fn is_num(&self, id: NodeId, value: f64) -> bool {
        self.number(id) == Some(value)
    }

    fn safe(&self, id: NodeId) -> bool {
        self.nodes[id.index()].flags.finite_safe
    }

    /// `a + b`. Folds numbers; `x + 0 -> x` (exact but for the sign of a
    /// zero result: `-0 + 0` is `+0`); operands ordered for sharing
    /// (IEEE addition is commutative).
    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.number(a), self.number(b)) {
            return self.num(x + y);
        }
        if self.is_num(b, 0.0) {
            return a;
        }
        if self.is_num(a, 0.0) {
            return b;
        }
        if let Op::Neg(nb) = self.op(b) {
            return self.sub(a, nb);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Op::Add(a, b))
    }

    /// `a - b`. `x - 0 -> x` (exact); `0 - x -> -x` (sign of zero only);
    /// `x - x -> 0` only for finite-safe `x`.
    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.number(a), self.number(b)) {
            return self.num(x - y);
        }
        if self.is_num(b, 0.0) {
            return a;
        }
        if self.is_num(a, 0.0) {
            return self.neg(b);
        }
        if a == b && self.safe(a) {
            return self.num(0.0);
        }
        if let Op::Neg(nb) = self.op(b) {
            return self.add(a, nb);
        }
        self.intern(Op::Sub(a, b))
    }

    /// `a * b`. `x * 1 -> x`, `x * -1 -> -x` (exact); `x * 0 -> 0` only for
    /// finite-safe `x` (sign of zero only).
    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.number(a), self.number(b)) {
            return self.num(x * y);
        }
        for (x, y) in [(a, b), (b, a)] {
            if self.is_num(y, 1.0) {
                return x;
            }
            if self.is_num(y, -1.0) {
                return self.neg(x);
            }
            if self.is_num(y, 0.0) && self.safe(x) {
                return self.num(0.0);
            }
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Op::Mul(a, b))
    }

    /// `a / b`. `x / 1 -> x`, `x / -1 -> -x` (exact).
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.number(a), self.number(b)) {
            return self.num(x / y);
        }
        if self.is_num(b, 1.0) {
            return a;
        }
        if self.is_num(b, -1.0) {
            return self.neg(a);
        }
        self.intern(Op::Div(a, b))
    }

    /// `a ^ b`. `x^1 -> x` and `x^0 -> 1` (exact for [`pow`]).
    pub fn pow(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.number(a), self.number(b)) {
            return self.num(pow(x, y));
        }
        if self.is_num(b, 1.0) {
            return a;
        }
        if self.is_num(b, 0.0) {
            return self.num(1.0);
        }
        self.intern(Op::Pow(a, b))
    }

    /// `-a`. `--x -> x` (exact).
    pub fn neg(&mut self, a: NodeId) -> NodeId {
        if let Some(x) = self.number(a) {
            return self.num(-x);
        }
        if let Op::Neg(x) = self.op(a) {
            return x;
        }
        self.intern(Op::Neg(a))
    }

    /// A smooth function of one argument.
    pub fn call1(&mut self, f: Fn1, a: NodeId) -> NodeId {
        if let Some(x) = self.number(a) {
            return self.num(eval_fn1(f, x));
        }
        if f == Fn1::Finite0 && self.safe(a) {
            return a;
        }
        self.intern(Op::Call1(f, a))
    }

    /// A smooth function of two arguments.
    pub fn call2(&mut self, f: Fn2, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.number(a), self.number(b)) {
            return self.num(eval_fn2(f, x, y));
        }
        self.intern(Op::Call2(f, a, b))
    }

    /// Registers `g` as a switching function unless it is constant in a run.
    pub fn switch_for(&mut self, g: NodeId) -> Option<u32> {
        if self.nodes[g.index()].flags.constant {
            return None;
        }
        if let Some(&k) = self.switch_of.get(&g) {
            return Some(k);
        }
        let k = self.switches.len() as u32;
        self.origin_taken |= self.current_origin.is_some();
        self.switches.push(Switch {
            g,
            origin: self.current_origin,
        });
        self.switch_of.insert(g, k);
        Some(k)
    }

    /// `sign(a)`, frozen: `modes[k]` with `g = a`.
    pub fn sign(&mut self, a: NodeId) -> NodeId {
        if let Some(x) = self.number(a) {
            return self.num(sign(x));
        }
        let switch = self.switch_for(a);
        self.intern(Op::Sign { arg: a, switch })
    }

    /// `abs(a)`, frozen by the mode of `g = a`.
    pub fn abs(&mut self, a: NodeId) -> NodeId {
        if let Some(x) = self.number(a) {
            return self.num(x.abs());
        }
        let switch = self.switch_for(a);
        self.intern(Op::Abs { arg: a, switch })
    }

    /// `min(a, b)`, frozen by the mode of `g = a - b`.
    pub fn min(&mut self, a: NodeId, b: NodeId) -> NodeId {
        let g = self.sub(a, b);
        self.min_with(a, b, g)
    }

    /// `min(a, b)` with a given switching function (same sign as `a - b`).
    pub fn min_with(&mut self, a: NodeId, b: NodeId, g: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.number(a), self.number(b)) {
            return self.num(x.min(y));
        }
        let switch = self.switch_for(g);
        self.intern(Op::Min { a, b, switch })
    }

    /// `max(a, b)`, frozen by the mode of `g = a - b`.
    pub fn max(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.number(a), self.number(b)) {
            return self.num(x.max(y));
        }
        let g = self.sub(a, b);
        let switch = self.switch_for(g);
        self.intern(Op::Max { a, b, switch })
    }

    /// `a op b` as 1 or 0: frozen by the mode of `g = a - b`.
    pub fn cmp(&mut self, op: CmpOp, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.number(a), self.number(b)) {
            return self.num(truth(op.holds(x, y)));
        }
        let g = self.sub(a, b);
        let switch = self.switch_for(g);
        self.cmp_with(op, a, b, switch)
    }

    /// `a op b` read from a given switch (used by derivatives of min and max).
    pub fn cmp_with(&mut self, op: CmpOp, a: NodeId, b: NodeId, switch: Option<u32>) -> NodeId {
        self.intern(Op::Cmp { op, a, b, switch })
    }

    /// Turns any value into a truth value (1 or 0), frozen when it is not constant.
    pub fn truth_of(&mut self, a: NodeId) -> NodeId {
        match self.op(a) {
            Op::Cmp { .. } | Op::And(..) | Op::Or(..) | Op::Not(_) => a,
            Op::Const(n) => self.num(truth(n.get() != 0.0)),
            _ => {
                let zero = self.num(0.0);
                self.cmp(CmpOp::Ne, a, zero)
            }
        }
    }

    /// `a && b` on truth values.
    pub fn and(&mut self, a: NodeId, b: NodeId) -> NodeId {
        let (a, b) = (self.truth_of(a), self.truth_of(b));
        match (self.number(a), self.number(b)) {
            (Some(x), Some(y)) => self.num(truth(x != 0.0 && y != 0.0)),
            (Some(x), None) | (None, Some(x)) if x == 0.0 => self.num(0.0),
            (Some(_), None) => b,
            (None, Some(_)) => a,
            (None, None) => self.intern(Op::And(a, b)),
        }
    }

    /// `a || b` on truth values.
    pub fn or(&mut self, a: NodeId, b: NodeId) -> NodeId {
        let (a, b) = (self.truth_of(a), self.truth_of(b));
        match (self.number(a), self.number(b)) {
            (Some(x), Some(y)) => self.num(truth(x != 0.0 || y != 0.0)),
            (Some(x), None) | (None, Some(x)) if x != 0.0 => self.num(1.0),
            (Some(_), None) => b,
            (None, Some(_)) => a,
            (None, None) => self.intern(Op::Or(a, b)),
        }
    }

    /// `!a` on a truth value.
    pub fn not(&mut self, a: NodeId) -> NodeId {
        let a = self.truth_of(a);
        if let Some(x) = self.number(a) {
            return self.num(truth(x == 0.0));
        }
        self.intern(Op::Not(a))
    }

    /// `if cond { then } else { otherwise }`, the condition frozen.
    pub fn select(&mut self, cond: NodeId, then: NodeId, otherwise: NodeId) -> NodeId {
        if then == otherwise {
            return then;
        }
        let cond = self.truth_of(cond);
        if let Some(c) = self.number(cond) {
            return if c != 0.0 { then } else { otherwise };
        }
        self.intern(Op::Select {
            cond,
            then,
            otherwise,
        })
    }

    /// `step(t0)`: 1 from `t0` on, frozen by `g = t - t0`.
    pub fn step(&mut self, t0: NodeId) -> NodeId {
        let t = self.time();
        self.cmp(CmpOp::Ge, t, t0)
    }

    /// `ramp(t0) = max(t - t0, 0)`, kink at `g = t - t0`.
    pub fn ramp(&mut self, t0: NodeId) -> NodeId {
        let t = self.time();
        let rise = self.sub(t, t0);
        let zero = self.num(0.0);
        self.max(rise, zero)
    }

    /// `ramp(t0, d) = min(max(t - t0, 0), d) / d` (equal to
    /// `clamp((t - t0)/d, 0, 1)` for `d > 0`), kinks at `t - t0` and
    /// `t - (t0 + d)`.
    pub fn ramp2(&mut self, t0: NodeId, d: NodeId) -> NodeId {
        let up = self.ramp(t0);
        let t = self.time();
        let end = self.add(t0, d);
        let g = self.sub(t, end);
        let top = self.min_with(up, d, g);
        self.div(top, d)
    }

    /// Table `table` (or its derivative of order `order`) at `a`. Not folded
    /// here (the IR holds no data): a constant argument makes a constant
    /// node, which the tape folds.
    pub fn table(&mut self, table: usize, a: NodeId, order: u8) -> NodeId {
        self.intern(Op::Table {
            table: table as u32,
            arg: a,
            order,
        })
    }

    /// The switching function of table `table` at `a`, registered unless
    /// `a` is constant.
    pub fn table_switch(&mut self, table: usize, a: NodeId) -> Option<u32> {
        let g = self.intern(Op::TableSwitch {
            table: table as u32,
            arg: a,
        });
        self.switch_for(g)
    }

    /// The nodes that `roots` depend on (themselves included), as a mask over the arena.
    pub fn needed(&self, roots: impl IntoIterator<Item = NodeId>) -> Vec<bool> {
        let mut mask = vec![false; self.nodes.len()];
        let mut stack: Vec<NodeId> = roots.into_iter().collect();
        while let Some(id) = stack.pop() {
            if mask[id.index()] {
                continue;
            }
            mask[id.index()] = true;
            stack.extend(self.nodes[id.index()].op.args());
        }
        mask
    }

    /// The number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena is empty.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
}

pub use crate::runtime::kernels::truth;

/// Evaluates a function of one argument (shared by folding and the tape).
pub fn eval_fn1(f: Fn1, a: f64) -> f64 {
    match f {
        Fn1::Sqrt => a.sqrt(),
        Fn1::Exp => a.exp(),
        Fn1::Ln => a.ln(),
        Fn1::Log10 => a.log10(),
        Fn1::Sin => a.sin(),
        Fn1::Cos => a.cos(),
        Fn1::Tan => a.tan(),
        Fn1::Atan => a.atan(),
        Fn1::Tanh => a.tanh(),
        Fn1::SignOf => sign(a),
        Fn1::SafeRecip => safe_recip(a),
        Fn1::Finite0 => finite0(a),
    }
}

/// Evaluates a function of two arguments (shared by folding and the tape).
pub fn eval_fn2(f: Fn2, a: f64, b: f64) -> f64 {
    match f {
        Fn2::Atan2 => a.atan2(b),
        Fn2::Ssqrt => ssqrt(a, b),
    }
}
