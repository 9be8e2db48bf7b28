//! `control_msgs/action/GripperCommand`: a position narrower than the fingers are now
//! closes them with the goal's effort (the simulated gripper stops on what it grips:
//! `stalled`); any other position opens them to it.

use crate::actions::{self, Handler};
use parking_lot::Mutex;
use ros2_client::Node;
use ros2_client::action::GoalEndStatus;
use skillhost_robot::{GripState, Gripper as _};
use skillhost_ros2::Interfaces;
use skillhost_ros2::msgs::control_msgs::{
    GripperCommandAction as Cmd, GripperCommandGoal, GripperCommandResult,
};
use skillhost_ros2::node::NodeError;
use skillhost_sim::SimRobot;
use std::sync::Arc;

/// Finger positions closer than this count as the same [m].
const SAME_WIDTH: f64 = 1e-4;

struct Gripper {
    robot: Arc<Mutex<SimRobot>>,
}

impl Handler<GripperCommandGoal, GripperCommandResult> for Gripper {
    fn check(&self, goal: &GripperCommandGoal) -> Result<(), String> {
        let c = &goal.command;
        if !c.position.is_finite() || !c.max_effort.is_finite() {
            return Err("position and max_effort must be numbers".into());
        }
        Ok(())
    }

    fn execute(&self, goal: GripperCommandGoal) -> (GoalEndStatus, GripperCommandResult) {
        let c = goal.command;
        let mut robot = self.robot.lock();
        let closing = c.position < robot.gripper_status().width - SAME_WIDTH;
        let done = if closing {
            robot.close(c.max_effort)
        } else {
            robot.open(c.position)
        };
        match done {
            Ok(s) => {
                let stalled = s.state == GripState::Holding;
                (
                    GoalEndStatus::Succeeded,
                    GripperCommandResult {
                        position: s.width,
                        effort: if stalled { c.max_effort } else { 0.0 },
                        stalled,
                        reached_goal: !stalled && (s.width - c.position.max(0.0)).abs() < 1e-3,
                    },
                )
            }
            Err(_) => {
                let s = robot.gripper_status();
                (
                    GoalEndStatus::Aborted,
                    GripperCommandResult {
                        position: s.width,
                        ..Default::default()
                    },
                )
            }
        }
    }
}

/// Serves the gripper's controller on `node`.
pub(crate) fn start(
    node: &mut Node,
    robot: &Arc<Mutex<SimRobot>>,
    interfaces: &Interfaces,
    published: &crate::state::PublishNow,
) -> Result<(), NodeError> {
    let name = &interfaces.gripper_command;
    actions::serve::<Cmd, _>(
        node,
        name,
        interfaces,
        published,
        Gripper {
            robot: robot.clone(),
        },
    )
}
