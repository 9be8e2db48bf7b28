//! The planner: forward search over ground actions (see `ground`), anytime. Enforced
//! hill-climbing with the relaxed plan's helpful actions (see `relaxed` and `hill`) —
//! for a goal of many conjuncts, a few conjuncts at a time (`serial`), its plan then
//! improved by greedy passes towards the whole goal with restarts, by re-planning its
//! end and window by window (`window`) — looks for a first plan; when it finds none,
//! a greedy best-first search guided by the same heuristic and its preferred actions
//! does; weighted A* passes with falling weights
//! (5, 2, 1) look for cheaper ones, and a uniform-cost pass proves the best optimal —
//! each pass pruned by the best cost so far, all within one time budget.
//!
//! All passes are *lazy*: a successor is queued as (parent, action) with its parent's
//! estimate and only built and evaluated when it is taken from the queue, so memory
//! grows with the states expanded, not with those generated.

use crate::domain::Domain;
use crate::eval::{Changes, Env, Eval, apply};
use crate::goal::Goal;
use crate::ground::{Compiler, GCond, Variant, ground, negated_in_preconditions, updates};
use crate::hash::{KeyHasher, KeyMap};
use crate::problem::Problem;
use crate::relaxed::{Relaxed, negated_symbols};
use crate::state::{Key, State};
use serde::Serialize;
use skillhost_domain::{Condition, Effect};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::hash::{BuildHasher, BuildHasherDefault};
use std::time::{Duration, Instant};

mod hill;
mod packed;
mod serial;
mod window;

/// The share of the budget the goal agenda may use before the search takes over.
const AGENDA_SHARE: f64 = 0.8;
/// The share of the budget enforced hill-climbing may use before the best-first passes.
const CLIMB_SHARE: f64 = 0.8;
/// The share of the budget left after an agenda plan that greedy passes towards the
/// whole goal may use before the plan's end and windows of it are re-planned.
const GREEDY_SHARE: f64 = 0.8;
/// States the first restart of the greedy passes after an agenda plan may keep.
const RESTART_NODES: usize = 4000;
/// Above this many items the whole-problem search is not started after an agenda plan
/// (its grounding alone outgrows the budget: 250 boxes never got a plan from it).
const SEARCH_ITEMS: usize = 200;

/// Search limits.
#[derive(Debug, Clone)]
pub struct Options {
    /// Wall-clock budget for the whole search.
    pub time_budget: Duration,
    /// Most states kept (expanded states are kept, to build their successors from).
    pub max_states: usize,
    /// Most memory for a search pass [bytes]: its kept states (packed), its queues and
    /// its table of seen states, as estimated from their sizes.
    pub max_memory: usize,
    /// Stop at the first plan (no improvement passes).
    pub first_only: bool,
    /// Problems with more items than this get their first plan from the goal agenda
    /// (`usize::MAX`: never).
    pub agenda_items: usize,
    /// Skill calls not to plan with, as (skill, argument ids in parameter order): calls
    /// that failed in this world state (the execution monitor's memory of failures).
    pub avoid: Vec<(String, Vec<String>)>,
    /// Told of each better plan as it is found: its cost and the time since the start.
    pub on_better: Option<OnBetter>,
}

/// A callback for each better plan of an anytime search: (cost, milliseconds).
#[derive(Clone)]
pub struct OnBetter(pub std::sync::Arc<dyn Fn(f64, f64) + Send + Sync>);

impl std::fmt::Debug for OnBetter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("OnBetter(..)")
    }
}

impl Default for Options {
    fn default() -> Self {
        Options {
            time_budget: Duration::from_secs(2),
            max_states: 2_000_000,
            max_memory: 2 << 30,
            first_only: false,
            agenda_items: crate::agenda::AGENDA_ITEMS,
            avoid: Vec::new(),
            on_better: None,
        }
    }
}

/// One skill call of a plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanStep {
    /// The skill.
    pub skill: String,
    /// Arguments: (parameter, entity id).
    pub args: Vec<(String, String)>,
    /// The step's cost.
    pub cost: f64,
}

impl std::fmt::Display for PlanStep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}", self.skill)?;
        for (_, v) in &self.args {
            write!(f, " {v}")?;
        }
        f.write_str(")")
    }
}

/// A plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// The skill calls, in order.
    pub steps: Vec<PlanStep>,
    /// Total cost.
    pub cost: f64,
    /// Whether no cheaper plan exists (the search completed).
    pub optimal: bool,
    /// Plans found on the way (each cheaper than the one before).
    pub improvements: usize,
    /// When each of them was found and its cost: ([ms], cost).
    pub history: Vec<(f64, f64)>,
    /// Ground actions (variants) the search chose from.
    pub ground_actions: usize,
    /// Most states one search pass kept at a time, and the most memory one pass used
    /// [bytes], estimated as for [`Options::max_memory`].
    pub kept_states: (usize, usize),
    /// States expanded.
    pub expanded: usize,
    /// Time to the first plan [ms].
    pub first_ms: f64,
    /// Time in all [ms].
    pub total_ms: f64,
}

/// Why there is no plan.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "reason", rename_all = "kebab-case")]
pub enum Unsolvable {
    /// A goal condition needs a fact that no loaded skill makes true (or false).
    #[error("no loaded skill can achieve {what}")]
    NoSkillAchieves {
        /// E.g. "(activated PRESS)".
        what: String,
    },
    /// The whole reachable state space was searched.
    #[error("the goal cannot be reached from the current state ({expanded} states searched)")]
    Exhausted {
        /// States expanded.
        expanded: usize,
    },
    /// The search kept as many states as its memory budget (or state limit) allows
    /// before it found a plan: not a proof that there is none.
    #[error(
        "{limit} reached after {expanded} states searched ({kept} kept, about {state_bytes} bytes each) in {ms:.0} ms, with no plan found: not a proof that there is none"
    )]
    Memory {
        /// Which limit: "memory budget of 2048 MiB" or "state limit of N states".
        limit: String,
        /// States expanded.
        expanded: usize,
        /// States kept when it stopped.
        kept: usize,
        /// Estimated bytes per kept state.
        state_bytes: usize,
        /// Time spent [ms].
        ms: f64,
    },
    /// The time budget ended first.
    #[error("no plan found within the time budget ({expanded} states searched in {ms:.0} ms)")]
    Budget {
        /// States expanded.
        expanded: usize,
        /// Time spent [ms].
        ms: f64,
    },
    /// An action could be called in more ways than the planner grounds: refused before
    /// grounding, which would take minutes and gigabytes.
    #[error(
        "`{action}` could be called {groundings} ways in this world (its parameters' kinds have that many combinations), over the planner's limit of {limit}"
    )]
    TooManyGroundings {
        /// The action (skill) with the most combinations.
        action: String,
        /// Its argument combinations.
        groundings: u128,
        /// [`MAX_GROUNDINGS`].
        limit: u64,
    },
}

/// Most argument combinations the planner grounds over all actions of a domain.
pub const MAX_GROUNDINGS: u64 = 2_000_000;

/// Refuses a domain whose actions have more argument combinations in `problem` than
/// [`MAX_GROUNDINGS`], naming the worst action.
fn check_groundings(domain: &Domain, problem: &Problem) -> Result<(), Unsolvable> {
    let counts: Vec<(u128, &str)> = domain
        .actions
        .iter()
        .map(|a| {
            let n = a.params.iter().fold(1u128, |n, (_, kind)| {
                n.saturating_mul(problem.members(kind).len() as u128)
            });
            (n, a.name.as_str())
        })
        .collect();
    let total = counts.iter().fold(0u128, |t, (n, _)| t.saturating_add(*n));
    if total <= u128::from(MAX_GROUNDINGS) {
        return Ok(());
    }
    let (groundings, action) = counts.into_iter().max().unwrap_or((total, "?"));
    Err(Unsolvable::TooManyGroundings {
        action: action.to_string(),
        groundings,
        limit: MAX_GROUNDINGS,
    })
}

/// Predicates some action adds (`true`) or deletes (`false`).
fn changed(e: &Effect, out: &mut Vec<(String, bool)>) {
    match e {
        Effect::And(es) => es.iter().for_each(|e| changed(e, out)),
        Effect::Add(a) => out.push((a.name.clone(), true)),
        Effect::Delete(a) => out.push((a.name.clone(), false)),
        Effect::When(_, e) | Effect::Forall(_, e) => changed(e, out),
        Effect::Update(..) => {}
    }
}

/// A literal of the goal that fails now and that no action can change, if any.
/// `changes` are the predicates the domain's actions add or delete (see [`changed`]).
fn unreachable_literal(
    changes: &[(String, bool)],
    e: &Eval<'_>,
    c: &Condition,
    positive: bool,
) -> Option<String> {
    match c {
        Condition::And(cs) if positive => cs
            .iter()
            .find_map(|c| unreachable_literal(changes, e, c, true)),
        Condition::Not(c) => unreachable_literal(changes, e, c, !positive),
        Condition::Atom(a) => {
            let now = e.holds(&mut Env::default(), c);
            if now == positive {
                return None;
            }
            (!changes
                .iter()
                .any(|(n, add)| n == &a.name && *add == positive))
            .then(|| {
                if positive {
                    a.to_string()
                } else {
                    format!("(not {a})")
                }
            })
        }
        _ => None,
    }
}

/// Plans `goal` in `domain` from `problem`'s initial state.
pub fn plan(
    domain: &Domain,
    problem: &Problem,
    goal: &Goal,
    opts: &Options,
) -> Result<Plan, Unsolvable> {
    plan_with(domain, problem, goal, opts, None)
}

/// [`plan`], reusing `cache`'s grounding where it applies.
pub(crate) fn plan_with(
    domain: &Domain,
    problem: &Problem,
    goal: &Goal,
    opts: &Options,
    cache: Option<&crate::agenda::GroundCache>,
) -> Result<Plan, Unsolvable> {
    let started = Instant::now();
    check_groundings(domain, problem)?;
    let init = Eval {
        p: problem,
        s: &problem.init,
    };
    if init.holds(&mut Env::default(), &goal.condition) {
        return Ok(Plan {
            steps: Vec::new(),
            cost: 0.0,
            optimal: true,
            improvements: 1,
            history: vec![(0.0, 0.0)],
            ground_actions: 0,
            kept_states: (0, 0),
            expanded: 0,
            first_ms: 0.0,
            total_ms: 0.0,
        });
    }
    let mut changes = Vec::new();
    for a in &domain.actions {
        changed(&a.effect, &mut changes);
    }
    if let Some(what) = unreachable_literal(&changes, &init, &goal.condition, true) {
        return Err(Unsolvable::NoSkillAchieves { what });
    }
    // Many items: the first plan comes from the goal agenda (crate::agenda), which
    // plans one conjunct at a time in small projections; the search below then looks
    // for cheaper plans with the rest of the budget — unless the problem is too big for
    // it to start. The agenda gets most of the budget; if it finds nothing, the search
    // has the rest.
    let items = problem.members("item").len();
    let agenda_opts = Options {
        time_budget: opts.time_budget.mul_f64(AGENDA_SHARE),
        // Its sub-plans are not plans of this goal.
        on_better: None,
        ..opts.clone()
    };
    let mut seeded = None;
    if cache.is_none()
        && items > opts.agenda_items
        && let Some(steps) = crate::agenda::agenda(domain, problem, goal, &agenda_opts)
        && let (_, _, cost, None) = crate::validate::replay(domain, problem, &steps)
    {
        let ms = started.elapsed().as_secs_f64() * 1e3;
        if let Some(f) = &opts.on_better {
            (f.0)(cost, ms);
        }
        if opts.first_only || items > SEARCH_ITEMS || started.elapsed() >= opts.time_budget {
            return Ok(Plan {
                steps,
                cost,
                optimal: false,
                improvements: 1,
                history: vec![(ms, cost)],
                ground_actions: 0,
                kept_states: (0, 0),
                expanded: 0,
                first_ms: ms,
                total_ms: ms,
            });
        }
        seeded = Some((cost, steps, ms));
    }
    let compiler = Compiler::new(domain, problem);
    let goal = compiler.cond(&mut Env::default(), &goal.condition);
    let mut watched = negated_symbols(&goal);
    watched.extend(negated_in_preconditions(domain, problem));
    watched.sort_unstable();
    watched.dedup();
    let mut variants = match cache {
        // The agenda's projections share the variants of the actions that take no item.
        Some(cache) => cache.variants(problem, &compiler, &watched),
        None => ground(domain, problem, &compiler, &watched),
    };
    if !opts.avoid.is_empty() {
        variants.retain(|v| {
            let name = &domain.actions[v.action].name;
            !opts.avoid.iter().any(|(skill, args)| {
                skill == name
                    && args.len() == v.args.len()
                    && args
                        .iter()
                        .zip(&v.args)
                        .all(|(a, o)| problem.objects[*o as usize].id == *a)
            })
        });
    }
    // Kept states are packed over the facts that can hold (see `packed`).
    let packer = packed::Packer::new(
        &problem.init,
        variants
            .iter()
            .flat_map(|v| v.adds.iter().copied())
            .filter(|k| k & crate::ground::NEGATED == 0),
    );
    let state_bytes = packer.bytes_per_state();
    let mut search = Search {
        domain,
        problem,
        variants: &variants,
        triggers: Triggers::new(&variants, &problem.init),
        relaxed: Relaxed::new(&variants, &goal, problem, &updates(domain, problem)),
        goal: &goal,
        deadline: started + opts.time_budget,
        max_nodes: opts.max_states.min(opts.max_memory / state_bytes).max(1),
        max_memory: opts.max_memory,
        state_bytes,
        packer,
        salt: 0,
    };
    let mut expanded = 0;
    let mut kept = 0;
    let mut peak_bytes = 0;
    let mut memory_full = false;
    let mut best: Option<(f64, Vec<PlanStep>)> = seeded.as_ref().map(|(c, s, _)| (*c, s.clone()));
    let mut history: Vec<(f64, f64)> = seeded.map(|(c, _, ms)| vec![(ms, c)]).unwrap_or_default();
    let mut complete = false;
    let mut full = false;
    // Each better plan: reported, kept in the history and as the best.
    let mut found = |cost: f64, steps: Vec<PlanStep>, best: &mut Option<(f64, Vec<PlanStep>)>| {
        let ms = started.elapsed().as_secs_f64() * 1e3;
        if let Some(f) = &opts.on_better {
            (f.0)(cost, ms);
        }
        history.push((ms, cost));
        *best = Some((cost, steps));
    };
    // FF's order: enforced hill-climbing first (fast where the estimate leads the way),
    // with most of the budget (CLIMB_SHARE); the complete passes after it. A goal of many
    // conjuncts is climbed to a few conjuncts at a time (the agenda); its plan is then
    // improved window by window for half the time left, since a search of the whole
    // problem rarely beats it.
    if best.is_none() {
        let climb_until = started + opts.time_budget.mul_f64(CLIMB_SHARE);
        let mut c = None;
        let many = serial::conjunct_count(&goal) >= serial::AGENDA_CONJUNCTS;
        if many {
            c = Some(search.agenda(climb_until, search.max_nodes)).filter(|c| c.plan.is_some());
        }
        let c = c.unwrap_or_else(|| {
            let init = problem.init.clone();
            search.climb(init, &goal, climb_until, search.max_nodes)
        });
        expanded += c.expanded;
        kept = kept.max(c.kept);
        if let Some((cost, mut path)) = c.plan {
            found(cost, search.steps(&path), &mut best);
            if many && !opts.first_only {
                // Greedy passes towards the whole goal first, bounded by the agenda's
                // plan: their estimates see every box at once, so they find the plans
                // that carry several boxes per drive, which windows of the agenda's
                // plan (one box after the other) rarely do; then the best plan's end
                // is re-planned, then its windows.
                let (now, end) = (Instant::now(), search.deadline);
                search.deadline = now + end.saturating_duration_since(now).mul_f64(GREEDY_SHARE);
                let mut bound = cost;
                while Instant::now() < search.deadline {
                    let r = search.greedy_restarts(bound);
                    expanded += r.expanded;
                    kept = kept.max(r.kept);
                    peak_bytes = peak_bytes.max(r.bytes);
                    // Each plan found bounds the next passes.
                    let Some((c, p)) = r.plan else { break };
                    found(c, search.steps(&p), &mut best);
                    (bound, path) = (c, p);
                }
                search.deadline = end;
                let mut better = |cost: f64, path: &Path| {
                    let steps = path
                        .iter()
                        .map(|&(v, c)| step_of(domain, problem, &variants[v as usize], c))
                        .collect();
                    found(cost, steps, &mut best)
                };
                let now = Instant::now();
                let until = now + search.deadline.saturating_duration_since(now) / 2;
                let path = search.improve_suffixes(path, until, &mut better);
                let now = Instant::now();
                let until = now + search.deadline.saturating_duration_since(now) / 2;
                search.improve(path, until, &mut better);
            }
        }
    }
    for weight in [f64::INFINITY, 5.0, 2.0, 1.0, 0.0] {
        if opts.first_only && best.is_some() {
            break;
        }
        let init = problem.init.clone();
        let bound = best.as_ref().map_or(f64::INFINITY, |b| b.0);
        let r = if weight.is_infinite() && best.is_none() {
            search.greedy_restarts(bound)
        } else {
            search.pass(init, &goal, weight, bound, search.max_nodes)
        };
        expanded += r.expanded;
        kept = kept.max(r.kept);
        peak_bytes = peak_bytes.max(r.bytes);
        full |= r.full;
        memory_full |= r.memory_full;
        if let Some((cost, path)) = r.plan
            && best.as_ref().is_none_or(|(c, _)| cost < *c - 1e-9)
        {
            found(cost, search.steps(&path), &mut best);
        }
        if !r.complete || (opts.first_only && best.is_some()) {
            break;
        }
        // A complete greedy pass without a plan searched everything reachable.
        if weight == 0.0 || best.is_none() {
            complete = true;
            break;
        }
    }
    let total_ms = started.elapsed().as_secs_f64() * 1e3;
    match best {
        Some((cost, steps)) => Ok(Plan {
            steps,
            cost,
            optimal: complete,
            improvements: history.len(),
            first_ms: history[0].0,
            history,
            ground_actions: variants.len(),
            kept_states: (kept, peak_bytes.max(kept * state_bytes)),
            expanded,
            total_ms,
        }),
        None if complete => Err(Unsolvable::Exhausted { expanded }),
        None if full => Err(Unsolvable::Memory {
            limit: if !memory_full {
                format!("state limit of {} states", opts.max_states)
            } else {
                format!("memory budget of {} MiB", opts.max_memory >> 20)
            },
            expanded,
            kept,
            state_bytes,
            ms: total_ms,
        }),
        None => Err(Unsolvable::Budget {
            expanded,
            ms: total_ms,
        }),
    }
}

/// The plan step of variant `var` at `cost`.
fn step_of(domain: &Domain, problem: &Problem, var: &Variant, cost: f64) -> PlanStep {
    let a = &domain.actions[var.action];
    PlanStep {
        skill: a.name.clone(),
        args: a
            .params
            .iter()
            .zip(&var.args)
            .map(|((n, _), o)| (n.clone(), problem.objects[*o as usize].id.clone()))
            .collect(),
        cost,
    }
}

/// Which variants may apply in a state: each is filed under one fact it requires (of
/// those false in the initial state if any, the one the fewest variants share), so
/// that only variants whose fact holds are checked.
struct Triggers {
    by_fact: KeyMap<Key, Vec<u32>>,
    always: Vec<u32>,
}

impl Triggers {
    fn new(variants: &[Variant], init: &State) -> Triggers {
        let mut uses: KeyMap<Key, usize> = KeyMap::default();
        for v in variants {
            for k in &v.required {
                *uses.entry(*k).or_default() += 1;
            }
        }
        let mut by_fact: KeyMap<Key, Vec<u32>> = KeyMap::default();
        let mut always = Vec::new();
        for (i, v) in variants.iter().enumerate() {
            // A fact false at the start first (the held box, not the box's kind).
            match v
                .required
                .iter()
                .min_by_key(|k| (init.holds(**k), uses[*k]))
            {
                Some(k) => by_fact.entry(*k).or_default().push(i as u32),
                None => always.push(i as u32),
            }
        }
        Triggers { by_fact, always }
    }

    /// The variants that apply in `s`, in index order.
    fn applicable(&self, variants: &[Variant], s: &State) -> Vec<u32> {
        let mut out: Vec<u32> = self
            .always
            .iter()
            .copied()
            .filter(|v| variants[*v as usize].pre.holds(s))
            .collect();
        for k in &s.facts {
            if let Some(vs) = self.by_fact.get(k) {
                out.extend(vs.iter().filter(|v| variants[**v as usize].pre.holds(s)));
            }
        }
        out.sort_unstable();
        out
    }
}

/// An expanded state.
struct Node {
    state: packed::Packed,
    /// (parent node, variant) — `None` for the initial state.
    parent: Option<(u32, u32)>,
    g: f64,
}

/// What one search pass found.
struct Pass {
    plan: Option<(f64, Path)>,
    expanded: usize,
    /// States kept at the end.
    kept: usize,
    /// The pass ran to its end (not stopped by a limit).
    complete: bool,
    /// It stopped because it kept as many states as the memory budget allows.
    full: bool,
    /// ... and because of the memory budget, not of the state limit.
    memory_full: bool,
    /// Its estimated memory when it ended [bytes].
    bytes: usize,
}

/// A plan as the search holds it: (variant, its cost) per step.
type Path = Vec<(u32, f64)>;

/// A state with how it was reached: (state, (parent node, variant), g).
type Reached = (State, Option<(u32, u32)>, f64);

/// A queued successor: (priority, g, unhelpfulness, newest first, parent node, variant).
type Entry = Reverse<(u64, u64, u32, u64, u32, u32)>;

/// Everything the passes share.
struct Search<'a> {
    domain: &'a Domain,
    problem: &'a Problem,
    variants: &'a [Variant],
    triggers: Triggers,
    relaxed: Relaxed<'a>,
    goal: &'a GCond,
    deadline: Instant,
    max_nodes: usize,
    /// The memory budget of a pass [bytes] (see [`Options::max_memory`]).
    max_memory: usize,
    /// Bytes per kept state.
    state_bytes: usize,
    /// The layout of kept states.
    packer: packed::Packer,
    /// How a pass breaks ties among equally good queue entries: 0 newest first, else
    /// in an order this number scrambles (a restart's other way through a plateau).
    salt: u64,
}

impl Search<'_> {
    /// `parent` with variant `v` applied.
    fn successor(&self, parent: &State, v: u32) -> State {
        let var = &self.variants[v as usize];
        let action = &self.domain.actions[var.action];
        let e = Eval {
            p: self.problem,
            s: parent,
        };
        let mut changes = Changes::default();
        e.effects(
            &mut Env::bind(&action.params, &var.args),
            &action.effect,
            &mut changes,
        );
        apply(parent, &changes)
    }

    /// The plan step of variant `v` at `cost`.
    fn step(&self, v: u32, cost: f64) -> PlanStep {
        step_of(self.domain, self.problem, &self.variants[v as usize], cost)
    }

    /// The path to node `i`.
    fn path(&self, nodes: &[Node], mut i: usize) -> Path {
        let mut path = Vec::new();
        while let Some((parent, v)) = nodes[i].parent {
            path.push((v, nodes[i].g - nodes[parent as usize].g));
            i = parent as usize;
        }
        path.reverse();
        path
    }

    /// The plan steps of `path`.
    fn steps(&self, path: &Path) -> Vec<PlanStep> {
        path.iter().map(|&(v, c)| self.step(v, c)).collect()
    }

    /// A pass's estimated memory with `nodes` kept states, `queued` queue entries and
    /// `seen` entries in its table of seen states.
    fn bytes(&self, nodes: usize, queued: usize, seen: usize) -> usize {
        nodes * self.state_bytes
            + queued * std::mem::size_of::<Entry>()
            + seen * (std::mem::size_of::<(u64, u32)>() + 8)
    }

    /// What variant `v` costs in `s` (1 where its cost is not a number ≥ 0).
    fn step_cost(&self, s: &State, v: u32) -> f64 {
        let c = self.variants[v as usize].cost.value(s);
        if c.is_finite() && c >= 0.0 { c } else { 1.0 }
    }

    /// Greedy passes from the initial state towards the goal, bounded by `bound`, with
    /// restarts rather than one long search: the first may keep [`RESTART_NODES`]
    /// states; one that outgrows them gives way to a pass that breaks ties in another
    /// order with twice as many, up to the state limit. Ends with the first pass that
    /// finds a plan, completes (nothing under the bound is left), fills the state limit
    /// or the memory budget, or meets the deadline; returns it, with the states every
    /// pass expanded and the most any kept.
    fn greedy_restarts(&mut self, bound: f64) -> Pass {
        let mut limit = RESTART_NODES.min(self.max_nodes);
        let (mut expanded, mut kept, mut bytes) = (0, 0, 0);
        loop {
            let from = self.problem.init.clone();
            let mut r = self.pass(from, self.goal, f64::INFINITY, bound, limit);
            expanded += r.expanded;
            kept = kept.max(r.kept);
            bytes = bytes.max(r.bytes);
            let last = r.plan.is_some()
                || r.complete
                || r.memory_full
                || limit >= self.max_nodes
                || Instant::now() > self.deadline;
            if last {
                self.salt = 0;
                (r.expanded, r.kept, r.bytes) = (expanded, kept, bytes);
                return r;
            }
            limit = (limit * 2).min(self.max_nodes);
            self.salt += 1;
        }
    }

    /// One best-first pass on g + weight·h (weight ∞: h alone; weight 0: uniform
    /// cost, whose first plan is optimal), pruning anything that cannot beat `bound`;
    /// ties go to the lower g, then the more helpful action, then the newest entry.
    /// The greedy pass also favours the heuristic's preferred actions: they go to a
    /// second queue, taken from in turn and 1000 times in a row after each new best
    /// estimate (as in Fast Downward's lazy greedy search).
    fn pass(
        &mut self,
        from: State,
        goal: &GCond,
        weight: f64,
        bound: f64,
        max_nodes: usize,
    ) -> Pass {
        let greedy = weight.is_infinite();
        let priority = |g: f64, h: f64| if greedy { h } else { g + weight * h }.to_bits();
        let hasher = BuildHasherDefault::<KeyHasher>::default();
        let mut nodes: Vec<Node> = Vec::new();
        let mut seen: KeyMap<u64, u32> = KeyMap::default();
        let (mut open, mut open_pref): (BinaryHeap<Entry>, BinaryHeap<Entry>) = Default::default();
        let mut order = 0u64;
        let (mut boost, mut turn, mut best_h) = (0u32, false, f64::INFINITY);
        let mut expanded = 0;
        // The initial state, before anything is queued: (state, parent link, g).
        let mut pending: Option<Reached> = Some((from, None, 0.0));
        loop {
            let (state, parent, g) = match pending.take() {
                Some(p) => p,
                None => {
                    let take_pref = !open_pref.is_empty() && (boost > 0 || turn || open.is_empty());
                    turn = !turn;
                    let entry = if take_pref {
                        boost = boost.saturating_sub(1);
                        open_pref.pop()
                    } else {
                        open.pop()
                    };
                    let Some(Reverse((_, g, _, _, p, v))) = entry else {
                        return Pass {
                            plan: None,
                            expanded,
                            kept: nodes.len(),
                            complete: true,
                            full: false,
                            memory_full: false,
                            bytes: self.bytes(nodes.len(), 0, seen.len()),
                        };
                    };
                    let g = f64::from_bits(g);
                    let parent = self.packer.unpack(&nodes[p as usize].state);
                    (self.successor(&parent, v), Some((p, v)), g)
                }
            };
            let bytes = self.bytes(nodes.len(), open.len() + open_pref.len(), seen.len());
            let memory_full = bytes >= self.max_memory;
            if Instant::now() > self.deadline || nodes.len() >= max_nodes || memory_full {
                return Pass {
                    plan: None,
                    expanded,
                    kept: nodes.len(),
                    complete: false,
                    full: nodes.len() >= max_nodes || memory_full,
                    memory_full,
                    bytes,
                };
            }
            let packed = self.packer.pack(&state);
            let fingerprint = hasher.hash_one(&packed);
            if let Some(&j) = seen.get(&fingerprint)
                && nodes[j as usize].state == packed
                && nodes[j as usize].g <= g + 1e-9
            {
                continue;
            }
            let i = nodes.len() as u32;
            seen.insert(fingerprint, i);
            expanded += 1;
            let at_goal = goal.holds(&state);
            nodes.push(Node {
                state: packed,
                parent,
                g,
            });
            let state = &state;
            if at_goal {
                return Pass {
                    plan: Some((g, self.path(&nodes, i as usize))),
                    expanded,
                    kept: nodes.len(),
                    complete: true,
                    full: false,
                    memory_full: false,
                    bytes: self.bytes(nodes.len(), open.len() + open_pref.len(), seen.len()),
                };
            }
            let (h, preferred) = if weight == 0.0 {
                (0.0, Vec::new())
            } else {
                match self.relaxed.estimate(state) {
                    Some(e) => (e.h, e.preferred),
                    None => continue,
                }
            };
            if greedy && h < best_h {
                best_h = h;
                boost += 1000;
            }
            for v in self.triggers.applicable(self.variants, state) {
                let gn = g + self.step_cost(state, v);
                if gn >= bound - 1e-9 {
                    continue;
                }
                order += 1;
                let enables = match preferred.binary_search_by_key(&v, |(p, _)| *p) {
                    Ok(k) if greedy => Some(preferred[k].1),
                    _ => None,
                };
                let unhelpful = enables.map_or(u32::MAX, |n| u32::MAX - 1 - n);
                // Newest first among equals: depth-first through plateaus.
                let tie = match self.salt {
                    0 => u64::MAX - order,
                    salt => crate::hash::scramble(order ^ salt.rotate_left(32)),
                };
                let entry = Reverse((priority(gn, h), gn.to_bits(), unhelpful, tie, i, v));
                if enables.is_some() {
                    open_pref.push(entry);
                }
                open.push(entry);
            }
        }
    }
}
