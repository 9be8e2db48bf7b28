//! Connecting to the fleet's NATS servers and opening (creating on first use) its
//! buckets and streams.

use crate::FleetError;
use async_nats::jetstream::{self, kv, object_store, stream};
use std::path::PathBuf;
use std::time::Duration;

/// The key-value bucket of live host status; an entry expires [`HOST_TTL`] after its
/// host's last heartbeat.
pub const HOSTS: &str = "skillhost_hosts";
/// Every host that ever joined (no expiry): a member without a live status is lost.
pub const MEMBERS: &str = "skillhost_members";
/// Desired versions: `HOST.SKILL` for one host, `rule.SKILL.SELECTOR` for hosts that
/// join later.
pub const DESIRED: &str = "skillhost_desired";
/// Published components' summaries, `SKILL.VERSION`.
pub const CATALOG: &str = "skillhost_catalog";
/// Rollout records, by rollout id.
pub const ROLLOUTS: &str = "skillhost_rollouts";
/// Components' bytes, named by their SHA-256.
pub const COMPONENTS: &str = "skillhost_components";
/// The stream of every host's events, subjects `skillhost.events.HOST`.
pub const EVENTS: &str = "SKILLHOST_EVENTS";
/// Goal records, by goal id.
pub const GOALS: &str = "skillhost_goals";
/// The work queue of goals (subject [`GOALS_SUBJECT`], one message per goal id).
pub const GOALS_STREAM: &str = "SKILLHOST_GOALS";
/// The subject goals are queued on.
pub const GOALS_SUBJECT: &str = "skillhost.goals";
/// The durable consumer every host takes goals through.
pub const GOAL_TAKERS: &str = "goal-takers";
/// How long a host's status outlives its last heartbeat.
pub const HOST_TTL: Duration = Duration::from_secs(5);
/// How often a host reports its status.
pub const HEARTBEAT: Duration = Duration::from_secs(1);

/// The subject a host's events are published on.
pub fn events_subject(host: &str) -> String {
    format!("skillhost.events.{host}")
}

/// How to reach the fleet.
#[derive(Debug, Clone)]
pub struct FleetOptions {
    /// NATS server URL(s), comma-separated (`nats://127.0.0.1:4222`); a user and
    /// password may be given in the URL (`nats://user:pass@host:port`).
    pub url: String,
    /// A credentials file: a NATS `.creds` file (JWT and nkey seed), or one line
    /// `USER:PASSWORD`.
    pub creds: Option<PathBuf>,
    /// The connection's name, as the server's monitoring shows it.
    pub name: String,
    /// Replicas of each bucket and stream this connection creates (a 3-node cluster:
    /// 3). Buckets that exist keep theirs.
    pub replicas: usize,
    /// Keep trying to connect in the background instead of failing when no server
    /// answers (a host starts with its robot whether NATS is up or not).
    pub retry: bool,
}

impl FleetOptions {
    /// Options for `url` with one replica, failing fast.
    pub fn new(url: impl Into<String>, name: impl Into<String>) -> FleetOptions {
        FleetOptions {
            url: url.into(),
            creds: None,
            name: name.into(),
            replicas: 1,
            retry: false,
        }
    }

    /// The URL without any password in it, for messages.
    pub fn shown_url(&self) -> String {
        self.url
            .split(',')
            .map(|u| match (u.find("://"), u.rfind('@')) {
                (Some(s), Some(at)) if at > s => format!("{}{}", &u[..s + 3], &u[at + 1..]),
                _ => u.to_string(),
            })
            .collect::<Vec<_>>()
            .join(",")
    }
}

/// A connection to the fleet and its buckets.
#[derive(Clone)]
pub struct Fleet {
    /// The NATS connection.
    pub client: async_nats::Client,
    /// Its JetStream context.
    pub js: jetstream::Context,
    /// [`HOSTS`].
    pub hosts: kv::Store,
    /// [`MEMBERS`].
    pub members: kv::Store,
    /// [`DESIRED`].
    pub desired: kv::Store,
    /// [`CATALOG`].
    pub catalog: kv::Store,
    /// [`ROLLOUTS`].
    pub rollouts: kv::Store,
    /// [`COMPONENTS`].
    pub components: object_store::ObjectStore,
    /// [`GOALS`].
    pub goals: kv::Store,
    /// The stream under [`COMPONENTS`], for reading objects by direct gets.
    pub(crate) components_stream: stream::Stream,
    /// The stream under [`HOSTS`], for reads its leader answers.
    hosts_stream: stream::Stream,
    /// The last permission violation the server reported on this connection.
    violations: std::sync::Arc<parking_lot::Mutex<Option<String>>>,
}

impl Fleet {
    /// Connects and opens the fleet's buckets, creating those that do not exist.
    /// A server that refuses a request for these credentials answers nothing to it
    /// (the request times out) and reports a permission violation on the side: the
    /// error then says so.
    pub async fn connect(opts: &FleetOptions) -> Result<Fleet, FleetError> {
        let violations = std::sync::Arc::new(parking_lot::Mutex::new(None));
        let client = connect_client(opts, violations.clone()).await?;
        let fleet = Fleet::open(client, opts.replicas, violations.clone()).await;
        fleet.map_err(|e| explain(e, &violations))
    }

    /// The last permission violation the server reported, if any (taken: a second
    /// call says `None` until there is another).
    pub fn violation(&self) -> Option<String> {
        self.violations.lock().take()
    }

    /// `e`, as a [`FleetError::Forbidden`] when the server reported a permission
    /// violation meanwhile.
    pub fn explain(&self, e: FleetError) -> FleetError {
        explain(e, &self.violations)
    }

    /// Host `id`'s live status, read through the stream's leader: a key-value get may
    /// be answered by a replica that lags behind, which after a node failure can show
    /// an old status for long.
    pub async fn host_status(
        &self,
        id: &str,
    ) -> Result<Option<crate::status::HostStatus>, FleetError> {
        use async_nats::jetstream::stream::LastRawMessageErrorKind;
        match self
            .hosts_stream
            .get_last_raw_message_by_subject(&format!("$KV.{HOSTS}.{id}"))
            .await
        {
            Ok(m) => {
                let deleted = m
                    .headers
                    .get("KV-Operation")
                    .is_some_and(|op| op.as_str() == "DEL" || op.as_str() == "PURGE");
                Ok(if deleted {
                    None
                } else {
                    serde_json::from_slice(&m.payload).ok()
                })
            }
            Err(e) if e.kind() == LastRawMessageErrorKind::NoMessageFound => Ok(None),
            Err(e) => Err(FleetError::js(format!("reading the status of {id}"), e)),
        }
    }

    /// [`Fleet::explain`] for a borrowed error, as text.
    pub fn explain_ref(&self, e: &FleetError) -> String {
        match self.violation() {
            Some(v) => format!("{e} (the server refused it: {v})"),
            None => e.to_string(),
        }
    }

    async fn open(
        client: async_nats::Client,
        replicas: usize,
        violations: std::sync::Arc<parking_lot::Mutex<Option<String>>>,
    ) -> Result<Fleet, FleetError> {
        let js = jetstream::new(client.clone());
        let bucket = |name: &str, max_age: Duration, history: i64| kv::Config {
            bucket: name.to_string(),
            history,
            max_age,
            num_replicas: replicas,
            ..Default::default()
        };
        let hosts = open_kv(&js, bucket(HOSTS, HOST_TTL, 1)).await?;
        let members = open_kv(&js, bucket(MEMBERS, Duration::ZERO, 1)).await?;
        let desired = open_kv(&js, bucket(DESIRED, Duration::ZERO, 5)).await?;
        let catalog = open_kv(&js, bucket(CATALOG, Duration::ZERO, 1)).await?;
        let rollouts = open_kv(&js, bucket(ROLLOUTS, Duration::ZERO, 1)).await?;
        let goals = open_kv(&js, bucket(GOALS, Duration::ZERO, 1)).await?;
        let components = match js.get_object_store(COMPONENTS).await {
            Ok(s) => s,
            Err(_) => js
                .create_object_store(object_store::Config {
                    bucket: COMPONENTS.to_string(),
                    num_replicas: replicas,
                    ..Default::default()
                })
                .await
                .map_err(|e| FleetError::js(format!("creating object store {COMPONENTS}"), e))?,
        };
        js.get_or_create_stream(stream::Config {
            name: EVENTS.to_string(),
            subjects: vec!["skillhost.events.*".to_string()],
            max_age: Duration::from_secs(24 * 3600),
            max_bytes: 256 << 20,
            num_replicas: replicas,
            ..Default::default()
        })
        .await
        .map_err(|e| FleetError::js(format!("opening stream {EVENTS}"), e))?;
        let queue = js
            .get_or_create_stream(stream::Config {
                name: GOALS_STREAM.to_string(),
                subjects: vec![GOALS_SUBJECT.to_string()],
                retention: stream::RetentionPolicy::WorkQueue,
                num_replicas: replicas,
                ..Default::default()
            })
            .await
            .map_err(|e| FleetError::js(format!("opening stream {GOALS_STREAM}"), e))?;
        queue
            .get_or_create_consumer(
                GOAL_TAKERS,
                jetstream::consumer::pull::Config {
                    durable_name: Some(GOAL_TAKERS.to_string()),
                    ack_policy: jetstream::consumer::AckPolicy::Explicit,
                    ack_wait: crate::goals::ACK_WAIT,
                    ..Default::default()
                },
            )
            .await
            .map_err(|e| FleetError::js("opening the goal queue", e))?;
        let components_stream = js
            .get_stream(format!("OBJ_{COMPONENTS}"))
            .await
            .map_err(|e| FleetError::js(format!("opening object store {COMPONENTS}"), e))?;
        let hosts_stream = js
            .get_stream(format!("KV_{HOSTS}"))
            .await
            .map_err(|e| FleetError::js(format!("opening bucket {HOSTS}"), e))?;
        Ok(Fleet {
            hosts_stream,
            components_stream,
            violations,
            goals,
            client,
            js,
            hosts,
            members,
            desired,
            catalog,
            rollouts,
            components,
        })
    }
}

/// Opens bucket `config.bucket`, creating its stream if missing. The stream is made
/// here, with the key-value layout async-nats itself writes (`KV_NAME` over
/// `$KV.NAME.>`, one message per key up to the history, rollups, direct gets), instead
/// of by `create_key_value`: that first asks for the account's info, which Debian's
/// nats-server 2.9 answers without fields this client requires.
async fn open_kv(js: &jetstream::Context, config: kv::Config) -> Result<kv::Store, FleetError> {
    if let Ok(store) = js.get_key_value(&config.bucket).await {
        return Ok(store);
    }
    let name = config.bucket.clone();
    js.get_or_create_stream(stream::Config {
        name: format!("KV_{name}"),
        subjects: vec![format!("$KV.{name}.>")],
        max_messages_per_subject: config.history.max(1),
        max_age: config.max_age,
        max_bytes: -1,
        max_message_size: -1,
        storage: config.storage,
        allow_rollup: true,
        deny_delete: true,
        allow_direct: true,
        num_replicas: config.num_replicas.max(1),
        discard: stream::DiscardPolicy::New,
        ..Default::default()
    })
    .await
    .map_err(|e| FleetError::js(format!("creating bucket {name}"), e))?;
    js.get_key_value(&name)
        .await
        .map_err(|e| FleetError::js(format!("opening bucket {name}"), e))
}

fn explain(e: FleetError, violations: &parking_lot::Mutex<Option<String>>) -> FleetError {
    let seen = violations.lock().take();
    match (e, seen) {
        (FleetError::JetStream { what, .. } | FleetError::Forbidden { what, .. }, Some(v)) => {
            FleetError::Forbidden { what, message: v }
        }
        (e, _) => e,
    }
}

/// The NATS connection of `opts`; permission violations the server reports go to
/// `violations`.
async fn connect_client(
    opts: &FleetOptions,
    violations: std::sync::Arc<parking_lot::Mutex<Option<String>>>,
) -> Result<async_nats::Client, FleetError> {
    let mut options = async_nats::ConnectOptions::new()
        .event_callback(move |event| {
            let violations = violations.clone();
            async move {
                if let async_nats::Event::ServerError(e) = event {
                    let text = e.to_string();
                    if text.to_lowercase().contains("permissions violation") {
                        *violations.lock() = Some(text);
                    }
                }
            }
        })
        .name(&opts.name)
        .connection_timeout(Duration::from_secs(5))
        .request_timeout(Some(Duration::from_secs(5)));
    if let Some(path) = &opts.creds {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| FleetError::Credentials {
            path: shown.clone(),
            message: e.to_string(),
        })?;
        options = if text.contains("BEGIN NATS USER JWT") {
            options
                .credentials(&text)
                .map_err(|e| FleetError::Credentials {
                    path: shown,
                    message: e.to_string(),
                })?
        } else {
            let line = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
            let (user, pass) = line.trim().split_once(':').ok_or(FleetError::Credentials {
                path: shown,
                message: "expected a NATS .creds file or one line USER:PASSWORD".into(),
            })?;
            options.user_and_password(user.to_string(), pass.to_string())
        };
    }
    if opts.retry {
        options = options.retry_on_initial_connect();
    }
    let addrs: Vec<async_nats::ServerAddr> = opts
        .url
        .split(',')
        .map(|u| u.trim().parse())
        .collect::<Result<_, _>>()
        .map_err(|e| FleetError::Connect {
            url: opts.shown_url(),
            message: format!("not a NATS URL: {e}"),
        })?;
    options
        .connect(addrs)
        .await
        .map_err(|e| FleetError::Connect {
            url: opts.shown_url(),
            message: match e.kind() {
                async_nats::ConnectErrorKind::AuthorizationViolation => {
                    "the server refused these credentials (authorization violation)".into()
                }
                _ => e.to_string(),
            },
        })
}

/// Every value in `store` that parses as `T` (others are skipped: written by
/// another version), with its key.
pub async fn values<T: serde::de::DeserializeOwned>(
    store: &kv::Store,
    what: &str,
) -> Result<Vec<(String, T)>, FleetError> {
    use futures_util::StreamExt as _;
    let list = || async {
        let mut keys = store
            .keys()
            .await
            .map_err(|e| FleetError::js(format!("listing {what}"), e))?;
        let mut out = Vec::new();
        let mut seen = std::collections::BTreeSet::new();
        while let Some(k) = keys.next().await {
            let k = k.map_err(|e| FleetError::js(format!("listing {what}"), e))?;
            // A key written again while the listing runs comes twice.
            if !seen.insert(k.clone()) {
                continue;
            }
            // A key can expire between the listing and the read.
            if let Ok(Some(v)) = store.get(&k).await
                && let Ok(t) = serde_json::from_slice::<T>(&v)
            {
                out.push((k, t));
            }
        }
        Ok(out)
    };
    // A listing is a consumer the server feeds; one that stalls (a stream whose leader
    // is being elected, a server starved of CPU) must not hang the caller: it is given
    // up and tried once more with a new consumer.
    for _ in 1..LIST_ATTEMPTS {
        if let Ok(r) = tokio::time::timeout(LIST_TIMEOUT, list()).await {
            return r;
        }
    }
    tokio::time::timeout(LIST_TIMEOUT, list())
        .await
        .unwrap_or_else(|_| {
            Err(FleetError::js(
                format!("listing {what}"),
                format!(
                    "no answer within {} s, {LIST_ATTEMPTS} times",
                    LIST_TIMEOUT.as_secs()
                ),
            ))
        })
}

/// How many times a stalled listing is tried.
const LIST_ATTEMPTS: u32 = 2;

/// How long listing a bucket may take.
const LIST_TIMEOUT: Duration = Duration::from_secs(10);
