//! Bounded retention: the event log and the runs do not grow without end.

use crate::{StateDb, StateError};
use rusqlite::params;

/// The tables pruned to their newest rows (by `seq`).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Log {
    /// The event log.
    Events,
    /// The audit log.
    Audit,
}

impl StateDb {
    /// Deletes all but the newest `keep` rows of `log`; how many went.
    pub(crate) fn prune_newest(&self, log: Log, keep: u64) -> Result<usize, StateError> {
        // Table names cannot be SQL parameters: one fixed statement per table.
        let sql = match log {
            Log::Events => "DELETE FROM events WHERE seq <= (SELECT max(seq) FROM events) - ?1",
            // Accepted and refused records (status 400 and over) each keep their own
            // newest `keep`: refusals never push accepted changes out.
            Log::Audit => {
                "DELETE FROM audit WHERE (status < 400 AND seq <= (SELECT seq FROM audit WHERE status < 400 ORDER BY seq DESC LIMIT 1 OFFSET ?1)) OR (status >= 400 AND seq <= (SELECT seq FROM audit WHERE status >= 400 ORDER BY seq DESC LIMIT 1 OFFSET ?1))"
            }
        };
        self.conn()
            .execute(sql, [keep.min(i64::MAX as u64) as i64])
            .map_err(|e| self.err(e))
    }

    /// Deletes all but the newest `keep` events, and (with `max_age`) the events older
    /// than `max_age` seconds; how many went. Sequence numbers are never reused.
    pub fn prune_events(&self, keep: u64, max_age: Option<u64>) -> Result<usize, StateError> {
        let mut gone = self.prune_newest(Log::Events, keep)?;
        if let Some(age) = max_age {
            gone += self
                .conn()
                .execute(
                    "DELETE FROM events WHERE at < unixepoch() - ?1",
                    [age.min(i64::MAX as u64) as i64],
                )
                .map_err(|e| self.err(e))?;
        }
        Ok(gone)
    }

    /// How many events the log holds.
    pub fn event_count(&self) -> Result<u64, StateError> {
        self.conn()
            .query_row("SELECT count(*) FROM events", [], |r| r.get::<_, i64>(0))
            .map(|n| n as u64)
            .map_err(|e| self.err(e))
    }

    /// Deletes the stored runs `ids` (runs pruned from the host's list).
    pub fn delete_runs(&self, ids: &[u64]) -> Result<(), StateError> {
        let mut conn = self.conn();
        let t = conn.transaction().map_err(|e| self.err(e))?;
        for id in ids {
            t.execute("DELETE FROM runs WHERE id = ?1", params![*id as i64])
                .map_err(|e| self.err(e))?;
        }
        t.commit().map_err(|e| self.err(e))
    }
}
