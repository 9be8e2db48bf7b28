//! `skillhost serve`: the long-running host with its HTTP/JSON API (docs/service.md).

use crate::cell::Cell;
use crate::library::LibraryArgs;
use anyhow::Context as _;
use skillhost_runtime::{CompileCache, Runtime};
use skillhost_service::{Gate, Host, HostOptions, ServeOptions, router};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Duration;

/// Arguments of `skillhost serve`.
#[derive(clap::Args)]
pub struct Args {
    /// The scenario: a file, or a shipped name (logistics, rotor-caps).
    #[arg(long)]
    world: String,
    /// The robot: a simulated profile (pr2, little-helper, or a profile file), or
    /// `ros2:PROFILE` for a robot driven over ROS 2 on the profile's `[ros2]`
    /// interfaces (the DDS domain from ROS_DOMAIN_ID when set; docs/ros2.md).
    #[arg(long, default_value = "pr2")]
    robot: String,
    /// Simulated seconds per wall-clock second: 1 runs the robot in real time, 10
    /// ten times faster; without, as fast as the host computes (a task of minutes
    /// takes a second). For watching runs in the console.
    #[arg(long, value_name = "SPEED", value_parser = positive)]
    pace: Option<f64>,
    /// Record everything the robot does as MCAP to this file (joint states, tf, base
    /// pose, detections, world-model changes and the host's events, with ROS 2 message
    /// schemas; docs/ros2.md), finished when the host stops on Ctrl-C or SIGTERM.
    #[arg(long, value_name = "FILE.mcap")]
    record: Option<PathBuf>,
    /// Address to listen on (loopback by default). Any other address needs
    /// --token-file: the host refuses to start on one without.
    #[arg(long, default_value = "127.0.0.1:7878")]
    listen: SocketAddr,
    /// Require bearer tokens (Authorization: Bearer TOKEN) for every request but
    /// GET /health: one token a line, `ROLE TOKEN [NAME]`, ROLE read-only (GETs),
    /// operator (uploads, activate, rollback, imports, tasks, goals, cancel, resume) or
    /// admin (also unload, downgrades, GET /audit); tokens of 16 characters or more,
    /// `#` comments; the file must be owner-only (on unix one readable by group or
    /// others is refused). Without it every caller is `anonymous-loopback` with the
    /// admin role.
    #[arg(long, value_name = "FILE")]
    token_file: Option<PathBuf>,
    /// Serve HTTPS with this certificate chain (PEM); needs --tls-key.
    #[arg(long, value_name = "FILE", requires = "tls_key")]
    tls_cert: Option<PathBuf>,
    /// The private key of --tls-cert (PEM: PKCS#8, PKCS#1 or SEC1).
    #[arg(long, value_name = "FILE", requires = "tls_cert")]
    tls_key: Option<PathBuf>,
    /// A connection must send a complete request head within this many seconds (at
    /// first, and between keep-alive requests), and finish a TLS handshake in it;
    /// else it is closed.
    #[arg(long, value_name = "SECS", default_value_t = skillhost_service::defaults::DEFAULT_HEADER_TIMEOUT.as_secs())]
    header_timeout: u64,
    /// A request body (an upload, a task file) must arrive within this many seconds
    /// (else 408 `timeout`); at least 1.
    #[arg(long, value_name = "SECS", default_value_t = skillhost_service::defaults::DEFAULT_BODY_TIMEOUT)]
    body_timeout: u64,
    /// Open connections at most. At the cap a new connection closes the oldest idle
    /// one (never-used first), or is closed itself when every connection is busy.
    #[arg(long, value_name = "N", default_value_t = skillhost_service::defaults::DEFAULT_MAX_CONNECTIONS)]
    max_connections: usize,
    /// Open connections one client address may have; at it, a new connection of that
    /// client closes its oldest idle one, or is closed itself when all of them are
    /// busy — so one client cannot take every slot.
    #[arg(long, value_name = "N", default_value_t = skillhost_service::defaults::DEFAULT_MAX_CONNECTIONS_PER_CLIENT)]
    max_connections_per_client: usize,
    /// Submissions (POST /tasks, /goals, /skills) one client address may make per
    /// second on average, after a burst of --submit-burst; more are answered 429
    /// `rate-limited` with Retry-After. 0: no limit; at most 1000000000.
    #[arg(long, value_name = "N", default_value_t = skillhost_service::defaults::DEFAULT_SUBMIT_RATE,
          value_parser = clap::value_parser!(u32).range(0..=1_000_000_000))]
    submit_rate: u32,
    /// Submissions one client may make at once before --submit-rate applies.
    #[arg(long, value_name = "N", default_value_t = skillhost_service::defaults::DEFAULT_SUBMIT_BURST)]
    submit_burst: u32,
    /// Runs that may wait in the queue; a task or goal submitted beyond is answered 503
    /// `queue-full` (with Retry-After) and not queued.
    #[arg(long, value_name = "N", default_value_t = skillhost_service::defaults::DEFAULT_MAX_QUEUED)]
    max_queued_runs: usize,
    /// Ended runs kept (the newest; in memory and in the state directory). Older ones
    /// are forgotten.
    #[arg(long, value_name = "N", default_value_t = skillhost_service::defaults::DEFAULT_KEEP_RUNS)]
    keep_runs: usize,
    /// A run report larger than this (bytes of JSON) is kept truncated: its small
    /// fields, `"truncated": true` and a note naming what was dropped.
    #[arg(long, value_name = "BYTES", default_value_t = skillhost_service::defaults::DEFAULT_MAX_REPORT)]
    max_report_bytes: usize,
    /// Events the state directory's event log keeps (the newest).
    #[arg(long, value_name = "N", default_value_t = skillhost_service::defaults::DEFAULT_KEEP_EVENTS)]
    keep_events: u64,
    /// Stored events older than this many days are pruned (0: kept, up to --keep-events).
    #[arg(long, value_name = "DAYS", default_value_t = skillhost_service::defaults::DEFAULT_EVENT_MAX_AGE / 86_400)]
    event_max_age_days: u64,
    /// Audit records kept (the newest; in the state directory with --state, else in
    /// memory).
    #[arg(long, value_name = "N", default_value_t = skillhost_service::defaults::DEFAULT_AUDIT_KEEP)]
    keep_audit: usize,
    /// Seed of the simulator's noise and sampling.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Start with no skills instead of loading the skill library.
    #[arg(long)]
    empty: bool,
    /// Where compiled components are kept, so a restart or a re-upload skips
    /// compilation (default: $SKILLHOST_CACHE, else ~/.cache/skillhost/components).
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    /// Compile every upload afresh (no cache).
    #[arg(long, conflicts_with = "cache")]
    no_cache: bool,
    /// Developer loop: load every .wasm that appears or changes in DIR (e.g.
    /// target/wasm32-wasip2/guest) as a new version and activate it; a rebuild with
    /// the same version becomes a development build (0.1.0+dev.1, ...). Prints
    /// "watch: loaded ..." or "watch: rejected FILE: reason".
    #[arg(long, value_name = "DIR")]
    watch: Option<PathBuf>,
    /// Activate a version only if its skill's conformance cases pass with it on this
    /// robot: conformance files in DIR's sub-directories (e.g. plugins/) or DIR/*.toml.
    /// Applies to uploads, the skill library at start-up and --watch alike.
    #[arg(long, value_name = "DIR")]
    gate: Option<PathBuf>,
    /// Largest upload accepted [bytes].
    #[arg(long, default_value_t = skillhost_service::DEFAULT_MAX_UPLOAD)]
    max_upload: usize,
    /// Keep the world model, skill registry, runs, event log and the simulator's state
    /// in DIR (SQLite, crash-safe; docs/state.md). A restart on the same DIR carries on
    /// from the last committed state: runs that were under way are marked interrupted
    /// (`skillhost runs ID --resume` replans a goal run); the skill library is loaded
    /// only into a new DIR.
    #[arg(long, value_name = "DIR")]
    state: Option<PathBuf>,
    /// Start from this world-model snapshot (`skillhost world export`) instead of the
    /// scenario's initial model — or, with --state, instead of the stored one.
    #[arg(long, value_name = "FILE")]
    load_world: Option<PathBuf>,
    /// Accept only components signed by a --trusted-key (uploads, the skill library and
    /// --watch alike; docs/signing.md). Unsigned or changed components are refused.
    #[arg(long, requires = "trusted_key")]
    require_signed: bool,
    /// A public key (KEY.pub from `skillhost keygen`, or minisign's) whose signatures
    /// this host accepts; repeat for several.
    #[arg(long, value_name = "KEY.pub", requires = "require_signed")]
    trusted_key: Vec<PathBuf>,
    /// Join a fleet: the NATS JetStream server(s) at URL, comma-separated
    /// (docs/fleet.md). The host announces itself, heartbeats its status, publishes
    /// its events and converges to the versions the fleet's rollouts give it; without
    /// a connection it keeps serving with the skills it has and catches up when the
    /// connection is back. Needs --robot-id.
    #[arg(long, value_name = "URL", requires = "robot_id")]
    fleet: Option<String>,
    /// This host's id in the fleet (letters, digits, `-`, `_`; unique).
    #[arg(long, value_name = "ID", requires = "fleet")]
    robot_id: Option<String>,
    /// Labels for fleet selectors, `k=v,k=v` (e.g. site=hall-2).
    #[arg(long, value_name = "K=V,...", requires = "fleet", default_value = "")]
    labels: String,
    /// The host's NATS credentials: a .creds file, or one line USER:PASSWORD.
    #[arg(long, value_name = "FILE", requires = "fleet")]
    fleet_creds: Option<PathBuf>,
    #[command(flatten)]
    library: LibraryArgs,
}

/// `$SKILLHOST_CACHE`, else `$XDG_CACHE_HOME` or `~/.cache`, `/skillhost/components`
/// (a temp dir without either).
fn default_cache() -> PathBuf {
    if let Some(d) = std::env::var_os("SKILLHOST_CACHE") {
        return PathBuf::from(d);
    }
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")));
    match base {
        Some(b) => b.join("skillhost/components"),
        None => std::env::temp_dir().join("skillhost-components"),
    }
}

/// The TLS configuration of `--tls-cert` and `--tls-key`.
fn tls_config(cert: &Path, key: &Path) -> anyhow::Result<Arc<rustls::ServerConfig>> {
    use rustls::pki_types::pem::PemObject as _;
    use rustls::pki_types::{CertificateDer, PrivateKeyDer};
    let chain = CertificateDer::pem_file_iter(cert)
        .and_then(|certs| certs.collect::<Result<Vec<_>, _>>())
        .map_err(|e| anyhow::anyhow!("--tls-cert {}: {e}", cert.display()))?;
    anyhow::ensure!(
        !chain.is_empty(),
        "--tls-cert {}: no certificate in it",
        cert.display()
    );
    let key = PrivateKeyDer::from_pem_file(key)
        .map_err(|e| anyhow::anyhow!("--tls-key {}: {e}", key.display()))?;
    let provider = Arc::new(crate::tls::ring_provider());
    let mut config = rustls::ServerConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .context("TLS")?
        .with_no_client_auth()
        .with_single_cert(chain, key)
        .context("--tls-cert and --tls-key do not make a TLS identity")?;
    config.alpn_protocols = vec![b"http/1.1".to_vec()];
    Ok(Arc::new(config))
}

/// The fleet agent's options of `--fleet`, checked before anything starts.
fn fleet_agent(args: &Args) -> anyhow::Result<Option<skillhost_fleet::agent::AgentOptions>> {
    let (Some(url), Some(id)) = (&args.fleet, &args.robot_id) else {
        return Ok(None);
    };
    anyhow::ensure!(
        skillhost_fleet::selector::valid_id(id),
        "--robot-id `{id}`: letters, digits, `-` and `_` only (at most 64)"
    );
    let labels = skillhost_fleet::selector::parse_labels(&args.labels)?;
    let fleet = skillhost_fleet::FleetOptions {
        creds: args.fleet_creds.clone(),
        ..skillhost_fleet::FleetOptions::new(url, format!("skillhost-host-{id}"))
    };
    Ok(Some(skillhost_fleet::agent::AgentOptions {
        fleet,
        id: id.clone(),
        labels,
        url: None,
    }))
}

/// Runs `skillhost serve` until interrupted.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    // Before anything else: a host reachable from elsewhere must authenticate.
    if !args.listen.ip().is_loopback() && args.token_file.is_none() {
        anyhow::bail!(
            "--listen {}: not a loopback address, and there is no --token-file: the host would take requests from anyone who can reach it. Give it --token-file FILE (and --tls-cert/--tls-key), or listen on 127.0.0.1",
            args.listen
        );
    }
    let tokens = match &args.token_file {
        Some(f) => {
            let t = skillhost_service::Tokens::load(f)?;
            eprintln!(
                "bearer tokens required: {} token(s) from {}",
                t.len(),
                f.display()
            );
            Some(t)
        }
        None => None,
    };
    let agent = fleet_agent(args)?;
    let tls = match (&args.tls_cert, &args.tls_key) {
        (Some(c), Some(k)) => Some(tls_config(c, k)?),
        _ => None,
    };
    // Failed executions keep their traces, for `skillhost runs ID --trace STEP` and
    // `skillhost replay`.
    let rt = Arc::new(Runtime::new(skillhost_runtime::RuntimeConfig {
        record_traces: true,
        ..Default::default()
    })?);
    let mut cell = Cell::new(&args.world, &args.robot, args.seed)?;
    // The robot executions use is the recorded one: wrapped before the host takes it.
    let recorder = args
        .record
        .as_deref()
        .map(|p| cell.record_robot(p))
        .transpose()?;
    if let Some(speed) = args.pace {
        let Some(sim) = &cell.sim else {
            anyhow::bail!("--pace sets the simulator's pace; a ROS 2 robot keeps its own");
        };
        sim.lock().set_pace(speed);
    }
    let cache = if args.no_cache {
        None
    } else {
        let dir = args.cache.clone().unwrap_or_else(default_cache);
        Some(CompileCache::open(&dir).with_context(|| format!("compile cache {}", dir.display()))?)
    };
    let gate = match &args.gate {
        None => None,
        Some(dir) => {
            let g = Gate::load(dir, &cell.profile.name)
                .map_err(|e| anyhow::anyhow!("--gate {}: {e}", dir.display()))?;
            eprintln!(
                "conformance gate: {} case(s) from {}",
                g.cases(),
                dir.display()
            );
            Some(g)
        }
    };
    if let Some(file) = &args.load_world {
        let world =
            skillhost_service::load_world(file).map_err(|e| anyhow::anyhow!("--load-world {e}"))?;
        *cell.ctx.world.write() = world;
    }
    let state = match &args.state {
        Some(dir) => Some(
            skillhost_state::StateDb::open(dir)
                .with_context(|| format!("--state {}", dir.display()))?,
        ),
        None => None,
    };
    let trusted = if args.require_signed {
        let keys = skillhost_signing::TrustedKeys::load(&args.trusted_key)?;
        eprintln!(
            "signatures required: trusted key(s) {}",
            keys.ids().join(", ")
        );
        Some(keys)
    } else {
        None
    };
    // Teaching by gestures: the simulator's scripted instructor in front of this robot
    // (a ROS 2 robot has no skeleton stream yet: no teaching).
    let teaching_rig = cell
        .sim
        .clone()
        .map(|sim| -> skillhost_service::RigFactory {
            Arc::new(move |at| {
                Box::new(skillhost_sim::SimRig::facing(sim.clone(), at))
                    as Box<dyn skillhost_robot::rig::Rig>
            })
        });
    let options = HostOptions {
        teaching_rig,
        trusted,
        cache,
        gate,
        max_upload: args.max_upload,
        state,
        replace_world: args.load_world.is_some(),
        tokens,
        rate_limit: (args.submit_rate > 0).then_some(skillhost_service::RateLimit {
            per_second: args.submit_rate,
            burst: args.submit_burst,
        }),
        runs: skillhost_service::RunLimits {
            keep: args.keep_runs,
            max_queued: args.max_queued_runs,
            max_report: args.max_report_bytes,
        },
        events: skillhost_service::EventRetention {
            keep: args.keep_events,
            max_age: (args.event_max_age_days > 0)
                .then_some(args.event_max_age_days.saturating_mul(86_400)),
        },
        audit: skillhost_service::AuditOptions {
            keep: args.keep_audit,
        },
        body_timeout: Duration::from_secs(args.body_timeout.max(1)),
    };
    let (host, restored) = Host::new(
        rt.clone(),
        cell.ctx.clone(),
        &cell.profile.name,
        &cell.scenario.name,
        options,
    )
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    for line in &restored {
        eprintln!("restored: {line}");
    }
    // Commits, once the host has set the world up (restored it, given it its journal).
    if let Some(r) = &recorder {
        skillhost_record::record_commits(&mut cell.ctx.world.write(), r.clone());
    }
    if !args.empty && !host.registry_was_stored() {
        let mut components = Vec::new();
        for f in args.library.files()? {
            let bytes =
                std::fs::read(&f).with_context(|| format!("cannot read {}", f.display()))?;
            let signature = std::fs::read_to_string(skillhost_signing::signature_path(&f)).ok();
            components.push((f.display().to_string(), bytes, signature));
        }
        for line in host.install_library(&components) {
            eprintln!("{line}");
        }
    }
    if let Some(dir) = &args.watch
        && !dir.is_dir()
    {
        anyhow::bail!("--watch {}: not a directory", dir.display());
    }
    let tokio = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    eprintln!("the robot: {}", cell.place);
    let served = tokio.block_on(async {
        let listener = tokio::net::TcpListener::bind(args.listen)
            .await
            .with_context(|| format!("cannot listen on {}", args.listen))?;
        let addr = listener.local_addr()?;
        let scheme = if tls.is_some() { "https" } else { "http" };
        println!(
            "skillhost serving {} on {} at {scheme}://{addr}",
            cell.profile.name, cell.scenario.name
        );
        // After the line above, which clients read to find the address.
        if let Some(mut agent) = agent {
            agent.url = Some(format!("{scheme}://{addr}"));
            skillhost_fleet::agent::spawn(
                host.clone(),
                agent,
                Arc::new(|line: String| eprintln!("{line}")),
            );
        }
        if let Some(dir) = &args.watch {
            skillhost_service::watch(host.clone(), dir.clone(), |line| println!("{line}"));
        }
        if let Some(r) = recorder.clone() {
            let mut events = host.events().subscribe();
            tokio::spawn(async move {
                use tokio::sync::broadcast::error::RecvError;
                loop {
                    match events.recv().await {
                        Ok(e) => crate::record::event(&r, "host", &e),
                        Err(RecvError::Lagged(n)) => r.event(&serde_json::json!({
                            "type": "lost", "events": n,
                        })),
                        Err(RecvError::Closed) => break,
                    }
                }
            });
        }
        let options = ServeOptions {
            header_timeout: Duration::from_secs(args.header_timeout.max(1)),
            max_connections: args.max_connections,
            max_connections_per_client: args.max_connections_per_client,
            tls,
        };
        let stop = async {
            // Ctrl-C, or the SIGTERM a service manager stops a host with.
            match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
                Ok(mut term) => {
                    tokio::select! {
                        _ = tokio::signal::ctrl_c() => {}
                        _ = term.recv() => {}
                    }
                }
                Err(_) => {
                    let _ = tokio::signal::ctrl_c().await;
                }
            }
        };
        skillhost_service::serve(listener, router(host.clone()), options, stop)
            .await
            .context("the server stopped")
    });
    crate::record::finish(recorder);
    served?;
    Ok(ExitCode::SUCCESS)
}

/// A number greater than 0.
fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a number greater than 0")),
    }
}
