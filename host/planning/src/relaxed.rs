//! The planner's heuristic: the cost of a relaxed plan (FF's heuristic, with action
//! costs). Relaxed means: deletes, negative and numeric preconditions are ignored, and
//! conditional effects always happen; a plan for that easier problem is found by
//! building reachability layers from the state and walking back from the goal. The
//! relaxed plan's actions that apply now are the *preferred* ones.
//!
//! A goal that even the relaxed problem cannot reach is unreachable for real (the
//! relaxation only adds possibilities), so such states are dead ends.

use crate::ground::{GCond, NEGATED, Variant};
use crate::state::{Key, State};
use std::collections::HashMap;

const UNREACHED: u32 = u32::MAX;

/// The relaxed problem over a set of variants, and scratch space to evaluate states.
pub(crate) struct Relaxed<'a> {
    variants: &'a [Variant],
    goal: &'a GCond,
    /// Dense ids of the facts the variants and the goal mention.
    ids: HashMap<Key, u32>,
    pre: Vec<Vec<u32>>,
    adds: Vec<Vec<u32>>,
    /// By fact: the variants that require it.
    pre_of: Vec<Vec<u32>>,
    /// Variants that require nothing.
    free: Vec<u32>,
    /// Goal facts (dense), to stop the layers once all are reached.
    targets: Vec<u32>,
    is_target: Vec<bool>,
    /// "Fact is false" facts (dense) and the fact each negates.
    negated: Vec<(u32, Key)>,
    in_plan: Vec<bool>,
    marked: Vec<bool>,
    level: Vec<u32>,
    supporter: Vec<u32>,
    counter: Vec<u32>,
    applied_at: Vec<u32>,
}

/// What the heuristic says about a state.
pub(crate) struct Estimate {
    /// The relaxed plan's cost (plus one per goal part it cannot express).
    pub h: f64,
    /// Variants of the relaxed plan that apply in the state.
    pub preferred: Vec<u32>,
}

impl<'a> Relaxed<'a> {
    pub(crate) fn new(variants: &'a [Variant], goal: &'a GCond) -> Relaxed<'a> {
        let mut ids: HashMap<Key, u32> = HashMap::new();
        let id = |k: Key, ids: &mut HashMap<Key, u32>| {
            let n = ids.len() as u32;
            *ids.entry(k).or_insert(n)
        };
        let pre: Vec<Vec<u32>> = variants
            .iter()
            .map(|v| v.required.iter().map(|k| id(*k, &mut ids)).collect())
            .collect();
        let adds: Vec<Vec<u32>> = variants
            .iter()
            .map(|v| v.adds.iter().map(|k| id(*k, &mut ids)).collect())
            .collect();
        let mut goal_keys = Vec::new();
        goal_literals(goal, &mut goal_keys);
        let mut targets: Vec<u32> = goal_keys.iter().map(|k| id(*k, &mut ids)).collect();
        targets.sort_unstable();
        targets.dedup();
        let n = ids.len();
        let mut is_target = vec![false; n];
        for t in &targets {
            is_target[*t as usize] = true;
        }
        let negated = ids
            .iter()
            .filter(|(k, _)| *k & NEGATED != 0)
            .map(|(k, f)| (*f, k & !NEGATED))
            .collect();
        let mut pre_of = vec![Vec::new(); n];
        let mut free = Vec::new();
        for (v, p) in pre.iter().enumerate() {
            if p.is_empty() {
                free.push(v as u32);
            }
            for f in p {
                pre_of[*f as usize].push(v as u32);
            }
        }
        Relaxed {
            variants,
            goal,
            ids,
            counter: vec![0; pre.len()],
            applied_at: vec![UNREACHED; pre.len()],
            pre,
            adds,
            pre_of,
            free,
            targets,
            is_target,
            negated,
            in_plan: vec![false; variants.len()],
            marked: vec![false; n],
            level: vec![UNREACHED; n],
            supporter: vec![UNREACHED; n],
        }
    }

    /// The estimate for `s`, or `None` when the goal is unreachable from it.
    pub(crate) fn estimate(&mut self, s: &State) -> Option<Estimate> {
        self.layers(s);
        let mut need = Vec::new();
        let mut penalty = 0.0;
        if !self.need(self.goal, s, &mut need, &mut penalty) {
            return None;
        }
        // Walk back from the needed facts through their first achievers.
        let mut h = 0.0;
        let mut preferred = Vec::new();
        let (mut marked, mut planned) = (Vec::new(), Vec::new());
        while let Some(f) = need.pop() {
            if self.marked[f as usize] || self.level[f as usize] == 0 {
                continue;
            }
            self.marked[f as usize] = true;
            marked.push(f);
            let v = self.supporter[f as usize] as usize;
            if self.in_plan[v] {
                continue;
            }
            self.in_plan[v] = true;
            planned.push(v);
            let c = self.variants[v].cost.value(s);
            h += if c.is_finite() && c >= 0.0 { c } else { 1.0 };
            if self.applied_at[v] == 0 {
                preferred.push(v as u32);
            }
            need.extend(self.pre[v].iter().copied());
        }
        for f in marked {
            self.marked[f as usize] = false;
        }
        for v in planned {
            self.in_plan[v] = false;
        }
        if h == 0.0 && penalty == 0.0 && !self.goal.holds(s) {
            penalty = 1.0;
        }
        preferred.sort_unstable();
        Some(Estimate {
            h: h + penalty,
            preferred,
        })
    }

    /// Reachability layers from `s` (unit steps), until every goal fact is reached or
    /// nothing new is.
    fn layers(&mut self, s: &State) {
        self.level.fill(UNREACHED);
        self.supporter.fill(UNREACHED);
        self.applied_at.fill(UNREACHED);
        for (c, p) in self.counter.iter_mut().zip(&self.pre) {
            *c = p.len() as u32;
        }
        let mut frontier: Vec<u32> = Vec::new();
        for k in &s.facts {
            if let Some(&f) = self.ids.get(k) {
                self.level[f as usize] = 0;
                frontier.push(f);
            }
        }
        // A fact a goal wants false is reached at once when it is false already.
        for &(f, k) in &self.negated {
            if !s.holds(k) && self.level[f as usize] != 0 {
                self.level[f as usize] = 0;
                frontier.push(f);
            }
        }
        let mut missing = self
            .targets
            .iter()
            .filter(|t| self.level[**t as usize] == UNREACHED)
            .count();
        let mut ready: Vec<u32> = self.free.clone();
        let mut layer = 0;
        loop {
            for f in &frontier {
                for &v in &self.pre_of[*f as usize] {
                    let c = &mut self.counter[v as usize];
                    *c -= 1;
                    if *c == 0 {
                        ready.push(v);
                    }
                }
            }
            if missing == 0 || ready.is_empty() {
                return;
            }
            frontier.clear();
            for &v in &ready {
                self.applied_at[v as usize] = layer;
                for &a in &self.adds[v as usize] {
                    if self.level[a as usize] == UNREACHED {
                        self.level[a as usize] = layer + 1;
                        self.supporter[a as usize] = v;
                        frontier.push(a);
                        if self.is_target[a as usize] {
                            missing = missing.saturating_sub(1);
                        }
                    }
                }
            }
            ready.clear();
            layer += 1;
        }
    }

    /// The facts `c` needs reached (pushed to `need`), or false when it cannot hold;
    /// parts the relaxation cannot express that fail now add 1 to `penalty`.
    fn need(&self, c: &GCond, s: &State, need: &mut Vec<u32>, penalty: &mut f64) -> bool {
        let reached = |k: Key| {
            self.ids
                .get(&k)
                .filter(|f| self.level[**f as usize] != UNREACHED)
                .copied()
        };
        match c {
            GCond::True => true,
            GCond::False => false,
            GCond::Fact(k) => {
                if s.holds(*k) {
                    return true;
                }
                reached(*k).map(|f| need.push(f)).is_some()
            }
            GCond::Not(inner) => match &**inner {
                GCond::Fact(k) if s.holds(*k) => {
                    reached(*k | NEGATED).map(|f| need.push(f)).is_some()
                }
                other => {
                    if other.holds(s) {
                        *penalty += 1.0;
                    }
                    true
                }
            },
            GCond::And(cs) => cs.iter().all(|c| self.need(c, s, need, penalty)),
            GCond::Or(cs) => {
                if c.holds(s) {
                    return true;
                }
                // The branch whose facts are reached earliest in total.
                let mut best: Option<(u64, Vec<u32>, f64)> = None;
                for b in cs {
                    let (mut n, mut p) = (Vec::new(), 0.0);
                    if self.need(b, s, &mut n, &mut p) {
                        let sum = n.iter().map(|f| u64::from(self.level[*f as usize])).sum::<u64>()
                            + p as u64;
                        if best.as_ref().is_none_or(|(s, ..)| sum < *s) {
                            best = Some((sum, n, p));
                        }
                    }
                }
                let Some((_, n, p)) = best else {
                    return false;
                };
                need.extend(n);
                *penalty += p;
                true
            }
            GCond::Cmp(..) => {
                if !c.holds(s) {
                    *penalty += 1.0;
                }
                true
            }
        }
    }
}

/// The facts a goal mentions as literals: `k` for `k`, `k | NEGATED` for `(not k)`.
fn goal_literals(c: &GCond, out: &mut Vec<Key>) {
    match c {
        GCond::Fact(k) => out.push(*k),
        GCond::Not(inner) => {
            if let GCond::Fact(k) = &**inner {
                out.push(*k | NEGATED);
            }
        }
        GCond::And(cs) | GCond::Or(cs) => cs.iter().for_each(|c| goal_literals(c, out)),
        _ => {}
    }
}

/// The predicate symbols a goal wants false somewhere.
pub(crate) fn negated_symbols(goal: &GCond) -> Vec<usize> {
    let mut keys = Vec::new();
    goal_literals(goal, &mut keys);
    let mut syms: Vec<usize> = keys
        .iter()
        .filter(|k| *k & NEGATED != 0)
        .map(|k| crate::state::unkey(k & !NEGATED).0)
        .collect();
    syms.sort_unstable();
    syms.dedup();
    syms
}
