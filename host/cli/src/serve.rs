//! `skillhost serve`: the long-running host with its HTTP/JSON API (docs/service.md).

use crate::library::LibraryArgs;
use crate::sim::Cell;
use anyhow::Context as _;
use skillhost_registry::LoadOptions;
use skillhost_runtime::{CompileCache, ImportPolicy, Runtime};
use skillhost_service::{Gate, Host, HostOptions, router};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

/// Arguments of `skillhost serve`.
#[derive(clap::Args)]
pub struct Args {
    /// The scenario: a file, or a shipped name (logistics, rotor-caps).
    #[arg(long)]
    world: String,
    /// The robot profile: pr2, little-helper, or a profile file.
    #[arg(long, default_value = "pr2")]
    robot: String,
    /// Address to listen on (loopback by default; the API has no authentication).
    #[arg(long, default_value = "127.0.0.1:7878")]
    listen: SocketAddr,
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

/// Runs `skillhost serve` until interrupted.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let rt = Arc::new(Runtime::new(Default::default())?);
    let cell = Cell::new(&args.world, &args.robot, args.seed)?;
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
        *cell.ctx.world.write().unwrap_or_else(|p| p.into_inner()) = world;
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
    let options = HostOptions {
        trusted,
        cache,
        gate,
        max_upload: args.max_upload,
        state,
        replace_world: args.load_world.is_some(),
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
    if !args.empty && !host.registry_was_stored() {
        let dir = args.library.dir();
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .with_context(|| format!("cannot list the skill library {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "wasm"))
            .collect();
        files.sort();
        for f in files {
            let bytes =
                std::fs::read(&f).with_context(|| format!("cannot read {}", f.display()))?;
            let signature = std::fs::read_to_string(skillhost_signing::signature_path(&f)).ok();
            if let Err(e) = host.check_signature(&bytes, signature.as_deref()) {
                eprintln!("skipped {}: {}", f.display(), e.message);
                continue;
            }
            host.keep_component(&bytes, signature.as_deref())
                .map_err(|e| anyhow::anyhow!("{}", e.message))?;
            // With a conformance gate a version activates only once it passed.
            let gated = host.gate.is_some();
            let opts = LoadOptions {
                no_auto_activate: gated,
                ..LoadOptions::default()
            };
            match host
                .registry
                .load(&rt, &bytes, &ImportPolicy::default(), opts)
            {
                Ok(l) => {
                    eprintln!(
                        "loaded {} {}{}",
                        l.skill,
                        l.version,
                        if l.cached { " (cached)" } else { "" }
                    );
                    host.registry_changed(skillhost_service::Event::Loaded {
                        skill: l.skill.clone(),
                        version: l.version.clone(),
                        active: l.active,
                    })
                    .map_err(|e| anyhow::anyhow!("{}", e.message))?;
                    if gated {
                        let v = semver::Version::parse(&l.version)?;
                        match host.activate_checked(&l.skill, &v) {
                            Ok(_) => {
                                eprintln!("  {} {}: conformance gate passed", l.skill, l.version)
                            }
                            Err(e) => eprintln!(
                                "  {} {}: not activated: {}",
                                l.skill, l.version, e.message
                            ),
                        }
                    }
                }
                Err(e) => eprintln!("skipped {}: {e}", f.display()),
            }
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
    tokio.block_on(async {
        let listener = tokio::net::TcpListener::bind(args.listen)
            .await
            .with_context(|| format!("cannot listen on {}", args.listen))?;
        let addr = listener.local_addr()?;
        println!(
            "skillhost serving {} on {} at http://{addr}",
            cell.profile.name, cell.scenario.name
        );
        // After the line above, which clients read to find the address.
        if let Some(dir) = &args.watch {
            skillhost_service::watch(host.clone(), dir.clone(), |line| println!("{line}"));
        }
        axum::serve(listener, router(host.clone()))
            .with_graceful_shutdown(async {
                let _ = tokio::signal::ctrl_c().await;
            })
            .await
            .context("the server stopped")
    })?;
    Ok(ExitCode::SUCCESS)
}
