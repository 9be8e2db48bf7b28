//! The skill developer's loop, measured (`cargo bench -p skillhost-cli --bench
//! developer`; results in docs/benchmarks.md):
//!
//! 1. `skillhost new` to a first passing conformance run: a project with a fresh
//!    target directory (the SDK and its dependencies compile), then a second project
//!    sharing that target directory (only the skill compiles).
//! 2. Replay against the original run: the kanban task on the Little-Helper-like
//!    robot with traces recorded, then every step replayed offline.
//! 3. A Python skill next to a Rust one doing the same work (survey-at, count-at):
//!    component size, compile time, cached load, one execution, per import call.

use parking_lot::{Mutex, RwLock};
use skillhost_runtime::{Argument, CompileCache, Context, ImportPolicy, Runtime, RuntimeConfig};
use skillhost_sim::{Profile, Scenario, SimRobot};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn cell(profile: &str) -> Context {
    let scenario = Scenario::named("logistics").unwrap();
    let profile = Arc::new(Profile::named(profile).unwrap());
    Context {
        world: Arc::new(RwLock::new(scenario.world_model(&profile))),
        robot: Arc::new(Mutex::new(SimRobot::new(profile, &scenario, 1))),
        cancel: Default::default(),
    }
}

fn new_to_conformance(dir: &Path, name: &str, target: &Path) -> f64 {
    let t = Instant::now();
    let ok = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["new", name, "--kind", "manipulation"])
        .current_dir(dir)
        .output()
        .unwrap()
        .status
        .success();
    assert!(ok);
    let out = Command::new("sh")
        .arg("test.sh")
        .current_dir(dir.join(name))
        .env("SKILLHOST", env!("CARGO_BIN_EXE_skillhost"))
        .env("CARGO_TARGET_DIR", target)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("10 of 10 cases passed"),
        "{text}"
    );
    t.elapsed().as_secs_f64()
}

fn template() {
    let dir = std::env::temp_dir().join(format!("skillhost-bench-new-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("target");
    let cold = new_to_conformance(&dir, "first-skill", &target);
    let warm = new_to_conformance(&dir, "second-skill", &target);
    println!("template: skillhost new → 10 of 10 conformance cases passed");
    println!("  fresh target dir (SDK and dependencies compile): {cold:.1} s");
    println!("  shared target dir (the skill compiles):          {warm:.1} s");
    let _ = std::fs::remove_dir_all(&dir);
}

fn replay() {
    let rt = Runtime::new(RuntimeConfig {
        record_traces: true,
        ..Default::default()
    })
    .unwrap();
    let (library, _) = skillhost_tasks::Library::load_dir(
        &rt,
        &root().join("target/skills"),
        &ImportPolicy::default(),
    )
    .unwrap();
    let task = skillhost_tasks::Task::load(&root().join("examples/tasks/kanban.toml")).unwrap();
    let ctx = cell("little-helper");
    let t = Instant::now();
    let report = skillhost_tasks::run(&rt, &library, &ctx, &task, &mut |_| {});
    let original = t.elapsed().as_secs_f64();
    assert!(report.succeeded);
    let (mut replayed, mut events) = (0.0, 0);
    for s in &report.steps {
        let trace = s.trace.as_ref().unwrap();
        let r = rt.replay(library.get(&s.skill).unwrap(), trace).unwrap();
        assert!(r.identical(), "{r:?}");
        replayed += r.wall_time;
        events += r.events;
    }
    println!(
        "replay: kanban on the Little-Helper-like robot, {} steps, {events} events",
        report.steps.len()
    );
    println!(
        "  original run (skills + simulator): {:.1} ms",
        original * 1e3
    );
    println!(
        "  replay of every step (no simulator): {:.1} ms  ({:.0}× faster)",
        replayed * 1e3,
        original / replayed
    );
}

fn compare(label: &str, wasm: &Path) {
    let bytes = std::fs::read(wasm).unwrap_or_else(|e| panic!("{}: {e}", wasm.display()));
    let rt = Runtime::new(RuntimeConfig {
        record_traces: true,
        ..Default::default()
    })
    .unwrap();
    let t = Instant::now();
    let skill = rt.load(&bytes, &ImportPolicy::default()).unwrap();
    let compile = t.elapsed().as_secs_f64();
    let cache_dir =
        std::env::temp_dir().join(format!("skillhost-bench-cache-{}", std::process::id()));
    let cache = CompileCache::open(&cache_dir).unwrap();
    rt.load_cached(&bytes, &ImportPolicy::default(), &cache)
        .unwrap();
    let t = Instant::now();
    let (_, hit) = rt
        .load_cached(&bytes, &ImportPolicy::default(), &cache)
        .unwrap();
    let cached = t.elapsed().as_secs_f64();
    assert!(hit);
    let _ = std::fs::remove_dir_all(&cache_dir);
    const RUNS: usize = 10;
    let (mut exec, mut calls) = (0.0, 0);
    for _ in 0..RUNS {
        let ctx = cell("pr2");
        let t = Instant::now();
        let run = rt
            .execute(&skill, &ctx, &[Argument::entity("location", "WORKSTATION")])
            .unwrap();
        exec += t.elapsed().as_secs_f64();
        assert!(run.outcome.succeeded(), "{}", run.outcome);
        calls += run.trace.unwrap().events.len();
    }
    let per_exec = exec / RUNS as f64;
    // The same executions without recording traces: what recording costs.
    let plain_rt = Runtime::new(RuntimeConfig::default()).unwrap();
    let plain = plain_rt.load(&bytes, &ImportPolicy::default()).unwrap();
    let mut untraced = 0.0;
    for _ in 0..RUNS {
        let ctx = cell("pr2");
        let t = Instant::now();
        let run = plain_rt
            .execute(&plain, &ctx, &[Argument::entity("location", "WORKSTATION")])
            .unwrap();
        untraced += t.elapsed().as_secs_f64();
        assert!(run.trace.is_none());
    }
    println!(
        "  {label:<22} {:>8.0} KiB  compile {:>6.2} s  cached load {:>6.1} ms  execution {:>6.1} ms ({:>5.1} ms untraced)  per call {:>5.0} µs",
        bytes.len() as f64 / 1024.0,
        compile,
        cached * 1e3,
        per_exec * 1e3,
        untraced / RUNS as f64 * 1e3,
        exec / calls as f64 * 1e6,
    );
}

fn python_vs_rust() {
    println!("Python vs Rust: the same survey of the workstation on the PR2-like robot");
    compare(
        "Rust (count-at)",
        &root().join("target/wasm32-wasip2/guest/count_at.wasm"),
    );
    compare(
        "Python (survey-at)",
        &root().join("target/python-skills/survey-at.wasm"),
    );
    println!(
        "  (per call: one execution's wall time over its import calls; the simulator's work included)"
    );
}

fn main() {
    // `cargo bench` passes `--bench`; a filter picks one part.
    let filter = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let want = |name: &str| filter.as_deref().is_none_or(|f| name.contains(f));
    if want("python") {
        python_vs_rust();
    }
    if want("replay") {
        replay();
    }
    if want("template") {
        template();
    }
}
