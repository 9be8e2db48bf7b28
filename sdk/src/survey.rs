//! Looking at a location and correcting the world model by the coverage rule: an item
//! the model has there is forgotten only when its place was in view in every look and
//! it was not seen; an item whose place was out of view or hidden stays where the model
//! has it. This is how a sensing skill tells "not there" from "not in view".

use crate::math::{Isometry, Vector};
use crate::perception::{self, Detection, Region, Visibility};
use crate::world::{self, Entity, Query, Value};
use crate::{StepFailure, contract};

/// Looks before an item whose place was in view counts as gone (detectors miss things).
pub const LOOKS: usize = 3;
/// How far a detection may be from an item's modelled centre to be that item [m].
pub const MATCH_RADIUS: f64 = 0.08;
/// Height above a location's surface that a survey looks at [m]: where items stand.
const SURVEY_HEIGHT: f64 = 0.4;
/// Margin around a location or an item a look is aimed with [m].
const MARGIN: f64 = 0.1;

/// What a [`survey`] found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Survey {
    /// Modelled items that were seen.
    pub seen: Vec<String>,
    /// Modelled items whose place was not in view in every look: kept in the model.
    pub not_in_view: Vec<String>,
    /// Modelled items whose place was in view in every look and that were not seen:
    /// removed from the model.
    pub gone: Vec<String>,
    /// Detections at the location that match no modelled item (the most in one look).
    pub unknown: usize,
}

/// Whether `d` is the modelled item `e`: by code where the robot reads codes, else by
/// model name near its modelled place.
pub fn is_item(d: &Detection, e: &Entity) -> bool {
    let near = (d.pose.translation.vector - e.pose.translation.vector).norm() <= MATCH_RADIUS;
    let model = match e.attribute(contract::MODEL) {
        Some(Value::Text(m)) => Some(m),
        _ => None,
    };
    d.label.as_deref() == Some(e.id.as_str())
        || (near && d.label.is_some() && d.label.as_ref() == model)
}

/// Looks at `location` (up to [`LOOKS`] times, then aimed at each item not yet seen)
/// and applies the coverage rule to the items the model has there.
pub fn survey(location: &str) -> Result<Survey, StepFailure> {
    let place = world::get(location).map_err(StepFailure::world("read location"))?;
    let modelled: Vec<Entity> =
        world::find(&Query::kind("item").at(location)).map_err(StepFailure::world("find items"))?;
    let region = Region {
        center: place.pose * Isometry::translation(0.0, 0.0, SURVEY_HEIGHT / 2.0),
        size: Vector::new(place.size.x + MARGIN, place.size.y + MARGIN, SURVEY_HEIGHT),
    };
    let probes: Vec<Vector> = modelled.iter().map(|e| e.pose.translation.vector).collect();
    let (mut seen, mut visible) = (vec![false; modelled.len()], vec![0; modelled.len()]);
    let mut unknown = 0;
    for _ in 0..LOOKS {
        let look =
            perception::observe(Some(&region), &probes).map_err(StepFailure::at("observe"))?;
        let items: Vec<&Detection> = look
            .detections
            .iter()
            .filter(|d| !d.is_fixture_sign())
            .collect();
        for (k, e) in modelled.iter().enumerate() {
            seen[k] |= items.iter().any(|d| is_item(d, e));
            visible[k] += usize::from(look.probes[k] == Visibility::Visible);
        }
        unknown = unknown.max(
            items
                .iter()
                .filter(|d| !modelled.iter().any(|e| is_item(d, e)))
                .count(),
        );
        if seen.iter().all(|s| *s) {
            break;
        }
    }
    // Where the whole location was not enough, aim at each item in turn; the aimed
    // looks decide, each of them must cover it.
    for (k, e) in modelled.iter().enumerate() {
        if seen[k] || visible[k] >= LOOKS {
            continue;
        }
        let aimed = Region {
            center: e.pose,
            size: e.size + Vector::repeat(2.0 * MARGIN),
        };
        visible[k] = 0;
        for _ in 0..LOOKS {
            if seen[k] {
                break;
            }
            let look = perception::observe(Some(&aimed), &[e.pose.translation.vector])
                .map_err(StepFailure::at("observe"))?;
            seen[k] |= look
                .detections
                .iter()
                .any(|d| !d.is_fixture_sign() && is_item(d, e));
            visible[k] += usize::from(look.probes[0] == Visibility::Visible);
        }
    }
    let mut out = Survey {
        unknown,
        ..Survey::default()
    };
    for (k, e) in modelled.iter().enumerate() {
        if seen[k] {
            out.seen.push(e.id.clone());
        } else if visible[k] >= LOOKS {
            world::remove(&e.id).map_err(StepFailure::world("forget an item"))?;
            out.gone.push(e.id.clone());
        } else {
            out.not_in_view.push(e.id.clone());
        }
    }
    Ok(out)
}
