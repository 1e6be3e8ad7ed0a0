//! Grading the causal strokes an author wrote into the bonds.
//!
//! A written stroke that differs from the procedure's is not an error by
//! itself: [`grade`] searches again with the written strokes imposed. When a
//! valid assignment keeps all of them, the strokes are consistent, and
//! either as good as the procedure's (an equal alternative) or worse (more
//! storage in derivative causality, more loops, more laws inverted: the
//! warning of [`report_worse`] says which bond costs what). When none keeps
//! them, the strokes that are wrong even on their own are the errors
//! (`E0033`, reported with the procedure's chains by [`super::scap`]); if
//! each could hold alone, the ones that differ are.

use super::problem::{Need, Problem};
use super::search::{self, Cost, Outcome};
use crate::diagnostics::{codes, Diagnostic, Sink};
use crate::graph::EdgeIndex;
use crate::syntax::ast::StrokeEnd;

/// How the written strokes compare with the procedure's.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum StrokeGrade {
    /// No stroke was written.
    #[default]
    None,
    /// Every written stroke is the procedure's.
    Agree {
        /// How many bonds carry a written stroke.
        written: usize,
    },
    /// Some differ, but a valid assignment keeps them all, as good as the procedure's.
    Equivalent {
        /// How many bonds carry a written stroke.
        written: usize,
        /// The bonds whose written stroke is not the procedure's.
        differ: Vec<EdgeIndex>,
    },
    /// Some differ; a valid assignment keeps them all, but it costs more.
    Worse {
        /// How many bonds carry a written stroke.
        written: usize,
        /// The bonds whose written stroke is not the procedure's.
        differ: Vec<EdgeIndex>,
        /// The cost of the best assignment that keeps the written strokes.
        theirs: Cost,
        /// The cost of the procedure's assignment.
        ours: Cost,
    },
    /// No valid assignment keeps them: these are wrong (`E0033`).
    Invalid {
        /// How many bonds carry a written stroke.
        written: usize,
        /// The bonds to blame: those whose stroke no valid assignment keeps
        /// even alone, else every one whose stroke is not the procedure's.
        wrong: Vec<EdgeIndex>,
    },
}

/// Individual checks of wrong strokes are skipped beyond this many differences.
const CHECK_LIMIT: usize = 64;

/// The written strokes, as (bond, head receives).
fn written(p: &Problem) -> Vec<(u32, bool)> {
    p.graph
        .bonds()
        .filter_map(|b| {
            let stroke = p.graph[b].stroke?;
            Some((b.index() as u32, stroke == StrokeEnd::Head))
        })
        .collect()
}

/// Grades the written strokes against the search's outcome; with `placed`
/// the strokes the procedure placed when there was no valid assignment.
/// Also returns the assignment that keeps them, when it exists and differs.
pub(super) fn grade(
    p: &Problem,
    outcome: &Outcome,
    placed: &[bool],
) -> (StrokeGrade, Option<Vec<bool>>) {
    let written = written(p);
    let n = written.len();
    if n == 0 {
        return (StrokeGrade::None, None);
    }
    let edge = |b: u32| EdgeIndex::new(b as usize);
    let Some(best) = &outcome.best else {
        // No valid assignment at all: the strokes are graded against the
        // procedure's, as placed.
        let wrong: Vec<EdgeIndex> = written
            .iter()
            .filter(|&&(b, v)| placed[b as usize] != v)
            .map(|&(b, _)| edge(b))
            .collect();
        return if wrong.is_empty() {
            (StrokeGrade::Agree { written: n }, None)
        } else {
            (StrokeGrade::Invalid { written: n, wrong }, None)
        };
    };
    let differ: Vec<(u32, bool)> = written
        .iter()
        .copied()
        .filter(|&(b, v)| best.values[b as usize] != v)
        .collect();
    if differ.is_empty() {
        return (StrokeGrade::Agree { written: n }, None);
    }
    let differ_edges: Vec<EdgeIndex> = differ.iter().map(|&(b, _)| edge(b)).collect();
    let theirs = search::search(p, &written);
    if let Some(kept) = theirs.best {
        let grade = if kept.cost == best.cost {
            StrokeGrade::Equivalent {
                written: n,
                differ: differ_edges,
            }
        } else {
            StrokeGrade::Worse {
                written: n,
                differ: differ_edges,
                theirs: kept.cost,
                ours: best.cost,
            }
        };
        return (grade, Some(kept.values));
    }
    // Wrong on their own: no valid assignment keeps that one stroke.
    let mut wrong: Vec<EdgeIndex> = Vec::new();
    if differ.len() <= CHECK_LIMIT {
        for &(b, v) in &differ {
            if search::search(p, &[(b, v)]).best.is_none() {
                wrong.push(edge(b));
            }
        }
    }
    if wrong.is_empty() {
        wrong = differ_edges;
    }
    (StrokeGrade::Invalid { written: n, wrong }, None)
}

/// The warning for consistent strokes that cost more than the procedure's.
pub(super) fn report_worse(
    p: &Problem,
    grade: &StrokeGrade,
    ours: &[bool],
    theirs: &[bool],
    sink: &mut Sink,
) {
    let StrokeGrade::Worse {
        differ,
        theirs: their_cost,
        ours: our_cost,
        ..
    } = grade
    else {
        return;
    };
    let graph = p.graph;
    let mut d = Diagnostic::warning(
        codes::STROKES_NOT_PREFERRED,
        "the causal strokes written are consistent, but not the ones the procedure prefers",
    );
    let mut labelled = false;
    for port in &p.ports {
        let node = port.node.index() as u32;
        let b = port.bond as usize;
        let bond = EdgeIndex::new(b);
        let name = graph.port_label(port.node, port.port);
        let kind = graph.element(port.node).map_or("", |e| e.kind.keyword());
        let receives = |values: &[bool]| p.receives(node, port.bond, values[b]);
        let label = match &port.need {
            Need::Storage {
                integral_receives, ..
            } if receives(theirs) != *integral_receives && receives(ours) == *integral_receives => {
                format!(
                    "bond {} puts {kind} `{name}` in derivative causality, which the procedure avoids",
                    graph[bond].name
                )
            }
            Need::Written { receives: w, .. } if receives(theirs) != *w && receives(ours) == *w => {
                format!(
                    "bond {} makes bgc use the law of `{name}` in the other causal form, which the procedure avoids",
                    graph[bond].name
                )
            }
            _ => continue,
        };
        d = if labelled {
            d.with_secondary(graph[bond].arrow_span, label)
        } else {
            d.with_primary(graph[bond].arrow_span, label)
        };
        labelled = true;
    }
    if !labelled {
        if let Some(&first) = differ.first() {
            d = d.with_primary(
                graph[first].arrow_span,
                "this stroke differs from the procedure's",
            );
        }
    }
    d = d.with_note(format!(
        "your strokes give {}; the procedure's give {}",
        describe(their_cost),
        describe(our_cost)
    ));
    let names: Vec<String> = differ.iter().map(|&b| graph[b].name.to_string()).collect();
    d = d.with_help(format!(
        "move the stroke of {} {} to the other end, or leave the strokes out and let bgc place them",
        if names.len() == 1 { "bond" } else { "bonds" },
        names.join(", ")
    ));
    sink.push(d);
}

fn plural(n: u32, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// `2 storage elements in derivative causality, 1 algebraic loop`.
pub fn describe(cost: &Cost) -> String {
    let mut parts = vec![plural(
        cost.derivative,
        "storage element in derivative causality",
        "storage elements in derivative causality",
    )];
    parts.push(plural(cost.loops, "algebraic loop", "algebraic loops"));
    if cost.inverted > 0 {
        parts.push(plural(
            cost.inverted,
            "law used in the other causal form",
            "laws used in the other causal form",
        ));
    }
    parts.join(", ")
}
