//! Benchmark: the whole conformance suite (every shipped plugin × both robot profiles)
//! wall time, sequential and on all cores, and the simulated time of each plugin's cases;
//! then the same suite over ROS 2 (`ros2:PROFILE`: each case's simulated robot served on
//! ROS 2 and driven over DDS) against in process, interleaved; then the shipped tasks
//! over seeds 1–20: success count and simulated time, and kanban over ROS 2. (The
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
    run_on(rt, lib, suites, threads, "")
}

/// [`run_all`] with `prefix` before each profile's name (`ros2:`: over ROS 2).
fn run_on(
    rt: &Runtime,
    lib: &Library,
    suites: &[Suite],
    threads: usize,
    prefix: &str,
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
                .map(move |r| (s, c, format!("{prefix}{r}")))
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

    over_ros2(&rt, &lib, &suites, cores);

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

/// The suite over ROS 2 against in process, 3 runs each, interleaved so that the
/// machine's load falls on both alike (the first run over ROS 2 includes DDS discovery:
/// each worker serves one simulator per profile and resets it between cases); then
/// kanban over ROS 2 on both profiles, 5 seeds drawn afresh.
fn over_ros2(rt: &Runtime, lib: &Library, suites: &[Suite], cores: usize) {
    let (mut local, mut dds) = (Vec::new(), Vec::new());
    let mut passed = BTreeMap::new();
    for _ in 0..3 {
        local.push(run_on(rt, lib, suites, cores, "").1);
        let (results, wall) = run_on(rt, lib, suites, cores, "ros2:");
        dds.push(wall);
        for r in &results {
            let e = passed.entry(r.robot.clone()).or_insert((0, 0));
            e.0 += usize::from(r.passed());
            e.1 += 1;
        }
    }
    println!("\n## Conformance suite over ROS 2\n");
    println!("| where | wall time, median of 3 (min–max) |\n|---|---|");
    for (what, v) in [
        ("in process", &local),
        ("over ROS 2 (DDS on loopback)", &dds),
    ] {
        let (lo, hi) = (
            v.iter().cloned().fold(f64::INFINITY, f64::min),
            v.iter().cloned().fold(0.0, f64::max),
        );
        println!("| {what} | {:.3} s ({lo:.3}–{hi:.3}) |", median(v.to_vec()));
    }
    println!(
        "\nRatio over ROS 2 / in process: {:.1}×. Cases passed over ROS 2 (3 runs):",
        median(dds.clone()) / median(local.clone())
    );
    for (robot, (ok, of)) in &passed {
        println!("- {robot}: {ok} of {of}");
    }

    let seed0: u64 = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .expect("after 1970")
        .subsec_nanos()
        .into();
    println!("\n## kanban over ROS 2 (seeds {seed0}..{})\n", seed0 + 5);
    println!(
        "| robot | succeeded | wall per run, median | time in primitives, median | simulated time, median |\n|---|---|---|---|---|"
    );
    let t = Task::load(&root().join("examples/tasks/kanban.toml")).expect("task");
    let scenario = Scenario::shipped("logistics").expect("scenario");
    for robot in ROBOTS {
        let path = Profile::path_of(robot).expect("profile");
        let profile = Arc::new(Profile::load(&path).expect("profile"));
        let ros = skillhost_ros2::Ros2Profile::load(&path).expect("profile");
        let sim = Arc::new(Mutex::new(SimRobot::new(profile.clone(), &scenario, seed0)));
        let served = skillhost_sim_ros2::OverDds::start(sim.clone(), ros, "/bench_kanban")
            .expect("serves and connects");
        let served = Arc::new(Mutex::new(served));
        let (mut ok, mut walls, mut robot_times, mut sim_times) = (0, vec![], vec![], vec![]);
        for seed in seed0..seed0 + 5 {
            served
                .lock()
                .reset(SimRobot::new(profile.clone(), &scenario, seed))
                .expect("resets");
            let ctx = skillhost_runtime::Context {
                world: Arc::new(RwLock::new(scenario.world_model(&profile))),
                robot: served.clone(),
                cancel: Default::default(),
            };
            let started = Instant::now();
            let report = skillhost_tasks::run(rt, lib, &ctx, &t, &mut |_| {});
            walls.push(started.elapsed().as_secs_f64());
            if report.succeeded {
                ok += 1;
            }
            robot_times.push(report.sim_time);
            sim_times.push(skillhost_robot::Robot::clock(&*sim.lock()));
        }
        println!(
            "| {robot} | {ok}/5 | {:.0} ms | {:.0} ms | {:.1} s |",
            median(walls) * 1e3,
            median(robot_times) * 1e3,
            median(sim_times)
        );
    }
}
