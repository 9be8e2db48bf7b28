//! Skill `pick-up ‹object›`, after the published pick skill.
//!
//! Preconditions: the object is known in the world model, the gripper is empty, there is
//! a grasp the gripper can make, and its poses are within reach. Execution: re-detect the
//! object and update its pose, open the gripper, compute pre-grasp and grasp poses, move
//! to the pre-grasp pose, approach the grasp (guarded where the robot can, a plain move
//! where it cannot), close, lift. Postconditions: the gripper holds something as wide as
//! the grasped part, and the object is no longer where it was (sensed).
//!
//! The grasp choice and the procedure are the SDK's [`skillhost_sdk::pick`], shared
//! with `pick-from`.

use skillhost_sdk::pick::{self, Picked};
use skillhost_sdk::prelude::*;

/// What `execute` did, checked by `check_postconditions`.
#[derive(Default)]
struct PickUp {
    picked: Option<Picked>,
}

impl Skill for PickUp {
    fn describe() -> Descriptor {
        Descriptor::new("pick-up", env!("CARGO_PKG_VERSION"), "Pick up an object from where it stands")
            .param("object", "item", "the object to pick up; it must be in the world model")
            .preconditions(
                "(and (hand-empty)
                      (exists (?l - location) (and (at ?object ?l) (robot-at ?l))))",
            )
            // Once grasped (and recorded), the object stays in the gripper while it lifts.
            .holds("(imply (holding ?object) (grasping))")
            .effects(
                "(and (holding ?object) (not (hand-empty))
                      (forall (?l - location)
                        (when (at ?object ?l) (and (not (at ?object ?l)) (decrease (load ?l) 1)))))",
            )
            .cost("(if (exists (?l - location) (and (on-robot ?l) (at ?object ?l))) 1 2)")
            .requires(Capability::Arm)
            .requires(Capability::Gripper)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let id = args.entity("object");
        let mut failed = Vec::new();
        let object = match world::get(id) {
            Ok(o) => Some(o),
            Err(e) => {
                failed.push(ConditionFailure::new(
                    "object known in world model",
                    pick::missing(e),
                ));
                None
            }
        };
        failed.extend(pick::gripper_empty());
        if let Some(object) = &object {
            failed.extend(pick::graspable(object));
        }
        ConditionFailure::all(failed)
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("object");
        let modelled =
            world::get(id).map_err(|e| StepFailure::new("read world model", pick::missing(e)))?;
        let picked = pick::pick(modelled)?;
        let report = Report::new(format!(
            "picked up {id} (grasp width {:.3} m)",
            picked.width
        ))
        .value("grasp-width", picked.width);
        self.picked = Some(picked);
        Ok(report)
    }

    fn check_postconditions(&mut self, _args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let failed = self.picked.as_ref().map(pick::verify).unwrap_or_default();
        ConditionFailure::all(failed)
    }
}

export_skill!(PickUp);
