//! The simulator as a teaching rig: its scripted instructor, seen by the simulated
//! robot's camera as a skeleton tracker sees people ([`instructor::track`]), in front of
//! the simulated robot, whose base follows under velocity control. The CLI hands one to
//! the host for `POST /teach`; tests and benchmarks drive teachings with it.

use crate::instructor::{self, Instructor, entity_position, parse_script, standpoint};
use crate::{SimRobot, World};
use parking_lot::Mutex;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillhost_robot::rig::{Direction, DirectionError, Person, Rig};
use skillhost_robot::skeleton::Frame;
use skillhost_robot::{Base, BaseVelocity, Isometry, Point, Real, Result};
use std::sync::Arc;

/// The tracker's noise on every joint [m].
pub const SIGMA: Real = 0.01;

/// A scripted instructor in front of a simulated robot.
pub struct SimRig {
    robot: Arc<Mutex<SimRobot>>,
    /// The scripted person.
    pub person: Instructor,
    /// The tracker's noise.
    rng: ChaCha8Rng,
}

impl SimRig {
    /// `person` in front of `robot`, the tracker's noise drawn from `seed`.
    pub fn new(robot: Arc<Mutex<SimRobot>>, person: Instructor, seed: u64) -> SimRig {
        SimRig {
            robot,
            person,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// An instructor (tracker id 1, nothing scripted yet) standing at `at` — by
    /// default 1.5 m in front of the robot — and facing it.
    pub fn facing(robot: Arc<Mutex<SimRobot>>, at: Option<[Real; 2]>) -> SimRig {
        let base = robot.lock().true_base();
        let start = at.unwrap_or_else(|| {
            let p = base * Point::new(1.5, 0.0, 0.0);
            [p.x, p.y]
        });
        let yaw = (base.translation.y - start[1]).atan2(base.translation.x - start[0]);
        SimRig::new(robot, Instructor::new(1, start, yaw, Vec::new()), 0)
    }

    /// The simulated robot.
    pub fn robot(&self) -> &Arc<Mutex<SimRobot>> {
        &self.robot
    }
}

impl Rig for SimRig {
    fn frame(&mut self, t: Real, dt: Real) -> Option<Frame> {
        let robot = self.robot.lock();
        let base = robot.true_base();
        self.person
            .advance(dt, robot.world(), [base.translation.x, base.translation.y]);
        let m = robot.profile().sensor.mount;
        let camera = base * Point::new(m[0], m[1], m[2]);
        instructor::track(
            &self.person,
            t,
            &camera,
            &robot.profile().sensor,
            SIGMA,
            &mut self.rng,
        )
    }

    fn base_pose(&self) -> Isometry {
        self.robot.lock().base_pose()
    }

    fn drive(&mut self, velocity: &BaseVelocity, dt: Real) -> Result<Isometry> {
        self.robot.lock().drive(velocity, dt)
    }

    fn acknowledge(&mut self) {
        self.person.acknowledge();
    }

    fn done(&self) -> bool {
        self.person.done()
    }

    fn pace(&self) -> Real {
        self.robot.lock().pace().unwrap_or(1.0)
    }

    fn person(&self) -> Option<Person> {
        let p = &self.person;
        Some(Person {
            id: p.id,
            at: p.position(),
            showing: format!("{:?}", p.gesture()),
            doing: p.current().map(|s| format!("{s:?}")),
            waiting: p.remaining(),
        })
    }

    fn direct(&mut self, direction: Direction) -> std::result::Result<(), DirectionError> {
        let robot = self.robot.lock();
        let text = match direction {
            // The person walks over first when they stand far from what they point at.
            Direction::PointAt(id) => {
                let point = format!("[[step]]\npoint-at = {}\n", toml_string(&id));
                let target = entity_position(robot.world(), &id);
                let base = robot.true_base().translation;
                let person = self.person.position();
                match target.and_then(|t| standpoint(person, [t.x, t.y], [base.x, base.y])) {
                    Some([x, y]) => format!("[[step]]\nwalk-to = [{x}, {y}]\n{point}"),
                    None => point,
                }
            }
            Direction::Gesture(g) => format!("[[step]]\ngesture = {}\n", toml_string(&g)),
            Direction::WalkTo([x, y]) => format!("[[step]]\nwalk-to = [{x}, {y}]\n"),
            Direction::Script(s) => s,
        };
        let steps = parse_script(&text, robot.world())
            .map_err(|e| DirectionError::Invalid(e.to_string()))?;
        self.person.extend(steps);
        Ok(())
    }
}

/// `s` as a TOML string (the toml crate escapes it, control characters included).
fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// What may be pointed at for a parameter of `kind`, from the simulator's truth: its
/// items of that kind (any, for `item`) by their centres, and its fixtures of that kind
/// (any, for `location`) by their surface centres.
pub fn pointables(world: &World, kind: &str) -> Vec<(String, Point)> {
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
    items.chain(fixtures).collect()
}
