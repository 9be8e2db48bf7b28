//! The task file format (TOML): a name, a description, and `[[step]]` tables, each a
//! skill name plus one key per parameter.

use crate::error::TaskError;
use crate::library::Library;
use serde::{Deserialize, Serialize};
use skillhost_domain::NUMBER_TYPE;
use skillhost_world::{HOLDING, Query, Value, View};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    world: Option<String>,
    #[serde(rename = "step")]
    steps: Vec<StepTable>,
}

/// A task: skill calls in order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Task {
    /// Name.
    pub name: String,
    /// What it does.
    pub description: String,
    /// The scenario it is written for (a shipped name or a path), if it names one.
    pub world: Option<String>,
    /// The steps, in order.
    pub steps: Vec<Step>,
    /// The file it came from (for messages).
    pub path: PathBuf,
}

/// One skill call.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Step {
    /// Skill name, as in its descriptor.
    pub skill: String,
    /// Arguments by parameter name, sorted by name.
    pub args: Vec<(String, ArgSpec)>,
    /// Line of the step in the file.
    pub line: usize,
}

/// How a task gives one argument.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ArgSpec {
    /// An entity id, e.g. `"BOX-1"`.
    Entity(String),
    /// A number (for `number` parameters), e.g. `1.40`.
    Number(f64),
    /// The first entity (by id) that matches, looked up when the step starts.
    Query(EntityQuery),
    /// Left open (`"?"`): the host binds it when the step starts, to an entity for
    /// which the skill's declarative preconditions hold, preferring one that lets the
    /// rest of the task go through.
    Open,
}

/// "The full box at WAREHOUSE": `{ kind = "box", at = "WAREHOUSE", full = true }`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EntityQuery {
    /// Kind or a sub-kind of it.
    pub kind: Option<String>,
    /// At this location (position inside its footprint).
    pub at: Option<String>,
    /// Held by a robot (`holding(robot, it)`), or not.
    pub held: Option<bool>,
    /// Attributes with exactly these values (every other key of the table).
    pub attributes: Vec<(String, Value)>,
}

impl std::fmt::Display for EntityQuery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the")?;
        for (name, value) in &self.attributes {
            match value {
                Value::Bool(true) => write!(f, " {name}")?,
                Value::Bool(false) => write!(f, " not-{name}")?,
                v => write!(f, " {name}={v}")?,
            }
        }
        write!(f, " {}", self.kind.as_deref().unwrap_or("entity"))?;
        match self.held {
            Some(true) => write!(f, " held")?,
            Some(false) => write!(f, " not held")?,
            None => {}
        }
        if let Some(at) = &self.at {
            write!(f, " at {at}")?;
        }
        Ok(())
    }
}

impl EntityQuery {
    /// The ids of the matching entities, in id order.
    pub fn matches(&self, world: &dyn View) -> Result<Vec<String>, String> {
        let q = Query {
            kind: self.kind.clone(),
            at: self.at.clone(),
            ..Query::default()
        };
        let found = world.find(&q).map_err(|e| e.to_string())?;
        let mut ids: Vec<String> = found
            .into_iter()
            .filter(|e| {
                self.attributes
                    .iter()
                    .all(|(n, v)| e.attribute(n).is_some_and(|a| same(a, v)))
                    && self.held.is_none_or(|h| {
                        h != world.relations(Some(HOLDING), None, Some(&e.id)).is_empty()
                    })
            })
            .map(|e| e.id.clone())
            .collect();
        ids.sort();
        Ok(ids)
    }
}

/// Attribute equality, numbers compared by value (`1` matches `1.0`).
fn same(a: &Value, b: &Value) -> bool {
    let num = |v: &Value| match v {
        Value::Int(i) => Some(*i as f64),
        Value::Number(x) => Some(*x),
        _ => None,
    };
    match (num(a), num(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// The 1-based line of byte `offset` in `text`.
pub fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

fn attribute_value(v: &toml::Value) -> Option<Value> {
    Some(match v {
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Integer(i) => Value::Int(*i),
        toml::Value::Float(x) => Value::Number(*x),
        toml::Value::String(s) => Value::Text(s.clone()),
        _ => return None,
    })
}

/// A `[[step]]` table as toml reads it, with spans for line numbers.
pub type StepTable = Spanned<BTreeMap<String, Spanned<toml::Value>>>;

/// Reads step number `index` (from 0) of a file whose text is `text`: `skill = "name"`
/// and one key per parameter.
pub fn parse_step(
    text: &str,
    path: &Path,
    index: usize,
    table: &StepTable,
) -> Result<Step, TaskError> {
    let i = index;
    let line = line_of(text, table.span().start);
    let err = |line: usize, skill: &str, message: String| TaskError::Step {
        path: path.to_path_buf(),
        line,
        step: i + 1,
        skill: skill.to_string(),
        message,
    };
    let skill = match table.get_ref().get("skill").map(|v| v.get_ref()) {
        Some(toml::Value::String(s)) => s.clone(),
        Some(_) => return Err(err(line, "?", "`skill` must be a skill name".into())),
        None => {
            return Err(err(line, "?", "missing `skill = \"name\"`".into()));
        }
    };
    let mut args = Vec::new();
    for (name, value) in table.get_ref() {
        if name == "skill" {
            continue;
        }
        let vline = line_of(text, value.span().start);
        let spec = match value.get_ref() {
            toml::Value::String(id) if id == "?" => ArgSpec::Open,
            toml::Value::String(id) => ArgSpec::Entity(id.clone()),
            toml::Value::Float(x) => ArgSpec::Number(*x),
            toml::Value::Integer(n) => ArgSpec::Number(*n as f64),
            toml::Value::Table(t) => {
                let mut q = EntityQuery {
                    kind: None,
                    at: None,
                    held: None,
                    attributes: Vec::new(),
                };
                for (k, v) in t {
                    match (k.as_str(), v) {
                        ("kind", toml::Value::String(s)) => q.kind = Some(s.clone()),
                        ("at", toml::Value::String(s)) => q.at = Some(s.clone()),
                        ("held", toml::Value::Boolean(b)) => q.held = Some(*b),
                        ("held", _) => {
                            return Err(err(
                                vline,
                                &skill,
                                format!("`{name}.held` must be true or false"),
                            ));
                        }
                        ("kind" | "at", _) => {
                            return Err(err(
                                vline,
                                &skill,
                                format!("`{name}.{k}` must be a string"),
                            ));
                        }
                        _ => match attribute_value(v) {
                            Some(a) => q.attributes.push((k.clone(), a)),
                            None => {
                                return Err(err(
                                    vline,
                                    &skill,
                                    format!(
                                        "`{name}.{k}`: an attribute must be a boolean, number or string"
                                    ),
                                ));
                            }
                        },
                    }
                }
                ArgSpec::Query(q)
            }
            other => {
                return Err(err(
                    vline,
                    &skill,
                    format!(
                        "`{name}` is a {}: give an entity id, a number or a query table",
                        other.type_str()
                    ),
                ));
            }
        };
        args.push((name.clone(), spec));
    }
    Ok(Step { skill, args, line })
}

impl Task {
    /// Reads a task file.
    pub fn load(path: &Path) -> Result<Task, TaskError> {
        let text = std::fs::read_to_string(path).map_err(|source| TaskError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Task::parse(&text, path)
    }

    /// Parses task text; `path` names it in errors. Checks the form of every step (a
    /// skill name, values of a usable type); [`Task::check`] checks them against skills
    /// and the world.
    pub fn parse(text: &str, path: &Path) -> Result<Task, TaskError> {
        let file: File = toml::from_str(text).map_err(|e| TaskError::Syntax {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })?;
        if file.steps.is_empty() {
            return Err(TaskError::Syntax {
                path: path.to_path_buf(),
                message: "the task has no `[[step]]`".into(),
            });
        }
        let steps = file
            .steps
            .iter()
            .enumerate()
            .map(|(i, table)| parse_step(text, path, i, table))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Task {
            name: file.name,
            description: file.description,
            world: file.world,
            steps,
            path: path.to_path_buf(),
        })
    }

    /// Checks every step against the skill library and the world model the task starts
    /// from: the skill is loaded, every parameter is given exactly once with a value of
    /// its type, entity ids exist with a fitting kind, queries name known kinds and
    /// locations.
    pub fn check(&self, library: &Library, world: &dyn View) -> Result<(), TaskError> {
        for (i, step) in self.steps.iter().enumerate() {
            let err = |message: String| TaskError::Step {
                path: self.path.clone(),
                line: step.line,
                step: i + 1,
                skill: step.skill.clone(),
                message,
            };
            let Some(skill) = library.get(&step.skill) else {
                return Err(err(format!(
                    "no skill `{}` is loaded (loaded: {})",
                    step.skill,
                    library.names().join(", ")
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
                    ArgSpec::Query(q) => {
                        if let Some(k) = &q.kind {
                            if !world.kinds().contains(k) {
                                return Err(err(format!("`{}`: unknown kind `{k}`", p.name)));
                            }
                            if !world.kinds().is_a(k, &p.type_name) {
                                return Err(err(format!(
                                    "`{}`: a `{k}` is not a `{}`",
                                    p.name, p.type_name
                                )));
                            }
                        }
                        if let Some(at) = &q.at
                            && world.get(at).is_none()
                        {
                            return Err(err(format!(
                                "`{}`: no location `{at}` in the world model",
                                p.name
                            )));
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Nesting the toml crate refuses (its parser stops at 80 levels of arrays,
    /// inline tables and dotted keys), at 10^5 levels in each place a task has text.
    #[test]
    fn deeply_nested_task_files_are_errors_not_crashes() {
        const DEEP: usize = 100_000;
        let path = Path::new("deep.toml");
        let arrays = "[".repeat(DEEP) + &"]".repeat(DEEP);
        let tables = "{a = ".repeat(DEEP) + "1" + &"}".repeat(DEEP);
        let dotted = vec!["a"; DEEP].join(".");
        for text in [
            format!("[[step]]\nskill = \"pick-up\"\nobject = {arrays}\n"),
            format!("[[step]]\nskill = \"pick-up\"\nobject = {tables}\n"),
            format!("[[step]]\nskill = \"pick-up\"\n{dotted} = 1\n"),
            format!("[{dotted}]\n[[step]]\nskill = \"pick-up\"\n"),
            format!("name = {arrays}\n"),
        ] {
            let e = Task::parse(&text, path).unwrap_err();
            assert!(
                matches!(e, TaskError::Syntax { .. }),
                "{}",
                e.to_string().chars().take(200).collect::<String>()
            );
        }
    }
}
