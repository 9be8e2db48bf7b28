//! Writing PDDL: what `pddl export` writes is PDDL 2.1 that an independent parser (the
//! `pddl` crate) reads, for costs and effects the descriptor language nests freely, and
//! our own reader reads it back to the same plans.

use pddl::Parser as _;
use skillhost_domain::{Descriptor, Parameter, Vocabulary};
use skillhost_planning::{
    Domain, Goal, Options, Problem, domain_pddl, plan, problem_pddl, read_pddl,
};
use skillhost_world::{Entity, Kinds, WorldModel};

/// A skill whose cost sums two conditionals and whose effect nests `and`, `when` and
/// `forall` the way descriptors may and PDDL 2.1 may not.
fn nested_skill() -> Descriptor {
    Descriptor {
        name: "stow".into(),
        version: "1.0.0".into(),
        summary: "Put a held item at a location.".into(),
        parameters: vec![
            Parameter::new("object", "item", "what"),
            Parameter::new("to", "location", "where"),
        ],
        preconditions: "(and (holding ?object) (robot-at ?to))".into(),
        effects: "(and (and (at ?object ?to) (hand-empty))
                       (not (holding ?object))
                       (when (on-robot ?to)
                         (and (increase (load ?to) 1)
                              (forall (?l - location)
                                (when (robot-at ?l) (and (calibrated ?l)))))))"
            .into(),
        cost: "(+ (if (on-robot ?to) 1 2) (* 2 (if (empty ?object) 0 3)))".into(),
        capabilities: vec![],
    }
}

fn world() -> WorldModel {
    let mut w = WorldModel::default();
    for (id, kind) in [("BOX-1", "box"), ("RACK", "rack"), ("SHELF", "shelf")] {
        w.insert(Entity::new(id, kind)).unwrap();
    }
    w
}

#[test]
fn nested_costs_and_effects_are_written_as_pddl_2_1_that_another_parser_reads() {
    let skill = nested_skill()
        .validate(&Vocabulary::default(), &Kinds::default())
        .unwrap();
    let domain = Domain::from_skills([&skill]);
    let problem = Problem::from_world(&world()).unwrap();
    let goal = Goal::parse("(and (at BOX-1 SHELF) (hand-empty))", &problem).unwrap();
    let d = domain_pddl(&domain, &problem.types);
    let p = problem_pddl(&problem, &goal, "nested");

    // The cost's four cases, each a guarded increase; no `if` and no nested `and` left.
    for want in [
        "(when (and (on-robot ?to) (empty ?object)) (increase (total-cost) (+ 1 (* 2 0))))",
        "(when (and (not (on-robot ?to)) (not (empty ?object))) (increase (total-cost) (+ 2 (* 2 3))))",
        "(when (on-robot ?to) (increase (load ?to) 1))",
        "(forall (?l - location) (and (when (and (on-robot ?to) (robot-at ?l)) (calibrated ?l))))",
    ] {
        assert!(d.contains(want), "{want:?} not in\n{d}");
    }
    assert!(!d.contains("(if "), "{d}");
    assert!(!d.contains(":effect (and (and"), "{d}");

    pddl::Domain::from_str(&d).unwrap_or_else(|e| panic!("the pddl crate refuses\n{d}\n{e:?}"));
    pddl::Problem::from_str(&p).unwrap_or_else(|e| panic!("the pddl crate refuses\n{p}\n{e:?}"));

    // Our own reader reads it back, and the plan costs what the descriptor's cost says:
    // one `stow` to the shelf (not on the robot) of a full box: 2 + 2·3 = 8; to the
    // rack (on the robot) of an empty box: 1 + 2·0 = 1.
    for (init, goal, cost) in [
        ("(robot-at SHELF)", "(at BOX-1 SHELF)", 8.0),
        (
            "(robot-at RACK) (on-robot RACK) (empty BOX-1)",
            "(at BOX-1 RACK)",
            1.0,
        ),
    ] {
        let p = format!(
            "(define (problem one) (:domain skillhost)
               (:objects BOX-1 - box RACK - rack SHELF - shelf)
               (:init (holding BOX-1) {init} (= (total-cost) 0))
               (:goal {goal}) (:metric minimize (total-cost)))"
        );
        pddl::Problem::from_str(&p).unwrap_or_else(|e| panic!("{p}\n{e:?}"));
        let task = read_pddl(("domain.pddl", &d), ("problem.pddl", &p)).unwrap();
        let found = plan(&task.domain, &task.problem, &task.goal, &Options::default())
            .unwrap_or_else(|e| panic!("{p}\n{e}"));
        assert_eq!(found.steps.len(), 1, "{p}");
        assert_eq!(found.cost, cost, "{p}");
    }
}
