//! The hash-consing table of the IR: which node has an operation.
//!
//! [`super::ir::Ir`] shares structurally equal nodes, so it must find the
//! node of an [`Op`] fast. A `HashMap<Op, NodeId>` holds a copy of every
//! op beside the arena (about 80 bytes a node with its spare room); this
//! table holds only the node's index, 4 bytes a slot at most half full,
//! and compares against the op in the arena. It never removes a node and
//! must be told of every node the arena gains, in order.

use super::ir::{Node, NodeId, Op};
use std::hash::BuildHasher;

/// A free slot.
const EMPTY: u32 = u32::MAX;

/// Open addressing with linear probing over node indices: `slots.len()` is
/// zero or a power of two, and at most half the slots are taken.
#[derive(Debug, Clone, Default)]
pub(super) struct HashCons {
    slots: Vec<u32>,
    taken: usize,
    hasher: foldhash::fast::RandomState,
}

impl HashCons {
    /// A table with room for `nodes` nodes before it grows.
    pub(super) fn with_capacity(nodes: usize) -> HashCons {
        HashCons {
            slots: vec![EMPTY; (2 * nodes).next_power_of_two().max(16)],
            ..HashCons::default()
        }
    }

    /// The node of `nodes` whose op is `op`, if there is one.
    pub(super) fn find(&self, op: &Op, nodes: &[Node]) -> Option<NodeId> {
        if self.slots.is_empty() {
            return None;
        }
        let mask = self.slots.len() - 1;
        let mut i = self.hasher.hash_one(op) as usize & mask;
        loop {
            match self.slots[i] {
                EMPTY => return None,
                id if nodes[id as usize].op == *op => return Some(NodeId(id)),
                _ => i = (i + 1) & mask,
            }
        }
    }

    /// Records `id`, the last node of `nodes`, whose op [`HashCons::find`]
    /// did not find.
    pub(super) fn insert(&mut self, id: NodeId, nodes: &[Node]) {
        if 2 * (self.taken + 1) > self.slots.len() {
            self.grow(nodes);
        }
        self.place(id.0, nodes);
        self.taken += 1;
    }

    /// Doubles the slots (16 at first) and places every node again.
    fn grow(&mut self, nodes: &[Node]) {
        let size = (2 * self.slots.len()).max(16);
        let old = std::mem::replace(&mut self.slots, vec![EMPTY; size]);
        for id in old.into_iter().filter(|&id| id != EMPTY) {
            self.place(id, nodes);
        }
    }

    fn place(&mut self, id: u32, nodes: &[Node]) {
        let mask = self.slots.len() - 1;
        let mut i = self.hasher.hash_one(nodes[id as usize].op) as usize & mask;
        while self.slots[i] != EMPTY {
            i = (i + 1) & mask;
        }
        self.slots[i] = id;
    }
}
