//! The gripper: `GripperCommand` to a position (open) or to zero with an effort
//! (close); a gripper that stalls on the way closed is holding something, and one whose
//! fingers (the gripper joint in the joint states) close further since has lost it.

use super::Ros2Robot;
use super::action::Ended;
use crate::msgs::control_msgs::{GripperCommand, GripperCommandAction, GripperCommandGoal};
use skillhost_robot::{GripState, Gripper, GripperStatus, PrimitiveError, Real, Result};

/// Fingers this much narrower than where they stopped on a part have lost it [m]: more
/// than a grasp's compliance.
const LOST_PART: Real = 0.005;

impl Ros2Robot {
    fn command(
        &mut self,
        position: Real,
        max_effort: Real,
        closing: bool,
    ) -> Result<GripperStatus> {
        let goal = GripperCommandGoal {
            command: GripperCommand {
                position,
                max_effort,
            },
        };
        let t = self.timeouts.answer;
        let (ended, _) = self.timed_call::<GripperCommandAction>(|c| &c.gripper, goal, t, t + t)?;
        let r = match ended {
            Ended::Succeeded(r) => r,
            Ended::Failed(status, _) => {
                return Err(PrimitiveError::Failed(format!(
                    "{}: the gripper did not finish ({status:?})",
                    self.clients.gripper.0
                )));
            }
        };
        self.gripper = GripperStatus {
            width: r.position,
            state: match (r.stalled, closing) {
                (true, _) => GripState::Holding,
                (false, true) => GripState::NoPart,
                (false, false) => GripState::Open,
            },
        };
        Ok(self.gripper.clone())
    }
}

impl Gripper for Ros2Robot {
    fn open(&mut self, width: Real) -> Result<GripperStatus> {
        if !(0.0..=self.profile.gripper_max_width).contains(&width) {
            return Err(PrimitiveError::InvalidArgument(format!(
                "width {width:.3} m is outside the gripper's stroke 0..{:.3} m",
                self.profile.gripper_max_width
            )));
        }
        self.command(width, 0.0, false)
    }

    fn close(&mut self, force: Real) -> Result<GripperStatus> {
        if !(force.is_finite() && force > 0.0) {
            return Err(PrimitiveError::InvalidArgument(format!(
                "grip force {force} N must be a positive number"
            )));
        }
        self.command(0.0, force, true)
    }

    fn gripper_status(&self) -> GripperStatus {
        let mut status = self.gripper.clone();
        if let Some(width) = self.latest.joint(&self.profile.interfaces.gripper_joint) {
            status.width = width;
            if status.state == GripState::Holding && width < self.gripper.width - LOST_PART {
                status.state = GripState::NoPart;
            }
        }
        status
    }
}
