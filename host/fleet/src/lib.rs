//! The fleet layer: many hosts, one NATS JetStream (docs/fleet.md).
//!
//! Everything the fleet knows lives in JetStream, not in a controller's memory:
//!
//! ```text
//! KV  skillhost_hosts       HOST -> status (expires 5 s after the last heartbeat)
//! KV  skillhost_members     HOST -> first announcement (a member without status is lost)
//! KV  skillhost_desired     HOST.SKILL -> desired version; rule.SKILL.SELECTOR -> for later hosts
//! KV  skillhost_catalog     SKILL.VERSION -> published summary (sha256, signature, ...)
//! KV  skillhost_rollouts    ID -> rollout record (waves, previous versions, state, log)
//! KV  skillhost_goals       ID -> goal record (queued, running on HOST, reached/failed/unassignable)
//! STREAM SKILLHOST_GOALS    skillhost.goals -> work queue of goal ids (consumer goal-takers)
//! OBJ skillhost_components  SHA256 -> component bytes
//! STREAM SKILLHOST_EVENTS   skillhost.events.HOST -> every host's events
//! ```
//!
//! A host (`serve --fleet`) runs [`agent`]; operators run [`catalog::publish`],
//! [`rollout`] and read the [`view`].

#![deny(missing_docs)]

pub mod agent;
pub mod auth;
pub mod catalog;
pub mod connect;
mod error;
pub mod events;
pub mod goals;
pub mod rollout;
pub mod selector;
pub mod status;
mod taker;
pub mod view;
mod watch;

pub use connect::{Fleet, FleetOptions};
pub use error::FleetError;
