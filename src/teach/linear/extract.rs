//! Linearity decided structurally on the IR: each node is a constant, or
//! a sum of constant coefficients times leaves (states, inputs, loop
//! unknowns), with no constant term and no time; anything else is not
//! linear. The unknown of a loop of one unknown is eliminated on the way.

use crate::equations::ir::{Ir, NodeId, Op};
use crate::equations::Equations;
use crate::graph::{Expr, ExprKind};
use std::collections::HashMap;
use std::rc::Rc;

/// What a linear expression is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(super) enum Leaf {
    State(u32),
    Input(u32),
    Tear(u32),
}

/// `constant + sum of coefs[k].1 * coefs[k].0`, coefficients as IR nodes.
#[derive(Debug, Clone)]
pub(super) struct Lin {
    pub(super) constant: NodeId,
    pub(super) coefs: Vec<(Leaf, NodeId)>,
}

pub(super) struct Extract {
    pub(super) ir: Ir,
    pub(super) first_input: u32,
    /// Whether each node of the original arena depends on an input.
    pub(super) uses_input: Vec<bool>,
    /// Whether each node of the original arena depends on time.
    pub(super) uses_time: Vec<bool>,
    pub(super) memo: HashMap<NodeId, Option<Rc<Lin>>>,
}

impl Extract {
    /// The extraction of linear forms from `ir`, whose parameters from
    /// `first_input` on are the inputs.
    pub(super) fn new(ir: Ir, first_input: usize) -> Extract {
        let n = ir.len();
        let mut uses_input = vec![false; n];
        let mut uses_time = vec![false; n];
        for i in 0..n {
            let op = ir.nodes[i].op;
            uses_input[i] = matches!(op, Op::Param(p) if p as usize >= first_input)
                || op.args().any(|a| uses_input[a.index()]);
            uses_time[i] = op == Op::Time || op.args().any(|a| uses_time[a.index()]);
        }
        Extract {
            ir,
            first_input: first_input as u32,
            uses_input,
            uses_time,
            memo: HashMap::new(),
        }
    }
    fn pure(&self, id: NodeId) -> bool {
        self.ir.node(id).flags.constant && !self.uses_input[id.index()]
    }

    pub(super) fn leaf(&mut self, leaf: Leaf) -> Rc<Lin> {
        let zero = self.ir.num(0.0);
        let one = self.ir.num(1.0);
        Rc::new(Lin {
            constant: zero,
            coefs: vec![(leaf, one)],
        })
    }

    fn combine(&mut self, a: &Lin, b: &Lin, subtract: bool) -> Rc<Lin> {
        let constant = if subtract {
            self.ir.sub(a.constant, b.constant)
        } else {
            self.ir.add(a.constant, b.constant)
        };
        let mut coefs: Vec<(Leaf, NodeId)> = a.coefs.clone();
        for &(leaf, c) in &b.coefs {
            match coefs.iter_mut().find(|(l, _)| *l == leaf) {
                Some((_, existing)) => {
                    *existing = if subtract {
                        self.ir.sub(*existing, c)
                    } else {
                        self.ir.add(*existing, c)
                    }
                }
                None => {
                    let c = if subtract { self.ir.neg(c) } else { c };
                    coefs.push((leaf, c));
                }
            }
        }
        coefs.retain(|&(_, c)| self.ir.number(c) != Some(0.0));
        coefs.sort_by_key(|&(l, _)| l);
        Rc::new(Lin { constant, coefs })
    }

    fn scale(&mut self, a: &Lin, k: NodeId, divide: bool) -> Rc<Lin> {
        let apply = |ir: &mut Ir, c: NodeId| {
            if ir.number(c) == Some(0.0) {
                c
            } else if divide {
                ir.div(c, k)
            } else {
                ir.mul(k, c)
            }
        };
        let constant = apply(&mut self.ir, a.constant);
        let coefs = a
            .coefs
            .iter()
            .map(|&(l, c)| (l, apply(&mut self.ir, c)))
            .collect();
        Rc::new(Lin { constant, coefs })
    }

    /// `lin` with the loop unknowns of `solved` replaced by their solutions.
    pub(super) fn substitute(&mut self, lin: &Lin, solved: &HashMap<u32, Rc<Lin>>) -> Rc<Lin> {
        let zero = self.ir.num(0.0);
        let mut result = Rc::new(Lin {
            constant: lin.constant,
            coefs: Vec::new(),
        });
        for &(leaf, c) in &lin.coefs {
            let term = match leaf {
                Leaf::Tear(k) if solved.contains_key(&k) => {
                    let z = solved[&k].clone();
                    self.scale(&z, c, false)
                }
                _ => Rc::new(Lin {
                    constant: zero,
                    coefs: vec![(leaf, c)],
                }),
            };
            result = self.combine(&result, &term, false);
        }
        result
    }

    /// Solves each loop of one unknown for it, in the loops' order (a loop
    /// uses only the unknowns of earlier ones): `a z + rest = 0` gives
    /// `z = -rest/a`. `None` when a loop has several unknowns.
    pub(super) fn eliminate(&mut self, eq: &Equations) -> Option<HashMap<u32, Rc<Lin>>> {
        let mut solved: HashMap<u32, Rc<Lin>> = HashMap::new();
        for l in &eq.loops {
            let [k] = l.tears[..] else {
                return None;
            };
            let k = k as u32;
            let residual = self.lin(eq.tears[k as usize].residual)?;
            let r = self.substitute(&residual, &solved);
            let a = r.coefs.iter().find(|(leaf, _)| *leaf == Leaf::Tear(k))?.1;
            let solve = |ir: &mut Ir, c: NodeId| {
                let q = ir.div(c, a);
                ir.neg(q)
            };
            let constant = solve(&mut self.ir, r.constant);
            let coefs = r
                .coefs
                .iter()
                .filter(|(leaf, _)| *leaf != Leaf::Tear(k))
                .map(|&(leaf, c)| (leaf, solve(&mut self.ir, c)))
                .collect();
            solved.insert(k, Rc::new(Lin { constant, coefs }));
        }
        Some(solved)
    }

    /// The linear form of a node of the original arena, if it has one.
    pub(super) fn lin(&mut self, id: NodeId) -> Option<Rc<Lin>> {
        if let Some(done) = self.memo.get(&id) {
            return done.clone();
        }
        let result = crate::stack::guard(|| self.compute(id));
        self.memo.insert(id, result.clone());
        result
    }

    fn compute(&mut self, id: NodeId) -> Option<Rc<Lin>> {
        if self.uses_time[id.index()] {
            return None;
        }
        if self.pure(id) {
            return Some(Rc::new(Lin {
                constant: id,
                coefs: Vec::new(),
            }));
        }
        Some(match self.ir.op(id) {
            Op::Param(p) if p >= self.first_input => self.leaf(Leaf::Input(p - self.first_input)),
            Op::State(s) => self.leaf(Leaf::State(s)),
            Op::Tear(k) => self.leaf(Leaf::Tear(k)),
            Op::Add(a, b) | Op::Sub(a, b) => {
                let subtract = matches!(self.ir.op(id), Op::Sub(..));
                let (la, lb) = (self.lin(a)?, self.lin(b)?);
                self.combine(&la, &lb, subtract)
            }
            Op::Neg(a) => {
                let la = self.lin(a)?;
                let zero = Lin {
                    constant: self.ir.num(0.0),
                    coefs: Vec::new(),
                };
                self.combine(&zero, &la, true)
            }
            Op::Mul(a, b) => {
                if self.pure(a) {
                    let lb = self.lin(b)?;
                    self.scale(&lb, a, false)
                } else if self.pure(b) {
                    let la = self.lin(a)?;
                    self.scale(&la, b, false)
                } else {
                    return None;
                }
            }
            Op::Div(a, b) if self.pure(b) => {
                let la = self.lin(a)?;
                self.scale(&la, b, true)
            }
            Op::Call1(crate::equations::ir::Fn1::Finite0, a) => self.lin(a)?,
            _ => return None,
        })
    }
}

/// Whether an expression reads the bond graph (a modulated source's value).
pub(super) fn reads_graph(expr: &Expr) -> bool {
    let mut reads = false;
    expr.walk(&mut |e| {
        reads |= matches!(
            e.kind,
            ExprKind::PortVar { .. }
                | ExprKind::JunctionVar { .. }
                | ExprKind::BondVar { .. }
                | ExprKind::Signal(_)
        )
    });
    reads
}
