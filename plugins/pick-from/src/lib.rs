//! Skill `pick-from ‹location›`: find what is there, then pick it.
//!
//! Preconditions: the location is known, the gripper is empty, and fresh sensing finds
//! an item there that the gripper can take from where the robot stands. Execution: look
//! at the location; match what is seen to the world model (by code where the robot reads
//! codes, else by model and position) and add what the model did not know; take the
//! nearest graspable item with the SDK's pick procedure. Postconditions: those of
//! `pick-up` for the chosen item.

use skillhost_sdk::math::distance;
use skillhost_sdk::perception::{Detection, Region};
use skillhost_sdk::pick::{self, Picked};
use skillhost_sdk::prelude::*;
use skillhost_sdk::world::{Entity, Query};
use std::collections::BTreeMap;

/// Margin around the location's volume that still counts as "there" [m].
const MARGIN: f64 = 0.05;

#[derive(Default)]
struct PickFrom {
    picked: Option<Picked>,
}

/// Whether `d` is `e`: its code or id, else its model near its modelled pose.
fn same(d: &Detection, e: &Entity) -> bool {
    let code = match e.attribute(contract::CODE) {
        Some(Value::Text(c)) => Some(c.as_str()),
        _ => None,
    };
    let model = match e.attribute(contract::MODEL) {
        Some(Value::Text(m)) => Some(m.as_str()),
        _ => None,
    };
    match d.label.as_deref() {
        Some(l) if l == e.id || Some(l) == code => true,
        // A code that is not this entity's.
        Some(_) if robot::has(Capability::CodeDetection) => false,
        label => {
            (label.is_some() && label == model || label.is_none() && d.kind == e.kind)
                && distance(&d.pose, &e.pose) <= pick::REDETECT_RADIUS
        }
    }
}

/// What stands at `location` now: world-model items matched to detections (with the
/// sensed pose), and new entities for detections the model does not know (`known` =
/// false). Nearest to the robot first.
fn survey(location: &Entity) -> Result<Vec<(Entity, bool)>, String> {
    let up = location.size.z / 2.0;
    let region = Region {
        center: skillhost_sdk::math::shifted(&location.pose, Vector::z() * up),
        size: location.size + Vector::repeat(2.0 * MARGIN),
    };
    let seen = perception::detect(Some(&region)).map_err(|e| e.to_string())?;
    let robot = robot::info();
    let modelled: Vec<Entity> = world::find(&Query::kind("item").near(location.position(), 2.0))
        .map_err(|e| format!("{e}"))?
        .into_iter()
        .filter(|e| !world::holds(contract::HOLDING, &robot.id, &e.id))
        .collect();
    let mut out: Vec<(Entity, bool)> = Vec::new();
    let mut counter = 0;
    for d in seen.iter().filter(|d| !d.is_fixture_sign()) {
        if let Some(e) = modelled.iter().find(|e| same(d, e)) {
            if out.iter().all(|(o, _)| o.id != e.id) {
                out.push((
                    Entity {
                        pose: d.pose,
                        ..e.clone()
                    },
                    true,
                ));
            }
            continue;
        }
        // A code that names a modelled entity farther away: that entity, moved here.
        if let Some(code) = d
            .label
            .as_deref()
            .filter(|_| robot::has(Capability::CodeDetection))
            && let Ok(e) = world::get(code)
        {
            if out.iter().all(|(o, _)| o.id != e.id) {
                out.push((Entity { pose: d.pose, ..e }, true));
            }
            continue;
        }
        // Not in the model: a new entity named after its code, or its model.
        let id = match d.label.as_deref() {
            Some(code) if robot::has(Capability::CodeDetection) => code.to_string(),
            label => loop {
                counter += 1;
                let id = format!("{}-{counter}", label.unwrap_or(&d.kind));
                if world::get(&id).is_err() {
                    break id;
                }
            },
        };
        let mut attributes = BTreeMap::new();
        if let Some(l) = &d.label {
            let key = if robot::has(Capability::CodeDetection) {
                contract::CODE
            } else {
                contract::MODEL
            };
            attributes.insert(key.to_string(), Value::Text(l.clone()));
        }
        out.push((
            Entity {
                id,
                kind: d.kind.clone(),
                pose: d.pose,
                size: d.size,
                attributes,
            },
            false,
        ));
    }
    let here = base::current_pose();
    out.sort_by(|a, b| distance(&a.0.pose, &here).total_cmp(&distance(&b.0.pose, &here)));
    Ok(out)
}

/// The first item at `location` the robot can take, or every reason why none.
fn choose(location: &Entity) -> Result<(Entity, bool), Vec<String>> {
    let found = survey(location).map_err(|e| vec![e])?;
    if found.is_empty() {
        return Err(vec![format!("nothing is seen at `{}`", location.id)]);
    }
    let mut why = Vec::new();
    for (e, known) in found {
        match pick::graspable(&e) {
            None => return Ok((e, known)),
            Some(f) => why.push(f.reason),
        }
    }
    Err(why)
}

impl Skill for PickFrom {
    fn describe() -> Descriptor {
        Descriptor::new(
            "pick-from",
            env!("CARGO_PKG_VERSION"),
            "Pick whatever graspable item stands at a location",
        )
        .param(
            "from",
            "location",
            "where to look: a shelf, table, workstation or the rack",
        )
        .preconditions("(and (hand-empty) (robot-at ?from) (exists (?o - item) (at ?o ?from)))")
        // Once grasped (and recorded), the item stays in the gripper while it lifts.
        .holds("(imply (not (hand-empty)) (grasping))")
        .effects("(and (not (hand-empty)) (decrease (load ?from) 1))")
        .cost("(if (on-robot ?from) 1 2)")
        .requires(Capability::Arm)
        .requires(Capability::Gripper)
    }

    fn check_preconditions(&mut self, args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let from = args.entity("from");
        let mut failed = Vec::new();
        failed.extend(pick::gripper_empty());
        match world::get(from) {
            Err(e) => failed.push(ConditionFailure::new(
                "location known in world model",
                pick::missing(e),
            )),
            Ok(location) => {
                if let Err(why) = choose(&location) {
                    failed.push(ConditionFailure::new(
                        "a graspable item at the location",
                        why.join("; "),
                    ));
                }
            }
        }
        ConditionFailure::all(failed)
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let from = args.entity("from");
        let location =
            world::get(from).map_err(|e| StepFailure::new("read world model", pick::missing(e)))?;
        let (object, known) =
            choose(&location).map_err(|why| StepFailure::new("find an item", why.join("; ")))?;
        if known {
            world::set_pose(&object.id, &object.pose)
                .map_err(StepFailure::world("update item pose"))?;
        } else {
            world::add(&object).map_err(StepFailure::world("add the item found"))?;
            log::info(&format!("found {} ({}) at {from}", object.id, object.kind));
        }
        let id = object.id.clone();
        let picked = pick::pick(object)?;
        let report = Report::new(format!(
            "picked {id} from {from} (grasp width {:.3} m)",
            picked.width
        ))
        .value("object", id.as_str())
        .value("grasp-width", picked.width);
        self.picked = Some(picked);
        Ok(report)
    }

    fn check_postconditions(&mut self, _args: &Args) -> Result<(), Vec<ConditionFailure>> {
        let failed = self.picked.as_ref().map(pick::verify).unwrap_or_default();
        ConditionFailure::all(failed)
    }
}

export_skill!(PickFrom);
