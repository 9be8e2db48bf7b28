//! `trajectory_msgs`: joint-space and multi-DOF trajectories.
//!
//! Follows ros2/common_interfaces, branch `jazzy` (5.3.x):
//! `trajectory_msgs/msg/{JointTrajectory, JointTrajectoryPoint, MultiDOFJointTrajectory,
//! MultiDOFJointTrajectoryPoint}.msg`.

use serde::{Deserialize, Serialize};

use super::builtin::Duration;
use super::geometry_msgs::{Transform, Twist};
use super::ros_type;
use super::std_msgs::Header;

/// `trajectory_msgs/msg/JointTrajectory`: waypoints for a set of single-DOF joints.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// When the trajectory starts (zero: now) and its frame.
    pub header: Header,
    /// The joints, in the order of every point's arrays.
    pub joint_names: Vec<String>,
    /// The waypoints, in time order.
    pub points: Vec<JointTrajectoryPoint>,
}

/// `trajectory_msgs/msg/JointTrajectoryPoint`: one waypoint; each array is empty or
/// parallel to the trajectory's `joint_names`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    /// Positions [rad or m].
    pub positions: Vec<f64>,
    /// Velocities [rad/s or m/s].
    pub velocities: Vec<f64>,
    /// Accelerations [rad/s² or m/s²].
    pub accelerations: Vec<f64>,
    /// Efforts [N·m or N].
    pub effort: Vec<f64>,
    /// When to reach the point, from the trajectory's start.
    pub time_from_start: Duration,
}

/// `trajectory_msgs/msg/MultiDOFJointTrajectory`: waypoints for multi-DOF (planar,
/// floating) joints.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiDOFJointTrajectory {
    /// When the trajectory starts (zero: now) and its frame.
    pub header: Header,
    /// The joints, in the order of every point's arrays.
    pub joint_names: Vec<String>,
    /// The waypoints, in time order.
    pub points: Vec<MultiDOFJointTrajectoryPoint>,
}

/// `trajectory_msgs/msg/MultiDOFJointTrajectoryPoint`: one waypoint; each array is
/// empty or parallel to the trajectory's `joint_names`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiDOFJointTrajectoryPoint {
    /// Poses of the joints.
    pub transforms: Vec<Transform>,
    /// Velocities.
    pub velocities: Vec<Twist>,
    /// Accelerations.
    pub accelerations: Vec<Twist>,
    /// When to reach the point, from the trajectory's start.
    pub time_from_start: Duration,
}

ros_type!("trajectory_msgs";
    JointTrajectory, JointTrajectoryPoint, MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint,
);
