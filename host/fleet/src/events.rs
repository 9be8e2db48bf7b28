//! Reading every host's events from the fleet's event stream (`skillhost fleet
//! events`).

use crate::connect::EVENTS;
use crate::{Fleet, FleetError};
use async_nats::jetstream::consumer::{self, DeliverPolicy};
use futures_util::StreamExt as _;

/// One host's event as stored: `{"host", "at_ms", "event": {...}}`.
pub type FleetEvent = serde_json::Value;

/// Calls `f` with each stored event, oldest first, of `host` (or every host); with
/// `follow`, then with each new one until the connection ends.
pub async fn read(
    fleet: &Fleet,
    host: Option<&str>,
    follow: bool,
    mut f: impl FnMut(FleetEvent),
) -> Result<(), FleetError> {
    let what = "reading the event stream";
    let stream = fleet
        .js
        .get_stream(EVENTS)
        .await
        .map_err(|e| FleetError::js(what, e))?;
    let filter = match host {
        Some(h) => crate::connect::events_subject(h),
        None => "skillhost.events.*".to_string(),
    };
    let consumer = stream
        .create_consumer(consumer::pull::OrderedConfig {
            deliver_policy: DeliverPolicy::All,
            filter_subject: filter,
            ..Default::default()
        })
        .await
        .map_err(|e| FleetError::js(what, e))?;
    if !follow && consumer.cached_info().num_pending == 0 {
        return Ok(());
    }
    let mut messages = consumer
        .messages()
        .await
        .map_err(|e| FleetError::js(what, e))?;
    while let Some(m) = messages.next().await {
        let m = m.map_err(|e| FleetError::js(what, e))?;
        let pending = m.info().map(|i| i.pending).unwrap_or(0);
        if let Ok(v) = serde_json::from_slice(&m.payload) {
            f(v);
        }
        if !follow && pending == 0 {
            break;
        }
    }
    Ok(())
}
