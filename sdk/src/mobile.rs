//! Mobile skills: where to stand at a location, whether the robot stands there, and
//! driving there the way the shipped `drive-to` does (load raised first, the new pose
//! recorded so that the rack and the held item move along in the world model).

use crate::base::{self, NavigationReport};
use crate::contract::{APPROACH_X, APPROACH_Y, APPROACH_YAW, HOLDING, ROBOT_AT_XY, ROBOT_AT_YAW};
use crate::math::{Isometry, Pose, Vector, shifted, yaw};
use crate::{StepFailure, arm, gripper, robot, world};

/// Tool height while driving with a load in the gripper [m]: above every shipped
/// fixture's surface, so the base's own footprint check is enough on the way.
pub const CARRY_HEIGHT: f64 = 1.2;
/// Steps below [`CARRY_HEIGHT`] tried when the arm cannot reach it straight up [m].
const CARRY_STEP: f64 = 0.02;
/// How many [`CARRY_STEP`]s below the carry height are tried.
const CARRY_TRIES: usize = 10;

/// The approach pose of `location` (attributes [`APPROACH_X`], [`APPROACH_Y`],
/// [`APPROACH_YAW`]), or why it has none.
pub fn approach_pose(location: &str) -> Result<Pose, String> {
    let e = world::get(location).map_err(|e| e.to_string())?;
    let num = |n: &str| {
        e.number(n)
            .ok_or_else(|| format!("`{location}` has no `{n}` attribute (no approach pose)"))
    };
    Ok(Isometry::new(
        Vector::new(num(APPROACH_X)?, num(APPROACH_Y)?, 0.0),
        Vector::z() * num(APPROACH_YAW)?,
    ))
}

/// How far the base stands from `goal`: distance in the plane [m] and heading
/// difference [rad], both ≥ 0.
pub fn offset_from(goal: &Pose) -> (f64, f64) {
    let at = base::current_pose();
    let d = (at.translation.vector - goal.translation.vector)
        .xy()
        .norm();
    let dyaw = (yaw(&at) - yaw(goal) + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
        - std::f64::consts::PI;
    (d, dyaw.abs())
}

/// Whether the base stands at `goal` as `(robot-at ?l)` means it: within
/// [`ROBOT_AT_XY`] and [`ROBOT_AT_YAW`].
pub fn within_robot_at(goal: &Pose) -> bool {
    let (d, dyaw) = offset_from(goal);
    d <= ROBOT_AT_XY && dyaw <= ROBOT_AT_YAW
}

/// Raises whatever the gripper holds to [`CARRY_HEIGHT`] (or as near it as the arm
/// reaches straight up) and records the held item's new pose; nothing when the gripper
/// is empty or the tool is already that high. Returns how far it rose [m].
pub fn raise_to_carry_height() -> Result<f64, StepFailure> {
    if !gripper::is_holding() {
        return Ok(0.0);
    }
    let tool = arm::current_pose();
    let lift = (0..=CARRY_TRIES)
        .map(|k| CARRY_HEIGHT - k as f64 * CARRY_STEP - tool.translation.z)
        .find(|l| *l <= 0.0 || arm::can_reach(&shifted(&tool, Vector::z() * *l)) == Ok(true))
        .unwrap_or(0.0);
    if lift <= 0.0 {
        return Ok(0.0);
    }
    // A blind arm that may not rise straight up (its load would sweep through what is
    // above it) goes round; wherever it ends, the held item went with the tool.
    let raised = crate::blind::move_to(
        &shifted(&tool, Vector::z() * lift),
        "raise load to carry height",
    );
    let moved = arm::current_pose() * tool.inverse();
    for h in world::relations(Some(HOLDING), Some(&robot::info().id), None) {
        let item = world::get(&h.object).map_err(StepFailure::world("record load"))?;
        world::set_pose(&h.object, &(moved * item.pose))
            .map_err(StepFailure::world("record load"))?;
    }
    raised.map(|()| lift)
}

/// Records the robot's pose in the world model; the host moves what is attached to it
/// (the rack and its contents) and what it holds along.
pub fn record_robot_pose(pose: &Pose) -> Result<(), StepFailure> {
    world::set_pose(&robot::info().id, pose).map_err(StepFailure::world("record robot pose"))
}

/// Drives to `location`'s approach pose: raises a held load to the carry height,
/// navigates, and records the pose the robot arrived at.
pub fn drive_to(location: &str) -> Result<NavigationReport, StepFailure> {
    let goal = approach_pose(location).map_err(|e| StepFailure::new("find approach pose", e))?;
    raise_to_carry_height()?;
    let r = base::navigate_to(&goal).map_err(StepFailure::at("navigate"))?;
    record_robot_pose(&r.pose)?;
    Ok(r)
}
