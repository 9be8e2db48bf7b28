//! The host's state directory (`skillhost serve --state DIR`, docs/state.md): one SQLite
//! database, `DIR/state.sqlite3`, in WAL mode with `synchronous = FULL`, holding
//!
//! - the **world model** — kinds, entities and relations as rows, the revision, the
//!   model the change log starts from and the newest committed transactions' changes
//!   (older ones are folded into that base: [`StateDb::compact_journal`]). [`StateDb::journal`]
//!   is the model's [`Journal`]: each commit is one SQLite transaction, written before
//!   the model in memory changes, so a skill's changes are durable together when its
//!   call returns and never when it traps or the host is killed;
//! - the **skill registry** — every loaded component (by SHA-256), the versions, the
//!   active one, the rollback history and the allowed imports;
//! - the **runs**, the **event log** and the **audit log** (both pruned by count, the
//!   event log by age too: [`StateDb::prune_events`]);
//! - the **robot's** own state, when it has one to keep (the simulator does).
//!
//! A `kill -9` at any moment loses at most the transaction being written: SQLite rolls
//! an unfinished one back when the file is next opened. A damaged row never stops a
//! restore: [`StateDb::restore_world`] leaves it out and names it, and
//! [`StateDb::inspect`] lists everything wrong.

#![deny(missing_docs)]

mod audit;
mod check;
mod compact;
mod error;
mod restore;
mod retention;
mod schema;
mod world;

pub use audit::AuditRow;
pub use check::CheckReport;
pub use compact::{Compaction, JOURNAL_KEEP, JOURNAL_MAX};
pub use error::StateError;
pub use restore::{Quarantined, RestoredWorld};
pub use world::COMPANION;

use parking_lot::{Mutex, MutexGuard};
use rusqlite::{Connection, OptionalExtension, params};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The database file inside a state directory.
pub const FILE: &str = "state.sqlite3";

/// An open state directory. Share it as `Arc<StateDb>`; every method takes `&self`.
pub struct StateDb {
    conn: Mutex<Connection>,
    path: PathBuf,
}

impl std::fmt::Debug for StateDb {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StateDb").field("path", &self.path).finish()
    }
}

/// A run as stored: its record and what it runs (both JSON, in the service's format).
#[derive(Debug, Clone, PartialEq)]
pub struct StoredRun {
    /// The run's id.
    pub id: u64,
    /// The run's record.
    pub record: serde_json::Value,
    /// What it runs.
    pub work: serde_json::Value,
}

impl StateDb {
    /// Opens (or creates) the state in `dir`.
    pub fn open(dir: &Path) -> Result<Arc<StateDb>, StateError> {
        std::fs::create_dir_all(dir).map_err(|source| StateError::Io {
            path: dir.display().to_string(),
            source,
        })?;
        let path = dir.join(FILE);
        let conn = Connection::open(&path).map_err(|e| StateError::db(&path, e))?;
        schema::prepare(&conn).map_err(|e| StateError::db(&path, e))?;
        Ok(Arc::new(StateDb {
            conn: Mutex::new(conn),
            path,
        }))
    }

    /// The database file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    pub(crate) fn conn(&self) -> MutexGuard<'_, Connection> {
        self.conn.lock()
    }

    pub(crate) fn err(&self, e: rusqlite::Error) -> StateError {
        StateError::db(&self.path, e)
    }

    /// The value stored under `key`, if any.
    pub fn get<T: DeserializeOwned>(&self, key: &str) -> Result<Option<T>, StateError> {
        let text: Option<String> = self
            .conn()
            .query_row("SELECT value FROM meta WHERE key = ?1", [key], |r| r.get(0))
            .optional()
            .map_err(|e| self.err(e))?;
        text.map(|t| {
            serde_json::from_str(&t).map_err(|e| StateError::Corrupt {
                path: self.path.display().to_string(),
                what: format!("meta `{key}`: {e}"),
            })
        })
        .transpose()
    }

    /// Stores `value` under `key` (JSON), replacing what was there.
    pub fn set<T: Serialize + ?Sized>(&self, key: &str, value: &T) -> Result<(), StateError> {
        let text = serde_json::to_string(value).map_err(|e| StateError::Corrupt {
            path: self.path.display().to_string(),
            what: format!("meta `{key}`: {e}"),
        })?;
        self.conn()
            .execute(
                "INSERT INTO meta (key, value) VALUES (?1, ?2)
                 ON CONFLICT (key) DO UPDATE SET value = excluded.value",
                params![key, text],
            )
            .map(|_| ())
            .map_err(|e| self.err(e))
    }

    /// Stores several values (JSON) in one transaction.
    pub fn set_all(&self, values: &[(&str, serde_json::Value)]) -> Result<(), StateError> {
        let mut conn = self.conn();
        let t = conn.transaction().map_err(|e| self.err(e))?;
        for (key, value) in values {
            t.execute(
                "INSERT INTO meta (key, value) VALUES (?1, ?2)
                 ON CONFLICT (key) DO UPDATE SET value = excluded.value",
                params![key, value.to_string()],
            )
            .map_err(|e| self.err(e))?;
        }
        t.commit().map_err(|e| self.err(e))
    }

    /// Keeps a component's bytes under its digest, with the signature it came with
    /// (a known component keeps its bytes; a signature given now is kept).
    pub fn put_component(
        &self,
        digest: &str,
        bytes: &[u8],
        signature: Option<&str>,
    ) -> Result<(), StateError> {
        self.conn()
            .execute(
                "INSERT INTO components (digest, bytes, signature) VALUES (?1, ?2, ?3)
                 ON CONFLICT (digest) DO UPDATE
                 SET signature = coalesce(excluded.signature, signature)",
                params![digest, bytes, signature],
            )
            .map(|_| ())
            .map_err(|e| self.err(e))
    }

    /// Removes a stored component (one the registry does not refer to: an upload
    /// the registry refused). Returns whether it was there.
    pub fn remove_component(&self, digest: &str) -> Result<bool, StateError> {
        self.conn()
            .execute("DELETE FROM components WHERE digest = ?1", [digest])
            .map(|n| n > 0)
            .map_err(|e| self.err(e))
    }

    /// The signature a stored component came with, if any.
    pub fn component_signature(&self, digest: &str) -> Result<Option<String>, StateError> {
        self.conn()
            .query_row(
                "SELECT signature FROM components WHERE digest = ?1",
                [digest],
                |r| r.get(0),
            )
            .optional()
            .map(Option::flatten)
            .map_err(|e| self.err(e))
    }

    /// A stored component's bytes.
    pub fn component(&self, digest: &str) -> Result<Option<Vec<u8>>, StateError> {
        self.conn()
            .query_row(
                "SELECT bytes FROM components WHERE digest = ?1",
                [digest],
                |r| r.get(0),
            )
            .optional()
            .map_err(|e| self.err(e))
    }

    /// Stores a run (insert or replace).
    pub fn save_run(&self, run: &StoredRun) -> Result<(), StateError> {
        self.conn()
            .execute(
                "INSERT INTO runs (id, record, work) VALUES (?1, ?2, ?3)
                 ON CONFLICT (id) DO UPDATE SET record = excluded.record, work = excluded.work",
                params![run.id as i64, run.record.to_string(), run.work.to_string()],
            )
            .map(|_| ())
            .map_err(|e| self.err(e))
    }

    /// Every stored run, by id.
    pub fn runs(&self) -> Result<Vec<StoredRun>, StateError> {
        let conn = self.conn();
        let mut q = conn
            .prepare("SELECT id, record, work FROM runs ORDER BY id")
            .map_err(|e| self.err(e))?;
        let rows = q
            .query_map([], |r| {
                Ok((
                    r.get::<_, i64>(0)?,
                    r.get::<_, String>(1)?,
                    r.get::<_, String>(2)?,
                ))
            })
            .map_err(|e| self.err(e))?;
        let mut runs = Vec::new();
        for row in rows {
            let (id, record, work) = row.map_err(|e| self.err(e))?;
            let parse = |t: &str| {
                serde_json::from_str(t).map_err(|e| StateError::Corrupt {
                    path: self.path.display().to_string(),
                    what: format!("run {id}: {e}"),
                })
            };
            runs.push(StoredRun {
                id: id as u64,
                record: parse(&record)?,
                work: parse(&work)?,
            });
        }
        Ok(runs)
    }

    /// Appends one event (JSON text) to the event log; its sequence number.
    pub fn append_event(&self, json: &str) -> Result<u64, StateError> {
        let conn = self.conn();
        conn.execute(
            "INSERT INTO events (body, at) VALUES (?1, unixepoch())",
            [json],
        )
        .map_err(|e| self.err(e))?;
        Ok(conn.last_insert_rowid() as u64)
    }

    /// Events after sequence number `after`, oldest first, at most `limit`.
    pub fn events(&self, after: u64, limit: usize) -> Result<Vec<(u64, String)>, StateError> {
        let conn = self.conn();
        let mut q = conn
            .prepare("SELECT seq, body FROM events WHERE seq > ?1 ORDER BY seq LIMIT ?2")
            .map_err(|e| self.err(e))?;
        let rows = q
            .query_map(params![after as i64, limit as i64], |r| {
                Ok((r.get::<_, i64>(0)? as u64, r.get::<_, String>(1)?))
            })
            .map_err(|e| self.err(e))?;
        rows.collect::<Result<_, _>>().map_err(|e| self.err(e))
    }
}
