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
use skillhost_robot::*;
use std::sync::Arc;

mod snapshot;

pub use snapshot::{FixtureState, ItemState, SimSnapshot};

/// Friction coefficient between the finger pads and an item. G: rubber on plastic.
const PAD_FRICTION: Real = 0.5;
/// Standard gravity [m/s²].
const GRAVITY: Real = 9.81;
/// Contact stiffness used when a guarded motion pushes on until a force limit [N/m]. G.
const CONTACT_STIFFNESS: Real = 2000.0;
/// Cartesian sampling step when following a straight line [m].
const LINE_STEP: Real = 0.01;
/// Largest tool rotation between two samples of a straight-line motion [rad].
const LINE_TURN: Real = 0.05;
/// Largest joint change between two samples of a straight-line motion before it counts
/// as a change of the arm's configuration [rad].
const LINE_JUMP: Real = 0.5;
/// A tool motion with a load up to this long [m] and [`SHORT_TURN`] that turns it and
/// cannot be linear is refused: a step this small is part of a turn the skill chose,
/// not a swing (a larger turn in one motion, such as tipping a box out, is a joint
/// motion of the wrist).
const SHORT_LINE: Real = 0.1;
/// See [`SHORT_LINE`] [rad].
const SHORT_TURN: Real = 0.6;
/// Random seeds whose solutions a blind arm's joint motion chooses from, besides those
/// near the current joints.
const JOINT_CANDIDATES: usize = 48;
/// A blind arm's joint motion takes, of the solutions it reaches within this factor of
/// the quickest one's time, the one that keeps the tool closest to the straight line.
const JOINT_SLACK: Real = 1.5;
/// Samples along a joint motion at which the tool's distance from the straight line is
/// measured.
const SWEEP_SAMPLES: usize = 10;
/// Obstacles touched at the start of a motion are ignored while the tool is this close
/// to where it started, so that a robot can lift a held box off a table [m].
const LEAVE_CONTACT: Real = 0.05;
/// Tilt of a box's opening from upright beyond which its contents pour out [rad].
const POUR_TILT: Real = 1.75;
/// IK solutions tried for a planned motion's goal before it counts as in collision.
const GOAL_ATTEMPTS: usize = 12;
/// Where the camera looks when no region is given: the work surface in front of the
/// robot, in the base frame [m].
const LOOK_AT: Point = Point::new(0.9, 0.0, 0.85);

/// A probe counts as visible only when everything this close to it is in view [m]: the
/// place the robot asks about is where it believes something is, off by its
/// localisation error, and an item at the edge of the view may be just outside it.
const PROBE_MARGIN: Real = 0.1;

/// Height above a feeder's surface at which its fill level is seen [m].
const FILL_HEIGHT: Real = 0.05;

/// A solid this close to a point seen does not hide it: the surface an item stands on,
/// the panel a marker is printed on [m].
const OCCLUSION_MARGIN: Real = 0.03;

/// Inverse-kinematics seeds tried near the current joints before random ones.
const NEAR_SEEDS: usize = 6;
/// Spread of those seeds around the current joints [rad].
const NEAR_SPREAD: Real = 0.3;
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

/// A seed for inverse kinematics near `q`: each joint moved by up to [`NEAR_SPREAD`],
/// within its limits.
fn near_seed(chain: &crate::kinematics::Chain, q: &[Real], rng: &mut impl Rng) -> Vec<Real> {
    q.iter()
        .zip(chain.joints())
        .map(|(v, j)| j.clamp(v + rng.random_range(-NEAR_SPREAD..NEAR_SPREAD)))
        .collect()
}

/// The largest change of one joint between `a` and `b`.
fn largest_change(a: &[Real], b: &[Real]) -> Real {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, Real::max)
}

/// The joint values along the straight joint-space segment `a`→`b`, every
/// [`planner::CHECK_STEP`] of the largest joint change, each with its fraction of the
/// way (the first one step after `a`, the last at `b`).
fn joint_samples<'p>(a: &'p [Real], b: &'p [Real]) -> impl Iterator<Item = (Real, Vec<Real>)> + 'p {
    let n = (largest_change(a, b) / planner::CHECK_STEP).ceil().max(1.0) as usize;
    (1..=n).map(move |k| {
        let s = k as Real / n as Real;
        (s, a.iter().zip(b).map(|(x, y)| x + (y - x) * s).collect())
    })
}

fn state_name(s: GripState) -> String {
    match s {
        GripState::Open => "open",
        GripState::Holding => "holding",
        GripState::NoPart => "no-part",
    }
    .into()
}

/// A deterministic generator for a query that must not disturb the main stream (IK
/// inside `&self` methods): seeded from the robot's seed and the query's numbers.
fn local_rng(seed: u64, values: &[Real]) -> ChaCha8Rng {
    let mut h = seed ^ 0x9e37_79b9_7f4a_7c15;
    for v in values {
        h = (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3);
    }
    ChaCha8Rng::seed_from_u64(h)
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

    /// Rebuilds what follows from the fixtures' poses: fixed obstacles and the grid.
    pub(crate) fn rebuild_static(&mut self) {
        self.fixtures = collision::obstacles(
            &World {
                items: Vec::new(),
                ..self.world.clone()
            },
            None,
        );
        self.grid = Grid::new(&self.world, self.profile.base.footprint[1] / 2.0);
    }

    /// Moves fixture `id` by `shift` along the floor, with everything resting on it.
    fn shift_fixture(&mut self, id: &str, shift: [Real; 2]) -> String {
        let Some(k) = self.world.fixtures.iter().position(|f| f.id == id) else {
            return format!("moved-station: no fixture {id}");
        };
        let on: Vec<usize> = (0..self.world.items.len())
            .filter(|&i| self.world.resting_on(i).is_some_and(|f| f.id == id))
            .collect();
        let t = Isometry::translation(shift[0], shift[1], 0.0);
        self.world.fixtures[k].pose = t * self.world.fixtures[k].pose;
        for i in on {
            self.world.items[i].pose = t * self.world.items[i].pose;
        }
        self.rebuild_static();
        format!(
            "fault: {id} moved by ({:.3}, {:.3}) m after calibration",
            shift[0], shift[1]
        )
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

    fn obstacles(&self) -> Vec<Obstacle> {
        let mut o = self.fixtures.clone();
        let held = self.held.map(|(i, _)| i);
        o.extend(collision::obstacles(
            &World {
                fixtures: Vec::new(),
                ..self.world.clone()
            },
            held,
        ));
        o
    }

    fn shapes(&self, q: &[Real]) -> Vec<collision::Moving> {
        self.shapes_from(&self.base_true, q)
    }

    /// The robot's moving shapes at `q` with the base at `base` (its true pose, or the
    /// pose it believes it has).
    fn shapes_from(&self, base: &Isometry, q: &[Real]) -> Vec<collision::Moving> {
        collision::robot_shapes(&self.profile, &self.world, base, q, self.width, self.held)
    }

    /// The first obstacle hit at `q`, ignoring `touching` while the tool is near `from`.
    fn hit<'o>(
        &self,
        q: &[Real],
        obstacles: &'o [Obstacle],
        touching: &[String],
        from: &Point,
    ) -> Option<&'o Obstacle> {
        self.hit_from(&self.base_true, q, obstacles, touching, from)
    }

    /// [`Self::hit`] with the base at `base`.
    fn hit_from<'o>(
        &self,
        base: &Isometry,
        q: &[Real],
        obstacles: &'o [Obstacle],
        touching: &[String],
        from: &Point,
    ) -> Option<&'o Obstacle> {
        let tool: Point = (base * self.profile.chain.tool(q))
            .translation
            .vector
            .into();
        let near = (tool - from).norm() < LEAVE_CONTACT;
        let shapes = self.shapes_from(base, q);
        obstacles
            .iter()
            .filter(|o| !(near && touching.contains(&o.id)))
            .find(|o| collision::first_collision(&shapes, std::slice::from_ref(*o)).is_some())
    }

    fn touching(&self, obstacles: &[Obstacle]) -> Vec<String> {
        self.touching_from(&self.base_true, obstacles)
    }

    /// The obstacles the arm touches where it stands, with the base at `base`.
    fn touching_from(&self, base: &Isometry, obstacles: &[Obstacle]) -> Vec<String> {
        let shapes = self.shapes_from(base, &self.q);
        obstacles
            .iter()
            .filter(|o| collision::first_collision(&shapes, std::slice::from_ref(*o)).is_some())
            .map(|o| o.id.clone())
            .collect()
    }

    /// The first fixture of the map that the arm (and what it holds) would sweep
    /// through along the joint `path` from where it stands, as the robot believes it
    /// stands — a blind arm's controller checking a motion against the cell's map
    /// before it starts it, as a workspace monitor does. Fixtures the arm touches where
    /// it starts are left out while the tool is near there.
    fn swept_fixture(&self, path: &[Vec<Real>]) -> Option<String> {
        let base = &self.base_belief;
        let touching = self.touching_from(base, &self.map);
        let from: Point = (base * self.profile.chain.tool(&self.q))
            .translation
            .vector
            .into();
        path.windows(2)
            .flat_map(|w| joint_samples(&w[0], &w[1]))
            .find_map(|(_, q)| self.hit_from(base, &q, &self.map, &touching, &from))
            .map(|o| o.id.clone())
    }

    /// The error of a blind motion to `target` that [`Self::swept_fixture`] refuses.
    fn sweep_refused(target: &Isometry, fixture: &str) -> PrimitiveError {
        let t = target.translation.vector;
        PrimitiveError::Unreachable(format!(
            "tool pose ({:.3}, {:.3}, {:.3}): the arm would sweep through `{fixture}` on the way \
             (the controller checks a motion against the cell's map before it starts)",
            t.x, t.y, t.z
        ))
    }

    /// IK for a true-frame tool pose. Attempt 0 starts from the current joints (the
    /// nearest solution); later attempts start from random configurations, to find
    /// other solutions (e.g. one whose elbow clears a fixture).
    fn ik(&self, target_true: &Isometry, restarts: usize, attempt: usize) -> Option<Vec<Real>> {
        let local = self.base_true.inverse() * target_true;
        let t = local.translation.vector;
        let mut rng = local_rng(
            self.seed,
            &[t.x, t.y, t.z, local.rotation.w, attempt as Real],
        );
        let chain = &self.profile.chain;
        if attempt == 0 {
            // Like an industrial controller: a solution in the arm's current
            // configuration if there is one (from the current joints, then from seeds
            // near them), before solutions that swing the arm into another one.
            if let Some(q) = chain.inverse(&local, &self.q, 0, &mut rng) {
                return Some(q);
            }
            for _ in 0..NEAR_SEEDS {
                let near = near_seed(chain, &self.q, &mut rng);
                if let Some(q) = chain.inverse(&local, &near, 0, &mut rng) {
                    return Some(q);
                }
            }
        }
        let seed: Vec<Real> = if attempt == 0 {
            self.q.clone()
        } else {
            chain.random(&mut rng)
        };
        chain.inverse(&local, &seed, restarts, &mut rng)
    }

    /// The joint values a blind arm's joint motion to `target` (true frame) ends at: of
    /// the solutions from the current joints, from seeds near them and from random
    /// seeds, those the arm reaches within [`JOINT_SLACK`] of the quickest one's time,
    /// and of those the one whose motion keeps the tool closest to the straight line —
    /// a controller that knows nothing of obstacles but keeps its motions predictable.
    fn joint_goal(&self, target_true: &Isometry) -> Option<Vec<Real>> {
        let local = self.base_true.inverse() * target_true;
        let t = local.translation.vector;
        let mut rng = local_rng(self.seed, &[t.x, t.y, t.z, local.rotation.w]);
        let chain = &self.profile.chain;
        // The solution from the current joints, where its motion stays close to the
        // line: the arm keeps the configuration it is in.
        let mut seeds = vec![self.q.clone()];
        for _ in 0..NEAR_SEEDS {
            seeds.push(near_seed(chain, &self.q, &mut rng));
        }
        for _ in 0..JOINT_CANDIDATES {
            seeds.push(chain.random(&mut rng));
        }
        let found: Vec<Vec<Real>> = seeds
            .iter()
            .filter_map(|seed| chain.inverse(&local, seed, 0, &mut rng))
            .collect();
        let quickest = found
            .iter()
            .map(|q| self.joint_time(&self.q, q))
            .fold(Real::INFINITY, Real::min);
        found
            .into_iter()
            .filter(|q| self.joint_time(&self.q, q) <= quickest * JOINT_SLACK + 1e-9)
            .min_by(|a, b| self.sweep(a).total_cmp(&self.sweep(b)))
    }

    /// How far the tool strays from the straight line between the ends of a joint
    /// motion from the current joints to `goal` [m].
    fn sweep(&self, goal: &[Real]) -> Real {
        let chain = &self.profile.chain;
        let (a, b) = (
            chain.tool(&self.q).translation.vector,
            chain.tool(goal).translation.vector,
        );
        (1..SWEEP_SAMPLES)
            .map(|k| {
                let s = k as Real / SWEEP_SAMPLES as Real;
                let q: Vec<Real> = self
                    .q
                    .iter()
                    .zip(goal)
                    .map(|(x, y)| x + (y - x) * s)
                    .collect();
                (chain.tool(&q).translation.vector - a.lerp(&b, s)).norm()
            })
            .fold(0.0, Real::max)
    }

    /// The joint path of a straight-line tool motion to `target` (true frame) in the
    /// arm's current configuration, as a controller's linear motion does it: IK at every
    /// [`LINE_STEP`] (and [`LINE_TURN`]) from the previous solution, or, stuck at a joint
    /// limit, from seeds beside it; `None` when the line leaves the workspace or needs
    /// the arm to change its configuration on the way (a joint jumping more than
    /// [`LINE_JUMP`] between two samples).
    fn line_path(&self, target: &Isometry) -> Option<Vec<Vec<Real>>> {
        let start = self.true_tool();
        let span = (target.translation.vector - start.translation.vector).norm();
        let angle = start.rotation.angle_to(&target.rotation);
        let n = (span / LINE_STEP).max(angle / LINE_TURN).ceil().max(1.0) as usize;
        let mut rng = local_rng(self.seed, &[span, angle]);
        let chain = &self.profile.chain;
        let mut path = vec![self.q.clone()];
        for k in 1..=n {
            let via = start.lerp_slerp(target, k as Real / n as Real);
            let local = self.base_true.inverse() * via;
            let last = path.last().expect("the start");
            let q = chain.inverse(&local, last, 0, &mut rng).or_else(|| {
                (0..NEAR_SEEDS).find_map(|_| {
                    let near = near_seed(chain, last, &mut rng);
                    chain.inverse(&local, &near, 0, &mut rng)
                })
            })?;
            if largest_change(&q, last) > LINE_JUMP {
                return None;
            }
            path.push(q);
        }
        Some(path)
    }

    /// Moves the arm along the joint `path` (its first entry is where the arm is),
    /// interpolating between its entries, and stops at the first collision.
    fn follow_joints(
        &mut self,
        path: &[Vec<Real>],
        obstacles: &[Obstacle],
        touching: &[String],
        from: &Point,
    ) -> Result<MotionReport> {
        let mut elapsed = 0.0;
        for w in path.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let mut s_prev = 0.0;
            for (s, q) in joint_samples(a, b) {
                if let Some(o) = self.hit(&q, obstacles, touching, from) {
                    let with = o.id.clone();
                    self.q = a.iter().zip(b).map(|(x, y)| x + (y - x) * s_prev).collect();
                    self.sync_held();
                    self.advance(elapsed + self.joint_time(a, b) * s_prev);
                    return Err(self.collision_stop(with));
                }
                s_prev = s;
            }
            elapsed += self.joint_time(a, b);
        }
        let end = path.last().expect("the start").clone();
        self.finish_motion(end, elapsed, "blind", path.len());
        Ok(MotionReport {
            strategy: MotionStrategy::Blind,
            duration: elapsed,
        })
    }

    fn joint_time(&self, a: &[Real], b: &[Real]) -> Real {
        let scale = self.profile.arm.velocity_scale;
        self.profile
            .chain
            .joints()
            .iter()
            .zip(a.iter().zip(b))
            .map(|(j, (x, y))| (x - y).abs() / (j.velocity * scale))
            .fold(0.0, Real::max)
    }

    fn advance(&mut self, dt: Real) {
        self.clock += dt;
        if let Some(pace) = self.pace
            && dt > 0.0
        {
            // Motions take their time, scaled: people watch a run as it happens.
            std::thread::sleep(std::time::Duration::from_secs_f64(dt / pace));
        }
        self.fire(|t| matches!(t, Trigger::At(at) if *at <= 0.0));
        let now = self.clock;
        self.fire(|t| matches!(t, Trigger::At(at) if *at <= now));
    }

    fn fire(&mut self, due: impl Fn(&Trigger) -> bool) {
        let (now, later): (Vec<_>, Vec<_>) = std::mem::take(&mut self.pending)
            .into_iter()
            .partition(|d| due(&d.when));
        self.pending = later;
        for d in now {
            let what = self.apply(&d.action);
            self.events.push(Event::Disturbance {
                t: r(self.clock),
                what,
            });
        }
    }

    fn apply(&mut self, action: &Action) -> String {
        match action {
            Action::RemoveHeld => match self.held.take() {
                Some((i, _)) => {
                    self.world.items[i].present = false;
                    self.grip = GripState::NoPart;
                    self.width = 0.0;
                    format!("{} taken out of the gripper", self.world.items[i].id)
                }
                None => "remove-held: the gripper held nothing".into(),
            },
            Action::RemoveItem { item } => match self.world.item_index(item) {
                Some(i) => {
                    self.world.items[i].present = false;
                    self.carried.retain(|(j, _)| *j != i);
                    if self.held.is_some_and(|(j, _)| j == i) {
                        self.held = None;
                        self.grip = GripState::NoPart;
                        self.width = 0.0;
                    }
                    format!("{item} removed")
                }
                None => format!("remove-item: no item {item}"),
            },
            Action::MoveItem { item, to, at } => {
                let (Some(i), Some(f)) =
                    (self.world.item_index(item), self.world.fixture(to).cloned())
                else {
                    return format!("move-item: no item {item} or fixture {to}");
                };
                self.carried.retain(|(j, _)| *j != i);
                if self.held.is_some_and(|(j, _)| j == i) {
                    self.held = None;
                    self.grip = GripState::NoPart;
                }
                let it = &mut self.world.items[i];
                let bottom = f.surface() * Point::new(at[0], at[1], 0.0);
                it.pose = standing(bottom, math::yaw(&it.pose), &it.size);
                it.present = true;
                format!("{item} moved to {to}")
            }
            Action::AddBox { id, on, at, full } => {
                let Some(f) = self.world.fixture(on).cloned() else {
                    return format!("add-box: no fixture {on}");
                };
                if self.world.item(id).is_some() {
                    return format!("add-box: {id} exists already");
                }
                let size = Vector::new(0.297, 0.198, 0.147);
                let bottom = f.surface() * Point::new(at[0], at[1], 0.0);
                self.world.items.push(crate::world::Item {
                    id: id.clone(),
                    kind: "box".into(),
                    model: "KLT3147".into(),
                    shape: crate::world::ItemShape::Box,
                    size,
                    pose: standing(
                        bottom,
                        math::yaw(&f.pose) + std::f64::consts::FRAC_PI_2,
                        &size,
                    ),
                    full: *full,
                    mass: crate::scenario::default_mass("KLT3147", &size, *full),
                    code: Some(id.clone()),
                    present: true,
                });
                format!("{id} appeared on {on}")
            }
        }
    }

    /// Lets item `i` come to rest on the highest support under it (a fixture surface,
    /// the rack floor, or the floor).
    fn settle(&mut self, i: usize) -> String {
        let item = self.world.items[i].clone();
        let bottom = item.bottom();
        let mut support: (Real, String) = (0.0, "floor".into());
        for f in &self.world.fixtures {
            let z = f.surface().translation.z;
            if f.over(&bottom) && z <= bottom.z + REST_SLACK && z > support.0 {
                support = (z, f.id.clone());
            }
        }
        let mut rack = false;
        if let Some(spec) = &self.profile.rack {
            let floor =
                self.base_true * Isometry::translation(spec.pose[0], spec.pose[1], spec.pose[2]);
            let l = floor.inverse_transform_point(&bottom);
            if l.x.abs() <= spec.size[0] / 2.0
                && l.y.abs() <= spec.size[1] / 2.0
                && l.z >= -REST_SLACK
                && floor.translation.z > support.0
            {
                support = (floor.translation.z, "RACK".into());
                rack = true;
            }
        }
        let rest = Point::new(bottom.x, bottom.y, support.0);
        self.world.items[i].pose = standing(rest, math::yaw(&item.pose), &item.size);
        if rack {
            self.carried
                .push((i, self.base_true.inverse() * self.world.items[i].pose));
        }
        support.1
    }

    /// A full held box whose opening points down (tipped more than [`POUR_TILT`]) over a
    /// feeder empties into it.
    fn pour(&mut self) {
        let Some((i, _)) = self.held else { return };
        let item = &self.world.items[i];
        let up = item.pose.rotation * Vector::z();
        if !item.full || item.shape != crate::world::ItemShape::Box || up.z > POUR_TILT.cos() {
            return;
        }
        let centre = Point::from(item.pose.translation.vector);
        let Some(f) = self.world.fixtures.iter().position(|f| {
            f.kind == "feeder" && f.over(&centre) && centre.z > f.surface().translation.z
        }) else {
            return;
        };
        self.world.items[i].full = false;
        self.world.fixtures[f].full = true;
        let (item, into) = (
            self.world.items[i].id.clone(),
            self.world.fixtures[f].id.clone(),
        );
        self.events.push(Event::Pour {
            t: r(self.clock),
            item,
            into,
        });
    }

    /// Puts the arm at `q` after a completed motion of `duration`.
    fn finish_motion(&mut self, q: Vec<Real>, duration: Real, strategy: &str, waypoints: usize) {
        self.q = q;
        self.sync_held();
        self.pour();
        self.press_buttons();
        self.advance(duration);
        let (t, tool) = (r(self.clock), xyz(&self.true_tool()));
        self.events.push(Event::Arm {
            t,
            strategy: strategy.into(),
            tool,
            waypoints,
            duration: r(duration),
        });
    }

    /// Logs a collision that stopped the arm where it is now, and the error for it.
    fn collision_stop(&mut self, with: String) -> PrimitiveError {
        let at = self.base_belief * self.profile.chain.tool(&self.q);
        self.events.push(Event::Collision {
            t: r(self.clock),
            with: with.clone(),
            tool: xyz(&self.true_tool()),
        });
        PrimitiveError::Collision { with, at }
    }

    /// How far the robot pushes fixture `f`'s button cap down now [m]: the least depth
    /// (up to the travel) at which the cap no longer intersects the gripper, the held
    /// item or a link.
    fn cap_depth(&self, f: &Fixture) -> Real {
        let Some(b) = &f.button else { return 0.0 };
        let shapes = self.shapes(&self.q);
        let hits = |depth: Real| {
            let (pose, cap) = f.button_cap(depth).expect("has a button");
            shapes.iter().any(|m| {
                parry3d_f64::query::intersection_test(
                    &m.pose,
                    m.shape.as_ref(),
                    &pose,
                    cap.as_ref(),
                )
                .unwrap_or(false)
            })
        };
        if !hits(0.0) {
            return 0.0;
        }
        if hits(b.travel) {
            return b.travel;
        }
        let (mut lo, mut hi) = (0.0, b.travel);
        for _ in 0..14 {
            let mid = (lo + hi) / 2.0;
            if hits(mid) { lo = mid } else { hi = mid }
        }
        hi
    }

    /// Switches every button pushed past its actuation depth (a machine, once started,
    /// keeps running).
    fn press_buttons(&mut self) {
        for i in 0..self.world.fixtures.len() {
            let f = &self.world.fixtures[i];
            let Some(b) = &f.button else { continue };
            let depth = self.cap_depth(f);
            if depth >= b.actuation && !f.activated {
                let id = f.id.clone();
                self.world.fixtures[i].activated = true;
                self.events.push(Event::Button {
                    t: r(self.clock),
                    machine: id,
                    depth: r(depth),
                });
            }
        }
    }

    /// The button caps at rest, as obstacles a guarded motion can touch (blind and
    /// planned motions push through them: they yield).
    fn caps(&self) -> Vec<(usize, Obstacle)> {
        self.world
            .fixtures
            .iter()
            .enumerate()
            .filter_map(|(i, f)| {
                let (pose, shape) = f.button_cap(0.0)?;
                Some((
                    i,
                    Obstacle {
                        id: format!("{} button", f.id),
                        item: false,
                        pose,
                        shape,
                    },
                ))
            })
            .collect()
    }

    /// Whether fixture `id`'s button has been pressed (the machine runs).
    pub fn fixture_activated(&self, id: &str) -> Option<bool> {
        self.world.fixture(id).map(|f| f.activated)
    }

    /// Whether fixture `id` has received contents (feeders).
    pub fn fixture_full(&self, id: &str) -> Option<bool> {
        self.world.fixture(id).map(|f| f.full)
    }

    fn gripper_event(&mut self) {
        let holding = self.held().map(str::to_string);
        self.events.push(Event::Gripper {
            t: r(self.clock),
            width: r(self.width),
            state: state_name(self.grip),
            holding,
        });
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

impl Arm for SimRobot {
    fn move_to(&mut self, target: &Isometry) -> Result<MotionReport> {
        self.advance(0.0);
        let target = self.err() * target;
        let obstacles = self.obstacles();
        let touching = self.touching(&obstacles);
        let from: Point = self.true_tool().translation.vector.into();
        let mut goal = None;
        if self.profile.arm.motion == MotionKind::Blind {
            // As an industrial arm is programmed: with a load, a linear motion where the
            // arm can keep its configuration along the line (the load travels the path
            // the skill chose), else the joint motion closest to it; without one, a
            // joint motion to the solution nearest the current joints.
            if self.held.is_some()
                && let Some(path) = self.line_path(&target)
            {
                if let Some(f) = self.swept_fixture(&path) {
                    return Err(Self::sweep_refused(&target, &f));
                }
                return self.follow_joints(&path, &obstacles, &touching, &from);
            }
            goal = if self.held.is_some() {
                let span = (target.translation.vector - from.coords).norm();
                let turn = self.true_tool().rotation.angle_to(&target.rotation);
                if span <= SHORT_LINE && turn > LINE_TURN && turn <= SHORT_TURN {
                    // A short step that turns the load is part of a turn the skill chose;
                    // where the wrist meets its limit the controller stops with an error
                    // (the skill can turn the other way round) rather than flipping the
                    // wrist, which swings the load round the tool.
                    let t = target.translation.vector;
                    return Err(PrimitiveError::Unreachable(format!(
                        "tool pose ({:.3}, {:.3}, {:.3}): the held load cannot turn there the \
                         short way ({turn:.2} rad) without a joint passing its limit",
                        t.x, t.y, t.z
                    )));
                }
                self.joint_goal(&target)
            } else {
                self.ik(&target, 12, 0)
            };
        } else {
            for attempt in 0..GOAL_ATTEMPTS {
                if let Some(q) = self.ik(&target, 12, attempt)
                    && self.hit(&q, &obstacles, &touching, &from).is_none()
                {
                    goal = Some(q);
                    break;
                }
            }
        }
        let t = target.translation.vector;
        let Some(goal) = goal else {
            let why = if self.ik(&target, 12, 0).is_some() {
                "every inverse-kinematics solution is in collision"
            } else {
                "no inverse-kinematics solution within the joint limits"
            };
            return Err(PrimitiveError::Unreachable(format!(
                "tool pose ({:.3}, {:.3}, {:.3}): {why}",
                t.x, t.y, t.z
            )));
        };
        match self.profile.arm.motion {
            MotionKind::Planned => {
                let limits: Vec<(Real, Real)> = self
                    .profile
                    .chain
                    .joints()
                    .iter()
                    .map(|j| j.limits())
                    .collect();
                let start = self.q.clone();
                let mut rng = ChaCha8Rng::seed_from_u64(self.rng.random());
                let path = {
                    let free = |q: &[Real]| self.hit(q, &obstacles, &touching, &from).is_none();
                    planner::rrt_connect(
                        &start,
                        &goal,
                        &limits,
                        free,
                        &mut rng,
                        Settings::default(),
                    )
                };
                let Some(path) = path else {
                    return Err(PrimitiveError::Unreachable(format!(
                        "no collision-free path to ({:.3}, {:.3}, {:.3}) after {} samples",
                        t.x,
                        t.y,
                        t.z,
                        Settings::default().max_iterations
                    )));
                };
                let duration: Real = path.windows(2).map(|w| self.joint_time(&w[0], &w[1])).sum();
                self.finish_motion(goal, duration, "planned", path.len());
                Ok(MotionReport {
                    strategy: MotionStrategy::Planned,
                    duration,
                })
            }
            MotionKind::Blind => {
                let path = [self.q.clone(), goal];
                if let Some(f) = self.swept_fixture(&path) {
                    return Err(Self::sweep_refused(&target, &f));
                }
                self.follow_joints(&path, &obstacles, &touching, &from)
            }
        }
    }

    fn move_guarded(&mut self, direction: &Vector, guard: &Guard) -> Result<GuardedReport> {
        self.advance(0.0);
        let Some(speed) = self
            .profile
            .arm
            .guarded_speed
            .filter(|_| self.profile.has(Capability::GuardedMotion))
        else {
            return Err(PrimitiveError::Unsupported(format!(
                "guarded-motion: the {} arm is position-controlled and cannot stop on contact",
                self.profile.name
            )));
        };
        let dir = (self.err().rotation * direction).normalize();
        let obstacles = self.obstacles();
        let touching = self.touching(&obstacles);
        let free: Vec<Obstacle> = obstacles
            .into_iter()
            .filter(|o| !touching.contains(&o.id))
            .collect();
        let shapes: Vec<_> = self
            .shapes(&self.q)
            .into_iter()
            .filter(|m| m.part != Part::Link)
            .collect();
        let caps = self.caps();
        let mut cast = free;
        cast.extend(caps.iter().map(|(_, o)| o.clone()));
        let contact = collision::contact_distance(&shapes, &cast, &dir, guard.max_distance);
        let button = contact.as_ref().and_then(|(_, with)| {
            caps.iter()
                .find(|(_, o)| &o.id == with)
                .map(|(i, _)| &self.world.fixtures[*i])
        });
        let (travel, stopped_by) = match contact {
            Some((d, with)) if guard.stop_on_contact => (d, StopReason::Contact(with)),
            Some((d, _)) if guard.max_force.is_some() => {
                let f = guard.max_force.unwrap_or_default();
                // A button cap gives way on its spring until its travel ends; anything
                // else (and the cap's end stop) is stiff.
                let give = match button {
                    Some(fx) => {
                        let b = fx.button.as_ref().expect("a cap has a button");
                        let already = self.cap_depth(fx);
                        let k = b.stiffness();
                        if f / k <= b.travel {
                            (f / k - already).max(0.0)
                        } else {
                            b.travel - already + (f - k * b.travel) / CONTACT_STIFFNESS
                        }
                    }
                    None => f / CONTACT_STIFFNESS,
                };
                let push = d + give;
                if push <= guard.max_distance {
                    (push, StopReason::Force(f))
                } else {
                    (guard.max_distance, StopReason::Distance)
                }
            }
            Some((d, with)) => {
                // Nothing told the arm to stop: the safety controller halts on the collision.
                self.follow_line(&dir, d)?;
                return Err(self.collision_stop(with));
            }
            None => (guard.max_distance, StopReason::Distance),
        };
        self.follow_line(&dir, travel)?;
        self.press_buttons();
        let duration = travel / speed;
        self.advance(duration);
        let stopped = match &stopped_by {
            StopReason::Contact(w) => format!("contact with {w}"),
            StopReason::Force(f) => format!("force {f} N"),
            StopReason::Distance => "distance".into(),
        };
        self.events.push(Event::Guarded {
            t: r(self.clock),
            travelled: r(travel),
            stopped_by: stopped,
        });
        Ok(GuardedReport {
            stopped_by,
            travelled: travel,
            pose: self.tool_pose(),
            duration,
        })
    }

    fn tool_pose(&self) -> Isometry {
        self.base_belief * self.profile.chain.tool(&self.q)
    }

    fn can_reach(&self, target: &Isometry) -> bool {
        self.ik(&(self.err() * target), 12, 0).is_some()
    }
}

impl SimRobot {
    /// Moves the tool `distance` along the true-frame unit `dir`, keeping orientation,
    /// following the line with IK; fails where the line leaves the workspace.
    fn follow_line(&mut self, dir: &Vector, distance: Real) -> Result<()> {
        let start = self.true_tool();
        let n = (distance / LINE_STEP).ceil().max(1.0) as usize;
        for k in 1..=n {
            let d = distance * k as Real / n as Real;
            let target =
                Isometry::from_parts((start.translation.vector + dir * d).into(), start.rotation);
            let local = self.base_true.inverse() * target;
            let mut rng = local_rng(self.seed, &[d]);
            match self.profile.chain.inverse(&local, &self.q, 0, &mut rng) {
                Some(q) => {
                    self.q = q;
                    self.sync_held();
                }
                None => {
                    return Err(PrimitiveError::Unreachable(format!(
                        "straight-line motion leaves the workspace after {:.3} m",
                        distance * (k - 1) as Real / n as Real
                    )));
                }
            }
        }
        Ok(())
    }
}

impl Gripper for SimRobot {
    fn open(&mut self, width: Real) -> Result<GripperStatus> {
        self.advance(0.0);
        let g = &self.profile.gripper;
        if !(0.0..=g.max_width).contains(&width) {
            return Err(PrimitiveError::InvalidArgument(format!(
                "width {width:.3} m is outside the {} gripper's stroke 0..{:.3} m",
                self.profile.name, g.max_width
            )));
        }
        let dt = (width - self.width).abs() / g.speed;
        self.width = width;
        self.grip = GripState::Open;
        if let Some((i, _)) = self.held.take() {
            let on = self.settle(i);
            let at = xyz(&self.world.items[i].pose);
            self.events.push(Event::Release {
                t: r(self.clock),
                item: self.world.items[i].id.clone(),
                on,
                at,
            });
        }
        self.advance(dt);
        self.gripper_event();
        Ok(self.gripper_status())
    }

    fn close(&mut self, force: Real) -> Result<GripperStatus> {
        if !force.is_finite() {
            return Err(PrimitiveError::InvalidArgument(format!(
                "grip force {force} N is not a number"
            )));
        }
        self.advance(0.0);
        let g = self.profile.gripper.clone();
        let force = force.clamp(g.min_force, g.max_force);
        let tool = self.true_tool();
        // The feature between the fingers: centred between them along the closing axis,
        // within the finger length, narrower than the opening. Prefer the widest (the
        // whole item over one of its walls).
        let mut best: Option<(usize, Real)> = None;
        for (i, it) in self.world.items.iter().enumerate() {
            if !it.present || self.held.is_some_and(|(j, _)| j == i) {
                continue;
            }
            for (fp, fs) in it.grasp_features() {
                let f = tool.inverse() * (it.pose * fp);
                let half = |axis: usize| {
                    (0..3)
                        .map(|k| f.rotation.to_rotation_matrix()[(axis, k)].abs() * fs[k] / 2.0)
                        .sum::<Real>()
                };
                let c = f.translation.vector;
                let (hx, hy, hz) = (half(0), half(1), half(2));
                let between = c.y.abs() + hy <= self.width / 2.0 + 1e-9;
                let along = c.x - hx <= 0.0 && c.x + hx >= -g.finger_length;
                let height = c.z.abs() <= hz + collision::PAD_HALF_HEIGHT;
                if between && along && height && best.is_none_or(|(_, w)| 2.0 * hy > w) {
                    best = Some((i, 2.0 * hy));
                }
            }
        }
        // Friction between two pads and the item must carry its weight.
        let too_heavy = best.is_some_and(|(i, _)| {
            let it = &self.world.items[i];
            it.mass * GRAVITY > 2.0 * PAD_FRICTION * force
        });
        if let (true, Some((i, _))) = (too_heavy, best) {
            let it = &self.world.items[i];
            self.events.push(Event::Disturbance {
                t: r(self.clock),
                what: format!(
                    "{} ({:.2} kg) slipped out of the fingers: a grip of {force} N holds at most {:.2} kg",
                    it.id,
                    it.mass,
                    2.0 * PAD_FRICTION * force / GRAVITY
                ),
            });
        }
        let slipped = too_heavy
            || match best {
                Some((i, _)) => {
                    let id = self.world.items[i].id.clone();
                    let stuck = self
                        .faults
                        .as_ref()
                        .is_some_and(|(f, _)| f.unliftable.contains(&id));
                    self.fault(
                        |f| if stuck { 1.0 } else { f.gripper_slip },
                        || format!("{id} slipped out of the closing fingers"),
                    )
                }
                None => false,
            };
        let target = match best.filter(|_| !slipped) {
            Some((i, w)) => {
                self.held = Some((i, tool.inverse() * self.world.items[i].pose));
                self.carried.retain(|(j, _)| *j != i);
                self.grip = GripState::Holding;
                w
            }
            None => {
                self.grip = GripState::NoPart;
                0.0
            }
        };
        let dt = (self.width - target).abs() / g.speed;
        self.width = target;
        self.advance(dt);
        self.gripper_event();
        Ok(self.gripper_status())
    }

    fn gripper_status(&self) -> GripperStatus {
        GripperStatus {
            width: self.width,
            state: self.grip,
        }
    }
}

impl Base for SimRobot {
    fn navigate_to(&mut self, goal: &Isometry) -> Result<NavigationReport> {
        self.advance(0.0);
        // A navigation starts and ends at rest.
        self.velocity = BaseVelocity::default();
        // The base localises against the map while it drives, so a navigation goal is
        // taken in the map (true) frame; the localisation error is re-drawn at arrival.
        let goal_true = math::planar(goal.translation.x, goal.translation.y, math::yaw(goal));
        let g = navigation::xy(&goal_true);
        if g[0] < 0.0 || g[1] < 0.0 || g[0] > self.world.floor[0] || g[1] > self.world.floor[1] {
            return Err(PrimitiveError::Unreachable(format!(
                "goal ({:.2}, {:.2}) is off the floor",
                g[0], g[1]
            )));
        }
        if let Some(id) =
            navigation::footprint_collision(&self.world, &self.profile.base, &goal_true)
        {
            return Err(PrimitiveError::Unreachable(format!(
                "at the goal ({:.2}, {:.2}) the base would overlap {id}",
                g[0], g[1]
            )));
        }
        let path = match self.grid.path(navigation::xy(&self.base_true), g) {
            Ok(p) => p,
            Err(NavError::NoPath) => {
                return Err(PrimitiveError::Unreachable(format!(
                    "no path to ({:.2}, {:.2}) around the fixtures",
                    g[0], g[1]
                )));
            }
            Err(NavError::OffFloor | NavError::GoalBlocked(_)) => {
                return Err(PrimitiveError::Unreachable(
                    "the start or goal is off the grid".into(),
                ));
            }
        };
        let profile = self.profile.clone();
        let b = &profile.base;
        let duration =
            navigation::travel_time(b, &path, math::yaw(&self.base_true), math::yaw(&goal_true));
        let distance = navigation::length(&path);
        self.drives += 1;
        let n = self.drives;
        self.fire(|t| *t == Trigger::WhileDriving(n));
        if path.len() >= 2
            && self.fault(
                |f| f.navigation_failure,
                || format!("drive {n} stopped halfway"),
            )
        {
            // Stopped halfway along the path, facing along it; localised there.
            let mut left = navigation::length(&path) / 2.0;
            let mut walked = vec![path[0]];
            let mut stop = self.base_true;
            for w in path.windows(2) {
                let (a, b) = (w[0], w[1]);
                let seg = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
                let yaw = (b[1] - a[1]).atan2(b[0] - a[0]);
                if seg >= left {
                    let k = if seg > 0.0 { left / seg } else { 0.0 };
                    let p = [a[0] + k * (b[0] - a[0]), a[1] + k * (b[1] - a[1])];
                    walked.push(p);
                    stop = math::planar(p[0], p[1], yaw);
                    break;
                }
                left -= seg;
                walked.push(b);
            }
            let partial = navigation::length(&walked);
            let t = navigation::travel_time(
                &profile.base,
                &walked,
                math::yaw(&self.base_true),
                math::yaw(&stop),
            );
            self.base_true = stop;
            self.base_belief = stop;
            self.sync_held();
            self.advance(t);
            self.events.push(Event::Drive {
                t: r(self.clock),
                path: walked.iter().map(|p| [r(p[0]), r(p[1])]).collect(),
                distance: r(partial),
                duration: r(t),
                arrived: planar_of(&stop),
            });
            return Err(PrimitiveError::Failed(format!(
                "the base stopped after {partial:.2} m of {distance:.2} m (obstacle detected)"
            )));
        }
        // Arrival: the controller stops within its tolerance of the goal as the robot
        // believes it; the believed pose is off the truth by the localisation error.
        let (tol, tol_yaw) = (b.goal_tol_xy / 2.0, b.goal_tol_yaw / 2.0);
        let (dx, dy, dyaw) = (
            self.rng.random_range(-tol..=tol),
            self.rng.random_range(-tol..=tol),
            self.rng.random_range(-tol_yaw..=tol_yaw),
        );
        // The stopping offset is in the goal's frame, in belief and in truth alike.
        let believed = math::planar(goal.translation.x, goal.translation.y, math::yaw(goal))
            * math::planar(dx, dy, dyaw);
        let (ex, ey, eyaw) = (
            self.noise(b.pose_noise_xy_sigma),
            self.noise(b.pose_noise_xy_sigma),
            self.noise(b.pose_noise_yaw_sigma),
        );
        // A deviation fault adds an arrival error the robot does not know about.
        let deviation = self
            .faults
            .as_ref()
            .map_or(0.0, |(f, _)| f.navigation_deviation);
        let (fx, fy) = match &mut self.faults {
            Some((_, rng)) if deviation > 0.0 => {
                let n = Normal::new(0.0, deviation).expect("σ > 0");
                (n.sample(rng), n.sample(rng))
            }
            _ => (0.0, 0.0),
        };
        let arrived = goal_true * math::planar(dx + ex + fx, dy + ey + fy, dyaw + eyaw);
        self.base_belief = believed;
        self.base_true = arrived;
        self.sync_held();
        self.advance(duration);
        self.events.push(Event::Drive {
            t: r(self.clock),
            path: path.iter().map(|p| [r(p[0]), r(p[1])]).collect(),
            distance: r(distance),
            duration: r(duration),
            arrived: planar_of(&arrived),
        });
        Ok(NavigationReport {
            pose: believed,
            distance,
            duration,
        })
    }

    fn base_pose(&self) -> Isometry {
        self.base_belief
    }

    fn drive(&mut self, velocity: &BaseVelocity, dt: Real) -> Result<Isometry> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 1.0) {
            return Err(PrimitiveError::InvalidArgument(format!(
                "a drive cycle of {dt} s (0 < dt ≤ 1)"
            )));
        }
        self.advance(0.0);
        let b = self.profile.base.clone();
        // Within the speed limits, and reached within the acceleration limits.
        let toward = |now: Real, want: Real, max: Real, acc: Real| {
            let want = want.clamp(-max, max);
            now + (want - now).clamp(-acc * dt, acc * dt)
        };
        let v = BaseVelocity {
            forward: toward(
                self.velocity.forward,
                velocity.forward,
                b.max_lin_vel,
                b.max_lin_acc,
            ),
            lateral: toward(
                self.velocity.lateral,
                velocity.lateral,
                b.max_lat_vel,
                b.max_lin_acc,
            ),
            turn: toward(
                self.velocity.turn,
                velocity.turn,
                b.max_ang_vel,
                b.max_ang_acc,
            ),
        };
        // One cycle of constant velocity, in the base's own frame.
        let step = math::planar(v.forward * dt, v.lateral * dt, v.turn * dt);
        let next = self.base_true * step;
        let p = navigation::xy(&next);
        let off_floor =
            p[0] < 0.0 || p[1] < 0.0 || p[0] > self.world.floor[0] || p[1] > self.world.floor[1];
        let hit = if off_floor {
            Some("the edge of the floor".to_string())
        } else {
            navigation::footprint_collision(&self.world, &self.profile.base, &next)
        };
        if let Some(with) = hit {
            self.velocity = BaseVelocity::default();
            self.advance(dt);
            return Err(PrimitiveError::Collision {
                with,
                at: self.base_belief,
            });
        }
        let from = navigation::xy(&self.base_true);
        self.velocity = v;
        self.base_true = next;
        self.base_belief *= step;
        self.sync_held();
        self.advance(dt);
        let distance = ((p[0] - from[0]).powi(2) + (p[1] - from[1]).powi(2)).sqrt();
        self.events.push(Event::Drive {
            t: r(self.clock),
            path: vec![[r(from[0]), r(from[1])], [r(p[0]), r(p[1])]],
            distance: r(distance),
            duration: r(dt),
            arrived: planar_of(&next),
        });
        Ok(self.base_belief)
    }
}

impl Perception for SimRobot {
    fn observe(&mut self, region: Option<&Region>, probes: &[Point]) -> Result<Observation> {
        self.look(region, probes, true)
    }

    fn detect(&mut self, region: Option<&Region>) -> Result<Vec<Detection>> {
        self.look(region, &[], false).map(|o| o.detections)
    }
}

impl SimRobot {
    /// One look: detections, the view, the probes' visibility, and the coverage of
    /// `region` only when `coverage` (else 1: sampling it costs a ray cast per sample
    /// and fixture).
    fn look(
        &mut self,
        region: Option<&Region>,
        probes: &[Point],
        coverage: bool,
    ) -> Result<Observation> {
        check_probes(probes)?;
        self.advance(0.0);
        let s = self.profile.sensor.clone();
        let err = self.err();
        let camera: Point = self.base_true * Point::new(s.mount[0], s.mount[1], s.mount[2]);
        let region_true = region.map(|r| Region {
            center: err * r.center,
            size: r.size,
        });
        // The camera pans and tilts towards the region, or at the work surface in front.
        let aim = match &region_true {
            Some(r) => (Point::from(r.center.translation.vector) - camera).normalize(),
            None => (self.base_true * LOOK_AT - camera).normalize(),
        };
        let yaw = aim.y.atan2(aim.x);
        let pitch = aim.z.asin();
        let view_true = SensorView {
            pose: Isometry::from_parts(
                camera.coords.into(),
                Rotation::from_euler_angles(0.0, -pitch, yaw),
            ),
            horizontal_fov: s.hfov_deg.to_radians(),
            vertical_fov: s.vfov_deg.to_radians(),
            min_range: s.min_range,
            max_range: s.max_range,
        };
        // Fixtures block the line of sight (shelf boards, back panels, machine bodies);
        // items do not, in this simulator.
        // The fixed obstacles (rebuilt when a fixture moves), not the items.
        let solids = &self.fixtures;
        let occluded = |p: &Point| -> bool {
            let to = p - camera;
            let d = to.norm();
            if d <= OCCLUSION_MARGIN {
                return false;
            }
            let ray = parry3d_f64::query::Ray::new(camera, to / d);
            solids.iter().any(|o| {
                o.shape
                    .cast_ray(&o.pose, &ray, d - OCCLUSION_MARGIN, true)
                    .is_some()
            })
        };
        let visible = |p: &Point| -> Option<Real> {
            (view_true.in_view(p) && !occluded(p)).then(|| (p - camera).norm())
        };
        let coverage = region_true.as_ref().filter(|_| coverage).map_or(1.0, |r| {
            let samples = coverage_samples(r);
            samples.iter().filter(|p| visible(p).is_some()).count() as Real / samples.len() as Real
        });
        // Probes are asked in the robot's belief frame, like the region.
        let probe_visibility: Vec<Visibility> = probes
            .iter()
            .map(|p| {
                let t = err * p;
                if region_true.as_ref().is_some_and(|r| !r.contains(&t))
                    || !view_true.in_view_by(&t, PROBE_MARGIN)
                {
                    Visibility::OutOfView
                } else if occluded(&t) {
                    Visibility::Occluded
                } else {
                    Visibility::Visible
                }
            })
            .collect();
        let mut seen: Vec<(Real, String, Option<String>, Isometry, Vector)> = Vec::new();
        let mut missed = Vec::new();
        let held = self.held.map(|(i, _)| i);
        for (i, it) in self.world.items.iter().enumerate() {
            let p = Point::from(it.pose.translation.vector);
            if !it.present
                || Some(i) == held
                || region_true.as_ref().is_some_and(|r| !r.contains(&p))
            {
                continue;
            }
            let Some(d) = visible(&p) else { continue };
            if let Some((f, rng)) = &mut self.faults
                && rng.random::<Real>() < f.missed_detection
            {
                missed.push(it.id.clone());
                continue;
            }
            match s.kind {
                crate::profile::SensorKind::Tabletop => {
                    let on_surface = self.world.resting_on(i).is_some()
                        || self.carried.iter().any(|(j, _)| *j == i);
                    if on_surface {
                        seen.push((d, it.kind.clone(), Some(it.model.clone()), it.pose, it.size));
                    }
                }
                crate::profile::SensorKind::Qr => {
                    if let Some(code) = &it.code {
                        seen.push((d, it.kind.clone(), Some(code.clone()), it.pose, it.size));
                    }
                }
            }
        }
        if !missed.is_empty() {
            self.events.push(Event::Disturbance {
                t: r(self.clock),
                what: format!("fault: {} not detected", missed.join(", ")),
            });
        }
        if s.kind == crate::profile::SensorKind::Qr {
            for f in &self.world.fixtures {
                let Some(code) = &f.marker else { continue };
                // The marker sits on the front edge of the surface.
                let marker = f.surface() * Isometry::translation(0.0, -f.size.y / 2.0, 0.0);
                let p = Point::from(marker.translation.vector);
                if region_true.as_ref().is_some_and(|r| !r.contains(&p)) {
                    continue;
                }
                if let Some(d) = visible(&p) {
                    seen.push((
                        d,
                        "marker".into(),
                        Some(code.clone()),
                        marker,
                        Vector::new(0.05, 0.0, 0.05),
                    ));
                }
            }
        }
        // A machine's status light, above its button: either camera sees whether it is
        // lit.
        for f in &self.world.fixtures {
            let Some(b) = &f.button else { continue };
            let lamp = f.pose * Isometry::translation(b.top.x, b.top.y, b.top.z + LAMP_HEIGHT);
            let p = Point::from(lamp.translation.vector);
            if region_true.as_ref().is_some_and(|r| !r.contains(&p)) {
                continue;
            }
            if let Some(d) = visible(&p) {
                let state = if f.activated { "running" } else { "idle" };
                seen.push((
                    d,
                    "status-light".into(),
                    Some(format!("{}:{state}", f.id)),
                    lamp,
                    Vector::new(0.04, 0.04, 0.04),
                ));
            }
        }
        // A feeder's fill level, seen into its opening: either camera sees whether
        // anything was poured in.
        for f in self.world.fixtures.iter().filter(|f| f.kind == "feeder") {
            let opening = f.surface() * Isometry::translation(0.0, 0.0, FILL_HEIGHT);
            let p = Point::from(opening.translation.vector);
            if region_true.as_ref().is_some_and(|r| !r.contains(&p)) {
                continue;
            }
            if let Some(d) = visible(&p) {
                let state = if f.full { "full" } else { "empty" };
                seen.push((
                    d,
                    "fill-level".into(),
                    Some(format!("{}:{state}", f.id)),
                    opening,
                    Vector::new(f.size.x, f.size.y, 0.02),
                ));
            }
        }
        seen.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut out = Vec::with_capacity(seen.len());
        for (d, kind, label, pose, size) in seen {
            let (sx, sy, sz, syaw) = match s.kind {
                crate::profile::SensorKind::Tabletop => {
                    let depth = s.depth_sigma_k * d * d;
                    (
                        depth.max(s.lateral_sigma),
                        s.lateral_sigma,
                        s.lateral_sigma,
                        0.02,
                    )
                }
                crate::profile::SensorKind::Qr => {
                    let q = s.qr_sigma * d * d;
                    (q, q, q, 0.01)
                }
            };
            // Depth noise lies along the viewing ray; the rest across it.
            let ray = (Point::from(pose.translation.vector) - camera).normalize();
            let side = ray
                .cross(&Vector::z())
                .try_normalize(1e-9)
                .unwrap_or(Vector::y());
            let up = side.cross(&ray);
            let offset = ray * self.noise(sx) + side * self.noise(sy) + up * self.noise(sz);
            let turn = Rotation::from_axis_angle(&Vector::z_axis(), self.noise(syaw));
            let measured = Isometry::from_parts(
                (pose.translation.vector + offset).into(),
                turn * pose.rotation,
            );
            out.push(Detection {
                kind,
                label,
                pose: err.inverse() * measured,
                size,
            });
        }
        self.advance(s.duration);
        self.events.push(Event::Detect {
            t: r(self.clock),
            seen: out
                .iter()
                .map(|d| d.label.clone().unwrap_or_else(|| d.kind.clone()))
                .collect(),
        });
        let inverse = err.inverse();
        Ok(Observation {
            detections: out,
            coverage,
            view: SensorView {
                pose: inverse * view_true.pose,
                ..view_true
            },
            probes: probe_visibility,
        })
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
