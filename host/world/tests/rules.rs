//! Every value committed to the world model is valid; a refusal names the entity and
//! the value and leaves the model as it was.

use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use skillhost_world::math::{Isometry, Vector};
use skillhost_world::{
    ATTACHED, Change, ChangeSet, Entity, HOLDING, MAX_COORDINATE, Relation, View, WorldError,
    WorldModel,
};

/// The robot at the origin carrying a rack, which carries a box; it holds another.
fn cell() -> WorldModel {
    let mut w = WorldModel::new();
    w.insert(Entity::new("robot", "robot")).unwrap();
    w.insert(Entity::new("RACK", "rack").at(Isometry::translation(-0.3, 0.0, 0.6)))
        .unwrap();
    w.insert(Entity::new("BOX-1", "box").at(Isometry::translation(-0.3, 0.1, 0.7)))
        .unwrap();
    w.insert(Entity::new("BOX-2", "box").at(Isometry::translation(0.5, 0.0, 0.9)))
        .unwrap();
    w.relate(Relation::new(ATTACHED, "RACK", "robot")).unwrap();
    w.relate(Relation::new(ATTACHED, "BOX-1", "RACK")).unwrap();
    w.relate(Relation::new(HOLDING, "robot", "BOX-2")).unwrap();
    w
}

fn pose(x: f64, y: f64, z: f64) -> Isometry {
    Isometry::translation(x, y, z)
}

/// A pose at (1, 0, 0) with a raw (possibly non-unit) quaternion `[i, j, k, w]`.
fn raw(i: f64, j: f64, k: f64, w: f64) -> Isometry {
    Isometry::from_parts(
        Translation3::new(1.0, 0.0, 0.0),
        UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k)),
    )
}

fn set_pose(id: &str, pose: Isometry) -> Change {
    Change::SetPose {
        id: id.into(),
        pose,
    }
}

/// Records and commits one change; asserts the refusal names `entity` and says `why`,
/// and that neither the transaction nor the model changed. The error's text.
fn refused(w: &mut WorldModel, change: Change, entity: &str, why: &str) -> String {
    let before = w.clone();
    let mut tx = ChangeSet::new();
    let e = tx.record(w, change).unwrap_err();
    assert!(tx.is_empty(), "nothing recorded");
    assert!(w.commit(&tx).unwrap().is_empty());
    let text = e.to_string();
    assert!(
        matches!(&e, WorldError::InvalidValue { entity: id, .. } if id == entity),
        "{text}"
    );
    assert!(text.contains(why), "{text}");
    assert_eq!(*w, before, "model unchanged");
    text
}

#[test]
fn non_finite_poses_are_refused() {
    let mut w = cell();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let text = refused(
            &mut w,
            set_pose("BOX-2", pose(bad, 0.0, 0.0)),
            "BOX-2",
            "non-finite",
        );
        assert!(
            text.contains(&format!("position ({bad:?}, 0.0, 0.0)")),
            "{text}"
        );
        refused(
            &mut w,
            set_pose("robot", raw(bad, 0.0, 0.0, 1.0)),
            "robot",
            "non-finite",
        );
        let entity = Entity::new("NEW", "box").at(pose(0.0, bad, 0.0));
        refused(&mut w, Change::AddEntity { entity }, "NEW", "non-finite");
    }
}

#[test]
fn a_huge_pose_with_a_rotation_on_a_carrier_is_refused_before_it_reaches_a_child() {
    let mut w = cell();
    let huge = Isometry::new(Vector::new(1.7e308, 0.0, 0.0), Vector::z() * 1.0);
    let text = refused(
        &mut w,
        set_pose("robot", huge),
        "robot",
        "outside the world's bounds",
    );
    assert!(text.contains("position (1.7e308, 0.0, 0.0)"), "{text}");
    // Then a rotation: every pose stays finite (this used to commit NaN poses).
    let turn = Isometry::new(Vector::zeros(), Vector::z() * 1.0);
    let mut tx = ChangeSet::new();
    tx.record(&w, set_pose("robot", turn)).unwrap();
    w.commit(&tx).unwrap();
    for e in w.entities() {
        let p = e.pose.translation.vector;
        assert!(p.iter().all(|v| v.is_finite()), "{}: {p}", e.id);
    }
}

#[test]
fn a_carried_pose_out_of_bounds_is_refused_and_names_the_child() {
    let mut w = cell();
    // The robot itself stays inside the bounds; the box it holds 0.5 m ahead would not.
    let edge = pose(MAX_COORDINATE - 0.1, 0.0, 0.0);
    let text = refused(
        &mut w,
        set_pose("robot", edge),
        "BOX-2",
        "outside the world's bounds",
    );
    assert!(text.contains("carried along by `robot`"), "{text}");
    // Two levels down: the box on the rack, 0.1 m to the side of it.
    let edge = pose(0.0, MAX_COORDINATE - 0.05, 0.0);
    let text = refused(
        &mut w,
        set_pose("robot", edge),
        "BOX-1",
        "outside the world's bounds",
    );
    assert!(text.contains("carried along by `robot`"), "{text}");
}

#[test]
fn a_commit_replays_and_refuses_what_another_commit_made_invalid() {
    let mut w = cell();
    w.insert(Entity::new("BOX-3", "box")).unwrap();
    // Recorded while the robot does not hold box 3 ...
    let mut drive = ChangeSet::new();
    drive
        .record(&w, set_pose("robot", pose(0.0, MAX_COORDINATE - 1.0, 0.0)))
        .unwrap();
    // ... which it picks, 2 m to the side, before the drive commits.
    let mut pick = ChangeSet::new();
    pick.record(&w, set_pose("BOX-3", pose(0.0, 2.0, 0.0)))
        .unwrap();
    let relation = Relation::new(HOLDING, "robot", "BOX-3");
    pick.record(&w, Change::AddRelation { relation }).unwrap();
    w.commit(&pick).unwrap();
    let before = w.clone();
    let e = w.commit(&drive).unwrap_err();
    assert!(
        matches!(&e, WorldError::InvalidValue { entity, .. } if entity == "BOX-3"),
        "{e}"
    );
    assert_eq!(w, before);
}

#[test]
fn out_of_bounds_poses_are_refused_on_every_axis() {
    let mut w = cell();
    let far = MAX_COORDINATE * 1.01;
    for p in [
        pose(far, 0.0, 0.0),
        pose(0.0, -far, 0.0),
        pose(0.0, 0.0, far),
    ] {
        refused(
            &mut w,
            set_pose("BOX-2", p),
            "BOX-2",
            "outside the world's bounds",
        );
    }
    // Exactly on the bound is inside.
    let mut tx = ChangeSet::new();
    let entity = Entity::new("FAR", "box").at(pose(MAX_COORDINATE, -MAX_COORDINATE, 0.0));
    tx.record(&w, Change::AddEntity { entity }).unwrap();
}

#[test]
fn zero_and_far_from_unit_quaternions_are_refused() {
    let mut w = cell();
    for q in [
        raw(0.0, 0.0, 0.0, 0.0),
        raw(0.0, 0.0, 0.0, 2.0),
        raw(0.0, 0.0, 0.5, 0.5),
    ] {
        refused(
            &mut w,
            set_pose("BOX-2", q),
            "BOX-2",
            "not a unit quaternion",
        );
    }
    let entity = Entity::new("NEW", "box").at(raw(0.0, 0.0, 0.0, 0.0));
    refused(
        &mut w,
        Change::AddEntity { entity },
        "NEW",
        "not a unit quaternion",
    );
}

#[test]
fn a_nearly_unit_quaternion_is_normalised() {
    let mut w = cell();
    let mut tx = ChangeSet::new();
    tx.record(&w, set_pose("BOX-2", raw(0.0, 0.0, 0.0, 1.0005)))
        .unwrap();
    let entity = Entity::new("NEW", "box").at(raw(0.0, 0.0, 0.6 * 0.9995, 0.8 * 0.9995));
    tx.record(&w, Change::AddEntity { entity }).unwrap();
    w.commit(&tx).unwrap();
    for id in ["BOX-2", "NEW"] {
        let norm = w.get(id).unwrap().pose.rotation.coords.norm();
        assert!((norm - 1.0).abs() < 1e-12, "{id}: {norm}");
    }
    // The log holds the normalised pose, so a replay reproduces the model exactly.
    let Change::SetPose { pose, .. } = &tx.changes()[0] else {
        panic!("{:?}", tx.changes()[0])
    };
    assert_eq!(*pose, w.get("BOX-2").unwrap().pose);
}

#[test]
fn sizes_and_numbers_must_be_finite() {
    let mut w = cell();
    let entity = Entity::new("NEW", "box").sized(f64::NAN, 0.1, 0.1);
    refused(
        &mut w,
        Change::AddEntity { entity },
        "NEW",
        "must be finite",
    );
    let entity = Entity::new("NEW", "box").with("weight", f64::INFINITY);
    refused(
        &mut w,
        Change::AddEntity { entity },
        "NEW",
        "not a finite number",
    );
    let change = Change::SetAttribute {
        id: "BOX-1".into(),
        name: "weight".into(),
        value: f64::NAN.into(),
    };
    refused(&mut w, change, "BOX-1", "not a finite number");
}

#[test]
fn a_deeply_nested_snapshot_is_a_json_error() {
    // serde_json's recursion limit (128) is in force: an attribute nested 10^5 deep.
    let deep = "[".repeat(100_000) + &"]".repeat(100_000);
    let text = format!(
        r#"{{"kinds":{{}},"entities":[{{"id":"B","kind":"box","pose":{{"rotation":[0,0,0,1],"translation":[0,0,0]}},"size":[0,0,0],"attributes":{{"a":{deep}}}}}],"relations":[],"revision":0}}"#
    );
    let e = serde_json::from_str::<skillhost_world::Snapshot>(&text).unwrap_err();
    assert!(e.to_string().contains("recursion limit"), "{e}");
}
