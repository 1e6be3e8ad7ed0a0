//! The hash-consing table of the IR: which node has an operation.
//!
//! [`super::ir::Ir`] shares structurally equal nodes, so it must find the
//! node of an [`Op`] fast. A `HashMap<Op, NodeId>` holds a copy of every
//! op beside the arena (about 80 bytes a node with its spare room); this
//! table is a [`Slots`] of node indices, 4 bytes a slot at most half full,
//! and compares against the op in the arena. It never removes a node and
//! must be told of every node the arena gains, in order.

use super::ir::{Node, NodeId, Op};
use crate::slots::Slots;

/// The nodes of the arena by their op.
#[derive(Debug, Clone, Default)]
pub(super) struct HashCons {
    slots: Slots,
}

impl HashCons {
    /// A table with room for `nodes` nodes before it grows.
    pub(super) fn with_capacity(nodes: usize) -> HashCons {
        HashCons {
            slots: Slots::with_capacity(nodes),
        }
    }

    /// The node of `nodes` whose op is `op`, if there is one.
    pub(super) fn find(&self, op: &Op, nodes: &[Node]) -> Option<NodeId> {
        self.slots
            .find(op, |id| nodes[id as usize].op == *op)
            .map(NodeId)
    }

    /// Records `id`, the last node of `nodes`, whose op [`HashCons::find`]
    /// did not find.
    pub(super) fn insert(&mut self, id: NodeId, nodes: &[Node]) {
        self.slots.insert(id.0, |i| nodes[i as usize].op);
    }
}
