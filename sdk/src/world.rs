//! The world model: read entities and relations, record what the skill changed.
//!
//! Writes are buffered by the host and commit together when the exported call returns;
//! reads see them at once. See the WIT `world-model` interface for the rules.

use crate::bindings::skillhost::skill::types as wit;
use crate::bindings::skillhost::skill::world_model as wm;
use crate::convert::{pose_in, pose_out, vec_in, vec_out};
use crate::math::{Point, Pose, Vector};
use std::collections::BTreeMap;

pub use wm::Relation;

pub use skillhost_contract::Value;

pub(crate) fn value_in(v: wit::Value) -> Value {
    match v {
        wit::Value::Boolean(b) => Value::Bool(b),
        wit::Value::Integer(i) => Value::Int(i),
        wit::Value::Number(n) => Value::Number(n),
        wit::Value::Text(t) => Value::Text(t),
    }
}

pub(crate) fn value_out(v: &Value) -> wit::Value {
    match v {
        Value::Bool(b) => wit::Value::Boolean(*b),
        Value::Int(i) => wit::Value::Integer(*i),
        Value::Number(n) => wit::Value::Number(*n),
        Value::Text(t) => wit::Value::Text(t.clone()),
    }
}

/// Why a world-model operation was refused. Its `Display` is a sentence for a failure
/// reason, e.g. "no entity `BOX-9` in the world model".
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WorldError {
    /// No entity has this id (as this execution sees the model, its own changes
    /// included).
    NotFound(String),
    /// An entity with this id exists already.
    AlreadyExists(String),
    /// An argument was not acceptable (bad id, NaN pose, unknown kind, a write outside
    /// the execution's scope, ...); the text says which and why.
    InvalidArgument(String),
}

impl std::fmt::Display for WorldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WorldError::NotFound(id) => write!(f, "no entity `{id}` in the world model"),
            WorldError::AlreadyExists(id) => {
                write!(f, "an entity `{id}` is in the world model already")
            }
            WorldError::InvalidArgument(m) => write!(f, "refused by the world model: {m}"),
        }
    }
}

impl std::error::Error for WorldError {}

impl From<wit::WorldError> for WorldError {
    fn from(e: wit::WorldError) -> Self {
        match e {
            wit::WorldError::NotFound(id) => WorldError::NotFound(id),
            wit::WorldError::AlreadyExists(id) => WorldError::AlreadyExists(id),
            wit::WorldError::InvalidArgument(m) => WorldError::InvalidArgument(m),
        }
    }
}

/// An entity as the world model knows it.
#[derive(Debug, Clone, PartialEq)]
pub struct Entity {
    /// Id.
    pub id: String,
    /// Kind.
    pub kind: String,
    /// Pose (world frame).
    pub pose: Pose,
    /// Extents [m].
    pub size: Vector,
    /// Attributes by name.
    pub attributes: BTreeMap<String, Value>,
}

impl Entity {
    /// The attribute's value.
    pub fn attribute(&self, name: &str) -> Option<&Value> {
        self.attributes.get(name)
    }

    /// The attribute's value if it is a number (an integer counts too).
    pub fn number(&self, name: &str) -> Option<f64> {
        match self.attributes.get(name)? {
            Value::Number(v) => Some(*v),
            Value::Int(i) => Some(*i as f64),
            _ => None,
        }
    }

    /// The entity's position.
    pub fn position(&self) -> Point {
        Point::from(self.pose.translation.vector)
    }
}

fn entity_in(e: wm::Entity) -> Entity {
    Entity {
        id: e.id,
        kind: e.kind,
        pose: pose_in(&e.pose),
        size: vec_in(&e.size),
        attributes: e
            .attributes
            .into_iter()
            .map(|a| (a.name, value_in(a.value)))
            .collect(),
    }
}

/// A filter for [`find`]; unset fields match everything.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Query {
    kind: Option<String>,
    attribute: Option<(String, Value)>,
    near: Option<(Point, f64)>,
    at: Option<String>,
}

impl Query {
    /// Entities of `kind` or a sub-kind.
    pub fn kind(kind: &str) -> Query {
        Query {
            kind: Some(kind.into()),
            ..Query::default()
        }
    }
    /// Any entity.
    pub fn any() -> Query {
        Query::default()
    }
    /// With this attribute value.
    pub fn with(mut self, name: &str, value: impl Into<Value>) -> Query {
        self.attribute = Some((name.into(), value.into()));
        self
    }
    /// Within `radius` [m] of `center`.
    pub fn near(mut self, center: Point, radius: f64) -> Query {
        self.near = Some((center, radius));
        self
    }
    /// In the footprint of location `id`.
    pub fn at(mut self, id: &str) -> Query {
        self.at = Some(id.into());
        self
    }
}

/// The entity with this id.
pub fn get(id: &str) -> Result<Entity, WorldError> {
    wm::get(id).map(entity_in).map_err(WorldError::from)
}

/// Every entity matching `query`, sorted by id.
pub fn find(query: &Query) -> Result<Vec<Entity>, WorldError> {
    let q = wm::Query {
        kind: query.kind.clone(),
        attribute: query.attribute.as_ref().map(|(n, v)| wit::Attribute {
            name: n.clone(),
            value: value_out(v),
        }),
        near: query.near.map(|(c, r)| wm::Sphere {
            center: vec_out(&c.coords),
            radius: r,
        }),
        at: query.at.clone(),
    };
    wm::find(&q)
        .map(|es| es.into_iter().map(entity_in).collect())
        .map_err(WorldError::from)
}

/// Where `item` is: the location whose footprint holds it
/// ([`crate::contract`], "Where an item is"), `None` when it is held or at no location.
/// Where footprints overlap (the rack above the deck), the innermost — the smallest —
/// wins.
pub fn location_of(item: &str) -> Result<Option<String>, WorldError> {
    get(item)?;
    if !relations(Some(crate::contract::HOLDING), None, Some(item)).is_empty() {
        return Ok(None);
    }
    let mut best: Option<(f64, String)> = None;
    for l in find(&Query::kind("location"))? {
        let here = find(&Query::kind("item").at(&l.id))?;
        let volume = l.size.x * l.size.y * l.size.z;
        if here.iter().any(|e| e.id == item) && best.as_ref().is_none_or(|(v, _)| volume < *v) {
            best = Some((volume, l.id));
        }
    }
    Ok(best.map(|(_, id)| id))
}

/// Relations matching each given part.
pub fn relations(name: Option<&str>, subject: Option<&str>, object: Option<&str>) -> Vec<Relation> {
    wm::relations(name, subject, object)
}

/// Whether `name(subject, object)` holds.
pub fn holds(name: &str, subject: &str, object: &str) -> bool {
    !relations(Some(name), Some(subject), Some(object)).is_empty()
}

/// Records a new pose.
pub fn set_pose(id: &str, pose: &Pose) -> Result<(), WorldError> {
    wm::set_pose(id, pose_out(pose)).map_err(WorldError::from)
}

/// Records an attribute value.
pub fn set_attribute(id: &str, name: &str, value: impl Into<Value>) -> Result<(), WorldError> {
    wm::set_attribute(
        id,
        &wit::Attribute {
            name: name.into(),
            value: value_out(&value.into()),
        },
    )
    .map_err(WorldError::from)
}

/// Removes an attribute; returns whether it was set.
pub fn remove_attribute(id: &str, name: &str) -> Result<bool, WorldError> {
    wm::remove_attribute(id, name).map_err(WorldError::from)
}

/// Records `name(subject, object)`.
pub fn relate(name: &str, subject: &str, object: &str) -> Result<(), WorldError> {
    wm::add_relation(&Relation {
        name: name.into(),
        subject: subject.into(),
        object: object.into(),
    })
    .map_err(WorldError::from)
}

/// Removes `name(subject, object)`; returns whether it held.
pub fn unrelate(name: &str, subject: &str, object: &str) -> Result<bool, WorldError> {
    wm::remove_relation(&Relation {
        name: name.into(),
        subject: subject.into(),
        object: object.into(),
    })
    .map_err(WorldError::from)
}

/// Records a newly discovered entity.
pub fn add(entity: &Entity) -> Result<(), WorldError> {
    wm::add_entity(&wm::Entity {
        id: entity.id.clone(),
        kind: entity.kind.clone(),
        pose: pose_out(&entity.pose),
        size: vec_out(&entity.size),
        attributes: entity
            .attributes
            .iter()
            .map(|(n, v)| wit::Attribute {
                name: n.clone(),
                value: value_out(v),
            })
            .collect(),
    })
    .map_err(WorldError::from)
}

/// Records that an entity is gone (with its relations).
pub fn remove(id: &str) -> Result<(), WorldError> {
    wm::remove_entity(id).map_err(WorldError::from)
}
