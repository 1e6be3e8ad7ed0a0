//! A hash table of `u32` indices into the caller's own storage.
//!
//! A `HashMap<K, u32>` keeps a copy of every key (a name's `&str` is 16
//! bytes, an IR op 24) beside the storage that already holds it. [`Slots`]
//! keeps only the index, 4 bytes a slot, and asks the caller for the keys:
//! [`Slots::find`] calls `is(index)` for each candidate until one holds the
//! key, [`Slots::insert`] reads the keys through `key_of(index)`. Keys are
//! never removed, and an index is inserted only when `find` did not find
//! its key (a key's hash must not depend on how it is held: `&str` and
//! `Arc<str>` hash alike).
//! The graph's names and the IR's hash-consing use it.

use std::hash::{BuildHasher, Hash};

/// A free slot.
const EMPTY: u32 = u32::MAX;

/// Open addressing with linear probing: `slots.len()` is zero or a power
/// of two, and at most half the slots are taken.
#[derive(Debug, Clone, Default)]
pub struct Slots {
    slots: Vec<u32>,
    taken: usize,
    hasher: foldhash::fast::RandomState,
}

impl Slots {
    /// A table with room for `n` indices before it grows.
    pub fn with_capacity(n: usize) -> Slots {
        let mut table = Slots::default();
        if n > 0 {
            table.slots = vec![EMPTY; (2 * n).next_power_of_two().max(16)];
        }
        table
    }

    /// The index whose key is `key`: `is(index)` tells whether an index's
    /// key is `key`.
    pub fn find<K: Hash + ?Sized>(&self, key: &K, mut is: impl FnMut(u32) -> bool) -> Option<u32> {
        if self.slots.is_empty() {
            return None;
        }
        let mask = self.slots.len() - 1;
        let mut i = self.hasher.hash_one(key) as usize & mask;
        loop {
            match self.slots[i] {
                EMPTY => return None,
                id if is(id) => return Some(id),
                _ => i = (i + 1) & mask,
            }
        }
    }

    /// Records `id`, whose key [`Slots::find`] did not find; `key_of` gives
    /// the key of every index recorded (`id`'s, and the others' to place
    /// them again when the table grows).
    pub fn insert<K: Hash>(&mut self, id: u32, key_of: impl Fn(u32) -> K) {
        if 2 * (self.taken + 1) > self.slots.len() {
            self.grow(&key_of);
        }
        self.place(id, &key_of);
        self.taken += 1;
    }

    /// Doubles the slots (16 at first) and places every index again.
    fn grow<K: Hash>(&mut self, key_of: &impl Fn(u32) -> K) {
        let size = (2 * self.slots.len()).max(16);
        let old = std::mem::replace(&mut self.slots, vec![EMPTY; size]);
        for id in old.into_iter().filter(|&id| id != EMPTY) {
            self.place(id, key_of);
        }
    }

    fn place<K: Hash>(&mut self, id: u32, key_of: &impl Fn(u32) -> K) {
        let mask = self.slots.len() - 1;
        let mut i = self.hasher.hash_one(key_of(id)) as usize & mask;
        while self.slots[i] != EMPTY {
            i = (i + 1) & mask;
        }
        self.slots[i] = id;
    }
}
