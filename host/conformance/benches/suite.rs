//! Benchmark: the whole conformance suite (every shipped plugin × both robot profiles)
//! wall time, sequential and on all cores, and the simulated time of each plugin's cases;
//! then the shipped tasks over seeds 1–20: success count and simulated time. (The
//! planner has its own bench: `host/tasks/benches/planner.rs`.)
//!
//! Needs the skill library: run through `cargo xtask bench` (it builds the plugins).

use parking_lot::{Mutex, RwLock};
use skillhost_conformance::{CaseResult, Suite, run_case};
use skillhost_runtime::{ImportPolicy, Runtime};
use skillhost_sim::{Profile, Scenario, SimRobot};
use skillhost_tasks::{Library, Task};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

const ROBOTS: [&str; 2] = ["pr2", "little-helper"];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn suites() -> Vec<Suite> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("plugins"))
        .expect("plugins/")
        .filter_map(|e| e.ok().map(|e| e.path().join("conformance.toml")))
        .filter(|p| p.exists())
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| Suite::load(f).expect("valid"))
        .collect()
}

/// Runs every case on every profile with `threads` workers; the results and the wall time.
fn run_all(
    rt: &Runtime,
    lib: &Library,
    suites: &[Suite],
    threads: usize,
) -> (Vec<CaseResult>, f64) {
    let jobs: Vec<_> = suites
        .iter()
        .flat_map(|s| s.cases.iter().map(move |c| (s, c)))
        .flat_map(|(s, c)| {
            ROBOTS
                .iter()
                .filter(|r| {
                    c.robots
                        .as_ref()
                        .is_none_or(|rs| rs.iter().any(|x| x == *r))
                })
                .map(move |r| (s, c, *r))
        })
        .collect();
    let next = AtomicUsize::new(0);
    let out = Mutex::new(Vec::new());
    let started = Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                while let Some((s, c, r)) = jobs.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let res = run_case(rt, lib, s, c, r);
                    out.lock().push(res);
                }
            });
        }
    });
    (out.into_inner(), started.elapsed().as_secs_f64())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rt = Runtime::new(Default::default()).expect("runtime");
    let dir = root().join("target/skills");
    let (lib, rejected) = Library::load_dir(&rt, &dir, &ImportPolicy::default())
        .unwrap_or_else(|e| panic!("{}: {e} (run `cargo xtask bench`)", dir.display()));
    assert!(
        rejected.is_empty() && !lib.is_empty(),
        "skill library at {}",
        dir.display()
    );
    let suites = suites();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());

    // Warm-up, then 5 timed runs each way.
    let (results, _) = run_all(&rt, &lib, &suites, cores);
    let failed: Vec<_> = results.iter().filter(|r| !r.passed()).collect();
    assert!(failed.is_empty(), "failing cases: {failed:#?}");
    let seq: Vec<f64> = (0..5).map(|_| run_all(&rt, &lib, &suites, 1).1).collect();
    let par: Vec<f64> = (0..5)
        .map(|_| run_all(&rt, &lib, &suites, cores).1)
        .collect();
    println!("## Conformance suite\n");
    println!(
        "{} case runs ({} plugins × {} profiles); wall time, median of 5 (min–max):\n",
        results.len(),
        suites.len(),
        ROBOTS.len()
    );
    println!("| workers | wall time |\n|---|---|");
    for (n, v) in [(1, &seq), (cores, &par)] {
        let (lo, hi) = (
            v.iter().cloned().fold(f64::INFINITY, f64::min),
            v.iter().cloned().fold(0.0, f64::max),
        );
        println!("| {n} | {:.3} s ({lo:.3}–{hi:.3}) |", median(v.clone()));
    }
    println!(
        "\nPer plugin (both profiles): cases, simulated time of the calls and of their set-up, wall time:\n"
    );
    println!(
        "| plugin | case runs | call sim time | set-up sim time | longest call | wall |\n|---|---|---|---|---|---|"
    );
    let mut by: BTreeMap<&str, Vec<&CaseResult>> = BTreeMap::new();
    for r in &results {
        by.entry(r.skill.as_str()).or_default().push(r);
    }
    for (skill, rs) in &by {
        let longest = rs
            .iter()
            .max_by(|a, b| a.sim_time.total_cmp(&b.sim_time))
            .unwrap();
        println!(
            "| {skill} | {} | {:.1} s | {:.1} s | {:.1} s ({}, {}) | {:.0} ms |",
            rs.len(),
            rs.iter().map(|r| r.sim_time).sum::<f64>(),
            rs.iter().map(|r| r.setup_time).sum::<f64>(),
            longest.sim_time,
            longest.case,
            longest.robot,
            rs.iter().map(|r| r.wall_ms).sum::<f64>()
        );
    }

    println!("\n## Shipped tasks over seeds 1–20\n");
    println!(
        "| task | robot | succeeded | simulated time min / median / max | wall per run |\n|---|---|---|---|---|"
    );
    for (task, robots) in [
        ("kanban", &["pr2", "little-helper"][..]),
        ("rotor-caps-pr2", &["pr2"][..]),
        ("rotor-caps-little-helper", &["little-helper"][..]),
    ] {
        let t = Task::load(&root().join(format!("examples/tasks/{task}.toml"))).expect("task");
        let scenario = Scenario::shipped(t.world.as_deref().expect("a world")).expect("scenario");
        for robot in robots {
            let profile = Arc::new(Profile::shipped(robot).expect("profile"));
            let (mut ok, mut times) = (0, Vec::new());
            let started = Instant::now();
            for seed in 1..=20 {
                let sim = Arc::new(Mutex::new(SimRobot::new(profile.clone(), &scenario, seed)));
                let ctx = skillhost_runtime::Context {
                    world: Arc::new(RwLock::new(scenario.world_model(&profile))),
                    robot: sim,
                    cancel: Default::default(),
                };
                let report = skillhost_tasks::run(&rt, &lib, &ctx, &t, &mut |_| {});
                if report.succeeded {
                    ok += 1;
                    times.push(report.sim_time);
                }
            }
            let wall = started.elapsed().as_secs_f64() / 20.0;
            let (lo, hi) = (
                times.iter().cloned().fold(f64::INFINITY, f64::min),
                times.iter().cloned().fold(0.0, f64::max),
            );
            println!(
                "| {task} | {robot} | {ok}/20 | {lo:.1} / {:.1} / {hi:.1} s | {:.0} ms |",
                if times.is_empty() {
                    f64::NAN
                } else {
                    median(times.clone())
                },
                wall * 1e3
            );
        }
    }
}
