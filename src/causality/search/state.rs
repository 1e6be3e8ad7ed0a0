//! The propagation state of the causality search: the strokes placed so
//! far, the trail that undoes them, and the counters per node that give
//! the lower bound of every completion's cost. Placing a stroke queues its
//! two nodes; [`State::propagate`] applies the junction, TF and GY rules to
//! a fixpoint. This module places strokes; it decides nothing.

use super::Cost;
use crate::causality::bound;
use crate::causality::decompose::Region;
use crate::causality::problem::{Need, NodeRule, Problem, NONE};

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
    /// The least derivative count of any complete assignment ([`crate::causality::bound`]).
    floor: u32,
    /// The groups of that bound, for the bound of one region.
    floor_groups: bound::Groups,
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
            floor_groups: bound::Groups::new(p),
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
    pub(super) fn region_floor(&self, region: &Region) -> u32 {
        self.floor_groups.region(self.p, region)
    }

    /// The lower bound of every completion's cost.
    pub(super) fn bound(&self) -> Cost {
        Cost {
            derivative: (self.derivative + self.unavoidable).max(self.floor),
            loops: 0,
            inverted: self.inverted,
        }
    }

    /// Updates the counters of one end of `bond`: up when it is `placed`,
    /// down when it is removed.
    fn count(&mut self, bond: u32, end: usize, head_receives: bool, placed: bool) {
        let p = self.p;
        let b = bond as usize;
        let node = if end == 0 { p.tail[b] } else { p.head[b] };
        let receives = p.receives(node, bond, head_receives);
        if let NodeRule::ExactlyOne { special } = p.rule[node as usize] {
            let n = node as usize;
            let before = self.unavoidable_at(n);
            step(&mut self.open[n], !placed);
            if receives == special {
                step(&mut self.special[n], placed);
            }
            match self.role[b][end] {
                WANT_SPECIAL => step(&mut self.want[n], !placed),
                WANT_OTHER => step(&mut self.want_other[n], !placed),
                _ => {}
            }
            let after = self.unavoidable_at(n);
            self.unavoidable = self.unavoidable + after - before;
        }
        let port = p.port_at[b][end];
        if port != NONE {
            match &p.ports[port as usize].need {
                Need::Storage {
                    integral_receives, ..
                } if receives != *integral_receives => step(&mut self.derivative, placed),
                Need::Written {
                    receives: written, ..
                } if receives != *written => step(&mut self.inverted, placed),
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

    /// Places the forced strokes and the `extra` ones and propagates them;
    /// whether that met no conflict.
    pub(super) fn place_forced(&mut self, extra: &[(u32, bool)]) -> bool {
        if self.root().is_err() {
            return false;
        }
        extra.iter().all(|&(bond, head_receives)| {
            self.assign(bond, head_receives) && self.propagate().is_ok()
        })
    }
}

/// One more in `count` when `up`, one fewer otherwise.
fn step(count: &mut u32, up: bool) {
    if up {
        *count += 1
    } else {
        *count -= 1
    }
}
