//! Checking a task against the skill library and the world model it starts from, before
//! anything moves: skills, parameters, entities, kinds, queries, loop variables, the
//! conditions of `if` and `repeat-until`, and that every `repeat-until` can end.

use crate::error::TaskError;
use crate::file::{ArgSpec, Foreach, If, Node, Repeat, Step, Task, TaskCondition};
use crate::library::Library;
use crate::query::EntityQuery;
use skillhost_domain::{Condition, Effect, NUMBER_TYPE, TypedVar};
use skillhost_planning::{Goal, Problem};
use skillhost_world::View;
use std::collections::BTreeSet;

/// A loop variable in scope: its name and the kind its query runs over (if it names one).
pub(crate) type Scope = Vec<(String, Option<String>)>;

struct Checker<'a> {
    task: &'a Task,
    library: &'a Library,
    world: &'a dyn View,
    /// The planning view of the world, built when a condition needs it.
    problem: Option<Problem>,
}

impl Task {
    /// Checks every step against the skill library and the world model the task starts
    /// from: the skill is loaded, every parameter is given exactly once with a value of
    /// its type, entity ids exist with a fitting kind, queries name known kinds and
    /// locations, loop variables are bound, conditions name known predicates and
    /// entities, and each `repeat-until` has a step that can change its condition.
    pub fn check(&self, library: &Library, world: &dyn View) -> Result<(), TaskError> {
        let mut c = Checker {
            task: self,
            library,
            world,
            problem: None,
        };
        c.nodes(&self.steps, &mut Vec::new())
    }
}

impl Checker<'_> {
    fn err(&self, line: usize, number: &str, skill: &str, message: String) -> TaskError {
        step_error(self.task, line, number, skill, message)
    }

    fn nodes(&mut self, nodes: &[Node], scope: &mut Scope) -> Result<(), TaskError> {
        for n in nodes {
            match n {
                Node::Step(s) => self.step(s, scope)?,
                Node::Foreach(f) => self.foreach(f, scope)?,
                Node::If(i) => self.branch(i, scope)?,
                Node::Repeat(r) => self.repeat(r, scope)?,
            }
        }
        Ok(())
    }

    fn foreach(&mut self, f: &Foreach, scope: &mut Scope) -> Result<(), TaskError> {
        let task = self.task;
        let err = |m: String| step_error(task, f.line, &f.number, "foreach", m);
        if scope.iter().any(|(v, _)| *v == f.var) {
            return Err(err(format!(
                "`?{}` is already bound by an enclosing `foreach`; choose another name",
                f.var
            )));
        }
        self.query("foreach", &f.query, scope, None).map_err(err)?;
        scope.push((f.var.clone(), f.query.kind.clone()));
        let r = self.nodes(&f.body, scope);
        scope.pop();
        r
    }

    fn branch(&mut self, i: &If, scope: &mut Scope) -> Result<(), TaskError> {
        self.condition(&i.condition, scope)
            .map_err(|m| self.err(i.line, &i.number, "if", format!("`if`: {m}")))?;
        self.nodes(&i.then, scope)?;
        self.nodes(&i.otherwise, scope)
    }

    fn repeat(&mut self, r: &Repeat, scope: &mut Scope) -> Result<(), TaskError> {
        let task = self.task;
        let err = |m: String| step_error(task, r.line, &r.number, "repeat-until", m);
        self.condition(&r.until, scope)
            .map_err(|m| err(format!("`repeat-until`: {m}")))?;
        // A body whose skills all declare effects, none of which touches the
        // condition, can never make it hold: the loop would only run into `max`.
        let mut read = BTreeSet::new();
        r.until.condition.symbols(&mut read);
        let mut skills = Vec::new();
        skills_in(&r.body, &mut skills);
        let mut written = BTreeSet::new();
        let mut undeclared = false;
        for s in &skills {
            match self.library.get(s) {
                Some(skill) if skill.descriptor().effects != Effect::And(Vec::new()) => {
                    skill.descriptor().effects.symbols(&mut written);
                }
                // A skill without declared effects (a sensing skill) may correct the
                // model in any way; a missing one is reported below.
                _ => undeclared = true,
            }
        }
        if !undeclared && !read.is_empty() && read.is_disjoint(&written) {
            return Err(err(format!(
                "this loop cannot end: its condition reads {}, and no step in its body changes {} (the body's skills change: {})",
                list(&read),
                if read.len() == 1 { "it" } else { "any of them" },
                if written.is_empty() {
                    "nothing".to_string()
                } else {
                    list(&written)
                }
            )));
        }
        self.nodes(&r.body, scope)
    }

    /// Checks `c` against the world model, with the loop variables in scope standing for
    /// any entity of their kind.
    fn condition(&mut self, c: &TaskCondition, scope: &Scope) -> Result<(), String> {
        if self.problem.is_none() {
            self.problem = Some(Problem::from_world(self.world).map_err(|e| e.to_string())?);
        }
        let problem = self.problem.as_ref().expect("built above");
        let root = problem.types.root().to_string();
        let vars: Vec<TypedVar> = scope
            .iter()
            .map(|(name, kind)| TypedVar {
                name: name.clone(),
                type_name: kind.clone().unwrap_or_else(|| root.clone()),
            })
            .collect();
        let wrapped = if vars.is_empty() {
            c.condition.clone()
        } else {
            Condition::Forall(vars, Box::new(c.condition.clone()))
        };
        Goal::check(wrapped, &c.source, problem)
            .map(|_| ())
            .map_err(|e| match e {
                skillhost_planning::PlanError::Goal(m) => {
                    m.replace("forall or exists", "forall, exists or foreach")
                }
                other => other.to_string(),
            })
    }

    /// Checks a query's kind and location; `name` is the parameter (or `foreach`), and
    /// `want` the kind the parameter needs.
    fn query(
        &self,
        name: &str,
        q: &EntityQuery,
        scope: &Scope,
        want: Option<&str>,
    ) -> Result<(), String> {
        let kinds = self.world.kinds();
        if let Some(k) = &q.kind {
            if !kinds.contains(k) {
                return Err(format!("`{name}`: unknown kind `{k}`"));
            }
            if let Some(want) = want
                && !kinds.is_a(k, want)
            {
                return Err(format!("`{name}`: a `{k}` is not a `{want}`"));
            }
        }
        match q.at.as_deref() {
            Some(at) if at.starts_with('?') => {
                let var = &at[1..];
                match scope.iter().rev().find(|(v, _)| v == var) {
                    None => {
                        return Err(format!(
                            "`{name}.at`: `{at}` is not bound by an enclosing `foreach`"
                        ));
                    }
                    Some((_, Some(kind))) if !kinds.is_a(kind, "location") => {
                        return Err(format!(
                            "`{name}.at`: `{at}` runs over `{kind}`s, which are not locations"
                        ));
                    }
                    Some(_) => {}
                }
            }
            Some(at) if self.world.get(at).is_none() => {
                return Err(format!("`{name}`: no location `{at}` in the world model"));
            }
            _ => {}
        }
        Ok(())
    }

    fn step(&self, step: &Step, scope: &Scope) -> Result<(), TaskError> {
        let err = |message: String| self.err(step.line, &step.number, &step.skill, message);
        let world = self.world;
        let Some(skill) = self.library.get(&step.skill) else {
            return Err(err(format!(
                "no skill `{}` is loaded (loaded: {})",
                step.skill,
                self.library.names().join(", ")
            )));
        };
        let params = &skill.descriptor().descriptor.parameters;
        for (name, _) in &step.args {
            if !params.iter().any(|p| &p.name == name) {
                let names: Vec<_> = params.iter().map(|p| p.name.as_str()).collect();
                return Err(err(format!(
                    "`{}` has no parameter `{name}` (parameters: {})",
                    step.skill,
                    names.join(", ")
                )));
            }
        }
        for p in params {
            let Some((_, spec)) = step.args.iter().find(|(n, _)| n == &p.name) else {
                return Err(err(format!(
                    "missing `{}` ({}: {})",
                    p.name, p.type_name, p.description
                )));
            };
            let number = p.type_name == NUMBER_TYPE;
            match spec {
                ArgSpec::Open if number => {
                    return Err(err(format!(
                        "`{}` is a number and cannot be left open",
                        p.name
                    )));
                }
                ArgSpec::Open => {}
                ArgSpec::Number(x) if number && x.is_finite() => {}
                ArgSpec::Number(x) if number => {
                    return Err(err(format!("`{}` = {x} is not finite", p.name)));
                }
                _ if number => {
                    return Err(err(format!("`{}` must be a number", p.name)));
                }
                ArgSpec::Number(_) => {
                    return Err(err(format!(
                        "`{}` must be an entity of kind `{}`, not a number",
                        p.name, p.type_name
                    )));
                }
                ArgSpec::Entity(id) => match world.get(id) {
                    None => {
                        return Err(err(format!(
                            "`{}`: no entity `{id}` in the world model",
                            p.name
                        )));
                    }
                    Some(e) if !world.kinds().is_a(&e.kind, &p.type_name) => {
                        return Err(err(format!(
                            "`{}`: `{id}` is a `{}`, not a `{}`",
                            p.name, e.kind, p.type_name
                        )));
                    }
                    Some(_) => {}
                },
                ArgSpec::Var(v) => match scope.iter().rev().find(|(n, _)| n == v) {
                    None => {
                        let bound: Vec<String> =
                            scope.iter().map(|(n, _)| format!("`?{n}`")).collect();
                        return Err(err(format!(
                            "`{}`: `?{v}` is not bound by an enclosing `foreach` ({})",
                            p.name,
                            if bound.is_empty() {
                                "none is".to_string()
                            } else {
                                format!("bound: {}", bound.join(", "))
                            }
                        )));
                    }
                    Some((_, Some(kind))) if !world.kinds().is_a(kind, &p.type_name) => {
                        return Err(err(format!(
                            "`{}`: `?{v}` runs over `{kind}`s, not `{}`s",
                            p.name, p.type_name
                        )));
                    }
                    Some(_) => {}
                },
                ArgSpec::Query(q) => self
                    .query(&p.name, q, scope, Some(&p.type_name))
                    .map_err(err)?,
            }
        }
        Ok(())
    }
}

fn step_error(task: &Task, line: usize, number: &str, skill: &str, message: String) -> TaskError {
    TaskError::Step {
        path: task.path.clone(),
        line,
        step: number.to_string(),
        skill: skill.to_string(),
        message,
    }
}

/// "`at`, `load`".
fn list(names: &BTreeSet<String>) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The skills called anywhere in `nodes`.
fn skills_in<'a>(nodes: &'a [Node], out: &mut Vec<&'a str>) {
    for n in nodes {
        match n {
            Node::Step(s) => out.push(&s.skill),
            Node::Foreach(f) => skills_in(&f.body, out),
            Node::If(i) => {
                skills_in(&i.then, out);
                skills_in(&i.otherwise, out);
            }
            Node::Repeat(r) => skills_in(&r.body, out),
        }
    }
}
