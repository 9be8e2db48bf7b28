//! Benchmark: goal runs under random faults, judged by the simulator's truth. The
//! reference goals (the feeder goal, one box to its shelf, and the sorting goal) on the
//! shipped logistics scenario, on both robots, each over N seeds without faults and
//! with the simulator's typical fault mix ([`Faults::typical`]: missed detections,
//! slipping grasps, failed and deviating drives, a station moved after calibration) and
//! with every rate doubled. Each run is checked against the simulator's truth, not the
//! world model: a run the monitor calls reached whose goal the truth contradicts is a
//! **false reached**, the worst outcome there is (target: none). Every run that does not
//! reach the goal is listed with the monitor's last decision and the faults the event
//! log recorded.
//!
//! Needs the skill library: run through `cargo xtask bench`. `FAULT_SEEDS=20` sets the
//! number of seeds, `FAULT_ONLY=doubled` runs one fault mix, `FAULT_TRACE=SEED` prints
//! every decision of that seed's runs, `FAULT_ROBOT=little-helper` and
//! `FAULT_GOAL=sorting` run one robot's or one goal's rows, `FAULT_SEED=N` one seed.

use parking_lot::{Mutex, RwLock};
use skillhost_runtime::{Context, ImportPolicy, Runtime};
use skillhost_sim::events::Event;
use skillhost_sim::{Faults, Profile, Scenario, SimRobot};
use skillhost_tasks::{Decision, Library, MonitorOptions, run_goal};
use std::path::Path;
use std::sync::Arc;

const FEEDER: &str = "(and (not (empty FEEDER)) (hand-empty))";
/// The published feeder goal exactly, for the robot with a rack: also the rack empty.
const FEEDER_RACK_EMPTY: &str = "(and (not (empty FEEDER)) (hand-empty) (= (load RACK) 0))";
const SHELF: &str = "(and (at BOX-1 SHELF-1) (hand-empty))";
const SORTED: &str = "(and (hand-empty)
    (forall (?b - box) (and (imply (empty ?b) (at ?b SHELF-1))
                            (imply (not (empty ?b)) (at ?b SHELF-2)))))";

/// Whether the goal holds in the simulator's truth.
fn holds_in_truth(robot: &SimRobot, goal: &str) -> bool {
    let w = robot.world();
    let on = |id: &str| {
        w.item_index(id)
            .and_then(|i| w.resting_on(i))
            .map(|f| f.id.clone())
    };
    let empty_hand = robot.held().is_none();
    match goal {
        FEEDER => empty_hand && robot.fixture_full("FEEDER") == Some(true),
        FEEDER_RACK_EMPTY => {
            empty_hand && robot.fixture_full("FEEDER") == Some(true) && robot.racked().is_empty()
        }
        SHELF => empty_hand && on("BOX-1").as_deref() == Some("SHELF-1"),
        SORTED => {
            empty_hand
                && w.items
                    .iter()
                    .filter(|i| i.present && i.kind == "box")
                    .all(|i| {
                        on(&i.id).as_deref() == Some(if i.full { "SHELF-2" } else { "SHELF-1" })
                    })
        }
        other => panic!("no truth check for {other}"),
    }
}

/// One goal run.
struct Run {
    /// The monitor said reached (and verified).
    reached: bool,
    /// The monitor ended it unverified.
    unverified: bool,
    /// The goal holds in the simulator's truth at the end.
    truth: bool,
    skills: usize,
    replans: usize,
    sim_time: f64,
    faults: Vec<String>,
    last: String,
}

fn run(
    rt: &Runtime,
    library: &Library,
    profile: &str,
    goal: &str,
    seed: u64,
    faults: Option<Faults>,
) -> Run {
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
    let robot = robot.lock();
    let faults = robot
        .events()
        .iter()
        .filter_map(|e| match e {
            Event::Disturbance { what, .. } => what.strip_prefix("fault: ").map(str::to_string),
            _ => None,
        })
        .collect();
    Run {
        reached: report.succeeded,
        unverified: !report.unconfirmed.is_empty(),
        truth: holds_in_truth(&robot, goal),
        skills: report.skills_executed,
        replans: report.replans,
        sim_time: report.sim_time,
        faults,
        last: report
            .decisions
            .last()
            .map(Decision::summary)
            .unwrap_or_default(),
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn main() {
    let seeds: u64 = std::env::var("FAULT_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let rt = Runtime::new(Default::default()).expect("runtime");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/skills");
    let (library, rejected) =
        Library::load_dir(&rt, &dir, &ImportPolicy::default()).expect("the skill library");
    assert!(rejected.is_empty(), "{rejected:?}");
    let stations = ["WORKSTATION", "FEEDER", "SHELF-1", "SHELF-2"];
    println!("## Goal runs judged by the simulator's truth ({seeds} seeds each)\n");
    println!(
        "| fault mix | robot | goal | reached | unverified | failed | false reached | replans per run | simulated time (reached) | faults per run |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut failures = Vec::new();
    let (mut all, mut false_reached) = (0, 0);
    // FAULT_ONLY=MIX (none, typical, doubled) runs one mix.
    let only = std::env::var("FAULT_ONLY").ok();
    for (mix, scale) in [("none", 0.0), ("typical", 1.0), ("doubled", 2.0)] {
        if only.as_deref().is_some_and(|o| o != mix) {
            continue;
        }
        for (profile, goal, label) in [
            ("pr2", FEEDER, "feeder"),
            ("little-helper", FEEDER_RACK_EMPTY, "feeder"),
            ("pr2", SHELF, "BOX-1 to SHELF-1"),
            ("little-helper", SHELF, "BOX-1 to SHELF-1"),
            ("pr2", SORTED, "sorting"),
            ("little-helper", SORTED, "sorting"),
        ] {
            // FAULT_ROBOT=PROFILE and FAULT_GOAL=LABEL run one robot's or one goal's rows.
            let skip = |var: &str, value: &str| std::env::var(var).is_ok_and(|v| v != value);
            if skip("FAULT_ROBOT", profile) || skip("FAULT_GOAL", label) {
                continue;
            }
            let (mut reached, mut unverified, mut wrong) = (0, 0, 0);
            let (mut replans, mut time, mut injected) = (Vec::new(), Vec::new(), Vec::new());
            // FAULT_SEED=N runs that seed alone.
            let one: Option<u64> = std::env::var("FAULT_SEED")
                .ok()
                .and_then(|s| s.parse().ok());
            let runs = one.map_or(seeds, |_| 1);
            for seed in one.map_or(0..seeds, |s| s..s + 1) {
                let faults = (scale > 0.0).then(|| {
                    let mut f = Faults::typical(seed, &stations);
                    f.missed_detection *= scale;
                    f.gripper_slip *= scale;
                    f.navigation_failure *= scale;
                    f.navigation_deviation *= scale;
                    f
                });
                let r = run(&rt, &library, profile, goal, seed, faults);
                all += 1;
                injected.push(r.faults.len() as f64);
                replans.push(r.replans as f64);
                if r.reached && !r.truth {
                    wrong += 1;
                    false_reached += 1;
                    failures.push(format!(
                        "FALSE REACHED: {mix} mix, {profile} {label} seed {seed} ({} skills) — faults: {}",
                        r.skills,
                        r.faults.join("; ")
                    ));
                }
                if r.reached {
                    reached += 1;
                    time.push(r.sim_time);
                } else {
                    unverified += usize::from(r.unverified);
                    failures.push(format!(
                        "{mix} mix, {profile} {label} seed {seed} ({} skills): {} — faults: {}",
                        r.skills,
                        r.last,
                        if r.faults.is_empty() {
                            "none".to_string()
                        } else {
                            r.faults.join("; ")
                        }
                    ));
                }
            }
            println!(
                "| {mix} | {profile} | {label} | {reached}/{runs} | {unverified} | {} | {wrong} | {:.1} | {:.0} s | {:.1} |",
                runs as usize - reached - unverified,
                mean(&replans),
                mean(&time),
                mean(&injected),
            );
        }
    }
    println!("\nFalse reached over all {all} runs: {false_reached}.");
    if !failures.is_empty() {
        println!("\nRuns that did not reach the goal:\n");
        for f in &failures {
            println!("- {f}");
        }
    }
}
