//! `skillhost fleet ...` as an operator runs it, for the fleet tests and benches.
#![allow(
    dead_code,
    reason = "each test or bench uses its own part of the helpers"
)]

use std::process::Command;

/// `skillhost fleet ARGS --fleet URL`: (exit code, stdout, stderr).
pub fn fleet(url: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_skillhost"))
        .arg("fleet")
        .args(args)
        .args(["--fleet", url])
        .output()
        .unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (
        out.status.code().unwrap_or(-1),
        text(&out.stdout),
        text(&out.stderr),
    )
}

/// How many hosts `fleet status` shows live (0 while it fails, e.g. during an election).
pub fn live_hosts(url: &str) -> usize {
    let (code, out, _) = fleet(url, &["status", "--json"]);
    if code != 0 {
        return 0;
    }
    let v: serde_json::Value = serde_json::from_str(&out).unwrap_or_default();
    v["hosts"].as_array().map_or(0, Vec::len)
}
