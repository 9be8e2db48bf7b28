//! Conversions between the ROS geometry and time messages and the host's
//! [`skillhost_robot::math`] types and `ros2_client`'s time types.
//!
//! Ours → ROS is infallible ([`From`]). ROS → ours is [`TryFrom`] wherever a quaternion
//! is involved: a message from another node may carry NaNs or a quaternion that is not
//! a rotation, and those are refused the way tf2 refuses them (`BufferCore::setTransform`
//! on geometry2's `jazzy` branch: any NaN, or `|‖q‖² − 1| ≥ 0.01`). A quaternion within
//! that tolerance is renormalised. Vectors and points convert as they are.

use skillhost_robot::{Isometry, Point, Real, Rotation, Vector};

use crate::msgs::builtin::{Duration, Time};
use crate::msgs::geometry_msgs::{self as geo, Pose, Quaternion, Transform, Vector3};

/// tf2's tolerance on the squared norm of a rotation quaternion
/// (`QUATERNION_NORMALIZATION_TOLERANCE` in tf2's `buffer_core.cpp`).
pub const QUATERNION_NORM_TOLERANCE: Real = 1e-2;

/// A ROS pose, transform or quaternion that is not a rigid transform.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ConvertError {
    /// A coordinate or quaternion component is NaN or infinite.
    #[error("a pose or transform with a non-finite value")]
    NonFinite,
    /// The quaternion's squared norm is too far from 1 for it to be a rotation.
    #[error(
        "a quaternion with squared norm {norm_squared}, not a rotation \
         (|‖q‖² − 1| must be below {QUATERNION_NORM_TOLERANCE})"
    )]
    NotARotation {
        /// `x² + y² + z² + w²`.
        norm_squared: Real,
    },
}

impl From<Vector> for Vector3 {
    fn from(v: Vector) -> Vector3 {
        Vector3 {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<Vector3> for Vector {
    fn from(v: Vector3) -> Vector {
        Vector::new(v.x, v.y, v.z)
    }
}

impl From<Point> for geo::Point {
    fn from(p: Point) -> geo::Point {
        geo::Point {
            x: p.x,
            y: p.y,
            z: p.z,
        }
    }
}

impl From<geo::Point> for Point {
    fn from(p: geo::Point) -> Point {
        Point::new(p.x, p.y, p.z)
    }
}

impl From<Rotation> for Quaternion {
    fn from(r: Rotation) -> Quaternion {
        // nalgebra stores (i, j, k, w) = (x, y, z, w).
        let q = r.quaternion();
        Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }
}

impl TryFrom<Quaternion> for Rotation {
    type Error = ConvertError;

    /// The rotation of `q`, renormalised; refused if non-finite or not near unit norm.
    fn try_from(q: Quaternion) -> Result<Rotation, ConvertError> {
        let q = nalgebra::Quaternion::new(q.w, q.x, q.y, q.z);
        if !q.coords.iter().all(|c| c.is_finite()) {
            return Err(ConvertError::NonFinite);
        }
        let norm_squared = q.norm_squared();
        if (norm_squared - 1.0).abs() >= QUATERNION_NORM_TOLERANCE {
            return Err(ConvertError::NotARotation { norm_squared });
        }
        Ok(Rotation::new_normalize(q))
    }
}

fn finite(v: &Vector) -> Result<(), ConvertError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(ConvertError::NonFinite)
    }
}

impl From<Isometry> for Pose {
    fn from(iso: Isometry) -> Pose {
        Pose {
            position: Point::from(iso.translation.vector).into(),
            orientation: iso.rotation.into(),
        }
    }
}

impl TryFrom<Pose> for Isometry {
    type Error = ConvertError;

    fn try_from(pose: Pose) -> Result<Isometry, ConvertError> {
        let translation = Point::from(pose.position).coords;
        finite(&translation)?;
        let rotation = Rotation::try_from(pose.orientation)?;
        Ok(Isometry::from_parts(translation.into(), rotation))
    }
}

impl From<Isometry> for Transform {
    fn from(iso: Isometry) -> Transform {
        Transform {
            translation: iso.translation.vector.into(),
            rotation: iso.rotation.into(),
        }
    }
}

impl TryFrom<Transform> for Isometry {
    type Error = ConvertError;

    fn try_from(transform: Transform) -> Result<Isometry, ConvertError> {
        let translation = Vector::from(transform.translation);
        finite(&translation)?;
        let rotation = Rotation::try_from(transform.rotation)?;
        Ok(Isometry::from_parts(translation.into(), rotation))
    }
}

impl From<ros2_client::ROSTime> for Time {
    /// The stamp of a ROS time (e.g. `Node::time_now()`, which follows `/clock` under
    /// `use_sim_time`).
    fn from(t: ros2_client::ROSTime) -> Time {
        Time::from_nanos(t.to_nanos())
    }
}

impl From<Time> for ros2_client::ROSTime {
    fn from(t: Time) -> ros2_client::ROSTime {
        ros2_client::ROSTime::from_nanos(t.as_nanos())
    }
}

impl From<ros2_client::builtin_interfaces::Time> for Time {
    /// The stamp of `ros2_client`'s wire time (as in action goal stamps).
    fn from(t: ros2_client::builtin_interfaces::Time) -> Time {
        Time::from_nanos(t.to_nanos())
    }
}

impl From<Time> for ros2_client::builtin_interfaces::Time {
    fn from(t: Time) -> ros2_client::builtin_interfaces::Time {
        ros2_client::builtin_interfaces::Time::from_nanos(t.as_nanos())
    }
}

impl From<ros2_client::builtin_interfaces::Duration> for Duration {
    fn from(d: ros2_client::builtin_interfaces::Duration) -> Duration {
        Duration::from_nanos(d.to_nanos())
    }
}

impl From<Duration> for ros2_client::builtin_interfaces::Duration {
    fn from(d: Duration) -> ros2_client::builtin_interfaces::Duration {
        ros2_client::builtin_interfaces::Duration::from_nanos(d.as_nanos())
    }
}

impl From<std::time::Duration> for Duration {
    /// Saturating at `i32::MAX` seconds.
    fn from(d: std::time::Duration) -> Duration {
        Duration::from_nanos(i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
    }
}

/// The pose of a camera's optical frame (z forward, x right, y down) in its body frame
/// (x forward, y left, z up), as REP 103 relates them: `T_body_optical`.
pub fn optical_in_body() -> Isometry {
    let m = nalgebra::Matrix3::new(0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0);
    Isometry::from_parts(
        nalgebra::Translation3::identity(),
        Rotation::from_matrix(&m),
    )
}

/// A detection as `vision_msgs` has it: one hypothesis (the kind as class id, score 1),
/// the label as detection id, the pose given in `header.frame_id` (`pose`) as both the
/// hypothesis' pose and the box's centre.
pub fn detection_msg(
    d: &skillhost_robot::Detection,
    pose: Isometry,
    header: crate::msgs::std_msgs::Header,
) -> crate::msgs::vision_msgs::Detection3D {
    use crate::msgs::vision_msgs::{
        BoundingBox3D, Detection3D, ObjectHypothesis, ObjectHypothesisWithPose,
    };
    let pose: Pose = pose.into();
    Detection3D {
        header,
        results: vec![ObjectHypothesisWithPose {
            hypothesis: ObjectHypothesis {
                class_id: d.kind.clone(),
                score: 1.0,
            },
            pose: geo::PoseWithCovariance {
                pose,
                ..Default::default()
            },
        }],
        bbox: BoundingBox3D {
            center: pose,
            size: d.size.into(),
        },
        id: d.label.clone().unwrap_or_default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slightly_denormalised_quaternion_is_renormalised() {
        let q = Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.004,
        };
        let r = Rotation::try_from(q).unwrap();
        assert!((r.quaternion().norm() - 1.0).abs() < 1e-12);
        assert_eq!(r.angle(), 0.0);
    }

    #[test]
    fn what_tf2_refuses_is_refused() {
        let zero = Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0,
        };
        assert_eq!(
            Rotation::try_from(zero),
            Err(ConvertError::NotARotation { norm_squared: 0.0 })
        );
        let mut pose = Pose::default();
        pose.position.y = f64::NAN;
        assert_eq!(Isometry::try_from(pose), Err(ConvertError::NonFinite));
        let mut transform = Transform::default();
        transform.rotation.x = f64::INFINITY;
        assert_eq!(Isometry::try_from(transform), Err(ConvertError::NonFinite));
    }

    #[test]
    fn times_agree_with_ros2_client() {
        let t = Time {
            sec: -2,
            nanosec: 500_000_000,
        };
        let theirs = ros2_client::builtin_interfaces::Time::from(t);
        assert_eq!(theirs.to_nanos(), -1_500_000_000);
        assert_eq!(Time::from(theirs), t);
        assert_eq!(Time::from(ros2_client::ROSTime::from(t)), t);
        let d = Duration::from_secs_f64(2.25);
        assert_eq!(
            Duration::from(ros2_client::builtin_interfaces::Duration::from(d)),
            d
        );
        assert_eq!(
            Duration::from(std::time::Duration::from_millis(2_250)),
            Duration {
                sec: 2,
                nanosec: 250_000_000
            }
        );
    }

    #[test]
    fn optical_axes_follow_rep_103() {
        let t = super::optical_in_body();
        let z = t * Vector::z();
        let x = t * Vector::x();
        let y = t * Vector::y();
        assert!((z - Vector::x()).norm() < 1e-12, "optical z is forward");
        assert!((x + Vector::y()).norm() < 1e-12, "optical x is right");
        assert!((y + Vector::z()).norm() < 1e-12, "optical y is down");
    }
}
