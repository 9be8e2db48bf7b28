//! A real `skillhost serve` process for the service tests, and calls to it.
#![allow(dead_code, reason = "each test file uses its own part of the helpers")]

pub mod browser;
pub mod fleet_cli;
pub mod nats;

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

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
