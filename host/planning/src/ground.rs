//! Grounding: each action instantiated with objects, its precondition and cost compiled
//! to ground facts, and what no action can change (static facts and fluents) evaluated
//! away. A top-level disjunction in a precondition (e.g. `exists ?l` of pick-up) splits
//! the instance into one variant per branch, so that every variant's facts can be indexed.
//! Effects stay in the descriptor language and are evaluated when an action is applied
//! (grounding `forall` effects would cost locations × instances).

use crate::domain::Domain;
use crate::eval::{Env, Eval, compare};
use crate::problem::Problem;
use crate::state::{Key, State};
use skillhost_domain::{CmpOp, Condition, Effect, NumExpr, NumOp, UpdateOp};

/// A ground condition.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum GCond {
    True,
    False,
    Fact(Key),
    Not(Box<GCond>),
    And(Vec<GCond>),
    Or(Vec<GCond>),
    Cmp(CmpOp, GNum, GNum),
}

/// A ground numeric expression.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum GNum {
    Const(f64),
    Fluent(Key),
    Op(NumOp, Box<GNum>, Box<GNum>),
    If(Box<GCond>, Box<GNum>, Box<GNum>),
}

fn and(parts: Vec<GCond>) -> GCond {
    let mut out = Vec::new();
    for p in parts {
        match p {
            GCond::True => {}
            GCond::False => return GCond::False,
            GCond::And(inner) => out.extend(inner),
            other => out.push(other),
        }
    }
    match out.len() {
        0 => GCond::True,
        1 => out.pop().expect("one part"),
        _ => GCond::And(out),
    }
}

fn or(parts: Vec<GCond>) -> GCond {
    let mut out = Vec::new();
    for p in parts {
        match p {
            GCond::False => {}
            GCond::True => return GCond::True,
            GCond::Or(inner) => out.extend(inner),
            other => out.push(other),
        }
    }
    match out.len() {
        0 => GCond::False,
        1 => out.pop().expect("one part"),
        _ => GCond::Or(out),
    }
}

fn not(c: GCond) -> GCond {
    match c {
        GCond::True => GCond::False,
        GCond::False => GCond::True,
        GCond::Not(inner) => *inner,
        other => GCond::Not(Box::new(other)),
    }
}

fn truth(b: bool) -> GCond {
    if b { GCond::True } else { GCond::False }
}

impl GCond {
    /// Whether it holds in `s`.
    pub(crate) fn holds(&self, s: &State) -> bool {
        match self {
            GCond::True => true,
            GCond::False => false,
            GCond::Fact(k) => s.holds(*k),
            GCond::Not(c) => !c.holds(s),
            GCond::And(cs) => cs.iter().all(|c| c.holds(s)),
            GCond::Or(cs) => cs.iter().any(|c| c.holds(s)),
            GCond::Cmp(op, a, b) => compare(*op, a.value(s), b.value(s)),
        }
    }

    /// The facts that must hold for it: the positive facts of a top-level conjunction.
    pub(crate) fn required(&self) -> Vec<Key> {
        match self {
            GCond::Fact(k) => vec![*k],
            GCond::And(cs) => cs
                .iter()
                .filter_map(|c| match c {
                    GCond::Fact(k) => Some(*k),
                    _ => None,
                })
                .collect(),
            _ => Vec::new(),
        }
    }
}

impl GCond {
    /// The facts that must not hold for it: the negated facts of a top-level
    /// conjunction.
    pub(crate) fn forbidden(&self) -> Vec<Key> {
        let parts = match self {
            GCond::And(cs) => cs.as_slice(),
            other => std::slice::from_ref(other),
        };
        parts
            .iter()
            .filter_map(|c| match c {
                GCond::Not(inner) => match **inner {
                    GCond::Fact(k) => Some(k),
                    _ => None,
                },
                _ => None,
            })
            .collect()
    }
}

impl GNum {
    /// Its value in `s`.
    pub(crate) fn value(&self, s: &State) -> f64 {
        match self {
            GNum::Const(x) => *x,
            GNum::Fluent(k) => s.value(*k),
            GNum::Op(op, a, b) => op.apply(a.value(s), b.value(s)),
            GNum::If(c, a, b) => {
                if c.holds(s) {
                    a.value(s)
                } else {
                    b.value(s)
                }
            }
        }
    }
}

/// One way of applying an action: its arguments and the ground precondition (one
/// branch of a split disjunction).
#[derive(Debug, Clone)]
pub(crate) struct Variant {
    /// Index into the domain's actions.
    pub action: usize,
    /// Objects bound to the action's parameters.
    pub args: Vec<u16>,
    /// The precondition.
    pub pre: GCond,
    /// Facts that must hold (see [`GCond::required`]).
    pub required: Vec<Key>,
    /// Facts that must not hold (see [`GCond::forbidden`]).
    pub forbidden: Vec<Key>,
    /// The cost.
    pub cost: GNum,
    /// Facts its effects may add (conditional ones included) and, marked with
    /// [`NEGATED`], facts they may delete among `watched` (see [`ground`]).
    pub adds: Vec<Key>,
}

/// The mark of "this fact is false" in relaxed facts.
pub(crate) const NEGATED: Key = 1 << 63;

/// Most variants one disjunction may split into; beyond, it stays in the precondition.
const MAX_SPLIT: usize = 4096;

/// Compiles conditions against a problem, with static facts and fluents folded in.
pub(crate) struct Compiler<'a> {
    eval: Eval<'a>,
    /// By predicate symbol: some action adds or deletes it.
    pred_changes: Vec<bool>,
    /// By function symbol: some action updates it.
    func_changes: Vec<bool>,
}

impl<'a> Compiler<'a> {
    pub(crate) fn new(domain: &Domain, p: &'a Problem) -> Compiler<'a> {
        let mut pred_changes = vec![false; p.predicates.len()];
        let mut func_changes = vec![false; p.functions.len()];
        for a in &domain.actions {
            mark_changes(&a.effect, p, &mut pred_changes, &mut func_changes);
        }
        Compiler {
            eval: Eval { p, s: &p.init },
            pred_changes,
            func_changes,
        }
    }

    pub(crate) fn cond<'n>(&self, env: &mut Env<'n>, c: &'n Condition) -> GCond {
        match c {
            Condition::And(cs) => and(cs.iter().map(|c| self.cond(env, c)).collect()),
            Condition::Or(cs) => or(cs.iter().map(|c| self.cond(env, c)).collect()),
            Condition::Not(c) => not(self.cond(env, c)),
            Condition::Imply(a, b) => or(vec![not(self.cond(env, a)), self.cond(env, b)]),
            Condition::Atom(a) => match self.eval.atom_key(env, a, false) {
                None => GCond::False,
                Some(k) if !self.pred_changes[crate::state::unkey(k).0] => {
                    truth(self.eval.s.holds(k))
                }
                Some(k) => GCond::Fact(k),
            },
            Condition::Same(a, b) => truth(
                matches!((self.eval.term(env, a), self.eval.term(env, b)), (Some(x), Some(y)) if x == y),
            ),
            Condition::Compare(op, a, b) => match (self.num(env, a), self.num(env, b)) {
                (GNum::Const(x), GNum::Const(y)) => truth(compare(*op, x, y)),
                (x, y) => GCond::Cmp(*op, x, y),
            },
            Condition::Forall(vars, c) => {
                let mut parts = Vec::new();
                self.expand(env, vars, &mut |s, env| parts.push(s.cond(env, c)));
                and(parts)
            }
            Condition::Exists(vars, c) => {
                let mut parts = Vec::new();
                self.expand(env, vars, &mut |s, env| parts.push(s.cond(env, c)));
                or(parts)
            }
        }
    }

    pub(crate) fn num<'n>(&self, env: &mut Env<'n>, n: &'n NumExpr) -> GNum {
        match n {
            NumExpr::Number(x) => GNum::Const(*x),
            NumExpr::Fluent(a) => match self.eval.atom_key(env, a, true) {
                None => GNum::Const(f64::NAN),
                Some(k) if !self.func_changes[crate::state::unkey(k).0] => {
                    GNum::Const(self.eval.s.value(k))
                }
                Some(k) => GNum::Fluent(k),
            },
            NumExpr::Var(..) => GNum::Const(f64::NAN),
            NumExpr::Op(op, a, b) => match (self.num(env, a), self.num(env, b)) {
                (GNum::Const(x), GNum::Const(y)) => GNum::Const(op.apply(x, y)),
                (x, y) => GNum::Op(*op, Box::new(x), Box::new(y)),
            },
            NumExpr::If(c, a, b) => match self.cond(env, c) {
                GCond::True => self.num(env, a),
                GCond::False => self.num(env, b),
                c => GNum::If(
                    Box::new(c),
                    Box::new(self.num(env, a)),
                    Box::new(self.num(env, b)),
                ),
            },
        }
    }

    /// Calls `f` with every binding of `vars` to objects of their types.
    fn expand<'n>(
        &self,
        env: &mut Env<'n>,
        vars: &'n [skillhost_domain::TypedVar],
        f: &mut dyn FnMut(&Self, &mut Env<'n>),
    ) {
        let Some((first, rest)) = vars.split_first() else {
            f(self, env);
            return;
        };
        for &o in self.eval.p.members(&first.type_name) {
            env.push(&first.name, o);
            self.expand(env, rest, f);
            env.pop();
        }
    }

    /// The facts `e` may add, and those among `watched` (predicate symbols) it may
    /// delete, marked [`NEGATED`].
    fn adds<'n>(&self, env: &mut Env<'n>, e: &'n Effect, watched: &[usize], out: &mut Vec<Key>) {
        match e {
            Effect::And(es) => es.iter().for_each(|e| self.adds(env, e, watched, out)),
            Effect::Add(a) => out.extend(self.eval.atom_key(env, a, false)),
            Effect::Delete(a) => {
                if let Some(k) = self.eval.atom_key(env, a, false)
                    && watched.contains(&crate::state::unkey(k).0)
                {
                    out.push(k | NEGATED);
                }
            }
            Effect::When(c, e) => {
                if self.cond(env, c) != GCond::False {
                    self.adds(env, e, watched, out);
                }
            }
            Effect::Forall(vars, inner) => {
                if mentions(inner, &|a, add| {
                    add || watched.contains(&self.eval.p.pred(a).unwrap_or(usize::MAX))
                }) {
                    self.expand(env, vars, &mut |s, env| s.adds(env, inner, watched, out));
                }
            }
            Effect::Update(..) => {}
        }
    }
}

/// Whether `e` adds (`f(name, true)`) or deletes (`f(name, false)`) a predicate `f`
/// accepts.
fn mentions(e: &Effect, f: &dyn Fn(&str, bool) -> bool) -> bool {
    match e {
        Effect::And(es) => es.iter().any(|e| mentions(e, f)),
        Effect::Add(a) => f(&a.name, true),
        Effect::Delete(a) => f(&a.name, false),
        Effect::When(_, e) | Effect::Forall(_, e) => mentions(e, f),
        Effect::Update(..) => false,
    }
}

/// The predicates some action's precondition negates (anywhere in it), by symbol.
pub(crate) fn negated_in_preconditions(domain: &Domain, p: &Problem) -> Vec<usize> {
    fn walk(c: &Condition, negated: bool, p: &Problem, out: &mut Vec<usize>) {
        match c {
            Condition::And(cs) | Condition::Or(cs) => {
                cs.iter().for_each(|c| walk(c, negated, p, out))
            }
            Condition::Not(c) => walk(c, !negated, p, out),
            Condition::Imply(a, b) => {
                walk(a, !negated, p, out);
                walk(b, negated, p, out);
            }
            Condition::Forall(_, c) | Condition::Exists(_, c) => walk(c, negated, p, out),
            Condition::Atom(a) => {
                if negated && let Some(i) = p.pred(&a.name) {
                    out.push(i);
                }
            }
            Condition::Same(..) | Condition::Compare(..) => {}
        }
    }
    let mut out = Vec::new();
    for a in &domain.actions {
        walk(&a.pre, false, p, &mut out);
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The functions each action updates, by symbol, with how.
pub(crate) fn updates(domain: &Domain, p: &Problem) -> Vec<Vec<(usize, UpdateOp)>> {
    fn walk(e: &Effect, p: &Problem, out: &mut Vec<(usize, UpdateOp)>) {
        match e {
            Effect::And(es) => es.iter().for_each(|e| walk(e, p, out)),
            Effect::When(_, e) | Effect::Forall(_, e) => walk(e, p, out),
            Effect::Update(op, a, _) => {
                if let Some(i) = p.func(&a.name)
                    && !out.contains(&(i, *op))
                {
                    out.push((i, *op));
                }
            }
            Effect::Add(_) | Effect::Delete(_) => {}
        }
    }
    domain
        .actions
        .iter()
        .map(|a| {
            let mut out = Vec::new();
            walk(&a.effect, p, &mut out);
            out
        })
        .collect()
}

fn mark_changes(e: &Effect, p: &Problem, preds: &mut [bool], funcs: &mut [bool]) {
    match e {
        Effect::And(es) => es.iter().for_each(|e| mark_changes(e, p, preds, funcs)),
        Effect::Add(a) | Effect::Delete(a) => {
            if let Some(i) = p.pred(&a.name) {
                preds[i] = true;
            }
        }
        Effect::When(_, e) | Effect::Forall(_, e) => mark_changes(e, p, preds, funcs),
        Effect::Update(_, a, _) => {
            if let Some(i) = p.func(&a.name) {
                funcs[i] = true;
            }
        }
    }
}

/// Every variant of every action whose precondition is not false by the static facts.
/// `watched`: predicate symbols whose deletion the heuristic tracks (those a goal
/// wants false).
pub(crate) fn ground(
    domain: &Domain,
    p: &Problem,
    c: &Compiler,
    watched: &[usize],
) -> Vec<Variant> {
    let mut out = Vec::new();
    for (i, a) in domain.actions.iter().enumerate() {
        let mut combos: Vec<Vec<u16>> = vec![Vec::new()];
        for (_, kind) in &a.params {
            let objs = p.members(kind);
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    objs.iter().map(move |o| {
                        let mut c = c.clone();
                        c.push(*o);
                        c
                    })
                })
                .collect();
        }
        for args in combos {
            let mut env = Env::bind(&a.params, &args);
            let pre = c.cond(&mut env, &a.pre);
            if pre == GCond::False {
                continue;
            }
            let cost = c.num(&mut env, &a.cost);
            let mut adds = Vec::new();
            c.adds(&mut env, &a.effect, watched, &mut adds);
            adds.sort_unstable();
            adds.dedup();
            for pre in split(pre) {
                out.push(Variant {
                    action: i,
                    args: args.clone(),
                    required: pre.required(),
                    forbidden: pre.forbidden(),
                    pre,
                    cost: cost.clone(),
                    adds: adds.clone(),
                });
            }
        }
    }
    out
}

/// A precondition with its largest top-level disjunction split into one precondition
/// per branch.
fn split(pre: GCond) -> Vec<GCond> {
    let GCond::And(parts) = pre else {
        return match pre {
            GCond::Or(branches) if branches.len() <= MAX_SPLIT => branches,
            other => vec![other],
        };
    };
    let widest = parts
        .iter()
        .enumerate()
        .filter_map(|(i, c)| match c {
            GCond::Or(b) if b.len() <= MAX_SPLIT => Some((i, b.len())),
            _ => None,
        })
        .max_by_key(|(_, n)| *n);
    let Some((i, _)) = widest else {
        return vec![GCond::And(parts)];
    };
    let mut rest = parts;
    let GCond::Or(branches) = rest.remove(i) else {
        unreachable!("chosen as a disjunction")
    };
    branches
        .into_iter()
        .map(|b| {
            let mut v = rest.clone();
            v.push(b);
            and(v)
        })
        .filter(|c| *c != GCond::False)
        .collect()
}
