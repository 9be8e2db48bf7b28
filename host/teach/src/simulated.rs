//! A teaching against the simulator: its scripted instructor, seen by the simulated
//! robot's camera as a skeleton tracker sees people, drives a [`Session`]; the robot
//! follows under velocity control while follow-me is on, and the instructor goes on
//! with the next step when the robot recognises a gesture (as people do when it beeps).

use crate::fsm::Slot;
use crate::pointing::Candidate;
use crate::session::{Session, Step};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillhost_robot::{Base, BaseVelocity, Point, PrimitiveError, Real};
use skillhost_sim::instructor::{self, Instructor};
use skillhost_sim::{SimRobot, World};

/// Camera frames per second.
pub const RATE: Real = 30.0;
/// The tracker's noise on every joint [m].
pub const SIGMA: Real = 0.01;
/// How fast the base backs away from a fixture it cannot turn beside [m/s].
pub const BACK_OFF: Real = 0.15;
/// For how long it backs away before it tries to turn again [s].
pub const BACK_OFF_TIME: Real = 2.0;
/// Follow-me stops when the instructor has not been seen this long [s].
pub const LOST_AFTER: Real = 0.5;

/// A teaching in the simulator.
pub struct SimTeaching {
    /// The simulated instructor.
    pub person: Instructor,
    /// The session the frames feed.
    pub session: Session,
    rng: ChaCha8Rng,
    /// Simulated time since the start [s].
    pub t: Real,
    /// Time left backing away from a fixture [s].
    backing: Real,
}

impl SimTeaching {
    /// A teaching of `slots` by `person`, the tracker's noise drawn from `seed`.
    pub fn new(person: Instructor, slots: Vec<Slot>, seed: u64) -> SimTeaching {
        SimTeaching {
            person,
            session: Session::new(slots),
            rng: ChaCha8Rng::seed_from_u64(seed),
            t: 0.0,
            backing: 0.0,
        }
    }

    /// One camera frame: the instructor moves, the tracker sees them (if in range),
    /// the session takes the frame, the robot drives one cycle. What a gesture
    /// recognised now did. While following, a turn in place that the base refuses (its
    /// footprint would touch a fixture) makes it back away for [`BACK_OFF_TIME`]; any other
    /// refused drive is the error.
    /// `candidates` lists what a slot's pointing may choose (e.g. the world model's
    /// entities of its kind, or [`candidates`] from the simulator's truth).
    pub fn tick(
        &mut self,
        robot: &mut SimRobot,
        candidates: &dyn Fn(&Slot) -> Vec<Candidate>,
    ) -> Result<Option<Step>, PrimitiveError> {
        let dt = 1.0 / RATE;
        self.t += dt;
        let base = robot.true_base();
        self.person
            .advance(dt, robot.world(), [base.translation.x, base.translation.y]);
        let m = robot.profile().sensor.mount;
        let camera = base * Point::new(m[0], m[1], m[2]);
        let frame = instructor::track(
            &self.person,
            self.t,
            &camera,
            &robot.profile().sensor,
            SIGMA,
            &mut self.rng,
        );
        let mut done = None;
        if let Some(frame) = frame
            && let Some(step) = self.session.frame(&frame, candidates)
        {
            done = Some(step.clone());
            self.person.acknowledge();
        }
        let cmd = self
            .session
            .drive_command(&robot.base_pose(), self.t, LOST_AFTER);
        let following = self.session.teaching().following();
        if !following {
            self.backing = 0.0;
        }
        if self.backing > 0.0 {
            self.backing -= dt;
            let back = BaseVelocity {
                forward: -BACK_OFF,
                ..Default::default()
            };
            robot.drive(&back, dt)?;
        } else if cmd != Default::default() || following {
            match robot.drive(&cmd, dt) {
                // Turning in place next to a fixture: back away from it first.
                Err(PrimitiveError::Collision { .. }) if cmd.forward.abs() < 1e-9 => {
                    self.backing = BACK_OFF_TIME;
                }
                r => {
                    r?;
                }
            }
        }
        Ok(done)
    }

    /// Ticks until the script is played out or the teaching ended, at most `limit`
    /// simulated seconds. Every step recognised on the way.
    pub fn run(
        &mut self,
        robot: &mut SimRobot,
        candidates: &dyn Fn(&Slot) -> Vec<Candidate>,
        limit: Real,
    ) -> Result<Vec<Step>, PrimitiveError> {
        let mut steps = Vec::new();
        while !(self.person.done() || self.session.teaching().ended()) && self.t < limit {
            steps.extend(self.tick(robot, candidates)?);
        }
        Ok(steps)
    }
}

/// What may be pointed at for a parameter of `kind`, from the simulator's truth: its
/// items of that kind (any, for `item`) by their centres, and its fixtures of that kind
/// (any, for `location`) by their surface centres.
pub fn candidates(world: &World, kind: &str) -> Vec<Candidate> {
    let items = world
        .items
        .iter()
        .filter(|i| i.present && (i.kind == kind || kind == "item"))
        .map(|i| (i.id.clone(), i.pose.translation.vector.into()));
    let fixtures = world
        .fixtures
        .iter()
        .filter(|f| f.kind == kind || kind == "location")
        .map(|f| {
            let c = f.pose.translation.vector;
            (f.id.clone(), Point::new(c.x, c.y, f.size.z))
        });
    items
        .chain(fixtures)
        .map(|(id, position)| Candidate { id, position })
        .collect()
}
