//! The linear state-space form `x' = A x + B u`, `y = C x + D u` of a model
//! whose state equations are linear in the states and the inputs.
//!
//! The inputs `u` are the values of the sources whose value does not depend
//! on the graph (`Se`, `Sf`, and `MSe`/`MSf` driven by time only). To see
//! them in the equations, [`state_space`] derives the equations once more
//! from a copy of the graph in which each such value is replaced by a new
//! parameter (the causality does not change, since it depends on the kinds
//! of the elements only). Linearity is decided structurally on the IR: every
//! state derivative (and every residual of a loop) must be a sum of
//! constant coefficients times states, inputs or loop unknowns, without a
//! constant term and without time. The coefficients are extracted as IR
//! nodes and printed symbolically, after the unknown of each loop of one
//! unknown is eliminated (`a z + rest = 0`, so `z = -rest/a`); the numbers come
//! from the compiled model (exact for a linear model: its Jacobian, and its
//! right-hand side and outputs at unit inputs).

use super::algebra::Algebra;
use super::lower::{self, IrTerms, Leaves};
use super::names;
use super::term::{Symbol, Term};
use crate::causality::Causality;
use crate::diagnostics::Sink;
use crate::equations::ir::{Ir, NodeId, Op};
use crate::equations::{derive, Equations};
use crate::graph::{BondGraph, ElementLaw, Expr, ExprKind, NodeKind, Param, ParamId};
use crate::graph::{EdgeIndex, NodeIndex};
use crate::runtime::solver::OdeSystem;
use crate::syntax::ast::PortVariable;
use crate::syntax::Span;
use std::collections::HashMap;
use std::rc::Rc;

/// The largest model whose matrices are worked out (they are dense).
pub const MAX_STATES: usize = 40;

/// One input: the value of a source.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// `u1`, `u2`, ...
    pub symbol: Symbol,
    /// `Se supply`.
    pub source: String,
    /// The bond variable it sets: `e1`.
    pub variable: Symbol,
    /// Its value as written: `V*step(t_on)`.
    pub value: Term,
}

/// The matrices with their entries as expressions of the parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Symbolic {
    /// `A`, by rows, the shape of [`StateSpace::a`].
    pub a: Vec<Vec<Term>>,
    /// `B`, by rows, the shape of [`StateSpace::b`].
    pub b: Vec<Vec<Term>>,
    /// `C`, by rows, the shape of [`StateSpace::c`].
    pub c: Vec<Vec<Term>>,
    /// `D`, by rows, the shape of [`StateSpace::d`].
    pub d: Vec<Vec<Term>>,
}

/// `x' = A x + B u`, `y = C x + D u`, matrices stored by rows.
///
/// Invariants: `a` is `n x n`, `b` is `n x m`, `c` is `p x n`, `d` is `p x m`
/// with `n = states.len()`, `m = inputs.len()`, `p = outputs.len()`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// `x`: the states, in the state order of the equations.
    pub states: Vec<Symbol>,
    /// `u`: the sources' values.
    pub inputs: Vec<Input>,
    /// The model's outputs that are linear, in declaration order.
    pub outputs: Vec<Symbol>,
    /// The outputs left out of `y` because they are not linear.
    pub left_out: Vec<String>,
    /// `A`, `n x n`, with the parameters' values.
    pub a: Vec<Vec<f64>>,
    /// `B`, `n x m`.
    pub b: Vec<Vec<f64>>,
    /// `C`, `p x n`.
    pub c: Vec<Vec<f64>>,
    /// `D`, `p x m`.
    pub d: Vec<Vec<f64>>,
    /// `None` when a loop of several unknowns is involved (they would have
    /// to be solved for by hand).
    pub symbolic: Option<Symbolic>,
}

/// What a linear expression is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
enum Leaf {
    State(u32),
    Input(u32),
    Tear(u32),
}

/// `constant + sum of coefs[k].1 * coefs[k].0`, coefficients as IR nodes.
#[derive(Debug, Clone)]
struct Lin {
    constant: NodeId,
    coefs: Vec<(Leaf, NodeId)>,
}

struct Extract {
    ir: Ir,
    first_input: u32,
    /// Whether each node of the original arena depends on an input.
    uses_input: Vec<bool>,
    /// Whether each node of the original arena depends on time.
    uses_time: Vec<bool>,
    memo: HashMap<NodeId, Option<Rc<Lin>>>,
}

impl Extract {
    /// The extraction of linear forms from `ir`, whose parameters from
    /// `first_input` on are the inputs.
    fn new(ir: Ir, first_input: usize) -> Extract {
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

    fn leaf(&mut self, leaf: Leaf) -> Rc<Lin> {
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
    fn substitute(&mut self, lin: &Lin, solved: &HashMap<u32, Rc<Lin>>) -> Rc<Lin> {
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
    fn eliminate(&mut self, eq: &Equations) -> Option<HashMap<u32, Rc<Lin>>> {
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
    fn lin(&mut self, id: NodeId) -> Option<Rc<Lin>> {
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
fn reads_graph(expr: &Expr) -> bool {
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

/// Why a model has no linear time-invariant form: what is not linear, and
/// the source text it comes from, when one can be named.
#[derive(Debug, Clone, PartialEq)]
pub struct NotLinear {
    /// What is not linear, as a phrase: `the model has no states`.
    pub why: String,
    /// The source text it comes from, when one can be named.
    pub span: Option<Span>,
}

impl NotLinear {
    fn new(why: String, span: Option<Span>) -> Self {
        NotLinear { why, span }
    }
}

impl std::fmt::Display for NotLinear {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.why)
    }
}

/// The sources whose value is an input: `(node, element, law variable,
/// value, bond)` for every `Se`, `Sf` and unmodulated `MSe`/`MSf` whose
/// value reads nothing of the graph.
fn input_sources(
    graph: &BondGraph,
) -> Vec<(
    NodeIndex,
    &crate::graph::Element,
    PortVariable,
    &Expr,
    EdgeIndex,
)> {
    let mut sources = Vec::new();
    for node in graph.nodes() {
        let NodeKind::Element(element) = &graph[node].kind else {
            continue;
        };
        let ElementLaw::Source { var, value } = &element.law else {
            continue;
        };
        if reads_graph(value) {
            continue;
        }
        let Some(bond) = element.ports.first().and_then(|p| p.bond) else {
            continue;
        };
        sources.push((node, element, *var, value, bond));
    }
    sources
}

/// The linear form of the equations: every state derivative (and loop
/// residual) as constant coefficients times states, inputs and loop
/// unknowns, the outputs that are linear, and what is needed to print or
/// evaluate them.
struct Form {
    copy: BondGraph,
    eq: Equations,
    first_input: usize,
    inputs: Vec<Input>,
    ex: Extract,
    rows: Vec<Rc<Lin>>,
    out_rows: Vec<(usize, Rc<Lin>)>,
    outputs: Vec<Symbol>,
    left_out: Vec<String>,
}

/// The linear form, or what is not linear.
fn linear_form(
    graph: &BondGraph,
    causality: &Causality,
    state_symbols: &[Symbol],
) -> Result<Form, NotLinear> {
    if state_symbols.is_empty() {
        return Err(NotLinear::new("the model has no states".to_string(), None));
    }
    let first_input = graph.params.len();
    let (copy, inputs) = with_inputs(graph, causality);
    let mut sink = Sink::new();
    let dimensions = crate::dimensions::check(&copy, &mut Sink::new());
    let eq = derive(&copy, causality, &dimensions, &mut sink);
    if sink.has_errors() {
        return Err(NotLinear::new(
            "the equations could not be derived".to_string(),
            None,
        ));
    }
    let mut ex = Extract::new(eq.ir.clone(), first_input);
    let rows = state_rows(&mut ex, &eq, state_symbols)?;
    let mut out_rows = Vec::new();
    let mut outputs = Vec::new();
    let mut left_out = Vec::new();
    for (k, o) in eq.outputs.iter().enumerate() {
        match ex.lin(o.value) {
            Some(lin) if ex.ir.number(lin.constant) == Some(0.0) => {
                out_rows.push((k, lin));
                outputs.push(names::named(&o.name));
            }
            _ => left_out.push(o.name.clone()),
        }
    }
    Ok(Form {
        copy,
        eq,
        first_input,
        inputs,
        ex,
        rows,
        out_rows,
        outputs,
        left_out,
    })
}

/// A copy of the graph whose sources take their values from new
/// parameters, one input each (numbered after the model's parameters),
/// and those inputs.
fn with_inputs(graph: &BondGraph, causality: &Causality) -> (BondGraph, Vec<Input>) {
    let mut copy = graph.clone();
    let mut inputs = Vec::new();
    for (node, element, var, value, bond) in input_sources(graph) {
        let k = inputs.len();
        let id = ParamId(copy.params.len());
        copy.params.push(Param {
            name: names::input(k).text,
            span: value.span,
            value: Expr {
                kind: ExprKind::Number(0.0),
                span: value.span,
            },
            unit: None,
            declared: None,
            description: None,
        });
        copy.param_order.push(id);
        if let NodeKind::Element(e) = &mut copy[node].kind {
            e.law = ElementLaw::Source {
                var,
                value: Expr {
                    kind: ExprKind::Param(id),
                    span: value.span,
                },
            };
        }
        inputs.push(Input {
            symbol: names::input(k),
            source: format!("{} {}", element.kind.keyword(), graph[node].name),
            variable: names::bond(graph, bond, var == PortVariable::Effort),
            value: lower::expr(graph, causality, value),
        });
    }
    (copy, inputs)
}

/// The rows of the state derivatives, linear in the states and inputs with
/// no constant term, with every loop equation linear too; or what is not.
fn state_rows(
    ex: &mut Extract,
    eq: &Equations,
    state_symbols: &[Symbol],
) -> Result<Vec<Rc<Lin>>, NotLinear> {
    let state = |i: usize| {
        state_symbols
            .get(i)
            .map_or("?".to_string(), |s| s.text_dot())
    };
    let at_state = |i: usize| eq.states.get(i).map(|s| s.span);
    let mut rows = Vec::new();
    for (i, &d) in eq.derivatives.iter().enumerate() {
        let lin = ex.lin(d).ok_or_else(|| {
            NotLinear::new(
                format!("`{}` is not linear in the states and inputs", state(i)),
                at_state(i),
            )
        })?;
        rows.push(lin);
    }
    for tear in &eq.tears {
        match ex.lin(tear.residual) {
            None => {
                return Err(NotLinear::new(
                    format!("the loop equation of `{}` is not linear", tear.name),
                    Some(tear.span),
                ))
            }
            Some(lin) if ex.ir.number(lin.constant) != Some(0.0) => {
                return Err(NotLinear::new(
                    format!(
                        "the loop equation of `{}` has a constant term: the equations are affine, not linear",
                        tear.name
                    ),
                    Some(tear.span),
                ))
            }
            Some(_) => {}
        }
    }
    for (i, lin) in rows.iter().enumerate() {
        if ex.ir.number(lin.constant) != Some(0.0) {
            return Err(NotLinear::new(
                format!(
                    "`{}` has a constant term: the equations are affine, not linear",
                    state(i)
                ),
                at_state(i),
            ));
        }
    }
    Ok(rows)
}

/// Whether a model is linear time-invariant with inputs that are constant
/// between times known in advance (steps, `if` on `t` against a constant),
/// as `bgc sim --solver exact` needs: `Ok`, or what is not.
pub fn check_lti(
    graph: &BondGraph,
    causality: &Causality,
    equations: &Equations,
) -> Result<(), NotLinear> {
    if let Some(stop) = graph.stops.first() {
        return Err(NotLinear::new(
            "the exact solver runs to `t_end` and does not stop at a `stop when` condition"
                .to_string(),
            Some(stop.span),
        ));
    }
    let states = super::derivation::state_symbols(graph, equations);
    linear_form(graph, causality, &states)?;
    for (node, element, _, value, _) in input_sources(graph) {
        if !piecewise_constant(value) {
            return Err(NotLinear::new(
                format!(
                    "the value of `{} {}` is not constant between known times (only constants, `step(t0)` and `if` on `t` against a constant are)",
                    element.kind.keyword(),
                    graph[node].name
                ),
                Some(value.span),
            ));
        }
    }
    Ok(())
}

/// Whether an expression of time is constant between times known in
/// advance: it uses `t` only in `step(c)` and in comparisons of `t` with a
/// constant, which are the switching functions of time events.
fn piecewise_constant(expr: &Expr) -> bool {
    use crate::graph::expr::Builtin;
    use crate::syntax::ast::BinaryOp;
    let compares_time = |a: &Expr, b: &Expr| {
        (matches!(a.kind, ExprKind::Time) && b.is_constant())
            || (matches!(b.kind, ExprKind::Time) && a.is_constant())
    };
    match &expr.kind {
        ExprKind::Number(_) | ExprKind::Param(_) => true,
        ExprKind::Call(Builtin::Step, args) => args.iter().all(Expr::is_constant),
        ExprKind::Call(Builtin::Ramp, _) => false,
        ExprKind::Call(_, args) => args.iter().all(piecewise_constant),
        ExprKind::Unary(_, a) => piecewise_constant(a),
        ExprKind::Binary(
            BinaryOp::Lt | BinaryOp::Le | BinaryOp::Gt | BinaryOp::Ge | BinaryOp::Eq | BinaryOp::Ne,
            a,
            b,
        ) => compares_time(a, b) || (a.is_constant() && b.is_constant()),
        ExprKind::Binary(_, a, b) => piecewise_constant(a) && piecewise_constant(b),
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => piecewise_constant(cond) && piecewise_constant(then) && piecewise_constant(otherwise),
        _ => false,
    }
}

/// The state-space form, or why the model is not linear.
pub fn state_space(
    graph: &BondGraph,
    causality: &Causality,
    state_symbols: &[Symbol],
    param_symbols: &[Symbol],
) -> Result<StateSpace, String> {
    if state_symbols.len() > MAX_STATES {
        return Err(format!(
            "the model has {} states, more than the {MAX_STATES} for which they are worked out",
            state_symbols.len()
        ));
    }
    let Form {
        copy,
        eq,
        first_input,
        inputs,
        mut ex,
        mut rows,
        mut out_rows,
        outputs,
        left_out,
    } = linear_form(graph, causality, state_symbols).map_err(|e| e.why)?;
    let m = inputs.len();
    // Loops of one unknown are eliminated for the symbolic matrices.
    if let Some(solved) = ex.eliminate(&eq) {
        for lin in rows.iter_mut() {
            *lin = ex.substitute(lin, &solved);
        }
        for (_, lin) in out_rows.iter_mut() {
            *lin = ex.substitute(lin, &solved);
        }
    }
    let uses_tears = rows.iter().chain(out_rows.iter().map(|(_, l)| l)).any(|l| {
        l.coefs
            .iter()
            .any(|(leaf, _)| matches!(leaf, Leaf::Tear(_)))
    });
    let [a, b, c, d] = numbers(&copy, &eq, first_input, m, &out_rows)?;
    let symbolic = (!uses_tears).then(|| {
        let mut leaves = Leaves {
            params: param_symbols.to_vec(),
            states: state_symbols.to_vec(),
            tears: Vec::new(),
            tables: eq.tables.clone(),
        };
        leaves
            .params
            .extend(inputs.iter().map(|i| i.symbol.clone()));
        symbolic(&ex.ir, &leaves, &rows, &out_rows, m)
    });
    Ok(StateSpace {
        states: state_symbols.to_vec(),
        inputs,
        outputs,
        left_out,
        a,
        b,
        c,
        d,
        symbolic,
    })
}

/// The matrices A, B, C, D in numbers, from the compiled model: the
/// Jacobian at the zero state, the outputs of each unit state, and each
/// unit input (`first_input + j` the parameter of input `j`).
fn numbers(
    copy: &BondGraph,
    eq: &Equations,
    first_input: usize,
    m: usize,
    out_rows: &[(usize, Rc<Lin>)],
) -> Result<[Vec<Vec<f64>>; 4], String> {
    let n = eq.n_states();
    let mut values = copy
        .param_values(&[])
        .map_err(|_| "the parameters cannot be evaluated".to_string())?;
    let compile = |values: &[f64]| {
        eq.compile(values)
            .map_err(|e| format!("the model cannot be compiled: {:?}", e))
    };
    let zeros = vec![0.0; n];
    let mut model = compile(&values)?;
    let modes = model.true_modes(0.0, &zeros);
    let mut jac = vec![0.0; n * n];
    model.jacobian(0.0, &zeros, &modes, &mut jac);
    let a: Vec<Vec<f64>> = (0..n).map(|i| jac[i * n..(i + 1) * n].to_vec()).collect();
    let p_all = eq.outputs.len();
    let mut c = vec![vec![0.0; n]; out_rows.len()];
    let mut y = vec![0.0; p_all];
    for j in 0..n {
        let mut x = zeros.clone();
        x[j] = 1.0;
        model.outputs(0.0, &x, &mut y);
        for (r, (k, _)) in out_rows.iter().enumerate() {
            c[r][j] = y[*k];
        }
    }
    let mut b = vec![vec![0.0; m]; n];
    let mut d = vec![vec![0.0; m]; out_rows.len()];
    for j in 0..m {
        values[first_input + j] = 1.0;
        let mut model = compile(&values)?;
        values[first_input + j] = 0.0;
        let modes = model.true_modes(0.0, &zeros);
        let mut dx = vec![0.0; n];
        model.rhs(0.0, &zeros, &modes, &mut dx);
        for i in 0..n {
            b[i][j] = dx[i];
        }
        model.outputs(0.0, &zeros, &mut y);
        for (r, (k, _)) in out_rows.iter().enumerate() {
            d[r][j] = y[*k];
        }
    }
    Ok([a, b, c, d])
}

/// The matrices A, B, C, D in symbols, each entry simplified (common
/// denominators, cancelled factors) or as derived when it will not simplify.
fn symbolic(
    ir: &Ir,
    leaves: &Leaves,
    rows: &[Rc<Lin>],
    out_rows: &[(usize, Rc<Lin>)],
    m: usize,
) -> Symbolic {
    let n = rows.len();
    let mut terms = IrTerms::new(ir, leaves, Vec::new());
    let mut algebra = Algebra::new(ir);
    let mut entry = |c: NodeId| match algebra.ratio(c) {
        Some(r) => r.term(&mut |a| terms.term(a.node)),
        None => terms.root(c),
    };
    let mut matrix = |lins: &[&Lin], cols: usize, leaf: fn(u32) -> Leaf| -> Vec<Vec<Term>> {
        lins.iter()
            .map(|lin| {
                (0..cols)
                    .map(|j| {
                        lin.coefs
                            .iter()
                            .find(|(l, _)| *l == leaf(j as u32))
                            .map_or(Term::num(0.0), |&(_, c)| entry(c))
                    })
                    .collect()
            })
            .collect()
    };
    let state_rows: Vec<&Lin> = rows.iter().map(|l| &**l).collect();
    let output_rows: Vec<&Lin> = out_rows.iter().map(|(_, l)| &**l).collect();
    Symbolic {
        a: matrix(&state_rows, n, Leaf::State),
        b: matrix(&state_rows, m, Leaf::Input),
        c: matrix(&output_rows, n, Leaf::State),
        d: matrix(&output_rows, m, Leaf::Input),
    }
}
