//! The host's side of the goal queue: take a goal when idle and able to plan it, run
//! it under the host's monitor, and end its record once (see [`crate::goals`]).

use crate::goals::{self, GoalRecord, GoalState, PROGRESS_EVERY};
use crate::rollout::live_hosts;
use crate::selector::Selector;
use crate::status::now_ms;
use crate::{Fleet, FleetError};
use async_nats::jetstream::AckKind;
use futures_util::StreamExt as _;
use parking_lot::Mutex;
use skillhost_planning::{Domain, Goal, Options, Problem, plan};
use skillhost_service::{Host, RunState, Work};
use std::sync::Arc;
use std::time::Duration;

/// The goals this host runs now (reported in its status).
pub type Running = Arc<Mutex<Vec<String>>>;

/// Takes goals from the queue until the connection fails.
pub async fn take_goals(
    host: Arc<Host>,
    id: String,
    labels: std::collections::BTreeMap<String, String>,
    fleet: Fleet,
    running: Running,
    log: crate::agent::Log,
) -> Result<(), FleetError> {
    let takers = goals::takers(&fleet).await?;
    loop {
        // One goal at a time, and only when nothing waits in the host's own queue.
        if host.runs().queued() > 0 {
            tokio::time::sleep(Duration::from_millis(200)).await;
            continue;
        }
        let mut batch = takers
            .fetch()
            .max_messages(1)
            .expires(Duration::from_secs(1))
            .messages()
            .await
            .map_err(|e| FleetError::js("taking a goal", e))?;
        let Some(msg) = batch.next().await else {
            continue;
        };
        let msg = msg.map_err(|e| FleetError::js("taking a goal", e))?;
        let goal_id = String::from_utf8_lossy(&msg.payload).to_string();
        let Some((revision, rec)) = goals::load(&fleet, &goal_id).await? else {
            // A message without a record: nothing to do.
            let _ = msg.ack().await;
            continue;
        };
        if rec.state.ended() {
            let _ = msg.double_ack().await;
            continue;
        }
        let me = (id.as_str(), host.profile(), &labels);
        match consider(&host, &fleet, me, &rec).await? {
            Consider::Take => {}
            Consider::Later(delay) => {
                let _ = msg.ack_with(AckKind::Nak(Some(delay))).await;
                continue;
            }
            Consider::Decline(why) => {
                decline(&fleet, &id, &msg, revision, rec, why).await?;
                continue;
            }
        }
        let mut rec = rec;
        if let Some(other) = rec
            .host
            .clone()
            .filter(|o| *o != id && rec.state == GoalState::Running)
        {
            rec.taken_over_from.push(other);
        }
        rec.state = GoalState::Running;
        rec.host = Some(id.clone());
        rec.started_ms = Some(now_ms());
        let Some(revision) = goals::store(&fleet, &rec, revision).await? else {
            let _ = msg
                .ack_with(AckKind::Nak(Some(Duration::from_millis(200))))
                .await;
            continue;
        };
        let run = match host.runs().submit(
            "goal",
            rec.goal.clone(),
            Work::Goal(rec.goal.clone()),
            host.events(),
        ) {
            Ok(run) => run,
            Err(_) => {
                let _ = msg
                    .ack_with(AckKind::Nak(Some(Duration::from_secs(1))))
                    .await;
                continue;
            }
        };
        log(format!(
            "fleet: goal {goal_id} taken: run {run}: {}",
            rec.goal
        ));
        running.lock().push(goal_id.clone());
        rec.run = Some(run);
        // Which run, for people looking at the record (a takeover overrides it).
        goals::store(&fleet, &rec, revision).await?;
        let mut said = tokio::time::Instant::now();
        let ended = loop {
            tokio::time::sleep(Duration::from_millis(100)).await;
            let r = host.runs().get(run);
            match r.as_ref().map(|r| r.state) {
                Some(RunState::Queued | RunState::Running) => {
                    if said.elapsed() >= PROGRESS_EVERY {
                        said = tokio::time::Instant::now();
                        let _ = msg.ack_with(AckKind::Progress).await;
                    }
                }
                _ => break r,
            }
        };
        running.lock().retain(|g| *g != goal_id);
        let (state, reason) = match ended.as_ref().map(|r| r.state) {
            Some(RunState::Succeeded) => (GoalState::Reached, None),
            Some(s) => (
                GoalState::Failed,
                Some(format!(
                    "run {run} on {id} ended {}{}",
                    name_of(&s),
                    ended
                        .as_ref()
                        .and_then(|r| r.report.as_ref())
                        .and_then(|r| r.get("error").or_else(|| r.get("reason")))
                        .map_or(String::new(), |e| format!(": {e}"))
                )),
            ),
            None => (
                GoalState::Failed,
                Some(format!("run {run} on {id} was forgotten")),
            ),
        };
        rec.state = state;
        rec.reason = reason;
        rec.ended_ms = Some(now_ms());
        // Re-read: a slow progress ack may have let another host take it over.
        if let Some((revision, current)) = goals::load(&fleet, &goal_id).await?
            && current.host.as_deref() == Some(id.as_str())
            && !current.state.ended()
            && goals::store(&fleet, &rec, revision).await?.is_some()
        {
            log(format!("fleet: goal {goal_id} {}", name_of(&state)));
        }
        let _ = msg.double_ack().await;
    }
}

enum Consider {
    Take,
    /// Not now: another live host runs it.
    Later(Duration),
    /// This host cannot: why.
    Decline(String),
}

async fn consider(
    host: &Arc<Host>,
    fleet: &Fleet,
    (id, profile, labels): (&str, &str, &std::collections::BTreeMap<String, String>),
    rec: &GoalRecord,
) -> Result<Consider, FleetError> {
    if rec.declined_by().contains(id) {
        // Declined already; it may have become unassignable since (a host it waited
        // for was lost).
        return Ok(Consider::Decline(String::new()));
    }
    let sel = Selector::parse(&rec.selector)?;
    if !sel.matches(id, profile, labels) {
        return Ok(Consider::Decline(format!(
            "not selected by `{}`",
            rec.selector
        )));
    }
    if rec.state == GoalState::Running
        && let Some(other) = rec.host.as_deref().filter(|o| *o != id)
        && live_hosts(fleet).await?.iter().any(|h| h.id == other)
    {
        // Its host is alive: it is slow, not dead.
        return Ok(Consider::Later(Duration::from_secs(2)));
    }
    let (h, goal) = (host.clone(), rec.goal.clone());
    let plannable = tokio::task::spawn_blocking(move || plannable(&h, &goal))
        .await
        .map_err(|e| FleetError::Invalid(e.to_string()))?;
    Ok(match plannable {
        Ok(()) => Consider::Take,
        Err(why) => Consider::Decline(why),
    })
}

/// Whether this host's active skills plan `goal` from its world model.
fn plannable(host: &Host, goal: &str) -> Result<(), String> {
    let skills = host.active_skills();
    let problem = {
        let world = host.world();
        Problem::from_world(&*world).map_err(|e| e.to_string())?
    };
    let g = Goal::parse(goal, &problem).map_err(|e| e.to_string())?;
    let domain = Domain::from_skills(skills.iter().map(|s| s.descriptor()));
    let options = Options {
        time_budget: Duration::from_secs(2),
        first_only: true,
        ..Options::default()
    };
    plan(&domain, &problem, &g, &options)
        .map(|_| ())
        .map_err(|e| format!("no plan: {e}"))
}

/// Notes that this host cannot take the goal (`why` empty: it said so before); when
/// every live host it allows has declined, the goal ends unassignable.
async fn decline(
    fleet: &Fleet,
    id: &str,
    msg: &async_nats::jetstream::Message,
    revision: u64,
    mut rec: GoalRecord,
    why: String,
) -> Result<(), FleetError> {
    let first = !why.is_empty();
    if first {
        rec.declined.push((id.to_string(), why));
    }
    let declined = rec.declined_by();
    let sel = Selector::parse(&rec.selector)?;
    let everyone = live_hosts(fleet)
        .await?
        .iter()
        .filter(|h| sel.matches(&h.id, &h.profile, &h.labels))
        .all(|h| declined.contains(h.id.as_str()));
    if everyone {
        rec.state = GoalState::Unassignable;
        rec.reason = Some(format!(
            "no live host can plan it: {}",
            rec.declined
                .iter()
                .map(|(h, w)| format!("{h}: {w}"))
                .collect::<Vec<_>>()
                .join("; ")
        ));
        rec.ended_ms = Some(now_ms());
    }
    let stored = goals::store(fleet, &rec, revision).await?;
    if everyone && stored.is_some() {
        let _ = msg.double_ack().await;
    } else {
        let _ = msg
            .ack_with(AckKind::Nak(Some(Duration::from_millis(200))))
            .await;
    }
    Ok(())
}

/// A state's JSON name (`reached`, `unverified`, ...).
fn name_of(v: &impl serde::Serialize) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}
