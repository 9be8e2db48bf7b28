//! The docs' examples are real: the skill written in docs/writing-a-skill.md is the one
//! in examples/find-box, and it builds, loads and runs.

use skillhost_runtime::{Argument, Outcome};
use skillhost_tests::{execute, test_context};

#[test]
fn the_walkthrough_skill_is_the_example_crate() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let doc = std::fs::read_to_string(format!("{root}/docs/writing-a-skill.md")).unwrap();
    let code = doc
        .split("```rust\n")
        .nth(1)
        .and_then(|s| s.split("```").next())
        .expect("a rust block");
    let example = std::fs::read_to_string(format!("{root}/examples/find-box/src/lib.rs")).unwrap();
    assert_eq!(
        code, example,
        "docs/writing-a-skill.md and examples/find-box/src/lib.rs differ"
    );
}

#[test]
fn the_walkthrough_skill_runs_in_the_test_cell() {
    let (ctx, _) = test_context();
    let run = execute(&ctx, "find_box", &[Argument::entity("object", "BOX-1")]);
    assert_eq!(
        run.outcome,
        Outcome::Succeeded {
            summary: "found BOX-1".into(),
            values: vec![]
        }
    );
    assert_eq!(run.committed.len(), 1);
    // Asking for a box the world model does not know fails its precondition, by name.
    let mut world = ctx.world.write().unwrap();
    world
        .insert(skillhost_world::Entity::new("GHOST", "box"))
        .unwrap();
    drop(world);
    let run = execute(&ctx, "find_box", &[Argument::entity("object", "GHOST")]);
    match run.outcome {
        Outcome::StepFailed { failure } => assert_eq!(
            (failure.step.as_str(), failure.reason.as_str()),
            ("detect", "GHOST not seen")
        ),
        other => panic!("expected the detect step to fail, got {other}"),
    }
}
