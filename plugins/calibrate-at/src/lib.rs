//! Skill `calibrate-at ‹station›`: measure where a station really is and correct it in
//! the world model. Two of the published methods, chosen from the robot's
//! capabilities:
//!
//! - **QR code** (< 1 s, ±4 mm) on robots that read codes: the station's marker.
//! - **Haptic** (30–45 s, ±1 mm) on robots with guarded motion: the fingertips touch the
//!   station's front face at two points and its top once. A straight edge fixes depth,
//!   height and yaw; the position along the edge is not observable and is left as it
//!   was (reported as such).
//!
//! A station carries a QR marker at a known place on it (world-model attributes `code`
//! and `marker-x`, `marker-y`, `marker-z` in the station's frame). The skill measures
//! the marker from where the robot stands and moves the station in the world model to
//! where the measurement puts it — together with its approach pose — so that what the
//! robot does at the station next is right relative to the real station, whatever the
//! robot's own localisation error or the station's displacement since it was surveyed.
//!
//! Preconditions: the station is known and there is a method: for QR, the marker is in
//! view; for touch, the fingers are empty and the touches are within reach. Execution:
//! [`SAMPLES`] marker readings averaged, or three touches; the correction is applied to
//! the station and its approach pose and reported (`dx`, `dy`, `dz` [m], `dyaw` [rad],
//! `method`); the station is marked `calibrated`. Postcondition: a fresh reading of the
//! marker agrees with the corrected model within [`AGREEMENT`], or one more touch within
//! [`TOUCH_AGREEMENT`].
//!
//! A robot with neither capability fails the precondition "a calibration method" with
//! that reason.

use skillhost_sdk::arm::{Guard, StopReason};
use skillhost_sdk::math::{distance, yaw};
use skillhost_sdk::perception::{Detection, Region};
use skillhost_sdk::prelude::*;
use skillhost_sdk::world::Entity;

/// Readings averaged per calibration.
const SAMPLES: usize = 3;
/// Side of the region searched around the modelled marker [m]: a station off by up to
/// ~0.2 m is still found.
const SEARCH: f64 = 0.4;
/// Largest difference between a fresh reading and the corrected model [m].
const AGREEMENT: f64 = 0.012;

#[derive(Default)]
struct CalibrateAt {
    method: Option<Method>,
}

/// How this robot calibrates.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Method {
    /// Read the station's QR marker.
    Qr,
    /// Touch the station's front face and top.
    Haptic,
}

/// Finger force when closing the fingers into a probe [N].
const TIP_FORCE: f64 = 10.0;
/// Touches on each side of the robot's position along the front face, apart [m].
const TOUCH_SPREAD: f64 = 0.12;
/// Start of a touch in front of the modelled face [m].
const TOUCH_GAP: f64 = 0.05;
/// How far a touch goes looking for the face [m]: the gap plus the error it can find.
const TOUCH_REACH: f64 = 0.12;
/// Height of the front-face touches below the top surface [m].
const TOUCH_BELOW: f64 = 0.025;
/// Largest difference between a fresh touch and the corrected face [m].
const TOUCH_AGREEMENT: f64 = 0.004;

/// The method for this robot and `station`, or why there is none.
fn method(station: &Entity) -> Result<Method, String> {
    if robot::has(Capability::CodeDetection) && station.attribute(contract::CODE).is_some() {
        Ok(Method::Qr)
    } else if robot::has(Capability::GuardedMotion) {
        Ok(Method::Haptic)
    } else if robot::has(Capability::CodeDetection) {
        Err(format!(
            "`{}` carries no QR marker (no `code`), and the arm cannot touch (no guarded motion)",
            station.id
        ))
    } else {
        Err("the robot reads no codes and its arm cannot touch (no guarded motion)".into())
    }
}

/// A tool pose whose fingertips point along the horizontal `dir`, fingers vertical.
fn pointing(at: Point, dir: Vector) -> Pose {
    let x = Vector::new(dir.x, dir.y, 0.0).normalize();
    let z = Vector::z();
    let y = z.cross(&x);
    Isometry::from_parts(at.coords.into(), Rotation::from_basis_unchecked(&[x, y, z]))
}

/// One touch: from `start`, guarded along `dir` until the fingertips meet `station`;
/// the fingertips' position then, and back to `start`.
fn touch(station: &str, start: &Pose, dir: &Vector, step: &str) -> Result<Point, StepFailure> {
    arm::move_to(start).map_err(StepFailure::at(step))?;
    let r = arm::move_guarded(dir, &Guard::contact_within(TOUCH_REACH))
        .map_err(StepFailure::at(step))?;
    let at = Point::from(r.pose.translation.vector);
    arm::move_to(start).map_err(StepFailure::at(step))?;
    match &r.stopped_by {
        StopReason::Contact(with) if with == station => Ok(at),
        StopReason::Contact(with) => Err(StepFailure::new(
            step,
            format!("touched `{with}` instead of `{station}`"),
        )),
        _ => Err(StepFailure::new(
            step,
            format!(
                "no contact within {TOUCH_REACH} m: `{station}` is not near where the model has it"
            ),
        )),
    }
}

/// The touch starts for `station` (surface-centre frame): two in front of the face on
/// either side of the robot, fingertips towards it, and one over the top.
fn touch_plan(station: &Entity) -> [(Pose, Vector); 3] {
    let here = station
        .pose
        .inverse_transform_point(&base::current_pose().translation.vector.into());
    // Two touches on the face, as far apart as it allows (up to 2 × TOUCH_SPREAD).
    let spread = TOUCH_SPREAD.min(station.size.x / 2.0 * 0.8);
    let half = (station.size.x / 2.0 - spread).max(0.0);
    let x0 = here.x.clamp(-half, half);
    let inward = station.pose.rotation * Vector::y();
    let front = -station.size.y / 2.0;
    let face = |x: f64| {
        let p = station.pose * Point::new(x, front - TOUCH_GAP, -TOUCH_BELOW);
        (pointing(p, inward), inward)
    };
    let top = station.pose * Point::new(x0, front + TOUCH_GAP, TOUCH_GAP);
    let down = Isometry::from_parts(
        top.coords.into(),
        skillhost_sdk::math::top_down(yaw(&station.pose)),
    );
    [
        face(x0 - TOUCH_SPREAD),
        face(x0 + TOUCH_SPREAD),
        (down, -Vector::z()),
    ]
}

/// The marker's code and its pose on the station (station frame).
fn marker_of(station: &Entity) -> Result<(String, Pose), String> {
    let code = match station.attribute(contract::CODE) {
        Some(Value::Text(c)) => c.clone(),
        _ => return Err(format!("`{}` carries no QR marker (no `code`)", station.id)),
    };
    let num = |n: &str| {
        station
            .number(n)
            .ok_or_else(|| format!("`{}` has a marker but no `{n}`", station.id))
    };
    Ok((
        code,
        Isometry::translation(
            num(contract::MARKER_X)?,
            num(contract::MARKER_Y)?,
            num(contract::MARKER_Z)?,
        ),
    ))
}

/// Readings of marker `code` near where the model has it.
fn read(code: &str, expected: &Pose) -> Result<Vec<Detection>, String> {
    let region = Region {
        center: *expected,
        size: Vector::repeat(SEARCH),
    };
    let seen = perception::detect(Some(&region)).map_err(|e| e.to_string())?;
    Ok(seen
        .into_iter()
        .filter(|d| d.label.as_deref() == Some(code))
        .collect())
}

/// The mean of marker readings (position, and yaw through its unit vector).
fn mean(readings: &[Detection]) -> Pose {
    let n = readings.len() as f64;
    let p = readings
        .iter()
        .map(|d| d.pose.translation.vector)
        .sum::<Vector>()
        / n;
    let (s, c) = readings
        .iter()
        .map(|d| yaw(&d.pose))
        .fold((0.0, 0.0), |(s, c), a| (s + a.sin(), c + a.cos()));
    Isometry::new(p, Vector::z() * s.atan2(c))
}

impl Skill for CalibrateAt {
    fn describe() -> Descriptor {
        Descriptor::new(
            "calibrate-at",
            env!("CARGO_PKG_VERSION"),
            "Measure where a station is (QR marker or touch) and correct it in the world model",
        )
        .param(
            "station",
            "location",
            "the station to calibrate; it carries a QR marker",
        )
        .preconditions("(robot-at ?station)")
        // Whatever it carries in the gripper stays there while it calibrates.
        .holds("(imply (not (hand-empty)) (grasping))")
        .effects("(calibrated ?station)")
        .cost("1")
        .requires(Capability::Arm)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let id = args.entity("station");
        let station = world::get(id)
            .map_err(|e| vec![ConditionFailure::new("station known", format!("{e}"))])?;
        let m = method(&station)
            .map_err(|why| vec![ConditionFailure::new("a calibration method", why)])?;
        self.method = Some(m);
        match m {
            Method::Qr => {
                let (code, marker) = marker_of(&station)
                    .map_err(|why| vec![ConditionFailure::new("station has a QR marker", why)])?;
                match read(&code, &(station.pose * marker)) {
                    Ok(r) if !r.is_empty() => Ok(()),
                    Ok(_) => Err(vec![ConditionFailure::new(
                        "marker in view",
                        format!(
                            "`{code}` is not seen within {SEARCH} m of where `{id}` should carry it"
                        ),
                    )]),
                    Err(e) => Err(vec![ConditionFailure::new("marker in view", e)]),
                }
            }
            Method::Haptic => {
                if let Some(mut f) = skillhost_sdk::pick::gripper_empty() {
                    f.reason = format!("{} (the fingertips touch the station)", f.reason);
                    return Err(vec![f]);
                }
                let out: Vec<_> = touch_plan(&station)
                    .iter()
                    .filter(|(start, dir)| {
                        let end = Isometry::from_parts(
                            (start.translation.vector + dir * TOUCH_REACH).into(),
                            start.rotation,
                        );
                        !arm::reaches_all(&[*start, end])
                    })
                    .map(|(start, _)| {
                        let t = start.translation.vector;
                        format!("({:.3}, {:.3}, {:.3})", t.x, t.y, t.z)
                    })
                    .collect();
                if out.is_empty() {
                    Ok(())
                } else {
                    Err(vec![ConditionFailure::new(
                        "station within reach",
                        format!(
                            "touches of `{id}` out of the arm's reach at {}",
                            out.join(", ")
                        ),
                    )])
                }
            }
        }
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("station");
        let station = world::get(id).map_err(StepFailure::world("read world model"))?;
        let corrected = match self.method {
            Some(Method::Haptic) => haptic(&station)?,
            _ => qr(&station)?,
        };
        let method = if self.method == Some(Method::Haptic) {
            "haptic"
        } else {
            "qr-code"
        };
        record(&station, &corrected, method)
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let id = args.entity("station");
        let fail = |why: String| {
            vec![ConditionFailure::new(
                "station where the corrected model puts it",
                why,
            )]
        };
        let station = world::get(id).map_err(|e| fail(format!("{e}")))?;
        if self.method == Some(Method::Haptic) {
            // One more touch, between the two that measured the face.
            let (start, dir) = touch_plan(&station)[0];
            let mid = touch_plan(&station)[1].0;
            let start = start.lerp_slerp(&mid, 0.5);
            let p = touch(id, &start, &dir, "check touch").map_err(|f| fail(f.reason))?;
            let off = station.pose.inverse_transform_point(&p).y + station.size.y / 2.0;
            if off.abs() > TOUCH_AGREEMENT {
                return Err(fail(format!(
                    "the front face is touched {:.1} mm from where the corrected model has it",
                    off * 1e3
                )));
            }
            return Ok(());
        }
        let (code, marker) = marker_of(&station).map_err(fail)?;
        let expected = station.pose * marker;
        let seen = read(&code, &expected).map_err(fail)?;
        let Some(d) = seen.first() else {
            return Err(fail(format!("`{code}` is no longer seen")));
        };
        let off = distance(&d.pose, &expected);
        if off > AGREEMENT {
            return Err(fail(format!(
                "`{code}` is read {:.1} mm from where the corrected model has it",
                off * 1e3
            )));
        }
        Ok(())
    }
}

/// Where the haptic touches put `station`: depth and yaw from the two front touches,
/// height from the top touch, along the edge unchanged.
fn haptic(station: &Entity) -> Result<Pose, StepFailure> {
    // Fingers together: the fingertips are one probe, centred on the tool frame.
    gripper::close(TIP_FORCE).map_err(StepFailure::at("close the fingers"))?;
    let plan = touch_plan(station);
    let a = touch(
        &station.id,
        &plan[0].0,
        &plan[0].1,
        "touch the front face (left)",
    )?;
    let b = touch(
        &station.id,
        &plan[1].0,
        &plan[1].1,
        "touch the front face (right)",
    )?;
    let t = touch(&station.id, &plan[2].0, &plan[2].1, "touch the top")?;
    let (a, b, t) = (
        station.pose.inverse_transform_point(&a),
        station.pose.inverse_transform_point(&b),
        station.pose.inverse_transform_point(&t),
    );
    let slope = (b.y - a.y) / (b.x - a.x);
    let face_at_0 = a.y - slope * a.x;
    let dy = face_at_0 + station.size.y / 2.0;
    Ok(station.pose * Isometry::new(Vector::new(0.0, dy, t.z), Vector::z() * slope.atan()))
}

/// Where the QR marker puts `station`.
fn qr(station: &Entity) -> Result<Pose, StepFailure> {
    let (code, marker) =
        marker_of(station).map_err(|why| StepFailure::new("find the marker", why))?;
    let mut readings = Vec::with_capacity(SAMPLES);
    for _ in 0..SAMPLES {
        let r = read(&code, &(station.pose * marker))
            .map_err(|e| StepFailure::new("read the marker", e))?;
        readings.extend(r.into_iter().next());
    }
    if readings.len() < SAMPLES {
        return Err(StepFailure::new(
            "read the marker",
            format!("`{code}` seen in {} of {SAMPLES} readings", readings.len()),
        ));
    }
    let measured = mean(&readings);
    // Keep the station level: only x, y and yaw are corrected.
    let level = Isometry::new(measured.translation.vector, Vector::z() * yaw(&measured));
    let corrected = level * marker.inverse();
    let corrected = Isometry::new(
        Vector::new(
            corrected.translation.x,
            corrected.translation.y,
            station.pose.translation.z,
        ),
        Vector::z() * yaw(&corrected),
    );
    Ok(corrected)
}

/// Moves `station` to `corrected` in the world model, with its approach pose; marks it
/// calibrated; reports the correction.
fn record(station: &Entity, corrected: &Pose, method: &str) -> Result<Report, StepFailure> {
    let id = station.id.as_str();
    let correction = corrected * station.pose.inverse();
    // The place to stand moves with the station.
    let num = |n: &str| match station.attribute(n) {
        Some(Value::Number(v)) => Some(*v),
        _ => None,
    };
    if let (Some(x), Some(y), Some(a)) = (
        num(contract::APPROACH_X),
        num(contract::APPROACH_Y),
        num(contract::APPROACH_YAW),
    ) {
        let approach = correction * Isometry::new(Vector::new(x, y, 0.0), Vector::z() * a);
        for (n, v) in [
            (contract::APPROACH_X, approach.translation.x),
            (contract::APPROACH_Y, approach.translation.y),
            (contract::APPROACH_YAW, yaw(&approach)),
        ] {
            world::set_attribute(id, n, v).map_err(StepFailure::world("move the approach pose"))?;
        }
    }
    world::set_attribute(id, contract::CALIBRATED, true)
        .map_err(StepFailure::world("mark calibrated"))?;
    // Last: the station itself (a skill's writes commit together when it returns).
    world::set_pose(id, corrected).map_err(StepFailure::world("correct the station"))?;
    let d = corrected.translation.vector - station.pose.translation.vector;
    let dyaw = yaw(&correction);
    let what = format!(
        "moved by ({:+.1} mm, {:+.1} mm, {:+.1} mm), turned by {:+.2}°{}",
        d.x * 1e3,
        d.y * 1e3,
        d.z * 1e3,
        dyaw.to_degrees(),
        if method == "haptic" {
            "; along its front edge not measured"
        } else {
            ""
        }
    );
    log::info(&format!("{id} ({method}): {what}"));
    Ok(Report::new(format!("calibrated {id} ({method}): {what}"))
        .value("dx", d.x)
        .value("dy", d.y)
        .value("dz", d.z)
        .value("dyaw", dyaw)
        .value("method", method))
}

export_skill!(CalibrateAt);
