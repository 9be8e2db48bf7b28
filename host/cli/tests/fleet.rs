//! The fleet as an operator runs it: real `nats-server` processes, real `skillhost
//! serve` hosts of both profiles joined with `--fleet`, and `skillhost fleet ...`
//! commands — publish, staged rollouts through each host's conformance gate, automatic
//! and manual rollback, lost hosts, a killed controller resumed from JetStream, a
//! partitioned host catching up.

mod support;

use skillhost_tests::plugin;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use support::fleet_cli::fleet;
use support::nats::{Nats, Proxy};
use support::{Server, active, agent, call, serve_logged, wait_run};

/// A scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    support::scratch("fleet", name)
}

/// The hosts' logs in `dir` (`ID.log`), for a failure's message.
fn logs(dir: &Path) -> String {
    let mut names: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "log"))
        .collect();
    names.sort();
    let mut out = String::new();
    for p in names {
        let text = std::fs::read_to_string(&p).unwrap_or_default();
        out.push_str(&format!("\n--- {} ---\n{text}", p.display()));
    }
    out
}

/// A gate directory with one case for `versioned`: it must report "version 1" on
/// `robots` (none: a case every version passes, on every robot).
fn gate(dir: &Path, robots: Option<&str>) -> PathBuf {
    let g = dir.join("gate");
    std::fs::create_dir_all(&g).unwrap();
    let case = match robots {
        Some(r) => format!(
            "name = \"stays at version 1\"\nscenario = \"logistics\"\nrobots = [\"{r}\"]\n\
             call = {{ at = \"WORKSTATION\" }}\nexpect = \"success\"\nreason = \"version 1\"\n"
        ),
        None => "name = \"runs\"\nscenario = \"logistics\"\ncall = { at = \"WORKSTATION\" }\n\
                 expect = \"success\"\n"
            .to_string(),
    };
    std::fs::write(
        g.join("versioned.toml"),
        format!("skill = \"versioned\"\n[[case]]\n{case}"),
    )
    .unwrap();
    g
}

/// A host `id` of `profile` joined to `fleet`, gated by `gate`, its log in `dir`.
fn host(dir: &Path, fleet: &str, id: &str, profile: &str, gate: &Path) -> Server {
    let cache = dir.join("cache");
    serve_logged(
        profile,
        &[
            "--empty",
            "--cache",
            cache.to_str().unwrap(),
            "--gate",
            gate.to_str().unwrap(),
            "--fleet",
            fleet,
            "--robot-id",
            id,
            "--labels",
            &format!("site=hall-{}", if profile == "pr2" { 1 } else { 2 }),
        ],
        &dir.join(format!("{id}.log")),
    )
}

/// Hosts `(id, profile)` joined to `fleet` and gated by `gate`, once all are live.
fn join(dir: &Path, fleet: &str, ids: &[(&str, &str)], gate: &Path) -> Vec<Server> {
    let hosts = ids
        .iter()
        .map(|(id, profile)| host(dir, fleet, id, profile, gate))
        .collect();
    let ids: Vec<&str> = ids.iter().map(|(id, _)| *id).collect();
    wait_joined(fleet, &ids);
    hosts
}

/// `fleet status --json`.
fn status(url: &str) -> serde_json::Value {
    let (code, out, err) = fleet(url, &["status", "--json"]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

/// `fleet status --json`, or `None` if it failed (a cluster electing its leaders).
fn try_status(url: &str) -> Option<serde_json::Value> {
    let (code, out, _) = fleet(url, &["status", "--json"]);
    (code == 0).then(|| serde_json::from_str(&out).unwrap())
}

/// Waits until `ids` all report a live status.
fn wait_joined(url: &str, ids: &[&str]) {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let Some(s) = try_status(url) else {
            assert!(Instant::now() < deadline, "fleet status never answered");
            continue;
        };
        let live: Vec<&str> = s["hosts"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|h| h["id"].as_str())
            .collect();
        if ids.iter().all(|i| live.contains(i)) {
            return;
        }
        assert!(
            Instant::now() < deadline,
            "not all of {ids:?} joined: {live:?}"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Waits until `cond` holds of the fleet's status.
fn wait_status(
    url: &str,
    what: &str,
    cond: impl Fn(&serde_json::Value) -> bool,
) -> serde_json::Value {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let s = status(url);
        if cond(&s) {
            return s;
        }
        assert!(Instant::now() < deadline, "{what}: {s:#}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn publish(url: &str, name: &str) {
    let (code, out, err) = fleet(url, &["publish", plugin(name).to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
}

/// The rollout of `args`, run to its end: (status, stdout).
fn rollout(url: &str, args: &[&str]) -> (i32, String) {
    let mut a = vec!["rollout"];
    a.extend(args);
    let (code, out, err) = fleet(url, &a);
    assert!(code == 0 || code == 1, "{out}{err}");
    (code, out)
}

/// Publishes both versions of `versioned` and rolls version 1 out to every host in one
/// wave.
fn on_version_1(url: &str) {
    publish(url, "versioned_v1");
    publish(url, "versioned_v2");
    let (code, out) = rollout(
        url,
        &["versioned@1.0.0", "--canary", "0", "--waves", "100%"],
    );
    assert_eq!(code, 0, "{out}");
}

/// A controller rolling version 2 out, a canary first and then `waves`, each waiting
/// `runs_timeout` s for runs that never come (time to kill things), with `extra`
/// options; its stdout is piped.
fn slow_rollout(url: &str, waves: &str, runs_timeout: &str, extra: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["fleet", "rollout", "versioned@2.0.0", "--canary", "1"])
        .args([
            "--waves",
            waves,
            "--wait-runs",
            "1",
            "--runs-timeout",
            runs_timeout,
        ])
        .args(extra)
        .args(["--fleet", url])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap()
}

const TASK: &str = "name = \"v\"\n[[step]]\nskill = \"versioned\"\nat = \"WORKSTATION\"\n";

#[test]
fn a_staged_rollout_reaches_six_hosts_of_both_profiles_with_every_run_on_one_version() {
    let dir = scratch("waves");
    let nats = Nats::start("waves");
    let g = gate(&dir, None);
    let hosts = join(
        &dir,
        &nats.url,
        &[
            ("lh-1", "little-helper"),
            ("lh-2", "little-helper"),
            ("lh-3", "little-helper"),
            ("pr2-1", "pr2"),
            ("pr2-2", "pr2"),
            ("pr2-3", "pr2"),
        ],
        &g,
    );
    publish(&nats.url, "versioned_v1");
    // The same bytes again: a no-op.
    let (code, out, _) = fleet(
        &nats.url,
        &["publish", plugin("versioned_v1").to_str().unwrap()],
    );
    assert!(
        code == 0 && out.contains("already published (unchanged)"),
        "{out}"
    );
    let (code, out) = rollout(
        &nats.url,
        &["versioned@1.0.0", "--canary", "0", "--waves", "100%"],
    );
    assert_eq!(code, 0, "{out}");
    for h in &hosts {
        assert_eq!(active(h, "versioned"), "1.0.0");
    }

    // Runs go on on every host while version 2 rolls out, one wave waiting for a
    // successful run of the new version on each of its hosts.
    publish(&nats.url, "versioned_v2");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let runners: Vec<_> = hosts
        .iter()
        .map(|h| {
            let (url, stop) = (h.url.clone(), stop.clone());
            std::thread::spawn(move || {
                let mut ids = Vec::new();
                while !stop.load(std::sync::atomic::Ordering::SeqCst) {
                    let (st, r) = call(agent().post(format!("{url}/tasks")).send(TASK.as_bytes()));
                    assert_eq!(st, 202, "{r}");
                    ids.push(r["id"].as_u64().unwrap());
                    std::thread::sleep(Duration::from_millis(150));
                }
                ids
            })
        })
        .collect();
    let (code, out) = rollout(
        &nats.url,
        &[
            "versioned@2.0.0",
            "--canary",
            "1",
            "--waves",
            "50%,100%",
            "--wait-runs",
            "1",
            "--runs-timeout",
            "30",
        ],
    );
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    assert_eq!(code, 0, "{out}");
    // Canary, then to half, then to all.
    for (wave, hosts) in [(1, "lh-1"), (2, "lh-2, lh-3"), (3, "pr2-1, pr2-2, pr2-3")] {
        assert!(
            out.contains(&format!("wave {wave}/3: versioned 2.0.0 to {hosts}")),
            "{out}"
        );
        assert!(out.contains(&format!("wave {wave}/3: healthy")), "{out}");
    }
    assert!(
        out.contains("completed: versioned 2.0.0 on 6 host(s)"),
        "{out}"
    );
    for (h, ids) in hosts.iter().zip(runners) {
        assert_eq!(active(h, "versioned"), "2.0.0");
        let ids = ids.join().unwrap();
        assert!(ids.len() >= 3, "runs went on during the rollout");
        for id in ids {
            let run = wait_run(h, id);
            assert_eq!(run["state"], "succeeded", "{run}");
            // One version for the whole run: the one it was pinned to.
            let pinned = run["versions"]["versioned"].as_str().unwrap();
            for step in run["report"]["steps"].as_array().unwrap() {
                assert_eq!(step["version"], pinned, "{run}");
                // The skill itself says which version ran.
                assert!(
                    step["result"]
                        .to_string()
                        .contains(&format!("version {pinned}")),
                    "{run}"
                );
            }
        }
    }
    // Each host says what it applied, with the steps it ran since.
    let s = status(&nats.url);
    for h in s["hosts"].as_array().unwrap() {
        let a = &h["applied"]["versioned"];
        assert_eq!(
            (a["version"].as_str(), a["state"].as_str()),
            (Some("2.0.0"), Some("active")),
            "{h}"
        );
        assert!(
            a["ok_runs"].as_u64().unwrap() >= 1 && a["failed_runs"] == 0,
            "{h}"
        );
    }
    // Every host's events are in the fleet's stream.
    let (code, out, err) = fleet(&nats.url, &["events", "--host", "pr2-3"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.lines()
            .any(|l| l.contains("\"switched\"") && l.contains("\"to\":\"2.0.0\"")),
        "{out}"
    );
    assert!(
        out.lines().all(|l| l.contains("\"host\":\"pr2-3\"")),
        "{out}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_version_that_fails_the_gate_on_one_profile_stops_at_its_first_wave_and_rolls_back() {
    let dir = scratch("gate");
    let nats = Nats::start("gate");
    let g = gate(&dir, Some("little-helper"));
    let hosts = join(
        &dir,
        &nats.url,
        &[
            ("a-pr2", "pr2"),
            ("b-pr2", "pr2"),
            ("c-lh", "little-helper"),
            ("d-lh", "little-helper"),
        ],
        &g,
    );
    publish(&nats.url, "versioned_v1");
    publish(&nats.url, "versioned_v2");
    let (code, out) = rollout(
        &nats.url,
        &["versioned@1.0.0", "--canary", "0", "--waves", "100%"],
    );
    assert_eq!(code, 0, "{out}");

    // Only to the PR2-like robots: it passes there.
    let (code, out) = rollout(&nats.url, &["versioned@2.0.0", "--to", "profile=pr2"]);
    assert_eq!(code, 0, "{out}");
    // Every selected host, each once (hosts heartbeating while they are listed).
    assert!(out.contains("to 2 host(s) in 2 wave(s)"), "{out}");
    assert!(
        out.contains("wave 1/2: versioned 2.0.0 to a-pr2\n")
            && out.contains("wave 2/2: versioned 2.0.0 to b-pr2\n"),
        "{out}"
    );
    let on = |v: &str| {
        hosts
            .iter()
            .map(|h| active(h, "versioned") == v)
            .collect::<Vec<_>>()
    };
    assert_eq!(on("2.0.0"), [true, true, false, false]);
    // An operator's rollback sets them back.
    let (code, out, err) = fleet(&nats.url, &["rollback", "versioned"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("host a-pr2 back on versioned 1.0.0"), "{out}");
    assert_eq!(on("1.0.0"), [true; 4]);

    // To everyone: the canary and the next wave (PR2-like) switch, the first
    // Little-Helper-like host's gate refuses it, and every switched host goes back.
    let (code, out) = rollout(
        &nats.url,
        &["versioned@2.0.0", "--canary", "1", "--waves", "50%,100%"],
    );
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("wave 2/3: healthy"), "{out}");
    assert!(
        out.contains("wave 3/3 failed: host c-lh (little-helper) refused versioned 2.0.0")
            && out.contains("`stays at version 1`"),
        "{out}"
    );
    assert!(out.contains("rolled back"), "{out}");
    assert_eq!(on("1.0.0"), [true; 4], "{out}");
    // The refused version was not left loaded on the host that refused it.
    let (_, list) = call(agent().get(format!("{}/skills", hosts[2].url)).call());
    assert_eq!(list[0]["versions"].as_array().unwrap().len(), 1, "{list}");
    let s = status(&nats.url);
    let last = s["rollouts"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(last["state"], "rolled-back", "{last}");
    assert!(
        last["reason"].as_str().unwrap().contains("little-helper"),
        "{last}"
    );
    // A rollout of something never published is refused before anything changes.
    let (code, _, err) = fleet(&nats.url, &["rollout", "versioned@9.0.0"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("versioned 9.0.0 is not published in the fleet"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Lines of a child's stdout, as they come.
fn lines_of(child: &mut std::process::Child) -> mpsc::Receiver<String> {
    let (tx, rx) = mpsc::channel();
    let out = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for l in BufReader::new(out).lines().map_while(Result::ok) {
            if tx.send(l).is_err() {
                return;
            }
        }
    });
    rx
}

fn wait_line(rx: &mpsc::Receiver<String>, seen: &mut String, want: &str) -> String {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let l = rx
            .recv_timeout(deadline.saturating_duration_since(Instant::now()))
            .unwrap_or_else(|_| panic!("no line with `{want}` in:\n{seen}"));
        seen.push_str(&l);
        seen.push('\n');
        if l.contains(want) {
            return l;
        }
    }
}

#[test]
fn a_killed_host_is_reported_lost_a_killed_controller_is_resumed_and_both_converge() {
    let dir = scratch("faults");
    let nats = Nats::start("faults");
    let g = gate(&dir, None);
    let mut hosts = join(
        &dir,
        &nats.url,
        &[
            ("h1", "pr2"),
            ("h2", "little-helper"),
            ("h3", "pr2"),
            ("h4", "little-helper"),
        ],
        &g,
    );
    on_version_1(&nats.url);

    // Each wave waits 3 s for runs that never come: time to kill things.
    let mut controller = slow_rollout(&nats.url, "50%,100%", "3", &[]);
    let rx = lines_of(&mut controller);
    let mut seen = String::new();
    let first = wait_line(&rx, &mut seen, "rollout ");
    let id = first
        .split_whitespace()
        .nth(1)
        .unwrap()
        .trim_end_matches(':')
        .to_string();
    wait_line(&rx, &mut seen, "wave 2/3: versioned 2.0.0 to h2");
    // The controller dies mid-rollout, and so does a host of the last wave.
    controller.kill().unwrap();
    controller.wait().unwrap();
    let mut h4 = hosts.pop().unwrap();
    h4.child.kill().unwrap();
    h4.child.wait().unwrap();
    drop(h4);
    let s = wait_status(&nats.url, "h4 reported lost", |s| {
        s["lost"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m["id"] == "h4")
    });
    let r = s["rollouts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["id"] == id.as_str())
        .unwrap()
        .clone();
    assert_eq!(
        r["state"], "running",
        "the record outlives its controller: {r}"
    );

    // Another controller carries on from the record; the lost host does not stop it.
    let (code, out, err) = fleet(&nats.url, &["resume", &id]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("resuming rollout") && out.contains("wave 3/3: versioned 2.0.0 to h3, h4"),
        "{out}"
    );
    assert!(out.contains("host h4 lost"), "{out}");
    assert!(
        out.contains("completed: versioned 2.0.0 on 3 host(s) (1 lost: h4"),
        "{out}"
    );
    for h in &hosts {
        assert_eq!(active(h, "versioned"), "2.0.0");
    }
    // Restarted (empty, no state), the lost host converges to its desired version.
    hosts.push(host(&dir, &nats.url, "h4", "little-helper", &g));
    wait_status(&nats.url, "h4 back on 2.0.0", |s| {
        s["lost"].as_array().unwrap().is_empty()
            && s["hosts"]
                .as_array()
                .unwrap()
                .iter()
                .any(|h| h["id"] == "h4" && h["skills"]["versioned"] == "2.0.0")
    });
    assert_eq!(active(&hosts[3], "versioned"), "2.0.0");
    // A host that joins later gets what the completed rollout's rule says.
    hosts.push(host(&dir, &nats.url, "h5", "pr2", &g));
    wait_status(&nats.url, "h5 converged", |s| {
        s["hosts"]
            .as_array()
            .unwrap()
            .iter()
            .any(|h| h["id"] == "h5" && h["skills"]["versioned"] == "2.0.0")
    });
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_host_cut_off_from_nats_keeps_serving_and_catches_up_when_it_is_back() {
    let dir = scratch("partition");
    let nats = Nats::start("partition");
    let g = gate(&dir, None);
    let proxy = Proxy::to(nats.port);
    let near = host(&dir, &nats.url, "near", "pr2", &g);
    let far = host(&dir, &proxy.url, "far", "little-helper", &g);
    wait_joined(&nats.url, &["near", "far"]);
    on_version_1(&nats.url);

    proxy.cut();
    wait_status(&nats.url, "far reported lost", |s| {
        s["lost"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m["id"] == "far")
    });
    // Cut off, it still runs its robot with what it has.
    let (st, r) = call(
        agent()
            .post(format!("{}/tasks", far.url))
            .send(TASK.as_bytes()),
    );
    assert_eq!(st, 202, "{r}");
    let run = wait_run(&far, r["id"].as_u64().unwrap());
    assert_eq!(run["state"], "succeeded", "{run}");
    // The rollout goes on without it (it plans over the live hosts) ...
    let (code, out) = rollout(
        &nats.url,
        &["versioned@2.0.0", "--canary", "0", "--waves", "100%"],
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("completed: versioned 2.0.0 on 1 host(s)"),
        "{out}"
    );
    assert_eq!(active(&near, "versioned"), "2.0.0");
    assert_eq!(active(&far, "versioned"), "1.0.0");
    // ... and the host catches up once the link is back: the completed rollout's rule
    // covers it.
    proxy.heal();
    wait_status(&nats.url, "far caught up", |s| {
        s["hosts"]
            .as_array()
            .unwrap()
            .iter()
            .any(|h| h["id"] == "far" && h["skills"]["versioned"] == "2.0.0")
    });
    let log = std::fs::read_to_string(dir.join("far.log")).unwrap();
    assert!(log.contains("fleet: versioned 2.0.0 active"), "{log}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The published sorting goal: many steps, so a host can be killed while it runs it.
const SORTED: &str = "(and (hand-empty) (forall (?b - box) (and (imply (empty ?b) (at ?b SHELF-1)) \
                      (imply (not (empty ?b)) (at ?b SHELF-2)))))";

/// A host with the skill library (for goals).
fn library_host(dir: &Path, fleet: &str, id: &str, profile: &str) -> Server {
    let cache = dir.join("cache");
    serve_logged(
        profile,
        &[
            "--cache",
            cache.to_str().unwrap(),
            "--fleet",
            fleet,
            "--robot-id",
            id,
        ],
        &dir.join(format!("{id}.log")),
    )
}

fn goal(url: &str, goal: &str, to: &str) -> String {
    let (code, out, err) = fleet(url, &["goal", "submit", goal, "--to", to]);
    assert_eq!(code, 0, "{out}{err}");
    out.split_whitespace().nth(1).unwrap().to_string()
}

#[test]
fn twenty_goals_over_four_hosts_end_once_each_when_a_host_dies_running_one() {
    let dir = scratch("goals");
    let nats = Nats::start("goals");
    // The first host alone takes the long goal, and is killed while it runs it.
    let mut victim = library_host(&dir, &nats.url, "victim", "pr2");
    wait_joined(&nats.url, &["victim"]);
    // For the PR2-like robots only: sorting is what they do reliably (docs/scenarios.md).
    let long = goal(&nats.url, SORTED, "profile=pr2");
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let (_, runs) = call(agent().get(format!("{}/runs", victim.url)).call());
        if runs
            .as_array()
            .unwrap()
            .iter()
            .any(|r| r["state"] == "running")
        {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the victim never ran the goal: {runs}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    victim.child.kill().unwrap();
    victim.child.wait().unwrap();
    let others: Vec<Server> = [
        ("p2", "pr2"),
        ("l1", "little-helper"),
        ("l2", "little-helper"),
    ]
    .iter()
    .map(|(id, p)| library_host(&dir, &nats.url, id, p))
    .collect();
    wait_joined(&nats.url, &["p2", "l1", "l2"]);
    let mut ids = vec![long.clone()];
    // Drives for anyone; the feeder goal (which moves boxes) only for the
    // Little-Helper-like robots, so the PR2-like one sorts the boxes as they started.
    let feasible = [
        ("(robot-at SHELF-1)", "all"),
        ("(robot-at SHELF-2)", "all"),
        ("(robot-at WORKSTATION)", "all"),
        (
            "(and (not (empty FEEDER)) (hand-empty))",
            "profile=little-helper",
        ),
    ];
    for i in 0..17 {
        let (g, to) = feasible[i % feasible.len()];
        ids.push(goal(&nats.url, g, to));
    }
    // One no host can plan, one for a profile no host has.
    let unplannable = goal(&nats.url, "(at BOX-99 SHELF-1)", "all");
    let nobody = goal(&nats.url, "(hand-empty)", "profile=nao");
    ids.extend([unplannable.clone(), nobody.clone()]);
    assert_eq!(ids.len(), 20);

    let deadline = Instant::now() + Duration::from_secs(120);
    let goals =
        loop {
            let (code, out, err) = fleet(&nats.url, &["goals", "--json"]);
            assert_eq!(code, 0, "{err}");
            let goals: serde_json::Value = serde_json::from_str(&out).unwrap();
            if goals.as_array().unwrap().iter().all(|g| {
                ["reached", "failed", "unassignable"].contains(&g["state"].as_str().unwrap())
            }) {
                break goals;
            }
            assert!(
                Instant::now() < deadline,
                "goals did not all end: {goals:#}"
            );
            std::thread::sleep(Duration::from_millis(300));
        };
    let by_id = |id: &str| {
        goals
            .as_array()
            .unwrap()
            .iter()
            .find(|g| g["id"] == id)
            .unwrap()
            .clone()
    };
    // The long goal was taken over from the dead host and reached by another.
    let g = by_id(&long);
    assert_eq!(g["state"], "reached", "{g}");
    assert_ne!(g["host"], "victim", "{g}");
    assert_eq!(g["taken_over_from"], serde_json::json!(["victim"]), "{g}");
    let g = by_id(&unplannable);
    assert_eq!(g["state"], "unassignable", "{g}");
    assert!(
        g["reason"].as_str().unwrap().contains("no entity `BOX-99`"),
        "{g}"
    );
    let g = by_id(&nobody);
    assert_eq!(
        (g["state"].as_str(), g["reason"].as_str()),
        (
            Some("unassignable"),
            Some("no live host matches `profile=nao`")
        )
    );
    let reached: Vec<_> = goals
        .as_array()
        .unwrap()
        .iter()
        .filter(|g| g["state"] == "reached")
        .collect();
    assert_eq!(reached.len(), 18, "{goals:#}");
    let lh = by_id(&ids[4]);
    assert!(lh["host"] == "l1" || lh["host"] == "l2", "{lh}");
    // Each goal ran once on the hosts that lived: one goal run per reached goal, and
    // the run each record names is that host's, reached.
    let mut runs = 0;
    for h in &others {
        let (_, list) = call(agent().get(format!("{}/runs", h.url)).call());
        runs += list
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| r["kind"] == "goal")
            .count();
    }
    assert_eq!(runs, 18, "no goal ran twice");
    for g in reached {
        let host = others
            .iter()
            .zip(["p2", "l1", "l2"])
            .find(|(_, id)| g["host"] == *id)
            .unwrap()
            .0;
        let run = wait_run(host, g["run"].as_u64().unwrap());
        assert_eq!(
            (run["state"].as_str(), run["name"].as_str()),
            (Some("succeeded"), g["goal"].as_str()),
            "{run}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `skillhost fleet ARGS --fleet URL --fleet-creds CREDS`.
fn fleet_as(url: &str, creds: &Path, args: &[&str]) -> (i32, String, String) {
    let mut a: Vec<&str> = args.to_vec();
    a.extend(["--fleet-creds", creds.to_str().unwrap()]);
    fleet(url, &a)
}

#[test]
fn host_credentials_cannot_publish_roll_out_or_read_another_hosts_events() {
    let dir = scratch("auth");
    let creds = dir.join("creds");
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args([
            "fleet",
            "credentials",
            "--out",
            creds.to_str().unwrap(),
            "--hosts",
            "h-a,h-b",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        let mode = std::fs::metadata(creds.join("host-h-a.creds"))
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(mode & 0o077, 0, "credentials are owner-only");
    }
    let nats = Nats::start_with_auth("auth", &creds.join("auth.conf"));
    let operator = creds.join("operator.creds");
    let (code, _, err) = fleet_as(&nats.url, &operator, &["init"]);
    assert_eq!(code, 0, "{err}");
    let g = gate(&dir, None);
    let mut hosts = Vec::new();
    for (id, profile) in [("h-a", "pr2"), ("h-b", "little-helper")] {
        let cache = dir.join("cache");
        let host_creds = creds.join(format!("host-{id}.creds"));
        hosts.push(serve_logged(
            profile,
            &[
                "--empty",
                "--cache",
                cache.to_str().unwrap(),
                "--gate",
                g.to_str().unwrap(),
                "--fleet",
                &nats.url,
                "--robot-id",
                id,
                "--fleet-creds",
                host_creds.to_str().unwrap(),
            ],
            &dir.join(format!("{id}.log")),
        ));
    }
    // With their own credentials the hosts do all a rollout asks of them.
    let v1 = plugin("versioned_v1");
    let (code, out, err) = fleet_as(&nats.url, &operator, &["publish", v1.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    let deadline = Instant::now() + Duration::from_secs(30);
    while status_as(&nats.url, &operator)["hosts"]
        .as_array()
        .unwrap()
        .len()
        < 2
    {
        assert!(Instant::now() < deadline, "hosts did not join");
        std::thread::sleep(Duration::from_millis(100));
    }
    let (code, out, err) = fleet_as(
        &nats.url,
        &operator,
        &[
            "rollout",
            "versioned@1.0.0",
            "--canary",
            "0",
            "--waves",
            "100%",
        ],
    );
    assert_eq!(code, 0, "{out}{err}");
    for h in &hosts {
        assert_eq!(active(h, "versioned"), "1.0.0");
    }
    // Each host shows the fleet on its HTTP API (its console's Fleet view), read with
    // its own credentials: both hosts with the version, and the rollout.
    let deadline = Instant::now() + Duration::from_secs(30);
    let view = loop {
        let (st, v) = call(agent().get(format!("{}/fleet", hosts[0].url)).call());
        assert_eq!(st, 200, "{v}");
        let on_v1 = v["hosts"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|h| h["skills"]["versioned"] == "1.0.0")
            .count();
        if on_v1 == 2 {
            break v;
        }
        assert!(Instant::now() < deadline, "{v}");
        std::thread::sleep(Duration::from_millis(200));
    };
    let rollouts = view["rollouts"].as_array().unwrap();
    assert_eq!(rollouts.len(), 1, "{view}");
    assert_eq!(
        (
            rollouts[0]["spec"]["skill"].as_str(),
            rollouts[0]["state"].as_str()
        ),
        (Some("versioned"), Some("completed")),
        "{view}"
    );
    assert!(view["goals"].as_array().unwrap().is_empty(), "{view}");
    let (_, health) = call(agent().get(format!("{}/health", hosts[1].url)).call());
    assert_eq!(health["fleet"], true, "{health}");
    // A host's credentials are refused everything an operator does.
    let host_a = creds.join("host-h-a.creds");
    let v2 = plugin("versioned_v2");
    for args in [
        vec!["publish", v2.to_str().unwrap()],
        vec!["rollout", "versioned@1.0.0"],
        vec!["events", "--host", "h-b"],
    ] {
        let (code, out, err) = fleet_as(&nats.url, &host_a, &args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(
            err.contains("refused it for these credentials")
                && err.contains("Permissions Violation"),
            "{args:?}: {err}"
        );
    }
    // A wrong password is refused at once, saying so.
    let bad = dir.join("bad.creds");
    std::fs::write(&bad, "operator:not-the-password\n").unwrap();
    let (code, _, err) = fleet_as(&nats.url, &bad, &["status"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("the server refused these credentials (authorization violation)"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn status_as(url: &str, creds: &Path) -> serde_json::Value {
    let (code, out, err) = fleet_as(url, creds, &["status", "--json"]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn a_rollout_completes_when_a_node_of_a_three_node_cluster_is_killed_during_it() {
    let dir = scratch("cluster");
    let mut cluster = support::nats::Cluster::start("cluster", 3);
    // The buckets with three replicas, once JetStream has elected its leader.
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let (code, _, err) = fleet(&cluster.urls, &["init", "--fleet-replicas", "3"]);
        if code == 0 {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the cluster never took the buckets: {err}"
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    let g = gate(&dir, None);
    let hosts = join(
        &dir,
        &cluster.urls,
        &[
            ("c1", "pr2"),
            ("c2", "pr2"),
            ("c3", "little-helper"),
            ("c4", "little-helper"),
        ],
        &g,
    );
    on_version_1(&cluster.urls);

    let mut controller = slow_rollout(&cluster.urls, "50%,100%", "2", &[]);
    let rx = lines_of(&mut controller);
    let mut seen = String::new();
    wait_line(&rx, &mut seen, "wave 1/3: healthy");
    // The first node (every client's first URL) dies mid-rollout.
    cluster.kill(0);
    let status = controller.wait().unwrap();
    while let Ok(l) = rx.recv_timeout(Duration::from_secs(1)) {
        seen.push_str(&l);
        seen.push('\n');
    }
    assert!(status.success(), "{seen}{}", logs(&dir));
    // A host whose server died may miss heartbeats while it fails over (then it is
    // reported lost and converges when back): every host ends on the new version.
    assert!(
        seen.contains("completed: versioned 2.0.0 on "),
        "{seen}{}",
        logs(&dir)
    );
    let deadline = Instant::now() + Duration::from_secs(30);
    for h in &hosts {
        while active(h, "versioned") != "2.0.0" {
            assert!(
                Instant::now() < deadline,
                "{} not on 2.0.0: {seen}{}",
                h.url,
                logs(&dir)
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `skillhost ARGS` (not a fleet command), which must succeed: its stdout.
fn skillhost(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn hosts_that_require_signatures_refuse_an_unsigned_component_from_the_fleet() {
    let dir = scratch("signed");
    let nats = Nats::start("signed");
    let key = dir.join("ops");
    skillhost(&["keygen", key.to_str().unwrap()]);
    let (v1, v2) = (dir.join("versioned_v1.wasm"), dir.join("versioned_v2.wasm"));
    std::fs::copy(plugin("versioned_v1"), &v1).unwrap();
    std::fs::copy(plugin("versioned_v2"), &v2).unwrap();
    // Only version 1 is signed.
    skillhost(&[
        "sign",
        "--key",
        key.with_extension("key").to_str().unwrap(),
        v1.to_str().unwrap(),
    ]);
    let g = gate(&dir, None);
    let cache = dir.join("cache");
    let pubkey = key.with_extension("pub");
    let h = serve_logged(
        "pr2",
        &[
            "--empty",
            "--cache",
            cache.to_str().unwrap(),
            "--gate",
            g.to_str().unwrap(),
            "--require-signed",
            "--trusted-key",
            pubkey.to_str().unwrap(),
            "--fleet",
            &nats.url,
            "--robot-id",
            "signed-1",
        ],
        &dir.join("signed-1.log"),
    );
    wait_joined(&nats.url, &["signed-1"]);
    let (code, out, err) = fleet(&nats.url, &["publish", v1.to_str().unwrap()]);
    assert!(code == 0 && out.contains(", signed)"), "{out}{err}");
    let (code, out, err) = fleet(&nats.url, &["publish", v2.to_str().unwrap()]);
    assert!(code == 0 && !out.contains("signed"), "{out}{err}");
    let (code, out) = rollout(
        &nats.url,
        &["versioned@1.0.0", "--canary", "0", "--waves", "100%"],
    );
    assert_eq!(code, 0, "{out}");
    assert_eq!(active(&h, "versioned"), "1.0.0");
    // The unsigned version is refused before anything reads it; the host keeps 1.0.0.
    let (code, out) = rollout(
        &nats.url,
        &["versioned@2.0.0", "--canary", "0", "--waves", "100%"],
    );
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("host signed-1 (pr2) refused versioned 2.0.0") && out.contains("unsigned"),
        "{out}"
    );
    assert_eq!(active(&h, "versioned"), "1.0.0");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn with_on_lost_stop_a_host_lost_during_its_wave_rolls_the_rollout_back() {
    let dir = scratch("onlost");
    let nats = Nats::start("onlost");
    let g = gate(&dir, None);
    let a = host(&dir, &nats.url, "a", "pr2", &g);
    let mut b = host(&dir, &nats.url, "b", "little-helper", &g);
    wait_joined(&nats.url, &["a", "b"]);
    on_version_1(&nats.url);
    let mut controller = slow_rollout(&nats.url, "100%", "3", &["--on-lost", "stop"]);
    let rx = lines_of(&mut controller);
    let mut seen = String::new();
    wait_line(&rx, &mut seen, "wave 1/2: versioned 2.0.0 to a");
    // The next wave's host dies while the canary's wave waits for runs.
    b.child.kill().unwrap();
    b.child.wait().unwrap();
    let status = controller.wait().unwrap();
    while let Ok(l) = rx.recv_timeout(Duration::from_secs(1)) {
        seen.push_str(&l);
        seen.push('\n');
    }
    assert_eq!(status.code(), Some(1), "{seen}");
    assert!(
        seen.contains("wave 2/2 failed: host b was lost (--on-lost stop)"),
        "{seen}"
    );
    assert!(seen.contains("host a back on versioned 1.0.0"), "{seen}");
    assert_eq!(active(&a, "versioned"), "1.0.0");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_fleet_target_is_held_to_the_skills_import_policy_on_its_host() {
    let dir = scratch("imports");
    let nats = Nats::start("imports");
    let g = gate(&dir, None);
    let h = host(&dir, &nats.url, "imports-1", "pr2", &g);
    wait_joined(&nats.url, &["imports-1"]);
    // On this host `versioned` may import `log` only (it imports `robot` too).
    let (st, e) = call(
        agent()
            .put(format!("{}/skills/versioned/imports", h.url))
            .send_json(serde_json::json!({"allow": ["log"]})),
    );
    assert_eq!(st, 200, "{e}");
    let v1 = plugin("versioned_v1");
    let (code, out, err) = fleet(&nats.url, &["publish", v1.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    let (code, out) = rollout(
        &nats.url,
        &["versioned@1.0.0", "--canary", "0", "--waves", "100%"],
    );
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("host imports-1 (pr2) refused versioned 1.0.0")
            && out.contains("imports `robot`"),
        "{out}"
    );
    assert_eq!(active(&h, "versioned"), serde_json::Value::Null);
    let _ = std::fs::remove_dir_all(&dir);
}
