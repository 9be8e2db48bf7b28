//! The running host (`skillhost serve`): one robot, its world model and a skill
//! [`Registry`], behind an HTTP/JSON operator API (docs/service.md).
//!
//! ```text
//! GET    /health                      status, robot, world, skills, runs
//! GET    /skills                      every skill with its versions
//! POST   /skills[?activate=true&allow-downgrade=true]   body: a .wasm component
//! POST   /skills/{name}/activate      {"version": "2.0.0"}
//! POST   /skills/{name}/rollback
//! DELETE /skills/{name}/{version}
//! PUT    /skills/{name}/imports       {"allow": ["arm", "gripper", ...]}
//! POST   /tasks                       body: a task file (TOML)
//! POST   /goals                       {"goal": "(and ...)"}
//! GET    /runs, GET /runs/{id}, POST /runs/{id}/cancel
//! GET    /world                       entities and relations
//! GET    /events                      Server-Sent Events, one JSON event each
//! ```
//!
//! Errors are JSON `{"error": {"code", "message"}}` with a fitting status.

#![deny(missing_docs)]

mod api;
mod error;
mod events;
mod gate;
mod runs;
mod watch;

pub use api::router;
pub use error::ApiError;
pub use events::{Event, Events};
pub use gate::Gate;
pub use runs::{RunRecord, RunState, Runs, Work};
pub use watch::watch;

use skillhost_registry::Registry;
use skillhost_runtime::{CompileCache, Context, ImportPolicy, Interface, Runtime};
use std::collections::BTreeMap;
use std::sync::{Arc, RwLock};

/// Largest upload accepted [bytes] unless configured otherwise.
pub const DEFAULT_MAX_UPLOAD: usize = 16 << 20;

/// How a host is set up.
pub struct HostOptions {
    /// Compile through this cache.
    pub cache: Option<CompileCache>,
    /// Gate activations with these conformance cases.
    pub gate: Option<Gate>,
    /// Largest upload [bytes].
    pub max_upload: usize,
}

impl Default for HostOptions {
    fn default() -> Self {
        HostOptions {
            cache: None,
            gate: None,
            max_upload: DEFAULT_MAX_UPLOAD,
        }
    }
}

/// Everything the API serves.
pub struct Host {
    /// The wasmtime runtime.
    pub rt: Arc<Runtime>,
    /// The skills.
    pub registry: Arc<Registry>,
    /// The robot and the world model.
    pub ctx: Context,
    /// The live event stream.
    pub events: Events,
    /// Task and goal runs.
    pub runs: Arc<Runs>,
    /// Interfaces each skill may import (by name); others get [`ImportPolicy::default`].
    pub imports: RwLock<BTreeMap<String, Vec<Interface>>>,
    /// Largest upload [bytes].
    pub max_upload: usize,
    /// The conformance gate on activations, if any.
    pub gate: Option<Gate>,
    /// What `/health` says this host is: (robot profile, world).
    pub identity: (String, String),
}

impl Host {
    /// A host for `ctx`, with an empty registry and the run worker started.
    pub fn new(
        rt: Arc<Runtime>,
        ctx: Context,
        profile: &str,
        world: &str,
        options: HostOptions,
    ) -> Arc<Host> {
        let registry = Arc::new(match options.cache {
            Some(c) => Registry::with_cache(c),
            None => Registry::new(),
        });
        let events = Events::default();
        let runs = Runs::start(rt.clone(), registry.clone(), ctx.clone(), events.clone());
        Arc::new(Host {
            rt,
            registry,
            ctx,
            events,
            runs,
            imports: RwLock::new(BTreeMap::new()),
            max_upload: options.max_upload,
            gate: options.gate,
            identity: (profile.into(), world.into()),
        })
    }

    /// The import policy for uploads of `skill`.
    pub fn policy_for(&self, skill: &str) -> ImportPolicy {
        match self
            .imports
            .read()
            .unwrap_or_else(|p| p.into_inner())
            .get(skill)
        {
            Some(allowed) => ImportPolicy::allow(allowed.iter().copied()),
            None => ImportPolicy::default(),
        }
    }
}
