//! Replaying a plan in the planning model: every step's preconditions, then the goal.

use crate::domain::Domain;
use crate::eval::{Changes, Env, Eval, apply};
use crate::goal::Goal;
use crate::problem::Problem;
use crate::search::PlanStep;
use crate::state::State;

/// Replays `steps` from `problem`'s initial state as far as they apply: the number of
/// steps that did, the state and cost after them, and why the next one did not (if one
/// did not).
pub fn replay(
    domain: &Domain,
    problem: &Problem,
    steps: &[PlanStep],
) -> (usize, State, f64, Option<String>) {
    let mut state = problem.init.clone();
    let mut cost = 0.0;
    for (i, step) in steps.iter().enumerate() {
        match apply_step(domain, problem, &state, step) {
            Ok((next, c)) => {
                state = next;
                cost += c;
            }
            Err(why) => {
                return (
                    i,
                    state,
                    cost,
                    Some(format!("step {} {step}: {why}", i + 1)),
                );
            }
        }
    }
    (steps.len(), state, cost, None)
}

/// `step` applied to `state`: the next state and the step's cost, or why it does not
/// apply.
pub(crate) fn apply_step(
    domain: &Domain,
    problem: &Problem,
    state: &State,
    step: &PlanStep,
) -> Result<(State, f64), String> {
    let action = domain
        .actions
        .iter()
        .find(|a| a.name == step.skill)
        .ok_or_else(|| format!("no skill `{}` in the domain", step.skill))?;
    if action.params.len() != step.args.len() {
        return Err(format!(
            "`{}` takes {} arguments",
            action.name,
            action.params.len()
        ));
    }
    let mut args = Vec::with_capacity(step.args.len());
    for ((_, kind), (_, id)) in action.params.iter().zip(&step.args) {
        let o = problem
            .object(id)
            .ok_or_else(|| format!("no entity `{id}`"))?;
        if !problem.members(kind).contains(&o) {
            return Err(format!("`{id}` is not a `{kind}`"));
        }
        args.push(o);
    }
    let e = Eval {
        p: problem,
        s: state,
    };
    let mut env = Env::bind(&action.params, &args);
    if !e.holds(&mut env, &action.pre) {
        return Err(format!(
            "preconditions do not hold: {}",
            e.why_not(&mut env, &action.pre)
        ));
    }
    let cost = e.num(&mut env, &action.cost);
    let mut changes = Changes::default();
    e.effects(&mut env, &action.effect, &mut changes);
    Ok((apply(state, &changes), cost))
}

/// The bindings of `skill`'s parameters whose preconditions hold in `problem`'s initial
/// state, given `args` (by parameter, `None` = open), each complete, in id order.
pub fn bindings(
    domain: &Domain,
    problem: &Problem,
    skill: &str,
    args: &[(String, Option<String>)],
) -> Result<Vec<Vec<(String, String)>>, String> {
    let action = domain
        .actions
        .iter()
        .find(|a| a.name == skill)
        .ok_or_else(|| format!("`{skill}` is not in the planning domain"))?;
    let mut combos: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for (name, kind) in &action.params {
        let given = args
            .iter()
            .find(|(n, _)| n == name)
            .and_then(|(_, v)| v.clone());
        let choices: Vec<String> = match given {
            Some(id) => vec![id],
            None => problem
                .members(kind)
                .iter()
                .map(|o| problem.objects[*o as usize].id.clone())
                .collect(),
        };
        combos = combos
            .into_iter()
            .flat_map(|c| {
                choices.iter().map(move |id| {
                    let mut c = c.clone();
                    c.push((name.clone(), id.clone()));
                    c
                })
            })
            .collect();
    }
    Ok(combos
        .into_iter()
        .filter(|c| {
            let step = PlanStep {
                skill: skill.to_string(),
                args: c.clone(),
                cost: 0.0,
            };
            apply_step(domain, problem, &problem.init, &step).is_ok()
        })
        .collect())
}

/// `steps` with each one's cost in the state it is applied in (as the planner's plans
/// carry them), or why a step does not apply.
pub fn with_costs(
    domain: &Domain,
    problem: &Problem,
    steps: &[PlanStep],
) -> Result<Vec<PlanStep>, String> {
    let mut state = problem.init.clone();
    let mut out = Vec::with_capacity(steps.len());
    for (i, step) in steps.iter().enumerate() {
        let (next, cost) = apply_step(domain, problem, &state, step)
            .map_err(|why| format!("step {} {step}: {why}", i + 1))?;
        state = next;
        out.push(PlanStep {
            cost,
            ..step.clone()
        });
    }
    Ok(out)
}

/// Replays `steps` from `problem`'s initial state: each step's skill must be in the
/// domain, its arguments entities of the right kinds, its preconditions true; the goal
/// must hold at the end. The plan's cost, or what failed first ("step 3 (place-at
/// BOX-2 SHELF-2): preconditions do not hold").
pub fn validate(
    domain: &Domain,
    problem: &Problem,
    goal: &Goal,
    steps: &[PlanStep],
) -> Result<f64, String> {
    let (_, state, cost, failed) = replay(domain, problem, steps);
    if let Some(why) = failed {
        return Err(why);
    }
    if !(Eval {
        p: problem,
        s: &state,
    })
    .holds(&mut Env::default(), &goal.condition)
    {
        return Err("the goal does not hold after the last step".into());
    }
    Ok(cost)
}

/// Checks that `step`'s declared effects show in the world: `before` is the problem
/// derived from the world model when the step started, `after` when it ended. Every
/// fact the effects add must hold after, every fact they delete must not, every fluent
/// they change must have the predicted value — by the documented derivation rules, so
/// a descriptor that claims what its skill does not do is caught. The facts that do not
/// show, in PDDL syntax (empty: all do). A step whose preconditions did not hold in
/// `before` (the world changed under it) is not judged.
pub fn effects_missing(
    domain: &Domain,
    before: &Problem,
    step: &PlanStep,
    after: &Problem,
) -> Vec<String> {
    let Ok((predicted, _)) = apply_step(domain, before, &before.init, step) else {
        return Vec::new();
    };
    let was: std::collections::BTreeSet<String> =
        before.describe(&before.init).into_iter().collect();
    let will: std::collections::BTreeSet<String> =
        before.describe(&predicted).into_iter().collect();
    let is: std::collections::BTreeSet<String> = after.describe(&after.init).into_iter().collect();
    let fluent = |f: &str| f.starts_with("(= ");
    let mut missing: Vec<String> = will
        .difference(&was)
        .filter(|f| !is.contains(*f))
        .cloned()
        .collect();
    // A deleted fact must be gone; a changed fluent's old value is replaced by the new
    // one, checked above.
    missing.extend(
        was.difference(&will)
            .filter(|f| !fluent(f) && is.contains(*f))
            .map(|f| format!("(not {f})")),
    );
    missing
}
