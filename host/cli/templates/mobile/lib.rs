//! `{{name}} ‹to›`: drives the robot to a location, checking itself.
//!
//! Preconditions: the location has an approach pose (where the base stands to work
//! there). Execution: the SDK's drive — a load in the gripper goes up to the carry
//! height first, then the base navigates around the fixtures, and the robot's new pose
//! is recorded (the rack and what the robot holds move along in the world model).
//! Postcondition: the base stands within the `robot-at` tolerance of the approach pose.

use skillhost_sdk::mobile::{self, approach_pose, offset_from, within_robot_at};
use skillhost_sdk::prelude::*;

/// The approach pose found by `check_preconditions`.
#[derive(Default)]
struct {{type}} {
    goal: Option<Pose>,
}

impl Skill for {{type}} {
    fn describe() -> Descriptor {
        Descriptor::new("{{name}}", env!("CARGO_PKG_VERSION"), "{{summary}}")
            .param("to", "location", "where to go; it must have an approach pose")
            .preconditions("(not (robot-at ?to))")
            // Whatever the gripper carries stays there while the robot drives.
            .holds("(imply (not (hand-empty)) (grasping))")
            // At the new place, away from every other one except what travels along.
            .effects(
                "(and (robot-at ?to)
                      (forall (?l - location)
                        (when (and (robot-at ?l) (not (= ?l ?to)) (not (on-robot ?l)))
                              (not (robot-at ?l)))))",
            )
            .cost("10")
            .requires(Capability::MobileBase)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let goal = approach_pose(args.entity("to"))
            .map_err(|e| vec![ConditionFailure::new("location has an approach pose", e)])?;
        self.goal = Some(goal);
        Ok(())
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let to = args.entity("to");
        let r = mobile::drive_to(to)?;
        log::info(&format!("at {to} after {:.2} m in {:.1} s", r.distance, r.duration));
        Ok(Report::new(format!("drove to {to}")).value("distance", r.distance))
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let Some(goal) = self.goal else { return Ok(()) };
        if within_robot_at(&goal) {
            return Ok(());
        }
        let (d, dyaw) = offset_from(&goal);
        Err(vec![ConditionFailure::new(
            "robot at the approach pose",
            format!("{d:.3} m and {dyaw:.3} rad from that of `{}`", args.entity("to")),
        )])
    }
}

export_skill!({{type}});
