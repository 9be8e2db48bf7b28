//! Benchmark: hot swaps. Upload → active latency for a fresh component (compile,
//! validate, register, activate) and for one the compile cache has; start-up time of a
//! host loading the skill library with a cold and a warm cache; skill executions per
//! second on 4 threads with and without a version switch every millisecond (with the
//! number of failed executions, which must be 0).
//!
//! Needs the built components: run through `cargo xtask bench`.

use parking_lot::{Mutex, RwLock};
use skillhost_registry::{LoadOptions, Registry};
use skillhost_runtime::{Argument, CompileCache, Context, ImportPolicy, Runtime};
use skillhost_sim::{Profile, Scenario, SimRobot};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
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
        cancel: Default::default(),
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

/// Upload → active through the real API over loopback (HTTP, body, validation,
/// registry, event, and with `state` the durable registry write); (p50, p99) [ms].
fn http_swaps(rt: &Arc<Runtime>, cache: Option<CompileCache>, state: bool) -> (f64, f64) {
    let dir = std::env::temp_dir().join(format!("skillhost-bench-state-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let options = skillhost_service::HostOptions {
        cache,
        state: state.then(|| skillhost_state::StateDb::open(&dir).expect("state dir")),
        ..Default::default()
    };
    let (host, _) =
        skillhost_service::Host::new(rt.clone(), cell(1), "pr2", "logistics", options).unwrap();
    let tokio = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let listener = tokio
        .block_on(tokio::net::TcpListener::bind("127.0.0.1:0"))
        .unwrap();
    let url = format!("http://{}", listener.local_addr().unwrap());
    tokio.spawn(async move {
        axum::serve(listener, skillhost_service::router(host))
            .await
            .unwrap()
    });
    let agent = ureq::agent();
    let bytes = component("versioned_v2");
    let mut times = Vec::new();
    for round in 0..21 {
        let started = Instant::now();
        let mut r = agent
            .post(format!("{url}/skills?activate=true"))
            .send(&bytes[..])
            .expect("uploaded");
        let ms = started.elapsed().as_secs_f64() * 1e3;
        assert!(
            r.body_mut()
                .read_to_string()
                .unwrap()
                .contains("\"active\":true")
        );
        agent
            .delete(format!("{url}/skills/versioned/2.0.0"))
            .call()
            .expect("unloaded");
        // The first upload fills the cache.
        if round > 0 {
            times.push(ms);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    (percentile(times.clone(), 0.5), percentile(times, 0.99))
}

fn main() {
    let rt = Arc::new(Runtime::new(Default::default()).expect("runtime"));
    println!("## Hot swap\n");
    println!("| component | size | upload → active p50 | p99 | runs |\n|---|---|---|---|---|");
    let cache_dir =
        std::env::temp_dir().join(format!("skillhost-bench-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache_dir);
    let cache = CompileCache::open(&cache_dir).expect("cache dir");
    for (name, cached) in [
        ("versioned_v2", false),
        ("pick_up", false),
        ("versioned_v2", true),
        ("pick_up", true),
    ] {
        let bytes = component(name);
        let mut times = Vec::new();
        // With the cache, the first upload fills it and is not timed.
        for round in 0..21 {
            let registry = if cached {
                Registry::with_cache(cache.clone())
            } else {
                Registry::new()
            };
            let first = LoadOptions::default();
            registry
                .load(
                    &rt,
                    &component("versioned_v1"),
                    &ImportPolicy::default(),
                    first,
                )
                .unwrap();
            let activate = LoadOptions {
                activate: true,
                ..Default::default()
            };
            let started = Instant::now();
            let loaded = registry
                .load(&rt, &bytes, &ImportPolicy::default(), activate)
                .unwrap();
            let ms = started.elapsed().as_secs_f64() * 1e3;
            assert!(loaded.active && (loaded.cached == (cached && round > 0)));
            if round > 0 {
                times.push(ms);
            }
        }
        println!(
            "| {name} ({}) | {} KiB | {:.2} ms | {:.2} ms | {} |",
            if cached { "cached" } else { "fresh compile" },
            bytes.len() / 1024,
            percentile(times.clone(), 0.5),
            percentile(times.clone(), 0.99),
            times.len()
        );
    }

    let dir = root().join("target/skills");
    let library: Vec<Vec<u8>> = std::fs::read_dir(&dir)
        .expect("target/skills (run `cargo xtask bench`)")
        .map(|e| std::fs::read(e.unwrap().path()).unwrap())
        .collect();
    // A cache of its own, so the cold start compiles everything.
    let startup_dir = cache_dir.join("startup");
    let startup_cache = CompileCache::open(&startup_dir).expect("cache dir");
    for warm in [false, true] {
        let started = Instant::now();
        let registry = Registry::with_cache(startup_cache.clone());
        for bytes in &library {
            let l = registry
                .load(&rt, bytes, &ImportPolicy::default(), LoadOptions::default())
                .unwrap();
            assert_eq!(l.cached, warm);
        }
        println!(
            "\nHost start-up loading the skill library ({} skills, {} cache): {:.0} ms",
            library.len(),
            if warm { "warm" } else { "cold" },
            started.elapsed().as_secs_f64() * 1e3
        );
    }
    println!(
        "\n| over HTTP (`POST /skills?activate=true`, versioned) | p50 | p99 |\n|---|---|---|"
    );
    for (label, cached, state) in [
        ("fresh compile", false, false),
        ("from the compile cache", true, false),
        ("from the compile cache, with --state (durable)", true, true),
    ] {
        let c = cached.then(|| CompileCache::open(&cache_dir.join("http")).unwrap());
        let (p50, p99) = http_swaps(&rt, c, state);
        println!("| {label} | {p50:.2} ms | {p99:.2} ms |");
    }
    let _ = std::fs::remove_dir_all(&cache_dir);
    println!();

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
