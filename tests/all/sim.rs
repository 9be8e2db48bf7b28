//! Real components on the simulated robots: one binary, both profiles.

use parking_lot::{Mutex, RwLock};
use skillhost_runtime::{Argument, Context, Outcome};
use skillhost_sim::{Profile, Scenario, SimRobot};
use skillhost_tests::execute;
use skillhost_world::View;
use std::sync::Arc;

fn sim(profile: &str) -> (Context, Arc<Mutex<SimRobot>>) {
    let scenario = Scenario::shipped("logistics").unwrap();
    let profile = Arc::new(Profile::shipped(profile).unwrap());
    let world = scenario.world_model(&profile);
    let robot = Arc::new(Mutex::new(SimRobot::new(profile, &scenario, 3)));
    (
        Context {
            world: Arc::new(RwLock::new(world)),
            robot: robot.clone(),
            cancel: Default::default(),
        },
        robot,
    )
}

#[test]
fn the_same_component_senses_on_the_qr_robot_and_reports_why_not_on_the_tabletop_one() {
    let args = [Argument::entity("object", "BOX-2")];
    // The Little-Helper-like robot reads the box's QR code and updates the model.
    let (ctx, robot) = sim("little-helper");
    let before = ctx.world.read().get("BOX-2").unwrap().pose;
    let run = execute(&ctx, "find_box", &args);
    assert!(run.outcome.succeeded(), "{}", run.outcome);
    let after = ctx.world.read().get("BOX-2").unwrap().pose;
    let moved = (after.translation.vector - before.translation.vector).norm();
    assert!(
        moved > 0.0 && moved < 0.01,
        "a noisy measurement of a box that did not move: {moved} m"
    );
    assert_eq!(run.sim_time, robot.lock().profile().sensor.duration);
    // The PR2-like tabletop detector sees two KLT3147s but no ids: the same skill
    // says exactly that instead of guessing.
    let (ctx, _) = sim("pr2");
    let run = execute(&ctx, "find_box", &args);
    match run.outcome {
        Outcome::StepFailed { failure } => assert_eq!(
            (failure.step.as_str(), failure.reason.as_str()),
            ("detect", "BOX-2 not seen")
        ),
        other => panic!("expected the detect step to fail, got {other}"),
    }
}

#[test]
fn pick_up_takes_a_wide_box_by_its_rim_and_refuses_a_wide_solid_object() {
    for (profile, width) in [("pr2", "0.090"), ("little-helper", "0.110")] {
        // An open box: by the rim of a wall.
        let (ctx, robot) = sim(profile);
        let run = execute(&ctx, "pick_up", &[Argument::entity("object", "BOX-2")]);
        assert!(run.outcome.succeeded(), "{profile}: {}", run.outcome);
        assert!(
            run.logs.iter().any(|l| l.message.contains("(rim grasp)")),
            "{profile}: {:?}",
            run.logs
        );
        assert_eq!(robot.lock().held(), Some("BOX-2"));
        // The same size without walls to hold: refused, naming both widths.
        let (ctx, robot) = sim(profile);
        {
            let mut world = ctx.world.write();
            let mut tx = skillhost_world::ChangeSet::new();
            tx.record(
                &world,
                skillhost_world::Change::RemoveAttribute {
                    id: "BOX-2".into(),
                    name: "wall".into(),
                },
            )
            .unwrap();
            world.commit(&tx).unwrap();
        }
        let run = execute(&ctx, "pick_up", &[Argument::entity("object", "BOX-2")]);
        let Outcome::PreconditionsFailed { failures } = &run.outcome else {
            panic!(
                "{profile}: expected a precondition failure, got {}",
                run.outcome
            );
        };
        assert_eq!(
            failures[0].condition, "object fits the gripper",
            "{profile}"
        );
        assert!(
            failures[0]
                .reason
                .contains(&format!("the gripper opens to {width} m")),
            "{profile}: {}",
            failures[0].reason
        );
        assert!(
            robot.lock().events().len() == 1,
            "{profile}: nothing may move"
        );
    }
}
