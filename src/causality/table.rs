//! The [`Causality`] side table and its parts: the stroke of every bond,
//! the storage ports, the laws used inverted or fixed, the steps of the
//! procedure as it is told, and the lookups the later stages use. This
//! module only holds the result; [`super::assign`] computes it.

use super::invert::{self, Inverse};
use super::{AlgebraicLoop, Cost, StrokeGrade};
use crate::graph::BondGraph;
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{PortVariable, StrokeEnd};

/// The result of causality assignment, beside the graph it describes.
///
/// Invariants: `strokes` has one entry per bond of the graph, indexed by
/// `EdgeIndex::index()`, and every entry is `Some` (a conflict still leaves
/// a stroke, the one the procedure placed, with the conflict reported);
/// `storage` has one entry per port of every C and I, sorted by node and
/// port; `inverted` is sorted by node and port.
#[derive(Debug, Clone)]
pub struct Causality {
    /// For each bond, the end that receives the effort (the stroke end).
    pub strokes: Vec<Option<StrokeEnd>>,
    /// For each bond, the step of `steps` that placed its stroke.
    pub placed_by: Vec<Option<usize>>,
    /// The causality of every storage port.
    pub storage: Vec<StoragePort>,
    /// The assignment as numbered steps, for teaching and for explanations.
    pub steps: Vec<Step>,
    /// Algebraic loops that remain.
    pub loops: Vec<AlgebraicLoop>,
    /// The laws used in the causal form they are not written in: a resistor
    /// law solved for its input, a nonlinear storage law in derivative
    /// causality solved for its energy variable (or, in rate form, for the
    /// variable its rate does not give).
    pub inverted: Vec<InvertedLaw>,
    /// The resistor laws used as written on an algebraic loop that the
    /// equations solve through their closed-form inverse, with the law's
    /// output as the loop's unknown: the written form is undefined for some
    /// inputs and the inverse is not (see `laws::total_forms_on_loops`). Sorted by
    /// node and port; `solve_for` is the variable the inverse gives.
    pub through_inverse: Vec<InvertedLaw>,
    /// What the search did.
    pub search: SearchSummary,
    /// How the strokes written in the model compare with the assignment.
    pub grade: StrokeGrade,
    /// The ports whose law fixes their causality (it cannot be used the
    /// other way), sorted by node and port.
    pub fixed: Vec<FixedLaw>,
    /// For each node, the bond that sets its common variable when it is a
    /// junction (the first one if a conflict left several); empty until
    /// the strokes are final.
    pub setters: Vec<Option<EdgeIndex>>,
}

/// A law used in the other causal form, and how it is solved.
#[derive(Debug, Clone, PartialEq)]
pub struct InvertedLaw {
    /// The element whose law it is.
    pub node: NodeIndex,
    /// The port of the element, by index (0 for a one-port).
    pub port: usize,
    /// The variable the law is solved for: `e` or `f` of a resistor, `q` or
    /// `p` of a storage law, `f` (C) or `e` (I) of a rate law.
    pub solve_for: PortVariable,
    /// How it is solved: in closed form or by Newton iteration.
    pub inverse: Inverse,
}

/// A port whose law bgc cannot use in the other causal form.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedLaw {
    /// The element whose law it is.
    pub node: NodeIndex,
    /// The port of the element, by index (0 for a one-port).
    pub port: usize,
    /// Whether its law makes it receive the effort.
    pub receives: bool,
    /// Why: `it has no unique inverse for `e` ...`.
    pub reason: String,
}

/// What the search for the best assignment did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SearchSummary {
    /// The cost of the assignment kept, when one is valid.
    pub cost: Option<Cost>,
    /// Complete assignments evaluated (1 when the procedure's first one was the best).
    pub evaluated: u64,
    /// Whether the search finished (it has a work limit).
    pub complete: bool,
}

/// The causality of one port of a C or I.
#[derive(Debug, Clone, PartialEq)]
pub struct StoragePort {
    /// The C or I.
    pub node: NodeIndex,
    /// The port of the element, by index (0 for a one-port).
    pub port: usize,
    /// Integral causality: the port carries a state.
    pub integral: bool,
    /// The state variable when integral: `q` or `e` (rate form) for a C,
    /// `p` or `f` (rate form) for an I.
    pub state: Option<PortVariable>,
}

/// Why a step placed strokes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// A source of effort or flow fixes its bond.
    Source,
    /// A port whose law is written in one causal form: it fixes its bond
    /// when the law cannot be inverted, else it prefers that form.
    FixedPort,
    /// A storage port takes its preferred integral causality.
    IntegralStorage,
    /// A resistor port with free causality is given one arbitrarily.
    FreeResistor,
    /// A bond left over by all the rules above is given a stroke arbitrarily.
    Arbitrary,
    /// A junction, TF or GY forces strokes on its other bonds.
    Propagation,
}

/// Why a step took the stroke the procedure does not prefer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Undone {
    /// Every assignment keeping the preferred stroke runs into a conflict,
    /// the first one at this node.
    Conflict(NodeIndex),
    /// Every valid assignment keeping it leaves a flow or an effort undetermined.
    Singular,
    /// The best assignment keeping it costs this much (more than the one kept).
    Costlier {
        /// The cost of the best assignment that keeps the preferred stroke.
        preferred: Cost,
    },
    /// No assignment keeping it does better than the one kept.
    NotBetter,
}

/// One step of the procedure.
#[derive(Debug, Clone)]
pub struct Step {
    /// Why the step placed its strokes.
    pub rule: Rule,
    /// The element that started the step, or the node that propagated.
    pub node: NodeIndex,
    /// The bond whose stroke triggered a propagation step.
    pub trigger: Option<EdgeIndex>,
    /// The bonds this step gave strokes to.
    pub bonds: StepBonds,
    /// The step this one follows from (for propagation), so that chains can be traced.
    pub parent: Option<usize>,
    /// The first step of its chain (itself for a step with no parent).
    pub origin: usize,
    /// How many steps precede it in its chain.
    pub depth: usize,
    /// Whether this step ran into a conflict.
    pub conflict: bool,
    /// For a step that took the other stroke than its rule prefers: why
    /// the preferred one was undone.
    pub undone: Option<Undone>,
}

/// The bonds of a [`Step`], read as a slice: up to two are held in place
/// (most steps place one or two strokes), more on the heap. It takes the
/// 24 bytes of a `Vec` and, for two bonds or fewer, no allocation.
#[derive(Clone)]
pub enum StepBonds {
    /// Up to two bonds: the count, then the bonds.
    Inline(u8, [EdgeIndex; 2]),
    /// Three bonds or more.
    Heap(Vec<EdgeIndex>),
}

impl Default for StepBonds {
    fn default() -> StepBonds {
        StepBonds::Inline(0, [EdgeIndex::end(); 2])
    }
}

impl StepBonds {
    /// Appends a bond.
    pub fn push(&mut self, bond: EdgeIndex) {
        match self {
            StepBonds::Inline(n, bonds) if usize::from(*n) < bonds.len() => {
                bonds[usize::from(*n)] = bond;
                *n += 1;
            }
            StepBonds::Inline(_, bonds) => {
                let mut heap = bonds.to_vec();
                heap.push(bond);
                *self = StepBonds::Heap(heap);
            }
            StepBonds::Heap(heap) => heap.push(bond),
        }
    }
}

impl std::ops::Deref for StepBonds {
    type Target = [EdgeIndex];
    fn deref(&self) -> &[EdgeIndex] {
        match self {
            StepBonds::Inline(n, bonds) => &bonds[..usize::from(*n)],
            StepBonds::Heap(heap) => heap,
        }
    }
}

impl<'a> IntoIterator for &'a StepBonds {
    type Item = &'a EdgeIndex;
    type IntoIter = std::slice::Iter<'a, EdgeIndex>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// As the list of bonds it holds.
impl std::fmt::Debug for StepBonds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl Causality {
    /// Whether the node at `node`'s end of `bond` receives the effort.
    pub fn effort_in(&self, graph: &BondGraph, node: NodeIndex, bond: EdgeIndex) -> bool {
        let (tail, _) = graph.ends(bond);
        match self.strokes[bond.index()] {
            Some(StrokeEnd::Tail) => tail == node,
            Some(StrokeEnd::Head) => tail != node,
            None => false,
        }
    }

    /// The storage entry of a port, if the port is a C or I port.
    pub fn storage_port(&self, node: NodeIndex, port: usize) -> Option<&StoragePort> {
        self.storage
            .binary_search_by_key(&(node, port), |s| (s.node, s.port))
            .ok()
            .map(|i| &self.storage[i])
    }

    /// The closed-form inverse a law used as written is solved through on
    /// a loop, if it is one of [`Causality::through_inverse`].
    pub fn through_inverse(&self, node: NodeIndex, port: usize) -> Option<&[invert::SolveStep]> {
        let i = self
            .through_inverse
            .binary_search_by_key(&(node, port), |l| (l.node, l.port))
            .ok()?;
        match &self.through_inverse[i].inverse {
            Inverse::Symbolic(steps) => Some(steps),
            Inverse::Newton => None,
        }
    }

    /// The fixed law of a port, if its law cannot be used the other way.
    pub fn fixed_law(&self, node: NodeIndex, port: usize) -> Option<&FixedLaw> {
        self.fixed
            .binary_search_by_key(&(node, port), |f| (f.node, f.port))
            .ok()
            .map(|i| &self.fixed[i])
    }

    /// The inversion of a port's law, if the port uses it in the other causal form.
    pub fn inverted_law(&self, node: NodeIndex, port: usize) -> Option<&InvertedLaw> {
        self.inverted
            .binary_search_by_key(&(node, port), |l| (l.node, l.port))
            .ok()
            .map(|i| &self.inverted[i])
    }

    /// The chain of steps leading to `step`, oldest first, shortened in
    /// the middle when it is long (see [`told_chain`]).
    pub fn chain(&self, step: usize) -> Vec<ChainLink> {
        told_chain(&self.steps, step)
    }
}

/// One link of a chain as it is told.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChainLink {
    /// A step, by its index into [`Causality::steps`].
    Step(usize),
    /// This many steps left out.
    Skipped(usize),
}

/// A chain longer than this is told by its origin and its last links.
const CHAIN_TOLD: usize = 8;

/// The chain of steps leading to `step`, oldest first: all of it when it
/// is short, else its origin, the number of steps left out and the last
/// few (so telling a chain costs the same whatever its length).
pub fn told_chain(steps: &[Step], step: usize) -> Vec<ChainLink> {
    let depth = steps[step].depth;
    let keep = if depth < CHAIN_TOLD {
        depth + 1
    } else {
        CHAIN_TOLD / 2
    };
    let mut last = Vec::with_capacity(keep);
    let mut current = step;
    for _ in 0..keep {
        last.push(ChainLink::Step(current));
        match steps[current].parent {
            Some(parent) if parent < current => current = parent,
            _ => break,
        }
    }
    if depth >= CHAIN_TOLD {
        last.push(ChainLink::Skipped(depth - keep));
        last.push(ChainLink::Step(steps[step].origin));
    }
    last.reverse();
    last
}
