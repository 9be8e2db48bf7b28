//! The mobile base (planar: x, y, yaw).

use crate::bindings::skillhost::skill::base as wit;
use crate::convert::{PrimitiveError, pose_in, pose_out};
use crate::math::Pose;

/// The outcome of a navigation.
#[derive(Debug, Clone, PartialEq)]
pub struct NavigationReport {
    /// Localised pose at arrival.
    pub pose: Pose,
    /// Path length [m].
    pub distance: f64,
    /// Simulated duration [s].
    pub duration: f64,
}

/// Drives to `goal` around fixtures.
pub fn navigate_to(goal: &Pose) -> Result<NavigationReport, PrimitiveError> {
    let r = wit::navigate_to(pose_out(goal))?;
    Ok(NavigationReport {
        pose: pose_in(&r.pose),
        distance: r.distance,
        duration: r.duration,
    })
}

/// The base's localised pose.
pub fn current_pose() -> Pose {
    pose_in(&wit::current_pose())
}
