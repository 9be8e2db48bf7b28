//! `nav2_msgs`: Nav2's `NavigateToPose` action.
//!
//! Follows ros-navigation/navigation2, branch `jazzy` (1.3.x; the same in every Jazzy
//! release from 1.3.0): `nav2_msgs/action/NavigateToPose.action`. (Newer branches add
//! more error constants and two tracking-error fields to the feedback; Jazzy's has
//! neither.)

use serde::{Deserialize, Serialize};

use super::RosAction;
use super::builtin::Duration;
use super::geometry_msgs::PoseStamped;

/// `nav2_msgs/action/NavigateToPose`.
#[derive(Debug, Clone, Copy)]
pub enum NavigateToPoseAction {}

impl RosAction for NavigateToPoseAction {
    const PACKAGE: &'static str = "nav2_msgs";
    const NAME: &'static str = "NavigateToPose";
    type Goal = NavigateToPoseGoal;
    type Result = NavigateToPoseResult;
    type Feedback = NavigateToPoseFeedback;
}

/// The goal of `nav2_msgs/action/NavigateToPose`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigateToPoseGoal {
    /// Where to go.
    pub pose: PoseStamped,
    /// The behaviour tree to navigate with (a file path or XML); empty: the default.
    pub behavior_tree: String,
}

/// The result of `nav2_msgs/action/NavigateToPose`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigateToPoseResult {
    /// `NONE` or an error code (Jazzy declares only `NONE`; the behaviour tree's nodes
    /// report their own codes here).
    pub error_code: u16,
    /// A human-readable account of the error.
    pub error_msg: String,
}

impl NavigateToPoseResult {
    /// No error.
    pub const NONE: u16 = 0;
}

/// The feedback of `nav2_msgs/action/NavigateToPose`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigateToPoseFeedback {
    /// The robot's current pose.
    pub current_pose: PoseStamped,
    /// Time spent navigating so far.
    pub navigation_time: Duration,
    /// Estimated time to the goal.
    pub estimated_time_remaining: Duration,
    /// How many recoveries have been run.
    pub number_of_recoveries: i16,
    /// Distance left to the goal along the path [m].
    pub distance_remaining: f32,
}

impl ros2_client::Message for NavigateToPoseGoal {}
impl ros2_client::Message for NavigateToPoseResult {}
impl ros2_client::Message for NavigateToPoseFeedback {}
