//! The rules every value committed to the model obeys: poses finite, inside the
//! world's bounds, with a unit rotation (normalised when it is off by float drift);
//! sizes and numbers finite.

use crate::error::{Result, WorldError};
use crate::math::{Isometry, Vector};
use nalgebra::{Quaternion, UnitQuaternion};

/// The world's bounds: every coordinate of every pose is at most this far from the
/// origin [m] (10 km). Far beyond any cell, and small enough that composing poses
/// (a carried child, a rotation) can never overflow to infinity or NaN.
pub const MAX_COORDINATE: f64 = 10_000.0;

/// The largest extent of an entity along one axis [m]: the world's width.
pub const MAX_EXTENT: f64 = 2.0 * MAX_COORDINATE;

/// How far a carried entity may be from what carries it when the relation is made
/// (`attached`, `holding`) [m]: a rack, a held box or a part on the rack is within reach
/// of the robot. A carried entity farther away could be carried out of the world's
/// bounds by the next drive, which would then be refused for good.
pub const MAX_CARRY_DISTANCE: f64 = 10.0;

/// How far from 1 a rotation quaternion's norm may be and still be accepted (and
/// normalised): float drift from composing and serialising poses, never a typo.
pub const ROTATION_TOLERANCE: f64 = 1e-3;

/// `pose` as the model stores it: checked, with its rotation normalised. The error
/// names `entity`, `what` the pose is (e.g. `pose`, `pose (carried along by robot)`)
/// and the value.
pub fn normalize_pose(entity: &str, what: &str, pose: &Isometry) -> Result<Isometry> {
    normalized(pose).map_err(|reason| WorldError::InvalidValue {
        entity: entity.into(),
        what: what.into(),
        value: show_pose(pose),
        reason,
    })
}

/// Checks that a pose follows the model's rules ([`normalize_pose`] accepts it).
pub fn validate_pose(pose: &Isometry) -> Result<()> {
    normalized(pose)
        .map(|_| ())
        .map_err(|reason| WorldError::InvalidArgument(format!("pose {} {reason}", show_pose(pose))))
}

/// Checks an entity's size: finite, non-negative, at most [`MAX_EXTENT`].
pub(crate) fn check_size(entity: &str, size: &Vector) -> Result<()> {
    if size
        .iter()
        .all(|v| v.is_finite() && (0.0..=MAX_EXTENT).contains(v))
    {
        return Ok(());
    }
    Err(WorldError::InvalidValue {
        entity: entity.into(),
        what: "size".into(),
        value: format!("({:?}, {:?}, {:?})", size.x, size.y, size.z),
        reason: format!("must be finite, non-negative and at most {MAX_EXTENT} m"),
    })
}

/// Checks a number attribute: finite.
pub(crate) fn check_number(entity: &str, name: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        return Ok(());
    }
    Err(WorldError::InvalidValue {
        entity: entity.into(),
        what: format!("attribute `{name}`"),
        value: format!("{v:?}"),
        reason: "is not a finite number".into(),
    })
}

fn normalized(pose: &Isometry) -> std::result::Result<Isometry, String> {
    let t = pose.translation.vector;
    let q = pose.rotation.into_inner();
    if !t.iter().chain(q.coords.iter()).all(|v| v.is_finite()) {
        return Err("has a non-finite component".into());
    }
    if t.iter().any(|v| v.abs() > MAX_COORDINATE) {
        return Err(format!(
            "is outside the world's bounds (|x|, |y|, |z| <= {MAX_COORDINATE} m)"
        ));
    }
    let norm = q.norm();
    if (norm - 1.0).abs() > ROTATION_TOLERANCE {
        return Err(format!(
            "has a rotation that is not a unit quaternion (norm {norm})"
        ));
    }
    // A norm within a few ulp of 1 is kept as it is, so normalising is idempotent: a
    // replayed change reproduces the stored pose bit for bit.
    if (norm - 1.0).abs() <= 8.0 * f64::EPSILON {
        return Ok(*pose);
    }
    let unit = UnitQuaternion::new_unchecked(Quaternion::from(q.coords / norm));
    Ok(Isometry::from_parts(pose.translation, unit))
}

/// `position (x, y, z) rotation [i, j, k, w]`, full precision (`1.7e308`, `NaN`).
fn show_pose(pose: &Isometry) -> String {
    let t = pose.translation.vector;
    let q = pose.rotation.coords;
    format!(
        "position ({:?}, {:?}, {:?}) rotation [{:?}, {:?}, {:?}, {:?}]",
        t.x, t.y, t.z, q.x, q.y, q.z, q.w
    )
}
