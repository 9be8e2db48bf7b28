//! Transactions: a change log with a read-through overlay.

use crate::carry::{CarryIndex, carrying};
use crate::entity::{Entity, Relation, Value, validate_id, validate_name};
use crate::error::{Result, WorldError};
use crate::kinds::Kinds;
use crate::math::Isometry;
use crate::model::{View, WorldModel};
use crate::valid::{check_number, normalize_pose};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

#[cfg(test)]
thread_local! {
    /// How many carrying relations `carried_along` looked at (complexity tests).
    pub(crate) static CARRY_VISITS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// One recorded change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "op", rename_all = "kebab-case")]
pub enum Change {
    /// A new entity.
    AddEntity {
        /// The entity.
        entity: Entity,
    },
    /// An entity and its relations removed.
    RemoveEntity {
        /// Its id.
        id: String,
    },
    /// A new pose.
    SetPose {
        /// Entity id.
        id: String,
        /// The pose.
        pose: Isometry,
    },
    /// An attribute set.
    SetAttribute {
        /// Entity id.
        id: String,
        /// Attribute name.
        name: String,
        /// New value.
        value: Value,
    },
    /// An attribute removed.
    RemoveAttribute {
        /// Entity id.
        id: String,
        /// Attribute name.
        name: String,
    },
    /// A relation added.
    AddRelation {
        /// The relation.
        relation: Relation,
    },
    /// A relation removed.
    RemoveRelation {
        /// The relation.
        relation: Relation,
    },
}

impl std::fmt::Display for Change {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Change::AddEntity { entity } => write!(f, "add {} ({})", entity.id, entity.kind),
            Change::RemoveEntity { id } => write!(f, "remove {id}"),
            Change::SetPose { id, pose } => {
                let t = pose.translation.vector;
                write!(f, "{id}.pose = ({:.3}, {:.3}, {:.3})", t.x, t.y, t.z)
            }
            Change::SetAttribute { id, name, value } => write!(f, "{id}.{name} = {value}"),
            Change::RemoveAttribute { id, name } => write!(f, "{id}.{name} removed"),
            Change::AddRelation { relation } => write!(f, "+{relation}"),
            Change::RemoveRelation { relation } => write!(f, "-{relation}"),
        }
    }
}

/// The uncommitted changes of one transaction.
///
/// Every [`ChangeSet::record`] is checked against the model as seen through the
/// transaction, so a change set only ever holds changes that applied cleanly.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChangeSet {
    log: Vec<Change>,
    /// Final state of every entity the transaction touched; `None` = removed.
    entities: BTreeMap<String, Option<Entity>>,
    pub(crate) added: BTreeSet<Relation>,
    /// `added`'s carrying relations by carrier.
    added_carried: CarryIndex,
    removed: BTreeSet<Relation>,
}

type Parts = (
    Vec<Change>,
    BTreeMap<String, Option<Entity>>,
    BTreeSet<Relation>,
    BTreeSet<Relation>,
);

impl ChangeSet {
    /// An empty transaction.
    pub fn new() -> ChangeSet {
        ChangeSet::default()
    }

    /// The changes recorded so far, in order.
    pub fn changes(&self) -> &[Change] {
        &self.log
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.log.is_empty()
    }

    /// The model as this transaction sees it.
    pub fn view<'a>(&'a self, base: &'a WorldModel) -> Overlay<'a> {
        Overlay { base, tx: self }
    }

    pub(crate) fn into_parts(self) -> Parts {
        (self.log, self.entities, self.added, self.removed)
    }

    /// Checks `change` against `base` seen through this transaction and records it.
    /// Returns whether it changed anything (`false` for removing an attribute or a
    /// relation that was not there). On error nothing is recorded.
    ///
    /// Poses are recorded normalised (see [`crate::normalize_pose`]); a value that
    /// breaks the model's rules — in the change itself or in a pose it carries along —
    /// is refused with [`WorldError::InvalidValue`].
    pub fn record(&mut self, base: &WorldModel, change: Change) -> Result<bool> {
        let change = normalized(change)?;
        let changed = self.apply(base, &change)?;
        if changed {
            self.log.push(change);
        }
        Ok(changed)
    }

    fn current(&self, base: &WorldModel, id: &str) -> Result<Entity> {
        self.view(base).entity(id).cloned()
    }

    fn apply(&mut self, base: &WorldModel, change: &Change) -> Result<bool> {
        match change {
            Change::AddEntity { entity } => {
                entity.validate()?;
                base.kinds.check(&entity.kind)?;
                if self.view(base).get(&entity.id).is_some() {
                    return Err(WorldError::AlreadyExists(entity.id.clone()));
                }
                self.entities
                    .insert(entity.id.clone(), Some(entity.clone()));
            }
            Change::RemoveEntity { id } => {
                self.current(base, id)?;
                for r in self.view(base).all_relations() {
                    if &r.subject == id || &r.object == id {
                        self.drop_relation(r);
                    }
                }
                self.entities.insert(id.clone(), None);
            }
            Change::SetPose { id, pose } => {
                let mut e = self.current(base, id)?;
                let view = self.view(base);
                for c in view.carriers_of(id) {
                    let carrier = view.entity(&c)?;
                    let mut moved = e.clone();
                    moved.pose = *pose;
                    if let Some(d) = crate::chain::too_far(&moved, carrier) {
                        return Err(WorldError::InvalidArgument(format!(
                            "{id}.pose: `{c}` carries `{id}`, and the pose is {d:.1} m from it; \
                             what carries an entity is within {} m of it (remove the relation first)",
                            crate::valid::MAX_CARRY_DISTANCE
                        )));
                    }
                }
                let delta = pose * e.pose.inverse();
                // Every carried pose is computed and checked before anything is kept.
                let carried = self.carried_along(base, id, &delta)?;
                e.pose = *pose;
                self.entities.insert(id.clone(), Some(e));
                for c in carried {
                    self.entities.insert(c.id.clone(), Some(c));
                }
            }
            Change::SetAttribute { id, name, value } => {
                validate_name("attribute", name)?;
                if let Value::Number(v) = value {
                    check_number(id, name, *v)?;
                }
                let mut e = self.current(base, id)?;
                e.attributes.insert(name.clone(), value.clone());
                self.entities.insert(id.clone(), Some(e));
            }
            Change::RemoveAttribute { id, name } => {
                let mut e = self.current(base, id)?;
                if e.attributes.remove(name).is_none() {
                    return Ok(false);
                }
                self.entities.insert(id.clone(), Some(e));
            }
            Change::AddRelation { relation } => {
                check_relation(&self.view(base), relation)?;
                self.removed.remove(relation);
                if !base.holds(relation) {
                    self.added_carried.insert(relation);
                    self.added.insert(relation.clone());
                }
            }
            Change::RemoveRelation { relation } => {
                if !self.view(base).holds(relation) {
                    return Ok(false);
                }
                self.drop_relation(relation.clone());
            }
        }
        Ok(true)
    }

    /// Everything rigidly carried by `id`, transitively — entities `attached` to it and
    /// entities it is `holding` — moved by `delta` (world frame), each once. Visits only
    /// the carrying relations of the entities it moves (the carrier indexes); refuses
    /// if a moved pose breaks the model's rules.
    fn carried_along(&self, base: &WorldModel, id: &str, delta: &Isometry) -> Result<Vec<Entity>> {
        let view = self.view(base);
        let what = format!("pose (carried along by `{id}`)");
        let mut todo = vec![id.to_string()];
        let mut moved = BTreeSet::from([id.to_string()]);
        let mut out = Vec::new();
        while let Some(parent) = todo.pop() {
            let relations = base
                .carried
                .of(&parent)
                .filter(|r| !self.removed.contains(*r))
                .chain(self.added_carried.of(&parent));
            for r in relations {
                #[cfg(test)]
                CARRY_VISITS.with(|n| n.set(n.get() + 1));
                let Some((_, child)) = carrying(r) else {
                    continue;
                };
                if !moved.insert(child.to_string()) {
                    continue;
                }
                if let Some(e) = view.get(child) {
                    let mut e = e.clone();
                    e.pose = normalize_pose(child, &what, &(delta * e.pose))?;
                    out.push(e);
                    todo.push(child.to_string());
                }
            }
        }
        Ok(out)
    }

    fn drop_relation(&mut self, r: Relation) {
        self.added_carried.remove(&r);
        self.added.remove(&r);
        self.removed.insert(r);
    }
}

/// `change` with its poses normalised, or why one is refused.
fn normalized(change: Change) -> Result<Change> {
    Ok(match change {
        Change::AddEntity { mut entity } => {
            entity.pose = normalize_pose(&entity.id, "pose", &entity.pose)?;
            Change::AddEntity { entity }
        }
        Change::SetPose { id, pose } => {
            let pose = normalize_pose(&id, "pose", &pose)?;
            Change::SetPose { id, pose }
        }
        other => other,
    })
}

fn check_relation(view: &Overlay<'_>, r: &Relation) -> Result<()> {
    validate_name("relation", &r.name)?;
    validate_id(&r.subject)?;
    validate_id(&r.object)?;
    if r.subject == r.object {
        return Err(WorldError::InvalidArgument(format!(
            "relation {r} relates `{}` to itself",
            r.subject
        )));
    }
    let (subject, object) = (view.entity(&r.subject)?, view.entity(&r.object)?);
    if let Some((carrier, carried)) = carrying(r) {
        let (above, cycle) = view.carriers_above(carrier, carried);
        if cycle {
            return Err(WorldError::InvalidArgument(format!(
                "relation {r}: `{carried}` already carries `{carrier}`; nothing carries itself"
            )));
        }
        let depth = above + 1 + view.carried_below(carried);
        if depth > crate::chain::MAX_CARRY_DEPTH && !view.holds(r) {
            return Err(WorldError::InvalidArgument(format!(
                "relation {r}: it would make a chain of carriers {depth} deep; chains are at most {} deep",
                crate::chain::MAX_CARRY_DEPTH
            )));
        }
        if let Some(d) = crate::chain::too_far(subject, object) {
            return Err(WorldError::InvalidArgument(format!(
                "relation {r}: `{}` and `{}` are {d:.1} m apart; what carries an entity is within {} m of it",
                r.subject,
                r.object,
                crate::valid::MAX_CARRY_DISTANCE
            )));
        }
    }
    Ok(())
}

/// A world model seen through an uncommitted transaction.
#[derive(Debug, Clone, Copy)]
pub struct Overlay<'a> {
    base: &'a WorldModel,
    tx: &'a ChangeSet,
}

impl Overlay<'_> {
    /// The model and the transaction it is seen through.
    pub(crate) fn parts(&self) -> (&WorldModel, &ChangeSet) {
        (self.base, self.tx)
    }

    /// What `id` carries directly, through the transaction.
    pub(crate) fn carried_by(&self, id: &str) -> Vec<String> {
        self.base
            .carried
            .of(id)
            .filter(|r| !self.tx.removed.contains(*r))
            .chain(self.tx.added_carried.of(id))
            .filter_map(|r| carrying(r).map(|(_, child)| child.to_string()))
            .collect()
    }
}

impl View for Overlay<'_> {
    fn kinds(&self) -> &Kinds {
        &self.base.kinds
    }

    fn get(&self, id: &str) -> Option<&Entity> {
        match self.tx.entities.get(id) {
            Some(touched) => touched.as_ref(),
            None => self.base.entities.get(id),
        }
    }

    fn entities(&self) -> Vec<&Entity> {
        let ids: BTreeSet<&String> = self
            .base
            .entities
            .keys()
            .chain(self.tx.entities.keys())
            .collect();
        ids.into_iter().filter_map(|id| self.get(id)).collect()
    }

    fn holds(&self, r: &Relation) -> bool {
        self.tx.added.contains(r) || (self.base.holds(r) && !self.tx.removed.contains(r))
    }

    fn all_relations(&self) -> Vec<Relation> {
        let all: BTreeSet<&Relation> = self
            .base
            .relations
            .iter()
            .filter(|r| !self.tx.removed.contains(*r))
            .chain(self.tx.added.iter())
            .collect();
        all.into_iter().cloned().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ATTACHED, HOLDING, MAX_CARRY_DEPTH, Query, math::Isometry};

    fn world() -> WorldModel {
        let mut w = WorldModel::new();
        w.insert(
            Entity::new("TABLE", "table")
                .at(Isometry::translation(1.0, 0.0, 0.8))
                .sized(1.0, 0.6, 0.5),
        )
        .unwrap();
        w.insert(
            Entity::new("BOX-1", "box")
                .at(Isometry::translation(1.2, 0.1, 0.875))
                .sized(0.3, 0.2, 0.15),
        )
        .unwrap();
        w.insert(Entity::new("robot", "robot")).unwrap();
        w
    }

    #[test]
    fn a_carrying_relation_to_a_far_entity_is_refused() {
        let mut w = world();
        // Far out but inside the bounds: carried along, the next drive would leave them.
        w.insert(Entity::new("FAR", "box").at(Isometry::translation(9_999.0, 0.0, 0.0)))
            .unwrap();
        for r in [
            Relation::new("attached", "FAR", "robot"),
            Relation::new("holding", "robot", "FAR"),
        ] {
            let e = ChangeSet::new()
                .record(
                    &w,
                    Change::AddRelation {
                        relation: r.clone(),
                    },
                )
                .unwrap_err();
            assert!(e.to_string().contains("9999.0 m apart"), "{r}: {e}");
        }
        // Any other relation may relate entities at any distance.
        let mut tx = ChangeSet::new();
        tx.record(
            &w,
            Change::AddRelation {
                relation: Relation::new("seen-by", "FAR", "robot"),
            },
        )
        .unwrap();
    }

    #[test]
    fn a_carried_entity_cannot_be_posed_far_from_its_carrier_nor_chains_grow_deep_or_round() {
        let mut w = world();
        w.relate(Relation::new(HOLDING, "robot", "BOX-1")).unwrap();
        // Moved far while carried: the next drive could carry it out of the world.
        let far = Change::SetPose {
            id: "BOX-1".into(),
            pose: Isometry::translation(9_000.0, 0.0, 0.0),
        };
        let e = ChangeSet::new().record(&w, far.clone()).unwrap_err();
        assert!(e.to_string().contains("`robot` carries `BOX-1`"), "{e}");
        // Near by, or once released, it may go anywhere.
        let near = Change::SetPose {
            id: "BOX-1".into(),
            pose: Isometry::translation(1.0, 0.0, 1.0),
        };
        ChangeSet::new().record(&w, near).unwrap();
        let mut tx = ChangeSet::new();
        tx.record(
            &w,
            Change::RemoveRelation {
                relation: Relation::new(HOLDING, "robot", "BOX-1"),
            },
        )
        .unwrap();
        tx.record(&w, far).unwrap();

        // A chain of carriers, each 5 m from the last, stops at MAX_CARRY_DEPTH.
        let mut w = world();
        let mut last = "robot".to_string();
        let mut refused = None;
        for k in 0..MAX_CARRY_DEPTH + 2 {
            let id = format!("LINK-{k}");
            w.insert(Entity::new(&id, "box").at(Isometry::translation(
                5.0 * (k + 1) as f64,
                0.0,
                0.0,
            )))
            .unwrap();
            match w.relate(Relation::new(ATTACHED, &id, &last)) {
                Ok(_) => last = id,
                Err(e) => {
                    refused = Some((k, e.to_string()));
                    break;
                }
            }
        }
        let (k, e) = refused.expect("the chain was refused");
        assert_eq!(k, MAX_CARRY_DEPTH, "{e}");
        assert!(e.contains("chains are at most"), "{e}");
        // Nothing carries itself, however long the way round.
        let e = w
            .relate(Relation::new(ATTACHED, "robot", "LINK-2"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("already carries"), "{e}");
    }

    #[test]
    fn reads_see_own_changes_and_commit_applies_them() {
        let mut w = world();
        let mut tx = ChangeSet::new();
        let moved = Isometry::translation(5.0, 5.0, 0.0);
        tx.record(
            &w,
            Change::SetPose {
                id: "BOX-1".into(),
                pose: moved,
            },
        )
        .unwrap();
        let held = Relation::new("holding", "robot", "BOX-1");
        tx.record(
            &w,
            Change::AddRelation {
                relation: held.clone(),
            },
        )
        .unwrap();
        let v = tx.view(&w);
        assert_eq!(v.get("BOX-1").unwrap().pose, moved);
        assert!(v.holds(&held));
        assert!(v.find(&Query::kind("item").at("TABLE")).unwrap().is_empty());
        assert_eq!(w.find(&Query::kind("item").at("TABLE")).unwrap().len(), 1);
        w.commit(&tx).unwrap();
        assert!(w.holds(&held));
        assert_eq!(w.revision(), 4);
    }

    #[test]
    fn a_failing_change_is_not_recorded() {
        let w = world();
        let mut tx = ChangeSet::new();
        let nan = Isometry::translation(f64::NAN, 0.0, 0.0);
        assert!(matches!(
            tx.record(
                &w,
                Change::SetPose {
                    id: "BOX-1".into(),
                    pose: nan
                }
            ),
            Err(WorldError::InvalidValue { .. })
        ));
        assert!(matches!(
            tx.record(&w, Change::RemoveEntity { id: "NOPE".into() }),
            Err(WorldError::NotFound(_))
        ));
        assert!(tx.is_empty());
    }

    #[test]
    fn removing_an_entity_removes_its_relations() {
        let mut w = world();
        let held = Relation::new("holding", "robot", "BOX-1");
        w.relate(held.clone()).unwrap();
        let mut tx = ChangeSet::new();
        tx.record(&w, Change::RemoveEntity { id: "BOX-1".into() })
            .unwrap();
        assert!(tx.view(&w).all_relations().is_empty());
        w.commit(&tx).unwrap();
        assert!(!w.holds(&held));
        assert!(w.get("BOX-1").is_none());
    }

    #[test]
    fn commit_rechecks_against_the_current_model() {
        let mut w = world();
        let mut tx = ChangeSet::new();
        tx.record(
            &w,
            Change::SetAttribute {
                id: "BOX-1".into(),
                name: "full".into(),
                value: true.into(),
            },
        )
        .unwrap();
        let mut other = ChangeSet::new();
        other
            .record(&w, Change::RemoveEntity { id: "BOX-1".into() })
            .unwrap();
        w.commit(&other).unwrap();
        let before = w.clone();
        assert!(matches!(w.commit(&tx), Err(WorldError::NotFound(_))));
        assert_eq!(w, before);
    }

    #[test]
    fn moving_a_carrier_moves_what_it_carries() {
        let mut w = world();
        w.insert(Entity::new("RACK", "rack").at(Isometry::translation(-0.3, 0.0, 0.6)))
            .unwrap();
        w.insert(Entity::new("BOX-2", "box").at(Isometry::translation(-0.3, 0.1, 0.7)))
            .unwrap();
        w.relate(Relation::new(ATTACHED, "RACK", "robot")).unwrap();
        w.relate(Relation::new(ATTACHED, "BOX-2", "RACK")).unwrap();
        w.relate(Relation::new(HOLDING, "robot", "BOX-1")).unwrap();
        let mut tx = ChangeSet::new();
        let drive = Isometry::new(
            crate::math::Vector::new(2.0, 1.0, 0.0),
            crate::math::Vector::z() * 0.5,
        );
        tx.record(
            &w,
            Change::SetPose {
                id: "robot".into(),
                pose: drive,
            },
        )
        .unwrap();
        let rel = |w: &dyn View, id: &str| {
            w.get("robot").unwrap().pose.inverse() * w.get(id).unwrap().pose
        };
        let before: Vec<_> = ["RACK", "BOX-2", "BOX-1"]
            .iter()
            .map(|id| rel(&w, id))
            .collect();
        w.commit(&tx).unwrap();
        for (id, b) in ["RACK", "BOX-2", "BOX-1"].iter().zip(before) {
            let now = rel(&w, id);
            assert!(
                (now.translation.vector - b.translation.vector).norm() < 1e-12,
                "{id}"
            );
        }
        // The table is not carried.
        assert_eq!(
            w.get("TABLE").unwrap().pose,
            Isometry::translation(1.0, 0.0, 0.8)
        );
        // One change recorded; the carried poses follow from it on replay.
        assert_eq!(tx.changes().len(), 1);
    }

    #[test]
    fn changes_serialise() {
        let c = Change::SetAttribute {
            id: "B".into(),
            name: "full".into(),
            value: true.into(),
        };
        let s = serde_json::to_string(&c).unwrap();
        assert_eq!(
            s,
            r#"{"op":"set-attribute","id":"B","name":"full","value":true}"#
        );
    }

    /// A move visits each carried entity's carrying relations once, however many
    /// other relations the model has: 20 000 boxes on the robot, 20 000 other
    /// relations, one drive.
    #[test]
    fn a_move_is_linear_in_what_it_carries() {
        const N: usize = 20_000;
        let mut w = WorldModel::new();
        w.insert(Entity::new("robot", "robot")).unwrap();
        w.insert(Entity::new("SHELF", "shelf")).unwrap();
        let mut tx = ChangeSet::new();
        for i in 0..N {
            let id = format!("BOX-{i}");
            let entity = Entity::new(&id, "box").at(Isometry::translation(0.0, 0.0, 1.0));
            tx.record(&w, Change::AddEntity { entity }).unwrap();
            for (name, subject, object) in [(ATTACHED, &*id, "robot"), ("near", &*id, "SHELF")] {
                let relation = Relation::new(name, subject, object);
                tx.record(&w, Change::AddRelation { relation }).unwrap();
            }
        }
        w.commit(&tx).unwrap();
        CARRY_VISITS.with(|n| n.set(0));
        let drive = Isometry::new(
            crate::math::Vector::new(2.0, 1.0, 0.0),
            crate::math::Vector::z() * 0.5,
        );
        let mut tx = ChangeSet::new();
        tx.record(
            &w,
            Change::SetPose {
                id: "robot".into(),
                pose: drive,
            },
        )
        .unwrap();
        assert_eq!(
            CARRY_VISITS.with(|n| n.get()),
            N,
            "one visit per carried box"
        );
        w.commit(&tx).unwrap();
        // `commit` replays the change once more.
        assert_eq!(CARRY_VISITS.with(|n| n.get()), 2 * N);
        let b = w.get("BOX-7").unwrap().pose.translation.vector;
        assert!(
            (b - crate::math::Vector::new(2.0, 1.0, 1.0)).norm() < 1e-12,
            "{b}"
        );
    }
}
