//! The simulator's ground truth as data, so that a host restarted on its state
//! directory finds the simulated world where it left it — as a real robot's world
//! would be (docs/state.md).

use super::SimRobot;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use skillhost_robot::{GripState, Isometry, Real};

/// One item's state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ItemState {
    /// The item.
    pub id: String,
    /// Its true pose.
    pub pose: Isometry,
    /// Whether it has contents.
    pub full: bool,
    /// Whether it is in the world.
    pub present: bool,
}

/// One fixture's state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FixtureState {
    /// The fixture.
    pub id: String,
    /// Its true pose (a station may have been moved).
    pub pose: Isometry,
    /// Whether its machine runs.
    pub activated: bool,
    /// Whether it has received contents.
    pub full: bool,
}

/// Everything about a simulated robot and its world that changes while it works.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimSnapshot {
    /// The profile it is of.
    pub profile: String,
    /// The scenario it is in.
    pub scenario: String,
    /// True base pose.
    pub base_true: Isometry,
    /// Where it believes it stands.
    pub base_belief: Isometry,
    /// Arm joints.
    pub joints: Vec<Real>,
    /// Gripper opening [m].
    pub width: Real,
    /// Gripper state.
    pub grip: GripState,
    /// The held item and its pose in the tool frame.
    pub held: Option<(String, Isometry)>,
    /// Items in the rack with their pose in the base frame.
    pub carried: Vec<(String, Isometry)>,
    /// Simulated time [s].
    pub clock: Real,
    /// The seed of the robot's random stream.
    pub seed: u64,
    /// Position in the random stream (ChaCha word position, decimal). A fault
    /// stream's position is not kept: after a restore, faults are drawn afresh.
    pub stream: String,
    /// Drives so far.
    pub drives: usize,
    /// Skill executions so far.
    pub skills: usize,
    /// The items.
    pub items: Vec<ItemState>,
    /// The fixtures.
    pub fixtures: Vec<FixtureState>,
}

impl SimRobot {
    /// The robot's state now.
    pub fn snapshot(&self) -> SimSnapshot {
        let id = |i: usize| self.world.items[i].id.clone();
        SimSnapshot {
            profile: self.profile.name.clone(),
            scenario: self.scenario.clone(),
            base_true: self.base_true,
            base_belief: self.base_belief,
            joints: self.q.clone(),
            width: self.width,
            grip: self.grip,
            held: self.held.map(|(i, p)| (id(i), p)),
            carried: self.carried.iter().map(|&(i, p)| (id(i), p)).collect(),
            clock: self.clock,
            seed: self.seed,
            stream: self.rng.get_word_pos().to_string(),
            drives: self.drives,
            skills: self.skills,
            items: self
                .world
                .items
                .iter()
                .map(|it| ItemState {
                    id: it.id.clone(),
                    pose: it.pose,
                    full: it.full,
                    present: it.present,
                })
                .collect(),
            fixtures: self
                .world
                .fixtures
                .iter()
                .map(|f| FixtureState {
                    id: f.id.clone(),
                    pose: f.pose,
                    activated: f.activated,
                    full: f.full,
                })
                .collect(),
        }
    }

    /// Puts the robot back into state `s`, taken from a robot of the same profile in
    /// the same scenario; on error nothing changed.
    pub fn restore(&mut self, s: &SimSnapshot) -> Result<(), String> {
        if s.profile != self.profile.name || s.scenario != self.scenario {
            return Err(format!(
                "the saved robot is a {} in `{}`, this one a {} in `{}`",
                s.profile, s.scenario, self.profile.name, self.scenario
            ));
        }
        if s.joints.len() != self.q.len() {
            return Err(format!(
                "the saved arm has {} joints, this one {}",
                s.joints.len(),
                self.q.len()
            ));
        }
        let stream: u128 = s
            .stream
            .parse()
            .map_err(|_| format!("random stream position `{}` is not a number", s.stream))?;
        let index = |id: &str| {
            self.world.item_index(id).ok_or_else(|| {
                format!("the saved state names item `{id}`, which this scenario lacks")
            })
        };
        let held = match &s.held {
            Some((id, p)) => Some((index(id)?, *p)),
            None => None,
        };
        let carried = s
            .carried
            .iter()
            .map(|(id, p)| Ok((index(id)?, *p)))
            .collect::<Result<Vec<_>, String>>()?;
        let mut world = self.world.clone();
        for it in &s.items {
            let i = index(&it.id)?;
            let item = &mut world.items[i];
            (item.pose, item.full, item.present) = (it.pose, it.full, it.present);
        }
        for f in &s.fixtures {
            let fixture = world
                .fixtures
                .iter_mut()
                .find(|x| x.id == f.id)
                .ok_or_else(|| {
                    format!(
                        "the saved state names fixture `{}`, which this scenario lacks",
                        f.id
                    )
                })?;
            (fixture.pose, fixture.activated, fixture.full) = (f.pose, f.activated, f.full);
        }
        self.world = world;
        // Fixed obstacles and the navigation grid follow the fixtures' poses.
        self.rebuild_static();
        self.base_true = s.base_true;
        self.base_belief = s.base_belief;
        self.q = s.joints.clone();
        self.width = s.width;
        self.grip = s.grip;
        self.held = held;
        self.carried = carried;
        self.clock = s.clock;
        self.seed = s.seed;
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.rng.set_word_pos(stream);
        self.drives = s.drives;
        self.skills = s.skills;
        Ok(())
    }
}
