//! `skillhost serve --state DIR` under `kill -9`: a real server process killed at random
//! moments of goal runs and restarted on the same directory, again and again.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};
use support::{Server, agent, call, serve_logged, serve_robot, wait_run};

/// Two goals the PR2-like robot can reach one after the other, for ever: BOX-1 to
/// SHELF-1 and back to the workstation.
const GOALS: [&str; 2] = [
    "(and (at BOX-1 SHELF-1) (hand-empty))",
    "(and (at BOX-1 WORKSTATION) (hand-empty))",
];

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skillhost-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn start(state: &Path, cache: &Path) -> Server {
    serve_robot(
        "pr2",
        &[
            "--state",
            state.to_str().unwrap(),
            "--cache",
            cache.to_str().unwrap(),
        ],
    )
}

fn get(s: &Server, path: &str) -> serde_json::Value {
    let (status, v) = call(agent().get(format!("{}{path}", s.url)).call());
    assert_eq!(status, 200, "{path}: {v}");
    v
}

/// `skillhost state check DIR`: (exit code, output).
fn check(state: &Path) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["state", "check", state.to_str().unwrap()])
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.code().unwrap_or(-1), text)
}

/// The revision `state check` reports.
fn checked_revision(text: &str) -> u64 {
    let after = text.split("revision ").nth(1).expect("a revision");
    after
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

/// (name, active version) of every skill.
fn skills(s: &Server) -> Vec<(String, String)> {
    get(s, "/skills")
        .as_array()
        .unwrap()
        .iter()
        .map(|k| {
            (
                k["name"].as_str().unwrap().to_string(),
                k["active"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect()
}

/// A small deterministic generator (xorshift64*), so that a failure can be re-run
/// with the same kill points.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: u64) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) % n
    }
}

#[test]
fn killed_at_random_moments_the_host_carries_on_from_its_last_committed_state() {
    let kills: usize = std::env::var("SKILLHOST_KILLS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(12);
    let seed = std::env::var("SKILLHOST_KILL_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(7);
    let mut rng = Rng(seed | 1);
    let (state, cache) = (temp("state"), temp("state-cache"));
    let mut s = start(&state, &cache);
    let library = skills(&s);
    assert_eq!(library.len(), 8, "{library:?}");
    let a = agent();
    // How long one goal run takes here (the simulator runs faster than real time):
    // the kills fall within that, so most land mid-run.
    let t = Instant::now();
    let (st, r) = call(
        a.post(format!("{}/goals", s.url))
            .send_json(serde_json::json!({ "goal": GOALS[1] })),
    );
    assert_eq!(st, 202, "{r}");
    let first = r["id"].as_u64().unwrap();
    while ["queued", "running"].contains(
        &get(&s, &format!("/runs/{first}"))["state"]
            .as_str()
            .unwrap(),
    ) {
        assert!(t.elapsed() < Duration::from_secs(120), "the first run ends");
        std::thread::sleep(Duration::from_millis(1));
    }
    assert_eq!(get(&s, &format!("/runs/{first}"))["state"], "succeeded");
    // Half of it: later runs are quicker than the first (warm caches).
    let span = (t.elapsed().as_micros() as u64 / 2).max(1000);
    let mut goal = 0;
    // The run the host was busy with when it was killed, if it did not end.
    let mut interrupted: Option<u64> = None;
    let mut outcomes = (0, 0); // (ended before the kill, interrupted)
    for k in 0..kills {
        // Carry on: resume what was interrupted, else the next goal.
        let id = match interrupted.take() {
            Some(old) => {
                let (st, r) = call(a.post(format!("{}/runs/{old}/resume", s.url)).send_empty());
                assert_eq!(st, 202, "resume {old}: {r}");
                r["id"].as_u64().unwrap()
            }
            None => {
                let (st, r) = call(
                    a.post(format!("{}/goals", s.url))
                        .send_json(serde_json::json!({ "goal": GOALS[goal % 2] })),
                );
                assert_eq!(st, 202, "{r}");
                r["id"].as_u64().unwrap()
            }
        };
        // Watch the revisions the host serves until the kill: each was committed.
        let kill_at = Instant::now() + Duration::from_micros(rng.below(span));
        let mut seen = 0;
        loop {
            seen = seen.max(get(&s, "/world")["revision"].as_u64().unwrap());
            if Instant::now() >= kill_at {
                break;
            }
        }
        s.child.kill().unwrap(); // SIGKILL
        s.child.wait().unwrap();

        // Offline: the stored world is its base plus whole transactions, no half one.
        let (code, text) = check(&state);
        assert_eq!(code, 0, "kill {k}: {text}");
        let stored = checked_revision(&text);
        assert!(
            stored >= seen,
            "kill {k}: revision {seen} was served, {stored} stored"
        );

        // Restarted: the same world, the same skills; the run ended or is interrupted.
        s = start(&state, &cache);
        assert_eq!(get(&s, "/world")["revision"].as_u64(), Some(stored));
        assert_eq!(skills(&s), library, "kill {k}: the registry is restored");
        let run = get(&s, &format!("/runs/{id}"));
        match run["state"].as_str().unwrap() {
            "interrupted" => {
                interrupted = Some(id);
                outcomes.1 += 1;
            }
            "succeeded" => {
                goal += 1;
                outcomes.0 += 1;
            }
            other => panic!("kill {k}: run {id} is {other}: {run}"),
        }
        for r in get(&s, "/runs").as_array().unwrap() {
            assert!(
                !["queued", "running"].contains(&r["state"].as_str().unwrap()),
                "after a restart nothing is under way: {r}"
            );
        }
    }
    // Finally the last interrupted goal is resumed to its end: it replans from the
    // restored world and reaches the goal.
    if let Some(old) = interrupted {
        let (st, r) = call(a.post(format!("{}/runs/{old}/resume", s.url)).send_empty());
        assert_eq!(st, 202, "{r}");
        // An interrupted run resumes once.
        let (st, again) = call(a.post(format!("{}/runs/{old}/resume", s.url)).send_empty());
        assert_eq!(
            (st, again["error"]["code"].as_str()),
            (409, Some("already-resumed")),
            "{again}"
        );
        let run = wait_run(&s, r["id"].as_u64().unwrap());
        assert_eq!(
            run["state"], "succeeded",
            "the resumed goal is reached: {run}"
        );
        assert_eq!(run["resumes"].as_u64(), Some(old));
    }
    // The event log kept the restarts.
    let log = get(&s, "/events/log?limit=10000");
    let starts = log
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["event"]["type"] == "started")
        .count();
    assert_eq!(starts, kills + 1, "one start per (re)start");
    assert!(outcomes.1 > 0, "some kills landed mid-run: {outcomes:?}");
    eprintln!(
        "{kills} kills (seed {seed}, within {span} µs of a submit): {} after the run ended, \
         {} mid-run; every restart consistent",
        outcomes.0, outcomes.1
    );
    drop(s);
    let _ = std::fs::remove_dir_all(&state);
    let _ = std::fs::remove_dir_all(&cache);
}

#[test]
fn a_state_directory_of_another_robot_or_a_bad_snapshot_is_refused_with_the_reason() {
    let state = temp("state-mismatch");
    drop(serve_robot(
        "pr2",
        &["--state", state.to_str().unwrap(), "--empty", "--no-cache"],
    ));
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["serve", "--world", "logistics", "--robot", "little-helper"])
        .args([
            "--listen",
            "127.0.0.1:0",
            "--state",
            state.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("made for the pr2") && err.contains("another --state"),
        "{err}"
    );

    let bad = state.join("bad-world.json");
    std::fs::write(&bad, r#"{"kinds": {}, "entities": [{"id": "X", "kind": "dragon", "pose": {"rotation": [0,0,0,1], "translation": [0,0,0]}, "size": [1,1,1], "attributes": {}}], "relations": [], "revision": 3}"#).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["serve", "--world", "logistics", "--robot", "pr2"])
        .args([
            "--listen",
            "127.0.0.1:0",
            "--load-world",
            bad.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("bad-world.json") && err.contains("dragon"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&state);
}

#[test]
fn an_exported_world_starts_another_host_where_the_first_one_was() {
    let s = serve_robot("pr2", &["--no-cache", "--empty"]);
    // Change the world through the API's only writer: none without skills — so export,
    // edit the snapshot like an operator would, and load it.
    let snapshot = temp("snapshot");
    std::fs::create_dir_all(&snapshot).unwrap();
    let file = snapshot.join("world.json");
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args([
            "world",
            "export",
            "-o",
            file.to_str().unwrap(),
            "--host",
            &s.url,
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut w: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let entities = w["entities"].as_array_mut().unwrap();
    let before = entities.len();
    entities.retain(|e| e["id"] != "BOX-4");
    std::fs::write(&file, w.to_string()).unwrap();
    drop(s);

    let s = serve_robot(
        "pr2",
        &[
            "--no-cache",
            "--empty",
            "--load-world",
            file.to_str().unwrap(),
        ],
    );
    let world = get(&s, "/world/snapshot");
    let ids: Vec<&str> = world["entities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids.len(), before - 1);
    assert!(!ids.contains(&"BOX-4") && ids.contains(&"BOX-1"));
    assert_eq!(world["revision"], w["revision"]);
    let _ = std::fs::remove_dir_all(&snapshot);
}

#[test]
fn with_signatures_required_a_restart_does_not_restore_unsigned_components() {
    let state = temp("state-signed");
    let s = serve_robot(
        "pr2",
        &["--state", state.to_str().unwrap(), "--empty", "--no-cache"],
    );
    let component = std::fs::read(skillhost_tests::plugin("versioned_v1")).unwrap();
    let (st, _) = call(
        agent()
            .post(format!("{}/skills", s.url))
            .send(&component[..]),
    );
    assert_eq!(st, 201);
    assert_eq!(skills(&s).len(), 1);
    drop(s);
    let key = state.join("ops");
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["keygen", key.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let public = key.with_extension("pub");
    let s = serve_robot(
        "pr2",
        &[
            "--state",
            state.to_str().unwrap(),
            "--empty",
            "--no-cache",
            "--require-signed",
            "--trusted-key",
            public.to_str().unwrap(),
        ],
    );
    assert!(skills(&s).is_empty(), "the unsigned component stays out");
    drop(s);
    let _ = std::fs::remove_dir_all(&state);
}

#[test]
fn one_damaged_row_is_quarantined_the_host_starts_and_state_check_names_it() {
    let state = temp("state-quarantine");
    let cache = temp("state-quarantine-cache");
    let s = start(&state, &cache);
    let before = get(&s, "/world");
    assert!(before.to_string().contains("BOX-2"));
    drop(s);
    // What a NaN pose left in the rows before the world model refused them: `null`.
    let db = rusqlite::Connection::open(state.join("state.sqlite3")).unwrap();
    let body: String = db
        .query_row("SELECT body FROM entities WHERE id = 'BOX-2'", [], |r| {
            r.get(0)
        })
        .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&body).unwrap();
    *v.pointer_mut("/pose/translation/0").unwrap() = serde_json::Value::Null;
    db.execute(
        "UPDATE entities SET body = ?1 WHERE id = 'BOX-2'",
        [v.to_string()],
    )
    .unwrap();
    drop(db);

    let (code, text) = check(&state);
    assert_ne!(code, 0, "{text}");
    assert!(text.contains("entities row `BOX-2`"), "{text}");

    // The host starts anyway, says what it left out, and serves the rest.
    let log = state.join("serve.log");
    let s = serve_logged(
        "pr2",
        &[
            "--state",
            state.to_str().unwrap(),
            "--cache",
            cache.to_str().unwrap(),
        ],
        &log,
    );
    let world = get(&s, "/world");
    let ids = world.to_string();
    assert!(!ids.contains("\"BOX-2\""), "BOX-2 left out");
    assert!(ids.contains("\"BOX-1\"") && ids.contains("\"SHELF-1\""));
    let (status, _) = call(agent().get(format!("{}/health", s.url)).call());
    assert_eq!(status, 200);
    drop(s);
    let log = std::fs::read_to_string(&log).unwrap();
    assert!(
        log.contains("world row NOT restored (quarantined): entities row `BOX-2`"),
        "{log}"
    );
    let _ = std::fs::remove_dir_all(&state);
    let _ = std::fs::remove_dir_all(&cache);
}

#[test]
fn a_refused_upload_leaves_no_component_in_the_state_directory() {
    let state = temp("state-refused");
    let cache = temp("state-refused-cache");
    let s = start(&state, &cache);
    let components = || -> i64 {
        rusqlite::Connection::open(state.join("state.sqlite3"))
            .unwrap()
            .query_row("SELECT count(*) FROM components", [], |r| r.get(0))
            .unwrap()
    };
    let shipped = components();
    let upload = |name: &str, query: &str| {
        let bytes = std::fs::read(skillhost_tests::plugin(name)).unwrap();
        call(
            agent()
                .post(format!("{}/skills{query}", s.url))
                .send(&bytes[..]),
        )
    };
    let (st, e) = upload("versioned_v2", "?activate=true");
    assert_eq!(st, 201, "{e}");
    assert_eq!(components(), shipped + 1);
    // An older version, to be activated without `allow-downgrade`: refused, and its
    // bytes are not kept.
    let (st, e) = upload("versioned_v1", "?activate=true");
    assert_eq!(st, 409, "{e}");
    assert_eq!(components(), shipped + 1, "{e}");
    // The same bytes again: refused as an existing version, but still referenced by
    // the registry, so they stay.
    let (st, e) = upload("versioned_v2", "");
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (409, Some("version-exists"))
    );
    assert_eq!(components(), shipped + 1);
    drop(s);
    let (code, text) = check(&state);
    assert_eq!(code, 0, "{text}");
    let _ = std::fs::remove_dir_all(&state);
    let _ = std::fs::remove_dir_all(&cache);
}
