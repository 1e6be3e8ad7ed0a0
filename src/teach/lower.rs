//! From the compiler's expressions to [`Term`]s: the graph's resolved
//! expressions (laws as written, in terms of the element's own bond
//! variables) and nodes of the equations IR (derived equations, in terms of
//! states, parameters and inputs).
//!
//! The IR is a DAG; a term is a tree, so shared nodes are written out at
//! each use, except nodes that carry a name (a signal of the model), which
//! are written by name and defined once by the caller. The IR's lowered
//! forms of `step`, `ramp` and the guards of the Jacobian (`SafeRecip`,
//! `Finite0`) are written as the functions a student knows.

use super::names;
use super::term::{Symbol, Term};
use crate::causality::loops::junction_setter;
use crate::causality::Causality;
use crate::equations::ir::{CmpOp, Fn1, Fn2, Ir, NodeId, Op};
use crate::graph::{BondGraph, Builtin, Expr, ExprKind};
use crate::syntax::ast::{BinaryOp, PortVariable, UnaryOp};
use std::collections::{HashMap, HashSet};

/// A graph expression as a term: port variables become the bond variables
/// `e3`, `f3` or the states `q_C3`, `p_I`; a junction's variable becomes the
/// variable of the bond that sets it.
pub fn expr(graph: &BondGraph, causality: &Causality, expr: &Expr) -> Term {
    crate::stack::guard(|| expr_here(graph, causality, expr))
}

fn expr_here(graph: &BondGraph, causality: &Causality, expr: &Expr) -> Term {
    let rec = |e: &Expr| self::expr(graph, causality, e);
    match &expr.kind {
        ExprKind::Number(v) => Term::num(*v),
        ExprKind::Param(id) => Term::Sym(names::param(graph, *id)),
        ExprKind::Signal(id) => Term::Sym(names::named(&graph.signals[id.0].name)),
        ExprKind::Time => Term::Sym(names::time()),
        ExprKind::PortVar { node, port, var } => {
            let bond = graph
                .element(*node)
                .and_then(|e| e.ports.get(*port))
                .and_then(|p| p.bond);
            match (var, bond) {
                (PortVariable::Effort | PortVariable::Flow, Some(b)) => {
                    Term::Sym(names::bond(graph, b, *var == PortVariable::Effort))
                }
                _ => Term::Sym(names::state(graph, *node, *port, *var)),
            }
        }
        ExprKind::JunctionVar { node, var } => {
            let bond =
                junction_setter(graph, causality, *node).or(graph.bonds_at(*node).first().copied());
            match bond {
                Some(b) => Term::Sym(names::bond(graph, b, *var != PortVariable::Flow)),
                None => Term::Sym(names::named(&format!(
                    "{}.{}",
                    graph[*node].name,
                    var.letter()
                ))),
            }
        }
        ExprKind::BondVar { bond, var } => {
            Term::Sym(names::bond(graph, *bond, *var != PortVariable::Flow))
        }
        ExprKind::Unary(UnaryOp::Neg, a) => Term::neg(rec(a)),
        ExprKind::Unary(UnaryOp::Not, a) => Term::not(rec(a)),
        ExprKind::Binary(op, a, b) => {
            let (a, b) = (rec(a), rec(b));
            if let Some(c) = CmpOp::of(*op) {
                return Term::cmp(c, a, b);
            }
            match op {
                BinaryOp::Add => Term::add(a, b),
                BinaryOp::Sub => Term::sub(a, b),
                BinaryOp::Mul => Term::mul(a, b),
                BinaryOp::Div => Term::div(a, b),
                BinaryOp::Pow => Term::pow(a, b),
                BinaryOp::And => Term::and(a, b),
                _ => Term::or(a, b),
            }
        }
        ExprKind::Call(f, args) => Term::call(*f, args.iter().map(rec).collect()),
        ExprKind::Table(id, a) => Term::table(graph.tables[id.0].clone(), 0, rec(a)),
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => Term::if_else(rec(cond), rec(then), rec(otherwise)),
    }
}

/// The largest subexpression written out, in nodes of the tree; a larger
/// one is written `...`.
pub const MAX_TERM: usize = 20_000;

/// The symbol written where a term is cut: `...`.
pub fn ellipsis() -> Symbol {
    Symbol {
        text: "...".to_string(),
        latex_base: "\\dots".to_string(),
        latex_sub: None,
    }
}

/// The symbols of the IR's leaves.
#[derive(Debug, Clone, Default)]
pub struct Leaves {
    /// One per `Op::Param` index.
    pub params: Vec<Symbol>,
    /// One per `Op::State` index.
    pub states: Vec<Symbol>,
    /// One per `Op::Tear` index: a symbol, or the rate `dq/dt` of a state.
    pub tears: Vec<Term>,
    /// One per `Op::Table` index (the equations' tables).
    pub tables: Vec<std::sync::Arc<crate::graph::Table>>,
}

impl Drop for IrTerms<'_> {
    fn drop(&mut self) {
        for (_, (t, _)) in self.memo.drain() {
            t.dismantle();
        }
    }
}

/// Whether each node of `ir` is an operand of two nodes or more (or twice
/// of one).
fn shared_nodes(ir: &Ir) -> Vec<bool> {
    let mut parents = vec![0u8; ir.len()];
    for k in 0..ir.len() {
        for arg in ir.op(NodeId(k as u32)).args() {
            parents[arg.index()] = parents[arg.index()].saturating_add(1);
        }
    }
    parents.into_iter().map(|n| n >= 2).collect()
}

/// Turns IR nodes into terms, writing named nodes by name.
#[derive(Debug)]
pub struct IrTerms<'a> {
    ir: &'a Ir,
    leaves: &'a Leaves,
    named: HashMap<NodeId, Symbol>,
    /// The named nodes written by name so far.
    pub used: Vec<NodeId>,
    /// Whether some subexpression was longer than [`MAX_TERM`] and cut.
    pub cut: bool,
    /// `used` as a set.
    used_set: HashSet<NodeId>,
    /// The terms of the nodes that are operands of several nodes, with a
    /// bound on their size. A node of one parent is built at its parent's
    /// build and not stored, so that a long chain of nodes each used once
    /// (a junction's sum of a thousand flows) is never copied.
    memo: HashMap<NodeId, (Term, usize)>,
    /// Whether a node is an operand of several nodes, by node index.
    shared: Vec<bool>,
    /// The sum of the size bounds of the terms handed out (`term`) since
    /// the current `build` began: with the at most two nodes a build adds
    /// itself (no rewrite of `Term`'s constructors adds nodes), a bound on
    /// the size of what it builds.
    handed: usize,
}

impl<'a> IrTerms<'a> {
    /// A printer over `ir`; `named` nodes are written as their symbol
    /// (leaves are always written as themselves).
    pub fn new(ir: &'a Ir, leaves: &'a Leaves, named: Vec<(NodeId, Symbol)>) -> IrTerms<'a> {
        let named = named
            .into_iter()
            .filter(|(id, _)| {
                !matches!(
                    ir.op(*id),
                    Op::Const(_) | Op::Param(_) | Op::State(_) | Op::Time | Op::Tear(_)
                )
            })
            .collect();
        IrTerms {
            ir,
            leaves,
            named,
            used: Vec::new(),
            cut: false,
            used_set: HashSet::new(),
            memo: HashMap::new(),
            shared: shared_nodes(ir),
            handed: 0,
        }
    }

    /// The term of a node, itself written out even if it has a name.
    pub fn root(&mut self, id: NodeId) -> Term {
        self.build(id)
    }

    /// The term of a node as an operand: by name if it has one.
    pub fn term(&mut self, id: NodeId) -> Term {
        crate::stack::guard(|| self.term_here(id))
    }

    fn term_here(&mut self, id: NodeId) -> Term {
        let (t, size) = self.sized_term(id);
        self.handed += size;
        t
    }

    /// The term of a node as an operand and a bound on its size.
    fn sized_term(&mut self, id: NodeId) -> (Term, usize) {
        if let Some(symbol) = self.named.get(&id) {
            if self.used_set.insert(id) {
                self.used.push(id);
            }
            return (Term::Sym(symbol.clone()), 1);
        }
        if let Some((t, size)) = self.memo.get(&id) {
            return (t.clone(), *size);
        }
        let outer = std::mem::replace(&mut self.handed, 0);
        let mut t = self.build(id);
        let mut size = self.handed + 2;
        self.handed = outer;
        if size > MAX_TERM {
            size = t.size();
        }
        if size > MAX_TERM {
            // A DAG written out as a tree can grow exponentially.
            self.cut = true;
            let long = std::mem::replace(&mut t, Term::Sym(ellipsis()));
            // Deep in the recursion already: dropped without more.
            long.dismantle();
            size = 1;
        }
        if self.shared[id.index()] {
            self.memo.insert(id, (t.clone(), size));
        }
        (t, size)
    }

    fn sym(list: &[Symbol], index: u32, fallback: &str) -> Term {
        Term::Sym(
            list.get(index as usize)
                .cloned()
                .unwrap_or_else(|| names::named(&format!("{fallback}{index}"))),
        )
    }

    /// `max(t - t0, 0)`: the IR's `ramp(t0)`; gives `t0`.
    fn ramp_start(&self, id: NodeId) -> Option<NodeId> {
        match self.ir.op(id) {
            Op::Max { a, b, .. } if self.ir.number(b) == Some(0.0) => match self.ir.op(a) {
                Op::Sub(t, t0) if self.ir.op(t) == Op::Time => Some(t0),
                _ => None,
            },
            _ => None,
        }
    }

    fn tear(&self, k: u32) -> Term {
        self.leaves
            .tears
            .get(k as usize)
            .cloned()
            .unwrap_or_else(|| Term::Sym(names::named(&format!("z{k}"))))
    }

    fn build(&mut self, id: NodeId) -> Term {
        let ir = self.ir;
        match ir.op(id) {
            Op::Const(n) => Term::num(n.get()),
            Op::Param(p) => Self::sym(&self.leaves.params, p, "param"),
            Op::State(s) => Self::sym(&self.leaves.states, s, "x"),
            Op::Time => Term::Sym(names::time()),
            Op::Tear(k) => self.tear(k),
            Op::TearSens { tear, state } => {
                let z = self.tear(tear).text();
                let x = Self::sym(&self.leaves.states, state, "x").text();
                Term::Sym(names::named(&format!("d{z}/d{x}")))
            }
            Op::Add(a, b) => Term::add(self.term(a), self.term(b)),
            Op::Sub(a, b) => Term::sub(self.term(a), self.term(b)),
            Op::Mul(a, b) => Term::mul_simple_first(self.term(a), self.term(b)),
            Op::Div(a, b) => {
                // ramp(t0, d) = min(ramp(t0), d)/d.
                if let Op::Min { a: up, b: d, .. } = ir.op(a) {
                    if d == b {
                        if let Some(t0) = self.ramp_start(up) {
                            return Term::call(Builtin::Ramp, vec![self.term(t0), self.term(d)]);
                        }
                    }
                }
                Term::div(self.term(a), self.term(b))
            }
            Op::Pow(a, b) => Term::pow(self.term(a), self.term(b)),
            Op::Neg(a) => Term::neg(self.term(a)),
            Op::Call1(f, a) => {
                let x = self.term(a);
                let builtin = match f {
                    Fn1::Sqrt => Builtin::Sqrt,
                    Fn1::Exp => Builtin::Exp,
                    Fn1::Ln => Builtin::Ln,
                    Fn1::Log10 => Builtin::Log10,
                    Fn1::Sin => Builtin::Sin,
                    Fn1::Cos => Builtin::Cos,
                    Fn1::Tan => Builtin::Tan,
                    Fn1::Atan => Builtin::Atan,
                    Fn1::Tanh => Builtin::Tanh,
                    Fn1::SignOf => Builtin::Sign,
                    Fn1::SafeRecip => return Term::div(Term::num(1.0), x),
                    Fn1::Finite0 => return x,
                };
                Term::call(builtin, vec![x])
            }
            Op::Call2(f, a, b) => {
                let builtin = match f {
                    Fn2::Atan2 => Builtin::Atan2,
                    Fn2::Ssqrt => Builtin::Ssqrt,
                };
                Term::call(builtin, vec![self.term(a), self.term(b)])
            }
            Op::Sign { arg, .. } => Term::call(Builtin::Sign, vec![self.term(arg)]),
            Op::Abs { arg, .. } => Term::call(Builtin::Abs, vec![self.term(arg)]),
            Op::Min { a, b, .. } => Term::call(Builtin::Min, vec![self.term(a), self.term(b)]),
            Op::Max { a, b, .. } => match self.ramp_start(id) {
                Some(t0) => Term::call(Builtin::Ramp, vec![self.term(t0)]),
                None => Term::call(Builtin::Max, vec![self.term(a), self.term(b)]),
            },
            Op::Cmp { op, a, b, .. } => {
                if op == CmpOp::Ge && ir.op(a) == Op::Time {
                    return Term::call(Builtin::Step, vec![self.term(b)]);
                }
                Term::cmp(op, self.term(a), self.term(b))
            }
            Op::And(a, b) => Term::and(self.term(a), self.term(b)),
            Op::Or(a, b) => Term::or(self.term(a), self.term(b)),
            Op::Not(a) => Term::not(self.term(a)),
            Op::Select {
                cond,
                then,
                otherwise,
            } => Term::if_else(self.term(cond), self.term(then), self.term(otherwise)),
            Op::Table { table, arg, order } => match self.leaves.tables.get(table as usize) {
                Some(t) => Term::table(t.clone(), order, self.term(arg)),
                None => Term::Sym(names::named(&format!("table{table}"))),
            },
            // Switching functions are not printed; the breakpoints are the table's.
            Op::TableSwitch { table, arg } => match self.leaves.tables.get(table as usize) {
                Some(t) => Term::table(t.clone(), 0, self.term(arg)),
                None => Term::Sym(names::named(&format!("table{table}"))),
            },
        }
    }
}
