//! Causality: the sequential causality assignment procedure (SCAP).
//!
//! [`assign`] reads a [`BondGraph`] and returns a [`Causality`] side table:
//! the graph is never mutated. The procedure runs in the textbook order:
//! sources and fixed-causality ports first, each propagated through the
//! junctions, transformers and gyrators; then the preferred integral
//! causality of each storage port, propagated; then the resistor ports left
//! free. Conflicts, derivative causality, algebraic loops and strokes the
//! author wrote that disagree are reported as diagnostics.

mod conflicts;
pub mod dump;
pub mod loops;
mod scap;

pub use loops::AlgebraicLoop;

use crate::diagnostics::Sink;
use crate::graph::BondGraph;
use crate::syntax::ast::{PortVariable, StrokeEnd};
use petgraph::graph::{EdgeIndex, NodeIndex};

/// The result of causality assignment, beside the graph it describes.
///
/// Invariants: `strokes` has one entry per bond of the graph, indexed by
/// `EdgeIndex::index()`, and every entry is `Some` (a conflict still leaves
/// a stroke, the one the procedure placed, with the conflict reported);
/// `storage` has one entry per port of every C and I, in node order.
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
}

/// The causality of one port of a C or I.
#[derive(Debug, Clone, PartialEq)]
pub struct StoragePort {
    pub node: NodeIndex,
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
    /// A port whose law is written in one causal form fixes its bond.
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

/// One step of the procedure.
#[derive(Debug, Clone)]
pub struct Step {
    pub rule: Rule,
    /// The element that started the step, or the node that propagated.
    pub node: NodeIndex,
    /// The bond whose stroke triggered a propagation step.
    pub trigger: Option<EdgeIndex>,
    /// The bonds this step gave strokes to.
    pub bonds: Vec<EdgeIndex>,
    /// The step this one follows from (for propagation), so that chains can be traced.
    pub parent: Option<usize>,
    /// Whether this step ran into a conflict.
    pub conflict: bool,
}

/// Runs the SCAP on a graph that was built without errors.
pub fn assign(graph: &BondGraph, sink: &mut Sink) -> Causality {
    let mut causality = scap::run(graph, sink);
    causality.loops = loops::find(graph, &causality);
    loops::report(graph, &causality, sink);
    causality
}

impl Causality {
    /// Whether the node at `node`'s end of `bond` receives the effort.
    pub fn effort_in(&self, graph: &BondGraph, node: NodeIndex, bond: EdgeIndex) -> bool {
        let (tail, _) = graph.graph.edge_endpoints(bond).expect("bond exists");
        match self.strokes[bond.index()] {
            Some(StrokeEnd::Tail) => tail == node,
            Some(StrokeEnd::Head) => tail != node,
            None => false,
        }
    }

    /// The storage entry of a port, if the port is a C or I port.
    pub fn storage_port(&self, node: NodeIndex, port: usize) -> Option<&StoragePort> {
        self.storage
            .iter()
            .find(|s| s.node == node && s.port == port)
    }

    /// The chain of steps leading to `step`, oldest first.
    pub fn chain(&self, step: usize) -> Vec<usize> {
        let mut chain = vec![step];
        let mut current = step;
        while let Some(parent) = self.steps[current].parent {
            if chain.contains(&parent) {
                break;
            }
            chain.push(parent);
            current = parent;
        }
        chain.reverse();
        chain
    }
}
