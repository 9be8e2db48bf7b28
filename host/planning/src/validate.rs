//! Replaying a plan in the planning model: every step's preconditions, then the goal.

use crate::domain::Domain;
use crate::eval::{Changes, Env, Eval, apply};
use crate::goal::Goal;
use crate::problem::Problem;
use crate::search::PlanStep;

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
    let mut state = problem.init.clone();
    let mut cost = 0.0;
    for (i, step) in steps.iter().enumerate() {
        let at = || format!("step {} {step}", i + 1);
        let action = domain
            .actions
            .iter()
            .find(|a| a.name == step.skill)
            .ok_or_else(|| format!("{}: no skill `{}` in the domain", at(), step.skill))?;
        if action.params.len() != step.args.len() {
            return Err(format!(
                "{}: `{}` takes {} arguments",
                at(),
                action.name,
                action.params.len()
            ));
        }
        let mut args = Vec::with_capacity(step.args.len());
        for ((_, kind), (_, id)) in action.params.iter().zip(&step.args) {
            let o = problem
                .object(id)
                .ok_or_else(|| format!("{}: no entity `{id}`", at()))?;
            if !problem.members(kind).contains(&o) {
                return Err(format!("{}: `{id}` is not a `{kind}`", at()));
            }
            args.push(o);
        }
        let e = Eval {
            p: problem,
            s: &state,
        };
        let mut env = Env::bind(&action.params, &args);
        if !e.holds(&mut env, &action.pre) {
            return Err(format!("{}: preconditions do not hold", at()));
        }
        cost += e.num(&mut env, &action.cost);
        let mut changes = Changes::default();
        e.effects(&mut env, &action.effect, &mut changes);
        state = apply(&state, &changes);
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
