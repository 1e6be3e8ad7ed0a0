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

use super::decompose::{self, Region};
use super::evaluate::{self, Evaluation};
use super::problem::{ChoiceKind, Need, NodeRule, Problem, NONE};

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

/// The role of a bond at a node for the bound: its other end is a storage
/// port that wants this bond to be (or not to be) the node's special one.
const WANT_SPECIAL: u8 = 1;
const WANT_OTHER: u8 = 2;

const OPEN: i8 = -1;

/// The propagation state.
pub(super) struct State<'a, 'g> {
    p: &'a Problem<'g>,
    pub value: Vec<i8>,
    pub trail: Vec<u32>,
    queue: Vec<u32>,
    special: Vec<u32>,
    open: Vec<u32>,
    want: Vec<u32>,
    want_other: Vec<u32>,
    /// For each bond, its role at its tail and at its head.
    role: Vec<[u8; 2]>,
    pub unavoidable: u32,
    pub derivative: u32,
    pub inverted: u32,
    /// The least derivative count of any complete assignment ([`super::bound`]).
    floor: u32,
    /// The groups of that bound, for the bound of one region.
    floor_groups: super::bound::Groups,
    pub work: u64,
}

impl<'a, 'g> State<'a, 'g> {
    pub fn new(p: &'a Problem<'g>) -> State<'a, 'g> {
        let n = p.rule.len();
        let mut s = State {
            p,
            value: vec![OPEN; p.n_bonds],
            trail: Vec::new(),
            queue: Vec::new(),
            special: vec![0; n],
            open: p.bonds_at.iter().map(|b| b.len() as u32).collect(),
            want: vec![0; n],
            want_other: vec![0; n],
            role: vec![[0; 2]; p.n_bonds],
            unavoidable: 0,
            derivative: 0,
            inverted: 0,
            floor: 0,
            floor_groups: super::bound::Groups::new(p),
            work: 0,
        };
        for b in 0..p.n_bonds as u32 {
            for end in 0..2 {
                let node = if end == 0 {
                    p.tail[b as usize]
                } else {
                    p.head[b as usize]
                };
                let NodeRule::ExactlyOne { special } = p.rule[node as usize] else {
                    continue;
                };
                let far = 1 - end;
                let port = p.port_at[b as usize][far];
                if port == NONE {
                    continue;
                }
                let pn = &p.ports[port as usize];
                let Need::Storage {
                    integral_receives,
                    derivative: Ok(_),
                } = pn.need
                else {
                    continue;
                };
                // The node receives the effort when the storage port does not.
                let node_receives = !integral_receives;
                s.role[b as usize][end] = if node_receives == special {
                    WANT_SPECIAL
                } else {
                    WANT_OTHER
                };
            }
        }
        for b in 0..p.n_bonds {
            for end in 0..2 {
                let node = if end == 0 { p.tail[b] } else { p.head[b] } as usize;
                match s.role[b][end] {
                    WANT_SPECIAL => s.want[node] += 1,
                    WANT_OTHER => s.want_other[node] += 1,
                    _ => {}
                }
            }
        }
        for node in 0..n {
            s.unavoidable += s.unavoidable_at(node);
        }
        s.floor = s.floor_groups.total();
        s
    }

    /// Storage ports at a node that cannot all have their preferred causality.
    pub fn unavoidable_at(&self, node: usize) -> u32 {
        if !matches!(self.p.rule[node], NodeRule::ExactlyOne { .. }) {
            return 0;
        }
        let (special, open, want) = (self.special[node], self.open[node], self.want[node]);
        if special >= 1 {
            want
        } else if want >= 1 {
            want - 1
        } else if open >= 1 && open == self.want_other[node] {
            1
        } else {
            0
        }
    }

    /// Whether the head receives the effort on `bond`, if it is placed.
    pub fn get(&self, bond: u32) -> Option<bool> {
        match self.value[bond as usize] {
            OPEN => None,
            v => Some(v == 1),
        }
    }

    /// The least derivative count of a region's storage ports.
    fn region_floor(&self, region: &Region) -> u32 {
        self.floor_groups.region(self.p, region)
    }

    /// The lower bound of every completion's cost.
    fn bound(&self) -> Cost {
        Cost {
            derivative: (self.derivative + self.unavoidable).max(self.floor),
            loops: 0,
            inverted: self.inverted,
        }
    }

    /// Updates the counters of one end of `bond` by `sign` (+1 placed, -1 removed).
    fn count(&mut self, bond: u32, end: usize, head_receives: bool, placed: bool) {
        let p = self.p;
        let b = bond as usize;
        let node = if end == 0 { p.tail[b] } else { p.head[b] };
        let receives = p.receives(node, bond, head_receives);
        if let NodeRule::ExactlyOne { special } = p.rule[node as usize] {
            let n = node as usize;
            let before = self.unavoidable_at(n);
            let step = |x: &mut u32| {
                if placed {
                    *x += 1
                } else {
                    *x -= 1
                }
            };
            let unstep = |x: &mut u32| {
                if placed {
                    *x -= 1
                } else {
                    *x += 1
                }
            };
            unstep(&mut self.open[n]);
            if receives == special {
                step(&mut self.special[n]);
            }
            match self.role[b][end] {
                WANT_SPECIAL => unstep(&mut self.want[n]),
                WANT_OTHER => unstep(&mut self.want_other[n]),
                _ => {}
            }
            let after = self.unavoidable_at(n);
            self.unavoidable = self.unavoidable + after - before;
        }
        let port = p.port_at[b][end];
        if port != NONE {
            let delta = |x: &mut u32| {
                if placed {
                    *x += 1
                } else {
                    *x -= 1
                }
            };
            match &p.ports[port as usize].need {
                Need::Storage {
                    integral_receives, ..
                } if receives != *integral_receives => delta(&mut self.derivative),
                Need::Written {
                    receives: written, ..
                } if receives != *written => delta(&mut self.inverted),
                _ => {}
            }
        }
    }

    /// Places a stroke; `false` if the bond already has the other one.
    pub fn assign(&mut self, bond: u32, head_receives: bool) -> bool {
        match self.value[bond as usize] {
            OPEN => {}
            v => return (v == 1) == head_receives,
        }
        self.value[bond as usize] = i8::from(head_receives);
        self.trail.push(bond);
        self.work += 1;
        self.count(bond, 0, head_receives, true);
        self.count(bond, 1, head_receives, true);
        self.queue.push(self.p.tail[bond as usize]);
        self.queue.push(self.p.head[bond as usize]);
        true
    }

    /// Removes the strokes placed since `mark`.
    pub fn undo(&mut self, mark: usize) {
        while self.trail.len() > mark {
            let bond = self.trail.pop().expect("above the mark");
            let head_receives = self.value[bond as usize] == 1;
            self.count(bond, 0, head_receives, false);
            self.count(bond, 1, head_receives, false);
            self.value[bond as usize] = OPEN;
        }
        self.queue.clear();
    }

    /// Applies the node rules until nothing more follows; `Err(node)` on a conflict.
    pub fn propagate(&mut self) -> Result<(), u32> {
        let p = self.p;
        while let Some(node) = self.queue.pop() {
            let n = node as usize;
            match p.rule[n] {
                NodeRule::ExactlyOne { special } => {
                    let (s, o) = (self.special[n], self.open[n]);
                    if s > 1 || (s == 0 && o == 0) {
                        self.queue.clear();
                        return Err(node);
                    }
                    if o == 0 || (s == 0 && o > 1) {
                        continue;
                    }
                    let make_special = s == 0;
                    for &b in &p.bonds_at[n] {
                        if self.value[b as usize] == OPEN {
                            let receives = if make_special { special } else { !special };
                            self.assign(b, p.value_for(node, b, receives));
                            if make_special {
                                break;
                            }
                        }
                    }
                }
                NodeRule::Equal => {
                    let [b1, b2] = p.bonds_at[n][..] else {
                        continue;
                    };
                    match (self.get(b1), self.get(b2)) {
                        (Some(v1), None) => {
                            let r = p.receives(node, b1, v1);
                            self.assign(b2, p.value_for(node, b2, r));
                        }
                        (None, Some(v2)) => {
                            let r = p.receives(node, b2, v2);
                            self.assign(b1, p.value_for(node, b1, r));
                        }
                        (Some(v1), Some(v2)) => {
                            if p.receives(node, b1, v1) != p.receives(node, b2, v2) {
                                self.queue.clear();
                                return Err(node);
                            }
                        }
                        (None, None) => {}
                    }
                }
                NodeRule::Ports => {}
            }
        }
        Ok(())
    }

    /// Places the forced strokes and applies every node's rule once.
    /// `Err(node)` when that alone is a conflict.
    pub fn root(&mut self) -> Result<(), u32> {
        let p = self.p;
        for (bond, head_receives) in p.forced() {
            if !self.assign(bond, head_receives) {
                return Err(p.tail[bond as usize]);
            }
        }
        self.queue.extend(0..p.rule.len() as u32);
        self.propagate()
    }

    /// The strokes, all placed.
    pub fn values(&self) -> Vec<bool> {
        self.value.iter().map(|&v| v == 1).collect()
    }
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

impl State<'_, '_> {
    /// Places the forced strokes and the `extra` ones and propagates them;
    /// whether that met no conflict.
    fn place_forced(&mut self, extra: &[(u32, bool)]) -> bool {
        if self.root().is_err() {
            return false;
        }
        extra.iter().all(|&(bond, head_receives)| {
            self.assign(bond, head_receives) && self.propagate().is_ok()
        })
    }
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

/// What the search of a region found: the strokes of its open bonds and
/// the choices undone, for a regular assignment, or for the best singular
/// one when there is no regular one.
enum Found {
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
fn explore(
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
            && super::singular::storage_free(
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
