//! The primitive traits and the values they exchange.

use crate::math::{Isometry, Real, Vector};
use serde::{Deserialize, Serialize};

/// Why a primitive did not do what was asked. Mirrors the WIT `primitive-error`.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[non_exhaustive]
pub enum PrimitiveError {
    /// The robot lacks the capability; the text names it.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// An argument was out of range or malformed.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// The target cannot be reached.
    #[error("unreachable: {0}")]
    Unreachable(String),
    /// A motion stopped on contact with `with`.
    #[error("collision with {with}")]
    Collision {
        /// What was hit.
        with: String,
        /// Tool pose at the stop.
        at: Isometry,
    },
    /// Anything else.
    #[error("failed: {0}")]
    Failed(String),
}

/// Result alias for primitives.
pub type Result<T, E = PrimitiveError> = std::result::Result<T, E>;

/// What a robot can do. Mirrors the WIT `capability` enum.
#[derive(strum::IntoStaticStr, strum::Display, strum::EnumString, strum::VariantArray)]
#[strum(serialize_all = "kebab-case")]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Capability {
    /// A manipulator arm.
    Arm,
    /// A gripper.
    Gripper,
    /// A mobile base.
    MobileBase,
    /// Collision-free planned arm motion.
    PlannedMotion,
    /// Guarded straight-line motion.
    GuardedMotion,
    /// Holonomic base.
    HolonomicBase,
    /// A rack on the robot.
    Rack,
    /// Object recognition.
    ObjectDetection,
    /// Code (QR) reading.
    CodeDetection,
}

impl Capability {
    /// Every capability, in declaration order.
    pub const ALL: &'static [Capability] = <Capability as strum::VariantArray>::VARIANTS;

    /// The kebab-case name used in WIT and on the command line.
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// Facts about a robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotInfo {
    /// Profile name, e.g. `pr2`.
    pub profile: String,
    /// The robot's entity id in the world model.
    pub id: String,
    /// What it can do.
    pub capabilities: Vec<Capability>,
    /// Widest gripper opening [m].
    pub gripper_max_width: Real,
    /// The rack location's entity id, if any.
    pub rack: Option<String>,
    /// Where the arm reaches, seen from above, if known (drawn on the console's map).
    #[serde(default)]
    pub reach: Option<ArmReach>,
}

/// Where an arm reaches, seen from above, in the base frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArmReach {
    /// The arm's mount on the base (its first joint), x and y [m].
    pub mount: [Real; 2],
    /// The farthest the tool gets from the mount horizontally [m].
    pub radius: Real,
}

/// How a `move_to` was carried out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MotionStrategy {
    /// Planned around fixtures.
    Planned,
    /// Joint interpolation without collision checks.
    Blind,
}

/// Outcome of a completed arm motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionReport {
    /// How it moved.
    pub strategy: MotionStrategy,
    /// Simulated duration [s].
    pub duration: Real,
}

/// Stop criteria of a guarded motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Guard {
    /// Maximum travel [m], > 0.
    pub max_distance: Real,
    /// Stop on first contact.
    pub stop_on_contact: bool,
    /// Stop when the contact force exceeds this [N].
    pub max_force: Option<Real>,
}

/// Why a guarded motion stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum StopReason {
    /// Touched the named thing.
    Contact(String),
    /// Force limit reached [N].
    Force(Real),
    /// Full distance travelled.
    Distance,
}

/// Outcome of a guarded motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GuardedReport {
    /// Why it stopped.
    pub stopped_by: StopReason,
    /// Distance travelled [m].
    pub travelled: Real,
    /// Tool pose at the stop.
    pub pose: Isometry,
    /// Simulated duration [s].
    pub duration: Real,
}

/// Gripper state (after the WSG cycle).
#[derive(strum::IntoStaticStr)]
#[strum(serialize_all = "kebab-case")]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GripState {
    /// Open, nothing held.
    Open,
    /// Holding a part.
    Holding,
    /// Closed on nothing.
    NoPart,
}

/// Gripper status.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GripperStatus {
    /// Finger distance [m].
    pub width: Real,
    /// State.
    pub state: GripState,
}

/// Outcome of a navigation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NavigationReport {
    /// Localised pose at arrival.
    pub pose: Isometry,
    /// Path length [m].
    pub distance: Real,
    /// Simulated duration [s].
    pub duration: Real,
}

/// An oriented box in the world frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Centre and orientation.
    pub center: Isometry,
    /// Full extents [m].
    pub size: Vector,
}

impl Region {
    /// Whether a world point lies inside the box.
    pub fn contains(&self, point: &crate::Point) -> bool {
        let local = self.center.inverse_transform_point(point);
        (0..3).all(|i| local[i].abs() <= self.size[i] / 2.0)
    }
}

/// One thing perceived.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// Recognised kind.
    pub kind: String,
    /// Code payload or label.
    pub label: Option<String>,
    /// Measured pose.
    pub pose: Isometry,
    /// Measured size [m].
    pub size: Vector,
}

/// The manipulator arm.
pub trait Arm {
    /// Moves the tool frame to `target` (world frame).
    fn move_to(&mut self, target: &Isometry) -> Result<MotionReport>;
    /// Straight-line motion along the unit `direction` until `guard` stops it.
    fn move_guarded(&mut self, direction: &Vector, guard: &Guard) -> Result<GuardedReport>;
    /// Current tool pose.
    fn tool_pose(&self) -> Isometry;
    /// Whether `target` is reachable from the base's current pose.
    fn can_reach(&self, target: &Isometry) -> bool;
}

/// The gripper.
pub trait Gripper {
    /// Moves the fingers to `width` [m], releasing anything held.
    fn open(&mut self, width: Real) -> Result<GripperStatus>;
    /// Closes with `force` [N] until the fingers stop on a part or meet.
    fn close(&mut self, force: Real) -> Result<GripperStatus>;
    /// Current status.
    fn gripper_status(&self) -> GripperStatus;
}

/// The mobile base.
pub trait Base {
    /// Drives to the planar `goal`.
    fn navigate_to(&mut self, goal: &Isometry) -> Result<NavigationReport>;
    /// Localised pose.
    fn base_pose(&self) -> Isometry;
    /// Drives with the commanded `velocity` for `dt` [s] (a velocity controller's one
    /// cycle, e.g. following a person), within the base's speed and acceleration
    /// limits; a base that cannot move sideways ignores `velocity.lateral`. Stops
    /// short, with [`PrimitiveError::Collision`], where its footprint would touch a
    /// fixture. The localised pose afterwards.
    fn drive(&mut self, velocity: &BaseVelocity, dt: Real) -> Result<Isometry> {
        let _ = (velocity, dt);
        Err(PrimitiveError::Unsupported(
            "velocity control of the base".into(),
        ))
    }
}

/// A velocity command for the base, in its own frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct BaseVelocity {
    /// Forwards [m/s].
    pub forward: Real,
    /// To the left [m/s].
    pub lateral: Real,
    /// Turning, counter-clockwise [rad/s].
    pub turn: Real,
}

/// How a point asked about appeared to the sensor during one observation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Visibility {
    /// In the asked region, the field of view and the range, with a clear line of
    /// sight: a detectable thing there would have been detected.
    Visible,
    /// Outside the asked region, the field of view or the range.
    OutOfView,
    /// In view and range but behind something solid.
    Occluded,
}

/// Where a sensor was and what it could see when it looked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorView {
    /// Sensor pose in the world frame, looking along its +x axis.
    pub pose: Isometry,
    /// Full horizontal field of view [rad]; 2π for a sensor that sees all around.
    pub horizontal_fov: Real,
    /// Full vertical field of view [rad] (ignored when the horizontal one is 2π).
    pub vertical_fov: Real,
    /// Nearest detection distance [m].
    pub min_range: Real,
    /// Farthest detection distance [m].
    pub max_range: Real,
}

impl SensorView {
    /// Whether `p` lies inside the field of view and range (occlusion aside). The field
    /// of view is a pinhole camera's image rectangle: angles measured in the sensor's
    /// x–y and x–z planes.
    pub fn in_view(&self, p: &crate::Point) -> bool {
        self.in_view_by(p, 0.0)
    }

    /// Whether everything within `margin` [m] of `p` lies inside the field of view and
    /// range: a place the robot knows only up to its localisation error is in view
    /// when the whole neighbourhood is.
    pub fn in_view_by(&self, p: &crate::Point, margin: Real) -> bool {
        let l = self.pose.inverse_transform_point(p);
        let d = l.coords.norm();
        let in_range = d >= self.min_range + margin && d <= self.max_range - margin;
        if self.horizontal_fov >= std::f64::consts::TAU {
            return in_range;
        }
        let slack = if d > margin {
            (margin / d).asin()
        } else {
            Real::MAX
        };
        in_range
            && l.x > 0.0
            && l.y.atan2(l.x).abs() + slack <= self.horizontal_fov / 2.0
            && l.z.atan2(l.x).abs() + slack <= self.vertical_fov / 2.0
    }
}

/// One look: what was detected and what the look covered.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// What was detected, nearest first.
    pub detections: Vec<Detection>,
    /// Fraction of the asked region's volume that was visible (0 to 1); 1 without a
    /// region.
    pub coverage: Real,
    /// Where the sensor looked from.
    pub view: SensorView,
    /// One visibility per probe point, in order.
    pub probes: Vec<Visibility>,
}

/// A probe counts as visible only when everything this close to it is in view [m]: the
/// place a robot asks about is where it believes something is, off by its localisation
/// error, and an item at the edge of the view may be just outside it. Every
/// [`Perception`] implementation applies it, so that robots agree on what "visible" means.
pub const PROBE_MARGIN: Real = 0.1;

/// A solid this close in front of a point seen does not hide it: the surface an item
/// stands on, the panel a marker is printed on [m].
pub const OCCLUSION_MARGIN: Real = 0.03;

/// Where a camera looks when no region is given: the work surface in front of the
/// robot, in the base frame [m].
pub const DEFAULT_LOOK_AT: [Real; 3] = [0.9, 0.0, 0.85];

/// Most probe points one observation answers for (bounded work per call).
pub const MAX_PROBES: usize = 256;

/// Checks the probe points of an observation: at most [`MAX_PROBES`], each finite.
pub fn check_probes(probes: &[crate::Point]) -> Result<()> {
    if probes.len() > MAX_PROBES {
        return Err(PrimitiveError::InvalidArgument(format!(
            "{} probe points; at most {MAX_PROBES}",
            probes.len()
        )));
    }
    match probes
        .iter()
        .find(|p| !p.coords.iter().all(|v| v.is_finite()))
    {
        Some(p) => Err(PrimitiveError::InvalidArgument(format!(
            "probe point ({}, {}, {}) is not finite",
            p.x, p.y, p.z
        ))),
        None => Ok(()),
    }
}

/// Points per axis of the grid on which [`Observation::coverage`] is sampled.
pub const COVERAGE_GRID: usize = 5;

/// The sample points of `region` on which coverage is computed: a
/// [`COVERAGE_GRID`]³ grid of cell centres.
pub fn coverage_samples(region: &Region) -> Vec<crate::Point> {
    let n = COVERAGE_GRID;
    let mut out = Vec::with_capacity(n * n * n);
    let at = |k: usize, size: Real| ((k as Real + 0.5) / n as Real - 0.5) * size;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let local = crate::Point::new(
                    at(i, region.size.x),
                    at(j, region.size.y),
                    at(k, region.size.z),
                );
                out.push(region.center * local);
            }
        }
    }
    out
}

/// The sensors.
pub trait Perception {
    /// Looks at `region` (or the whole field of view): what was detected, the fraction
    /// of the region covered, the view, and the visibility of each of `probes`
    /// (at most [`MAX_PROBES`]; probes outside the region are out of view).
    fn observe(&mut self, region: Option<&Region>, probes: &[crate::Point]) -> Result<Observation>;

    /// Detects things in `region` (or the whole field of view): what
    /// [`Perception::observe`] detects, without computing what the look covered.
    fn detect(&mut self, region: Option<&Region>) -> Result<Vec<Detection>>;
}

/// A whole robot: every primitive family plus facts about itself.
pub trait Robot: Arm + Gripper + Base + Perception + RobotHooks + Send {
    /// Profile facts.
    fn info(&self) -> RobotInfo;
    /// Simulated time the robot has spent in primitives since it started [s]. The
    /// host charges each primitive call the difference across it.
    fn clock(&self) -> Real;
}

/// What the host tells a robot about its own work, beside the primitives: none of it
/// moves the robot. A simulator uses these to script disturbances, keep its ground truth
/// across restarts and interleave the host's decisions with its event log; a real robot
/// keeps every default (`impl RobotHooks for MyRobot {}`).
pub trait RobotHooks {
    /// Called by the host after each skill execution, whatever its outcome (simulators
    /// use it for disturbances scripted "after skill N").
    fn execution_finished(&mut self) {}

    /// The robot's own state as text, for a host that keeps a state directory and may
    /// be restarted (`skillhost serve --state`). A simulator returns its ground truth;
    /// a real robot, whose state is physical, keeps the default `None`.
    fn save_state(&self) -> Option<String> {
        None
    }

    /// Restores what [`RobotHooks::save_state`] returned; on error nothing changed.
    fn restore_state(&mut self, state: &str) -> std::result::Result<(), String> {
        let _ = state;
        Err("this robot keeps no state of its own".into())
    }

    /// Puts one of the host's own decisions into the robot's event log (`source`: who
    /// decided, e.g. "monitor"), so that the log tells what happened and why. Robots
    /// without a log ignore it.
    fn record(&mut self, source: &str, message: &str) {
        let _ = (source, message);
    }

    /// The robot's joints now, as its joint states name them (arm and gripper), for a
    /// recording of the run; `None` for a robot that does not say.
    fn joint_state(&self) -> Option<JointReading> {
        None
    }
}

/// Joint positions, parallel to their names.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointReading {
    /// Joint names.
    pub names: Vec<String>,
    /// Positions [rad or m], one per name.
    pub positions: Vec<Real>,
}

/// The name a robot gives its gripper's opening in its joint states unless configured
/// otherwise: the gap between the fingers [m].
pub const GRIPPER_JOINT: &str = "gripper_finger_joint";
