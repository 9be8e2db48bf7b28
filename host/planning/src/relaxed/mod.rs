//! The planner's heuristic: the cost of a relaxed plan (FF's heuristic, with action
//! costs). Relaxed means: deletes are ignored (a negative precondition or goal is a
//! fact "k is false" of its own, true from the start if k is, and made true by actions
//! that delete k), and
//! conditional effects always happen; a plan for that easier problem is found by
//! building reachability layers from the state and walking back from the goal. The
//! relaxed plan's actions that apply now are the *preferred* ones.
//!
//! A comparison `(< (load SHELF-2) 6)` in a precondition is a fact of its own: true in
//! the layers' first state if it holds there, and made true by the actions that move
//! the fluent the right way on objects they mention (pick-up of a box from SHELF-2
//! decreases its load). That is what makes a full shelf cost something in the estimate.
//! It is an approximation, so a goal the layers cannot reach with comparisons is tried
//! again without them; a goal unreachable even then is unreachable for real (the
//! relaxation only adds possibilities), and such states are dead ends.

use crate::eval::compare;
use crate::ground::{GCond, GNum, NEGATED, Variant};
use crate::hash::KeyMap;
use crate::problem::Problem;
use crate::state::{Key, State, key, unkey};
use lists::Lists;
use skillhost_domain::{CmpOp, UpdateOp};
use std::collections::HashMap;

mod layers;
mod lists;

/// The level of a fact the layers have not reached.
const UNREACHED: u32 = u32::MAX;

/// The relaxed problem over a set of variants, and scratch space to evaluate states.
pub(crate) struct Relaxed<'a> {
    variants: &'a [Variant],
    /// What the estimates aim at (see [`Relaxed::set_goal`]).
    goal: GCond,
    /// Dense ids of the facts the variants and the goal mention.
    ids: KeyMap<Key, u32>,
    pre: Vec<Vec<u32>>,
    adds: Lists,
    /// By fact: the variants that add it.
    adders: Lists,
    /// By fact: the variants that require it (for layers over every variant).
    pre_of: Lists,
    /// Variants that require nothing.
    free: Vec<u32>,
    pre_len: Vec<u32>,
    /// By variant: of its preconditions false in the problem's initial state (all of
    /// them if none is), the one the fewest variants share ([`UNREACHED`] for none),
    /// checked first when asking whether it applies: the held box, not the box's kind.
    rare_pre: Vec<u32>,
    /// The goal's parts as groups of facts (dense), any one of which satisfies the part
    /// as far as the layers can tell; the layers stop once every group has one.
    groups: Vec<Vec<u32>>,
    /// By group: `None` when its part is a disjunction of its literals (it holds as
    /// soon as one of them does), else the part, checked on the state itself.
    group_parts: Vec<Option<GCond>>,
    /// By group: the index of its part among the goal's top-level parts.
    group_part: Vec<usize>,
    /// By top-level goal part: it holds in the state of the last layers (set there).
    part_met: Vec<bool>,
    /// The fewest unmet goal parts with which walking back met most variants since
    /// the goal was set: with as many or more, the layers take every variant at once.
    whole_from: usize,
    /// By fact: the groups it is in.
    group_of: Lists,
    group_done: Vec<bool>,
    /// "Fact is false" facts (dense) and the fact each negates.
    negated: Vec<(u32, Key)>,
    in_plan: Vec<bool>,
    marked: Vec<bool>,
    /// Comparison facts: (dense id, operator, fluent, constant).
    cmps: Vec<(u32, CmpOp, Key, f64)>,
    /// Comparison facts count as true from the start (the fallback pass).
    ignore_cmps: bool,
    level: Vec<u32>,
    supporter: Vec<u32>,
    counter: Vec<u32>,
    applied_at: Vec<u32>,
    /// Scratch of [`Relaxed::layers`]: the variants relevant to the goal from the
    /// state (flag and list), the facts they need that do not hold (flag and list),
    /// and by such fact the relevant variants waiting for it.
    relevant: Vec<bool>,
    relevant_list: Vec<u32>,
    needed: Vec<bool>,
    needed_list: Vec<u32>,
    waiting: Vec<Vec<u32>>,
}

/// What the heuristic says about a state.
pub(crate) struct Estimate {
    /// The relaxed plan's cost (plus one per goal part it cannot express).
    pub h: f64,
    /// Variants of the relaxed plan that apply in the state, in index order, each with
    /// how many other relaxed-plan actions it alone enables (see [`Relaxed::estimate`]).
    pub preferred: Vec<(u32, u32)>,
}

impl<'a> Relaxed<'a> {
    /// The relaxation of `variants` towards `goal`; `updates` are the functions each
    /// action updates (see `ground::updates`).
    pub(crate) fn new(
        variants: &'a [Variant],
        goal: &'a GCond,
        problem: &Problem,
        updates: &[Vec<(usize, UpdateOp)>],
    ) -> Relaxed<'a> {
        let mut ids: KeyMap<Key, u32> = KeyMap::default();
        let id = |k: Key, ids: &mut KeyMap<Key, u32>| {
            let n = ids.len() as u32;
            *ids.entry(k).or_insert(n)
        };
        let mut pre: Vec<Vec<u32>> = variants
            .iter()
            .map(|v| {
                let negated = v.forbidden.iter().map(|k| *k | NEGATED);
                v.required
                    .iter()
                    .copied()
                    .chain(negated)
                    .map(|k| id(k, &mut ids))
                    .collect()
            })
            .collect();
        let mut adds: Vec<Vec<u32>> = variants
            .iter()
            .map(|v| v.adds.iter().map(|k| id(*k, &mut ids)).collect())
            .collect();
        let mut groups = Vec::new();
        let (mut group_parts, mut group_part) = (Vec::new(), Vec::new());
        for (i, g, part) in goal_groups(goal) {
            groups.push(g.into_iter().map(|k| id(k, &mut ids)).collect::<Vec<u32>>());
            group_parts.push(part);
            group_part.push(i);
        }
        // Comparison facts get ids after every real fact's.
        let mut cmp_ids: HashMap<(u8, Key, u64), u32> = HashMap::new();
        let mut cmps = Vec::new();
        let mut by_fluent: HashMap<Key, Vec<(CmpOp, u32)>> = HashMap::new();
        let base = ids.len() as u32;
        for (v, var) in variants.iter().enumerate() {
            for (op, k, c) in comparisons(&var.pre) {
                let next = base + cmps.len() as u32;
                let cid = *cmp_ids
                    .entry((op as u8, k, c.to_bits()))
                    .or_insert_with(|| {
                        cmps.push((next, op, k, c));
                        by_fluent.entry(k).or_default().push((op, next));
                        next
                    });
                pre[v].push(cid);
            }
        }
        // Achievers: actions that move the fluent the right way, on objects they name.
        for (v, var) in variants.iter().enumerate() {
            let mut objs: Vec<u16> = var.args.clone();
            for k in &var.required {
                objs.extend(unkey(*k).1);
            }
            objs.sort_unstable();
            objs.dedup();
            for &(sym, up) in &updates[var.action] {
                let arity = problem.functions[sym].1.len();
                for_tuples(&objs, arity, &mut |args| {
                    for &(op, cid) in by_fluent.get(&key(sym, args)).map_or(&[][..], |v| v) {
                        let helps = matches!(
                            (op, up),
                            (CmpOp::Lt | CmpOp::Le, UpdateOp::Decrease)
                                | (CmpOp::Gt | CmpOp::Ge, UpdateOp::Increase)
                                | (_, UpdateOp::Assign)
                                | (CmpOp::Eq, _)
                        );
                        if helps && !adds[v].contains(&cid) {
                            adds[v].push(cid);
                        }
                    }
                });
            }
        }
        let total = base as usize + cmps.len();
        let group_of = group_index(&groups, total);
        let negated = ids
            .iter()
            .filter(|(k, _)| *k & NEGATED != 0)
            .map(|(k, f)| (*f, k & !NEGATED))
            .collect();
        let n = total;
        let mut adders = vec![Vec::new(); n];
        for (v, a) in adds.iter().enumerate() {
            for f in a {
                adders[*f as usize].push(v as u32);
            }
        }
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
        let mut sharing = vec![0u32; n];
        for f in pre.iter().flatten() {
            sharing[*f as usize] += 1;
        }
        let mut initially = vec![false; n];
        for (k, f) in &ids {
            let k = *k;
            initially[*f as usize] = if k & NEGATED != 0 {
                !problem.init.holds(k & !NEGATED)
            } else {
                problem.init.holds(k)
            };
        }
        for &(f, op, k, c) in &cmps {
            initially[f as usize] = compare(op, problem.init.value(k), c);
        }
        let rare_pre = pre
            .iter()
            .map(|p| {
                p.iter()
                    .copied()
                    .min_by_key(|f| (initially[*f as usize], sharing[*f as usize]))
                    .unwrap_or(UNREACHED)
            })
            .collect();
        Relaxed {
            rare_pre,
            pre_of: Lists::new(&pre_of),
            free,
            pre_len: pre.iter().map(|p| p.len() as u32).collect(),
            variants,
            goal: goal.clone(),
            ids,
            counter: vec![0; pre.len()],
            applied_at: vec![UNREACHED; pre.len()],
            relevant: vec![false; pre.len()],
            relevant_list: Vec::new(),
            needed: vec![false; n],
            needed_list: Vec::new(),
            waiting: vec![Vec::new(); n],
            pre,
            adds: Lists::new(&adds),
            adders: Lists::new(&adders),
            group_done: vec![false; groups.len()],
            groups,
            group_parts,
            group_part,
            part_met: Vec::new(),
            whole_from: usize::MAX,
            group_of,
            negated,
            in_plan: vec![false; variants.len()],
            marked: vec![false; n],
            cmps,
            ignore_cmps: false,
            level: vec![UNREACHED; n],
            supporter: vec![UNREACHED; n],
        }
    }

    /// Aims the estimates at `goal`, a part of the goal the relaxation was built for
    /// (its facts have ids already; the goal agenda plans towards growing parts).
    pub(crate) fn set_goal(&mut self, goal: GCond) {
        let mut groups = Vec::new();
        let (mut parts, mut group_part) = (Vec::new(), Vec::new());
        for (i, g, part) in goal_groups(&goal) {
            groups.push(
                g.into_iter()
                    .filter_map(|k| self.ids.get(&k).copied())
                    .collect::<Vec<u32>>(),
            );
            parts.push(part);
            group_part.push(i);
        }
        self.group_of = group_index(&groups, self.level.len());
        self.group_done = vec![false; groups.len()];
        self.groups = groups;
        self.group_parts = parts;
        self.group_part = group_part;
        self.whole_from = usize::MAX;
        self.goal = goal;
    }

    /// For each of `parts` (conditions over the goal's facts), the first layer from `s`
    /// at which the relaxation has every fact the part needs, `None` if it never does.
    /// Aims the estimates at all of `parts` on the way.
    pub(crate) fn part_levels(&mut self, s: &State, parts: &[GCond]) -> Vec<Option<u32>> {
        self.set_goal(GCond::And(parts.to_vec()));
        self.ignore_cmps = false;
        self.layers(s);
        parts
            .iter()
            .map(|c| {
                let (mut need, mut penalty) = (Vec::new(), 0.0);
                self.need(c, s, &mut need, &mut penalty).then(|| {
                    need.iter()
                        .map(|f| self.level[*f as usize])
                        .max()
                        .unwrap_or(0)
                })
            })
            .collect()
    }

    /// The estimate for `s`, or `None` when the goal is unreachable from it.
    pub(crate) fn estimate(&mut self, s: &State) -> Option<Estimate> {
        self.ignore_cmps = false;
        self.layers(s);
        let mut need = Vec::new();
        let mut penalty = 0.0;
        if !self.need_goal(s, &mut need, &mut penalty) {
            if self.cmps.is_empty() {
                return None;
            }
            self.ignore_cmps = true;
            self.layers(s);
            (need, penalty) = (Vec::new(), 0.0);
            if !self.need_goal(s, &mut need, &mut penalty) {
                return None;
            }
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
                preferred.push(v);
            }
            need.extend(self.pre[v].iter().copied());
        }
        // How helpful each preferred action is: the relaxed-plan actions of the next
        // layer whose missing facts it alone supplies (driving to where the held box
        // goes enables the place; driving elsewhere enables nothing).
        let mut enables: HashMap<u32, u32> = preferred.iter().map(|v| (*v as u32, 0)).collect();
        for &p in &planned {
            if self.applied_at[p] != 1 {
                continue;
            }
            let mut by = self.pre[p]
                .iter()
                .filter(|f| self.level[**f as usize] == 1)
                .map(|f| self.supporter[*f as usize]);
            if let Some(first) = by.next()
                && by.all(|a| a == first)
                && let Some(n) = enables.get_mut(&first)
            {
                *n += 1;
            }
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
        let mut preferred: Vec<(u32, u32)> = enables.into_iter().collect();
        preferred.sort_unstable();
        Some(Estimate {
            h: h + penalty,
            preferred,
        })
    }

    /// [`Relaxed::need`] for the goal, past the top-level parts that hold in `s` (as
    /// the last layers found).
    fn need_goal(&self, s: &State, need: &mut Vec<u32>, penalty: &mut f64) -> bool {
        top_parts(&self.goal)
            .iter()
            .enumerate()
            .all(|(i, c)| self.part_met.get(i) == Some(&true) || self.need(c, s, need, penalty))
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
                        let sum = n
                            .iter()
                            .map(|f| u64::from(self.level[*f as usize]))
                            .sum::<u64>()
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

/// The comparisons of a precondition's top-level conjunction of the form fluent ⋚
/// constant: (operator, fluent, constant).
fn comparisons(pre: &GCond) -> Vec<(CmpOp, Key, f64)> {
    let parts = match pre {
        GCond::And(cs) => cs.as_slice(),
        other => std::slice::from_ref(other),
    };
    parts
        .iter()
        .filter_map(|c| match c {
            GCond::Cmp(op, GNum::Fluent(k), GNum::Const(x)) => Some((*op, *k, *x)),
            GCond::Cmp(op, GNum::Const(x), GNum::Fluent(k)) => {
                let flipped = match op {
                    CmpOp::Lt => CmpOp::Gt,
                    CmpOp::Le => CmpOp::Ge,
                    CmpOp::Gt => CmpOp::Lt,
                    CmpOp::Ge => CmpOp::Le,
                    CmpOp::Eq => CmpOp::Eq,
                };
                Some((flipped, *k, *x))
            }
            _ => None,
        })
        .collect()
}

/// Calls `f` with every tuple of `n` elements of `objs` (with repetition).
fn for_tuples(objs: &[u16], n: usize, f: &mut dyn FnMut(&[u16])) {
    fn go(objs: &[u16], n: usize, buf: &mut Vec<u16>, f: &mut dyn FnMut(&[u16])) {
        if buf.len() == n {
            f(buf);
            return;
        }
        for &o in objs {
            buf.push(o);
            go(objs, n, buf, f);
            buf.pop();
        }
    }
    go(objs, n, &mut Vec::with_capacity(n), f);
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

/// By fact (dense, `n` of them): the groups it is in.
fn group_index(groups: &[Vec<u32>], n: usize) -> Lists {
    let mut group_of = vec![Vec::new(); n];
    for (g, facts) in groups.iter().enumerate() {
        for f in facts {
            group_of[*f as usize].push(g as u32);
        }
    }
    Lists::new(&group_of)
}

/// Whether `c` is a disjunction of literals (it holds when one of them does).
fn disjunction_of_literals(c: &GCond) -> bool {
    match c {
        GCond::Fact(_) => true,
        GCond::Not(inner) => matches!(**inner, GCond::Fact(_)),
        GCond::Or(cs) => cs.iter().all(disjunction_of_literals),
        _ => false,
    }
}

/// The goal's top-level parts, each as the literals that may satisfy it (see
/// [`goal_literals`]) and, unless it is a disjunction of them, the part itself.
fn goal_groups(goal: &GCond) -> Vec<(usize, Vec<Key>, Option<GCond>)> {
    top_parts(goal)
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut g = Vec::new();
            goal_literals(c, &mut g);
            g.sort_unstable();
            g.dedup();
            (i, g, (!disjunction_of_literals(c)).then(|| c.clone()))
        })
        .filter(|(_, g, _)| !g.is_empty())
        .collect()
}

/// The goal's top-level parts: its conjuncts, or the goal itself.
fn top_parts(goal: &GCond) -> &[GCond] {
    match goal {
        GCond::And(cs) => cs.as_slice(),
        other => std::slice::from_ref(other),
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
