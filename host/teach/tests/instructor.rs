//! Closed loop with the simulator: a scripted instructor in the logistics scenario,
//! seen by the robot's camera as a noisy skeleton tracker sees people, teaching by
//! gestures and leading the robot with follow-me.

use parking_lot::Mutex;
use skillhost_robot::{Base, Point};
use skillhost_sim::instructor::{Instructor, Step, parse_script};
use skillhost_sim::rig::pointables;
use skillhost_sim::{Profile, Scenario, SimRig, SimRobot};
use skillhost_teach::fsm::{Outcome, State};
use skillhost_teach::{Candidate, Driver, Session, Slot};
use std::sync::Arc;

fn robot(profile: &str, seed: u64) -> (SimRobot, Scenario) {
    let scenario = Scenario::shipped("logistics").unwrap();
    let profile = Arc::new(Profile::shipped(profile).unwrap());
    (SimRobot::new(profile, &scenario, seed), scenario)
}

/// Plays `script` with the instructor starting at `start` (at most `limit` s), the
/// robot following when follow-me is on. Returns the session, the closest the base's
/// centre came to the person, and the distances sampled while the person walked with
/// follow-me on.
fn play(
    robot: &Arc<Mutex<SimRobot>>,
    script: &str,
    start: [f64; 2],
    slots: Vec<Slot>,
    seed: u64,
    limit: f64,
) -> (Session, f64, Vec<f64>) {
    let steps = parse_script(script, robot.lock().world()).unwrap();
    let mut rig = SimRig::new(robot.clone(), Instructor::new(1, start, 0.0, steps), seed);
    let mut teaching = Driver::new(slots);
    let (mut closest, mut walking) = (f64::INFINITY, Vec::new());
    while !rig.person.done() && teaching.t < limit {
        let t = teaching.t;
        let world = robot.lock().world().clone();
        teaching
            .tick(&mut rig, &|slot| candidates(&world, &slot.kind))
            .unwrap_or_else(|e| panic!("t = {t:.2}: {e}"));
        let (p, base) = (rig.person.position(), robot.lock().true_base());
        let d = (p[0] - base.translation.x).hypot(p[1] - base.translation.y);
        closest = closest.min(d);
        if teaching.session.teaching().following()
            && matches!(rig.person.current(), Some(Step::WalkTo(_)))
        {
            walking.push(d);
        }
    }
    assert!(rig.person.done(), "the script did not end within {limit} s");
    (teaching.session, closest, walking)
}

/// What may be pointed at, from the simulator's truth.
fn candidates(world: &skillhost_sim::World, kind: &str) -> Vec<Candidate> {
    pointables(world, kind)
        .into_iter()
        .map(|(id, position)| Candidate { id, position })
        .collect()
}

fn slot(step: usize, skill: &str, parameter: &str, kind: &str) -> Slot {
    Slot {
        step: (step + 1).to_string(),
        skill: skill.into(),
        parameter: parameter.into(),
        kind: kind.into(),
    }
}

/// Attention, two pointings at the workstation's boxes (0.3 m apart) with a
/// mistaken one taken back by a stop, and an abort that saves.
const TEACH_AT_THE_WORKSTATION: &str = r#"
[[step]]
gesture = "attention"
[[step]]
point-at = "BOX-3"
[[step]]
wait = 0.5
[[step]]
gesture = "stop"
[[step]]
point-at = "BOX-2"
[[step]]
wait = 0.5
[[step]]
point-at = "BOX-3"
[[step]]
wait = 0.5
[[step]]
gesture = "abort"
"#;

#[test]
fn an_instructor_teaches_two_boxes_corrects_a_pointing_and_saves_on_both_robots() {
    for profile in ["pr2", "little-helper"] {
        for seed in 0..10 {
            let r = Arc::new(Mutex::new(robot(profile, seed).0));
            // Beside the robot, 1.2 m to its left, at the workstation.
            let base = r.lock().true_base();
            let at = base * Point::new(0.3, 1.2, 0.0);
            let slots = vec![
                slot(1, "pick-up", "object", "box"),
                slot(4, "pick-up", "object", "box"),
            ];
            let (s, _, _) = play(
                &r,
                TEACH_AT_THE_WORKSTATION,
                [at.x, at.y],
                slots,
                seed,
                60.0,
            );
            let outcomes: Vec<&Outcome> = s.log().iter().flat_map(|l| &l.outcomes).collect();
            assert_eq!(
                s.teaching().state(),
                State::Saved,
                "{profile} seed {seed}: {outcomes:#?}"
            );
            assert!(
                outcomes.contains(&&Outcome::Redo {
                    slot: 0,
                    was: "BOX-3".into()
                }),
                "{profile} seed {seed}: {outcomes:#?}"
            );
            assert_eq!(
                s.teaching().values(),
                [Some("BOX-2".to_string()), Some("BOX-3".to_string())],
                "{profile} seed {seed}"
            );
        }
    }
}

#[test]
fn a_script_with_a_bad_step_is_refused_with_the_step_and_the_reason() {
    let (r, _) = robot("pr2", 0);
    let w = r.world();
    for (script, want) in [
        (
            "[[step]]\npoint-at = \"BOX-9\"\n",
            "step 1: point-at `BOX-9`: no such item or fixture",
        ),
        (
            "[[step]]\nwait = 1\n[[step]]\ngesture = \"wave\"\n",
            "step 2: unknown gesture `wave`",
        ),
        (
            "[[step]]\nwalk-to = [1.0, 99.0]\n",
            "step 1: walk-to (1, 99) is off the floor",
        ),
        (
            "[[step]]\nwait = 1\nhide-arm = 1\n",
            "step 1: give exactly one of",
        ),
        ("[[step]]\nwait = -1\n", "step 1: wait = -1"),
        ("[[step]]\njump = 1\n", "unknown field `jump`"),
    ] {
        let e = parse_script(script, w).unwrap_err().to_string();
        assert!(e.contains(want), "{script}: {e}");
    }
}

/// The instructor asks for attention, puts a hand on the chest, then walks slowly
/// across the hall (the robot turns to them first) and stops.
const LEAD: &str = r#"
[[step]]
gesture = "attention"
[[step]]
gesture = "follow"
[[step]]
walk-to = [3.4, 2.8]
[[step]]
walk-to = [4.8, 2.8]
[[step]]
walk-to = [5.2, 3.4]
[[step]]
wait = 6.0
[[step]]
gesture = "stop"
"#;

#[test]
fn follow_me_keeps_the_robot_near_a_walking_instructor_without_collisions() {
    for profile in ["pr2", "little-helper"] {
        for seed in [0, 1, 2] {
            let r = Arc::new(Mutex::new(robot(profile, seed).0));
            // Out in the hall, the instructor 1.4 m away, 40° to the right.
            let start = skillhost_robot::math::planar(1.2, 3.0, 0.0);
            r.lock().navigate_to(&start).unwrap();
            let base = r.lock().true_base();
            let at = base * Point::new(1.07, -0.9, 0.0);
            let slots = vec![slot(0, "drive-to", "to", "location")];
            let (s, closest, walking) = play(&r, LEAD, [at.x, at.y], slots, seed, 120.0);
            let log: Vec<_> = s
                .log()
                .iter()
                .map(|l| (l.recognised.gesture, l.recognised.t))
                .collect();
            assert!(
                !walking.is_empty(),
                "{profile} {seed}: never followed: {log:?}"
            );
            let far = walking.iter().cloned().fold(0.0, f64::max);
            // The base's centre never came within 0.8 m of the person (its footprint
            // stays clear of them), never fell more than 2.2 m behind (the camera
            // keeps them in range), and every drive cycle was free of the fixtures
            // (`play` fails on a collision).
            assert!(
                closest >= 0.8,
                "{profile} {seed}: came within {closest:.2} m"
            );
            assert!(
                far <= 2.2,
                "{profile} {seed}: fell {far:.2} m behind: {log:?}"
            );
            // Standing still at the end, about the set distance away.
            let end = r.lock().true_base();
            let d = (end.translation.x - 5.2).hypot(end.translation.y - 3.4);
            assert!(
                (d - 1.2).abs() < 0.3,
                "{profile} {seed}: ended {d:.2} m away"
            );
            assert!(!s.teaching().following(), "the stop ended follow-me");
        }
    }
}

#[test]
fn a_person_told_to_point_walks_towards_the_target_but_stays_near_the_robot() {
    use skillhost_sim::instructor::{POINTING_DISTANCE, WAIT_FOR_ROBOT, standpoint};
    let gap = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    let robot = [0.0, 0.0];
    // A near target: the person stops 1 m short of it, on the robot's side.
    let at = standpoint([0.0, -1.0], [2.5, 0.0], robot).expect("walks");
    assert!(
        (gap(at, [2.5, 0.0]) - POINTING_DISTANCE).abs() < 1e-9,
        "{at:?}"
    );
    assert!(at[1].abs() < 1e-9, "{at:?}");
    // A far one: no farther than the robot waits for, so the walk ends in its view.
    let at = standpoint([0.0, -1.0], [8.0, 0.0], robot).expect("walks");
    assert!(gap(at, robot) < WAIT_FOR_ROBOT, "{at:?}");
    assert!(at[0] > 1.5, "{at:?}");
    // Already as close as that: points from where they are.
    assert_eq!(standpoint([2.0, 0.2], [2.5, 0.0], robot), None);
}
