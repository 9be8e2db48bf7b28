//! Goals: conditions of the descriptor language over the problem's entities, e.g.
//! `(and (not (empty FEEDER)) (hand-empty))` or
//! `(forall (?b - box) (imply (empty ?b) (at ?b SHELF-1)))`.

use crate::error::PlanError;
use crate::problem::Problem;
use skillhost_domain::{Atom, Condition, NumExpr, Term, parse_condition};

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
            NumExpr::If(..) => Err("`if` is only for costs".into()),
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
                for v in vars {
                    if !self.p.types.contains(&v.type_name) {
                        return Err(format!("`?{}`: unknown kind `{}`", v.name, v.type_name));
                    }
                    self.scope.push(v.name.clone());
                }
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

    /// Checks an already parsed goal against `problem` (see [`Goal::parse`]).
    pub(crate) fn check(
        condition: Condition,
        source: &str,
        problem: &Problem,
    ) -> Result<Goal, PlanError> {
        let mut check = Check {
            p: problem,
            scope: Vec::new(),
        };
        check.cond(&condition).map_err(PlanError::Goal)?;
        Ok(Goal {
            condition,
            source: source.trim().to_string(),
        })
    }
}
