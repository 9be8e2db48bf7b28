//! The fleet as an operator sees it (`skillhost fleet status`): live hosts, lost
//! hosts, rollouts.

use crate::connect::values;
use crate::rollout::{self, Rollout};
use crate::status::{HostStatus, Member};
use crate::{Fleet, FleetError};
use serde::Serialize;

/// A snapshot of the fleet.
#[derive(Debug, Clone, Serialize)]
pub struct View {
    /// Hosts whose status is live, by id.
    pub hosts: Vec<HostStatus>,
    /// Hosts that joined once and have no live status now.
    pub lost: Vec<Member>,
    /// Every rollout, oldest first.
    pub rollouts: Vec<Rollout>,
    /// Every fleet goal, oldest first.
    pub goals: Vec<crate::goals::GoalRecord>,
}

/// Reads the fleet's state.
pub async fn view(fleet: &Fleet) -> Result<View, FleetError> {
    let mut hosts = rollout::live_hosts(fleet).await?;
    hosts.sort_by(|a, b| a.id.cmp(&b.id));
    let lost = values::<Member>(&fleet.members, "the members")
        .await?
        .into_iter()
        .map(|(_, m)| m)
        .filter(|m| !hosts.iter().any(|h| h.id == m.id))
        .collect();
    Ok(View {
        hosts,
        lost,
        rollouts: rollout::list(fleet).await?,
        goals: crate::goals::list(fleet).await?,
    })
}
