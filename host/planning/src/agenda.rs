//! The goal agenda: a first plan for a big problem one goal conjunct at a time.
//!
//! The conjuncts are the goal's, with a top-level `forall` over items unfolded into one
//! per item; quantifiers over other objects (`exists ?s - shelf`) may stay in them.
//!
//! When the goal is a conjunction of ground conditions and the problem has many items,
//! searching the whole state space at once is slow (the heuristic costs time in the
//! number of items, and plateaus grow with it). The agenda takes the conjuncts one by
//! one and plans each in a *projection*: the same problem and current state, but with
//! only the items the conjunct names among the objects actions may take — so grounding
//! and search see a handful of actions. A conjunct that names no item (a feeder to
//! fill) is tried with one item at a time; one that cannot be reached in its
//! projection (its target is full) is tried again with the items standing where it
//! names; one that still cannot is put back once. Conjuncts already reached are kept in
//! every later sub-goal, so a sub-plan never undoes them. The concatenated plan is
//! replayed against the full problem; it is valid, not optimal.

use crate::domain::Domain;
use crate::eval::{Env, Eval};
use crate::goal::Goal;
use crate::ground::{Compiler, Variant, ground as ground_actions};
use crate::problem::Problem;
use crate::search::{Options, PlanStep, plan_with};
use crate::state::{State, unkey};
use crate::validate::apply_step;
use skillhost_domain::{Condition, Effect, Term};
use std::collections::{BTreeSet, VecDeque};
use std::time::Instant;

/// Problems with more items than this get their first plan from the agenda (measured:
/// at 50 boxes the whole-problem search still finds one in tens of milliseconds, at 100
/// the published sort goal takes it seconds where the agenda takes ~70 ms).
pub const AGENDA_ITEMS: usize = 40;

/// Search time for a projection before the next, wider one is tried: this many times
/// the mean time of the sub-plans found so far (about a millisecond each), at least
/// [`MIN_NARROW`].
const NARROW_FACTOR: f64 = 8.0;
/// The least search time for a narrow projection.
const MIN_NARROW: std::time::Duration = std::time::Duration::from_millis(5);
/// A narrow projection's time before any sub-plan was found to measure by.
const FIRST_NARROW: std::time::Duration = std::time::Duration::from_millis(100);

/// The entity ids a condition names.
fn constants(c: &Condition, out: &mut BTreeSet<String>) {
    let mut terms = |ts: &[Term]| {
        for t in ts {
            if let Term::Const(id) = t {
                out.insert(id.clone());
            }
        }
    };
    match c {
        Condition::And(cs) | Condition::Or(cs) => cs.iter().for_each(|c| constants(c, out)),
        Condition::Not(c) | Condition::Forall(_, c) | Condition::Exists(_, c) => constants(c, out),
        Condition::Imply(a, b) => {
            constants(a, out);
            constants(b, out);
        }
        Condition::Atom(a) => terms(&a.args),
        Condition::Same(a, b) => terms(&[a.clone(), b.clone()]),
        Condition::Compare(..) => {}
    }
}

/// Whether every variable of `c` is bound by a quantifier inside it (numeric conditions
/// stay out of the agenda).
fn closed(c: &Condition, bound: &mut Vec<String>) -> bool {
    let term = |t: &Term, bound: &[String]| match t {
        Term::Var(v) => bound.contains(v),
        Term::Const(_) => true,
    };
    match c {
        Condition::And(cs) | Condition::Or(cs) => cs.iter().all(|c| closed(c, bound)),
        Condition::Not(c) => closed(c, bound),
        Condition::Imply(a, b) => closed(a, bound) && closed(b, bound),
        Condition::Atom(a) => a.args.iter().all(|t| term(t, bound)),
        Condition::Same(a, b) => term(a, bound) && term(b, bound),
        Condition::Compare(..) => false,
        Condition::Forall(vs, c) | Condition::Exists(vs, c) => {
            let n = bound.len();
            bound.extend(vs.iter().map(|v| v.name.clone()));
            let ok = closed(c, bound);
            bound.truncate(n);
            ok
        }
    }
}

fn subst_term(t: &Term, var: &str, id: &str) -> Term {
    match t {
        Term::Var(v) if v == var => Term::Const(id.to_string()),
        other => other.clone(),
    }
}

/// `c` with `?var` replaced by entity `id` (except under a quantifier that binds it
/// again).
fn subst(c: &Condition, var: &str, id: &str) -> Condition {
    let atom = |a: &skillhost_domain::Atom| skillhost_domain::Atom {
        args: a.args.iter().map(|t| subst_term(t, var, id)).collect(),
        ..a.clone()
    };
    match c {
        Condition::And(cs) => Condition::And(cs.iter().map(|c| subst(c, var, id)).collect()),
        Condition::Or(cs) => Condition::Or(cs.iter().map(|c| subst(c, var, id)).collect()),
        Condition::Not(c) => Condition::Not(Box::new(subst(c, var, id))),
        Condition::Imply(a, b) => {
            Condition::Imply(Box::new(subst(a, var, id)), Box::new(subst(b, var, id)))
        }
        Condition::Atom(a) => Condition::Atom(atom(a)),
        Condition::Same(a, b) => Condition::Same(subst_term(a, var, id), subst_term(b, var, id)),
        Condition::Compare(..) => c.clone(),
        Condition::Forall(vs, _) | Condition::Exists(vs, _) if vs.iter().any(|v| v.name == var) => {
            c.clone()
        }
        Condition::Forall(vs, b) => Condition::Forall(vs.clone(), Box::new(subst(b, var, id))),
        Condition::Exists(vs, b) => Condition::Exists(vs.clone(), Box::new(subst(b, var, id))),
    }
}

/// The goal's conjuncts, with a top-level `forall` over items unfolded into one
/// conjunct per item (the published sort goal: one per box).
fn conjuncts_of(problem: &Problem, c: &Condition, out: &mut Vec<Condition>) {
    match c {
        Condition::And(cs) => cs.iter().for_each(|c| conjuncts_of(problem, c, out)),
        Condition::Forall(vs, body) if vs.len() == 1 && item_kind(problem, &vs[0].type_name) => {
            for o in problem.members(&vs[0].type_name) {
                let id = &problem.objects[*o as usize].id;
                conjuncts_of(problem, &subst(body, &vs[0].name, id), out);
            }
        }
        other => out.push(other.clone()),
    }
}

/// The location types a conjunct's quantifiers range over (its sub-goal may need any of
/// their members: "on some shelf that takes full boxes").
fn quantified_locations(problem: &Problem, c: &Condition, out: &mut BTreeSet<String>) {
    match c {
        Condition::And(cs) | Condition::Or(cs) => cs
            .iter()
            .for_each(|c| quantified_locations(problem, c, out)),
        Condition::Not(c) => quantified_locations(problem, c, out),
        Condition::Imply(a, b) => {
            quantified_locations(problem, a, out);
            quantified_locations(problem, b, out);
        }
        Condition::Forall(vs, c) | Condition::Exists(vs, c) => {
            for v in vs {
                if problem.types.is_a(&v.type_name, "location") {
                    out.insert(v.type_name.clone());
                }
            }
            quantified_locations(problem, c, out);
        }
        Condition::Atom(_) | Condition::Same(..) | Condition::Compare(..) => {}
    }
}

fn holds(problem: &Problem, state: &State, c: &Condition) -> bool {
    Eval {
        p: problem,
        s: state,
    }
    .holds(&mut Env::default(), c)
}

/// The locations a projection for `allowed` items and conjunct entities `ids` needs:
/// those the conjunct names, where the items are, where the robot is and what rides on
/// it. `None` (all locations) for a wide projection.
fn locations_for(
    problem: &Problem,
    state: &State,
    c: &Condition,
    ids: &BTreeSet<String>,
    allowed: &BTreeSet<u16>,
) -> BTreeSet<u16> {
    let locations: BTreeSet<u16> = problem.members("location").iter().copied().collect();
    let mut out: BTreeSet<u16> = ids
        .iter()
        .filter_map(|id| problem.object(id))
        .filter(|o| locations.contains(o))
        .collect();
    for args in problem.facts_of(state, "at") {
        if args.first().is_some_and(|o| allowed.contains(o)) {
            out.extend(args.get(1));
        }
    }
    for pred in ["robot-at", "on-robot"] {
        for args in problem.facts_of(state, pred) {
            out.extend(args.first());
        }
    }
    let mut kinds = BTreeSet::new();
    quantified_locations(problem, c, &mut kinds);
    for k in kinds {
        out.extend(problem.members(&k));
    }
    out
}

/// `problem` at `state` with only the objects `keep` accepts among its items and
/// locations: actions and quantifiers range over those, and facts and fluents about the
/// others are dropped (no action of the projection can touch them), so grounding and
/// the heuristic stay small.
fn projection(problem: &Problem, state: &State, keep: impl Fn(u16) -> bool + Copy) -> Problem {
    let mut p = problem.clone();
    p.init = State {
        facts: state
            .facts
            .iter()
            .copied()
            .filter(|k| unkey(*k).1.into_iter().all(keep))
            .collect(),
        nums: state
            .nums
            .iter()
            .copied()
            .filter(|(k, _)| unkey(*k).1.into_iter().all(keep))
            .collect(),
    };
    p.restrict(keep);
    p
}

/// What a projection keeps: every object but the items not in `allowed` and (when
/// `places` is given) the locations not in it.
fn keeper<'a>(
    items: &'a BTreeSet<u16>,
    locations: &'a BTreeSet<u16>,
    allowed: &'a BTreeSet<u16>,
    places: Option<&'a BTreeSet<u16>>,
) -> impl Fn(u16) -> bool + Copy + 'a {
    move |o| {
        if items.contains(&o) {
            return allowed.contains(&o);
        }
        match places {
            Some(p) if locations.contains(&o) => p.contains(&o),
            _ => true,
        }
    }
}

/// Whether `kind` overlaps the item types (an item could be of it).
fn item_kind(problem: &Problem, kind: &str) -> bool {
    problem.types.is_a(kind, "item") || problem.types.is_a("item", kind)
}

fn cond_quantifies_items(problem: &Problem, c: &Condition) -> bool {
    match c {
        Condition::And(cs) | Condition::Or(cs) => {
            cs.iter().any(|c| cond_quantifies_items(problem, c))
        }
        Condition::Not(c) => cond_quantifies_items(problem, c),
        Condition::Imply(a, b) => {
            cond_quantifies_items(problem, a) || cond_quantifies_items(problem, b)
        }
        Condition::Forall(vs, c) | Condition::Exists(vs, c) => {
            vs.iter().any(|v| item_kind(problem, &v.type_name)) || cond_quantifies_items(problem, c)
        }
        Condition::Atom(_) | Condition::Same(..) | Condition::Compare(..) => false,
    }
}

fn effect_quantifies_items(problem: &Problem, e: &Effect) -> bool {
    match e {
        Effect::And(es) => es.iter().any(|e| effect_quantifies_items(problem, e)),
        Effect::When(c, e) => {
            cond_quantifies_items(problem, c) || effect_quantifies_items(problem, e)
        }
        Effect::Forall(vs, e) => {
            vs.iter().any(|v| item_kind(problem, &v.type_name))
                || effect_quantifies_items(problem, e)
        }
        Effect::Add(_) | Effect::Delete(_) | Effect::Update(..) => false,
    }
}

/// The grounding the agenda's projections share: the variants of every action that
/// neither takes an item nor quantifies over items (e.g. `drive-to`, whose effect ranges
/// over every location) are the same in every projection with the same locations that
/// watches the same symbols for negative conditions, so they are ground once for each.
type SharedVariants =
    std::collections::HashMap<(Vec<usize>, Vec<u16>), std::sync::Arc<Vec<Variant>>>;

pub(crate) struct GroundCache {
    /// The actions ground per projection.
    item_actions: Domain,
    /// Their indices in the whole domain.
    item_index: Vec<usize>,
    shared: Domain,
    shared_index: Vec<usize>,
    /// By (watched symbols, the projection's locations).
    fixed: parking_lot::Mutex<SharedVariants>,
}

impl GroundCache {
    fn new(domain: &Domain, problem: &Problem) -> GroundCache {
        let (shared, item_actions): (Vec<_>, Vec<_>) =
            domain.actions.iter().enumerate().partition(|(_, a)| {
                !a.params.iter().any(|(_, k)| item_kind(problem, k))
                    && !cond_quantifies_items(problem, &a.pre)
                    && !effect_quantifies_items(problem, &a.effect)
            });
        let part = |v: Vec<(usize, &crate::domain::Action)>| {
            let index = v.iter().map(|(i, _)| *i).collect();
            let actions = v.into_iter().map(|(_, a)| a.clone()).collect();
            (
                Domain {
                    actions,
                    excluded: Vec::new(),
                },
                index,
            )
        };
        let ((shared, shared_index), (item_actions, item_index)) =
            (part(shared), part(item_actions));
        GroundCache {
            item_actions,
            item_index,
            shared,
            shared_index,
            fixed: Default::default(),
        }
    }

    /// Every variant of the projection `problem`: the shared ones for `watched`
    /// (ground on first use) and those of the actions that take or range over items.
    pub(crate) fn variants(
        &self,
        problem: &Problem,
        compiler: &Compiler,
        watched: &[usize],
    ) -> Vec<Variant> {
        let renumber = |mut v: Vec<Variant>, index: &[usize]| {
            for x in &mut v {
                x.action = index[x.action];
            }
            v
        };
        let shared = {
            let mut map = self.fixed.lock();
            map.entry((watched.to_vec(), problem.members("location").to_vec()))
                .or_insert_with(|| {
                    let v = ground_actions(&self.shared, problem, compiler, watched);
                    std::sync::Arc::new(renumber(v, &self.shared_index))
                })
                .clone()
        };
        let mut all = shared.as_ref().clone();
        all.extend(renumber(
            ground_actions(&self.item_actions, problem, compiler, watched),
            &self.item_index,
        ));
        all
    }
}

/// Whether some effect of action `a` makes `(name x)` true (`add`) or false for an
/// item `x`.
fn produces_for_item(
    problem: &Problem,
    a: &crate::domain::Action,
    e: &Effect,
    name: &str,
    add: bool,
) -> bool {
    let on_item = |atom: &skillhost_domain::Atom| match atom.args.first() {
        Some(Term::Var(v)) => a
            .params
            .iter()
            .find(|(p, _)| p == v)
            .is_none_or(|(_, kind)| {
                problem.types.is_a(kind, "item") || problem.types.is_a("item", kind)
            }),
        Some(Term::Const(id)) => problem
            .object(id)
            .is_some_and(|o| problem.members("item").contains(&o)),
        None => false,
    };
    match e {
        Effect::And(es) => es
            .iter()
            .any(|e| produces_for_item(problem, a, e, name, add)),
        Effect::Add(at) => add && at.name == name && on_item(at),
        Effect::Delete(at) => !add && at.name == name && on_item(at),
        Effect::When(_, e) | Effect::Forall(_, e) => produces_for_item(problem, a, e, name, add),
        Effect::Update(..) => false,
    }
}

/// Whether some effect of `e` makes `(name ...)` true (`add`) or false.
fn produces(e: &Effect, name: &str, add: bool) -> bool {
    match e {
        Effect::And(es) => es.iter().any(|e| produces(e, name, add)),
        Effect::Add(a) => add && a.name == name,
        Effect::Delete(a) => !add && a.name == name,
        Effect::When(_, e) | Effect::Forall(_, e) => produces(e, name, add),
        Effect::Update(..) => false,
    }
}

/// The literal a ground conjunct asks for: (predicate, arguments, positive).
fn literal(c: &Condition) -> Option<(&str, Vec<&str>, bool)> {
    let (a, positive) = match c {
        Condition::Atom(a) => (a, true),
        Condition::Not(inner) => match inner.as_ref() {
            Condition::Atom(a) => (a, false),
            _ => return None,
        },
        _ => return None,
    };
    let args = a
        .args
        .iter()
        .map(|t| match t {
            Term::Const(id) => Some(id.as_str()),
            Term::Var(_) => None,
        })
        .collect::<Option<Vec<_>>>()?;
    Some((&a.name, args, positive))
}

/// The items to try, one at a time, for conjunct `c` that names none: first those that
/// meet every condition an action achieving `c` puts on its item parameter and that no
/// action can bring about (e.g. a box must be full to fill a feeder, and nothing fills
/// a box), then the rest.
fn candidates(
    domain: &Domain,
    problem: &Problem,
    state: &State,
    c: &Condition,
    items: &BTreeSet<u16>,
) -> Vec<u16> {
    let Some((name, _, positive)) = literal(c) else {
        return items.iter().copied().collect();
    };
    let mut fixed: Vec<(String, bool, &str)> = Vec::new(); // (predicate, positive, parameter)
    for a in domain
        .actions
        .iter()
        .filter(|a| produces(&a.effect, name, positive))
    {
        let parts: Vec<&Condition> = match &a.pre {
            Condition::And(cs) => cs.iter().collect(),
            c => vec![c],
        };
        for (param, kind) in &a.params {
            if !problem.types.is_a(kind, "item") {
                continue;
            }
            for p in &parts {
                let Some((pred, pos, var)) = (match p {
                    Condition::Atom(at) => Some((at, true)),
                    Condition::Not(inner) => match inner.as_ref() {
                        Condition::Atom(at) => Some((at, false)),
                        _ => None,
                    },
                    _ => None,
                })
                .and_then(|(at, pos)| match at.args.as_slice() {
                    [Term::Var(v)] if v == param => Some((&at.name, pos, v.as_str())),
                    _ => None,
                }) else {
                    continue;
                };
                // A condition some action brings about can be arranged on the way.
                if !domain
                    .actions
                    .iter()
                    .any(|b| produces_for_item(problem, b, &b.effect, pred, pos))
                {
                    fixed.push((pred.clone(), pos, var));
                }
            }
        }
    }
    let meets = |o: u16| {
        let id = &problem.objects[o as usize].id;
        fixed.iter().all(|(pred, pos, _)| {
            let atom = Condition::Atom(skillhost_domain::Atom {
                name: pred.clone(),
                args: vec![Term::Const(id.clone())],
                offset: 0,
            });
            holds(problem, state, &atom) == *pos
        })
    };
    let (first, rest): (Vec<u16>, Vec<u16>) = items.iter().copied().partition(|o| meets(*o));
    first.into_iter().chain(rest).collect()
}

/// The search time for a projection that may not reach its conjunct.
fn narrow_budget(found: u32, found_time: f64) -> std::time::Duration {
    if found == 0 {
        return FIRST_NARROW;
    }
    let mean = found_time / f64::from(found);
    MIN_NARROW.max(std::time::Duration::from_secs_f64(NARROW_FACTOR * mean))
}

/// A first plan for `goal` by the agenda, or `None` when the goal is not a ground
/// conjunction or a conjunct cannot be reached this way.
pub(crate) fn agenda(
    domain: &Domain,
    problem: &Problem,
    goal: &Goal,
    opts: &Options,
) -> Option<Vec<PlanStep>> {
    let started = Instant::now();
    let mut conjuncts = Vec::new();
    conjuncts_of(problem, &goal.condition, &mut conjuncts);
    if !conjuncts
        .iter()
        .all(|c| closed(c, &mut Vec::new()) && !cond_quantifies_items(problem, c))
    {
        return None;
    }
    let items: BTreeSet<u16> = problem.members("item").iter().copied().collect();
    let locations: BTreeSet<u16> = problem.members("location").iter().copied().collect();
    // Each conjunct with the entities and the items it names.
    let named = |c: &Condition| {
        let mut ids = BTreeSet::new();
        constants(c, &mut ids);
        let mine: BTreeSet<u16> = ids
            .iter()
            .filter_map(|id| problem.object(id))
            .filter(|o| items.contains(o))
            .collect();
        (c.clone(), ids, mine)
    };
    // Conjuncts that name entities are agenda entries; the others (the robot's own
    // state, e.g. hand-empty) go into every sub-goal.
    let (entries, always): (Vec<_>, Vec<_>) = conjuncts
        .iter()
        .map(named)
        .partition(|(_, ids, _)| !ids.is_empty());
    let always: Vec<Condition> = always.into_iter().map(|(c, _, _)| c).collect();
    let mut queue: VecDeque<_> = entries.into_iter().collect();
    let cache = GroundCache::new(domain, problem);
    let mut state = problem.init.clone();
    let mut steps = Vec::new();
    let mut reached: Vec<(Condition, BTreeSet<u16>)> = Vec::new();
    // Rounds: a conjunct whose narrow projection fails waits at the back of the queue
    // (its target may have room once others moved); only after a whole round without
    // progress are wide projections tried, and after a whole wide round the agenda
    // gives up.
    let (mut stalled, mut wide) = (0usize, false);
    let (mut found, mut found_time) = (0u32, 0.0f64);
    while let Some((c, ids, mine)) = queue.pop_front() {
        if holds(problem, &state, &c) {
            reached.push((c, mine));
            continue;
        }
        // Candidate projections (items, whether it sees only the locations it needs):
        // the items it names (or each item, for a conjunct that names none); in a wide
        // round also those where it points, with every location (room for what has to
        // make way).
        let mut tries: Vec<(BTreeSet<u16>, bool)> = if mine.is_empty() {
            candidates(domain, problem, &state, &c, &items)
                .into_iter()
                .map(|o| (BTreeSet::from([o]), true))
                .collect()
        } else {
            // Where it points: the locations it names or quantifies over.
            let mut wider = mine.clone();
            let mut places: Vec<u16> = ids
                .iter()
                .filter_map(|id| problem.object(id))
                .filter(|o| !items.contains(o))
                .collect();
            let mut kinds = BTreeSet::new();
            quantified_locations(problem, &c, &mut kinds);
            for k in &kinds {
                places.extend(problem.members(k));
            }
            for loc in places {
                wider.extend(problem.items_at(&state, loc));
            }
            if wide {
                vec![(mine.clone(), true), (wider, false)]
            } else {
                vec![(mine.clone(), true)]
            }
        };
        let mut done = false;
        for (allowed, local) in tries.drain(..) {
            let places = local.then(|| locations_for(problem, &state, &c, &ids, &allowed));
            let left = opts.time_budget.saturating_sub(started.elapsed());
            if left.is_zero() {
                return None;
            }
            // Keep what is reached for the items this projection can move.
            let keep = reached
                .iter()
                .filter(|(_, theirs)| theirs.iter().all(|o| allowed.contains(o)))
                .map(|(r, _)| r.clone());
            let sub_goal = Goal {
                condition: Condition::And(
                    std::iter::once(c.clone())
                        .chain(keep)
                        .chain(always.iter().cloned())
                        .collect(),
                ),
                source: String::new(),
            };
            let sub = projection(
                problem,
                &state,
                keeper(&items, &locations, &allowed, places.as_ref()),
            );
            // A projection that cannot reach its conjunct (its target is full) is not
            // always proven so quickly: narrow ones get a small budget.
            let sub_opts = Options {
                time_budget: if local {
                    left.min(narrow_budget(found, found_time))
                } else {
                    left
                },
                first_only: true,
                ..opts.clone()
            };
            let t0 = Instant::now();
            if let Ok(p) = plan_with(domain, &sub, &sub_goal, &sub_opts, Some(&cache)) {
                found += 1;
                found_time += t0.elapsed().as_secs_f64();
                for s in p.steps {
                    let (next, _) = apply_step(domain, problem, &state, &s).ok()?;
                    state = next;
                    steps.push(s);
                }
                done = true;
                break;
            }
        }
        if done {
            reached.push((c, mine));
            (stalled, wide) = (0, false);
        } else {
            queue.push_back((c, ids, mine));
            stalled += 1;
            if stalled > queue.len() {
                if wide {
                    return None;
                }
                (stalled, wide) = (0, true);
            }
        }
    }
    // The robot's own conjuncts, with everything else kept.
    if !always.iter().all(|c| holds(problem, &state, c)) {
        let none = BTreeSet::new();
        let sub = projection(problem, &state, keeper(&items, &locations, &none, None));
        let all = Options {
            first_only: true,
            ..opts.clone()
        };
        let p = plan_with(domain, &sub, goal, &all, Some(&cache)).ok()?;
        for s in p.steps {
            let (next, _) = apply_step(domain, problem, &state, &s).ok()?;
            state = next;
            steps.push(s);
        }
    }
    holds(problem, &state, &goal.condition).then_some(steps)
}
