//! Skill `place-on ‹object› ‹surface› at (x, y)`, the published place skill with an
//! explicit place: the operator says where on the surface.
//!
//! (x, y) is measured from the surface's front-left corner, x along its width and y
//! along its depth (the front is the side a robot approaches from). Preconditions: the
//! object is held, the surface is known, the object's footprint at (x, y) lies on the
//! surface and overlaps nothing there, and the place poses are within reach. Execution
//! and postconditions as `place-at` ([`skillhost_sdk::place`]).

use skillhost_sdk::place;
use skillhost_sdk::prelude::*;

#[derive(Default)]
struct PlaceOn {
    spot: Option<Pose>,
}

impl Skill for PlaceOn {
    fn describe() -> Descriptor {
        Descriptor::new(
            "place-on",
            env!("CARGO_PKG_VERSION"),
            "Place the held object on a surface at a given position",
        )
        .param("object", "item", "the object in the gripper")
        .param(
            "surface",
            "location",
            "the table, shelf, station or rack to put it on",
        )
        .param(
            "x",
            "number",
            "position along the surface's width from its left edge [m]",
        )
        .param(
            "y",
            "number",
            "position along the surface's depth from its front edge [m]",
        )
        .preconditions(
            "(and (robot-at ?surface) (holding ?object) (< (load ?surface) (load-limit ?surface)))",
        )
        // The object stays in the gripper until the skill lets go of it.
        .holds("(imply (holding ?object) (grasping))")
        .effects(
            "(and (at ?object ?surface) (hand-empty) (not (holding ?object))
                  (increase (load ?surface) 1))",
        )
        .cost("(if (on-robot ?surface) 1 2)")
        .requires(Capability::Arm)
        .requires(Capability::Gripper)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let (id, to) = (args.entity("object"), args.entity("surface"));
        let (x, y) = (args.number("x"), args.number("y"));
        self.spot = Some(place::preconditions(id, to, |object, surface| {
            place::spot_at(object, surface, x, y)
        })?);
        Ok(())
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let (id, to) = (args.entity("object"), args.entity("surface"));
        let spot = self
            .spot
            .ok_or_else(|| StepFailure::new("choose place", "no free place"))?;
        place::place(id, &spot, to)?;
        let (x, y) = (args.number("x"), args.number("y"));
        log::info(&format!("placed {id} on {to} at ({x:.3}, {y:.3})"));
        Ok(Report::new(format!(
            "placed {id} on {to} at ({x:.3}, {y:.3})"
        )))
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let failed = match &self.spot {
            Some(spot) => place::verify(args.entity("object"), spot),
            None => Vec::new(),
        };
        ConditionFailure::all(failed)
    }
}

export_skill!(PlaceOn);
