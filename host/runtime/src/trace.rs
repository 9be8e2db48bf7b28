//! Execution traces and offline replay.
//!
//! A trace is everything a component saw of the world during one execution: every
//! import call it made (interface function, arguments, result) and every export the host
//! called (name, result), in order, plus the component's SHA-256 and the arguments. The
//! sandbox's WASI is deterministic already (fixed clocks, seeded randomness), so a
//! component's behaviour is a function of what its imports return: replaying those
//! results reproduces an execution exactly — no robot, simulator or world model needed —
//! and running a *new* build against them shows the first call where it behaves
//! differently.
//!
//! Recording is off unless [`crate::RuntimeConfig::record_traces`] is set; then every
//! [`crate::Execution`] carries its [`Trace`].

use crate::budget::HostStop;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The trace file format this host writes and reads.
pub const TRACE_FORMAT: u32 = 1;

/// One execution as its component saw it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// [`TRACE_FORMAT`].
    pub format: u32,
    /// The skill's name.
    pub skill: String,
    /// Its version as the host ran it (a development build keeps its `+dev.N`).
    pub version: String,
    /// SHA-256 of the component, hex.
    pub component_sha256: String,
    /// The WIT package version of the host that recorded it.
    pub wit: String,
    /// The robot it ran on (profile name), for people.
    pub robot: String,
    /// The arguments as the component received them.
    pub arguments: Value,
    /// Import and export calls, in the order they happened.
    pub events: Vec<Event>,
    /// Set when the recording stopped at its size limit ([`crate::Limits::trace_events`],
    /// [`crate::Limits::trace_bytes`]): `events` is the execution's beginning only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truncated: Option<Truncated>,
    /// How the execution ended, for people (`skillhost replay` compares the events).
    pub outcome: String,
}

/// What a trace cut at its size limit left out.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Truncated {
    /// Calls made after the cut, not kept.
    pub events: u64,
    /// Their size as JSON [bytes].
    pub bytes: u64,
    /// The export that was running at the cut (its return is not in the trace).
    #[serde(default)]
    pub during: Option<String>,
}

impl Trace {
    /// The size of the kept events as JSON, about [bytes].
    pub fn approx_bytes(&self) -> usize {
        self.events.iter().map(Event::approx_bytes).sum()
    }
}

/// One call across the component boundary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Event {
    /// The component called a host function.
    Import {
        /// `interface.function`, e.g. `arm.move-to`.
        name: String,
        /// The arguments, as a JSON array.
        args: Value,
        /// What the host answered.
        result: Answer,
    },
    /// The host called one of the component's exports, and it returned (or stopped).
    Export {
        /// `check-preconditions`, `execute` or `check-postconditions`.
        name: String,
        /// What it returned, or why it stopped.
        result: Answer,
    },
}

impl Event {
    /// The event's size as JSON, about (without walking it twice) [bytes].
    pub fn approx_bytes(&self) -> usize {
        match self {
            Event::Import { name, args, result } => {
                name.len() + json_bytes(args) + result.approx_bytes() + 40
            }
            Event::Export { name, result } => name.len() + result.approx_bytes() + 30,
        }
    }
}

impl Answer {
    fn approx_bytes(&self) -> usize {
        match self {
            Answer::Ok(v) => json_bytes(v) + 8,
            Answer::Stopped(s) => s.to_string().len() + 16,
            Answer::Aborted(m) => m.len() + 16,
        }
    }
}

/// The size of `v` as JSON, about: exact for strings and structure, 8 bytes a number.
fn json_bytes(v: &Value) -> usize {
    match v {
        Value::Null | Value::Bool(_) => 5,
        Value::Number(_) => 8,
        Value::String(s) => s.len() + 2,
        Value::Array(a) => 2 + a.iter().map(|v| json_bytes(v) + 1).sum::<usize>(),
        Value::Object(o) => {
            2 + o
                .iter()
                .map(|(k, v)| k.len() + 4 + json_bytes(v))
                .sum::<usize>()
        }
    }
}

/// The answer to a call.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Answer {
    /// The value returned.
    Ok(Value),
    /// The host stopped the guest during the call (time budget, limit, broken hold
    /// condition).
    Stopped(HostStop),
    /// The call trapped for another reason (only exports: the guest's own trap).
    Aborted(String),
}

/// Where a replay stopped agreeing with its trace.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Divergence {
    /// Index of the event in the trace (0-based), or the trace's length when the
    /// component made more calls than the trace has.
    pub event: usize,
    /// The export that was running.
    pub during: String,
    /// What the trace has there.
    pub expected: String,
    /// What the component did instead.
    pub actual: String,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "event {} (during {}): the trace has {}, the component did {}",
            self.event + 1,
            self.during,
            self.expected,
            self.actual
        )
    }
}

/// The result of [`crate::Runtime::replay`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayReport {
    /// The skill.
    pub skill: String,
    /// Whether the replayed component is the recorded one (same SHA-256).
    pub same_component: bool,
    /// Events replayed in agreement with the trace.
    pub agreed: usize,
    /// Events in the trace.
    pub events: usize,
    /// The first disagreement; `None` when the replay reproduced every call exactly.
    pub divergence: Option<Divergence>,
    /// Wall time of the replay [s].
    pub wall_time: f64,
}

impl ReplayReport {
    /// Whether every call and every result were reproduced exactly.
    pub fn identical(&self) -> bool {
        self.divergence.is_none() && self.agreed == self.events
    }
}

/// Short text of a call for a divergence report: `name(args) → result`, cut.
pub(crate) fn describe_call(name: &str, args: &Value, result: Option<&Answer>) -> String {
    let mut s = format!("{name}({})", inner(args));
    if let Some(r) = result {
        let r = match r {
            Answer::Ok(v) => v.to_string(),
            Answer::Stopped(h) => format!("stopped: {h}"),
            Answer::Aborted(m) => format!("aborted: {m}"),
        };
        s.push_str(" → ");
        s.push_str(&r);
    }
    cut(s)
}

/// The items of a JSON array without the brackets.
fn inner(args: &Value) -> String {
    match args {
        Value::Array(items) => items
            .iter()
            .map(Value::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        Value::Null => String::new(),
        other => other.to_string(),
    }
}

/// Longest call text in a report [characters].
const MAX_CALL_TEXT: usize = 400;

fn cut(s: String) -> String {
    if s.chars().count() <= MAX_CALL_TEXT {
        return s;
    }
    let mut t: String = s.chars().take(MAX_CALL_TEXT).collect();
    t.push('…');
    t
}

/// How a store's imports are taped.
#[derive(Default)]
pub(crate) enum Tape {
    /// Not at all.
    #[default]
    Off,
    /// Every call appended, up to the trace's limits.
    Record(Recording),
    /// Answers come from a trace.
    Replay(Replayer),
}

/// A trace being recorded: its events up to the limits, and what did not fit.
#[derive(Debug, Default)]
pub(crate) struct Recording {
    pub events: Vec<Event>,
    /// The export running now.
    pub during: &'static str,
    bytes: usize,
    dropped: Option<Truncated>,
}

impl Recording {
    /// Keeps `e` if it fits in `limits`' trace bounds; counts it as cut otherwise (and
    /// everything after it: a trace with a hole in the middle would not replay).
    pub fn push(&mut self, e: Event, limits: &crate::Limits) {
        let size = e.approx_bytes();
        let fits = self.dropped.is_none()
            && self.events.len() < limits.trace_events
            && self.bytes + size <= limits.trace_bytes;
        if fits {
            self.bytes += size;
            self.events.push(e);
        } else {
            let during = self.during;
            let d = self.dropped.get_or_insert_with(|| Truncated {
                events: 0,
                bytes: 0,
                during: (!during.is_empty()).then(|| during.to_string()),
            });
            d.events += 1;
            d.bytes += size as u64;
        }
    }

    /// The kept events and the truncation marker.
    pub fn finish(self) -> (Vec<Event>, Option<Truncated>) {
        (self.events, self.dropped)
    }
}

/// A trace being replayed.
pub(crate) struct Replayer {
    pub events: Vec<Event>,
    /// The next event to replay.
    pub next: usize,
    /// The export running now.
    pub during: String,
    /// The first disagreement.
    pub diverged: Option<Divergence>,
    /// Whether the trace was cut at its size limit (its end is not the execution's).
    pub truncated: Option<Truncated>,
}

impl Replayer {
    /// Records the first disagreement (later ones follow from it).
    pub fn diverge(&mut self, expected: String, actual: String) {
        if self.diverged.is_none() {
            self.diverged = Some(Divergence {
                event: self.next,
                during: self.during.clone(),
                expected,
                actual,
            });
        }
    }

    /// What the trace has at the next event, for a report.
    pub fn expected(&self) -> String {
        match self.events.get(self.next) {
            Some(Event::Import { name, args, result }) => {
                format!("import {}", describe_call(name, args, Some(result)))
            }
            Some(Event::Export { name, result }) => {
                format!(
                    "the return of {}",
                    describe_call(name, &Value::Null, Some(result))
                )
            }
            None => match &self.truncated {
                Some(t) => format!(
                    "the end of what was recorded (the trace was cut at its size limit; {} later calls were not kept)",
                    t.events
                ),
                None => "no more calls".into(),
            },
        }
    }
}

/// The error an import returns when a replay diverges: it stops the guest.
pub(crate) fn diverged() -> wasmtime::Error {
    wasmtime::Error::new(HostStop::Diverged)
}
