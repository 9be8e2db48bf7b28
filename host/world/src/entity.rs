//! Entities, attribute values and relations, with the checks every write passes.

use crate::error::{Result, WorldError};
use crate::math::{Isometry, Vector};
use crate::valid::{check_number, check_size, normalize_pose};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub use skillhost_contract::Value;

/// A thing the robot knows about.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entity {
    /// Unique id.
    pub id: String,
    /// Kind (see [`crate::Kinds`]).
    pub kind: String,
    /// Pose in the world frame. For a location: centre of its footprint at the height
    /// of its surface.
    pub pose: Isometry,
    /// Extents along the entity's own axes [m].
    pub size: Vector,
    /// Attributes by name.
    #[serde(default)]
    pub attributes: BTreeMap<String, Value>,
}

impl Entity {
    /// What the entity costs to keep, about [bytes]: its texts exactly, a pose, a size
    /// and each number or truth value at a fixed price.
    pub fn approx_bytes(&self) -> usize {
        self.id.len()
            + self.kind.len()
            + 80
            + self
                .attributes
                .iter()
                .map(|(n, v)| Entity::attribute_bytes(n, v))
                .sum::<usize>()
    }

    /// What attribute `name` = `value` adds to [`Entity::approx_bytes`].
    pub fn attribute_bytes(name: &str, value: &Value) -> usize {
        let v = match value {
            Value::Text(t) => t.len(),
            _ => 8,
        };
        name.len() + v + 16
    }

    /// An entity at the origin with zero size and no attributes.
    pub fn new(id: &str, kind: &str) -> Entity {
        Entity {
            id: id.into(),
            kind: kind.into(),
            pose: Isometry::identity(),
            size: Vector::zeros(),
            attributes: BTreeMap::new(),
        }
    }

    /// Sets the pose (builder style).
    pub fn at(mut self, pose: Isometry) -> Entity {
        self.pose = pose;
        self
    }

    /// Sets the size (builder style).
    pub fn sized(mut self, x: f64, y: f64, z: f64) -> Entity {
        self.size = Vector::new(x, y, z);
        self
    }

    /// Sets an attribute (builder style).
    pub fn with(mut self, name: &str, value: impl Into<Value>) -> Entity {
        self.attributes.insert(name.into(), value.into());
        self
    }

    /// The attribute's value, if set.
    pub fn attribute(&self, name: &str) -> Option<&Value> {
        self.attributes.get(name)
    }

    /// Checks id, pose, size, attribute names and values (not the kind: see
    /// [`crate::Kinds::check`]); see [`crate::normalize_pose`] for the pose rules.
    pub fn validate(&self) -> Result<()> {
        validate_id(&self.id)?;
        normalize_pose(&self.id, "pose", &self.pose)?;
        check_size(&self.id, &self.size)?;
        for (name, value) in &self.attributes {
            validate_name("attribute", name).map_err(|e| context(e, &self.id))?;
            if let Value::Number(v) = value {
                check_number(&self.id, name, *v)?;
            }
        }
        Ok(())
    }
}

fn context(e: WorldError, id: &str) -> WorldError {
    match e {
        WorldError::InvalidArgument(m) => {
            WorldError::InvalidArgument(format!("entity `{id}`: {m}"))
        }
        other => other,
    }
}

/// A directed relation `name(subject, object)`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Relation {
    /// Relation name.
    pub name: String,
    /// Subject entity id.
    pub subject: String,
    /// Object entity id.
    pub object: String,
}

impl Relation {
    /// `name(subject, object)`.
    pub fn new(name: &str, subject: &str, object: &str) -> Relation {
        Relation {
            name: name.into(),
            subject: subject.into(),
            object: object.into(),
        }
    }
}

impl std::fmt::Display for Relation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}({}, {})", self.name, self.subject, self.object)
    }
}

/// Checks an entity id: 1–64 characters from `A-Z a-z 0-9 - _ .`.
pub fn validate_id(id: &str) -> Result<()> {
    let ok = !id.is_empty()
        && id.len() <= 64
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if ok {
        Ok(())
    } else {
        Err(WorldError::InvalidArgument(format!(
            "entity id {id:?} must be 1-64 characters from A-Z a-z 0-9 - _ ."
        )))
    }
}

/// Checks a kebab-case name (attribute, relation, kind): 1–64 characters from
/// `a-z 0-9 -`, starting with a letter.
pub fn validate_name(what: &str, name: &str) -> Result<()> {
    let ok = name.len() <= 64
        && name.starts_with(|c: char| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
    if ok {
        Ok(())
    } else {
        Err(WorldError::InvalidArgument(format!(
            "{what} name {name:?} must be kebab-case (a-z, 0-9, -), starting with a letter"
        )))
    }
}
