//! The live event stream: what the host did, in order, to every subscriber — and, with
//! a state directory, to its event log.

use serde::Serialize;
use skillhost_state::StateDb;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use tokio::sync::broadcast;

/// One event of the stream (JSON with a `type` field).
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum Event {
    /// A version was loaded.
    Loaded {
        /// The skill.
        skill: String,
        /// The version.
        version: String,
        /// Whether it became active.
        active: bool,
    },
    /// An upload was refused; nothing changed.
    Rejected {
        /// Why.
        reason: String,
    },
    /// The active version changed (activation or rollback).
    Switched {
        /// The skill.
        skill: String,
        /// The version before.
        from: Option<String>,
        /// The version now.
        to: String,
    },
    /// A version was unloaded.
    Unloaded {
        /// The skill.
        skill: String,
        /// The version.
        version: String,
    },
    /// The interfaces a skill may import changed.
    Imports {
        /// The skill.
        skill: String,
        /// What it may import now.
        allow: Vec<String>,
    },
    /// A run's state changed.
    Run {
        /// The run.
        id: u64,
        /// Its state now.
        state: String,
    },
    /// A step of a run ended.
    Step {
        /// The run.
        id: u64,
        /// Step number.
        step: usize,
        /// The skill.
        skill: String,
        /// The version that ran.
        version: String,
        /// Whether it succeeded.
        succeeded: bool,
        /// Its summary.
        summary: String,
        /// World-model changes it committed.
        changes: usize,
        /// The world model's revision after it.
        revision: u64,
        /// Where the world model has the robot after it: x, y [m], yaw [rad] (the
        /// console draws the path from these).
        robot: Option<[f64; 3]>,
        /// When the step's changes were committed [ms since the Unix epoch] (the
        /// console's map latency is measured from it).
        at_ms: u64,
    },
    /// A teaching by gestures started, recognised a gesture, or ended.
    Teach {
        /// `started`, `ended`, `failed`, or the state machine's state after a gesture.
        state: String,
        /// What happened.
        detail: String,
    },
    /// An operator corrected the world model (`POST /world/corrections`).
    Corrected {
        /// Why, as the operator said.
        reason: String,
        /// The changes, one line each.
        changes: Vec<String>,
        /// The world model's revision after them.
        revision: u64,
    },
    /// The host started (again) on its state directory.
    Started {
        /// What it restored, one line each.
        restored: Vec<String>,
    },
}

/// Events the stored event log keeps unless configured otherwise.
pub const DEFAULT_KEEP_EVENTS: u64 = 100_000;
/// Age beyond which stored events go unless configured otherwise [s] (30 days).
pub const DEFAULT_EVENT_MAX_AGE: u64 = 30 * 24 * 3600;

/// How much of the stored event log is kept (pruned every [`PRUNE_EVERY`] events).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventRetention {
    /// The newest events kept.
    pub keep: u64,
    /// Older events go [s]; `None` keeps them (up to `keep`).
    pub max_age: Option<u64>,
}

impl Default for EventRetention {
    fn default() -> Self {
        EventRetention {
            keep: DEFAULT_KEEP_EVENTS,
            max_age: Some(DEFAULT_EVENT_MAX_AGE),
        }
    }
}

/// The event log is pruned after every this many events.
pub const PRUNE_EVERY: u64 = 256;

/// Sends events to every subscriber (slow ones miss the oldest: the stream holds the
/// last 1024) and to the event log.
#[derive(Clone)]
pub struct Events {
    tx: broadcast::Sender<Event>,
    log: Option<(Arc<StateDb>, EventRetention)>,
    unlogged: Arc<AtomicU64>,
}

impl Default for Events {
    fn default() -> Self {
        Events {
            tx: broadcast::channel(1024).0,
            log: None,
            unlogged: Arc::default(),
        }
    }
}

impl Events {
    /// A stream whose events are also appended to `state`'s event log, kept to
    /// `retention` (pruned at once, then every [`PRUNE_EVERY`] events).
    pub fn logged(state: Arc<StateDb>, retention: EventRetention) -> Events {
        let _ = state.prune_events(retention.keep, retention.max_age);
        Events {
            log: Some((state, retention)),
            ..Events::default()
        }
    }

    /// Logs `e`, then sends it (dropped when nobody listens).
    pub fn send(&self, e: Event) {
        if let Some((log, retention)) = &self.log {
            let written = serde_json::to_string(&e)
                .ok()
                .and_then(|j| log.append_event(&j).ok());
            match written {
                Some(seq) if seq % PRUNE_EVERY == 0 => {
                    let _ = log.prune_events(retention.keep, retention.max_age);
                }
                Some(_) => {}
                None => {
                    self.unlogged.fetch_add(1, Ordering::Relaxed);
                }
            }
        }
        let _ = self.tx.send(e);
    }

    /// A new subscription.
    pub fn subscribe(&self) -> broadcast::Receiver<Event> {
        self.tx.subscribe()
    }

    /// Events the event log failed to keep (reported by `/health`).
    pub fn unlogged(&self) -> u64 {
        self.unlogged.load(Ordering::Relaxed)
    }
}
