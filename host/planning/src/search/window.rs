//! Plan-space improvement for the rest of the budget, where a search of the whole
//! problem is hopeless (hundreds of conjuncts): windowed re-planning. A window of the
//! plan (a few consecutive steps) is replaced by a cheaper way from the state before it
//! to a state with every fact the state after it has, found by a small greedy search
//! pruned by the window's cost; the plan with the new window is checked from the start
//! (every precondition, then the goal) before it is kept. Windows slide over the plan
//! and grow when a round finds nothing better; each better plan is reported as it
//! comes. Before the windows, the plan's end is re-planned towards the goal itself
//! from ever earlier states along it (see [`Search::improve_suffixes`]).

use super::{Path, Search};
use crate::ground::GCond;
use crate::state::State;
use std::time::Instant;

/// States one window's search may keep.
const WINDOW_NODES: usize = 1000;
/// Window sizes, in steps, tried in turn.
const WINDOWS: [usize; 3] = [8, 16, 32];

impl Search<'_> {
    /// `path` replayed from the initial state: the states along it (one more than
    /// steps), the path with each step's cost in its state, and the total; `None` if a
    /// step does not apply or the goal does not hold at the end.
    fn replayed(&self, path: &Path) -> Option<(Vec<State>, Path, f64)> {
        let mut states = vec![self.problem.init.clone()];
        let mut costed = Vec::with_capacity(path.len());
        let mut cost = 0.0;
        for &(v, _) in path {
            let s = states.last().expect("one state at least");
            if !self.variants[v as usize].pre.holds(s) {
                return None;
            }
            let c = self.step_cost(s, v);
            cost += c;
            costed.push((v, c));
            let next = self.successor(s, v);
            states.push(next);
        }
        self.goal
            .holds(states.last().expect("one state at least"))
            .then_some((states, costed, cost))
    }

    /// `path` (of total `cost`, through `states`) with its steps `i..j` replaced by a
    /// cheaper way from `states[i]` to `target` that a greedy pass of at most `nodes`
    /// states finds — if the whole plan is then valid and cheaper: (states, path with
    /// each step's cost, total).
    fn replaced(
        &mut self,
        path: &Path,
        states: &[State],
        cost: f64,
        (i, j): (usize, usize),
        target: &GCond,
        nodes: usize,
    ) -> Option<(Vec<State>, Path, f64)> {
        let part: f64 = path[i..j].iter().map(|(_, c)| c).sum();
        let r = self.pass(states[i].clone(), target, f64::INFINITY, part - 1e-6, nodes);
        let (c, sub) = r.plan?;
        if c >= part - 1e-6 {
            return None;
        }
        let mut candidate = path[..i].to_vec();
        candidate.extend(sub);
        candidate.extend_from_slice(&path[j..]);
        self.replayed(&candidate)
            .filter(|(_, _, total)| *total < cost - 1e-6)
    }

    /// Improves `path` window by window until `deadline`; `better` is told of each
    /// cheaper plan as it is found.
    pub(super) fn improve(
        &mut self,
        mut path: Path,
        deadline: Instant,
        better: &mut dyn FnMut(f64, &Path),
    ) {
        let Some((mut states, costed, mut cost)) = self.replayed(&path) else {
            return;
        };
        path = costed;
        'sizes: for w in WINDOWS {
            let mut i = 0;
            while i + 2 <= path.len() {
                if Instant::now() > deadline {
                    break 'sizes;
                }
                let j = (i + w).min(path.len());
                let target = GCond::And(states[j].facts.iter().map(|k| GCond::Fact(*k)).collect());
                self.relaxed.set_goal(target.clone());
                if let Some((s, costed, total)) =
                    self.replaced(&path, &states, cost, (i, j), &target, WINDOW_NODES)
                {
                    (path, states, cost) = (costed, s, total);
                    better(cost, &path);
                    continue;
                }
                i += (w / 2).max(1);
            }
        }
        self.relaxed.set_goal(self.goal.clone());
    }
}

/// How much longer each suffix re-planned is than the one before, in steps.
const SUFFIX_STEP: usize = 12;
/// States one suffix's search may keep.
const SUFFIX_NODES: usize = 3000;

impl Search<'_> {
    /// Re-plans the end of `path` towards the whole goal, from ever earlier states
    /// (12 steps from the end, then 24, …), each by a greedy pass bounded by the cost
    /// of the steps it replaces, until `deadline`; `better` is told of each cheaper
    /// plan. The end of a plan has few conjuncts left to reach, so the pass is quick
    /// and sees all of them at once.
    pub(super) fn improve_suffixes(
        &mut self,
        mut path: Path,
        deadline: Instant,
        better: &mut dyn FnMut(f64, &Path),
    ) -> Path {
        let Some((mut states, costed, mut cost)) = self.replayed(&path) else {
            return path;
        };
        path = costed;
        let goal = self.goal;
        let mut back = SUFFIX_STEP;
        while back <= path.len() && Instant::now() < deadline {
            let ends = (path.len() - back, path.len());
            if let Some((s, costed, total)) =
                self.replaced(&path, &states, cost, ends, goal, SUFFIX_NODES)
            {
                (path, states, cost) = (costed, s, total);
                better(cost, &path);
                back = SUFFIX_STEP;
                continue;
            }
            back += SUFFIX_STEP;
        }
        path
    }
}
