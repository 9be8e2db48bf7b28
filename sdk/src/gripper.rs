//! The parallel gripper.

use crate::bindings::skillhost::skill::gripper as wit;
use crate::convert::PrimitiveError;

pub use wit::{GripState, GripperStatus};

/// Opens the fingers to `width` [m], releasing anything held.
pub fn open(width: f64) -> Result<GripperStatus, PrimitiveError> {
    wit::open(width).map_err(Into::into)
}

/// Closes with `force` [N] until the fingers stop on a part or meet.
pub fn close(force: f64) -> Result<GripperStatus, PrimitiveError> {
    wit::close(force).map_err(Into::into)
}

/// The current state.
pub fn status() -> GripperStatus {
    wit::status()
}

/// Whether the gripper is holding a part.
pub fn is_holding() -> bool {
    status().state == GripState::Holding
}
