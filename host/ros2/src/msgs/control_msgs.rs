//! `control_msgs`: the `FollowJointTrajectory` and `GripperCommand` actions of
//! ros2_control's joint-trajectory and gripper controllers, and `PointHead` (a pan-tilt
//! head's controller).
//!
//! Follows ros-controls/control_msgs, branch `jazzy` (5.x, unchanged since 2021 there):
//! `control_msgs/msg/JointTolerance.msg`, `control_msgs/msg/JointComponentTolerance.msg`,
//! `control_msgs/msg/GripperCommand.msg`, `control_msgs/action/FollowJointTrajectory.action`,
//! `control_msgs/action/GripperCommand.action`, `control_msgs/action/PointHead.action`. (Newer branches add `index` and
//! `multi_dof_index` to the FollowJointTrajectory feedback; Jazzy's has neither.)

use serde::{Deserialize, Serialize};

use super::builtin::Duration;
use super::geometry_msgs::{PointStamped, Vector3};
use super::std_msgs::Header;
use super::trajectory_msgs::{
    JointTrajectory, JointTrajectoryPoint, MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint,
};
use super::{RosAction, ros_type};

/// `control_msgs/msg/JointTolerance`: how far one joint may stray from its setpoint.
/// A tolerance of 0 leaves the controller's default, −1 removes the limit.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTolerance {
    /// The joint.
    pub name: String,
    /// Position tolerance [rad or m].
    pub position: f64,
    /// Velocity tolerance [rad/s or m/s].
    pub velocity: f64,
    /// Acceleration tolerance [rad/s² or m/s²].
    pub acceleration: f64,
}

/// `control_msgs/msg/JointComponentTolerance`: a tolerance on one component of a
/// multi-DOF joint (see the `*_AXIS`, `TRANSLATION`, `ROTATION` constants).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointComponentTolerance {
    /// The joint.
    pub joint_name: String,
    /// Which component the tolerance applies to: one of the constants.
    pub component: u16,
    /// Position tolerance [m or rad].
    pub position: f64,
    /// Velocity tolerance [m/s or rad/s].
    pub velocity: f64,
    /// Acceleration tolerance [m/s² or rad/s²].
    pub acceleration: f64,
}

impl JointComponentTolerance {
    /// The x axis alone [m].
    pub const X_AXIS: u16 = 1;
    /// The y axis alone [m].
    pub const Y_AXIS: u16 = 2;
    /// The z axis alone [m] (floating joints only).
    pub const Z_AXIS: u16 = 3;
    /// The Euclidean distance [m].
    pub const TRANSLATION: u16 = 4;
    /// The angle between the orientations [rad].
    pub const ROTATION: u16 = 5;
}

/// `control_msgs/msg/GripperCommand`: a gripper's target gap and effort limit.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct GripperCommand {
    /// Target gap between the fingers [m].
    pub position: f64,
    /// The most effort to exert [N].
    pub max_effort: f64,
}

ros_type!("control_msgs"; JointTolerance, JointComponentTolerance, GripperCommand);

/// `control_msgs/action/FollowJointTrajectory`.
#[derive(Debug, Clone, Copy)]
pub enum FollowJointTrajectoryAction {}

impl RosAction for FollowJointTrajectoryAction {
    const PACKAGE: &'static str = "control_msgs";
    const NAME: &'static str = "FollowJointTrajectory";
    type Goal = FollowJointTrajectoryGoal;
    type Result = FollowJointTrajectoryResult;
    type Feedback = FollowJointTrajectoryFeedback;
}

/// The goal of `control_msgs/action/FollowJointTrajectory`: a trajectory and the
/// tolerances it must be followed within.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FollowJointTrajectoryGoal {
    /// The trajectory of the single-DOF (revolute, continuous, prismatic) joints.
    pub trajectory: JointTrajectory,
    /// The trajectory of the multi-DOF (planar, floating) joints.
    pub multi_dof_trajectory: MultiDOFJointTrajectory,
    /// Tolerances while executing (violated: `PATH_TOLERANCE_VIOLATED`).
    pub path_tolerance: Vec<JointTolerance>,
    /// Multi-DOF tolerances while executing.
    pub component_path_tolerance: Vec<JointComponentTolerance>,
    /// Tolerances at the end (violated: `GOAL_TOLERANCE_VIOLATED`).
    pub goal_tolerance: Vec<JointTolerance>,
    /// Multi-DOF tolerances at the end.
    pub component_goal_tolerance: Vec<JointComponentTolerance>,
    /// How long after the trajectory's end the goal tolerances may still be reached.
    pub goal_time_tolerance: Duration,
}

/// The result of `control_msgs/action/FollowJointTrajectory`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FollowJointTrajectoryResult {
    /// `SUCCESSFUL` or one of the (negative) error constants.
    pub error_code: i32,
    /// A human-readable account of the error.
    pub error_string: String,
}

impl FollowJointTrajectoryResult {
    /// The trajectory was followed within its tolerances.
    pub const SUCCESSFUL: i32 = 0;
    /// The goal was invalid (e.g. its trajectory lies in the past).
    pub const INVALID_GOAL: i32 = -1;
    /// The goal's joints are not the controller's.
    pub const INVALID_JOINTS: i32 = -2;
    /// The trajectory's header stamp is too old.
    pub const OLD_HEADER_TIMESTAMP: i32 = -3;
    /// A path tolerance was violated.
    pub const PATH_TOLERANCE_VIOLATED: i32 = -4;
    /// A goal tolerance was violated.
    pub const GOAL_TOLERANCE_VIOLATED: i32 = -5;
}

/// The feedback of `control_msgs/action/FollowJointTrajectory` (Jazzy: no `index`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FollowJointTrajectoryFeedback {
    /// Stamp of the sample.
    pub header: Header,
    /// The single-DOF joints, in the order of the points' arrays.
    pub joint_names: Vec<String>,
    /// The setpoint.
    pub desired: JointTrajectoryPoint,
    /// The measured state.
    pub actual: JointTrajectoryPoint,
    /// `desired − actual`.
    pub error: JointTrajectoryPoint,
    /// The multi-DOF joints.
    pub multi_dof_joint_names: Vec<String>,
    /// The multi-DOF setpoint.
    pub multi_dof_desired: MultiDOFJointTrajectoryPoint,
    /// The multi-DOF measured state.
    pub multi_dof_actual: MultiDOFJointTrajectoryPoint,
    /// The multi-DOF error.
    pub multi_dof_error: MultiDOFJointTrajectoryPoint,
}

/// `control_msgs/action/GripperCommand`.
#[derive(Debug, Clone, Copy)]
pub enum GripperCommandAction {}

impl RosAction for GripperCommandAction {
    const PACKAGE: &'static str = "control_msgs";
    const NAME: &'static str = "GripperCommand";
    type Goal = GripperCommandGoal;
    type Result = GripperCommandResult;
    type Feedback = GripperCommandFeedback;
}

/// The goal of `control_msgs/action/GripperCommand`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct GripperCommandGoal {
    /// The command.
    pub command: GripperCommand,
}

/// The result of `control_msgs/action/GripperCommand`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct GripperCommandResult {
    /// The gap between the fingers at the end [m].
    pub position: f64,
    /// The effort exerted at the end [N].
    pub effort: f64,
    /// Whether the gripper is exerting its most effort and not moving.
    pub stalled: bool,
    /// Whether the gripper reached the commanded position.
    pub reached_goal: bool,
}

/// The feedback of `control_msgs/action/GripperCommand` (the same fields as the result).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct GripperCommandFeedback {
    /// The current gap between the fingers [m].
    pub position: f64,
    /// The current effort [N].
    pub effort: f64,
    /// Whether the gripper is exerting its most effort and not moving.
    pub stalled: bool,
    /// Whether the gripper has reached the commanded position.
    pub reached_goal: bool,
}

/// `control_msgs/action/PointHead`: turn a head so that an axis of one of its frames
/// points at a target.
#[derive(Debug, Clone, Copy)]
pub enum PointHeadAction {}

impl RosAction for PointHeadAction {
    const PACKAGE: &'static str = "control_msgs";
    const NAME: &'static str = "PointHead";
    type Goal = PointHeadGoal;
    type Result = PointHeadResult;
    type Feedback = PointHeadFeedback;
}

/// The goal of `control_msgs/action/PointHead`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PointHeadGoal {
    /// The point to look at, in its frame.
    pub target: PointStamped,
    /// The axis of `pointing_frame` that is to point at the target.
    pub pointing_axis: Vector3,
    /// The frame whose axis points (e.g. the camera's).
    pub pointing_frame: String,
    /// The least time the motion takes.
    pub min_duration: Duration,
    /// The fastest the head turns [rad/s]; 0: the controller's own limit.
    pub max_velocity: f64,
}

/// The result of `control_msgs/action/PointHead`: empty in the `.action` file, so one
/// placeholder byte on the wire, as `rosidl` generates for every empty message.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PointHeadResult {
    /// Always 0.
    pub structure_needs_at_least_one_member: u8,
}

/// The feedback of `control_msgs/action/PointHead`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PointHeadFeedback {
    /// The angle between the pointing axis and the target now [rad].
    pub pointing_angle_error: f64,
}

impl ros2_client::Message for PointHeadGoal {}
impl ros2_client::Message for PointHeadResult {}
impl ros2_client::Message for PointHeadFeedback {}
impl ros2_client::Message for FollowJointTrajectoryGoal {}
impl ros2_client::Message for FollowJointTrajectoryResult {}
impl ros2_client::Message for FollowJointTrajectoryFeedback {}
impl ros2_client::Message for GripperCommandGoal {}
impl ros2_client::Message for GripperCommandResult {}
impl ros2_client::Message for GripperCommandFeedback {}
