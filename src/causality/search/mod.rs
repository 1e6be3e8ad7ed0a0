//! The complete causality assignment: SCAP's order, with backtracking.
//!
//! The search walks the choice points of [`Problem::choices`] in their
//! canonical order, trying the procedure's preferred stroke first and the
//! other one second, and after each decision propagates the junction, TF
//! and GY rules to a fixpoint (unit propagation, with counters per node, so
//! a decision costs what it forces). The first complete assignment it meets
//! is the one the textbook procedure gives; after that it backtracks only
//! where the rest could still do better, by branch and bound on the cost
//! `(storage in derivative causality, algebraic loops, laws inverted)`,
//! compared lexicographically. The bound counts, at each junction, the
//! storage ports that cannot all get the causality they prefer, and never
//! goes below the count of [`super::bound`] for the whole graph. Ties keep
//! the assignment met first, which makes the result the first optimal one
//! in the canonical order: independent of the order of declaration.
//!
//! Loops and singularity depend only on the causality of the storage ports
//! (see [`super::evaluate`]), so once every storage port and written law has
//! its stroke, the search looks for one valid completion only. An
//! assignment whose equations are singular is not valid; if no regular one
//! exists, the best singular one is returned for the diagnostics. A work
//! limit bounds the search on adversarial graphs; the outcome says whether
//! it was reached. This module only searches; it reports nothing.
//!
//! Its parts: [`state`] holds the propagation state (strokes, the counters
//! of the bound, the trail to undo), [`region`] the branch and bound over
//! one region's choice points; this file chains them.

mod region;
mod state;

use super::decompose;
use super::evaluate::{self, Evaluation};
use super::problem::Problem;
use region::{explore, Found};
use state::State;

/// What an assignment costs, compared lexicographically.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Cost {
    /// Storage ports in derivative causality.
    pub derivative: u32,
    /// Algebraic loops.
    pub loops: u32,
    /// Laws used in the causal form they are not written in.
    pub inverted: u32,
}

/// Why the search did not keep the preferred stroke of a choice point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Why {
    /// Every assignment that follows ran into a conflict; the first at this node.
    Conflict { node: u32 },
    /// Every valid assignment that follows has singular equations.
    Singular,
    /// The best assignment that follows costs this much more.
    Costlier(Cost),
    /// What follows cannot do better than an assignment found earlier.
    Bound,
}

/// A choice point whose preferred stroke was undone in the result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Undone {
    /// The index into [`Problem::choices`].
    pub choice: usize,
    pub why: Why,
}

/// A complete assignment with its cost.
#[derive(Debug, Clone)]
pub(super) struct Solution {
    /// For each bond, whether the head receives the effort.
    pub values: Vec<bool>,
    pub cost: Cost,
    pub evaluation: Evaluation,
    pub undone: Vec<Undone>,
}

/// The result of the search.
#[derive(Debug, Clone)]
pub(super) struct Outcome {
    /// The best valid, regular assignment.
    pub best: Option<Solution>,
    /// The best valid assignment with singular equations, when no regular one was found.
    pub singular: Option<Solution>,
    /// Whether the search finished within its work limit.
    pub complete: bool,
    /// Complete assignments evaluated.
    pub leaves: u64,
    /// A bond of the region where the work limit stopped the search.
    pub stopped_at: Option<u32>,
}

/// Runs the search on a problem, with `extra` strokes (bond, head receives)
/// placed as if they were forced: the procedure's own assignment when it
/// meets the lower bound, otherwise each independent region searched on
/// its own and their assignments joined.
pub(super) fn search(p: &Problem, extra: &[(u32, bool)]) -> Outcome {
    let mut state = State::new(p);
    let mut out = Outcome {
        best: None,
        singular: None,
        complete: true,
        leaves: 0,
        stopped_at: None,
    };
    if !state.place_forced(extra) {
        return out;
    }
    let root = state.trail.len();
    let fallback = match procedure(p, &mut state, &mut out) {
        Ok(best) => {
            out.best = Some(best);
            return out;
        }
        Err(fallback) => fallback,
    };
    state.undo(root);
    let Some((undone, singular)) = search_regions(p, &mut state, fallback.as_deref(), &mut out)
    else {
        out.best = None;
        out.singular = None;
        return out;
    };
    let values = state.values();
    let evaluation = evaluate::evaluate(p, &values);
    let solution = Solution {
        cost: Cost {
            derivative: state.derivative,
            loops: evaluation.loops.len() as u32,
            inverted: state.inverted,
        },
        values,
        undone,
        evaluation,
    };
    if singular || solution.evaluation.is_singular() {
        out.singular = Some(solution);
    } else {
        out.best = Some(solution);
    }
    out
}

/// The procedure's own assignment (every preferred stroke in order, from
/// the root state): `Ok` when it is regular and meets the lower bound (it
/// is then the best), else `Err` with its strokes when it is regular (a
/// fallback for a search out of work) or `None`. The state is left at the
/// end of the assignment; the caller undoes it.
fn procedure(
    p: &Problem,
    state: &mut State,
    out: &mut Outcome,
) -> Result<Solution, Option<Vec<i8>>> {
    let floor = state.bound();
    if !greedy(p, state) {
        return Err(None);
    }
    let values = state.values();
    let evaluation = evaluate::evaluate(p, &values);
    out.leaves = 1;
    let quick = Cost {
        derivative: state.derivative,
        loops: evaluation.loops.len() as u32,
        inverted: state.inverted,
    };
    if evaluation.is_singular() {
        return Err(None);
    }
    if quick == floor {
        return Ok(Solution {
            values,
            cost: quick,
            evaluation,
            undone: Vec::new(),
        });
    }
    Err(Some(state.value.clone()))
}

/// Searches each independent region of the open bonds in turn and places
/// its assignment (a region out of work before a regular assignment takes
/// the `fallback`'s strokes, when there is one). Returns the choices
/// undone and whether any region is singular; `None` when a region has no
/// valid assignment at all.
fn search_regions(
    p: &Problem,
    state: &mut State,
    fallback: Option<&[i8]>,
    out: &mut Outcome,
) -> Option<(Vec<Undone>, bool)> {
    let mut undone = Vec::new();
    let mut singular = false;
    for region in decompose::regions(p, &state.value) {
        let mut found = explore(p, state, &region, p.work_limit, out);
        if !out.complete && !matches!(found, Found::Regular(..)) {
            // Out of work before a valid assignment: the procedure's own, if it was one.
            if let Some(values) = fallback {
                let strokes = region
                    .bonds
                    .iter()
                    .map(|&b| values[b as usize] == 1)
                    .collect();
                found = Found::Regular(strokes, Vec::new());
            }
        }
        let (values, list, is_singular) = match found {
            Found::Regular(values, list) => (values, list, false),
            Found::Singular(values, list) => (values, list, true),
            Found::None => return None,
        };
        singular |= is_singular;
        undone.extend(list);
        for (&b, &v) in region.bonds.iter().zip(&values) {
            state.assign(b, v);
        }
        let consistent = state.propagate();
        debug_assert!(consistent.is_ok(), "a region's assignment is its own");
    }
    Some((undone, singular))
}

/// Places the preferred stroke of every open choice in order; whether the
/// assignment completed without a conflict.
fn greedy(p: &Problem, state: &mut State) -> bool {
    for choice in &p.choices {
        if state.get(choice.bond).is_some() {
            continue;
        }
        state.assign(choice.bond, choice.preferred);
        if state.propagate().is_err() {
            return false;
        }
    }
    true
}
