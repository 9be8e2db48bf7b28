//! Nesting depth: no PDDL file or goal text can exhaust the stack; too deep is a clear
//! error naming the file and place, and many cost terms do not nest.

use skillhost_domain::MAX_DEPTH;
use skillhost_planning::{Goal, Options, plan, read_pddl};

const DEEP: usize = 100_000;

fn domain(precondition: &str, effect: &str) -> String {
    format!(
        "(define (domain d) (:requirements :strips :negative-preconditions :action-costs)
           (:predicates (p) (q)) (:functions (total-cost))
           (:action a :parameters () :precondition {precondition} :effect {effect}))"
    )
}

fn problem(goal: &str) -> String {
    format!(
        "(define (problem pr) (:domain d) (:init (= (total-cost) 0)) (:goal {goal})
           (:metric minimize (total-cost)))"
    )
}

fn nested(open: &str, depth: usize, inner: &str) -> String {
    open.repeat(depth) + inner + &")".repeat(depth)
}

fn limit() -> String {
    format!("nesting deeper than {MAX_DEPTH} levels")
}

#[test]
fn a_deep_domain_is_an_error_with_file_and_place() {
    let d = domain(&nested("(not ", DEEP, "(p)"), "(q)");
    let e = read_pddl(("d.pddl", &d), ("p.pddl", &problem("(q)"))).unwrap_err();
    assert!(e.to_string().starts_with("d.pddl:"), "{e}");
    assert!(e.message.contains(&limit()), "{e}");
    let d = domain("(p)", &nested("(and ", DEEP, ""));
    let e = read_pddl(("d.pddl", &d), ("p.pddl", &problem("(q)"))).unwrap_err();
    assert!(e.message.contains(&limit()), "{e}");
}

#[test]
fn a_deep_problem_is_an_error_with_file_and_place() {
    let p = problem(&nested("(and ", DEEP, "(q)"));
    let e = read_pddl(("d.pddl", &domain("(p)", "(q)")), ("p.pddl", &p)).unwrap_err();
    assert!(e.to_string().starts_with("p.pddl:"), "{e}");
    assert!(e.message.contains(&limit()), "{e}");
}

#[test]
fn a_deep_goal_is_an_error() {
    let t = read_pddl(
        ("d.pddl", &domain("(not (q))", "(q)")),
        ("p.pddl", &problem("(q)")),
    )
    .unwrap();
    for text in [
        nested("(and ", DEEP, ""),
        nested("(not ", DEEP, "(q)"),
        nested("(or ", DEEP, "(q)"),
    ] {
        let e = Goal::parse(&text, &t.problem).unwrap_err().to_string();
        assert!(e.contains(&limit()), "{e}");
    }
    // Just under the limit: parses and plans.
    let text = "(and ".repeat(MAX_DEPTH - 1) + "(q)" + &")".repeat(MAX_DEPTH - 1);
    let g = Goal::parse(&text, &t.problem).unwrap();
    let p = plan(&t.domain, &t.problem, &g, &Options::default()).expect("a plan");
    assert_eq!(p.steps.len(), 1);
}

#[test]
fn many_cost_increases_in_one_action_do_not_nest() {
    let costs = "(increase (total-cost) 1) ".repeat(DEEP);
    let d = domain("(not (q))", &format!("(and (q) {costs})"));
    let t = read_pddl(("d.pddl", &d), ("p.pddl", &problem("(q)"))).unwrap();
    let p = plan(&t.domain, &t.problem, &t.goal, &Options::default()).expect("a plan");
    assert_eq!(p.cost, DEEP as f64);
}
