//! PDDL as other generators write it: types declared in any order, any linear metric,
//! and errors that speak PDDL — unknown objects, unsupported features by name.

use skillhost_planning::{Metric, Options, Unsolvable, plan, read_pddl};

mod generators;

/// Typed logistics as IPC-2000 writes it (`vehicle` and `place` are used as parents
/// before they are declared), from the generator.
fn logistics_domain() -> String {
    generators::logistics(1, 1, 1).0
}

const LOGISTICS_PROBLEM: &str = "(define (problem deliver) (:domain logistics)
  (:objects p1 - package t1 - truck c1 - city a1 - airport l1 l2 - location)
  (:init (in-city a1 c1) (in-city l1 c1) (in-city l2 c1) (at t1 a1) (at p1 l1))
  (:goal (at p1 l2)))";

#[test]
fn types_used_as_parents_before_they_are_declared_read_and_solve() {
    let t = read_pddl(
        ("logistics.pddl", &logistics_domain()),
        ("deliver.pddl", LOGISTICS_PROBLEM),
    )
    .unwrap();
    assert!(t.problem.types.is_a("truck", "physobj"));
    assert!(t.problem.types.is_a("airport", "place"));
    let found = plan(&t.domain, &t.problem, &t.goal, &Options::default()).unwrap();
    // drive to l1, load, drive to l2, unload.
    assert_eq!(found.steps.len(), 4, "{found:?}");
    // Two different parents for one type are an error that names both.
    let twice = logistics_domain().replace(
        "city place physobj - object",
        "city place physobj - object physobj - place",
    );
    let e = read_pddl(
        ("logistics.pddl", &twice),
        ("deliver.pddl", LOGISTICS_PROBLEM),
    )
    .unwrap_err();
    assert!(
        e.message
            .contains("`physobj` is declared under `object` and under `place`"),
        "{e}"
    );
}

/// A plane flies between cities burning fuel: direct from a to c (10 units), or via
/// the hub b (2 + 2).
const FLY: &str = "(define (domain fly) (:requirements :typing :numeric-fluents)
  (:types city)
  (:predicates (at ?c - city) (route ?a ?b - city))
  (:functions (distance ?a ?b - city) (fuel-used))
  (:action fly :parameters (?a ?b - city)
    :precondition (and (at ?a) (route ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (fuel-used) (distance ?a ?b)))))";

fn fly_problem(metric: &str) -> String {
    format!(
        "(define (problem trip) (:domain fly) (:objects a b c - city)
          (:init (at a) (route a c) (route a b) (route b c)
                 (= (distance a c) 10) (= (distance a b) 2) (= (distance b c) 2) (= (fuel-used) 0))
          (:goal (at c)) {metric})"
    )
}

#[test]
fn any_linear_metric_is_what_the_plan_minimises() {
    let solve = |metric: &str| {
        let p = fly_problem(metric);
        let t = read_pddl(("fly.pddl", FLY), ("trip.pddl", &p)).unwrap_or_else(|e| panic!("{e}"));
        let found = plan(&t.domain, &t.problem, &t.goal, &Options::default()).unwrap();
        (t.metric, found.steps.len(), found.cost)
    };
    // Fuel alone: via the hub, 4 units.
    let (metric, steps, cost) = solve("(:metric minimize (fuel-used))");
    assert_eq!(metric, Metric::Expression("minimize (fuel-used)".into()));
    assert_eq!((steps, cost), (2, 4.0));
    // The same as a maximisation of its negation.
    assert_eq!(solve("(:metric maximize (- 0 (fuel-used)))").1, 2);
    // Time weighs 10 per action: direct, 10 + 10 = 20 (the hub would be 20 + 4).
    let (_, steps, cost) = solve("(:metric minimize (+ (* 10 (total-time)) (fuel-used)))");
    assert_eq!((steps, cost), (1, 20.0));
    // No metric: the fewest actions.
    assert_eq!(solve("").1, 1);
}

#[test]
fn metrics_the_planner_cannot_minimise_are_refused_with_the_reason() {
    for (metric, want) in [
        (
            "(:metric minimize (* (fuel-used) (fuel-used)))",
            "multiplies two fluents",
        ),
        ("(:metric maximize (fuel-used))", "negative cost"),
        (
            "(:metric somehow (fuel-used))",
            "expected `(:metric minimize EXPRESSION)`",
        ),
    ] {
        let p = fly_problem(metric);
        let e = read_pddl(("fly.pddl", FLY), ("trip.pddl", &p)).unwrap_err();
        assert!(e.to_string().contains(want), "{metric}: {e}");
        assert!(e.file == "trip.pddl", "{e}");
    }
}

#[test]
fn unknown_objects_and_unsupported_features_are_named_in_pddl_terms() {
    let p = fly_problem("").replace("(:goal (at c))", "(:goal (at feeder-99))");
    let e = read_pddl(("fly.pddl", FLY), ("trip.pddl", &p)).unwrap_err();
    assert!(
        e.message
            .contains("unknown object `feeder-99` in the problem"),
        "{e}"
    );
    let durative = FLY.replace(
        "(:action fly",
        "(:durative-action hover :parameters () :duration (= ?duration 1) :condition (and) :effect (and))\n  (:action fly",
    );
    let e = read_pddl(("fly.pddl", &durative), ("trip.pddl", &fly_problem(""))).unwrap_err();
    assert!(
        e.message
            .contains("durative actions (`:durative-action`) are not supported"),
        "{e}"
    );
    for (req, what) in [
        (":durative-actions", "durative actions"),
        (":derived-predicates", "derived predicates"),
        (":timed-initial-literals", "timed initial literals"),
    ] {
        let d = FLY.replace(":numeric-fluents", &format!(":numeric-fluents {req}"));
        let e = read_pddl(("fly.pddl", &d), ("trip.pddl", &fly_problem(""))).unwrap_err();
        assert!(
            e.message
                .starts_with(&format!("{what} (`{req}`) are not supported")),
            "{e}"
        );
    }
}

/// One key, two doors: unsolvable, though the relaxation (which ignores that opening a
/// door uses the key up) thinks otherwise; twelve switches make the search wide.
const KEYS_DOMAIN: &str = "(define (domain keys) (:requirements :strips :negative-preconditions)
  (:predicates (have-key) (opened ?d) (on ?s) (door ?d) (switch ?s))
  (:action open :parameters (?d)
    :precondition (and (door ?d) (have-key) (not (opened ?d)))
    :effect (and (opened ?d) (not (have-key))))
  (:action flip-on :parameters (?s) :precondition (and (switch ?s) (not (on ?s))) :effect (on ?s))
  (:action flip-off :parameters (?s) :precondition (and (switch ?s) (on ?s)) :effect (not (on ?s))))";

#[test]
fn running_out_of_memory_is_reported_as_such_not_as_a_timeout_or_unsolvable() {
    let switches: Vec<String> = (1..=12).map(|i| format!("s{i}")).collect();
    let problem = format!(
        "(define (problem two-doors) (:domain keys) (:objects d1 d2 {})
           (:init (have-key) (door d1) (door d2) {})
           (:goal (and (opened d1) (opened d2))))",
        switches.join(" "),
        switches
            .iter()
            .map(|s| format!("(switch {s})"))
            .collect::<String>()
    );
    let t = read_pddl(("keys.pddl", KEYS_DOMAIN), ("two-doors.pddl", &problem)).unwrap();
    let opts = |max_states: usize, max_memory: usize| Options {
        max_states,
        max_memory,
        time_budget: std::time::Duration::from_secs(60),
        agenda_items: usize::MAX,
        ..Options::default()
    };
    let e = plan(&t.domain, &t.problem, &t.goal, &opts(2, 2 << 30)).unwrap_err();
    let text = e.to_string();
    assert!(
        text.starts_with("state limit of 2 states reached after"),
        "{text}"
    );
    assert!(text.contains("not a proof that there is none"), "{text}");
    let e = plan(&t.domain, &t.problem, &t.goal, &opts(1 << 20, 300)).unwrap_err();
    assert!(
        e.to_string().starts_with("memory budget of 0 MiB reached"),
        "{e}"
    );
    // With room, the search covers every state and proves there is no plan.
    let e = plan(&t.domain, &t.problem, &t.goal, &opts(1 << 20, 2 << 30)).unwrap_err();
    assert!(
        matches!(e, Unsolvable::Exhausted { expanded } if expanded >= 1 << 12),
        "{e}"
    );
}

#[test]
fn either_types_in_parameters_predicates_and_quantifiers() {
    let d = "(define (domain move) (:requirements :typing :universal-preconditions)
      (:types truck plane - vehicle parcel place)
      (:predicates (at ?x - (either vehicle parcel) ?p - place) (ready ?v - (either truck plane)))
      (:action go :parameters (?v - (either truck plane) ?from ?to - place)
        :precondition (and (at ?v ?from) (ready ?v))
        :effect (and (not (at ?v ?from)) (at ?v ?to)))
      (:action check :parameters ()
        :precondition (forall (?v - (either truck plane)) (not (ready ?v)))
        :effect (and)))";
    let p =
        "(define (problem p) (:domain move) (:objects t - truck a - plane x - parcel h g - place)
      (:init (at t h) (at a h) (ready a) (at x h))
      (:goal (and (at a g))))";
    let t = read_pddl(("move.pddl", d), ("p.pddl", p)).unwrap_or_else(|e| panic!("{e}"));
    let found = plan(&t.domain, &t.problem, &t.goal, &Options::default()).unwrap();
    assert_eq!(found.steps.len(), 1);
    assert_eq!(found.steps[0].args[0].1, "a");
    // The parcel is not a `(either truck plane)`: `go` cannot move it.
    let p2 = p.replace("(at a g)", "(at x g)");
    let t = read_pddl(("move.pddl", d), ("p.pddl", &p2)).unwrap();
    assert!(plan(&t.domain, &t.problem, &t.goal, &Options::default()).is_err());
    // An object of a union type is refused with the reason.
    let p3 = p.replace("x - parcel", "x - (either parcel truck)");
    let e = read_pddl(("move.pddl", d), ("p.pddl", &p3)).unwrap_err();
    assert!(
        e.message
            .contains("a type or object under several types is not supported"),
        "{e}"
    );
}

#[test]
fn each_better_plan_is_reported_as_it_is_found() {
    let (d, p) = generators::published(10, 3, 1, 1, 1);
    let t = read_pddl(("sort.pddl", &d), ("p.pddl", &p)).unwrap();
    let seen = std::sync::Arc::new(parking_lot::Mutex::new(Vec::new()));
    let log = seen.clone();
    let opts = Options {
        time_budget: std::time::Duration::from_secs(2),
        on_better: Some(skillhost_planning::OnBetter(std::sync::Arc::new(
            move |cost, ms| {
                log.lock().push((ms, cost));
            },
        ))),
        ..Options::default()
    };
    let found = plan(&t.domain, &t.problem, &t.goal, &opts).unwrap();
    let seen = seen.lock().clone();
    // The same plans the report lists, in the order they came, each cheaper.
    assert_eq!(seen, found.history);
    assert!(
        seen.len() >= 2,
        "an anytime search improves on its first plan: {seen:?}"
    );
    assert!(
        seen.windows(2).all(|w| w[1].1 < w[0].1 && w[1].0 >= w[0].0),
        "{seen:?}"
    );
    assert_eq!(seen.last().unwrap().1, found.cost);
}

#[test]
fn an_action_with_too_many_argument_combinations_is_refused_before_grounding() {
    // Eight parameters over twelve objects: 12⁸ ≈ 4.3·10⁸ calls to ground.
    let d = "(define (domain wide) (:requirements :typing) (:types thing)
      (:predicates (done))
      (:action wide :parameters (?a ?b ?c ?d ?e ?f ?g ?h - thing)
        :precondition (and) :effect (done)))";
    let objects: Vec<String> = (0..12).map(|i| format!("t{i}")).collect();
    let p = format!(
        "(define (problem p) (:domain wide) (:objects {} - thing) (:init) (:goal (done)))",
        objects.join(" ")
    );
    let t = read_pddl(("wide.pddl", d), ("p.pddl", &p)).unwrap_or_else(|e| panic!("{e}"));
    let started = std::time::Instant::now();
    let e = plan(&t.domain, &t.problem, &t.goal, &Options::default()).unwrap_err();
    assert!(
        matches!(&e, Unsolvable::TooManyGroundings { action, groundings, .. }
            if action == "wide" && *groundings == 12u128.pow(8)),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("over the planner's limit of 2000000"),
        "{e}"
    );
    assert!(started.elapsed() < std::time::Duration::from_secs(1));
    // Four of them are fine.
    let p = p.replace(&objects[4..].join(" "), "");
    let t = read_pddl(("wide.pddl", d), ("p.pddl", &p)).unwrap();
    assert_eq!(
        plan(&t.domain, &t.problem, &t.goal, &Options::default())
            .unwrap()
            .steps
            .len(),
        1
    );
}
