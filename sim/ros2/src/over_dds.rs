//! [`OverDds`]: a simulated robot driven over DDS within one process — the simulator
//! served on ROS 2 ([`SimServer`]) and the ROS 2 backend ([`Ros2Robot`]) connected to
//! it. Every primitive goes through the wire and back; the host's hooks (the
//! disturbance script "after skill N", the event log, the saved state) reach the
//! simulator directly, since none of them moves the robot. This is how the
//! conformance suite and the benchmarks run a case "over ROS 2" on a fresh simulated
//! robot each.

use crate::{ServeError, SimServer};
use parking_lot::Mutex;
use skillhost_robot::{
    Arm, Base, BaseVelocity, Detection, Gripper, GripperStatus, Guard, GuardedReport, Isometry,
    MotionReport, NavigationReport, Observation, Perception, Point, Real, Region, Result, Robot,
    RobotHooks, RobotInfo, Vector,
};
use skillhost_ros2::{ConnectError, Ros2Profile, Ros2Robot, Timeouts};
use skillhost_sim::SimRobot;
use std::sync::Arc;

/// Why the pair could not start.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OverDdsError {
    /// Serving the simulator.
    #[error("serving the simulator: {0}")]
    Serve(#[from] ServeError),
    /// Connecting the backend.
    #[error("connecting the ROS 2 backend: {0}")]
    Connect(#[from] ConnectError),
}

/// The simulated robot, driven over DDS (see the module docs).
pub struct OverDds {
    // Dropped in this order: the backend, then the server.
    ros: Ros2Robot,
    sim: Arc<Mutex<SimRobot>>,
    server: SimServer,
}

impl OverDds {
    /// Serves `sim` on the interfaces of `profile` under `namespace` (absolute, unique
    /// on the domain) and connects the backend to it.
    pub fn start(
        sim: Arc<Mutex<SimRobot>>,
        mut profile: Ros2Profile,
        namespace: &str,
    ) -> Result<OverDds, OverDdsError> {
        let server = SimServer::serve(sim.clone(), profile.interfaces.clone(), namespace)?;
        profile.interfaces = server.interfaces().clone();
        let ros = Ros2Robot::connect(profile, Timeouts::default())?;
        Ok(OverDds { ros, sim, server })
    }

    /// The simulated robot (its truth).
    pub fn sim(&self) -> &Arc<Mutex<SimRobot>> {
        &self.sim
    }

    /// Puts `fresh` in the simulator's place, behind the same interfaces, and resyncs
    /// the backend: a new case on the same connection (starting a server and a
    /// backend costs DDS discovery, a reset costs one state sample).
    pub fn reset(&mut self, fresh: SimRobot) -> Result<(), skillhost_robot::PrimitiveError> {
        *self.sim.lock() = fresh;
        self.ros.resync(|| self.server.publish_state_now())
    }
}

impl Arm for OverDds {
    fn move_to(&mut self, target: &Isometry) -> Result<MotionReport> {
        self.ros.move_to(target)
    }
    fn move_guarded(&mut self, direction: &Vector, guard: &Guard) -> Result<GuardedReport> {
        self.ros.move_guarded(direction, guard)
    }
    fn tool_pose(&self) -> Isometry {
        self.ros.tool_pose()
    }
    fn can_reach(&self, target: &Isometry) -> bool {
        self.ros.can_reach(target)
    }
}

impl Gripper for OverDds {
    fn open(&mut self, width: Real) -> Result<GripperStatus> {
        self.ros.open(width)
    }
    fn close(&mut self, force: Real) -> Result<GripperStatus> {
        self.ros.close(force)
    }
    fn gripper_status(&self) -> GripperStatus {
        self.ros.gripper_status()
    }
}

impl Base for OverDds {
    fn navigate_to(&mut self, goal: &Isometry) -> Result<NavigationReport> {
        self.ros.navigate_to(goal)
    }
    fn base_pose(&self) -> Isometry {
        self.ros.base_pose()
    }
    fn drive(&mut self, velocity: &BaseVelocity, dt: Real) -> Result<Isometry> {
        self.ros.drive(velocity, dt)
    }
}

impl Perception for OverDds {
    fn observe(&mut self, region: Option<&Region>, probes: &[Point]) -> Result<Observation> {
        self.ros.observe(region, probes)
    }
    fn detect(&mut self, region: Option<&Region>) -> Result<Vec<Detection>> {
        self.ros.detect(region)
    }
}

impl RobotHooks for OverDds {
    fn execution_finished(&mut self) {
        self.sim.lock().execution_finished();
    }
    fn save_state(&self) -> Option<String> {
        self.sim.lock().save_state()
    }
    fn restore_state(&mut self, state: &str) -> std::result::Result<(), String> {
        self.sim.lock().restore_state(state)
    }
    fn record(&mut self, source: &str, message: &str) {
        self.sim.lock().record(source, message);
    }
}

impl Robot for OverDds {
    fn info(&self) -> RobotInfo {
        self.ros.info()
    }
    fn clock(&self) -> Real {
        self.ros.clock()
    }
}
