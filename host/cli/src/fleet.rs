//! `skillhost fleet ...`: publish skills to a NATS JetStream fleet, roll them out in
//! gated waves, roll them back, and watch the hosts (docs/fleet.md).

use anyhow::Context as _;
use clap::Subcommand;
use skillhost_fleet::rollout::{self, OnLost, Spec, State};
use skillhost_fleet::{Fleet, FleetOptions, catalog, view};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

/// How to reach the fleet (every `fleet` subcommand).
#[derive(clap::Args, Clone)]
pub struct ConnArgs {
    /// The fleet's NATS server(s), comma-separated; `nats://USER:PASS@HOST:PORT` for a
    /// password in the URL.
    #[arg(
        long,
        env = "SKILLHOST_FLEET",
        default_value = "nats://127.0.0.1:4222",
        global = true
    )]
    fleet: String,
    /// Operator credentials: a NATS .creds file, or one line USER:PASSWORD.
    #[arg(
        long,
        value_name = "FILE",
        env = "SKILLHOST_FLEET_CREDS",
        global = true
    )]
    fleet_creds: Option<PathBuf>,
    /// Replicas of the buckets and streams when this command creates them (3 on a
    /// 3-node cluster).
    #[arg(long, value_name = "N", default_value_t = 1, global = true)]
    fleet_replicas: usize,
}

impl ConnArgs {
    fn options(&self, name: &str) -> FleetOptions {
        FleetOptions {
            creds: self.fleet_creds.clone(),
            replicas: self.fleet_replicas.max(1),
            ..FleetOptions::new(&self.fleet, name)
        }
    }
}

/// `skillhost fleet ...`.
#[derive(Subcommand)]
pub enum Command {
    /// Create the fleet's buckets and streams (with --fleet-replicas copies each; 3 on
    /// a 3-node cluster). Any fleet command or host creates missing ones on first use
    /// (with one replica), but hosts with their own credentials may not: run this one
    /// first. It does nothing else.
    Init,
    /// Write NATS users for a fleet into DIR: auth.conf (an `authorization` block to
    /// include in nats-server's configuration) and one NAME.creds per user (`USER:PASSWORD`,
    /// owner-only) for --fleet-creds. Operators may do anything; each host only what a
    /// host needs (its own status, events and desired state, fetching components,
    /// taking goals). Needs no server.
    Credentials {
        /// Where to write them.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Host ids, comma-separated (users `host-ID`).
        #[arg(long, value_delimiter = ',', required = true)]
        hosts: Vec<String>,
        /// Operator names, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "operator")]
        operators: Vec<String>,
    },
    /// Store a skill component in the fleet's object store (by SHA-256; the same bytes
    /// twice are a no-op) with its descriptor's summary. The component is validated as
    /// a host would load it first. Its signature (FILE.wasm.minisig, or --sig) goes
    /// with it, for hosts that run with --require-signed.
    Publish {
        /// The component.
        file: PathBuf,
        /// Its minisign signature [default: FILE.minisig when it exists].
        #[arg(long, value_name = "FILE.minisig")]
        sig: Option<PathBuf>,
    },
    /// Roll SKILL@VERSION out in waves: each wave's hosts fetch it, run the conformance
    /// gate on their own profile, activate it and report; the next wave starts when
    /// this one is healthy. A failing wave rolls every switched host back. Progress is
    /// printed as it goes; the rollout is a record in JetStream, so `fleet status`
    /// shows it from anywhere and `fleet resume ID` carries on if this process dies.
    /// Exits 0 when completed, 1 when rolled back.
    Rollout(RolloutArgs),
    /// Carry on a rollout whose controller stopped (crashed, killed, lost its
    /// connection), from the wave its record says.
    Resume {
        /// The rollout's id (`fleet status`).
        id: String,
    },
    /// Set every host the newest rollout of SKILL switched back to the version it had
    /// (without the gate: the emergency brake), and forget its rule for later hosts.
    Rollback {
        /// The skill.
        skill: String,
    },
    /// The hosts (profile, labels, active versions, last heartbeat), the lost ones,
    /// and the rollouts with their progress.
    Status {
        /// Print it again every second.
        #[arg(long)]
        watch: bool,
        /// As JSON.
        #[arg(long, conflicts_with = "watch")]
        json: bool,
    },
    /// Goals for the fleet: `submit` puts one on the fleet's work queue, where a host
    /// whose profile and active skills can plan it takes it and runs it under its
    /// monitor. Each goal ends once: reached, failed (with the reason) or unassignable.
    #[command(subcommand)]
    Goal(GoalCommand),
    /// Every fleet goal: state, host, run, reason.
    Goals {
        /// As JSON.
        #[arg(long)]
        json: bool,
    },
    /// Every host's events (loads, switches, runs, steps) from the fleet's event
    /// stream, one JSON object per line, oldest first.
    Events {
        /// Only this host's.
        #[arg(long, value_name = "ID")]
        host: Option<String>,
        /// Keep printing new events.
        #[arg(long)]
        follow: bool,
    },
}

/// `skillhost fleet goal ...`.
#[derive(Subcommand)]
pub enum GoalCommand {
    /// Queue a goal; prints its id (and with --wait, how it ended: exit 0 reached, 1
    /// failed or unassignable).
    Submit {
        /// The goal, e.g. "(and (not (empty FEEDER)) (hand-empty))".
        goal: String,
        /// Which hosts may take it (as for `rollout --to`).
        #[arg(long, default_value = "all")]
        to: String,
        /// Wait until it ends.
        #[arg(long)]
        wait: bool,
    },
}

/// `skillhost fleet rollout`.
#[derive(clap::Args)]
pub struct RolloutArgs {
    /// The skill and version, e.g. `pick-up@0.3.0` (published with `fleet publish`).
    #[arg(value_name = "SKILL@VERSION", value_parser = skill_at_version)]
    target: (String, semver::Version),
    /// Which hosts: `all`, `profile=little-helper`, `labels.site=hall-2`, `id=ID`, or
    /// several joined by commas.
    #[arg(long, default_value = "all")]
    to: String,
    /// Hosts in a first wave of their own, before --waves.
    #[arg(long, value_name = "N", default_value_t = 1)]
    canary: usize,
    /// Cumulative share of the selected hosts after each later wave.
    #[arg(long, value_name = "P%,...", default_value = "50%,100%", value_delimiter = ',', value_parser = percent)]
    waves: Vec<u32>,
    /// Successful steps of the skill at the new version each host must run before the
    /// next wave (0: activation is enough).
    #[arg(long, value_name = "K", default_value_t = 0)]
    wait_runs: u64,
    /// Failed steps of it a host may have before its wave fails.
    #[arg(long, value_name = "F", default_value_t = 0)]
    max_failures: u64,
    /// A wave fails if its hosts have not activated within this many seconds.
    #[arg(long, value_name = "SECS", default_value_t = 120)]
    wave_timeout: u64,
    /// With --wait-runs: go on after this many seconds even if fewer steps ran.
    #[arg(long, value_name = "SECS", default_value_t = 60)]
    runs_timeout: u64,
    /// A host lost during its wave: `continue` (reported; it converges when it
    /// returns) or `stop` (the wave fails and is rolled back).
    #[arg(long, default_value = "continue", value_parser = on_lost())]
    on_lost: OnLost,
}

fn percent(s: &str) -> Result<u32, String> {
    let n: u32 = s
        .trim()
        .trim_end_matches('%')
        .parse()
        .map_err(|_| format!("`{s}` is not a percentage"))?;
    if n == 0 || n > 100 {
        return Err(format!("`{s}`: a wave is 1% to 100%"));
    }
    Ok(n)
}

/// `continue` or `stop` (listed in `--help` and in the error for anything else).
fn on_lost() -> impl clap::builder::TypedValueParser<Value = OnLost> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(["continue", "stop"]).map(|s| match s.as_str() {
        "stop" => OnLost::Stop,
        _ => OnLost::Continue,
    })
}

/// `pick-up@0.3.0`: a skill name and a semantic version.
fn skill_at_version(s: &str) -> Result<(String, semver::Version), String> {
    let (skill, version) = s
        .split_once('@')
        .filter(|(skill, _)| !skill.is_empty())
        .ok_or_else(|| format!("`{s}`: expected SKILL@VERSION, e.g. pick-up@0.3.0"))?;
    let version = semver::Version::parse(version)
        .map_err(|e| format!("`{version}` is not a version: {e}"))?;
    Ok((skill.to_string(), version))
}

/// Runs a `fleet` subcommand.
pub fn run(command: &Command, conn: &ConnArgs) -> anyhow::Result<ExitCode> {
    if let Command::Credentials {
        out,
        hosts,
        operators,
    } = command
    {
        return credentials(out, hosts, operators);
    }
    let tokio = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    tokio.block_on(async {
        let fleet = Fleet::connect(&conn.options("skillhost-operator")).await?;
        let result = command_on(&fleet, command).await;
        // A refused request only times out: say what the server reported.
        match (result, fleet.violation()) {
            (Err(e), Some(v)) => Err(anyhow::anyhow!(
                "{e:#}: the NATS server refused it for these credentials ({v})"
            )),
            (r, _) => r,
        }
    })
}

async fn command_on(fleet: &Fleet, command: &Command) -> anyhow::Result<ExitCode> {
    let fleet = fleet.clone();
    {
        match command {
            Command::Init => {
                println!(
                    "fleet buckets and streams ready on {}",
                    fleet.client.server_info().host
                );
                Ok(ExitCode::SUCCESS)
            }
            Command::Credentials { .. } => unreachable!("handled without a connection"),
            Command::Publish { file, sig } => publish(&fleet, file, sig.as_ref()).await,
            Command::Rollout(a) => {
                let (skill, version) = &a.target;
                let spec = Spec {
                    skill: skill.clone(),
                    version: version.to_string(),
                    selector: a.to.clone(),
                    canary: a.canary,
                    waves: a.waves.clone(),
                    wait_runs: a.wait_runs,
                    max_failures: a.max_failures,
                    wave_timeout_s: a.wave_timeout,
                    runs_timeout_s: a.runs_timeout,
                    on_lost: a.on_lost,
                };
                let mut r = rollout::create(&fleet, spec).await?;
                println!(
                    "rollout {}: {} {} to {} host(s) in {} wave(s)",
                    r.id,
                    r.spec.skill,
                    r.spec.version,
                    r.previous.len(),
                    r.waves.len()
                );
                drive(&fleet, &mut r).await
            }
            Command::Resume { id } => {
                let mut r = rollout::load(&fleet, id).await?;
                println!(
                    "resuming rollout {} at wave {}/{} ({})",
                    r.id,
                    r.wave + 1,
                    r.waves.len(),
                    kebab(&r.state)
                );
                drive(&fleet, &mut r).await
            }
            Command::Rollback { skill } => {
                let mut r = rollout::newest_of(&fleet, skill).await?;
                r.reason = Some("rolled back by an operator".into());
                println!("rolling back rollout {}", r.id);
                r.roll_back(&fleet, &mut |l| println!("{l}")).await?;
                Ok(ExitCode::SUCCESS)
            }
            Command::Status { watch, json } => loop {
                let v = view::view(&fleet).await?;
                if *json {
                    println!("{}", serde_json::to_string_pretty(&v)?);
                    return Ok(ExitCode::SUCCESS);
                }
                if *watch {
                    // Clear the screen and go home, as `watch` does.
                    print!("\x1b[2J\x1b[H");
                }
                print_view(&v);
                if !*watch {
                    return Ok(ExitCode::SUCCESS);
                }
                let _ = std::io::stdout().flush();
                tokio::time::sleep(Duration::from_secs(1)).await;
            },
            Command::Goal(GoalCommand::Submit { goal, to, wait }) => {
                let rec = skillhost_fleet::goals::submit(&fleet, goal, to).await?;
                println!("goal {} {}", rec.id, kebab(&rec.state));
                if !*wait {
                    return Ok(ExitCode::SUCCESS);
                }
                loop {
                    if let Some((_, r)) = skillhost_fleet::goals::load(&fleet, &rec.id).await?
                        && r.state.ended()
                    {
                        println!(
                            "goal {} {}{}{}",
                            r.id,
                            kebab(&r.state),
                            r.host
                                .as_ref()
                                .map_or(String::new(), |h| format!(" on {h}")),
                            r.reason
                                .as_ref()
                                .map_or(String::new(), |w| format!(": {w}"))
                        );
                        return Ok(if r.state == skillhost_fleet::goals::GoalState::Reached {
                            ExitCode::SUCCESS
                        } else {
                            ExitCode::from(1)
                        });
                    }
                    tokio::time::sleep(Duration::from_millis(200)).await;
                }
            }
            Command::Goals { json } => {
                let all = skillhost_fleet::goals::list(&fleet).await?;
                if *json {
                    println!("{}", serde_json::to_string_pretty(&all)?);
                } else {
                    println!(
                        "{:<22} {:<13} {:<12} GOAL / REASON",
                        "GOAL", "STATE", "HOST"
                    );
                    for g in &all {
                        println!(
                            "{:<22} {:<13} {:<12} {}{}",
                            g.id,
                            kebab(&g.state),
                            g.host.as_deref().unwrap_or("-"),
                            g.goal,
                            g.reason
                                .as_ref()
                                .map_or(String::new(), |w| format!(" — {w}"))
                        );
                    }
                }
                Ok(ExitCode::SUCCESS)
            }
            Command::Events { host, follow } => {
                skillhost_fleet::events::read(&fleet, host.as_deref(), *follow, |e| {
                    println!("{e}")
                })
                .await?;
                Ok(ExitCode::SUCCESS)
            }
        }
    }
}

/// `fleet credentials`: auth.conf and one creds file per user.
fn credentials(out: &Path, hosts: &[String], operators: &[String]) -> anyhow::Result<ExitCode> {
    use skillhost_fleet::auth;
    for id in hosts {
        anyhow::ensure!(
            skillhost_fleet::selector::valid_id(id),
            "--hosts: `{id}` is not a host id (letters, digits, `-`, `_`)"
        );
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut users = Vec::new();
    for name in operators {
        users.push((name.clone(), auth::operator()));
    }
    for id in hosts {
        users.push((format!("host-{id}"), auth::host(id)));
    }
    let users: Vec<auth::User> = users
        .into_iter()
        .map(|(name, permissions)| auth::User {
            name,
            password: auth::password(),
            permissions,
        })
        .collect();
    write_private(&out.join("auth.conf"), &auth::server_config(&users))?;
    for u in &users {
        let file = out.join(format!("{}.creds", u.name));
        write_private(&file, &format!("{}:{}\n", u.name, u.password))?;
        println!("{}", file.display());
    }
    println!(
        "{}: include it in nats-server's configuration (`include ./auth.conf`)",
        out.join("auth.conf").display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Writes `text` to `path`, readable by its owner only (it holds passwords).
fn write_private(path: &Path, text: &str) -> anyhow::Result<()> {
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create(true).truncate(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut options, 0o600);
    let mut f = options
        .open(path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    f.write_all(text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

async fn publish(fleet: &Fleet, file: &PathBuf, sig: Option<&PathBuf>) -> anyhow::Result<ExitCode> {
    let bytes = std::fs::read(file).with_context(|| format!("cannot read {}", file.display()))?;
    let sig_file = sig
        .cloned()
        .unwrap_or_else(|| skillhost_signing::signature_path(file));
    let signature = match std::fs::read_to_string(&sig_file) {
        Ok(s) => Some(s),
        Err(_) if sig.is_none() => None,
        Err(e) => anyhow::bail!("--sig {}: {e}", sig_file.display()),
    };
    let rt = skillhost_runtime::Runtime::new(Default::default())?;
    let published = catalog::publish(fleet, &rt, &bytes, signature.as_deref())
        .await
        .with_context(|| file.display().to_string())?;
    let (entry, word) = match published {
        catalog::Published::Stored(e) => (e, "published"),
        catalog::Published::Unchanged(e) => (e, "already published (unchanged)"),
    };
    println!(
        "{word}: {} {} sha256 {} ({} bytes{})",
        entry.skill,
        entry.version,
        entry.sha256,
        entry.size,
        if entry.signature.is_some() {
            ", signed"
        } else {
            ""
        }
    );
    Ok(ExitCode::SUCCESS)
}

async fn drive(fleet: &Fleet, r: &mut rollout::Rollout) -> anyhow::Result<ExitCode> {
    r.drive(fleet, &mut |l| {
        println!("{l}");
        let _ = std::io::stdout().flush();
    })
    .await?;
    Ok(match r.state {
        State::Completed => ExitCode::SUCCESS,
        _ => {
            println!(
                "rollout {} {}: {}",
                r.id,
                match r.state {
                    State::RolledBack => "rolled back",
                    _ => "stopped",
                },
                r.reason.as_deref().unwrap_or("")
            );
            ExitCode::from(1)
        }
    })
}

fn print_view(v: &view::View) {
    let now = skillhost_fleet::status::now_ms();
    println!(
        "{:<16} {:<14} {:<20} {:>6}  SKILLS",
        "HOST", "PROFILE", "LABELS", "SEEN"
    );
    for h in &v.hosts {
        let labels: Vec<String> = h.labels.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let skills: Vec<String> = h
            .skills
            .iter()
            .map(|(s, a)| format!("{s}@{}", a.as_deref().unwrap_or("-")))
            .collect();
        println!(
            "{:<16} {:<14} {:<20} {:>5.1}s  {}",
            h.id,
            h.profile,
            labels.join(","),
            now.saturating_sub(h.at_ms) as f64 / 1000.0,
            skills.join(" ")
        );
        for (skill, a) in h.applied.iter().filter(|(_, a)| a.reason.is_some()) {
            println!(
                "{:<16} {skill} {}: {}: {}",
                "",
                a.version,
                kebab(&a.state),
                a.reason.as_deref().unwrap_or("")
            );
        }
    }
    for m in &v.lost {
        println!("{:<16} {:<14} LOST (no heartbeat)", m.id, m.profile);
    }
    if !v.goals.is_empty() {
        let count = |s: &str| v.goals.iter().filter(|g| kebab(&g.state) == s).count();
        println!(
            "\ngoals: {} queued, {} running, {} reached, {} failed, {} unassignable (`fleet goals`)",
            count("queued"),
            count("running"),
            count("reached"),
            count("failed"),
            count("unassignable")
        );
    }
    if !v.rollouts.is_empty() {
        println!();
        println!("{:<40} {:<13} {:>6}  REASON", "ROLLOUT", "STATE", "WAVE");
    }
    for r in &v.rollouts {
        println!(
            "{:<40} {:<13} {:>6}  {}",
            r.id,
            kebab(&r.state),
            format!("{}/{}", (r.wave + 1).min(r.waves.len()), r.waves.len()),
            r.reason.as_deref().unwrap_or("")
        );
    }
}

/// A state as its JSON name (`rolled-back`).
fn kebab(v: &impl serde::Serialize) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}
