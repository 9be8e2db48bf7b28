//! The reachability layers of the relaxed problem from a state, over the variants
//! relevant to the goal from it (see [`Relaxed::layers`]).

use super::{Relaxed, UNREACHED, top_parts};
use crate::eval::compare;
use crate::state::State;

/// When more than one in this many variants are relevant, the layers are built over
/// all of them (see [`Relaxed::layers`]).
const WHOLE_GRAPH: usize = 4;

impl Relaxed<'_> {
    /// Reachability layers from `s` (unit steps), until every goal part has a fact or
    /// nothing new is reached — over the variants *relevant* to the goal from `s`.
    ///
    /// A fact first reached at layer L has a support of depth L: the variant that
    /// reaches it at layer L − 1, those that reach that variant's preconditions, and so
    /// on, each step back one layer earlier, down to variants that apply in `s`. So,
    /// walking back from the unmet goal parts' facts through the achievers of each fact
    /// that does not hold, the variants met at most `d` steps back — those at step `d`
    /// only if they apply in `s` — give every goal fact of layer ≤ d the layer, and the
    /// relaxed plan, it has in the whole graph. The layers are built over those for
    /// d = 1, 2, … until the goal is reached within d layers, or the walk back is
    /// complete (then they are the whole graph's as far as the goal is concerned).
    /// At 1000 boxes, a few boxes' goals three steps back meet well under 1 % of the
    /// ground actions (putting down *any* box frees the gripper, but only the held one
    /// can be put down now).
    pub(super) fn layers(&mut self, s: &State) {
        // `supporter` and `applied_at` are read only where `level` says they were set.
        self.level.fill(UNREACHED);
        for k in &s.facts {
            if let Some(&f) = self.ids.get(k) {
                self.level[f as usize] = 0;
            }
        }
        for &(f, op, k, c) in &self.cmps {
            if self.ignore_cmps || compare(op, s.value(k), c) {
                self.level[f as usize] = 0;
            }
        }
        // A fact a goal wants false is reached at once when it is false already.
        for &(f, k) in &self.negated {
            if !s.holds(k) {
                self.level[f as usize] = 0;
            }
        }
        // The unmet goal parts' facts that do not hold: where the walk back starts.
        let mut boundary: Vec<u32> = Vec::new();
        let mut open = Vec::with_capacity(self.groups.len());
        self.part_met.clear();
        self.part_met.resize(top_parts(&self.goal).len(), false);
        for (g, facts) in self.groups.iter().enumerate() {
            let reached = facts.iter().any(|f| self.level[*f as usize] != UNREACHED);
            let unmet = match &self.group_parts[g] {
                None => !reached,
                Some(part) => !part.holds(s),
            };
            open.push(unmet);
            self.part_met[self.group_part[g]] = !unmet;
            if unmet {
                for &f in facts {
                    if self.level[f as usize] != 0
                        && !std::mem::replace(&mut self.needed[f as usize], true)
                    {
                        self.needed_list.push(f);
                        boundary.push(f);
                    }
                }
            }
        }
        let unmet = open.iter().filter(|u| **u).count();
        if unmet >= self.whole_from {
            self.clear_relevant();
            self.forward_all(&open);
            return;
        }
        let mut reached: Vec<u32> = Vec::new();
        let mut depth = 0;
        let mut next_layers = 1;
        // Variants the layers went over so far: past half of all, walking back costs
        // more than the whole graph would.
        let mut work = 0;
        loop {
            depth += 1;
            // The last step's facts get all their achievers (the first step has none
            // before it); their preconditions that do not hold are this step's facts.
            let mut next = Vec::new();
            if depth > 1 {
                for &f in &boundary {
                    // Reached at the last layers: at layer 1, the least it can be.
                    if self.level[f as usize] != UNREACHED {
                        continue;
                    }
                    for i in self.adders.range(f) {
                        let v = self.adders.items[i];
                        self.include(v, &mut next);
                    }
                }
            } else {
                next = std::mem::take(&mut boundary);
            }
            if self.relevant_list.len() > self.pre.len() / WHOLE_GRAPH
                || work + self.relevant_list.len() > self.pre.len() / 2
            {
                // Many variants are relevant (a far goal, or many unmet parts), or the
                // layers went over many already: the layers over all variants at once
                // cost less than walking back further.
                self.whole_from = unmet;
                self.clear_relevant();
                for f in reached {
                    self.level[f as usize] = UNREACHED;
                }
                self.forward_all(&open);
                return;
            }
            // This step's facts get the achievers that apply in `s`.
            for &f in &next {
                for &v in self.adders.get(f) {
                    let rare = self.rare_pre[v as usize];
                    if (rare == UNREACHED || self.level[rare as usize] == 0)
                        && !self.relevant[v as usize]
                        && self.pre[v as usize]
                            .iter()
                            .all(|p| self.level[*p as usize] == 0)
                    {
                        self.relevant[v as usize] = true;
                        self.relevant_list.push(v);
                    }
                }
            }
            let complete = next.is_empty();
            boundary = next;
            // Layers after each of the first steps back (most goals are a few steps
            // away), then after every half as many steps again.
            if !complete && depth < next_layers {
                continue;
            }
            next_layers = (depth + 1).max(depth * 3 / 2);
            for f in reached.drain(..) {
                self.level[f as usize] = UNREACHED;
            }
            work += self.relevant_list.len();
            let layers = self.forward(&open, &mut reached);
            if complete || layers.is_some_and(|l| l <= depth) {
                break;
            }
        }
        self.clear_relevant();
    }

    /// Forgets the relevant variants and needed facts of the last layers.
    fn clear_relevant(&mut self) {
        for f in self.needed_list.drain(..) {
            self.needed[f as usize] = false;
        }
        for v in self.relevant_list.drain(..) {
            self.relevant[v as usize] = false;
        }
    }

    /// The layers over every variant from the facts at level 0, until every group
    /// `open` marks has a fact or nothing new is reached.
    fn forward_all(&mut self, open: &[bool]) {
        let mut missing = 0;
        for (g, unmet) in open.iter().enumerate() {
            self.group_done[g] = !unmet;
            missing += usize::from(*unmet);
        }
        if missing == 0 {
            return;
        }
        self.counter.copy_from_slice(&self.pre_len);
        let mut frontier: Vec<u32> = (0..self.level.len() as u32)
            .filter(|f| self.level[*f as usize] == 0)
            .collect();
        let mut ready: Vec<u32> = self.free.clone();
        let mut layer = 0;
        loop {
            for f in &frontier {
                for &v in self.pre_of.get(*f) {
                    let c = &mut self.counter[v as usize];
                    *c -= 1;
                    if *c == 0 {
                        ready.push(v);
                    }
                }
            }
            if ready.is_empty() {
                return;
            }
            self.apply_layer(&ready, layer, &mut frontier, &mut missing);
            ready.clear();
            layer += 1;
            // Every goal part has a fact now: the facts just reached need no processing.
            if missing == 0 {
                return;
            }
        }
    }

    /// Applies the variants `ready` at `layer`: the facts they add first go to
    /// `frontier` (cleared first) at the next layer; `missing` counts down the goal
    /// groups that get their first fact.
    fn apply_layer(
        &mut self,
        ready: &[u32],
        layer: u32,
        frontier: &mut Vec<u32>,
        missing: &mut usize,
    ) {
        frontier.clear();
        for &v in ready {
            self.applied_at[v as usize] = layer;
            for &a in self.adds.get(v) {
                if self.level[a as usize] == UNREACHED {
                    self.level[a as usize] = layer + 1;
                    self.supporter[a as usize] = v;
                    frontier.push(a);
                    for &g in self.group_of.get(a) {
                        if !std::mem::replace(&mut self.group_done[g as usize], true) {
                            *missing -= 1;
                        }
                    }
                }
            }
        }
    }

    /// Makes variant `v` relevant (once); its preconditions that do not hold and were
    /// not needed before go to `next`.
    fn include(&mut self, v: u32, next: &mut Vec<u32>) {
        if std::mem::replace(&mut self.relevant[v as usize], true) {
            return;
        }
        self.relevant_list.push(v);
        for &p in &self.pre[v as usize] {
            if self.level[p as usize] != 0 && !std::mem::replace(&mut self.needed[p as usize], true)
            {
                self.needed_list.push(p);
                next.push(p);
            }
        }
    }

    /// The layers over the relevant variants from the facts at level 0, until every
    /// group `open` marks has a fact or nothing new is reached; the facts reached go to
    /// `reached`. Returns the number of layers when every group has a fact.
    fn forward(&mut self, open: &[bool], reached: &mut Vec<u32>) -> Option<u32> {
        let mut missing = 0;
        for (g, unmet) in open.iter().enumerate() {
            self.group_done[g] = !unmet;
            missing += usize::from(*unmet);
        }
        if missing == 0 {
            return Some(0);
        }
        for &f in &self.needed_list {
            self.waiting[f as usize].clear();
        }
        let mut ready: Vec<u32> = Vec::new();
        for &v in &self.relevant_list {
            let mut count = 0;
            for &p in &self.pre[v as usize] {
                if self.level[p as usize] != 0 {
                    count += 1;
                    self.waiting[p as usize].push(v);
                }
            }
            self.counter[v as usize] = count;
            if count == 0 {
                ready.push(v);
            }
        }
        let mut frontier: Vec<u32> = Vec::new();
        let mut layer = 0;
        while !ready.is_empty() {
            self.apply_layer(&ready, layer, &mut frontier, &mut missing);
            reached.extend_from_slice(&frontier);
            ready.clear();
            layer += 1;
            // Every goal part has a fact now: the facts just reached need no processing.
            if missing == 0 {
                return Some(layer);
            }
            for &f in &frontier {
                // Only facts some relevant variant needs have waiting variants.
                if !self.needed[f as usize] {
                    continue;
                }
                for &v in &self.waiting[f as usize] {
                    let c = &mut self.counter[v as usize];
                    *c -= 1;
                    if *c == 0 {
                        ready.push(v);
                    }
                }
            }
        }
        None
    }
}

#[cfg(test)]
#[path = "../../tests/generators/mod.rs"]
mod generators;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{Changes, Env, Eval, apply};
    use crate::ground::{Compiler, GCond, Variant, ground, negated_in_preconditions, updates};
    use crate::relaxed::negated_symbols;

    /// Along a random walk from the initial state of `task`, the layers over the
    /// relevant variants give each goal part the level the whole graph gives it, and
    /// find the same states dead ends. Returns how many goals the walk back served
    /// without falling back to the whole graph.
    fn walk_back_matches_the_whole_graph(
        label: &str,
        (d, p): (String, String),
        steps: usize,
    ) -> usize {
        let t = crate::read_pddl(("d.pddl", &d), ("p.pddl", &p)).expect("generated PDDL reads");
        let (domain, problem) = (&t.domain, &t.problem);
        let compiler = Compiler::new(domain, problem);
        let goal = compiler.cond(&mut Env::default(), &t.goal.condition);
        let mut watched = negated_symbols(&goal);
        watched.extend(negated_in_preconditions(domain, problem));
        watched.sort_unstable();
        watched.dedup();
        let variants = ground(domain, problem, &compiler, &watched);
        let ups = updates(domain, problem);
        let mut relaxed = Relaxed::new(&variants, &goal, problem, &ups);
        let parts = top_parts(&goal).to_vec();
        let mut rng = generators::Rng::new(7);
        let mut s = problem.init.clone();
        let mut walked_back = 0;
        for step in 0..steps {
            // A stage's few conjuncts, as the goal agenda asks, and the whole goal.
            for chunk in parts.chunks(3).chain([&parts[..]]) {
                let levels = relaxed.part_levels(&s, chunk);
                walked_back += usize::from(relaxed.whole_from == usize::MAX);
                relaxed.whole_from = 0;
                let whole = relaxed.part_levels(&s, chunk);
                assert_eq!(levels, whole, "{label}, step {step}: part levels");
                let stage = GCond::And(chunk.to_vec());
                relaxed.set_goal(stage.clone());
                let e = relaxed.estimate(&s).map(|e| e.h);
                relaxed.whole_from = 0;
                let e_whole = relaxed.estimate(&s).map(|e| e.h);
                assert_eq!(
                    e.is_some(),
                    e_whole.is_some(),
                    "{label}, step {step}: dead end"
                );
            }
            let applicable: Vec<&Variant> = variants.iter().filter(|v| v.pre.holds(&s)).collect();
            if applicable.is_empty() {
                break;
            }
            let v = applicable[rng.below(applicable.len())];
            let action = &domain.actions[v.action];
            let mut changes = Changes::default();
            Eval { p: problem, s: &s }.effects(
                &mut Env::bind(&action.params, &v.args),
                &action.effect,
                &mut changes,
            );
            s = apply(&s, &changes);
        }
        walked_back
    }

    #[test]
    fn layers_over_the_relevant_variants_give_the_whole_graphs_levels() {
        let published = generators::published(30, 5, 2, 2, 1);
        let small = walk_back_matches_the_whole_graph("published 30", published, 60);
        // Most of the stages' goals are a few boxes' and stay small.
        assert!(
            small > 300,
            "published 30: {small} goals served walking back"
        );
        for (label, task) in [
            ("blocksworld 8", generators::blocksworld(8, 2)),
            ("logistics 3/6", generators::logistics(3, 6, 3)),
            ("zenotravel 4/2/5", generators::zenotravel(4, 2, 5, 4)),
            ("briefcase 5/5", generators::briefcase(5, 5, 5)),
        ] {
            walk_back_matches_the_whole_graph(label, task, 40);
        }
    }
}
