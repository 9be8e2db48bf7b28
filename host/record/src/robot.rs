//! [`Recorded`]: a robot whose every command is recorded — the robot's state before and
//! after it, what a look detected, and the command with its outcome as an event.
//! Queries (poses, status, reachability) pass through unrecorded.

use crate::writer::Recorder;
use parking_lot::Mutex;
use skillhost_robot::{
    Arm, Base, BaseVelocity, Detection, Gripper, GripperStatus, Guard, GuardedReport, Isometry,
    JointReading, MotionReport, NavigationReport, Observation, Perception, Real, Region, Result,
    Robot, RobotHooks, RobotInfo, Vector,
};
use std::sync::Arc;

/// A shared robot, recorded.
pub struct Recorded {
    inner: Arc<Mutex<dyn Robot>>,
    recorder: Recorder,
}

impl Recorded {
    /// `robot`, with its commands written to `recorder` (its state is sampled once now).
    pub fn new(robot: Arc<Mutex<dyn Robot>>, recorder: Recorder) -> Recorded {
        recorder.sample(&*robot.lock());
        Recorded {
            inner: robot,
            recorder,
        }
    }

    /// Runs the command `name` on the robot, sampling its state before and after.
    fn command<T>(&self, name: &str, run: impl FnOnce(&mut dyn Robot) -> Result<T>) -> Result<T> {
        let mut robot = self.inner.lock();
        self.recorder.sample(&*robot);
        let out = run(&mut *robot);
        self.recorder.sample(&*robot);
        self.recorder
            .primitive(&*robot, name, out.as_ref().err().map(|e| e.to_string()));
        out
    }

    /// A look: recorded as a command, and what it detected.
    fn look<T>(
        &self,
        name: &str,
        run: impl FnOnce(&mut dyn Robot) -> Result<T>,
        seen: impl Fn(&T) -> &[Detection],
    ) -> Result<T> {
        let out = self.command(name, run)?;
        self.recorder.detections(&*self.inner.lock(), seen(&out));
        Ok(out)
    }
}

impl Arm for Recorded {
    fn move_to(&mut self, target: &Isometry) -> Result<MotionReport> {
        self.command("arm.move-to", |r| r.move_to(target))
    }

    fn move_guarded(&mut self, direction: &Vector, guard: &Guard) -> Result<GuardedReport> {
        self.command("arm.move-guarded", |r| r.move_guarded(direction, guard))
    }

    fn tool_pose(&self) -> Isometry {
        self.inner.lock().tool_pose()
    }

    fn can_reach(&self, target: &Isometry) -> bool {
        self.inner.lock().can_reach(target)
    }
}

impl Gripper for Recorded {
    fn open(&mut self, width: Real) -> Result<GripperStatus> {
        self.command("gripper.open", |r| r.open(width))
    }

    fn close(&mut self, force: Real) -> Result<GripperStatus> {
        self.command("gripper.close", |r| r.close(force))
    }

    fn gripper_status(&self) -> GripperStatus {
        self.inner.lock().gripper_status()
    }
}

impl Base for Recorded {
    fn navigate_to(&mut self, goal: &Isometry) -> Result<NavigationReport> {
        self.command("base.navigate-to", |r| r.navigate_to(goal))
    }

    fn base_pose(&self) -> Isometry {
        self.inner.lock().base_pose()
    }

    fn drive(&mut self, velocity: &BaseVelocity, dt: Real) -> Result<Isometry> {
        self.command("base.drive", |r| r.drive(velocity, dt))
    }
}

impl Perception for Recorded {
    fn observe(
        &mut self,
        region: Option<&Region>,
        probes: &[skillhost_robot::Point],
    ) -> Result<Observation> {
        self.look(
            "perception.observe",
            |r| r.observe(region, probes),
            |o| &o.detections,
        )
    }

    fn detect(&mut self, region: Option<&Region>) -> Result<Vec<Detection>> {
        self.look("perception.detect", |r| r.detect(region), |d| d)
    }
}

impl RobotHooks for Recorded {
    fn execution_finished(&mut self) {
        self.inner.lock().execution_finished();
    }

    fn save_state(&self) -> Option<String> {
        // Asked from inside a commit: a thread that holds the robot itself must not wait
        // for it (the state is then saved with the next commit).
        self.inner.try_lock()?.save_state()
    }

    fn restore_state(&mut self, state: &str) -> std::result::Result<(), String> {
        let out = self.inner.lock().restore_state(state);
        self.recorder.sample(&*self.inner.lock());
        out
    }

    fn record(&mut self, source: &str, message: &str) {
        self.recorder.event(&serde_json::json!({
            "type": "decision",
            "source": source,
            "message": message,
        }));
        self.inner.lock().record(source, message);
    }

    fn joint_state(&self) -> Option<JointReading> {
        self.inner.lock().joint_state()
    }
}

impl Robot for Recorded {
    fn info(&self) -> RobotInfo {
        self.inner.lock().info()
    }

    fn clock(&self) -> Real {
        self.inner.lock().clock()
    }
}
