//! The monitor's own eyes: look at a location with the robot's perception and correct
//! the world model by what is there. Used to check a goal before calling it reached
//! (the model may say a box is on SHELF-2 when someone moved it) and to search for an
//! item the goal names but the model has lost.
//!
//! Matching follows the skills' (`skillhost_sdk::pick::find`): by code where the robot
//! reads codes, else by model name within [`LOOK_RADIUS`] of the modelled pose.
//!
//! The coverage rule: an item is forgotten only when the place the model has it was
//! visible (inside the field of view and range, not hidden) in [`LOOKS`] looks and it
//! was not seen. An item whose place no look covered is neither confirmed nor
//! forgotten: it is reported as unseen, and the goal check tries other viewpoints.

use skillhost_contract as contract;
use skillhost_robot::{Capability, Detection, Point, Region, Visibility};
use skillhost_runtime::Context;
use skillhost_world::math::{Isometry, Vector};
use skillhost_world::{Change, Entity, HOLDING, Query, Value, View};
use std::collections::BTreeMap;

/// How far a detection may be from the modelled pose to be that item [m].
pub const LOOK_RADIUS: f64 = 0.08;

/// Looks before an item the model has at a location counts as not there: detectors
/// miss things now and then, and removing an item that is there costs a search.
pub const LOOKS: usize = 3;

/// What looking at a location found.
#[derive(Debug, Default)]
pub(crate) struct Look {
    /// Corrections made to the world model, as sentences.
    pub corrections: Vec<String>,
    /// Items seen where the model has them.
    pub confirmed: Vec<String>,
    /// Items the model has there whose place no look covered often enough to say
    /// either way, with what the looks reported.
    pub unseen: Vec<(String, String)>,
    /// Simulated time the look took [s].
    pub sim_time: f64,
    /// Corrections the world model refused (an invalid change, a failed journal
    /// write), as sentences: what the robot saw that the model does not say.
    pub refused: Vec<String>,
}

/// Per item the model has at the location: how its looks went.
#[derive(Debug, Default, Clone)]
struct Tally {
    seen: bool,
    /// Looks in which its place was visible.
    visible: usize,
    /// Looks in which it was out of view or occluded.
    out_of_view: usize,
    occluded: usize,
}

impl Tally {
    fn settled(&self) -> bool {
        self.seen || self.visible >= LOOKS
    }
}

fn model_of(e: &Entity) -> Option<&str> {
    match e.attribute(contract::MODEL) {
        Some(Value::Text(m)) => Some(m),
        _ => None,
    }
}

fn distance(a: &Isometry, b: &Isometry) -> f64 {
    (a.translation.vector - b.translation.vector).norm()
}

/// Looks at `location` from where the robot stands and corrects the model: items the
/// model has there but the camera does not see in [`LOOKS`] looks are removed (and
/// remembered in `lost`);
/// lost items seen there come back at the pose seen; items the model has elsewhere but
/// whose code is read there move there.
pub(crate) fn look_at(
    ctx: &Context,
    location: &str,
    lost: &mut BTreeMap<String, Entity>,
) -> Result<Look, String> {
    let (place, here, held) = {
        let world = ctx.world.read();
        let place = world
            .get(location)
            .cloned()
            .ok_or_else(|| format!("no location `{location}` in the world model"))?;
        let here: Vec<Entity> = world
            .find(&Query::kind("item").at(location))
            .map_err(|e| e.to_string())?
            .into_iter()
            .cloned()
            .collect();
        let held: Vec<String> = world
            .relations(Some(HOLDING), None, None)
            .into_iter()
            .map(|r| r.object)
            .collect();
        (place, here, held)
    };
    // Items stand on the surface: look at the first 0.4 m above it.
    let height = if place.size.z > 0.0 {
        place.size.z.min(0.4)
    } else {
        0.4
    };
    let region = Region {
        center: place.pose * Isometry::translation(0.0, 0.0, height / 2.0),
        size: Vector::new(place.size.x + 0.1, place.size.y + 0.1, height),
    };
    let codes = ctx
        .robot
        .lock()
        .info()
        .capabilities
        .contains(&Capability::CodeDetection);
    let matches = |d: &Detection, e: &Entity| {
        if codes {
            d.label.as_deref() == Some(e.id.as_str())
        } else {
            d.label.as_deref() == model_of(e) || (d.label.is_none() && d.kind == e.kind)
        }
    };
    let expected: Vec<&Entity> = here.iter().filter(|i| !held.contains(&i.id)).collect();
    let mut tally = vec![Tally::default(); expected.len()];
    let (mut seen, mut sim_time) = (Vec::<Detection>::new(), 0.0);
    let mut look_once = |region: &Region,
                         which: &[usize],
                         tally: &mut [Tally],
                         seen: &mut Vec<Detection>|
     -> Result<(), String> {
        let probes: Vec<Point> = which
            .iter()
            .map(|&i| Point::from(expected[i].pose.translation.vector))
            .collect();
        let mut robot = ctx.robot.lock();
        let before = robot.clock();
        let now = robot
            .observe(Some(region), &probes)
            .map_err(|e| format!("{e}"))?;
        sim_time += robot.clock() - before;
        drop(robot);
        for d in now.detections {
            let known = seen
                .iter()
                .any(|s| s.label == d.label && distance(&s.pose, &d.pose) <= LOOK_RADIUS);
            if !known {
                seen.push(d);
            }
        }
        for (&i, v) in which.iter().zip(&now.probes) {
            match v {
                Visibility::Visible => tally[i].visible += 1,
                Visibility::OutOfView => tally[i].out_of_view += 1,
                Visibility::Occluded => tally[i].occluded += 1,
            }
        }
        for (i, t) in tally.iter_mut().enumerate() {
            t.seen |= seen.iter().any(|d| {
                matches(d, expected[i])
                    && (codes || distance(&d.pose, &expected[i].pose) <= LOOK_RADIUS)
            });
        }
        Ok(())
    };
    // Look at the whole location (up to LOOKS times) while an item the model has here
    // is neither seen nor covered often enough; then aim at each such item in turn.
    for _ in 0..LOOKS {
        let open: Vec<usize> = (0..expected.len())
            .filter(|&i| !tally[i].settled())
            .collect();
        if open.is_empty() && !expected.is_empty() {
            break;
        }
        look_once(&region, &open, &mut tally, &mut seen)?;
        if expected.is_empty() {
            break;
        }
    }
    for i in 0..expected.len() {
        let item = expected[i];
        let aimed = Region {
            center: item.pose,
            size: item.size + Vector::repeat(0.2),
        };
        for _ in 0..LOOKS {
            if tally[i].settled() {
                break;
            }
            look_once(&aimed, &[i], &mut tally, &mut seen)?;
        }
    }
    let mut used = vec![false; seen.len()];
    let mut look = Look {
        sim_time,
        ..Look::default()
    };
    for (item, t) in expected.iter().zip(&tally) {
        let found = seen
            .iter()
            .enumerate()
            .filter(|(k, d)| !used[*k] && matches(d, item))
            .filter(|(_, d)| codes || distance(&d.pose, &item.pose) <= LOOK_RADIUS)
            .min_by(|a, b| {
                distance(&a.1.pose, &item.pose).total_cmp(&distance(&b.1.pose, &item.pose))
            });
        match found {
            Some((k, _)) => {
                used[k] = true;
                look.confirmed.push(item.id.clone());
            }
            None if t.visible >= LOOKS => {
                match ctx.correct(Change::RemoveEntity {
                    id: item.id.clone(),
                }) {
                    Ok(_) => {
                        lost.insert(item.id.clone(), (*item).clone());
                        look.corrections.push(format!(
                            "`{}` is not on {location} where the world model had it (its place was in view in {} looks): removed until seen again",
                            item.id, t.visible
                        ));
                    }
                    // Still in the model, and not seen: neither confirmed nor gone.
                    Err(e) => look.unseen.push((
                        item.id.clone(),
                        format!(
                            "not seen on {location} in {} looks, but the world model refused its removal: {e}",
                            t.visible
                        ),
                    )),
                }
            }
            None => look.unseen.push((
                item.id.clone(),
                format!(
                    "its place on {location} was in view in {} looks, out of view in {}, hidden in {}",
                    t.visible, t.out_of_view, t.occluded
                ),
            )),
        }
    }
    for (k, d) in seen.iter().enumerate() {
        if used[k] {
            continue;
        }
        // A code names the item; without codes only a single lost item of that model
        // can be told.
        let candidates: Vec<&Entity> = lost
            .values()
            .filter(|e| {
                if codes {
                    d.label.as_deref() == Some(e.id.as_str())
                } else {
                    matches(d, e)
                }
            })
            .collect();
        if let [e] = candidates.as_slice() {
            let mut e = (*e).clone();
            e.pose = d.pose;
            let id = e.id.clone();
            match ctx.correct(Change::AddEntity { entity: e }) {
                Ok(_) => {
                    lost.remove(&id);
                    used[k] = true;
                    look.corrections.push(format!("found `{id}` on {location}"));
                }
                Err(e) => look.refused.push(format!(
                    "`{id}` was seen on {location}, but the world model refused it back: {e}"
                )),
            }
            continue;
        }
        let elsewhere = codes
            .then(|| d.label.clone())
            .flatten()
            .filter(|id| ctx.world.read().get(id).is_some());
        if let Some(id) = elsewhere
            && !held.contains(&id)
        {
            match ctx.correct(Change::SetPose {
                id: id.clone(),
                pose: d.pose,
            }) {
                Ok(_) => look.corrections.push(format!(
                    "`{id}` is on {location}, not where the world model had it: moved"
                )),
                Err(e) => look.refused.push(format!(
                    "`{id}` was seen on {location}, but the world model refused to move it there: {e}"
                )),
            }
        }
    }
    Ok(look)
}
