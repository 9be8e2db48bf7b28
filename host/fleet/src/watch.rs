//! A host's watch on its keys of the desired-state bucket, kept up across the death
//! of the NATS server that holds it.
//!
//! A consumer of our own rather than the client's key-value watch: a named consumer
//! is created through an API subject that carries its filter, which the NATS
//! permissions of a host can then limit to its own keys (see [`crate::auth`]).
//!
//! The client's ordered consumer is not used: it notices a dead consumer only after
//! two missed 15 s heartbeats and then retries its re-creation silently forever, so a
//! host whose consumer lived on a killed cluster node could sit for a minute without
//! seeing its wave. Here the consumer heartbeats every second, and on any failure a
//! new one is created under a fresh name (so the cluster may place it on a live node)
//! starting again from each key's last value, which the agent applies idempotently.
//! A consumer left on a dead node is removed by the server after its inactivity
//! threshold. As a safety net, a watch that has delivered nothing for 15 s takes a new
//! consumer all the same: a consumer on a killed node has been seen to go quiet
//! without the client reporting a missed heartbeat.

use crate::connect::DESIRED;
use crate::status::now_ms;
use crate::{Fleet, FleetError};
use async_nats::jetstream::consumer::{AckPolicy, DeliverPolicy, pull};
use futures_util::StreamExt as _;
use std::time::Duration;

/// One change of a watched key: `(key, revision, value)`, `None` for a deletion.
pub(crate) type Change = (String, u64, Option<Vec<u8>>);

/// How often the server proves the consumer alive; two missed ones end it.
const HEARTBEAT: Duration = Duration::from_secs(1);
/// How long a watch may go without a change before it takes a new consumer anyway
/// (see [`Source::run`]).
const REFRESH: Duration = Duration::from_secs(15);
/// How long creating a consumer may take before another is tried. Creating one
/// takes milliseconds; one that takes longer was most likely placed on a node that
/// died and that the cluster does not yet know to be offline (it places consumers of
/// one replica on a random node of the stream's), so trying again under a fresh name
/// soon beats waiting.
const CREATE_TIMEOUT: Duration = Duration::from_secs(2);
/// Attempts at the first consumer before the watch gives up (and the agent starts
/// its session again).
const FIRST_ATTEMPTS: u32 = 8;

/// A running watch: changes arrive on `next`; dropping it stops the task.
pub(crate) struct Watch {
    changes: tokio::sync::mpsc::Receiver<Result<Change, FleetError>>,
    task: tokio::task::JoinHandle<()>,
}

impl Drop for Watch {
    fn drop(&mut self) {
        self.task.abort();
    }
}

impl Watch {
    /// Watches the keys matching `keys` (`h1.*`, `rule.>`) for host `id`; `what`
    /// names the watch in consumer names. Fails if the first consumer cannot be
    /// created (no connection, no permission): later failures are healed inside
    /// and reported once per outage through [`Watch::next`].
    pub(crate) async fn start(
        fleet: &Fleet,
        id: &str,
        what: &str,
        keys: &str,
    ) -> Result<Watch, FleetError> {
        let source = Source {
            js: fleet.js.clone(),
            base: format!("{id}-{what}-{}", now_ms()),
            prefix: format!("$KV.{DESIRED}."),
            filter: format!("$KV.{DESIRED}.{keys}"),
        };
        let mut serial = 0;
        let first = source.open_retrying(&mut serial, FIRST_ATTEMPTS).await?;
        let (tx, changes) = tokio::sync::mpsc::channel(64);
        let task = tokio::spawn(source.run(first, serial, tx));
        Ok(Watch { changes, task })
    }

    /// The next change, or an error the watch is recovering from (reported once
    /// per outage; the watch goes on). Cancel-safe.
    pub(crate) async fn next(&mut self) -> Result<Change, FleetError> {
        match self.changes.recv().await {
            Some(r) => r,
            // The task ends only when its receiver is gone or it panicked.
            None => Err(FleetError::js(
                "watching the desired state",
                "the watch ended",
            )),
        }
    }
}

/// Where a watch reads from, and how its consumers are named.
struct Source {
    js: async_nats::jetstream::Context,
    base: String,
    prefix: String,
    filter: String,
}

const CONTEXT: &str = "watching the desired state";

impl Source {
    /// Creates consumer number `serial` and starts pulling from it.
    async fn open(&self, serial: u32) -> Result<pull::Stream, FleetError> {
        let config = pull::Config {
            name: Some(format!("{}-{serial}", self.base)),
            filter_subject: self.filter.clone(),
            deliver_policy: DeliverPolicy::LastPerSubject,
            ack_policy: AckPolicy::None,
            memory_storage: true,
            num_replicas: 1,
            inactive_threshold: Duration::from_secs(30),
            ..Default::default()
        };
        let stream = format!("KV_{DESIRED}");
        let create = self.js.create_consumer_on_stream(config, &stream);
        let consumer = tokio::time::timeout(CREATE_TIMEOUT, create)
            .await
            .map_err(|_| FleetError::js(CONTEXT, "creating the consumer timed out"))?
            .map_err(|e| FleetError::js(CONTEXT, e))?;
        let messages = consumer
            .stream()
            .heartbeat(HEARTBEAT)
            .expires(Duration::from_secs(10))
            .messages();
        tokio::time::timeout(CREATE_TIMEOUT, messages)
            .await
            .map_err(|_| FleetError::js(CONTEXT, "starting to pull timed out"))?
            .map_err(|e| FleetError::js(CONTEXT, e))
    }

    /// Creates consumers under fresh names until one starts, at most `attempts`
    /// times; a refused permission is not tried again.
    async fn open_retrying(
        &self,
        serial: &mut u32,
        attempts: u32,
    ) -> Result<pull::Stream, FleetError> {
        let mut attempt = 1;
        loop {
            match self.open(*serial).await {
                Ok(m) => return Ok(m),
                Err(e @ FleetError::Forbidden { .. }) => return Err(e),
                Err(e) if attempt >= attempts => return Err(e),
                Err(_) => {}
            }
            attempt += 1;
            *serial += 1;
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    }

    /// Forwards changes until the receiver is dropped, replacing the consumer
    /// whenever it fails.
    async fn run(
        self,
        mut messages: pull::Stream,
        mut serial: u32,
        tx: tokio::sync::mpsc::Sender<Result<Change, FleetError>>,
    ) {
        let mut reported = false;
        loop {
            let failure = match tokio::time::timeout(REFRESH, messages.next()).await {
                Ok(Some(Ok(m))) => {
                    reported = false;
                    if tx.send(Ok(self.change(&m))).await.is_err() {
                        return;
                    }
                    continue;
                }
                Ok(Some(Err(e))) => FleetError::js(CONTEXT, e),
                Ok(None) => FleetError::js(CONTEXT, "the consumer ended"),
                // Quiet for a while: most likely nothing changed, but a consumer left
                // on a cluster node that died can also go quiet without the client
                // noticing (seen once: two minutes without the wave or an error).
                // A new consumer costs little and delivers each key's last value
                // again, which the agent applies idempotently.
                Err(_) => {
                    serial += 1;
                    match self.open(serial).await {
                        Ok(m) => {
                            messages = m;
                            continue;
                        }
                        Err(e) => e,
                    }
                }
            };
            // Replace the consumer, trying fresh names until one is created.
            let mut failure = Some(failure);
            loop {
                if let Some(e) = failure.take()
                    && !reported
                {
                    reported = true;
                    if tx.send(Err(e)).await.is_err() {
                        return;
                    }
                }
                tokio::time::sleep(Duration::from_millis(200)).await;
                serial += 1;
                match self.open(serial).await {
                    Ok(m) => {
                        messages = m;
                        break;
                    }
                    Err(e) => failure = Some(e),
                }
            }
        }
    }

    fn change(&self, m: &async_nats::jetstream::Message) -> Change {
        let key = m
            .subject
            .as_str()
            .strip_prefix(&self.prefix)
            .unwrap_or("")
            .to_string();
        let revision = m.info().map_or(0, |i| i.stream_sequence);
        let deleted = m
            .headers
            .as_ref()
            .and_then(|h| h.get("KV-Operation"))
            .is_some_and(|op| op.as_str() == "DEL" || op.as_str() == "PURGE");
        (key, revision, (!deleted).then(|| m.payload.to_vec()))
    }
}
