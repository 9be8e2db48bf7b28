//! Evaluating the descriptor language on a planning state: conditions, numeric
//! expressions, and effects (collected in the state before the action, applied after).

use crate::problem::Problem;
use crate::state::{Key, State, key};
use skillhost_domain::{Atom, CmpOp, Condition, Effect, NumExpr, Term, TypedVar, UpdateOp};

/// Variable bindings, innermost last; the names borrow from the expressions.
#[derive(Default, Clone)]
pub struct Env<'n> {
    vars: Vec<(&'n str, u16)>,
}

impl<'n> Env<'n> {
    /// The parameters `params` (name, type) bound to the objects `args`, in order.
    pub fn bind(params: &'n [(String, String)], args: &[u16]) -> Env<'n> {
        Env {
            vars: params
                .iter()
                .map(|(n, _)| n.as_str())
                .zip(args.iter().copied())
                .collect(),
        }
    }

    /// Binds `name` to object `value`, innermost (a quantifier's variable).
    pub fn push(&mut self, name: &'n str, value: u16) {
        self.vars.push((name, value));
    }

    /// Drops the innermost binding.
    pub fn pop(&mut self) {
        self.vars.pop();
    }

    fn get(&self, name: &str) -> Option<u16> {
        self.vars
            .iter()
            .rev()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| *v)
    }
}

/// What an action does, worked out in the state before it.
#[derive(Default)]
pub struct Changes {
    add: Vec<Key>,
    delete: Vec<Key>,
    update: Vec<(Key, UpdateOp, f64)>,
}

/// `x op y` (equality within 1e-9).
pub fn compare(op: CmpOp, x: f64, y: f64) -> bool {
    match op {
        CmpOp::Lt => x < y,
        CmpOp::Le => x <= y,
        CmpOp::Gt => x > y,
        CmpOp::Ge => x >= y,
        CmpOp::Eq => (x - y).abs() < 1e-9,
    }
}

/// Evaluates one state.
pub struct Eval<'a> {
    /// The problem the state belongs to.
    pub p: &'a Problem,
    /// The state evaluated.
    pub s: &'a State,
}

impl Eval<'_> {
    /// The object a term names: a bound variable or a constant; `None` if unknown.
    pub fn term(&self, env: &Env, t: &Term) -> Option<u16> {
        match t {
            Term::Var(v) => env.get(v),
            Term::Const(c) => self.p.object(c),
        }
    }

    /// The key of a predicate (or, with `function`, fluent) atom; `None` if it names an unknown symbol or object.
    pub fn atom_key(&self, env: &Env, a: &Atom, function: bool) -> Option<Key> {
        let sym = if function {
            self.p.func(&a.name)?
        } else {
            self.p.pred(&a.name)?
        };
        let args: Option<Vec<u16>> = a.args.iter().map(|t| self.term(env, t)).collect();
        Some(key(sym, &args?))
    }

    /// Whether `f` holds for every (`all`) or some (`!all`) binding of `vars` to objects
    /// of their kinds.
    fn quantify<'n>(
        &self,
        env: &mut Env<'n>,
        vars: &'n [TypedVar],
        all: bool,
        f: &mut dyn FnMut(&Self, &mut Env<'n>) -> bool,
    ) -> bool {
        let Some((first, rest)) = vars.split_first() else {
            return f(self, env);
        };
        for &o in self.p.members(&first.type_name) {
            env.push(&first.name, o);
            let r = self.quantify(env, rest, all, f);
            env.pop();
            if r != all {
                return r;
            }
        }
        all
    }

    /// Whether `c` holds in the state.
    pub fn holds<'n>(&self, env: &mut Env<'n>, c: &'n Condition) -> bool {
        match c {
            Condition::And(cs) => cs.iter().all(|c| self.holds(env, c)),
            Condition::Or(cs) => cs.iter().any(|c| self.holds(env, c)),
            Condition::Not(c) => !self.holds(env, c),
            Condition::Imply(a, b) => !self.holds(env, a) || self.holds(env, b),
            Condition::Atom(a) => self
                .atom_key(env, a, false)
                .is_some_and(|k| self.s.holds(k)),
            Condition::Same(a, b) => {
                matches!((self.term(env, a), self.term(env, b)), (Some(x), Some(y)) if x == y)
            }
            Condition::Compare(op, a, b) => compare(*op, self.num(env, a), self.num(env, b)),
            Condition::Forall(vars, c) => self.quantify(env, vars, true, &mut |s, e| s.holds(e, c)),
            Condition::Exists(vars, c) => {
                self.quantify(env, vars, false, &mut |s, e| s.holds(e, c))
            }
        }
    }

    /// Why `c` does not hold: the first failing part of a conjunction, as ground
    /// text, e.g. "(robot-at SHELF-2) is false".
    pub fn why_not<'n>(&self, env: &mut Env<'n>, c: &'n Condition) -> String {
        let text = |a: &Atom, env: &Env| {
            let args: String = a
                .args
                .iter()
                .map(|t| match self.term(env, t) {
                    Some(o) => format!(" {}", self.p.objects[o as usize].id),
                    None => format!(" {t}"),
                })
                .collect();
            format!("({}{args})", a.name)
        };
        match c {
            Condition::And(cs) => match cs.iter().find(|c| !self.holds(env, c)) {
                Some(c) => self.why_not(env, c),
                None => "it holds".into(),
            },
            Condition::Atom(a) => format!("{} is false", text(a, env)),
            Condition::Not(inner) => match &**inner {
                Condition::Atom(a) => format!("{} is true", text(a, env)),
                // The first binding that makes the existential true.
                Condition::Exists(vars, c) if self.witness(env, vars, c, true) => {
                    let r = match &**c {
                        Condition::Atom(a) => format!("{} is true", text(a, env)),
                        other => format!("{other} holds ({})", self.bound(env)),
                    };
                    (0..vars.len()).for_each(|_| env.pop());
                    r
                }
                other => format!("(not {other}) does not hold"),
            },
            // The antecedent holds, so the consequent is why.
            Condition::Imply(a, b) => {
                let given = match &**a {
                    Condition::Atom(x) => format!("{} is true", text(x, env)),
                    Condition::Not(inner) => match &**inner {
                        Condition::Atom(x) => format!("{} is false", text(x, env)),
                        other => format!("(not {other}) holds"),
                    },
                    other => format!("{other} holds"),
                };
                format!("{given}, but {}", self.why_not(env, b))
            }
            // The first binding for which the body fails.
            Condition::Forall(vars, c) if self.witness(env, vars, c, false) => {
                let r = self.why_not(env, c);
                (0..vars.len()).for_each(|_| env.pop());
                r
            }
            other if env.vars.is_empty() => format!("{other} does not hold"),
            other => format!("{other} does not hold ({})", self.bound(env)),
        }
    }

    /// "with ?b = BOX-1, ?l = SHELF-2".
    fn bound(&self, env: &Env) -> String {
        let bound: Vec<String> = env
            .vars
            .iter()
            .map(|(n, o)| format!("?{n} = {}", self.p.objects[*o as usize].id))
            .collect();
        format!("with {}", bound.join(", "))
    }

    /// Binds `vars` (pushed on `env`) to the first objects of their kinds with which `c`
    /// holds (`want`) or does not; false, with nothing pushed, when there are none.
    fn witness<'n>(
        &self,
        env: &mut Env<'n>,
        vars: &'n [TypedVar],
        c: &'n Condition,
        want: bool,
    ) -> bool {
        let Some((first, rest)) = vars.split_first() else {
            return self.holds(env, c) == want;
        };
        for &o in self.p.members(&first.type_name) {
            env.push(&first.name, o);
            if self.witness(env, rest, c, want) {
                return true;
            }
            env.pop();
        }
        false
    }

    /// The value of `n` in the state (NaN where it is undefined).
    pub fn num<'n>(&self, env: &mut Env<'n>, n: &'n NumExpr) -> f64 {
        match n {
            NumExpr::Number(x) => *x,
            NumExpr::Fluent(a) => self
                .atom_key(env, a, true)
                .map_or(f64::NAN, |k| self.s.value(k)),
            // Number parameters are not planned (see Domain::from_skills).
            NumExpr::Var(..) => f64::NAN,
            NumExpr::Op(op, a, b) => op.apply(self.num(env, a), self.num(env, b)),
            NumExpr::If(c, a, b) => {
                if self.holds(env, c) {
                    self.num(env, a)
                } else {
                    self.num(env, b)
                }
            }
        }
    }

    /// Collects what `e` changes, read in the state before the action, into `out`.
    pub fn effects<'n>(&self, env: &mut Env<'n>, e: &'n Effect, out: &mut Changes) {
        match e {
            Effect::And(es) => es.iter().for_each(|e| self.effects(env, e, out)),
            Effect::Add(a) => out.add.extend(self.atom_key(env, a, false)),
            Effect::Delete(a) => out.delete.extend(self.atom_key(env, a, false)),
            Effect::When(c, e) => {
                if self.holds(env, c) {
                    self.effects(env, e, out);
                }
            }
            Effect::Update(op, a, n) => {
                if let Some(k) = self.atom_key(env, a, true) {
                    out.update.push((k, *op, self.num(env, n)));
                }
            }
            Effect::Forall(vars, e) => {
                self.quantify(env, vars, true, &mut |s, env| {
                    s.effects(env, e, out);
                    true
                });
            }
        }
    }
}

/// The state after `changes`: deletes, then adds (an action that deletes and adds the
/// same fact leaves it true), then the numeric updates.
pub fn apply(s: &State, changes: &Changes) -> State {
    let mut next = s.clone();
    for k in &changes.delete {
        next.delete(*k);
    }
    for k in &changes.add {
        next.add(*k);
    }
    for (k, op, v) in &changes.update {
        let now = next.value(*k);
        next.set(
            *k,
            match op {
                UpdateOp::Increase => now + v,
                UpdateOp::Decrease => now - v,
                UpdateOp::Assign => *v,
            },
        );
    }
    next
}
