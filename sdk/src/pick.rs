//! Picking, after the published pick skill: grasp choice, the pick
//! procedure and its checks, for skills that pick (`pick-up`, `pick-from`, your own).
//!
//! Grasps: across the object's narrow side, top-down, when that fits the gripper;
//! otherwise, for an open box (attribute `wall`), by the top rim of a wall — the one
//! facing the robot first, then the others by distance — where the outer finger has room.
//! Re-detection matches the object's id where the robot reads codes, else the nearest
//! detection of the object's model.

use crate::arm::{self, Guard, StopReason};
use crate::blind;
use crate::gripper::{self, GripState};
use crate::math::{Isometry, Point, Pose, Vector, distance, shifted, top_down, yaw};
use crate::perception::{self, Detection, Region, Visibility};
use crate::world::{self, Entity, Query, Value, WorldError};
use crate::{Capability, ConditionFailure, StepFailure, base, contract, log, robot};

/// Height of the pre-grasp pose above the grasp [m].
pub const CLEARANCE: f64 = 0.10;
/// Extra opening beyond the width taken [m].
pub const OPEN_MARGIN: f64 = 0.03;
/// How far below its top the fingers take an object across [m].
pub const GRASP_DEPTH: f64 = 0.03;
/// How far below the rim's top the fingers take a wall [m].
pub const RIM_DEPTH: f64 = 0.02;
/// Opening for a rim grasp [m].
pub const RIM_OPENING: f64 = 0.05;
/// Free space an outer finger needs beside a wall [m].
pub const FINGER_CLEARANCE: f64 = 0.04;
/// Lift after a rim grasp, clear of the boxes beside it [m].
pub const RIM_LIFT: f64 = 0.18;
/// Grip force [N]. Two pads with friction 0.5 hold 4 kg with it: any full KLT 3147 or
/// 4147; the host clamps it to the gripper's range.
pub const GRIP_FORCE: f64 = 40.0;
/// Largest accepted difference between grasp width and expected width [m].
pub const WIDTH_TOLERANCE: f64 = 0.01;
/// How far from its modelled pose re-detection still accepts the object [m]: sensor
/// noise plus the robot's localisation error.
pub const REDETECT_RADIUS: f64 = 0.08;

/// Detections tried before an object counts as not where the model has it.
pub const REDETECT_LOOKS: usize = 3;

/// A way to take the object.
pub struct Grasp {
    /// Tool pose at the grasp.
    pub pose: Pose,
    /// Finger opening before closing [m].
    pub opening: f64,
    /// Width the fingers should close to [m].
    pub width: f64,
    /// How far to lift afterwards [m].
    pub lift: f64,
    /// `across` or `rim`, for the log.
    pub kind: &'static str,
}

/// The grasps for `object` with a gripper opening to `max_width`, seen from `robot`,
/// best first: across the narrow side if it fits; else, for an open box, the rim of the
/// wall facing the robot, then of the long walls (nearer first) — each only if the
/// outer finger has room beside it.
pub fn grasps(object: &Entity, max_width: f64, robot: &Pose) -> Result<Vec<Grasp>, String> {
    let (width, turn) = if object.size.y <= object.size.x {
        (object.size.y, 0.0)
    } else {
        (object.size.x, std::f64::consts::FRAC_PI_2)
    };
    if width + OPEN_MARGIN <= max_width {
        let mut p = object.position();
        p.z += object.size.z / 2.0 - GRASP_DEPTH.min(object.size.z / 2.0);
        let pose = Isometry::from_parts(p.coords.into(), top_down(yaw(&object.pose) + turn));
        return Ok(vec![Grasp {
            pose,
            opening: (width + OPEN_MARGIN).min(max_width),
            width,
            lift: CLEARANCE,
            kind: "across",
        }]);
    }
    let Some(Value::Number(wall)) = object.attribute("wall") else {
        return Err(format!(
            "`{}` is {width:.3} m wide; the gripper opens to {max_width:.3} m",
            object.id
        ));
    };
    if wall + OPEN_MARGIN > max_width {
        return Err(format!(
            "`{}`'s wall is {wall:.3} m thick; the gripper opens to {max_width:.3} m",
            object.id
        ));
    }
    let toward = robot.translation.vector - object.pose.translation.vector;
    let neighbours =
        world::find(&Query::kind("item").near(object.position(), 0.6)).unwrap_or_default();
    // Candidate walls as (axis in the object frame, half extent along it, outward sign).
    let mut walls: Vec<(Vector, f64, f64)> = Vec::new();
    for (axis, half) in [
        (Vector::x(), object.size.x / 2.0),
        (Vector::y(), object.size.y / 2.0),
    ] {
        let out = object.pose.rotation * axis;
        let sign = if out.dot(&toward) >= 0.0 { 1.0 } else { -1.0 };
        walls.push((axis, half, sign));
        walls.push((axis, half, -sign));
    }
    // Facing the robot first, then by how far the wall's outside is from the robot.
    walls.sort_by(|a, b| {
        let d = |w: &(Vector, f64, f64)| {
            (object.pose * Point::from(w.0 * w.2 * w.1) - Point::from(robot.translation.vector))
                .xy()
                .norm()
        };
        d(a).total_cmp(&d(b))
    });
    let clear = |axis: &Vector, half: f64, sign: f64| {
        let outer = object.pose * Point::from(axis * sign * (half + RIM_OPENING / 2.0));
        neighbours.iter().filter(|o| o.id != object.id).all(|o| {
            let l = o.pose.inverse_transform_point(&outer);
            l.x.abs() > o.size.x / 2.0 + FINGER_CLEARANCE
                || l.y.abs() > o.size.y / 2.0 + FINGER_CLEARANCE
        })
    };
    let out: Vec<Grasp> = walls
        .into_iter()
        .filter(|(axis, half, sign)| clear(axis, *half, *sign))
        .map(|(axis, half, sign)| {
            let rim = object.pose
                * Point::from(
                    axis * sign * (half - wall / 2.0)
                        + Vector::z() * (object.size.z / 2.0 - RIM_DEPTH),
                );
            let n = object.pose.rotation * axis * sign;
            let pose = Isometry::from_parts(
                rim.coords.into(),
                top_down(n.y.atan2(n.x) - std::f64::consts::FRAC_PI_2),
            );
            Grasp {
                pose,
                opening: RIM_OPENING.min(max_width),
                width: *wall,
                lift: RIM_LIFT,
                kind: "rim",
            }
        })
        .collect();
    if out.is_empty() {
        return Err(format!(
            "every wall of `{}` has items right beside it",
            object.id
        ));
    }
    Ok(out)
}

/// The first grasp whose pre-grasp and grasp poses the arm reaches.
pub fn reachable(candidates: Vec<Grasp>) -> Result<Grasp, String> {
    let mut last = String::from("no grasp");
    for g in candidates {
        let pre = shifted(&g.pose, Vector::z() * CLEARANCE);
        match (arm::can_reach(&g.pose), arm::can_reach(&pre)) {
            (Ok(true), Ok(true)) => return Ok(g),
            (Err(e), _) | (_, Err(e)) => last = e.to_string(),
            _ => {
                last =
                    "the grasp poses are out of the arm's reach from where the robot stands".into()
            }
        }
    }
    Err(last)
}

/// The detection that is `object`: by id where the robot reads codes, else the nearest
/// detection of its model within [`REDETECT_RADIUS`].
pub fn find<'d>(seen: &'d [Detection], object: &Entity) -> Option<&'d Detection> {
    if robot::has(Capability::CodeDetection) {
        return seen
            .iter()
            .find(|d| d.label.as_deref() == Some(object.id.as_str()));
    }
    let model = match object.attribute(contract::MODEL) {
        Some(Value::Text(m)) => Some(m.as_str()),
        _ => None,
    };
    seen.iter()
        .filter(|d| {
            d.label.as_deref() == Some(object.id.as_str())
                || (d.label.is_some() && d.label.as_deref() == model)
                || (d.label.is_none() && d.kind == object.kind)
        })
        .filter(|d| distance(&d.pose, &object.pose) <= REDETECT_RADIUS)
        .min_by(|a, b| distance(&a.pose, &object.pose).total_cmp(&distance(&b.pose, &object.pose)))
}

/// "`id` is not in the world model", or the error.
pub fn missing(e: WorldError) -> String {
    match e {
        WorldError::NotFound(id) => format!("`{id}` is not in the world model"),
        other => other.to_string(),
    }
}

/// The "gripper empty" condition: nothing held in the world model, nothing in the
/// fingers.
pub fn gripper_empty() -> Option<ConditionFailure> {
    let robot = robot::info();
    let held = world::relations(Some(contract::HOLDING), Some(&robot.id), None);
    if let Some(h) = held.first() {
        Some(ConditionFailure::new(
            "gripper empty",
            format!("the robot is holding `{}`", h.object),
        ))
    } else if gripper::is_holding() {
        let w = gripper::status().width;
        Some(ConditionFailure::new(
            "gripper empty",
            format!("the gripper is holding something {w:.3} m wide"),
        ))
    } else {
        None
    }
}

/// The "object fits the gripper" and "object within reach" conditions for `object`
/// from where the robot stands.
pub fn graspable(object: &Entity) -> Option<ConditionFailure> {
    let robot = robot::info();
    match grasps(object, robot.gripper_max_width, &base::current_pose()) {
        Err(why) => Some(ConditionFailure::new("object fits the gripper", why)),
        Ok(candidates) => reachable(candidates).err().map(|why| {
            ConditionFailure::new("object within reach", format!("`{}`: {why}", object.id))
        }),
    }
}

/// What a pick did, for [`verify`].
#[derive(Debug, Clone)]
pub struct Picked {
    /// The object.
    pub id: String,
    /// Its sensed pose before the grasp.
    pub old_pose: Pose,
    /// Its size.
    pub old_size: Vector,
    /// Width the grasp should hold [m].
    pub grip_width: f64,
    /// Width the gripper closed to [m].
    pub width: f64,
    /// `across` or `rim`.
    pub grasp: &'static str,
}

/// The last straight stretch into `target`, from `clearance` above it (where the arm
/// must be): a guarded move down that fails on a contact more than
/// [`WIDTH_TOLERANCE`] short of the target where the robot has guarded motion, a plain
/// (planned or blind, as the robot moves) motion to `target` otherwise.
pub fn approach(target: &Pose, clearance: f64) -> Result<(), StepFailure> {
    if !robot::has(Capability::GuardedMotion) {
        arm::move_to(target).map_err(StepFailure::at("approach grasp"))?;
        return Ok(());
    }
    let r = arm::move_guarded(&-Vector::z(), &Guard::contact_within(clearance))
        .map_err(StepFailure::at("guarded approach"))?;
    if let StopReason::Contact(with) = &r.stopped_by
        && clearance - r.travelled > WIDTH_TOLERANCE
    {
        return Err(StepFailure::new(
            "guarded approach",
            format!(
                "contact with {with} after {:.3} m, {:.3} m short of the grasp",
                r.travelled,
                clearance - r.travelled
            ),
        ));
    }
    Ok(())
}

/// Picks `modelled` (an entity of the world model): re-detect it near its modelled
/// pose and update the model, choose a grasp, open, move to the pre-grasp pose (planned
/// where the robot can), approach the grasp (guarded where the robot can), close and
/// check the width, lift; record `holding(robot, object)` and the held pose.
pub fn pick(modelled: Entity) -> Result<Picked, StepFailure> {
    let id = modelled.id.clone();
    let id = id.as_str();
    let robot = robot::info();
    // 1. Re-detect the object near its modelled pose and update the model.
    let region = Region {
        center: modelled.pose,
        size: modelled.size + Vector::repeat(2.0 * REDETECT_RADIUS),
    };
    // Detectors miss things now and then: look again before concluding it is gone.
    // Only a look that covered the modelled place says anything about it.
    let probe = [modelled.pose.translation.vector];
    let (mut found, mut covered) = (None, 0);
    for _ in 0..REDETECT_LOOKS {
        let look = perception::observe(Some(&region), &probe)
            .map_err(StepFailure::at("re-detect object"))?;
        if let Some(f) = find(&look.detections, &modelled) {
            found = Some(f.clone());
            break;
        }
        if look.probes.first() == Some(&Visibility::Visible) {
            covered += 1;
        }
    }
    let Some(found) = found else {
        if covered < REDETECT_LOOKS {
            // Not in view (out of range, outside the field of view or hidden): nothing
            // is known about it, so the model keeps it.
            return Err(StepFailure::new(
                "re-detect object",
                format!(
                    "`{id}` not seen: its modelled place was in view in {covered} of {REDETECT_LOOKS} looks, so it stays in the world model"
                ),
            ));
        }
        // Sensed: it is not where the model has it. The model forgets it, so that a
        // planner does not send the robot for it again.
        let forgotten = world::remove(id).is_ok();
        return Err(StepFailure::new(
            "re-detect object",
            format!(
                "`{id}` not seen within {REDETECT_RADIUS} m of its modelled pose in {REDETECT_LOOKS} looks that covered it{}",
                if forgotten {
                    "; removed from the world model"
                } else {
                    ""
                }
            ),
        ));
    };
    let object = Entity {
        pose: found.pose,
        ..modelled
    };
    world::set_pose(id, &object.pose).map_err(StepFailure::world("update object pose"))?;

    // 2. Choose the grasp and open the gripper for it.
    let grasp = grasps(&object, robot.gripper_max_width, &base::current_pose())
        .and_then(reachable)
        .map_err(|e| StepFailure::new("choose grasp", e))?;
    gripper::open(grasp.opening).map_err(StepFailure::at("open gripper"))?;

    // 3. Motion to pre-grasp (planned where the robot can).
    let pre = shifted(&grasp.pose, Vector::z() * CLEARANCE);
    // A motion a blind arm's controller refuses (it would sweep through a fixture) goes
    // round.
    blind::move_to(&pre, "move to pre-grasp")?;

    // 4. Straight approach into the grasp: guarded where the robot has it.
    approach(&grasp.pose, CLEARANCE)?;

    // 5. Close and check the grasp width.
    let status = gripper::close(GRIP_FORCE).map_err(StepFailure::at("close gripper"))?;
    if status.state != GripState::Holding {
        return Err(StepFailure::new(
            "close gripper",
            format!("closed on nothing (width {:.3} m)", status.width),
        ));
    }
    if (status.width - grasp.width).abs() > WIDTH_TOLERANCE {
        // Not what was meant to be taken: let go rather than carry it off.
        let _ = gripper::open(grasp.opening);
        return Err(StepFailure::new(
            "close gripper",
            format!(
                "grasp width {:.3} m does not match the expected {:.3} m ({} grasp); opened again",
                status.width, grasp.width, grasp.kind
            ),
        ));
    }
    let grasp_tool = arm::current_pose();
    // Held from here on, whatever happens next: out of the rack if it was in it.
    for r in world::relations(Some(contract::ATTACHED), Some(id), None) {
        world::unrelate(contract::ATTACHED, id, &r.object)
            .map_err(StepFailure::world("record grasp"))?;
    }
    world::relate(contract::HOLDING, &robot.id, id).map_err(StepFailure::world("record grasp"))?;

    // 6. Lift away from the surface; the object travels with the tool.
    let lift = shifted(&grasp_tool, Vector::z() * grasp.lift);
    blind::move_to(&lift, "lift")?;
    let held_pose = arm::current_pose() * (grasp_tool.inverse() * object.pose);
    world::set_pose(id, &held_pose).map_err(StepFailure::world("record held pose"))?;
    log::info(&format!(
        "picked {id} ({} grasp), grasp width {:.3} m",
        grasp.kind, status.width
    ));
    Ok(Picked {
        id: id.to_string(),
        old_pose: object.pose,
        old_size: object.size,
        grip_width: grasp.width,
        width: status.width,
        grasp: grasp.kind,
    })
}

/// The pick's postconditions: the gripper holds something as wide as the grasp, the
/// object is no longer sensed at its old place, `holding(robot, object)` is recorded.
pub fn verify(picked: &Picked) -> Vec<ConditionFailure> {
    let id = picked.id.as_str();
    let mut failed = Vec::new();
    let status = gripper::status();
    if status.state != GripState::Holding {
        failed.push(ConditionFailure::new(
            "object in gripper",
            match status.state {
                GripState::Open => "the gripper is open".to_string(),
                _ => "the gripper closed on nothing".to_string(),
            },
        ));
    } else if (status.width - picked.grip_width).abs() > WIDTH_TOLERANCE {
        failed.push(ConditionFailure::new(
            "object in gripper",
            format!(
                "gripper width {:.3} m, expected {:.3} m",
                status.width, picked.grip_width
            ),
        ));
    }
    let old = picked.old_pose;
    let region = Region {
        center: old,
        size: picked.old_size,
    };
    let at_old = world::get(id).map(|mut e| {
        e.pose = old;
        e
    });
    match (perception::detect(Some(&region)), at_old) {
        (Ok(seen), Ok(e))
            if seen.iter().any(|d| d.label.as_deref() == Some(id))
                || find(&seen, &e).is_some_and(|d| distance(&d.pose, &old) < 0.02) =>
        {
            failed.push(ConditionFailure::new(
                "object no longer at its old place",
                format!("`{id}` is still seen there"),
            ));
        }
        (Err(e), _) => failed.push(ConditionFailure::new(
            "object no longer at its old place",
            e.to_string(),
        )),
        _ => {}
    }
    if !world::holds(contract::HOLDING, &robot::info().id, id) {
        failed.push(ConditionFailure::new(
            "holding recorded",
            format!("no holding(robot, {id}) in the world model"),
        ));
    }
    failed
}
