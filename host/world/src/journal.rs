//! Durable commits: a [`Journal`] makes each transaction durable before the model applies
//! it, and a [`Snapshot`] is the whole model as plain data (export, import, start-up).

use crate::change::Change;
use crate::entity::{Entity, Relation};
use crate::error::{Result, WorldError};
use crate::kinds::Kinds;
use crate::model::{View, WorldModel};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// One transaction as it is about to apply.
#[derive(Debug)]
pub struct Committed<'a> {
    /// The model's revision once it applied.
    pub revision: u64,
    /// Its changes, in order.
    pub changes: &'a [Change],
    /// The final state of every entity it touched (`None`: removed).
    pub entities: &'a BTreeMap<String, Option<Entity>>,
    /// Relations it added.
    pub added: &'a BTreeSet<Relation>,
    /// Relations it removed (incl. those of removed entities).
    pub removed: &'a BTreeSet<Relation>,
}

/// Where committed transactions are made durable (a state database).
///
/// [`WorldModel::commit`] calls [`Journal::write`] after every check passed and before
/// anything in memory changes; if it fails, the commit fails and the model stays as it
/// was, so memory never runs ahead of what is durable.
pub trait Journal: Send + Sync {
    /// Makes `tx` durable, or says why it could not.
    fn write(&self, tx: &Committed<'_>) -> std::result::Result<(), String>;
}

/// A whole world model as plain data: kinds, entities, relations and revision. The
/// format of `skillhost world export` and `serve --load-world`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// Every kind but `entity`, with its parent.
    pub kinds: BTreeMap<String, String>,
    /// Every entity, sorted by id.
    pub entities: Vec<Entity>,
    /// Every relation, sorted.
    pub relations: Vec<Relation>,
    /// Committed transactions so far.
    pub revision: u64,
}

impl WorldModel {
    /// The model as a [`Snapshot`].
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            kinds: self.kinds.parents(),
            entities: self.entities().into_iter().cloned().collect(),
            relations: self.all_relations(),
            revision: self.revision(),
        }
    }

    /// Rebuilds a model from a snapshot, checking it like any other input: kinds form
    /// one tree, entities are valid and of known kinds, relations join existing
    /// entities. The error names the first thing wrong.
    pub fn from_snapshot(s: &Snapshot) -> Result<WorldModel> {
        let mut kinds = Kinds::default();
        // Parents before children, whatever order the file lists them in.
        let mut pending: Vec<(&String, &String)> = s.kinds.iter().collect();
        while !pending.is_empty() {
            let (ready, rest): (Vec<_>, Vec<_>) =
                pending.into_iter().partition(|(_, p)| kinds.contains(p));
            if ready.is_empty() {
                let (k, p) = rest[0];
                return Err(WorldError::InvalidArgument(format!(
                    "snapshot: kind `{k}` has parent `{p}`, which is not defined (or is in a cycle)"
                )));
            }
            for (k, p) in ready {
                kinds
                    .define(k, p)
                    .map_err(|e| snapshot_error("kind", k, e))?;
            }
            pending = rest;
        }
        let mut model = WorldModel::with_kinds(kinds);
        for e in &s.entities {
            model
                .insert(e.clone())
                .map_err(|err| snapshot_error("entity", &e.id, err))?;
        }
        for r in &s.relations {
            model
                .relate(r.clone())
                .map_err(|err| snapshot_error("relation", &r.to_string(), err))?;
        }
        model.set_revision(s.revision);
        Ok(model)
    }
}

fn snapshot_error(what: &str, which: &str, e: WorldError) -> WorldError {
    WorldError::InvalidArgument(format!("snapshot: {what} `{which}`: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::change::ChangeSet;
    use parking_lot::Mutex;
    use std::sync::Arc;

    /// Remembers what it was given; refuses while `refuse` is set.
    #[derive(Default)]
    struct Recorder {
        seen: Mutex<Vec<(u64, usize)>>,
        refuse: Mutex<bool>,
    }

    impl Journal for Recorder {
        fn write(&self, tx: &Committed<'_>) -> std::result::Result<(), String> {
            if *self.refuse.lock() {
                return Err("disk full".into());
            }
            self.seen.lock().push((tx.revision, tx.changes.len()));
            Ok(())
        }
    }

    fn two_boxes() -> WorldModel {
        let mut w = WorldModel::new();
        w.insert(Entity::new("SHELF", "shelf")).unwrap();
        w.insert(Entity::new("BOX-1", "box").with("full", true))
            .unwrap();
        w.relate(Relation::new("on", "BOX-1", "SHELF")).unwrap();
        w
    }

    fn set_full(w: &WorldModel, full: bool) -> ChangeSet {
        let mut tx = ChangeSet::new();
        tx.record(
            w,
            Change::SetAttribute {
                id: "BOX-1".into(),
                name: "full".into(),
                value: full.into(),
            },
        )
        .unwrap();
        tx
    }

    #[test]
    fn a_refused_write_leaves_the_model_as_it_was() {
        let mut w = two_boxes();
        let j = Arc::new(Recorder::default());
        w.set_journal(j.clone());
        w.commit(&set_full(&w, false)).unwrap();
        assert_eq!(*j.seen.lock(), vec![(4, 1)]);
        *j.refuse.lock() = true;
        let before = w.clone();
        let err = w.commit(&set_full(&w, true)).unwrap_err();
        assert!(
            matches!(err, WorldError::Journal(ref m) if m == "disk full"),
            "{err}"
        );
        assert_eq!(w, before);
        assert_eq!(w.revision(), 4);
    }

    #[test]
    fn a_clone_has_no_journal() {
        let mut w = two_boxes();
        let j = Arc::new(Recorder::default());
        w.set_journal(j.clone());
        let mut copy = w.clone();
        copy.commit(&set_full(&copy, false)).unwrap();
        assert!(j.seen.lock().is_empty());
    }

    #[test]
    fn snapshots_round_trip_and_bad_ones_are_named() {
        let mut w = WorldModel::new();
        w.kinds_mut().define("klt", "box").unwrap();
        w.kinds_mut().define("blue-klt", "klt").unwrap();
        w.insert(Entity::new("B", "blue-klt")).unwrap();
        let s = w.snapshot();
        let json = serde_json::to_string(&s).unwrap();
        let back = WorldModel::from_snapshot(&serde_json::from_str(&json).unwrap()).unwrap();
        assert_eq!(back, w);

        let mut bad = s.clone();
        bad.kinds.insert("x".into(), "nope".into());
        let e = WorldModel::from_snapshot(&bad).unwrap_err().to_string();
        assert!(e.contains("kind `x` has parent `nope`"), "{e}");
        let mut bad = s.clone();
        bad.relations.push(Relation::new("on", "B", "GHOST"));
        let e = WorldModel::from_snapshot(&bad).unwrap_err().to_string();
        assert!(e.contains("relation") && e.contains("GHOST"), "{e}");
    }
}
