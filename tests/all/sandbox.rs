//! The sandbox stops hostile skills with a specific reason, and the host keeps serving.

use skillhost_runtime::{
    Abort, Argument, ImportPolicy, Limits, Outcome, Phase, Runtime, RuntimeConfig,
};
use skillhost_tests::{execute, plugin, test_context};
use std::time::Duration;

/// A hostile skill must not take the host down: pick-up still works afterwards.
fn host_still_serves() {
    let (ctx, _) = test_context();
    let run = execute(&ctx, "pick_up", &[Argument::entity("object", "BOX-1")]);
    assert!(run.outcome.succeeded(), "{}", run.outcome);
}

#[test]
fn an_endless_loop_is_stopped_by_the_time_budget() {
    let limits = Limits {
        call_time: Duration::from_millis(200),
        ..Limits::default()
    };
    let rt = Runtime::new(RuntimeConfig {
        limits,
        ..Default::default()
    })
    .unwrap();
    let looping = rt
        .load_file(&plugin("hostile_loop"), &ImportPolicy::default())
        .unwrap();
    let (ctx, _) = test_context();
    let started = std::time::Instant::now();
    let run = rt.execute(&looping, &ctx, &[]).unwrap();
    assert_eq!(
        run.outcome,
        Outcome::Aborted {
            phase: Phase::Execute,
            reason: Abort::TimeBudget { budget_ms: 200 }
        }
    );
    // Generous bound: the point is that it returned at all.
    assert!(started.elapsed() < Duration::from_secs(20));
    host_still_serves();
}

#[test]
fn unbounded_allocation_is_stopped_by_the_memory_limit() {
    let (ctx, _) = test_context();
    let run = execute(&ctx, "hostile_alloc", &[]);
    match &run.outcome {
        Outcome::Aborted {
            phase: Phase::Execute,
            reason: Abort::MemoryLimit { desired, limit },
        } => {
            assert_eq!(*limit, Limits::default().memory);
            assert!(desired > limit);
        }
        other => panic!("expected a memory-limit abort, got {other}"),
    }
    host_still_serves();
}

#[test]
fn a_panic_is_a_trap_with_the_panic_message() {
    let (ctx, _) = test_context();
    let run = execute(
        &ctx,
        "hostile_panic",
        &[Argument::entity("target", "BOX-1")],
    );
    match &run.outcome {
        Outcome::Aborted {
            phase: Phase::Execute,
            reason: Abort::Trap { panic: Some(p), .. },
        } => {
            assert!(p.contains("deliberate panic after writing to BOX-1"), "{p}");
        }
        other => panic!("expected a trap with a panic message, got {other}"),
    }
    host_still_serves();
}

#[test]
fn megabytes_of_output_are_capped_and_counted() {
    let (ctx, _) = test_context();
    let run = execute(&ctx, "hostile_flood", &[]);
    assert!(run.outcome.succeeded(), "{}", run.outcome);
    let limits = Limits::default();
    assert!(
        run.output.len() <= limits.output,
        "kept {} bytes",
        run.output.len()
    );
    assert!(
        run.output.len() > limits.output / 2,
        "kept too little: {}",
        run.output.len()
    );
    // 2 x 4096 lines of 1024 bytes were written in all.
    assert_eq!(
        run.output.len() as u64 + run.output_dropped,
        2 * 4096 * 1024
    );
    let kept: usize = run.logs.iter().map(|l| l.message.len()).sum();
    assert!(kept <= limits.log);
    assert!(run.logs_dropped > 90_000, "dropped {}", run.logs_dropped);
    host_still_serves();
}
