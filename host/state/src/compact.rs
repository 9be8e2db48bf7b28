//! Compaction of the world model's change log: the oldest transactions are folded into
//! the base the log starts from, so the log (and `skillhost state check`, which replays
//! it) stays bounded however long a host runs.

use crate::world::BASE;
use crate::{StateDb, StateError};
use rusqlite::params;

/// Transactions the change log keeps after a compaction: `state check` still replays
/// this many, so a half-written recent transaction is still found.
pub const JOURNAL_KEEP: u64 = 1_000;

/// The log is compacted when it holds more than this many transactions (checked every
/// [`JOURNAL_KEEP`] commits, so a compaction folds about `JOURNAL_KEEP` of them).
pub const JOURNAL_MAX: u64 = 2 * JOURNAL_KEEP;

/// What one [`StateDb::compact_journal`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Compaction {
    /// Transactions folded into the base.
    pub folded: usize,
    /// The base's revision now (the newest folded transaction's).
    pub base_revision: u64,
    /// Transactions left in the log.
    pub kept: usize,
}

impl StateDb {
    /// Folds every logged transaction but the newest `keep` into the base: the base
    /// replayed through them becomes the new base, and they leave the log — in one
    /// SQLite transaction, so a crash leaves the old base and log or the new ones.
    /// Returns `None` when the log holds at most `keep`. A log that does not replay is
    /// left as it is (the error names the transaction; `state check` shows it too).
    pub fn compact_journal(&self, keep: u64) -> Result<Option<Compaction>, StateError> {
        let log = self.raw_transactions()?;
        let fold = log.len().saturating_sub(keep as usize);
        if fold == 0 {
            return Ok(None);
        }
        let base = self.replay(&log[..fold]).map_err(|why| {
            self.corrupt(format!("compacting the change log: {}", why.join("; ")))
        })?;
        let cut = log[fold - 1].0;
        let snapshot = serde_json::to_string(&base.snapshot()).expect("world data serializes");
        let mut conn = self.conn();
        let t = conn.transaction().map_err(|e| self.err(e))?;
        t.execute(
            "INSERT INTO meta (key, value) VALUES (?1, ?2)
             ON CONFLICT (key) DO UPDATE SET value = excluded.value",
            params![BASE, snapshot],
        )
        .map_err(|e| self.err(e))?;
        t.execute("DELETE FROM transactions WHERE revision <= ?1", [cut])
            .map_err(|e| self.err(e))?;
        t.commit().map_err(|e| self.err(e))?;
        Ok(Some(Compaction {
            folded: fold,
            base_revision: cut as u64,
            kept: log.len() - fold,
        }))
    }

    /// How many transactions the change log holds.
    pub fn logged_transactions(&self) -> Result<u64, StateError> {
        let n: i64 = self
            .conn()
            .query_row("SELECT count(*) FROM transactions", [], |r| r.get(0))
            .map_err(|e| self.err(e))?;
        Ok(n as u64)
    }
}
