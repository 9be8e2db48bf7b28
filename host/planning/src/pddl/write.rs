//! Writing the domain and the problem as PDDL 2.1 (numeric fluents, conditional effects,
//! action costs via `total-cost`), for Metric-FF, ENHSP and other planners.

use super::effect_form;
use crate::domain::Domain;
use crate::goal::Goal;
use crate::problem::Problem;
use crate::types::Types;
use skillhost_domain::Vocabulary;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The requirements our descriptors use.
const REQUIREMENTS: &str = ":typing :equality :negative-preconditions :disjunctive-preconditions \
:universal-preconditions :existential-preconditions :conditional-effects :numeric-fluents";

/// The domain as a PDDL 2.1 `define (domain skillhost)`.
pub fn domain_pddl(domain: &Domain, types: &Types) -> String {
    let vocab = Vocabulary::default();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "; The skills loaded in a skillhost host, as a planning domain."
    );
    for e in &domain.excluded {
        let _ = writeln!(s, "; left out: {} ({})", e.skill, e.reason);
    }
    let _ = writeln!(s, "(define (domain skillhost)");
    let _ = writeln!(s, "  (:requirements {REQUIREMENTS})");
    // Types, grouped by parent, parents before their children (breadth first from
    // `object`): PDDL does not require the order, but some parsers do.
    let mut by_parent: BTreeMap<String, Vec<String>> = BTreeMap::new();
    if types.root() != "object" {
        by_parent.insert("object".into(), vec![types.root().to_string()]);
    }
    for k in types.all() {
        if let Some(p) = types.parent(k) {
            by_parent
                .entry(p.to_string())
                .or_default()
                .push(k.to_string());
        }
    }
    let mut order = vec!["object".to_string()];
    let mut i = 0;
    while i < order.len() {
        order.extend(by_parent.get(&order[i]).into_iter().flatten().cloned());
        i += 1;
    }
    let _ = writeln!(s, "  (:types");
    for p in &order {
        if let Some(ks) = by_parent.get(p) {
            let _ = writeln!(s, "    {} - {p}", ks.join(" "));
        }
    }
    let _ = writeln!(s, "  )");
    let sig = |params: &[String]| {
        params
            .iter()
            .enumerate()
            .map(|(i, t)| format!(" ?a{i} - {t}"))
            .collect::<String>()
    };
    let _ = writeln!(s, "  (:predicates");
    for (name, sg) in vocab.predicates() {
        let _ = writeln!(s, "    ({name}{})", sig(&sg.params));
    }
    let _ = writeln!(s, "  )");
    let _ = writeln!(s, "  (:functions");
    for (name, sg) in vocab.functions() {
        let _ = writeln!(s, "    ({name}{})", sig(&sg.params));
    }
    let _ = writeln!(s, "  )");
    for a in &domain.actions {
        let params: String = a
            .params
            .iter()
            .map(|(n, t)| format!("?{n} - {t}"))
            .collect::<Vec<_>>()
            .join(" ");
        let _ = writeln!(s, "  (:action {}", a.name);
        let _ = writeln!(s, "    :parameters ({params})");
        let _ = writeln!(s, "    :precondition {}", a.pre);
        let _ = writeln!(
            s,
            "    :effect {})",
            effect_form::action_effect(&a.effect, &a.cost)
        );
    }
    let _ = writeln!(s, ")");
    s
}

/// The problem (objects, initial state, goal, cost metric) as PDDL 2.1.
pub fn problem_pddl(problem: &Problem, goal: &Goal, name: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "(define (problem {name}) (:domain skillhost)");
    let mut by_kind: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for o in problem.objects.iter() {
        by_kind
            .entry(o.kind.as_str())
            .or_default()
            .push(o.id.as_str());
    }
    let _ = writeln!(s, "  (:objects");
    for (k, ids) in &by_kind {
        let _ = writeln!(s, "    {} - {k}", ids.join(" "));
    }
    let _ = writeln!(s, "  )");
    let _ = writeln!(s, "  (:init");
    for f in problem.describe(&problem.init) {
        if !f.contains("(total-cost)") {
            let _ = writeln!(s, "    {f}");
        }
    }
    let _ = writeln!(s, "    (= (total-cost) 0)");
    let _ = writeln!(s, "  )");
    let _ = writeln!(s, "  (:goal {})", goal.condition);
    let _ = writeln!(s, "  (:metric minimize (total-cost))");
    let _ = writeln!(s, ")");
    s
}
