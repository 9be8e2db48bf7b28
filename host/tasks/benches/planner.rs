//! Benchmark: the planner. First the reference goals of DESIGN.md §4 scenario 3 on the
//! shipped logistics scenario (both robots); then random logistics problems
//! ([`Logistics::scaled`], N boxes with shelves, workstations and feeders scaled like
//! 100/15/3/3) over seeds: time to the first plan, its length and cost, the anytime
//! search's cost after 0.25 s, 1 s and 5 s, and peak memory. Every plan is checked by
//! the validator (an independent replay of the descriptors, not the search's grounding).
//!
//! Needs the skill library (the domain is the real skills'): run through
//! `cargo xtask bench`. `PLANNER_SIZES=4,10,100` and `PLANNER_SEEDS=5` narrow the run.

use skillhost_planning::{Domain, Goal, Logistics, Options, Plan, Problem, plan, validate};
use skillhost_runtime::{ImportPolicy, Runtime};
use skillhost_sim::{Profile, Scenario};
use skillhost_tasks::Library;
use std::path::Path;
use std::time::{Duration, Instant};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Peak resident memory since the last reset [MiB], and a reset (Linux only).
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// The cost of the best plan found by `at_ms`.
fn cost_at(p: &Plan, at_ms: f64) -> String {
    p.history
        .iter()
        .take_while(|(t, _)| *t <= at_ms)
        .last()
        .map_or("–".into(), |(_, c)| format!("{c}"))
}

fn env_list(name: &str, default: &[usize]) -> Vec<usize> {
    std::env::var(name).map_or(default.to_vec(), |v| {
        v.split(',').filter_map(|n| n.trim().parse().ok()).collect()
    })
}

fn main() {
    let rt = Runtime::new(Default::default()).expect("runtime");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/skills");
    let (lib, rejected) = Library::load_dir(&rt, &dir, &ImportPolicy::default())
        .unwrap_or_else(|e| panic!("{}: {e} (run `cargo xtask bench`)", dir.display()));
    assert!(
        rejected.is_empty() && !lib.is_empty(),
        "skill library at {}",
        dir.display()
    );
    let domain = Domain::from_skills(lib.iter().map(|s| s.descriptor()));

    println!("## Planner on the reference goals (logistics scenario)\n");
    println!(
        "| goal | robot | skills | cost | optimal | first plan | total | states |\n|---|---|---|---|---|---|---|---|"
    );
    let scenario = Scenario::shipped("logistics").expect("scenario");
    for (name, goal) in [
        ("feeder", "(and (not (empty FEEDER)) (hand-empty))"),
        (
            "sorting",
            "(and (hand-empty) (forall (?b - box) (and (imply (empty ?b) (at ?b SHELF-1)) (imply (not (empty ?b)) (at ?b SHELF-2)))))",
        ),
    ] {
        for robot in ["pr2", "little-helper"] {
            let profile = Profile::shipped(robot).expect("profile");
            let problem = Problem::from_world(&scenario.world_model(&profile)).expect("problem");
            let g = Goal::parse(goal, &problem).expect("goal");
            let opts = Options {
                time_budget: Duration::from_secs(10),
                ..Default::default()
            };
            match plan(&domain, &problem, &g, &opts) {
                Ok(p) => {
                    validate(&domain, &problem, &g, &p.steps).expect("the plan validates");
                    println!(
                        "| {name} | {robot} | {} | {} | {} | {:.1} ms | {:.0} ms | {} |",
                        p.steps.len(),
                        p.cost,
                        if p.optimal { "yes" } else { "no (budget)" },
                        p.first_ms,
                        p.total_ms,
                        p.expanded
                    );
                }
                Err(e) => println!("| {name} | {robot} | no plan: {e} | | | | | |"),
            }
        }
    }

    let sizes = env_list("PLANNER_SIZES", &[4, 10, 25, 50, 100, 250, 500, 1000]);
    let seeds = env_list("PLANNER_SEEDS", &[5])[0] as u64;
    println!("\n## Planner on random logistics problems ({seeds} seeds each, 5 s budget)\n");
    println!(
        "| N/S/W/F | ground actions | first plan (median, max) | length | cost first | after 0.25 s | after 1 s | after 5 s | optimal | peak memory |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for n in sizes {
        let mut firsts = Vec::new();
        let mut rows = Vec::new();
        let mut peak: f64 = 0.0;
        let mut size = Logistics::scaled(n, 1);
        for seed in 1..=seeds {
            size = Logistics::scaled(n, seed);
            let (world, goal) = size.generate();
            let started = Instant::now();
            let problem = Problem::from_world(&world).expect("problem");
            let g = Goal::parse(&goal, &problem).expect("goal");
            let setup_ms = started.elapsed().as_secs_f64() * 1e3;
            reset_peak_rss();
            let opts = Options {
                time_budget: Duration::from_secs(5),
                ..Default::default()
            };
            let p = plan(&domain, &problem, &g, &opts)
                .unwrap_or_else(|e| panic!("N={n} seed {seed}: {e}"));
            peak = peak.max(peak_rss_mib().unwrap_or(f64::NAN));
            let first_cost = p.history[0].1;
            let cost = validate(&domain, &problem, &g, &p.steps)
                .unwrap_or_else(|e| panic!("N={n} seed {seed}: invalid plan: {e}"));
            assert!(
                (cost - p.cost).abs() < 1e-9,
                "validated cost {cost} vs {}",
                p.cost
            );
            eprintln!(
                "N={n} seed {seed}: model → problem {setup_ms:.0} ms, first plan {:.1} ms (cost {first_cost}), best {} after {:.0} ms, {} states",
                p.first_ms, p.cost, p.total_ms, p.expanded
            );
            firsts.push(p.first_ms);
            rows.push((p.steps.len(), first_cost, p.clone()));
        }
        let (len, first_cost, p) = &rows[rows.len() / 2];
        println!(
            "| {}/{}/{}/{} | {} | {:.1} ms, {:.1} ms | {len} | {first_cost} | {} | {} | {} | {} | {peak:.0} MiB |",
            size.boxes,
            size.shelves,
            size.workstations,
            size.feeders,
            p.ground_actions,
            median(firsts.clone()),
            firsts.iter().cloned().fold(0.0, f64::max),
            cost_at(p, 250.0),
            cost_at(p, 1000.0),
            cost_at(p, 5000.0),
            if p.optimal { "yes" } else { "no" },
        );
    }
}
