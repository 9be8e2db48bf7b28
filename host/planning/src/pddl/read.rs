//! Reading a PDDL domain and problem into the planner's [`Domain`], [`Problem`] and
//! [`Goal`].
//!
//! The fragment: `:strips`, `:typing` (with `either` for parameters, predicate arguments
//! and quantified variables), `:equality`,
//! `:negative-preconditions`, `:disjunctive-preconditions`, `:existential-` and
//! `:universal-preconditions` (`:quantified-preconditions`), `:conditional-effects`
//! (`forall`/`when` in effects), `:adl`, numeric fluents (`:numeric-fluents`,
//! `:fluents`) with `increase`/`decrease`/`assign` and comparisons, `:action-costs`,
//! `:constants`, and any linear `:metric` (`minimize`/`maximize` a linear combination of
//! fluents and `(total-time)`; `(total-cost)` the common case). Types may be declared in
//! any order. Predicates and functions take at most [`MAX_ARITY`](crate::MAX_ARITY)
//! arguments. PDDL is case-insensitive: names are read in lower case. Without a metric
//! every action costs 1 (the plan's length). Durative actions, derived predicates,
//! timed initial literals, preferences and constraints are refused by name.

use crate::domain::{Action, Domain};
use crate::goal::{Goal, check_action};
use crate::problem::{Object, Problem, Symbol};
use crate::state::key;
use crate::types::Types;
use skillhost_domain::{
    Atom, Effect, NumExpr, NumOp, OBJECT_TYPE, PddlReader, Sexp, SyntaxError, TOTAL_COST, Term,
    UpdateOp, is_pddl_name, read_sexp,
};

/// What a plan's cost is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Metric {
    /// `(:metric minimize (total-cost))`: the actions' `(increase (total-cost) ..)`.
    TotalCost,
    /// No metric: the number of actions.
    PlanLength,
    /// Another linear metric, e.g. `minimize (+ (* 4 (total-time)) (fuel-used))`: each
    /// action costs what its numeric effects add to it.
    Expression(String),
}

/// A domain and problem read from PDDL.
#[derive(Debug, Clone)]
pub struct PddlTask {
    /// The domain's name.
    pub domain_name: String,
    /// The problem's name.
    pub problem_name: String,
    /// The actions.
    pub domain: Domain,
    /// Objects (the domain's constants and the problem's objects) and the initial state.
    pub problem: Problem,
    /// The goal.
    pub goal: Goal,
    /// What the plan's cost is.
    pub metric: Metric,
}

/// Why a PDDL file could not be read: the file, where, and what.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}:{column}: {message}")]
pub struct PddlError {
    /// The file's name as given.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// The requirements the reader understands.
const SUPPORTED: &[&str] = &[
    ":strips",
    ":typing",
    ":equality",
    ":negative-preconditions",
    ":disjunctive-preconditions",
    ":existential-preconditions",
    ":universal-preconditions",
    ":quantified-preconditions",
    ":conditional-effects",
    ":adl",
    ":numeric-fluents",
    ":fluents",
    ":action-costs",
];

/// Requirements of features the planner does not have, with what to call them.
const UNSUPPORTED: &[(&str, &str)] = &[
    (":durative-actions", "durative actions"),
    (":duration-inequalities", "duration inequalities"),
    (":continuous-effects", "continuous effects"),
    (":derived-predicates", "derived predicates"),
    (":timed-initial-literals", "timed initial literals"),
    (":preferences", "preferences"),
    (":constraints", "state-trajectory constraints"),
    (":object-fluents", "object fluents"),
];

/// One file being read: its name, its (lower-cased) text and a formula reader on it.
struct File<'s> {
    name: &'s str,
    reader: PddlReader<'s>,
}

impl File<'_> {
    fn err(&self, node: &Sexp, message: impl Into<String>) -> PddlError {
        self.wrap(self.reader.error(node, message))
    }

    fn wrap(&self, e: SyntaxError) -> PddlError {
        PddlError {
            file: self.name.to_string(),
            line: e.line,
            column: e.column,
            message: e.message,
        }
    }

    /// `(define (<what> NAME) sections...)`: the name and the sections.
    fn define<'n>(&self, root: &'n Sexp, what: &str) -> Result<(String, &'n [Sexp]), PddlError> {
        let Sexp::List(items, _) = root else {
            return Err(self.err(root, "expected `(define ...)`"));
        };
        match items.as_slice() {
            [Sexp::Atom(d, _), Sexp::List(head, h), rest @ ..] if d == "define" => {
                match head.as_slice() {
                    [Sexp::Atom(w, _), Sexp::Atom(name, _)] if w == what => {
                        Ok((name.clone(), rest))
                    }
                    _ => Err(self.err(
                        &Sexp::List(head.clone(), *h),
                        format!("expected `({what} NAME)`"),
                    )),
                }
            }
            _ => Err(self.err(root, format!("expected `(define ({what} NAME) ...)`"))),
        }
    }

    /// A section `(:keyword items...)`: the keyword and the items.
    fn section<'n>(&self, node: &'n Sexp) -> Result<(&'n str, &'n [Sexp]), PddlError> {
        match node {
            Sexp::List(items, _) => match items.split_first() {
                Some((Sexp::Atom(k, _), rest)) if k.starts_with(':') => Ok((k.as_str(), rest)),
                _ => Err(self.err(node, "expected a section like `(:predicates ...)`")),
            },
            Sexp::Atom(..) => Err(self.err(node, "expected a section like `(:predicates ...)`")),
        }
    }

    fn name(&self, node: &Sexp) -> Result<String, PddlError> {
        match node {
            Sexp::Atom(w, _) if is_pddl_name(w) => Ok(w.clone()),
            _ => Err(self.err(node, "expected a name")),
        }
    }

    /// `a b - t c - u d`: names with their types (untyped ones are `object`s).
    fn typed_names(&self, items: &[Sexp]) -> Result<Vec<(String, String, usize)>, PddlError> {
        let mut out = Vec::new();
        let mut pending: Vec<(String, usize)> = Vec::new();
        let mut i = 0;
        while i < items.len() {
            match &items[i] {
                Sexp::Atom(w, _) if w == "-" => {
                    let ty = match items.get(i + 1) {
                        Some(Sexp::List(l, _)) if matches!(l.first(), Some(Sexp::Atom(e, _)) if e == "either") =>
                        {
                            return Err(self.err(
                                &items[i + 1],
                                "`either` is for parameters, predicates and quantified variables; a type or object under several types is not supported",
                            ));
                        }
                        Some(n) => self.name(n)?,
                        None => return Err(self.err(&items[i], "expected a type after `-`")),
                    };
                    if pending.is_empty() {
                        return Err(self.err(&items[i], "`-` must follow at least one name"));
                    }
                    out.extend(pending.drain(..).map(|(n, o)| (n, ty.clone(), o)));
                    i += 2;
                }
                n => {
                    pending.push((self.name(n)?, n.offset()));
                    i += 1;
                }
            }
        }
        out.extend(
            pending
                .into_iter()
                .map(|(n, o)| (n, OBJECT_TYPE.to_string(), o)),
        );
        Ok(out)
    }

    /// `(name ?a - t ...)` in `:predicates` / `:functions`.
    fn signature(&self, node: &Sexp) -> Result<Symbol, PddlError> {
        let Sexp::List(items, off) = node else {
            return Err(self.err(node, "expected `(name ?arg - type ...)`"));
        };
        let Some((head, rest)) = items.split_first() else {
            return Err(self.err(node, "expected `(name ?arg - type ...)`"));
        };
        let name = self.name(head)?;
        let vars = if rest.is_empty() {
            Vec::new()
        } else {
            self.reader
                .typed_vars(&Sexp::List(rest.to_vec(), *off))
                .map_err(|e| self.wrap(e))?
        };
        Ok((name, vars.into_iter().map(|v| v.type_name).collect()))
    }
}

/// What the domain file says, before the problem's objects are known.
struct DomainFile {
    name: String,
    types: Types,
    constants: Vec<(String, String, usize)>,
    predicates: Vec<Symbol>,
    functions: Vec<Symbol>,
    /// Where each predicate and function was declared (name, offset).
    declared_at: Vec<(String, usize)>,
    /// Actions with their cost terms still apart (the metric decides).
    actions: Vec<(Action, Vec<NumExpr>, usize)>,
}

fn read_domain(f: &File, root: &Sexp) -> Result<DomainFile, PddlError> {
    let (name, sections) = f.define(root, "domain")?;
    let mut d = DomainFile {
        name,
        types: Types::new(OBJECT_TYPE),
        constants: Vec::new(),
        predicates: Vec::new(),
        functions: Vec::new(),
        declared_at: Vec::new(),
        actions: Vec::new(),
    };
    for s in sections {
        let (keyword, items) = f.section(s)?;
        match keyword {
            ":requirements" => {
                for r in items {
                    let Sexp::Atom(w, _) = r else {
                        return Err(f.err(r, "expected a requirement like `:typing`"));
                    };
                    if let Some((_, what)) = UNSUPPORTED.iter().find(|(r, _)| r == w) {
                        return Err(f.err(
                            r,
                            format!("{what} (`{w}`) are not supported: the planner plans instantaneous actions over predicates and numeric fluents"),
                        ));
                    }
                    if !SUPPORTED.contains(&w.as_str()) {
                        return Err(f.err(
                            r,
                            format!(
                                "requirement `{w}` is not supported (supported: {})",
                                SUPPORTED.join(" ")
                            ),
                        ));
                    }
                }
            }
            ":types" => declare_types(f, &mut d.types, f.typed_names(items)?)?,
            ":constants" => d.constants.extend(f.typed_names(items)?),
            ":predicates" => {
                for p in items {
                    let sig = f.signature(p)?;
                    if d.predicates.iter().any(|(n, _)| *n == sig.0) {
                        return Err(f.err(p, format!("predicate `{}` is declared twice", sig.0)));
                    }
                    d.declared_at.push((sig.0.clone(), p.offset()));
                    d.predicates.push(sig);
                }
            }
            ":functions" => {
                let mut i = 0;
                while i < items.len() {
                    match &items[i] {
                        // `- number` after a function (or a group of them).
                        Sexp::Atom(w, _) if w == "-" => i += 2,
                        p => {
                            let sig = f.signature(p)?;
                            if sig.0 != TOTAL_COST {
                                d.declared_at.push((sig.0.clone(), p.offset()));
                                d.functions.push(sig);
                            }
                            i += 1;
                        }
                    }
                }
            }
            ":action" => d.actions.push(read_action(f, s, items)?),
            ":durative-action" => {
                return Err(f.err(s, "durative actions (`:durative-action`) are not supported: the planner plans instantaneous actions"));
            }
            ":derived" => {
                return Err(f.err(s, "derived predicates (`:derived`) are not supported"));
            }
            other => {
                return Err(f.err(
                    s,
                    format!("section `{other}` is not supported (only :requirements, :types, :constants, :predicates, :functions, :action)"),
                ));
            }
        }
    }
    for (name, args) in d.predicates.iter().chain(&d.functions) {
        if let Some(a) = args.iter().find(|a| !d.types.contains(a)) {
            let at = d
                .declared_at
                .iter()
                .find(|(n, _)| n == name)
                .map_or(0, |(_, o)| *o);
            return Err(f.err(
                &Sexp::Atom(String::new(), at),
                format!("`{name}`: unknown type `{a}`"),
            ));
        }
    }
    Ok(d)
}

/// Declares `(kind, parent)` pairs in any order: a type may be used as a parent before
/// (or without) its own declaration, which puts it under `object`.
fn declare_types(
    f: &File,
    types: &mut Types,
    pairs: Vec<(String, String, usize)>,
) -> Result<(), PddlError> {
    let mut parent_of: Vec<(String, String, usize)> = Vec::new();
    for (kind, parent, off) in pairs {
        if kind == OBJECT_TYPE {
            continue;
        }
        match parent_of.iter().find(|(k, ..)| *k == kind) {
            Some((_, p, _)) if *p == parent => {}
            Some((_, p, _)) => {
                return Err(f.err(
                    &Sexp::Atom(kind.clone(), off),
                    format!("type `{kind}` is declared under `{p}` and under `{parent}`"),
                ));
            }
            None => parent_of.push((kind, parent, off)),
        }
    }
    // Parents only used as such are objects.
    let implicit: Vec<(String, String, usize)> = parent_of
        .iter()
        .filter(|(_, p, _)| {
            p != OBJECT_TYPE && !types.contains(p) && !parent_of.iter().any(|(k, ..)| k == p)
        })
        .map(|(_, p, off)| (p.clone(), OBJECT_TYPE.to_string(), *off))
        .collect();
    for i in implicit {
        if !parent_of.iter().any(|(k, ..)| *k == i.0) {
            parent_of.push(i);
        }
    }
    // Parents first; what is left when nothing more can be placed is a cycle.
    while !parent_of.is_empty() {
        let before = parent_of.len();
        let mut rest = Vec::new();
        for (kind, parent, off) in parent_of {
            if types.contains(&parent) {
                types
                    .define(&kind, &parent)
                    .map_err(|e| f.err(&Sexp::Atom(kind.clone(), off), e))?;
            } else {
                rest.push((kind, parent, off));
            }
        }
        if rest.len() == before {
            let (kind, parent, off) = &rest[0];
            return Err(f.err(
                &Sexp::Atom(kind.clone(), *off),
                format!("type `{kind}` is below itself (through `{parent}`)"),
            ));
        }
        parent_of = rest;
    }
    Ok(())
}

fn read_action(
    f: &File,
    node: &Sexp,
    items: &[Sexp],
) -> Result<(Action, Vec<NumExpr>, usize), PddlError> {
    let Some((name, rest)) = items.split_first() else {
        return Err(f.err(node, "expected `(:action NAME :parameters ...)`"));
    };
    let name = f.name(name)?;
    let mut params = Vec::new();
    let mut pre = skillhost_domain::Condition::And(Vec::new());
    let mut effect = Effect::And(Vec::new());
    let mut i = 0;
    while i < rest.len() {
        let (Sexp::Atom(k, _), Some(value)) = (&rest[i], rest.get(i + 1)) else {
            return Err(f.err(
                &rest[i],
                "expected `:parameters`, `:precondition` or `:effect` and a value",
            ));
        };
        match k.as_str() {
            ":parameters" => {
                params = match value {
                    Sexp::List(v, _) if v.is_empty() => Vec::new(),
                    v => f
                        .reader
                        .typed_vars(v)
                        .map_err(|e| f.wrap(e))?
                        .into_iter()
                        .map(|v| (v.name, v.type_name))
                        .collect(),
                }
            }
            ":precondition" => {
                pre = match value {
                    Sexp::List(v, _) if v.is_empty() => pre,
                    v => f.reader.condition(v).map_err(|e| f.wrap(e))?,
                }
            }
            ":effect" => effect = f.reader.effect(value).map_err(|e| f.wrap(e))?,
            other => return Err(f.err(&rest[i], format!("`{other}` is not an action keyword"))),
        }
        i += 2;
    }
    let mut costs = Vec::new();
    let effect = split_cost(f, node, effect, None, &mut costs)?;
    Ok((
        Action {
            name,
            version: "pddl".into(),
            params,
            pre,
            effect,
            cost: NumExpr::Number(1.0),
        },
        costs,
        node.offset(),
    ))
}

/// `effect` without its `(increase (total-cost) x)` parts, which go to `costs` (each
/// as `(if guard x 0)` under a `when`).
fn split_cost(
    f: &File,
    node: &Sexp,
    effect: Effect,
    guard: Option<&skillhost_domain::Condition>,
    costs: &mut Vec<NumExpr>,
) -> Result<Effect, PddlError> {
    let is_cost = |a: &Atom| a.name == TOTAL_COST;
    Ok(match effect {
        Effect::And(es) => Effect::And(
            es.into_iter()
                .map(|e| split_cost(f, node, e, guard, costs))
                .collect::<Result<_, _>>()?,
        ),
        Effect::Update(UpdateOp::Increase, a, n) if is_cost(&a) => {
            costs.push(match guard {
                None => n,
                Some(c) => NumExpr::If(
                    Box::new(c.clone()),
                    Box::new(n),
                    Box::new(NumExpr::Number(0.0)),
                ),
            });
            Effect::And(Vec::new())
        }
        Effect::Update(_, a, _) if is_cost(&a) => {
            return Err(f.err(node, "total-cost may only be increased"));
        }
        Effect::When(c, e) => {
            let inner = match guard {
                None => c.clone(),
                Some(g) => skillhost_domain::Condition::And(vec![g.clone(), c.clone()]),
            };
            let e = split_cost(f, node, *e, Some(&inner), costs)?;
            Effect::When(c, Box::new(e))
        }
        Effect::Forall(vars, e) => {
            let mut inner = Vec::new();
            let e = split_cost(f, node, *e, guard, &mut inner)?;
            if !inner.is_empty() {
                return Err(f.err(
                    node,
                    "an increase of total-cost inside `forall` is not supported",
                ));
            }
            Effect::Forall(vars, Box::new(e))
        }
        other => other,
    })
}

/// The sum of `terms` as a balanced tree: an action may have any number of cost
/// increases in one flat `and`, and a chain would nest as deep as there are terms (the
/// passes over a `NumExpr` recurse per level); balanced, it nests log2(n).
fn sum(mut terms: Vec<NumExpr>) -> NumExpr {
    if terms.len() <= 1 {
        return terms.pop().unwrap_or(NumExpr::Number(0.0));
    }
    let right = terms.split_off(terms.len() / 2);
    NumExpr::Op(NumOp::Add, Box::new(sum(terms)), Box::new(sum(right)))
}

/// Reads a domain and a problem (`(name, text)` each; names are for error messages).
pub fn read_pddl(domain: (&str, &str), problem: (&str, &str)) -> Result<PddlTask, PddlError> {
    let dsrc = domain.1.to_ascii_lowercase();
    let psrc = problem.1.to_ascii_lowercase();
    let df = File {
        name: domain.0,
        reader: PddlReader::new(&dsrc),
    };
    let pf = File {
        name: problem.0,
        reader: PddlReader::new(&psrc),
    };
    let droot = read_sexp(&dsrc).map_err(|e| df.wrap(e))?;
    let proot = read_sexp(&psrc).map_err(|e| pf.wrap(e))?;
    let d = read_domain(&df, &droot)?;
    let (problem_name, sections) = pf.define(&proot, "problem")?;

    let mut objects: Vec<(String, String, usize)> = d.constants.clone();
    let (mut init, mut goal, mut metric) = (None, None, Metric::PlanLength);
    let mut weights = None;
    for s in sections {
        let (keyword, items) = pf.section(s)?;
        match keyword {
            ":domain" => match items {
                [Sexp::Atom(n, _)] if *n == d.name => {}
                _ => {
                    return Err(pf.err(s, format!("this problem is not for domain `{}`", d.name)));
                }
            },
            ":requirements" => {}
            ":objects" => {
                for (id, kind, off) in pf.typed_names(items)? {
                    match objects.iter().find(|(o, ..)| *o == id) {
                        Some((_, k, _)) if *k == kind => {}
                        Some(_) => {
                            return Err(pf.err(
                                &Sexp::Atom(id.clone(), off),
                                format!("object `{id}` is declared twice"),
                            ));
                        }
                        None => objects.push((id, kind, off)),
                    }
                }
            }
            ":init" => init = Some(items),
            ":goal" => match items {
                [g] => goal = Some(g),
                _ => return Err(pf.err(s, "`:goal` takes one condition")),
            },
            ":metric" => match items {
                [Sexp::Atom(m, _), Sexp::List(f, _)]
                    if m == "minimize"
                        && matches!(f.as_slice(), [Sexp::Atom(t, _)] if t == TOTAL_COST) =>
                {
                    metric = Metric::TotalCost;
                }
                [Sexp::Atom(m, _), e] if m == "minimize" || m == "maximize" => {
                    let expr = pf.reader.num(e).map_err(|e| pf.wrap(e))?;
                    let w = super::metric::Weights::new(&expr, m == "minimize")
                        .map_err(|why| pf.err(e, why))?;
                    metric = Metric::Expression(format!("{m} {expr}"));
                    weights = Some((w, s));
                }
                _ => {
                    return Err(pf.err(
                        s,
                        "expected `(:metric minimize EXPRESSION)` or `(:metric maximize EXPRESSION)`",
                    ));
                }
            },
            ":length" => {}
            ":constraints" => {
                return Err(pf.err(
                    s,
                    "state-trajectory constraints (`:constraints`) are not supported",
                ));
            }
            other => return Err(pf.err(s, format!("section `{other}` is not supported"))),
        }
    }
    for (id, kind, off) in &objects {
        if !d.types.contains(kind) {
            return Err(pf.err(
                &Sexp::Atom(id.clone(), *off),
                format!("object `{id}`: unknown type `{kind}`"),
            ));
        }
    }
    let mut p = Problem::new(
        d.types.clone(),
        d.predicates.clone(),
        d.functions.clone(),
        objects
            .iter()
            .map(|(id, kind, _)| Object {
                id: id.clone(),
                kind: kind.clone(),
            })
            .collect(),
    )
    .map_err(|e| pf.err(&proot, e.to_string()))?;
    p.add_unions(&unions_in(&dsrc));
    let mut actions = Vec::new();
    for (mut a, costs, off) in d.actions {
        a.cost = match (&metric, &weights) {
            (Metric::TotalCost, _) => sum(costs),
            (Metric::Expression(_), Some((w, node))) => w
                .cost(&a.name, &a.effect, &costs)
                .map_err(|why| pf.err(node, why))?,
            _ => NumExpr::Number(1.0),
        };
        check_action(&p, &a).map_err(|e| {
            df.err(
                &Sexp::Atom(String::new(), off),
                format!("action `{}`: {e}", a.name),
            )
        })?;
        actions.push(a);
    }
    for fact in init.unwrap_or(&[]) {
        read_init(&pf, &mut p, fact)?;
    }
    let Some(goal_node) = goal else {
        return Err(pf.err(&proot, "the problem has no `:goal`"));
    };
    let condition = pf.reader.condition(goal_node).map_err(|e| pf.wrap(e))?;
    let text = condition.to_string();
    let goal = Goal::check(condition, &text, &p).map_err(|e| pf.err(goal_node, e.to_string()))?;
    Ok(PddlTask {
        domain_name: d.name,
        problem_name,
        domain: Domain {
            actions,
            excluded: Vec::new(),
        },
        problem: p,
        goal,
        metric,
    })
}

/// The `(either …)` types a (lower-cased) domain text uses, named as the reader names
/// them.
fn unions_in(src: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = src;
    while let Some(i) = rest.find("(either") {
        let after = &rest[i + "(either".len()..];
        let Some(end) = after.find(')') else { break };
        let members: Vec<&str> = after[..end].split_whitespace().collect();
        if !members.is_empty() && !after[..end].contains('(') {
            out.push(format!("(either {})", members.join(" ")));
        }
        rest = &after[end..];
    }
    Types::unions(out.iter().map(String::as_str))
}

/// One fact of `:init`: `(p a b)` or `(= (f a) 3)`.
fn read_init(f: &File, p: &mut Problem, node: &Sexp) -> Result<(), PddlError> {
    let ground = |p: &Problem, a: &Atom, function: bool| -> Result<u64, PddlError> {
        let sym = if function {
            p.func(&a.name)
        } else {
            p.pred(&a.name)
        }
        .ok_or_else(|| {
            let what = if function { "function" } else { "predicate" };
            f.err(node, format!("unknown {what} `{}`", a.name))
        })?;
        let want = p.signature(&a.name, function).map_or(0, <[String]>::len);
        if want != a.args.len() {
            return Err(f.err(
                node,
                format!(
                    "`{}` takes {want} argument(s), found {}",
                    a.name,
                    a.args.len()
                ),
            ));
        }
        let mut args = Vec::new();
        for t in &a.args {
            match t {
                Term::Const(c) => args.push(
                    p.object(c)
                        .ok_or_else(|| f.err(node, format!("unknown object `{c}`")))?,
                ),
                Term::Var(v) => {
                    return Err(f.err(node, format!("`?{v}`: the initial state has no variables")));
                }
            }
        }
        Ok(key(sym, &args))
    };
    let cond = f.reader.condition(node).map_err(|e| f.wrap(e))?;
    match cond {
        skillhost_domain::Condition::Atom(a) => {
            let k = ground(p, &a, false)?;
            p.init.add(k);
        }
        skillhost_domain::Condition::Compare(
            skillhost_domain::CmpOp::Eq,
            NumExpr::Fluent(a),
            NumExpr::Number(v),
        ) => {
            if a.name != TOTAL_COST {
                let k = ground(p, &a, true)?;
                p.init.set(k, v);
            }
        }
        _ => {
            return Err(f.err(
                node,
                "expected a fact `(p a ...)` or `(= (f a ...) number)`",
            ));
        }
    }
    Ok(())
}
