//! Skill `unload-in ‹object› ‹feeder›`: empty a held, full box into a feeder.
//!
//! Preconditions: the box is held and full, the feeder is known, and a pouring pose over
//! it is within reach. Execution: move the box over the feeder's opening, roll it over
//! the wall it is held by until its contents pour out, bring it upright again. World
//! model: the box is empty, the feeder is not. Postcondition: the box is still in the
//! gripper (nothing senses contents, so the prediction is checked as far as it can be).

use skillhost_sdk::gripper::GripState;
use skillhost_sdk::math::shifted;
use skillhost_sdk::place;
use skillhost_sdk::prelude::*;

/// Height of the tool over the feeder's surface while pouring [m].
const POUR_HEIGHT: f64 = 0.35;
/// How far the box is rolled to pour [rad].
const TIP: f64 = 2.0;
/// Rise after pouring before the box is turned back [m].
const CLEAR_RIM: f64 = 0.08;
/// Offset of the pouring point towards the robot from the feeder's centre [m].
const TOWARD_ROBOT: f64 = 0.05;
/// Height above the feeder's surface at which its fill level shows [m].
const FILL_HEIGHT: f64 = 0.05;
/// Looks into the feeder before its fill level counts as not seen.
const LOOKS: usize = 2;

#[derive(Default)]
struct UnloadIn {
    upright: Option<Pose>,
    tipped: Option<Pose>,
}

/// The upright and the tipped tool pose over `feeder`, the first tip direction the arm
/// reaches.
fn pour_poses(feeder: &skillhost_sdk::world::Entity) -> Result<(Pose, Pose), String> {
    let tool = arm::current_pose();
    let robot = base::current_pose();
    let toward = (robot.translation.vector - feeder.pose.translation.vector).xy();
    let toward = if toward.norm() > 1e-9 {
        toward.normalize() * TOWARD_ROBOT
    } else {
        toward
    };
    let over = feeder.position() + Vector::new(toward.x, toward.y, POUR_HEIGHT);
    let upright = Isometry::from_parts(over.coords.into(), tool.rotation);
    for angle in [TIP, -TIP] {
        let turn = Rotation::from_axis_angle(&Vector::z_axis(), angle);
        let tipped = Isometry::from_parts(over.coords.into(), tool.rotation * turn);
        if matches!(
            (arm::can_reach(&upright), arm::can_reach(&tipped)),
            (Ok(true), Ok(true))
        ) {
            return Ok((upright, tipped));
        }
    }
    Err(format!(
        "no pouring pose over `{}` is within the arm's reach",
        feeder.id
    ))
}

impl Skill for UnloadIn {
    fn describe() -> Descriptor {
        Descriptor::new(
            "unload-in",
            env!("CARGO_PKG_VERSION"),
            "Empty the held box into a feeder",
        )
        .param("object", "box", "the full box in the gripper")
        .param("feeder", "feeder", "the feeder to fill")
        .preconditions("(and (robot-at ?feeder) (holding ?object) (not (empty ?object)))")
        // The box stays in the gripper while it is tipped out.
        .holds("(imply (holding ?object) (grasping))")
        .effects("(and (empty ?object) (not (empty ?feeder)))")
        .cost("2")
        .requires(Capability::Arm)
        .requires(Capability::Gripper)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let (id, feeder) = (args.entity("object"), args.entity("feeder"));
        let robot = robot::info();
        let mut failed = Vec::new();
        if !world::holds(contract::HOLDING, &robot.id, id) || !gripper::is_holding() {
            failed.push(ConditionFailure::new(
                "box in gripper",
                format!("the robot is not holding `{id}`"),
            ));
        }
        match world::get(id) {
            Ok(b) if b.attribute(contract::FULL) == Some(&Value::Bool(true)) => {}
            Ok(_) => failed.push(ConditionFailure::new(
                "box full",
                format!("`{id}` is empty"),
            )),
            Err(e) => failed.push(ConditionFailure::new("box known", format!("{e}"))),
        }
        match world::get(feeder)
            .map_err(|e| format!("{e}"))
            .and_then(|f| pour_poses(&f))
        {
            Ok((upright, tipped)) => {
                self.upright = Some(upright);
                self.tipped = Some(tipped);
            }
            Err(why) => failed.push(ConditionFailure::new("pouring pose within reach", why)),
        }
        ConditionFailure::all(failed)
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let (id, feeder) = (args.entity("object"), args.entity("feeder"));
        let (Some(upright), Some(tipped)) = (self.upright, self.tipped) else {
            return Err(StepFailure::new("plan pouring", "no pouring pose"));
        };
        let start = arm::current_pose();
        // A failure on the way leaves the model's pose of the held box with the tool.
        place::keeping_held_pose(id, || {
            if !robot::has(Capability::PlannedMotion) && start.translation.z < upright.translation.z
            {
                // A blind arm: rise first, then across, so that the box does not sweep the rim.
                arm::move_to(&shifted(
                    &start,
                    Vector::z() * (upright.translation.z - start.translation.z),
                ))
                .map_err(StepFailure::at("rise"))?;
            }
            arm::move_to(&upright).map_err(StepFailure::at("move over the feeder"))?;
            arm::move_to(&tipped).map_err(StepFailure::at("tip the box"))?;
            if robot::has(Capability::PlannedMotion) {
                arm::move_to(&upright).map_err(StepFailure::at("bring the box upright"))?;
            } else {
                // A blind arm: rise clear of the feeder's rim before turning the box back.
                arm::move_to(&shifted(&tipped, Vector::z() * CLEAR_RIM))
                    .map_err(StepFailure::at("rise from the feeder"))?;
                arm::move_to(&shifted(&upright, Vector::z() * CLEAR_RIM))
                    .map_err(StepFailure::at("bring the box upright"))?;
            }
            Ok(())
        })?;
        // Record the poured state and where the held box now is.
        let moved = arm::current_pose() * start.inverse();
        let held = world::get(id).map_err(StepFailure::world("read box"))?;
        world::set_pose(id, &(moved * held.pose)).map_err(StepFailure::world("record box pose"))?;
        world::set_attribute(id, contract::FULL, false)
            .map_err(StepFailure::world("record box empty"))?;
        world::set_attribute(feeder, contract::FULL, true)
            .map_err(StepFailure::world("record feeder filled"))?;
        log::info(&format!("unloaded {id} into {feeder}"));
        Ok(Report::new(format!("unloaded {id} into {feeder}")))
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let feeder = args.entity("feeder");
        let mut failed = Vec::new();
        if gripper::status().state != GripState::Holding {
            failed.push(ConditionFailure::new(
                "box still in gripper",
                format!("`{}` was lost while pouring", args.entity("object")),
            ));
        }
        // The feeder filled: its fill level is seen, not assumed (a pour that missed
        // the opening, e.g. at a feeder moved since calibration, leaves it empty).
        if let Some(why) = fill_not_seen(feeder) {
            failed.push(ConditionFailure::new("feeder filled", why));
        }
        ConditionFailure::all(failed)
    }
}

/// Looks into `feeder` (up to [`LOOKS`] times): `None` when its fill level shows full;
/// otherwise why not, after recording it empty in the model when it was seen empty.
fn fill_not_seen(feeder: &str) -> Option<String> {
    let f = match world::get(feeder) {
        Ok(f) => f,
        Err(e) => return Some(e.to_string()),
    };
    let opening = f.position().coords + Vector::z() * FILL_HEIGHT;
    let region = perception::Region {
        center: Isometry::translation(opening.x, opening.y, opening.z),
        size: Vector::new(f.size.x + 0.2, f.size.y + 0.2, 0.2),
    };
    let mut why = format!("the opening of `{feeder}` was not in view");
    for _ in 0..LOOKS {
        let look = match perception::observe(Some(&region), &[opening]) {
            Ok(l) => l,
            Err(e) => return Some(format!("cannot look: {e}")),
        };
        let level = look
            .detections
            .iter()
            .filter(|d| d.kind == "fill-level")
            .find_map(|d| d.label.as_deref()?.strip_prefix(&format!("{feeder}:")));
        match level {
            Some("full") => return None,
            Some(other) => {
                let _ = world::set_attribute(feeder, contract::FULL, false);
                return Some(format!("`{feeder}` is seen {other} after pouring"));
            }
            None => {
                if look.probes.first() == Some(&perception::Visibility::Occluded) {
                    why = format!("the opening of `{feeder}` was hidden");
                }
            }
        }
    }
    Some(why)
}

export_skill!(UnloadIn);
