//! Benchmark: goal runs under random faults (issue 7). The reference goals of the
//! planning issue on the shipped logistics scenario, each over N seeds with the
//! simulator's typical fault mix ([`Faults::typical`]: missed detections, slipping
//! grasps, failed and deviating drives, a station moved after calibration): how many
//! reach the goal, and what the faults cost in extra skills and simulated time against
//! the same seeds without faults. Every run that does not reach the goal is listed with
//! the monitor's last decision and the faults the event log recorded.
//!
//! Needs the skill library: run through `cargo xtask bench`. `FAULT_SEEDS=100` sets the
//! number of seeds.

use skillhost_runtime::{Context, ImportPolicy, Runtime};
use skillhost_sim::events::Event;
use skillhost_sim::{Faults, Profile, Scenario, SimRobot};
use skillhost_tasks::{Decision, Library, MonitorOptions, run_goal};
use std::path::Path;
use std::sync::{Arc, Mutex, RwLock};

const FEEDER: &str = "(and (not (empty FEEDER)) (hand-empty))";
const SHELF: &str = "(and (at BOX-1 SHELF-1) (hand-empty))";

/// One goal run: (reached, skills, simulated time, faults logged, last decision).
fn run(
    rt: &Runtime,
    library: &Library,
    profile: &str,
    goal: &str,
    seed: u64,
    faults: Option<Faults>,
) -> (bool, usize, f64, Vec<String>, String) {
    let scenario = Scenario::shipped("logistics").unwrap();
    let profile = Arc::new(Profile::shipped(profile).unwrap());
    let mut robot = SimRobot::new(profile.clone(), &scenario, seed);
    if let Some(f) = faults {
        robot = robot.with_faults(f);
    }
    let robot = Arc::new(Mutex::new(robot));
    let ctx = Context {
        world: Arc::new(RwLock::new(scenario.world_model(&profile))),
        robot: robot.clone(),
        cancel: Default::default(),
    };
    let report = run_goal(
        rt,
        library,
        &ctx,
        goal,
        &MonitorOptions::default(),
        &mut |_| {},
    )
    .expect("the goal parses");
    // FAULT_TRACE=SEED prints every decision of that seed's runs.
    if std::env::var("FAULT_TRACE")
        .ok()
        .and_then(|s| s.parse().ok())
        == Some(seed)
    {
        for d in &report.decisions {
            eprintln!("  {}", d.summary());
        }
    }
    let faults = robot
        .lock()
        .unwrap()
        .events()
        .iter()
        .filter_map(|e| match e {
            Event::Disturbance { what, .. } => what.strip_prefix("fault: ").map(str::to_string),
            _ => None,
        })
        .collect();
    let last = report
        .decisions
        .last()
        .map(Decision::summary)
        .unwrap_or_default();
    (
        report.succeeded,
        report.skills_executed,
        report.sim_time,
        faults,
        last,
    )
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn main() {
    let seeds: u64 = std::env::var("FAULT_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    let rt = Runtime::new(Default::default()).expect("runtime");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/skills");
    let (library, rejected) =
        Library::load_dir(&rt, &dir, &ImportPolicy::default()).expect("the skill library");
    assert!(rejected.is_empty(), "{rejected:?}");
    let stations = ["WORKSTATION", "FEEDER", "SHELF-1", "SHELF-2"];
    println!("## Goal runs under random faults ({seeds} seeds each)\n");
    println!(
        "| fault mix | robot | goal | reached | skills (no faults → faults) | simulated time | faults per run |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut failures = Vec::new();
    let mut total = (0, 0);
    // The typical mix, and the same with every rate doubled.
    for (mix, scale) in [("typical", 1.0), ("doubled", 2.0)] {
        for (profile, goal, label) in [
            ("pr2", FEEDER, "feeder"),
            ("little-helper", FEEDER, "feeder"),
            ("pr2", SHELF, "BOX-1 to SHELF-1"),
        ] {
            let (mut reached, mut base_skills, mut skills, mut base_time, mut time, mut injected) = (
                0,
                Vec::new(),
                Vec::new(),
                Vec::new(),
                Vec::new(),
                Vec::new(),
            );
            for seed in 0..seeds {
                let (ok, s, t, _, _) = run(&rt, &library, profile, goal, seed, None);
                assert!(ok, "{profile} {label} seed {seed} fails without faults");
                base_skills.push(s as f64);
                base_time.push(t);
                let mut faults = Faults::typical(seed, &stations);
                faults.missed_detection *= scale;
                faults.gripper_slip *= scale;
                faults.navigation_failure *= scale;
                faults.navigation_deviation *= scale;
                let (ok, s, t, logged, last) =
                    run(&rt, &library, profile, goal, seed, Some(faults));
                injected.push(logged.len() as f64);
                if ok {
                    reached += 1;
                    skills.push(s as f64);
                    time.push(t);
                } else {
                    failures.push(format!(
                        "{mix} mix, {profile} {label} seed {seed}: {last} — faults: {}",
                        logged.join("; ")
                    ));
                }
            }
            if scale == 1.0 {
                total.0 += reached;
                total.1 += seeds;
            }
            println!(
                "| {mix} | {profile} | {label} | {reached}/{seeds} ({:.0} %) | {:.1} → {:.1} | {:.0} s → {:.0} s | {:.1} |",
                100.0 * reached as f64 / seeds as f64,
                mean(&base_skills),
                mean(&skills),
                mean(&base_time),
                mean(&time),
                mean(&injected),
            );
        }
    }
    println!(
        "\nTypical mix overall: {}/{} runs reached the goal ({:.1} %).",
        total.0,
        total.1,
        100.0 * total.0 as f64 / total.1 as f64
    );
    if !failures.is_empty() {
        println!("\nRuns that did not reach the goal:\n");
        for f in &failures {
            println!("- {f}");
        }
    }
}
