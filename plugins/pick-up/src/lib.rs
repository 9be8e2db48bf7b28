//! Skill `pick-up ‹object›`, after the published pick skill (DESIGN.md §2).
//!
//! Preconditions: the object is known in the world model, the gripper is empty, the
//! object fits the gripper and its grasp pose is within reach. Execution: re-detect the
//! object and update its pose, open the gripper, compute pre-grasp and grasp poses,
//! move to the pre-grasp pose, approach the grasp (guarded where the robot can, a
//! plain straight move where it cannot), close, lift. Postconditions: the gripper
//! holds something as wide as the object, and the object is no longer where it was
//! (checked by sensing the old place).

use skillhost_sdk::arm::{Guard, StopReason};
use skillhost_sdk::gripper::GripState;
use skillhost_sdk::math::{distance, shifted, top_down, yaw};
use skillhost_sdk::perception::Region;
use skillhost_sdk::prelude::*;
use skillhost_sdk::world::{Entity, WorldError};

/// Height of the pre-grasp pose above the grasp, and of the lift [m].
const CLEARANCE: f64 = 0.10;
/// Extra opening beyond the object's width [m].
const OPEN_MARGIN: f64 = 0.03;
/// How far below its top the fingers take the object [m].
const GRASP_DEPTH: f64 = 0.03;
/// Grip force [N].
const GRIP_FORCE: f64 = 20.0;
/// Largest accepted difference between grasp width and object width [m].
const WIDTH_TOLERANCE: f64 = 0.01;
/// How far from its modelled pose re-detection still accepts the object [m].
const REDETECT_RADIUS: f64 = 0.05;

/// What `execute` predicted, checked by `check_postconditions`.
#[derive(Default)]
struct PickUp {
    old_pose: Option<Pose>,
    old_size: Vector,
    grip_width: f64,
}

/// The width the fingers close to on `size` and the yaw (relative to the object) at
/// which they close across that side.
fn grasp_side(size: &Vector) -> (f64, f64) {
    if size.y <= size.x {
        (size.y, 0.0)
    } else {
        (size.x, std::f64::consts::FRAC_PI_2)
    }
}

/// Grasp pose: top-down, fingers across the narrow side, `GRASP_DEPTH` below the top.
fn grasp_pose(object: &Entity) -> Pose {
    let (_, turn) = grasp_side(&object.size);
    let depth = GRASP_DEPTH.min(object.size.z / 2.0);
    let mut p = object.position();
    p.z += object.size.z / 2.0 - depth;
    Isometry::from_parts(p.coords.into(), top_down(yaw(&object.pose) + turn))
}

fn missing(e: WorldError) -> String {
    match e {
        WorldError::NotFound(id) => format!("`{id}` is not in the world model"),
        other => format!("{other:?}"),
    }
}

impl Skill for PickUp {
    fn describe() -> Descriptor {
        Descriptor::new("pick-up", env!("CARGO_PKG_VERSION"), "Pick up an object from where it stands")
            .param("object", "item", "the object to pick up; it must be in the world model")
            .preconditions(
                "(and (hand-empty)
                      (exists (?l - location) (and (at ?object ?l) (robot-at ?l))))",
            )
            .effects(
                "(and (holding ?object) (not (hand-empty))
                      (forall (?l - location)
                        (when (at ?object ?l) (and (not (at ?object ?l)) (decrease (load ?l) 1)))))",
            )
            .cost("(if (exists (?l - location) (and (on-robot ?l) (at ?object ?l))) 1 2)")
            .requires(Capability::Arm)
            .requires(Capability::Gripper)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let id = args.entity("object");
        let mut failed = Vec::new();
        let robot = robot::info();
        let object = match world::get(id) {
            Ok(o) => Some(o),
            Err(e) => {
                failed.push(ConditionFailure::new(
                    "object known in world model",
                    missing(e),
                ));
                None
            }
        };
        let held = world::relations(Some("holding"), Some(&robot.id), None);
        if let Some(h) = held.first() {
            failed.push(ConditionFailure::new(
                "gripper empty",
                format!("the robot is holding `{}`", h.object),
            ));
        } else if gripper::is_holding() {
            let w = gripper::status().width;
            failed.push(ConditionFailure::new(
                "gripper empty",
                format!("the gripper is holding something {w:.3} m wide"),
            ));
        }
        if let Some(object) = &object {
            let (width, _) = grasp_side(&object.size);
            if width + OPEN_MARGIN > robot.gripper_max_width {
                failed.push(ConditionFailure::new(
                    "object fits the gripper",
                    format!(
                        "`{id}` is {width:.3} m wide; the gripper opens to {:.3} m",
                        robot.gripper_max_width
                    ),
                ));
            }
            let grasp = grasp_pose(object);
            let pre = shifted(&grasp, Vector::z() * CLEARANCE);
            match (arm::can_reach(&grasp), arm::can_reach(&pre)) {
                (Ok(true), Ok(true)) => {}
                (Err(e), _) | (_, Err(e)) => failed.push(ConditionFailure::new("object within reach", e.to_string())),
                _ => failed.push(ConditionFailure::new(
                    "object within reach",
                    format!("the grasp pose of `{id}` is out of the arm's reach from where the robot stands"),
                )),
            }
        }
        if failed.is_empty() {
            Ok(())
        } else {
            Err(failed)
        }
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("object");
        let robot = robot::info();
        let modelled =
            world::get(id).map_err(|e| StepFailure::new("read world model", missing(e)))?;

        // 1. Re-detect the object near its modelled pose and update the model.
        let region = Region {
            center: modelled.pose,
            size: modelled.size + Vector::repeat(2.0 * REDETECT_RADIUS),
        };
        let seen =
            perception::detect(Some(&region)).map_err(StepFailure::at("re-detect object"))?;
        let found = seen
            .iter()
            .filter(|d| {
                d.label.as_deref() == Some(id) || (d.label.is_none() && d.kind == modelled.kind)
            })
            .min_by(|a, b| {
                distance(&a.pose, &modelled.pose).total_cmp(&distance(&b.pose, &modelled.pose))
            })
            .ok_or_else(|| {
                StepFailure::new(
                    "re-detect object",
                    format!("`{id}` not seen within {REDETECT_RADIUS} m of its modelled pose"),
                )
            })?;
        let object = Entity {
            pose: found.pose,
            ..modelled
        };
        world::set_pose(id, &object.pose)
            .map_err(|e| StepFailure::new("update object pose", format!("{e:?}")))?;
        self.old_pose = Some(object.pose);
        self.old_size = object.size;

        // 2. Open the gripper wide enough.
        let (width, _) = grasp_side(&object.size);
        self.grip_width = width;
        gripper::open((width + OPEN_MARGIN).min(robot.gripper_max_width))
            .map_err(StepFailure::at("open gripper"))?;

        // 3. Pre-grasp and grasp poses; motion to pre-grasp (planned where the robot can).
        let grasp = grasp_pose(&object);
        let pre = shifted(&grasp, Vector::z() * CLEARANCE);
        arm::move_to(&pre).map_err(StepFailure::at("move to pre-grasp"))?;

        // 4. Straight approach into the grasp: guarded where the robot has it.
        if robot::has(Capability::GuardedMotion) {
            let r = arm::move_guarded(&-Vector::z(), &Guard::contact_within(CLEARANCE))
                .map_err(StepFailure::at("guarded approach"))?;
            if let StopReason::Contact(with) = &r.stopped_by
                && CLEARANCE - r.travelled > WIDTH_TOLERANCE
            {
                return Err(StepFailure::new(
                    "guarded approach",
                    format!(
                        "contact with {with} after {:.3} m, {:.3} m short of the grasp",
                        r.travelled,
                        CLEARANCE - r.travelled
                    ),
                ));
            }
        } else {
            arm::move_to(&grasp).map_err(StepFailure::at("approach grasp"))?;
        }

        // 5. Close and check the grasp width.
        let status = gripper::close(GRIP_FORCE).map_err(StepFailure::at("close gripper"))?;
        if status.state != GripState::Holding {
            return Err(StepFailure::new(
                "close gripper",
                format!("closed on nothing (width {:.3} m)", status.width),
            ));
        }
        if (status.width - width).abs() > WIDTH_TOLERANCE {
            return Err(StepFailure::new(
                "close gripper",
                format!(
                    "grasp width {:.3} m does not match `{id}`'s width {width:.3} m",
                    status.width
                ),
            ));
        }
        let grasp_tool = arm::current_pose();

        // 6. Lift away from the surface; the object travels with the tool.
        let lift = shifted(&grasp_tool, Vector::z() * CLEARANCE);
        arm::move_to(&lift).map_err(StepFailure::at("lift"))?;
        let tool = arm::current_pose();
        let held_pose = tool * (grasp_tool.inverse() * object.pose);
        world::set_pose(id, &held_pose)
            .map_err(|e| StepFailure::new("record held pose", format!("{e:?}")))?;
        world::relate("holding", &robot.id, id)
            .map_err(|e| StepFailure::new("record grasp", format!("{e:?}")))?;
        log::info(&format!("picked {id}, grasp width {:.3} m", status.width));
        Ok(Report::new(format!(
            "picked up {id} (grasp width {:.3} m)",
            status.width
        ))
        .value("grasp-width", status.width))
    }

    fn check_postconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let id = args.entity("object");
        let mut failed = Vec::new();
        let status = gripper::status();
        if status.state != GripState::Holding {
            failed.push(ConditionFailure::new(
                "object in gripper",
                format!("gripper state is {:?}", status.state),
            ));
        } else if (status.width - self.grip_width).abs() > WIDTH_TOLERANCE {
            failed.push(ConditionFailure::new(
                "object in gripper",
                format!(
                    "gripper width {:.3} m, expected {:.3} m",
                    status.width, self.grip_width
                ),
            ));
        }
        if let Some(old) = self.old_pose {
            let region = Region {
                center: old,
                size: self.old_size,
            };
            match perception::detect(Some(&region)) {
                Ok(seen) if seen.iter().any(|d| d.label.as_deref() == Some(id)) => {
                    failed.push(ConditionFailure::new(
                        "object no longer at its old place",
                        format!("`{id}` is still seen there"),
                    ));
                }
                Ok(_) => {}
                Err(e) => failed.push(ConditionFailure::new(
                    "object no longer at its old place",
                    e.to_string(),
                )),
            }
        }
        if !world::holds("holding", &robot::info().id, id) {
            failed.push(ConditionFailure::new(
                "holding recorded",
                format!("no holding(robot, {id}) in the world model"),
            ));
        }
        if failed.is_empty() {
            Ok(())
        } else {
            Err(failed)
        }
    }
}

export_skill!(PickUp);
