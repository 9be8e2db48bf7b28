//! The conformance file format (TOML), one per plugin.

use crate::error::ConformanceError;
use serde::{Deserialize, Serialize};
use skillhost_tasks::{Step, StepTable, attribute_value, line_of, parse_step};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    skill: String,
    #[serde(rename = "case")]
    cases: Vec<Spanned<CaseSpec>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseSpec {
    name: String,
    scenario: String,
    #[serde(default)]
    robots: Option<Vec<String>>,
    #[serde(default = "one")]
    seed: u64,
    #[serde(default)]
    setup: Vec<StepTable>,
    call: StepTable,
    expect: Spanned<String>,
    #[serde(default)]
    reason: Option<String>,
    #[serde(default)]
    held: Option<toml::Value>,
    #[serde(default)]
    at: BTreeMap<String, String>,
    #[serde(default)]
    disturbance: Vec<skillhost_sim::disturbance::Disturbance>,
    #[serde(default)]
    added: Vec<String>,
    #[serde(default)]
    removed: Vec<String>,
    #[serde(default)]
    attributes: BTreeMap<String, toml::Value>,
    #[serde(default)]
    relations: Vec<String>,
    #[serde(default, rename = "no-relations")]
    no_relations: Vec<String>,
}

fn one() -> u64 {
    1
}

/// A plugin's conformance cases.
#[derive(Debug, Clone, Serialize)]
pub struct Suite {
    /// The skill under test (its descriptor name).
    pub skill: String,
    /// The cases.
    pub cases: Vec<Case>,
    /// The file.
    pub path: PathBuf,
}

/// How a case expects the call to end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Expect {
    /// Preconditions, execution and postconditions succeed.
    Success,
    /// The host refuses the arguments (unknown entity, wrong kind, not a number, ...).
    Rejected,
    /// The robot lacks a capability the skill requires.
    MissingCapabilities,
    /// A precondition fails.
    Precondition,
    /// A step of execution fails.
    Execution,
    /// A hold condition breaks while the skill runs.
    Hold,
    /// A postcondition fails.
    Postcondition,
    /// The host stops the guest (time, memory, trap).
    Aborted,
}

impl Expect {
    /// All, with their file names.
    pub const ALL: [(&'static str, Expect); 8] = [
        ("success", Expect::Success),
        ("rejected", Expect::Rejected),
        ("missing-capabilities", Expect::MissingCapabilities),
        ("precondition", Expect::Precondition),
        ("execution", Expect::Execution),
        ("hold", Expect::Hold),
        ("postcondition", Expect::Postcondition),
        ("aborted", Expect::Aborted),
    ];

    /// The file name, e.g. `precondition`.
    pub fn name(self) -> &'static str {
        Expect::ALL
            .iter()
            .find(|(_, e)| *e == self)
            .map(|(n, _)| *n)
            .expect("every variant is listed")
    }
}

/// What must hold afterwards, in the world model and in the simulator's ground truth.
#[derive(Debug, Clone, Serialize)]
pub enum Check {
    /// The robot holds this item.
    Holds(String),
    /// The robot holds nothing.
    HoldsNothing,
    /// The item is at the location.
    At {
        /// The item.
        item: String,
        /// The location.
        location: String,
    },
    /// The entity was not in the world model before the call and is after it.
    Added(String),
    /// The entity was in the world model before the call and is not after it.
    Removed(String),
    /// The entity's attribute has this value in the world model.
    Attribute {
        /// The entity.
        id: String,
        /// The attribute.
        name: String,
        /// Its value.
        value: skillhost_world::Value,
    },
    /// The relation holds (`holds`) or does not hold in the world model.
    Relation {
        /// `name(subject, object)`.
        relation: skillhost_world::Relation,
        /// Whether it must hold.
        holds: bool,
    },
}

/// `name(subject, object)`, as a case writes a relation.
fn relation(text: &str) -> Option<skillhost_world::Relation> {
    let (name, rest) = text.trim().split_once('(')?;
    let (subject, object) = rest.strip_suffix(')')?.split_once(',')?;
    let r = skillhost_world::Relation {
        name: name.trim().into(),
        subject: subject.trim().into(),
        object: object.trim().into(),
    };
    (!r.name.is_empty() && !r.subject.is_empty() && !r.object.is_empty()).then_some(r)
}

/// One case.
#[derive(Debug, Clone, Serialize)]
pub struct Case {
    /// Name, e.g. "gripper already holding".
    pub name: String,
    /// The scenario: a shipped name or a path (relative to the conformance file).
    pub scenario: String,
    /// Profiles to run on; `None` = every profile the suite runs.
    pub robots: Option<Vec<String>>,
    /// Simulator seed.
    pub seed: u64,
    /// Skill calls run first; they must succeed.
    pub setup: Vec<Step>,
    /// The call of the skill under test.
    pub call: Step,
    /// The expected outcome.
    pub expect: Expect,
    /// Text the failure (or the success summary) must contain, case-insensitive.
    pub reason: Option<String>,
    /// What must hold afterwards.
    pub checks: Vec<Check>,
    /// What happens to the simulated world during the case (as in a `--disturb` file).
    #[serde(skip)]
    pub disturbances: Vec<skillhost_sim::disturbance::Disturbance>,
    /// Line of the case in the file.
    pub line: usize,
}

impl Suite {
    /// Reads a conformance file.
    pub fn load(path: &Path) -> Result<Suite, ConformanceError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConformanceError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Suite::parse(&text, path)
    }

    /// Parses conformance text; `path` names it in errors and anchors relative scenario
    /// paths.
    pub fn parse(text: &str, path: &Path) -> Result<Suite, ConformanceError> {
        let file: File = toml::from_str(text).map_err(|e| ConformanceError::Syntax {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let mut cases = Vec::new();
        for spanned in &file.cases {
            let line = line_of(text, spanned.span().start);
            let c = spanned.get_ref();
            let err = |message: String| ConformanceError::Case {
                path: path.to_path_buf(),
                line,
                case: c.name.clone(),
                message,
            };
            let expect = Expect::ALL
                .iter()
                .find(|(n, _)| n == c.expect.get_ref())
                .map(|(_, e)| *e)
                .ok_or_else(|| {
                    let names: Vec<_> = Expect::ALL.iter().map(|(n, _)| *n).collect();
                    err(format!(
                        "unknown expectation `{}` (one of: {})",
                        c.expect.get_ref(),
                        names.join(", ")
                    ))
                })?;
            if expect != Expect::Success && c.reason.is_none() {
                return Err(err(
                    "an expected failure needs `reason`: text the failure must contain".into(),
                ));
            }
            let setup = c
                .setup
                .iter()
                .enumerate()
                .map(|(i, t)| parse_step(text, path, i, t))
                .collect::<Result<Vec<_>, _>>()?;
            if c.call.get_ref().contains_key("skill") {
                return Err(err(
                    "`call` gives the arguments of the skill under test; it takes no `skill`"
                        .into(),
                ));
            }
            let mut call_table = c.call.clone();
            call_table.get_mut().insert(
                "skill".into(),
                Spanned::new(c.call.span(), toml::Value::String(file.skill.clone())),
            );
            let call = parse_step(text, path, setup.len(), &call_table)?;
            let mut checks = Vec::new();
            match &c.held {
                None => {}
                Some(toml::Value::String(id)) => checks.push(Check::Holds(id.clone())),
                Some(toml::Value::Boolean(false)) => checks.push(Check::HoldsNothing),
                Some(_) => return Err(err("`held` is an item id or false".into())),
            }
            for (item, location) in &c.at {
                checks.push(Check::At {
                    item: item.clone(),
                    location: location.clone(),
                });
            }
            checks.extend(c.added.iter().cloned().map(Check::Added));
            checks.extend(c.removed.iter().cloned().map(Check::Removed));
            for (key, v) in &c.attributes {
                let (Some((id, name)), Some(value)) = (key.split_once('.'), attribute_value(v))
                else {
                    return Err(err(format!(
                        "`attributes`: `{key}` must be \"ENTITY.attribute\" = a boolean, number or text"
                    )));
                };
                checks.push(Check::Attribute {
                    id: id.into(),
                    name: name.into(),
                    value,
                });
            }
            for (list, holds) in [(&c.relations, true), (&c.no_relations, false)] {
                for text in list {
                    let relation = relation(text).ok_or_else(|| {
                        err(format!(
                            "`{text}` is not a relation: write it as name(subject, object)"
                        ))
                    })?;
                    checks.push(Check::Relation { relation, holds });
                }
            }
            let scenario = if c.scenario.ends_with(".toml") {
                path.parent()
                    .unwrap_or(Path::new("."))
                    .join(&c.scenario)
                    .display()
                    .to_string()
            } else {
                c.scenario.clone()
            };
            cases.push(Case {
                name: c.name.clone(),
                scenario,
                robots: c.robots.clone(),
                seed: c.seed,
                setup,
                call,
                expect,
                reason: c.reason.clone(),
                checks,
                disturbances: c.disturbance.clone(),
                line,
            });
        }
        if cases.is_empty() {
            return Err(ConformanceError::Syntax {
                path: path.to_path_buf(),
                message: "no `[[case]]`".into(),
            });
        }
        Ok(Suite {
            skill: file.skill,
            cases,
            path: path.to_path_buf(),
        })
    }
}
