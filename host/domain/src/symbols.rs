//! Which predicates and functions a formula reads or changes (for checks such as "can
//! this loop end" and "is this predicate used where it may be").

use crate::ast::{Condition, Effect, NumExpr};
use std::collections::BTreeSet;

impl Condition {
    /// Adds the predicates and functions this condition reads to `out`.
    pub fn symbols(&self, out: &mut BTreeSet<String>) {
        condition_symbols(self, out)
    }
}

impl Effect {
    /// Adds the predicates and functions this effect changes to `out`.
    pub fn symbols(&self, out: &mut BTreeSet<String>) {
        effect_symbols(self, out)
    }
}

fn condition_symbols(c: &Condition, out: &mut BTreeSet<String>) {
    match c {
        Condition::And(cs) | Condition::Or(cs) => {
            cs.iter().for_each(|c| condition_symbols(c, out));
        }
        Condition::Not(c) | Condition::Forall(_, c) | Condition::Exists(_, c) => {
            condition_symbols(c, out);
        }
        Condition::Imply(a, b) => {
            condition_symbols(a, out);
            condition_symbols(b, out);
        }
        Condition::Atom(a) => {
            out.insert(a.name.clone());
        }
        Condition::Same(..) => {}
        Condition::Compare(_, a, b) => {
            num_symbols(a, out);
            num_symbols(b, out);
        }
    }
}

fn num_symbols(n: &NumExpr, out: &mut BTreeSet<String>) {
    match n {
        NumExpr::Number(_) | NumExpr::Var(..) => {}
        NumExpr::Fluent(a) => {
            out.insert(a.name.clone());
        }
        NumExpr::Op(_, a, b) => {
            num_symbols(a, out);
            num_symbols(b, out);
        }
        NumExpr::If(c, a, b) => {
            condition_symbols(c, out);
            num_symbols(a, out);
            num_symbols(b, out);
        }
    }
}

fn effect_symbols(e: &Effect, out: &mut BTreeSet<String>) {
    match e {
        Effect::And(es) => es.iter().for_each(|e| effect_symbols(e, out)),
        Effect::Add(a) | Effect::Delete(a) | Effect::Update(_, a, _) => {
            out.insert(a.name.clone());
        }
        Effect::When(_, e) | Effect::Forall(_, e) => effect_symbols(e, out),
    }
}
