//! The world model's rows: the model's [`Journal`], loading it back, and checking the
//! rows against the change log.

use crate::{StateDb, StateError};
use rusqlite::{OptionalExtension, params};
use skillhost_world::{
    Change, ChangeSet, Committed, Entity, Journal, Relation, Snapshot, WorldModel,
};
use std::sync::Arc;

/// Meta key of the model the log starts from.
const BASE: &str = "world-base";

/// The meta key [`StateDb::journal_with`] keeps its companion state under.
pub const COMPANION: &str = "robot";

/// What else a commit writes: the robot's own state, when it can be had right now.
type Companion = Box<dyn Fn() -> Option<String> + Send + Sync>;

struct WorldJournal {
    db: Arc<StateDb>,
    companion: Option<Companion>,
}

impl Journal for WorldJournal {
    fn write(&self, tx: &Committed<'_>) -> Result<(), String> {
        let extra = self.companion.as_ref().and_then(|f| f());
        self.db
            .write_transaction(tx, extra.as_deref())
            .map_err(|e| e.to_string())
    }
}

fn json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).expect("world data serializes")
}

impl StateDb {
    /// The journal that makes every commit of a world model durable here (attach it
    /// with [`WorldModel::set_journal`]).
    pub fn journal(self: &Arc<Self>) -> Arc<dyn Journal> {
        Arc::new(WorldJournal {
            db: self.clone(),
            companion: None,
        })
    }

    /// A journal that also stores what `companion` returns (the robot's own state) under
    /// [`COMPANION`] in the same transaction, so that model and robot are always saved
    /// together. `companion` must not block: return `None` when the state cannot be
    /// had at once (that commit then keeps the previous one).
    pub fn journal_with(
        self: &Arc<Self>,
        companion: impl Fn() -> Option<String> + Send + Sync + 'static,
    ) -> Arc<dyn Journal> {
        Arc::new(WorldJournal {
            db: self.clone(),
            companion: Some(Box::new(companion)),
        })
    }

    fn write_transaction(
        &self,
        tx: &Committed<'_>,
        companion: Option<&str>,
    ) -> Result<(), StateError> {
        let mut conn = self.conn();
        let t = conn.transaction().map_err(|e| self.err(e))?;
        for (id, e) in tx.entities {
            match e {
                Some(e) => t.execute(
                    "INSERT INTO entities (id, body) VALUES (?1, ?2)
                     ON CONFLICT (id) DO UPDATE SET body = excluded.body",
                    params![id, json(e)],
                ),
                None => t.execute("DELETE FROM entities WHERE id = ?1", [id]),
            }
            .map_err(|e| self.err(e))?;
        }
        for r in tx.removed {
            t.execute(
                "DELETE FROM relations WHERE name = ?1 AND subject = ?2 AND object = ?3",
                params![r.name, r.subject, r.object],
            )
            .map_err(|e| self.err(e))?;
        }
        for r in tx.added {
            t.execute(
                "INSERT OR IGNORE INTO relations (name, subject, object) VALUES (?1, ?2, ?3)",
                params![r.name, r.subject, r.object],
            )
            .map_err(|e| self.err(e))?;
        }
        t.execute(
            "INSERT INTO transactions (revision, changes) VALUES (?1, ?2)",
            params![tx.revision as i64, json(&tx.changes)],
        )
        .map_err(|e| self.err(e))?;
        t.execute(
            "INSERT INTO meta (key, value) VALUES ('revision', ?1)
             ON CONFLICT (key) DO UPDATE SET value = excluded.value",
            [tx.revision.to_string()],
        )
        .map_err(|e| self.err(e))?;
        if let Some(text) = companion {
            t.execute(
                "INSERT INTO meta (key, value) VALUES (?1, ?2)
                 ON CONFLICT (key) DO UPDATE SET value = excluded.value",
                params![COMPANION, json(&Some(text))],
            )
            .map_err(|e| self.err(e))?;
        }
        t.commit().map_err(|e| self.err(e))
    }

    /// Replaces the stored world with `world` (a fresh state directory, or
    /// `serve --load-world`): it becomes the base the change log starts from.
    pub fn reset_world(&self, world: &WorldModel) -> Result<(), StateError> {
        let s = world.snapshot();
        let mut conn = self.conn();
        let t = conn.transaction().map_err(|e| self.err(e))?;
        let run = |sql: &str, p: &[&dyn rusqlite::ToSql]| {
            t.execute(sql, p).map(|_| ()).map_err(|e| self.err(e))
        };
        for table in ["kinds", "entities", "relations", "transactions"] {
            run(&format!("DELETE FROM {table}"), &[])?;
        }
        for (k, p) in &s.kinds {
            run("INSERT INTO kinds (kind, parent) VALUES (?1, ?2)", &[k, p])?;
        }
        for e in &s.entities {
            run(
                "INSERT INTO entities (id, body) VALUES (?1, ?2)",
                &[&e.id, &json(e)],
            )?;
        }
        for r in &s.relations {
            run(
                "INSERT INTO relations (name, subject, object) VALUES (?1, ?2, ?3)",
                &[&r.name, &r.subject, &r.object],
            )?;
        }
        // The robot's own state belonged to the old world.
        run("DELETE FROM meta WHERE key = ?1", &[&COMPANION])?;
        for (key, value) in [(BASE, json(&s)), ("revision", s.revision.to_string())] {
            run(
                "INSERT INTO meta (key, value) VALUES (?1, ?2)
                 ON CONFLICT (key) DO UPDATE SET value = excluded.value",
                &[&key, &value],
            )?;
        }
        t.commit().map_err(|e| self.err(e))
    }

    fn corrupt(&self, what: String) -> StateError {
        StateError::Corrupt {
            path: self.path.display().to_string(),
            what,
        }
    }

    /// The stored world model, or `None` when this state has none yet.
    pub fn world(&self) -> Result<Option<WorldModel>, StateError> {
        let Some(snapshot) = self.world_rows()? else {
            return Ok(None);
        };
        WorldModel::from_snapshot(&snapshot)
            .map(Some)
            .map_err(|e| self.corrupt(e.to_string()))
    }

    fn world_rows(&self) -> Result<Option<Snapshot>, StateError> {
        let conn = self.conn();
        let revision: Option<String> = conn
            .query_row("SELECT value FROM meta WHERE key = 'revision'", [], |r| {
                r.get(0)
            })
            .optional()
            .map_err(|e| self.err(e))?;
        let Some(revision) = revision else {
            return Ok(None);
        };
        let revision = revision
            .parse()
            .map_err(|_| self.corrupt(format!("revision `{revision}`")))?;
        let rows = |sql: &str| -> Result<Vec<Vec<String>>, StateError> {
            let mut q = conn.prepare(sql).map_err(|e| self.err(e))?;
            let n = q.column_count();
            let rows = q
                .query_map([], |r| (0..n).map(|i| r.get(i)).collect())
                .map_err(|e| self.err(e))?;
            rows.collect::<Result<_, _>>().map_err(|e| self.err(e))
        };
        let kinds = rows("SELECT kind, parent FROM kinds")?
            .into_iter()
            .map(|r| (r[0].clone(), r[1].clone()))
            .collect();
        let mut entities = Vec::new();
        for r in rows("SELECT body FROM entities ORDER BY id")? {
            let e: Entity = serde_json::from_str(&r[0])
                .map_err(|e| self.corrupt(format!("entity row: {e}")))?;
            entities.push(e);
        }
        let relations = rows("SELECT name, subject, object FROM relations ORDER BY 1, 2, 3")?
            .into_iter()
            .map(|r| Relation::new(&r[0], &r[1], &r[2]))
            .collect();
        Ok(Some(Snapshot {
            kinds,
            entities,
            relations,
            revision,
        }))
    }

    /// The committed transactions, oldest first: (revision, changes).
    pub fn transactions(&self) -> Result<Vec<(u64, Vec<Change>)>, StateError> {
        let conn = self.conn();
        let mut q = conn
            .prepare("SELECT revision, changes FROM transactions ORDER BY revision")
            .map_err(|e| self.err(e))?;
        let rows = q
            .query_map([], |r| Ok((r.get::<_, i64>(0)?, r.get::<_, String>(1)?)))
            .map_err(|e| self.err(e))?;
        let mut out = Vec::new();
        for row in rows {
            let (rev, text) = row.map_err(|e| self.err(e))?;
            let changes = serde_json::from_str(&text)
                .map_err(|e| self.corrupt(format!("transaction {rev}: {e}")))?;
            out.push((rev as u64, changes));
        }
        Ok(out)
    }

    /// Checks that the stored world is exactly its base with every logged transaction
    /// applied in order — i.e. that no transaction was half written. Returns the
    /// revision and the number of transactions checked.
    pub fn check(&self) -> Result<(u64, usize), StateError> {
        let base: Snapshot = self
            .get(BASE)?
            .ok_or_else(|| self.corrupt("no world stored".into()))?;
        let mut replay =
            WorldModel::from_snapshot(&base).map_err(|e| self.corrupt(e.to_string()))?;
        let log = self.transactions()?;
        for (rev, changes) in &log {
            let mut tx = ChangeSet::new();
            for c in changes {
                tx.record(&replay, c.clone())
                    .map_err(|e| self.corrupt(format!("transaction {rev} does not replay: {e}")))?;
            }
            replay
                .commit(&tx)
                .map_err(|e| self.corrupt(format!("transaction {rev} does not replay: {e}")))?;
            if replay.revision() != *rev {
                return Err(self.corrupt(format!(
                    "transaction {rev} replays as revision {}",
                    replay.revision()
                )));
            }
        }
        let stored = self
            .world()?
            .ok_or_else(|| self.corrupt("no world stored".into()))?;
        if stored != replay {
            return Err(self.corrupt(format!(
                "the world rows (revision {}) differ from the base replayed through {} \
                 transactions (revision {})",
                stored.revision(),
                log.len(),
                replay.revision()
            )));
        }
        Ok((stored.revision(), log.len()))
    }
}
