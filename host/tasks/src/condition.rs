//! The conditions of `if` and `repeat-until`: loop variables bound to their entities,
//! read in the world model as it is when the step is reached; and which predicates a
//! condition reads and a skill's effects change (for the termination check).

use crate::file::TaskCondition;
use skillhost_domain::{Atom, Condition, Effect, NumExpr, Term};
use skillhost_planning::{Goal, Problem};
use skillhost_world::View;
use std::collections::BTreeSet;

/// Loop variables bound so far, outermost first: (name, entity id).
pub(crate) type Env = Vec<(String, String)>;

/// Whether `c` holds in `world` with the loop variables of `env`: `Ok(None)` when it
/// holds, `Ok(Some(why))` when it does not, `Err` when it cannot be read (an entity it
/// names is no longer in the model).
pub(crate) fn evaluate(
    c: &TaskCondition,
    env: &Env,
    world: &dyn View,
) -> Result<Option<String>, String> {
    let problem = Problem::from_world(world).map_err(|e| e.to_string())?;
    let bound = substitute(&c.condition, env);
    let goal = Goal::check(bound, &c.source, &problem).map_err(|e| e.to_string())?;
    Ok(if goal.holds(&problem) {
        None
    } else {
        Some(goal.why_not(&problem))
    })
}

/// `c` with every free occurrence of a loop variable replaced by its entity.
pub(crate) fn substitute(c: &Condition, env: &Env) -> Condition {
    let term = |t: &Term| match t {
        Term::Var(v) => env
            .iter()
            .rev()
            .find(|(n, _)| n == v)
            .map_or_else(|| t.clone(), |(_, id)| Term::Const(id.clone())),
        Term::Const(_) => t.clone(),
    };
    let atom = |a: &Atom| Atom {
        name: a.name.clone(),
        args: a.args.iter().map(term).collect(),
        offset: a.offset,
    };
    // A quantifier's variables hide loop variables of the same name inside it.
    let inner = |vars: &[skillhost_domain::TypedVar]| -> Env {
        env.iter()
            .filter(|(n, _)| !vars.iter().any(|v| &v.name == n))
            .cloned()
            .collect()
    };
    match c {
        Condition::And(cs) => Condition::And(cs.iter().map(|c| substitute(c, env)).collect()),
        Condition::Or(cs) => Condition::Or(cs.iter().map(|c| substitute(c, env)).collect()),
        Condition::Not(c) => Condition::Not(Box::new(substitute(c, env))),
        Condition::Imply(a, b) => {
            Condition::Imply(Box::new(substitute(a, env)), Box::new(substitute(b, env)))
        }
        Condition::Atom(a) => Condition::Atom(atom(a)),
        Condition::Same(a, b) => Condition::Same(term(a), term(b)),
        Condition::Compare(op, a, b) => Condition::Compare(*op, num(a, env), num(b, env)),
        Condition::Forall(vars, c) => {
            Condition::Forall(vars.clone(), Box::new(substitute(c, &inner(vars))))
        }
        Condition::Exists(vars, c) => {
            Condition::Exists(vars.clone(), Box::new(substitute(c, &inner(vars))))
        }
    }
}

fn num(n: &NumExpr, env: &Env) -> NumExpr {
    match n {
        NumExpr::Number(_) | NumExpr::Var(..) => n.clone(),
        NumExpr::Fluent(a) => match substitute(&Condition::Atom(a.clone()), env) {
            Condition::Atom(a) => NumExpr::Fluent(a),
            _ => unreachable!("an atom stays an atom"),
        },
        NumExpr::Op(op, a, b) => NumExpr::Op(*op, Box::new(num(a, env)), Box::new(num(b, env))),
        NumExpr::If(c, a, b) => NumExpr::If(
            Box::new(substitute(c, env)),
            Box::new(num(a, env)),
            Box::new(num(b, env)),
        ),
    }
}

/// The predicates and functions a condition reads.
pub(crate) fn condition_symbols(c: &Condition, out: &mut BTreeSet<String>) {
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

/// The predicates and functions an effect changes.
pub(crate) fn effect_symbols(e: &Effect, out: &mut BTreeSet<String>) {
    match e {
        Effect::And(es) => es.iter().for_each(|e| effect_symbols(e, out)),
        Effect::Add(a) | Effect::Delete(a) | Effect::Update(_, a, _) => {
            out.insert(a.name.clone());
        }
        Effect::When(_, e) | Effect::Forall(_, e) => effect_symbols(e, out),
    }
}
