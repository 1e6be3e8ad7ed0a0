//! Causality: the sequential causality assignment procedure (SCAP), made complete.
//!
//! [`assign`] reads a [`BondGraph`] and returns a [`Causality`] side table:
//! the graph is never mutated. The procedure keeps the textbook order and
//! preferences: sources and ports whose law fixes their causality first,
//! then laws in the form they are written in, integral causality of the
//! storage ports, the free resistors, and any bond left; each propagated
//! through junctions, transformers and gyrators. Where a choice leads to a
//! conflict, or to more storage in derivative causality or more algebraic
//! loops than another would, the search undoes it (`search/`): a conflict
//! is reported only when no valid assignment exists, and the assignment
//! kept is the best one, the first in a canonical order among equals
//! (choice points sorted by name, so the order of declaration does not
//! matter). An assignment whose junction structure leaves a flow or an
//! effort undetermined is not valid (`E0035`). Derivative causality, loops,
//! laws used in the other causal form and strokes written by the author
//! that disagree are reported as diagnostics.

mod bound;
mod conflicts;
mod decompose;
pub mod dump;
mod evaluate;
pub mod invert;
pub mod loops;
mod problem;
mod report;
mod scap;
mod search;
mod singular;
mod strokes;

pub use invert::Inverse;
pub use loops::AlgebraicLoop;
pub use search::Cost;
pub use strokes::{describe, StrokeGrade};

use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::graph::BondGraph;
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::{PortVariable, StrokeEnd};
use loops::Var;
use problem::{Need, Problem};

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
    /// inputs and the inverse is not (see `total_forms_on_loops`). Sorted by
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

/// Runs the complete procedure on a graph that was built without errors.
pub fn assign(graph: &BondGraph, sink: &mut Sink) -> Causality {
    assign_with(graph, None, sink)
}

/// [`assign`] with a work limit for the search other than the default
/// (strokes placed, and a bond's worth per assignment evaluated; the
/// default is 30 million, or 400 per bond for larger graphs).
pub fn assign_with(graph: &BondGraph, work_limit: Option<u64>, sink: &mut Sink) -> Causality {
    let mut p = Problem::new(graph);
    if let Some(limit) = work_limit {
        p.work_limit = limit;
    }
    let p = p;
    let outcome = search::search(&p, &[]);
    let solution = outcome.best.as_ref().or(outcome.singular.as_ref());
    let mut graded = (StrokeGrade::None, None);
    let mut causality = scap::run(
        &p,
        solution,
        outcome.complete,
        &mut |placed| {
            graded = strokes::grade(&p, &outcome, placed);
            match &graded.0 {
                StrokeGrade::Invalid { wrong, .. } => wrong.clone(),
                _ => Vec::new(),
            }
        },
        sink,
    );
    let values: Vec<bool> = causality
        .strokes
        .iter()
        .map(|s| *s == Some(StrokeEnd::Head))
        .collect();
    let evaluation = match solution {
        Some(s) => s.evaluation.clone(),
        None => evaluate::evaluate(&p, &values),
    };
    causality.setters = evaluate::setters(&p, &evaluate::strokes(&values))
        .into_iter()
        .map(|b| (b != problem::NONE).then(|| EdgeIndex::new(b as usize)))
        .collect();
    causality.loops = algebraic_loops(&p, &evaluation.loops);
    causality.inverted = inverted_laws(&p, &values);
    causality.through_inverse =
        total_forms_on_loops(&p, &values, &causality.loops, &mut causality.inverted);
    causality.fixed = p
        .ports
        .iter()
        .filter_map(|port| match &port.need {
            Need::Fixed { receives, why } => {
                let reason = match why {
                    problem::FixedWhy::Source => return None,
                    problem::FixedWhy::Law(n) => n.reason.clone(),
                    problem::FixedWhy::ZeroResistance => {
                        "its resistance is zero: its effort is zero whatever its flow".to_string()
                    }
                };
                Some(FixedLaw {
                    node: port.node,
                    port: port.port,
                    receives: *receives,
                    reason,
                })
            }
            _ => None,
        })
        .collect();
    causality.fixed.sort_by_key(|f| (f.node, f.port));
    causality.search = SearchSummary {
        cost: outcome.best.as_ref().map(|s| s.cost),
        evaluated: outcome.leaves,
        complete: outcome.complete,
    };
    if outcome.best.is_none() {
        if let Some(s) = &outcome.singular {
            singular::report(&p, &s.values, &s.evaluation, sink);
        }
    }
    let regular: Vec<AlgebraicLoop> = causality
        .loops
        .iter()
        .zip(&evaluation.singular)
        .filter(|(_, s)| **s != Some(true))
        .map(|(l, _)| l.clone())
        .collect();
    // With no valid assignment the strokes are the conflict's: their loops
    // and inverted laws mean nothing.
    if solution.is_some() {
        loops::report(graph, &causality, &regular, sink);
        report_inverted(graph, &causality, sink);
    }
    if let Some(bond) = outcome.stopped_at {
        report_limit(graph, EdgeIndex::new(bond as usize), sink);
    }
    if let (Some(theirs), Some(best)) = (&graded.1, &outcome.best) {
        strokes::report_worse(&p, &graded.0, &best.values, theirs, sink);
    }
    causality.grade = graded.0;
    causality
}

/// The loops of an evaluation as bonds and elements.
fn algebraic_loops(p: &Problem, loops: &[Vec<u32>]) -> Vec<AlgebraicLoop> {
    let graph = p.graph;
    let mut out: Vec<AlgebraicLoop> = loops
        .iter()
        .map(|vars| {
            let members: Vec<Var> = vars
                .iter()
                .map(|&v| {
                    let v = v as usize;
                    if v < 2 * p.n_bonds {
                        let bond = EdgeIndex::new(v / 2);
                        if v.is_multiple_of(2) {
                            Var::Effort(bond)
                        } else {
                            Var::Flow(bond)
                        }
                    } else {
                        Var::Signal(crate::graph::SignalId(v - 2 * p.n_bonds))
                    }
                })
                .collect();
            let mut bonds: Vec<EdgeIndex> = members
                .iter()
                .filter_map(|v| match v {
                    Var::Effort(b) | Var::Flow(b) => Some(*b),
                    Var::Signal(_) => None,
                })
                .collect();
            bonds.sort();
            bonds.dedup();
            let mut elements: Vec<NodeIndex> = bonds
                .iter()
                .flat_map(|&b| {
                    let (t, h) = graph.ends(b);
                    [t, h]
                })
                .filter(|&n| graph.element(n).is_some())
                .collect();
            elements.sort();
            elements.dedup();
            AlgebraicLoop {
                vars: members,
                bonds,
                elements,
            }
        })
        .collect();
    out.sort_by(|a, b| a.bonds.cmp(&b.bonds));
    out
}

/// The laws the strokes use in the other causal form.
fn inverted_laws(p: &Problem, values: &[bool]) -> Vec<InvertedLaw> {
    let graph = p.graph;
    let mut out = Vec::new();
    for port in &p.ports {
        let node = port.node.index() as u32;
        let receives = p.receives(node, port.bond, values[port.bond as usize]);
        let Some(element) = graph.element(port.node) else {
            continue;
        };
        let law = match &element.law {
            crate::graph::ElementLaw::PortLaws(laws) => laws.iter().find(|l| l.port == port.port),
            _ => None,
        };
        let Some(law) = law else { continue };
        let (inverse, solve_for) = match &port.need {
            Need::Written {
                receives: written,
                inverse,
            } if *written != receives => (
                inverse,
                if law.target == PortVariable::Effort {
                    PortVariable::Flow
                } else {
                    PortVariable::Effort
                },
            ),
            Need::Storage {
                integral_receives,
                derivative: Ok(Some(inverse)),
            } if *integral_receives != receives => {
                let solve_for = match (element.kind, law.rate) {
                    (crate::syntax::ast::ElementKind::C, false) => PortVariable::Displacement,
                    (crate::syntax::ast::ElementKind::C, true) => PortVariable::Flow,
                    (_, false) => PortVariable::Momentum,
                    (_, true) => PortVariable::Effort,
                };
                (inverse, solve_for)
            }
            _ => continue,
        };
        out.push(InvertedLaw {
            node: port.node,
            port: port.port,
            solve_for,
            inverse: inverse.clone(),
        });
    }
    out.sort_by_key(|l| (l.node, l.port));
    out
}

/// On an algebraic loop, each resistor law is solved in its total form,
/// the direction that is defined for every value the loop's iterates may
/// take. A law whose closed-form inverse is undefined somewhere while the
/// law is not (a Shockley diode `f = Is*(exp(e/Vt) - 1)` used to give `e`:
/// `Vt*ln(1 + f/Is)` is NaN for `f <= -Is`) is solved as written, by Newton
/// iteration with the loop (`inverted`'s entry becomes [`Inverse::Newton`]).
/// A law used as written that is undefined somewhere while its closed-form
/// inverse is not (`e = Vt*ln(1 + f/Is)` used to give `e`) is returned:
/// the equations make its output the loop's unknown and its inverse the
/// residual. Either way the unknown is the law's effort (or flow) on the
/// side where it is finite, as circuit simulators take node voltages. Off a
/// loop a law is evaluated once at values the model gives, and keeps its form.
fn total_forms_on_loops(
    p: &Problem,
    values: &[bool],
    loops: &[AlgebraicLoop],
    inverted: &mut [InvertedLaw],
) -> Vec<InvertedLaw> {
    let graph = p.graph;
    let mut on_loop = vec![false; graph.bond_count()];
    for l in loops {
        for b in &l.bonds {
            on_loop[b.index()] = true;
        }
    }
    let resistor_on_loop = |node: NodeIndex, port: usize| {
        graph.element(node).is_some_and(|e| {
            !e.kind.is_storage()
                && e.ports
                    .get(port)
                    .and_then(|p| p.bond)
                    .is_some_and(|b| on_loop[b.index()])
        })
    };
    let partial = |steps: &[invert::SolveStep]| invert::any_fn(steps, &invert::InverseFn::partial);
    let undoes =
        |steps: &[invert::SolveStep]| invert::any_fn(steps, &invert::InverseFn::undoes_partial);
    for law in inverted.iter_mut() {
        if let Inverse::Symbolic(steps) = &law.inverse {
            if resistor_on_loop(law.node, law.port) && partial(steps) && !undoes(steps) {
                law.inverse = Inverse::Newton;
            }
        }
    }
    let mut out = Vec::new();
    for port in &p.ports {
        let Need::Written {
            receives: written,
            inverse: Inverse::Symbolic(steps),
        } = &port.need
        else {
            continue;
        };
        let receives = p.receives(
            port.node.index() as u32,
            port.bond,
            values[port.bond as usize],
        );
        if *written == receives
            && resistor_on_loop(port.node, port.port)
            && undoes(steps)
            && !partial(steps)
        {
            out.push(InvertedLaw {
                node: port.node,
                port: port.port,
                solve_for: if receives {
                    PortVariable::Effort
                } else {
                    PortVariable::Flow
                },
                inverse: Inverse::Symbolic(steps.clone()),
            });
        }
    }
    out.sort_by_key(|l| (l.node, l.port));
    out
}

/// A warning for each resistor law used in the causal form it is not written in.
fn report_inverted(graph: &BondGraph, causality: &Causality, sink: &mut Sink) {
    for law in &causality.inverted {
        let Some(element) = graph.element(law.node) else {
            continue;
        };
        if element.kind.is_storage() {
            continue;
        }
        let Some(bond) = element.ports.get(law.port).and_then(|p| p.bond) else {
            continue;
        };
        let name = graph.port_label(law.node, law.port);
        let span = match &element.law {
            crate::graph::ElementLaw::PortLaws(laws) => laws
                .iter()
                .find(|l| l.port == law.port)
                .map_or(graph[law.node].name_span, |l| l.span),
            _ => graph[law.node].name_span,
        };
        let (written, input) = if law.solve_for == PortVariable::Effort {
            ("f", "e")
        } else {
            ("e", "f")
        };
        let how = match law.inverse {
            Inverse::Symbolic(_) => format!("bgc solves it for `{input}` in closed form"),
            Inverse::Newton => {
                format!("bgc solves it for `{input}` by Newton iteration at each evaluation")
            }
        };
        let origin =
            causality.placed_by[bond.index()].map(|s| &causality.steps[causality.steps[s].origin]);
        let mut d = Diagnostic::warning(
            codes::INVERTED_LAW,
            format!("the law of `{name}` is used in the other causal form"),
        )
        .with_primary(
            span,
            format!("written for `{written}`, used to compute `{input}`"),
        )
        .with_secondary(
            graph[bond].arrow_span,
            "the causality of this bond needs it",
        )
        .with_note(how);
        if let Some(origin) = origin {
            if origin.node != law.node {
                d = d.with_note(format!(
                    "the stroke comes from `{}`",
                    graph[origin.node].name
                ));
            }
        }
        d = d.with_help(format!(
            "write the law as `{input} = ...` to use it as it is written"
        ));
        sink.push(d);
    }
}

/// A warning when the search stopped before it could prove its result the best.
fn report_limit(graph: &BondGraph, bond: EdgeIndex, sink: &mut Sink) {
    sink.push(
        Diagnostic::warning(
            codes::SEARCH_LIMIT,
            "the causality search stopped at its work limit",
        )
        .with_primary(
            graph[bond].arrow_span,
            "it stopped in the part of the graph around this bond",
        )
        .with_note("the strokes kept are valid if no conflict is reported, but another assignment might have fewer storage elements in derivative causality or fewer algebraic loops")
        .with_help("raise the limit with `--search-limit`, split large regions of free causality with storage elements, or write the strokes you want into the bonds"),
    );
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
