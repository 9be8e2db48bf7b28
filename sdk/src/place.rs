//! Placing, after the published place skill: free places on a location,
//! the place procedure and its checks, for skills that put a held object down
//! (`place-at`, `place-on`, your own).
//!
//! A place is the pose of the object's bottom centre, turned as the object is to stand.
//! Going down is guarded until contact where the robot can; otherwise the object is let
//! go [`DROP`] above the surface. A blind arm (no planned motion) first moves over the
//! place in short steps, so that the load does not swing through what stands beside it;
//! coming from the robot's own deck, its one joint swing ends in front of the location
//! (outside its footprint), so that the arc stays clear of what is above the place.

use crate::arm::{self, Guard, StopReason};
use crate::blind;
use crate::gripper::{self, GripState};
use crate::math::{Isometry, Point, Pose, Vector, distance, shifted};
use crate::perception::{self, Region};
use crate::world::{self, Entity, Query, Value};
use crate::{Capability, ConditionFailure, PrimitiveError, StepFailure, base, contract, robot};

/// Resolution of the search for a free place along a fixture [m].
pub const SCAN_STEP: f64 = 0.002;
/// Room left between neighbours on a fixture, for the outer finger of a rim grasp [m]
/// (the same as the pick's finger clearance).
pub const FINGER_ROOM: f64 = crate::pick::FINGER_CLEARANCE;
/// Height of the pre-place pose: clear of the boxes beside the slot [m].
pub const LIFT: f64 = 0.18;
/// The object is let go this far above the surface without guarded motion [m].
pub const DROP: f64 = 0.01;
/// Retreat after letting go [m].
pub const RETREAT: f64 = 0.10;
/// Opening when letting go [m].
pub const RELEASE_OPENING: f64 = 0.05;
/// Slots stand this far in front of a fixture's centre line [m].
pub const FRONT_OFFSET: f64 = 0.08;
/// Step length of a blind arm's transfer over the place [m].
pub const BLIND_STEP: f64 = 0.05;
/// Largest wrist turn of one blind step [rad].
pub const BLIND_TURN: f64 = 0.5;
/// Lowest tool height of a blind arm's transfer to the place [m]: above what stands on
/// the work surfaces, as when carrying.
pub const TRANSFER_HEIGHT: f64 = 1.2;
/// Step in which a blind transfer's height comes down from [`TRANSFER_HEIGHT`] until
/// the arm reaches over both ends [m].
pub const HEIGHT_STEP: f64 = 0.02;
/// How much sooner than expected a guarded descent may meet the surface [m] (the
/// surface's height error); sooner, it met something else.
pub const DESCENT_TOLERANCE: f64 = 0.03;
/// How far from the slot the object may be sensed afterwards [m].
pub const PLACED_TOLERANCE: f64 = 0.05;

/// Extent of `object` along the world direction `axis` [m].
pub fn extent(object: &Entity, axis: &Vector) -> f64 {
    let r = object.pose.rotation.to_rotation_matrix();
    (0..3)
        .map(|k| (r.matrix().column(k).dot(axis)).abs() * object.size[k])
        .sum()
}

/// Whether `location` travels with the robot (`attached(location, robot)`).
pub fn on_robot(location: &str) -> bool {
    !world::relations(
        Some(contract::ATTACHED),
        Some(location),
        Some(&robot::info().id),
    )
    .is_empty()
}

/// The free place for `object` on `location`, along its longer horizontal axis: one of
/// `capacity` fixed places if the location states a capacity (the rack), else of the
/// positions with [`FINGER_ROOM`] beside the items already there the one farthest from
/// them (room for the fingers next time). On
/// fixtures [`FRONT_OFFSET`] in front of the centre line, on the robot's rack centred.
/// As the pose of the object's bottom centre, or why there is none.
pub fn free_slot(object: &Entity, location: &Entity) -> Result<Pose, String> {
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
    let offset = if on_robot(&location.id) {
        0.0
    } else {
        -FRONT_OFFSET
    };
    let others: Vec<Entity> = world::find(&Query::kind("item").at(&location.id))
        .map_err(|e| format!("{e}"))?
        .into_iter()
        .filter(|e| e.id != object.id && !world::holds(contract::HOLDING, &robot::info().id, &e.id))
        .collect();
    let at = |along: f64| {
        let p = location.pose * Point::from(axis_local * along + across_local * offset);
        Isometry::from_parts(p.coords.into(), object.pose.rotation)
    };
    // Where along the axis the others stand, and their extents.
    let taken: Vec<(f64, f64)> = others
        .iter()
        .map(|o| {
            let local = location.pose.inverse_transform_point(&o.position());
            (local.coords.dot(&axis_local), extent(o, &axis))
        })
        .collect();
    // The smallest gap to the items there (infinite when there are none).
    let room = |along: f64| {
        taken
            .iter()
            .map(|(c, e)| (c - along).abs() - (w + e) / 2.0)
            .fold(f64::INFINITY, f64::min)
    };
    match location.number(contract::CAPACITY) {
        // A stated capacity is a number of fixed places (a rack's slots; 0: none).
        Some(c) if c < 1.0 => Err(format!("`{}` takes no items (capacity 0)", location.id)),
        Some(c) => {
            let n = ((length / w).floor()).min(c) as usize;
            (0..n)
                .map(|k| -length / 2.0 + (k as f64 + 0.5) * length / n as f64)
                .find(|along| room(*along) >= -1e-3)
                .map(at)
                .ok_or_else(|| format!("all {n} places on `{}` are taken", location.id))
        }
        // Else, of the places with room for a finger beside their neighbours, the one
        // farthest from them (the first from the left end on ties).
        None => {
            let half = (length - w) / 2.0;
            if half < 0.0 {
                return Err(format!(
                    "`{}` ({w:.3} m) does not fit on `{}` ({length:.3} m)",
                    object.id, location.id
                ));
            }
            let steps = (2.0 * half / SCAN_STEP).floor() as usize;
            (0..=steps)
                .map(|k| -half + k as f64 * SCAN_STEP)
                .map(|along| (along, room(along)))
                .filter(|(_, r)| *r >= FINGER_ROOM)
                .fold(None, |best: Option<(f64, f64)>, (along, r)| {
                    match best {
                        Some((_, b)) if b >= r - 1e-9 => best,
                        _ => Some((along, r)),
                    }
                })
                .map(|(along, _)| at(along))
                .ok_or_else(|| {
                    format!(
                        "`{}` is full: no room for `{}` ({w:.3} m) with {FINGER_ROOM} m beside its {} items",
                        location.id,
                        object.id,
                        others.len()
                    )
                })
        }
    }
}

/// The tool pose that puts the held `object` with its bottom centre at `spot`'s
/// position, turned to `spot`'s orientation, `lift` above it.
pub fn tool_for(object: &Entity, spot: &Pose, lift: f64) -> Pose {
    let tool = arm::current_pose();
    let offset = tool.inverse() * object.pose;
    let centre = spot.translation.vector + Vector::z() * (object.size.z / 2.0 + lift);
    Isometry::from_parts(centre.into(), spot.rotation) * offset.inverse()
}

/// How far outside a location's footprint a blind arm's swing from the robot's deck
/// ends [m] (with the held load's own extent it measured worse: the arm rarely reaches
/// that far back).
pub const STAGING_MARGIN: f64 = 0.08;

/// A reachable tool pose at `over`'s height and orientation, pulled back from `over`
/// towards the robot's base until it is [`STAGING_MARGIN`] outside `location`'s
/// footprint — or, where the arm does not reach that far back, the
/// reachable pose farthest outside it; `None` when no reachable pose within 1 m is
/// outside the footprint at all.
fn staging(over: &Pose, location: &Entity) -> Option<Pose> {
    let base = base::current_pose().translation.vector;
    let p = over.translation.vector;
    let towards = Vector::new(base.x - p.x, base.y - p.y, 0.0).try_normalize(1e-9)?;
    // How far outside the footprint a point is (negative inside) [m].
    let clearance = |q: &Vector| {
        let l = location.pose.inverse_transform_point(&(*q).into());
        (l.x.abs() - location.size.x / 2.0).max(l.y.abs() - location.size.y / 2.0)
    };
    let mut best: Option<(f64, Pose)> = None;
    for k in 0..=50 {
        let q = p + towards * (k as f64 * 0.02);
        let c = clearance(&q);
        if c <= 0.0 {
            continue;
        }
        let pose = Isometry::from_parts(q.into(), over.rotation);
        if arm::can_reach(&pose) != Ok(true) {
            continue;
        }
        if c >= STAGING_MARGIN {
            return Some(pose);
        }
        if best.as_ref().is_none_or(|(b, _)| c > *b) {
            best = Some((c, pose));
        }
    }
    best.map(|(_, pose)| pose)
}

/// The "object in gripper" condition for `id`.
pub fn held(id: &str) -> Option<ConditionFailure> {
    let robot = robot::info();
    if !world::holds(contract::HOLDING, &robot.id, id) {
        Some(ConditionFailure::new(
            "object in gripper",
            format!("the world model has no holding({}, {id})", robot.id),
        ))
    } else if !gripper::is_holding() {
        Some(ConditionFailure::new(
            "object in gripper",
            "the gripper holds nothing".to_string(),
        ))
    } else {
        None
    }
}

/// The "place within reach" condition for putting `object` at `spot`: the pre-place and
/// the release pose, as the object is held or else turned half around its vertical axis
/// (the same footprint, another wrist pose). The spot the arm reaches, or why none.
pub fn reachable(object: &Entity, spot: &Pose, location: &str) -> Result<Pose, ConditionFailure> {
    let half_turn =
        nalgebra::UnitQuaternion::from_axis_angle(&Vector::z_axis(), std::f64::consts::PI);
    let mut error = None;
    for s in [
        *spot,
        Isometry::from_parts(spot.translation, half_turn * spot.rotation),
    ] {
        let (pre, low) = (tool_for(object, &s, LIFT), tool_for(object, &s, DROP));
        match (arm::can_reach(&pre), arm::can_reach(&low)) {
            (Ok(true), Ok(true)) => return Ok(s),
            (Err(e), _) | (_, Err(e)) => error = Some(e.to_string()),
            _ => {}
        }
    }
    Err(ConditionFailure::new(
        "place within reach",
        error.unwrap_or_else(|| format!("the place on `{location}` is out of the arm's reach")),
    ))
}

/// Runs `motions` of a skill that moves the held `id` and records the object's pose
/// only when it is done: if they fail on the way (a blind motion stopped by a
/// collision), the model's pose of the object, while the gripper still holds it, is
/// moved with the tool before the failure is returned — so that the model stays in step
/// with the gripper and the next skill plans from where the object really is.
pub fn keeping_held_pose<T>(
    id: &str,
    motions: impl FnOnce() -> Result<T, StepFailure>,
) -> Result<T, StepFailure> {
    let start = arm::current_pose();
    let result = motions();
    if result.is_err()
        && gripper::is_holding()
        && world::holds(contract::HOLDING, &robot::info().id, id)
        && let Ok(object) = world::get(id)
    {
        let moved = arm::current_pose() * start.inverse();
        world::set_pose(id, &(moved * object.pose))
            .map_err(StepFailure::world("record held pose"))?;
    }
    result
}

/// Puts the held `id` down at `spot` on location `to`: pre-place, down (guarded where
/// the robot can), open, away; records the release, the placed pose, and
/// `attached(object, to)` when `to` travels with the robot. A failure on the way leaves
/// the model's pose of the still-held object in step with the tool
/// ([`keeping_held_pose`]).
pub fn place(id: &str, spot: &Pose, to: &str) -> Result<(), StepFailure> {
    keeping_held_pose(id, || place_moves(id, spot, to))
}

fn place_moves(id: &str, spot: &Pose, to: &str) -> Result<(), StepFailure> {
    let robot = robot::info();
    let spot = *spot;
    let object = world::get(id).map_err(StepFailure::world("read world model"))?;
    let pre = tool_for(&object, &spot, LIFT);
    let low = tool_for(&object, &spot, DROP);
    if !robot::has(Capability::PlannedMotion) {
        // A blind arm does not plan around what stands beside it. Rise straight up
        // first, clear of the boxes beside the object's old place.
        let start = arm::current_pose();
        let at = |h: f64| {
            (
                shifted(&start, Vector::z() * (h - start.translation.z)),
                shifted(&pre, Vector::z() * (h - pre.translation.z)),
            )
        };
        // Onto a fixture the load travels at the pre-place height: an arm reaching in
        // low keeps its elbow under what is above the place (a shelf's upper board).
        // Back onto the robot's own deck it swings over the arm's mount, as high as the
        // arm reaches over both ends, up to the carry height.
        let height = if on_robot(to) {
            blind::transfer_height(&start, &pre)
        } else {
            pre.translation.z
        };
        let mut from = at(height).0;
        if (height - start.translation.z).abs() > 1e-3 {
            blind::move_to(&from, "to the transfer height")?;
        }
        // Whether the load starts over the robot's own footprint (its deck or rack).
        let over_robot = world::get(&robot.id).is_ok_and(|r| {
            let local =
                base::current_pose().inverse_transform_point(&from.translation.vector.into());
            local.x.abs() <= r.size.x / 2.0 && local.y.abs() <= r.size.y / 2.0
        });
        if !on_robot(to) {
            // Onto a fixture. Coming from the robot's own deck, swing over the place in one
            // joint motion: the straight line over the arm's mount passes where the arm
            // has to change its configuration.
            let over = at(height).1;
            if over_robot {
                // The joint swing ends in front of the location, outside its footprint,
                // so that its arc stays clear of what is above the place (a shelf's upper
                // board); the short steps below then carry the load in under it.
                let staging = world::get(to)
                    .ok()
                    .and_then(|l| staging(&over, &l))
                    .unwrap_or(over);
                blind::move_to(&staging, "swing over the place")?;
                from = staging;
            }
            // Carry the load across at that height in short steps, turning the wrist on
            // the way, close to the straight line, so that it does not swing through what
            // stands beside the place. Where the wrist meets its limit turning the short
            // way, the arm refuses the step before it moves; the rest of the turn then
            // goes the other way round.
            let across = StepFailure::at("move over the place");
            match blind::carry(&from, &over, false) {
                Ok(()) => {}
                Err(PrimitiveError::Unreachable(_)) => {
                    blind::carry(&arm::current_pose(), &over, true).map_err(across)?
                }
                Err(e) => return Err(across(e)),
            }
        } else if (height - pre.translation.z).abs() > 1e-3
            && arm::can_reach(&at(height).1) == Ok(true)
        {
            // Onto the robot's own rack the arm swings back over the deck in one joint
            // motion, for the same reason, at the transfer height — over what it leaves,
            // not down across its edge — and then comes straight down.
            blind::move_to(&at(height).1, "swing over the rack")?;
        }
    }
    blind::move_to(&pre, "move to pre-place")?;
    if robot::has(Capability::GuardedMotion) {
        let r = arm::move_guarded(&-Vector::z(), &Guard::contact_within(LIFT + 0.03))
            .map_err(StepFailure::at("guarded descent"))?;
        match &r.stopped_by {
            StopReason::Contact(with) if LIFT - r.travelled > DESCENT_TOLERANCE => {
                return Err(StepFailure::new(
                    "guarded descent",
                    format!(
                        "contact with {with} after {:.3} m, {:.3} m above the place",
                        r.travelled,
                        LIFT - r.travelled
                    ),
                ));
            }
            StopReason::Contact(_) => {}
            _ => {
                return Err(StepFailure::new(
                    "guarded descent",
                    format!("no contact within {:.2} m", LIFT + 0.03),
                ));
            }
        }
    } else {
        arm::move_to(&low).map_err(StepFailure::at("descend"))?;
    }
    let released = arm::current_pose();
    gripper::open(RELEASE_OPENING.min(robot.gripper_max_width))
        .map_err(StepFailure::at("open gripper"))?;
    // Let go: the object now stands on the surface at the place, whatever happens next.
    let standing = Isometry::from_parts(
        (spot.translation.vector + Vector::z() * (object.size.z / 2.0)).into(),
        spot.rotation,
    );
    world::unrelate(contract::HOLDING, &robot.id, id)
        .map_err(StepFailure::world("record release"))?;
    world::set_pose(id, &standing).map_err(StepFailure::world("record placed pose"))?;
    if on_robot(to) {
        world::relate(contract::ATTACHED, id, to).map_err(StepFailure::world("record rack"))?;
    }
    let away = shifted(&released, Vector::z() * RETREAT);
    blind::move_to(&away, "move away")?;
    Ok(())
}

/// The place's postconditions: the gripper is empty and `id` is sensed within
/// [`PLACED_TOLERANCE`] of `spot`.
pub fn verify(id: &str, spot: &Pose) -> Vec<ConditionFailure> {
    let mut failed = Vec::new();
    if gripper::status().state == GripState::Holding {
        failed.push(ConditionFailure::new(
            "gripper empty",
            "the gripper still holds something".to_string(),
        ));
    }
    if let Ok(object) = world::get(id) {
        let region = Region {
            center: object.pose,
            size: object.size + Vector::repeat(2.0 * PLACED_TOLERANCE),
        };
        let model = match object.attribute(contract::MODEL) {
            Some(Value::Text(m)) => Some(m.clone()),
            _ => None,
        };
        let seen = match perception::detect(Some(&region)) {
            Ok(seen) => seen,
            Err(e) => {
                failed.push(ConditionFailure::new(
                    "object at the predicted place",
                    format!("cannot look: {e}"),
                ));
                return failed;
            }
        };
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
    failed
}

/// The place at (`x`, `y`) on `location`, measured from its front-left corner (x along
/// its width, y along its depth; the front is its −y side), as the pose of `object`'s
/// bottom centre — or why it is not free: off the surface, or overlapping an item there.
pub fn spot_at(object: &Entity, location: &Entity, x: f64, y: f64) -> Result<Pose, String> {
    let (ax, ay) = (
        location.pose.rotation * Vector::x(),
        location.pose.rotation * Vector::y(),
    );
    let (wx, wy) = (extent(object, &ax), extent(object, &ay));
    let local = Vector::new(x - location.size.x / 2.0, y - location.size.y / 2.0, 0.0);
    let (hx, hy) = (location.size.x / 2.0, location.size.y / 2.0);
    if local.x.abs() + wx / 2.0 > hx + 1e-6 || local.y.abs() + wy / 2.0 > hy + 1e-6 {
        return Err(format!(
            "`{}` ({wx:.3} × {wy:.3} m) at ({x:.3}, {y:.3}) does not fit on `{}` ({:.3} × {:.3} m)",
            object.id, location.id, location.size.x, location.size.y
        ));
    }
    let spot = location.pose * Point::from(local);
    let robot = robot::info().id;
    let others = world::find(&Query::kind("item").at(&location.id)).map_err(|e| format!("{e}"))?;
    for o in others
        .iter()
        .filter(|o| o.id != object.id && !world::holds(contract::HOLDING, &robot, &o.id))
    {
        let d = o.position() - spot;
        let gap_x = d.dot(&ax).abs() - (wx + extent(o, &ax)) / 2.0;
        let gap_y = d.dot(&ay).abs() - (wy + extent(o, &ay)) / 2.0;
        if gap_x < -1e-3 && gap_y < -1e-3 {
            return Err(format!(
                "the place at ({x:.3}, {y:.3}) on `{}` is taken by `{}`",
                location.id, o.id
            ));
        }
    }
    Ok(Isometry::from_parts(
        spot.coords.into(),
        object.pose.rotation,
    ))
}

/// The place skills' preconditions: `id` is held, `id` and `to` are known, `choose`
/// finds a free place for it on `to`, and the arm reaches it. The place (possibly turned
/// half around, see [`reachable`]) when they all hold, else every failure.
pub fn preconditions(
    id: &str,
    to: &str,
    choose: impl FnOnce(&Entity, &Entity) -> Result<Pose, String>,
) -> Result<Pose, Vec<ConditionFailure>> {
    let mut failed: Vec<ConditionFailure> = held(id).into_iter().collect();
    let mut place = None;
    match (world::get(id), world::get(to)) {
        (Ok(object), Ok(location)) => match choose(&object, &location) {
            Ok(spot) => match reachable(&object, &spot, to) {
                Ok(spot) => place = Some(spot),
                Err(f) => failed.push(f),
            },
            Err(why) => failed.push(ConditionFailure::new("place spot free", why)),
        },
        (Err(e), _) | (_, Err(e)) => failed.push(ConditionFailure::new(
            "object and location known",
            format!("{e}"),
        )),
    }
    match place {
        Some(p) if failed.is_empty() => Ok(p),
        _ => Err(failed),
    }
}
