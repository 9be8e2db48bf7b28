//! Type checking of parsed expressions against the vocabulary and the kinds.

use crate::ast::*;
use crate::descriptor::NUMBER_TYPE;
use crate::error::SyntaxError;
use crate::vocabulary::{Signature, TOTAL_COST, Vocabulary};
use skillhost_world::Kinds;

/// Variables in scope: (name, kind), innermost last.
pub(crate) type Scope = Vec<(String, String)>;

pub(crate) struct Checker<'a> {
    pub vocab: &'a Vocabulary,
    pub kinds: &'a Kinds,
    pub src: &'a str,
}

impl Checker<'_> {
    fn err(&self, offset: usize, message: impl Into<String>) -> SyntaxError {
        SyntaxError::at(self.src, offset, message)
    }

    fn lookup<'s>(
        &self,
        scope: &'s Scope,
        var: &str,
        offset: usize,
    ) -> Result<&'s str, SyntaxError> {
        scope
            .iter()
            .rev()
            .find(|(n, _)| n == var)
            .map(|(_, t)| t.as_str())
            .ok_or_else(|| {
                self.err(
                    offset,
                    format!("`?{var}` is not a parameter or a quantified variable"),
                )
            })
    }

    fn bind(
        &self,
        scope: &mut Scope,
        vars: &[TypedVar],
        offset: usize,
    ) -> Result<usize, SyntaxError> {
        for v in vars {
            if v.type_name == NUMBER_TYPE || !self.kinds.contains(&v.type_name) {
                return Err(self.err(
                    offset,
                    format!("`?{}`: unknown kind `{}`", v.name, v.type_name),
                ));
            }
            scope.push((v.name.clone(), v.type_name.clone()));
        }
        Ok(vars.len())
    }

    fn atom(
        &self,
        atom: &Atom,
        scope: &Scope,
        table: Option<&Signature>,
        what: &str,
    ) -> Result<(), SyntaxError> {
        let Some(sig) = table else {
            return Err(self.err(atom.offset, format!("unknown {what} `{}`", atom.name)));
        };
        if sig.params.len() != atom.args.len() {
            return Err(self.err(
                atom.offset,
                format!(
                    "`{}` takes {} argument(s) ({}), found {}",
                    atom.name,
                    sig.params.len(),
                    sig.params.join(", "),
                    atom.args.len()
                ),
            ));
        }
        for (arg, want) in atom.args.iter().zip(&sig.params) {
            match arg {
                Term::Var(v) => {
                    let have = self.lookup(scope, v, atom.offset)?;
                    if !self.kinds.is_a(have, want) {
                        return Err(self.err(
                            atom.offset,
                            format!(
                                "`{}` expects kind `{want}`, but `?{v}` is of kind `{have}`",
                                atom.name
                            ),
                        ));
                    }
                }
                Term::Const(c) => {
                    return Err(self.err(
                        atom.offset,
                        format!("`{c}`: skills are parametric, so conditions and effects may not name entities; use a parameter"),
                    ));
                }
            }
        }
        Ok(())
    }

    fn term(&self, t: &Term, scope: &Scope) -> Result<(), SyntaxError> {
        match t {
            Term::Var(v) => self.lookup(scope, v, 0).map(|_| ()),
            Term::Const(c) => {
                Err(self.err(0, format!("`{c}`: use a parameter instead of an entity id")))
            }
        }
    }

    pub fn condition(&self, c: &Condition, scope: &mut Scope) -> Result<(), SyntaxError> {
        match c {
            Condition::And(cs) | Condition::Or(cs) => {
                cs.iter().try_for_each(|c| self.condition(c, scope))
            }
            Condition::Not(c) => self.condition(c, scope),
            Condition::Imply(a, b) => {
                self.condition(a, scope)?;
                self.condition(b, scope)
            }
            Condition::Atom(a) => self.atom(a, scope, self.vocab.predicate(&a.name), "predicate"),
            Condition::Same(a, b) => {
                self.term(a, scope)?;
                self.term(b, scope)
            }
            Condition::Compare(_, a, b) => {
                self.num(a, scope, false)?;
                self.num(b, scope, false)
            }
            Condition::Forall(vars, body) | Condition::Exists(vars, body) => {
                let n = self.bind(scope, vars, first_offset(body))?;
                let r = self.condition(body, scope);
                scope.truncate(scope.len() - n);
                r
            }
        }
    }

    pub fn effect(&self, e: &Effect, scope: &mut Scope) -> Result<(), SyntaxError> {
        match e {
            Effect::And(es) => es.iter().try_for_each(|e| self.effect(e, scope)),
            Effect::Add(a) | Effect::Delete(a) => {
                self.atom(a, scope, self.vocab.predicate(&a.name), "predicate")
            }
            Effect::When(c, e) => {
                self.condition(c, scope)?;
                self.effect(e, scope)
            }
            Effect::Update(_, target, value) => {
                if target.name == TOTAL_COST {
                    return Err(self.err(
                        target.offset,
                        "`total-cost` is set by the descriptor's `cost` field, not by effects",
                    ));
                }
                self.atom(target, scope, self.vocab.function(&target.name), "function")?;
                self.num(value, scope, false)
            }
            Effect::Forall(vars, body) => {
                let n = self.bind(scope, vars, 0)?;
                let r = self.effect(body, scope);
                scope.truncate(scope.len() - n);
                r
            }
        }
    }

    pub fn num(&self, n: &NumExpr, scope: &mut Scope, allow_if: bool) -> Result<(), SyntaxError> {
        match n {
            NumExpr::Number(_) => Ok(()),
            NumExpr::Fluent(a) => {
                if a.name == TOTAL_COST {
                    return Err(self.err(
                        a.offset,
                        "`total-cost` cannot be read inside a skill's expressions",
                    ));
                }
                self.atom(a, scope, self.vocab.function(&a.name), "function")
            }
            NumExpr::Var(v, offset) => {
                let ty = self.lookup(scope, v, *offset)?;
                if ty == NUMBER_TYPE {
                    Ok(())
                } else {
                    Err(self.err(*offset, format!("`?{v}` is of kind `{ty}`, not a number")))
                }
            }
            NumExpr::Op(_, a, b) => {
                self.num(a, scope, allow_if)?;
                self.num(b, scope, allow_if)
            }
            NumExpr::If(c, a, b) => {
                if !allow_if {
                    return Err(self.err(0, "`if` is only allowed in the `cost` field"));
                }
                self.condition(c, scope)?;
                self.num(a, scope, allow_if)?;
                self.num(b, scope, allow_if)
            }
        }
    }
}

fn first_offset(c: &Condition) -> usize {
    match c {
        Condition::Atom(a) => a.offset,
        Condition::And(cs) | Condition::Or(cs) => cs.first().map_or(0, first_offset),
        Condition::Not(c)
        | Condition::Forall(_, c)
        | Condition::Exists(_, c)
        | Condition::Imply(c, _) => first_offset(c),
        _ => 0,
    }
}
