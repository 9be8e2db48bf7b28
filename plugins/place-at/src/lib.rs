//! Skill `place-at ‹object› ‹location›`, after the published place skill (DESIGN.md §2).
//!
//! Preconditions: the object is held, the location is known, it has a free slot, and the
//! place poses are within reach. Execution: compute pre-place and place poses for the
//! slot, move over it, go down (guarded until contact where the robot can; otherwise to
//! 1 cm above the surface), open, move away. Postconditions: the gripper is empty and the
//! object is sensed at the slot within tolerance.
//!
//! Slots: a location holds ⌊length ÷ object extent⌋ objects side by side along its longer
//! horizontal axis; on fixtures they stand 8 cm in front of the centre line (within
//! reach), on the robot's rack centred. A location on the robot (attached to it) becomes
//! the object's carrier (`attached(object, location)`).

use skillhost_sdk::arm::{Guard, StopReason};
use skillhost_sdk::gripper::GripState;
use skillhost_sdk::math::{distance, shifted};
use skillhost_sdk::perception::Region;
use skillhost_sdk::prelude::*;
use skillhost_sdk::world::{Entity, Query};

/// Height of the pre-place pose: clear of the boxes beside the slot [m].
const LIFT: f64 = 0.18;
/// The object is let go this far above the surface without guarded motion [m].
const DROP: f64 = 0.01;
/// Retreat after letting go [m].
const RETREAT: f64 = 0.10;
/// Opening when letting go [m].
const RELEASE_OPENING: f64 = 0.05;
/// Slots stand this far in front of a fixture's centre line [m].
const FRONT_OFFSET: f64 = 0.08;
/// Step length of a blind arm's transfer over the place [m].
const BLIND_STEP: f64 = 0.05;
/// How far from the slot the object may be sensed afterwards [m].
const PLACED_TOLERANCE: f64 = 0.05;

#[derive(Default)]
struct PlaceAt {
    spot: Option<Pose>,
}

/// Extent of `object` along the world direction `axis` [m].
fn extent(object: &Entity, axis: &Vector) -> f64 {
    let r = object.pose.rotation.to_rotation_matrix();
    (0..3)
        .map(|k| (r.matrix().column(k).dot(axis)).abs() * object.size[k])
        .sum()
}

fn on_robot(location: &str) -> bool {
    !world::relations(Some("attached"), Some(location), Some(&robot::info().id)).is_empty()
}

/// The free slot nearest the location's start, as the pose of the object's bottom
/// centre (location orientation), or why there is none.
fn free_slot(object: &Entity, location: &Entity) -> Result<Pose, String> {
    let along_x = location.size.x >= location.size.y;
    let axis_local = if along_x { Vector::x() } else { Vector::y() };
    let across_local = if along_x { Vector::y() } else { Vector::x() };
    let axis = location.pose.rotation * axis_local;
    let length = if along_x {
        location.size.x
    } else {
        location.size.y
    };
    let w = extent(object, &axis);
    let n = (length / w).floor() as usize;
    if n == 0 {
        return Err(format!(
            "`{}` ({w:.3} m) does not fit on `{}` ({length:.3} m)",
            object.id, location.id
        ));
    }
    let offset = if on_robot(&location.id) {
        0.0
    } else {
        -FRONT_OFFSET
    };
    let others: Vec<Entity> = world::find(&Query::kind("item").at(&location.id))
        .map_err(|e| format!("{e:?}"))?
        .into_iter()
        .filter(|e| e.id != object.id && !world::holds("holding", &robot::info().id, &e.id))
        .collect();
    // Of the free places, the one farthest from the items already there (room for the
    // fingers next time); the first on ties.
    let mut best: Option<(f64, Point)> = None;
    for k in 0..n {
        let along = -length / 2.0 + (k as f64 + 0.5) * length / n as f64;
        let spot = location.pose * Point::from(axis_local * along + across_local * offset);
        let gaps: Vec<f64> = others
            .iter()
            .map(|o| ((o.position() - spot).dot(&axis)).abs() - (w + extent(o, &axis)) / 2.0)
            .collect();
        if gaps.iter().all(|g| *g >= -1e-3) {
            let room = gaps.into_iter().fold(f64::INFINITY, f64::min);
            if best.is_none_or(|(r, _)| room > r + 1e-6) {
                best = Some((room, spot));
            }
        }
    }
    if let Some((_, spot)) = best {
        return Ok(Isometry::from_parts(
            spot.coords.into(),
            location.pose.rotation,
        ));
    }
    Err(format!("all {n} places on `{}` are taken", location.id))
}

/// The tool pose that puts the held `object` with its bottom centre at `spot`, keeping
/// its orientation.
fn tool_for(object: &Entity, spot: &Pose, lift: f64) -> Pose {
    let tool = arm::current_pose();
    let offset = tool.inverse() * object.pose;
    let centre = spot.translation.vector + Vector::z() * (object.size.z / 2.0 + lift);
    Isometry::from_parts(centre.into(), object.pose.rotation) * offset.inverse()
}

impl Skill for PlaceAt {
    fn describe() -> Descriptor {
        Descriptor::new(
            "place-at",
            env!("CARGO_PKG_VERSION"),
            "Place the held object on a free place of a location",
        )
        .param("object", "item", "the object in the gripper")
        .param(
            "to",
            "location",
            "where to put it: a shelf, table, workstation or the robot's rack",
        )
        .preconditions(
            "(and (robot-at ?to) (holding ?object) (< (load ?to) (load-limit ?to))
                      (imply (not (on-robot ?to))
                             (and (imply (accepts-empty ?to) (empty ?object))
                                  (imply (accepts-full ?to) (not (empty ?object))))))",
        )
        .effects(
            "(and (at ?object ?to) (hand-empty) (not (holding ?object)) (increase (load ?to) 1))",
        )
        .cost("(if (on-robot ?to) 1 2)")
        .requires(Capability::Arm)
        .requires(Capability::Gripper)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let (id, to) = (args.entity("object"), args.entity("to"));
        let robot = robot::info();
        let mut failed = Vec::new();
        if !world::holds("holding", &robot.id, id) {
            failed.push(ConditionFailure::new(
                "object in gripper",
                format!("the world model has no holding({}, {id})", robot.id),
            ));
        } else if !gripper::is_holding() {
            failed.push(ConditionFailure::new(
                "object in gripper",
                "the gripper holds nothing".to_string(),
            ));
        }
        match (world::get(id), world::get(to)) {
            (Ok(object), Ok(location)) => match free_slot(&object, &location) {
                Ok(spot) => {
                    let (pre, low) = (
                        tool_for(&object, &spot, LIFT),
                        tool_for(&object, &spot, DROP),
                    );
                    match (arm::can_reach(&pre), arm::can_reach(&low)) {
                        (Ok(true), Ok(true)) => self.spot = Some(spot),
                        (Err(e), _) | (_, Err(e)) => {
                            failed.push(ConditionFailure::new("place within reach", e.to_string()))
                        }
                        _ => failed.push(ConditionFailure::new(
                            "place within reach",
                            format!("the free place on `{to}` is out of the arm's reach"),
                        )),
                    }
                }
                Err(why) => failed.push(ConditionFailure::new("place spot free", why)),
            },
            (Err(e), _) | (_, Err(e)) => failed.push(ConditionFailure::new(
                "object and location known",
                format!("{e:?}"),
            )),
        }
        if failed.is_empty() {
            Ok(())
        } else {
            Err(failed)
        }
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let (id, to) = (args.entity("object"), args.entity("to"));
        let robot = robot::info();
        let spot = self
            .spot
            .ok_or_else(|| StepFailure::new("choose place", "no free place"))?;
        let object = world::get(id).map_err(StepFailure::world("read world model"))?;
        let pre = tool_for(&object, &spot, LIFT);
        let low = tool_for(&object, &spot, DROP);
        if !robot::has(Capability::PlannedMotion) {
            // A blind arm interpolates joints: go over the spot at the current height
            // first, so that the load does not swing through what stands beside it.
            // Short steps keep the interpolated path close to the straight line.
            let from = arm::current_pose();
            let height = from.translation.z.max(pre.translation.z);
            let over = shifted(&pre, Vector::z() * (height - pre.translation.z));
            let span = (over.translation.vector - from.translation.vector).norm();
            let steps = (span / BLIND_STEP).ceil().max(1.0) as usize;
            for k in 1..=steps {
                let via = from.lerp_slerp(&over, k as f64 / steps as f64);
                arm::move_to(&via).map_err(StepFailure::at("move over the place"))?;
            }
        }
        arm::move_to(&pre).map_err(StepFailure::at("move to pre-place"))?;
        if robot::has(Capability::GuardedMotion) {
            let r = arm::move_guarded(&-Vector::z(), &Guard::contact_within(LIFT + 0.03))
                .map_err(StepFailure::at("guarded descent"))?;
            if r.stopped_by == StopReason::Distance {
                return Err(StepFailure::new(
                    "guarded descent",
                    format!("no contact within {:.2} m", LIFT + 0.03),
                ));
            }
        } else {
            arm::move_to(&low).map_err(StepFailure::at("descend"))?;
        }
        let released = arm::current_pose();
        gripper::open(RELEASE_OPENING.min(robot.gripper_max_width))
            .map_err(StepFailure::at("open gripper"))?;
        let away = shifted(&released, Vector::z() * RETREAT);
        arm::move_to(&away).map_err(StepFailure::at("move away"))?;
        // The object now stands on the surface at the slot.
        let standing = Isometry::from_parts(
            (spot.translation.vector + Vector::z() * (object.size.z / 2.0)).into(),
            object.pose.rotation,
        );
        world::unrelate("holding", &robot.id, id).map_err(StepFailure::world("record release"))?;
        world::set_pose(id, &standing).map_err(StepFailure::world("record placed pose"))?;
        if on_robot(to) {
            world::relate("attached", id, to).map_err(StepFailure::world("record rack"))?;
        }
        log::info(&format!("placed {id} on {to}"));
        Ok(Report::new(format!("placed {id} on {to}")))
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let id = args.entity("object");
        let mut failed = Vec::new();
        if gripper::status().state == GripState::Holding {
            failed.push(ConditionFailure::new(
                "gripper empty",
                "the gripper still holds something".to_string(),
            ));
        }
        if let (Some(spot), Ok(object)) = (self.spot, world::get(id)) {
            let region = Region {
                center: object.pose,
                size: object.size + Vector::repeat(2.0 * PLACED_TOLERANCE),
            };
            let model = match object.attribute("model") {
                Some(Value::Text(m)) => Some(m.clone()),
                _ => None,
            };
            let seen = perception::detect(Some(&region)).unwrap_or_default();
            let here = seen.iter().any(|d| {
                (d.label.as_deref() == Some(id) || (d.label.is_some() && d.label == model))
                    && distance(&d.pose, &object.pose) <= PLACED_TOLERANCE
            });
            if !here {
                let t = spot.translation.vector;
                failed.push(ConditionFailure::new(
                    "object at the predicted place",
                    format!(
                        "`{id}` not sensed within {PLACED_TOLERANCE} m of ({:.3}, {:.3}, {:.3})",
                        t.x, t.y, t.z
                    ),
                ));
            }
        }
        if failed.is_empty() {
            Ok(())
        } else {
            Err(failed)
        }
    }
}

export_skill!(PlaceAt);
