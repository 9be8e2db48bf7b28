//! Classic benchmark shapes from generators that share no code with the world model
//! (tests/generators): every problem is read, solved, and its plan validated against
//! the PDDL semantics by replaying it — blocksworld, typed logistics, a numeric
//! zenotravel-like domain with a weighted metric, briefcase with conditional effects,
//! and the published logistics domain as a PDDL file.

mod generators;

use generators::Generated;
use skillhost_planning::{Options, plan, read_pddl, validate};
use std::time::Duration;

/// Solves and validates; returns (steps, cost).
fn solve(name: &str, (d, p): Generated) -> (usize, f64) {
    let t = read_pddl(
        (&format!("{name}-domain.pddl"), &d),
        (&format!("{name}.pddl"), &p),
    )
    .unwrap_or_else(|e| panic!("{name}: {e}\n{d}\n{p}"));
    let opts = Options {
        time_budget: Duration::from_secs(5),
        first_only: true,
        ..Options::default()
    };
    let found =
        plan(&t.domain, &t.problem, &t.goal, &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
    let cost = validate(&t.domain, &t.problem, &t.goal, &found.steps)
        .unwrap_or_else(|e| panic!("{name}: the plan does not validate: {e}"));
    assert!(
        (cost - found.cost).abs() < 1e-6,
        "{name}: planner says {}, replay {cost}",
        found.cost
    );
    (found.steps.len(), cost)
}

#[test]
fn blocksworld_problems_solve_with_valid_plans() {
    for (blocks, seed) in [(4, 1), (6, 2), (8, 3)] {
        let (steps, _) = solve(
            &format!("bw-{blocks}-{seed}"),
            generators::blocksworld(blocks, seed),
        );
        assert!(steps % 2 == 0, "pick/put pairs: {steps}");
    }
}

#[test]
fn typed_logistics_problems_solve_with_valid_plans() {
    for (cities, packages, seed) in [(2, 2, 1), (3, 4, 2), (3, 6, 3)] {
        solve(
            &format!("log-{cities}-{packages}-{seed}"),
            generators::logistics(cities, packages, seed),
        );
    }
}

#[test]
fn numeric_zenotravel_problems_solve_with_valid_plans_under_their_metric() {
    for (cities, planes, people, seed) in [(3, 1, 2, 1), (3, 2, 4, 2), (4, 2, 5, 3)] {
        let (steps, cost) = solve(
            &format!("zeno-{cities}-{planes}-{people}-{seed}"),
            generators::zenotravel(cities, planes, people, seed),
        );
        // 4 per action plus the fuel burnt: more than 4 per action unless nothing flew.
        assert!(cost >= 4.0 * steps as f64, "{steps} steps, cost {cost}");
    }
}

#[test]
fn briefcase_problems_with_conditional_effects_solve_with_valid_plans() {
    for (places, objects, seed) in [(3, 2, 1), (4, 4, 2), (5, 5, 3)] {
        solve(
            &format!("bc-{places}-{objects}-{seed}"),
            generators::briefcase(places, objects, seed),
        );
    }
}

#[test]
fn the_published_logistics_domain_as_a_file_solves_with_valid_plans() {
    for (boxes, shelves, ws, feeders, seed) in [(4, 2, 1, 1, 1), (10, 3, 1, 1, 2), (25, 5, 2, 2, 3)]
    {
        solve(
            &format!("sort-{boxes}-{seed}"),
            generators::published(boxes, shelves, ws, feeders, seed),
        );
    }
}

#[test]
fn the_published_domain_at_100_boxes_gets_a_first_plan_from_the_goal_agenda() {
    // Seed 3 is the 100-box problem the best-first search alone never solved within 5 s
    // (release build); the agenda's climbs solve it in well under a second there.
    let (steps, _) = solve("sort-100-3", generators::published(100, 15, 3, 3, 3));
    assert!(steps > 100, "{steps} steps for 100 boxes");
}

#[test]
fn an_anytime_run_on_the_published_domain_reports_cheaper_valid_plans_as_it_goes() {
    let (d, p) = generators::published(25, 5, 2, 2, 1);
    let t = read_pddl(("domain.pddl", &d), ("problem.pddl", &p)).unwrap();
    let costs = std::sync::Arc::new(parking_lot::Mutex::new(Vec::new()));
    let seen = costs.clone();
    let opts = Options {
        time_budget: Duration::from_secs(6),
        on_better: Some(skillhost_planning::OnBetter(std::sync::Arc::new(
            move |cost, _ms| seen.lock().push(cost),
        ))),
        ..Options::default()
    };
    let found = plan(&t.domain, &t.problem, &t.goal, &opts).expect("a plan");
    let costs = costs.lock().clone();
    assert!(costs.len() >= 2, "one plan only: {costs:?}");
    assert!(costs.windows(2).all(|w| w[1] < w[0]), "{costs:?}");
    assert_eq!(found.cost, *costs.last().unwrap());
    let replayed = validate(&t.domain, &t.problem, &t.goal, &found.steps).expect("valid");
    assert!((replayed - found.cost).abs() < 1e-6);
}

#[test]
fn the_published_domain_at_1000_boxes_gets_a_first_plan() {
    // 136,000 ground actions: the estimates walk back from the stage's few goals
    // instead of building the whole relaxed graph (a first plan in about 6 s in a
    // release build; the budget leaves room for a loaded test machine).
    let (d, p) = generators::published(1000, 50, 6, 6, 1);
    let t = read_pddl(("domain.pddl", &d), ("problem.pddl", &p)).unwrap();
    let opts = Options {
        time_budget: Duration::from_secs(90),
        first_only: true,
        ..Options::default()
    };
    let found = plan(&t.domain, &t.problem, &t.goal, &opts).expect("a plan for 1000 boxes");
    let cost = validate(&t.domain, &t.problem, &t.goal, &found.steps).expect("valid");
    assert!((cost - found.cost).abs() < 1e-6);
    assert!(found.steps.len() > 1000, "{} steps", found.steps.len());
}

#[test]
fn greedy_passes_after_the_agenda_find_plans_that_carry_several_boxes_per_drive() {
    // The agenda moves the boxes one after the other (cost 1678 here); the greedy
    // passes towards the whole goal that follow, bounded by it, find plans that use
    // the rack (930 within a quarter of a second in a release build).
    let (d, p) = generators::published(100, 15, 3, 3, 1);
    let t = read_pddl(("domain.pddl", &d), ("problem.pddl", &p)).unwrap();
    let opts = Options {
        time_budget: Duration::from_secs(8),
        ..Options::default()
    };
    let found = plan(&t.domain, &t.problem, &t.goal, &opts).expect("a plan");
    let first = found.history[0].1;
    assert!(
        found.cost <= 0.7 * first,
        "best {} of first {first}: {:?}",
        found.cost,
        found.history
    );
    let cost = validate(&t.domain, &t.problem, &t.goal, &found.steps).expect("valid");
    assert!((cost - found.cost).abs() < 1e-6);
    let rack_places = found
        .steps
        .iter()
        .filter(|s| s.skill == "place" && s.args.iter().any(|(_, o)| o == "rack1"))
        .count();
    assert!(rack_places > 5, "{rack_places} boxes put on the rack");
}
