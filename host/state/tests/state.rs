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
