//! The search of one region of the open bonds: depth-first over its choice
//! points with branch and bound ([`explore`]), the path walked so far
//! ([`Walk`]), and the best assignments kept ([`RegionSearch`]). A region's
//! search leaves the state as it found it; the caller places the result.

use super::state::State;
use super::{Cost, Outcome, Undone, Why};
use crate::causality::decompose::Region;
use crate::causality::evaluate::{self, Evaluation};
use crate::causality::problem::{ChoiceKind, Problem};
use crate::causality::singular;

/// What one branch of a choice point led to.
#[derive(Debug, Clone, Copy, Default)]
struct Branch {
    best: Option<Cost>,
    singular: bool,
    conflict: Option<u32>,
    pruned: bool,
}

impl Branch {
    fn merge(&mut self, other: &Branch) {
        self.best = match (self.best, other.best) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        self.singular |= other.singular;
        self.conflict = self.conflict.or(other.conflict);
        self.pruned |= other.pruned;
    }

    fn why(&self) -> Why {
        match (self.best, self.conflict) {
            (Some(cost), _) => Why::Costlier(cost),
            _ if self.singular => Why::Singular,
            _ if self.pruned => Why::Bound,
            (None, Some(node)) => Why::Conflict { node },
            (None, None) => Why::Bound,
        }
    }
}

struct Frame {
    choice: usize,
    tried: usize,
    mark: usize,
    branches: [Branch; 2],
}

/// What the search of a region found: the strokes of its open bonds and
/// the choices undone, for a regular assignment, or for the best singular
/// one when there is no regular one.
pub(super) enum Found {
    Regular(Vec<bool>, Vec<Undone>),
    Singular(Vec<bool>, Vec<Undone>),
    None,
}

/// The best assignment of one region, by depth-first search over its
/// choice points with branch and bound. Each pass descends to the next
/// open choice point, then either stops (out of work), prunes (the bound
/// reaches the best cost), evaluates a complete assignment, or tries the
/// preferred stroke; whatever does not go deeper backtracks to the next
/// alternative. The state is left as it was found.
pub(super) fn explore(
    p: &Problem,
    state: &mut State,
    region: &Region,
    limit: u64,
    out: &mut Outcome,
) -> Found {
    let choices = &region.choices;
    let n = choices.len();
    let mut ctx = RegionSearch::new(state, region);
    let mut walk = Walk {
        frames: Vec::new(),
        first_free: choices
            .iter()
            .position(|&c| p.choices[c].kind >= ChoiceKind::FreeResistor)
            .unwrap_or(n),
        completed: false,
    };
    let mut position = 0;
    loop {
        while position < n && state.get(p.choices[choices[position]].bond).is_some() {
            position += 1;
        }
        let pruned = ctx
            .best
            .as_ref()
            .is_some_and(|b| ctx.bound(state) >= b.cost);
        if state.work > limit {
            out.complete = false;
            out.stopped_at = Some(p.choices[choices[0]].bond);
            break;
        }
        if pruned {
            if let Some(top) = walk.frames.last_mut() {
                top.branches[top.tried].pruned = true;
            }
            walk.completed = position >= walk.first_free;
        } else if position == n {
            if ctx.complete(p, state, &mut walk, out) {
                break;
            }
        } else if walk.try_preferred(p, state, choices, position) {
            position += 1;
            continue;
        }
        match walk.backtrack(p, state, choices) {
            Some(next) => position = next,
            None => break,
        }
    }
    if let Some(top) = walk.frames.first() {
        state.undo(top.mark);
    }
    ctx.found(choices)
}

/// The path of a region's search: one frame per choice point tried, the
/// position of the first choice that costs nothing either way, and whether
/// a complete assignment was met below the costly choices (then every
/// other completion of those choices costs the same).
struct Walk {
    frames: Vec<Frame>,
    first_free: usize,
    completed: bool,
}

impl Walk {
    /// Opens the choice point at `position` and places its preferred
    /// stroke; whether propagating it met no conflict (else the conflict is
    /// noted on the branch, and the caller backtracks).
    fn try_preferred(
        &mut self,
        p: &Problem,
        state: &mut State,
        choices: &[usize],
        position: usize,
    ) -> bool {
        let choice = p.choices[choices[position]];
        self.frames.push(Frame {
            choice: position,
            tried: 0,
            mark: state.trail.len(),
            branches: [Branch::default(); 2],
        });
        state.assign(choice.bond, choice.preferred);
        match state.propagate() {
            Ok(()) => true,
            Err(node) => {
                let top = self.frames.last_mut().expect("just pushed");
                top.branches[0].conflict.get_or_insert(node);
                false
            }
        }
    }

    /// Undoes back to the deepest choice point with an alternative worth
    /// trying, places it and returns the position to go on from; `None`
    /// when every alternative is spent. A closed frame's branches are
    /// merged into its parent's current branch.
    fn backtrack(&mut self, p: &Problem, state: &mut State, choices: &[usize]) -> Option<usize> {
        loop {
            let top = self.frames.last_mut()?;
            state.undo(top.mark);
            let skip = self.completed && top.choice >= self.first_free;
            if top.tried == 0 && !skip {
                top.tried = 1;
                if top.choice < self.first_free {
                    self.completed = false;
                }
                let choice = p.choices[choices[top.choice]];
                state.assign(choice.bond, !choice.preferred);
                match state.propagate() {
                    Ok(()) => return Some(top.choice + 1),
                    Err(node) => {
                        top.branches[1].conflict.get_or_insert(node);
                        continue;
                    }
                }
            }
            let done = self.frames.pop().expect("a frame");
            if done.choice < self.first_free {
                self.completed = false;
            }
            if let Some(parent) = self.frames.last_mut() {
                let mut merged = done.branches[0];
                merged.merge(&done.branches[1]);
                parent.branches[parent.tried].merge(&merged);
            }
        }
    }
}

/// An assignment of a region kept during its search.
struct Kept {
    /// The strokes of the region's open bonds.
    values: Vec<bool>,
    cost: Cost,
    evaluation: Evaluation,
    /// Choice points by their position in the region.
    undone: Vec<Undone>,
}

/// The state of one region's search.
struct RegionSearch<'r> {
    region: &'r Region,
    /// The derivative count when the region's search started.
    d0: u32,
    /// The unavoidable count of the other regions (constant here).
    others: u32,
    /// The least derivative count of this region's storage ports.
    floor: u32,
    best: Option<Kept>,
    singular: Option<Kept>,
}

impl<'r> RegionSearch<'r> {
    /// The search of `region` from the state as it is now.
    fn new(state: &State, region: &'r Region) -> Self {
        RegionSearch {
            region,
            d0: state.derivative,
            others: state.unavoidable
                - region
                    .nodes
                    .iter()
                    .map(|&n| state.unavoidable_at(n as usize))
                    .sum::<u32>(),
            floor: state.region_floor(region),
            best: None,
            singular: None,
        }
    }

    /// Evaluates a complete assignment ([`RegionSearch::leaf`]) and counts
    /// its work; whether the search can stop there: it is singular whatever
    /// the storage ports do, and nothing regular was found.
    fn complete(
        &mut self,
        p: &Problem,
        state: &mut State,
        walk: &mut Walk,
        out: &mut Outcome,
    ) -> bool {
        let singular = self.leaf(p, state, &mut walk.frames, out);
        state.work += p.n_bonds as u64;
        walk.completed = true;
        singular
            && self.best.is_none()
            && singular::storage_free(
                p,
                &state.value,
                &self.singular.as_ref().expect("kept").evaluation,
            )
    }

    /// What the search found, with the choices undone named by their index
    /// in the problem (`choices` are the region's).
    fn found(&self, choices: &[usize]) -> Found {
        let undone = |kept: &Kept| {
            kept.undone
                .iter()
                .map(|u| Undone {
                    choice: choices[u.choice],
                    why: u.why,
                })
                .collect()
        };
        match (&self.best, &self.singular) {
            (Some(kept), _) => Found::Regular(kept.values.clone(), undone(kept)),
            (None, Some(kept)) => Found::Singular(kept.values.clone(), undone(kept)),
            (None, None) => Found::None,
        }
    }

    /// The lower bound of every completion's cost, as a total.
    fn bound(&self, state: &State) -> Cost {
        let mine = state.derivative - self.d0 + (state.unavoidable - self.others);
        Cost {
            derivative: self.d0 + mine.max(self.floor),
            loops: 0,
            inverted: state.inverted,
        }
    }

    /// Evaluates a complete assignment of the region and keeps it if it is
    /// the best so far; returns whether it was evaluated and found singular.
    fn leaf(
        &mut self,
        p: &Problem,
        state: &State,
        frames: &mut [Frame],
        out: &mut Outcome,
    ) -> bool {
        let top = frames.len().checked_sub(1);
        let mut note = |f: &mut dyn FnMut(&mut Branch)| {
            if let Some(t) = top {
                let tried = frames[t].tried;
                f(&mut frames[t].branches[tried]);
            }
        };
        let quick = Cost {
            derivative: state.derivative,
            loops: 0,
            inverted: state.inverted,
        };
        let best = self.best.as_ref().map(|s| s.cost);
        if best.is_some_and(|b| quick >= b) {
            note(&mut |b| b.pruned = true);
            return false;
        }
        out.leaves += 1;
        let evaluation = evaluate::evaluate_region(p, &state.value, &self.region.vars);
        let cost = Cost {
            loops: evaluation.loops.len() as u32,
            ..quick
        };
        let singular = evaluation.is_singular();
        note(&mut |b| {
            if singular {
                b.singular = true;
            } else {
                b.best = Some(b.best.map_or(cost, |c| c.min(cost)));
            }
        });
        let kept = || Kept {
            values: self
                .region
                .bonds
                .iter()
                .map(|&b| state.get(b).expect("a complete region"))
                .collect(),
            cost,
            evaluation: evaluation.clone(),
            undone: frames
                .iter()
                .filter(|f| f.tried == 1)
                .map(|f| Undone {
                    choice: f.choice,
                    why: f.branches[0].why(),
                })
                .collect(),
        };
        if singular {
            if self.singular.as_ref().is_none_or(|s| cost < s.cost) {
                self.singular = Some(kept());
            }
        } else if best.is_none_or(|b| cost < b) {
            self.best = Some(kept());
            self.singular = None;
        }
        singular
    }
}
