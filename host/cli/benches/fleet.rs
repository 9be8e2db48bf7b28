//! The fleet, measured with real processes (`cargo bench -p skillhost-cli --bench
//! fleet`; results in docs/benchmarks.md): one nats-server with JetStream and N
//! `skillhost serve --fleet` hosts (half PR2-like, half Little-Helper-like, no skills
//! but the one rolled out, one shared compile cache).
//!
//! 1. Time from `fleet rollout` to every host active, one wave, with the conformance
//!    gate on (one case per host) and off, for each N (`SKILLHOST_BENCH_FLEET=4,16,64`).
//! 2. Rollback: from the controller printing the failed wave to it printing "rolled
//!    back" (every switched host reported back on the old version).
//! 3. NATS traffic per host per minute at rest (the server's /varz counters over 20 s).
//! 4. Goal dispatch: submitted → taken by a host, for a goal that already holds.

// The tests' helpers (they allow their own unused parts).
#[path = "../tests/support/fleet_cli.rs"]
mod fleet_cli;
#[path = "../tests/support/nats.rs"]
mod nats;

use fleet_cli::{fleet, live_hosts as live};
use skillhost_tests::plugin;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

struct Hosts(Vec<Child>);

impl Drop for Hosts {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// `fleet rollout ARGS`, with the time from its start to each line of its output.
fn timed_rollout(url: &str, args: &[&str]) -> (bool, Vec<(f64, String)>) {
    let t = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["fleet", "rollout"])
        .args(args)
        .args(["--fleet", url])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let lines: Vec<(f64, String)> = BufReader::new(child.stdout.take().unwrap())
        .lines()
        .map_while(Result::ok)
        .map(|l| (t.elapsed().as_secs_f64(), l))
        .collect();
    (child.wait().unwrap().success(), lines)
}

fn varz(port: u16) -> serde_json::Value {
    let mut s = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    std::io::Write::write_all(&mut s, b"GET /varz HTTP/1.0\r\nHost: localhost\r\n\r\n").unwrap();
    let mut text = String::new();
    std::io::Read::read_to_string(&mut s, &mut text).unwrap();
    serde_json::from_str(text.split("\r\n\r\n").nth(1).unwrap_or("{}")).unwrap()
}

fn main() {
    let sizes: Vec<usize> = std::env::var("SKILLHOST_BENCH_FLEET")
        .unwrap_or_else(|_| "4,16,64".into())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let dir = std::env::temp_dir().join(format!("skillhost-bench-fleet-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("gate")).unwrap();
    // One case every version passes, run by every host's gate.
    std::fs::write(
        dir.join("gate/versioned.toml"),
        "skill = \"versioned\"\n[[case]]\nname = \"runs\"\nscenario = \"logistics\"\n\
         call = { at = \"WORKSTATION\" }\nexpect = \"success\"\n",
    )
    .unwrap();
    // A gate that refuses version 2 on the Little-Helper-like robots, for the rollback.
    std::fs::create_dir_all(dir.join("strict")).unwrap();
    std::fs::write(
        dir.join("strict/versioned.toml"),
        "skill = \"versioned\"\n[[case]]\nname = \"stays at version 1\"\nscenario = \"logistics\"\n\
         robots = [\"little-helper\"]\ncall = { at = \"WORKSTATION\" }\nexpect = \"success\"\nreason = \"version 1\"\n",
    )
    .unwrap();
    println!("fleet rollouts, real processes (one nats-server, N hosts):");
    for &n in &sizes {
        for gate in [Some("gate"), None, Some("strict")] {
            let name = format!("n{n}-{}", gate.unwrap_or("nogate"));
            // With its monitoring port, for the traffic counters.
            let (port, varz_port) = (nats::free_port(), nats::free_port());
            let store = dir.join(format!("js-{name}"));
            let mut mon = Command::new("nats-server")
                .args([
                    "-js",
                    "-a",
                    "127.0.0.1",
                    "-p",
                    &port.to_string(),
                    "-m",
                    &varz_port.to_string(),
                    "-sd",
                ])
                .arg(&store)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("nats-server (cargo xtask test installs it)");
            nats::wait_for_port(port);
            let url = format!("nats://127.0.0.1:{port}");
            let started = Instant::now();
            let mut hosts = Hosts(Vec::new());
            for i in 0..n {
                let profile = if i % 2 == 0 { "pr2" } else { "little-helper" };
                let mut cmd = Command::new(env!("CARGO_BIN_EXE_skillhost"));
                cmd.args([
                    "serve",
                    "--world",
                    "logistics",
                    "--robot",
                    profile,
                    "--listen",
                    "127.0.0.1:0",
                    "--empty",
                ])
                .arg("--cache")
                .arg(dir.join("cache"))
                .args(["--fleet", &url, "--robot-id", &format!("h{i:03}")])
                .stdout(Stdio::null())
                .stderr(Stdio::null());
                if let Some(g) = gate {
                    cmd.arg("--gate").arg(dir.join(g));
                }
                hosts.0.push(cmd.spawn().unwrap());
            }
            while live(&url) < n {
                assert!(
                    started.elapsed() < Duration::from_secs(600),
                    "hosts did not join"
                );
                std::thread::sleep(Duration::from_millis(500));
            }
            let joined = started.elapsed().as_secs_f64();
            for v in ["versioned_v1", "versioned_v2"] {
                let (code, out, err) = fleet(&url, &["publish", plugin(v).to_str().unwrap()]);
                assert_eq!(code, 0, "{out}{err}");
            }
            let (ok, lines) = timed_rollout(
                &url,
                &["versioned@1.0.0", "--canary", "0", "--waves", "100%"],
            );
            assert!(ok, "{lines:?}");
            let first = lines.last().unwrap().0;
            match gate {
                Some("strict") => {
                    // Canary and half on version 2 first, then the failing wave.
                    let (ok, lines) = timed_rollout(
                        &url,
                        &["versioned@2.0.0", "--canary", "1", "--waves", "50%,100%"],
                    );
                    assert!(!ok, "{lines:?}");
                    let at = |what: &str| {
                        lines
                            .iter()
                            .find(|(_, l)| l.contains(what))
                            .map(|(t, _)| *t)
                            .unwrap()
                    };
                    let failed = at("failed:");
                    let back = at("rolled back");
                    println!(
                        "  N = {n:>3}: rollback of a failed wave (gate refuses on little-helper): {:.2} s from the failure seen to every switched host back",
                        back - failed
                    );
                }
                _ => {
                    let (ok, lines) = timed_rollout(
                        &url,
                        &["versioned@2.0.0", "--canary", "0", "--waves", "100%"],
                    );
                    assert!(ok, "{lines:?}");
                    let second = lines.last().unwrap().0;
                    println!(
                        "  N = {n:>3}, gate {}: joined in {joined:.1} s; rollout to every host active: {first:.2} s (first version, fetched), {second:.2} s (upgrade)",
                        if gate.is_some() { "on " } else { "off" }
                    );
                }
            }
            if gate.is_none() {
                // At rest: heartbeats only.
                let before = varz(varz_port);
                std::thread::sleep(Duration::from_secs(20));
                let after = varz(varz_port);
                let d =
                    |k: &str| after[k].as_f64().unwrap_or(0.0) - before[k].as_f64().unwrap_or(0.0);
                let per_min = 60.0 / 20.0 / n as f64;
                println!(
                    "  N = {n:>3}, at rest: {:.0} messages and {:.1} KiB in, {:.0} messages and {:.1} KiB out per host per minute",
                    d("in_msgs") * per_min,
                    d("in_bytes") * per_min / 1024.0,
                    d("out_msgs") * per_min,
                    d("out_bytes") * per_min / 1024.0
                );
                // Goal dispatch: a goal that already holds, so the run is empty.
                let mut waits = Vec::new();
                for _ in 0..10 {
                    let (code, out, err) =
                        fleet(&url, &["goal", "submit", "(hand-empty)", "--wait"]);
                    assert_eq!(code, 0, "{out}{err}");
                }
                let (_, out, _) = fleet(&url, &["goals", "--json"]);
                let goals: serde_json::Value = serde_json::from_str(&out).unwrap();
                for g in goals.as_array().unwrap() {
                    let (s, t, e) = (
                        g["submitted_ms"].as_f64(),
                        g["started_ms"].as_f64(),
                        g["ended_ms"].as_f64(),
                    );
                    if let (Some(s), Some(t), Some(e)) = (s, t, e) {
                        waits.push((t - s, e - s));
                    }
                }
                waits.sort_by(|a, b| a.0.total_cmp(&b.0));
                let median = waits[waits.len() / 2];
                println!(
                    "  N = {n:>3}: goal dispatch (submitted → taken) median {:.0} ms, to ended {:.0} ms ({} goals)",
                    median.0,
                    median.1,
                    waits.len()
                );
            }
            drop(hosts);
            let _ = mon.kill();
            let _ = mon.wait();
            let _ = std::fs::remove_dir_all(&store);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
