//! Plan-space improvement for the rest of the budget, where a search of the whole
//! problem is hopeless (hundreds of conjuncts): windowed re-planning. A window of the
//! plan (a few consecutive steps) is replaced by a cheaper way from the state before it
//! to a state with every fact the state after it has, found by a small greedy search
//! pruned by the window's cost; the plan with the new window is checked from the start
//! (every precondition, then the goal) before it is kept. Windows slide over the plan
//! and grow when a round finds nothing better; each better plan is reported as it
//! comes.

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
                let window: f64 = path[i..j].iter().map(|(_, c)| c).sum();
                let target = GCond::And(states[j].facts.iter().map(|k| GCond::Fact(*k)).collect());
                self.relaxed.set_goal(target.clone());
                let r = self.pass(
                    states[i].clone(),
                    &target,
                    f64::INFINITY,
                    window - 1e-6,
                    WINDOW_NODES,
                );
                if let Some((c, sub)) = r.plan
                    && c < window - 1e-6
                {
                    let mut candidate = path[..i].to_vec();
                    candidate.extend(sub);
                    candidate.extend_from_slice(&path[j..]);
                    if let Some((s, costed, total)) = self.replayed(&candidate)
                        && total < cost - 1e-6
                    {
                        (path, states, cost) = (costed, s, total);
                        better(cost, &path);
                        continue;
                    }
                }
                i += (w / 2).max(1);
            }
        }
        self.relaxed.set_goal(self.goal.clone());
    }
}
