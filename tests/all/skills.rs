//! What the station and machine skills do to the simulated world, checked against the
//! simulator's ground truth.

use parking_lot::Mutex;
use skillhost_robot::Base;
use skillhost_runtime::{Argument, Context};
use skillhost_sim::SimRobot;
use skillhost_tests::{disturbed_cell, execute, sim_cell};
use skillhost_world::View;
use std::sync::Arc;

const MOVED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../plugins/calibrate-at/conformance/moved-station.toml"
);

/// How far the station in the world model, seen from where the robot believes it is,
/// is from the true station seen from where the robot truly is, in the station's frame:
/// along its front edge, across it [m], yaw [rad].
fn station_error(ctx: &Context, robot: &Arc<Mutex<SimRobot>>) -> (f64, f64, f64) {
    let r = robot.lock();
    let believed = r.base_pose();
    let truth = r.world().fixture("PRESS-TABLE").unwrap().surface();
    let modelled = ctx.world.read().get("PRESS-TABLE").unwrap().pose;
    let a = believed.inverse() * modelled;
    let b = r.true_base().inverse() * truth;
    let d = a.inverse_transform_vector(&(b.translation.vector - a.translation.vector));
    (
        d.x.abs(),
        d.y.abs(),
        (a.rotation.inverse() * b.rotation).angle(),
    )
}

#[test]
fn calibration_puts_a_moved_station_where_the_robot_really_finds_it() {
    // The QR marker fixes all of the station's pose; touching its front face fixes the
    // depth and yaw, not the position along the edge.
    for (profile, along_after) in [("little-helper", Some(0.006)), ("pr2", None)] {
        for seed in [1, 2, 3] {
            let (ctx, robot) = sim_cell(MOVED, profile, seed);
            let go = execute(&ctx, "drive_to", &[Argument::entity("to", "PRESS-TABLE")]);
            assert!(go.outcome.succeeded(), "{}", go.outcome);
            let (along, across, yaw) = station_error(&ctx, &robot);
            assert!(
                across > 0.01 && yaw > 0.02,
                "{profile}/{seed}: the station is off: {along} / {across} m, {yaw} rad"
            );
            let cal = execute(
                &ctx,
                "calibrate_at",
                &[Argument::entity("station", "PRESS-TABLE")],
            );
            assert!(cal.outcome.succeeded(), "{profile}/{seed}: {}", cal.outcome);
            let (along2, across2, yaw2) = station_error(&ctx, &robot);
            assert!(
                across2 < 0.004,
                "{profile}/{seed}: {across2} m off across after calibration"
            );
            assert!(
                yaw2 < 0.01,
                "{profile}/{seed}: {yaw2} rad off after calibration"
            );
            match along_after {
                Some(tol) => assert!(along2 < tol, "{profile}/{seed}: {along2} m off along"),
                None => assert!(
                    (along2 - along).abs() < 0.01,
                    "{profile}/{seed}: along unchanged"
                ),
            }
            let world = ctx.world.read();
            let t = world.get("PRESS-TABLE").unwrap();
            assert_eq!(t.attribute("calibrated"), Some(&true.into()));
            // The approach pose moved with the station.
            assert!(
                cal.committed
                    .iter()
                    .any(|c| c.to_string().starts_with("PRESS-TABLE.approach-x"))
            );
            let touches = cal
                .calls
                .iter()
                .filter(|c| c.call == "arm.move-guarded")
                .count();
            assert_eq!(
                touches,
                if profile == "pr2" { 4 } else { 0 },
                "{profile}: 3 touches + check"
            );
        }
    }
}

#[test]
fn the_press_runs_after_its_button_is_pressed_on_both_robots() {
    for profile in ["pr2", "little-helper"] {
        let (ctx, robot) = sim_cell("rotor-caps", profile, 2);
        let go = execute(&ctx, "drive_to", &[Argument::entity("to", "PRESS-TABLE")]);
        assert!(go.outcome.succeeded(), "{}", go.outcome);
        assert_eq!(robot.lock().fixture_activated("PRESS"), Some(false));
        let run = execute(
            &ctx,
            "press_button",
            &[Argument::entity("machine", "PRESS")],
        );
        assert!(run.outcome.succeeded(), "{profile}: {}", run.outcome);
        assert_eq!(
            robot.lock().fixture_activated("PRESS"),
            Some(true),
            "{profile}"
        );
        let guarded = run
            .calls
            .iter()
            .filter(|c| c.call == "arm.move-guarded")
            .count();
        assert_eq!(guarded, if profile == "pr2" { 2 } else { 0 }, "{profile}");
    }
}

#[test]
fn pick_from_finds_and_records_what_the_world_model_did_not_know() {
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../plugins/pick-from/conformance/unknown-block.toml"
    );
    for (profile, id) in [("little-helper", "BLOCK-7"), ("pr2", "block-1")] {
        let (ctx, robot) = sim_cell(scenario, profile, 1);
        assert!(ctx.world.read().get(id).is_none());
        let run = execute(&ctx, "pick_from", &[Argument::entity("from", "TABLE")]);
        assert!(run.outcome.succeeded(), "{profile}: {}", run.outcome);
        let world = ctx.world.read();
        let e = world
            .get(id)
            .unwrap_or_else(|| panic!("{profile}: no {id}"));
        assert_eq!(e.kind, "part");
        assert!(!world.relations(Some("holding"), None, Some(id)).is_empty());
        assert_eq!(robot.lock().held(), Some("BLOCK-7"), "{profile}: truth");
    }
}

#[test]
fn a_place_stopped_by_a_collision_leaves_the_held_box_where_the_gripper_is_in_the_model() {
    // After the pick, a person puts BOX-1 where BOX-3 stood (the place the skill will
    // choose, as the model still has it free): the blind arm's descent meets it.
    let (ctx, robot) = disturbed_cell(
        "logistics",
        "little-helper",
        "[[disturbance]]\nwhen = { after-skill = 1 }\naction = \"move-item\"\nitem = \"BOX-1\"\nto = \"WORKSTATION\"\nat = [0.15, -0.08]\n",
    );
    let run = |name: &str, args: &[(&str, &str)]| {
        let args: Vec<Argument> = args.iter().map(|(n, v)| Argument::entity(n, v)).collect();
        execute(&ctx, name, &args)
    };
    let r = run("pick_up", &[("object", "BOX-3")]);
    assert!(r.outcome.succeeded(), "{}", r.outcome);
    let r = run("place_at", &[("object", "BOX-3"), ("to", "WORKSTATION")]);
    assert!(
        r.outcome.to_string().contains("collision with BOX-1"),
        "{}",
        r.outcome
    );
    let r = robot.lock();
    assert_eq!(r.held(), Some("BOX-3"));
    let truth = r.world().item("BOX-3").unwrap().pose.translation.vector;
    let w = ctx.world.read();
    let model = w.get("BOX-3").unwrap().pose.translation.vector;
    // Within the robot's localisation error, not where the arm lifted it.
    assert!(
        (model - truth).norm() < 0.03,
        "model {model:?}, truth {truth:?}"
    );
}
