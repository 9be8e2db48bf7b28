//! The monitor's memory of failed skill calls: a call is not retried blindly. It is
//! left out of the next plans when it failed with the state of its arguments as it is
//! now, or [`MAX_TRIES`] times in any state.

use skillhost_planning::{PlanStep, Problem};
use std::collections::BTreeMap;

/// Tries of a failed call after which it is left out for the rest of the run.
pub const MAX_TRIES: usize = 2;

/// A plan around a call that failed once is taken unless it costs more than this times
/// a plan that tries the call again.
pub const ALTERNATIVE_COST_FACTOR: f64 = 1.25;

/// Tries of one skill call that failed: the planning state before each try, and why.
#[derive(Debug, Default)]
struct Failures {
    states: Vec<u64>,
    causes: Vec<String>,
}

/// Every call that failed during a run, by its text `(skill arg ...)`.
#[derive(Debug, Default)]
pub(crate) struct Failed {
    calls: BTreeMap<String, (PlanStep, Failures)>,
}

impl Failed {
    /// Whether no call has failed.
    pub fn is_empty(&self) -> bool {
        self.calls.is_empty()
    }

    /// Records that `step` failed for `cause`, tried from the planning state `before`
    /// (when it derived).
    pub fn record(&mut self, step: &PlanStep, before: Option<&Problem>, cause: String) {
        let entry = self
            .calls
            .entry(step.to_string())
            .or_insert_with(|| (step.clone(), Failures::default()));
        entry.1.states.extend(before.map(|b| state_key(b, step)));
        entry.1.causes.push(cause);
    }

    /// The calls to leave out of the next plan: those tried [`MAX_TRIES`] times, and
    /// unless `last_tries`, also those that failed with the state of their arguments as
    /// it is now.
    pub fn avoided(&self, now: &Problem, last_tries: bool) -> Vec<String> {
        self.calls
            .iter()
            .filter(|(_, (step, f))| {
                f.causes.len() >= MAX_TRIES
                    || (!last_tries && f.states.contains(&state_key(now, step)))
            })
            .map(|(call, _)| call.clone())
            .collect()
    }

    /// The failed call `call` as the planner's `avoid` entry: (skill, argument ids).
    /// `None` for a call that never failed.
    pub fn avoid_entry(&self, call: &str) -> Option<(String, Vec<String>)> {
        let (step, _) = self.calls.get(call)?;
        Some((
            step.skill.clone(),
            step.args.iter().map(|(_, v)| v.clone()).collect(),
        ))
    }

    /// Why `call` failed, each time.
    pub fn causes(&self, call: &str) -> Vec<String> {
        self.calls
            .get(call)
            .map(|(_, f)| f.causes.clone())
            .unwrap_or_default()
    }

    /// "(pick-up BOX-2) failed: …; (pick-up BOX-3) failed: …" for the calls in `only`
    /// (every failed call when `None`).
    pub fn text(&self, only: Option<&[String]>) -> String {
        self.calls
            .iter()
            .filter(|(c, _)| only.is_none_or(|o| o.contains(c)))
            .map(|(c, (_, f))| format!("{c} failed: {}", f.causes.join("; ")))
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// The part of the planning state that concerns a call: the facts and fluents that
/// name one of its arguments, hashed. Driving elsewhere and back does not change it; a
/// box put beside the place, a load raised, a slot filled do. (In memory for one run
/// only, so the standard hasher will do.)
fn state_key(p: &Problem, step: &PlanStep) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for fact in p.describe(&p.init) {
        let names = step
            .args
            .iter()
            .any(|(_, id)| fact.split([' ', '(', ')']).any(|w| w == id));
        if names {
            fact.hash(&mut h);
        }
    }
    h.finish()
}
