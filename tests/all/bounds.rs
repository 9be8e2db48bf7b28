//! Every per-execution bound holds, whatever the guest does: WASI sleeps end at the
//! budget, a cancel stops a running guest, primitive calls, world-model writes, texts
//! and reports are capped, and components that would cost minutes to compile or more
//! memory than an execution may use are refused before compiling. Each attack gets a
//! specific outcome, leaves the world model as it was, and the host keeps serving.

use skillhost_runtime::{
    Abort, Argument, Cancel, CompileCache, Context, Execution, ImportPolicy, Limits, LoadError,
    Outcome, Phase, Runtime, RuntimeConfig, Skill,
};
use skillhost_tests::{execute, plugin, sim_cell};
use skillhost_world::{Value, WorldModel};
use std::time::{Duration, Instant};

/// A runtime with a short call budget, so the budget tests stay quick.
fn quick_runtime(budget_ms: u64) -> Runtime {
    let limits = Limits {
        call_time: Duration::from_millis(budget_ms),
        ..Limits::default()
    };
    Runtime::new(RuntimeConfig {
        limits,
        ..Default::default()
    })
    .unwrap()
}

fn bounds(rt: &Runtime) -> Skill {
    rt.load_file(&plugin("hostile_bounds"), &ImportPolicy::default())
        .unwrap()
}

fn args(mode: u32) -> [Argument; 2] {
    [
        Argument::entity("target", "BOX-1"),
        Argument::number("mode", mode as f64),
    ]
}

/// Runs `mode` on a fresh PR2-like cell with `ctx`'s cancel flag: (record, world
/// before, world after). Afterwards a real skill must still run on the same cell.
fn run_on(rt: &Runtime, ctx: &Context, mode: u32) -> (Execution, WorldModel, WorldModel) {
    let before = ctx.world.read().clone();
    let run = rt.execute(&bounds(rt), ctx, &args(mode)).unwrap();
    let after = ctx.world.read().clone();
    let drive = execute(ctx, "drive_to", &[Argument::entity("to", "SHELF-1")]);
    assert!(drive.outcome.succeeded(), "mode {mode}: {}", drive.outcome);
    (run, before, after)
}

fn run(rt: &Runtime, mode: u32) -> (Execution, WorldModel, WorldModel) {
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    run_on(rt, &ctx, mode)
}

fn limit(outcome: &Outcome) -> String {
    match outcome {
        Outcome::Aborted {
            phase: Phase::Execute,
            reason: Abort::Limit { message },
        } => message.clone(),
        other => panic!("expected a limit abort in execute, got {other}"),
    }
}

#[test]
fn a_guest_sleep_ends_at_the_budget_not_after_an_hour() {
    let rt = quick_runtime(300);
    for mode in [1, 2] {
        let started = Instant::now();
        let (r, before, after) = run(&rt, mode);
        assert_eq!(
            r.outcome,
            Outcome::Aborted {
                phase: Phase::Execute,
                reason: Abort::TimeBudget { budget_ms: 300 }
            },
            "mode {mode}"
        );
        // An hour (or 20 s) of sleep ended at the 300 ms budget; the bound is loose
        // for a shared machine, far below the sleeps.
        assert!(started.elapsed() < Duration::from_secs(5), "mode {mode}");
        assert_eq!(before, after);
    }
}

#[test]
fn a_sleep_in_describe_fails_the_load_at_the_budget() {
    let rt = quick_runtime(300);
    let started = Instant::now();
    let e = rt
        .load_file(&plugin("hostile_sleepy_describe"), &ImportPolicy::default())
        .unwrap_err();
    assert!(
        matches!(e, LoadError::Describe(Abort::TimeBudget { budget_ms: 300 })),
        "{e}"
    );
    assert!(started.elapsed() < Duration::from_secs(5));
}

#[test]
fn cancel_stops_a_sleeping_and_a_spinning_guest_long_before_the_budget() {
    // The default 5 s budget: the cancel must be what stops them.
    let rt = Runtime::new(RuntimeConfig::default()).unwrap();
    let skill = bounds(&rt);
    for mode in [1, 9] {
        let (mut ctx, _) = sim_cell("logistics", "pr2", 1);
        ctx.cancel = Cancel::new();
        let cancel = ctx.cancel.clone();
        let canceller = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(200));
            cancel.cancel();
            Instant::now()
        });
        let before = ctx.world.read().clone();
        let r = rt.execute(&skill, &ctx, &args(mode)).unwrap();
        let stopped = Instant::now();
        let cancelled_at = canceller.join().unwrap();
        assert_eq!(
            r.outcome,
            Outcome::Aborted {
                phase: Phase::Execute,
                reason: Abort::Cancelled
            },
            "mode {mode}"
        );
        eprintln!(
            "mode {mode}: stopped {:?} after the cancel",
            stopped.duration_since(cancelled_at)
        );
        assert!(
            stopped.duration_since(cancelled_at) < Duration::from_secs(2),
            "mode {mode}: stopped {:?} after the cancel",
            stopped.duration_since(cancelled_at)
        );
        assert_eq!(before, *ctx.world.read());
    }
}

#[test]
fn a_primitive_call_loop_stops_at_the_call_cap_with_its_records_bounded() {
    let rt = Runtime::new(RuntimeConfig::default()).unwrap();
    let (r, before, after) = run(&rt, 3);
    let message = limit(&r.outcome);
    assert!(message.contains("10000 primitive calls"), "{message}");
    assert_eq!(r.calls.len(), Limits::default().primitive_calls);
    assert_eq!(before, after);
}

#[test]
fn a_loop_on_cheap_host_calls_stops_at_the_host_call_cap_and_its_trace_is_bounded() {
    let limits = Limits::default();
    let rt = Runtime::new(RuntimeConfig {
        record_traces: true,
        ..Default::default()
    })
    .unwrap();
    let started = Instant::now();
    let (r, before, after) = run(&rt, 11);
    let message = limit(&r.outcome);
    assert!(
        message.contains("more than 100000 host calls in one execution"),
        "{message}"
    );
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "ran to its time budget"
    );
    assert_eq!(before, after);
    // The trace keeps the beginning up to its limits and says what it left out.
    let trace = r.trace.expect("a recorded trace");
    assert!(
        trace.events.len() <= limits.trace_events,
        "{}",
        trace.events.len()
    );
    assert!(trace.approx_bytes() <= limits.trace_bytes);
    let cut = trace.truncated.clone().expect("a truncation marker");
    assert!(
        trace.events.len() as u64 + cut.events > limits.host_calls as u64,
        "{} kept + {} cut",
        trace.events.len(),
        cut.events
    );
    // A replay of a cut trace says where the recording ends.
    let report = rt.replay(&bounds(&rt), &trace).unwrap();
    let d = report.divergence.expect("the replay runs past the cut");
    assert_eq!(d.event, trace.events.len(), "{d}");
    assert!(d.expected.contains("cut at its size limit"), "{d}");

    // A small trace bound cuts a short execution too (mode 12: one drive, refused), and
    // the default keeps it whole; a 3 MiB result is over the default's bytes.
    let small = Runtime::new(RuntimeConfig {
        record_traces: true,
        limits: Limits {
            trace_events: 2,
            ..Limits::default()
        },
    })
    .unwrap();
    let (r, _, _) = run(&small, 12);
    let trace = r.trace.unwrap();
    assert_eq!(trace.events.len(), 2);
    assert!(trace.truncated.is_some_and(|t| t.events > 0));
    let (r, _, _) = run(&rt, 12);
    assert_eq!(r.trace.unwrap().truncated, None);
    let (r, _, _) = run(&rt, 7);
    let cut = r.trace.unwrap().truncated.expect("over trace_bytes");
    assert!(cut.bytes > limits.trace_bytes as u64, "{cut:?}");
}

#[test]
fn floods_of_text_entities_and_changes_stop_the_call_and_change_nothing() {
    let rt = Runtime::new(RuntimeConfig::default()).unwrap();
    for (mode, expect) in [
        (
            4,
            "text value of `junk-0` is 1048576 bytes long (limit 65536 bytes)",
        ),
        (5, "an execution may add at most 1000 entities"),
        (6, "more than 10000 world-model changes in one call"),
    ] {
        let (r, before, after) = run(&rt, mode);
        let message = limit(&r.outcome);
        assert!(message.contains(expect), "mode {mode}: {message}");
        assert!(r.committed.is_empty(), "mode {mode}");
        assert_eq!(before, after, "mode {mode}");
    }
}

#[test]
fn an_entity_and_the_world_model_are_bounded_in_bytes() {
    let rt = Runtime::new(RuntimeConfig::default()).unwrap();
    for (mode, expect) in [
        (14, "entity `HEAVY-0` would hold"),
        (15, "the world model would hold"),
    ] {
        let (r, before, after) = run(&rt, mode);
        let message = limit(&r.outcome);
        assert!(message.contains(expect), "mode {mode}: {message}");
        assert!(r.committed.is_empty(), "mode {mode}");
        assert_eq!(before, after, "mode {mode}");
    }
}

#[test]
fn huge_reports_and_failure_reasons_are_cut_to_the_report_limit() {
    let rt = Runtime::new(RuntimeConfig::default()).unwrap();
    let limits = Limits::default();
    let (r, _, _) = run(&rt, 7);
    let Outcome::Succeeded { values, .. } = &r.outcome else {
        panic!("{}", r.outcome)
    };
    let bytes: usize = values
        .iter()
        .map(|(n, v)| {
            n.len()
                + match v {
                    Value::Text(t) => t.len(),
                    _ => 8,
                }
        })
        .sum();
    assert!(bytes <= limits.report + 2 * 1024, "{bytes} bytes kept");
    let (name, left_out) = values.last().unwrap();
    assert_eq!(name, "values-left-out");
    assert!(
        matches!(left_out, Value::Int(n) if *n > 2_000),
        "{left_out:?}"
    );

    let (r, _, _) = run(&rt, 8);
    let Outcome::StepFailed { failure } = &r.outcome else {
        panic!("{}", r.outcome)
    };
    assert!(failure.reason.len() <= limits.text + 64);
    assert!(failure.reason.ends_with("[cut: 2097152 bytes]"));
}

/// A component holding one core module with `body` bytes of `nop`s in one function
/// and a memory of `pages` pages.
fn synthetic_component(body: usize, pages: u64) -> Vec<u8> {
    use wasm_encoder::{
        CodeSection, Component, Function, FunctionSection, Instruction, MemorySection, MemoryType,
        Module, ModuleSection, TypeSection,
    };
    let mut module = Module::new();
    let mut types = TypeSection::new();
    types.ty().function([], []);
    module.section(&types);
    let mut functions = FunctionSection::new();
    functions.function(0);
    module.section(&functions);
    let mut memories = MemorySection::new();
    memories.memory(MemoryType {
        minimum: pages,
        maximum: None,
        memory64: false,
        shared: false,
        page_size_log2: None,
    });
    module.section(&memories);
    let mut code = CodeSection::new();
    let mut f = Function::new([]);
    for _ in 0..body {
        f.instruction(&Instruction::Nop);
    }
    f.instruction(&Instruction::End);
    code.function(&f);
    module.section(&code);
    let mut component = Component::new();
    component.section(&ModuleSection(&module));
    component.finish()
}

#[test]
fn a_compile_bomb_is_refused_before_compiling_and_never_cached() {
    let rt = Runtime::new(RuntimeConfig::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("skillhost-bomb-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cache = CompileCache::open(&dir).unwrap();
    // 12 MiB of one function body: Cranelift would take a minute and gigabytes.
    let bomb = synthetic_component(12 << 20, 1);
    let e = rt
        .load_cached(&bomb, &ImportPolicy::default(), &cache)
        .unwrap_err();
    let message = e.to_string();
    assert!(
        matches!(e, LoadError::Limit(_)) && message.contains("has a function body of 125829"),
        "{message}"
    );
    // A component that compiles but is no skill: refused after compiling, and not
    // cached either.
    let small = synthetic_component(10, 1);
    let e = rt
        .load_cached(&small, &ImportPolicy::default(), &cache)
        .unwrap_err();
    assert!(matches!(e, LoadError::WrongWorld { .. }), "{e}");
    let cached: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert!(cached.is_empty(), "{cached:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_component_declaring_more_memory_than_an_execution_may_use_is_refused_at_load() {
    let rt = Runtime::new(RuntimeConfig::default()).unwrap();
    // 2048 pages = 128 MiB, twice the default limit.
    let e = rt
        .load(&synthetic_component(10, 2048), &ImportPolicy::default())
        .unwrap_err();
    assert!(
        e.to_string().contains("memories start at 134217728 bytes"),
        "{e}"
    );
}

#[test]
fn poses_far_outside_any_cell_are_refused_at_the_host_boundary() {
    let rt = Runtime::new(RuntimeConfig::default()).unwrap();
    let (r, before, after) = run(&rt, 10);
    let Outcome::StepFailed { failure } = &r.outcome else {
        panic!("{}", r.outcome)
    };
    // Both the world write and the drive were refused, each saying why.
    assert_eq!(
        failure.reason.matches("farther than 10000 m").count(),
        2,
        "{}",
        failure.reason
    );
    assert!(r.calls.is_empty(), "no primitive reached the robot");
    assert_eq!(before, after);
}

#[test]
fn an_entity_far_away_cannot_be_attached_to_the_robot_and_drives_go_on() {
    let rt = Runtime::new(RuntimeConfig::default()).unwrap();
    // `run` drives to SHELF-1 afterwards: nothing carried blocks the drive.
    let (r, _, after) = run(&rt, 13);
    let Outcome::StepFailed { failure } = &r.outcome else {
        panic!("{}", r.outcome)
    };
    assert!(
        failure
            .reason
            .contains("m apart; what carries an entity is within 10 m"),
        "{}",
        failure.reason
    );
    use skillhost_world::View as _;
    assert!(
        after.relations(None, Some("FAR-AWAY"), None).is_empty(),
        "the relation was not recorded"
    );
}

#[test]
fn a_drive_to_the_floors_edge_is_refused_and_the_robot_drives_on() {
    let rt = Runtime::new(RuntimeConfig::default()).unwrap();
    // `run` drives to SHELF-1 afterwards: the robot was not stranded off the grid.
    let (r, before, after) = run(&rt, 12);
    let Outcome::StepFailed { failure } = &r.outcome else {
        panic!("{}", r.outcome)
    };
    assert!(
        failure.reason.contains("footprint would leave the floor"),
        "{}",
        failure.reason
    );
    assert_eq!(before, after);
}
