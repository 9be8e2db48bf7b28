//! The database layout and its settings. `PRAGMA user_version` is the layout's
//! version; a newer file than this build knows is refused rather than misread.

use rusqlite::Connection;

/// The layout this build writes.
const VERSION: i64 = 1;

const LAYOUT: &str = "
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE kinds (kind TEXT PRIMARY KEY, parent TEXT NOT NULL);
CREATE TABLE entities (id TEXT PRIMARY KEY, body TEXT NOT NULL);
CREATE TABLE relations (
    name TEXT NOT NULL, subject TEXT NOT NULL, object TEXT NOT NULL,
    PRIMARY KEY (name, subject, object)
);
CREATE TABLE transactions (revision INTEGER PRIMARY KEY, changes TEXT NOT NULL);
CREATE TABLE components (digest TEXT PRIMARY KEY, bytes BLOB NOT NULL, signature TEXT);
CREATE TABLE runs (id INTEGER PRIMARY KEY, record TEXT NOT NULL, work TEXT NOT NULL);
CREATE TABLE events (seq INTEGER PRIMARY KEY AUTOINCREMENT, body TEXT NOT NULL);
";

/// Settings for crash safety, then the layout if the file is new.
pub(crate) fn prepare(conn: &Connection) -> rusqlite::Result<()> {
    // WAL: a commit is one append to the log, readers never block the writer, and an
    // unfinished transaction is rolled back on the next open. FULL: the log is synced
    // at every commit, so a committed transaction also survives a power cut.
    conn.pragma_update(None, "journal_mode", "WAL")?;
    conn.pragma_update(None, "synchronous", "FULL")?;
    conn.pragma_update(None, "foreign_keys", "ON")?;
    conn.busy_timeout(std::time::Duration::from_secs(5))?;
    let version: i64 = conn.pragma_query_value(None, "user_version", |r| r.get(0))?;
    match version {
        0 => {
            conn.execute_batch(&format!(
                "BEGIN; {LAYOUT} PRAGMA user_version = {VERSION}; COMMIT;"
            ))?;
            Ok(())
        }
        VERSION => Ok(()),
        newer => Err(rusqlite::Error::SqliteFailure(
            rusqlite::ffi::Error::new(rusqlite::ffi::SQLITE_MISMATCH),
            Some(format!(
                "state layout {newer} is newer than this build understands ({VERSION})"
            )),
        )),
    }
}
