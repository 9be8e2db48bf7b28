//! Benchmark: the planner. First the reference goals of the logistics planning scenario on the
//! shipped logistics scenario (both robots); then random logistics problems
//! ([`Logistics::scaled`], N boxes with shelves, workstations and feeders scaled like
//! 100/15/3/3, both goal kinds) over seeds: how many were solved within the budget,
//! time to the first plan, its length and cost (of the median run), the anytime search's
//! cost after 0.25 s, 1 s and the budget, and peak memory. Every plan is checked by the
//! validator (an independent replay of the descriptors, not the search's grounding).
//!
//! Needs the skill library (the domain is the real skills'): run through
//! `cargo xtask bench`. `PLANNER_SIZES=4,10,100`, `PLANNER_SEEDS=5`,
//! `PLANNER_BUDGET=5` (seconds) and `PLANNER_FIRST=1` (stop at the first plan) narrow
//! the run; `PLANNER_AGENDA=N` sets the item count above which the goal agenda gives the
//! first plan.

use skillhost_planning::{
    Domain, Goal, Logistics, LogisticsGoal, Options, Plan, Problem, plan, validate,
};
use skillhost_runtime::{ImportPolicy, Runtime};
use skillhost_sim::{Profile, Scenario};
use skillhost_tasks::Library;
use std::path::Path;
use std::time::{Duration, Instant};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Peak resident memory since the last reset [MiB] (Linux only). Memory the allocator
/// keeps after earlier runs counts too, so this is an upper bound.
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
    let budget = env_list("PLANNER_BUDGET", &[5])[0] as u64;
    for (kind, goal_kind) in [
        ("every box at a location of its own", LogisticsGoal::Targets),
        ("sort the boxes by kind, as published", LogisticsGoal::Sort),
    ] {
        println!(
            "\n## Planner on random logistics problems: {kind} ({seeds} seeds each, {budget} s budget)\n"
        );
        println!(
            "| N/S/W/F | ground actions | solved | first plan (median, max) | length | cost first | after 0.25 s | after 1 s | after {budget} s | states kept (memory) | peak RSS |\n|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for &n in &sizes {
            if !scale_row(&domain, n, seeds, budget, goal_kind) {
                println!(
                    "| {n} boxes and more | | not attempted: none solved at the size before | | | | | | | | |"
                );
                break;
            }
        }
    }
}

/// One row of the scale table; whether any seed was solved.
fn scale_row(domain: &Domain, n: usize, seeds: u64, budget: u64, goal: LogisticsGoal) -> bool {
    let mut firsts = Vec::new();
    let mut rows = Vec::new();
    let mut peak: f64 = 0.0;
    let mut ground = 0;
    let size = Logistics::scaled(n, 1, goal);
    for seed in 1..=seeds {
        let (world, goal_text) = Logistics::scaled(n, seed, goal).generate();
        let problem = Problem::from_world(&world).expect("problem");
        let g = Goal::parse(&goal_text, &problem).expect("goal");
        reset_peak_rss();
        let opts = Options {
            time_budget: Duration::from_secs(budget),
            first_only: std::env::var("PLANNER_FIRST").is_ok(),
            agenda_items: std::env::var("PLANNER_AGENDA")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(Options::default().agenda_items),
            ..Default::default()
        };
        let started = Instant::now();
        let result = plan(domain, &problem, &g, &opts);
        peak = peak.max(peak_rss_mib().unwrap_or(f64::NAN));
        match result {
            Ok(p) => {
                let cost = validate(domain, &problem, &g, &p.steps)
                    .unwrap_or_else(|e| panic!("N={n} seed {seed}: invalid plan: {e}"));
                assert!(
                    (cost - p.cost).abs() < 1e-6,
                    "validated cost {cost} vs {}",
                    p.cost
                );
                eprintln!(
                    "N={n} seed {seed}: first plan {:.1} ms (cost {}), best {} after {:.0} ms, {} states",
                    p.first_ms, p.history[0].1, p.cost, p.total_ms, p.expanded
                );
                ground = p.ground_actions;
                firsts.push(p.first_ms);
                rows.push(p);
            }
            Err(e) => eprintln!(
                "N={n} seed {seed}: {e} ({:.0} ms)",
                started.elapsed().as_secs_f64() * 1e3
            ),
        }
    }
    let solved = rows.len();
    if solved == 0 {
        println!(
            "| {}/{}/{}/{} | | 0/{seeds} | – | | | | | | | {peak:.0} MiB |",
            size.boxes, size.shelves, size.workstations, size.feeders
        );
        return false;
    }
    rows.sort_by(|a, b| a.first_ms.total_cmp(&b.first_ms));
    let p = &rows[rows.len() / 2];
    println!(
        "| {}/{}/{}/{} | {ground} | {solved}/{seeds} | {:.1} ms, {:.1} ms | {} | {} | {} | {} | {} | {} ({:.0} MiB) | {peak:.0} MiB |",
        size.boxes,
        size.shelves,
        size.workstations,
        size.feeders,
        median(firsts.clone()),
        firsts.iter().cloned().fold(0.0, f64::max),
        p.steps.len(),
        p.history[0].1,
        cost_at(p, 250.0),
        cost_at(p, 1000.0),
        cost_at(p, budget as f64 * 1000.0),
        p.kept_states.0,
        p.kept_states.1 as f64 / (1 << 20) as f64,
    );
    true
}
