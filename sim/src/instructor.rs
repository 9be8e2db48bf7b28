//! A simulated person who teaches the robot by gestures: walks, raises a hand, puts it
//! on the chest, points at things — from a script — and is seen by the robot's camera
//! as a depth-camera skeleton tracker reports people ([`track`]): joint positions with
//! noise and a confidence, at the camera's frame rate, only within its range.
//!
//! A script is TOML, one `[[step]]` per action:
//!
//! ```toml
//! [[step]]
//! walk-to = [2.0, 3.2]     # walks there (0.5 m/s), arms down, waiting for the robot
//!                          # when walking away from it would leave it over 2 m behind
//! [[step]]
//! gesture = "attention"    # attention | stop | abort | follow | none
//! hold = 4.0               # at most this long [s]: a person shows a gesture until the
//!                          # robot acknowledges it (`Instructor::acknowledge`)
//! [[step]]
//! point-at = "BOX-1"       # an item or fixture of the world
//! hold = 4.0
//! [[step]]
//! hide-arm = 1.0           # the right arm is hidden from the camera this long [s]
//! [[step]]
//! wait = 1.0               # arms down [s]
//! ```

use crate::profile::SensorSpec;
use crate::world::World;
use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::Deserialize;
use skillhost_robot::skeleton::{Frame, Joint, JointSample};
use skillhost_robot::{Isometry, Point, Real, Vector};

/// Walking speed [m/s]: a person leading a robot walks slowly.
pub const WALK_SPEED: Real = 0.5;
/// Walking away from the robot, a person waits while it is farther than this [m].
pub const WAIT_FOR_ROBOT: Real = 2.0;
/// How long a gesture or pointing is shown at most, unless the script says [s].
pub const DEFAULT_HOLD: Real = 4.0;
/// How long moving an arm from one gesture to the next takes [s].
pub const ARM_MOTION: Real = 0.5;
/// Confidence the tracker gives a joint it sees.
pub const SEEN: Real = 0.9;
/// Confidence it gives a hidden joint (a guess from the rest of the body).
pub const HIDDEN: Real = 0.3;

/// A body's proportions [m].
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Height of the shoulder joints.
    pub shoulder_height: Real,
    /// Distance between the shoulder joints.
    pub shoulder_width: Real,
    /// Shoulder to elbow.
    pub upper_arm: Real,
    /// Elbow to hand.
    pub forearm: Real,
}

impl Default for Body {
    fn default() -> Body {
        Body {
            shoulder_height: 1.42,
            shoulder_width: 0.38,
            upper_arm: 0.30,
            forearm: 0.30,
        }
    }
}

/// What the arms show.
#[derive(Debug, Clone, PartialEq)]
pub enum Gesture {
    /// Both arms down.
    None,
    /// The right hand raised to just above the shoulders.
    Attention,
    /// The right arm stretched up.
    Stop,
    /// Both arms stretched up.
    Abort,
    /// The right hand on the chest.
    Follow,
    /// The right arm pointing at a point.
    Point(Point),
}

/// One action of a script.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// Walk to a floor position.
    WalkTo([Real; 2]),
    /// Show a gesture until acknowledged, at most for a time [s].
    Show(Gesture, Real),
    /// Point at an entity until acknowledged, at most for a time [s].
    PointAt(String, Real),
    /// The right arm hidden from the camera for a time [s], the gesture kept.
    HideArm(Real),
    /// Arms down for a time [s].
    Wait(Real),
}

#[derive(Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
struct RawStep {
    walk_to: Option<[Real; 2]>,
    gesture: Option<String>,
    point_at: Option<String>,
    hide_arm: Option<Real>,
    wait: Option<Real>,
    hold: Option<Real>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScript {
    #[serde(default)]
    step: Vec<RawStep>,
}

/// Why a script was refused: which step and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("instructor script: {0}")]
pub struct ScriptError(pub String);

/// Reads a script (see the module's documentation); entities are checked against
/// `world`.
pub fn parse_script(text: &str, world: &World) -> Result<Vec<Step>, ScriptError> {
    let raw: RawScript = toml::from_str(text).map_err(|e| ScriptError(e.to_string()))?;
    raw.step
        .into_iter()
        .enumerate()
        .map(|(i, s)| {
            let at = |m: String| ScriptError(format!("step {}: {m}", i + 1));
            let hold = s.hold.unwrap_or(DEFAULT_HOLD);
            let seconds = |v: Real, what: &str| {
                if v.is_finite() && v >= 0.0 {
                    Ok(v)
                } else {
                    Err(at(format!("{what} = {v}: a time of 0 s or more")))
                }
            };
            let given = [
                s.walk_to.is_some(),
                s.gesture.is_some(),
                s.point_at.is_some(),
                s.hide_arm.is_some(),
                s.wait.is_some(),
            ];
            if given.iter().filter(|g| **g).count() != 1 {
                return Err(at(
                    "give exactly one of walk-to, gesture, point-at, hide-arm, wait".into(),
                ));
            }
            if let Some([x, y]) = s.walk_to {
                if !(x.is_finite() && y.is_finite())
                    || x < 0.0
                    || y < 0.0
                    || x > world.floor[0]
                    || y > world.floor[1]
                {
                    return Err(at(format!("walk-to ({x}, {y}) is off the floor")));
                }
                return Ok(Step::WalkTo([x, y]));
            }
            if let Some(g) = s.gesture {
                let g = match g.as_str() {
                    "none" => Gesture::None,
                    "attention" => Gesture::Attention,
                    "stop" => Gesture::Stop,
                    "abort" => Gesture::Abort,
                    "follow" => Gesture::Follow,
                    other => {
                        return Err(at(format!(
                            "unknown gesture `{other}` (attention, stop, abort, follow, none; point with point-at)"
                        )));
                    }
                };
                return Ok(Step::Show(g, seconds(hold, "hold")?));
            }
            if let Some(id) = s.point_at {
                if entity_position(world, &id).is_none() {
                    return Err(at(format!("point-at `{id}`: no such item or fixture")));
                }
                return Ok(Step::PointAt(id, seconds(hold, "hold")?));
            }
            if let Some(t) = s.hide_arm {
                return Ok(Step::HideArm(seconds(t, "hide-arm")?));
            }
            Ok(Step::Wait(seconds(s.wait.unwrap_or(0.0), "wait")?))
        })
        .collect()
}

/// Where a person points at entity `id`: an item's centre, a fixture's surface centre.
pub fn entity_position(world: &World, id: &str) -> Option<Point> {
    if let Some(i) = world.item(id).filter(|i| i.present) {
        return Some(i.pose.translation.vector.into());
    }
    world.fixture(id).map(|f| {
        let c = f.pose.translation.vector;
        Point::new(c.x, c.y, f.size.z)
    })
}

/// How far short of the thing they point at a person stops, walking there to point [m].
pub const POINTING_DISTANCE: Real = 1.0;

/// Where a person who is at `person` walks to point at `target` for a robot at `robot`
/// (floor positions): on the line from the robot to the target, [`POINTING_DISTANCE`]
/// short of the target — but no farther from the robot than [`WAIT_FOR_ROBOT`], so that
/// the walk ends and the robot keeps seeing them. `None` when the person stands as
/// close to the target as that already (they point from where they are).
pub fn standpoint(person: [Real; 2], target: [Real; 2], robot: [Real; 2]) -> Option<[Real; 2]> {
    let gap = |a: [Real; 2], b: [Real; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    let d = gap(robot, target);
    if d < 1e-9 {
        return None;
    }
    let along = (d - POINTING_DISTANCE).clamp(0.0, WAIT_FOR_ROBOT - 0.1);
    let at = [
        robot[0] + (target[0] - robot[0]) / d * along,
        robot[1] + (target[1] - robot[1]) / d * along,
    ];
    (gap(person, target) > gap(at, target) + 0.1).then_some(at)
}

/// A simulated person following a script.
#[derive(Debug, Clone)]
pub struct Instructor {
    /// The tracker's id of this person.
    pub id: u32,
    body: Body,
    position: [Real; 2],
    /// Facing direction [rad].
    yaw: Real,
    script: std::collections::VecDeque<Step>,
    /// Time spent in the current step [s].
    elapsed: Real,
    gesture: Gesture,
    /// The arm joints (elbows, hands) when the current arm motion started, in the body
    /// frame, and how far it has come [s].
    arm_from: Option<[Point; 4]>,
    arm_time: Real,
    hidden_until: Real,
    clock: Real,
}

impl Instructor {
    /// Person `id` standing at `position`, facing `yaw` [rad], about to play `script`.
    pub fn new(id: u32, position: [Real; 2], yaw: Real, script: Vec<Step>) -> Instructor {
        Instructor {
            id,
            body: Body::default(),
            position,
            yaw,
            script: script.into(),
            elapsed: 0.0,
            gesture: Gesture::None,
            arm_from: None,
            arm_time: ARM_MOTION,
            hidden_until: 0.0,
            clock: 0.0,
        }
    }

    /// Where the person stands [m].
    pub fn position(&self) -> [Real; 2] {
        self.position
    }

    /// The gesture shown now.
    pub fn gesture(&self) -> &Gesture {
        &self.gesture
    }

    /// The step being played, if any.
    pub fn current(&self) -> Option<&Step> {
        self.script.front()
    }

    /// The robot acknowledged the gesture or pointing shown now (it recognised it):
    /// the person goes on with the next step, as people do when the robot beeps.
    pub fn acknowledge(&mut self) {
        if matches!(
            self.script.front(),
            Some(Step::Show(..) | Step::PointAt(..))
        ) {
            self.script.pop_front();
            self.elapsed = 0.0;
        }
    }

    /// Adds `steps` to the end of the script.
    pub fn extend(&mut self, steps: Vec<Step>) {
        self.script.extend(steps);
    }

    /// How many steps are left, the current one included.
    pub fn remaining(&self) -> usize {
        self.script.len()
    }

    /// Whether the script is played out.
    pub fn done(&self) -> bool {
        self.script.is_empty()
    }

    /// Plays the script for `dt` [s]; a person facing `robot` (floor position) while
    /// showing a gesture, facing where they point while pointing.
    pub fn advance(&mut self, dt: Real, world: &World, robot: [Real; 2]) {
        self.clock += dt;
        self.arm_time += dt;
        let Some(step) = self.script.front().cloned() else {
            return;
        };
        self.elapsed += dt;
        let finished = match step {
            Step::WalkTo(to) => {
                self.show(Gesture::None);
                let (dx, dy) = (to[0] - self.position[0], to[1] - self.position[1]);
                let d = dx.hypot(dy);
                let s = (WALK_SPEED * dt).min(d);
                let from_robot = |p: [Real; 2]| (p[0] - robot[0]).hypot(p[1] - robot[1]);
                let next = if d > 1e-9 {
                    [self.position[0] + dx / d * s, self.position[1] + dy / d * s]
                } else {
                    self.position
                };
                // Leading the robot away, a person waits when it falls behind.
                let waits = from_robot(next) > WAIT_FOR_ROBOT
                    && from_robot(next) > from_robot(self.position);
                if waits {
                    self.face(robot);
                } else if d > 1e-9 {
                    self.yaw = dy.atan2(dx);
                    self.position = next;
                }
                !waits && d - s <= 1e-9
            }
            Step::Show(g, hold) => {
                self.face(robot);
                self.show(g);
                self.elapsed >= hold
            }
            Step::PointAt(id, hold) => {
                if let Some(p) = entity_position(world, &id) {
                    self.face([p.x, p.y]);
                    self.show(Gesture::Point(p));
                }
                self.elapsed >= hold
            }
            Step::HideArm(t) => {
                self.hidden_until = self.clock - dt + t;
                true
            }
            Step::Wait(t) => {
                self.show(Gesture::None);
                self.elapsed >= t
            }
        };
        if finished {
            self.script.pop_front();
            self.elapsed = 0.0;
        }
    }

    fn face(&mut self, at: [Real; 2]) {
        let (dx, dy) = (at[0] - self.position[0], at[1] - self.position[1]);
        if dx.hypot(dy) > 1e-6 {
            self.yaw = dy.atan2(dx);
        }
    }

    /// Starts moving the arms to `g` unless they show it already.
    fn show(&mut self, g: Gesture) {
        if self.gesture != g {
            self.arm_from = Some(self.arm_joints());
            self.arm_time = 0.0;
            self.gesture = g;
        }
    }

    /// The body frame: x to the person's right, y forwards, z up, at floor level.
    fn frame(&self) -> Isometry {
        Isometry::new(
            Vector::new(self.position[0], self.position[1], 0.0),
            Vector::z() * (self.yaw - std::f64::consts::FRAC_PI_2),
        )
    }

    /// Elbows and hands (left elbow, right elbow, left hand, right hand) in the body
    /// frame, where they are now (part way through an arm motion).
    fn arm_joints(&self) -> [Point; 4] {
        let target = self.arm_target();
        match self.arm_from {
            Some(from) if self.arm_time < ARM_MOTION => {
                let k = self.arm_time / ARM_MOTION;
                std::array::from_fn(|i| from[i] + (target[i] - from[i]) * k)
            }
            _ => target,
        }
    }

    /// The elbows and hands of the current gesture, in the body frame.
    fn arm_target(&self) -> [Point; 4] {
        let b = &self.body;
        let (h, w) = (b.shoulder_height, b.shoulder_width / 2.0);
        let (ls, rs) = (Point::new(-w, 0.0, h), Point::new(w, 0.0, h));
        let down = |s: Point| {
            let e = s - Vector::z() * b.upper_arm + Vector::y() * 0.03;
            (e, e - Vector::z() * b.forearm + Vector::y() * 0.05)
        };
        // An arm straight along `dir` from shoulder `s`.
        let along = |s: Point, dir: Vector| {
            let d = dir.normalize();
            let e = s + d * b.upper_arm;
            (e, e + d * b.forearm)
        };
        let (le, lh) = down(ls);
        let (re, rh) = down(rs);
        let up = Vector::new(0.1, 0.05, 1.0);
        let (lu_e, lu_h) = along(ls, Vector::new(-0.1, 0.05, 1.0));
        let (ru_e, ru_h) = along(rs, up);
        match &self.gesture {
            Gesture::None => [le, re, lh, rh],
            Gesture::Attention => {
                // Elbow out at the side, hand up beside the head, 7 cm above the shoulders.
                let e = rs + Vector::new(0.25, 0.05, -0.12);
                [le, e, lh, Point::new(w + 0.12, 0.08, h + 0.07)]
            }
            Gesture::Stop => [le, ru_e, lh, ru_h],
            Gesture::Abort => [lu_e, ru_e, lu_h, ru_h],
            Gesture::Follow => {
                // The right hand flat on the chest, 12 cm in front of the shoulder line.
                let e = rs + Vector::new(0.05, 0.10, -0.25);
                [le, e, lh, Point::new(0.02, 0.12, h - 0.02)]
            }
            Gesture::Point(p) => {
                let local = self.frame().inverse_transform_point(p);
                let (e, hand) = along(rs, local - rs);
                [le, e, lh, hand]
            }
        }
    }

    /// Every joint's true position in the world frame, in [`Joint::ALL`] order.
    pub fn joints(&self) -> [Point; 11] {
        let b = &self.body;
        let (h, w) = (b.shoulder_height, b.shoulder_width / 2.0);
        let [le, re, lh, rh] = self.arm_joints();
        let body = [
            Point::new(0.0, 0.0, h + 0.26),
            Point::new(0.0, 0.0, h + 0.08),
            Point::new(0.0, 0.0, h - 0.25),
            Point::new(-w, 0.0, h),
            Point::new(w, 0.0, h),
            le,
            re,
            lh,
            rh,
            Point::new(-0.1, 0.0, h - 0.45),
            Point::new(0.1, 0.0, h - 0.45),
        ];
        let f = self.frame();
        body.map(|p| f * p)
    }

    /// Whether `joint` is hidden from the camera now.
    fn hidden(&self, joint: Joint) -> bool {
        self.clock < self.hidden_until
            && matches!(
                joint,
                Joint::RightShoulder | Joint::RightElbow | Joint::RightHand
            )
    }
}

/// What the robot's skeleton tracker reports of `person` at time `t`, seen from a
/// camera at `camera` (world frame) with `sensor`'s range: `None` when the person is
/// out of range (not tracked). Each joint gets Gaussian noise of `sigma` [m].
pub fn track(
    person: &Instructor,
    t: Real,
    camera: &Point,
    sensor: &SensorSpec,
    sigma: Real,
    rng: &mut impl Rng,
) -> Option<Frame> {
    let joints = person.joints();
    let torso = joints[Joint::Torso.index()];
    let d = (torso - camera).norm();
    if d < sensor.min_range || d > sensor.max_range {
        return None;
    }
    let noise = Normal::new(0.0, sigma.max(1e-12)).expect("sigma > 0");
    let samples = std::array::from_fn(|i| {
        let joint = Joint::ALL[i];
        let n = Vector::new(noise.sample(rng), noise.sample(rng), noise.sample(rng));
        JointSample {
            position: joints[i] + n,
            confidence: if person.hidden(joint) { HIDDEN } else { SEEN },
        }
    });
    Some(Frame {
        t,
        person: person.id,
        joints: samples,
    })
}
