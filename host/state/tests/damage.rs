//! A state database written by the code, then damaged row by row with rusqlite: the
//! restore leaves out exactly the bad rows (naming each and why) and starts with the
//! rest; the check lists exactly what is wrong and where.

use rusqlite::{Connection, params};
use skillhost_state::{FILE, StateDb};
use skillhost_world::math::Isometry;
use skillhost_world::{ATTACHED, Change, ChangeSet, Entity, Relation, View, WorldModel};
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skillhost-damage-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A state directory with a robot, a rack on it, two boxes and one logged drive.
fn written(name: &str) -> PathBuf {
    let dir = temp_dir(name);
    let db = StateDb::open(&dir).unwrap();
    let mut w = WorldModel::new();
    w.insert(Entity::new("robot", "robot")).unwrap();
    w.insert(Entity::new("RACK", "rack").at(Isometry::translation(-0.3, 0.0, 0.6)))
        .unwrap();
    for id in ["BOX-1", "BOX-2"] {
        w.insert(Entity::new(id, "box").at(Isometry::translation(1.0, 0.0, 0.8)))
            .unwrap();
    }
    w.relate(Relation::new(ATTACHED, "RACK", "robot")).unwrap();
    w.relate(Relation::new("on", "BOX-1", "RACK")).unwrap();
    db.reset_world(&w).unwrap();
    w.set_journal(db.journal());
    let mut tx = ChangeSet::new();
    tx.record(
        &w,
        Change::SetPose {
            id: "robot".into(),
            pose: Isometry::translation(2.0, 0.0, 0.0),
        },
    )
    .unwrap();
    w.commit(&tx).unwrap();
    assert_eq!(db.check().unwrap(), (7, 1), "whole before the damage");
    dir
}

fn sql(dir: &Path) -> Connection {
    Connection::open(dir.join(FILE)).unwrap()
}

/// Replaces `pointer` in entity `id`'s stored body with `value` (JSON).
fn damage_entity(dir: &Path, id: &str, pointer: &str, value: serde_json::Value) {
    let c = sql(dir);
    let body: String = c
        .query_row("SELECT body FROM entities WHERE id = ?1", [id], |r| {
            r.get(0)
        })
        .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&body).unwrap();
    *v.pointer_mut(pointer).unwrap() = value;
    c.execute(
        "UPDATE entities SET body = ?2 WHERE id = ?1",
        params![id, v.to_string()],
    )
    .unwrap();
}

/// The restored world and the quarantine report, one line per row.
fn restore(dir: &Path) -> (WorldModel, Vec<String>) {
    let r = StateDb::open(dir)
        .unwrap()
        .restore_world()
        .unwrap()
        .unwrap();
    (
        r.world,
        r.quarantined.iter().map(ToString::to_string).collect(),
    )
}

fn problems(dir: &Path) -> Vec<String> {
    StateDb::open(dir).unwrap().inspect().unwrap().problems
}

#[test]
fn a_null_pose_as_old_builds_wrote_nan_is_quarantined() {
    let dir = written("null-pose");
    // serde_json writes NaN as `null`: what a NaN pose left in the rows.
    damage_entity(
        &dir,
        "BOX-2",
        "/pose/translation/0",
        serde_json::Value::Null,
    );
    let (w, q) = restore(&dir);
    assert_eq!(q.len(), 1, "{q:?}");
    assert!(
        q[0].starts_with("entities row `BOX-2`: does not parse: invalid type: null"),
        "{q:?}"
    );
    assert!(w.get("BOX-2").is_none());
    assert_eq!(w.entities().len(), 3, "the rest is there");
    assert_eq!(w.revision(), 7);
    let p = problems(&dir);
    assert!(
        p.iter().any(|p| p.starts_with("entities row `BOX-2`")),
        "{p:?}"
    );
    assert!(
        p.iter()
            .any(|p| p.contains("entity `BOX-2`") && p.contains("no valid entities row")),
        "{p:?}"
    );
    // `world()` (the host's start) starts too.
    let db = StateDb::open(&dir).unwrap();
    assert_eq!(db.world().unwrap().unwrap().entities().len(), 3);
    let e = db.check().unwrap_err().to_string();
    assert!(e.contains("damaged state") && e.contains("BOX-2"), "{e}");
}

#[test]
fn an_out_of_bounds_pose_and_a_zero_rotation_are_quarantined() {
    let dir = written("bounds");
    damage_entity(&dir, "BOX-1", "/pose/translation/2", 1.7e308.into());
    damage_entity(
        &dir,
        "BOX-2",
        "/pose/rotation",
        serde_json::json!([0, 0, 0, 0]),
    );
    let (w, q) = restore(&dir);
    assert_eq!(q.len(), 3, "{q:?}");
    assert!(
        q[0].starts_with("entities row `BOX-1`: entity `BOX-1`: pose position (1.0, 0.0, 1.7e308)")
            && q[0].contains("outside the world's bounds"),
        "{q:?}"
    );
    assert!(
        q[1].starts_with("entities row `BOX-2`") && q[1].contains("not a unit quaternion"),
        "{q:?}"
    );
    // Box 1's relation went with it.
    assert!(
        q[2].starts_with("relations row on(BOX-1, RACK)") && q[2].contains("BOX-1"),
        "{q:?}"
    );
    assert_eq!(w.entities().len(), 2);
    assert!(w.holds(&Relation::new(ATTACHED, "RACK", "robot")));
}

#[test]
fn an_unknown_kind_and_a_relation_to_a_missing_entity_are_quarantined() {
    let dir = written("kind");
    damage_entity(&dir, "BOX-2", "/kind", "spaceship".into());
    let c = sql(&dir);
    c.execute(
        "INSERT INTO relations (name, subject, object) VALUES ('on', 'BOX-1', 'GHOST')",
        [],
    )
    .unwrap();
    c.execute(
        "INSERT INTO kinds (kind, parent) VALUES ('klt', 'nope')",
        [],
    )
    .unwrap();
    drop(c);
    let (w, q) = restore(&dir);
    assert_eq!(q.len(), 3, "{q:?}");
    assert_eq!(
        q[0],
        "kinds row `klt`: its parent `nope` is not defined (or is in a cycle)"
    );
    assert!(q[1].starts_with("entities row `BOX-2`: "), "{q:?}");
    assert_eq!(
        q[2],
        "relations row on(BOX-1, GHOST): no entity `GHOST` in the world model"
    );
    assert!(q[1].contains("spaceship"), "{q:?}");
    assert!(q[2].contains("GHOST"), "{q:?}");
    assert_eq!(w.entities().len(), 3);
    let p = problems(&dir);
    for want in [
        "kinds row `klt`",
        "entities row `BOX-2`",
        "relations row on(BOX-1, GHOST)",
    ] {
        assert!(p.iter().any(|p| p.starts_with(want)), "{want}: {p:?}");
    }
}

#[test]
fn rows_that_are_not_json_or_belong_to_another_id_are_quarantined() {
    let dir = written("garbage-rows");
    let c = sql(&dir);
    c.execute(
        "UPDATE entities SET body = 'not json' WHERE id = 'BOX-1'",
        [],
    )
    .unwrap();
    c.execute(
        "UPDATE entities SET body = replace(body, '\"BOX-2\"', '\"BOX-9\"') WHERE id = 'BOX-2'",
        [],
    )
    .unwrap();
    c.execute("UPDATE meta SET value = 'six' WHERE key = 'revision'", [])
        .unwrap();
    drop(c);
    let (w, q) = restore(&dir);
    assert_eq!(q.len(), 4, "{q:?}");
    assert!(
        q[0].starts_with(
            "meta row `revision`: `six` is not a number; using the last logged revision, 7"
        ),
        "{q:?}"
    );
    assert!(
        q[1].starts_with("entities row `BOX-1`: does not parse"),
        "{q:?}"
    );
    assert_eq!(q[2], "entities row `BOX-2`: its body is entity `BOX-9`");
    assert!(q[3].starts_with("relations row on(BOX-1, RACK)"), "{q:?}");
    assert_eq!(w.revision(), 7);
    assert_eq!(w.entities().len(), 2);
}

#[test]
fn the_check_names_a_damaged_base_and_log() {
    let dir = written("log");
    let c = sql(&dir);
    let base: String = c
        .query_row("SELECT value FROM meta WHERE key = 'world-base'", [], |r| {
            r.get(0)
        })
        .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&base).unwrap();
    v["entities"][1]["pose"]["translation"][0] = serde_json::Value::Null;
    c.execute(
        "UPDATE meta SET value = ?1 WHERE key = 'world-base'",
        [v.to_string()],
    )
    .unwrap();
    drop(c);
    let p = problems(&dir);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].starts_with("world-base entity 2 (`BOX-2`): does not parse: invalid type: null"),
        "{p:?}"
    );
    // The base is fine again, a logged change is not.
    let dir = written("log-2");
    let c = sql(&dir);
    c.execute(
        "UPDATE transactions SET changes = replace(changes, '2.0', 'null') WHERE revision = 7",
        [],
    )
    .unwrap();
    drop(c);
    let p = problems(&dir);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].starts_with("transaction 7: does not parse"), "{p:?}");
    // Restoring does not read the log: the rows are whole.
    assert!(restore(&dir).1.is_empty());
}

#[test]
fn the_check_names_each_row_that_differs_from_the_log() {
    let dir = written("differs");
    let c = sql(&dir);
    damage_entity(&dir, "BOX-1", "/size/0", 0.5.into());
    c.execute("DELETE FROM relations WHERE name = 'attached'", [])
        .unwrap();
    c.execute(
        "INSERT INTO relations (name, subject, object) VALUES ('on', 'BOX-2', 'RACK')",
        [],
    )
    .unwrap();
    drop(c);
    let p = problems(&dir);
    assert_eq!(
        p,
        vec![
            "entities row `BOX-1` differs from the base replayed through 1 transaction(s) in size",
            "relations row on(BOX-2, RACK) is not in the base replayed through 1 transaction(s)",
            "relation attached(RACK, robot) of the base replayed through 1 transaction(s) has no valid relations row",
        ]
    );
}
