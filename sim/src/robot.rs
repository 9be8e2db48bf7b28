//! The simulated robot: one profile acting on one world, implementing the host's
//! primitive traits.
//!
//! Two frames matter. The *true* frame is the simulator's ground truth. The *believed*
//! frame is where the robot thinks things are: its localisation error after each drive
//! maps one onto the other (`err = true_base ∘ believed_base⁻¹`). Navigation goals are
//! map goals (the base localises while it drives); arm targets and detections are
//! relative to where the robot believes it stands. Everything the robot
//! reports (tool pose, base pose, detections) is in the believed frame and every target
//! it receives is taken in it, so a localisation error shows up the way it does on a
//! real robot: consistently offset measurements that calibration can correct.

use crate::collision::{self, Obstacle, Part};
use crate::disturbance::{Action, Disturbance, Trigger};
use crate::events::{Event, r};
use crate::navigation::{self, Grid, NavError};
use crate::planner::{self, Settings};
use crate::profile::{MotionKind, Profile};
use crate::scenario::Scenario;
use crate::world::{Fixture, REST_SLACK, World, standing};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use skillhost_contract as contract;
use skillhost_robot::*;
use std::sync::Arc;

mod arm;
mod base;
mod cell;
mod contact;
mod gripper;
mod perception;
mod snapshot;

pub use snapshot::{FixtureState, ItemState, SimSnapshot};

/// Height of a machine's status light above its button [m].
pub const LAMP_HEIGHT: Real = 0.12;

/// A simulated robot in a simulated world.
pub struct SimRobot {
    profile: Arc<Profile>,
    scenario: String,
    world: World,
    fixtures: Vec<Obstacle>,
    /// The fixtures as the scenario declares them: the cell map a blind arm's
    /// controller checks its motions against (a fixture moved later is not in it).
    map: Vec<Obstacle>,
    grid: Grid,
    base_true: Isometry,
    base_belief: Isometry,
    q: Vec<Real>,
    width: Real,
    grip: GripState,
    held: Option<(usize, Isometry)>,
    /// Items standing in the rack, with their pose relative to the base.
    carried: Vec<(usize, Isometry)>,
    clock: Real,
    seed: u64,
    rng: ChaCha8Rng,
    events: Vec<Event>,
    pending: Vec<Disturbance>,
    drives: usize,
    skills: usize,
    /// Random faults and their own stream.
    faults: Option<(crate::Faults, ChaCha8Rng)>,
    /// The base's velocity under velocity control (zero after a navigation).
    velocity: BaseVelocity,
    /// Simulated seconds per wall-clock second, if the robot keeps to a pace.
    pace: Option<Real>,
}

fn xyz(p: &Isometry) -> [Real; 3] {
    [r(p.translation.x), r(p.translation.y), r(p.translation.z)]
}

fn planar_of(p: &Isometry) -> [Real; 3] {
    [r(p.translation.x), r(p.translation.y), r(math::yaw(p))]
}

impl SimRobot {
    /// The robot of `profile` at its start pose in `scenario`, with random seed `seed`
    /// for noise and sampling.
    pub fn new(profile: Arc<Profile>, scenario: &Scenario, seed: u64) -> SimRobot {
        let base = scenario.start_pose(&profile);
        let world = scenario.world.clone();
        let fixtures = collision::obstacles(
            &World {
                items: Vec::new(),
                ..world.clone()
            },
            None,
        );
        let grid = Grid::new(&world, profile.base.footprint[1] / 2.0);
        let mut robot = SimRobot {
            q: profile.arm.home.clone(),
            profile,
            scenario: scenario.name.clone(),
            world,
            map: fixtures.clone(),
            fixtures,
            grid,
            base_true: base,
            base_belief: base,
            width: 0.0,
            grip: GripState::NoPart,
            held: None,
            carried: Vec::new(),
            clock: 0.0,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            events: Vec::new(),
            pending: Vec::new(),
            drives: 0,
            skills: 0,
            faults: None,
            velocity: BaseVelocity::default(),
            pace: None,
        };
        robot.events.push(Event::Start {
            profile: robot.profile.name.clone(),
            scenario: robot.scenario.clone(),
            seed,
            base: planar_of(&base),
        });
        robot
    }

    /// The pace kept, if any (simulated seconds per wall-clock second).
    pub fn pace(&self) -> Option<Real> {
        self.pace
    }

    /// Keeps to a pace of `speed` simulated seconds per wall-clock second (1: real
    /// time): every motion and look sleeps for its simulated duration / `speed`.
    /// Without, the robot runs as fast as it computes.
    pub fn set_pace(&mut self, speed: Real) {
        self.pace = (speed.is_finite() && speed > 0.0).then_some(speed);
    }

    /// Injects random faults ([`crate::faults`]).
    pub fn with_faults(mut self, faults: crate::Faults) -> SimRobot {
        let rng = ChaCha8Rng::seed_from_u64(faults.seed);
        self.faults = Some((faults, rng));
        self
    }

    /// Whether a fault of probability `p(faults)` happens now (logged as `what`).
    fn fault(&mut self, p: impl Fn(&crate::Faults) -> Real, what: impl Fn() -> String) -> bool {
        let Some((f, rng)) = &mut self.faults else {
            return false;
        };
        let hit = rng.random::<Real>() < p(f);
        if hit {
            self.events.push(Event::Disturbance {
                t: r(self.clock),
                what: format!("fault: {}", what()),
            });
        }
        hit
    }

    /// Schedules disturbances.
    pub fn with_disturbances(mut self, d: Vec<Disturbance>) -> SimRobot {
        self.pending.extend(d);
        self
    }

    /// The ground truth.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The profile.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// The event log so far.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Current joint values.
    pub fn joints(&self) -> &[Real] {
        &self.q
    }

    /// The true base pose.
    pub fn true_base(&self) -> Isometry {
        self.base_true
    }

    /// The id of the held item.
    pub fn held(&self) -> Option<&str> {
        self.held.map(|(i, _)| self.world.items[i].id.as_str())
    }

    /// The ids of the items standing in the robot's rack, in the simulator's truth.
    pub fn racked(&self) -> Vec<&str> {
        self.carried
            .iter()
            .map(|(i, _)| self.world.items[*i].id.as_str())
            .collect()
    }

    /// Moves the arm to joint values directly (tests, set-up).
    pub fn set_joints(&mut self, q: &[Real]) -> Result<()> {
        if !self.profile.chain.within_limits(q) {
            return Err(PrimitiveError::InvalidArgument(
                "joint values outside the limits".into(),
            ));
        }
        self.q = q.to_vec();
        self.sync_held();
        Ok(())
    }

    /// Maps believed-frame coordinates to true ones.
    fn err(&self) -> Isometry {
        self.base_true * self.base_belief.inverse()
    }

    fn true_tool(&self) -> Isometry {
        self.base_true * self.profile.chain.tool(&self.q)
    }

    fn sync_held(&mut self) {
        if let Some((i, offset)) = self.held {
            self.world.items[i].pose = self.true_tool() * offset;
        }
        for &(i, rel) in &self.carried {
            self.world.items[i].pose = self.base_true * rel;
        }
    }

    fn noise(&mut self, sigma: Real) -> Real {
        if sigma <= 0.0 {
            return 0.0;
        }
        let n = Normal::new(0.0, sigma)
            .expect("sigma > 0")
            .sample(&mut self.rng);
        n.clamp(-3.0 * sigma, 3.0 * sigma)
    }
}

impl Robot for SimRobot {
    fn info(&self) -> RobotInfo {
        RobotInfo {
            profile: self.profile.name.clone(),
            id: "robot".into(),
            capabilities: self.profile.capabilities.clone(),
            gripper_max_width: self.profile.gripper.max_width,
            rack: self.profile.rack.as_ref().map(|_| "RACK".into()),
            reach: Some(self.profile.reach),
        }
    }

    fn clock(&self) -> Real {
        self.clock
    }
}

/// The simulator's hooks: its event log, its ground truth as state, scripted
/// disturbances after skills.
impl RobotHooks for SimRobot {
    fn joint_state(&self) -> Option<skillhost_robot::JointReading> {
        let mut names = self.joint_names();
        names.push(skillhost_robot::GRIPPER_JOINT.into());
        let mut positions = self.joints().to_vec();
        positions.push(skillhost_robot::Gripper::gripper_status(self).width);
        Some(skillhost_robot::JointReading { names, positions })
    }

    fn record(&mut self, source: &str, message: &str) {
        self.events.push(Event::Host {
            t: r(self.clock()),
            source: source.into(),
            message: message.into(),
        });
    }

    fn save_state(&self) -> Option<String> {
        serde_json::to_string(&self.snapshot()).ok()
    }

    fn restore_state(&mut self, state: &str) -> std::result::Result<(), String> {
        let s: SimSnapshot =
            serde_json::from_str(state).map_err(|e| format!("not a simulator state: {e}"))?;
        self.restore(&s)
    }

    fn execution_finished(&mut self) {
        self.skills += 1;
        let n = self.skills;
        let moved = self.faults.as_ref().and_then(|(f, _)| {
            f.moved_station
                .as_ref()
                .filter(|m| m.after_skill == n)
                .map(|m| (m.fixture.clone(), m.shift))
        });
        if let Some((id, shift)) = moved {
            let what = self.shift_fixture(&id, shift);
            self.events.push(Event::Disturbance {
                t: r(self.clock),
                what,
            });
        }
        self.fire(|t| *t == Trigger::AfterSkill(n));
    }
}
