//! The first real skill against the test robot: describe, preconditions, execution,
//! postconditions, and the world model afterwards.

use skillhost_robot::testbot::{Body, TestBot};
use skillhost_robot::{Capability, GripState, Gripper, Point, Vector};
use skillhost_runtime::Argument;
use skillhost_runtime::{ExecError, Outcome};
use skillhost_tests::{TABLE_TOP, context_with, execute, runtime, skill, test_cell, test_context};
use skillhost_world::{Relation, View};

fn pick(object: &str) -> Vec<Argument> {
    vec![Argument::entity("object", object)]
}

#[test]
fn picks_the_box_and_the_world_model_shows_it() {
    let (ctx, bot) = test_context();
    let run = execute(&ctx, "pick_up", &pick("BOX-1"));
    assert!(run.outcome.succeeded(), "{}\n{:#?}", run.outcome, run.calls);
    // The robot really holds it, lifted off the table.
    let bot = bot.lock();
    assert_eq!(bot.held(), Some("BOX-1"));
    assert_eq!(bot.gripper_status().state, GripState::Holding);
    let truth = bot.body("BOX-1").unwrap().pose.translation.z;
    assert!(truth > TABLE_TOP + 0.075 + 0.09, "box at z = {truth}");
    // The world model says so too.
    let world = ctx.world.read();
    assert!(world.holds(&Relation::new("holding", "robot", "BOX-1")));
    let modelled = world.get("BOX-1").unwrap().pose.translation.z;
    assert!(
        (modelled - truth).abs() < 1e-6,
        "model {modelled} vs truth {truth}"
    );
    // Guarded approach on a robot that has it; simulated time was spent.
    assert!(run.calls.iter().any(|c| c.call == "arm.move-guarded"));
    assert!(run.sim_time > 0.5, "{}", run.sim_time);
    assert!(run.logs.iter().any(|l| l.message.contains("picked BOX-1")));
    match &run.outcome {
        Outcome::Succeeded { values, .. } => assert_eq!(values[0].0, "grasp-width"),
        _ => unreachable!(),
    }
}

#[test]
fn without_guarded_motion_it_approaches_with_a_plain_move() {
    let (world, bot) = test_cell();
    let (ctx, bot) = context_with(world, bot.without(Capability::GuardedMotion));
    let run = execute(&ctx, "pick_up", &pick("BOX-1"));
    assert!(run.outcome.succeeded(), "{}", run.outcome);
    assert!(!run.calls.iter().any(|c| c.call == "arm.move-guarded"));
    assert_eq!(bot.lock().held(), Some("BOX-1"));
}

#[test]
fn every_failed_precondition_is_listed_and_nothing_moves() {
    let (world, mut bot) = test_cell();
    // Hold something else already, and put a second box out of reach.
    bot.open(0.1).unwrap();
    let bot = bot.with_body(Body::item(
        "FAR",
        "box",
        Point::new(2.5, 0.0, 0.0),
        Vector::new(0.3, 0.2, 0.15),
    ));
    let mut world = world;
    world
        .insert(
            skillhost_world::Entity::new("FAR", "box")
                .at(skillhost_world::math::Isometry::translation(
                    2.5, 0.0, 0.075,
                ))
                .sized(0.3, 0.2, 0.15),
        )
        .unwrap();
    world
        .relate(Relation::new("holding", "robot", "BOX-1"))
        .unwrap();
    let (ctx, bot) = context_with(world, bot);
    let before = ctx.world.read().clone();
    let run = execute(&ctx, "pick_up", &pick("FAR"));
    let Outcome::PreconditionsFailed { failures } = &run.outcome else {
        panic!("expected preconditions to fail, got {}", run.outcome);
    };
    let conditions: Vec<&str> = failures.iter().map(|f| f.condition.as_str()).collect();
    assert_eq!(
        conditions,
        ["gripper empty", "object within reach"],
        "{failures:?}"
    );
    assert!(failures[0].reason.contains("BOX-1"));
    assert!(
        run.calls.is_empty(),
        "no primitive may run: {:?}",
        run.calls
    );
    assert_eq!(*ctx.world.read(), before);
    assert_eq!(bot.lock().held(), None);
}

#[test]
fn an_object_that_is_not_there_fails_the_redetect_step_and_is_forgotten() {
    let (ctx, bot) = test_context();
    bot.lock().teleport(
        "BOX-1",
        skillhost_robot::Isometry::translation(0.6, 0.35, TABLE_TOP + 0.075),
    );
    let mut expected = ctx.world.read().clone();
    let run = execute(&ctx, "pick_up", &pick("BOX-1"));
    match &run.outcome {
        Outcome::StepFailed { failure } => {
            assert_eq!(failure.step, "re-detect object");
            assert!(failure.reason.contains("not seen"), "{}", failure.reason);
            assert!(
                failure.reason.contains("removed from the world model"),
                "{}",
                failure.reason
            );
        }
        other => panic!("expected the re-detect step to fail, got {other}"),
    }
    // What the skill sensed is recorded, and nothing else: BOX-1 is gone from the
    // model (so that a planner does not send the robot for it again).
    let mut tx = skillhost_world::ChangeSet::new();
    tx.record(
        &expected,
        skillhost_world::Change::RemoveEntity { id: "BOX-1".into() },
    )
    .unwrap();
    expected.commit(&tx).unwrap();
    let now = ctx.world.read();
    assert_eq!(
        skillhost_world::View::entities(&*now).len(),
        skillhost_world::View::entities(&expected).len()
    );
    assert!(skillhost_world::View::get(&*now, "BOX-1").is_none());
    assert_eq!(run.committed.len(), 1, "{:?}", run.committed);
}

#[test]
fn bad_arguments_are_refused_before_anything_runs() {
    let (ctx, _) = test_context();
    let rt = runtime();
    let s = skill("pick_up");
    let cases: [(&[Argument], &str); 4] = [
        (&[Argument::entity("object", "NOPE")], "no entity `NOPE`"),
        (
            &[Argument::entity("object", "TABLE")],
            "`TABLE` is of kind `table`, not `item` or below",
        ),
        (&[], "missing argument `object`"),
        (
            &[
                Argument::entity("object", "BOX-1"),
                Argument::entity("target", "TABLE"),
            ],
            "unknown parameter `target`",
        ),
    ];
    for (args, expected) in cases {
        match rt.execute(&s, &ctx, args) {
            Err(ExecError::Arguments { skill, message }) => {
                assert_eq!(skill, "pick-up");
                assert!(
                    message.contains(expected),
                    "{message} should contain {expected}"
                );
            }
            other => panic!("expected an argument error for {args:?}, got {other:?}"),
        }
    }
}

#[test]
fn a_robot_without_a_gripper_is_reported_missing_the_capability() {
    let (world, bot) = test_cell();
    let (ctx, _) = context_with(world, TestBot::without(bot, Capability::Gripper));
    let run = execute(&ctx, "pick_up", &pick("BOX-1"));
    assert_eq!(
        run.outcome,
        Outcome::MissingCapabilities {
            missing: vec![Capability::Gripper]
        }
    );
}
