//! `count-at ‹location›`: counts the items the robot sees at a location and corrects
//! the world model by the coverage rule (docs/world-model.md, "What perception
//! covers"): an item the model has there is forgotten only when its place was in view
//! in every look and it was not seen; an item whose place was out of view or hidden
//! stays where the model has it, and the report says how many were not in view.

use skillhost_sdk::perception::{Detection, Region, Visibility};
use skillhost_sdk::prelude::*;
use skillhost_sdk::world::{Entity, Query};

/// Looks before an item whose place was in view counts as gone (detectors miss things).
const LOOKS: usize = 3;
/// How far a detection may be from an item's modelled centre to be that item [m].
const RADIUS: f64 = 0.08;

#[derive(Default)]
struct CountAt;

/// Whether `d` is the modelled item `e`: by code where the robot reads codes, else by
/// model name near its modelled place.
fn is(d: &Detection, e: &Entity) -> bool {
    let near = (d.pose.translation.vector - e.pose.translation.vector).norm() <= RADIUS;
    d.label.as_deref() == Some(e.id.as_str())
        || (near && d.label.is_some() && d.label.as_ref() == model(e).as_ref())
}

fn model(e: &Entity) -> Option<String> {
    match e.attribute("model") {
        Some(Value::Text(m)) => Some(m.clone()),
        _ => None,
    }
}

impl Skill for CountAt {
    fn describe() -> Descriptor {
        Descriptor::new(
            "count-at",
            env!("CARGO_PKG_VERSION"),
            "Count the items at a location, forgetting only what was seen to be gone",
        )
        .param("location", "location", "where to count")
        // Either kind of detection will do: codes name items, object models match them.
    }

    fn execute(&mut self, args: &Args) -> Result<Report, StepFailure> {
        let id = args.entity("location");
        let place = world::get(id).map_err(StepFailure::world("read location"))?;
        let modelled: Vec<Entity> =
            world::find(&Query::kind("item").at(id)).map_err(StepFailure::world("find items"))?;
        // The first 0.4 m above the surface, where items stand.
        let region = Region {
            center: place.pose * Isometry::translation(0.0, 0.0, 0.2),
            size: Vector::new(place.size.x + 0.1, place.size.y + 0.1, 0.4),
        };
        let probes: Vec<Vector> = modelled.iter().map(|e| e.pose.translation.vector).collect();
        let (mut seen, mut visible) = (vec![false; modelled.len()], vec![0; modelled.len()]);
        let mut others = 0;
        for _ in 0..LOOKS {
            let look =
                perception::observe(Some(&region), &probes).map_err(StepFailure::at("observe"))?;
            let items: Vec<&Detection> = look
                .detections
                .iter()
                .filter(|d| !d.is_fixture_sign())
                .collect();
            for (k, e) in modelled.iter().enumerate() {
                seen[k] |= items.iter().any(|d| is(d, e));
                visible[k] += usize::from(look.probes[k] == Visibility::Visible);
            }
            others = others.max(
                items
                    .iter()
                    .filter(|d| !modelled.iter().any(|e| is(d, e)))
                    .count(),
            );
            if seen.iter().all(|s| *s) {
                break;
            }
        }
        // Where the whole location was not enough, aim at each item in turn.
        for (k, e) in modelled.iter().enumerate() {
            let aimed = Region {
                center: e.pose,
                size: e.size + Vector::repeat(0.2),
            };
            let probe = [e.pose.translation.vector];
            if seen[k] || visible[k] >= LOOKS {
                continue;
            }
            // The aimed looks decide: each of them must cover it.
            visible[k] = 0;
            for _ in 0..LOOKS {
                if seen[k] {
                    break;
                }
                let look = perception::observe(Some(&aimed), &probe)
                    .map_err(StepFailure::at("observe"))?;
                seen[k] |= look
                    .detections
                    .iter()
                    .any(|d| !d.is_fixture_sign() && is(d, e));
                visible[k] += usize::from(look.probes[0] == Visibility::Visible);
            }
        }
        let (mut gone, mut unseen) = (Vec::new(), 0);
        for (k, e) in modelled.iter().enumerate() {
            if seen[k] {
                continue;
            }
            if visible[k] >= LOOKS {
                world::remove(&e.id).map_err(StepFailure::world("forget an item"))?;
                gone.push(e.id.clone());
            } else {
                unseen += 1;
            }
        }
        let counted = seen.iter().filter(|s| **s).count() + others;
        Ok(Report::new(format!(
            "{counted} items seen at {id}; {unseen} not in view (kept); {} gone{}",
            gone.len(),
            if gone.is_empty() {
                String::new()
            } else {
                format!(" ({})", gone.join(", "))
            }
        ))
        .value("seen", counted as i64)
        .value("not-in-view", unseen as i64)
        .value("gone", gone.len() as i64))
    }
}

export_skill!(CountAt);
