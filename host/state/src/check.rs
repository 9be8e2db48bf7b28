//! `skillhost state check`: is the stored world exactly its base replayed through the
//! change log, and is every row valid? Each problem is reported with where it is.

use crate::restore::{self, RawWorld};
use crate::world::BASE;
use crate::{StateDb, StateError};
use rusqlite::OptionalExtension;
use skillhost_world::{Change, ChangeSet, Entity, Relation, View, WorldModel};
use std::collections::{BTreeMap, BTreeSet};

/// What [`StateDb::inspect`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// The stored world's revision.
    pub revision: u64,
    /// How many logged transactions there are.
    pub transactions: usize,
    /// Everything wrong, each naming the row, transaction or entity; empty when the
    /// state is whole.
    pub problems: Vec<String>,
}

impl StateDb {
    /// Checks that the stored world is exactly its base with every logged transaction
    /// applied in order — i.e. that no transaction was half written — and that every
    /// row is valid. Returns the revision and the number of transactions checked, or
    /// [`StateError::Corrupt`] listing every problem (see [`StateDb::inspect`]).
    pub fn check(&self) -> Result<(u64, usize), StateError> {
        let report = self.inspect()?;
        if report.problems.is_empty() {
            return Ok((report.revision, report.transactions));
        }
        Err(StateError::Corrupt {
            path: self.path.display().to_string(),
            what: report.problems.join("; "),
        })
    }

    /// Everything wrong with the stored world: rows that do not parse or do not fit
    /// (each as [`StateDb::restore_world`] quarantines it), a base or transaction that
    /// does not parse or replay, and every difference between the rows and the base
    /// replayed through the log.
    pub fn inspect(&self) -> Result<CheckReport, StateError> {
        let mut problems = Vec::new();
        let Some(stored) = self.restore_world()? else {
            return Err(self.damaged("no world stored".into()));
        };
        problems.extend(stored.quarantined.iter().map(ToString::to_string));
        let log = self.raw_transactions()?;
        let transactions = log.len();
        match self.replay(&log) {
            Ok(replay) => diff(&stored.world, &replay, transactions, &mut problems),
            Err(mut why) => problems.append(&mut why),
        }
        Ok(CheckReport {
            revision: stored.world.revision(),
            transactions,
            problems,
        })
    }

    fn damaged(&self, what: String) -> StateError {
        StateError::Corrupt {
            path: self.path.display().to_string(),
            what,
        }
    }

    /// Every logged transaction's revision and text, oldest first.
    pub(crate) fn raw_transactions(&self) -> Result<Vec<(i64, String)>, StateError> {
        let conn = self.conn();
        let mut q = conn
            .prepare("SELECT revision, changes FROM transactions ORDER BY revision")
            .map_err(|e| self.err(e))?;
        let rows = q
            .query_map([], |r| Ok((r.get::<_, i64>(0)?, r.get::<_, String>(1)?)))
            .map_err(|e| self.err(e))?;
        rows.collect::<Result<_, _>>().map_err(|e| self.err(e))
    }

    /// The base replayed through `log`, or what stops it (the base's own bad rows,
    /// then the first transaction that does not parse or replay).
    pub(crate) fn replay(&self, log: &[(i64, String)]) -> Result<WorldModel, Vec<String>> {
        let text: Option<String> = self
            .conn()
            .query_row("SELECT value FROM meta WHERE key = ?1", [BASE], |r| {
                r.get(0)
            })
            .optional()
            .map_err(|e| vec![self.err(e).to_string()])?;
        let Some(text) = text else {
            return Err(vec![format!("meta `{BASE}` (the log's base) is missing")]);
        };
        let raw = base_rows(&text).map_err(|e| vec![format!("meta `{BASE}`: {e}")])?;
        let base = restore::load(raw, restore::BASE);
        if !base.quarantined.is_empty() {
            return Err(base.quarantined.iter().map(ToString::to_string).collect());
        }
        let mut replay = base.world;
        for (rev, text) in log {
            let changes: Vec<Change> = serde_json::from_str(text)
                .map_err(|e| vec![format!("transaction {rev}: does not parse: {e}")])?;
            let mut tx = ChangeSet::new();
            for (i, c) in changes.iter().enumerate() {
                tx.record(&replay, c.clone()).map_err(|e| {
                    vec![format!(
                        "transaction {rev}, change {} ({c}): does not replay: {e}",
                        i + 1
                    )]
                })?;
            }
            replay
                .commit(&tx)
                .map_err(|e| vec![format!("transaction {rev}: does not replay: {e}")])?;
            if replay.revision() as i64 != *rev {
                return Err(vec![format!(
                    "transaction {rev} replays as revision {}",
                    replay.revision()
                )]);
            }
        }
        Ok(replay)
    }
}

/// The stored base (a snapshot as JSON), each entity parsed on its own so that one bad
/// entity is named rather than failing the whole base.
fn base_rows(text: &str) -> Result<RawWorld, String> {
    let v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("does not parse: {e}"))?;
    let part = |key: &str| v.get(key).ok_or_else(|| format!("has no `{key}`"));
    let kinds: BTreeMap<String, String> = serde_json::from_value(part("kinds")?.clone())
        .map_err(|e| format!("`kinds` does not parse: {e}"))?;
    let relations: Vec<Relation> = serde_json::from_value(part("relations")?.clone())
        .map_err(|e| format!("`relations` does not parse: {e}"))?;
    let revision = part("revision")?
        .as_u64()
        .ok_or("`revision` is not a number")?;
    let entities = part("entities")?
        .as_array()
        .ok_or("`entities` is not a list")?
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let name = e.get("id").and_then(|id| id.as_str()).unwrap_or("?");
            let entity = serde_json::from_value::<Entity>(e.clone())
                .map_err(|e| format!("does not parse: {e}"));
            (format!("world-base entity {} (`{name}`)", i + 1), entity)
        })
        .collect();
    Ok(RawWorld {
        kinds: kinds.into_iter().collect(),
        entities,
        relations: relations
            .into_iter()
            .map(|r| (format!("world-base relation {r}"), r))
            .collect(),
        revision,
    })
}

/// Every difference between the stored rows and the replayed log, named.
fn diff(stored: &WorldModel, replay: &WorldModel, n: usize, problems: &mut Vec<String>) {
    let replayed = format!("the base replayed through {n} transaction(s)");
    if stored.kinds() != replay.kinds() {
        problems.push(format!("the kinds rows differ from {replayed}"));
    }
    let ids: BTreeSet<&str> = stored
        .entities()
        .into_iter()
        .chain(replay.entities())
        .map(|e| e.id.as_str())
        .collect();
    for id in ids {
        match (stored.get(id), replay.get(id)) {
            (Some(_), None) => problems.push(format!("entities row `{id}` is not in {replayed}")),
            (None, Some(_)) => problems.push(format!(
                "entity `{id}` of {replayed} has no valid entities row"
            )),
            (Some(a), Some(b)) if a != b => {
                let mut fields = Vec::new();
                for (name, differs) in [
                    ("kind", a.kind != b.kind),
                    ("pose", a.pose != b.pose),
                    ("size", a.size != b.size),
                    ("attributes", a.attributes != b.attributes),
                ] {
                    if differs {
                        fields.push(name);
                    }
                }
                problems.push(format!(
                    "entities row `{id}` differs from {replayed} in {}",
                    fields.join(", ")
                ));
            }
            _ => {}
        }
    }
    let a: BTreeSet<Relation> = stored.all_relations().into_iter().collect();
    let b: BTreeSet<Relation> = replay.all_relations().into_iter().collect();
    for r in a.difference(&b) {
        problems.push(format!("relations row {r} is not in {replayed}"));
    }
    for r in b.difference(&a) {
        problems.push(format!(
            "relation {r} of {replayed} has no valid relations row"
        ));
    }
    if stored.revision() != replay.revision() {
        problems.push(format!(
            "the stored revision {} differs from {replayed} (revision {})",
            stored.revision(),
            replay.revision()
        ));
    }
}
