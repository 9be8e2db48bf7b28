//! Running one skill execution: preconditions, execution and postconditions on one
//! fresh instance, each call a world-model transaction.

use crate::bindings::SkillPlugin;
use crate::bindings::exports::skillhost::skill::skill as guest;
use crate::budget::{Cancel, HostStop};
use crate::clip::{self, Room};
use crate::host::HostState;
use crate::sandbox::MemoryRefused;
use crate::trace::{Answer, Event, Tape};
use crate::{Runtime, SharedRobot, SharedWorld, Skill};
use serde::Serialize;
use skillhost_domain::NUMBER_TYPE;
use skillhost_robot::{Capability, PrimitiveError};
use skillhost_world::{Change, ChangeSet, View, WorldError};
use std::time::Duration;
use wasmtime::Store;

/// What an execution acts on: the world model it reads and records into, and the robot
/// whose primitives it calls.
#[derive(Clone)]
pub struct Context {
    /// The world model.
    pub world: SharedWorld,
    /// The robot.
    pub robot: SharedRobot,
    /// Set it to stop the execution where it is (a run cancelled by an operator).
    pub cancel: Cancel,
}

impl Context {
    /// The one way the host writes the world model outside a skill's transaction (the
    /// monitor's and the goal check's corrections, teaching): one change, committed
    /// at once (journal first), with the error the caller must handle — a correction
    /// that was not stored must not be believed.
    pub fn correct(
        &self,
        change: skillhost_world::Change,
    ) -> Result<Vec<skillhost_world::Change>, skillhost_world::WorldError> {
        self.world.write().apply(change)
    }
}

/// The value of one argument.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ArgValue {
    /// An entity id.
    Entity(String),
    /// A number.
    Number(f64),
}

/// One named argument.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Argument {
    /// Parameter name.
    pub name: String,
    /// Value.
    pub value: ArgValue,
}

impl Argument {
    /// `name = entity`.
    pub fn entity(name: &str, id: &str) -> Argument {
        Argument {
            name: name.into(),
            value: ArgValue::Entity(id.into()),
        }
    }
    /// `name = number`.
    pub fn number(name: &str, value: f64) -> Argument {
        Argument {
            name: name.into(),
            value: ArgValue::Number(value),
        }
    }
}

/// The exported call an execution was in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, strum::Display)]
#[serde(rename_all = "kebab-case")]
#[strum(serialize_all = "kebab-case")]
pub enum Phase {
    /// Creating the instance.
    Instantiate,
    /// `describe`.
    Describe,
    /// `check-preconditions`.
    #[strum(to_string = "check-preconditions")]
    Preconditions,
    /// `execute`.
    Execute,
    /// `check-postconditions`.
    #[strum(to_string = "check-postconditions")]
    Postconditions,
}

/// Why the host stopped a guest call. Its world-model changes were discarded.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Abort {
    /// The call ran past its wall-clock budget.
    #[error("time budget of {budget_ms} ms exceeded")]
    TimeBudget {
        /// The budget [ms].
        budget_ms: u64,
    },
    /// The instance tried to grow its memory past the limit.
    #[error("memory limit exceeded: growth to {desired} bytes refused (limit {limit} bytes)")]
    MemoryLimit {
        /// Requested size [bytes].
        desired: usize,
        /// The limit [bytes].
        limit: usize,
    },
    /// The guest's call stack overflowed.
    #[error("stack overflow")]
    StackOverflow,
    /// The execution was cancelled while the guest ran.
    #[error("cancelled")]
    Cancelled,
    /// A per-execution limit was reached (primitive calls, world-model changes).
    #[error("limit reached: {message}")]
    Limit {
        /// Which limit.
        message: String,
    },
    /// The guest trapped, e.g. panicked.
    #[error("trap: {message}{}", panic.as_ref().map(|p| format!(" ({p})")).unwrap_or_default())]
    Trap {
        /// wasmtime's description.
        message: String,
        /// The guest's panic message, if it printed one.
        panic: Option<String>,
    },
    /// A hold condition of the skill stopped holding during execution.
    #[error("hold condition failed: {condition}: {reason} (after {after})")]
    HoldFailed {
        /// The condition, bound to the arguments, e.g. `(imply (holding BOX-2) (grasping))`.
        condition: String,
        /// Why it does not hold, e.g. `(grasping) is false`.
        reason: String,
        /// The primitive call after which it was found broken, e.g.
        /// `base.navigate-to (primitive call 1)`, or `the start of execution`.
        after: String,
    },
    /// The call returned but its changes no longer applied to the world model.
    #[error("world-model changes rejected at commit: {0}")]
    CommitRejected(String),
}

/// A condition that did not hold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConditionFailure {
    /// The condition.
    pub condition: String,
    /// What was found instead.
    pub reason: String,
}

/// The execution step that failed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepFailure {
    /// The step.
    pub step: String,
    /// Why.
    pub reason: String,
    /// The primitive error behind it.
    pub cause: Option<PrimitiveError>,
}

impl std::fmt::Display for StepFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.step, self.reason)?;
        if let Some(c) = &self.cause {
            // Skills often pass the primitive's message on as the reason.
            let c = c.to_string();
            if !self.reason.contains(&c) {
                write!(f, " ({c})")?;
            }
        }
        Ok(())
    }
}

/// How an execution ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "result", rename_all = "kebab-case")]
pub enum Outcome {
    /// Preconditions held, execution succeeded, postconditions held.
    Succeeded {
        /// The skill's summary line.
        summary: String,
        /// Measured values.
        values: Vec<(String, skillhost_world::Value)>,
    },
    /// The robot lacks capabilities the descriptor requires; nothing ran.
    MissingCapabilities {
        /// What is missing.
        missing: Vec<Capability>,
    },
    /// Some preconditions did not hold; nothing was executed.
    PreconditionsFailed {
        /// Each failed condition.
        failures: Vec<ConditionFailure>,
    },
    /// A step of execution failed.
    StepFailed {
        /// The step and the reason.
        failure: StepFailure,
    },
    /// A hold condition stopped holding while the skill ran: the host ended it there.
    HoldFailed {
        /// The condition, bound to the arguments.
        condition: String,
        /// Why it does not hold.
        reason: String,
        /// The primitive call after which it broke, or `the start of execution`.
        after: String,
    },
    /// Some predicted effects did not hold after execution.
    PostconditionsFailed {
        /// Each failed prediction.
        failures: Vec<ConditionFailure>,
    },
    /// The host stopped the guest.
    Aborted {
        /// Where.
        phase: Phase,
        /// Why.
        reason: Abort,
    },
}

impl Outcome {
    /// Whether the skill did what it was asked.
    pub fn succeeded(&self) -> bool {
        matches!(self, Outcome::Succeeded { .. })
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let list = |fs: &[ConditionFailure]| {
            fs.iter()
                .map(|c| format!("{}: {}", c.condition, c.reason))
                .collect::<Vec<_>>()
                .join("; ")
        };
        match self {
            Outcome::Succeeded { summary, .. } => write!(f, "succeeded: {summary}"),
            Outcome::MissingCapabilities { missing } => write!(
                f,
                "robot lacks required capabilities: {}",
                missing
                    .iter()
                    .map(|c| c.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Outcome::PreconditionsFailed { failures } => {
                write!(f, "preconditions failed: {}", list(failures))
            }
            Outcome::StepFailed { failure } => write!(f, "execution failed at {failure}"),
            Outcome::HoldFailed {
                condition,
                reason,
                after,
            } => write!(
                f,
                "hold condition failed: {condition}: {reason} (after {after})"
            ),
            Outcome::PostconditionsFailed { failures } => {
                write!(f, "postconditions failed: {}", list(failures))
            }
            Outcome::Aborted { phase, reason } => write!(f, "aborted in {phase}: {reason}"),
        }
    }
}

/// What a successful `execute` reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The skill's summary line.
    pub summary: String,
    /// Measured values.
    pub values: Vec<(String, skillhost_world::Value)>,
}

/// A primitive the skill called.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PrimitiveCall {
    /// `interface.function`.
    pub call: String,
    /// Simulated duration [s].
    pub duration: f64,
    /// The error it returned, if any.
    pub error: Option<String>,
}

/// Severity of a skill's log line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LogLevel {
    /// Trace.
    Trace,
    /// Debug.
    Debug,
    /// Info.
    Info,
    /// Warning.
    Warn,
    /// Error.
    Error,
}

/// One log line from a skill.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogLine {
    /// Severity.
    pub level: LogLevel,
    /// Text (cut at the line limit).
    pub message: String,
}

/// The record of one execution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Execution {
    /// Skill name.
    pub skill: String,
    /// Skill version.
    pub version: String,
    /// The arguments.
    pub arguments: Vec<Argument>,
    /// How it ended.
    pub outcome: Outcome,
    /// World-model changes committed, in order.
    pub committed: Vec<Change>,
    /// Primitives called, in order.
    pub calls: Vec<PrimitiveCall>,
    /// Simulated time spent in primitives [s].
    pub sim_time: f64,
    /// Log lines kept.
    pub logs: Vec<LogLine>,
    /// Log lines dropped at the cap.
    pub logs_dropped: u64,
    /// Captured stdout + stderr (up to the cap).
    pub output: String,
    /// Output bytes dropped at the cap.
    pub output_dropped: u64,
    /// Every call across the component boundary, when the runtime records traces
    /// ([`crate::RuntimeConfig::record_traces`]); not part of the JSON record.
    #[serde(skip)]
    pub trace: Option<crate::trace::Trace>,
}

/// Tick of the epoch clock that enforces time budgets.
pub(crate) const TICK: Duration = Duration::from_millis(2);

/// Runs one guest call under the time budget; commits its writes if it returns.
fn call<R>(
    rt: &Runtime,
    store: &mut Store<HostState>,
    world: &SharedWorld,
    committed: &mut Vec<Change>,
    f: impl FnOnce(&mut Store<HostState>) -> wasmtime::Result<R>,
) -> Result<R, Abort> {
    rt.arm_budget(store);
    // A call that returns after its deadline or a cancel (a guest woken from a sleep
    // returns before the next tick) is stopped like one caught running.
    let result = f(store).and_then(|r| {
        store.data().budget.check()?;
        Ok(r)
    });
    match result {
        Ok(r) => {
            let tx = std::mem::take(&mut store.data_mut().tx);
            if !tx.is_empty() {
                let mut world = world.write();
                let applied = world
                    .commit(&tx)
                    .map_err(|e: WorldError| Abort::CommitRejected(e.to_string()))?;
                committed.extend(applied);
            }
            Ok(r)
        }
        Err(e) => {
            store.data_mut().tx = ChangeSet::new();
            Err(classify(rt, store, e))
        }
    }
}

fn classify(rt: &Runtime, store: &Store<HostState>, e: wasmtime::Error) -> Abort {
    if let Some(desired) = store.data().limiter.refused {
        return Abort::MemoryLimit {
            desired,
            limit: rt.limits.memory,
        };
    }
    if let Some(m) = e.downcast_ref::<MemoryRefused>() {
        return Abort::MemoryLimit {
            desired: m.desired,
            limit: m.limit,
        };
    }
    if let Some(s) = e.downcast_ref::<HostStop>() {
        return match s {
            HostStop::TimeBudget => Abort::TimeBudget {
                budget_ms: rt.limits.call_time.as_millis() as u64,
            },
            HostStop::Cancelled => Abort::Cancelled,
            HostStop::Limit(message) => Abort::Limit {
                message: message.clone(),
            },
            HostStop::Hold {
                condition,
                reason,
                after,
            } => Abort::HoldFailed {
                condition: condition.clone(),
                reason: reason.clone(),
                after: after.clone(),
            },
            HostStop::Diverged => Abort::Trap {
                message: s.to_string(),
                panic: None,
            },
        };
    }
    match e.downcast_ref::<wasmtime::Trap>() {
        Some(wasmtime::Trap::Interrupt) => Abort::TimeBudget {
            budget_ms: rt.limits.call_time.as_millis() as u64,
        },
        Some(wasmtime::Trap::StackOverflow) => Abort::StackOverflow,
        _ => {
            let output = store.data().output.lock().text();
            // `{:#}`: the whole chain, so the trap's cause ("wasm trap: out of bounds
            // memory access" for an overflowed shadow stack, say) is in the message.
            Abort::Trap {
                message: format!("{e:#}"),
                panic: panic_message(&output),
            }
        }
    }
}

/// The last Rust panic message in the guest's output: the `panicked at` line and the
/// message line after it.
fn panic_message(output: &str) -> Option<String> {
    let lines: Vec<&str> = output.lines().collect();
    let i = lines.iter().rposition(|l| l.contains("panicked at"))?;
    let mut msg = lines[i].trim().to_string();
    if let Some(next) = lines.get(i + 1) {
        msg.push(' ');
        msg.push_str(next.trim());
    }
    Some(msg)
}

fn failures(limits: &crate::Limits, fs: Vec<guest::ConditionFailure>) -> Vec<ConditionFailure> {
    let mut room = Room::new(limits.report, limits.text);
    let mut out: Vec<ConditionFailure> = Vec::new();
    for c in fs {
        if !room.fits() {
            continue;
        }
        out.push(ConditionFailure {
            condition: room.take(c.condition),
            reason: room.take(c.reason),
        });
    }
    if room.dropped > 0 {
        out.push(ConditionFailure {
            condition: "…".into(),
            reason: format!("{} more failures left out (report limit)", room.dropped),
        });
    }
    out
}

/// Preconditions, then execution, then postconditions, stopping at the first failure.
fn run_phases(i: &mut Instance<'_>) -> Outcome {
    let aborted = |phase| move |reason| Outcome::Aborted { phase, reason };
    match i.check_preconditions() {
        Err(r) => return aborted(Phase::Preconditions)(r),
        Ok(Err(failures)) => return Outcome::PreconditionsFailed { failures },
        Ok(Ok(())) => {}
    }
    let Report { summary, values } = match i.execute() {
        Err(Abort::HoldFailed {
            condition,
            reason,
            after,
        }) => {
            return Outcome::HoldFailed {
                condition,
                reason,
                after,
            };
        }
        Err(r) => return aborted(Phase::Execute)(r),
        Ok(Err(failure)) => return Outcome::StepFailed { failure },
        Ok(Ok(report)) => report,
    };
    match i.check_postconditions() {
        Err(r) => aborted(Phase::Postconditions)(r),
        Ok(Err(failures)) => Outcome::PostconditionsFailed { failures },
        Ok(Ok(())) => Outcome::Succeeded { summary, values },
    }
}

/// Checks arguments against the parameters and the world model.
fn check_arguments(
    skill: &Skill,
    world: &SharedWorld,
    args: &[Argument],
) -> Result<Vec<guest::Argument>, String> {
    let params = &skill.descriptor().descriptor.parameters;
    for a in args {
        if !params.iter().any(|p| p.name == a.name) {
            let names: Vec<_> = params.iter().map(|p| p.name.as_str()).collect();
            return Err(format!(
                "unknown parameter `{}` (parameters: {})",
                a.name,
                names.join(", ")
            ));
        }
        if args.iter().filter(|b| b.name == a.name).count() > 1 {
            return Err(format!("parameter `{}` given twice", a.name));
        }
    }
    let world = world.read();
    let mut out = Vec::with_capacity(params.len());
    for p in params {
        let Some(a) = args.iter().find(|a| a.name == p.name) else {
            return Err(format!(
                "missing argument `{}` ({}: {})",
                p.name, p.type_name, p.description
            ));
        };
        let value = match (&a.value, p.type_name == NUMBER_TYPE) {
            (ArgValue::Number(n), true) if n.is_finite() => guest::ArgumentValue::Number(*n),
            (ArgValue::Number(n), true) => {
                return Err(format!(
                    "argument `{}` = {n} is not a finite number",
                    p.name
                ));
            }
            (ArgValue::Entity(id), false) => {
                let e = world.get(id).ok_or_else(|| {
                    format!("argument `{}`: no entity `{id}` in the world model", p.name)
                })?;
                if !world.kinds().is_a(&e.kind, &p.type_name) {
                    return Err(format!(
                        "argument `{}`: `{id}` is of kind `{}`, not `{}` or below",
                        p.name, e.kind, p.type_name
                    ));
                }
                guest::ArgumentValue::Entity(id.clone())
            }
            (ArgValue::Number(_), false) => {
                return Err(format!(
                    "argument `{}` must be an entity of kind `{}`, not a number",
                    p.name, p.type_name
                ));
            }
            (ArgValue::Entity(id), true) => {
                return Err(format!(
                    "argument `{}` must be a number, not `{id}`",
                    p.name
                ));
            }
        };
        out.push(guest::Argument {
            name: p.name.clone(),
            value,
        });
    }
    Ok(out)
}

/// One execution's instance: a fresh store and instance of a skill, with its
/// arguments checked, on which the three phases are called in order. Each call's
/// world-model writes commit when it returns and are discarded when it traps; after a
/// trap the instance is unusable (every later call returns the same abort).
pub struct Instance<'r> {
    rt: &'r Runtime,
    store: Store<HostState>,
    plugin: SkillPlugin,
    world: SharedWorld,
    args: Vec<guest::Argument>,
    committed: Vec<Change>,
    poisoned: Option<Abort>,
    /// The skill's hold conditions bound to the arguments, armed while `execute` runs.
    holds: Option<crate::holds::Holds>,
    /// The component's SHA-256 and the robot's profile, for the trace.
    digest: String,
    robot: String,
}

impl Instance<'_> {
    fn call<R: serde::Serialize>(
        &mut self,
        export: &'static str,
        f: impl FnOnce(&guest::Guest, &mut Store<HostState>, &[guest::Argument]) -> wasmtime::Result<R>,
    ) -> Result<R, Abort> {
        if let Some(a) = &self.poisoned {
            return Err(a.clone());
        }
        match &mut self.store.data_mut().tape {
            Tape::Replay(rp) => rp.during = export.into(),
            Tape::Record(rec) => rec.during = export,
            Tape::Off => {}
        }
        let (plugin, args) = (&self.plugin, &self.args);
        let r = call(
            self.rt,
            &mut self.store,
            &self.world,
            &mut self.committed,
            |s| f(plugin.skillhost_skill_skill(), s, args),
        );
        let answer = || match &r {
            Ok(v) => Answer::Ok(serde_json::to_value(v).unwrap_or(serde_json::Value::Null)),
            Err(a) => Answer::Aborted(a.to_string()),
        };
        match &mut self.store.data_mut().tape {
            Tape::Off => {}
            Tape::Record(rec) => rec.push(
                Event::Export {
                    name: export.into(),
                    result: answer(),
                },
                &self.rt.limits,
            ),
            Tape::Replay(rp) => {
                let result = answer();
                let agrees = matches!(
                    rp.events.get(rp.next),
                    Some(Event::Export { name, result: want }) if name == export && *want == result
                );
                if agrees {
                    rp.next += 1;
                } else if rp.diverged.is_none() {
                    let expected = rp.expected();
                    let actual = format!(
                        "the return of {}",
                        crate::trace::describe_call(
                            export,
                            &serde_json::Value::Null,
                            Some(&result)
                        )
                    );
                    rp.diverge(expected, actual);
                }
            }
        }
        if let Err(a) = &r {
            self.poisoned = Some(a.clone());
        }
        r
    }

    /// Calls `check-preconditions`.
    pub fn check_preconditions(&mut self) -> Result<Result<(), Vec<ConditionFailure>>, Abort> {
        Ok(self
            .call("check-preconditions", |g, s, a| {
                g.call_check_preconditions(s, a)
            })?
            .map_err(|f| failures(&self.rt.limits, f)))
    }

    /// Calls `execute`; on success returns the summary line and measured values. The
    /// skill's hold conditions are checked first and after every motion it makes; one
    /// that breaks ends it with [`Abort::HoldFailed`].
    pub fn execute(&mut self) -> Result<Result<Report, StepFailure>, Abort> {
        if let Some(a) = &self.poisoned {
            return Err(a.clone());
        }
        self.store.data_mut().holds = self.holds.clone();
        if let Some(b) = self.store.data().broken_hold() {
            self.store.data_mut().holds = None;
            return Err(Abort::HoldFailed {
                condition: b.condition,
                reason: b.reason,
                after: "the start of execution".into(),
            });
        }
        let r = self.call("execute", |g, s, a| g.call_execute(s, a));
        self.store.data_mut().holds = None;
        Ok(r?
            .map(|r| report(&self.rt.limits, r))
            .map_err(|f| step_failure(&self.rt.limits, f)))
    }

    /// Calls `check-postconditions`.
    pub fn check_postconditions(&mut self) -> Result<Result<(), Vec<ConditionFailure>>, Abort> {
        Ok(self
            .call("check-postconditions", |g, s, a| {
                g.call_check_postconditions(s, a)
            })?
            .map_err(|f| failures(&self.rt.limits, f)))
    }

    /// World-model changes committed by this instance so far.
    pub fn committed(&self) -> &[Change] {
        &self.committed
    }

    /// The record of this instance's execution, which ended with `outcome`: built once,
    /// from what the phases left in the store.
    fn finish(self, skill: &Skill, arguments: &[Argument], outcome: Outcome) -> Execution {
        let mut state = self.store.into_data();
        let trace = match std::mem::take(&mut state.tape) {
            Tape::Record(rec) => {
                let (events, truncated) = rec.finish();
                Some(crate::trace::Trace {
                    format: crate::trace::TRACE_FORMAT,
                    skill: skill.name().into(),
                    version: skill.version().to_string(),
                    component_sha256: self.digest,
                    wit: crate::PACKAGE_VERSION.into(),
                    robot: self.robot,
                    arguments: serde_json::to_value(&self.args).unwrap_or(serde_json::Value::Null),
                    events,
                    truncated,
                    outcome: outcome.to_string(),
                })
            }
            Tape::Off | Tape::Replay(_) => None,
        };
        let out = state.output.lock();
        Execution {
            skill: skill.name().into(),
            version: skill.version().to_string(),
            arguments: arguments.to_vec(),
            outcome,
            committed: self.committed,
            // A fold, not `sum()`: an empty float sum is -0.0.
            sim_time: state.calls.iter().fold(0.0, |t, c| t + c.duration),
            calls: state.calls,
            logs: state.logs,
            logs_dropped: state.log_dropped,
            output: out.text(),
            output_dropped: out.dropped,
            trace,
        }
    }
}

fn report(limits: &crate::Limits, r: guest::ExecutionReport) -> Report {
    let mut room = Room::new(limits.report, limits.text);
    let summary = room.take(r.summary);
    let mut values = Vec::new();
    for a in r.values {
        if !room.fits() {
            continue;
        }
        let name = room.take(a.name);
        let value = match skillhost_world::Value::from(a.value) {
            skillhost_world::Value::Text(t) => skillhost_world::Value::Text(room.take(t)),
            v => v,
        };
        values.push((name, value));
    }
    if room.dropped > 0 {
        values.push((
            "values-left-out".into(),
            skillhost_world::Value::Int(room.dropped as i64),
        ));
    }
    Report { summary, values }
}

fn step_failure(limits: &crate::Limits, f: guest::StepFailure) -> StepFailure {
    StepFailure {
        step: clip::text(f.step, limits.text),
        reason: clip::text(f.reason, limits.text),
        cause: f.cause.as_ref().map(Into::into),
    }
}

/// The entity arguments, which the write scope starts from.
fn entity_arguments(args: &[guest::Argument]) -> Vec<String> {
    args.iter()
        .filter_map(|a| match &a.value {
            guest::ArgumentValue::Entity(id) => Some(id.clone()),
            guest::ArgumentValue::Number(_) => None,
        })
        .collect()
}

impl Execution {
    /// The record of an execution that ended before any guest code ran to completion
    /// (missing capabilities, an aborted instantiation): nothing called, nothing changed.
    fn without_instance(skill: &Skill, arguments: &[Argument], outcome: Outcome) -> Execution {
        Execution {
            skill: skill.name().into(),
            version: skill.version().to_string(),
            arguments: arguments.to_vec(),
            outcome,
            committed: Vec::new(),
            calls: Vec::new(),
            sim_time: 0.0,
            logs: Vec::new(),
            logs_dropped: 0,
            output: String::new(),
            output_dropped: 0,
            trace: None,
        }
    }
}

/// Why an instance could not be created. Every instantiation (an execution's, a
/// replay's) comes out through [`Runtime::new_plugin`] as one of these.
enum InstantiateError {
    /// The host refused to start (bad arguments, no resources, a trap in the
    /// component's start-up code).
    Exec(crate::ExecError),
    /// The guest was stopped while instantiating (e.g. memory limit): an execution
    /// records it as [`Outcome::Aborted`] in [`Phase::Instantiate`].
    Aborted(Abort),
}

impl InstantiateError {
    /// As an error, for callers with no execution record to put an abort in.
    fn into_exec(self, skill: &Skill) -> crate::ExecError {
        match self {
            InstantiateError::Exec(e) => e,
            InstantiateError::Aborted(a) => crate::ExecError::Instantiate {
                skill: skill.name().into(),
                message: a.to_string(),
            },
        }
    }
}

impl Runtime {
    /// Checks `args` against the skill's parameters and the world model, and creates a
    /// fresh instance for one execution.
    pub fn instantiate<'r>(
        &'r self,
        skill: &Skill,
        ctx: &Context,
        args: &[Argument],
    ) -> Result<Instance<'r>, crate::ExecError> {
        self.try_instantiate(skill, ctx, args)
            .map_err(|e| e.into_exec(skill))
    }

    /// Instantiates `skill` in `store`, classifying a failure the one way both an
    /// execution and a replay report it.
    fn new_plugin(
        &self,
        skill: &Skill,
        store: &mut Store<HostState>,
    ) -> Result<SkillPlugin, InstantiateError> {
        skill
            .pre
            .instantiate(&mut *store)
            .map_err(|e| match classify(self, store, e) {
                Abort::Trap { message, .. } => {
                    InstantiateError::Exec(crate::ExecError::Instantiate {
                        skill: skill.name().into(),
                        message,
                    })
                }
                other => InstantiateError::Aborted(other),
            })
    }

    fn try_instantiate<'r>(
        &'r self,
        skill: &Skill,
        ctx: &Context,
        args: &[Argument],
    ) -> Result<Instance<'r>, InstantiateError> {
        let guest_args = check_arguments(skill, &ctx.world, args).map_err(|message| {
            InstantiateError::Exec(crate::ExecError::Arguments {
                skill: skill.name().into(),
                message,
            })
        })?;
        let mut store = self.store(HostState::new(
            ctx.world.clone(),
            Some(ctx.robot.clone()),
            &self.limits,
            self.ticks.clone(),
            ctx.cancel.clone(),
        ));
        store.data_mut().limit_writes(entity_arguments(&guest_args));
        if self.record_traces {
            store.data_mut().tape = Tape::Record(Default::default());
        }
        let robot = ctx.robot.lock().info().profile;
        let plugin = self.new_plugin(skill, &mut store)?;
        Ok(Instance {
            rt: self,
            store,
            plugin,
            world: ctx.world.clone(),
            holds: crate::holds::Holds::new(skill.descriptor(), &guest_args),
            args: guest_args,
            committed: Vec::new(),
            poisoned: None,
            digest: skill.digest().into(),
            robot,
        })
    }

    /// Executes `skill` with `args`: checks capabilities and arguments, then on one
    /// fresh instance calls `check-preconditions`, `execute` and
    /// `check-postconditions`, committing each call's world-model writes when it
    /// returns and discarding them when it traps.
    pub fn execute(
        &self,
        skill: &Skill,
        ctx: &Context,
        args: &[Argument],
    ) -> Result<Execution, crate::ExecError> {
        let have = ctx.robot.lock().info().capabilities;
        let missing: Vec<Capability> = skill
            .capabilities()
            .iter()
            .copied()
            .filter(|c| !have.contains(c))
            .collect();
        if !missing.is_empty() {
            check_arguments(skill, &ctx.world, args).map_err(|message| {
                crate::ExecError::Arguments {
                    skill: skill.name().into(),
                    message,
                }
            })?;
            let outcome = Outcome::MissingCapabilities { missing };
            return Ok(Execution::without_instance(skill, args, outcome));
        }
        let mut instance = match self.try_instantiate(skill, ctx, args) {
            Ok(i) => i,
            Err(InstantiateError::Exec(e)) => return Err(e),
            Err(InstantiateError::Aborted(reason)) => {
                let outcome = Outcome::Aborted {
                    phase: Phase::Instantiate,
                    reason,
                };
                return Ok(Execution::without_instance(skill, args, outcome));
            }
        };
        let outcome = run_phases(&mut instance);
        let record = instance.finish(skill, args, outcome);
        ctx.robot.lock().execution_finished();
        Ok(record)
    }

    /// Re-runs `skill` against `trace` offline: no robot and no world model; every
    /// import is answered from the trace, and every call and export result is compared
    /// with it. With the recorded component the replay is exact; with another build the
    /// report names the first call where it behaves differently.
    pub fn replay(
        &self,
        skill: &Skill,
        trace: &crate::trace::Trace,
    ) -> Result<crate::trace::ReplayReport, crate::ExecError> {
        let started = std::time::Instant::now();
        let args: Vec<guest::Argument> =
            serde_json::from_value(trace.arguments.clone()).map_err(|e| {
                crate::ExecError::Arguments {
                    skill: skill.name().into(),
                    message: format!("the trace's arguments cannot be read: {e}"),
                }
            })?;
        let world: SharedWorld = Default::default();
        let mut state = HostState::new(
            world.clone(),
            None,
            &self.limits,
            self.ticks.clone(),
            Cancel::default(),
        );
        state.tape = Tape::Replay(crate::trace::Replayer {
            events: trace.events.clone(),
            next: 0,
            during: "instantiation".into(),
            diverged: None,
            truncated: trace.truncated.clone(),
        });
        let mut store = self.store(state);
        let plugin = self
            .new_plugin(skill, &mut store)
            .map_err(|e| e.into_exec(skill))?;
        let mut instance = Instance {
            rt: self,
            store,
            plugin,
            world,
            holds: None,
            args,
            committed: Vec::new(),
            poisoned: None,
            digest: skill.digest().into(),
            robot: trace.robot.clone(),
        };
        // The exports the trace has, in its order; the host decided that order from the
        // recorded results, so a diverging build is still asked the same questions.
        // A trace cut at its size limit ends inside an export whose return it lacks:
        // that one is called too, and the replay reports the cut where it runs past it.
        let exports: Vec<String> = trace
            .events
            .iter()
            .filter_map(|e| match e {
                Event::Export { name, .. } => Some(name.clone()),
                Event::Import { .. } => None,
            })
            .chain(trace.truncated.iter().filter_map(|t| t.during.clone()))
            .collect();
        for export in &exports {
            let _ = match export.as_str() {
                "check-preconditions" => instance.check_preconditions().map(|_| ()),
                "execute" => instance.execute().map(|_| ()),
                "check-postconditions" => instance.check_postconditions().map(|_| ()),
                other => {
                    return Err(crate::ExecError::Arguments {
                        skill: skill.name().into(),
                        message: format!("the trace names an unknown export `{other}`"),
                    });
                }
            };
            let Tape::Replay(rp) = &instance.store.data().tape else {
                unreachable!("a replay store")
            };
            if rp.diverged.is_some() {
                break;
            }
        }
        let Tape::Replay(mut rp) = std::mem::take(&mut instance.store.data_mut().tape) else {
            unreachable!("a replay store")
        };
        if rp.diverged.is_none() && rp.next < rp.events.len() {
            rp.during = "the end".into();
            let expected = rp.expected();
            rp.diverge(expected, "nothing more".into());
        }
        Ok(crate::trace::ReplayReport {
            skill: skill.name().into(),
            same_component: skill.digest() == trace.component_sha256,
            agreed: rp.diverged.as_ref().map_or(rp.next, |d| d.event),
            events: rp.events.len(),
            divergence: rp.diverged,
            wall_time: started.elapsed().as_secs_f64(),
        })
    }

    /// A store with this runtime's sandbox settings.
    pub(crate) fn store(&self, state: HostState) -> Store<HostState> {
        let mut store = Store::new(&self.engine, state);
        store.limiter(|s| &mut s.limiter);
        store.set_hostcall_fuel(self.limits.hostcall_data);
        // Every tick looks at the deadline and the cancel flag (`budget::on_tick`).
        store.epoch_deadline_callback(crate::budget::on_tick);
        // Instantiation runs guest code too: it gets a budget of its own.
        self.arm_budget(&mut store);
        store
    }

    /// Starts the budget of one guest call: its deadline from now, checked every tick.
    fn arm_budget(&self, store: &mut Store<HostState>) {
        let ticks = (self.limits.call_time.as_nanos() / TICK.as_nanos()) as u64 + 1;
        store.data_mut().budget.deadline = self.ticks.now() + ticks;
        store.set_epoch_deadline(1);
    }

    /// Calls `describe` on an instance of its own with an empty world and no robot.
    pub(crate) fn describe(
        &self,
        pre: &crate::bindings::SkillPluginPre<HostState>,
    ) -> Result<guest::Descriptor, Abort> {
        let world: SharedWorld = Default::default();
        let mut store = self.store(HostState::new(
            world.clone(),
            None,
            &self.limits,
            self.ticks.clone(),
            Cancel::new(),
        ));
        let plugin = pre
            .instantiate(&mut store)
            .map_err(|e| classify(self, &store, e))?;
        let mut discard = Vec::new();
        call(self, &mut store, &world, &mut discard, |s| {
            plugin.skillhost_skill_skill().call_describe(s)
        })
    }
}
