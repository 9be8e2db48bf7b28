//! The manipulator arm: poses are of the tool frame (between the fingertips, x out of
//! the gripper) in the world frame.

use crate::bindings::skillhost::skill::arm as wit;
use crate::convert::{PrimitiveError, pose_in, pose_out, vec_out};
use crate::math::{Pose, Vector};

pub use wit::{MotionReport, MotionStrategy, StopReason};

/// When a guarded motion stops.
#[derive(Debug, Clone, PartialEq)]
pub struct Guard {
    /// Stop after this distance [m].
    pub max_distance: f64,
    /// Stop at the first contact.
    pub stop_on_contact: bool,
    /// Stop at this contact force [N].
    pub max_force: Option<f64>,
}

impl Guard {
    /// Stop on contact, or after `max_distance` [m].
    pub fn contact_within(max_distance: f64) -> Guard {
        Guard {
            max_distance,
            stop_on_contact: true,
            max_force: None,
        }
    }
}

/// The outcome of a guarded motion.
#[derive(Debug, Clone, PartialEq)]
pub struct GuardedReport {
    /// Why it stopped.
    pub stopped_by: StopReason,
    /// Distance travelled [m].
    pub travelled: f64,
    /// Tool pose at the stop.
    pub pose: Pose,
    /// Simulated duration [s].
    pub duration: f64,
}

/// Moves the tool to `target`; the robot decides planned or blind motion.
pub fn move_to(target: &Pose) -> Result<MotionReport, PrimitiveError> {
    wit::move_to(pose_out(target)).map_err(Into::into)
}

/// Straight-line motion along `direction` until `guard` stops it. `unsupported` on
/// robots without the guarded-motion capability.
pub fn move_guarded(direction: &Vector, guard: &Guard) -> Result<GuardedReport, PrimitiveError> {
    let g = wit::Guard {
        max_distance: guard.max_distance,
        stop_on_contact: guard.stop_on_contact,
        max_force: guard.max_force,
    };
    let r = wit::move_guarded(vec_out(direction), g)?;
    Ok(GuardedReport {
        stopped_by: r.stopped_by,
        travelled: r.travelled,
        pose: pose_in(&r.pose),
        duration: r.duration,
    })
}

/// The tool's current pose.
pub fn current_pose() -> Pose {
    pose_in(&wit::current_pose())
}

/// Whether the arm can bring the tool to `target` from where the base stands.
pub fn can_reach(target: &Pose) -> Result<bool, PrimitiveError> {
    wit::can_reach(pose_out(target)).map_err(Into::into)
}

/// Whether the arm reaches every one of `targets` (false on a malformed pose).
pub fn reaches_all(targets: &[Pose]) -> bool {
    targets.iter().all(|t| can_reach(t) == Ok(true))
}
