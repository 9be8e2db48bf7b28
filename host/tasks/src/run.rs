//! Running a task: each step's arguments resolved against the world model as it is when
//! the step starts, then one skill execution; `foreach`, `if` and `repeat-until` read
//! the world model when they are reached. The task stops at the first step that does
//! not succeed.

use crate::condition::{Env, evaluate};
use crate::file::{ArgSpec, Foreach, If, Node, Repeat, Step, Task};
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

/// The record of one skill call.
#[derive(Debug, Clone, Serialize)]
pub struct StepReport {
    /// Calls made so far in this run, this one included (from 1).
    pub step: usize,
    /// The step's place in the task file: "3", or "2.1" for the first step in the body
    /// of step 2 (see `Step::number`).
    pub number: String,
    /// The loop passes it ran in, outermost first, e.g. "?box = BOX-2 (2 of 4)" or
    /// "pass 3 of at most 5"; empty outside loops.
    pub within: Vec<String>,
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
    /// The execution's trace, when the runtime records them (for `skillhost replay`);
    /// not part of the JSON report.
    #[serde(skip)]
    pub trace: Option<std::sync::Arc<skillhost_runtime::trace::Trace>>,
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

    /// "step 2.1 (`pick-up`, ?box = BOX-2 (2 of 4))".
    pub fn label(&self) -> String {
        let mut s = format!("step {} (`{}`", self.number, self.skill);
        for w in &self.within {
            s.push_str(", ");
            s.push_str(w);
        }
        s.push(')');
        s
    }
}

/// The record of a whole task.
#[derive(Debug, Clone, Serialize)]
pub struct TaskReport {
    /// Task name.
    pub task: String,
    /// Whether every step succeeded.
    pub succeeded: bool,
    /// The skill calls that ran, in order (up to and including a failed one), every
    /// pass of every loop.
    pub steps: Vec<StepReport>,
    /// Steps in the task when it has no control flow (each runs once); `None` when
    /// loops and branches make the count depend on the world.
    pub total_steps: Option<usize>,
    /// What the control flow decided, in order, e.g. "step 2: foreach ?box over the box
    /// at SHELF-1: 2 match (BOX-1, BOX-2)" or "step 3 (?box = BOX-1 (1 of 2)): if
    /// (empty ?box): holds, then".
    pub flow: Vec<String>,
    /// Simulated time of all steps [s].
    pub sim_time: f64,
    /// On failure: "step N (`skill`): reason".
    pub failure: Option<String>,
}

/// What the executor reports while it runs.
pub enum Progress<'a> {
    /// A skill call is starting.
    Starting {
        /// Calls made so far in this run, this one included.
        step: usize,
        /// Steps in the task, when it has no control flow.
        total: Option<usize>,
        /// Its place in the file, e.g. "2.1".
        number: &'a str,
        /// The step's skill.
        skill: &'a str,
    },
    /// A skill call has ended.
    Finished(&'a StepReport),
    /// A `foreach`, `if` or `repeat-until` decided (the text also goes to
    /// [`TaskReport::flow`]).
    Flow(&'a str),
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
    let mut exec = Executor {
        rt,
        library,
        ctx,
        progress,
        stop,
        env: Vec::new(),
        within: Vec::new(),
        total: task.is_linear().then_some(task.steps.len()),
        report: TaskReport {
            task: task.name.clone(),
            succeeded: true,
            steps: Vec::new(),
            total_steps: task.is_linear().then_some(task.steps.len()),
            flow: Vec::new(),
            sim_time: 0.0,
            failure: None,
        },
        actions: 0,
    };
    let _ = exec.nodes(&task.steps);
    exec.report
}

/// The task stopped (a step failed, a condition could not be read, cancelled); the
/// report says why.
struct Stopped;

/// Control-flow decisions and skill calls one task run may make, in all: six `foreach`
/// nested over a few dozen entities would otherwise run — and grow its report — for
/// hours. The run fails when it makes one more.
pub const MAX_TASK_ACTIONS: usize = 10_000;

/// Entities a `foreach` line of the report names; the rest are counted.
const LISTED_MATCHES: usize = 10;

struct Executor<'a, 'p> {
    rt: &'a Runtime,
    library: &'a Library,
    ctx: &'a Context,
    progress: &'p mut dyn FnMut(Progress<'_>),
    stop: &'a dyn Fn() -> bool,
    /// Loop variables bound now.
    env: Env,
    /// The loop passes we are in, for the step reports.
    within: Vec<String>,
    total: Option<usize>,
    report: TaskReport,
    /// Decisions and skill calls made so far ([`MAX_TASK_ACTIONS`]).
    actions: usize,
}

impl Executor<'_, '_> {
    /// Counts one decision or skill call against [`MAX_TASK_ACTIONS`].
    fn count(&mut self, number: &str) -> Result<(), Stopped> {
        self.actions += 1;
        if self.actions > MAX_TASK_ACTIONS {
            return Err(self.fail(format!(
                "step {number}: the task made more than {MAX_TASK_ACTIONS} control-flow decisions and skill calls, the limit of one run (nested `foreach` over many entities?)"
            )));
        }
        Ok(())
    }

    fn fail(&mut self, failure: String) -> Stopped {
        self.report.succeeded = false;
        self.report.failure = Some(failure);
        Stopped
    }

    /// Records and announces a control-flow decision of step `number`.
    fn flow(&mut self, number: &str, text: String) -> Result<(), Stopped> {
        self.count(number)?;
        let line = if self.within.is_empty() {
            format!("step {number}: {text}")
        } else {
            format!("step {number} ({}): {text}", self.within.join(", "))
        };
        (self.progress)(Progress::Flow(&line));
        self.report.flow.push(line);
        Ok(())
    }

    fn nodes(&mut self, nodes: &[Node]) -> Result<(), Stopped> {
        for (i, n) in nodes.iter().enumerate() {
            match n {
                Node::Step(s) => self.step(s, &nodes[i + 1..])?,
                Node::Foreach(f) => self.foreach(f)?,
                Node::If(b) => self.branch(b)?,
                Node::Repeat(r) => self.repeat(r)?,
            }
        }
        Ok(())
    }

    fn foreach(&mut self, f: &Foreach) -> Result<(), Stopped> {
        let q = f.query.bound(&self.env);
        let ids = {
            let world = self.ctx.world.read();
            q.matches(&*world)
        };
        let ids = match ids {
            Ok(ids) => ids,
            Err(e) => return Err(self.fail(format!("step {} (`foreach`): {e}", f.number))),
        };
        self.flow(
            &f.number,
            format!(
                "foreach ?{} over {q}: {} match{}",
                f.var,
                ids.len(),
                if ids.is_empty() {
                    ", nothing to do".to_string()
                } else if ids.len() > LISTED_MATCHES {
                    format!(
                        " ({}, and {} more)",
                        ids[..LISTED_MATCHES].join(", "),
                        ids.len() - LISTED_MATCHES
                    )
                } else {
                    format!(" ({})", ids.join(", "))
                }
            ),
        )?;
        for (k, id) in ids.iter().enumerate() {
            self.env.push((f.var.clone(), id.clone()));
            self.within
                .push(format!("?{} = {id} ({} of {})", f.var, k + 1, ids.len()));
            let r = self.nodes(&f.body);
            self.within.pop();
            self.env.pop();
            r?;
        }
        Ok(())
    }

    /// Reads `c` now: whether it holds, or why not.
    fn read(
        &mut self,
        c: &crate::file::TaskCondition,
        number: &str,
        keyword: &str,
    ) -> Result<Option<String>, Stopped> {
        let r = {
            let world = self.ctx.world.read();
            evaluate(c, &self.env, &*world)
        };
        r.map_err(|e| {
            self.fail(format!(
                "step {number} (`{keyword}`): cannot read `{}` in the world model: {e}",
                c.source
            ))
        })
    }

    fn branch(&mut self, b: &If) -> Result<(), Stopped> {
        let why_not = self.read(&b.condition, &b.number, "if")?;
        let text = match &why_not {
            None => format!("if {}: holds, then", b.condition.source),
            Some(why) if b.otherwise.is_empty() => {
                format!(
                    "if {}: does not hold ({why}), nothing to do",
                    b.condition.source
                )
            }
            Some(why) => format!("if {}: does not hold ({why}), else", b.condition.source),
        };
        self.flow(&b.number, text)?;
        self.nodes(if why_not.is_none() {
            &b.then
        } else {
            &b.otherwise
        })
    }

    fn repeat(&mut self, r: &Repeat) -> Result<(), Stopped> {
        for pass in 0..=r.max {
            let why_not = self.read(&r.until, &r.number, "repeat-until")?;
            match why_not {
                None => {
                    return self.flow(
                        &r.number,
                        format!("until {}: holds after {pass} pass(es)", r.until.source),
                    );
                }
                Some(why) if pass == r.max => {
                    return Err(self.fail(format!(
                        "step {} (`repeat-until`): {} still does not hold after {} pass(es): {why}",
                        r.number, r.until.source, r.max
                    )));
                }
                Some(_) => {}
            }
            self.within
                .push(format!("pass {} of at most {}", pass + 1, r.max));
            let done = self.nodes(&r.body);
            self.within.pop();
            done?;
        }
        Ok(())
    }

    /// Runs one skill call; `rest` is the steps after it in its list (for binding open
    /// parameters).
    fn step(&mut self, step: &Step, rest: &[Node]) -> Result<(), Stopped> {
        self.count(&step.number)?;
        let number = self.report.steps.len() + 1;
        if (self.stop)() {
            return Err(self.fail(format!("cancelled before step {}", step.number)));
        }
        (self.progress)(Progress::Starting {
            step: number,
            total: self.total,
            number: &step.number,
            skill: &step.skill,
        });
        let mut bindings = Vec::new();
        let mut arguments = Vec::new();
        let mut unresolved = None;
        for (name, spec) in step.args.iter().filter(|(_, s)| *s != ArgSpec::Open) {
            match resolve(self.ctx, &self.env, name, spec, &mut bindings) {
                Ok(a) => arguments.push(a),
                Err(e) => {
                    unresolved = Some(e);
                    break;
                }
            }
        }
        if unresolved.is_none() && step.args.iter().any(|(_, s)| *s == ArgSpec::Open) {
            match crate::open::bind(self.library, self.ctx, step, rest, &self.env, &arguments) {
                Ok((chosen, why)) => {
                    arguments = chosen;
                    bindings.push(why);
                }
                Err(e) => unresolved = Some(e),
            }
        }
        let mut r = match unresolved {
            Some(reason) => not_started(number, &step.skill, arguments, bindings, reason),
            None => execute_step(
                self.rt,
                self.library,
                self.ctx,
                number,
                &step.skill,
                arguments,
                bindings,
            ),
        };
        r.number = step.number.clone();
        r.within = self.within.clone();
        self.report.sim_time += r.sim_time;
        (self.progress)(Progress::Finished(&r));
        let ok = r.succeeded();
        let failure = format!("{}: {}", r.label(), r.summary());
        self.report.steps.push(r);
        if ok { Ok(()) } else { Err(self.fail(failure)) }
    }
}

/// Resolves `spec` against the world as it is now and the loop variables of `env`.
fn resolve(
    ctx: &Context,
    env: &Env,
    name: &str,
    spec: &ArgSpec,
    bindings: &mut Vec<String>,
) -> Result<Argument, String> {
    Ok(match spec {
        ArgSpec::Entity(id) => Argument::entity(name, id),
        ArgSpec::Number(x) => Argument::number(name, *x),
        ArgSpec::Open => return Err(format!("`{name}` is open")),
        ArgSpec::Var(v) => match env.iter().rev().find(|(n, _)| n == v) {
            Some((_, id)) => Argument::entity(name, id),
            None => return Err(format!("`{name}`: `?{v}` is not bound")),
        },
        ArgSpec::Query(q) => {
            let q = q.bound(env);
            let world = ctx.world.read();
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
        number: step.to_string(),
        within: Vec::new(),
        skill: skill.to_string(),
        version: String::new(),
        arguments,
        bindings,
        sim_time: 0.0,
        changes: Vec::new(),
        primitive_calls: 0,
        result: StepResult::NotStarted { reason },
        trace: None,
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
            number: step.to_string(),
            within: Vec::new(),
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
            trace: run.trace.map(std::sync::Arc::new),
        },
        Err(reason) => not_started(step, skill, arguments, bindings, reason),
    }
}
