//! The HTTP handlers (see the crate docs for the routes).

use crate::Host;
use crate::audit::Subject;
use crate::auth::{Caller, Role};
use crate::error::ApiError;
use crate::runs::{QueueFull, ResumeError, Work};
use crate::{Activation, Check, Install};
use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, JsonRejection};
use axum::extract::{DefaultBodyLimit, Extension, Path, Query, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::IntoResponse;
use axum::response::sse::{KeepAlive, Sse};
use axum::routing::{delete, get, post, put};
use axum::{Json, Router};
use futures_util::StreamExt as _;
use serde::Deserialize;
use skillhost_runtime::Interface;
use skillhost_tasks::{Library, Task};
use skillhost_world::View;
use std::sync::Arc;
use tokio_stream::wrappers::BroadcastStream;

type Shared = State<Arc<Host>>;
type ApiResult<T> = Result<T, ApiError>;

/// The API's routes over `host`, with the access check and audit ([`crate::auth`]),
/// the submissions' rate limit, the body timeout and JSON for every error answer.
/// Serve it with [`crate::serve`] (which gives each request the client's address the
/// rate limit is keyed by).
pub fn router(host: Arc<Host>) -> Router {
    let limit = host.max_upload;
    let limiter = host.rate_limit.map(crate::throttle::limiter);
    // One limiter for every submission route: a client's uploads, tasks and goals
    // count together.
    let submit = |route: axum::routing::MethodRouter<Arc<Host>>| match &limiter {
        Some(l) => route.layer(l.clone()),
        None => route,
    };
    Router::new()
        .route("/health", get(health))
        .route("/skills", get(list_skills).merge(submit(post(upload))))
        .route("/skills/{name}", get(skill_detail))
        .route("/skills/{name}/activate", post(activate))
        .route("/skills/{name}/rollback", post(rollback))
        .route("/skills/{name}/imports", put(set_imports))
        .route("/skills/{name}/{version}", delete(unload))
        .route("/skills/{name}/{version}/conformance", post(conformance))
        .route("/fleet", get(fleet_view))
        .route("/tasks", submit(post(submit_task)))
        .route("/goals", submit(post(submit_goal)))
        .route("/runs", get(list_runs))
        .route("/runs/{id}", get(get_run))
        .route("/runs/{id}/cancel", post(cancel_run))
        .route("/runs/{id}/resume", post(resume_run))
        .route("/runs/{id}/traces", get(list_traces))
        .route("/runs/{id}/traces/{step}", get(get_trace))
        .route("/world", get(world))
        .route("/world/snapshot", get(world_snapshot))
        .route(
            "/world/corrections",
            post(crate::corrections::correct_world),
        )
        .route("/truth", get(truth))
        .route(
            "/teach",
            get(teach_view).post(teach_start).delete(teach_end),
        )
        .route("/teach/instructor", post(teach_direct))
        .route("/events", get(events))
        .route("/events/log", get(event_log))
        .route("/audit", get(audit_log))
        .merge(crate::console::router())
        .fallback(|| async { ApiError::not_found("not-found", "no such endpoint") })
        .layer(DefaultBodyLimit::max(limit))
        .layer(tower_http::timeout::RequestBodyTimeoutLayer::new(
            host.body_timeout,
        ))
        .layer(axum::middleware::from_fn_with_state(
            host.clone(),
            crate::auth::access,
        ))
        .layer(axum::middleware::map_response(crate::jsonerr::json_errors))
        .with_state(host)
}

/// 503 `queue-full`, with `Retry-After`.
fn queue_full(e: QueueFull) -> axum::response::Response {
    let mut r =
        ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "queue-full", e.to_string()).into_response();
    r.headers_mut()
        .insert(header::RETRY_AFTER, HeaderValue::from_static("5"));
    r
}

/// Whether `e` (or what caused it) is the body timeout's.
fn timed_out(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut cause = Some(e);
    while let Some(c) = cause {
        if c.is::<tower_http::timeout::TimeoutError>() {
            return true;
        }
        cause = c.source();
    }
    false
}

fn body(b: Result<Bytes, BytesRejection>) -> ApiResult<Bytes> {
    b.map_err(|e| {
        if timed_out(&e) {
            ApiError::new(
                StatusCode::REQUEST_TIMEOUT,
                "timeout",
                "the request body did not arrive within the body timeout (--body-timeout)",
            )
        } else if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, "too-large", e.body_text())
        } else {
            ApiError::malformed(e.body_text())
        }
    })
}

fn json<T>(j: Result<Json<T>, JsonRejection>) -> ApiResult<T> {
    j.map(|Json(v)| v)
        .map_err(|e| ApiError::malformed(e.body_text()))
}

fn version(s: &str) -> ApiResult<semver::Version> {
    semver::Version::parse(s).map_err(|e| ApiError::malformed(format!("version `{s}`: {e}")))
}

async fn health(State(h): Shared, caller: Option<Extension<Caller>>) -> impl IntoResponse {
    // Without a token, a host that requires them says only that it is up.
    if h.tokens.is_some() && caller.is_none() {
        return Json(serde_json::json!({ "status": "ok", "tokens": true }));
    }
    Json(serde_json::json!({
        "status": "ok",
        // Who asks, and what they may do (the console hides what they may not).
        "caller": caller.as_ref().map(|c| c.who.clone()),
        "role": caller.as_ref().map_or("admin", |c| c.role.name()),
        "tokens": h.tokens.is_some(),
        "robot": h.identity.0,
        "world": h.identity.1,
        "skills": h.registry.list().len(),
        "runs": h.runs.list().len(),
        "queued": h.runs.queued(),
        "generation": h.registry.generation(),
        "state": h.state.as_ref().map(|s| s.path().display().to_string()),
        "events-unlogged": h.events.unlogged(),
        "audit-unlogged": h.audit.unlogged(),
        "refused-unauthenticated": h.audit.refused_unauthenticated(),
        "require-signed": h.trusted.as_ref().map(|k| k.ids()),
        // The arm's reach seen from above, in the base frame (the console's map).
        "arm-reach": h.reach,
        // Whether the host is part of a fleet (`GET /fleet`, the console's Fleet view).
        "fleet": h.fleet.get().is_some(),
    }))
}

async fn list_skills(State(h): Shared) -> impl IntoResponse {
    Json(h.registry.list())
}

/// One skill: every loaded version with its descriptor (parameters, declarative
/// preconditions and effects, cost, required capabilities), its imports, WIT version,
/// size and digest.
async fn skill_detail(State(h): Shared, Path(name): Path<String>) -> ApiResult<impl IntoResponse> {
    let Some(info) = h.registry.list().into_iter().find(|s| s.name == name) else {
        return Err(ApiError::not_found(
            "unknown-skill",
            format!("no skill `{name}` is loaded"),
        ));
    };
    let versions: Vec<serde_json::Value> = info
        .versions
        .iter()
        .filter_map(|v| {
            let version = semver::Version::parse(&v.version).ok()?;
            let skill = h.registry.get(&name, &version)?;
            Some(serde_json::json!({
                "version": v.version,
                "active": v.active,
                "in_use": v.in_use,
                "descriptor": skill.descriptor().descriptor,
                "imports": skill.imports(),
                "wit": skill.wit_version(),
                "size": skill.size(),
                "digest": skill.digest(),
                // The last conformance result on this profile; null when the cases
                // never ran (or the host has no gate).
                "conformance": h.gate.as_ref().and_then(|g| g.result(&name, &v.version)),
            }))
        })
        .collect();
    Ok(Json(serde_json::json!({
        "name": info.name,
        "active": info.active,
        "versions": versions,
        // Whether `POST /skills/{name}/{version}/conformance` can run cases here.
        "gate": h.gate.as_ref().map(|g| g.cases()),
    })))
}

/// The fleet as this host sees it (the console's Fleet view).
async fn fleet_view(State(h): Shared) -> ApiResult<impl IntoResponse> {
    Ok(Json(crate::fleet::view(&h).await?))
}

/// Runs a version's conformance cases on this profile (off the async threads) without
/// activating it.
async fn conformance(
    State(h): Shared,
    Path((name, v)): Path<(String, String)>,
) -> ApiResult<impl IntoResponse> {
    let v = version(&v)?;
    let permit = h.conformance_runs.enter().await?;
    let host = h.clone();
    let checked = tokio::task::spawn_blocking(move || {
        let _running = permit;
        host.check_conformance(&name, &v)
    })
    .await
    .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", e.to_string()))??;
    Ok(Json(checked))
}

/// On-demand conformance runs at once: each runs a simulated robot per case on a thread
/// of its own.
pub const CONFORMANCE_RUNS: usize = 1;
/// Conformance runs that may wait for one (without a thread); more are refused with 429.
pub const CONFORMANCE_WAITING: usize = 4;

/// Task checks (`POST /tasks`, with or without `?check=true`) at once, each on a thread
/// of its own, off the async workers.
pub const TASK_CHECKS: usize = 2;
/// Task checks that may wait for one; more are refused with 429.
pub const TASK_CHECKS_WAITING: usize = 8;

/// Blocking work of one kind behind a few slots: some run (each on a blocking thread),
/// a few wait their turn without a thread, the rest are refused with 429 `busy`.
pub(crate) struct WorkQueue {
    running: Arc<tokio::sync::Semaphore>,
    waiting: std::sync::atomic::AtomicUsize,
    max_waiting: usize,
    /// What the work is, for the refusal: "conformance runs".
    what: &'static str,
}

impl WorkQueue {
    /// `running` at once, `max_waiting` more waiting.
    pub(crate) fn new(running: usize, max_waiting: usize, what: &'static str) -> WorkQueue {
        WorkQueue {
            running: Arc::new(tokio::sync::Semaphore::new(running)),
            waiting: Default::default(),
            max_waiting,
            what,
        }
    }

    /// Waits for a turn; 429 `busy` when `max_waiting` already wait.
    async fn enter(&self) -> Result<tokio::sync::OwnedSemaphorePermit, ApiError> {
        use std::sync::atomic::Ordering::SeqCst;
        /// Counts one waiter while it lives: a client that hangs up while waiting
        /// drops the request's future, and with it its place in the queue.
        struct Waiting<'a>(&'a std::sync::atomic::AtomicUsize);
        impl Drop for Waiting<'_> {
            fn drop(&mut self) {
                self.0.fetch_sub(1, SeqCst);
            }
        }
        let queued = self.waiting.fetch_add(1, SeqCst);
        let _waiting = Waiting(&self.waiting);
        if queued >= self.max_waiting {
            return Err(ApiError::new(
                StatusCode::TOO_MANY_REQUESTS,
                "busy",
                format!(
                    "{} {} are waiting their turn: try again when they are done",
                    self.max_waiting, self.what
                ),
            ));
        }
        let permit = self.running.clone().acquire_owned().await;
        permit.map_err(|e| ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "busy", e.to_string()))
    }
}

#[derive(Deserialize, Default)]
#[serde(rename_all = "kebab-case", default)]
struct UploadQuery {
    activate: bool,
    allow_downgrade: bool,
}

async fn upload(
    State(h): Shared,
    Query(q): Query<UploadQuery>,
    caller: Option<Extension<Caller>>,
    peer: Option<Extension<axum::extract::ConnectInfo<std::net::SocketAddr>>>,
    headers: axum::http::HeaderMap,
    b: Result<Bytes, BytesRejection>,
) -> ApiResult<impl IntoResponse> {
    // A named token is one client wherever it calls from; anonymous callers are told
    // apart by address.
    let client = match (&caller, &peer) {
        (Some(Extension(c)), _) if c.who != crate::auth::ANONYMOUS => format!("token {}", c.who),
        (_, Some(Extension(axum::extract::ConnectInfo(a)))) => a.ip().to_string(),
        _ => "an unknown address".to_string(),
    };
    // The access check saw only the raw query (`allow-downgrade=%74rue` passes it): the
    // decoded one decides.
    let role = caller.map_or(Role::ReadOnly, |Extension(c)| c.role);
    if q.allow_downgrade && role < Role::Admin {
        return Err(ApiError::new(
            StatusCode::FORBIDDEN,
            "forbidden",
            "allow-downgrade needs the admin role",
        ));
    }
    let bytes = body(b)?;
    // Before anything else looks at the bytes.
    let signature = match h.trusted {
        Some(_) => crate::signed::from_headers(&headers)?,
        None => None,
    };
    // One upload per client in the runtime at a time (uploads::UploadTurns).
    let turn = h.upload_turns.enter(&client).await?;
    let host = h.clone();
    // Compiling and the gate's cases take a while: off the async threads.
    let installed = tokio::task::spawn_blocking(move || {
        let _turn = turn;
        host.install(
            &bytes,
            Install {
                signature: signature.as_deref(),
                activation: if q.activate {
                    Activation::Now(Check::Gate)
                } else {
                    Activation::IfFirst
                },
                allow_downgrade: q.allow_downgrade,
                ..Install::default()
            },
        )
    })
    .await
    .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", e.to_string()))??;
    let subject = Subject(format!(
        "{} {}",
        installed.loaded.skill, installed.loaded.version
    ));
    Ok((StatusCode::CREATED, Extension(subject), Json(installed)))
}

#[derive(Deserialize)]
struct VersionBody {
    version: String,
}

/// Activates `name` `v` if the conformance gate (if any) passes it (the cases run off
/// the async threads).
async fn gated_activate(h: &Arc<Host>, name: &str, v: &semver::Version) -> ApiResult<crate::Gated> {
    let (host, name, v) = (h.clone(), name.to_string(), v.clone());
    tokio::task::spawn_blocking(move || host.activate(&name, &v, Check::Gate))
        .await
        .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", e.to_string()))?
}

async fn activate(
    State(h): Shared,
    Path(name): Path<String>,
    caller: Option<Extension<Caller>>,
    j: Result<Json<VersionBody>, JsonRejection>,
) -> ApiResult<impl IntoResponse> {
    let v = version(&json(j)?.version)?;
    // Activating a version older than the active one is a downgrade: admin only.
    // The active version is read here, before the activation: a concurrent activation
    // or rollback in between (by a caller allowed to do it) can make the version
    // checked against stale. Closing that would need the check inside the registry's
    // switch, under its lock; the window is small and needs a second authorized caller.
    let role = caller.map_or(Role::ReadOnly, |Extension(c)| c.role);
    let active = h
        .registry
        .list()
        .into_iter()
        .find(|s| s.name == name)
        .and_then(|s| s.active)
        .and_then(|a| semver::Version::parse(&a).ok());
    if role < Role::Admin
        && let Some(active) = active.filter(|a| v < *a)
    {
        return Err(ApiError::new(
            StatusCode::FORBIDDEN,
            "forbidden",
            format!(
                "activating {name} {v}, older than the active {active}, is a downgrade: it needs the admin role"
            ),
        ));
    }
    let subject = Subject(format!("{name} {v}"));
    Ok((
        Extension(subject),
        Json(gated_activate(&h, &name, &v).await?),
    ))
}

/// Rollback is an operator action on purpose, though it usually returns to an older
/// version: it is the emergency brake after a bad activation, and goes back only to the
/// version that was active before (docs/service.md).
async fn rollback(State(h): Shared, Path(name): Path<String>) -> ApiResult<impl IntoResponse> {
    Ok(Json(h.rollback(&name)?))
}

async fn unload(
    State(h): Shared,
    Path((name, v)): Path<(String, String)>,
) -> ApiResult<impl IntoResponse> {
    h.unload(&name, &version(&v)?)?;
    Ok(StatusCode::NO_CONTENT)
}

#[derive(Deserialize)]
struct ImportsBody {
    allow: Vec<String>,
}

async fn set_imports(
    State(h): Shared,
    Path(name): Path<String>,
    j: Result<Json<ImportsBody>, JsonRejection>,
) -> ApiResult<impl IntoResponse> {
    let mut allowed = Vec::new();
    for i in json(j)?.allow {
        let names: Vec<&str> = Interface::ALL.iter().map(|i| i.name()).collect();
        allowed.push(Interface::from_name(&i).ok_or_else(|| {
            ApiError::malformed(format!("no interface `{i}` (known: {})", names.join(", ")))
        })?);
    }
    let allow: Vec<String> = allowed.iter().map(|i| i.name().to_string()).collect();
    h.set_imports(&name, allowed)?;
    Ok(Json(serde_json::json!({ "skill": name, "allow": allow })))
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct TaskQuery {
    /// Only check the task (against the active skills and the world model); do not
    /// run it.
    check: bool,
}

async fn submit_task(
    State(h): Shared,
    Query(q): Query<TaskQuery>,
    b: Result<Bytes, BytesRejection>,
) -> ApiResult<axum::response::Response> {
    let bytes = body(b)?;
    // Parsed and checked off the async workers, a few at a time: a big file takes a
    // while even in linear time.
    let permit = h.task_checks.enter().await?;
    let host = h.clone();
    let task = tokio::task::spawn_blocking(move || {
        let _checking = permit;
        checked_task(&host, &bytes)
    })
    .await
    .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", e.to_string()))??;
    if !q.check {
        not_teaching(&h)?;
    }
    if q.check {
        return Ok(Json(serde_json::json!({
            "ok": true,
            "name": task.name,
            "steps": task.steps.len(),
        }))
        .into_response());
    }
    match h
        .runs
        .submit("task", task.name.clone(), Work::Task(task), &h.events)
    {
        Ok(id) => Ok(accepted(id).into_response()),
        Err(e) => Ok(queue_full(e).into_response()),
    }
}

/// A task file read and checked against the skills active now and the world model,
/// before it queues. Blocking.
fn checked_task(h: &Host, bytes: &[u8]) -> Result<Task, ApiError> {
    let text =
        std::str::from_utf8(bytes).map_err(|_| ApiError::malformed("a task file is UTF-8 text"))?;
    let task = Task::parse(text, std::path::Path::new("task.toml"))
        .map_err(|e| ApiError::malformed(e.to_string()))?;
    let library: Library = h.registry.pin_all().0.into_iter().collect();
    let world = h.ctx.world.read();
    task.check(&library, &*world).map_err(|e| {
        ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-task",
            e.to_string(),
        )
    })?;
    drop(world);
    Ok(task)
}

#[derive(Deserialize)]
struct GoalBody {
    goal: String,
}

async fn submit_goal(
    State(h): Shared,
    j: Result<Json<GoalBody>, JsonRejection>,
) -> ApiResult<impl IntoResponse> {
    let goal = json(j)?.goal;
    skillhost_domain_check(&goal)?;
    not_teaching(&h)?;
    match h
        .runs
        .submit("goal", goal.clone(), Work::Goal(goal), &h.events)
    {
        Ok(id) => Ok(accepted(id)),
        Err(e) => Ok(queue_full(e)),
    }
}

/// 202 `{"id"}`.
fn accepted(id: u64) -> axum::response::Response {
    (
        StatusCode::ACCEPTED,
        Extension(Subject(format!("run {id}"))),
        Json(serde_json::json!({ "id": id })),
    )
        .into_response()
}

/// A goal must at least parse before it queues (the rest is checked when it runs).
fn skillhost_domain_check(goal: &str) -> ApiResult<()> {
    skillhost_domain::parse_condition(goal)
        .map(|_| ())
        .map_err(|e| ApiError::malformed(format!("goal: {e}")))
}

async fn list_runs(State(h): Shared) -> impl IntoResponse {
    Json(h.runs.list())
}

fn run_id(s: &str) -> ApiResult<u64> {
    s.parse()
        .map_err(|_| ApiError::malformed(format!("run id `{s}` is not a number")))
}

async fn get_run(State(h): Shared, Path(id): Path<String>) -> ApiResult<impl IntoResponse> {
    let id = run_id(&id)?;
    h.runs
        .get(id)
        .map(Json)
        .ok_or_else(|| ApiError::not_found("unknown-run", format!("no run {id}")))
}

/// The kept traces of a run's failed executions: step, skill, version, outcome, size.
async fn list_traces(State(h): Shared, Path(id): Path<String>) -> ApiResult<impl IntoResponse> {
    let id = run_id(&id)?;
    if h.runs.get(id).is_none() {
        return Err(ApiError::not_found("unknown-run", format!("no run {id}")));
    }
    let list: Vec<serde_json::Value> = h
        .runs
        .traces(id)
        .iter()
        .map(|t| t.summary.clone())
        .collect();
    Ok(Json(list))
}

/// One failed execution's trace, for `skillhost replay`.
async fn get_trace(
    State(h): Shared,
    Path((id, step)): Path<(String, String)>,
) -> ApiResult<impl IntoResponse> {
    let id = run_id(&id)?;
    let step: usize = step
        .parse()
        .map_err(|_| ApiError::malformed(format!("step `{step}` is not a number")))?;
    h.runs
        .traces(id)
        .into_iter()
        .find(|t| t.step == step)
        .map(|t| {
            (
                [(axum::http::header::CONTENT_TYPE, "application/json")],
                t.json.to_string(),
            )
        })
        .ok_or_else(|| {
            ApiError::not_found(
                "unknown-trace",
                format!(
                    "no trace of step {step} of run {id}: a host keeps the traces of the last {} failed executions",
                    crate::runs::KEPT_TRACES
                ),
            )
        })
}

async fn cancel_run(State(h): Shared, Path(id): Path<String>) -> ApiResult<impl IntoResponse> {
    let id = run_id(&id)?;
    h.runs
        .cancel(id)
        .map(Json)
        .ok_or_else(|| ApiError::not_found("unknown-run", format!("no run {id}")))
}

async fn resume_run(State(h): Shared, Path(id): Path<String>) -> ApiResult<impl IntoResponse> {
    let id = run_id(&id)?;
    match h.runs.resume(id, &h.events) {
        Ok(new) => Ok((
            StatusCode::ACCEPTED,
            Extension(Subject(format!("run {new} (resumes run {id})"))),
            Json(serde_json::json!({ "id": new, "resumes": id })),
        )
            .into_response()),
        Err(e @ ResumeError::Unknown(_)) => Err(ApiError::not_found("unknown-run", e.to_string())),
        Err(ResumeError::QueueFull(e)) => Ok(queue_full(e)),
        Err(e @ ResumeError::AlreadyResumed { .. }) => Err(ApiError::new(
            StatusCode::CONFLICT,
            "already-resumed",
            e.to_string(),
        )),
        Err(e) => Err(ApiError::new(
            StatusCode::CONFLICT,
            "not-resumable",
            e.to_string(),
        )),
    }
}

async fn world_snapshot(State(h): Shared) -> impl IntoResponse {
    Json(h.world_snapshot())
}

#[derive(Deserialize)]
#[serde(default)]
struct LogQuery {
    after: u64,
    limit: usize,
}

impl Default for LogQuery {
    fn default() -> Self {
        LogQuery {
            after: 0,
            limit: 1000,
        }
    }
}

async fn event_log(State(h): Shared, Query(q): Query<LogQuery>) -> ApiResult<impl IntoResponse> {
    let Some(state) = &h.state else {
        return Err(ApiError::not_found(
            "no-state",
            "this host keeps no event log (start it with --state DIR)",
        ));
    };
    let events = state
        .events(q.after.min(i64::MAX as u64), q.limit.min(10_000))
        .map_err(|e| {
            ApiError::new(
                StatusCode::INTERNAL_SERVER_ERROR,
                "state-failed",
                e.to_string(),
            )
        })?;
    let events: Vec<serde_json::Value> = events
        .into_iter()
        .map(|(seq, body)| {
            let event: serde_json::Value = serde_json::from_str(&body).unwrap_or_default();
            serde_json::json!({ "seq": seq, "event": event })
        })
        .collect();
    Ok(Json(events))
}

async fn audit_log(State(h): Shared, Query(q): Query<LogQuery>) -> ApiResult<impl IntoResponse> {
    // It reads the database (and waits for its writer): off the async threads.
    let host = h.clone();
    tokio::task::spawn_blocking(move || host.audit.list(q.after, q.limit.min(10_000)))
        .await
        .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", e.to_string()))?
        .map(Json)
        .map_err(|e| {
            ApiError::new(
                StatusCode::INTERNAL_SERVER_ERROR,
                "state-failed",
                e.to_string(),
            )
        })
}

async fn world(State(h): Shared) -> impl IntoResponse {
    let world = h.ctx.world.read();
    let entities: Vec<_> = world.entities().into_iter().cloned().collect();
    Json(serde_json::json!({
        "revision": world.revision(),
        "entities": entities,
        "relations": world.relations(None, None, None),
    }))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TeachBody {
    task: String,
    at: Option<[f64; 2]>,
}

async fn teach_start(
    State(h): Shared,
    j: Result<Json<TeachBody>, JsonRejection>,
) -> ApiResult<impl IntoResponse> {
    let b = json(j)?;
    Ok((
        StatusCode::CREATED,
        Json(crate::teach::start(&h, &b.task, b.at)?),
    ))
}

async fn teach_view(State(h): Shared) -> ApiResult<impl IntoResponse> {
    Ok(Json(crate::teach::view(&h)?))
}

async fn teach_direct(
    State(h): Shared,
    j: Result<Json<crate::teach::Direction>, JsonRejection>,
) -> ApiResult<impl IntoResponse> {
    Ok(Json(crate::teach::direct(&h, json(j)?)?))
}

async fn teach_end(State(h): Shared) -> ApiResult<impl IntoResponse> {
    crate::teach::end(&h)?;
    Ok(StatusCode::NO_CONTENT)
}

/// 409 `teaching` while a teaching by gestures has the robot.
fn not_teaching(h: &Host) -> ApiResult<()> {
    if crate::teach::active(h) {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "teaching",
            "a teaching by gestures has the robot: DELETE /teach ends it",
        ));
    }
    Ok(())
}

/// The simulator's ground truth (what a real robot cannot say): 404 for a robot that
/// keeps none.
async fn truth(State(h): Shared) -> ApiResult<impl IntoResponse> {
    let state = h.ctx.robot.lock().save_state();
    let Some(text) = state else {
        return Err(ApiError::not_found(
            "no-truth",
            "this robot is not simulated: there is no ground truth to show",
        ));
    };
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "bad-truth",
            e.to_string(),
        )
    })?;
    Ok(Json(value))
}

/// Event streams open at once, in all: well below the connection cap (512), so that
/// health checks and admin requests always find a connection slot.
pub const MAX_EVENT_STREAMS: usize = 128;
/// Event streams one token (or the anonymous loopback caller) may hold open.
pub const MAX_EVENT_STREAMS_PER_CALLER: usize = 16;

/// The open event streams: how many in all and per caller.
#[derive(Default)]
pub(crate) struct EventStreams(
    parking_lot::Mutex<(usize, std::collections::BTreeMap<String, usize>)>,
);

/// One open event stream, counted until it is dropped (the client went away).
struct StreamSlot {
    all: Arc<EventStreams>,
    who: String,
}

impl Drop for StreamSlot {
    fn drop(&mut self) {
        let mut open = self.all.0.lock();
        open.0 -= 1;
        if let Some(n) = open.1.get_mut(&self.who) {
            *n -= 1;
            if *n == 0 {
                open.1.remove(&self.who);
            }
        }
    }
}

impl EventStreams {
    /// A slot for one more stream of `who`; 429 at either cap.
    fn open(self: &Arc<Self>, who: &str) -> Result<StreamSlot, ApiError> {
        let mut open = self.0.lock();
        let mine = open.1.get(who).copied().unwrap_or(0);
        let refuse =
            |why: String| ApiError::new(StatusCode::TOO_MANY_REQUESTS, "too-many-streams", why);
        if mine >= MAX_EVENT_STREAMS_PER_CALLER {
            return Err(refuse(format!(
                "`{who}` has {mine} event streams open, the most one caller may: close one first"
            )));
        }
        if open.0 >= MAX_EVENT_STREAMS {
            return Err(refuse(format!(
                "{} event streams are open, the most this host serves: try again later",
                open.0
            )));
        }
        open.0 += 1;
        *open.1.entry(who.to_string()).or_default() += 1;
        Ok(StreamSlot {
            all: self.clone(),
            who: who.to_string(),
        })
    }
}

async fn events(
    State(h): Shared,
    caller: Option<Extension<Caller>>,
) -> ApiResult<impl IntoResponse> {
    let who = caller.map_or_else(|| crate::auth::ANONYMOUS.to_string(), |Extension(c)| c.who);
    let slot = h.event_streams.open(&who)?;
    let stream = BroadcastStream::new(h.events.subscribe()).filter_map(move |e| {
        // The slot lives as long as the stream: dropped when the client goes away.
        let _open = &slot;
        async move {
            let e = e.ok()?;
            let data = serde_json::to_string(&e).ok()?;
            Some(Ok::<_, std::convert::Infallible>(
                axum::response::sse::Event::default().data(data),
            ))
        }
    });
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}
