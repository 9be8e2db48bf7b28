//! Skill `drive-to ‹location›`.
//!
//! Preconditions: the location is known and has an approach pose (attributes
//! `approach-x`, `approach-y`, `approach-yaw`). Execution: if the gripper holds
//! something, raise it to the carry height first (the base checks only its own
//! footprint on the way); navigate; record the robot's new pose (which carries the rack,
//! its contents and the held item along in the world model). Postcondition: the base
//! stands within tolerance of the approach pose.

use skillhost_sdk::mobile::{self, approach_pose, offset_from, within_robot_at};
use skillhost_sdk::prelude::*;

#[derive(Default)]
struct DriveTo {
    goal: Option<Pose>,
}

impl Skill for DriveTo {
    fn describe() -> Descriptor {
        Descriptor::new(
            "drive-to",
            env!("CARGO_PKG_VERSION"),
            "Drive to a location's approach pose",
        )
        .param(
            "to",
            "location",
            "where to go; it must have an approach pose",
        )
        .preconditions("(not (robot-at ?to))")
        // Whatever it carries in the gripper stays there while it drives.
        .holds("(imply (not (hand-empty)) (grasping))")
        // Away from everywhere else, except what travels along (the rack).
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
        match approach_pose(args.entity("to")) {
            Ok(goal) => {
                self.goal = Some(goal);
                Ok(())
            }
            Err(e) => Err(vec![ConditionFailure::new(
                "location has an approach pose",
                e,
            )]),
        }
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let to = args.entity("to");
        let r = mobile::drive_to(to)?;
        log::info(&format!(
            "at {to} after {:.2} m in {:.1} s",
            r.distance, r.duration
        ));
        Ok(Report::new(format!("drove to {to} ({:.2} m)", r.distance))
            .value("distance", r.distance))
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let Some(goal) = self.goal else { return Ok(()) };
        if !within_robot_at(&goal) {
            let (d, dyaw) = offset_from(&goal);
            return Err(vec![ConditionFailure::new(
                "robot at the approach pose",
                format!(
                    "{d:.3} m and {dyaw:.3} rad from the approach pose of `{}`",
                    args.entity("to")
                ),
            )]);
        }
        Ok(())
    }
}

export_skill!(DriveTo);
