//! Facts about the robot the skill runs on.

use crate::bindings::skillhost::skill::robot as wit;

pub use wit::RobotInfo;

/// Describes this robot.
pub fn info() -> RobotInfo {
    wit::info()
}

/// Whether this robot has `capability`.
pub fn has(capability: crate::Capability) -> bool {
    info().capabilities.contains(&capability)
}
