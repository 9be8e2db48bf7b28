//! The conditions of `if` and `repeat-until`: loop variables bound to their entities,
//! read in the world model as it is when the step is reached; and which predicates a
//! condition reads and a skill's effects change (for the termination check).

use crate::file::TaskCondition;
use skillhost_domain::Bindings;
use skillhost_planning::{Goal, Problem};
use skillhost_world::View;

/// Loop variables bound so far, outermost first: (name, entity id).
pub(crate) type Env = Vec<(String, String)>;

/// Whether `c` holds in `world` with the loop variables of `env`: `Ok(None)` when it
/// holds, `Ok(Some(why))` when it does not, `Err` when it cannot be read (an entity it
/// names is no longer in the model).
pub(crate) fn evaluate(
    c: &TaskCondition,
    env: &Env,
    world: &dyn View,
) -> Result<Option<String>, String> {
    let problem = Problem::from_world(world).map_err(|e| e.to_string())?;
    let bound = c.condition.bind(&Bindings::entities(env.clone()));
    let goal = Goal::check(bound, &c.source, &problem).map_err(|e| e.to_string())?;
    Ok(if goal.holds(&problem) {
        None
    } else {
        Some(goal.why_not(&problem))
    })
}
