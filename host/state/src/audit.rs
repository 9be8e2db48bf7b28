//! The audit log table: one row per state-changing API request.

use crate::{StateDb, StateError};
use rusqlite::params;

/// One audited request, as stored and as `GET /audit` shows it.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct AuditRow {
    /// Its sequence number (assigned when appended).
    pub seq: u64,
    /// When [Unix seconds].
    pub at: u64,
    /// Who made it (a token's name, or `anonymous-loopback`).
    pub who: String,
    /// The caller's role, if it had a token.
    pub role: Option<String>,
    /// The HTTP method.
    pub method: String,
    /// The path with its query.
    pub path: String,
    /// The skill and version, or the run, it was about.
    pub subject: Option<String>,
    /// The answer's HTTP status.
    pub status: u16,
}

impl StateDb {
    /// Appends `row` (its `seq` is ignored); its sequence number.
    pub fn append_audit(&self, row: &AuditRow) -> Result<u64, StateError> {
        let conn = self.conn();
        conn.execute(
            "INSERT INTO audit (at, who, role, method, path, subject, status)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
            params![
                row.at as i64,
                row.who,
                row.role,
                row.method,
                row.path,
                row.subject,
                row.status
            ],
        )
        .map_err(|e| self.err(e))?;
        Ok(conn.last_insert_rowid() as u64)
    }

    /// Audit rows after sequence number `after`, oldest first, at most `limit`.
    pub fn audit(&self, after: u64, limit: usize) -> Result<Vec<AuditRow>, StateError> {
        let conn = self.conn();
        let mut q = conn
            .prepare(
                "SELECT seq, at, who, role, method, path, subject, status FROM audit
                 WHERE seq > ?1 ORDER BY seq LIMIT ?2",
            )
            .map_err(|e| self.err(e))?;
        let rows = q
            .query_map(
                params![after.min(i64::MAX as u64) as i64, limit as i64],
                |r| {
                    Ok(AuditRow {
                        seq: r.get::<_, i64>(0)? as u64,
                        at: r.get::<_, i64>(1)? as u64,
                        who: r.get(2)?,
                        role: r.get(3)?,
                        method: r.get(4)?,
                        path: r.get(5)?,
                        subject: r.get(6)?,
                        status: r.get(7)?,
                    })
                },
            )
            .map_err(|e| self.err(e))?;
        rows.collect::<Result<_, _>>().map_err(|e| self.err(e))
    }

    /// Deletes all but the newest `keep` audit rows; how many went.
    pub fn prune_audit(&self, keep: u64) -> Result<usize, StateError> {
        self.prune_newest(crate::retention::Log::Audit, keep)
    }
}
