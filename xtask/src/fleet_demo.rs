//! `cargo xtask fleet-demo`: a local NATS server, four hosts (two PR2-like, two
//! Little-Helper-like), and a staged rollout of a new skill version with a wave that
//! fails the conformance gate on the Little-Helper-like robots and is rolled back.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Child processes killed when the demo ends, however it ends.
struct Processes(Vec<Child>);

impl Drop for Processes {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn free_port() -> Result<u16> {
    Ok(std::net::TcpListener::bind("127.0.0.1:0")?
        .local_addr()?
        .port())
}

/// Runs the demo.
pub fn run(root: &Path) -> Result<()> {
    crate::build_plugins()?;
    crate::system::ensure_nats_server()?;
    crate::step("building the host");
    crate::cargo(
        &["build", "--locked", "--quiet", "-p", "skillhost-cli"],
        &[],
    )?;
    let bin = root.join("target/debug/skillhost");
    let dir = root.join("target/fleet-demo");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("gate"))?;
    // Version 1 reports "version 1"; version 2 reports "version 2": a case that only
    // the Little-Helper-like robots run makes version 2 fail their gate.
    std::fs::write(
        dir.join("gate/versioned.toml"),
        "skill = \"versioned\"\n[[case]]\nname = \"stays at version 1\"\nscenario = \"logistics\"\n\
         robots = [\"little-helper\"]\ncall = { at = \"WORKSTATION\" }\nexpect = \"success\"\n\
         reason = \"version 1\"\n",
    )?;
    let mut procs = Processes(Vec::new());
    let port = free_port()?;
    let url = format!("nats://127.0.0.1:{port}");
    crate::step(&format!("starting nats-server with JetStream at {url}"));
    procs.0.push(
        Command::new("nats-server")
            .args(["-js", "-a", "127.0.0.1", "-p", &port.to_string(), "-sd"])
            .arg(dir.join("js"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .context("cannot start nats-server")?,
    );
    let fleet = |args: &[&str]| -> Result<bool> {
        println!("$ skillhost fleet {}", args.join(" "));
        let status = Command::new(&bin)
            .arg("fleet")
            .args(args)
            .args(["--fleet", &url])
            .status()
            .context("cannot run skillhost")?;
        Ok(status.success())
    };
    let ids = [
        ("a-pr2", "pr2"),
        ("b-pr2", "pr2"),
        ("c-lh", "little-helper"),
        ("d-lh", "little-helper"),
    ];
    crate::step("starting four hosts joined to the fleet (logs in target/fleet-demo/)");
    for (id, profile) in ids {
        let log = std::fs::File::create(dir.join(format!("{id}.log")))?;
        procs.0.push(
            Command::new(&bin)
                .args([
                    "serve",
                    "--world",
                    "logistics",
                    "--robot",
                    profile,
                    "--listen",
                    "127.0.0.1:0",
                ])
                .arg("--gate")
                .arg(dir.join("gate"))
                .args(["--cache"])
                .arg(dir.join("cache"))
                .args(["--fleet", &url, "--robot-id", id])
                .stdout(Stdio::null())
                .stderr(log)
                .spawn()
                .context("cannot start skillhost serve")?,
        );
    }
    wait_for_hosts(&bin, &url, ids.len())?;
    fleet(&["status"])?;
    let plugin =
        |name: &str| -> PathBuf { root.join(format!("target/wasm32-wasip2/guest/{name}.wasm")) };
    crate::step("publishing two versions of the `versioned` skill");
    for v in ["versioned_v1", "versioned_v2"] {
        if !fleet(&["publish", &plugin(v).display().to_string()])? {
            bail!("publishing {v} failed");
        }
    }
    crate::step("version 1 to every host, in one wave");
    if !fleet(&[
        "rollout",
        "versioned@1.0.0",
        "--canary",
        "0",
        "--waves",
        "100%",
    ])? {
        bail!("the first rollout failed");
    }
    crate::step("version 2 to the PR2-like robots only: their gate passes it");
    if !fleet(&["rollout", "versioned@2.0.0", "--to", "profile=pr2"])? {
        bail!("the PR2 rollout failed");
    }
    crate::step("the operator rolls it back");
    fleet(&["rollback", "versioned"])?;
    crate::step(
        "version 2 to everyone: canary, then half, then the rest — the Little-Helper-like \
         robots' gate refuses it, and every switched host goes back to version 1",
    );
    if fleet(&[
        "rollout",
        "versioned@2.0.0",
        "--canary",
        "1",
        "--waves",
        "50%,100%",
    ])? {
        bail!("the failing rollout completed: the gate did not stop it");
    }
    fleet(&["status"])?;
    crate::step("a goal for whichever host can plan it");
    fleet(&["goal", "submit", "(robot-at SHELF-1)", "--wait"])?;
    crate::step("the fleet's events of one host");
    println!("$ skillhost fleet events --host c-lh (last lines)");
    let out = Command::new(&bin)
        .args(["fleet", "events", "--host", "c-lh", "--fleet", &url])
        .output()?;
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    for l in &lines[lines.len().saturating_sub(5)..] {
        println!("{l}");
    }
    eprintln!("    fleet demo done: hosts' logs in {}", dir.display());
    Ok(())
}

fn wait_for_hosts(bin: &Path, url: &str, n: usize) -> Result<()> {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let out = Command::new(bin)
            .args(["fleet", "status", "--json", "--fleet", url])
            .output()?;
        if out.status.success() {
            let v: serde_json::Value = serde_json::from_slice(&out.stdout)?;
            if v["hosts"].as_array().map_or(0, Vec::len) >= n {
                return Ok(());
            }
        }
        if Instant::now() > deadline {
            bail!("the hosts did not join within 120 s (see target/fleet-demo/*.log)");
        }
        std::thread::sleep(Duration::from_millis(300));
    }
}
