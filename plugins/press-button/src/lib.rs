//! Skill `press-button ‹machine›`: start a machine by pushing its button ("press button / activate ‹machine›").
//!
//! The machine's button and status light are in the world model (attributes
//! `button-x/y/z` and `lamp-x/y/z`, in the machine's frame). Preconditions: the machine
//! is known and idle (fresh sensing of its status light where it is in view), the
//! gripper is empty, and the button is within reach. Execution: close the fingers into
//! a pushing tip, move over the button, push — guarded where the robot can (down until
//! contact with the cap, then with [`PRESS_FORCE`]), else a position move to
//! [`PRESS_DEPTH`] below the cap's top — and come back up. Postcondition: the status
//! light shows the machine running.

use skillhost_sdk::arm::{Guard, StopReason};
use skillhost_sdk::math::{shifted, top_down, yaw};
use skillhost_sdk::perception::Region;
use skillhost_sdk::pick;
use skillhost_sdk::prelude::*;
use skillhost_sdk::world::Entity;

/// Height above the cap from which the push starts [m].
const APPROACH: f64 = 0.06;
/// How far below the cap's top a guarded approach goes looking for it: past the
/// machine's surface under a usual button, so a miss touches the machine [m].
const REACH_BELOW: f64 = 0.06;
/// Force of a guarded push [N]: twice a usual button's switching force.
const PRESS_FORCE: f64 = 12.0;
/// How far below the cap's rest position a position-controlled push goes [m]: past a
/// usual switching depth (≈ 5 mm), short of a usual travel (≈ 8 mm).
const PRESS_DEPTH: f64 = 0.0065;
/// Side of the region searched for the status light around its modelled place [m].
const SEARCH: f64 = 0.3;
/// Step length of a blind arm's move over the button [m].
const BLIND_STEP: f64 = 0.05;
/// Finger force when closing into a pushing tip [N].
const TIP_FORCE: f64 = 10.0;

#[derive(Default)]
struct PressButton;

/// Where `machine`'s `prefix` (`button`, `lamp`) is, from its `prefix-x/-y/-z`.
fn offset(machine: &Entity, prefix: &str) -> Result<Point, String> {
    let num = |axis: &str| {
        let name = format!("{prefix}-{axis}");
        machine
            .number(&name)
            .ok_or_else(|| format!("`{}` has no `{name}`", machine.id))
    };
    Ok(machine.pose * Point::new(num("x")?, num("y")?, num("z")?))
}

/// What the status light shows — `Some(true)` running, `Some(false)` idle, `None` not
/// in view — and where it is seen.
fn light(machine: &Entity) -> Result<Option<(bool, Point)>, String> {
    let lamp = offset(machine, "lamp")?;
    let region = Region {
        center: Isometry::translation(lamp.x, lamp.y, lamp.z),
        size: Vector::repeat(SEARCH),
    };
    let seen = perception::detect(Some(&region)).map_err(|e| e.to_string())?;
    let prefix = format!("{}:", machine.id);
    Ok(seen
        .iter()
        .filter(|d| d.kind == "status-light")
        .find_map(|d| {
            let state = d.label.as_deref()?.strip_prefix(&prefix)?;
            Some((state == "running", Point::from(d.pose.translation.vector)))
        }))
}

/// Whether the status light shows the machine running (`None`: not in view).
fn running(machine: &Entity) -> Result<Option<bool>, String> {
    Ok(light(machine)?.map(|(on, _)| on))
}

/// The tool pose touching the top of `machine`'s button, fingers pointing down: where
/// the status light above the button is seen, or where the model has the button when
/// the light is not in view. The button is a few centimetres wide, not much more than a
/// mobile base's localisation error: fresh sensing puts the fingers on it.
fn touch_pose(machine: &Entity) -> Result<Pose, String> {
    let modelled = offset(machine, "button")?;
    let top = match light(machine)? {
        // Across from the light as seen; the height from the model (a camera's depth
        // noise is larger than the button's travel).
        Some((_, seen)) => {
            let p = seen + (modelled - offset(machine, "lamp")?);
            Point::new(p.x, p.y, modelled.z)
        }
        None => {
            log::warn(&format!(
                "the status light of `{}` is not in view: pressing where the model has the button",
                machine.id
            ));
            modelled
        }
    };
    Ok(Isometry::from_parts(
        top.coords.into(),
        top_down(yaw(&base::current_pose())),
    ))
}

impl Skill for PressButton {
    fn describe() -> Descriptor {
        Descriptor::new(
            "press-button",
            env!("CARGO_PKG_VERSION"),
            "Start a machine by pressing its button",
        )
        .param(
            "machine",
            "machine",
            "the machine to start; its button must be within reach",
        )
        .preconditions("(and (hand-empty) (not (activated ?machine)))")
        .effects("(activated ?machine)")
        .cost("1")
        .requires(Capability::Arm)
        .requires(Capability::Gripper)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let id = args.entity("machine");
        let mut failed = Vec::new();
        failed.extend(pick::gripper_empty());
        match world::get(id) {
            Err(e) => failed.push(ConditionFailure::new("machine known", pick::missing(e))),
            Ok(machine) => {
                // Fresh sensing where the light is in view, else the world model.
                let on = running(&machine).map(|seen| {
                    seen.unwrap_or(
                        machine.attribute(contract::ACTIVATED) == Some(&Value::Bool(true)),
                    )
                });
                match on {
                    Ok(true) => failed.push(ConditionFailure::new(
                        "machine idle",
                        format!("`{id}` is running already"),
                    )),
                    Ok(false) => {}
                    Err(why) => failed.push(ConditionFailure::new("status light", why)),
                }
                match touch_pose(&machine) {
                    Ok(touch) => {
                        let above = shifted(&touch, Vector::z() * APPROACH);
                        let low = shifted(&touch, -Vector::z() * PRESS_DEPTH);
                        if !arm::reaches_all(&[above, low]) {
                            failed.push(ConditionFailure::new(
                                "button within reach",
                                format!("the button of `{id}` is out of the arm's reach from here"),
                            ));
                        }
                    }
                    Err(why) => failed.push(ConditionFailure::new("machine has a button", why)),
                }
            }
        }
        ConditionFailure::all(failed)
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("machine");
        let machine = world::get(id).map_err(StepFailure::world("read world model"))?;
        let touch = touch_pose(&machine).map_err(|e| StepFailure::new("find the button", e))?;
        let above = shifted(&touch, Vector::z() * APPROACH);
        gripper::close(TIP_FORCE).map_err(StepFailure::at("close the fingers"))?;
        if robot::has(Capability::PlannedMotion) {
            arm::move_to(&above).map_err(StepFailure::at("move over the button"))?;
        } else {
            // A blind arm: up first, then across in short steps, so that the arm does
            // not sweep through what stands between here and the button.
            let start = arm::current_pose();
            let rise = (above.translation.z - start.translation.z).max(0.0);
            let up = shifted(&start, Vector::z() * rise);
            let span = (above.translation.vector - up.translation.vector).norm();
            let steps = (span / BLIND_STEP).ceil().max(1.0) as usize;
            let mut path = vec![up];
            path.extend((1..=steps).map(|k| up.lerp_slerp(&above, k as f64 / steps as f64)));
            for via in path {
                arm::move_to(&via).map_err(StepFailure::at("move over the button"))?;
            }
        }
        let pushed = if robot::has(Capability::GuardedMotion) {
            let r = arm::move_guarded(
                &-Vector::z(),
                &Guard::contact_within(APPROACH + REACH_BELOW),
            )
            .map_err(StepFailure::at("guarded approach"))?;
            match &r.stopped_by {
                StopReason::Contact(with) if *with == format!("{id} button") => {}
                StopReason::Contact(with) => {
                    return Err(StepFailure::new(
                        "guarded approach",
                        format!("touched {with} before the button"),
                    ));
                }
                _ => {
                    return Err(StepFailure::new(
                        "guarded approach",
                        format!(
                            "no contact within {:.2} m: the button is not where it was seen",
                            APPROACH + REACH_BELOW
                        ),
                    ));
                }
            }
            let r = arm::move_guarded(
                &-Vector::z(),
                &Guard {
                    max_distance: 0.02,
                    stop_on_contact: false,
                    max_force: Some(PRESS_FORCE),
                },
            )
            .map_err(StepFailure::at("push"))?;
            if !matches!(r.stopped_by, StopReason::Force(_)) {
                return Err(StepFailure::new(
                    "push",
                    format!("{PRESS_FORCE} N not reached within 0.02 m"),
                ));
            }
            r.travelled
        } else {
            let low = shifted(&touch, -Vector::z() * PRESS_DEPTH);
            arm::move_to(&low).map_err(StepFailure::at("push"))?;
            PRESS_DEPTH
        };
        arm::move_to(&above).map_err(StepFailure::at("move away"))?;
        world::set_attribute(id, contract::ACTIVATED, true)
            .map_err(StepFailure::world("record start"))?;
        log::info(&format!(
            "pressed the button of {id}, {:.1} mm deep",
            pushed * 1e3
        ));
        Ok(Report::new(format!(
            "pressed the button of {id} ({:.1} mm)",
            pushed * 1e3
        ))
        .value("depth", pushed))
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let id = args.entity("machine");
        let fail = |why: String| vec![ConditionFailure::new("machine running", why)];
        let machine = world::get(id).map_err(|e| fail(pick::missing(e)))?;
        match running(&machine).map_err(fail)? {
            Some(true) => Ok(()),
            Some(false) => Err(fail(format!(
                "the status light of `{id}` still shows it idle"
            ))),
            None => Err(fail(format!("the status light of `{id}` is not in view"))),
        }
    }
}

export_skill!(PressButton);
