//! The database layout and its settings. `PRAGMA user_version` is the layout's
//! version; a newer file than this build knows is refused rather than misread, an
//! older one is migrated step by step (each step one transaction).

use rusqlite::Connection;

/// The layout this build writes.
const VERSION: i64 = 2;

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

/// Layout 1 → 2: the audit log, and the time of each event (for pruning by age; the
/// events of a layout-1 file count as written at the migration).
const TO_2: &str = "
CREATE TABLE audit (
    seq INTEGER PRIMARY KEY AUTOINCREMENT, at INTEGER NOT NULL, who TEXT NOT NULL,
    role TEXT, method TEXT NOT NULL, path TEXT NOT NULL, subject TEXT,
    status INTEGER NOT NULL
);
ALTER TABLE events ADD COLUMN at INTEGER NOT NULL DEFAULT 0;
UPDATE events SET at = unixepoch();
";

/// The migrations, from layout `n` to `n + 1` at index `n - 1`.
const MIGRATIONS: [&str; 1] = [TO_2];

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
            conn.execute_batch(&format!("BEGIN; {LAYOUT} PRAGMA user_version = 1; COMMIT;"))?;
            migrate(conn, 1)
        }
        old if old < VERSION => migrate(conn, old),
        VERSION => Ok(()),
        newer => Err(rusqlite::Error::SqliteFailure(
            rusqlite::ffi::Error::new(rusqlite::ffi::SQLITE_MISMATCH),
            Some(format!(
                "state layout {newer} is newer than this build understands ({VERSION})"
            )),
        )),
    }
}

/// Migrates a file of layout `from` to [`VERSION`].
fn migrate(conn: &Connection, from: i64) -> rusqlite::Result<()> {
    for n in from..VERSION {
        let step = MIGRATIONS[(n - 1) as usize];
        conn.execute_batch(&format!(
            "BEGIN; {step} PRAGMA user_version = {}; COMMIT;",
            n + 1
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_layout_1_file_is_migrated_keeping_its_events() {
        let conn = Connection::open_in_memory().unwrap();
        conn.execute_batch(&format!("{LAYOUT} PRAGMA user_version = 1;"))
            .unwrap();
        conn.execute("INSERT INTO events (body) VALUES ('{}')", [])
            .unwrap();
        prepare(&conn).unwrap();
        let version: i64 = conn
            .pragma_query_value(None, "user_version", |r| r.get(0))
            .unwrap();
        assert_eq!(version, VERSION);
        let at: i64 = conn
            .query_row("SELECT at FROM events", [], |r| r.get(0))
            .unwrap();
        assert!(at > 1_700_000_000, "{at}");
        conn.execute(
            "INSERT INTO audit (at, who, method, path, status) VALUES (1, 'a', 'POST', '/goals', 202)",
            [],
        )
        .unwrap();
        // Opening it again changes nothing.
        prepare(&conn).unwrap();
    }
}
