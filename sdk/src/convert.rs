//! Conversions between WIT types and the SDK's nalgebra types.

use crate::bindings::skillhost::skill::types as wit;
use crate::math::{Isometry, Pose, Rotation, Vector};

pub(crate) fn pose_in(p: &wit::Pose) -> Pose {
    let q = &p.orientation;
    Isometry::from_parts(
        Vector::new(p.position.x, p.position.y, p.position.z).into(),
        Rotation::new_unchecked(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

pub(crate) fn pose_out(p: &Pose) -> wit::Pose {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    wit::Pose {
        position: vec_out(&t),
        orientation: wit::Quat {
            x: q.x,
            y: q.y,
            z: q.z,
            w: q.w,
        },
    }
}

pub(crate) fn vec_in(v: &wit::Vec3) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn vec_out(v: &Vector) -> wit::Vec3 {
    wit::Vec3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

/// Why a primitive did not do what was asked.
#[derive(Debug, Clone, PartialEq)]
pub enum PrimitiveError {
    /// The robot lacks the capability; the text names it.
    Unsupported(String),
    /// An argument was not acceptable.
    InvalidArgument(String),
    /// The target cannot be reached.
    Unreachable(String),
    /// A motion stopped on a collision with `obstacle`, the tool at `at`.
    Collision {
        /// What was hit.
        obstacle: String,
        /// Tool pose at the stop.
        at: Pose,
    },
    /// Anything else.
    Failed(String),
}

impl std::fmt::Display for PrimitiveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PrimitiveError::Unsupported(m) => write!(f, "unsupported: {m}"),
            PrimitiveError::InvalidArgument(m) => write!(f, "invalid argument: {m}"),
            PrimitiveError::Unreachable(m) => write!(f, "unreachable: {m}"),
            PrimitiveError::Collision { obstacle, .. } => write!(f, "collision with {obstacle}"),
            PrimitiveError::Failed(m) => write!(f, "failed: {m}"),
        }
    }
}

impl From<wit::PrimitiveError> for PrimitiveError {
    fn from(e: wit::PrimitiveError) -> Self {
        match e {
            wit::PrimitiveError::Unsupported(m) => PrimitiveError::Unsupported(m),
            wit::PrimitiveError::InvalidArgument(m) => PrimitiveError::InvalidArgument(m),
            wit::PrimitiveError::Unreachable(m) => PrimitiveError::Unreachable(m),
            wit::PrimitiveError::Collision(c) => PrimitiveError::Collision {
                obstacle: c.obstacle,
                at: pose_in(&c.at),
            },
            wit::PrimitiveError::Failed(m) => PrimitiveError::Failed(m),
        }
    }
}

impl From<&PrimitiveError> for wit::PrimitiveError {
    fn from(e: &PrimitiveError) -> Self {
        match e {
            PrimitiveError::Unsupported(m) => wit::PrimitiveError::Unsupported(m.clone()),
            PrimitiveError::InvalidArgument(m) => wit::PrimitiveError::InvalidArgument(m.clone()),
            PrimitiveError::Unreachable(m) => wit::PrimitiveError::Unreachable(m.clone()),
            PrimitiveError::Collision { obstacle, at } => {
                wit::PrimitiveError::Collision(wit::Collision {
                    obstacle: obstacle.clone(),
                    at: pose_out(at),
                })
            }
            PrimitiveError::Failed(m) => wit::PrimitiveError::Failed(m.clone()),
        }
    }
}
