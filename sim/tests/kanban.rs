//! The kanban exchange done with raw primitives on both simulated robots.

mod support;
use support::kanban;

use skillhost_robot::{Arm, Robot};
use skillhost_sim::{Profile, Scenario, SimRobot};
use std::sync::Arc;

fn run(profile: &str) -> (SimRobot, f64) {
    run_seed(profile, 1)
}

fn run_seed(profile: &str, seed: u64) -> (SimRobot, f64) {
    let scenario = Scenario::shipped("logistics").unwrap();
    let mut r = SimRobot::new(
        Arc::new(Profile::shipped(profile).unwrap()),
        &scenario,
        seed,
    );
    let t = kanban::exchange(&mut r).unwrap_or_else(|e| {
        panic!(
            "{profile}: {e}\n{}",
            skillhost_sim::events::to_json_lines(r.events())
        )
    });
    (r, t)
}

#[test]
fn both_robots_exchange_the_boxes_whatever_the_noise() {
    for (profile, seed) in ["pr2", "little-helper"]
        .into_iter()
        .flat_map(|p| (0..10).map(move |s| (p, s)))
    {
        let (r, t) = run_seed(profile, seed);
        let w = r.world();
        let on = |id: &str| {
            w.resting_on(w.item_index(id).unwrap())
                .map(|f| f.id.clone())
        };
        assert_eq!(
            on("BOX-3").as_deref(),
            Some("SHELF-2"),
            "{profile}, seed {seed}"
        );
        assert_eq!(
            on("BOX-1").as_deref(),
            Some("WORKSTATION"),
            "{profile}, seed {seed}: {}",
            skillhost_sim::events::to_json_lines(r.events())
        );
        assert_eq!(
            on("BOX-2").as_deref(),
            Some("WORKSTATION"),
            "{profile}, seed {seed}"
        );
        assert_eq!(r.held(), None);
        assert_eq!(r.clock(), t);
        // Tens of seconds, like the real robots (the published exchange was programmed
        // in minutes; its execution time is not published).
        assert!(t > 20.0 && t < 600.0, "{profile}: {t} s");
        eprintln!("{profile}: kanban exchange in {t:.1} s simulated");
    }
}

#[test]
fn the_robots_differ_in_how_they_do_it() {
    let (pr2, _) = run("pr2");
    let (lh, _) = run("little-helper");
    let strategies = |r: &SimRobot| -> Vec<String> {
        r.events()
            .iter()
            .filter_map(|e| match e {
                skillhost_sim::events::Event::Arm { strategy, .. } => Some(strategy.clone()),
                _ => None,
            })
            .collect()
    };
    assert!(strategies(&pr2).iter().all(|s| s == "planned"));
    assert!(strategies(&lh).iter().all(|s| s == "blind"));
    let guarded = |r: &SimRobot| {
        r.events()
            .iter()
            .filter(|e| matches!(e, skillhost_sim::events::Event::Guarded { .. }))
            .count()
    };
    assert_eq!(guarded(&pr2), 4);
    assert_eq!(guarded(&lh), 0);
}

#[test]
fn the_picture_of_a_run_shows_the_layout_the_path_and_where_the_boxes_went() {
    let scenario = Scenario::shipped("logistics").unwrap();
    let (r, t) = run("little-helper");
    let svg = skillhost_sim::render::render(&scenario, r.events());
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    for id in [
        "WORKSTATION",
        "FEEDER",
        "SHELF-1",
        "SHELF-2",
        "BOX-1",
        "BOX-2",
        "BOX-3",
        "BOX-4",
        "little-helper",
    ] {
        assert!(
            svg.contains(&format!(">{id}</text>")),
            "{id} is not labelled"
        );
    }
    assert!(svg.contains(&format!("logistics — little-helper — {t:.1} s simulated")));
    // Two drives out and one back: a path with at least three legs.
    let path = svg
        .lines()
        .find(|l| l.starts_with("<polyline"))
        .expect("a driven path");
    let points = path
        .split("points=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .split(' ')
        .count();
    assert!(points >= 4, "{path}");
    // BOX-3 is drawn where it was released on SHELF-2, not where it started.
    let before = skillhost_sim::render::render(&scenario, &[]);
    assert_ne!(before, svg);
    assert!(!before.contains("<polyline"));
}

#[test]
fn a_full_box_tipped_over_the_feeder_empties_into_it() {
    for profile in ["pr2", "little-helper"] {
        let scenario = Scenario::shipped("logistics").unwrap();
        let mut r = SimRobot::new(Arc::new(Profile::shipped(profile).unwrap()), &scenario, 2);
        kanban::pick(&mut r, "BOX-3").unwrap();
        let feeder = kanban::approach(&r, "FEEDER");
        kanban::drive(&mut r, &feeder).unwrap();
        assert_eq!(r.fixture_full("FEEDER"), Some(false));
        // Over the feeder, then turn the wrist until the opening points down.
        let over = r.world().fixture("FEEDER").unwrap().surface()
            * skillhost_robot::Point::new(0.0, -0.05, 0.35);
        let tool = r.tool_pose();
        let upright = skillhost_robot::Isometry::from_parts(over.coords.into(), tool.rotation);
        r.move_to(&upright)
            .unwrap_or_else(|e| panic!("{profile}: {e}"));
        assert!(
            r.world().item("BOX-3").unwrap().full,
            "{profile}: upright boxes do not pour"
        );
        // Roll the box over the wall it is held by (the tool's z axis runs along it).
        let tipped = |angle: f64| {
            let turn = skillhost_robot::Rotation::from_axis_angle(
                &skillhost_robot::Vector::z_axis(),
                angle,
            );
            skillhost_robot::Isometry::from_parts(over.coords.into(), tool.rotation * turn)
        };
        let poured = [2.0, -2.0]
            .into_iter()
            .any(|a| r.move_to(&tipped(a)).is_ok());
        assert!(poured, "{profile}: no tipping pose reachable");
        assert!(!r.world().item("BOX-3").unwrap().full, "{profile}");
        assert_eq!(r.fixture_full("FEEDER"), Some(true));
        assert!(r.events().iter().any(|e| matches!(e, skillhost_sim::events::Event::Pour { item, into, .. } if item == "BOX-3" && into == "FEEDER")));
    }
}

#[test]
fn the_little_helper_stows_two_boxes_in_its_rack_and_they_ride_along() {
    use skillhost_robot::{Base, Gripper, Isometry, Point};
    let scenario = Scenario::shipped("logistics").unwrap();
    let mut r = SimRobot::new(
        Arc::new(Profile::shipped("little-helper").unwrap()),
        &scenario,
        4,
    );
    let rack = r.profile().rack.clone().unwrap();
    // The two slots, side by side across the rack, in the base frame.
    let slot = |i: f64| {
        Point::new(
            rack.pose[0],
            rack.pose[1] + (i - 0.5) * rack.size[1] / 2.0,
            rack.pose[2],
        )
    };
    for (n, id) in ["BOX-2", "BOX-3"].iter().enumerate() {
        kanban::pick(&mut r, id).unwrap_or_else(|e| panic!("{id}: {e}"));
        let base = r.base_pose();
        let target = base * slot(n as f64);
        kanban::place_at(
            &mut r,
            &Isometry::translation(target.x, target.y, target.z),
            id,
        )
        .unwrap_or_else(|e| panic!("{id} into slot {n}: {e}"));
        assert_eq!(r.held(), None);
    }
    let in_rack = |r: &SimRobot| -> Vec<String> {
        r.events()
            .iter()
            .filter_map(|e| match e {
                skillhost_sim::events::Event::Release { item, on, .. } if on == "RACK" => {
                    Some(item.clone())
                }
                _ => None,
            })
            .collect()
    };
    assert_eq!(in_rack(&r), ["BOX-2", "BOX-3"]);
    // Drive away: both boxes come along, standing in the rack.
    let before: Vec<_> = ["BOX-2", "BOX-3"]
        .iter()
        .map(|id| r.true_base().inverse() * r.world().item(id).unwrap().pose)
        .collect();
    r.navigate_to(&kanban::approach(&r, "SHELF-2")).unwrap();
    for (id, rel) in ["BOX-2", "BOX-3"].iter().zip(before) {
        let now = r.true_base().inverse() * r.world().item(id).unwrap().pose;
        assert!(
            (now.translation.vector - rel.translation.vector).norm() < 1e-9,
            "{id} moved in the rack"
        );
    }
    // And one can be taken out of the rack again.
    kanban::pick(&mut r, "BOX-3").unwrap();
    assert_eq!(r.held(), Some("BOX-3"));
    assert!(r.gripper_status().width > 0.0);
}

#[test]
fn disturbances_fire_on_time_and_after_a_skill() {
    use skillhost_robot::RobotHooks;
    use skillhost_sim::disturbance::parse;
    let text = r#"
[[disturbance]]
when = { at = 0.5 }
action = "add-box"
id = "BOX-9"
on = "FEEDER"

[[disturbance]]
when = { after-skill = 2 }
action = "move-item"
item = "BOX-4"
to = "SHELF-2"
at = [0.2, -0.08]

[[disturbance]]
when = { after-skill = 2 }
action = "remove-item"
item = "BOX-1"
"#;
    let d = parse(text, std::path::Path::new("d.toml")).unwrap();
    let scenario = Scenario::shipped("logistics").unwrap();
    let mut r = SimRobot::new(
        Arc::new(Profile::shipped("little-helper").unwrap()),
        &scenario,
        4,
    )
    .with_disturbances(d);
    assert!(r.world().item("BOX-9").is_none());
    skillhost_robot::Perception::detect(&mut r, None).unwrap(); // 0.5 s pass
    skillhost_robot::Perception::detect(&mut r, None).unwrap();
    let w = r.world();
    assert_eq!(
        w.resting_on(w.item_index("BOX-9").unwrap())
            .map(|f| f.id.as_str()),
        Some("FEEDER")
    );
    r.execution_finished();
    assert!(r.world().item("BOX-1").unwrap().present);
    r.execution_finished();
    let w = r.world();
    assert!(!w.item("BOX-1").unwrap().present);
    assert_eq!(
        w.resting_on(w.item_index("BOX-4").unwrap())
            .map(|f| f.id.as_str()),
        Some("SHELF-2")
    );
    let said: Vec<String> = r
        .events()
        .iter()
        .filter_map(|e| match e {
            skillhost_sim::events::Event::Disturbance { what, .. } => Some(what.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(
        said,
        [
            "BOX-9 appeared on FEEDER",
            "BOX-4 moved to SHELF-2",
            "BOX-1 removed"
        ]
    );
}

#[test]
fn a_restored_robot_carries_on_exactly_where_the_saved_one_was() {
    use skillhost_robot::{Base, Perception, RobotHooks};
    let scenario = Scenario::shipped("logistics").unwrap();
    let profile = Arc::new(Profile::shipped("little-helper").unwrap());
    let mut saved = SimRobot::new(profile.clone(), &scenario, 9);
    // Mid-task: a box in the gripper, away from where the robot started.
    kanban::pick(&mut saved, "BOX-2").unwrap();
    saved
        .navigate_to(&kanban::approach(&saved, "SHELF-2"))
        .unwrap();
    let state = saved.save_state().expect("the simulator keeps its state");

    let mut restored = SimRobot::new(profile.clone(), &scenario, 9);
    assert_ne!(restored.snapshot(), saved.snapshot());
    restored.restore_state(&state).unwrap();
    assert_eq!(restored.snapshot(), saved.snapshot());
    assert_eq!(restored.held(), Some("BOX-2"));
    // Same world, same random stream: the next noisy detection and drive agree.
    for r in [&mut saved, &mut restored] {
        r.navigate_to(&kanban::approach(r, "SHELF-1")).unwrap();
    }
    let seen = |r: &mut SimRobot| format!("{:?}", r.detect(None).unwrap());
    assert_eq!(seen(&mut saved), seen(&mut restored));
    assert_eq!(restored.snapshot(), saved.snapshot());

    // Another scenario's or profile's state is refused and changes nothing.
    let mut pr2 = SimRobot::new(Arc::new(Profile::shipped("pr2").unwrap()), &scenario, 9);
    let before = pr2.snapshot();
    let e = pr2.restore_state(&state).unwrap_err();
    assert!(e.contains("little-helper"), "{e}");
    assert_eq!(pr2.snapshot(), before);
    assert!(pr2.restore_state("{not json").is_err());
}
