//! Hold conditions: what a skill declares must stay true while it runs is checked by the
//! host after every motion, on both robots, and a break ends the skill at that call.

use skillhost_runtime::{Argument, Context, Execution, Outcome};
use skillhost_tests::{disturbed_cell, library, runtime, sim_cell};
use skillhost_world::{HOLDING, View};

/// Runs shipped skill `name` from the library.
fn execute(ctx: &Context, name: &str, args: &[Argument]) -> Execution {
    runtime()
        .execute(library().get(name).unwrap(), ctx, args)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn held(ctx: &Context) -> Vec<String> {
    ctx.world
        .read()
        .relations(Some(HOLDING), None, None)
        .into_iter()
        .map(|r| r.object)
        .collect()
}

#[test]
fn a_box_taken_from_the_gripper_while_driving_ends_the_drive_at_that_call() {
    for profile in ["pr2", "little-helper"] {
        let (ctx, robot) = disturbed_cell(
            "logistics",
            profile,
            "[[disturbance]]\nwhen = { while-driving = 1 }\naction = \"remove-held\"\n",
        );
        let pick = execute(&ctx, "pick-up", &[Argument::entity("object", "BOX-2")]);
        assert!(pick.outcome.succeeded(), "{profile}: {}", pick.outcome);
        let before = ctx.world.read().get("robot").unwrap().pose;
        let drive = execute(&ctx, "drive-to", &[Argument::entity("to", "FEEDER")]);
        match &drive.outcome {
            Outcome::HoldFailed {
                condition,
                reason,
                after,
            } => {
                assert_eq!(condition, "(imply (not (hand-empty)) (grasping))");
                assert_eq!(reason, "(hand-empty) is false, but (grasping) is false");
                // The check came right after the navigation, the call it broke in.
                let n = drive
                    .calls
                    .iter()
                    .position(|c| c.call == "base.navigate-to")
                    .unwrap();
                assert_eq!(
                    after,
                    &format!("base.navigate-to (primitive call {})", n + 1)
                );
                assert_eq!(drive.calls.len(), n + 1, "{profile}: nothing ran after it");
            }
            other => panic!("{profile}: {other}"),
        }
        assert!(
            drive
                .outcome
                .to_string()
                .starts_with("hold condition failed: ")
        );
        // Truth: the box is gone. The drive's writes were not committed (the model still
        // has the robot where it was and holding the box, for the monitor to reconcile).
        let r = robot.lock();
        let w = r.world();
        assert!(
            !w.items[w.item_index("BOX-2").unwrap()].present,
            "{profile}"
        );
        assert!(
            drive.committed.is_empty(),
            "{profile}: {:?}",
            drive.committed
        );
        assert_eq!(ctx.world.read().get("robot").unwrap().pose, before);
        assert_eq!(held(&ctx), ["BOX-2"]);
    }
}

#[test]
fn a_hold_condition_already_broken_stops_the_skill_before_it_moves() {
    // The box is taken between the pick and the drive: the drive does not start moving.
    let (ctx, robot) = disturbed_cell(
        "logistics",
        "pr2",
        "[[disturbance]]\nwhen = { after-skill = 1 }\naction = \"remove-held\"\n",
    );
    let pick = execute(&ctx, "pick-up", &[Argument::entity("object", "BOX-2")]);
    assert!(pick.outcome.succeeded(), "{}", pick.outcome);
    let at = robot.lock().true_base();
    let drive = execute(&ctx, "drive-to", &[Argument::entity("to", "FEEDER")]);
    match &drive.outcome {
        Outcome::HoldFailed { after, .. } => assert_eq!(after, "the start of execution"),
        other => panic!("{other}"),
    }
    assert!(
        drive.calls.iter().all(|c| c.call != "base.navigate-to"),
        "{:?}",
        drive.calls
    );
    assert_eq!(robot.lock().true_base(), at, "the robot did not move");
}

#[test]
fn a_skill_that_lets_go_on_purpose_does_not_break_its_hold_condition() {
    // place-at holds `(imply (holding ?object) (grasping))` until it opens the gripper
    // and records the release; the arm's move away afterwards is checked and passes.
    let (ctx, robot) = sim_cell("logistics", "pr2", 1);
    assert!(
        execute(&ctx, "pick-up", &[Argument::entity("object", "BOX-2")])
            .outcome
            .succeeded()
    );
    let place = execute(
        &ctx,
        "place-at",
        &[
            Argument::entity("object", "BOX-2"),
            Argument::entity("to", "WORKSTATION"),
        ],
    );
    assert!(place.outcome.succeeded(), "{}", place.outcome);
    let names: Vec<&str> = place.calls.iter().map(|c| c.call.as_str()).collect();
    let open = names.iter().position(|c| *c == "gripper.open").unwrap();
    assert!(
        names[open..].iter().any(|c| c.starts_with("arm.")),
        "an arm motion after the release was checked: {names:?}"
    );
    let r = robot.lock();
    let w = r.world();
    assert_eq!(
        w.resting_on(w.item_index("BOX-2").unwrap())
            .map(|f| f.id.as_str()),
        Some("WORKSTATION")
    );
}
