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
    let mut world = ctx.world.write();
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

/// The fields of every `deny_unknown_fields` struct in `source` (serde renames applied).
fn file_fields(source: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let (mut inside, mut armed, mut rename) = (false, false, None::<String>);
    for line in source.lines() {
        let t = line.trim();
        if t.contains("deny_unknown_fields") {
            armed = true;
        } else if armed && t.contains("struct ") && t.ends_with('{') {
            (inside, armed) = (true, false);
        } else if inside && line.starts_with('}') {
            inside = false;
        } else if inside {
            if let Some(r) = t.split("rename = \"").nth(1) {
                rename = r.split('"').next().map(str::to_string);
            } else if let Some((name, _)) = t.trim_start_matches("pub ").split_once(": ")
                && !t.starts_with("//")
                && !t.starts_with('#')
            {
                fields.push(rename.take().unwrap_or_else(|| name.to_string()));
            }
        }
    }
    fields
}

#[test]
fn every_field_of_the_scenario_and_profile_files_is_documented() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    for (source, doc, at_least) in [
        ("sim/src/scenario.rs", "docs/scenarios.md", 25),
        ("sim/src/profile.rs", "docs/robot-profiles.md", 40),
    ] {
        let code = std::fs::read_to_string(format!("{root}/{source}")).unwrap();
        let text = std::fs::read_to_string(format!("{root}/{doc}")).unwrap();
        let fields = file_fields(&code);
        assert!(fields.len() >= at_least, "{source}: only {fields:?}");
        for f in fields {
            assert!(
                text.contains(&format!("`{f}`")) || text.contains(&format!("[{f}]")),
                "{doc} does not document `{f}` of {source}"
            );
        }
    }
}
