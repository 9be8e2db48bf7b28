//! `skillhost serve` and its client commands, as an operator uses them: a real server
//! process on a free loopback port, real components uploaded over HTTP.

mod support;

use skillhost_tests::plugin;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;
use support::{active, agent, call, client, serve, wait_run};

#[test]
fn the_host_serves_versions_runs_and_events_and_refuses_bad_requests_with_json_errors() {
    let s = serve(&["--max-upload", "400000"]);
    let a = agent();
    let (status, health) = call(a.get(format!("{}/health", s.url)).call());
    assert_eq!(
        (status, health["status"].as_str(), health["skills"].as_u64()),
        (200, Some("ok"), Some(8))
    );

    // Follow the events from here on.
    let mut follower = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["events", "--host", &s.url])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));

    // Two versions through the CLI client; the second activated.
    let v1 = plugin("versioned_v1");
    let v2 = plugin("versioned_v2");
    let (code, out, err) = client(&s, &["skill", "load", v1.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"version\": \"1.0.0\""), "{out}");
    assert_eq!(client(&s, &["skill", "load", v2.to_str().unwrap()]).0, 0);
    assert_eq!(active(&s, "versioned"), "1.0.0");
    let (code, out, _) = client(&s, &["skill", "activate", "versioned", "2.0.0"]);
    assert_eq!(code, 0);
    assert!(out.contains("\"from\": \"1.0.0\""), "{out}");
    assert_eq!(active(&s, "versioned"), "2.0.0");

    // Rejected uploads change nothing; each error is JSON with a code.
    let before = call(a.get(format!("{}/skills", s.url)).call()).1;
    let upload = |bytes: Vec<u8>| call(a.post(format!("{}/skills", s.url)).send(&bytes[..]));
    let (st, e) = upload(b"garbage".to_vec());
    assert_eq!((st, e["error"]["code"].as_str()), (422, Some("rejected")));
    let (st, e) = upload(std::fs::read(plugin("not-a-skill")).unwrap());
    assert_eq!((st, e["error"]["code"].as_str()), (422, Some("rejected")));
    let (st, e) = upload(std::fs::read(&v2).unwrap());
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (409, Some("version-exists"))
    );
    let (st, _) = call(
        a.put(format!("{}/skills/versioned/imports", s.url))
            .send_json(serde_json::json!({"allow": ["log"]})),
    );
    assert_eq!(st, 200);
    let (st, e) = upload(std::fs::read(&v1).unwrap());
    assert_eq!(st, 422);
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap()
            .contains("imports `robot`"),
        "{e}"
    );
    let (st, e) = upload(vec![0; 500_000]);
    assert_eq!((st, e["error"]["code"].as_str()), (413, Some("too-large")));
    assert_eq!(
        call(a.get(format!("{}/skills", s.url)).call()).1,
        before,
        "nothing changed"
    );

    // Other API errors.
    let (st, e) = call(
        a.post(format!("{}/skills/nothing/rollback", s.url))
            .send_empty(),
    );
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (404, Some("unknown-skill"))
    );
    let (st, e) = call(a.get(format!("{}/runs/999", s.url)).call());
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (404, Some("unknown-run"))
    );
    let (st, e) = call(
        a.post(format!("{}/skills/versioned/activate", s.url))
            .header("content-type", "application/json")
            .send("{not json"),
    );
    assert_eq!((st, e["error"]["code"].as_str()), (400, Some("malformed")));
    let (st, e) = call(
        a.post(format!("{}/tasks", s.url))
            .send("name = \"t\"\n[[step]]\nskill = \"fly\"\n"),
    );
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (422, Some("invalid-task")),
        "{e}"
    );
    let (st, e) = call(a.post(format!("{}/tasks", s.url)).send("name = \n"));
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (400, Some("malformed")),
        "{e}"
    );
    let (code, _, err) = client(&s, &["skill", "unload", "versioned", "2.0.0"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("error (409)") && err.contains("active version"),
        "{err}"
    );

    // A task run through the client, pinned to the versions active when it started.
    let kanban = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/tasks/kanban.toml"
    );
    let (code, out, err) = client(&s, &["task", "submit", kanban]);
    assert_eq!(code, 0, "{err}");
    let id: serde_json::Value = serde_json::from_str(&out).unwrap();
    let run = wait_run(&s, id["id"].as_u64().unwrap());
    assert_eq!(run["state"], "succeeded", "{run}");
    assert_eq!(run["versions"]["versioned"], "2.0.0");
    assert_eq!(run["report"]["steps"].as_array().unwrap().len(), 7);
    // A goal run.
    let (st, g) = call(
        a.post(format!("{}/goals", s.url))
            .send_json(serde_json::json!({"goal": "(hand-empty)"})),
    );
    assert_eq!(st, 202);
    assert_eq!(
        wait_run(&s, g["id"].as_u64().unwrap())["state"],
        "succeeded"
    );

    // The follower saw the switch, the run and its steps.
    drop(s);
    let mut lines = Vec::new();
    for line in BufReader::new(follower.stdout.take().unwrap()).lines() {
        match line {
            Ok(l) => lines.push(l),
            Err(_) => break,
        }
    }
    let _ = follower.wait();
    let all = lines.join("\n");
    for want in [
        r#""type":"loaded""#,
        r#""type":"rejected""#,
        r#""type":"switched""#,
        r#""state":"running""#,
        r#""type":"step""#,
        r#""state":"succeeded""#,
    ] {
        assert!(all.contains(want), "{want} not in\n{all}");
    }
}

#[test]
fn runs_keep_one_version_start_to_end_while_versions_swap_under_load() {
    let s = serve(&["--empty"]);
    let a = agent();
    for v in ["versioned_v1", "versioned_v2"] {
        let (st, _) = call(
            a.post(format!("{}/skills", s.url))
                .send(&std::fs::read(plugin(v)).unwrap()[..]),
        );
        assert_eq!(st, 201);
    }
    let (_, health) = call(a.get(format!("{}/health", s.url)).call());
    // Which version was active from each generation on, as the switches answered.
    let mut active_from = vec![(health["generation"].as_u64().unwrap(), "1.0.0".to_string())];
    let task = "name = \"versioned-thrice\"\n".to_string()
        + &"[[step]]\nskill = \"versioned\"\nat = \"WORKSTATION\"\n".repeat(3);
    let url = s.url.clone();
    let submitter = std::thread::spawn(move || {
        let a = agent();
        (0..40)
            .map(|_| {
                let (st, r) = call(a.post(format!("{url}/tasks")).send(task.as_bytes()));
                assert_eq!(st, 202, "{r}");
                std::thread::sleep(Duration::from_millis(3));
                r["id"].as_u64().unwrap()
            })
            .collect::<Vec<u64>>()
    });
    for i in 0..30 {
        let (st, sw) = if i % 2 == 0 {
            call(
                a.post(format!("{}/skills/versioned/activate", s.url))
                    .send_json(serde_json::json!({"version": "2.0.0"})),
            )
        } else {
            call(
                a.post(format!("{}/skills/versioned/rollback", s.url))
                    .send_empty(),
            )
        };
        assert_eq!(st, 200, "{sw}");
        active_from.push((
            sw["generation"].as_u64().unwrap(),
            sw["to"].as_str().unwrap().to_string(),
        ));
        std::thread::sleep(Duration::from_millis(4));
    }
    let ids = submitter.join().unwrap();
    let mut used = std::collections::BTreeSet::new();
    for id in ids {
        let run = wait_run(&s, id);
        assert_eq!(
            run["state"], "succeeded",
            "no run failed because of a swap: {run}"
        );
        let pinned = run["versions"]["versioned"].as_str().unwrap();
        // Every step ran the version the run pinned...
        for step in run["report"]["steps"].as_array().unwrap() {
            assert_eq!(step["version"], pinned, "run {id}");
        }
        // ... which was the one active when the run started.
        let g = run["generation"].as_u64().unwrap();
        let expected = &active_from
            .iter()
            .rev()
            .find(|(from, _)| *from <= g)
            .unwrap()
            .1;
        assert_eq!(pinned, expected, "run {id} at generation {g}");
        used.insert(pinned.to_string());
    }
    assert_eq!(used.len(), 2, "runs used both versions: {used:?}");
}

#[test]
fn watch_loads_rebuilt_components_as_new_versions_and_reports_rejections() {
    let dir = std::env::temp_dir().join(format!("skillhost-watch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut s = serve(&["--empty", "--watch", dir.to_str().unwrap()]);
    let mut lines = BufReader::new(s.child.stdout.take().unwrap()).lines();
    let mut next = || lines.next().unwrap().unwrap();
    let file = dir.join("versioned.wasm");
    std::fs::copy(plugin("versioned_v1"), &file).unwrap();
    assert!(next().starts_with("watch: loaded versioned 1.0.0 from"));
    // A rebuild with the same version: a development build of it, active. (Other
    // bytes, the same code: a custom section appended, as a new build would differ.)
    std::thread::sleep(Duration::from_millis(1100));
    let mut rebuilt = std::fs::read(plugin("versioned_v1")).unwrap();
    rebuilt.extend([0x00, 0x09, 0x07]);
    rebuilt.extend(b"rebuild");
    rebuilt.push(0x01);
    std::fs::write(&file, rebuilt).unwrap();
    assert!(next().starts_with("watch: loaded versioned 1.0.0+dev.1 from"));
    assert_eq!(active(&s, "versioned"), "1.0.0+dev.1");
    // A run records the development build it ran, not the descriptor's version.
    let (st, r) =
        call(agent().post(format!("{}/tasks", s.url)).send(
            "name = \"t\"\n[[step]]\nskill = \"versioned\"\nat = \"WORKSTATION\"\n".as_bytes(),
        ));
    assert_eq!(st, 202, "{r}");
    let run = wait_run(&s, r["id"].as_u64().unwrap());
    assert_eq!(run["versions"]["versioned"], "1.0.0+dev.1", "{run}");
    assert_eq!(run["report"]["steps"][0]["version"], "1.0.0+dev.1", "{run}");
    std::fs::copy(plugin("versioned_v2"), dir.join("versioned-2.wasm")).unwrap();
    assert!(next().starts_with("watch: loaded versioned 2.0.0 from"));
    std::fs::write(dir.join("broken.wasm"), b"\0asm broken").unwrap();
    let line = next();
    assert!(
        line.starts_with("watch: rejected ") && line.contains("broken.wasm"),
        "{line}"
    );
    assert_eq!(
        active(&s, "versioned"),
        "2.0.0",
        "a rejection changes nothing"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_conformance_gate_keeps_a_failing_version_inactive() {
    let dir = std::env::temp_dir().join(format!("skillhost-gate-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // A case only version 1 passes: it must report "version 1".
    std::fs::write(
        dir.join("versioned.toml"),
        "skill = \"versioned\"\n[[case]]\nname = \"stays at version 1\"\nscenario = \"logistics\"\n\
         call = { at = \"WORKSTATION\" }\nexpect = \"success\"\nreason = \"version 1\"\n",
    )
    .unwrap();
    let cache = dir.join("cache");
    let state = dir.join("state");
    let s = support::serve_robot(
        "pr2",
        &[
            "--empty",
            "--gate",
            dir.to_str().unwrap(),
            "--cache",
            cache.to_str().unwrap(),
            "--state",
            state.to_str().unwrap(),
        ],
    );
    let compiled = || {
        std::fs::read_dir(&cache)
            .map(|d| {
                d.flatten()
                    .filter(|e| e.path().extension().is_some_and(|x| x == "cwasm"))
                    .count()
            })
            .unwrap_or(0)
    };
    let a = agent();
    let upload = |v: &str| {
        call(
            a.post(format!("{}/skills", s.url))
                .send(&std::fs::read(plugin(v)).unwrap()[..]),
        )
    };
    // A first version that fails the gate is refused and not left loaded, so that the
    // fixed build can come back under the same version.
    let (st, e) = upload("versioned_v2");
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (409, Some("conformance-failed")),
        "{e}"
    );
    let message = e["error"]["message"].as_str().unwrap();
    assert!(
        message.contains("`stays at version 1` (expects success)")
            && message.contains("without \"version 1\"")
            && message.contains("versioned 2.0.0 was unloaded"),
        "{message}"
    );
    assert_eq!(
        active(&s, "versioned"),
        serde_json::Value::Null,
        "not loaded"
    );
    assert_eq!(
        compiled(),
        0,
        "a refused component leaves no compiled code behind"
    );
    let (st, e) = upload("versioned_v2");
    assert_eq!(
        e["error"]["code"].as_str(),
        Some("conformance-failed"),
        "{st} {e}"
    );
    // The one that passes says that the gate ran.
    let (st, l) = upload("versioned_v1");
    assert_eq!((st, l["active"].as_bool()), (201, Some(true)), "{l}");
    assert_eq!(compiled(), 1, "the accepted one is cached");
    assert_eq!(l["gate"], "passed 1 conformance case(s) on pr2", "{l}");
    let (st, l) = upload("versioned_v2");
    assert_eq!((st, l["active"].as_bool()), (201, Some(false)), "{l}");
    let (st, e) = call(
        a.post(format!("{}/skills/versioned/activate", s.url))
            .send_json(serde_json::json!({"version": "2.0.0"})),
    );
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (409, Some("conformance-failed")),
        "{e}"
    );
    let message = e["error"]["message"].as_str().unwrap();
    assert!(
        message.contains("versioned 2.0.0 failed 1 of 1")
            && message.contains("`stays at version 1` (expects success)"),
        "{message}"
    );
    // An activation of a loaded version leaves it loaded (inactive), as asked.
    let (st, e) = call(
        a.post(format!("{}/skills/versioned/activate", s.url))
            .send_json(serde_json::json!({"version": "1.0.0"})),
    );
    assert_eq!(
        (st, e["gate"].as_str()),
        (200, Some("passed 1 conformance case(s) on pr2")),
        "{e}"
    );
    assert_eq!(
        active(&s, "versioned"),
        "1.0.0",
        "still the version that passed"
    );
    // Each version's last result is in the skill's detail (the console's Skills view).
    let detail = |url: &str| call(agent().get(format!("{url}/skills/versioned")).call()).1;
    let d = detail(&s.url);
    assert_eq!(d["gate"], 1, "{d}");
    let by_version = |d: &serde_json::Value, v: &str| {
        d["versions"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["version"] == v)
            .unwrap()["conformance"]
            .clone()
    };
    let c1 = by_version(&d, "1.0.0");
    assert_eq!(
        (
            c1["passed"].as_bool(),
            c1["cases"].as_u64(),
            c1["profile"].as_str()
        ),
        (Some(true), Some(1), Some("pr2")),
        "{d}"
    );
    let c2 = by_version(&d, "2.0.0");
    assert_eq!(c2["passed"], false, "{d}");
    assert!(
        c2["summary"]
            .as_str()
            .unwrap()
            .contains("`stays at version 1`"),
        "{d}"
    );
    // The cases run again on demand, without activating anything.
    let (st, c) = call(
        a.post(format!("{}/skills/versioned/2.0.0/conformance", s.url))
            .send_empty(),
    );
    assert_eq!((st, c["passed"].as_bool()), (200, Some(false)), "{c}");
    assert_eq!(
        active(&s, "versioned"),
        "1.0.0",
        "a check activates nothing"
    );
    // Many at once: one runs, a few wait, the rest are refused — no thread each.
    let barrier = std::sync::Arc::new(std::sync::Barrier::new(16));
    let statuses: Vec<(u16, serde_json::Value)> = std::thread::scope(|scope| {
        let hands: Vec<_> = (0..16)
            .map(|_| {
                let (barrier, url) = (barrier.clone(), s.url.clone());
                scope.spawn(move || {
                    barrier.wait();
                    call(
                        agent()
                            .post(format!("{url}/skills/versioned/2.0.0/conformance"))
                            .send_empty(),
                    )
                })
            })
            .collect();
        hands.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let ran = statuses.iter().filter(|(st, _)| *st == 200).count();
    let busy: Vec<_> = statuses.iter().filter(|(st, _)| *st == 429).collect();
    assert_eq!(ran + busy.len(), 16, "{statuses:?}");
    assert!(ran >= 1 && !busy.is_empty(), "{statuses:?}");
    assert_eq!(busy[0].1["error"]["code"], "busy", "{:?}", busy[0]);
    let (st, e) = call(
        a.post(format!("{}/skills/versioned/9.0.0/conformance", s.url))
            .send_empty(),
    );
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (404, Some("unknown-skill")),
        "{e}"
    );
    drop(s);
    // Without a gate there are no cases to run, and the API says so.
    let s = serve(&["--empty"]);
    let (st, _) = call(
        a.post(format!("{}/skills", s.url))
            .send(&std::fs::read(plugin("versioned_v1")).unwrap()[..]),
    );
    assert_eq!(st, 201);
    let (st, e) = call(
        a.post(format!("{}/skills/versioned/1.0.0/conformance", s.url))
            .send_empty(),
    );
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (409, Some("no-gate")),
        "{e}"
    );
    // Nor is this host part of a fleet.
    let (st, e) = call(agent().get(format!("{}/fleet", s.url)).call());
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (404, Some("no-fleet")),
        "{e}"
    );
    let d = detail(&s.url);
    assert_eq!(
        (
            d["gate"].is_null(),
            d["versions"][0]["conformance"].is_null()
        ),
        (true, true),
        "{d}"
    );
    drop(s);

    // The developer loop goes through the same gate.
    let watched = dir.join("watched");
    std::fs::create_dir_all(&watched).unwrap();
    let mut s = serve(&[
        "--empty",
        "--gate",
        dir.to_str().unwrap(),
        "--watch",
        watched.to_str().unwrap(),
    ]);
    let mut lines = BufReader::new(s.child.stdout.take().unwrap()).lines();
    let mut next = || lines.next().unwrap().unwrap();
    std::fs::copy(plugin("versioned_v1"), watched.join("v1.wasm")).unwrap();
    let line = next();
    assert!(
        line.starts_with("watch: loaded versioned 1.0.0 from"),
        "{line}"
    );
    std::fs::copy(plugin("versioned_v2"), watched.join("v2.wasm")).unwrap();
    let line = next();
    assert!(
        line.contains("versioned 2.0.0")
            && line.contains("not activated")
            && line.contains("stays at version 1"),
        "{line}"
    );
    assert_eq!(active(&s, "versioned"), "1.0.0");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn one_uploaded_skill_runs_on_both_robot_profiles_side_by_side() {
    // Two hosts on two ports, one robot of each profile, no skills but the one uploaded.
    let hosts = [
        support::serve_robot("pr2", &["--no-cache", "--empty"]),
        support::serve_robot("little-helper", &["--no-cache", "--empty"]),
    ];
    let a = agent();
    let component = std::fs::read(plugin("pick_up")).unwrap();
    let task = "name = \"take BOX-2\"\n[[step]]\nskill = \"pick-up\"\nobject = \"BOX-2\"\n";
    let mut robots = Vec::new();
    for s in &hosts {
        let (st, loaded) = call(a.post(format!("{}/skills", s.url)).send(&component[..]));
        assert_eq!(st, 201, "{loaded}");
        let (st, r) = call(a.post(format!("{}/tasks", s.url)).send(task.as_bytes()));
        assert_eq!(st, 202, "{r}");
        let run = wait_run(s, r["id"].as_u64().unwrap());
        assert_eq!(run["state"], "succeeded", "{run}");
        assert_eq!(run["versions"]["pick-up"], loaded["version"]);
        let (_, world) = call(a.get(format!("{}/world", s.url)).call());
        let holds = world["relations"]
            .as_array()
            .unwrap()
            .iter()
            .any(|r| r["name"] == "holding" && r["object"] == "BOX-2");
        assert!(holds, "the robot holds BOX-2 afterwards: {world}");
        let (_, health) = call(a.get(format!("{}/health", s.url)).call());
        robots.push(health["robot"].as_str().unwrap().to_string());
    }
    assert_eq!(robots, ["pr2", "little-helper"]);
}

#[test]
fn with_signatures_required_only_components_signed_by_a_trusted_key_load() {
    let dir = std::env::temp_dir().join(format!("skillhost-signed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cli = |args: &[&str]| {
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
    };
    let (ops, other) = (dir.join("ops"), dir.join("other"));
    assert!(cli(&["keygen", ops.to_str().unwrap()]).contains("ops.pub"));
    cli(&["keygen", other.to_str().unwrap()]);
    let copy = |name: &str| {
        let to = dir.join(format!("{name}.wasm"));
        std::fs::copy(plugin(name), &to).unwrap();
        to
    };
    let (v1, v2, v3) = (copy("versioned_v1"), copy("versioned_v2"), copy("probe"));
    let key = ops.with_extension("key");
    cli(&[
        "sign",
        "--key",
        key.to_str().unwrap(),
        v1.to_str().unwrap(),
        v2.to_str().unwrap(),
    ]);
    cli(&[
        "sign",
        "--key",
        other.with_extension("key").to_str().unwrap(),
        v3.to_str().unwrap(),
    ]);
    // v2 changed after signing.
    let mut bytes = std::fs::read(&v2).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0x20;
    std::fs::write(&v2, bytes).unwrap();

    let public = ops.with_extension("pub");
    let s = serve(&[
        "--empty",
        "--require-signed",
        "--trusted-key",
        public.to_str().unwrap(),
    ]);
    let a = agent();
    let (_, health) = call(a.get(format!("{}/health", s.url)).call());
    assert_eq!(
        health["require-signed"].as_array().map(Vec::len),
        Some(1),
        "{health}"
    );

    // Unsigned (a plain upload), changed after signing, signed by an untrusted key.
    let (st, e) = call(
        a.post(format!("{}/skills", s.url))
            .send(&std::fs::read(&v1).unwrap()[..]),
    );
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (422, Some("unsigned")),
        "{e}"
    );
    let (code, _, err) = client(&s, &["skill", "load", v2.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("changed after signing"), "{err}");
    let (code, _, err) = client(&s, &["skill", "load", v3.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("does not trust"), "{err}");
    let (_, list) = call(a.get(format!("{}/skills", s.url)).call());
    assert_eq!(list, serde_json::json!([]), "nothing was loaded");

    // Signed by the trusted key: loads (the CLI sends FILE.minisig along).
    let (code, out, err) = client(&s, &["skill", "load", v1.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"version\": \"1.0.0\""), "{out}");
    assert_eq!(active(&s, "versioned"), "1.0.0");

    // --require-signed without a key is a usage error.
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["serve", "--world", "logistics", "--require-signed"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--trusted-key"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_runs_trace_is_kept_fetched_and_replayed_offline() {
    let s = serve(&[]);
    // BOX-3 is taken by the first pick; the second pick of it starts with the gripper
    // full and fails its preconditions.
    let task = "name = \"twice\"\nworld = \"logistics\"\n\
        [[step]]\nskill = \"pick-up\"\nobject = \"BOX-3\"\n\
        [[step]]\nskill = \"pick-up\"\nobject = \"BOX-2\"\n";
    let (st, r) = call(agent().post(format!("{}/tasks", s.url)).send(task));
    assert_eq!(st, 202, "{r}");
    let id = r["id"].as_u64().unwrap();
    assert_eq!(wait_run(&s, id)["state"], "failed");
    let id_text = id.to_string();
    let (code, out, err) = client(&s, &["runs", &id_text, "--traces"]);
    assert_eq!(code, 0, "{err}");
    let list: serde_json::Value = serde_json::from_str(&out).unwrap();
    // Only the failed step is kept.
    assert_eq!(list.as_array().unwrap().len(), 1, "{list}");
    assert_eq!(
        (list[0]["step"].as_u64(), list[0]["skill"].as_str()),
        (Some(2), Some("pick-up"))
    );
    assert!(
        list[0]["outcome"]
            .as_str()
            .unwrap()
            .contains("gripper empty"),
        "{list}"
    );
    let dir = std::env::temp_dir().join(format!("skillhost-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("step-2.json");
    let (code, _, err) = client(
        &s,
        &[
            "runs",
            &id_text,
            "--trace",
            "2",
            "-o",
            file.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{err}");
    // A step that did not fail has no trace kept.
    let (code, _, err) = client(&s, &["runs", &id_text, "--trace", "1"]);
    assert_eq!(code, 1);
    assert!(err.contains("no trace of step 1"), "{err}");
    drop(s);
    // Offline, with the shipped library's pick-up: the very same component.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["replay", file.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("component: the recorded one"), "{text}");
    assert!(text.contains("identical: all"), "{text}");
}

#[test]
fn a_host_gated_at_start_up_checks_its_library_as_a_set_and_activates_what_passes() {
    // Each shipped skill's cases need the others (a pick's case drives there first):
    // gated one at a time against nothing active, none would pass.
    let plugins = concat!(env!("CARGO_MANIFEST_DIR"), "/../../plugins");
    let log = std::env::temp_dir().join(format!("skillhost-gated-{}.log", std::process::id()));
    let s = support::serve_logged("pr2", &["--no-cache", "--gate", plugins], &log);
    let (_, list) = call(agent().get(format!("{}/skills", s.url)).call());
    let stderr = std::fs::read_to_string(&log).unwrap_or_default();
    let skills = list.as_array().unwrap();
    assert_eq!(skills.len(), 8, "{list}\n{stderr}");
    for k in skills {
        assert!(
            k["active"].is_string(),
            "{} is not active: {list}\n{stderr}",
            k["name"]
        );
    }
    assert_eq!(
        stderr.matches("conformance gate passed").count(),
        8,
        "{stderr}"
    );
    // And the quick start goes on from there: a task runs on the gated library.
    let (st, r) = call(
        agent()
            .post(format!("{}/tasks", s.url))
            .send("name = \"t\"\n[[step]]\nskill = \"pick-up\"\nobject = \"BOX-2\"\n".as_bytes()),
    );
    assert_eq!(st, 202, "{r}");
    assert_eq!(
        wait_run(&s, r["id"].as_u64().unwrap())["state"],
        "succeeded"
    );
    let _ = std::fs::remove_file(&log);
}
