//! Enforced hill-climbing with helpful actions, FF's first search: from the current
//! state, a breadth-first search over the actions the relaxed plan prefers until it
//! meets a state with a strictly better estimate; the climb commits to that state and
//! goes on from there. Each breadth-first search forgets the states of the one before,
//! so memory stays with one plateau, not with the whole climb. It is incomplete: when a
//! breadth-first search runs dry (the helpful actions lead nowhere better) or outgrows
//! its share of the budget, the climb gives up and the planner falls back to its
//! complete best-first passes.

use super::{Path, Search};
use crate::ground::GCond;
use crate::hash::{KeyHasher, KeyMap};
use crate::state::State;
use std::hash::{BuildHasher, BuildHasherDefault};
use std::time::Instant;

/// What a climb found.
pub(super) struct Climb {
    /// The plan and its cost, if it reached the goal.
    pub plan: Option<(f64, Path)>,
    /// States evaluated.
    pub expanded: usize,
    /// Most states one breadth-first search kept.
    pub kept: usize,
    /// Where the plan ends (the goal's state), if there is one.
    pub end: Option<State>,
}

/// A state of one breadth-first search.
struct Node {
    state: State,
    /// (parent node, variant, its cost) — `None` for the search's root.
    parent: Option<(u32, u32, f64)>,
    /// The helpful actions in it, best first (taken when it is expanded).
    helpful: Vec<u32>,
}

/// The helpful actions of an estimate, those enabling more of the relaxed plan first.
fn ordered(mut preferred: Vec<(u32, u32)>) -> Vec<u32> {
    preferred.sort_by_key(|(v, enables)| (std::cmp::Reverse(*enables), *v));
    preferred.into_iter().map(|(v, _)| v).collect()
}

impl Search<'_> {
    /// Climbs from `state` towards `goal` (what the heuristic aims at too) until the
    /// goal, a dead end, `deadline` or a breadth-first search of more than `max_nodes`
    /// states.
    pub(super) fn climb(
        &mut self,
        mut state: State,
        goal: &GCond,
        deadline: Instant,
        max_nodes: usize,
    ) -> Climb {
        let hasher = BuildHasherDefault::<KeyHasher>::default();
        let mut out = Climb {
            plan: None,
            expanded: 0,
            kept: 0,
            end: None,
        };
        let Some(e) = self.relaxed.estimate(&state) else {
            return out;
        };
        let (mut h, mut helpful) = (e.h, ordered(e.preferred));
        let mut steps: Path = Vec::new();
        let mut g = 0.0;
        loop {
            if goal.holds(&state) {
                out.plan = Some((g, steps));
                out.end = Some(state);
                return out;
            }
            let mut nodes = vec![Node {
                state,
                parent: None,
                helpful,
            }];
            let mut seen: KeyMap<u64, u32> = KeyMap::default();
            seen.insert(hasher.hash_one(&nodes[0].state), 0);
            // The first state better than `h`: (parent node, variant, cost, state, h, helpful).
            let mut better = None;
            let mut next = 0;
            'bfs: while next < nodes.len() {
                if Instant::now() > deadline || nodes.len() > max_nodes {
                    out.kept = out.kept.max(nodes.len());
                    return out;
                }
                let i = next;
                next += 1;
                for v in std::mem::take(&mut nodes[i].helpful) {
                    let parent = &nodes[i].state;
                    // The relaxation may prefer an action whose comparisons fail now.
                    if !self.variants[v as usize].pre.holds(parent) {
                        continue;
                    }
                    let c = self.step_cost(parent, v);
                    let s = self.successor(parent, v);
                    let fingerprint = hasher.hash_one(&s);
                    if let Some(&j) = seen.get(&fingerprint)
                        && nodes[j as usize].state == s
                    {
                        continue;
                    }
                    out.expanded += 1;
                    if goal.holds(&s) {
                        better = Some((i, v, c, s, 0.0, Vec::new()));
                        break 'bfs;
                    }
                    let Some(e) = self.relaxed.estimate(&s) else {
                        continue;
                    };
                    if e.h < h - 1e-9 {
                        better = Some((i, v, c, s, e.h, ordered(e.preferred)));
                        break 'bfs;
                    }
                    seen.insert(fingerprint, nodes.len() as u32);
                    nodes.push(Node {
                        state: s,
                        parent: Some((i as u32, v, c)),
                        helpful: ordered(e.preferred),
                    });
                }
            }
            out.kept = out.kept.max(nodes.len());
            let Some((i, v, c, s, h2, helpful2)) = better else {
                // No helpful action leads anywhere better.
                return out;
            };
            // The path from the root to node i, then v.
            let mut path = vec![(v, c)];
            let mut at = i;
            while let Some((p, v, c)) = nodes[at].parent {
                path.push((v, c));
                at = p as usize;
            }
            for (v, c) in path.into_iter().rev() {
                g += c;
                steps.push((v, c));
            }
            (state, h, helpful) = (s, h2, helpful2);
        }
    }
}
