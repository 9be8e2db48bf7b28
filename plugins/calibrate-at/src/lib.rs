//! Skill `calibrate-at ‹station›`: QR-code calibration (DESIGN.md §2: < 1 s, ±4 mm).
//!
//! A station carries a QR marker at a known place on it (world-model attributes `code`
//! and `marker-x`, `marker-y`, `marker-z` in the station's frame). The skill measures
//! the marker from where the robot stands and moves the station in the world model to
//! where the measurement puts it — together with its approach pose — so that what the
//! robot does at the station next is right relative to the real station, whatever the
//! robot's own localisation error or the station's displacement since it was surveyed.
//!
//! Preconditions: the station is known, carries a marker, and the marker is in view.
//! Execution: [`SAMPLES`] readings, averaged; the correction is applied and reported
//! (`dx`, `dy` [m], `dyaw` [rad]); the station is marked `calibrated`. Postcondition:
//! a fresh reading of the marker agrees with the corrected model within
//! [`AGREEMENT`].
//!
//! Needs a robot that reads codes (`code-detection`); the host refuses it on others
//! with that reason.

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
    correction: Option<Pose>,
}

/// The marker's code and its pose on the station (station frame).
fn marker_of(station: &Entity) -> Result<(String, Pose), String> {
    let code = match station.attribute("code") {
        Some(Value::Text(c)) => c.clone(),
        _ => return Err(format!("`{}` carries no QR marker (no `code`)", station.id)),
    };
    let num = |n: &str| match station.attribute(n) {
        Some(Value::Number(v)) => Ok(*v),
        _ => Err(format!("`{}` has a marker but no `{n}`", station.id)),
    };
    Ok((
        code,
        Isometry::translation(num("marker-x")?, num("marker-y")?, num("marker-z")?),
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
            "Measure a station's QR marker and correct the station's pose in the world model",
        )
        .param(
            "station",
            "location",
            "the station to calibrate; it carries a QR marker",
        )
        .preconditions("(robot-at ?station)")
        .effects("(calibrated ?station)")
        .cost("1")
        .requires(Capability::CodeDetection)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let id = args.entity("station");
        let station = world::get(id)
            .map_err(|e| vec![ConditionFailure::new("station known", format!("{e:?}"))])?;
        let (code, marker) = marker_of(&station)
            .map_err(|why| vec![ConditionFailure::new("station has a QR marker", why)])?;
        match read(&code, &(station.pose * marker)) {
            Ok(r) if !r.is_empty() => Ok(()),
            Ok(_) => Err(vec![ConditionFailure::new(
                "marker in view",
                format!("`{code}` is not seen within {SEARCH} m of where `{id}` should carry it"),
            )]),
            Err(e) => Err(vec![ConditionFailure::new("marker in view", e)]),
        }
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("station");
        let station = world::get(id).map_err(StepFailure::world("read world model"))?;
        let (code, marker) =
            marker_of(&station).map_err(|why| StepFailure::new("find the marker", why))?;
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
        let correction = corrected * station.pose.inverse();
        world::set_pose(id, &corrected).map_err(StepFailure::world("correct the station"))?;
        // The place to stand moves with the station.
        let num = |n: &str| match station.attribute(n) {
            Some(Value::Number(v)) => Some(*v),
            _ => None,
        };
        if let (Some(x), Some(y), Some(a)) =
            (num("approach-x"), num("approach-y"), num("approach-yaw"))
        {
            let approach = correction * Isometry::new(Vector::new(x, y, 0.0), Vector::z() * a);
            for (n, v) in [
                ("approach-x", approach.translation.x),
                ("approach-y", approach.translation.y),
                ("approach-yaw", yaw(&approach)),
            ] {
                world::set_attribute(id, n, v)
                    .map_err(StepFailure::world("move the approach pose"))?;
            }
        }
        world::set_attribute(id, "calibrated", true)
            .map_err(StepFailure::world("mark calibrated"))?;
        let d = corrected.translation.vector - station.pose.translation.vector;
        let dyaw = yaw(&correction);
        self.correction = Some(correction);
        log::info(&format!(
            "{id}: marker {code} read {SAMPLES} times; corrected by ({:+.1} mm, {:+.1} mm, {:+.2}°)",
            d.x * 1e3,
            d.y * 1e3,
            dyaw.to_degrees()
        ));
        Ok(Report::new(format!(
            "calibrated {id}: moved by ({:+.1} mm, {:+.1} mm), turned by {:+.2}°",
            d.x * 1e3,
            d.y * 1e3,
            dyaw.to_degrees()
        ))
        .value("dx", d.x)
        .value("dy", d.y)
        .value("dyaw", dyaw)
        .value("method", "qr-code"))
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let id = args.entity("station");
        let fail = |why: String| {
            vec![ConditionFailure::new(
                "marker where the corrected model puts it",
                why,
            )]
        };
        let station = world::get(id).map_err(|e| fail(format!("{e:?}")))?;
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

export_skill!(CalibrateAt);
