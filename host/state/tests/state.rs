//! The state database: durable commits, reopening, the consistency check.

use skillhost_state::{AuditRow, StateDb, StoredRun};
use skillhost_world::{Change, ChangeSet, Entity, Relation, View, WorldModel};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skillhost-state-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn cell() -> WorldModel {
    let mut w = WorldModel::new();
    w.kinds_mut().define("klt", "box").unwrap();
    w.insert(Entity::new("SHELF", "shelf")).unwrap();
    w.insert(Entity::new("BOX-1", "klt").with("full", true))
        .unwrap();
    w.relate(Relation::new("on", "BOX-1", "SHELF")).unwrap();
    w
}

fn commit(w: &mut WorldModel, changes: Vec<Change>) {
    let mut tx = ChangeSet::new();
    for c in changes {
        tx.record(w, c).unwrap();
    }
    w.commit(&tx).unwrap();
}

#[test]
fn commits_survive_reopening_and_replay_from_the_log() {
    let dir = temp_dir("reopen");
    let db = StateDb::open(&dir).unwrap();
    assert!(db.world().unwrap().is_none(), "a fresh state has no world");
    let mut w = cell();
    db.reset_world(&w).unwrap();
    w.set_journal(db.journal());
    commit(
        &mut w,
        vec![
            Change::RemoveRelation {
                relation: Relation::new("on", "BOX-1", "SHELF"),
            },
            Change::SetAttribute {
                id: "BOX-1".into(),
                name: "full".into(),
                value: false.into(),
            },
        ],
    );
    commit(&mut w, vec![Change::RemoveEntity { id: "SHELF".into() }]);
    drop(db);

    let db = StateDb::open(&dir).unwrap();
    let back = db.world().unwrap().unwrap();
    assert_eq!(back, w, "the reopened world is the committed one");
    assert_eq!(
        back.get("BOX-1").unwrap().attribute("full"),
        Some(&false.into())
    );
    assert!(back.get("SHELF").is_none());
    assert!(back.kinds().is_a("klt", "item"));
    assert_eq!(db.check().unwrap(), (w.revision(), 2));
    assert_eq!(db.transactions().unwrap().len(), 2);
}

#[test]
fn the_check_finds_rows_that_do_not_match_the_log() {
    let dir = temp_dir("tamper");
    let db = StateDb::open(&dir).unwrap();
    let mut w = cell();
    db.reset_world(&w).unwrap();
    w.set_journal(db.journal());
    commit(
        &mut w,
        vec![Change::SetAttribute {
            id: "BOX-1".into(),
            name: "full".into(),
            value: false.into(),
        }],
    );
    assert!(db.check().is_ok());
    // Rows the log does not explain (as a transaction written without its log entry
    // would leave them): another box in the base.
    let mut base = cell();
    base.insert(Entity::new("GHOST", "box")).unwrap();
    db.set("world-base", &base.snapshot()).unwrap();
    let e = db.check().unwrap_err().to_string();
    assert!(
        e.contains("damaged state") && e.contains("transaction"),
        "{e}"
    );
}

#[test]
fn runs_events_components_and_values_are_kept() {
    let dir = temp_dir("misc");
    let db = StateDb::open(&dir).unwrap();
    db.put_component("abc", b"\0asm", None).unwrap();
    db.put_component("abc", b"ignored: same digest", Some("sig"))
        .unwrap();
    assert_eq!(
        db.component_signature("abc").unwrap().as_deref(),
        Some("sig")
    );
    assert_eq!(db.component("abc").unwrap().as_deref(), Some(&b"\0asm"[..]));
    assert_eq!(db.component("nope").unwrap(), None);
    let run = StoredRun {
        id: 7,
        record: serde_json::json!({"state": "running"}),
        work: serde_json::json!({"goal": "(x)"}),
    };
    db.save_run(&run).unwrap();
    db.save_run(&StoredRun {
        record: serde_json::json!({"state": "succeeded"}),
        ..run.clone()
    })
    .unwrap();
    let first = db.append_event(r#"{"type":"a"}"#).unwrap();
    db.append_event(r#"{"type":"b"}"#).unwrap();
    db.set("imports", &vec!["arm"]).unwrap();
    drop(db);
    let db = StateDb::open(&dir).unwrap();
    let runs = db.runs().unwrap();
    assert_eq!(runs.len(), 1);
    assert_eq!(runs[0].record["state"], "succeeded");
    assert_eq!(runs[0].work["goal"], "(x)");
    let events = db.events(first, 10).unwrap();
    assert_eq!(events.len(), 1);
    assert!(events[0].1.contains("\"b\""));
    assert_eq!(
        db.get::<Vec<String>>("imports").unwrap(),
        Some(vec!["arm".into()])
    );
    assert_eq!(db.get::<Vec<String>>("nothing").unwrap(), None);
}

#[test]
fn a_file_that_is_not_a_database_is_refused_with_its_path() {
    let dir = temp_dir("garbage");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(skillhost_state::FILE), vec![0x42u8; 8192]).unwrap();
    let e = StateDb::open(&dir).unwrap_err().to_string();
    assert!(e.contains("state.sqlite3"), "{e}");
}

#[test]
fn the_audit_log_and_the_event_log_are_kept_and_pruned_to_their_bounds() {
    let dir = temp_dir("retention");
    let db = StateDb::open(&dir).unwrap();
    for i in 0..10u16 {
        let row = AuditRow {
            seq: 0,
            at: 100,
            who: "ops".into(),
            role: Some("operator".into()),
            method: "POST".into(),
            path: format!("/goals?{i}"),
            subject: None,
            status: 202 + i,
        };
        assert_eq!(db.append_audit(&row).unwrap(), u64::from(i) + 1);
    }
    assert_eq!(db.prune_audit(4).unwrap(), 6);
    let rows = db.audit(0, 100).unwrap();
    assert_eq!(
        rows.iter().map(|r| r.seq).collect::<Vec<_>>(),
        [7, 8, 9, 10]
    );
    assert_eq!((rows[0].status, rows[0].path.as_str()), (208, "/goals?6"));
    // Refusals are kept apart: ten of them push none of the accepted records out.
    for i in 0..10u64 {
        let row = AuditRow {
            seq: 0,
            at: 100,
            who: "dashboard".into(),
            role: Some("read-only".into()),
            method: "DELETE".into(),
            path: format!("/skills/x?{i}"),
            subject: None,
            status: 403,
        };
        db.append_audit(&row).unwrap();
    }
    assert_eq!(db.prune_audit(4).unwrap(), 6);
    let rows = db.audit(0, 100).unwrap();
    assert_eq!(
        rows.iter().map(|r| r.seq).collect::<Vec<_>>(),
        [7, 8, 9, 10, 17, 18, 19, 20]
    );

    for i in 0..20 {
        db.append_event(&format!("{{\"n\":{i}}}")).unwrap();
    }
    assert_eq!(db.prune_events(5, None).unwrap(), 15);
    assert_eq!(db.event_count().unwrap(), 5);
    assert_eq!(db.events(0, 100).unwrap()[0].0, 16, "the newest kept");
    // Nothing is older than a day; everything is older than -1 s.
    assert_eq!(db.prune_events(100, Some(86_400)).unwrap(), 0);
    assert_eq!(db.prune_events(100, Some(0)).unwrap(), 0);
    db.save_run(&StoredRun {
        id: 3,
        record: serde_json::json!({}),
        work: serde_json::json!({}),
    })
    .unwrap();
    db.delete_runs(&[3]).unwrap();
    assert!(db.runs().unwrap().is_empty());
    drop(db);
    // Reopened (layout 2 as written), the rows are still there.
    let db = StateDb::open(&dir).unwrap();
    assert_eq!(db.audit(8, 100).unwrap().len(), 6);
}

/// A commit that flips BOX-1's `full`, so every transaction changes something.
fn flip(w: &mut WorldModel, i: u64) {
    commit(
        w,
        vec![Change::SetAttribute {
            id: "BOX-1".into(),
            name: "full".into(),
            value: i.is_multiple_of(2).into(),
        }],
    );
}

#[test]
fn the_change_log_is_compacted_as_the_host_commits_and_stays_checkable() {
    use skillhost_state::{JOURNAL_KEEP, JOURNAL_MAX};
    let dir = temp_dir("compact");
    let db = StateDb::open(&dir).unwrap();
    let mut w = cell();
    db.reset_world(&w).unwrap();
    w.set_journal(db.journal());
    let commits = JOURNAL_MAX + JOURNAL_KEEP + 7;
    for i in 0..commits {
        flip(&mut w, i);
    }
    let logged = db.logged_transactions().unwrap();
    assert!(
        (JOURNAL_KEEP..=JOURNAL_MAX).contains(&logged),
        "{commits} commits left {logged} transactions in the log"
    );
    // The base replayed through what is left is still exactly the stored world.
    assert_eq!(db.check().unwrap(), (w.revision(), logged as usize));
    drop(db);
    let db = StateDb::open(&dir).unwrap();
    assert_eq!(
        db.world().unwrap().unwrap(),
        w,
        "the reopened world is the committed one"
    );
    // A row that a recent transaction does not explain is still found.
    let conn = rusqlite::Connection::open(dir.join(skillhost_state::FILE)).unwrap();
    conn.execute(
        "UPDATE entities SET body = replace(body, '\"full\":', '\"fill\":') WHERE id = 'BOX-1'",
        [],
    )
    .unwrap();
    let problems = db.inspect().unwrap().problems;
    assert!(
        problems.iter().any(|p| p.contains("`BOX-1` differs")),
        "{problems:?}"
    );
}

#[test]
fn a_compaction_folds_the_oldest_transactions_and_refuses_a_log_that_does_not_replay() {
    let dir = temp_dir("compact-now");
    let db = StateDb::open(&dir).unwrap();
    let mut w = cell();
    db.reset_world(&w).unwrap();
    w.set_journal(db.journal());
    for i in 0..10 {
        flip(&mut w, i);
    }
    assert_eq!(db.compact_journal(20).unwrap(), None, "nothing to fold");
    let done = db.compact_journal(3).unwrap().expect("folded");
    assert_eq!((done.folded, done.kept), (7, 3));
    assert_eq!(done.base_revision, w.revision() - 3);
    assert_eq!(db.check().unwrap(), (w.revision(), 3));
    let left: Vec<u64> = db.transactions().unwrap().iter().map(|t| t.0).collect();
    assert_eq!(left, [w.revision() - 2, w.revision() - 1, w.revision()]);
    // A damaged old transaction: the log is left as it is and the error names it.
    let conn = rusqlite::Connection::open(dir.join(skillhost_state::FILE)).unwrap();
    let oldest = w.revision() - 2;
    conn.execute(
        "UPDATE transactions SET changes = 'not json' WHERE revision = ?1",
        [oldest as i64],
    )
    .unwrap();
    let err = db.compact_journal(1).unwrap_err().to_string();
    assert!(err.contains(&format!("transaction {oldest}")), "{err}");
    assert_eq!(db.logged_transactions().unwrap(), 3, "nothing was folded");
}
