//! Binding variables to values: a condition with its free `?variables` replaced by
//! entity ids and numbers, as it reads for one execution or one loop pass.

use crate::ast::{Atom, Condition, NumExpr, Term, TypedVar};

/// Values for free variables: (name without `?`, value).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Bindings {
    /// Entity variables and their entity ids.
    pub entities: Vec<(String, String)>,
    /// Number variables (`number` parameters) and their values.
    pub numbers: Vec<(String, f64)>,
}

impl Bindings {
    /// Entity bindings only.
    pub fn entities(entities: Vec<(String, String)>) -> Bindings {
        Bindings {
            entities,
            numbers: Vec::new(),
        }
    }

    fn entity(&self, name: &str) -> Option<&str> {
        // The innermost (last) binding of a name wins.
        self.entities
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, id)| id.as_str())
    }

    /// These bindings without the names a quantifier binds inside it.
    fn hidden_by(&self, vars: &[TypedVar]) -> Bindings {
        let free = |n: &String| !vars.iter().any(|v| &v.name == n);
        Bindings {
            entities: self
                .entities
                .iter()
                .filter(|(n, _)| free(n))
                .cloned()
                .collect(),
            numbers: self
                .numbers
                .iter()
                .filter(|(n, _)| free(n))
                .cloned()
                .collect(),
        }
    }
}

impl Condition {
    /// This condition with every free occurrence of a bound variable replaced by its
    /// value; variables a quantifier binds stay variables inside it.
    pub fn bind(&self, b: &Bindings) -> Condition {
        match self {
            Condition::And(cs) => Condition::And(cs.iter().map(|c| c.bind(b)).collect()),
            Condition::Or(cs) => Condition::Or(cs.iter().map(|c| c.bind(b)).collect()),
            Condition::Not(c) => Condition::Not(Box::new(c.bind(b))),
            Condition::Imply(x, y) => Condition::Imply(Box::new(x.bind(b)), Box::new(y.bind(b))),
            Condition::Atom(a) => Condition::Atom(a.bind(b)),
            Condition::Same(x, y) => Condition::Same(x.bind(b), y.bind(b)),
            Condition::Compare(op, x, y) => Condition::Compare(*op, x.bind(b), y.bind(b)),
            Condition::Forall(vars, c) => {
                Condition::Forall(vars.clone(), Box::new(c.bind(&b.hidden_by(vars))))
            }
            Condition::Exists(vars, c) => {
                Condition::Exists(vars.clone(), Box::new(c.bind(&b.hidden_by(vars))))
            }
        }
    }
}

impl Term {
    fn bind(&self, b: &Bindings) -> Term {
        match self {
            Term::Var(v) => b
                .entity(v)
                .map_or_else(|| self.clone(), |id| Term::Const(id.into())),
            Term::Const(_) => self.clone(),
        }
    }
}

impl Atom {
    fn bind(&self, b: &Bindings) -> Atom {
        Atom {
            name: self.name.clone(),
            args: self.args.iter().map(|t| t.bind(b)).collect(),
            offset: self.offset,
        }
    }
}

impl NumExpr {
    fn bind(&self, b: &Bindings) -> NumExpr {
        match self {
            NumExpr::Number(_) => self.clone(),
            NumExpr::Var(name, _) => b
                .numbers
                .iter()
                .rev()
                .find(|(n, _)| n == name)
                .map_or_else(|| self.clone(), |(_, v)| NumExpr::Number(*v)),
            NumExpr::Fluent(a) => NumExpr::Fluent(a.bind(b)),
            NumExpr::Op(op, x, y) => NumExpr::Op(*op, Box::new(x.bind(b)), Box::new(y.bind(b))),
            NumExpr::If(c, x, y) => NumExpr::If(
                Box::new(c.bind(b)),
                Box::new(x.bind(b)),
                Box::new(y.bind(b)),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse_condition;

    #[test]
    fn free_variables_are_bound_and_quantified_ones_are_not() {
        let c = parse_condition("(and (holding ?o) (forall (?o - box) (at ?o ?l)))").unwrap();
        let b = Bindings::entities(vec![
            ("o".into(), "BOX-1".into()),
            ("l".into(), "SHELF-2".into()),
        ]);
        assert_eq!(
            c.bind(&b).to_string(),
            "(and (holding BOX-1) (forall (?o - box) (at ?o SHELF-2)))"
        );
    }
}
