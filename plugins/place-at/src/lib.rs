//! Skill `place-at ‹object› ‹location›`, after the published place skill.
//!
//! Preconditions: the object is held, the location is known, it has a free slot, and the
//! place poses are within reach. Execution: compute pre-place and place poses for the
//! slot, move over it, go down (guarded until contact where the robot can; otherwise to
//! 1 cm above the surface), open, move away. Postconditions: the gripper is empty and the
//! object is sensed at the slot within tolerance.
//!
//! Slots: a location holds ⌊length ÷ object extent⌋ objects side by side along its longer
//! horizontal axis ([`place::free_slot`]). A location on the robot (attached to it)
//! becomes the object's carrier (`attached(object, location)`).

use skillhost_sdk::place;
use skillhost_sdk::prelude::*;

#[derive(Default)]
struct PlaceAt {
    spot: Option<Pose>,
}

impl Skill for PlaceAt {
    fn describe() -> Descriptor {
        Descriptor::new(
            "place-at",
            env!("CARGO_PKG_VERSION"),
            "Place the held object on a free place of a location",
        )
        .param("object", "item", "the object in the gripper")
        .param(
            "to",
            "location",
            "where to put it: a shelf, table, workstation or the robot's rack",
        )
        .preconditions(
            "(and (robot-at ?to) (holding ?object) (< (load ?to) (load-limit ?to))
                      (imply (not (on-robot ?to))
                             (and (imply (accepts-empty ?to) (empty ?object))
                                  (imply (accepts-full ?to) (not (empty ?object))))))",
        )
        // The object stays in the gripper until the skill lets go of it.
        .holds("(imply (holding ?object) (grasping))")
        .effects(
            "(and (at ?object ?to) (hand-empty) (not (holding ?object)) (increase (load ?to) 1))",
        )
        .cost("(if (on-robot ?to) 1 2)")
        .requires(Capability::Arm)
        .requires(Capability::Gripper)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let (id, to) = (args.entity("object"), args.entity("to"));
        self.spot = Some(place::preconditions(id, to, place::free_slot)?);
        Ok(())
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let (id, to) = (args.entity("object"), args.entity("to"));
        let spot = self
            .spot
            .ok_or_else(|| StepFailure::new("choose place", "no free place"))?;
        place::place(id, &spot, to)?;
        log::info(&format!("placed {id} on {to}"));
        Ok(Report::new(format!("placed {id} on {to}")))
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let failed = match &self.spot {
            Some(spot) => place::verify(args.entity("object"), spot),
            None => Vec::new(),
        };
        ConditionFailure::all(failed)
    }
}

export_skill!(PlaceAt);
