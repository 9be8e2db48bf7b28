//! A small in-memory robot for host tests.
//!
//! It keeps its own ground truth — boxes standing on tables — and really moves it: the
//! arm reaches within a sphere around its shoulder, a guarded motion stops where the
//! tool meets a surface, the gripper closes on the item between its fingers and the
//! held item travels with the tool and the base. Every primitive advances a simulated
//! clock. It is deliberately simple (no joints, no noise); the full robots live in
//! `sim/`.

use crate::math::{Isometry, Point, Real, Rotation, Vector};
use crate::primitives::*;

/// A rigid body the test robot knows: a fixture (table) or a movable item.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Entity id, e.g. `BOX-1`.
    pub id: String,
    /// Kind, e.g. `box`, `table`.
    pub kind: String,
    /// Pose of the body's centre.
    pub pose: Isometry,
    /// Full extents [m].
    pub size: Vector,
    /// Code printed on it, if any.
    pub label: Option<String>,
    /// Whether the gripper can pick it up.
    pub movable: bool,
}

impl Body {
    /// A fixed table of `size` whose top surface is centred at `top`.
    pub fn table(id: &str, top: Point, size: Vector) -> Body {
        let center = top - Vector::z() * (size.z / 2.0);
        Body {
            id: id.into(),
            kind: "table".into(),
            pose: Isometry::translation(center.x, center.y, center.z),
            size,
            label: None,
            movable: false,
        }
    }

    /// A movable box of `size` standing with its bottom centred at `bottom`.
    pub fn item(id: &str, kind: &str, bottom: Point, size: Vector) -> Body {
        let center = bottom + Vector::z() * (size.z / 2.0);
        Body {
            id: id.into(),
            kind: kind.into(),
            pose: Isometry::translation(center.x, center.y, center.z),
            size,
            label: Some(id.into()),
            movable: true,
        }
    }

    fn contains(&self, point: &Point, slack: Real) -> bool {
        let local = self.pose.inverse_transform_point(point);
        (0..3).all(|i| local[i].abs() <= self.size[i] / 2.0 + slack)
    }

    /// Distance along the unit `dir` from `from` to this body's box, if the ray hits
    /// it (slab test in the body's frame).
    fn ray_hit(&self, from: &Point, dir: &Vector) -> Option<Real> {
        let o = self.pose.inverse_transform_point(from);
        let d = self.pose.inverse_transform_vector(dir);
        let (mut t0, mut t1) = (0.0_f64, Real::INFINITY);
        for i in 0..3 {
            let h = self.size[i] / 2.0;
            if d[i].abs() < 1e-12 {
                if o[i].abs() > h {
                    return None;
                }
            } else {
                let (a, b) = ((-h - o[i]) / d[i], (h - o[i]) / d[i]);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        (t0 <= t1).then_some(t0)
    }
}

/// Arm speed of the test robot [m/s].
const ARM_SPEED: Real = 0.25;
/// Base speed [m/s].
const BASE_SPEED: Real = 0.5;
/// Gripper finger speed [m/s].
const GRIPPER_SPEED: Real = 0.1;

/// The in-memory test robot.
#[derive(Debug, Clone)]
pub struct TestBot {
    base: Isometry,
    /// Shoulder position in the base frame.
    shoulder: Vector,
    reach: Real,
    tool: Isometry,
    width: Real,
    max_width: Real,
    state: GripState,
    held: Option<(usize, Isometry)>,
    bodies: Vec<Body>,
    capabilities: Vec<Capability>,
    clock: Real,
}

impl Default for TestBot {
    fn default() -> Self {
        TestBot::new()
    }
}

impl TestBot {
    /// A robot at the origin with an empty world and every capability but a rack.
    pub fn new() -> TestBot {
        let base = Isometry::identity();
        let shoulder = Vector::new(0.0, 0.0, 1.0);
        TestBot {
            base,
            shoulder,
            reach: 0.9,
            tool: Isometry::from_parts((shoulder + Vector::new(0.3, 0.0, 0.0)).into(), top_down()),
            width: 0.0,
            max_width: 0.25,
            state: GripState::NoPart,
            held: None,
            bodies: Vec::new(),
            capabilities: vec![
                Capability::Arm,
                Capability::Gripper,
                Capability::MobileBase,
                Capability::PlannedMotion,
                Capability::GuardedMotion,
                Capability::HolonomicBase,
                Capability::ObjectDetection,
                Capability::CodeDetection,
            ],
            clock: 0.0,
        }
    }

    /// Adds a body to the robot's ground truth.
    pub fn with_body(mut self, body: Body) -> TestBot {
        self.bodies.push(body);
        self
    }

    /// Removes a capability (e.g. guarded motion) to exercise a skill's fallback.
    pub fn without(mut self, capability: Capability) -> TestBot {
        self.capabilities.retain(|c| *c != capability);
        self
    }

    /// The ground-truth body with this id.
    pub fn body(&self, id: &str) -> Option<&Body> {
        self.bodies.iter().find(|b| b.id == id)
    }

    /// The id of the body in the gripper, if any.
    pub fn held(&self) -> Option<&str> {
        self.held.map(|(i, _)| self.bodies[i].id.as_str())
    }

    /// Moves a body elsewhere behind the robot's back (a disturbance).
    pub fn teleport(&mut self, id: &str, pose: Isometry) -> bool {
        match self.bodies.iter_mut().find(|b| b.id == id) {
            Some(b) => {
                b.pose = pose;
                true
            }
            None => false,
        }
    }

    fn shoulder_world(&self) -> Point {
        self.base * Point::from(self.shoulder)
    }

    /// Moves the tool (and whatever it holds) to `tool`.
    fn put_tool(&mut self, tool: Isometry) {
        self.tool = tool;
        if let Some((i, offset)) = self.held {
            self.bodies[i].pose = tool * offset;
        }
    }

    /// Bodies a tool at `point` must not pass through: fixtures, and items too wide to
    /// pass between the open fingers. The held item is never an obstacle.
    fn obstacles(&self) -> impl Iterator<Item = (usize, &Body)> {
        let held = self.held.map(|(i, _)| i);
        self.bodies
            .iter()
            .enumerate()
            .filter(move |(i, b)| Some(*i) != held && (!b.movable || grip_width(b) > self.width))
    }
}

/// Tool orientation pointing straight down (tool x → world −z).
pub fn top_down() -> Rotation {
    Rotation::from_axis_angle(&Vector::y_axis(), std::f64::consts::FRAC_PI_2)
}

/// The width a parallel gripper closes to on this body: its narrower horizontal side.
fn grip_width(body: &Body) -> Real {
    body.size.x.min(body.size.y)
}

impl Arm for TestBot {
    fn move_to(&mut self, target: &Isometry) -> Result<MotionReport> {
        if !self.can_reach(target) {
            return Err(PrimitiveError::Unreachable(format!(
                "target {:.3?} is {:.3} m from the shoulder, reach is {:.2} m",
                target.translation.vector.as_slice(),
                (Point::from(target.translation.vector) - self.shoulder_world()).norm(),
                self.reach
            )));
        }
        let distance = (target.translation.vector - self.tool.translation.vector).norm();
        self.put_tool(*target);
        let duration = distance / ARM_SPEED;
        self.clock += duration;
        Ok(MotionReport {
            strategy: MotionStrategy::Planned,
            duration,
        })
    }

    fn move_guarded(&mut self, direction: &Vector, guard: &Guard) -> Result<GuardedReport> {
        if !self.capabilities.contains(&Capability::GuardedMotion) {
            return Err(PrimitiveError::Unsupported("guarded-motion".into()));
        }
        let dir = direction.normalize();
        let from = Point::from(self.tool.translation.vector);
        // The held item's lowest point leads a downward motion; otherwise the tool does.
        let lead = self
            .held
            .map(|(i, _)| self.bodies[i].size.z / 2.0)
            .unwrap_or(0.0);
        let probe = from - Vector::z() * lead;
        let hit = self
            .obstacles()
            .filter_map(|(_, b)| b.ray_hit(&probe, &dir).map(|t| (t, b.id.clone())))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let (travelled, stopped_by) = match hit {
            Some((t, id)) if guard.stop_on_contact && t <= guard.max_distance => {
                (t, StopReason::Contact(id))
            }
            _ => (guard.max_distance, StopReason::Distance),
        };
        let target = Isometry::from_parts((from + dir * travelled).into(), self.tool.rotation);
        if !self.can_reach(&target) {
            return Err(PrimitiveError::Unreachable(
                "guarded motion leaves the workspace".into(),
            ));
        }
        self.put_tool(target);
        let duration = travelled / (ARM_SPEED / 5.0);
        self.clock += duration;
        Ok(GuardedReport {
            stopped_by,
            travelled,
            pose: target,
            duration,
        })
    }

    fn tool_pose(&self) -> Isometry {
        self.tool
    }

    fn can_reach(&self, target: &Isometry) -> bool {
        (Point::from(target.translation.vector) - self.shoulder_world()).norm() <= self.reach
    }
}

impl Gripper for TestBot {
    fn open(&mut self, width: Real) -> Result<GripperStatus> {
        if !(0.0..=self.max_width).contains(&width) {
            return Err(PrimitiveError::InvalidArgument(format!(
                "width {width} m outside the stroke 0..{} m",
                self.max_width
            )));
        }
        self.clock += (width - self.width).abs() / GRIPPER_SPEED;
        self.width = width;
        self.held = None;
        self.state = GripState::Open;
        Ok(self.gripper_status())
    }

    fn close(&mut self, _force: Real) -> Result<GripperStatus> {
        let tool = Point::from(self.tool.translation.vector);
        let between = self
            .bodies
            .iter()
            .enumerate()
            .find(|(_, b)| b.movable && b.contains(&tool, 0.02) && grip_width(b) <= self.width);
        let target = match between {
            Some((i, b)) => {
                let offset = self.tool.inverse() * b.pose;
                self.held = Some((i, offset));
                self.state = GripState::Holding;
                grip_width(b)
            }
            None => {
                self.state = GripState::NoPart;
                0.0
            }
        };
        self.clock += (self.width - target).abs() / GRIPPER_SPEED;
        self.width = target;
        Ok(self.gripper_status())
    }

    fn gripper_status(&self) -> GripperStatus {
        GripperStatus {
            width: self.width,
            state: self.state,
        }
    }
}

impl Base for TestBot {
    fn navigate_to(&mut self, goal: &Isometry) -> Result<NavigationReport> {
        let planar = crate::math::planar(
            goal.translation.x,
            goal.translation.y,
            crate::math::yaw(goal),
        );
        let distance = (planar.translation.vector - self.base.translation.vector).norm();
        // The arm travels with the base: keep the tool fixed in the base frame.
        let tool_in_base = self.base.inverse() * self.tool;
        self.base = planar;
        self.put_tool(planar * tool_in_base);
        let duration = distance / BASE_SPEED;
        self.clock += duration;
        Ok(NavigationReport {
            pose: planar,
            distance,
            duration,
        })
    }

    fn base_pose(&self) -> Isometry {
        self.base
    }
}

impl Perception for TestBot {
    fn observe(&mut self, region: Option<&Region>, probes: &[Point]) -> Result<Observation> {
        self.look(region, probes, true)
    }

    fn detect(&mut self, region: Option<&Region>) -> Result<Vec<Detection>> {
        self.look(region, &[], false).map(|o| o.detections)
    }
}

impl TestBot {
    /// One look; the coverage of `region` only when `coverage` (else 1).
    fn look(
        &mut self,
        region: Option<&Region>,
        probes: &[Point],
        coverage: bool,
    ) -> Result<Observation> {
        check_probes(probes)?;
        let eye = self.shoulder_world();
        // A sensor at the shoulder that sees all around, up to 3 m, through everything.
        let view = SensorView {
            pose: Isometry::translation(eye.x, eye.y, eye.z),
            horizontal_fov: std::f64::consts::TAU,
            vertical_fov: std::f64::consts::PI,
            min_range: 0.0,
            max_range: 3.0,
        };
        let visible = |p: &Point| view.in_view(p) && region.is_none_or(|r| r.contains(p));
        let mut seen: Vec<(Real, Detection)> = self
            .bodies
            .iter()
            .filter(|b| b.movable && visible(&Point::from(b.pose.translation.vector)))
            .map(|b| {
                let d = (Point::from(b.pose.translation.vector) - eye).norm();
                let det = Detection {
                    kind: b.kind.clone(),
                    label: b.label.clone(),
                    pose: b.pose,
                    size: b.size,
                };
                (d, det)
            })
            .collect();
        seen.sort_by(|a, b| a.0.total_cmp(&b.0));
        let coverage = region.filter(|_| coverage).map_or(1.0, |r| {
            let samples = coverage_samples(r);
            samples.iter().filter(|p| view.in_view(p)).count() as Real / samples.len() as Real
        });
        let probes = probes
            .iter()
            .map(|p| {
                if visible(p) {
                    Visibility::Visible
                } else {
                    Visibility::OutOfView
                }
            })
            .collect();
        self.clock += 0.5;
        Ok(Observation {
            detections: seen.into_iter().map(|(_, d)| d).collect(),
            coverage,
            view,
            probes,
        })
    }
}

impl Robot for TestBot {
    fn info(&self) -> RobotInfo {
        RobotInfo {
            profile: "testbot".into(),
            id: "robot".into(),
            capabilities: self.capabilities.clone(),
            gripper_max_width: self.max_width,
            rack: None,
            reach: None,
        }
    }

    fn clock(&self) -> Real {
        self.clock
    }
}

/// No event log, no state of its own: the defaults.
impl RobotHooks for TestBot {}

#[cfg(test)]
mod tests {
    use super::*;

    fn bot_with_box() -> TestBot {
        TestBot::new()
            .with_body(Body::table(
                "TABLE",
                Point::new(0.6, 0.0, 0.8),
                Vector::new(0.6, 0.8, 0.8),
            ))
            .with_body(Body::item(
                "BOX-1",
                "box",
                Point::new(0.6, 0.0, 0.8),
                Vector::new(0.3, 0.2, 0.15),
            ))
    }

    #[test]
    fn guarded_motion_stops_on_the_table_top() {
        let mut bot = bot_with_box();
        bot.open(0.22).unwrap();
        let above = Isometry::from_parts(Point::new(0.45, 0.3, 1.1).into(), top_down());
        bot.move_to(&above).unwrap();
        let guard = Guard {
            max_distance: 0.5,
            stop_on_contact: true,
            max_force: None,
        };
        let r = bot.move_guarded(&-Vector::z(), &guard).unwrap();
        assert_eq!(r.stopped_by, StopReason::Contact("TABLE".into()));
        assert!((r.pose.translation.z - 0.8).abs() < 1e-9);
    }

    #[test]
    fn closing_on_a_box_holds_it_and_it_moves_with_the_tool() {
        let mut bot = bot_with_box();
        bot.open(0.22).unwrap();
        let grasp = Isometry::from_parts(Point::new(0.6, 0.0, 0.875).into(), top_down());
        bot.move_to(&grasp).unwrap();
        let s = bot.close(20.0).unwrap();
        assert_eq!(s.state, GripState::Holding);
        assert!((s.width - 0.2).abs() < 1e-12);
        let lifted = Isometry::from_parts(Point::new(0.6, 0.0, 1.0).into(), top_down());
        bot.move_to(&lifted).unwrap();
        assert!((bot.body("BOX-1").unwrap().pose.translation.z - 1.0).abs() < 1e-9);
        assert_eq!(bot.held(), Some("BOX-1"));
    }

    #[test]
    fn closing_on_nothing_reports_no_part() {
        let mut bot = bot_with_box();
        bot.open(0.1).unwrap();
        assert_eq!(bot.close(20.0).unwrap().state, GripState::NoPart);
        assert_eq!(bot.held(), None);
    }

    #[test]
    fn out_of_reach_is_unreachable_and_the_arm_stays() {
        let mut bot = bot_with_box();
        let before = bot.tool_pose();
        let far = Isometry::translation(3.0, 0.0, 1.0);
        assert!(matches!(
            bot.move_to(&far),
            Err(PrimitiveError::Unreachable(_))
        ));
        assert_eq!(bot.tool_pose(), before);
    }

    #[test]
    fn guarded_motion_is_unsupported_without_the_capability() {
        let mut bot = bot_with_box().without(Capability::GuardedMotion);
        let guard = Guard {
            max_distance: 0.1,
            stop_on_contact: true,
            max_force: None,
        };
        assert!(matches!(
            bot.move_guarded(&-Vector::z(), &guard),
            Err(PrimitiveError::Unsupported(_))
        ));
    }

    #[test]
    fn detection_is_limited_to_the_region() {
        let mut bot = bot_with_box().with_body(Body::item(
            "BOX-2",
            "box",
            Point::new(0.6, 2.0, 0.8),
            Vector::new(0.3, 0.2, 0.15),
        ));
        let region = Region {
            center: Isometry::translation(0.6, 0.0, 0.9),
            size: Vector::new(0.5, 0.5, 0.5),
        };
        let seen = bot.detect(Some(&region)).unwrap();
        assert_eq!(seen.len(), 1);
        assert_eq!(seen[0].label.as_deref(), Some("BOX-1"));
        assert_eq!(bot.detect(None).unwrap().len(), 2);
    }
}
