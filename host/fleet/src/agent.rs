//! The host's side of the fleet (`skillhost serve --fleet`): it announces itself,
//! heartbeats its status into the hosts bucket, publishes its events, and converges its
//! registry to the desired versions the fleet holds for it — fetching components from
//! the object store, checking their signatures and running the conformance gate as an
//! upload would.
//!
//! The robot never waits for NATS: without a connection the host keeps serving with the
//! skills it has, retries in the background, and on reconnecting reads the desired
//! state afresh (the watches start from each key's last value), so it catches up with
//! whatever changed meanwhile.

use crate::catalog;
use crate::connect::{HEARTBEAT, events_subject};
use crate::selector::Selector;
use crate::status::{Applied, AppliedState, Desired, HostStatus, Member, Rule, now_ms};
use crate::watch::Watch;
use crate::{Fleet, FleetError, FleetOptions};
use parking_lot::Mutex;
use skillhost_service::{Activation, Check, Event, Gated, Host, Install};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Duration;

/// How a host joins the fleet.
#[derive(Debug, Clone)]
pub struct AgentOptions {
    /// The NATS connection.
    pub fleet: FleetOptions,
    /// The host's id in the fleet (unique; letters, digits, `-`, `_`).
    pub id: String,
    /// Its labels, for selectors.
    pub labels: BTreeMap<String, String>,
    /// Its HTTP API's URL, reported in its status.
    pub url: Option<String>,
}

/// Where each line of the agent's log goes (the CLI prints them to stderr).
pub type Log = Arc<dyn Fn(String) + Send + Sync>;

/// What the agent keeps between heartbeats.
#[derive(Default)]
struct Local {
    applied: BTreeMap<String, Applied>,
    /// Per-host desired versions, by skill, with the key's revision.
    desired: BTreeMap<String, (u64, Desired)>,
    /// Rules by key, with the key's revision (the newest matching rule wins).
    rules: BTreeMap<String, (u64, Rule)>,
    beat: u64,
    /// Fleet goals running here.
    goals: crate::taker::Running,
}

/// Joins the fleet in the background; the task runs until the process ends.
/// It also gives the host its `GET /fleet` ([`viewer`]).
pub fn spawn(host: Arc<Host>, opts: AgentOptions, log: Log) -> tokio::task::JoinHandle<()> {
    let local = Arc::new(Mutex::new(Local::default()));
    let client: Arc<Mutex<Option<async_nats::Client>>> = Arc::new(Mutex::new(None));
    let joined: Arc<Mutex<Option<Fleet>>> = Arc::new(Mutex::new(None));
    host.join_fleet(viewer(joined.clone()));
    forward_events(&host, &opts.id, local.clone(), client.clone());
    tokio::spawn(async move {
        let mut told = false;
        loop {
            match Fleet::connect(&opts.fleet).await {
                Ok(fleet) => {
                    told = false;
                    *client.lock() = Some(fleet.client.clone());
                    *joined.lock() = Some(fleet.clone());
                    log(format!(
                        "fleet: joined {} as {}",
                        opts.fleet.shown_url(),
                        opts.id
                    ));
                    // The heartbeat goes on by itself across sessions, so that the
                    // status stays live while watches are set up again after a
                    // failover; it says when the connection is back after an outage.
                    let back = Arc::new(tokio::sync::Notify::new());
                    let heart = tokio::spawn(heartbeat(
                        host.clone(),
                        opts.clone(),
                        fleet.clone(),
                        local.clone(),
                        log.clone(),
                        back.clone(),
                    ));
                    let _heart = AbortOnDrop(heart);
                    // A session ends Ok when the connection came back after an outage
                    // (the client reconnected by itself): start it again at once.
                    while session(&host, &opts, &fleet, &local, &log, &back)
                        .await
                        .inspect_err(|e| {
                            log(format!("fleet: {}; reconnecting", fleet.explain_ref(e)))
                        })
                        .is_ok()
                    {}
                }
                Err(e) if !told => {
                    told = true;
                    log(format!(
                        "fleet: {e}; the host keeps serving with the skills it has and retries every second"
                    ));
                }
                Err(_) => {}
            }
            tokio::time::sleep(Duration::from_secs(1)).await;
        }
    })
}

/// How long `GET /fleet` waits for the fleet's answer.
const VIEW_TIMEOUT: Duration = Duration::from_secs(20);

/// The host's `GET /fleet`: the fleet's state read over the agent's connection, with
/// this host's credentials (which may read statuses, rollouts and goals, not change
/// them).
pub fn viewer(joined: Arc<Mutex<Option<Fleet>>>) -> skillhost_service::FleetViewer {
    Arc::new(move || {
        let fleet = joined.lock().clone();
        Box::pin(async move {
            let fleet = fleet.ok_or_else(|| {
                "the host has not joined its fleet yet (is NATS reachable?)".to_string()
            })?;
            let view = tokio::time::timeout(VIEW_TIMEOUT, crate::view::view(&fleet))
                .await
                .map_err(|_| format!("no answer within {} s", VIEW_TIMEOUT.as_secs()))?
                .map_err(|e| fleet.explain_ref(&e))?;
            serde_json::to_value(view).map_err(|e| e.to_string())
        })
    })
}

/// Counts the steps each applied version ran, and publishes every event to the fleet.
fn forward_events(
    host: &Arc<Host>,
    id: &str,
    local: Arc<Mutex<Local>>,
    client: Arc<Mutex<Option<async_nats::Client>>>,
) {
    let mut rx = host.events().subscribe();
    let (subject, id) = (events_subject(id), id.to_string());
    tokio::spawn(async move {
        loop {
            let event = match rx.recv().await {
                Ok(e) => e,
                Err(tokio::sync::broadcast::error::RecvError::Lagged(_)) => continue,
                Err(_) => return,
            };
            if let Event::Step {
                skill,
                version,
                succeeded,
                ..
            } = &event
            {
                let mut l = local.lock();
                if let Some(a) = l.applied.get_mut(skill)
                    && a.version == *version
                    && a.state == AppliedState::Active
                {
                    if *succeeded {
                        a.ok_runs += 1;
                    } else {
                        a.failed_runs += 1;
                    }
                }
            }
            let c = client.lock().clone();
            if let Some(c) = c {
                let body = serde_json::json!({ "host": id, "at_ms": now_ms(), "event": event });
                // Not waited for: a host without a connection drops what the client
                // cannot buffer rather than stalling its robot.
                let _ = c.publish(subject.clone(), body.to_string().into()).await;
            }
        }
    });
}

/// One connected session: announce, then heartbeat and converge until a watch ends.
/// Reports the status every [`HEARTBEAT`]; after failures, logs the outage once and
/// notifies `back` when a report gets through again.
async fn heartbeat(
    host: Arc<Host>,
    opts: AgentOptions,
    fleet: Fleet,
    local: Arc<Mutex<Local>>,
    log: Log,
    back: Arc<tokio::sync::Notify>,
) {
    let mut tick = tokio::time::interval(HEARTBEAT);
    let mut lost = false;
    loop {
        tick.tick().await;
        match beat(&host, &opts, &fleet, &local).await {
            Ok(()) if lost => {
                lost = false;
                back.notify_one();
            }
            Ok(()) => {}
            Err(e) if !lost => {
                lost = true;
                log(format!(
                    "fleet: heartbeat failed ({}); serving on",
                    fleet.explain(e)
                ));
            }
            Err(_) => {}
        }
    }
}

async fn session(
    host: &Arc<Host>,
    opts: &AgentOptions,
    fleet: &Fleet,
    local: &Arc<Mutex<Local>>,
    log: &Log,
    back: &tokio::sync::Notify,
) -> Result<(), FleetError> {
    let member = Member {
        id: opts.id.clone(),
        profile: host.profile().to_string(),
        labels: opts.labels.clone(),
        joined_ms: now_ms(),
    };
    fleet
        .members
        .put(&opts.id, serde_json::to_vec(&member).expect("json").into())
        .await
        .map_err(|e| FleetError::js("announcing the host", e))?;
    let running = local.lock().goals.clone();
    let taker = {
        let (host, id, labels, fleet, log) = (
            host.clone(),
            opts.id.clone(),
            opts.labels.clone(),
            fleet.clone(),
            log.clone(),
        );
        // A failed pull (a leader changed, a node died) does not end the session:
        // the taker starts again and takes the goals still queued.
        tokio::spawn(async move {
            loop {
                let taken = crate::taker::take_goals(
                    host.clone(),
                    id.clone(),
                    labels.clone(),
                    fleet.clone(),
                    running.clone(),
                    log.clone(),
                );
                if let Err(e) = taken.await {
                    log(format!(
                        "fleet: goal queue: {e}; taking goals again in a second"
                    ));
                }
                tokio::time::sleep(Duration::from_secs(1)).await;
            }
        })
    };
    // The taker ends with the session (a new one starts with the next).
    let _taker = AbortOnDrop(taker);
    let mut mine = Watch::start(fleet, &opts.id, "own", &format!("{}.*", opts.id)).await?;
    let mut rules = Watch::start(fleet, &opts.id, "rules", "rule.>").await?;
    // Convergence also runs every heartbeat: a target whose component could not be
    // fetched is tried again.
    let mut tick = tokio::time::interval(HEARTBEAT);
    loop {
        tokio::select! {
            _ = tick.tick() => {}
            _ = back.notified() => {
                // The watches may have missed what changed meanwhile: start them
                // afresh, from each key's last value.
                log("fleet: connection back; reading the desired state afresh".into());
                return Ok(());
            }
            e = mine.next() => {
                let Some((key, revision, value)) = recovering(e, fleet, log) else { continue };
                let skill = key.split_once('.').map_or("", |(_, s)| s).to_string();
                let mut l = local.lock();
                match value.and_then(|v| serde_json::from_slice::<Desired>(&v).ok()) {
                    Some(d) => {
                        l.desired.insert(skill, (revision, d));
                    }
                    None => {
                        l.desired.remove(&skill);
                    }
                }
            }
            e = rules.next() => {
                let Some((key, revision, value)) = recovering(e, fleet, log) else { continue };
                let mut l = local.lock();
                match value.and_then(|v| serde_json::from_slice::<Rule>(&v).ok()) {
                    Some(r) => {
                        l.rules.insert(key, (revision, r));
                    }
                    None => {
                        l.rules.remove(&key);
                    }
                }
            }
        }
        converge(host, opts, fleet, local, log).await;
    }
}

/// A watch's change, or `None` after logging the failure it is recovering from.
fn recovering(
    e: Result<crate::watch::Change, FleetError>,
    fleet: &Fleet,
    log: &Log,
) -> Option<crate::watch::Change> {
    e.inspect_err(|e| {
        log(format!(
            "fleet: {}; watching afresh from a new consumer",
            fleet.explain_ref(e)
        ))
    })
    .ok()
}

/// Puts this host's status into the hosts bucket.
async fn beat(
    host: &Arc<Host>,
    opts: &AgentOptions,
    fleet: &Fleet,
    local: &Arc<Mutex<Local>>,
) -> Result<(), FleetError> {
    let status = {
        let mut l = local.lock();
        l.beat += 1;
        status(host, opts, &l)
    };
    let what = "reporting the host's status";
    // Not longer than a heartbeat or two: the next one must go out while the client
    // moves to another server, or the status expires and the host counts as lost.
    let put = fleet
        .hosts
        .put(&opts.id, serde_json::to_vec(&status).expect("json").into());
    match tokio::time::timeout(2 * HEARTBEAT, put).await {
        Ok(r) => r.map(|_| ()).map_err(|e| FleetError::js(what, e)),
        Err(_) => Err(FleetError::js(what, "no answer within two heartbeats")),
    }
}

fn status(host: &Host, opts: &AgentOptions, l: &Local) -> HostStatus {
    // As the robot said at start-up: a heartbeat never waits for a robot that is busy
    // with a run.
    let capabilities = host.capabilities().to_vec();
    HostStatus {
        id: opts.id.clone(),
        profile: host.profile().to_string(),
        world: host.world_name().to_string(),
        labels: opts.labels.clone(),
        skillhost: env!("CARGO_PKG_VERSION").to_string(),
        wit: skillhost_runtime::PACKAGE_VERSION.to_string(),
        url: opts.url.clone(),
        capabilities,
        skills: host.active_versions(),
        applied: l.applied.clone(),
        goals: l.goals.lock().clone(),
        runs: host.runs().list().len(),
        queued: host.runs().queued(),
        beat: l.beat,
        at_ms: now_ms(),
    }
}

/// The version this host should run of each skill: the most recent decision that
/// applies to it — its own desired entry or a rule whose selector matches it, whichever
/// was written last (revisions are ordered across the bucket). So a rule from a later
/// rollout overrides a host's entry from an earlier one, which a host that was away
/// for that rollout needs.
fn targets(host: &Host, opts: &AgentOptions, l: &Local) -> BTreeMap<String, Desired> {
    let mut best: BTreeMap<String, (u64, Desired)> = l.desired.clone();
    for (revision, rule) in l.rules.values() {
        let Ok(sel) = Selector::parse(&rule.selector) else {
            continue;
        };
        if !sel.matches(&opts.id, host.profile(), &opts.labels) {
            continue;
        }
        if best.get(&rule.skill).is_some_and(|(r, _)| r > revision) {
            continue;
        }
        best.insert(
            rule.skill.clone(),
            (
                *revision,
                Desired {
                    version: rule.version.clone(),
                    sha256: rule.sha256.clone(),
                    rollout: rule.rollout.clone(),
                    rollback: false,
                },
            ),
        );
    }
    best.into_iter().map(|(k, (_, d))| (k, d)).collect()
}

/// Applies every target not reached yet (one at a time: each may compile and run the
/// gate). A target that failed is not retried until it changes.
async fn converge(
    host: &Arc<Host>,
    opts: &AgentOptions,
    fleet: &Fleet,
    local: &Arc<Mutex<Local>>,
    log: &Log,
) {
    let targets = {
        let l = local.lock();
        targets(host, opts, &l)
    };
    let active = host.active_versions();
    for (skill, target) in targets {
        let is_active = active.get(&skill).and_then(|a| a.as_deref()) == Some(&target.version);
        {
            let mut l = local.lock();
            let same = l.applied.get(&skill).is_some_and(|a| {
                a.version == target.version
                    && a.sha256 == target.sha256
                    && a.rollout == target.rollout
            });
            if is_active {
                if !same || l.applied[&skill].state != AppliedState::Active {
                    let reason = l.applied.get(&skill).and_then(|a| a.reason.clone());
                    l.applied.insert(
                        skill.clone(),
                        applied(&target, AppliedState::Active, reason),
                    );
                }
                continue;
            }
            if same && l.applied[&skill].state == AppliedState::Failed {
                continue;
            }
            l.applied.insert(
                skill.clone(),
                applied(&target, AppliedState::Applying, None),
            );
        }
        let outcome = apply(host, fleet, &skill, &target).await;
        let line = {
            let mut l = local.lock();
            match outcome {
                Ok(said) => {
                    let line = format!(
                        "fleet: {skill} {} active{}{}",
                        target.version,
                        target
                            .rollout
                            .as_ref()
                            .map_or(String::new(), |r| format!(" (rollout {r})")),
                        said.as_ref().map_or(String::new(), |s| format!(": {s}"))
                    );
                    l.applied
                        .insert(skill.clone(), applied(&target, AppliedState::Active, said));
                    line
                }
                Err(Apply::Refused(why)) => {
                    let line = format!("fleet: {skill} {} refused: {why}", target.version);
                    l.applied.insert(
                        skill.clone(),
                        applied(&target, AppliedState::Failed, Some(why)),
                    );
                    line
                }
                // Stays `applying`: the next heartbeat's convergence tries again.
                Err(Apply::Retry(why)) => {
                    format!("fleet: {skill} {}: {why}; trying again", target.version)
                }
            }
        };
        log(line);
        // Reported at once: a rollout waits on it.
        let _ = beat(host, opts, fleet, local).await;
    }
}

fn applied(target: &Desired, state: AppliedState, reason: Option<String>) -> Applied {
    Applied {
        version: target.version.clone(),
        sha256: target.sha256.clone(),
        rollout: target.rollout.clone(),
        state,
        reason,
        ok_runs: 0,
        failed_runs: 0,
    }
}

/// Why a target was not reached.
enum Apply {
    /// The host refused it (signature, validation, gate, activation): it keeps what
    /// it had until the target changes.
    Refused(String),
    /// The fleet could not be read (a server failing over): tried again.
    Retry(String),
}

impl From<String> for Apply {
    fn from(why: String) -> Apply {
        Apply::Refused(why)
    }
}

/// Fetches (if needed), checks and activates one target; `Ok` carries what the gate
/// said.
async fn apply(
    host: &Arc<Host>,
    fleet: &Fleet,
    skill: &str,
    target: &Desired,
) -> Result<Option<String>, Apply> {
    let version = semver::Version::parse(&target.version).map_err(|e| e.to_string())?;
    // The emergency brake goes back to a version that passed the gate before.
    let check = if target.rollback {
        Check::Skip
    } else {
        Check::Gate
    };
    let said = |gated: Gated| {
        if target.rollback {
            Some("rolled back".to_string())
        } else {
            gated.gate
        }
    };
    if host.has_version(skill, &version) {
        let (h, s, v) = (host.clone(), skill.to_string(), version.clone());
        return tokio::task::spawn_blocking(move || h.activate(&s, &v, check))
            .await
            .map_err(|e| e.to_string())?
            .map(said)
            .map_err(|e| Apply::Refused(e.message));
    }
    if target.sha256.is_empty() {
        return Err(
            format!("{skill} {version} is not loaded here and no component was given").into(),
        );
    }
    // A failing server is not a refusal: try again at the next heartbeat.
    let transient = |e: FleetError| match e {
        FleetError::Invalid(why) => Apply::Refused(why),
        e => Apply::Retry(e.to_string()),
    };
    let entry = catalog::lookup(fleet, skill, &target.version)
        .await
        .map_err(transient)?;
    let bytes = catalog::fetch(fleet, &target.sha256)
        .await
        .map_err(transient)?;
    let signature = entry.and_then(|e| e.signature);
    let (h, s, v) = (host.clone(), skill.to_string(), version.clone());
    let installed = tokio::task::spawn_blocking(move || {
        h.install(
            &bytes,
            Install {
                signature: signature.as_deref(),
                activation: Activation::Now(check),
                // The operator chose this version for the fleet.
                allow_downgrade: true,
                dev_build: false,
                expect: Some((&s, &v)),
            },
        )
    })
    .await
    .map_err(|e| e.to_string())?
    .map_err(|e| Apply::Refused(e.message))?;
    Ok(if target.rollback {
        Some("rolled back".to_string())
    } else {
        installed.gate
    })
}

/// Aborts a task when dropped.
struct AbortOnDrop(tokio::task::JoinHandle<()>);

impl Drop for AbortOnDrop {
    fn drop(&mut self) {
        self.0.abort();
    }
}
