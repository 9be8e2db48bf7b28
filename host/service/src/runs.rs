//! Runs: tasks and goals submitted to the host, queued and executed one at a time on
//! its robot (one robot does one thing at a time). A run pins the active version of
//! every skill when it *starts*, and keeps them to its end.

use crate::events::{Event, Events};
use serde::Serialize;
use skillhost_registry::Registry;
use skillhost_runtime::{Context, Runtime};
use skillhost_tasks::{
    Decision, Library, MonitorOptions, Progress, SkillSource, Task, run_goal_from, run_until,
};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, mpsc};

/// Where a run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RunState {
    /// Waiting for the robot.
    Queued,
    /// Executing.
    Running,
    /// Ended, every step (or the goal) reached.
    Succeeded,
    /// Ended with a failure.
    Failed,
    /// Cancelled before it ended.
    Cancelled,
}

impl RunState {
    fn name(self) -> &'static str {
        match self {
            RunState::Queued => "queued",
            RunState::Running => "running",
            RunState::Succeeded => "succeeded",
            RunState::Failed => "failed",
            RunState::Cancelled => "cancelled",
        }
    }
}

/// A run's record.
#[derive(Debug, Clone, Serialize)]
pub struct RunRecord {
    /// Its id.
    pub id: u64,
    /// `task` or `goal`.
    pub kind: &'static str,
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

struct Job {
    id: u64,
    work: Work,
    cancel: Arc<AtomicBool>,
}

/// The runs of a host and the worker that executes them.
pub struct Runs {
    records: Mutex<BTreeMap<u64, (RunRecord, Arc<AtomicBool>)>>,
    next: AtomicU64,
    queue: Mutex<mpsc::Sender<Job>>,
}

impl Runs {
    /// Starts the worker thread on `ctx`.
    pub fn start(
        rt: Arc<Runtime>,
        registry: Arc<Registry>,
        ctx: Context,
        events: Events,
    ) -> Arc<Runs> {
        let (tx, rx) = mpsc::channel::<Job>();
        let runs = Arc::new(Runs {
            records: Mutex::new(BTreeMap::new()),
            next: AtomicU64::new(1),
            queue: Mutex::new(tx),
        });
        let worker = runs.clone();
        std::thread::Builder::new()
            .name("skillhost-runs".into())
            .spawn(move || {
                for job in rx {
                    worker.execute(&rt, &registry, &ctx, &events, job);
                }
            })
            .expect("a thread for the runs");
        runs
    }

    fn update(&self, id: u64, events: &Events, f: impl FnOnce(&mut RunRecord)) {
        let mut records = self.records.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((r, _)) = records.get_mut(&id) {
            let before = r.state;
            f(r);
            if r.state != before {
                events.send(Event::Run {
                    id,
                    state: r.state.name().into(),
                });
            }
        }
    }

    fn execute(&self, rt: &Runtime, registry: &Registry, ctx: &Context, events: &Events, job: Job) {
        if job.cancel.load(Ordering::Relaxed) {
            self.update(job.id, events, |r| r.state = RunState::Cancelled);
            return;
        }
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
        let step_event = |s: &skillhost_tasks::StepReport| Event::Step {
            id,
            step: s.step,
            skill: s.skill.clone(),
            version: s.version.clone(),
            succeeded: s.succeeded(),
            summary: s.summary(),
            changes: s.changes.len(),
        };
        let (succeeded, report) = match job.work {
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
                (report.succeeded, serde_json::to_value(&report))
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
                    Ok(report) => (report.succeeded, serde_json::to_value(&report)),
                    Err(e) => (false, Ok(serde_json::json!({ "error": e.to_string() }))),
                }
            }
        };
        let cancelled = job.cancel.load(Ordering::Relaxed) && !succeeded;
        self.update(id, events, |r| {
            r.report = report.ok();
            r.state = match (succeeded, cancelled) {
                (true, _) => RunState::Succeeded,
                (false, true) => RunState::Cancelled,
                (false, false) => RunState::Failed,
            };
        });
    }

    /// Queues `work`; its id.
    pub fn submit(&self, kind: &'static str, name: String, work: Work, events: &Events) -> u64 {
        let id = self.next.fetch_add(1, Ordering::Relaxed);
        let cancel = Arc::new(AtomicBool::new(false));
        let record = RunRecord {
            id,
            kind,
            name,
            state: RunState::Queued,
            generation: None,
            versions: BTreeMap::new(),
            report: None,
        };
        self.records
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .insert(id, (record, cancel.clone()));
        events.send(Event::Run {
            id,
            state: "queued".into(),
        });
        let _ = self
            .queue
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .send(Job { id, work, cancel });
        id
    }

    /// Every run, without reports, by id.
    pub fn list(&self) -> Vec<RunRecord> {
        let records = self.records.lock().unwrap_or_else(|p| p.into_inner());
        records
            .values()
            .map(|(r, _)| RunRecord {
                report: None,
                ..r.clone()
            })
            .collect()
    }

    /// One run, with its report.
    pub fn get(&self, id: u64) -> Option<RunRecord> {
        let records = self.records.lock().unwrap_or_else(|p| p.into_inner());
        records.get(&id).map(|(r, _)| r.clone())
    }

    /// Asks run `id` to stop: a queued run is cancelled before it starts, a running
    /// task stops before its next step. `None` for an unknown run.
    pub fn cancel(&self, id: u64) -> Option<RunRecord> {
        let records = self.records.lock().unwrap_or_else(|p| p.into_inner());
        let (r, flag) = records.get(&id)?;
        flag.store(true, Ordering::Relaxed);
        Some(r.clone())
    }
}
