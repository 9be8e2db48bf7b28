//! The world model's rows: the model's [`Journal`], loading it back, and checking the
//! rows against the change log.

use crate::compact::{JOURNAL_KEEP, JOURNAL_MAX};
use crate::restore::{self, Quarantined, RawWorld, RestoredWorld};
use crate::{StateDb, StateError};
use rusqlite::{OptionalExtension, params};
use skillhost_world::{Change, Committed, Entity, Journal, Relation, WorldModel};
use std::sync::Arc;

/// Meta key of the model the log starts from.
pub(crate) const BASE: &str = "world-base";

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
            .map_err(|e| e.to_string())?;
        if tx.revision.is_multiple_of(JOURNAL_KEEP) {
            // The commit is durable whatever happens here: a log that cannot be
            // compacted (it does not replay) only stays long, and `state check` names
            // what is wrong with it.
            match self.db.logged_transactions() {
                Ok(n) if n > JOURNAL_MAX => {
                    if let Err(e) = self.db.compact_journal(JOURNAL_KEEP) {
                        eprintln!("{e}");
                    }
                }
                Ok(_) => {}
                Err(e) => eprintln!("{e}"),
            }
        }
        Ok(())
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

    pub(crate) fn corrupt(&self, what: String) -> StateError {
        StateError::Corrupt {
            path: self.path.display().to_string(),
            what,
        }
    }

    /// The stored world model, or `None` when this state has none yet. A row that
    /// does not fit is left out (see [`StateDb::restore_world`]) and reported on
    /// standard error; prefer `restore_world` to report it yourself.
    pub fn world(&self) -> Result<Option<WorldModel>, StateError> {
        Ok(self.restore_world()?.map(|r| {
            for q in &r.quarantined {
                eprintln!("{}: quarantined {q}", self.path.display());
            }
            r.world
        }))
    }

    /// The stored world model, or `None` when this state has none yet. Every row that
    /// does not parse or would make the model invalid — a NaN or out-of-bounds pose, an
    /// unknown kind, a relation to a missing entity, an unreadable revision — is left
    /// out and listed in [`RestoredWorld::quarantined`]; the model holds the rest.
    /// The rows themselves stay as they are (`skillhost state check` shows them).
    pub fn restore_world(&self) -> Result<Option<RestoredWorld>, StateError> {
        let Some((raw, mut quarantined)) = self.world_rows()? else {
            return Ok(None);
        };
        let mut restored = restore::load(raw, restore::ROWS);
        quarantined.append(&mut restored.quarantined);
        restored.quarantined = quarantined;
        Ok(Some(restored))
    }

    /// The world rows as far as each parses, with what could not be read at all.
    fn world_rows(&self) -> Result<Option<(RawWorld, Vec<Quarantined>)>, StateError> {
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
        let mut quarantined = Vec::new();
        let rows = |sql: &str| -> Result<Vec<Vec<String>>, StateError> {
            let mut q = conn.prepare(sql).map_err(|e| self.err(e))?;
            let n = q.column_count();
            let rows = q
                .query_map([], |r| (0..n).map(|i| text(r, i)).collect())
                .map_err(|e| self.err(e))?;
            rows.collect::<Result<_, _>>().map_err(|e| self.err(e))
        };
        let revision = match revision.parse() {
            Ok(r) => r,
            Err(_) => {
                let last: Option<i64> = conn
                    .query_row("SELECT max(revision) FROM transactions", [], |r| r.get(0))
                    .map_err(|e| self.err(e))?;
                let last = last.unwrap_or(0).max(0) as u64;
                quarantined.push(Quarantined {
                    row: "meta row `revision`".into(),
                    reason: format!(
                        "`{revision}` is not a number; using the last logged revision, {last}"
                    ),
                });
                last
            }
        };
        let kinds = rows("SELECT kind, parent FROM kinds ORDER BY kind")?
            .into_iter()
            .map(|r| (r[0].clone(), r[1].clone()))
            .collect();
        let entities = rows("SELECT id, body FROM entities ORDER BY id")?
            .into_iter()
            .map(|r| {
                let entity = serde_json::from_str::<Entity>(&r[1])
                    .map_err(|e| format!("does not parse: {e}"))
                    .and_then(|e| {
                        if e.id == r[0] {
                            Ok(e)
                        } else {
                            Err(format!("its body is entity `{}`", e.id))
                        }
                    });
                (format!("entities row `{}`", r[0]), entity)
            })
            .collect();
        let relations = rows("SELECT name, subject, object FROM relations ORDER BY 1, 2, 3")?
            .into_iter()
            .map(|r| {
                let relation = Relation::new(&r[0], &r[1], &r[2]);
                (format!("relations row {relation}"), relation)
            })
            .collect();
        Ok(Some((
            RawWorld {
                kinds,
                entities,
                relations,
                revision,
            },
            quarantined,
        )))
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
}

/// Column `i` as text, whatever SQLite stored there (a damaged row may hold a number
/// or a blob where text belongs; it is then reported, not a reason to stop reading).
fn text(r: &rusqlite::Row<'_>, i: usize) -> rusqlite::Result<String> {
    use rusqlite::types::ValueRef;
    Ok(match r.get_ref(i)? {
        ValueRef::Null => String::new(),
        ValueRef::Integer(v) => v.to_string(),
        ValueRef::Real(v) => v.to_string(),
        ValueRef::Text(t) | ValueRef::Blob(t) => String::from_utf8_lossy(t).into_owned(),
    })
}
