//! Many hosts simulated in one process (`cargo bench -p skillhost-cli --bench
//! fleet_many`; results in docs/benchmarks.md): N lightweight hosts — each a real
//! `Host` with its own registry, simulated robot, run worker and fleet agent (its own
//! NATS connection, heartbeats, watches and goal taker) — sharing one wasmtime engine
//! and one compile cache, against one nats-server. Measures the time from `skillhost
//! fleet rollout` to every host active, gate off (`SKILLHOST_BENCH_MANY=500`).

#[path = "../tests/support/fleet_cli.rs"]
mod fleet_cli;
#[path = "../tests/support/nats.rs"]
mod nats;

use fleet_cli::{fleet, live_hosts};
use skillhost_tests::plugin;

use parking_lot::{Mutex, RwLock};
use skillhost_fleet::FleetOptions;
use skillhost_fleet::agent::{AgentOptions, spawn};
use skillhost_runtime::{CompileCache, Context, ImportPolicy, Runtime, RuntimeConfig};
use skillhost_service::{Host, HostOptions};
use skillhost_sim::{Profile, Scenario, SimRobot};
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

fn cell(profile: &Arc<Profile>, scenario: &Scenario, seed: u64) -> Context {
    Context {
        world: Arc::new(RwLock::new(scenario.world_model(profile))),
        robot: Arc::new(Mutex::new(SimRobot::new(profile.clone(), scenario, seed))),
        cancel: Default::default(),
    }
}

fn rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(0.0, |kib| kib / 1024.0)
}

fn main() {
    let n: usize = std::env::var("SKILLHOST_BENCH_MANY")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(500);
    let dir = std::env::temp_dir().join(format!("skillhost-bench-many-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let rt = Arc::new(Runtime::new(RuntimeConfig::default()).unwrap());
    let cache = CompileCache::open(&dir.join("cache")).unwrap();
    // One compilation per component for all the hosts sharing the engine.
    for v in ["versioned_v1", "versioned_v2"] {
        rt.load_cached(
            &std::fs::read(plugin(v)).unwrap(),
            &ImportPolicy::default(),
            &cache,
        )
        .unwrap();
    }
    let gate_dir = dir.join("gate");
    std::fs::create_dir_all(&gate_dir).unwrap();
    std::fs::write(
        gate_dir.join("versioned.toml"),
        "skill = \"versioned\"\n[[case]]\nname = \"runs\"\nscenario = \"logistics\"\n\
         call = { at = \"WORKSTATION\" }\nexpect = \"success\"\n",
    )
    .unwrap();
    for gate in [false, true] {
        run(n, &rt, &cache, gate.then_some(gate_dir.as_path()));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// N hosts on a fresh server, two rollouts; prints the line.
fn run(n: usize, rt: &Arc<Runtime>, cache: &CompileCache, gate: Option<&Path>) {
    let server = nats::Nats::start(if gate.is_some() { "many-gate" } else { "many" });
    let scenario = Scenario::named("logistics").unwrap();
    let profiles = [
        Arc::new(Profile::named("pr2").unwrap()),
        Arc::new(Profile::named("little-helper").unwrap()),
    ];
    let tokio = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .unwrap();
    let _enter = tokio.enter();
    let t = Instant::now();
    let mut hosts = Vec::new();
    for i in 0..n {
        let profile = &profiles[i % 2];
        let options = HostOptions {
            cache: Some(cache.clone()),
            gate: gate.map(|d| skillhost_service::Gate::load(d, &profile.name).unwrap()),
            ..HostOptions::default()
        };
        let (host, _) = Host::new(
            rt.clone(),
            cell(profile, &scenario, i as u64),
            &profile.name,
            "logistics",
            options,
        )
        .unwrap();
        let agent = AgentOptions {
            fleet: FleetOptions::new(&server.url, format!("sim-{i}")),
            id: format!("s{i:04}"),
            labels: Default::default(),
            url: None,
        };
        spawn(host.clone(), agent, Arc::new(|_line: String| {}));
        hosts.push(host);
    }
    let created = t.elapsed().as_secs_f64();
    let deadline = Instant::now() + Duration::from_secs(600);
    loop {
        let live = live_hosts(&server.url);
        if live >= n {
            break;
        }
        assert!(Instant::now() < deadline, "only {live} of {n} hosts joined");
        std::thread::sleep(Duration::from_millis(500));
    }
    let joined = t.elapsed().as_secs_f64();
    for v in ["versioned_v1", "versioned_v2"] {
        let (code, out, err) = fleet(&server.url, &["publish", plugin(v).to_str().unwrap()]);
        assert_eq!(code, 0, "{out}{err}");
    }
    let mut times = Vec::new();
    for v in ["1.0.0", "2.0.0"] {
        let t = Instant::now();
        let (code, out, err) = fleet(
            &server.url,
            &[
                "rollout",
                &format!("versioned@{v}"),
                "--canary",
                "0",
                "--waves",
                "100%",
            ],
        );
        assert_eq!(code, 0, "{out}{err}");
        times.push(t.elapsed().as_secs_f64());
        let active = hosts
            .iter()
            .filter(|h| {
                h.active_versions()
                    .values()
                    .any(|a| a.as_deref() == Some(v))
            })
            .count();
        assert_eq!(active, n, "{out}");
    }
    println!(
        "{n} simulated hosts in one process (one engine, one compile cache), gate {}: created in {created:.1} s, all joined after {joined:.1} s; \
         rollout to every host active: {:.2} s (first version), {:.2} s (upgrade); resident memory {:.0} MiB ({:.1} MiB a host)",
        if gate.is_some() { "on" } else { "off" },
        times[0],
        times[1],
        rss_mib(),
        rss_mib() / n as f64
    );
    drop(hosts);
    drop(server);
}
