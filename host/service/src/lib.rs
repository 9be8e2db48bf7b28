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
//! POST   /runs/{id}/resume            an interrupted goal run, replanned
//! GET    /world                       entities and relations
//! GET    /world/snapshot              the whole model (kinds too), for --load-world
//! GET    /events                      Server-Sent Events, one JSON event each
//! GET    /events/log?after=N          the stored event log (with a state directory)
//! ```
//!
//! With a state directory ([`HostOptions::state`], docs/state.md) the world model, the
//! registry, the runs, the event log and the simulator's state survive a crash.
//!
//! Errors are JSON `{"error": {"code", "message"}}` with a fitting status.

#![deny(missing_docs)]

mod api;
mod error;
mod events;
mod gate;
mod persist;
mod runs;
mod signed;
mod watch;

pub use api::router;
pub use error::{ApiError, StartError};
pub use events::{Event, Events};
pub use gate::Gate;
pub use persist::load_world;
pub use runs::{ResumeError, RunRecord, RunState, Runs, Work};
pub use signed::SIGNATURE_HEADER;
pub use watch::watch;

use skillhost_registry::Registry;
use skillhost_runtime::{CompileCache, Context, ImportPolicy, Interface, Runtime};
use skillhost_state::StateDb;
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
    /// Keep the world model, registry, runs and event log here, and restore them from
    /// it at start-up.
    pub state: Option<Arc<StateDb>>,
    /// Start from the world model given to [`Host::new`] even if the state directory
    /// has one (`serve --load-world`).
    pub replace_world: bool,
    /// Accept only components signed by one of these keys (`serve --require-signed`).
    pub trusted: Option<skillhost_signing::TrustedKeys>,
}

impl Default for HostOptions {
    fn default() -> Self {
        HostOptions {
            cache: None,
            gate: None,
            max_upload: DEFAULT_MAX_UPLOAD,
            state: None,
            replace_world: false,
            trusted: None,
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
    /// The state directory, if any.
    pub state: Option<Arc<StateDb>>,
    /// The keys components must be signed with, if signatures are required.
    pub trusted: Option<skillhost_signing::TrustedKeys>,
    /// Held while the registry is written to the state directory.
    persisting: std::sync::Mutex<()>,
}

impl Host {
    /// A host for `ctx` (robot `profile` in scenario `world`) with the run worker
    /// started. Without a state directory the registry starts empty; with one, the
    /// world model, the robot's state, the registry and the runs are restored from it
    /// first (runs that were under way are marked interrupted), and what was restored
    /// is reported, one line each.
    pub fn new(
        rt: Arc<Runtime>,
        ctx: Context,
        profile: &str,
        world: &str,
        options: HostOptions,
    ) -> Result<(Arc<Host>, Vec<String>), StartError> {
        let registry = Arc::new(match &options.cache {
            Some(c) => Registry::with_cache(c.clone()),
            None => Registry::new(),
        });
        let identity = (profile.to_string(), world.to_string());
        let mut restored = Vec::new();
        let (events, stored_runs, imports) = match &options.state {
            Some(state) => {
                let imports = persist::restore(
                    state,
                    &rt,
                    &ctx,
                    &registry,
                    &identity,
                    &options,
                    &mut restored,
                )?;
                (Events::logged(state.clone()), state.runs()?, imports)
            }
            None => (Events::default(), Vec::new(), BTreeMap::new()),
        };
        let mut interrupted = Vec::new();
        let runs = Runs::start(
            rt.clone(),
            registry.clone(),
            ctx.clone(),
            events.clone(),
            options.state.clone(),
            stored_runs,
            &mut interrupted,
        );
        for id in interrupted {
            restored.push(format!(
                "run {id} was under way when the host stopped: interrupted (POST /runs/{id}/resume replans a goal run)"
            ));
        }
        let host = Arc::new(Host {
            rt,
            registry,
            ctx,
            events,
            runs,
            imports: RwLock::new(imports),
            max_upload: options.max_upload,
            gate: options.gate,
            identity,
            state: options.state,
            trusted: options.trusted,
            persisting: std::sync::Mutex::new(()),
        });
        if host.state.is_some() {
            host.events.send(Event::Started {
                restored: restored.clone(),
            });
        }
        Ok((host, restored))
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
