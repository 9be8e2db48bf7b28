//! The planner on PDDL files from generators that share no code with the world model
//! (`cargo bench -p skillhost-planning --bench pddl`, part of `cargo xtask bench`):
//! solved/total, first-plan time, cost, and peak memory of kept states per size, for
//! the published logistics domain as a file and for classic benchmark shapes. Pass
//! `quick` for the small sizes only, `seeds=N` for N seeds per size (default 3), `only=PREFIX` (repeatable) for the rows whose label
//! starts with it, `first` to stop at each problem's first plan, `budget=SECONDS` for
//! another budget than 5 s, `verbose` for each problem's numbers.

#[path = "../tests/generators/mod.rs"]
mod generators;

use skillhost_planning::{Options, plan, read_pddl, validate};
use std::time::{Duration, Instant};

/// One size's results.
#[derive(Default)]
struct Row {
    solved: usize,
    total: usize,
    first_ms: Vec<f64>,
    first_cost: Vec<f64>,
    cost: Vec<f64>,
    peak_mb: f64,
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

fn run(label: &str, tasks: Vec<generators::Generated>, budget: f64) {
    if !selected(label) {
        return;
    }
    let mut row = Row {
        total: tasks.len(),
        ..Row::default()
    };
    let started = Instant::now();
    for (d, p) in tasks {
        let t = read_pddl(("domain.pddl", &d), ("problem.pddl", &p))
            .unwrap_or_else(|e| panic!("{label}: {e}"));
        let opts = Options {
            time_budget: Duration::from_secs_f64(budget),
            first_only: std::env::args().any(|a| a == "first"),
            ..Options::default()
        };
        let result = plan(&t.domain, &t.problem, &t.goal, &opts);
        if let Err(e) = &result {
            eprintln!("{label}: {e}");
        }
        if let Ok(found) = &result
            && std::env::args().any(|a| a == "verbose")
        {
            let history: Vec<String> = found
                .history
                .iter()
                .map(|(ms, c)| format!("{c}@{ms:.0}ms"))
                .collect();
            eprintln!(
                "{label}: {} steps, cost {}, {} states in {:.0} ms ({} ground actions); costs over time: {}",
                found.steps.len(),
                found.cost,
                found.expanded,
                found.first_ms,
                found.ground_actions,
                history.join(" ")
            );
        }
        if let Ok(found) = result {
            validate(&t.domain, &t.problem, &t.goal, &found.steps)
                .unwrap_or_else(|e| panic!("{label}: invalid plan: {e}"));
            row.solved += 1;
            row.first_ms.push(found.first_ms);
            row.first_cost.push(found.history[0].1);
            row.cost.push(found.cost);
            row.peak_mb = row.peak_mb.max(found.kept_states.1 as f64 / 1e6);
        }
    }
    let show =
        |v: Option<f64>, unit: &str| v.map_or("—".to_string(), |x| format!("{x:.0}{unit}"));
    println!(
        "| {label} | {}/{} | {} | {} | {} | {:.0} MB | {:.1} s |",
        row.solved,
        row.total,
        show(median(&mut row.first_ms), " ms"),
        show(median(&mut row.first_cost), ""),
        show(median(&mut row.cost), ""),
        row.peak_mb,
        started.elapsed().as_secs_f64()
    );
}

/// Whether `label` starts with one of the `only=PREFIX` arguments (all rows if none).
fn selected(label: &str) -> bool {
    let only: Vec<String> = std::env::args()
        .filter_map(|a| a.strip_prefix("only=").map(str::to_string))
        .collect();
    only.is_empty() || only.iter().any(|p| label.starts_with(p.as_str()))
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let count: u64 = std::env::args()
        .find_map(|a| a.strip_prefix("seeds=").and_then(|n| n.parse().ok()))
        .unwrap_or(3);
    let seeds = || 1..=count;
    let budget: f64 = std::env::args()
        .find_map(|a| a.strip_prefix("budget=").and_then(|b| b.parse().ok()))
        .unwrap_or(5.0);
    println!(
        "budget {budget} s per problem, {count} seeds per size; costs are medians of the first plan and of the best within the budget; memory: kept states (estimate)"
    );
    println!(
        "| problems | solved | first plan (median) | first cost | cost after budget | peak memory | wall |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut published = vec![(10, 3, 1, 1), (25, 5, 2, 2), (50, 8, 2, 2)];
    if !quick {
        published.extend([
            (100, 15, 3, 3),
            (250, 25, 4, 4),
            (500, 35, 5, 5),
            (1000, 50, 6, 6),
        ]);
    }
    for (b, s, w, f) in published {
        // The biggest need more than the default budget for a first plan.
        let budget = match b {
            500 => budget.max(20.0),
            1000 => budget.max(60.0),
            _ => budget,
        };
        run(
            &format!("published {b}/{s}/{w}/{f} ({budget} s)"),
            seeds()
                .map(|seed| generators::published(b, s, w, f, seed))
                .collect(),
            budget,
        );
    }
    for n in [6, 10, 14] {
        run(
            &format!("blocksworld {n}"),
            seeds().map(|s| generators::blocksworld(n, s)).collect(),
            budget,
        );
    }
    for (c, p) in [(3, 6), (5, 12)] {
        run(
            &format!("logistics {c} cities, {p} packages"),
            seeds().map(|s| generators::logistics(c, p, s)).collect(),
            budget,
        );
    }
    for (c, a, p) in [(4, 2, 5), (6, 3, 10)] {
        run(
            &format!("zenotravel {c}/{a}/{p}"),
            seeds()
                .map(|s| generators::zenotravel(c, a, p, s))
                .collect(),
            budget,
        );
    }
    for (l, o) in [(5, 5), (8, 10)] {
        run(
            &format!("briefcase {l}/{o}"),
            seeds().map(|s| generators::briefcase(l, o, s)).collect(),
            budget,
        );
    }
}
