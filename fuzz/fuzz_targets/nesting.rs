//! Deep nesting: goals, conditions, effects, costs and PDDL built from a few bytes as
//! forms nested up to 200 000 deep. Nothing may crash (stack overflow); beyond
//! `MAX_DEPTH` lists every entry point says "nesting deeper than ...".
#![no_main]
use skillhost_domain::{MAX_DEPTH, parse_condition, parse_effect, parse_num_expr};
use skillhost_planning::{Goal, Problem, read_pddl};
use std::sync::OnceLock;

fn problem() -> &'static Problem {
    static P: OnceLock<Problem> = OnceLock::new();
    P.get_or_init(|| {
        let s = skillhost_sim::Scenario::shipped("logistics").unwrap();
        let profile = skillhost_sim::Profile::shipped("little-helper").unwrap();
        Problem::from_world(&s.world_model(&profile)).unwrap()
    })
}

/// Openers a byte picks; each adds one list level (some two).
const OPEN: [&str; 12] = [
    "(and ",
    "(or ",
    "(not ",
    "(imply (hand-empty) ",
    "(forall (?b - box) ",
    "(exists (?b - box) ",
    "(when (hand-empty) ",
    "(+ 1 ",
    "(- ",
    "(if (hand-empty) 1 ",
    "(",
    "(and (hand-empty) ",
];
/// Innermost forms.
const INNER: [&str; 4] = ["(hand-empty)", "1", "", "(empty BOX-1)"];

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let [a, b, c, pattern @ ..] = data else {
        return;
    };
    // Depth: up to 200 000; the pattern of openers repeats.
    let depth = (u32::from(*a) << 10 | u32::from(*b) << 2) as usize % 200_001;
    let inner = INNER[usize::from(*c) % INNER.len()];
    let pattern: Vec<&str> = if pattern.is_empty() {
        vec![OPEN[0]]
    } else {
        pattern
            .iter()
            .take(16)
            .map(|p| OPEN[usize::from(*p) % OPEN.len()])
            .collect()
    };
    let mut text = String::new();
    for i in 0..depth {
        text.push_str(pattern[i % pattern.len()]);
    }
    text.push_str(inner);
    text.push_str(&")".repeat(depth));
    let too_deep = |r: Result<(), String>| {
        if depth > MAX_DEPTH {
            let e = r.expect_err("deeper than the limit must be refused");
            assert!(e.contains("nesting deeper than"), "{e}");
        }
    };
    too_deep(
        parse_condition(&text)
            .map(|_| ())
            .map_err(|e| e.to_string()),
    );
    too_deep(parse_effect(&text).map(|_| ()).map_err(|e| e.to_string()));
    too_deep(parse_num_expr(&text).map(|_| ()).map_err(|e| e.to_string()));
    too_deep(
        Goal::parse(&text, problem())
            .map(|_| ())
            .map_err(|e| e.to_string()),
    );
    let domain = format!(
        "(define (domain d) (:requirements :adl) (:predicates (hand-empty))
           (:action a :parameters () :precondition {text} :effect (hand-empty)))"
    );
    let prob = format!("(define (problem p) (:domain d) (:goal {text}))");
    let _ = read_pddl(("d", &domain), ("p", &prob));
});
