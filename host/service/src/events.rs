//! The live event stream: what the host did, in order, to every subscriber.

use serde::Serialize;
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
    },
}

/// Sends events to every subscriber (slow ones miss the oldest).
#[derive(Clone)]
pub struct Events {
    tx: broadcast::Sender<Event>,
}

impl Default for Events {
    fn default() -> Self {
        Events {
            tx: broadcast::channel(1024).0,
        }
    }
}

impl Events {
    /// Sends `e` (dropped when nobody listens).
    pub fn send(&self, e: Event) {
        let _ = self.tx.send(e);
    }

    /// A new subscription.
    pub fn subscribe(&self) -> broadcast::Receiver<Event> {
        self.tx.subscribe()
    }
}
