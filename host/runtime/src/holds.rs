//! Hold conditions: what a skill declares must stay true while it runs (`(over all C)`
//! in its preconditions), checked by the host before `execute` and after every arm and
//! base motion, because those are the calls during which a held box can be lost or the
//! world can change under the robot. The gripper's own calls are not checks: opening
//! is how a skill lets go on purpose (it then records the release).
//!
//! A condition is read in the planning model of the world as the skill sees it (the
//! world model with the skill's uncommitted writes), except `(grasping)`, which comes
//! from the gripper itself: that is how a box taken out of the fingers shows up.

use crate::bindings::exports::skillhost::skill::skill as guest;
use skillhost_domain::{Bindings, CheckedDescriptor, Condition};
use skillhost_planning_model::{Goal, Problem};
use skillhost_world::View;

/// One execution's hold conditions, bound to its arguments.
#[derive(Debug, Clone)]
pub(crate) struct Holds {
    /// (the condition as text, bound; the condition).
    conditions: Vec<(String, Condition)>,
}

/// A hold condition that does not hold.
#[derive(Debug, Clone)]
pub(crate) struct Broken {
    /// The bound condition, e.g. `(imply (holding BOX-2) (grasping))`.
    pub condition: String,
    /// Why, e.g. `(grasping) is false`.
    pub reason: String,
}

impl Holds {
    /// The descriptor's hold conditions bound to `args`; `None` when it has none.
    pub(crate) fn new(d: &CheckedDescriptor, args: &[guest::Argument]) -> Option<Holds> {
        if d.holds.is_empty() {
            return None;
        }
        let mut b = Bindings::default();
        for a in args {
            match &a.value {
                guest::ArgumentValue::Entity(id) => b.entities.push((a.name.clone(), id.clone())),
                guest::ArgumentValue::Number(x) => b.numbers.push((a.name.clone(), *x)),
            }
        }
        let conditions = d
            .holds
            .iter()
            .map(|c| {
                let bound = c.bind(&b);
                (bound.to_string(), bound)
            })
            .collect();
        Some(Holds { conditions })
    }

    /// The first condition that does not hold in `world` with the gripper reporting
    /// `grasping`.
    pub(crate) fn broken(&self, world: &dyn View, grasping: bool) -> Option<Broken> {
        let problem = match Problem::from_world(world) {
            Ok(p) => p.with_grasping(grasping),
            Err(e) => {
                return Some(Broken {
                    condition: self.conditions[0].0.clone(),
                    reason: format!("the world model cannot be read: {e}"),
                });
            }
        };
        self.conditions.iter().find_map(|(text, c)| {
            match Goal::check(c.clone(), text, &problem) {
                Ok(g) if g.holds(&problem) => None,
                Ok(g) => Some(Broken {
                    condition: text.clone(),
                    reason: g.why_not(&problem),
                }),
                // An entity it names is gone from the model: it cannot hold.
                Err(e) => Some(Broken {
                    condition: text.clone(),
                    reason: e.to_string(),
                }),
            }
        })
    }
}

/// Whether primitive `call` can break a hold condition (and so is followed by a check).
pub(crate) fn can_break(call: &str) -> bool {
    call.starts_with("arm.") || call.starts_with("base.")
}
