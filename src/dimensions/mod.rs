//! The dimension check: every law, bond, junction, parameter and output of
//! a [`BondGraph`] has a dimension, and they agree.
//!
//! [`check`] reads the graph (it never changes it) and returns a side table,
//! [`Dimensions`]: the dimension of every parameter, signal, output and bond
//! variable. Unknown dimensions (a parameter without a unit, the effort and
//! flow of a bond, a number standing for a whole quantity) are solved from
//! the rules, a linear system over exponent vectors (`linear.rs`):
//!
//! - the two sides of a law agree; `+`, `-`, comparisons, `min`, `max` and
//!   the branches of `if` join values of one dimension; `sqrt` halves a
//!   dimension; `exp`, `ln`, `sin`, `tanh`... take dimensionless arguments;
//!   a number written beside a quantity there takes its dimension (in SI
//!   units), a number that is a factor is dimensionless, `0` fits anything;
//! - all bonds on a junction share their effort's and their flow's
//!   dimensions, and every bond's `e*f` is a power (unless its written
//!   units say otherwise: a pseudo bond graph); a TF or GY modulus has the
//!   dimension its two bonds require; a C's `q` is the integral of its
//!   flow, an I's `p` of its effort;
//! - a value with a unit has that unit's dimension.
//!
//! Each rule that cannot hold is reported where it fails (`report/`),
//! with both dimensions, once the rules before it (in a fixed order: the
//! written units, the bonds, the parameters, the signals, the elements,
//! the outputs) are taken as true. What no rule determines is
//! dimensionless. The pass is linear in the size of the model.

mod bonds;
mod linear;
mod report;
mod rules;
mod solve;

use crate::diagnostics::Sink;
use crate::graph::BondGraph;
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::PortVariable;
use crate::units::Dim;

/// A dimension found by the check, and whether the model determines it or
/// it was taken as dimensionless because nothing did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Found {
    /// The dimension.
    pub dim: Dim,
    /// `false` when no unit and no rule fixed it.
    pub determined: bool,
}

/// The dimensions of a model's quantities, indexed like the graph
/// (`params[ParamId.0]`, [`Dimensions::bond`] by `EdgeIndex`).
///
/// A model has few distinct dimensions and many bonds: each bond holds two
/// `u32` indices into one table of the distinct ones (a [`Found`] is 120
/// bytes), so the table costs 8 bytes a bond, not 240.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Dimensions {
    /// Of each parameter.
    pub params: Vec<Found>,
    /// Of each signal (`let`, `input`, `table`).
    pub signals: Vec<Found>,
    /// Of each output.
    pub outputs: Vec<Found>,
    /// The effort's and the flow's index into `distinct`, of each bond.
    bonds: Box<[[u32; 2]]>,
    /// The distinct dimensions of the bonds, each once.
    distinct: Vec<Found>,
    /// Bonds whose `e*f` is not a power (their written units say so).
    pub pseudo: Vec<bool>,
}

impl Dimensions {
    /// The table of `params`, `signals`, `outputs`, the effort and flow of
    /// each bond in bond order, and `pseudo`.
    pub fn new(
        params: Vec<Found>,
        signals: Vec<Found>,
        outputs: Vec<Found>,
        bonds: impl IntoIterator<Item = (Found, Found)>,
        pseudo: Vec<bool>,
    ) -> Dimensions {
        let mut distinct: Vec<Found> = Vec::new();
        let mut index = foldhash::HashMap::default();
        // Neighbouring bonds mostly have the dimensions of the one before.
        let mut last: Option<(Found, u32)> = None;
        let mut id = |found: Found| match last {
            Some((seen, k)) if seen == found => k,
            _ => {
                let k = *index.entry(found).or_insert_with(|| {
                    distinct.push(found);
                    distinct.len() as u32 - 1
                });
                last = Some((found, k));
                k
            }
        };
        let bonds = bonds.into_iter().map(|(e, f)| [id(e), id(f)]).collect();
        Dimensions {
            params,
            signals,
            outputs,
            bonds,
            distinct,
            pseudo,
        }
    }

    /// The dimensions of the effort and the flow of a bond.
    pub fn bond(&self, bond: EdgeIndex) -> Option<(Found, Found)> {
        let [e, f] = *self.bonds.get(bond.index())?;
        Some((self.distinct[e as usize], self.distinct[f as usize]))
    }

    /// The dimensions of the effort and the flow of every bond, in bond order.
    pub fn bonds(&self) -> impl Iterator<Item = (Found, Found)> + '_ {
        self.bonds
            .iter()
            .map(|&[e, f]| (self.distinct[e as usize], self.distinct[f as usize]))
    }

    /// The dimension of a port variable of the bond `bond`: `e`, `f`, or
    /// the integrals `q` (of the flow) and `p` (of the effort). This is the
    /// scale hook for per-state tolerances: a state's dimension is
    /// `dimensions.of_bond(bond, var)` for the state's variable.
    pub fn of_bond(&self, bond: EdgeIndex, var: PortVariable) -> Option<Found> {
        let (effort, flow) = self.bond(bond)?;
        let integral = |x: Found| Found {
            dim: x.dim.mul(&Dim::TIME).unwrap_or(x.dim),
            determined: x.determined,
        };
        Some(match var {
            PortVariable::Effort => effort,
            PortVariable::Flow => flow,
            PortVariable::Displacement => integral(flow),
            PortVariable::Momentum => integral(effort),
        })
    }

    /// The dimension of a port variable of an element's port.
    pub fn of_port(
        &self,
        graph: &BondGraph,
        node: NodeIndex,
        port: usize,
        var: PortVariable,
    ) -> Option<Found> {
        let bond = graph.element(node)?.ports.get(port)?.bond?;
        self.of_bond(bond, var)
    }
}

/// Checks the dimensions of a graph built without errors; reports every
/// rule that fails into `sink`.
///
/// A model that writes no unit on a parameter, a signal or a bond is taken
/// as written in SI and is not checked: its numbers may stand for
/// quantities of any dimension, so no rule could be told to fail (units on
/// its outputs still choose how they are shown). Every dimension is then
/// undetermined.
pub fn check(graph: &BondGraph, sink: &mut Sink) -> Dimensions {
    let book = UnitBook::of(graph);
    if !book.any {
        let none = Found {
            dim: Dim::NONE,
            determined: false,
        };
        return Dimensions::new(
            vec![none; graph.params.len()],
            vec![none; graph.signals.len()],
            vec![none; graph.outputs.len()],
            std::iter::repeat_n((none, none), graph.bond_count()),
            vec![false; graph.bond_count()],
        );
    }
    solve::solve(rules::Rules::of(graph), &book, sink)
}

pub use report::UnitBook;
