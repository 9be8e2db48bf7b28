//! What the robot's sensors see now.

use crate::bindings::skillhost::skill::perception as wit;
use crate::convert::{PrimitiveError, pose_in, pose_out, vec_in, vec_out};
use crate::math::{Pose, Vector};

/// An oriented box in the world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Centre and orientation.
    pub center: Pose,
    /// Full extents [m].
    pub size: Vector,
}

/// One thing perceived.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// Recognised kind.
    pub kind: String,
    /// Code payload or label.
    pub label: Option<String>,
    /// Measured pose.
    pub pose: Pose,
    /// Measured size [m].
    pub size: Vector,
}

/// Detects what is in `region` (or the whole field of view), nearest first.
pub fn detect(region: Option<&Region>) -> Result<Vec<Detection>, PrimitiveError> {
    let region = region.map(|r| wit::Region {
        center: pose_out(&r.center),
        size: vec_out(&r.size),
    });
    let seen = wit::detect(region)?;
    Ok(seen
        .into_iter()
        .map(|d| Detection {
            kind: d.kind,
            label: d.label,
            pose: pose_in(&d.pose),
            size: vec_in(&d.size),
        })
        .collect())
}
