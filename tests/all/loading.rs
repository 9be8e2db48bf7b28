//! Loading and validation: every bad component gets its own error, and the host keeps
//! serving the good ones.

use skillhost_runtime::{Argument, ImportPolicy, Interface, LoadError};
use skillhost_tests::{plugin_bytes, runtime, skill, test_context};

/// The host interfaces a component imports.
fn host_imports(s: &skillhost_runtime::Skill) -> Vec<Interface> {
    s.imports()
        .iter()
        .filter_map(|i| match i {
            skillhost_runtime::Import::Host { interface } => Some(*interface),
            _ => None,
        })
        .collect()
}

#[test]
fn loads_pick_up_with_its_descriptor_and_imports() {
    let s = skill("pick_up");
    assert_eq!(s.name(), "pick-up");
    assert_eq!(s.version().to_string(), "0.1.0");
    let d = &s.descriptor().descriptor;
    assert_eq!(d.parameters.len(), 1);
    assert_eq!(d.parameters[0].type_name, "item");
    let host: Vec<Interface> = host_imports(&s);
    for needed in [
        Interface::WorldModel,
        Interface::Arm,
        Interface::Gripper,
        Interface::Perception,
        Interface::Robot,
    ] {
        assert!(host.contains(&needed), "missing {needed}: {host:?}");
    }
}

#[test]
fn a_component_imports_only_the_interfaces_its_code_calls() {
    // probe reads the gripper state and nothing else.
    let host: Vec<Interface> = host_imports(&skill("probe"));
    assert_eq!(host, [Interface::Gripper]);
}

#[test]
fn garbage_is_not_wasm() {
    let err = runtime()
        .load(b"this is not wasm", &ImportPolicy::default())
        .unwrap_err();
    assert!(matches!(err, LoadError::NotWasm), "{err}");
}

#[test]
fn a_core_module_is_not_a_component() {
    // The smallest valid core module: magic + version 1.
    let err = runtime()
        .load(b"\0asm\x01\0\0\0", &ImportPolicy::default())
        .unwrap_err();
    assert!(matches!(err, LoadError::NotAComponent), "{err}");
    assert!(err.to_string().contains("wasm32-wasip2"));
}

#[test]
fn a_truncated_component_does_not_compile() {
    let mut bytes = plugin_bytes("pick_up");
    bytes.truncate(bytes.len() / 2);
    let err = runtime()
        .load(&bytes, &ImportPolicy::default())
        .unwrap_err();
    assert!(matches!(err, LoadError::Compile(_)), "{err}");
}

#[test]
fn a_component_of_another_world_is_rejected() {
    let err = runtime()
        .load(&plugin_bytes("not-a-skill"), &ImportPolicy::default())
        .unwrap_err();
    match &err {
        LoadError::WrongWorld { expected, found } => {
            assert!(
                expected.starts_with("skillhost:skill/skill@0.1.2"),
                "{expected}"
            );
            assert!(found.contains("wasi:cli/run"), "{found}");
        }
        other => panic!("expected WrongWorld, got {other}"),
    }
}

#[test]
fn an_import_the_operator_did_not_allow_is_rejected_before_instantiation() {
    let policy = ImportPolicy::allow([
        Interface::WorldModel,
        Interface::Arm,
        Interface::Gripper,
        Interface::Base,
        Interface::Robot,
        Interface::Log,
    ]);
    let err = runtime()
        .load(&plugin_bytes("pick_up"), &policy)
        .unwrap_err();
    match &err {
        LoadError::ForbiddenImport { interface, allowed } => {
            assert_eq!(*interface, Interface::Perception);
            assert!(
                allowed.contains("world-model") && !allowed.contains("perception"),
                "{allowed}"
            );
        }
        other => panic!("expected ForbiddenImport, got {other}"),
    }
    assert!(
        err.to_string()
            .contains("`perception`, which this skill is not allowed to use"),
        "{err}"
    );
}

#[test]
fn after_every_rejection_the_host_still_serves_other_skills() {
    let rt = runtime();
    for bad in [
        b"junk".to_vec(),
        b"\0asm\x01\0\0\0".to_vec(),
        plugin_bytes("not-a-skill"),
    ] {
        assert!(rt.load(&bad, &ImportPolicy::default()).is_err());
    }
    let fresh = rt
        .load(&plugin_bytes("pick_up"), &ImportPolicy::default())
        .expect("still loads");
    let (ctx, _) = test_context();
    let run = rt
        .execute(&fresh, &ctx, &[Argument::entity("object", "BOX-1")])
        .unwrap();
    assert!(run.outcome.succeeded(), "{}", run.outcome);
}

#[test]
fn one_instance_runs_many_calls_and_sees_the_robot_change() {
    use skillhost_robot::Gripper;
    let (ctx, bot) = test_context();
    let s = skill("probe");
    let mut instance = runtime().instantiate(&s, &ctx, &[]).unwrap();
    let report = instance.execute().unwrap().unwrap();
    assert_eq!(report.summary, "gripper width 0.000 m");
    bot.lock().open(0.125).unwrap();
    let report = instance.execute().unwrap().unwrap();
    assert_eq!(report.summary, "gripper width 0.125 m");
    assert_eq!(report.values, vec![("width".to_string(), 0.125.into())]);
    assert!(instance.committed().is_empty());
}
