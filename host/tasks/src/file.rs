//! The task file format (TOML): a name, a description, and `[[step]]` tables. A step is
//! a skill call (a skill name plus one key per parameter) or control flow: `foreach`
//! over a query, `if`/`else` on a condition, `repeat-until` a condition, each with
//! nested steps.

use crate::entry::{Entry, Table};
use crate::error::TaskError;
use crate::query::EntityQuery;
use serde::{Deserialize, Serialize};
use skillhost_domain::{Condition, is_pddl_name, parse_condition};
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
    steps: Vec<Table>,
}

/// The most passes a `repeat-until` may ask for.
pub const MAX_REPEAT: u64 = 10_000;

/// A task: steps in order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Task {
    /// Name.
    pub name: String,
    /// What it does.
    pub description: String,
    /// The scenario it is written for (a shipped name or a path), if it names one.
    pub world: Option<String>,
    /// The steps, in order.
    pub steps: Vec<Node>,
    /// The file it came from (for messages).
    pub path: PathBuf,
}

/// One entry of a step list.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Node {
    /// A skill call.
    Step(Step),
    /// `foreach`: the body once per entity a query matches.
    Foreach(Foreach),
    /// `if` / `then` / `else`.
    If(If),
    /// `repeat-until`: the body until a condition holds, at most `max` times.
    Repeat(Repeat),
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
    /// Its place in the file: "3" for the third `[[step]]`, "3.2" for the second step
    /// in the body of step 3, "4.else.1" in an `else`.
    pub number: String,
    /// Where each open argument's value (`"?"`) is in the file's text (byte ranges, in
    /// the order of `args`): what a teaching fills in (see `fill_open`).
    #[serde(skip)]
    pub open_at: Vec<std::ops::Range<usize>>,
}

/// `foreach = { kind = "box", at = "SHELF-1" }`, `as = "box"`, `[[step.do]]`: the
/// body once per matching entity, in id order, with `?box` bound to it. The matches are
/// taken when the loop starts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Foreach {
    /// The loop variable's name (without `?`).
    pub var: String,
    /// What it runs over.
    pub query: EntityQuery,
    /// The steps of one pass.
    pub body: Vec<Node>,
    /// Line in the file.
    pub line: usize,
    /// Place in the file (see [`Step::number`]).
    pub number: String,
}

/// `if = "(empty ?box)"`, `[[step.then]]`, `[[step.else]]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct If {
    /// The condition, read in the world model when the step is reached.
    pub condition: TaskCondition,
    /// Steps when it holds.
    pub then: Vec<Node>,
    /// Steps when it does not (may be empty).
    pub otherwise: Vec<Node>,
    /// Line in the file.
    pub line: usize,
    /// Place in the file (see [`Step::number`]).
    pub number: String,
}

/// `repeat-until = "(at BOX-1 SHELF-2)"`, `max = 5`, `[[step.do]]`: the condition is
/// read before every pass; the body runs while it does not hold, at most `max` times.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Repeat {
    /// Ends the loop when it holds.
    pub until: TaskCondition,
    /// The most passes; the task fails if the condition still does not hold after them.
    pub max: u64,
    /// The steps of one pass.
    pub body: Vec<Node>,
    /// Line in the file.
    pub line: usize,
    /// Place in the file (see [`Step::number`]).
    pub number: String,
}

/// A condition of the descriptor language over entity ids and the loop variables in
/// scope, e.g. `(and (empty ?box) (robot-at SHELF-1))`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskCondition {
    /// The text as written.
    pub source: String,
    /// Parsed.
    #[serde(skip)]
    pub condition: Condition,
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
    /// `"?box"`: the entity the enclosing `foreach` bound to `box`.
    Var(String),
    /// Left open (`"?"`): the host binds it when the step starts, to an entity for
    /// which the skill's declarative preconditions hold, preferring one that lets the
    /// rest of the task go through.
    Open,
}

/// The 1-based line of byte `offset` in `text`.
pub fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// A file's text with its line starts indexed, so that each of many line numbers costs
/// a binary search, not a scan from the start (a 16 000-step file would be quadratic).
pub(crate) struct Source<'a> {
    text: &'a str,
    newlines: Vec<usize>,
}

impl<'a> Source<'a> {
    pub(crate) fn new(text: &'a str) -> Source<'a> {
        let newlines = text.match_indices('\n').map(|(i, _)| i).collect();
        Source { text, newlines }
    }

    /// The 1-based line of byte `offset` (as [`line_of`]).
    pub(crate) fn line(&self, offset: usize) -> usize {
        let offset = offset.min(self.text.len());
        self.newlines.partition_point(|&i| i < offset) + 1
    }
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
    parse_call(&Source::new(text), path, (index + 1).to_string(), table)
}

/// Reads a skill call whose place in the file is `number`.
fn parse_call(
    text: &Source<'_>,
    path: &Path,
    number: String,
    table: &StepTable,
) -> Result<Step, TaskError> {
    let line = text.line(table.span().start);
    let err = |line: usize, skill: &str, message: String| TaskError::Step {
        path: path.to_path_buf(),
        line,
        step: number.clone(),
        skill: skill.to_string(),
        message,
    };
    let skill = match table.get_ref().get("skill").map(|v| v.get_ref()) {
        Some(toml::Value::String(s)) => s.clone(),
        Some(_) => return Err(err(line, "?", "`skill` must be a skill name".into())),
        None => {
            return Err(err(
                line,
                "?",
                "missing `skill = \"name\"` (or `foreach`, `if`, `repeat-until`)".into(),
            ));
        }
    };
    let mut args = Vec::new();
    let mut open_at = Vec::new();
    for (name, value) in table.get_ref() {
        if name == "skill" {
            continue;
        }
        let vline = text.line(value.span().start);
        let spec = match value.get_ref() {
            toml::Value::String(id) if id == "?" => {
                open_at.push(value.span());
                ArgSpec::Open
            }
            toml::Value::String(v) if v.starts_with('?') => {
                let var = &v[1..];
                if !is_pddl_name(var) {
                    return Err(err(
                        vline,
                        &skill,
                        format!("`{name}` = \"{v}\": a loop variable is `?` and a name"),
                    ));
                }
                ArgSpec::Var(var.to_string())
            }
            toml::Value::String(id) => ArgSpec::Entity(id.clone()),
            toml::Value::Float(x) => ArgSpec::Number(*x),
            toml::Value::Integer(n) => ArgSpec::Number(*n as f64),
            toml::Value::Table(t) => {
                ArgSpec::Query(EntityQuery::from_table(name, t).map_err(|m| err(vline, &skill, m))?)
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
    Ok(Step {
        skill,
        args,
        line,
        number,
        open_at,
    })
}

/// The keys of control-flow steps.
const FLOW_KEYS: [&str; 3] = ["foreach", "if", "repeat-until"];

/// Reads the tables of one step list; `prefix` is the list's place ("" at the top,
/// "3." in step 3's body).
fn parse_nodes(
    text: &Source<'_>,
    path: &Path,
    tables: &[Table],
    prefix: &str,
) -> Result<Vec<Node>, TaskError> {
    tables
        .iter()
        .enumerate()
        .map(|(i, t)| parse_node(text, path, t, format!("{prefix}{}", i + 1)))
        .collect()
}

fn parse_node(
    text: &Source<'_>,
    path: &Path,
    table: &Table,
    number: String,
) -> Result<Node, TaskError> {
    let line = text.line(table.span().start);
    let map = table.get_ref();
    let flow: Vec<&str> = FLOW_KEYS
        .into_iter()
        .filter(|k| map.contains_key(*k))
        .collect();
    let keyword = match (flow.as_slice(), map.contains_key("skill")) {
        ([], _) => {
            // A skill call: its own keys keep their spans; nested values need none.
            let plain: BTreeMap<String, Spanned<toml::Value>> = map
                .iter()
                .map(|(k, v)| (k.clone(), Spanned::new(v.span(), v.get_ref().to_value())))
                .collect();
            if let Some(k) = ["do", "then", "else", "as", "max"]
                .into_iter()
                .find(|k| map.contains_key(*k))
            {
                return Err(TaskError::Step {
                    path: path.to_path_buf(),
                    line,
                    step: number,
                    skill: match map.get("skill").map(|v| v.get_ref()) {
                        Some(Entry::Scalar(toml::Value::String(s))) => s.clone(),
                        _ => "?".into(),
                    },
                    message: format!(
                        "`{k}` belongs to a `foreach`, `if` or `repeat-until` step, and this step has none"
                    ),
                });
            }
            let call = Spanned::new(table.span(), plain);
            return Ok(Node::Step(parse_call(text, path, number, &call)?));
        }
        ([k], false) => *k,
        _ => {
            return Err(TaskError::Step {
                path: path.to_path_buf(),
                line,
                step: number,
                skill: flow.first().copied().unwrap_or("skill").into(),
                message: format!(
                    "this step has {}: a step is one of a skill call (`skill`), `foreach`, `if` or `repeat-until`",
                    flow.iter()
                        .copied()
                        .chain(map.contains_key("skill").then_some("skill"))
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(" and ")
                ),
            });
        }
    };
    let err = |line: usize, message: String| TaskError::Step {
        path: path.to_path_buf(),
        line,
        step: number.clone(),
        skill: keyword.to_string(),
        message,
    };
    let allowed: &[&str] = match keyword {
        "foreach" => &["foreach", "as", "do"],
        "if" => &["if", "then", "else"],
        _ => &["repeat-until", "max", "do"],
    };
    if let Some(k) = map.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(err(
            text.line(map[k].span().start),
            format!(
                "unknown key `{k}` in a `{keyword}` step (it takes {})",
                allowed
                    .iter()
                    .map(|a| format!("`{a}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    // A nested step list: `[[step.do]]` tables.
    let body = |key: &str, required: bool| -> Result<Vec<Node>, TaskError> {
        let Some(v) = map.get(key) else {
            if required {
                return Err(err(
                    line,
                    format!("missing its steps: add `[[step.{key}]]` tables after it"),
                ));
            }
            return Ok(Vec::new());
        };
        let vline = text.line(v.span().start);
        let Entry::Array(items) = v.get_ref() else {
            return Err(err(
                vline,
                format!(
                    "`{key}` must be `[[step.{key}]]` tables, not a {}",
                    v.get_ref().type_str()
                ),
            ));
        };
        if items.is_empty() && required {
            return Err(err(vline, format!("`{key}` has no steps")));
        }
        let tables = items
            .iter()
            .map(|i| match i.get_ref() {
                Entry::Table(t) => Ok(Spanned::new(i.span(), t.clone())),
                other => Err(err(
                    text.line(i.span().start),
                    format!(
                        "`{key}` must be `[[step.{key}]]` tables, not a list of {}s",
                        other.type_str()
                    ),
                )),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let prefix = match key {
            "do" => format!("{number}."),
            other => format!("{number}.{other}."),
        };
        parse_nodes(text, path, &tables, &prefix)
    };
    let condition = |key: &str| -> Result<TaskCondition, TaskError> {
        let v = &map[key];
        let vline = text.line(v.span().start);
        let Entry::Scalar(toml::Value::String(source)) = v.get_ref() else {
            return Err(err(
                vline,
                format!(
                    "`{key}` is a {}: give a condition, e.g. \"(empty BOX-1)\"",
                    v.get_ref().type_str()
                ),
            ));
        };
        let condition = parse_condition(source).map_err(|e| err(vline, format!("`{key}`: {e}")))?;
        Ok(TaskCondition {
            source: source.trim().to_string(),
            condition,
        })
    };
    Ok(match keyword {
        "foreach" => {
            let q = &map["foreach"];
            let qline = text.line(q.span().start);
            let query = match q.get_ref().to_value() {
                toml::Value::Table(t) => {
                    EntityQuery::from_table("foreach", &t).map_err(|m| err(qline, m))?
                }
                other => {
                    return Err(err(
                        qline,
                        format!(
                            "`foreach` is a {}: give a query table, e.g. {{ kind = \"box\", at = \"SHELF-1\" }}",
                            other.type_str()
                        ),
                    ));
                }
            };
            let var = match map.get("as").map(|v| v.get_ref()) {
                Some(Entry::Scalar(toml::Value::String(s))) => {
                    let name = s.strip_prefix('?').unwrap_or(s);
                    if !is_pddl_name(name) {
                        return Err(err(
                            text.line(map["as"].span().start),
                            format!("`as` = \"{s}\" is not a name (letters, digits, `-`)"),
                        ));
                    }
                    name.to_string()
                }
                Some(_) => {
                    return Err(err(
                        text.line(map["as"].span().start),
                        "`as` must be a name, e.g. \"box\"".into(),
                    ));
                }
                None => {
                    return Err(err(
                        line,
                        "missing `as = \"name\"`: the variable its steps use as \"?name\"".into(),
                    ));
                }
            };
            Node::Foreach(Foreach {
                var,
                query,
                body: body("do", true)?,
                line,
                number,
            })
        }
        "if" => Node::If(If {
            condition: condition("if")?,
            then: body("then", true)?,
            otherwise: body("else", false)?,
            line,
            number,
        }),
        _ => {
            let max = match map.get("max").map(|v| (v.span(), v.get_ref())) {
                Some((_, Entry::Scalar(toml::Value::Integer(n))))
                    if (1..=MAX_REPEAT as i64).contains(n) =>
                {
                    *n as u64
                }
                Some((span, _)) => {
                    return Err(err(
                        text.line(span.start),
                        format!("`max` must be a whole number from 1 to {MAX_REPEAT}"),
                    ));
                }
                None => {
                    return Err(err(
                        line,
                        "missing `max = N`, the most passes: a loop without a bound might never end"
                            .into(),
                    ));
                }
            };
            Node::Repeat(Repeat {
                until: condition("repeat-until")?,
                max,
                body: body("do", true)?,
                line,
                number,
            })
        }
    })
}

impl Node {
    /// Its place in the file (see [`Step::number`]).
    pub fn number(&self) -> &str {
        match self {
            Node::Step(s) => &s.number,
            Node::Foreach(f) => &f.number,
            Node::If(i) => &i.number,
            Node::Repeat(r) => &r.number,
        }
    }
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
    /// skill name, values of a usable type, well-formed control flow); [`Task::check`]
    /// checks them against skills and the world.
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
        Ok(Task {
            name: file.name,
            description: file.description,
            world: file.world,
            steps: parse_nodes(&Source::new(text), path, &file.steps, "")?,
            path: path.to_path_buf(),
        })
    }

    /// Whether every step is a plain skill call (no control flow): then the steps run
    /// exactly once each, in order.
    pub fn is_linear(&self) -> bool {
        self.steps.iter().all(|n| matches!(n, Node::Step(_)))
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
