//! The robot and world model a command acts on: a simulated robot in a scenario, or a
//! robot driven over ROS 2 (`--robot ros2:PROFILE`) with the scenario's world model.

use crate::sim::scenario;
use anyhow::{Context as _, bail};
use parking_lot::{Mutex, RwLock};
use skillhost_sim::{Profile, Scenario, events};
use std::path::Path;
use std::sync::Arc;

/// What `--robot ros2:...` starts with.
pub const ROS2_PREFIX: &str = "ros2:";

/// A robot in a scenario, with the world model it starts from, ready for executions.
pub struct Cell {
    /// What executions act on.
    pub ctx: skillhost_runtime::Context,
    /// The simulated robot, for its event log and ground truth; `None` for a robot
    /// driven over ROS 2 (whose truth is its own).
    pub sim: Option<Arc<Mutex<skillhost_sim::SimRobot>>>,
    /// The scenario.
    pub scenario: Scenario,
    /// The profile.
    pub profile: Arc<Profile>,
    /// "on the simulated ... in `...` (seed N)", or "on the ROS 2 robot ...".
    pub place: String,
    /// The robot's frames, as a recording names them (a ROS 2 robot's own).
    pub frames: skillhost_ros2::Frames,
}

impl Cell {
    /// Scenario `world` (file or shipped name) with robot `robot`: a profile (file or
    /// shipped name) simulated with `seed`, or `ros2:PROFILE`.
    pub fn new(world: &str, robot: &str, seed: u64) -> anyhow::Result<Cell> {
        Cell::disturbed(world, robot, seed, None, None)
    }

    /// The same, with the scripted disturbances of the file `disturb` and the random
    /// faults of the file `faults` (a simulated robot's only).
    pub fn disturbed(
        world: &str,
        robot: &str,
        seed: u64,
        disturb: Option<&Path>,
        faults: Option<&Path>,
    ) -> anyhow::Result<Cell> {
        if let Some(name) = robot.strip_prefix(ROS2_PREFIX) {
            if disturb.is_some() || faults.is_some() {
                bail!(
                    "--disturb and --faults script the in-process simulator; `{robot}` is a \
                     robot driven over ROS 2"
                );
            }
            return Cell::ros2(world, name);
        }
        let scenario = scenario(world)?;
        let profile = Arc::new(crate::sim::profile(robot)?);
        let model = scenario.world_model(&profile);
        let mut robot = skillhost_sim::SimRobot::new(profile.clone(), &scenario, seed);
        if let Some(path) = disturb {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            robot = robot.with_disturbances(skillhost_sim::disturbance::parse(&text, path)?);
        }
        if let Some(path) = faults {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            robot = robot.with_faults(skillhost_sim::Faults::parse(&text, path)?);
        }
        let sim = Arc::new(Mutex::new(robot));
        let place = format!(
            "on the simulated {} in `{}` (seed {seed})",
            profile.name, scenario.name
        );
        Ok(Cell {
            ctx: skillhost_runtime::Context {
                world: Arc::new(RwLock::new(model)),
                robot: sim.clone(),
                cancel: Default::default(),
            },
            sim: Some(sim),
            scenario,
            profile,
            place,
            frames: skillhost_ros2::Frames::default(),
        })
    }

    /// The robot of profile `name` (a file, or a shipped name) driven over ROS 2 on the
    /// profile's `[ros2]` interfaces (the domain from `ROS_DOMAIN_ID` when set), with the
    /// world model of scenario `world`.
    fn ros2(world: &str, name: &str) -> anyhow::Result<Cell> {
        let path = Profile::path_of(name)?;
        let scenario = scenario(world)?;
        let profile = Arc::new(Profile::load(&path)?);
        let mut ros = skillhost_ros2::Ros2Profile::load(&path)?;
        if let Ok(d) = std::env::var("ROS_DOMAIN_ID") {
            ros.interfaces.domain_id = d
                .trim()
                .parse()
                .ok()
                .filter(|d| *d <= 232)
                .with_context(|| format!("ROS_DOMAIN_ID={d}: a DDS domain id is 0 to 232"))?;
        }
        let domain = ros.interfaces.domain_id;
        let frames = ros.interfaces.frames.clone();
        let robot = skillhost_ros2::Ros2Robot::connect(ros, skillhost_ros2::Timeouts::default())
            .with_context(|| format!("connecting to the ROS 2 robot `{name}`"))?;
        let place = format!(
            "on the ROS 2 robot {} (DDS domain {domain}) in `{}`",
            profile.name, scenario.name
        );
        Ok(Cell {
            ctx: skillhost_runtime::Context {
                world: Arc::new(RwLock::new(scenario.world_model(&profile))),
                robot: Arc::new(Mutex::new(robot)),
                cancel: Default::default(),
            },
            sim: None,
            scenario,
            profile,
            place,
            frames,
        })
    }

    /// What the robot's clock counts, for reports: "simulated" time, or the time spent
    /// "on the robot" (a ROS 2 robot's clock is the wall time of its primitives).
    pub fn clock_word(&self) -> &'static str {
        if self.sim.is_some() {
            "simulated"
        } else {
            "on the robot"
        }
    }

    /// Records the robot's commands into the MCAP file `path` from now on (the robot
    /// executions use is replaced by a recorded one). The world model's commits are
    /// recorded once [`skillhost_record::record_commits`] is called too ([`Cell::record`]
    /// does both).
    pub fn record_robot(&mut self, path: &Path) -> anyhow::Result<skillhost_record::Recorder> {
        let time = if self.sim.is_some() {
            skillhost_record::TimeBase::simulated_from_now()
        } else {
            skillhost_record::TimeBase::Wall
        };
        let recorder = skillhost_record::Recorder::create(path, self.frames.clone(), time)?;
        let recorded = skillhost_record::Recorded::new(self.ctx.robot.clone(), recorder.clone());
        self.ctx.robot = Arc::new(Mutex::new(recorded));
        Ok(recorder)
    }

    /// Records the robot's commands and the world model's commits into `path`.
    pub fn record(&mut self, path: &Path) -> anyhow::Result<skillhost_record::Recorder> {
        let recorder = self.record_robot(path)?;
        skillhost_record::record_commits(&mut self.ctx.world.write(), recorder.clone());
        Ok(recorder)
    }

    /// The simulated robot's event log as JSON lines; `None` for a ROS 2 robot.
    pub fn event_log(&self) -> Option<String> {
        self.sim
            .as_ref()
            .map(|s| events::to_json_lines(s.lock().events()))
    }
}
