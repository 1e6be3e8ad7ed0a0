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
//!
//! This file chains the parts ([`assign`]); `table.rs` holds the result
//! type, `laws.rs` the laws used inverted.

mod bound;
mod conflicts;
mod decompose;
pub mod dump;
mod evaluate;
pub mod invert;
mod laws;
pub mod loops;
mod problem;
mod report;
mod scap;
mod search;
mod singular;
mod strokes;
mod table;

pub use invert::Inverse;
pub use loops::AlgebraicLoop;
pub use search::Cost;
pub use strokes::{describe, StrokeGrade};
pub use table::{
    told_chain, Causality, ChainLink, FixedLaw, InvertedLaw, Rule, SearchSummary, Step, StepBonds,
    StoragePort, Undone,
};

use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::graph::BondGraph;
use crate::graph::{EdgeIndex, NodeIndex};
use crate::syntax::ast::StrokeEnd;
use loops::Var;
use problem::{Need, Problem};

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
    causality.inverted = laws::inverted_laws(&p, &values);
    causality.through_inverse =
        laws::total_forms_on_loops(&p, &values, &causality.loops, &mut causality.inverted);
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
        laws::report_inverted(graph, &causality, sink);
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
