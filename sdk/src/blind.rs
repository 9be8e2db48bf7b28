//! Motions of a blind arm — one without the `planned-motion` capability: it goes where
//! it is told, close to the straight line or by a joint motion, without planning round
//! what stands in the way. Its controller refuses, before it moves, a motion that would
//! sweep the arm through a fixture of its map (`unreachable`), and stops at a contact
//! with anything else (`collision`). A refused motion is not the end: the skill goes
//! round — over the top (straight up to the transfer height, across at that height,
//! straight down) or, back over the robot's own deck first, by either side of it.

use crate::arm;
use crate::math::{Isometry, Pose, Vector};
use crate::place::{BLIND_STEP, BLIND_TURN, HEIGHT_STEP, TRANSFER_HEIGHT};
use crate::{Capability, PrimitiveError, StepFailure, robot, world};

/// Carries the tool (and what it holds) from `from` to `to` in steps of at most
/// [`BLIND_STEP`] and [`BLIND_TURN`], close to the straight line, turning it the short
/// way round or, with `long_way`, the other way.
pub fn carry(from: &Pose, to: &Pose, long_way: bool) -> Result<(), PrimitiveError> {
    let span = (to.translation.vector - from.translation.vector).norm();
    let turn = from.rotation.inverse() * to.rotation;
    let (axis, angle) = turn.axis_angle().unwrap_or((Vector::z_axis(), 0.0));
    let angle = if long_way && angle > 1e-6 {
        angle - 2.0 * std::f64::consts::PI
    } else {
        angle
    };
    let steps = ((span / BLIND_STEP).max(angle.abs() / BLIND_TURN))
        .ceil()
        .max(1.0) as usize;
    for k in 1..=steps {
        let s = k as f64 / steps as f64;
        let via = Isometry::from_parts(
            from.translation
                .vector
                .lerp(&to.translation.vector, s)
                .into(),
            from.rotation * nalgebra::UnitQuaternion::from_axis_angle(&axis, angle * s),
        );
        arm::move_to(&via)?;
    }
    Ok(())
}

/// Moves the tool to `target`, failing as `step`. A blind arm's controller refuses a
/// motion that would sweep the arm through a fixture of its map (`unreachable`, before
/// it moves); where the arm reaches `target` all the same, this goes round by the
/// [`detours`] instead, one after the other from where the arm then stands, and the
/// failure names every try.
pub fn move_to(target: &Pose, step: &str) -> Result<(), StepFailure> {
    let first = match arm::move_to(target) {
        Ok(_) => return Ok(()),
        Err(e @ PrimitiveError::Unreachable(_))
            if !robot::has(Capability::PlannedMotion) && arm::can_reach(target) == Ok(true) =>
        {
            e
        }
        Err(e) => return Err(StepFailure::at(step)(e)),
    };
    let mut tries = vec![first.to_string()];
    let mut last = first;
    for (name, route) in detours(target) {
        match follow(&route, target) {
            Ok(()) => {
                crate::log::info(&format!("{step}: {}; {name} instead", tries.join("; ")));
                return Ok(());
            }
            Err(e) => {
                tries.push(format!("{name}: {e}"));
                last = e;
            }
        }
    }
    Err(StepFailure::new(step, tries.join("; ")).caused_by(last))
}

/// The height to carry the tool across from `start` to `target` at: the highest up to
/// [`TRANSFER_HEIGHT`] (or the higher end, if that is higher) at which the arm reaches
/// over both ends.
pub fn transfer_height(start: &Pose, target: &Pose) -> f64 {
    let low = start.translation.z.max(target.translation.z);
    let top = low.max(TRANSFER_HEIGHT);
    (0..=((top - low) / HEIGHT_STEP).ceil() as usize)
        .map(|k| (top - k as f64 * HEIGHT_STEP).max(low))
        .find(|h| arm::reaches_all(&[at_height(start, *h), at_height(target, *h)]))
        .unwrap_or(low)
}

fn at_height(pose: &Pose, h: f64) -> Pose {
    let mut p = *pose;
    p.translation.z = h;
    p
}

/// The ways round to `target` from where the tool is, as waypoints: over the top
/// (straight up to the detour height, across, down), and by either side of the robot
/// (first back over the robot's own deck, then up beside it, across, down) — the way a
/// programmer of a blind arm teaches via points that keep its swings clear of the
/// cell. The last waypoint of each is the pose over `target` at the detour height; the
/// descent to `target` follows.
pub fn detours(target: &Pose) -> Vec<(&'static str, Vec<Pose>)> {
    let start = arm::current_pose();
    let h = transfer_height(&start, target);
    let over = at_height(target, h);
    let mut ways = vec![("going round over the top", vec![at_height(&start, h), over])];
    let base = crate::base::current_pose();
    let half = world::get(&robot::info().id)
        .map(|r| r.size / 2.0)
        .unwrap_or_else(|_| Vector::new(0.3, 0.3, 0.0));
    let local = base.inverse_transform_point(&start.translation.vector.into());
    // Back over the deck's edge at the height the tool is at.
    let back = base
        * nalgebra::Point3::new(
            local.x.clamp(-half.x, half.x),
            local.y.clamp(-half.y, half.y),
            start.translation.z - base.translation.z,
        );
    for (name, side) in [
        ("going round by the robot's left", 1.0),
        ("going round by the robot's right", -1.0),
    ] {
        let beside = base * nalgebra::Point3::new(0.0, side * half.y, h - base.translation.z);
        ways.push((
            name,
            vec![
                Isometry::from_parts(back.coords.into(), start.rotation),
                Isometry::from_parts(beside.coords.into(), target.rotation),
                over,
            ],
        ));
    }
    ways
}

/// Goes through `route` (one motion to each waypoint) and comes down to `target` in
/// short steps.
fn follow(route: &[Pose], target: &Pose) -> Result<(), PrimitiveError> {
    for via in route {
        let here = arm::current_pose();
        if (via.translation.vector - here.translation.vector).norm() < 1e-3
            && here.rotation.angle_to(&via.rotation) < 1e-3
        {
            continue;
        }
        arm::move_to(via)?;
    }
    carry(&arm::current_pose(), target, false)
}
