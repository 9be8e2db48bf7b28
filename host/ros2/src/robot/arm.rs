//! The arm: a pose is turned into a joint trajectory here, as a blind arm's controller
//! would ([`skillhost_kinematics::controller`]: the same decisions as the simulator's
//! blind arm) — with a load, a linear motion along the line where the arm can keep its
//! configuration; otherwise a joint motion to the solution that keeps the
//! configuration (with a load: the one whose tool path stays closest to the line). The
//! trajectory controller follows the waypoints and reports a collision as a path
//! tolerance violation.

use super::Ros2Robot;
use super::action::Ended;
use crate::msgs::builtin::Duration as RosDuration;
use crate::msgs::control_msgs::{
    FollowJointTrajectoryAction, FollowJointTrajectoryGoal, FollowJointTrajectoryResult,
};
use crate::msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use skillhost_kinematics::controller::{self, LINE_TURN, SHORT_LINE, SHORT_TURN};
use skillhost_robot::{
    Arm, GripState, Guard, GuardedReport, Isometry, MotionReport, MotionStrategy, PrimitiveError,
    Real, Result, Vector,
};

/// Random restarts of inverse kinematics before a pose counts as out of reach.
const IK_RESTARTS: usize = 12;
/// The seed of the controller's choices: one robot, one stream of answers.
const SEED: u64 = 0;

impl Ros2Robot {
    /// Joint values that put the tool at `target` (map frame), starting from `q`.
    fn solve(&self, target: &Isometry, q: &[Real]) -> Option<Vec<Real>> {
        let local = self.latest.base()?.inverse() * target;
        controller::solve(&self.profile.chain, q, &local, IK_RESTARTS, 0, SEED)
    }

    /// The motion's time at the joints' velocity limits.
    fn motion_time(&self, a: &[Real], b: &[Real]) -> Real {
        self.profile
            .chain
            .joints()
            .iter()
            .zip(a.iter().zip(b))
            .map(|(j, (x, y))| (x - y).abs() / j.velocity.max(1e-3))
            .fold(0.0, Real::max)
    }

    /// The joint path from `q` to `target` (map frame) that the controller takes; its
    /// first entry is `q`.
    fn path_to(&self, target: &Isometry, q: &[Real]) -> Result<Vec<Vec<Real>>> {
        let t = target.translation.vector;
        let unreachable = || {
            PrimitiveError::Unreachable(format!(
                "tool pose ({:.3}, {:.3}, {:.3}): no inverse-kinematics solution within the \
                 joint limits",
                t.x, t.y, t.z
            ))
        };
        let chain = &self.profile.chain;
        let base = self
            .latest
            .base()
            .ok_or_else(|| PrimitiveError::Failed("no odometry from the robot".into()))?;
        if self.gripper.state != GripState::Holding {
            let goal = self.solve(target, q).ok_or_else(unreachable)?;
            return Ok(vec![q.to_vec(), goal]);
        }
        // With a load, the load travels the path the skill chose where it can.
        let tool = base * chain.tool(q);
        if let Some(path) = controller::line_path(chain, q, &base, &tool, target, SEED) {
            return Ok(path);
        }
        let span = (t - tool.translation.vector).norm();
        let turn = tool.rotation.angle_to(&target.rotation);
        if span <= SHORT_LINE && turn > LINE_TURN && turn <= SHORT_TURN {
            return Err(PrimitiveError::Unreachable(format!(
                "tool pose ({:.3}, {:.3}, {:.3}): the held load cannot turn there the short \
                 way ({turn:.2} rad) without a joint passing its limit",
                t.x, t.y, t.z
            )));
        }
        let local = base.inverse() * target;
        let goal = controller::joint_goal(chain, q, &local, SEED, |a, b| self.motion_time(a, b))
            .ok_or_else(unreachable)?;
        Ok(vec![q.to_vec(), goal])
    }
}

impl Arm for Ros2Robot {
    fn move_to(&mut self, target: &Isometry) -> Result<MotionReport> {
        let q = self.joints()?;
        let path = self.path_to(target, &q)?;
        let mut duration = 0.0;
        let points = path
            .windows(2)
            .map(|w| {
                duration += self.motion_time(&w[0], &w[1]);
                JointTrajectoryPoint {
                    positions: w[1].clone(),
                    time_from_start: RosDuration::from_secs_f64(duration),
                    ..Default::default()
                }
            })
            .collect();
        let trajectory = FollowJointTrajectoryGoal {
            trajectory: JointTrajectory {
                joint_names: self.profile.joints.clone(),
                points,
                ..Default::default()
            },
            ..Default::default()
        };
        let (accept, finish) = (
            self.timeouts.answer,
            self.timeouts.answer + std::time::Duration::from_secs_f64(duration),
        );
        let (ended, took) =
            self.timed_call::<FollowJointTrajectoryAction>(|c| &c.arm, trajectory, accept, finish)?;
        match ended {
            Ended::Succeeded(_) => Ok(MotionReport {
                strategy: MotionStrategy::Blind,
                duration: took,
            }),
            Ended::Failed(_, r) => Err(motion_error(&r, self.tool_pose())),
        }
    }

    fn move_guarded(&mut self, _direction: &Vector, _guard: &Guard) -> Result<GuardedReport> {
        Err(PrimitiveError::Unsupported(
            "guarded-motion: not yet driven over ROS 2".into(),
        ))
    }

    fn tool_pose(&self) -> Isometry {
        match (self.latest.base(), self.joints()) {
            (Some(base), Ok(q)) => base * self.profile.chain.tool(&q),
            _ => Isometry::identity(),
        }
    }

    fn can_reach(&self, target: &Isometry) -> bool {
        self.joints()
            .ok()
            .and_then(|q| self.solve(target, &q))
            .is_some()
    }
}

/// The primitive error for a trajectory that did not end as sent: a path tolerance
/// violation is a collision (the text names what was hit when the controller says).
fn motion_error(r: &FollowJointTrajectoryResult, at: Isometry) -> PrimitiveError {
    match r.error_code {
        FollowJointTrajectoryResult::PATH_TOLERANCE_VIOLATED => {
            let with = r
                .error_string
                .strip_prefix("collision with ")
                .unwrap_or("an obstacle the robot did not name")
                .to_string();
            PrimitiveError::Collision { with, at }
        }
        FollowJointTrajectoryResult::INVALID_GOAL | FollowJointTrajectoryResult::INVALID_JOINTS => {
            PrimitiveError::InvalidArgument(format!(
                "the trajectory controller refused the trajectory: {}",
                r.error_string
            ))
        }
        code => PrimitiveError::Failed(format!(
            "the trajectory controller stopped (error {code}): {}",
            r.error_string
        )),
    }
}
