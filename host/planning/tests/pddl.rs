//! Reading PDDL: the example domains solve to their known optima, external plans
//! validate (or say which step fails and why), and bad files say where.

use skillhost_planning::{Metric, Options, plan, read_pddl, read_plan, validate};
use std::path::PathBuf;

fn example(name: &str, file: &str) -> (String, String) {
    let path: PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "../../examples/pddl",
        name,
        file,
    ]
    .iter()
    .collect();
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (format!("{name}/{file}"), text)
}

fn read(name: &str) -> skillhost_planning::PddlTask {
    let (dn, d) = example(name, "domain.pddl");
    let (pn, p) = example(name, "problem.pddl");
    read_pddl((&dn, &d), (&pn, &p)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn gripper_solves_to_its_optimum_and_the_plan_validates() {
    let t = read("gripper");
    assert_eq!(
        (t.domain_name.as_str(), t.problem_name.as_str()),
        ("gripper-costs", "four-balls")
    );
    assert_eq!(t.metric, Metric::TotalCost);
    let p = plan(&t.domain, &t.problem, &t.goal, &Options::default()).expect("a plan");
    assert!(p.optimal, "proven optimal");
    assert_eq!((p.steps.len(), p.cost), (11, 17.0));
    assert_eq!(validate(&t.domain, &t.problem, &t.goal, &p.steps), Ok(17.0));
}

#[test]
fn numeric_fluents_conditional_effects_quantifiers_and_constants() {
    let t = read("refuel");
    let p = plan(&t.domain, &t.problem, &t.goal, &Options::default()).expect("a plan");
    assert!(p.optimal);
    // Refuel first, serve c, back, refuel, then a and b: 9 actions, cost 12.
    assert_eq!((p.steps.len(), p.cost), (9, 12.0), "{:?}", p.steps);
    assert_eq!(p.steps[0].to_string(), "(refuel)");
    assert_eq!(validate(&t.domain, &t.problem, &t.goal, &p.steps), Ok(12.0));
}

#[test]
fn an_external_plan_in_upper_case_validates_with_its_cost() {
    let t = read("gripper");
    let (_, text) = example("gripper", "plan.txt");
    let steps = read_plan(&text, &t.domain, &t.problem).expect("readable");
    assert_eq!(steps.len(), 11);
    assert_eq!(steps[0].to_string(), "(pick ball1 rooma left)");
    assert_eq!(validate(&t.domain, &t.problem, &t.goal, &steps), Ok(17.0));
    // Drop the second move: step 9 then drops in the wrong room.
    let broken: Vec<_> = steps
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 8)
        .map(|(_, s)| s.clone())
        .collect();
    let e = validate(&t.domain, &t.problem, &t.goal, &broken).unwrap_err();
    assert_eq!(
        e,
        "step 9 (drop ball3 roomb left): preconditions do not hold: (at-robby roomb) is false"
    );
    // A plan that applies but stops short.
    let e = validate(&t.domain, &t.problem, &t.goal, &steps[..5]).unwrap_err();
    assert!(e.contains("goal does not hold"), "{e}");
}

#[test]
fn plan_files_with_unknown_actions_objects_or_arity_say_which_line() {
    let t = read("gripper");
    for (text, want) in [
        (
            "(pick ball1 rooma left)\n(fly rooma)",
            "line 2: no action `fly` in the domain",
        ),
        ("(pick ball9 rooma left)", "line 1: no object `ball9`"),
        (
            "; comment\n\n(move rooma)",
            "line 3: `move` takes 2 argument(s), found 1",
        ),
        (
            "move rooma roomb",
            "line 1: expected `(action arg ...)`, found `move rooma roomb`",
        ),
        // Found by the `pddl` fuzz target: a `)` before the `(` panicked.
        (
            "1: ) (move",
            "line 1: expected `(action arg ...)`, found `1: ) (move`",
        ),
    ] {
        let e = read_plan(text, &t.domain, &t.problem).unwrap_err();
        assert_eq!(e.to_string(), want);
    }
}

#[test]
fn malformed_or_unsupported_pddl_says_file_line_and_what() {
    let (dn, d) = example("gripper", "domain.pddl");
    let (pn, p) = example("gripper", "problem.pddl");
    let cases: [(&str, String, &str); 7] = [
        (
            "domain",
            d.replace(":action-costs", ":durative-actions"),
            "domain.pddl:3:68: durative actions (`:durative-actions`) are not supported",
        ),
        (
            "domain",
            d.replace(
                "(at ?b ?r) (at-robby ?r) (free ?g))",
                "(at ?b ?r) (at-robby ?r) (fre ?g))",
            ),
            "action `pick`: precondition: unknown predicate `fre`",
        ),
        (
            "domain",
            d.replace("(carry ?b ?g) (at-robby ?r))", "(carry ?b) (at-robby ?r))"),
            "`carry` takes 2 argument(s)",
        ),
        (
            "domain",
            d.replace("(free ?g - gripper)", "(free ?g - hand)"),
            "domain.pddl:8:5: `free`: unknown type `hand`",
        ),
        (
            "problem",
            p.replace("(at ball4 rooma)", "(at ball5 rooma)"),
            "unknown object `ball5`",
        ),
        (
            "problem",
            p.replace("(:domain gripper-costs)", "(:domain other)"),
            "not for domain `gripper-costs`",
        ),
        (
            "problem",
            p.replace("(at ball4 roomb)))", "(at ball4 roomb))"),
            "unclosed `(`",
        ),
    ];
    for (which, text, want) in cases {
        let r = if which == "domain" {
            read_pddl((&dn, &text), (&pn, &p))
        } else {
            read_pddl((&dn, &d), (&pn, &text))
        };
        let e = r.expect_err(want).to_string();
        assert!(e.contains(want), "{e} does not contain {want}");
        let file = if which == "domain" { &dn } else { &pn };
        assert!(e.starts_with(file.as_str()), "{e} names the file");
    }
}

#[test]
fn without_a_metric_the_cost_is_the_plan_length_and_unsolvable_is_reported() {
    let (dn, d) = example("gripper", "domain.pddl");
    let (pn, p) = example("gripper", "problem.pddl");
    let no_metric = p.replace("(:metric minimize (total-cost))", "");
    let t = read_pddl((&dn, &d), (&pn, &no_metric)).expect("readable");
    assert_eq!(t.metric, Metric::PlanLength);
    let found = plan(&t.domain, &t.problem, &t.goal, &Options::default()).expect("a plan");
    assert_eq!(found.cost, found.steps.len() as f64);
    // No gripper: nothing can be carried.
    let no_grippers = p
        .replace("left right - gripper", "")
        .replace("(free left) (free right)", "");
    let t = read_pddl((&dn, &d), (&pn, &no_grippers)).expect("readable");
    let e = plan(&t.domain, &t.problem, &t.goal, &Options::default()).unwrap_err();
    assert!(e.to_string().contains("cannot be reached"), "{e}");
}
