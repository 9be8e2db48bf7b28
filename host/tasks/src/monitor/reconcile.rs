//! Reconciling the world model with the robot's own state after a step went wrong: the
//! robot's localisation and gripper are facts the model must not contradict.

use skillhost_robot::GripState;
use skillhost_runtime::Context;
use skillhost_world::{Change, HOLDING, Relation, View};

/// Corrects the world model where the robot's own state contradicts it: the base is
/// elsewhere than the model has it (a skill stopped after driving, before it recorded
/// the arrival), or the model says the robot holds an item but the gripper holds
/// nothing (it was taken or dropped). The corrections made, as sentences; `Err` when the
/// model refused one.
pub(crate) fn reconcile(ctx: &Context) -> Result<Vec<String>, String> {
    let (gripping, id, base) = {
        let robot = ctx.robot.lock();
        (
            robot.gripper_status().state == GripState::Holding,
            robot.info().id,
            robot.base_pose(),
        )
    };
    let mut out = Vec::new();
    let modelled = ctx.world.read().get(&id).map(|e| e.pose);
    if let Some(modelled) = modelled {
        let off = (modelled.translation.vector - base.translation.vector).norm();
        let turn = (modelled.rotation.inverse() * base.rotation).angle();
        if off > POSE_SLACK.0 || turn > POSE_SLACK.1 {
            ctx.correct(Change::SetPose { id, pose: base })
                .map_err(|e| format!("the model could not store the base's pose: {e}"))?;
            let t = base.translation.vector;
            out.push(format!(
                "the base is at ({:.2}, {:.2}) by its localisation, {off:.2} m from where the model had it: pose updated",
                t.x, t.y
            ));
        }
    }
    if gripping {
        return Ok(out);
    }
    let held: Vec<Relation> = ctx.world.read().relations(Some(HOLDING), None, None);
    for r in held {
        // Taken or dropped: where it is now nobody knows, so the model forgets it.
        ctx.correct(Change::RemoveEntity {
            id: r.object.clone(),
        })
        .map_err(|e| {
            format!(
                "the gripper is empty, but the model could not forget `{}`: {e}",
                r.object
            )
        })?;
        out.push(format!(
            "the gripper is empty, so `{}` is not held; where it is now is unknown: removed from the world model",
            r.object
        ));
    }
    Ok(out)
}

/// How far [m] and how much turned [rad] the base may be from its modelled pose before
/// `reconcile` corrects the model (well inside `robot-at`'s tolerance).
const POSE_SLACK: (f64, f64) = (0.02, 0.02);
