//! A real `skillhost serve` process for the service tests, and calls to it.
#![allow(dead_code, reason = "each test file uses its own part of the helpers")]

pub mod browser;
pub mod fleet_cli;
pub mod nats;

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The virtual environment's Python (target/python), able to import `module`, or a panic
/// that says how to get it.
pub fn python(module: &str) -> std::path::PathBuf {
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../target/python/bin/python3");
    let ok = Command::new(&p)
        .args(["-c", &format!("import {module}")])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok,
        "{} cannot import {module}: run `cargo xtask test`, which installs it",
        p.display()
    );
    p
}

/// An empty scratch directory of this test process's own: `skillhost-SUITE-NAME-PID` in
/// the temporary directory, emptied first.
pub fn scratch(suite: &str, name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("skillhost-{suite}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A running `skillhost serve`; killed when dropped.
pub struct Server {
    /// The process.
    pub child: Child,
    /// Its base URL.
    pub url: String,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `skillhost serve` (the PR2-like robot, no compile cache) on a free port;
/// returns when it listens.
pub fn serve(extra: &[&str]) -> Server {
    let mut args = vec!["--no-cache"];
    args.extend(extra);
    serve_robot("pr2", &args)
}

/// Starts `skillhost serve` with robot `profile` in the logistics scenario on a free
/// port; returns when it listens.
pub fn serve_robot(profile: &str, extra: &[&str]) -> Server {
    serve_with_stderr(profile, extra, Stdio::null())
}

/// [`serve_robot`] with its standard error written to `log`.
pub fn serve_logged(profile: &str, extra: &[&str], log: &std::path::Path) -> Server {
    let file = std::fs::File::create(log).expect("a log file");
    serve_with_stderr(profile, extra, Stdio::from(file))
}

fn serve_with_stderr(profile: &str, extra: &[&str], stderr: Stdio) -> Server {
    serve_bin(
        env!("CARGO_BIN_EXE_skillhost").as_ref(),
        profile,
        extra,
        stderr,
    )
}

/// The release build of `skillhost` that `cargo xtask test` builds and names in
/// `SKILLHOST_RELEASE_BIN`, for the tests where memory or timing matter. Under CI a
/// missing one fails the test; elsewhere the test says that it ran the debug build only.
pub fn release_bin() -> Option<std::path::PathBuf> {
    match std::env::var_os("SKILLHOST_RELEASE_BIN") {
        Some(p) => {
            let p = std::path::PathBuf::from(p);
            assert!(
                p.is_file(),
                "SKILLHOST_RELEASE_BIN={} is not a file",
                p.display()
            );
            Some(p)
        }
        None if std::env::var_os("CI").is_some() => {
            panic!("CI: SKILLHOST_RELEASE_BIN is not set (`cargo xtask test` builds and sets it)")
        }
        None => {
            eprintln!(
                "NOT RUN against a release build: set SKILLHOST_RELEASE_BIN (as `cargo xtask test` does)"
            );
            None
        }
    }
}

/// `skillhost serve` from the binary `bin` with robot `profile` in the logistics
/// scenario on a free port, standard error to `stderr`; returns when it listens.
pub fn serve_bin(bin: &std::path::Path, profile: &str, extra: &[&str], stderr: Stdio) -> Server {
    serve_bin_env(bin, profile, extra, stderr, &[])
}

/// [`serve_bin`] with the environment variables `envs` set for the server.
pub fn serve_bin_env(
    bin: &std::path::Path,
    profile: &str,
    extra: &[&str],
    stderr: Stdio,
    envs: &[(&str, &str)],
) -> Server {
    let mut child = Command::new(bin)
        .envs(envs.iter().copied())
        .args([
            "serve",
            "--world",
            "logistics",
            "--robot",
            profile,
            "--listen",
            "127.0.0.1:0",
        ])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(stderr)
        .spawn()
        .expect("starts");
    // Read the address byte by byte, leaving the rest of stdout to the test.
    let mut stdout = child.stdout.take().unwrap();
    let mut line = String::new();
    let mut byte = [0u8; 1];
    while std::io::Read::read(&mut stdout, &mut byte).unwrap() == 1 && byte[0] != b'\n' {
        line.push(byte[0] as char);
    }
    child.stdout = Some(stdout);
    let url = line.trim().rsplit(" at ").next().unwrap().to_string();
    assert!(
        url.starts_with("http://127.0.0.1:") || url.starts_with("https://127.0.0.1:"),
        "{line}"
    );
    Server { child, url }
}

pub fn agent() -> ureq::Agent {
    ureq::Agent::config_builder()
        .http_status_as_error(false)
        .build()
        .into()
}

/// (status, JSON body) of a request.
pub fn call(r: Result<ureq::http::Response<ureq::Body>, ureq::Error>) -> (u16, serde_json::Value) {
    let mut r = r.expect("the server answers");
    let status = r.status().as_u16();
    let text = r.body_mut().read_to_string().unwrap_or_default();
    (
        status,
        serde_json::from_str(&text).unwrap_or(serde_json::Value::Null),
    )
}

pub fn client(s: &Server, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .args(args)
        .args(["--host", &s.url])
        .output()
        .unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (
        out.status.code().unwrap_or(-1),
        text(&out.stdout),
        text(&out.stderr),
    )
}

pub fn active(s: &Server, skill: &str) -> serde_json::Value {
    let (_, list) = call(agent().get(format!("{}/skills", s.url)).call());
    list.as_array()
        .unwrap()
        .iter()
        .find(|k| k["name"] == skill)
        .map_or(serde_json::Value::Null, |k| k["active"].clone())
}

pub fn wait_run(s: &Server, id: u64) -> serde_json::Value {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let (_, run) = call(agent().get(format!("{}/runs/{id}", s.url)).call());
        if !["queued", "running"].contains(&run["state"].as_str().unwrap_or("")) {
            return run;
        }
        assert!(Instant::now() < deadline, "run {id} did not end: {run}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Submits the shipped kanban task to `host` and waits for its run to succeed; the run.
pub fn run_kanban(host: &Server) -> serde_json::Value {
    let kanban = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/tasks/kanban.toml"
    );
    let (code, out, err) = client(host, &["task", "submit", kanban]);
    assert_eq!(code, 0, "{out}{err}");
    let id = serde_json::from_str::<serde_json::Value>(&out).unwrap()["id"]
        .as_u64()
        .unwrap();
    let run = wait_run(host, id);
    assert_eq!(run["state"], "succeeded", "{run}");
    run
}

/// A recording read back by Foxglove's MCAP reader and ROS 2 decoder
/// (tests/record/read_mcap.py): what it holds, as JSON.
pub fn read_recording(file: &std::path::Path) -> serde_json::Value {
    let script =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/record/read_mcap.py");
    let out = Command::new(python("mcap_ros2"))
        .arg(&script)
        .arg(file)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{} could not read {}: {}",
        script.display(),
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the reader prints JSON")
}

/// What every recording must be, read back ([`read_recording`]): the six channels with
/// their ROS 2 schemas and CDR, every message decoded (as many as the file's statistics
/// count, as many as the command said it `recorded` on stderr), stamps that never go
/// back, and a joint-state sample before and after every primitive (and one at the
/// start). Returns the recording.
pub fn check_recording(file: &std::path::Path, stderr: &str) -> serde_json::Value {
    let rec = read_recording(file);
    assert_eq!(rec["profile"], "ros2", "{rec}");
    let expected = [
        ("/joint_states", "sensor_msgs/msg/JointState"),
        ("/tf", "tf2_msgs/msg/TFMessage"),
        ("/base_pose", "geometry_msgs/msg/PoseStamped"),
        ("/detections", "vision_msgs/msg/Detection3DArray"),
        ("/skillhost/world_changes", "std_msgs/msg/String"),
        ("/skillhost/events", "std_msgs/msg/String"),
    ];
    let channels = rec["channels"].as_object().unwrap();
    assert_eq!(channels.len(), expected.len(), "{rec}");
    for (topic, schema) in expected {
        let c = &channels[topic];
        assert_eq!(c["schema"], schema, "{topic}: {c}");
        assert_eq!(c["schema_encoding"], "ros2msg", "{topic}: {c}");
        assert_eq!(c["message_encoding"], "cdr", "{topic}: {c}");
        let decoded = rec["counts"][topic].as_u64().unwrap_or(0);
        assert_eq!(rec["statistics"][topic], decoded, "{topic}: {rec}");
        assert!(
            stderr.contains(&format!("{topic} {decoded}")),
            "{topic}: {decoded} decoded, the command said otherwise:\n{stderr}"
        );
    }
    assert_eq!(rec["monotonic"], true, "{rec}");
    let primitives = rec["events"]["primitive"].as_u64().unwrap();
    assert!(primitives > 0, "{rec}");
    assert_eq!(rec["joint_samples"], 1 + 2 * primitives, "{rec}");
    assert_eq!(rec["counts"]["/base_pose"], 1 + 2 * primitives, "{rec}");
    let edges = rec["tf_edges"].as_array().unwrap();
    for edge in ["map>base_link", "base_link>tool0"] {
        assert!(edges.iter().any(|e| e == edge), "{edge}: {rec}");
    }
    rec
}
