//! `pick-up`, rebuilt with one change: the gripper opens all the way before the SDK's
//! pick runs. Replaying a trace of the shipped `pick-up` against it must report that
//! first extra call as the divergence.

use skillhost_sdk::pick::{self, Picked};
use skillhost_sdk::prelude::*;

#[derive(Default)]
struct PickUp {
    picked: Option<Picked>,
}

impl Skill for PickUp {
    fn describe() -> Descriptor {
        Descriptor::new("pick-up", env!("CARGO_PKG_VERSION"), "Pick up an object (rebuilt)")
            .param("object", "item", "the object to pick up")
            .preconditions(
                "(and (hand-empty)
                      (exists (?l - location) (and (at ?object ?l) (robot-at ?l))))",
            )
            .effects(
                "(and (holding ?object) (not (hand-empty))
                      (forall (?l - location)
                        (when (at ?object ?l) (and (not (at ?object ?l)) (decrease (load ?l) 1)))))",
            )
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
        // The change.
        gripper::open(robot::info().gripper_max_width).map_err(StepFailure::at("open fully"))?;
        let picked = pick::pick(modelled)?;
        let report = Report::new(format!("picked up {id}")).value("grasp-width", picked.width);
        self.picked = Some(picked);
        Ok(report)
    }

    fn check_postconditions(&mut self, _args: &Args) -> Result<(), Vec<ConditionFailure>> {
        ConditionFailure::all(self.picked.as_ref().map(pick::verify).unwrap_or_default())
    }
}

export_skill!(PickUp);
