//! A planning state: the ground facts that hold and the values of the numeric fluents,
//! as sorted vectors of compact keys, cheap to hash and compare.

/// A ground predicate or fluent: its symbol (15 bits) and up to [`MAX_ARITY`] object
/// indices (16 bits each). The top bit is free for the planner's heuristic, which marks
/// "this fact is false" goals with it.
pub type Key = u64;

/// Most arguments a predicate or function may take.
pub const MAX_ARITY: usize = 3;

/// Most predicates (or functions) a problem may have.
pub const MAX_SYMBOLS: usize = 1 << 15;

/// No argument in that position.
const NONE: u64 = 0xffff;

/// The key of symbol `sym` applied to `args` (at most [`MAX_ARITY`]).
pub fn key(sym: usize, args: &[u16]) -> Key {
    debug_assert!(args.len() <= MAX_ARITY && sym < MAX_SYMBOLS);
    let a = |i: usize| args.get(i).map_or(NONE, |v| u64::from(*v));
    ((sym as u64) << 48) | (a(0) << 32) | (a(1) << 16) | a(2)
}

/// The symbol and arguments of a key.
pub fn unkey(k: Key) -> (usize, Vec<u16>) {
    let sym = ((k >> 48) & 0x7fff) as usize;
    let args = [(k >> 32) & 0xffff, (k >> 16) & 0xffff, k & 0xffff]
        .into_iter()
        .filter(|a| *a != NONE)
        .map(|a| a as u16)
        .collect();
    (sym, args)
}

/// What holds: facts and numeric fluents.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
pub struct State {
    /// Ground facts that hold, sorted.
    pub facts: Vec<Key>,
    /// Fluent values (as f64 bits), sorted by key; absent = 0.
    pub nums: Vec<(Key, u64)>,
}

impl State {
    /// Whether fact `k` holds.
    pub fn holds(&self, k: Key) -> bool {
        self.facts.binary_search(&k).is_ok()
    }

    /// The value of fluent `k` (0 when never set).
    pub fn value(&self, k: Key) -> f64 {
        match self.nums.binary_search_by_key(&k, |(k, _)| *k) {
            Ok(i) => f64::from_bits(self.nums[i].1),
            Err(_) => 0.0,
        }
    }

    /// Makes fact `k` hold.
    pub fn add(&mut self, k: Key) {
        if let Err(i) = self.facts.binary_search(&k) {
            self.facts.insert(i, k);
        }
    }

    /// Makes fact `k` not hold.
    pub fn delete(&mut self, k: Key) {
        if let Ok(i) = self.facts.binary_search(&k) {
            self.facts.remove(i);
        }
    }

    /// Sets fluent `k` to `v`.
    pub fn set(&mut self, k: Key, v: f64) {
        match self.nums.binary_search_by_key(&k, |(k, _)| *k) {
            Ok(i) => self.nums[i].1 = v.to_bits(),
            Err(i) => self.nums.insert(i, (k, v.to_bits())),
        }
    }
}
