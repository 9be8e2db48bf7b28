//! The planner: forward search over ground actions. A greedy best-first search (goal
//! distance = failing goal conditions) finds a first plan fast; then a uniform-cost
//! search, pruned by the best cost so far, improves it until it is proven optimal or
//! the time budget ends.

use crate::domain::Domain;
use crate::eval::{Changes, Env, Eval, apply};
use crate::goal::Goal;
use crate::problem::Problem;
use crate::state::State;
use serde::Serialize;
use skillhost_domain::{Condition, Effect};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::time::{Duration, Instant};

/// Search limits.
#[derive(Debug, Clone)]
pub struct Options {
    /// Wall-clock budget for the whole search.
    pub time_budget: Duration,
    /// Most states kept.
    pub max_states: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            time_budget: Duration::from_secs(2),
            max_states: 2_000_000,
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
    /// The budget ended first.
    #[error("no plan found within the budget ({expanded} states searched in {ms:.0} ms)")]
    Budget {
        /// States expanded.
        expanded: usize,
        /// Time spent [ms].
        ms: f64,
    },
}

/// An action with its arguments bound.
struct Ground<'d> {
    action: usize,
    args: Vec<u16>,
    env: Env<'d>,
}

fn ground<'d>(domain: &'d Domain, p: &Problem) -> Vec<Ground<'d>> {
    let mut out = Vec::new();
    for (i, a) in domain.actions.iter().enumerate() {
        let mut combos: Vec<Vec<u16>> = vec![Vec::new()];
        for (_, kind) in &a.params {
            let objs: Vec<u16> = p.members(kind).to_vec();
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    objs.iter().map(move |o| {
                        let mut c = c.clone();
                        c.push(*o);
                        c
                    })
                })
                .collect();
        }
        for args in combos {
            out.push(Ground {
                env: Env::bind(&a.params, &args),
                action: i,
                args,
            });
        }
    }
    out
}

/// Failing goal conditions: conjunctions and universals counted per part.
fn distance<'n>(e: &Eval<'_>, env: &mut Env<'n>, c: &'n Condition) -> usize {
    match c {
        Condition::And(cs) => cs.iter().map(|c| distance(e, env, c)).sum(),
        Condition::Forall(vars, inner) => {
            let mut n = 0;
            count_failing(e, env, vars, inner, &mut n);
            n
        }
        c => usize::from(!e.holds(env, c)),
    }
}

fn count_failing<'n>(
    e: &Eval<'_>,
    env: &mut Env<'n>,
    vars: &'n [skillhost_domain::TypedVar],
    inner: &'n Condition,
    n: &mut usize,
) {
    let Some((first, rest)) = vars.split_first() else {
        *n += distance(e, env, inner);
        return;
    };
    for &o in e.p.members(&first.type_name) {
        env.push(&first.name, o);
        count_failing(e, env, rest, inner, n);
        env.pop();
    }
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

struct Node {
    state: State,
    parent: Option<(usize, usize, f64)>,
    g: f64,
}

fn extract(
    nodes: &[Node],
    mut i: usize,
    ground: &[Ground],
    domain: &Domain,
    p: &Problem,
) -> Vec<PlanStep> {
    let mut steps = Vec::new();
    while let Some((parent, g, cost)) = nodes[i].parent {
        let a = &domain.actions[ground[g].action];
        steps.push(PlanStep {
            skill: a.name.clone(),
            args: a
                .params
                .iter()
                .zip(&ground[g].args)
                .map(|((n, _), o)| (n.clone(), p.objects[*o as usize].id.clone()))
                .collect(),
            cost,
        });
        i = parent;
    }
    steps.reverse();
    steps
}

/// Successors of `s`: (ground action index, cost, next state).
fn successors(
    domain: &Domain,
    p: &Problem,
    ground: &[Ground],
    s: &State,
) -> Vec<(usize, f64, State)> {
    let e = Eval { p, s };
    let mut out = Vec::new();
    for (i, g) in ground.iter().enumerate() {
        let a = &domain.actions[g.action];
        let mut env = g.env.clone();
        if !e.holds(&mut env, &a.pre) {
            continue;
        }
        let cost = e.num(&mut env, &a.cost);
        let cost = if cost.is_finite() && cost >= 0.0 {
            cost
        } else {
            1.0
        };
        let mut changes = Changes::default();
        e.effects(&mut env, &a.effect, &mut changes);
        let next = apply(s, &changes);
        if &next != s {
            out.push((i, cost, next));
        }
    }
    out
}

/// Plans `goal` in `domain` from `problem`'s initial state.
pub fn plan(
    domain: &Domain,
    problem: &Problem,
    goal: &Goal,
    opts: &Options,
) -> Result<Plan, Unsolvable> {
    let started = Instant::now();
    let deadline = started + opts.time_budget;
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
    let ground = ground(domain, problem);
    let is_goal = |s: &State| Eval { p: problem, s }.holds(&mut Env::default(), &goal.condition);
    let h = |s: &State| {
        distance(
            &Eval { p: problem, s },
            &mut Env::default(),
            &goal.condition,
        ) as f64
    };
    let mut expanded = 0;
    let mut best: Option<(f64, Vec<PlanStep>)> = None;
    let mut first_ms = 0.0;
    let mut improvements = 0;
    let mut complete = false;
    // Greedy first (weight ∞), then weighted A* with falling weights, then uniform cost
    // (weight 0) to prove the best plan optimal; each pruned by the best cost so far.
    for weight in [f64::INFINITY, 5.0, 2.0, 1.0, 0.0] {
        let r = weighted_astar(
            domain,
            problem,
            &ground,
            weight,
            &h,
            &is_goal,
            best.as_ref().map(|b| b.0),
            deadline,
            opts.max_states,
        );
        expanded += r.expanded;
        if let Some((cost, steps)) = r.plan
            && best.as_ref().is_none_or(|(c, _)| cost < *c - 1e-9)
        {
            if best.is_none() {
                first_ms = started.elapsed().as_secs_f64() * 1e3;
            }
            best = Some((cost, steps));
            improvements += 1;
        }
        if !r.complete {
            break;
        }
        if weight == 0.0 {
            complete = true;
        }
    }
    let total_ms = started.elapsed().as_secs_f64() * 1e3;
    match best {
        Some((cost, steps)) => Ok(Plan {
            steps,
            cost,
            optimal: complete,
            improvements,
            expanded,
            first_ms,
            total_ms,
        }),
        None if complete => Err(Unsolvable::Exhausted { expanded }),
        None => Err(Unsolvable::Budget {
            expanded,
            ms: total_ms,
        }),
    }
}

/// What one search pass found.
struct Pass {
    plan: Option<(f64, Vec<PlanStep>)>,
    expanded: usize,
    /// The pass ran to its end (not stopped by the budget).
    complete: bool,
}

/// Best-first search on g + weight·h (weight ∞: h alone, ties by g), pruning states
/// that cannot beat `bound`. With weight 0 it is uniform-cost search and its first
/// plan is optimal; with `bound` it then proves the bound optimal when it finds none.
#[allow(
    clippy::too_many_arguments,
    reason = "one search, its inputs spelled out"
)]
fn weighted_astar(
    domain: &Domain,
    problem: &Problem,
    ground: &[Ground<'_>],
    weight: f64,
    h: &dyn Fn(&State) -> f64,
    is_goal: &dyn Fn(&State) -> bool,
    bound: Option<f64>,
    deadline: Instant,
    max_states: usize,
) -> Pass {
    let f = |g: f64, hv: f64| {
        if weight.is_infinite() {
            (hv, g)
        } else {
            (g + weight * hv, g)
        }
    };
    let key = |(a, b): (f64, f64)| (a.to_bits(), b.to_bits());
    let bound = bound.unwrap_or(f64::INFINITY);
    let mut nodes = vec![Node {
        state: problem.init.clone(),
        parent: None,
        g: 0.0,
    }];
    let mut g_best: HashMap<State, f64> = HashMap::from([(problem.init.clone(), 0.0)]);
    let mut open = BinaryHeap::from([Reverse((key(f(0.0, h(&problem.init))), 0usize))]);
    let mut expanded = 0;
    while let Some(Reverse((_, i))) = open.pop() {
        if Instant::now() > deadline || nodes.len() > max_states {
            return Pass {
                plan: None,
                expanded,
                complete: false,
            };
        }
        let g = nodes[i].g;
        if g_best.get(&nodes[i].state).is_some_and(|b| *b < g - 1e-9) {
            continue;
        }
        expanded += 1;
        let s = nodes[i].state.clone();
        if is_goal(&s) {
            return Pass {
                plan: Some((g, extract(&nodes, i, ground, domain, problem))),
                expanded,
                complete: true,
            };
        }
        for (gi, cost, next) in successors(domain, problem, ground, &s) {
            let gn = g + cost;
            if gn >= bound - 1e-9 || g_best.get(&next).is_some_and(|b| *b <= gn + 1e-9) {
                continue;
            }
            let hn = h(&next);
            g_best.insert(next.clone(), gn);
            nodes.push(Node {
                state: next,
                parent: Some((i, gi, cost)),
                g: gn,
            });
            // Non-negative f64 values order like their bits.
            open.push(Reverse((key(f(gn, hn)), nodes.len() - 1)));
        }
    }
    Pass {
        plan: None,
        expanded,
        complete: true,
    }
}
