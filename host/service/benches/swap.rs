//! Benchmark: hot swaps. Upload → active latency for a fresh component (compile,
//! validate, register, activate), start-up time of a host loading the skill library,
//! and skill executions per second on 4 threads with and without a version switch
//! every millisecond (with the number of failed executions, which must be 0).
//!
//! Needs the built components: run through `cargo xtask bench`.

use skillhost_registry::{LoadOptions, Registry};
use skillhost_runtime::{Argument, Context, ImportPolicy, Runtime};
use skillhost_sim::{Profile, Scenario, SimRobot};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, RwLock};
use std::time::{Duration, Instant};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn component(name: &str) -> Vec<u8> {
    let p = root()
        .join("target/wasm32-wasip2/guest")
        .join(format!("{name}.wasm"));
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e} (run `cargo xtask bench`)", p.display()))
}

fn percentile(mut v: Vec<f64>, p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn cell(seed: u64) -> Context {
    let scenario = Scenario::shipped("logistics").unwrap();
    let profile = Arc::new(Profile::shipped("pr2").unwrap());
    Context {
        world: Arc::new(RwLock::new(scenario.world_model(&profile))),
        robot: Arc::new(Mutex::new(SimRobot::new(profile, &scenario, seed))),
    }
}

/// Executions per second of `versioned` on 4 threads for 2 s; (rate, failures).
fn throughput(rt: &Arc<Runtime>, registry: &Arc<Registry>, swap: bool) -> (f64, usize) {
    let stop = Arc::new(AtomicBool::new(false));
    let (done, failed) = (Arc::new(AtomicUsize::new(0)), Arc::new(AtomicUsize::new(0)));
    let workers: Vec<_> = (0..4)
        .map(|w| {
            let (rt, registry, stop, done, failed) = (
                rt.clone(),
                registry.clone(),
                stop.clone(),
                done.clone(),
                failed.clone(),
            );
            std::thread::spawn(move || {
                let ctx = cell(w);
                while !stop.load(Ordering::Relaxed) {
                    let pinned = registry.pin("versioned").expect("active");
                    let ok = rt
                        .execute(
                            &pinned.skill,
                            &ctx,
                            &[Argument::entity("at", "WORKSTATION")],
                        )
                        .is_ok_and(|r| r.outcome.succeeded());
                    let counter = if ok { &done } else { &failed };
                    counter.fetch_add(1, Ordering::Relaxed);
                }
            })
        })
        .collect();
    let started = Instant::now();
    let mut i = 0;
    while started.elapsed() < Duration::from_secs(2) {
        if swap {
            if i % 2 == 0 {
                registry
                    .activate("versioned", &semver::Version::new(2, 0, 0))
                    .unwrap();
            } else {
                registry.rollback("versioned").unwrap();
            }
            i += 1;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    stop.store(true, Ordering::Relaxed);
    for w in workers {
        w.join().unwrap();
    }
    let secs = started.elapsed().as_secs_f64();
    (
        done.load(Ordering::Relaxed) as f64 / secs,
        failed.load(Ordering::Relaxed),
    )
}

fn main() {
    let rt = Arc::new(Runtime::new(Default::default()).expect("runtime"));
    println!("## Hot swap\n");
    println!("| component | size | upload → active p50 | p99 | runs |\n|---|---|---|---|---|");
    for name in ["versioned_v2", "pick_up"] {
        let bytes = component(name);
        let mut times = Vec::new();
        for _ in 0..20 {
            let registry = Registry::new();
            registry
                .load(
                    &rt,
                    &component("versioned_v1"),
                    &ImportPolicy::default(),
                    LoadOptions::default(),
                )
                .unwrap();
            let started = Instant::now();
            let loaded = registry
                .load(
                    &rt,
                    &bytes,
                    &ImportPolicy::default(),
                    LoadOptions {
                        activate: true,
                        ..Default::default()
                    },
                )
                .unwrap();
            times.push(started.elapsed().as_secs_f64() * 1e3);
            assert!(loaded.active);
        }
        println!(
            "| {name} (fresh compile) | {} KiB | {:.1} ms | {:.1} ms | 20 |",
            bytes.len() / 1024,
            percentile(times.clone(), 0.5),
            percentile(times, 0.99)
        );
    }
    println!(
        "\nA cached reload is not built yet (no compiled-component cache): every upload compiles.\n"
    );

    let dir = root().join("target/skills");
    let started = Instant::now();
    let registry = Registry::new();
    let mut n = 0;
    for e in std::fs::read_dir(&dir).expect("target/skills (run `cargo xtask bench`)") {
        let bytes = std::fs::read(e.unwrap().path()).unwrap();
        registry
            .load(
                &rt,
                &bytes,
                &ImportPolicy::default(),
                LoadOptions::default(),
            )
            .unwrap();
        n += 1;
    }
    println!(
        "Host start-up loading the skill library ({n} skills, compiled afresh): {:.0} ms\n",
        started.elapsed().as_secs_f64() * 1e3
    );

    let registry = Arc::new(Registry::new());
    for v in ["versioned_v1", "versioned_v2"] {
        registry
            .load(
                &rt,
                &component(v),
                &ImportPolicy::default(),
                LoadOptions::default(),
            )
            .unwrap();
    }
    println!("| executions of `versioned`, 4 threads, 2 s | runs/s | failed |\n|---|---|---|");
    for (label, swap) in [("no swaps", false), ("a switch every millisecond", true)] {
        let (rate, failed) = throughput(&rt, &registry, swap);
        println!("| {label} | {rate:.0} | {failed} |");
        assert_eq!(failed, 0, "executions failed");
    }
}
