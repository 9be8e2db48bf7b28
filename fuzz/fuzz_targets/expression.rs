//! The descriptor language: goals (`--goal`, `POST /goals`), preconditions, effects,
//! costs — parsed, and a goal parsed against the logistics problem.
#![no_main]
use skillhost_planning::{Goal, Problem};
use std::sync::OnceLock;

fn problem() -> &'static Problem {
    static P: OnceLock<Problem> = OnceLock::new();
    P.get_or_init(|| {
        let s = skillhost_sim::Scenario::shipped("logistics").unwrap();
        let profile = skillhost_sim::Profile::shipped("little-helper").unwrap();
        Problem::from_world(&s.world_model(&profile)).unwrap()
    })
}

libfuzzer_sys::fuzz_target!(|text: &str| {
    if let Ok(c) = skillhost_domain::parse_condition(text) {
        // Printing and re-parsing gives the same expression.
        let again = skillhost_domain::parse_condition(&c.to_string()).expect("printed form parses");
        assert_eq!(again.to_string(), c.to_string());
    }
    let _ = skillhost_domain::parse_effect(text);
    let _ = skillhost_domain::parse_num_expr(text);
    let _ = Goal::parse(text, problem());
});
