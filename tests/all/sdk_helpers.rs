//! The SDK's contract helpers, run in a real component on the simulated robot: where an
//! item is, its location's approach pose, and whether the robot stands there.

use skillhost_runtime::{Argument, Outcome};
use skillhost_tests::{execute, sim_cell};
use skillhost_world::Value;

fn values(outcome: &Outcome) -> Vec<(String, Value)> {
    match outcome {
        Outcome::Succeeded { values, .. } => values.clone(),
        other => panic!("{other}"),
    }
}

fn value<'a>(values: &'a [(String, Value)], name: &str) -> &'a Value {
    &values.iter().find(|(n, _)| n == name).unwrap().1
}

#[test]
fn location_of_approach_pose_and_robot_at_agree_with_the_model_and_the_planner() {
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let where_is =
        |id: &str| values(&execute(&ctx, "where_is", &[Argument::entity("object", id)]).outcome);
    // BOX-3 at the workstation, where the robot starts; BOX-1 on SHELF-2, away.
    let here = where_is("BOX-3");
    assert_eq!(value(&here, "at"), &Value::Text("WORKSTATION".into()));
    assert_eq!(value(&here, "robot-at"), &Value::Bool(true));
    let world = ctx.world.read();
    let ws = skillhost_world::View::get(&*world, "WORKSTATION")
        .unwrap()
        .clone();
    drop(world);
    assert_eq!(
        value(&here, "approach-x"),
        ws.attribute("approach-x").unwrap()
    );
    let there = where_is("BOX-1");
    assert_eq!(value(&there, "at"), &Value::Text("SHELF-2".into()));
    assert_eq!(value(&there, "robot-at"), &Value::Bool(false));
    // Held, it is at no location.
    let run = execute(&ctx, "pick_up", &[Argument::entity("object", "BOX-3")]);
    assert!(run.outcome.succeeded(), "{}", run.outcome);
    assert_eq!(value(&where_is("BOX-3"), "at"), &Value::Text("none".into()));
    // An unknown item is refused before the skill runs; the SDK's error would say so too.
    let run = skillhost_tests::runtime().execute(
        &skillhost_tests::skill("where_is"),
        &ctx,
        &[Argument::entity("object", "BOX-9")],
    );
    assert!(run.unwrap_err().to_string().contains("no entity `BOX-9`"));
}
