//! The hostile-modes skill (tests/plugins/hostile-modes): each misbehaviour gets a
//! specific outcome, the failed call leaves the world model as it was, the host keeps
//! serving, and memory returns to its baseline.

use skillhost_runtime::{Abort, Argument, Execution, Outcome, Phase};
use skillhost_tests::{execute, sim_cell};
use skillhost_world::{View, WorldModel};

/// Runs mode `mode` on a fresh PR2-like cell: (record, world before, world after).
fn run(mode: u32) -> (Execution, WorldModel, WorldModel) {
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let before = ctx.world.read().clone();
    let run = execute(
        &ctx,
        "hostile_modes",
        &[
            Argument::entity("target", "BOX-1"),
            Argument::number("mode", mode as f64),
        ],
    );
    let after = ctx.world.read().clone();
    // The host still serves: a real skill runs on the same cell afterwards.
    let drive = execute(&ctx, "drive_to", &[Argument::entity("to", "SHELF-1")]);
    assert!(drive.outcome.succeeded(), "mode {mode}: {}", drive.outcome);
    (run, before, after)
}

fn trap(outcome: &Outcome, phase: Phase) -> (String, Option<String>) {
    match outcome {
        Outcome::Aborted {
            phase: p,
            reason: Abort::Trap { message, panic },
        } if *p == phase => (message.clone(), panic.clone()),
        other => panic!("expected a trap in {phase:?}, got {other}"),
    }
}

fn step_failure(outcome: &Outcome) -> String {
    match outcome {
        Outcome::StepFailed { failure } => failure.reason.clone(),
        other => panic!("expected a step failure, got {other}"),
    }
}

#[test]
fn a_stack_overflow_is_a_trap_that_changes_nothing() {
    let (r, before, after) = run(1);
    let (message, _) = trap(&r.outcome, Phase::Execute);
    assert!(
        message.contains("recurse") && message.contains("out of bounds"),
        "{message}"
    );
    assert_eq!(before, after);
}

#[test]
fn a_panic_in_either_check_is_a_trap_in_that_phase() {
    let (r, before, after) = run(2);
    let (_, panic) = trap(&r.outcome, Phase::Preconditions);
    assert!(panic.unwrap().contains("panic in check-preconditions"));
    assert_eq!(before, after);
    // execute's write committed when execute returned; the postcondition trap after it
    // does not undo it (each call is its own transaction) and is reported as such.
    let (r, _, after) = run(3);
    let (_, panic) = trap(&r.outcome, Phase::Postconditions);
    assert!(panic.unwrap().contains("panic in check-postconditions"));
    assert_eq!(r.committed.len(), 1);
    assert_eq!(
        after.get("BOX-1").unwrap().attribute("executed"),
        Some(&true.into())
    );
}

#[test]
fn nan_skewed_and_absurd_primitive_arguments_are_refused_by_the_host() {
    for (mode, expect) in [
        (4, "is not finite"),
        (5, "not a unit quaternion"),
        (6, "outside the pr2 gripper's stroke"),
    ] {
        let (r, before, after) = run(mode);
        let reason = step_failure(&r.outcome);
        assert!(reason.contains(expect), "mode {mode}: {reason}");
        assert_eq!(before, after, "mode {mode}");
        assert!(
            r.calls.is_empty() || r.calls.iter().all(|c| c.error.is_some()),
            "mode {mode}"
        );
    }
}

#[test]
fn an_enormous_result_is_stopped_at_the_host_boundary() {
    let (r, before, after) = run(8);
    let (message, _) = trap(&r.outcome, Phase::Execute);
    assert!(message.contains("too much data"), "{message}");
    assert_eq!(before, after);
}

/// Resident memory of this process [bytes] (Linux).
fn resident() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

#[test]
fn memory_returns_to_its_baseline_after_leaks_overflows_and_huge_results() {
    // Warm up: compile caches, allocator arenas.
    for m in [7, 1, 8] {
        run(m);
    }
    let baseline = resident();
    // 100 leaks of 4 MiB each would be 400 MiB if instances outlived their call.
    for i in 0..100 {
        let (r, _, _) = run(if i % 10 == 0 { 1 } else { 7 });
        assert!(!matches!(r.outcome, Outcome::Succeeded { .. }) || i % 10 != 0);
    }
    for _ in 0..10 {
        run(8);
    }
    let grown = resident().saturating_sub(baseline);
    eprintln!(
        "resident: baseline {} MiB, grown {} MiB",
        baseline >> 20,
        grown >> 20
    );
    // Generous: other tests run in this process at the same time.
    assert!(
        grown < 150 << 20,
        "resident memory grew by {} MiB",
        grown >> 20
    );
}

#[test]
fn a_panic_in_describe_fails_the_load_with_the_panic_message() {
    use skillhost_runtime::{ImportPolicy, LoadError};
    let err = skillhost_tests::runtime()
        .load_file(
            &skillhost_tests::plugin("hostile_describe"),
            &ImportPolicy::default(),
        )
        .unwrap_err();
    match &err {
        LoadError::Describe(Abort::Trap { panic, .. }) => {
            assert!(
                panic
                    .as_deref()
                    .unwrap_or("")
                    .contains("deliberate panic in describe"),
                "{err}"
            );
        }
        other => panic!("expected a trap in describe, got {other}"),
    }
    // The same runtime loads and runs other skills.
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let run = execute(&ctx, "drive_to", &[Argument::entity("to", "SHELF-1")]);
    assert!(run.outcome.succeeded(), "{}", run.outcome);
}

#[test]
fn a_write_outside_the_skills_scope_is_refused_and_names_the_entity() {
    // hostile-modes is given BOX-1 only; mode 9 rewrites SHELF-1.
    let (r, before, after) = run(9);
    let reason = step_failure(&r.outcome);
    assert!(
        reason.contains("`SHELF-1` is outside this skill's write scope"),
        "{reason}"
    );
    assert_eq!(before, after);
}
