//! Binding the parameters a task step leaves open (`"?"`): candidates are the entities
//! for which the skill's declarative preconditions hold in the world model now; of those,
//! the one with which most of the following steps replay in the planning model wins (the
//! first in id order on ties).

use crate::condition::Env;
use crate::file::{ArgSpec, Node, Step};
use crate::library::Library;
use skillhost_planning::{Domain, PlanStep, Problem, bindings, replay};
use skillhost_runtime::{ArgValue, Argument, Context};

/// The following steps that can be replayed in the model: skill calls whose arguments
/// are all entity ids (or loop variables bound in `env`), up to the first that is not.
fn lookahead(rest: &[Node], env: &Env) -> Vec<PlanStep> {
    rest.iter()
        .map_while(|n| {
            let Node::Step(s) = n else { return None };
            let args: Option<Vec<(String, String)>> = s
                .args
                .iter()
                .map(|(n, a)| match a {
                    ArgSpec::Entity(id) => Some((n.clone(), id.clone())),
                    ArgSpec::Var(v) => env
                        .iter()
                        .rev()
                        .find(|(name, _)| name == v)
                        .map(|(_, id)| (n.clone(), id.clone())),
                    _ => None,
                })
                .collect();
            Some(PlanStep {
                skill: s.skill.clone(),
                args: args?,
                cost: 0.0,
            })
        })
        .collect()
}

/// Binds the open parameters of `step` (its other arguments resolved to `given`; `rest`
/// are the steps after it in its list, `env` the loop variables bound now); the complete
/// arguments and a line saying what was chosen and why.
pub(crate) fn bind(
    library: &Library,
    ctx: &Context,
    step: &Step,
    rest: &[Node],
    env: &Env,
    given: &[Argument],
) -> Result<(Vec<Argument>, String), String> {
    let problem = {
        let world = ctx.world.read();
        Problem::from_world(&*world).map_err(|e| e.to_string())?
    };
    let domain = Domain::from_skills(library.iter().map(|s| s.descriptor()));
    if let Some(e) = domain.excluded.iter().find(|e| e.skill == step.skill) {
        return Err(format!("an open parameter cannot be bound: {}", e.reason));
    }
    let fixed: Vec<(String, Option<String>)> = step
        .args
        .iter()
        .map(|(n, spec)| {
            let value = given
                .iter()
                .find(|a| &a.name == n)
                .and_then(|a| match &a.value {
                    ArgValue::Entity(id) => Some(id.clone()),
                    ArgValue::Number(_) => None,
                });
            (n.clone(), if *spec == ArgSpec::Open { None } else { value })
        })
        .collect();
    let open: Vec<&str> = step
        .args
        .iter()
        .filter(|(_, s)| *s == ArgSpec::Open)
        .map(|(n, _)| n.as_str())
        .collect();
    let candidates = bindings(&domain, &problem, &step.skill, &fixed)?;
    if candidates.is_empty() {
        return Err(format!(
            "no binding of {} satisfies `{}`'s preconditions in the world model",
            open.iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", "),
            step.skill
        ));
    }
    let rest = lookahead(rest, env);
    let mut scored: Vec<(usize, Vec<(String, String)>)> = candidates
        .into_iter()
        .map(|c| {
            let mut steps = vec![PlanStep {
                skill: step.skill.clone(),
                args: c.clone(),
                cost: 0.0,
            }];
            steps.extend(rest.iter().cloned());
            let (ok, ..) = replay(&domain, &problem, &steps);
            (ok.saturating_sub(1), c)
        })
        .collect();
    let best = scored.iter().map(|(n, _)| *n).max().unwrap_or(0);
    let alternatives = scored.len();
    let pos = scored.iter().position(|(n, _)| *n == best).unwrap_or(0);
    let (_, chosen) = scored.swap_remove(pos);
    let show = |c: &[(String, String)]| {
        c.iter()
            .filter(|(n, _)| open.contains(&n.as_str()))
            .map(|(n, v)| format!("{n} = {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let why = format!(
        "{} (open; {alternatives} binding(s) satisfy the preconditions; with this one {best} of the next {} step(s) replay in the model)",
        show(&chosen),
        rest.len()
    );
    let args = chosen
        .into_iter()
        .map(|(n, v)| {
            given
                .iter()
                .find(|a| a.name == n && matches!(a.value, ArgValue::Number(_)))
                .cloned()
                .unwrap_or_else(|| Argument::entity(&n, &v))
        })
        .collect();
    Ok((args, why))
}

/// A parameter a task leaves open (`"?"`), in the order the task reaches it: what a
/// teaching (by pointing, or in the console) gives a value.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OpenParameter {
    /// The step's place in the file (see [`Step::number`]).
    pub step: String,
    /// Its skill.
    pub skill: String,
    /// The parameter.
    pub parameter: String,
    /// The parameter's kind, from the skill's descriptor (`?` for a skill the library
    /// does not have).
    pub kind: String,
    /// Where its `"?"` is in the task file's text (a byte range).
    #[serde(skip)]
    pub at: std::ops::Range<usize>,
}

/// Every open parameter of `nodes`, in file order (a loop's body once).
pub fn open_parameters(nodes: &[Node], library: &Library) -> Vec<OpenParameter> {
    let mut out = Vec::new();
    for n in nodes {
        match n {
            Node::Step(s) => {
                let kind = |p: &str| {
                    library
                        .get(&s.skill)
                        .and_then(|k| {
                            k.descriptor()
                                .descriptor
                                .parameters
                                .iter()
                                .find(|q| q.name == p)
                                .map(|q| q.type_name.clone())
                        })
                        .unwrap_or_else(|| "?".into())
                };
                out.extend(
                    s.args
                        .iter()
                        .filter(|(_, a)| *a == ArgSpec::Open)
                        .zip(&s.open_at)
                        .map(|((p, _), at)| OpenParameter {
                            step: s.number.clone(),
                            skill: s.skill.clone(),
                            parameter: p.clone(),
                            kind: kind(p),
                            at: at.clone(),
                        }),
                );
            }
            Node::Foreach(f) => out.extend(open_parameters(&f.body, library)),
            Node::Repeat(r) => out.extend(open_parameters(&r.body, library)),
            Node::If(i) => {
                out.extend(open_parameters(&i.then, library));
                out.extend(open_parameters(&i.otherwise, library));
            }
        }
    }
    out
}

/// `text`, the task file whose open parameters are `open` (from [`open_parameters`]),
/// with those parameters given `values`, in the same order; a `None` (or a parameter
/// beyond the values) stays open. The rest of the file — comments, layout, the other
/// values — is kept as it was.
pub fn fill_open(text: &str, open: &[OpenParameter], values: &[Option<String>]) -> String {
    let mut given: Vec<(&std::ops::Range<usize>, &str)> = open
        .iter()
        .zip(values)
        .filter_map(|(o, v)| Some((&o.at, v.as_deref()?)))
        .collect();
    given.sort_by_key(|(at, _)| at.start);
    let mut out = String::with_capacity(text.len());
    let mut from = 0;
    for (at, value) in given {
        out.push_str(&text[from..at.start]);
        out.push_str(&toml_string(value));
        from = at.end;
    }
    out.push_str(&text[from..]);
    out
}

/// `s` as a TOML string.
fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}
