//! `{{name}} ‹object›`: picks an object up from where it stands, checking itself.
//!
//! Preconditions: the object is in the world model, the gripper is empty, there is a
//! grasp the gripper can make within the arm's reach. Execution: the SDK's pick —
//! re-detect the object and update its pose, open, move to the pre-grasp pose, approach
//! (guarded where the robot can), close, lift. Postconditions: the gripper holds
//! something as wide as the grasp, and the object has left its place.

use skillhost_sdk::pick::{self, Picked};
use skillhost_sdk::prelude::*;

/// What `execute` did, for `check_postconditions`.
#[derive(Default)]
struct {{type}} {
    picked: Option<Picked>,
}

impl Skill for {{type}} {
    fn describe() -> Descriptor {
        Descriptor::new("{{name}}", env!("CARGO_PKG_VERSION"), "{{summary}}")
            .param("object", "item", "the object to pick up")
            // What the planner may assume before and after (the descriptor language).
            .preconditions(
                "(and (hand-empty)
                      (exists (?l - location) (and (at ?object ?l) (robot-at ?l))))",
            )
            // Once grasped, the object must stay in the gripper while the arm lifts.
            .holds("(imply (holding ?object) (grasping))")
            .effects(
                "(and (holding ?object) (not (hand-empty))
                      (forall (?l - location)
                        (when (at ?object ?l) (and (not (at ?object ?l)) (decrease (load ?l) 1)))))",
            )
            .cost("2")
            .requires(Capability::Arm)
            .requires(Capability::Gripper)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let mut failed = Vec::new();
        match world::get(args.entity("object")) {
            Ok(object) => failed.extend(pick::graspable(&object)),
            Err(e) => failed.push(ConditionFailure::new("object known", pick::missing(e))),
        }
        failed.extend(pick::gripper_empty());
        ConditionFailure::all(failed)
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("object");
        let modelled = world::get(id).map_err(StepFailure::world("read world model"))?;
        let picked = pick::pick(modelled)?;
        let report = Report::new(format!("picked up {id}")).value("grasp-width", picked.width);
        self.picked = Some(picked);
        Ok(report)
    }

    fn check_postconditions(&mut self, _args: &Args) -> Result<(), Vec<ConditionFailure>> {
        ConditionFailure::all(self.picked.as_ref().map(pick::verify).unwrap_or_default())
    }
}

export_skill!({{type}});
