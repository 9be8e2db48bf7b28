//! Which entity a pointing means: of the candidates (the QR-coded entities of the
//! parameter's kind), the one nearest the forearm ray, with the published distance
//! `D = |(p − q) − ((p − q)·d)·d|` of an entity at `p` from the ray through the hand
//! `q` along `d`. Only entities ahead of the hand count; none within
//! [`PointingSettings::max_distance`] is no choice; a second one within
//! [`PointingSettings::margin`] of the nearest is an ambiguous pointing, reported as such
//! (the instructor points again).

use crate::recognise::Ray;
use serde::Serialize;
use skillhost_robot::{Point, Real};

/// A thing that can be pointed at.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Candidate {
    /// Its entity id.
    pub id: String,
    /// Where it is (its centre) [m].
    pub position: Point,
}

/// How strict the choice is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointingSettings {
    /// Farthest an entity may be from the ray to be chosen [m].
    pub max_distance: Real,
    /// A runner-up this close to the nearest makes the pointing ambiguous [m].
    pub margin: Real,
}

impl Default for PointingSettings {
    fn default() -> PointingSettings {
        PointingSettings {
            max_distance: 0.3,
            margin: 0.04,
        }
    }
}

/// What a pointing chose.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Choice {
    /// This entity, `distance` from the ray [m].
    Chosen {
        /// The entity.
        id: String,
        /// Its distance from the ray [m].
        distance: Real,
    },
    /// Two or more entities about as near: which one is not clear.
    Ambiguous {
        /// The contenders with their distances, nearest first.
        contenders: Vec<(String, Real)>,
    },
    /// Nothing near the ray (the nearest, if any, and its distance).
    Nothing {
        /// The nearest entity ahead of the hand and its distance.
        nearest: Option<(String, Real)>,
    },
}

/// What a pointing for a parameter of `kind` may choose in a world model: its entities
/// of that kind (or a kind below it), where the model has them.
pub fn in_model(model: &impl skillhost_world::View, kind: &str) -> Vec<Candidate> {
    model
        .find(&skillhost_world::Query::kind(kind))
        .unwrap_or_default()
        .into_iter()
        .map(|e| Candidate {
            id: e.id.clone(),
            position: e.pose.translation.vector.into(),
        })
        .collect()
}

/// The distance of `p` from `ray`, or `None` when `p` is behind the hand.
pub fn distance(ray: &Ray, p: &Point) -> Option<Real> {
    let w = p - ray.origin;
    let along = w.dot(&ray.direction);
    (along > 0.0).then(|| (w - ray.direction * along).norm())
}

/// The entity `ray` points at among `candidates`.
pub fn choose(ray: &Ray, candidates: &[Candidate], settings: &PointingSettings) -> Choice {
    let mut near: Vec<(String, Real)> = candidates
        .iter()
        .filter_map(|c| distance(ray, &c.position).map(|d| (c.id.clone(), d)))
        .collect();
    near.sort_by(|a, b| a.1.total_cmp(&b.1));
    match near.first() {
        None => Choice::Nothing { nearest: None },
        Some((_, d)) if *d > settings.max_distance => Choice::Nothing {
            nearest: near.first().cloned(),
        },
        Some((id, d)) => {
            let best = *d;
            let contenders: Vec<(String, Real)> = near
                .iter()
                .take_while(|(_, e)| *e - best < settings.margin)
                .cloned()
                .collect();
            if contenders.len() > 1 {
                Choice::Ambiguous { contenders }
            } else {
                Choice::Chosen {
                    id: id.clone(),
                    distance: best,
                }
            }
        }
    }
}
