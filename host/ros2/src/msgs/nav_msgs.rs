//! `nav_msgs`: odometry.
//!
//! Follows ros2/common_interfaces, branch `jazzy` (5.3.x): `nav_msgs/msg/Odometry.msg`.

use serde::{Deserialize, Serialize};

use super::geometry_msgs::{PoseWithCovariance, TwistWithCovariance};
use super::ros_type;
use super::std_msgs::Header;

/// `nav_msgs/msg/Odometry`: an estimate of a base's pose and velocity.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp, and the frame of `pose` (typically `odom`).
    pub header: Header,
    /// The frame of `twist` (typically `base_link`).
    pub child_frame_id: String,
    /// The pose, in `header.frame_id`.
    pub pose: PoseWithCovariance,
    /// The velocity, in `child_frame_id`.
    pub twist: TwistWithCovariance,
}

ros_type!("nav_msgs"; Odometry);
