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
//! POST   /world/corrections           {"changes": [...], "reason": "..."}, one transaction
//! GET    /events                      Server-Sent Events, one JSON event each
//! GET    /events/log?after=N          the stored event log (with a state directory)
//! GET    /audit?after=N               the audit log (admin)
//! ```
//!
//! With [`HostOptions::tokens`] every request but `GET /health` needs a bearer token
//! whose role allows it ([`auth`]); [`serve`] is the accept loop (timeouts, connection
//! cap, TLS); submissions are rate-limited per client ([`RateLimit`]) and the queue is
//! bounded ([`RunLimits`]).
//!
//! With a state directory ([`HostOptions::state`], docs/state.md) the world model, the
//! registry, the runs, the event log and the simulator's state survive a crash.
//!
//! Errors are JSON `{"error": {"code", "message"}}` with a fitting status — every
//! error, also those axum and hyper answer themselves (405, 414, 431: [`jsonerr`]).

#![deny(missing_docs)]

mod acts;
mod api;
pub mod audit;
pub mod auth;
mod console;
mod corrections;
mod error;
mod events;
mod fleet;
mod gate;
pub mod jsonerr;
mod persist;
mod runs;
mod server;
mod signed;
pub mod teach;
mod throttle;
mod uploads;
mod watch;

pub use acts::{Activation, Check, Install, Installed};
pub use api::router;
pub use audit::{Audit, AuditOptions, AuditRecord};
pub use auth::{Caller, Role, TokenFileError, Tokens};
pub use error::{ApiError, StartError};
pub use events::{Event, EventRetention, Events};
pub use fleet::FleetViewer;
pub use gate::{Checked, Gate, Gated};
pub use persist::load_world;
pub use runs::{
    MAX_REPORT_NOTE, QueueFull, ResumeError, RunLimits, RunRecord, RunState, RunStore, Runs, Work,
    bounded_report,
};
pub use server::{ServeOptions, serve};
pub use throttle::RateLimit;

/// The limits' defaults, for `--help`.
pub mod defaults {
    pub use crate::audit::DEFAULT_AUDIT_KEEP;
    pub use crate::events::{DEFAULT_EVENT_MAX_AGE, DEFAULT_KEEP_EVENTS};
    pub use crate::runs::{DEFAULT_KEEP_RUNS, DEFAULT_MAX_QUEUED, DEFAULT_MAX_REPORT};
    pub use crate::server::{
        DEFAULT_HEADER_TIMEOUT, DEFAULT_MAX_CONNECTIONS, DEFAULT_MAX_CONNECTIONS_PER_CLIENT,
    };
    pub use crate::throttle::{DEFAULT_SUBMIT_BURST, DEFAULT_SUBMIT_RATE};
    /// Time a request body may take to arrive [s].
    pub const DEFAULT_BODY_TIMEOUT: u64 = 60;
}
pub use signed::SIGNATURE_HEADER;
pub use watch::watch;

use parking_lot::RwLock;
use skillhost_registry::Registry;
use skillhost_runtime::{CompileCache, Context, ImportPolicy, Interface, Runtime};
use skillhost_state::StateDb;
use std::collections::BTreeMap;
use std::sync::Arc;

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
    /// Require bearer tokens with these roles (`serve --token-file`); without, every
    /// caller is `anonymous-loopback` with the admin role.
    pub tokens: Option<Tokens>,
    /// The per-client rate limit on submissions; `None` (the default here; `serve`
    /// sets one) for none.
    pub rate_limit: Option<RateLimit>,
    /// Runs kept and queued, report size.
    pub runs: RunLimits,
    /// The stored event log's bounds.
    pub events: EventRetention,
    /// The audit log's bound.
    pub audit: AuditOptions,
    /// Time a request body may take to arrive.
    pub body_timeout: std::time::Duration,
    /// How a teaching by gestures (`POST /teach`) gets its rig — the skeleton tracker
    /// and velocity-controlled base of the context's robot; `None`: no teaching.
    pub teaching_rig: Option<RigFactory>,
}

/// Makes the rig of one teaching, with the instructor at the given floor position if
/// the rig can place them (a simulated one; default: in front of the robot).
pub type RigFactory = Arc<
    dyn Fn(Option<[skillhost_robot::Real; 2]>) -> Box<dyn skillhost_robot::rig::Rig> + Send + Sync,
>;

impl Default for HostOptions {
    fn default() -> Self {
        HostOptions {
            cache: None,
            gate: None,
            max_upload: DEFAULT_MAX_UPLOAD,
            state: None,
            replace_world: false,
            trusted: None,
            tokens: None,
            rate_limit: None,
            runs: RunLimits::default(),
            events: EventRetention::default(),
            audit: AuditOptions::default(),
            body_timeout: std::time::Duration::from_secs(defaults::DEFAULT_BODY_TIMEOUT),
            teaching_rig: None,
        }
    }
}

/// Everything the API serves.
pub struct Host {
    /// The wasmtime runtime.
    rt: Arc<Runtime>,
    /// The skills.
    registry: Arc<Registry>,
    /// The robot and the world model.
    ctx: Context,
    /// The live event stream.
    events: Events,
    /// Task and goal runs.
    runs: Arc<Runs>,
    /// Interfaces each skill may import (by name); others get [`ImportPolicy::default`].
    imports: RwLock<BTreeMap<String, Vec<Interface>>>,
    /// Largest upload [bytes].
    max_upload: usize,
    /// The conformance gate on activations, if any.
    gate: Option<Gate>,
    /// What `/health` says this host is: (robot profile, world).
    identity: (String, String),
    /// The arm's reach, as the robot said at start-up (`/health`: a run may hold the
    /// robot for a while, `/health` answers without waiting for it).
    reach: Option<skillhost_robot::ArmReach>,
    /// The robot's capabilities by name, as it said at start-up (a heartbeat never
    /// waits for the robot).
    capabilities: Vec<String>,
    /// The state directory, if any.
    state: Option<Arc<StateDb>>,
    /// The keys components must be signed with, if signatures are required.
    trusted: Option<skillhost_signing::TrustedKeys>,
    /// The bearer tokens, if the host requires them.
    tokens: Option<Tokens>,
    /// The audit log.
    audit: Audit,
    /// The per-client rate limit on submissions, if any.
    rate_limit: Option<RateLimit>,
    /// Time a request body may take to arrive.
    body_timeout: std::time::Duration,
    /// Held while the registry is written to the state directory.
    persisting: parking_lot::Mutex<()>,
    /// Where teachings get their rig ([`HostOptions::teaching_rig`]).
    teaching_rig: Option<RigFactory>,
    /// On-demand conformance runs: one at a time, a few waiting, the rest refused.
    conformance_runs: api::WorkQueue,
    /// Task checks: a few at a time, off the async workers.
    task_checks: api::WorkQueue,
    /// Uploads: one per client in the runtime at a time.
    upload_turns: uploads::UploadTurns,
    /// The open `GET /events` streams, capped in all and per caller.
    event_streams: Arc<api::EventStreams>,
    /// The teaching by gestures under way or last ended.
    teaching: parking_lot::Mutex<Option<Arc<teach::TeachRun>>>,
    /// How `GET /fleet` reads the fleet, set once when the host joins one.
    fleet: std::sync::OnceLock<FleetViewer>,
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
        let (reach, capabilities) = {
            let robot = ctx.robot.lock();
            let info = robot.info();
            let names = info.capabilities.iter().map(|c| c.name().to_string());
            (info.reach, names.collect())
        };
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
                (
                    Events::logged(state.clone(), options.events),
                    state.runs()?,
                    imports,
                )
            }
            None => (Events::default(), Vec::new(), BTreeMap::new()),
        };
        let mut interrupted = Vec::new();
        let runs = Runs::start(
            rt.clone(),
            registry.clone(),
            ctx.clone(),
            events.clone(),
            runs::RunStore {
                state: options.state.clone(),
                stored: stored_runs,
                limits: options.runs,
            },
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
            reach,
            capabilities,
            audit: Audit::new(options.state.clone(), options.audit),
            state: options.state,
            trusted: options.trusted,
            tokens: options.tokens,
            rate_limit: options.rate_limit,
            body_timeout: options.body_timeout,
            persisting: parking_lot::Mutex::new(()),
            teaching_rig: options.teaching_rig,
            conformance_runs: api::WorkQueue::new(
                api::CONFORMANCE_RUNS,
                api::CONFORMANCE_WAITING,
                "conformance runs",
            ),
            event_streams: Default::default(),
            task_checks: api::WorkQueue::new(
                api::TASK_CHECKS,
                api::TASK_CHECKS_WAITING,
                "task checks",
            ),
            upload_turns: Default::default(),
            teaching: parking_lot::Mutex::new(None),
            fleet: std::sync::OnceLock::new(),
        });
        if host.state.is_some() {
            host.events.send(Event::Started {
                restored: restored.clone(),
            });
        }
        Ok((host, restored))
    }

    /// The live event stream.
    pub fn events(&self) -> &Events {
        &self.events
    }

    /// Task and goal runs.
    pub fn runs(&self) -> &Arc<Runs> {
        &self.runs
    }

    /// The robot profile's name.
    pub fn profile(&self) -> &str {
        &self.identity.0
    }

    /// The scenario's (world's) name.
    pub fn world_name(&self) -> &str {
        &self.identity.1
    }

    /// The robot's capabilities by name, as it said at start-up.
    pub fn capabilities(&self) -> &[String] {
        &self.capabilities
    }

    /// Every skill with its active version, if it has one.
    pub fn active_versions(&self) -> BTreeMap<String, Option<String>> {
        self.registry
            .list()
            .into_iter()
            .map(|s| (s.name, s.active))
            .collect()
    }

    /// Whether `skill` `version` is loaded.
    pub fn has_version(&self, skill: &str, version: &semver::Version) -> bool {
        self.registry.has(skill, version)
    }

    /// The active version of every skill, pinned (as a run pins them).
    pub fn active_skills(&self) -> Vec<Arc<skillhost_runtime::Skill>> {
        self.registry.pin_all().0
    }

    /// A read of the world model.
    pub fn world(&self) -> parking_lot::RwLockReadGuard<'_, skillhost_world::WorldModel> {
        self.ctx.world.read()
    }

    /// Says how `GET /fleet` reads the fleet this host joined (once; later calls
    /// change nothing).
    pub fn join_fleet(&self, viewer: FleetViewer) {
        let _ = self.fleet.set(viewer);
    }

    /// The import policy for uploads of `skill`.
    pub fn policy_for(&self, skill: &str) -> ImportPolicy {
        match self.imports.read().get(skill) {
            Some(allowed) => ImportPolicy::allow(allowed.iter().copied()),
            None => ImportPolicy::default(),
        }
    }
}
