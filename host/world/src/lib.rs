//! The skill-centred world model.
//!
//! [`WorldModel`] holds entities (id, kind, pose, size, attributes) and named relations
//! between them. Nothing changes it directly during a skill: a skill's writes go into a
//! [`ChangeSet`], which reads through to the model ([`Overlay`]) so the skill sees its
//! own uncommitted changes, and which [`WorldModel::commit`] applies all at once — or
//! not at all.
//!
//! ```
//! use skillhost_world::{Change, ChangeSet, Entity, View, WorldModel};
//! let mut world = WorldModel::new();
//! world.insert(Entity::new("BOX-1", "box")).unwrap();
//! let mut tx = ChangeSet::new();
//! tx.record(&world, Change::SetAttribute {
//!     id: "BOX-1".into(), name: "full".into(), value: true.into(),
//! }).unwrap();
//! assert_eq!(tx.view(&world).get("BOX-1").unwrap().attribute("full"), Some(&true.into()));
//! assert_eq!(world.get("BOX-1").unwrap().attribute("full"), None); // not yet committed
//! world.commit(&tx).unwrap();
//! assert_eq!(world.get("BOX-1").unwrap().attribute("full"), Some(&true.into()));
//! ```

#![deny(missing_docs)]

mod carry;
mod chain;
mod change;
mod entity;
mod error;
mod journal;
mod kinds;
mod model;
mod query;
mod valid;

pub use chain::MAX_CARRY_DEPTH;
pub use change::{Change, ChangeSet, Overlay};
pub use entity::{Entity, Relation, Value, validate_id, validate_name};
pub use error::{Result, WorldError};
pub use journal::{Committed, Journal, Snapshot};
pub use kinds::Kinds;
pub use model::{View, WorldModel};
pub use query::{Query, Sphere};
pub use skillhost_contract::{ATTACHED, HOLDING};
pub use valid::{
    MAX_CARRY_DISTANCE, MAX_COORDINATE, MAX_EXTENT, ROTATION_TOLERANCE, normalize_pose,
    validate_pose,
};

/// Geometry aliases (nalgebra, f64).
pub mod math {
    /// A 3-D vector [m].
    pub type Vector = nalgebra::Vector3<f64>;
    /// A 3-D point [m].
    pub type Point = nalgebra::Point3<f64>;
    /// A rigid pose.
    pub type Isometry = nalgebra::Isometry3<f64>;
}
