//! Skill `drive-to ‹location›`.
//!
//! Preconditions: the location is known and has an approach pose (attributes
//! `approach-x`, `approach-y`, `approach-yaw`). Execution: if the gripper holds
//! something, raise it to the carry height first (the base checks only its own
//! footprint on the way); navigate; record the robot's new pose (which carries the rack,
//! its contents and the held item along in the world model). Postcondition: the base
//! stands within tolerance of the approach pose.

use skillhost_sdk::math::{shifted, yaw};
use skillhost_sdk::prelude::*;

/// Tool height while carrying [m].
const CARRY_HEIGHT: f64 = 1.2;
/// How close to the approach pose counts as arrived [m], [rad].
const ARRIVED_XY: f64 = 0.10;
const ARRIVED_YAW: f64 = 0.10;

#[derive(Default)]
struct DriveTo {
    goal: Option<Pose>,
}

fn approach(id: &str) -> Result<Pose, String> {
    let e = world::get(id).map_err(|e| format!("{e}"))?;
    let num = |n: &str| match e.attribute(n) {
        Some(Value::Number(v)) => Ok(*v),
        _ => Err(format!("`{id}` has no `{n}` attribute (no approach pose)")),
    };
    Ok(Isometry::new(
        Vector::new(num("approach-x")?, num("approach-y")?, 0.0),
        Vector::z() * num("approach-yaw")?,
    ))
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
        match approach(args.entity("to")) {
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
        let goal = self
            .goal
            .ok_or_else(|| StepFailure::new("plan", "no approach pose"))?;
        let robot = robot::info().id;
        if gripper::is_holding() {
            let tool = arm::current_pose();
            // The carry height, or as near it as the arm reaches straight up.
            let lift = (0..=10)
                .map(|k| CARRY_HEIGHT - k as f64 * 0.02 - tool.translation.z)
                .find(|l| {
                    *l <= 0.0 || arm::can_reach(&shifted(&tool, Vector::z() * *l)) == Ok(true)
                })
                .unwrap_or(0.0);
            if lift > 0.0 {
                arm::move_to(&shifted(&tool, Vector::z() * lift))
                    .map_err(StepFailure::at("raise load to carry height"))?;
                // The held item went up with the tool.
                let moved = arm::current_pose() * tool.inverse();
                for h in world::relations(Some("holding"), Some(&robot), None) {
                    let item = world::get(&h.object)
                        .map_err(|e| StepFailure::new("record load", format!("{e}")))?;
                    world::set_pose(&h.object, &(moved * item.pose))
                        .map_err(|e| StepFailure::new("record load", format!("{e}")))?;
                }
            }
        }
        let r = base::navigate_to(&goal).map_err(StepFailure::at("navigate"))?;
        world::set_pose(&robot, &r.pose)
            .map_err(|e| StepFailure::new("record robot pose", format!("{e}")))?;
        log::info(&format!(
            "at {to} after {:.2} m in {:.1} s",
            r.distance, r.duration
        ));
        Ok(Report::new(format!("drove to {to} ({:.2} m)", r.distance))
            .value("distance", r.distance))
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let Some(goal) = self.goal else { return Ok(()) };
        let at = base::current_pose();
        let d = (at.translation.vector - goal.translation.vector)
            .xy()
            .norm();
        let dyaw = (yaw(&at) - yaw(&goal) + std::f64::consts::PI)
            .rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        if d > ARRIVED_XY || dyaw.abs() > ARRIVED_YAW {
            return Err(vec![ConditionFailure::new(
                "robot at the approach pose",
                format!(
                    "{:.3} m and {:.3} rad from the approach pose of `{}`",
                    d,
                    dyaw.abs(),
                    args.entity("to")
                ),
            )]);
        }
        Ok(())
    }
}

export_skill!(DriveTo);
