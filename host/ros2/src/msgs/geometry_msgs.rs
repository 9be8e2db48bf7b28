//! `geometry_msgs`: points, vectors, rotations, poses, transforms, twists and wrenches.
//!
//! Follows ros2/common_interfaces, branch `jazzy` (5.3.x): `geometry_msgs/msg/{Vector3,
//! Point, PointStamped, Quaternion, Pose, PoseStamped, Transform, TransformStamped, Twist,
//! PoseWithCovariance, TwistWithCovariance, Wrench, WrenchStamped}.msg`.

use serde::{Deserialize, Serialize};

use super::std_msgs::Header;
use super::{big_array, ros_type};

/// `geometry_msgs/msg/Vector3`: a free vector (a direction, velocity, force…).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component.
    pub z: f64,
}

/// `geometry_msgs/msg/Point`: a position in free space.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x coordinate [m].
    pub x: f64,
    /// y coordinate [m].
    pub y: f64,
    /// z coordinate [m].
    pub z: f64,
}

/// `geometry_msgs/msg/PointStamped`: a position in a frame at a time.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PointStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The position.
    pub point: Point,
}

/// `geometry_msgs/msg/Quaternion`: an orientation as `x, y, z, w` (in that order on the
/// wire). The default is the identity (`w = 1`), as the `.msg` declares.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x of the vector part.
    pub x: f64,
    /// y of the vector part.
    pub y: f64,
    /// z of the vector part.
    pub z: f64,
    /// The scalar part.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Quaternion {
        Quaternion::IDENTITY
    }
}

impl Quaternion {
    /// No rotation.
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };
}

/// `geometry_msgs/msg/Pose`: a position and an orientation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position [m].
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `geometry_msgs/msg/PoseStamped`: a pose in a frame at a time.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Frame and stamp of the pose.
    pub header: Header,
    /// The pose, in `header.frame_id`.
    pub pose: Pose,
}

/// `geometry_msgs/msg/Transform`: the transform from a child frame to its parent.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Translation [m].
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`: the transform from `child_frame_id` to
/// `header.frame_id` at `header.stamp` (what tf2 broadcasts).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Parent frame and stamp.
    pub header: Header,
    /// The frame whose pose in the parent this is.
    pub child_frame_id: String,
    /// The child frame's pose in the parent frame.
    pub transform: Transform,
}

/// `geometry_msgs/msg/Twist`: a velocity, linear and angular.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity [m/s].
    pub linear: Vector3,
    /// Angular velocity [rad/s].
    pub angular: Vector3,
}

/// `geometry_msgs/msg/PoseWithCovariance`: a pose estimate with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The estimated pose.
    pub pose: Pose,
    /// Row-major 6×6 covariance over (x, y, z, rotation about x, about y, about z).
    #[serde(with = "big_array")]
    pub covariance: [f64; 36],
}

impl Default for PoseWithCovariance {
    fn default() -> PoseWithCovariance {
        PoseWithCovariance {
            pose: Pose::default(),
            covariance: [0.0; 36],
        }
    }
}

/// `geometry_msgs/msg/TwistWithCovariance`: a velocity estimate with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The estimated velocity.
    pub twist: Twist,
    /// Row-major 6×6 covariance over (x, y, z, rotation about x, about y, about z).
    #[serde(with = "big_array")]
    pub covariance: [f64; 36],
}

impl Default for TwistWithCovariance {
    fn default() -> TwistWithCovariance {
        TwistWithCovariance {
            twist: Twist::default(),
            covariance: [0.0; 36],
        }
    }
}

/// `geometry_msgs/msg/Wrench`: a force and a torque.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Wrench {
    /// Force [N].
    pub force: Vector3,
    /// Torque [N·m].
    pub torque: Vector3,
}

/// `geometry_msgs/msg/WrenchStamped`: a wrench in a frame at a time.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WrenchStamped {
    /// Frame and stamp of the wrench.
    pub header: Header,
    /// The wrench, in `header.frame_id`.
    pub wrench: Wrench,
}

ros_type!("geometry_msgs";
    Vector3, Point, PointStamped, Quaternion, Pose, PoseStamped, Transform, TransformStamped, Twist,
    PoseWithCovariance, TwistWithCovariance, Wrench, WrenchStamped,
);
