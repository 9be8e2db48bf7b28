//! `control_msgs/action/FollowJointTrajectory`: the arm's joint trajectory controller.
//! A goal names every joint of the arm (in any order) and gives one position per joint
//! in each point; the arm moves through the points in joint space and stops at the
//! first collision (`PATH_TOLERANCE_VIOLATED`, "collision with ...").

use crate::actions::{self, Handler};
use parking_lot::Mutex;
use ros2_client::Node;
use ros2_client::action::GoalEndStatus;
use skillhost_robot::PrimitiveError;
use skillhost_ros2::Interfaces;
use skillhost_ros2::msgs::control_msgs::{
    FollowJointTrajectoryAction as Fjt, FollowJointTrajectoryGoal, FollowJointTrajectoryResult,
};
use skillhost_ros2::node::NodeError;
use skillhost_sim::SimRobot;
use std::sync::Arc;

struct Arm {
    robot: Arc<Mutex<SimRobot>>,
    joints: Vec<String>,
}

impl Arm {
    /// The goal's points as joint values in the arm's order, or why they are not.
    fn waypoints(&self, goal: &FollowJointTrajectoryGoal) -> Result<Vec<Vec<f64>>, String> {
        let t = &goal.trajectory;
        let mut index = Vec::with_capacity(self.joints.len());
        for j in &self.joints {
            match t.joint_names.iter().position(|n| n == j) {
                Some(i) => index.push(i),
                None => return Err(format!("joint `{j}` is not in the trajectory")),
            }
        }
        if let Some(n) = t.joint_names.iter().find(|n| !self.joints.contains(n)) {
            return Err(format!("the arm has no joint `{n}`"));
        }
        if t.points.is_empty() {
            return Err("the trajectory has no points".into());
        }
        t.points
            .iter()
            .enumerate()
            .map(|(k, p)| {
                if p.positions.len() != t.joint_names.len() {
                    return Err(format!(
                        "point {}: {} positions for {} joints",
                        k + 1,
                        p.positions.len(),
                        t.joint_names.len()
                    ));
                }
                Ok(index.iter().map(|&i| p.positions[i]).collect())
            })
            .collect()
    }
}

impl Handler<FollowJointTrajectoryGoal, FollowJointTrajectoryResult> for Arm {
    fn check(&self, goal: &FollowJointTrajectoryGoal) -> Result<(), String> {
        self.waypoints(goal).map(|_| ())
    }

    fn execute(
        &self,
        goal: FollowJointTrajectoryGoal,
    ) -> (GoalEndStatus, FollowJointTrajectoryResult) {
        let result = |code, text: String| FollowJointTrajectoryResult {
            error_code: code,
            error_string: text,
        };
        let points = match self.waypoints(&goal) {
            Ok(p) => p,
            Err(e) => {
                return (
                    GoalEndStatus::Aborted,
                    result(FollowJointTrajectoryResult::INVALID_JOINTS, e),
                );
            }
        };
        let done = self.robot.lock().follow_joint_trajectory(&points);
        match done {
            Ok(_) => (
                GoalEndStatus::Succeeded,
                result(FollowJointTrajectoryResult::SUCCESSFUL, String::new()),
            ),
            Err(e @ PrimitiveError::Collision { .. }) => (
                GoalEndStatus::Aborted,
                result(
                    FollowJointTrajectoryResult::PATH_TOLERANCE_VIOLATED,
                    e.to_string(),
                ),
            ),
            Err(e @ PrimitiveError::InvalidArgument(_)) => (
                GoalEndStatus::Aborted,
                result(FollowJointTrajectoryResult::INVALID_GOAL, e.to_string()),
            ),
            Err(e) => (
                GoalEndStatus::Aborted,
                result(
                    FollowJointTrajectoryResult::PATH_TOLERANCE_VIOLATED,
                    e.to_string(),
                ),
            ),
        }
    }
}

/// Serves the arm's trajectory controller on `node`.
pub(crate) fn start(
    node: &mut Node,
    robot: &Arc<Mutex<SimRobot>>,
    interfaces: &Interfaces,
    published: &crate::state::PublishNow,
) -> Result<(), NodeError> {
    let name = &interfaces.follow_joint_trajectory;
    let joints = robot.lock().joint_names();
    actions::serve::<Fjt, _>(
        node,
        name,
        interfaces,
        published,
        Arm {
            robot: robot.clone(),
            joints,
        },
    )
}
