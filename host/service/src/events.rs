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
    },
    /// The host started (again) on its state directory.
    Started {
        /// What it restored, one line each.
        restored: Vec<String>,
    },
}

/// Sends events to every subscriber (slow ones miss the oldest) and to the event log.
#[derive(Clone)]
pub struct Events {
    tx: broadcast::Sender<Event>,
    log: Option<Arc<StateDb>>,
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
    /// A stream whose events are also appended to `state`'s event log.
    pub fn logged(state: Arc<StateDb>) -> Events {
        Events {
            log: Some(state),
            ..Events::default()
        }
    }

    /// Logs `e`, then sends it (dropped when nobody listens).
    pub fn send(&self, e: Event) {
        if let Some(log) = &self.log {
            let written = serde_json::to_string(&e)
                .ok()
                .is_some_and(|j| log.append_event(&j).is_ok());
            if !written {
                self.unlogged.fetch_add(1, Ordering::Relaxed);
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
