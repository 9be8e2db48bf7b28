//! Seeded random faults: each does what it says, is logged, and leaves the robot's own
//! noise as it was.

mod support;
use support::kanban;

use skillhost_robot::{Base, GripState, Gripper, Perception, PrimitiveError, RobotHooks};
use skillhost_sim::events::{Event, to_json_lines};
use skillhost_sim::faults::{Faults, MovedStation};
use skillhost_sim::{Profile, Scenario, SimRobot};
use std::sync::Arc;

fn robot(faults: Option<Faults>) -> SimRobot {
    let scenario = Scenario::shipped("logistics").unwrap();
    let r = SimRobot::new(Arc::new(Profile::shipped("pr2").unwrap()), &scenario, 3);
    match faults {
        Some(f) => r.with_faults(f),
        None => r,
    }
}

fn faults_logged(r: &SimRobot) -> Vec<String> {
    r.events()
        .iter()
        .filter_map(|e| match e {
            Event::Disturbance { what, .. } if what.starts_with("fault: ") => Some(what.clone()),
            _ => None,
        })
        .collect()
}

#[test]
fn without_faults_firing_the_run_is_the_same_as_without_faults() {
    let mut plain = robot(None);
    let mut quiet = robot(Some(Faults::none(99)));
    kanban::exchange(&mut plain).unwrap();
    kanban::exchange(&mut quiet).unwrap();
    assert_eq!(to_json_lines(plain.events()), to_json_lines(quiet.events()));
}

#[test]
fn each_fault_happens_and_is_logged() {
    let every = |f: fn(&mut Faults)| {
        let mut faults = Faults::none(1);
        f(&mut faults);
        robot(Some(faults))
    };
    // Missed detections: nothing is reported.
    let mut r = every(|f| f.missed_detection = 1.0);
    let seen = r.detect(None).unwrap();
    assert!(seen.iter().all(|d| d.kind == "marker"), "{seen:?}");
    assert!(
        faults_logged(&r)[0].contains("not detected"),
        "{:?}",
        faults_logged(&r)
    );

    // A slipping grasp: the fingers close on nothing and the box stays.
    let mut r = every(|f| f.gripper_slip = 1.0);
    let err = kanban::pick(&mut r, "BOX-2").unwrap_err();
    assert_eq!(r.held(), None, "{err}");
    assert_eq!(r.gripper_status().state, GripState::NoPart);
    assert!(
        faults_logged(&r)
            .iter()
            .any(|w| w.contains("BOX-2 slipped"))
    );

    // A drive that stops halfway: an error, the robot somewhere on the way.
    let mut r = every(|f| f.navigation_failure = 1.0);
    let start = r.true_base();
    let goal = kanban::approach(&r, "SHELF-1");
    match r.navigate_to(&goal) {
        Err(PrimitiveError::Failed(m)) => assert!(m.contains("stopped after"), "{m}"),
        other => panic!("expected a failed drive, got {other:?}"),
    }
    let (moved, left) = (
        (r.true_base().translation.vector - start.translation.vector).norm(),
        (r.true_base().translation.vector - goal.translation.vector).norm(),
    );
    assert!(moved > 0.3 && left > 0.3, "moved {moved}, {left} to go");

    // Deviation: the robot arrives off where it believes it is, by more than its noise.
    let mut off = every(|f| f.navigation_deviation = 0.2);
    let mut on = robot(None);
    for r in [&mut off, &mut on] {
        r.navigate_to(&goal).unwrap();
    }
    let gap =
        |r: &SimRobot| (r.true_base().translation.vector - r.base_pose().translation.vector).norm();
    assert!(gap(&off) > gap(&on) + 0.02, "{} vs {}", gap(&off), gap(&on));

    // A station moved after the first skill, with what stands on it.
    let mut r = every(|f| {
        f.moved_station = Some(MovedStation {
            fixture: "WORKSTATION".into(),
            after_skill: 1,
            shift: [0.03, -0.02],
        })
    });
    let before = r.world().item("BOX-2").unwrap().pose;
    let station = r.world().fixture("WORKSTATION").unwrap().pose;
    r.execution_finished();
    let after = r.world().item("BOX-2").unwrap().pose;
    let shift = after.translation.vector - before.translation.vector;
    assert!(
        (shift.x - 0.03).abs() < 1e-9 && (shift.y + 0.02).abs() < 1e-9,
        "{shift}"
    );
    let f = r.world().fixture("WORKSTATION").unwrap().pose;
    assert!((f.translation.x - station.translation.x - 0.03).abs() < 1e-9);
    assert!(
        faults_logged(&r)
            .iter()
            .any(|w| w.contains("WORKSTATION moved"))
    );
}

#[test]
fn fault_files_are_checked() {
    let path = std::path::Path::new("faults.toml");
    let ok = Faults::parse(
        "seed = 4\nmissed-detection = 0.1\n[moved-station]\nfixture = \"FEEDER\"\nafter-skill = 2\nshift = [0.01, 0.0]\n",
        path,
    )
    .unwrap();
    assert_eq!(ok.moved_station.unwrap().after_skill, 2);
    let e = Faults::parse("seed = 4\ngripper-slip = 1.5\n", path)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("faults.toml") && e.contains("gripper-slip"),
        "{e}"
    );
    let e = Faults::parse("seed = 4\nslip = 0.1\n", path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("slip"), "{e}");
}
