//! The base: Nav2's `NavigateToPose` to a pose in the map frame, odometry for where it
//! is, and `cmd_vel` for velocity control (one command per cycle; the robot's controller
//! holds each until its watchdog runs out, so a caller ends with a zero velocity).

use super::Ros2Robot;
use super::action::Ended;
use super::state::twist;
use crate::msgs::builtin::Time;
use crate::msgs::geometry_msgs::PoseStamped;
use crate::msgs::nav2_msgs::{NavigateToPoseAction, NavigateToPoseGoal};
use crate::msgs::std_msgs::Header;
use skillhost_robot::{
    Base, BaseVelocity, Isometry, NavigationReport, PrimitiveError, Real, Result,
};

impl Base for Ros2Robot {
    fn navigate_to(&mut self, goal: &Isometry) -> Result<NavigationReport> {
        let from = self.base_pose();
        let request = NavigateToPoseGoal {
            pose: PoseStamped {
                header: Header {
                    stamp: Time::now(),
                    frame_id: self.profile.interfaces.frames.map.clone(),
                },
                pose: (*goal).into(),
            },
            behavior_tree: String::new(),
        };
        let (accept, finish) = (self.timeouts.answer, self.timeouts.navigation);
        let (ended, took) =
            self.timed_call::<NavigateToPoseAction>(|c| &c.navigation, request, accept, finish)?;
        match ended {
            Ended::Succeeded(_) => {
                // The odometry after the arrival ([`Ros2Robot::timed_call`] waited for it).
                let pose = self.base_pose();
                Ok(NavigationReport {
                    distance: (pose.translation.vector - from.translation.vector).norm(),
                    pose,
                    duration: took,
                })
            }
            Ended::Failed(_, r) => Err(PrimitiveError::Unreachable(format!(
                "{}: {}",
                self.clients.navigation.0, r.error_msg
            ))),
        }
    }

    fn base_pose(&self) -> Isometry {
        self.latest.base().unwrap_or_else(Isometry::identity)
    }

    fn drive(&mut self, velocity: &BaseVelocity, dt: Real) -> Result<Isometry> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 1.0) {
            return Err(PrimitiveError::InvalidArgument(format!(
                "a drive cycle of {dt} s (0 < dt ≤ 1)"
            )));
        }
        let cmd = twist(velocity.forward, velocity.lateral, velocity.turn);
        self.runtime
            .block_on(self.cmd_vel.async_publish(cmd))
            .map_err(|e| PrimitiveError::Failed(format!("cmd_vel: {e:?}")))?;
        std::thread::sleep(std::time::Duration::from_secs_f64(dt));
        self.clock += dt;
        Ok(self.base_pose())
    }
}
