//! Packed states for the states a best-first pass keeps: the facts as a bit set over
//! the facts that can hold at all (those of the initial state and those some action
//! may add), the fluents as their values in a fixed order. A fact or fluent outside
//! those (an effect the grounding does not list, such as one under a `forall`) goes
//! to a small overflow list, so packing never loses anything. At 100 boxes of the
//! published domain a state packs into about a fifth of its sorted-vector size.

use crate::hash::KeyMap;
use crate::state::{Key, State};

/// The value of a fluent the state has no value for (a NaN no arithmetic produces).
const ABSENT: u64 = u64::MAX;

/// The layout shared by every packed state of one search.
pub(super) struct Packer {
    /// Facts that can hold, sorted by key: bit `i` is `facts[i]`.
    facts: Vec<Key>,
    fact_index: KeyMap<Key, u32>,
    /// Fluents with a value somewhere, sorted by key.
    fluents: Vec<Key>,
    fluent_index: KeyMap<Key, u32>,
}

/// A packed state: compared and hashed as a whole, like [`State`].
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(super) struct Packed {
    bits: Box<[u64]>,
    /// Value bits of each of the packer's fluents ([`ABSENT`]: none).
    nums: Box<[u64]>,
    /// Facts and fluent values outside the layout, sorted.
    extra_facts: Box<[Key]>,
    extra_nums: Box<[(Key, u64)]>,
}

impl Packer {
    /// A layout for the facts of `init` and `added`, and the fluents of `init`.
    pub(super) fn new(init: &State, added: impl IntoIterator<Item = Key>) -> Packer {
        let mut facts: Vec<Key> = init.facts.iter().copied().chain(added).collect();
        facts.sort_unstable();
        facts.dedup();
        let fluents: Vec<Key> = init.nums.iter().map(|(k, _)| *k).collect();
        let index = |keys: &[Key]| -> KeyMap<Key, u32> {
            keys.iter()
                .enumerate()
                .map(|(i, k)| (*k, i as u32))
                .collect()
        };
        Packer {
            fact_index: index(&facts),
            fluent_index: index(&fluents),
            facts,
            fluents,
        }
    }

    /// Bytes a packed state takes, its node's links included (overflow aside).
    pub(super) fn bytes_per_state(&self) -> usize {
        // Four boxed slices (16 bytes each), a parent link and a cost.
        64 + 16 + self.facts.len().div_ceil(64) * 8 + self.fluents.len() * 8
    }

    pub(super) fn pack(&self, s: &State) -> Packed {
        let mut bits = vec![0u64; self.facts.len().div_ceil(64)];
        let mut extra_facts = Vec::new();
        for k in &s.facts {
            match self.fact_index.get(k) {
                Some(&i) => bits[i as usize / 64] |= 1 << (i % 64),
                None => extra_facts.push(*k),
            }
        }
        let mut nums = vec![ABSENT; self.fluents.len()];
        let mut extra_nums = Vec::new();
        for &(k, v) in &s.nums {
            match self.fluent_index.get(&k) {
                Some(&i) => nums[i as usize] = v,
                None => extra_nums.push((k, v)),
            }
        }
        Packed {
            bits: bits.into(),
            nums: nums.into(),
            extra_facts: extra_facts.into(),
            extra_nums: extra_nums.into(),
        }
    }

    pub(super) fn unpack(&self, p: &Packed) -> State {
        let mut facts = Vec::with_capacity(p.extra_facts.len() + 64);
        for (w, word) in p.bits.iter().enumerate() {
            let mut word = *word;
            while word != 0 {
                let b = word.trailing_zeros() as usize;
                facts.push(self.facts[w * 64 + b]);
                word &= word - 1;
            }
        }
        let mut nums: Vec<(Key, u64)> = self
            .fluents
            .iter()
            .zip(p.nums.iter())
            .filter(|(_, v)| **v != ABSENT)
            .map(|(k, v)| (*k, *v))
            .collect();
        if !p.extra_facts.is_empty() {
            facts.extend_from_slice(&p.extra_facts);
            facts.sort_unstable();
        }
        if !p.extra_nums.is_empty() {
            nums.extend_from_slice(&p.extra_nums);
            nums.sort_unstable_by_key(|(k, _)| *k);
        }
        State { facts, nums }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::key;

    #[test]
    fn a_state_unpacks_to_itself_with_facts_and_fluents_outside_the_layout() {
        let mut init = State::default();
        init.add(key(1, &[0]));
        init.set(key(2, &[0]), 3.5);
        let p = Packer::new(&init, [key(1, &[1])]);
        let mut s = init.clone();
        s.add(key(1, &[1]));
        s.add(key(7, &[2])); // in no action's adds
        s.set(key(2, &[1]), -1.0);
        s.set(key(9, &[0]), 2.0); // in no update
        s.delete(key(1, &[0]));
        let packed = p.pack(&s);
        assert_eq!(p.unpack(&packed), s);
        assert_ne!(packed, p.pack(&init));
        assert_eq!(p.unpack(&p.pack(&init)), init);
    }
}
