//! Running a task: each step's arguments resolved against the world model as it is when
//! the step starts, then one skill execution; the task stops at the first step that does
//! not succeed.

use crate::file::{ArgSpec, Task};
use crate::library::Library;
use serde::Serialize;
use skillhost_runtime::{Argument, Context, Execution, Outcome, Runtime};

/// How one step ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "result", rename_all = "kebab-case")]
pub enum StepResult {
    /// The skill ran (successfully or not): its outcome.
    Ran {
        /// The outcome.
        outcome: Outcome,
    },
    /// The step could not start: an argument query matched nothing, or the host refused
    /// the arguments. Nothing was executed.
    NotStarted {
        /// Why.
        reason: String,
    },
}

/// The record of one step.
#[derive(Debug, Clone, Serialize)]
pub struct StepReport {
    /// Step number, from 1.
    pub step: usize,
    /// Skill name.
    pub skill: String,
    /// Version that ran (empty if it did not start).
    pub version: String,
    /// The arguments after resolving queries.
    pub arguments: Vec<Argument>,
    /// How each query was resolved, e.g. "object = BOX-2 (the full box at WORKSTATION,
    /// first of 2)".
    pub bindings: Vec<String>,
    /// How it ended.
    pub result: StepResult,
    /// Simulated time [s].
    pub sim_time: f64,
    /// World-model changes committed, as text.
    pub changes: Vec<String>,
    /// Primitive calls made.
    pub primitive_calls: usize,
}

impl StepReport {
    /// Whether the step succeeded.
    pub fn succeeded(&self) -> bool {
        matches!(&self.result, StepResult::Ran { outcome } if outcome.succeeded())
    }

    /// The arguments as `name=value ...`.
    pub fn arguments_text(&self) -> String {
        self.arguments
            .iter()
            .map(|a| match &a.value {
                skillhost_runtime::ArgValue::Entity(id) => format!("{}={id}", a.name),
                skillhost_runtime::ArgValue::Number(x) => format!("{}={x}", a.name),
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// One line: why it failed, or its summary.
    pub fn summary(&self) -> String {
        match &self.result {
            StepResult::Ran { outcome } => outcome.to_string(),
            StepResult::NotStarted { reason } => format!("not started: {reason}"),
        }
    }
}

/// The record of a whole task.
#[derive(Debug, Clone, Serialize)]
pub struct TaskReport {
    /// Task name.
    pub task: String,
    /// Whether every step succeeded.
    pub succeeded: bool,
    /// The steps that ran, in order (up to and including a failed one).
    pub steps: Vec<StepReport>,
    /// Steps in the task.
    pub total_steps: usize,
    /// Simulated time of all steps [s].
    pub sim_time: f64,
    /// On failure: "step N (`skill`): reason".
    pub failure: Option<String>,
}

/// What the executor reports while it runs.
pub enum Progress<'a> {
    /// Step `step` of `total` is starting.
    Starting {
        /// Step number, from 1.
        step: usize,
        /// Steps in the task.
        total: usize,
        /// The step's skill.
        skill: &'a str,
    },
    /// A step has ended.
    Finished(&'a StepReport),
}

/// Resolves `spec` against the world as it is now.
fn resolve(
    ctx: &Context,
    name: &str,
    spec: &ArgSpec,
    bindings: &mut Vec<String>,
) -> Result<Argument, String> {
    Ok(match spec {
        ArgSpec::Entity(id) => Argument::entity(name, id),
        ArgSpec::Number(x) => Argument::number(name, *x),
        ArgSpec::Open => return Err(format!("`{name}` is open")),
        ArgSpec::Query(q) => {
            let world = ctx.world.read().unwrap_or_else(|p| p.into_inner());
            let ids = q.matches(&*world)?;
            let Some(first) = ids.first() else {
                return Err(format!("`{name}`: nothing in the world model is {q}"));
            };
            bindings.push(if ids.len() == 1 {
                format!("{name} = {first} ({q})")
            } else {
                format!(
                    "{name} = {first} ({q}, first of {}: {})",
                    ids.len(),
                    ids.join(", ")
                )
            });
            Argument::entity(name, first)
        }
    })
}

/// Runs `task` with skills from `library` on `ctx`. The task should have passed
/// [`Task::check`]; a step whose skill is missing fails as not started.
pub fn run(
    rt: &Runtime,
    library: &Library,
    ctx: &Context,
    task: &Task,
    progress: &mut dyn FnMut(Progress<'_>),
) -> TaskReport {
    run_until(rt, library, ctx, task, progress, &|| false)
}

/// [`run`], asking `stop` before each step: when it says so the run ends there,
/// failed with "cancelled before step N".
pub fn run_until(
    rt: &Runtime,
    library: &Library,
    ctx: &Context,
    task: &Task,
    progress: &mut dyn FnMut(Progress<'_>),
    stop: &dyn Fn() -> bool,
) -> TaskReport {
    let mut report = TaskReport {
        task: task.name.clone(),
        succeeded: true,
        steps: Vec::new(),
        total_steps: task.steps.len(),
        sim_time: 0.0,
        failure: None,
    };
    for (i, step) in task.steps.iter().enumerate() {
        if stop() {
            report.succeeded = false;
            report.failure = Some(format!("cancelled before step {}", i + 1));
            break;
        }
        progress(Progress::Starting {
            step: i + 1,
            total: task.steps.len(),
            skill: &step.skill,
        });
        let mut bindings = Vec::new();
        let mut arguments = Vec::new();
        let mut unresolved = None;
        for (name, spec) in step.args.iter().filter(|(_, s)| *s != ArgSpec::Open) {
            match resolve(ctx, name, spec, &mut bindings) {
                Ok(a) => arguments.push(a),
                Err(e) => {
                    unresolved = Some(e);
                    break;
                }
            }
        }
        if unresolved.is_none() && step.args.iter().any(|(_, s)| *s == ArgSpec::Open) {
            match crate::open::bind(library, ctx, task, i, &arguments) {
                Ok((chosen, why)) => {
                    arguments = chosen;
                    bindings.push(why);
                }
                Err(e) => unresolved = Some(e),
            }
        }
        let r = match unresolved {
            Some(reason) => not_started(i + 1, &step.skill, arguments, bindings, reason),
            None => execute_step(rt, library, ctx, i + 1, &step.skill, arguments, bindings),
        };
        report.sim_time += r.sim_time;
        progress(Progress::Finished(&r));
        let ok = r.succeeded();
        if !ok {
            report.succeeded = false;
            report.failure = Some(format!("step {} (`{}`): {}", r.step, r.skill, r.summary()));
        }
        report.steps.push(r);
        if !ok {
            break;
        }
    }
    report
}

/// The record of a step that did not start.
fn not_started(
    step: usize,
    skill: &str,
    arguments: Vec<Argument>,
    bindings: Vec<String>,
    reason: String,
) -> StepReport {
    StepReport {
        step,
        skill: skill.to_string(),
        version: String::new(),
        arguments,
        bindings,
        sim_time: 0.0,
        changes: Vec::new(),
        primitive_calls: 0,
        result: StepResult::NotStarted { reason },
    }
}

/// Executes `skill` from `library` with `arguments` as step number `step`.
pub(crate) fn execute_step(
    rt: &Runtime,
    library: &Library,
    ctx: &Context,
    step: usize,
    skill: &str,
    arguments: Vec<Argument>,
    bindings: Vec<String>,
) -> StepReport {
    let executed: Result<Execution, String> = match library.get(skill) {
        None => Err(format!("no skill `{skill}` is loaded")),
        Some(s) => rt.execute(s, ctx, &arguments).map_err(|e| e.to_string()),
    };
    match executed {
        Ok(run) => StepReport {
            step,
            skill: skill.to_string(),
            version: run.version,
            arguments,
            bindings,
            sim_time: run.sim_time,
            changes: run.committed.iter().map(|c| c.to_string()).collect(),
            primitive_calls: run.calls.len(),
            result: StepResult::Ran {
                outcome: run.outcome,
            },
        },
        Err(reason) => not_started(step, skill, arguments, bindings, reason),
    }
}
