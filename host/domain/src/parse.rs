//! From s-expressions to typed trees (syntax only; see `check` for types).

use crate::ast::*;
use crate::error::SyntaxError;
use crate::sexp::{Sexp, read};

/// Parses a condition, e.g. `(and (robot-at ?l) (not (holding ?o)))`.
pub fn parse_condition(src: &str) -> Result<Condition, SyntaxError> {
    Parser { src, pddl: false }.condition(&read(src)?)
}

/// Parses a skill's preconditions: a condition whose top-level parts may include hold
/// conditions, `(over all C)` (PDDL 2.1's notation for what must hold while an action
/// runs). Returns the condition checked before the skill runs, without the hold
/// conditions, and the hold conditions.
///
/// ```
/// let (pre, holds) = skillhost_domain::parse_preconditions(
///     "(and (robot-at ?l) (over all (imply (holding ?o) (grasping))))").unwrap();
/// assert_eq!(pre.to_string(), "(and (robot-at ?l))");
/// assert_eq!(holds[0].to_string(), "(imply (holding ?o) (grasping))");
/// ```
pub fn parse_preconditions(src: &str) -> Result<(Condition, Vec<Condition>), SyntaxError> {
    let p = Parser { src, pddl: false };
    let root = read(src)?;
    let parts: Vec<&Sexp> = match p.head(&root) {
        Some(("and", rest)) => rest.iter().collect(),
        Some(("over", _)) => vec![&root],
        _ => return Ok((p.condition(&root)?, Vec::new())),
    };
    let (mut pre, mut holds) = (Vec::new(), Vec::new());
    for part in parts {
        match p.head(part) {
            Some(("over", rest)) => match rest {
                [Sexp::Atom(all, _), body] if all == "all" => holds.push(p.condition(body)?),
                _ => return Err(p.err(part, "write a hold condition as `(over all CONDITION)`")),
            },
            _ => pre.push(p.condition(part)?),
        }
    }
    Ok((Condition::And(pre), holds))
}

/// Parses an effect, e.g. `(and (holding ?o) (decrease (load ?l) 1))`.
pub fn parse_effect(src: &str) -> Result<Effect, SyntaxError> {
    Parser { src, pddl: false }.effect(&read(src)?)
}

/// Parses a numeric expression, e.g. `(if (on-robot ?l) 1 2)`.
pub fn parse_num_expr(src: &str) -> Result<NumExpr, SyntaxError> {
    Parser { src, pddl: false }.num(&read(src)?)
}

/// Reads formulas from s-expressions. In PDDL mode names follow PDDL (letters, digits,
/// `-` and `_`, any case) and a variable without a type is an `object`.
pub(crate) struct Parser<'s> {
    pub(crate) src: &'s str,
    pub(crate) pddl: bool,
}

/// The type of an untyped PDDL variable or object.
pub const OBJECT_TYPE: &str = "object";

impl Parser<'_> {
    fn err(&self, node: &Sexp, message: impl Into<String>) -> SyntaxError {
        SyntaxError::at(self.src, node.offset(), message)
    }

    /// Splits `(head rest...)`; `None` for an atom or `()`.
    fn head<'n>(&self, node: &'n Sexp) -> Option<(&'n str, &'n [Sexp])> {
        match node {
            Sexp::List(items, _) => match items.split_first() {
                Some((Sexp::Atom(h, _), rest)) => Some((h.as_str(), rest)),
                _ => None,
            },
            Sexp::Atom(..) => None,
        }
    }

    fn arity(&self, node: &Sexp, head: &str, rest: &[Sexp], n: usize) -> Result<(), SyntaxError> {
        if rest.len() == n {
            Ok(())
        } else {
            Err(self.err(
                node,
                format!(
                    "`{head}` takes {n} argument{}, found {}",
                    if n == 1 { "" } else { "s" },
                    rest.len()
                ),
            ))
        }
    }

    pub(crate) fn condition(&self, node: &Sexp) -> Result<Condition, SyntaxError> {
        let Some((head, rest)) = self.head(node) else {
            return Err(self.err(node, "expected a condition like `(predicate ?x ...)`"));
        };
        let sub = |n: &Sexp| self.condition(n);
        Ok(match head {
            "and" => Condition::And(rest.iter().map(sub).collect::<Result<_, _>>()?),
            "or" => Condition::Or(rest.iter().map(sub).collect::<Result<_, _>>()?),
            "not" => {
                self.arity(node, head, rest, 1)?;
                Condition::Not(Box::new(sub(&rest[0])?))
            }
            "imply" => {
                self.arity(node, head, rest, 2)?;
                Condition::Imply(Box::new(sub(&rest[0])?), Box::new(sub(&rest[1])?))
            }
            "forall" | "exists" => {
                self.arity(node, head, rest, 2)?;
                let vars = self.typed_vars(&rest[0])?;
                let body = Box::new(sub(&rest[1])?);
                if head == "forall" {
                    Condition::Forall(vars, body)
                } else {
                    Condition::Exists(vars, body)
                }
            }
            "=" if rest.iter().all(|n| self.is_term(n)) => {
                self.arity(node, head, rest, 2)?;
                Condition::Same(self.term(&rest[0])?, self.term(&rest[1])?)
            }
            "<" | "<=" | ">" | ">=" | "=" => {
                self.arity(node, head, rest, 2)?;
                let op = match head {
                    "<" => CmpOp::Lt,
                    "<=" => CmpOp::Le,
                    ">" => CmpOp::Gt,
                    ">=" => CmpOp::Ge,
                    _ => CmpOp::Eq,
                };
                Condition::Compare(op, self.num(&rest[0])?, self.num(&rest[1])?)
            }
            "over" => {
                return Err(self.err(
                    node,
                    "`(over all …)`, a hold condition, may only be a top-level part of a \
                     skill's preconditions",
                ));
            }
            "when" | "increase" | "decrease" | "assign" | "if" => {
                return Err(self.err(node, format!("`{head}` is not allowed in a condition")));
            }
            _ => Condition::Atom(self.atom(node)?),
        })
    }

    pub(crate) fn effect(&self, node: &Sexp) -> Result<Effect, SyntaxError> {
        let Some((head, rest)) = self.head(node) else {
            return Err(self.err(node, "expected an effect like `(predicate ?x ...)`"));
        };
        Ok(match head {
            "and" => Effect::And(
                rest.iter()
                    .map(|n| self.effect(n))
                    .collect::<Result<_, _>>()?,
            ),
            "not" => {
                self.arity(node, head, rest, 1)?;
                match self.head(&rest[0]) {
                    Some((h, _)) if !is_keyword(h) => Effect::Delete(self.atom(&rest[0])?),
                    _ => {
                        return Err(self.err(
                            &rest[0],
                            "`not` in an effect takes one predicate, e.g. `(not (at ?o ?l))`",
                        ));
                    }
                }
            }
            "when" => {
                self.arity(node, head, rest, 2)?;
                Effect::When(self.condition(&rest[0])?, Box::new(self.effect(&rest[1])?))
            }
            "forall" => {
                self.arity(node, head, rest, 2)?;
                Effect::Forall(self.typed_vars(&rest[0])?, Box::new(self.effect(&rest[1])?))
            }
            "increase" | "decrease" | "assign" => {
                self.arity(node, head, rest, 2)?;
                let op = match head {
                    "increase" => UpdateOp::Increase,
                    "decrease" => UpdateOp::Decrease,
                    _ => UpdateOp::Assign,
                };
                Effect::Update(op, self.atom(&rest[0])?, self.num(&rest[1])?)
            }
            "or" | "exists" | "imply" | "if" | "=" | "<" | "<=" | ">" | ">=" => {
                return Err(self.err(node, format!("`{head}` is not allowed in an effect")));
            }
            _ => Effect::Add(self.atom(node)?),
        })
    }

    pub(crate) fn num(&self, node: &Sexp) -> Result<NumExpr, SyntaxError> {
        match node {
            Sexp::Atom(word, off) => {
                if let Some(v) = word.strip_prefix('?') {
                    self.var_name(node, v)?;
                    return Ok(NumExpr::Var(v.to_string(), *off));
                }
                match word.parse::<f64>() {
                    Ok(n) if n.is_finite() => Ok(NumExpr::Number(n)),
                    _ => Err(self.err(
                        node,
                        format!(
                            "expected a number, `?variable` or `(function ...)`, found `{word}`"
                        ),
                    )),
                }
            }
            Sexp::List(..) => {
                let Some((head, rest)) = self.head(node) else {
                    return Err(self.err(node, "expected a numeric expression"));
                };
                let op = match head {
                    "+" => Some(NumOp::Add),
                    "-" => Some(NumOp::Sub),
                    "*" => Some(NumOp::Mul),
                    "/" => Some(NumOp::Div),
                    _ => None,
                };
                if let Some(op) = op {
                    if op == NumOp::Sub && rest.len() == 1 {
                        let neg = NumExpr::Op(
                            NumOp::Sub,
                            Box::new(NumExpr::Number(0.0)),
                            Box::new(self.num(&rest[0])?),
                        );
                        return Ok(neg);
                    }
                    self.arity(node, head, rest, 2)?;
                    return Ok(NumExpr::Op(
                        op,
                        Box::new(self.num(&rest[0])?),
                        Box::new(self.num(&rest[1])?),
                    ));
                }
                if head == "if" {
                    self.arity(node, head, rest, 3)?;
                    return Ok(NumExpr::If(
                        Box::new(self.condition(&rest[0])?),
                        Box::new(self.num(&rest[1])?),
                        Box::new(self.num(&rest[2])?),
                    ));
                }
                if is_keyword(head) {
                    return Err(self.err(node, format!("`{head}` is not a numeric expression")));
                }
                Ok(NumExpr::Fluent(self.atom(node)?))
            }
        }
    }

    fn is_term(&self, node: &Sexp) -> bool {
        matches!(node, Sexp::Atom(w, _) if w.parse::<f64>().is_err())
    }

    fn atom(&self, node: &Sexp) -> Result<Atom, SyntaxError> {
        let Some((name, rest)) = self.head(node) else {
            return Err(self.err(node, "expected `(name argument ...)`"));
        };
        if is_keyword(name) {
            return Err(self.err(node, format!("`{name}` cannot be used here")));
        }
        if !self.name_ok(name) {
            return Err(self.err(
                node,
                format!("`{name}` is not a valid predicate or function name (kebab-case)"),
            ));
        }
        Ok(Atom {
            name: name.to_string(),
            args: rest
                .iter()
                .map(|n| self.term(n))
                .collect::<Result<_, _>>()?,
            offset: node.offset(),
        })
    }

    fn term(&self, node: &Sexp) -> Result<Term, SyntaxError> {
        match node {
            Sexp::Atom(w, _) => match w.strip_prefix('?') {
                Some(v) => {
                    self.var_name(node, v)?;
                    Ok(Term::Var(v.to_string()))
                }
                None if skillhost_world::validate_id(w).is_ok() && w.parse::<f64>().is_err() => {
                    Ok(Term::Const(w.clone()))
                }
                None => Err(self.err(node, format!("`{w}` is not a `?variable` or an entity id"))),
            },
            Sexp::List(..) => {
                Err(self.err(node, "expected a `?variable` or an entity id, found a list"))
            }
        }
    }

    fn name_ok(&self, w: &str) -> bool {
        if self.pddl {
            is_pddl_name(w)
        } else {
            is_kebab(w)
        }
    }

    fn var_name(&self, node: &Sexp, v: &str) -> Result<(), SyntaxError> {
        if self.name_ok(v) {
            Ok(())
        } else {
            Err(self.err(
                node,
                format!("`?{v}` is not a valid variable name (kebab-case)"),
            ))
        }
    }

    /// `(?a ?b - box ?c - location)`.
    pub(crate) fn typed_vars(&self, node: &Sexp) -> Result<Vec<TypedVar>, SyntaxError> {
        let Sexp::List(items, _) = node else {
            return Err(self.err(node, "expected a variable list like `(?b - box)`"));
        };
        let mut out = Vec::new();
        let mut pending: Vec<String> = Vec::new();
        let mut i = 0;
        while i < items.len() {
            match &items[i] {
                Sexp::Atom(w, _) if w == "-" => {
                    let ty = match items.get(i + 1) {
                        Some(Sexp::Atom(ty, _)) => ty.clone(),
                        // PDDL's `(either t1 t2 ...)`: named by its members, which the
                        // planner's type hierarchy reads back (`Types::is_a`).
                        Some(Sexp::List(l, _))
                            if self.pddl
                                && matches!(l.first(), Some(Sexp::Atom(e, _)) if e == "either") =>
                        {
                            let mut members = Vec::new();
                            for m in &l[1..] {
                                match m {
                                    Sexp::Atom(t, _) if is_pddl_name(t) => members.push(t.as_str()),
                                    other => {
                                        return Err(
                                            self.err(other, "expected a type name in `either`")
                                        );
                                    }
                                }
                            }
                            if members.is_empty() {
                                return Err(
                                    self.err(&items[i + 1], "`either` needs at least one type")
                                );
                            }
                            format!("(either {})", members.join(" "))
                        }
                        _ => return Err(self.err(&items[i], "expected a kind after `-`")),
                    };
                    let ty = &ty;
                    if pending.is_empty() {
                        return Err(self.err(&items[i], "`-` must follow at least one `?variable`"));
                    }
                    out.extend(pending.drain(..).map(|name| TypedVar {
                        name,
                        type_name: ty.clone(),
                    }));
                    i += 2;
                }
                Sexp::Atom(w, _) if w.starts_with('?') => {
                    self.var_name(&items[i], &w[1..])?;
                    pending.push(w[1..].to_string());
                    i += 1;
                }
                other => return Err(self.err(other, "expected `?variable` or `- kind`")),
            }
        }
        if self.pddl {
            out.extend(pending.drain(..).map(|name| TypedVar {
                name,
                type_name: OBJECT_TYPE.into(),
            }));
        }
        if let Some(v) = pending.first() {
            return Err(self.err(node, format!("`?{v}` has no kind: write `?{v} - kind`")));
        }
        if out.is_empty() && !self.pddl {
            return Err(self.err(node, "a quantifier needs at least one variable"));
        }
        Ok(out)
    }
}

fn is_keyword(w: &str) -> bool {
    matches!(
        w,
        "and"
            | "or"
            | "not"
            | "imply"
            | "forall"
            | "exists"
            | "when"
            | "increase"
            | "decrease"
            | "assign"
            | "if"
            | "="
            | "<"
            | "<="
            | ">"
            | ">="
            | "+"
            | "-"
            | "*"
            | "/"
    )
}

/// A PDDL name: a letter, then letters, digits, `-` and `_`.
pub fn is_pddl_name(w: &str) -> bool {
    w.starts_with(|c: char| c.is_ascii_alphabetic())
        && w.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

pub(crate) fn is_kebab(w: &str) -> bool {
    w.starts_with(|c: char| c.is_ascii_lowercase())
        && w.chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_through_display() {
        for src in [
            "(and (robot-at ?l) (not (holding ?o)) (or (empty ?o) (= ?o ?p)))",
            "(forall (?b - box) (imply (at ?b ?l) (empty ?b)))",
            "(< (load ?l) (load-limit ?l))",
            "(exists (?b - box ?c - item) (and))",
        ] {
            assert_eq!(parse_condition(src).unwrap().to_string(), src);
        }
        let e = "(and (holding ?o) (not (at ?o ?l)) (when (on-robot ?l) (decrease (load ?l) 1)) (forall (?b - box) (not (empty ?b))))";
        assert_eq!(parse_effect(e).unwrap().to_string(), e);
        assert_eq!(
            parse_num_expr("(if (on-robot ?l) 1 2)")
                .unwrap()
                .to_string(),
            "(if (on-robot ?l) 1 2)"
        );
        assert_eq!(parse_num_expr("(- 3)").unwrap().to_string(), "(- 0 3)");
    }

    #[test]
    fn rejects_misplaced_forms_with_positions() {
        let e = parse_effect("(and (holding ?o)\n (or (a) (b)))").unwrap_err();
        assert_eq!((e.line, e.column), (2, 2));
        assert!(e.message.contains("`or` is not allowed in an effect"));
        assert!(parse_condition("(increase (load ?l) 1)").is_err());
        assert!(
            parse_condition("(not)")
                .unwrap_err()
                .message
                .contains("takes 1 argument")
        );
        assert!(
            parse_condition("(forall (?b) (a ?b))")
                .unwrap_err()
                .message
                .contains("has no kind")
        );
        assert!(parse_num_expr("(load ?l) x").is_err());
        assert!(parse_num_expr("nan").is_err());
        assert!(parse_condition("(Robot-At ?l)").is_err());
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let deep = |open: &str, inner: &str| open.repeat(100_000) + inner + &")".repeat(100_000);
        let limit = format!("nesting deeper than {} levels", crate::MAX_DEPTH);
        for e in [
            parse_condition(&deep("(and ", "")).unwrap_err(),
            parse_condition(&deep("(not ", "(hand-empty)")).unwrap_err(),
            parse_effect(&deep("(and ", "")).unwrap_err(),
            parse_effect(&deep("(when (hand-empty) ", "(hand-empty)")).unwrap_err(),
            parse_num_expr(&deep("(+ 1 ", "1")).unwrap_err(),
            parse_num_expr(&deep("(- ", "1")).unwrap_err(),
        ] {
            assert!(e.message.contains(&limit), "{e}");
        }
    }

    #[test]
    fn nesting_just_under_the_limit_parses() {
        // 63 `not`s around one predicate: 64 lists.
        let n = crate::MAX_DEPTH - 1;
        let src = "(not ".repeat(n) + "(hand-empty)" + &")".repeat(n);
        assert_eq!(parse_condition(&src).unwrap().to_string(), src);
        let src = "(+ 1 ".repeat(n) + "(load ?l)" + &")".repeat(n);
        assert_eq!(parse_num_expr(&src).unwrap().to_string(), src);
    }
}
