//! Runtime benchmarks: component compile time, instantiation from the pre-instantiated
//! handle, one host→guest→host round trip, and a whole pick-up execution.
//!
//! Run with `cargo xtask bench` (builds the plugins first; release profile). Prints a
//! Markdown table; docs/benchmarks.md records the numbers with machine and date.
//!
//! `-- --count instantiate|round-trip|pick-up N` runs only that operation N times,
//! untimed, for instruction counting: wall time on a shared machine varies by tens of
//! per cent, instruction counts by far less. Run it twice under
//! `valgrind --tool=callgrind` with two values of N; the difference divided by the
//! difference in N is the cost of one operation, with set-up cancelled out
//! (docs/reliability.md).

use parking_lot::{Mutex, RwLock};
use skillhost_runtime::{Argument, Context, ImportPolicy, Runtime, testcell};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

fn plugin(name: &str) -> PathBuf {
    let dir = std::env::var_os("SKILLHOST_PLUGIN_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/wasm32-wasip2/guest")
        });
    let path = dir.join(format!("{name}.wasm"));
    assert!(
        path.exists(),
        "{} missing: run `cargo xtask bench`",
        path.display()
    );
    path
}

fn context() -> Context {
    let (world, bot) = testcell::test_cell();
    Context {
        world: Arc::new(RwLock::new(world)),
        robot: Arc::new(Mutex::new(bot)),
        cancel: Default::default(),
    }
}

struct Stats {
    median: Duration,
    p95: Duration,
    n: usize,
}

fn measure(n: usize, mut f: impl FnMut()) -> Stats {
    for _ in 0..n.min(10) {
        f(); // warm-up
    }
    let mut samples: Vec<Duration> = (0..n)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .collect();
    samples.sort();
    Stats {
        median: samples[n / 2],
        p95: samples[(n * 95 / 100).min(n - 1)],
        n,
    }
}

fn row(what: &str, s: &Stats) {
    println!("| {what} | {:.3?} | {:.3?} | {} |", s.median, s.p95, s.n);
}

/// `--count OPERATION N`: run one operation N times without timing it.
fn count(rt: &Runtime, operation: &str, n: usize) {
    let ctx = context();
    let load = |name: &str| {
        rt.load(
            &std::fs::read(plugin(name)).unwrap(),
            &ImportPolicy::default(),
        )
        .unwrap()
    };
    match operation {
        "instantiate" => {
            let probe = load("probe");
            for _ in 0..n {
                std::hint::black_box(rt.instantiate(&probe, &ctx, &[]).unwrap());
            }
        }
        "round-trip" => {
            let mut instance = rt.instantiate(&load("probe"), &ctx, &[]).unwrap();
            for _ in 0..n {
                std::hint::black_box(instance.execute().unwrap().unwrap());
            }
        }
        "pick-up" => {
            let pick = load("pick_up");
            for _ in 0..n {
                let ctx = context();
                let run = rt
                    .execute(&pick, &ctx, &[Argument::entity("object", "BOX-1")])
                    .unwrap();
                assert!(run.outcome.succeeded());
            }
        }
        other => panic!("--count: unknown operation `{other}` (instantiate, round-trip, pick-up)"),
    }
}

fn main() {
    let rt = Runtime::new(Default::default()).expect("runtime");
    // `cargo bench` passes `--bench`; the only option of ours is `--count`.
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--count") {
        let operation = args.get(i + 1).expect("--count OPERATION N");
        let n = args
            .get(i + 2)
            .and_then(|n| n.parse().ok())
            .expect("--count OPERATION N: N is a number");
        count(&rt, operation, n);
        return;
    }
    let pick_bytes = std::fs::read(plugin("pick_up")).unwrap();
    let probe_bytes = std::fs::read(plugin("probe")).unwrap();
    println!("| measurement | median | p95 | samples |");
    println!("|---|---|---|---|");

    let compile = measure(10, || {
        wasmtime::component::Component::new(rt.engine(), &pick_bytes).unwrap();
    });
    row(
        &format!(
            "compile pick-up ({} KiB) with Cranelift",
            pick_bytes.len() / 1024
        ),
        &compile,
    );

    let load = measure(10, || {
        rt.load(&pick_bytes, &ImportPolicy::default()).unwrap();
    });
    row("load pick-up (compile + validate + describe)", &load);

    let probe = rt.load(&probe_bytes, &ImportPolicy::default()).unwrap();
    let pick = rt.load(&pick_bytes, &ImportPolicy::default()).unwrap();
    let ctx = context();

    let inst = measure(5000, || {
        std::hint::black_box(rt.instantiate(&probe, &ctx, &[]).unwrap());
    });
    row(
        "instantiate from the pre-instantiated handle (fresh store + WASI ctx)",
        &inst,
    );

    let mut instance = rt.instantiate(&probe, &ctx, &[]).unwrap();
    const CALLS: u32 = 200_000;
    let batches = measure(20, || {
        for _ in 0..CALLS / 20 {
            std::hint::black_box(instance.execute().unwrap().unwrap());
        }
    });
    let per_call = |d: Duration| d / (CALLS / 20);
    let rt_stats = Stats {
        median: per_call(batches.median),
        p95: per_call(batches.p95),
        n: CALLS as usize,
    };
    row(
        "round trip: host calls execute, guest calls gripper.status, returns a report",
        &rt_stats,
    );

    let whole = measure(500, || {
        let ctx = context();
        let run = rt
            .execute(&pick, &ctx, &[Argument::entity("object", "BOX-1")])
            .unwrap();
        assert!(run.outcome.succeeded());
    });
    row(
        "whole pick-up execution in the test cell (3 phases, 8 primitives)",
        &whole,
    );
}
