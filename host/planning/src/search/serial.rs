//! A goal agenda from the problem's structure alone: a goal of many conjuncts is
//! reached a few conjuncts at a time. Each stage climbs (see `hill`) towards the
//! conjuncts reached so far plus the next ones — those the relaxation reaches in the
//! fewest layers from where the last stage ended — so every climb sees a short relaxed
//! plan with few helpful actions, instead of one plateau-ridden climb towards hundreds
//! of conjuncts at once. Nothing here knows a type or predicate name: the stages come
//! from the relaxed planning graph of each state. Conjuncts reached earlier stay in the
//! stage's goal, so a stage may undo and redo them but never ends without them.

use super::Search;
use super::hill::Climb;
use crate::ground::GCond;
use std::time::Instant;

/// Goals with at least this many conjuncts go through the agenda.
pub(super) const AGENDA_CONJUNCTS: usize = 24;
/// Conjuncts added per stage.
const STAGE: usize = 4;

/// The goal's conjuncts (nested conjunctions flattened).
fn conjuncts(goal: &GCond, out: &mut Vec<GCond>) {
    match goal {
        GCond::And(cs) => cs.iter().for_each(|c| conjuncts(c, out)),
        GCond::True => {}
        other => out.push(other.clone()),
    }
}

/// The number of conjuncts of `goal`.
pub(super) fn conjunct_count(goal: &GCond) -> usize {
    let mut out = Vec::new();
    conjuncts(goal, &mut out);
    out.len()
}

impl Search<'_> {
    /// Reaches the goal stage by stage from the initial state; a stage that fails
    /// fails the agenda (the caller then climbs towards the whole goal). The
    /// heuristic aims at the whole goal again afterwards.
    pub(super) fn agenda(&mut self, deadline: Instant, max_nodes: usize) -> Climb {
        let mut remaining = Vec::new();
        conjuncts(self.goal, &mut remaining);
        let mut state = self.problem.init.clone();
        let (mut reached, rest): (Vec<GCond>, Vec<GCond>) =
            remaining.into_iter().partition(|c| c.holds(&state));
        remaining = rest;
        let mut out = Climb {
            plan: None,
            expanded: 0,
            kept: 0,
            end: None,
        };
        let (mut steps, mut cost) = (Vec::new(), 0.0);
        while !remaining.is_empty() {
            let levels = self.relaxed.part_levels(&state, &remaining);
            let mut order: Vec<usize> = (0..remaining.len()).collect();
            order.sort_by_key(|i| (levels[*i].unwrap_or(u32::MAX), *i));
            if levels[order[0]].is_none() {
                break;
            }
            let mut next: Vec<usize> = order.into_iter().take(STAGE).collect();
            next.sort_unstable_by(|a, b| b.cmp(a));
            let added: Vec<GCond> = next.into_iter().map(|i| remaining.swap_remove(i)).collect();
            // The new conjuncts first: checking the stage's goal in a state then
            // usually stops at the first of them.
            let stage = GCond::And(added.iter().chain(&reached).cloned().collect());
            reached.extend(added);
            self.relaxed.set_goal(stage.clone());
            let c = self.climb(state.clone(), &stage, deadline, max_nodes);
            out.expanded += c.expanded;
            out.kept = out.kept.max(c.kept);
            let (Some((g, part)), Some(end)) = (c.plan, c.end) else {
                break;
            };
            cost += g;
            steps.extend(part);
            state = end;
        }
        self.relaxed.set_goal(self.goal.clone());
        if remaining.is_empty() && self.goal.holds(&state) {
            out.plan = Some((cost, steps));
            out.end = Some(state);
        }
        out
    }
}
