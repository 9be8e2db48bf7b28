//! Staged rollouts: a record in the rollouts bucket that any controller can drive,
//! resume after a crash, inspect or roll back.
//!
//! A rollout puts the new version into the desired state of one wave of hosts at a
//! time (a canary first, then cumulative percentages). Each host fetches it, runs the
//! conformance gate on its own profile, activates it and reports; the next wave starts
//! only when every host of this one is healthy — active, and `wait_runs` steps of the
//! skill at the new version succeeded (or `runs_timeout` passed) with at most
//! `max_failures` failed. A wave that fails (a gate failure, an activation error, too
//! many failed runs, a lost host with [`OnLost::Stop`], a time-out) stops the rollout
//! and sets every host already switched back to the version it had.
//!
//! Every change of the record is a compare-and-set on its revision, so two
//! controllers cannot drive one rollout: the second is told and stops.

use crate::catalog;
use crate::connect::values;
use crate::selector::Selector;
use crate::status::{AppliedState, Desired, HostStatus, Rule, now_ms};
use crate::{Fleet, FleetError};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::time::Duration;

/// What an operator asks for (`skillhost fleet rollout`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    /// The skill.
    pub skill: String,
    /// The version to roll out (published in the catalog).
    pub version: String,
    /// Which hosts (`all`, `profile=pr2`, `labels.site=hall-2`).
    pub selector: String,
    /// Hosts in the first wave, before the percentages.
    pub canary: usize,
    /// Cumulative share of the selected hosts switched after each wave [%], ending at
    /// 100.
    pub waves: Vec<u32>,
    /// Steps of the skill at the new version each host must run successfully before
    /// the next wave (0: activation is enough).
    pub wait_runs: u64,
    /// Failed steps of it a host may have before its wave fails.
    pub max_failures: u64,
    /// A wave fails if its hosts have not activated within this many seconds.
    pub wave_timeout_s: u64,
    /// After activation, wait at most this long for `wait_runs` [s].
    pub runs_timeout_s: u64,
    /// What a host lost during its wave does to the rollout.
    pub on_lost: OnLost,
}

/// What a host that disappears during its wave does to the rollout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OnLost {
    /// Reported lost and left out of the wave's health; it converges to the desired
    /// version when it comes back.
    Continue,
    /// The wave fails and the rollout is rolled back.
    Stop,
}

/// Where a rollout is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum State {
    /// Waves are being rolled out.
    Running,
    /// Every wave is healthy; hosts that join later get the version too.
    Completed,
    /// A wave failed (or an operator asked): switched hosts are being set back.
    RollingBack,
    /// Every switched host was set back.
    RolledBack,
}

/// A rollout record (bucket `skillhost_rollouts`, key: its id).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rollout {
    /// Its id.
    pub id: String,
    /// What was asked.
    pub spec: Spec,
    /// The new version's component.
    pub sha256: String,
    /// The hosts of each wave, in order.
    pub waves: Vec<Vec<String>>,
    /// The version each selected host had before (none: it had none).
    pub previous: BTreeMap<String, Option<String>>,
    /// The rule for the selector before this rollout completed, restored by a
    /// rollback.
    pub previous_rule: Option<Rule>,
    /// Where it is.
    pub state: State,
    /// The wave under way (or the one that failed).
    pub wave: usize,
    /// Why it stopped, if it did.
    pub reason: Option<String>,
    /// Hosts lost during it.
    pub lost: BTreeSet<String>,
    /// When it started [ms since the Unix epoch].
    pub started_ms: u64,
    /// When the record last changed.
    pub updated_ms: u64,
    /// What happened, one line each.
    pub log: Vec<String>,
    /// The record's revision in the bucket (for compare-and-set).
    #[serde(skip)]
    pub revision: u64,
}

/// How often a write whose server failed is tried again, and the pause between.
const RETRIES: u32 = 20;
const RETRY_PAUSE: Duration = Duration::from_millis(500);

/// Puts `value` at desired-state `key`, again while the server is failing over.
async fn put_retrying(
    fleet: &Fleet,
    key: &str,
    value: &[u8],
) -> Result<u64, async_nats::jetstream::kv::PutError> {
    let mut tries = 0;
    loop {
        match fleet.desired.put(key, value.to_vec().into()).await {
            Ok(r) => return Ok(r),
            Err(e) if tries >= RETRIES => return Err(e),
            Err(_) => {
                tries += 1;
                tokio::time::sleep(RETRY_PAUSE).await;
            }
        }
    }
}

/// The key of the rule a completed rollout writes.
fn rule_key(skill: &str, selector: &Selector) -> String {
    format!("rule.{skill}.{}", selector.key())
}

/// The key of one host's desired version of `skill`.
pub fn desired_key(host: &str, skill: &str) -> String {
    format!("{host}.{skill}")
}

/// The live hosts (status not expired), by id. Listed through the members (a bucket
/// written once per join): a listing of the status bucket itself can miss a key whose
/// heartbeat replaced its value while the listing ran.
pub async fn live_hosts(fleet: &Fleet) -> Result<Vec<HostStatus>, FleetError> {
    let members = values::<crate::status::Member>(&fleet.members, "the members").await?;
    let mut live = Vec::new();
    for (id, _) in members {
        if let Some(s) = fleet.host_status(&id).await? {
            live.push(s);
        }
    }
    Ok(live)
}

/// Splits `hosts` into waves: `canary` hosts first, then up to each cumulative
/// percentage (each wave at least one host; the last takes the rest).
pub fn waves(hosts: &[String], canary: usize, percents: &[u32]) -> Vec<Vec<String>> {
    let n = hosts.len();
    let mut cuts = Vec::new();
    if canary > 0 {
        cuts.push(canary.min(n));
    }
    for p in percents {
        let upto = (n * (*p).min(100) as usize).div_ceil(100);
        let last = cuts.last().copied().unwrap_or(0);
        if upto > last {
            cuts.push(upto);
        }
    }
    if cuts.last().copied().unwrap_or(0) < n {
        cuts.push(n);
    }
    let mut out = Vec::new();
    let mut from = 0;
    for c in cuts {
        if c > from {
            out.push(hosts[from..c].to_vec());
            from = c;
        }
    }
    out
}

/// Plans `spec` against the live hosts and stores the record (state running).
pub async fn create(fleet: &Fleet, spec: Spec) -> Result<Rollout, FleetError> {
    let selector = Selector::parse(&spec.selector)?;
    let entry = catalog::lookup(fleet, &spec.skill, &spec.version)
        .await?
        .ok_or_else(|| FleetError::NotPublished {
            skill: spec.skill.clone(),
            version: spec.version.clone(),
        })?;
    let mut hosts: Vec<HostStatus> = live_hosts(fleet)
        .await?
        .into_iter()
        .filter(|h| selector.matches(&h.id, &h.profile, &h.labels))
        .collect();
    if hosts.is_empty() {
        return Err(FleetError::Rollout(format!(
            "no live host matches `{}` (see `skillhost fleet status`)",
            spec.selector
        )));
    }
    hosts.sort_by(|a, b| a.id.cmp(&b.id));
    let ids: Vec<String> = hosts.iter().map(|h| h.id.clone()).collect();
    let previous = hosts
        .iter()
        .map(|h| (h.id.clone(), h.skills.get(&spec.skill).cloned().flatten()))
        .collect();
    let started_ms = now_ms();
    let id = format!(
        "{}-{}-{started_ms}",
        spec.skill,
        spec.version.replace(['.', '+'], "_")
    );
    let mut r = Rollout {
        id: id.clone(),
        waves: waves(&ids, spec.canary, &spec.waves),
        spec,
        sha256: entry.sha256,
        previous,
        previous_rule: None,
        state: State::Running,
        wave: 0,
        reason: None,
        lost: BTreeSet::new(),
        started_ms,
        updated_ms: started_ms,
        log: Vec::new(),
        revision: 0,
    };
    r.revision = fleet
        .rollouts
        .create(&id, serde_json::to_vec(&r).expect("json").into())
        .await
        .map_err(|e| FleetError::js(format!("storing rollout {id}"), e))?;
    Ok(r)
}

/// Reads rollout `id`.
pub async fn load(fleet: &Fleet, id: &str) -> Result<Rollout, FleetError> {
    let entry = fleet
        .rollouts
        .entry(id)
        .await
        .map_err(|e| FleetError::js(format!("reading rollout {id}"), e))?
        .filter(|e| e.operation == async_nats::jetstream::kv::Operation::Put)
        .ok_or_else(|| {
            FleetError::Rollout(format!("no rollout `{id}` (see `skillhost fleet status`)"))
        })?;
    let mut r: Rollout = serde_json::from_slice(&entry.value)
        .map_err(|e| FleetError::record(format!("rollout {id}"), e))?;
    r.revision = entry.revision;
    Ok(r)
}

/// Every rollout, oldest first.
pub async fn list(fleet: &Fleet) -> Result<Vec<Rollout>, FleetError> {
    let mut all: Vec<Rollout> = values::<Rollout>(&fleet.rollouts, "the rollouts")
        .await?
        .into_iter()
        .map(|(_, r)| r)
        .collect();
    all.sort_by_key(|r| r.started_ms);
    Ok(all)
}

impl Rollout {
    /// Writes the record if nobody changed it since it was read. A write whose
    /// answer was lost (the server it went to failed) is retried; finding the record
    /// already as written then is success, finding it otherwise means another
    /// controller drives the rollout.
    async fn save(&mut self, fleet: &Fleet) -> Result<(), FleetError> {
        self.updated_ms = now_ms();
        let json = serde_json::to_vec(self).expect("json");
        let mut tries = 0;
        loop {
            let e = match fleet
                .rollouts
                .update(&self.id, json.clone().into(), self.revision)
                .await
            {
                Ok(revision) => {
                    self.revision = revision;
                    return Ok(());
                }
                Err(e) => e,
            };
            if e.to_string().contains("wrong last sequence") {
                if tries > 0
                    && let Ok(entry) = fleet.rollouts.entry(&self.id).await
                    && let Some(entry) = entry
                    && entry.value.as_ref() == json.as_slice()
                {
                    self.revision = entry.revision;
                    return Ok(());
                }
                return Err(FleetError::Rollout(format!(
                    "rollout {} was changed by another controller meanwhile (see `skillhost fleet status`): this one stops",
                    self.id
                )));
            }
            tries += 1;
            if tries > RETRIES {
                return Err(FleetError::js(format!("storing rollout {}", self.id), e));
            }
            tokio::time::sleep(RETRY_PAUSE).await;
        }
    }

    fn note(&mut self, line: String, progress: &mut dyn FnMut(&str)) {
        progress(&line);
        self.log.push(line);
    }

    /// Drives the rollout from where its record is to its end (completed or rolled
    /// back), printing progress: for a new rollout and for one resumed after its
    /// controller crashed alike.
    pub async fn drive(
        &mut self,
        fleet: &Fleet,
        progress: &mut dyn FnMut(&str),
    ) -> Result<(), FleetError> {
        let n = self.waves.len();
        while self.state == State::Running && self.wave < n {
            let hosts = self.waves[self.wave].clone();
            let desired = Desired {
                version: self.spec.version.clone(),
                sha256: self.sha256.clone(),
                rollout: Some(self.id.clone()),
                rollback: false,
            };
            let json = serde_json::to_vec(&desired).expect("json");
            for h in &hosts {
                put_retrying(fleet, &desired_key(h, &self.spec.skill), &json)
                    .await
                    .map_err(|e| FleetError::js(format!("setting the desired state of {h}"), e))?;
            }
            self.note(
                format!(
                    "wave {}/{n}: {} {} to {}",
                    self.wave + 1,
                    self.spec.skill,
                    self.spec.version,
                    hosts.join(", ")
                ),
                progress,
            );
            self.save(fleet).await?;
            match self.wait_wave(fleet, &hosts, progress).await? {
                Ok(()) => {
                    self.note(format!("wave {}/{n}: healthy", self.wave + 1), progress);
                    self.wave += 1;
                }
                Err(why) => {
                    self.note(
                        format!("wave {}/{n} failed: {why}", self.wave + 1),
                        progress,
                    );
                    self.reason = Some(why);
                    self.state = State::RollingBack;
                }
            }
            self.save(fleet).await?;
        }
        if self.state == State::Running {
            // Hosts that join later converge to it.
            let sel = Selector::parse(&self.spec.selector)?;
            let key = rule_key(&self.spec.skill, &sel);
            self.previous_rule = match fleet.desired.get(&key).await {
                Ok(Some(v)) => serde_json::from_slice(&v).ok(),
                _ => None,
            };
            let rule = Rule {
                skill: self.spec.skill.clone(),
                selector: self.spec.selector.clone(),
                version: self.spec.version.clone(),
                sha256: self.sha256.clone(),
                rollout: Some(self.id.clone()),
            };
            put_retrying(fleet, &key, &serde_json::to_vec(&rule).expect("json"))
                .await
                .map_err(|e| FleetError::js("storing the rule for later hosts", e))?;
            self.state = State::Completed;
            self.note(
                format!(
                    "completed: {} {} on {} host(s){}",
                    self.spec.skill,
                    self.spec.version,
                    self.previous.len() - self.lost.len(),
                    if self.lost.is_empty() {
                        String::new()
                    } else {
                        format!(
                            " ({} lost: {}; they converge when they return)",
                            self.lost.len(),
                            self.lost.iter().cloned().collect::<Vec<_>>().join(", ")
                        )
                    }
                ),
                progress,
            );
            self.save(fleet).await?;
        }
        if self.state == State::RollingBack {
            self.roll_back(fleet, progress).await?;
        }
        Ok(())
    }

    /// Waits until every host of a wave is healthy; the inner `Err` says why the wave
    /// failed.
    async fn wait_wave(
        &mut self,
        fleet: &Fleet,
        hosts: &[String],
        progress: &mut dyn FnMut(&str),
    ) -> Result<Result<(), String>, FleetError> {
        let start = tokio::time::Instant::now();
        let mut active_since: BTreeMap<String, tokio::time::Instant> = BTreeMap::new();
        let wave_timeout = Duration::from_secs(self.spec.wave_timeout_s);
        let runs_timeout = Duration::from_secs(self.spec.runs_timeout_s);
        loop {
            let mut waiting = Vec::new();
            for h in hosts {
                let status = match fleet.host_status(h).await {
                    Ok(s) => s,
                    // The server this controller talks to failed: the client moves to
                    // another; look again (the wave's time-out still holds).
                    Err(_) => {
                        waiting.push(h.clone());
                        continue;
                    }
                };
                let Some(status) = status else {
                    if self.lost.insert(h.clone()) {
                        self.note(format!("host {h} lost"), progress);
                        self.save(fleet).await?;
                    }
                    if self.spec.on_lost == OnLost::Stop {
                        return Ok(Err(format!("host {h} was lost (--on-lost stop)")));
                    }
                    continue;
                };
                if self.lost.remove(h) {
                    self.note(format!("host {h} is back"), progress);
                    self.save(fleet).await?;
                }
                let a = status.applied.get(&self.spec.skill).filter(|a| {
                    a.version == self.spec.version && a.rollout.as_deref() == Some(&self.id)
                });
                match a.map(|a| (a.state, a)) {
                    Some((AppliedState::Failed, a)) => {
                        return Ok(Err(format!(
                            "host {h} ({}) refused {} {}: {}",
                            status.profile,
                            self.spec.skill,
                            self.spec.version,
                            a.reason.as_deref().unwrap_or("no reason given")
                        )));
                    }
                    Some((AppliedState::Active, a)) => {
                        let since = *active_since
                            .entry(h.clone())
                            .or_insert_with(tokio::time::Instant::now);
                        if a.failed_runs > self.spec.max_failures {
                            return Ok(Err(format!(
                                "host {h}: {} failed step(s) of {} {} (at most {} allowed)",
                                a.failed_runs,
                                self.spec.skill,
                                self.spec.version,
                                self.spec.max_failures
                            )));
                        }
                        if a.ok_runs < self.spec.wait_runs && since.elapsed() < runs_timeout {
                            waiting.push(h.clone());
                        }
                    }
                    _ => waiting.push(h.clone()),
                }
            }
            if waiting.is_empty() {
                return Ok(Ok(()));
            }
            let pending_activation = waiting.iter().any(|h| !active_since.contains_key(h));
            if pending_activation && start.elapsed() >= wave_timeout {
                return Ok(Err(format!(
                    "{} did not activate within {} s",
                    waiting.join(", "),
                    self.spec.wave_timeout_s
                )));
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    /// Sets every host this rollout switched back to the version it had, restores the
    /// rule it replaced, and waits (up to 30 s) for the hosts to report it.
    pub async fn roll_back(
        &mut self,
        fleet: &Fleet,
        progress: &mut dyn FnMut(&str),
    ) -> Result<(), FleetError> {
        let upto = if self.state == State::Completed || self.wave >= self.waves.len() {
            self.waves.len()
        } else {
            self.wave + 1
        };
        if self.state != State::RollingBack {
            self.state = State::RollingBack;
            self.save(fleet).await?;
        }
        let switched: Vec<String> = self.waves[..upto].concat();
        let sel = Selector::parse(&self.spec.selector)?;
        let key = rule_key(&self.spec.skill, &sel);
        if let Ok(Some(v)) = fleet.desired.get(&key).await
            && serde_json::from_slice::<Rule>(&v)
                .is_ok_and(|r| r.rollout.as_deref() == Some(&self.id))
        {
            let what = "restoring the rule for later hosts";
            match &self.previous_rule {
                Some(r) => {
                    fleet
                        .desired
                        .put(&key, serde_json::to_vec(r).expect("json").into())
                        .await
                        .map_err(|e| FleetError::js(what, e))?;
                }
                None => fleet
                    .desired
                    .delete(&key)
                    .await
                    .map_err(|e| FleetError::js(what, e))?,
            }
        }
        for h in &switched {
            let k = desired_key(h, &self.spec.skill);
            match self.previous.get(h).cloned().flatten() {
                Some(v) => {
                    let sha256 = catalog::lookup(fleet, &self.spec.skill, &v)
                        .await?
                        .map(|e| e.sha256)
                        .unwrap_or_default();
                    let d = Desired {
                        version: v,
                        sha256,
                        rollout: Some(self.id.clone()),
                        rollback: true,
                    };
                    put_retrying(fleet, &k, &serde_json::to_vec(&d).expect("json"))
                        .await
                        .map_err(|e| FleetError::js(format!("setting {h} back"), e))?;
                }
                None => {
                    // Nothing to go back to: the host keeps the new version.
                    fleet
                        .desired
                        .delete(&k)
                        .await
                        .map_err(|e| FleetError::js(format!("setting {h} back"), e))?;
                }
            }
        }
        self.note(
            format!(
                "rolling back {} host(s): {}",
                switched.len(),
                switched.join(", ")
            ),
            progress,
        );
        let deadline = tokio::time::Instant::now() + Duration::from_secs(30);
        let mut left = BTreeSet::new();
        for h in &switched {
            if self.previous.get(h).cloned().flatten().is_some() {
                left.insert(h.clone());
            } else {
                self.note(
                    format!(
                        "host {h} had no version of {} before: it stays on the one it got",
                        self.spec.skill
                    ),
                    progress,
                );
            }
        }
        while !left.is_empty() && tokio::time::Instant::now() < deadline {
            for h in left.clone() {
                let back = match fleet.host_status(&h).await {
                    Ok(Some(s)) => Some(
                        s.skills.get(&self.spec.skill).cloned().flatten()
                            == self.previous.get(&h).cloned().flatten(),
                    ),
                    _ => None,
                };
                match back {
                    Some(true) => {
                        left.remove(&h);
                        let v = self.previous.get(&h).cloned().flatten();
                        self.note(
                            format!(
                                "host {h} back on {} {}",
                                self.spec.skill,
                                v.as_deref().unwrap_or("(none)")
                            ),
                            progress,
                        );
                    }
                    // A lost host converges when it returns.
                    None if self.lost.contains(&h) => {
                        left.remove(&h);
                    }
                    _ => {}
                }
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        if !left.is_empty() {
            let left: Vec<String> = left.into_iter().collect();
            self.note(
                format!(
                    "not back within 30 s (they converge when they can): {}",
                    left.join(", ")
                ),
                progress,
            );
        }
        self.state = State::RolledBack;
        self.note("rolled back".into(), progress);
        self.save(fleet).await
    }
}

/// The newest rollout of `skill` that is not rolled back already.
pub async fn newest_of(fleet: &Fleet, skill: &str) -> Result<Rollout, FleetError> {
    let all = list(fleet).await?;
    let r = all
        .into_iter()
        .rev()
        .find(|r| r.spec.skill == skill && r.state != State::RolledBack)
        .ok_or_else(|| FleetError::Rollout(format!("no rollout of `{skill}` to roll back")))?;
    // Re-read for its revision.
    load(fleet, &r.id).await
}

#[cfg(test)]
mod tests {
    use super::waves;

    fn ids(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("h{i}")).collect()
    }

    #[test]
    fn waves_start_with_the_canary_and_end_with_everyone() {
        let w = waves(&ids(10), 1, &[10, 50, 100]);
        let sizes: Vec<usize> = w.iter().map(Vec::len).collect();
        assert_eq!(sizes, [1, 4, 5]);
        let w = waves(&ids(6), 1, &[50]);
        assert_eq!(w.iter().map(Vec::len).collect::<Vec<_>>(), [1, 2, 3]);
        let w = waves(&ids(3), 0, &[]);
        assert_eq!(w, [ids(3)]);
        let w = waves(&ids(2), 5, &[10, 100]);
        assert_eq!(w, [ids(2)]);
        assert_eq!(waves(&ids(64), 2, &[10, 50, 100]).concat(), ids(64));
    }
}
