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
