//! The arm: a pose is turned into joint values by the profile's chain (from where the
//! arm is, so it keeps its configuration) and sent to the trajectory controller as one
//! point reached in joint space — the blind strategy; the controller reports a
//! collision as a path tolerance violation.

use super::Ros2Robot;
use super::action::Ended;
use crate::msgs::builtin::Duration as RosDuration;
use crate::msgs::control_msgs::{
    FollowJointTrajectoryAction, FollowJointTrajectoryGoal, FollowJointTrajectoryResult,
};
use crate::msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use rand::SeedableRng as _;
use skillhost_robot::{
    Arm, Guard, GuardedReport, Isometry, MotionReport, MotionStrategy, PrimitiveError, Real,
    Result, Vector,
};

/// Random restarts of inverse kinematics before a pose counts as out of reach.
const IK_RESTARTS: usize = 12;

impl Ros2Robot {
    /// Joint values that put the tool at `target` (map frame), starting from `q`.
    fn solve(&self, target: &Isometry, q: &[Real]) -> Option<Vec<Real>> {
        let base = self.latest.base()?;
        let local = base.inverse() * target;
        let t = local.translation.vector;
        // Seeded by the target: the same question always gets the same answer.
        let seed = [t.x, t.y, t.z, local.rotation.w]
            .iter()
            .fold(0x5eed_u64, |h, v| {
                (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3)
            });
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        self.profile.chain.inverse(&local, q, IK_RESTARTS, &mut rng)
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
}

impl Arm for Ros2Robot {
    fn move_to(&mut self, target: &Isometry) -> Result<MotionReport> {
        let q = self.joints()?;
        let t = target.translation.vector;
        let Some(goal) = self.solve(target, &q) else {
            return Err(PrimitiveError::Unreachable(format!(
                "tool pose ({:.3}, {:.3}, {:.3}): no inverse-kinematics solution within the joint limits",
                t.x, t.y, t.z
            )));
        };
        let duration = self.motion_time(&q, &goal);
        let trajectory = FollowJointTrajectoryGoal {
            trajectory: JointTrajectory {
                joint_names: self.profile.joints.clone(),
                points: vec![JointTrajectoryPoint {
                    positions: goal,
                    time_from_start: RosDuration::from_secs_f64(duration),
                    ..Default::default()
                }],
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
