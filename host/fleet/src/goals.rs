//! Goals for the fleet: a JetStream work queue that any host able to plan a goal takes
//! from, and a record per goal that ends exactly once — reached, failed (with the
//! reason) or unassignable (no live host can plan it).
//!
//! A host takes a goal by moving its record to `running` with a compare-and-set, runs
//! it under its monitor, keeps the queue message alive with progress acks while it runs,
//! and acknowledges it only after the record's end is written. A host that dies
//! mid-goal stops sending progress: the message comes back after [`ACK_WAIT`] and
//! another host (or the same one restarted) takes it over, noting whom it took over
//! from. A record that has ended is never changed again, so a message delivered once
//! more only gets acknowledged.

use crate::connect::{GOALS_STREAM, GOALS_SUBJECT, values};
use crate::selector::Selector;
use crate::status::now_ms;
use crate::{Fleet, FleetError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::time::Duration;

/// How long a taken goal's message waits for a progress ack before it is delivered
/// again (a host that died mid-goal).
pub const ACK_WAIT: Duration = Duration::from_secs(10);
/// How often a host running a goal says so.
pub const PROGRESS_EVERY: Duration = Duration::from_secs(2);

/// Where a goal is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GoalState {
    /// On the queue.
    Queued,
    /// A host runs it.
    Running,
    /// Reached, as the host's monitor verified it.
    Reached,
    /// The host's run did not reach it.
    Failed,
    /// No live host that the selector allows can plan it.
    Unassignable,
}

impl GoalState {
    /// Whether the goal has ended.
    pub fn ended(self) -> bool {
        matches!(
            self,
            GoalState::Reached | GoalState::Failed | GoalState::Unassignable
        )
    }
}

/// A fleet goal's record (bucket `skillhost_goals`, key: its id).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoalRecord {
    /// Its id.
    pub id: String,
    /// The goal, as a condition (`(and (robot-at SHELF-1) (hand-empty))`).
    pub goal: String,
    /// Which hosts may take it.
    pub selector: String,
    /// Where it is.
    pub state: GoalState,
    /// The host running or that ran it.
    pub host: Option<String>,
    /// The run on that host.
    pub run: Option<u64>,
    /// Why it failed or is unassignable.
    pub reason: Option<String>,
    /// Hosts that could not plan it, with why.
    pub declined: Vec<(String, String)>,
    /// Hosts it was taken over from (they died running it).
    pub taken_over_from: Vec<String>,
    /// When it was submitted [ms since the Unix epoch].
    pub submitted_ms: u64,
    /// When a host (last) took it.
    #[serde(default)]
    pub started_ms: Option<u64>,
    /// When it ended.
    pub ended_ms: Option<u64>,
}

impl GoalRecord {
    /// The hosts that declined it.
    pub fn declined_by(&self) -> BTreeSet<&str> {
        self.declined.iter().map(|(h, _)| h.as_str()).collect()
    }
}

/// Puts `goal` on the queue for hosts matching `selector`; unassignable at once when
/// no live host matches.
pub async fn submit(fleet: &Fleet, goal: &str, selector: &str) -> Result<GoalRecord, FleetError> {
    let sel = Selector::parse(selector)?;
    skillhost_domain::parse_condition(goal)
        .map_err(|e| FleetError::Invalid(format!("goal `{goal}`: {e}")))?;
    let submitted_ms = now_ms();
    let id = format!("g{submitted_ms}-{:04x}", rand_suffix());
    let live = crate::rollout::live_hosts(fleet).await?;
    let any = live
        .iter()
        .any(|h| sel.matches(&h.id, &h.profile, &h.labels));
    let mut rec = GoalRecord {
        id: id.clone(),
        goal: goal.to_string(),
        selector: sel.as_str().to_string(),
        state: GoalState::Queued,
        host: None,
        run: None,
        reason: None,
        declined: Vec::new(),
        taken_over_from: Vec::new(),
        submitted_ms,
        started_ms: None,
        ended_ms: None,
    };
    if !any {
        rec.state = GoalState::Unassignable;
        rec.reason = Some(format!("no live host matches `{}`", sel.as_str()));
        rec.ended_ms = Some(now_ms());
    }
    fleet
        .goals
        .create(&id, serde_json::to_vec(&rec).expect("json").into())
        .await
        .map_err(|e| FleetError::js(format!("storing goal {id}"), e))?;
    if !any {
        return Ok(rec);
    }
    fleet
        .js
        .publish(GOALS_SUBJECT, id.clone().into())
        .await
        .map_err(|e| FleetError::js("queueing the goal", e))?
        .await
        .map_err(|e| FleetError::js("queueing the goal", e))?;
    Ok(rec)
}

/// 16 bits from the operating system's random source, so that two goals submitted in
/// one millisecond (by one process or two) get different ids with high probability;
/// the record is created only if its key is new, so a collision is refused, never
/// merged.
fn rand_suffix() -> u16 {
    // The OS source does not fail on the platforms we run on; a clock's bits if it does.
    getrandom::u32().map_or_else(
        |_| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.subsec_nanos()) as u16
        },
        |r| r as u16,
    )
}

/// Goal `id`'s record and its revision.
pub async fn load(fleet: &Fleet, id: &str) -> Result<Option<(u64, GoalRecord)>, FleetError> {
    let entry = fleet
        .goals
        .entry(id)
        .await
        .map_err(|e| FleetError::js(format!("reading goal {id}"), e))?;
    match entry {
        Some(e) if e.operation == async_nats::jetstream::kv::Operation::Put => {
            let r = serde_json::from_slice(&e.value)
                .map_err(|err| FleetError::record(format!("goal {id}"), err))?;
            Ok(Some((e.revision, r)))
        }
        _ => Ok(None),
    }
}

/// Writes `rec` if its record is still at `revision`; `Ok(None)` if someone else
/// changed it first.
pub async fn store(
    fleet: &Fleet,
    rec: &GoalRecord,
    revision: u64,
) -> Result<Option<u64>, FleetError> {
    match fleet
        .goals
        .update(
            &rec.id,
            serde_json::to_vec(rec).expect("json").into(),
            revision,
        )
        .await
    {
        Ok(r) => Ok(Some(r)),
        Err(e) if e.to_string().contains("wrong last sequence") => Ok(None),
        Err(e) => Err(FleetError::js(format!("storing goal {}", rec.id), e)),
    }
}

/// Every goal, oldest first.
pub async fn list(fleet: &Fleet) -> Result<Vec<GoalRecord>, FleetError> {
    let mut all: Vec<GoalRecord> = values::<GoalRecord>(&fleet.goals, "the goals")
        .await?
        .into_iter()
        .map(|(_, g)| g)
        .collect();
    all.sort_by_key(|g| g.submitted_ms);
    Ok(all)
}

/// The queue's consumer every host takes goals from.
pub async fn takers(
    fleet: &Fleet,
) -> Result<async_nats::jetstream::consumer::PullConsumer, FleetError> {
    fleet
        .js
        .get_consumer_from_stream(crate::connect::GOAL_TAKERS, GOALS_STREAM)
        .await
        .map_err(|e| FleetError::js("opening the goal queue", e))
}
