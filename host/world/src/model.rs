//! The committed world model and the read interface it shares with overlays.

use crate::carry::CarryIndex;
use crate::change::{Change, ChangeSet};
use crate::entity::{Entity, Relation};
use crate::error::{Result, WorldError};
use crate::journal::{Committed, Journal};
use crate::kinds::Kinds;
use crate::query::Query;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// Read access to a world model, committed or seen through a transaction.
pub trait View {
    /// The kind hierarchy.
    fn kinds(&self) -> &Kinds;
    /// The entity with this id.
    fn get(&self, id: &str) -> Option<&Entity>;
    /// Every entity, sorted by id.
    fn entities(&self) -> Vec<&Entity>;
    /// Whether the relation holds.
    fn holds(&self, relation: &Relation) -> bool;
    /// Every relation, sorted.
    fn all_relations(&self) -> Vec<Relation>;

    /// The entity with this id, or `NotFound`.
    fn entity(&self, id: &str) -> Result<&Entity> {
        self.get(id).ok_or_else(|| WorldError::NotFound(id.into()))
    }

    /// Entities matching the query, sorted by id.
    fn find(&self, query: &Query) -> Result<Vec<&Entity>> {
        query.check(self.kinds())?;
        let location = match &query.at {
            Some(id) => Some(self.entity(id)?),
            None => None,
        };
        Ok(self
            .entities()
            .into_iter()
            .filter(|e| query.matches(self.kinds(), e, location))
            .collect())
    }

    /// Relations matching each given part, sorted.
    fn relations(
        &self,
        name: Option<&str>,
        subject: Option<&str>,
        object: Option<&str>,
    ) -> Vec<Relation> {
        self.all_relations()
            .into_iter()
            .filter(|r| {
                name.is_none_or(|n| r.name == n)
                    && subject.is_none_or(|s| r.subject == s)
                    && object.is_none_or(|o| r.object == o)
            })
            .collect()
    }
}

/// The committed world model.
///
/// With a [`Journal`] attached ([`WorldModel::set_journal`]) every commit is made durable
/// before it applies. A clone is a detached copy: it has no journal (planners and
/// previews clone the model and must not write to the state database).
#[derive(Default)]
pub struct WorldModel {
    pub(crate) kinds: Kinds,
    pub(crate) entities: BTreeMap<String, Entity>,
    pub(crate) relations: BTreeSet<Relation>,
    /// `relations`' carrying ones by carrier, kept in step by `commit`.
    pub(crate) carried: CarryIndex,
    revision: u64,
    journal: Option<Arc<dyn Journal>>,
}

impl Clone for WorldModel {
    fn clone(&self) -> Self {
        WorldModel {
            kinds: self.kinds.clone(),
            entities: self.entities.clone(),
            relations: self.relations.clone(),
            carried: self.carried.clone(),
            revision: self.revision,
            journal: None,
        }
    }
}

/// Equal content and revision (the journal is not part of the model).
impl PartialEq for WorldModel {
    fn eq(&self, other: &Self) -> bool {
        self.revision == other.revision
            && self.kinds == other.kinds
            && self.entities == other.entities
            && self.relations == other.relations
    }
}

impl std::fmt::Debug for WorldModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorldModel")
            .field("kinds", &self.kinds)
            .field("entities", &self.entities)
            .field("relations", &self.relations)
            .field("revision", &self.revision)
            .field("journal", &self.journal.is_some())
            .finish()
    }
}

impl WorldModel {
    /// An empty model with the default kinds.
    pub fn new() -> WorldModel {
        WorldModel::default()
    }

    /// An empty model with these kinds.
    pub fn with_kinds(kinds: Kinds) -> WorldModel {
        WorldModel {
            kinds,
            ..WorldModel::default()
        }
    }

    /// Mutable access to the kinds, to define scenario-specific ones.
    pub fn kinds_mut(&mut self) -> &mut Kinds {
        &mut self.kinds
    }

    /// How many entities the model holds.
    pub fn len(&self) -> usize {
        self.entities.len()
    }

    /// What the model's entities cost to keep, about ([`Entity::approx_bytes`]).
    pub fn approx_bytes(&self) -> usize {
        self.entities.values().map(Entity::approx_bytes).sum()
    }

    /// Whether the model holds no entity.
    pub fn is_empty(&self) -> bool {
        self.entities.is_empty()
    }

    /// How many transactions have been committed.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Sets the revision: for a model rebuilt from stored rows, whose next commit
    /// continues the stored numbering.
    pub fn set_revision(&mut self, revision: u64) {
        self.revision = revision;
    }

    /// Makes every later commit durable in `journal` first.
    pub fn set_journal(&mut self, journal: Arc<dyn Journal>) {
        self.journal = Some(journal);
    }

    /// The journal commits are made durable in, if any (to chain another after it).
    pub fn journal(&self) -> Option<Arc<dyn Journal>> {
        self.journal.clone()
    }

    /// Adds an entity outside any skill (scenario set-up).
    pub fn insert(&mut self, entity: Entity) -> Result<()> {
        self.apply(Change::AddEntity { entity }).map(|_| ())
    }

    /// Adds a relation outside any skill (scenario set-up).
    pub fn relate(&mut self, relation: Relation) -> Result<()> {
        self.apply(Change::AddRelation { relation }).map(|_| ())
    }

    /// Applies one change outside any skill as a transaction of its own (a correction
    /// from what the robot senses, an operator's edit): checked, made durable in the
    /// journal first, then applied — or, on any error, nothing changes. Returns the
    /// applied changes (none when it changed nothing).
    pub fn apply(&mut self, change: Change) -> Result<Vec<Change>> {
        let mut tx = ChangeSet::new();
        tx.record(self, change)?;
        self.commit(&tx)
    }

    /// Applies a transaction atomically: its changes are replayed and checked against
    /// the model as it is now (another transaction may have committed meanwhile); if
    /// any fails, nothing changes. Returns the applied changes.
    pub fn commit(&mut self, tx: &ChangeSet) -> Result<Vec<Change>> {
        let mut fresh = ChangeSet::new();
        for change in tx.changes() {
            fresh.record(self, change.clone())?;
        }
        let (log, entities, added, removed) = fresh.into_parts();
        if log.is_empty() {
            return Ok(log);
        }
        if let Some(j) = &self.journal {
            j.write(&Committed {
                revision: self.revision + 1,
                changes: &log,
                entities: &entities,
                added: &added,
                removed: &removed,
            })
            .map_err(WorldError::Journal)?;
        }
        for (id, e) in entities {
            match e {
                Some(e) => self.entities.insert(id, e),
                None => self.entities.remove(&id),
            };
        }
        for r in &removed {
            self.relations.remove(r);
            self.carried.remove(r);
        }
        for r in added {
            self.carried.insert(&r);
            self.relations.insert(r);
        }
        self.revision += 1;
        Ok(log)
    }
}

impl View for WorldModel {
    fn kinds(&self) -> &Kinds {
        &self.kinds
    }
    fn get(&self, id: &str) -> Option<&Entity> {
        self.entities.get(id)
    }
    fn entities(&self) -> Vec<&Entity> {
        self.entities.values().collect()
    }
    fn holds(&self, relation: &Relation) -> bool {
        self.relations.contains(relation)
    }
    fn all_relations(&self) -> Vec<Relation> {
        self.relations.iter().cloned().collect()
    }
}
