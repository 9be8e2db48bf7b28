//! Runs: tasks and goals submitted to the host, queued and executed one at a time on
//! its robot (one robot does one thing at a time). A run pins the active version of
//! every skill when it *starts*, and keeps them to its end. With a state directory
//! every record is stored as it changes; runs a restart finds queued or running are
//! marked interrupted, and a goal run can be resumed (it replans from the world as it
//! is then).

use crate::events::{Event, Events};
use parking_lot::Mutex;
use serde::{Deserialize, Serialize};
use skillhost_registry::Registry;
use skillhost_runtime::{Context, Runtime};
use skillhost_state::{StateDb, StoredRun};
use skillhost_tasks::{
    Decision, Library, MonitorOptions, Progress, SkillSource, Task, run_goal_from, run_until,
};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};

/// Where a run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, strum::IntoStaticStr)]
#[serde(rename_all = "kebab-case")]
#[strum(serialize_all = "kebab-case")]
pub enum RunState {
    /// Waiting for the robot.
    Queued,
    /// Executing.
    Running,
    /// Ended, every step (or the goal) reached.
    Succeeded,
    /// Ended with a failure.
    Failed,
    /// A goal run that ended with the goal holding in the world model but facts it
    /// depends on not confirmed by any observation (the report lists them).
    Unverified,
    /// Cancelled before it ended.
    Cancelled,
    /// The host stopped (crashed or was killed) before it ended.
    Interrupted,
}

impl RunState {
    /// Queued or running.
    pub fn is_live(self) -> bool {
        matches!(self, RunState::Queued | RunState::Running)
    }

    fn name(self) -> &'static str {
        self.into()
    }
}

/// A run's record.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunRecord {
    /// Its id.
    pub id: u64,
    /// `task` or `goal`.
    pub kind: String,
    /// The task's name, or the goal's text.
    pub name: String,
    /// Where it is.
    pub state: RunState,
    /// The registry generation its skills were pinned at (once started).
    pub generation: Option<u64>,
    /// The skill versions it runs with (once started).
    pub versions: BTreeMap<String, String>,
    /// The task or goal report (once ended).
    pub report: Option<serde_json::Value>,
    /// The interrupted run this one resumes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resumes: Option<u64>,
    /// The run that resumed this one (an interrupted run resumes once).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resumed_by: Option<u64>,
}

/// The registry's active skills, for goal runs that follow hot swaps.
struct Active<'a>(&'a Registry);

impl SkillSource for Active<'_> {
    fn generation(&self) -> u64 {
        self.0.generation()
    }

    fn snapshot(&self) -> (Library, u64) {
        let (skills, generation) = self.0.pin_all();
        (skills.into_iter().collect(), generation)
    }
}

/// What to run.
pub enum Work {
    /// A checked task.
    Task(Task),
    /// A goal in the descriptor language.
    Goal(String),
}

impl Work {
    /// What is stored of it: a goal's text (enough to resume it), a task's name.
    fn stored(&self) -> serde_json::Value {
        match self {
            Work::Task(t) => serde_json::json!({ "task": t.name }),
            Work::Goal(g) => serde_json::json!({ "goal": g }),
        }
    }
}

/// Runs kept (the newest; queued and running ones always) unless configured otherwise.
pub const DEFAULT_KEEP_RUNS: usize = 1000;
/// Runs that may wait in the queue unless configured otherwise.
pub const DEFAULT_MAX_QUEUED: usize = 100;
/// Largest report kept whole [bytes of JSON] unless configured otherwise.
pub const DEFAULT_MAX_REPORT: usize = 1 << 20;

/// How many runs a host keeps and queues, and how much of each report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunLimits {
    /// Ended runs kept, in memory and in the state database (the newest).
    pub keep: usize,
    /// Runs that may wait in the queue; a submission beyond is refused (`queue-full`).
    pub max_queued: usize,
    /// A report larger than this [bytes of JSON] is kept truncated, with a note.
    pub max_report: usize,
}

impl Default for RunLimits {
    fn default() -> Self {
        RunLimits {
            keep: DEFAULT_KEEP_RUNS,
            max_queued: DEFAULT_MAX_QUEUED,
            max_report: DEFAULT_MAX_REPORT,
        }
    }
}

/// Where a host's runs are kept and how many: the state directory (if any), the runs
/// stored there, the limits.
pub struct RunStore {
    /// The state directory.
    pub state: Option<Arc<StateDb>>,
    /// The runs it holds.
    pub stored: Vec<StoredRun>,
    /// How many runs are kept and queued.
    pub limits: RunLimits,
}

/// The queue is full: the submission is refused (503 `queue-full`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{queued} runs are waiting already (the most this host queues, --max-queued-runs); try again later"
)]
pub struct QueueFull {
    /// Runs waiting.
    pub queued: usize,
}

/// The most the note of a truncated report takes [bytes of JSON, about].
pub const MAX_REPORT_NOTE: usize = 1024;

/// `report` as kept: whole if its JSON is at most `max` bytes, else its small top-level
/// fields — together at most `max` bytes — with `"truncated": true` and a note saying
/// what was dropped (at most [`MAX_REPORT_NOTE`] bytes more).
pub fn bounded_report(report: serde_json::Value, max: usize) -> serde_json::Value {
    let size = report.to_string().len();
    if size <= max {
        return report;
    }
    let mut kept = serde_json::Map::new();
    let mut dropped = Vec::new();
    if let serde_json::Value::Object(fields) = report {
        let each = (max / 8).max(256);
        // `{}`, then `"key":value,` for each kept field.
        let mut total = 2;
        for (k, v) in fields {
            let len = v.to_string().len();
            let cost = serde_json::Value::String(k.clone()).to_string().len() + len + 2;
            if len <= each && total + cost <= max {
                total += cost;
                kept.insert(k, v);
            } else {
                let n = v.as_array().map(Vec::len);
                dropped.push(match n {
                    Some(n) => format!("{k} ({n} items)"),
                    None => k,
                });
            }
        }
    }
    let mut names = String::new();
    for (i, d) in dropped.iter().enumerate() {
        if names.len() + d.len() > MAX_REPORT_NOTE / 2 {
            names.push_str(&format!(" and {} more", dropped.len() - i));
            break;
        }
        if i > 0 {
            names.push_str(", ");
        }
        names.push_str(d);
    }
    kept.insert("truncated".into(), serde_json::Value::Bool(true));
    kept.insert(
        "note".into(),
        serde_json::Value::String(format!(
            "the report was {size} bytes of JSON, over this host's limit of {max} (--max-report-bytes); dropped: {}",
            if dropped.is_empty() { "everything".into() } else { names }
        )),
    );
    serde_json::Value::Object(kept)
}

/// Why a run cannot be resumed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResumeError {
    /// No such run.
    #[error("no run {0}")]
    Unknown(u64),
    /// Only interrupted runs resume.
    #[error("run {id} is {state}, not interrupted")]
    NotInterrupted {
        /// The run.
        id: u64,
        /// Its state.
        state: &'static str,
    },
    /// Only goal runs resume: a task's remaining steps may no longer fit the world.
    #[error("run {0} is a task run; only goal runs resume (by replanning) — submit the task again")]
    NotAGoal(u64),
    /// It was resumed already.
    #[error("run {id} was resumed already, by run {by}")]
    AlreadyResumed {
        /// The run.
        id: u64,
        /// The run that resumed it.
        by: u64,
    },
    /// The queue is full.
    #[error(transparent)]
    QueueFull(#[from] QueueFull),
}

struct Entry {
    record: RunRecord,
    cancel: Arc<AtomicBool>,
    work: serde_json::Value,
}

struct Job {
    id: u64,
    work: Work,
    cancel: Arc<AtomicBool>,
}

/// The runs of a host and the worker that executes them.
pub struct Runs {
    records: Mutex<BTreeMap<u64, Entry>>,
    next: AtomicU64,
    queue: Mutex<mpsc::Sender<Job>>,
    state: Option<Arc<StateDb>>,
    limits: RunLimits,
    /// Runs waiting in the queue.
    queued: AtomicUsize,
    /// Traces of the newest failed executions, for `skillhost replay`.
    traces: Mutex<std::collections::VecDeque<KeptTrace>>,
}

/// How many traces of failed executions a host keeps (the newest; older ones go).
pub const KEPT_TRACES: usize = 32;
/// How many bytes (as JSON) the kept traces may hold in all; the oldest go first. Each
/// is at most about the runtime's `trace_bytes` (2 MiB), so at least 16 fit.
pub const KEPT_TRACE_BYTES: usize = 32 << 20;

/// The trace of one failed execution in a run.
#[derive(Debug, Clone)]
pub struct KeptTrace {
    /// The run.
    pub run: u64,
    /// The step (call number) in it.
    pub step: usize,
    /// What `GET /runs/{id}/traces` lists of it: step, skill, version, outcome,
    /// events, truncated, component_sha256.
    pub summary: serde_json::Value,
    /// The trace as JSON (what `skillhost replay` reads), kept serialized: its length
    /// is what it costs in memory, and what [`KEPT_TRACE_BYTES`] bounds.
    pub json: Arc<str>,
}

impl KeptTrace {
    /// Step `step` of run `run`, whose execution left `trace`.
    fn new(run: u64, step: usize, trace: &skillhost_runtime::trace::Trace) -> KeptTrace {
        KeptTrace {
            run,
            step,
            summary: serde_json::json!({
                "step": step,
                "skill": trace.skill,
                "version": trace.version,
                "outcome": trace.outcome,
                "events": trace.events.len(),
                "truncated": trace.truncated,
                "component_sha256": trace.component_sha256,
            }),
            json: serde_json::to_string(trace).unwrap_or_default().into(),
        }
    }
}

/// Saves the robot's own state (if it has one) to `state`.
pub(crate) fn save_robot(state: &StateDb, ctx: &Context) {
    let saved = ctx.robot.lock().save_state();
    if let Some(text) = saved {
        let _ = state.set(skillhost_state::COMPANION, &Some(text));
    }
}

impl Runs {
    /// Starts the worker thread on `ctx`, with the runs `state` kept (if any): those
    /// that were queued or running are marked interrupted, and their ids in `interrupted`.
    pub fn start(
        rt: Arc<Runtime>,
        registry: Arc<Registry>,
        ctx: Context,
        events: Events,
        store: RunStore,
        interrupted: &mut Vec<u64>,
    ) -> Arc<Runs> {
        let RunStore {
            state,
            stored,
            limits,
        } = store;
        let (tx, rx) = mpsc::channel::<Job>();
        let mut records = BTreeMap::new();
        // Ids continue after every stored row, also one that no longer parses.
        let after = stored.iter().map(|s| s.id).max().unwrap_or(0);
        for s in stored {
            let Ok(mut record) = serde_json::from_value::<RunRecord>(s.record) else {
                continue;
            };
            if matches!(record.state, RunState::Queued | RunState::Running) {
                record.state = RunState::Interrupted;
                interrupted.push(record.id);
            }
            let entry = Entry {
                record,
                cancel: Arc::default(),
                work: s.work,
            };
            records.insert(s.id, entry);
        }
        let next = after + 1;
        let runs = Arc::new(Runs {
            records: Mutex::new(records),
            next: AtomicU64::new(next),
            queue: Mutex::new(tx),
            state,
            limits,
            queued: AtomicUsize::new(0),
            traces: Mutex::new(Default::default()),
        });
        for id in interrupted.iter() {
            runs.save(&runs.lock(), *id);
        }
        runs.prune(&mut runs.lock());
        let worker = runs.clone();
        std::thread::Builder::new()
            .name("skillhost-runs".into())
            .spawn(move || {
                for job in rx {
                    // A panic in a run (a bug in the host code it calls) fails that run
                    // and leaves the worker running the queue.
                    let id = job.id;
                    let run = std::panic::AssertUnwindSafe(|| {
                        worker.execute(&rt, &registry, &ctx, &events, job);
                    });
                    if let Err(panic) = std::panic::catch_unwind(run) {
                        let message = panic
                            .downcast_ref::<&str>()
                            .map(|s| (*s).to_string())
                            .or_else(|| panic.downcast_ref::<String>().cloned())
                            .unwrap_or_else(|| "a panic".into());
                        worker.update(id, &events, |r| {
                            r.state = RunState::Failed;
                            r.report = Some(serde_json::json!({
                                "error": format!("the run panicked: {message}")
                            }));
                        });
                    }
                }
            })
            .expect("a thread for the runs");
        runs
    }

    fn lock(&self) -> parking_lot::MutexGuard<'_, BTreeMap<u64, Entry>> {
        self.records.lock()
    }

    /// Stores run `id` (with a state directory).
    fn save(&self, records: &BTreeMap<u64, Entry>, id: u64) {
        if let (Some(state), Some(e)) = (&self.state, records.get(&id)) {
            let record = serde_json::to_value(&e.record).unwrap_or_default();
            let _ = state.save_run(&StoredRun {
                id,
                record,
                work: e.work.clone(),
            });
        }
    }

    /// Forgets the oldest ended runs beyond the limit (in memory and in the state
    /// database); queued and running ones stay.
    fn prune(&self, records: &mut BTreeMap<u64, Entry>) {
        if records.len() <= self.limits.keep {
            return;
        }
        let excess = records.len() - self.limits.keep;
        let gone: Vec<u64> = records
            .iter()
            .filter(|(_, e)| !matches!(e.record.state, RunState::Queued | RunState::Running))
            .map(|(id, _)| *id)
            .take(excess)
            .collect();
        for id in &gone {
            records.remove(id);
        }
        if let Some(state) = &self.state {
            let _ = state.delete_runs(&gone);
        }
    }

    fn update(&self, id: u64, events: &Events, f: impl FnOnce(&mut RunRecord)) {
        let changed = {
            let mut records = self.lock();
            let Some(e) = records.get_mut(&id) else {
                return;
            };
            let before = e.record.state;
            f(&mut e.record);
            if let Some(report) = e.record.report.take() {
                e.record.report = Some(bounded_report(report, self.limits.max_report));
            }
            let state = e.record.state;
            self.save(&records, id);
            if !matches!(state, RunState::Queued | RunState::Running) {
                self.prune(&mut records);
            }
            (state != before).then_some(state)
        };
        // After the lock: the event log's write need not hold up readers of the runs.
        if let Some(state) = changed {
            events.send(Event::Run {
                id,
                state: state.name().into(),
            });
        }
    }

    fn execute(&self, rt: &Runtime, registry: &Registry, ctx: &Context, events: &Events, job: Job) {
        self.queued.fetch_sub(1, Ordering::Relaxed);
        if job.cancel.load(Ordering::Relaxed) {
            self.update(job.id, events, |r| r.state = RunState::Cancelled);
            return;
        }
        // The job's cancel flag reaches into the running skill: a cancelled run stops
        // at the next epoch tick or host call, not only between steps.
        let ctx = &Context {
            cancel: skillhost_runtime::Cancel::from_flag(job.cancel.clone()),
            ..ctx.clone()
        };
        let (library, generation) = Active(registry).snapshot();
        self.update(job.id, events, |r| {
            r.state = RunState::Running;
            r.generation = Some(generation);
            r.versions = library
                .iter()
                .map(|s| (s.name().to_string(), s.version().to_string()))
                .collect();
        });
        let id = job.id;
        let step_event = |s: &skillhost_tasks::StepReport| {
            if let Some(state) = &self.state {
                save_robot(state, ctx);
            }
            if !s.succeeded()
                && let Some(trace) = &s.trace
            {
                self.keep_trace(KeptTrace::new(id, s.step, trace));
            }
            use skillhost_world::View as _;
            let world = ctx.world.read();
            Event::Step {
                id,
                step: s.step,
                skill: s.skill.clone(),
                version: s.version.clone(),
                succeeded: s.succeeded(),
                summary: s.summary(),
                changes: s.changes.len(),
                revision: world.revision(),
                robot: world
                    .entities()
                    .into_iter()
                    .find(|e| e.kind == "robot")
                    .map(|e| {
                        let t = e.pose.translation;
                        [t.x, t.y, e.pose.rotation.euler_angles().2]
                    }),
                at_ms: std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| d.as_millis() as u64),
            }
        };
        let (succeeded, unverified, report) = match job.work {
            Work::Task(task) => {
                let cancel = job.cancel.clone();
                let report = run_until(
                    rt,
                    &library,
                    ctx,
                    &task,
                    &mut |p| {
                        if let Progress::Finished(s) = p {
                            events.send(step_event(s));
                        }
                    },
                    &move || cancel.load(Ordering::Relaxed),
                );
                (report.succeeded, false, serde_json::to_value(&report))
            }
            Work::Goal(goal) => {
                // A goal run follows the active skills (and replans when the planning
                // domain changes); a task run keeps the ones it started with.
                let result = run_goal_from(
                    rt,
                    &Active(registry),
                    ctx,
                    &goal,
                    &MonitorOptions::default(),
                    &mut |d| {
                        if let Decision::Step(s) = d {
                            events.send(step_event(s));
                        }
                    },
                );
                match result {
                    Ok(report) => (
                        report.succeeded,
                        !report.unconfirmed.is_empty(),
                        serde_json::to_value(&report),
                    ),
                    Err(e) => (
                        false,
                        false,
                        Ok(serde_json::json!({ "error": e.to_string() })),
                    ),
                }
            }
        };
        if let Some(state) = &self.state {
            save_robot(state, ctx);
        }
        let cancelled = job.cancel.load(Ordering::Relaxed) && !succeeded;
        self.update(id, events, |r| {
            r.report = report.ok();
            r.state = match (succeeded, cancelled, unverified) {
                (true, ..) => RunState::Succeeded,
                (false, true, _) => RunState::Cancelled,
                (false, false, true) => RunState::Unverified,
                (false, false, false) => RunState::Failed,
            };
        });
    }

    /// Queues `work`; its id. Refused when [`RunLimits::max_queued`] runs wait already.
    pub fn submit(
        &self,
        kind: &'static str,
        name: String,
        work: Work,
        events: &Events,
    ) -> Result<u64, QueueFull> {
        self.reserve()?;
        let id = self.next.fetch_add(1, Ordering::Relaxed);
        Ok(self.queue_run(id, kind, name, work, None, events))
    }

    /// Takes a place in the queue, if there is one.
    fn reserve(&self) -> Result<(), QueueFull> {
        let max = self.limits.max_queued;
        self.queued
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |n| {
                (n < max).then_some(n + 1)
            })
            .map(|_| ())
            .map_err(|queued| QueueFull { queued })
    }

    /// Runs waiting in the queue.
    pub fn queued(&self) -> usize {
        self.queued.load(Ordering::Relaxed)
    }

    fn queue_run(
        &self,
        id: u64,
        kind: &'static str,
        name: String,
        work: Work,
        resumes: Option<u64>,
        events: &Events,
    ) -> u64 {
        let cancel = Arc::new(AtomicBool::new(false));
        let record = RunRecord {
            id,
            kind: kind.into(),
            name,
            state: RunState::Queued,
            generation: None,
            versions: BTreeMap::new(),
            report: None,
            resumes,
            resumed_by: None,
        };
        {
            let mut records = self.lock();
            let entry = Entry {
                record,
                cancel: cancel.clone(),
                work: work.stored(),
            };
            records.insert(id, entry);
            self.save(&records, id);
        }
        events.send(Event::Run {
            id,
            state: "queued".into(),
        });
        let sent = self.queue.lock().send(Job { id, work, cancel });
        if sent.is_err() {
            // No worker (it is gone): the run never starts, and frees its place.
            self.queued.fetch_sub(1, Ordering::Relaxed);
            self.update(id, events, |r| {
                r.state = RunState::Failed;
                r.report = Some(serde_json::json!({ "error": "the host's run worker is gone" }));
            });
        }
        id
    }

    /// Queues a new goal run for the interrupted goal run `id`; the new run's id.
    pub fn resume(&self, id: u64, events: &Events) -> Result<u64, ResumeError> {
        // Checked and marked under one lock: two resumes of one run cannot both pass.
        self.reserve()?;
        let checked = self.resume_check(id);
        if checked.is_err() {
            self.queued.fetch_sub(1, Ordering::Relaxed);
        }
        let (goal, new) = checked?;
        Ok(self.queue_run(
            new,
            "goal",
            goal.clone(),
            Work::Goal(goal),
            Some(id),
            events,
        ))
    }

    /// Checks that run `id` resumes and marks it resumed; its goal and the new run's id.
    fn resume_check(&self, id: u64) -> Result<(String, u64), ResumeError> {
        let (goal, new) = {
            let mut records = self.lock();
            let e = records.get_mut(&id).ok_or(ResumeError::Unknown(id))?;
            if e.record.state != RunState::Interrupted {
                return Err(ResumeError::NotInterrupted {
                    id,
                    state: e.record.state.name(),
                });
            }
            if let Some(by) = e.record.resumed_by {
                return Err(ResumeError::AlreadyResumed { id, by });
            }
            let goal = match e.work.get("goal").and_then(|g| g.as_str()) {
                Some(g) => g.to_string(),
                None => return Err(ResumeError::NotAGoal(id)),
            };
            let new = self.next.fetch_add(1, Ordering::Relaxed);
            e.record.resumed_by = Some(new);
            self.save(&records, id);
            (goal, new)
        };
        Ok((goal, new))
    }

    /// Keeps `t`, dropping the oldest beyond [`KEPT_TRACES`] or [`KEPT_TRACE_BYTES`].
    fn keep_trace(&self, t: KeptTrace) {
        let mut traces = self.traces.lock();
        traces.push_back(t);
        let mut bytes: usize = traces.iter().map(|t| t.json.len()).sum();
        while traces.len() > KEPT_TRACES || (bytes > KEPT_TRACE_BYTES && traces.len() > 1) {
            if let Some(old) = traces.pop_front() {
                bytes -= old.json.len();
            }
        }
    }

    /// The kept traces of run `id`'s failed executions, in step order.
    pub fn traces(&self, id: u64) -> Vec<KeptTrace> {
        self.traces
            .lock()
            .iter()
            .filter(|t| t.run == id)
            .cloned()
            .collect()
    }

    /// Every run, without reports, by id.
    pub fn list(&self) -> Vec<RunRecord> {
        self.lock()
            .values()
            .map(|e| RunRecord {
                report: None,
                ..e.record.clone()
            })
            .collect()
    }

    /// One run, with its report.
    pub fn get(&self, id: u64) -> Option<RunRecord> {
        self.lock().get(&id).map(|e| e.record.clone())
    }

    /// Asks run `id` to stop: a queued run is cancelled before it starts, a running one
    /// stops at once — its running skill at the next epoch tick or host call
    /// (`Abort::Cancelled`) — and ends cancelled. `None` for an unknown run.
    pub fn cancel(&self, id: u64) -> Option<RunRecord> {
        let records = self.lock();
        let e = records.get(&id)?;
        e.cancel.store(true, Ordering::Relaxed);
        Some(e.record.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_huge_report_is_kept_truncated_with_a_note_and_a_small_one_whole() {
        let small = serde_json::json!({ "succeeded": true, "steps": [1, 2, 3] });
        assert_eq!(bounded_report(small.clone(), 1000), small);
        // A step report of 3.9 MB (a skill that logged without end).
        let log = "x".repeat(3_900_000);
        let huge = serde_json::json!({
            "task": "t",
            "succeeded": false,
            "total_steps": 2,
            "steps": [{ "step": 1, "log": log }, { "step": 2 }],
        });
        let kept = bounded_report(huge, DEFAULT_MAX_REPORT);
        assert!(kept.to_string().len() < 2000, "{kept}");
        assert_eq!(kept["truncated"], true);
        assert_eq!(
            (kept["task"].as_str(), kept["total_steps"].as_u64()),
            (Some("t"), Some(2))
        );
        let note = kept["note"].as_str().unwrap();
        assert!(
            note.contains("3900") && note.contains("steps (2 items)"),
            "{note}"
        );
    }

    #[test]
    fn many_small_fields_do_not_take_a_report_over_its_limit() {
        // 500 fields of ~120 bytes each, every one under the per-field size.
        let fields: serde_json::Map<String, serde_json::Value> = (0..500)
            .map(|i| (format!("field{i:03}"), serde_json::json!("y".repeat(100))))
            .collect();
        let report = serde_json::Value::Object(fields);
        let max = 4000;
        let kept = bounded_report(report, max);
        let len = kept.to_string().len();
        assert!(len <= max + MAX_REPORT_NOTE, "{len}");
        assert_eq!(kept["truncated"], true);
        assert!(kept["field000"].is_string(), "the first fields are kept");
        let note = kept["note"].as_str().unwrap();
        assert!(note.contains("field499") || note.contains("more"), "{note}");
        assert!(note.len() < MAX_REPORT_NOTE, "{}", note.len());
    }
}
