//! `skillhost serve` hardened: bearer tokens and roles, the audit log, throttling
//! (timeouts, connection cap, rate limit, queue bound), JSON for every error answer,
//! bounded retention and TLS — each against a real server process on loopback.

mod support;
#[path = "../src/tls.rs"]
mod tls;

use skillhost_tests::plugin;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};
use support::{Server, agent, call, serve, wait_run};

const READ: &str = "rrrrrrrrrrrrrrrrrrrrrrrr";
const OPERATOR: &str = "oooooooooooooooooooooooo";
const ADMIN: &str = "aaaaaaaaaaaaaaaaaaaaaaaa";

/// A scratch directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    support::scratch("hardening", name)
}

/// Writes `text` to `f`, readable by its owner only (as token files must be).
fn write_private(f: &std::path::Path, text: &str) {
    std::fs::write(f, text).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(f, std::fs::Permissions::from_mode(0o600)).unwrap();
    }
}

fn token_file(dir: &std::path::Path) -> String {
    let f = dir.join("tokens");
    write_private(
        &f,
        &format!(
            "# role token name\nread-only {READ} dashboard\noperator {OPERATOR} ci-deploy\nadmin {ADMIN} ada\n"
        ),
    );
    f.display().to_string()
}

fn bearer(t: &str) -> String {
    format!("Bearer {t}")
}

/// The client command `args` with `token` (if any) given as `--token`.
fn client_with(s: &Server, token: Option<&str>, args: &[&str]) -> (i32, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_skillhost"));
    c.args(args)
        .args(["--host", &s.url])
        .env_remove("SKILLHOST_TOKEN");
    if let Some(t) = token {
        c.args(["--token", t]);
    }
    let out = c.output().unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (
        out.status.code().unwrap_or(-1),
        text(&out.stdout),
        text(&out.stderr),
    )
}

fn code(v: &serde_json::Value) -> &str {
    v["error"]["code"].as_str().unwrap_or("")
}

#[test]
fn tokens_and_roles_decide_what_each_caller_may_do_and_the_audit_log_says_who_did_what() {
    let dir = temp_dir("roles");
    let tokens = token_file(&dir);
    let state = dir.join("state");
    let s = serve(&[
        "--empty",
        "--token-file",
        &tokens,
        "--state",
        state.to_str().unwrap(),
    ]);
    let a = agent();
    let get = |path: &str, token: Option<&str>| {
        let mut r = a.get(format!("{}{path}", s.url));
        if let Some(t) = token {
            r = r.header("authorization", &bearer(t));
        }
        call(r.call())
    };

    // Health answers without a token, but says nothing more than that it is up.
    let (st, h) = get("/health", None);
    assert_eq!(
        (st, h["status"].as_str(), h.get("robot")),
        (200, Some("ok"), None),
        "{h}"
    );
    let (st, h) = get("/health", Some(READ));
    assert_eq!((st, h["robot"].as_str()), (200, Some("pr2")), "{h}");

    // No token, a wrong one, a malformed header: 401 JSON.
    let mut r = a.get(format!("{}/skills", s.url)).call().unwrap();
    assert_eq!(r.status().as_u16(), 401);
    assert_eq!(r.headers()["www-authenticate"], "Bearer");
    let e: serde_json::Value =
        serde_json::from_str(&r.body_mut().read_to_string().unwrap()).unwrap();
    assert_eq!(code(&e), "unauthorized", "{e}");
    let (st, e) = get("/skills", Some("not-a-token-of-this-host"));
    assert_eq!((st, code(&e)), (401, "unauthorized"));
    let (st, e) = call(
        a.get(format!("{}/runs", s.url))
            .header("authorization", "Basic YWRtaW46YWRtaW4=")
            .call(),
    );
    assert_eq!((st, code(&e)), (401, "unauthorized"));

    // read-only: every GET but the audit log; nothing that changes anything.
    for path in ["/skills", "/runs", "/world", "/events/log"] {
        assert_eq!(get(path, Some(READ)).0, 200, "{path}");
    }
    let (st, e) = get("/audit", Some(READ));
    assert_eq!((st, code(&e)), (403, "forbidden"));
    let (st, e) = call(
        a.post(format!("{}/goals", s.url))
            .header("authorization", &bearer(READ))
            .send_json(serde_json::json!({"goal": "(hand-empty)"})),
    );
    assert_eq!((st, code(&e)), (403, "forbidden"), "{e}");
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap()
            .contains("needs the operator role"),
        "{e}"
    );

    // operator: uploads and activates; not a downgrade, not an unload.
    let upload = |token: &str, file: &str, query: &str| {
        call(
            a.post(format!("{}/skills{query}", s.url))
                .header("authorization", &bearer(token))
                .send(&std::fs::read(plugin(file)).unwrap()[..]),
        )
    };
    let (st, e) = upload(READ, "versioned_v1", "");
    assert_eq!((st, code(&e)), (403, "forbidden"));
    assert_eq!(upload(OPERATOR, "versioned_v2", "").0, 201);
    // An older version than the newest needs allow-downgrade, which is admin-only.
    let (st, e) = upload(OPERATOR, "versioned_v1", "?allow-downgrade=true");
    assert_eq!((st, code(&e)), (403, "forbidden"), "{e}");
    // ... also spelt with percent-encoding, which only the decoded query shows.
    for query in [
        "?allow-downgrade=%74rue",
        "?allow%2Ddowngrade=true",
        "?activate=false&allow%2ddowngrade=%74%72%75%65",
    ] {
        let (st, e) = upload(OPERATOR, "versioned_v1", query);
        assert_eq!((st, code(&e)), (403, "forbidden"), "{query}: {e}");
        assert!(
            e["error"]["message"].as_str().unwrap().contains("admin"),
            "{query}: {e}"
        );
    }
    let (st, v) = upload(ADMIN, "versioned_v1", "?allow-downgrade=true");
    assert_eq!((st, v["version"].as_str()), (201, Some("1.0.0")), "{v}");
    let activate = |token: &str, version: &str| {
        call(
            a.post(format!("{}/skills/versioned/activate", s.url))
                .header("authorization", &bearer(token))
                .send_json(serde_json::json!({ "version": version })),
        )
    };
    // Active: 2.0.0 (the first loaded). Activating 1.0.0 is a downgrade.
    let (st, e) = activate(OPERATOR, "1.0.0");
    assert_eq!((st, code(&e)), (403, "forbidden"), "{e}");
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap()
            .contains("downgrade"),
        "{e}"
    );
    let (st, e) = call(
        a.delete(format!("{}/skills/versioned/1.0.0", s.url))
            .header("authorization", &bearer(OPERATOR))
            .call(),
    );
    assert_eq!((st, code(&e)), (403, "forbidden"));
    let (st, g) = call(
        a.post(format!("{}/goals", s.url))
            .header("authorization", &bearer(OPERATOR))
            .send_json(serde_json::json!({"goal": "(hand-empty)"})),
    );
    assert_eq!(st, 202, "{g}");
    let id = g["id"].as_u64().unwrap();

    let deadline = Instant::now() + Duration::from_secs(60);
    while get(&format!("/runs/{id}"), Some(READ)).1["state"] != "succeeded" {
        assert!(Instant::now() < deadline, "run {id} did not succeed");
        std::thread::sleep(Duration::from_millis(50));
    }

    // admin: the downgrade and the unload.
    assert_eq!(activate(ADMIN, "1.0.0").0, 200);
    let (st, e) = call(
        a.delete(format!("{}/skills/versioned/2.0.0", s.url))
            .header("authorization", &bearer(ADMIN))
            .call(),
    );
    assert_eq!(st, 204, "{e}");

    // The client commands: --token, or $SKILLHOST_TOKEN.
    let (c, _, err) = client_with(&s, None, &["skill", "list"]);
    assert_eq!(c, 1);
    assert!(err.contains("error (401)"), "{err}");
    let (c, out, err) = client_with(&s, Some(READ), &["skill", "list"]);
    assert_eq!(c, 0, "{err}");
    assert!(out.contains("\"versioned\""), "{out}");
    let (c, _, err) = client_with(
        &s,
        Some(OPERATOR),
        &["skill", "unload", "versioned", "1.0.0"],
    );
    assert_eq!(c, 1);
    assert!(
        err.contains("error (403)") && err.contains("admin"),
        "{err}"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["runs", &id.to_string(), "--host", &s.url])
        .env("SKILLHOST_TOKEN", READ)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    // The audit log: who did what, with what answer — refusals too.
    let (st, log) = get("/audit", Some(ADMIN));
    assert_eq!(st, 200, "{log}");
    let rows = log.as_array().unwrap();
    let find = |who: &str, method: &str, path: &str, status: u16| {
        rows.iter().find(|r| {
            r["who"] == who
                && r["method"] == method
                && r["path"].as_str().unwrap().starts_with(path)
                && r["status"] == status
        })
    };
    let up = find("ci-deploy", "POST", "/skills", 201).expect("the operator's upload");
    assert_eq!(up["subject"], "versioned 2.0.0", "{up}");
    assert_eq!(up["role"], "operator");
    assert!(find("dashboard", "POST", "/goals", 403).is_some(), "{log}");
    assert!(
        find("unauthenticated", "GET", "/", 0).is_none(),
        "GETs are not audited"
    );
    let down = find("ada", "POST", "/skills/versioned/activate", 200).expect("the downgrade");
    assert_eq!(down["subject"], "versioned 1.0.0");
    let unload = find("ada", "DELETE", "/skills/versioned/2.0.0", 204).expect("the unload");
    assert_eq!(unload["subject"], "versioned 2.0.0");
    let goal = find("ci-deploy", "POST", "/goals", 202).expect("the goal");
    assert_eq!(goal["subject"], format!("run {id}"));

    // A read-only token refused again and again (every request a 403) is recorded
    // once a minute and counted: it cannot flush the admin's actions out of the log.
    for _ in 0..300 {
        let (st, _) = call(
            a.delete(format!("{}/skills/versioned/1.0.0", s.url))
                .header("authorization", &bearer(READ))
                .call(),
        );
        assert_eq!(st, 403);
    }
    let (_, log) = get("/audit", Some(ADMIN));
    let flood: Vec<_> = log
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["who"] == "dashboard" && r["method"] == "DELETE")
        .collect();
    assert!(flood.len() <= 2, "{flood:?}");
    assert!(
        log.as_array()
            .unwrap()
            .iter()
            .any(|r| r["who"] == "ada" && r["status"] == 204),
        "the admin's unload is still there"
    );
    let rows = log.as_array().unwrap().clone();

    // ... kept in the state directory.
    drop(s);
    let db = skillhost_state::StateDb::open(&state).unwrap();
    let stored = db.audit(0, 1000).unwrap();
    assert_eq!(stored.len(), rows.len(), "every record is in the database");
    assert!(
        stored
            .iter()
            .any(|r| r.who == "ada" && r.method == "DELETE" && r.status == 204)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_non_loopback_listen_address_without_a_token_file_is_refused() {
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["serve", "--world", "logistics", "--empty", "--no-cache"])
        .args(["--listen", "0.0.0.0:0"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("not a loopback address") && err.contains("--token-file"),
        "{err}"
    );
    assert!(out.stdout.is_empty(), "it never listened");
    // A bad token file is refused too, naming its line.
    let dir = temp_dir("badtokens");
    let f = dir.join("tokens");
    write_private(&f, "admin short\n");
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["serve", "--world", "logistics", "--empty", "--no-cache"])
        .args([
            "--listen",
            "127.0.0.1:0",
            "--token-file",
            f.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("tokens:1: the token is shorter"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn a_token_file_readable_by_group_or_others_is_refused() {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = temp_dir("tokenmode");
    let f = PathBuf::from(token_file(&dir));
    for mode in [0o644, 0o640, 0o604] {
        std::fs::set_permissions(&f, std::fs::Permissions::from_mode(mode)).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
            .args(["serve", "--world", "logistics", "--empty", "--no-cache"])
            .args(["--listen", "127.0.0.1:0", "--token-file"])
            .arg(&f)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{mode:o}: {err}");
        assert!(
            err.contains("readable by group or others") && err.contains("chmod 600"),
            "{mode:o}: {err}"
        );
        assert!(out.stdout.is_empty(), "it never listened");
    }
    // Owner-only (0600, 0400) is accepted.
    std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o400)).unwrap();
    let s = serve(&["--empty", "--token-file", f.to_str().unwrap()]);
    assert_eq!(call(agent().get(format!("{}/health", s.url)).call()).0, 200);
    drop(s);
    let _ = std::fs::remove_dir_all(&dir);
}

fn addr(s: &Server) -> String {
    s.url.rsplit("://").next().unwrap().to_string()
}

#[test]
fn idle_connections_are_closed_and_do_not_keep_health_from_answering() {
    let s = serve(&["--empty", "--header-timeout", "2"]);
    // A connection that never sends a request is closed after the header timeout.
    let started = Instant::now();
    let mut idle = TcpStream::connect(addr(&s)).unwrap();
    idle.set_read_timeout(Some(Duration::from_secs(10)))
        .unwrap();
    let mut buf = [0u8; 64];
    assert_eq!(idle.read(&mut buf).unwrap(), 0, "closed, nothing written");
    let waited = started.elapsed();
    assert!(
        waited >= Duration::from_millis(1500) && waited < Duration::from_secs(8),
        "{waited:?}"
    );

    // 2000 half-open connections, far over the cap of 100, on a host whose header
    // timeout would keep them a minute: /health still answers at once, because the
    // oldest idle ones are closed to make room.
    let s = serve(&[
        "--empty",
        "--max-connections",
        "100",
        "--header-timeout",
        "60",
    ]);
    let mut held = Vec::new();
    for _ in 0..2000 {
        held.push(TcpStream::connect(addr(&s)).unwrap());
    }
    let a: ureq::Agent = ureq::Agent::config_builder()
        .http_status_as_error(false)
        .timeout_global(Some(Duration::from_secs(5)))
        .build()
        .into();
    for _ in 0..5 {
        let t = Instant::now();
        let (st, h) = call(a.get(format!("{}/health", s.url)).call());
        assert_eq!((st, h["status"].as_str()), (200, Some("ok")));
        assert!(t.elapsed() < Duration::from_secs(2), "{:?}", t.elapsed());
    }
    let first = &mut held[0];
    first
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    assert_eq!(first.read(&mut buf).unwrap(), 0, "the oldest was closed");
    // The newest is still open (the timeout is a minute away).
    let last = held.last_mut().unwrap();
    last.set_read_timeout(Some(Duration::from_millis(500)))
        .unwrap();
    let e = last.read(&mut buf).unwrap_err();
    assert!(
        matches!(
            e.kind(),
            std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
        ),
        "{e}"
    );
}

#[test]
fn submissions_are_rate_limited_per_client_with_a_json_429() {
    let s = serve(&["--empty", "--submit-rate", "1", "--submit-burst", "3"]);
    let a = agent();
    let mut statuses = Vec::new();
    let mut limited = None;
    for _ in 0..10 {
        let mut r = a
            .post(format!("{}/goals", s.url))
            .send_json(serde_json::json!({"goal": "(hand-empty)"}))
            .unwrap();
        let st = r.status().as_u16();
        statuses.push(st);
        if st == 429 && limited.is_none() {
            let retry = r.headers().get("retry-after").cloned();
            let body: serde_json::Value =
                serde_json::from_str(&r.body_mut().read_to_string().unwrap()).unwrap();
            limited = Some((retry, body));
        }
    }
    assert_eq!(&statuses[..3], [202, 202, 202], "the burst: {statuses:?}");
    assert!(
        statuses[3..].iter().filter(|s| **s == 429).count() >= 6,
        "{statuses:?}"
    );
    let (retry, body) = limited.unwrap();
    assert_eq!(code(&body), "rate-limited", "{body}");
    assert!(retry.is_some(), "Retry-After");
    // Reads are not limited.
    for _ in 0..20 {
        assert_eq!(call(a.get(format!("{}/runs", s.url)).call()).0, 200);
    }
}

#[test]
fn the_run_queue_is_bounded_and_old_runs_and_huge_reports_are_not_kept() {
    let s = serve(&[
        "--submit-rate",
        "0",
        "--max-queued-runs",
        "5",
        "--keep-runs",
        "8",
        "--max-report-bytes",
        "400",
    ]);
    let a = agent();
    let goal = "(and (not (empty FEEDER)) (hand-empty))";
    let (mut accepted, mut full, mut sent) = (Vec::new(), 0, 0);
    let started = Instant::now();
    while sent < 3000 && started.elapsed() < Duration::from_secs(3) {
        sent += 1;
        let (st, v) = call(
            a.post(format!("{}/goals", s.url))
                .send_json(serde_json::json!({ "goal": goal })),
        );
        match st {
            202 => accepted.push(v["id"].as_u64().unwrap()),
            503 => {
                assert_eq!(code(&v), "queue-full", "{v}");
                full += 1;
            }
            other => panic!("{other}: {v}"),
        }
        if sent % 50 == 0 {
            let (_, h) = call(a.get(format!("{}/health", s.url)).call());
            assert!(h["queued"].as_u64().unwrap() <= 5, "{h}");
        }
    }
    assert!(
        full > 0,
        "{sent} sent, {} accepted: none refused",
        accepted.len()
    );
    assert!(accepted.len() < sent, "not all were queued");
    // Let the accepted ones end, then only the newest 8 are kept.
    let last = *accepted.last().unwrap();
    let run = wait_run(&s, last);
    assert!(
        ["succeeded", "failed"].contains(&run["state"].as_str().unwrap()),
        "{run}"
    );
    let (_, runs) = call(a.get(format!("{}/runs", s.url)).call());
    let ids: Vec<u64> = runs
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["id"].as_u64().unwrap())
        .collect();
    assert!(ids.len() <= 8, "{ids:?}");
    assert!(ids.contains(&last));
    if accepted.len() > 8 {
        let (st, e) = call(a.get(format!("{}/runs/{}", s.url, accepted[0])).call());
        assert_eq!((st, code(&e)), (404, "unknown-run"));
    }
    // A task's report is far over 400 bytes: kept truncated, with a note.
    let kanban = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/tasks/kanban.toml"
    );
    let (st, t) = call(
        a.post(format!("{}/tasks", s.url))
            .send(&std::fs::read(kanban).unwrap()[..]),
    );
    assert_eq!(st, 202, "{t}");
    // (It may fail: the goal runs before it moved boxes. Its report is kept either way.)
    let run = wait_run(&s, t["id"].as_u64().unwrap());
    let report = &run["report"];
    assert_eq!(report["task"], "kanban", "{run}");
    assert_eq!(report["truncated"], true, "{report}");
    let note = report["note"].as_str().unwrap();
    assert!(
        note.contains("--max-report-bytes") && note.contains("steps"),
        "{report}"
    );
    assert!(report.to_string().len() < 2000, "{report}");
}

/// The raw answer to `request` sent on a fresh connection: (status, JSON body).
fn raw(s: &Server, request: &[u8]) -> (u16, serde_json::Value) {
    let mut c = TcpStream::connect(addr(s)).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    // The server may answer (and close) before it read everything.
    let _ = c.write_all(request);
    let mut out = Vec::new();
    let _ = c.read_to_end(&mut out);
    let text = String::from_utf8_lossy(&out);
    let status = text
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let body = text.split("\r\n\r\n").nth(1).unwrap_or("");
    (
        status,
        serde_json::from_str(body).unwrap_or(serde_json::Value::Null),
    )
}

#[test]
fn every_error_answer_is_json_also_405_414_and_431() {
    let s = serve(&["--empty"]);
    let a = agent();
    let mut r = a.delete(format!("{}/health", s.url)).call().unwrap();
    assert_eq!(r.status().as_u16(), 405);
    assert!(r.headers()["allow"].to_str().unwrap().contains("GET"));
    assert_eq!(r.headers()["content-type"], "application/json");
    let e: serde_json::Value =
        serde_json::from_str(&r.body_mut().read_to_string().unwrap()).unwrap();
    assert_eq!(code(&e), "method-not-allowed", "{e}");
    let (st, e) = call(a.get(format!("{}/nothing/here", s.url)).call());
    assert_eq!((st, code(&e)), (404, "not-found"));
    // hyper's own answers: a URI over 64 KiB, more than 100 headers, not HTTP at all.
    let long = format!("GET /{} HTTP/1.1\r\nhost: x\r\n\r\n", "a".repeat(70_000));
    let (st, e) = raw(&s, long.as_bytes());
    assert_eq!((st, code(&e)), (414, "uri-too-long"), "{e}");
    let mut many = String::from("GET /health HTTP/1.1\r\nhost: x\r\n");
    for i in 0..150 {
        many.push_str(&format!("x-h{i}: v\r\n"));
    }
    many.push_str("\r\n");
    let (st, e) = raw(&s, many.as_bytes());
    assert_eq!((st, code(&e)), (431, "headers-too-large"), "{e}");
    let (st, e) = raw(&s, b"NOT HTTP AT ALL\r\n\r\n");
    assert_eq!((st, code(&e)), (400, "malformed"), "{e}");
    // And a good request on a raw connection is answered as usual.
    let (st, h) = raw(
        &s,
        b"GET /health HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n",
    );
    assert_eq!((st, h["status"].as_str()), (200, Some("ok")));
}

#[test]
fn a_body_that_does_not_arrive_in_time_is_answered_408_json() {
    let s = serve(&["--empty", "--body-timeout", "1"]);
    let mut c = TcpStream::connect(addr(&s)).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let started = Instant::now();
    // Half of a task file, then nothing.
    c.write_all(b"POST /tasks HTTP/1.1\r\nhost: x\r\ncontent-length: 100\r\n\r\nname = ")
        .unwrap();
    let mut out = Vec::new();
    let _ = c.read_to_end(&mut out);
    let text = String::from_utf8_lossy(&out);
    assert!(text.starts_with("HTTP/1.1 408 "), "{text}");
    let e: serde_json::Value =
        serde_json::from_str(text.split("\r\n\r\n").nth(1).unwrap()).unwrap();
    assert_eq!(code(&e), "timeout", "{e}");
    assert!(started.elapsed() >= Duration::from_millis(900));
    // The host still answers.
    let (st, h) = raw(
        &s,
        b"GET /health HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n",
    );
    assert_eq!((st, h["status"].as_str()), (200, Some("ok")));
}

#[test]
fn tls_round_trip_with_a_self_signed_certificate() {
    let dir = temp_dir("tls");
    let cert =
        rcgen::generate_simple_self_signed(vec!["127.0.0.1".into(), "localhost".into()]).unwrap();
    let (cert_file, key_file) = (dir.join("cert.pem"), dir.join("key.pem"));
    std::fs::write(&cert_file, cert.cert.pem()).unwrap();
    std::fs::write(&key_file, cert.signing_key.serialize_pem()).unwrap();
    let s = serve(&[
        "--empty",
        "--tls-cert",
        cert_file.to_str().unwrap(),
        "--tls-key",
        key_file.to_str().unwrap(),
    ]);
    assert!(s.url.starts_with("https://127.0.0.1:"), "{}", s.url);

    let roots = vec![ureq::tls::Certificate::from_der(cert.cert.der()).to_owned()];
    let tls = ureq::tls::TlsConfig::builder()
        .root_certs(ureq::tls::RootCerts::Specific(std::sync::Arc::new(roots)))
        .unversioned_rustls_crypto_provider(std::sync::Arc::new(tls::ring_provider()))
        .build();
    let a: ureq::Agent = ureq::Agent::config_builder()
        .http_status_as_error(false)
        .tls_config(tls)
        .build()
        .into();
    let (st, h) = call(a.get(format!("{}/health", s.url)).call());
    assert_eq!((st, h["robot"].as_str()), (200, Some("pr2")), "{h}");
    let (st, e) = call(a.delete(format!("{}/health", s.url)).call());
    assert_eq!((st, code(&e)), (405, "method-not-allowed"));

    // The client commands with --ca-cert.
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["skill", "list", "--host", &s.url, "--ca-cert"])
        .arg(&cert_file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Without --ca-cert the client refuses an https host, saying what it needs (it
    // trusts no built-in or system roots).
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["skill", "list", "--host", &s.url])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("https needs --ca-cert"), "{err}");
    // Plain HTTP to the TLS port gets no HTTP answer: the handshake fails and the
    // connection is closed.
    let plain = s.url.replace("https://", "http://");
    let r = agent().get(format!("{plain}/health")).call();
    assert!(
        r.is_err(),
        "an HTTP answer on the TLS port: {:?}",
        r.map(|r| r.status())
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A connection to `to` from the local address `from` (e.g. 127.0.0.2: another
/// client address on loopback), as a blocking std stream.
fn connect_from(from: &str, to: &str) -> std::io::Result<TcpStream> {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .build()?;
    rt.block_on(async {
        let socket = tokio::net::TcpSocket::new_v4()?;
        socket.bind(from.parse().expect("an address"))?;
        let stream = socket.connect(to.parse().expect("an address")).await?;
        let stream = stream.into_std()?;
        stream.set_nonblocking(false)?;
        Ok(stream)
    })
}

/// Opens `n` connections from `from`, each with a request whose body never comes
/// (busy for the body timeout); the ones the host kept open.
fn busy_connections(s: &Server, from: &str, n: usize) -> Vec<TcpStream> {
    let mut kept = Vec::new();
    for _ in 0..n {
        let mut c = connect_from(from, &addr(s)).unwrap();
        let _ = c.write_all(b"POST /tasks HTTP/1.1\r\nhost: x\r\ncontent-length: 1000\r\n\r\nname");
        // Let the host read the head (the connection is busy from then on).
        std::thread::sleep(Duration::from_millis(150));
        c.set_read_timeout(Some(Duration::from_millis(300)))
            .unwrap();
        let mut buf = [0u8; 64];
        match c.read(&mut buf) {
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                kept.push(c)
            }
            // Closed (0 bytes) or reset: not admitted.
            _ => {}
        }
    }
    kept
}

/// `GET /health` from `from` on a fresh connection: its status (0: no answer).
fn health_from(s: &Server, from: &str) -> u16 {
    let Ok(mut c) = connect_from(from, &addr(s)) else {
        return 0;
    };
    c.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let _ = c.write_all(b"GET /health HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n");
    let mut out = Vec::new();
    let _ = c.read_to_end(&mut out);
    String::from_utf8_lossy(&out)
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

#[test]
fn one_client_cannot_take_every_connection_slot() {
    // Client A (127.0.0.1) opens more busy connections than its cap of 4: only 4 stay,
    // and client B (127.0.0.2) is still served, though the overall cap is 8.
    let s = serve(&[
        "--empty",
        "--max-connections",
        "8",
        "--max-connections-per-client",
        "4",
        "--body-timeout",
        "30",
    ]);
    let kept = busy_connections(&s, "127.0.0.1:0", 12);
    assert_eq!(kept.len(), 4, "client A's connections kept");
    assert_eq!(health_from(&s, "127.0.0.2:0"), 200, "client B is served");
    drop((kept, s));
    // Without the per-client cap A's busy connections fill every slot and B is turned
    // away: what the cap prevents.
    let s = serve(&[
        "--empty",
        "--max-connections",
        "8",
        "--max-connections-per-client",
        "100",
        "--body-timeout",
        "30",
    ]);
    let kept = busy_connections(&s, "127.0.0.1:0", 12);
    assert_eq!(kept.len(), 8);
    assert_eq!(health_from(&s, "127.0.0.2:0"), 0, "no slot for client B");
}

#[test]
fn a_refused_request_is_answered_within_a_second_and_its_connection_closed() {
    let dir = temp_dir("refused");
    let tokens = token_file(&dir);
    let s = serve(&["--empty", "--token-file", &tokens, "--body-timeout", "60"]);
    for auth in ["", "authorization: Bearer rrrrrrrrrrrrrrrrrrrrrrrr\r\n"] {
        let mut c = TcpStream::connect(addr(&s)).unwrap();
        c.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        let started = Instant::now();
        // A 16 MB upload that trickles: the host does not wait for it.
        let head =
            format!("POST /skills HTTP/1.1\r\nhost: x\r\n{auth}content-length: 16000000\r\n\r\n");
        c.write_all(head.as_bytes()).unwrap();
        c.write_all(&[0u8; 1000]).unwrap();
        let mut out = Vec::new();
        let _ = c.read_to_end(&mut out);
        let text = String::from_utf8_lossy(&out).to_lowercase();
        let want = if auth.is_empty() { "401" } else { "403" };
        assert!(text.starts_with(&format!("http/1.1 {want} ")), "{text}");
        assert!(text.contains("connection: close"), "{text}");
        assert!(
            started.elapsed() < Duration::from_secs(4),
            "{:?}",
            started.elapsed()
        );
    }
    // Refused unauthenticated requests are counted, the forbidden one recorded.
    let a = agent();
    for _ in 0..50 {
        let (st, _) = call(
            a.post(format!("{}/goals", s.url))
                .send_json(serde_json::json!({"goal": "(hand-empty)"})),
        );
        assert_eq!(st, 401);
    }
    let (_, h) = call(
        a.get(format!("{}/health", s.url))
            .header("authorization", &bearer(READ))
            .call(),
    );
    assert_eq!(h["refused-unauthenticated"], 51, "{h}");
    let (_, log) = call(
        a.get(format!("{}/audit", s.url))
            .header("authorization", &bearer(ADMIN))
            .call(),
    );
    let rows = log.as_array().unwrap();
    let unauthenticated = rows
        .iter()
        .filter(|r| r["who"] == "unauthenticated")
        .count();
    assert_eq!(
        unauthenticated, 1,
        "one record for this client this minute: {log}"
    );
    assert!(
        rows.iter()
            .any(|r| r["who"] == "dashboard" && r["status"] == 403),
        "{log}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Opens `GET /events` from `from`; the status of its answer and the open connection.
fn event_stream(s: &Server, from: &str) -> (u16, TcpStream) {
    let mut c = connect_from(from, &addr(s)).unwrap();
    c.write_all(b"GET /events HTTP/1.1\r\nhost: x\r\n\r\n")
        .unwrap();
    c.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let mut head = [0u8; 12];
    let _ = c.read_exact(&mut head);
    let status = String::from_utf8_lossy(&head)
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    (status, c)
}

#[test]
fn event_streams_are_capped_per_caller_and_leave_room_for_everything_else() {
    let s = serve(&["--empty"]);
    // One caller (here the anonymous loopback one) from several addresses, so that the
    // per-address connection cap is not what stops it.
    let mut open = Vec::new();
    let mut refused = 0;
    for k in 0..20 {
        let (status, c) = event_stream(&s, &format!("127.0.0.{}:0", 1 + k % 4));
        match status {
            200 => open.push(c),
            429 => refused += 1,
            other => panic!("stream {k}: status {other}"),
        }
    }
    assert_eq!(open.len(), 16, "the per-caller cap");
    assert_eq!(refused, 4);
    assert_eq!(health_from(&s, "127.0.0.9:0"), 200, "health still answers");
    // A stream that closes gives its slot back.
    drop(open.pop());
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let (status, c) = event_stream(&s, "127.0.0.5:0");
        if status == 200 {
            open.push(c);
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the closed stream's slot never came back"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn a_client_whose_uploads_sleep_in_describe_holds_one_load_slot_and_another_client_goes_first() {
    let dir = temp_dir("fair-uploads");
    let tokens = token_file(&dir);
    let s = serve(&["--empty", "--token-file", &tokens]);
    let sleepy = std::fs::read(plugin("hostile_sleepy_describe")).unwrap();
    let normal = std::fs::read(plugin("probe")).unwrap();
    let post = |token: &str, bytes: &[u8]| {
        let (status, body) = call(
            agent()
                .post(format!("{}/skills", s.url))
                .header("authorization", bearer(token))
                .send(bytes),
        );
        (status, body, Instant::now())
    };
    std::thread::scope(|scope| {
        // The operator sends three uploads whose describe sleeps for its whole budget:
        // they would take both of the runtime's load slots.
        let attacks: Vec<_> = (0..3)
            .map(|_| scope.spawn(|| post(OPERATOR, &sleepy)))
            .collect();
        std::thread::sleep(Duration::from_millis(500));
        // Another client's normal upload finds a slot free and is done before any of
        // them.
        let (status, body, done) = post(ADMIN, &normal);
        assert_eq!(status, 201, "{body}");
        for a in attacks {
            let (status, body, attack_done) = a.join().unwrap();
            assert!(
                status >= 400,
                "the sleeping describe was refused: {status} {body}"
            );
            assert!(
                done < attack_done,
                "the normal upload waited for a sleeping one ({status} {body})"
            );
        }
    });
}

/// (status, JSON) of `GET path` on `s` with `token`.
fn get(s: &Server, token: &str, path: &str) -> (u16, serde_json::Value) {
    call(
        agent()
            .get(format!("{}{path}", s.url))
            .header("authorization", bearer(token))
            .call(),
    )
}

#[test]
fn an_operator_corrects_the_world_model_in_one_checked_durable_transaction() {
    let dir = temp_dir("corrections");
    let tokens = token_file(&dir);
    let state = dir.join("state");
    let state = state.to_str().unwrap();
    let s = serve(&["--token-file", &tokens, "--state", state]);
    let world = || {
        let (status, w) = get(&s, READ, "/world");
        assert_eq!(status, 200);
        w
    };
    let correct = |token: &str, body: serde_json::Value| {
        call(
            agent()
                .post(format!("{}/world/corrections", s.url))
                .header("authorization", bearer(token))
                .send_json(body),
        )
    };
    let before = world();
    let has = |w: &serde_json::Value, id: &str| {
        w["entities"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e["id"] == id)
    };
    assert!(has(&before, "BOX-1"));
    let vanished = serde_json::json!({
        "changes": [{"op": "remove-entity", "id": "BOX-1"}],
        "reason": "BOX-1 fell off the rack",
    });
    // A read-only token may not; a reason is needed.
    assert_eq!(correct(READ, vanished.clone()).0, 403);
    let (status, r) = correct(
        OPERATOR,
        serde_json::json!({"changes": [{"op": "remove-entity", "id": "BOX-1"}], "reason": " "}),
    );
    assert_eq!((status, code(&r)), (400, "malformed"), "{r}");
    // One bad change refuses them all, and the answer names it.
    let (status, r) = correct(
        OPERATOR,
        serde_json::json!({
            "changes": [
                {"op": "remove-entity", "id": "BOX-1"},
                {"op": "set-attribute", "id": "GHOST", "name": "full", "value": true},
            ],
            "reason": "two boxes gone",
        }),
    );
    assert_eq!((status, code(&r)), (422, "refused"), "{r}");
    assert!(
        r["error"]["message"]
            .as_str()
            .unwrap()
            .contains("change 2 (GHOST.full"),
        "{r}"
    );
    assert_eq!(world(), before, "nothing changed");
    // Not while a run is live: its skills decide with the model as it is.
    let (status, r) = call(
        agent()
            .post(format!("{}/skills", s.url))
            .header("authorization", bearer(OPERATOR))
            .send(&std::fs::read(plugin("hostile_bounds")).unwrap()[..]),
    );
    assert_eq!(status, 201, "{r}");
    let (status, run) = call(
        agent()
            .post(format!("{}/tasks", s.url))
            .header("authorization", bearer(OPERATOR))
            .send(
                "name = \"sleep\"\n[[step]]\nskill = \"hostile-bounds\"\ntarget = \"BOX-1\"\nmode = 1\n"
                    .as_bytes(),
            ),
    );
    assert_eq!(status, 202, "{run}");
    let id = run["id"].as_u64().unwrap();
    let (status, r) = correct(OPERATOR, vanished.clone());
    assert_eq!((status, code(&r)), (409, "run-live"), "{r}");
    assert!(
        r["error"]["message"]
            .as_str()
            .unwrap()
            .contains(&format!("/runs/{id}/cancel")),
        "{r}"
    );
    let (status, _) = call(
        agent()
            .post(format!("{}/runs/{id}/cancel", s.url))
            .header("authorization", bearer(OPERATOR))
            .send_empty(),
    );
    assert_eq!(status, 200);
    let deadline = Instant::now() + Duration::from_secs(30);
    while get(&s, READ, &format!("/runs/{id}")).1["state"] != "cancelled" {
        assert!(Instant::now() < deadline, "the run was not cancelled");
        std::thread::sleep(Duration::from_millis(50));
    }
    let before = world();
    // The correction itself: one new revision, an event, an audit record.
    let (status, r) = correct(OPERATOR, vanished);
    assert_eq!(status, 200, "{r}");
    let after = world();
    assert!(!has(&after, "BOX-1"));
    assert_eq!(r["revision"], after["revision"]);
    assert_eq!(
        after["revision"].as_u64().unwrap(),
        before["revision"].as_u64().unwrap() + 1
    );
    assert!(
        !after["relations"].to_string().contains("BOX-1"),
        "its relations went with it: {}",
        after["relations"]
    );
    let (_, log) = get(&s, READ, "/events/log");
    assert!(
        log.to_string().contains("BOX-1 fell off the rack"),
        "the event log has the correction: {log}"
    );
    let (_, audit) = get(&s, ADMIN, "/audit");
    assert!(
        audit.to_string().contains("world revision") && audit.to_string().contains("ci-deploy"),
        "{audit}"
    );
    // Durable: a restarted host has it, and the state directory is consistent.
    drop(s);
    let s = serve(&["--token-file", &tokens, "--state", state]);
    let (_, w) = get(&s, READ, "/world");
    assert_eq!(w["entities"], after["entities"]);
    drop(s);
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(["state", "check", state])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
