//! Goals: conditions of the descriptor language over the problem's entities, e.g.
//! `(and (not (empty FEEDER)) (hand-empty))` or
//! `(forall (?b - box) (imply (empty ?b) (at ?b SHELF-1)))`.

use crate::error::PlanError;
use crate::problem::Problem;
use skillhost_domain::{Atom, Condition, Effect, NumExpr, Term, parse_condition};

/// A checked goal.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// The condition.
    pub condition: Condition,
    /// The text it was read from.
    pub source: String,
}

struct Check<'a> {
    p: &'a Problem,
    scope: Vec<String>,
    /// `if` is allowed (in costs).
    allow_if: bool,
}

/// Checks an action's precondition, effect and cost against `problem`'s predicates,
/// functions, types and objects, with its parameters in scope.
pub fn check_action(problem: &Problem, a: &crate::domain::Action) -> Result<(), String> {
    let mut check = Check {
        p: problem,
        scope: Vec::new(),
        allow_if: true,
    };
    for (name, kind) in &a.params {
        if !problem.types.contains(kind) {
            return Err(format!("`?{name}`: unknown type `{kind}`"));
        }
        check.scope.push(name.clone());
    }
    check
        .cond(&a.pre)
        .map_err(|e| format!("precondition: {e}"))?;
    check
        .effect(&a.effect)
        .map_err(|e| format!("effect: {e}"))?;
    check.num(&a.cost).map_err(|e| format!("cost: {e}"))
}

impl Check<'_> {
    fn atom(&self, a: &Atom, function: bool) -> Result<(), String> {
        let what = if function { "function" } else { "predicate" };
        let Some(params) = self.p.signature(&a.name, function) else {
            return Err(format!("unknown {what} `{}`", a.name));
        };
        if params.len() != a.args.len() {
            return Err(format!(
                "`{}` takes {} argument(s) ({}), found {}",
                a.name,
                params.len(),
                params.join(", "),
                a.args.len()
            ));
        }
        for (t, want) in a.args.iter().zip(params) {
            match t {
                Term::Var(v) if self.scope.contains(v) => {}
                Term::Var(v) => return Err(format!("`?{v}` is not bound by forall or exists")),
                Term::Const(c) => match self.p.object(c) {
                    // A PDDL problem's objects are under `object`, a world's under `entity`.
                    None if self.p.types.root() == skillhost_domain::OBJECT_TYPE => {
                        return Err(format!("unknown object `{c}` in the problem"));
                    }
                    None => return Err(format!("no entity `{c}` in the world model")),
                    Some(i) => {
                        let kind = &self.p.objects[i as usize].kind;
                        if !self.p.types.is_a(kind, want) {
                            return Err(format!(
                                "`{}` expects a `{want}`, but `{c}` is a `{kind}`",
                                a.name
                            ));
                        }
                    }
                },
            }
        }
        Ok(())
    }

    fn num(&mut self, n: &NumExpr) -> Result<(), String> {
        match n {
            NumExpr::Number(_) => Ok(()),
            NumExpr::Fluent(a) => self.atom(a, true),
            NumExpr::Var(v, _) => Err(format!("`?{v}`: goals have no number parameters")),
            NumExpr::Op(_, a, b) => {
                self.num(a)?;
                self.num(b)
            }
            NumExpr::If(c, a, b) if self.allow_if => {
                self.cond(c)?;
                self.num(a)?;
                self.num(b)
            }
            NumExpr::If(..) => Err("`if` is only for costs".into()),
        }
    }

    fn bind(&mut self, vars: &[skillhost_domain::TypedVar]) -> Result<(), String> {
        for v in vars {
            if !self.p.types.contains(&v.type_name) {
                return Err(format!("`?{}`: unknown type `{}`", v.name, v.type_name));
            }
            self.scope.push(v.name.clone());
        }
        Ok(())
    }

    fn effect(&mut self, e: &Effect) -> Result<(), String> {
        match e {
            Effect::And(es) => es.iter().try_for_each(|e| self.effect(e)),
            Effect::Add(a) | Effect::Delete(a) => self.atom(a, false),
            Effect::When(c, e) => {
                self.cond(c)?;
                self.effect(e)
            }
            Effect::Update(_, a, n) => {
                self.atom(a, true)?;
                self.num(n)
            }
            Effect::Forall(vars, e) => {
                self.bind(vars)?;
                let r = self.effect(e);
                self.scope.truncate(self.scope.len() - vars.len());
                r
            }
        }
    }

    fn cond(&mut self, c: &Condition) -> Result<(), String> {
        match c {
            Condition::And(cs) | Condition::Or(cs) => cs.iter().try_for_each(|c| self.cond(c)),
            Condition::Not(c) => self.cond(c),
            Condition::Imply(a, b) => {
                self.cond(a)?;
                self.cond(b)
            }
            Condition::Atom(a) => self.atom(a, false),
            Condition::Same(..) => Ok(()),
            Condition::Compare(_, a, b) => {
                self.num(a)?;
                self.num(b)
            }
            Condition::Forall(vars, c) | Condition::Exists(vars, c) => {
                self.bind(vars)?;
                let r = self.cond(c);
                self.scope.truncate(self.scope.len() - vars.len());
                r
            }
        }
    }
}

impl Goal {
    /// Reads and checks `source` against `problem`: known predicates and functions with
    /// the right arity, entities that exist and fit, variables bound by a quantifier.
    pub fn parse(source: &str, problem: &Problem) -> Result<Goal, PlanError> {
        let condition = parse_condition(source).map_err(|e| PlanError::Goal(e.to_string()))?;
        Goal::check(condition, source, problem)
    }

    /// Whether the goal holds in `problem`'s initial state.
    pub fn holds(&self, problem: &Problem) -> bool {
        let e = crate::eval::Eval {
            p: problem,
            s: &problem.init,
        };
        e.holds(&mut crate::eval::Env::default(), &self.condition)
    }

    /// Why the goal does not hold in `problem`'s initial state: the first failing part,
    /// as ground text, e.g. "(at BOX-1 SHELF-2) is false".
    pub fn why_not(&self, problem: &Problem) -> String {
        let e = crate::eval::Eval {
            p: problem,
            s: &problem.init,
        };
        e.why_not(&mut crate::eval::Env::default(), &self.condition)
    }

    /// Checks an already parsed goal against `problem` (see [`Goal::parse`]); `source`
    /// is the text it is reported as.
    pub fn check(condition: Condition, source: &str, problem: &Problem) -> Result<Goal, PlanError> {
        let mut check = Check {
            p: problem,
            scope: Vec::new(),
            allow_if: false,
        };
        check.cond(&condition).map_err(PlanError::Goal)?;
        Ok(Goal {
            condition,
            source: source.trim().to_string(),
        })
    }
}
