//! The records hosts and controllers exchange through the fleet's buckets (JSON).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What a host reports with every heartbeat (bucket `skillhost_hosts`, key: its id).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HostStatus {
    /// The host's id (`serve --robot-id`).
    pub id: String,
    /// Its robot profile (`pr2`, `little-helper`, ...).
    pub profile: String,
    /// The scenario it runs.
    pub world: String,
    /// Its labels (`serve --labels site=hall-2,...`).
    pub labels: BTreeMap<String, String>,
    /// The skillhost version it runs.
    pub skillhost: String,
    /// The WIT package version its host offers.
    pub wit: String,
    /// Its HTTP API's URL, when known.
    pub url: Option<String>,
    /// The robot's capabilities.
    pub capabilities: Vec<String>,
    /// Every loaded skill and its active version.
    pub skills: BTreeMap<String, Option<String>>,
    /// What the host did with each desired version the fleet gave it.
    pub applied: BTreeMap<String, Applied>,
    /// Goals from the fleet's queue it is running.
    #[serde(default)]
    pub goals: Vec<String>,
    /// Runs it knows (ended and under way) and runs waiting.
    pub runs: usize,
    /// Runs waiting in its queue.
    pub queued: usize,
    /// Heartbeats sent since it started.
    pub beat: u64,
    /// When this report was made [ms since the Unix epoch].
    pub at_ms: u64,
}

/// The outcome of applying one desired version on a host.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Applied {
    /// The version.
    pub version: String,
    /// Its component's SHA-256 (empty for a rollback to a version the host had).
    pub sha256: String,
    /// The rollout that asked for it, if any.
    pub rollout: Option<String>,
    /// Where it got.
    pub state: AppliedState,
    /// Why it failed, or what the gate said.
    pub reason: Option<String>,
    /// Steps of this skill at this version that succeeded since it became active.
    pub ok_runs: u64,
    /// Steps of it that failed since.
    pub failed_runs: u64,
}

/// Where applying a desired version got.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AppliedState {
    /// Being fetched, checked or activated.
    Applying,
    /// Active.
    Active,
    /// Refused (signature, validation, conformance gate, activation): the host kept
    /// the version it had.
    Failed,
}

/// The version one host should run of one skill (bucket `skillhost_desired`, key
/// `HOST.SKILL`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Desired {
    /// The version.
    pub version: String,
    /// Its component's SHA-256 in the fleet's object store (empty: a version the host
    /// has loaded already, as for a rollback).
    pub sha256: String,
    /// The rollout that set it.
    pub rollout: Option<String>,
    /// A rollback: activate without the conformance gate (the version passed it
    /// before; this is the emergency brake).
    #[serde(default)]
    pub rollback: bool,
}

/// The version hosts matching a selector should run, for hosts that join later (key
/// `rule.SKILL.SELECTOR`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rule {
    /// The skill.
    pub skill: String,
    /// The selector (`all`, `profile=pr2`, `labels.site=hall-2`).
    pub selector: String,
    /// The version.
    pub version: String,
    /// Its component's SHA-256.
    pub sha256: String,
    /// The rollout that completed with it.
    pub rollout: Option<String>,
}

/// A host that joined the fleet once (bucket `skillhost_members`): one that has no
/// live status is lost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// Its id.
    pub id: String,
    /// Its robot profile.
    pub profile: String,
    /// Its labels.
    pub labels: BTreeMap<String, String>,
    /// When it (last) joined [ms since the Unix epoch].
    pub joined_ms: u64,
}

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}
