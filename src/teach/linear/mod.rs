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
//!
//! `mod.rs` holds the state-space types and their making (`state_space`,
//! the numbers, the symbols); `extract.rs` the structural extraction of
//! coefficients from the IR; `form.rs` the inputs, the linear form of the
//! equations and the check `bgc sim --solver exact` makes (`check_lti`).

use super::algebra::Algebra;
use super::lower::{IrTerms, Leaves};
use super::term::{Symbol, Term};
use crate::causality::Causality;
use crate::equations::ir::{Ir, NodeId};
use crate::equations::Equations;
use crate::graph::BondGraph;
use crate::runtime::solver::OdeSystem;
use crate::syntax::Span;
use std::rc::Rc;

mod extract;
mod form;

use extract::{Leaf, Lin};
pub use form::check_lti;
use form::{linear_form, Form};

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
