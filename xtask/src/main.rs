//! Project automation. Every command does its own set-up, so a fresh machine needs
//! nothing but rustup's cargo:
//!
//! - `cargo xtask demo`          — build everything, run the kanban exchange on both
//!   simulated robots (pictures in target/demo/), then the conformance suite
//! - `cargo xtask test`          — build the plugins, install nats-server, chromium and
//!   chromium-driver if missing (the fleet's tests run real NATS servers, the console's a
//!   real browser; Debian packages, as root), build the release host (the hostile suite
//!   attacks it too), then run the whole test suite
//! - `cargo xtask fleet-demo`    — a local NATS server, four hosts of both robots, a
//!   staged rollout with a wave that fails the gate and is rolled back, a fleet goal
//! - `cargo xtask build-plugins` — install the wasm32-wasip2 target if missing and build
//!   every guest crate (plugins/*, tests/plugins/*, examples/*) into target/wasm32-wasip2/guest/,
//!   and the shipped skills (plugins/*) into the library target/skills/; the Python
//!   skills (plugins/python/*) with componentize-py (installed into target/python/ if
//!   missing) into target/python-skills/
//! - `cargo xtask bench`         — build the plugins and run the benchmarks (release)
//! - `cargo xtask lint`          — rustfmt check and clippy with warnings denied
//! - `cargo xtask fuzz [SECONDS] [TARGET...]` — run the fuzz targets (fuzz/) for a
//!   bounded time each, installing cargo-fuzz if missing; prints executions and crashes

mod fleet_demo;
mod python;
mod system;

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

const TARGET: &str = "wasm32-wasip2";
const GUEST_PROFILE: &str = "guest";
const GUEST_DIRS: [&str; 3] = ["plugins", "tests/plugins", "examples"];

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rest = &args.get(1..).unwrap_or_default();
    match args.first().map(String::as_str) {
        Some("build-plugins") => build_plugins(),
        Some("test") => {
            build_plugins()?;
            // CI runs this command only: the lint is part of it.
            step("lint: cargo fmt --check, clippy -D warnings");
            lint()?;
            // The fleet's tests run real NATS servers; the console's a real browser.
            system::ensure_nats_server()?;
            system::ensure_chromium()?;
            // The ROS 2 tests talk to us through Cyclone DDS, a peer that is not ours.
            python::ensure_test_packages(&root())?;
            // The hostile suite attacks a release host too: memory and timing are what
            // users get only there.
            step("building the release host for the hostile suite");
            cargo(
                &[
                    "build",
                    "--locked",
                    "--release",
                    "-p",
                    "skillhost-cli",
                    "--bin",
                    "skillhost",
                ],
                &[],
            )?;
            let release = target_dir().join("release").join("skillhost");
            step("running the test suite");
            cargo_env(
                &["test", "--locked"],
                rest,
                &[("SKILLHOST_RELEASE_BIN", release.as_path())],
            )
        }
        Some("demo") => demo(),
        Some("fleet-demo") => fleet_demo::run(&root()),
        Some("bench") => {
            build_plugins()?;
            system::ensure_nats_server()?;
            system::ensure_chromium()?;
            step("running benchmarks (release build)");
            for (package, bench) in [
                ("skillhost-runtime", "runtime"),
                ("skillhost-sim", "sim"),
                ("skillhost-conformance", "suite"),
                ("skillhost-tasks", "planner"),
                ("skillhost-tasks", "faults"),
                ("skillhost-service", "swap"),
                ("skillhost-cli", "developer"),
                ("skillhost-cli", "fleet"),
                ("skillhost-cli", "fleet_many"),
                ("skillhost-cli", "console"),
                ("skillhost-cli", "ros2"),
                ("skillhost-planning", "pddl"),
                ("skillhost-teach", "teaching"),
            ] {
                cargo(
                    &["bench", "--locked", "-p", package, "--bench", bench],
                    rest,
                )?;
            }
            Ok(())
        }
        Some("lint") => lint(),
        Some("fuzz") => fuzz(rest),
        Some("-h" | "--help" | "help") | None => {
            println!("{}", HELP);
            Ok(())
        }
        Some(other) => bail!("unknown command `{other}`\n\n{HELP}"),
    }
}

const HELP: &str = "usage: cargo xtask <command> [args for cargo]

commands:
  demo           build everything, run the kanban exchange on both simulated robots, the conformance suite
  test           build the plugins, check formatting and clippy (lint), build the release
                 host (the hostile suite attacks it as well as the debug one), then run
                 the whole test suite (`cargo test`)
  fleet-demo     a local NATS server, four hosts of both robots and a staged rollout
                 whose second wave fails the conformance gate and is rolled back
  build-plugins  install the wasm32-wasip2 target if missing and build every guest crate
  bench          build the plugins and run the benchmarks (release): runtime, simulator,
                 conformance suite and tasks, planner, faults, hot swap, developer loop,
                 the planner on generated PDDL, teaching by gestures, the web console
  lint           cargo fmt --check and clippy -D warnings on host and guest crates
  fuzz [SECONDS] [TARGET...]
                 run each fuzz target (default: all) for SECONDS (default 60) with libFuzzer,
                 growing fuzz/corpus/TARGET.tar.gz; crashes land in fuzz/artifacts/TARGET";

/// `cargo fmt --check` and clippy with warnings as errors on host and guest crates.
fn lint() -> Result<()> {
    cargo(&["fmt", "--all", "--", "--check"], &[])?;
    cargo(
        &[
            "clippy",
            "--locked",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ],
        &[],
    )?;
    cargo(
        &[
            "clippy",
            "--locked",
            "--target",
            TARGET,
            "--profile",
            GUEST_PROFILE,
        ],
        &guest_package_args()?,
    )
}

/// The fuzz targets (fuzz/fuzz_targets/*.rs).
const FUZZ_TARGETS: [&str; 10] = [
    "api",
    "scenario",
    "task",
    "expression",
    "nesting",
    "pddl",
    "descriptor",
    "snapshot",
    "sim_files",
    "conformance",
];

/// `cargo xtask fuzz [SECONDS] [TARGET...]`.
fn fuzz(args: &[String]) -> Result<()> {
    let (seconds, targets): (u64, Vec<&str>) = match args.first().map(|a| a.parse::<u64>()) {
        Some(Ok(s)) => (s, args[1..].iter().map(String::as_str).collect()),
        _ => (60, args.iter().map(String::as_str).collect()),
    };
    let targets = if targets.is_empty() {
        FUZZ_TARGETS.to_vec()
    } else {
        targets
    };
    for t in &targets {
        if !FUZZ_TARGETS.contains(t) {
            bail!(
                "no fuzz target `{t}` (targets: {})",
                FUZZ_TARGETS.join(", ")
            );
        }
    }
    let cargo_bin = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let have = Command::new(&cargo_bin)
        .args(["fuzz", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        step("installing cargo-fuzz (cargo install cargo-fuzz --locked)");
        cargo(&["install", "cargo-fuzz", "--locked"], &[])?;
    }
    let fuzz_dir = root().join("fuzz");
    let mut rows = Vec::new();
    for t in targets {
        step(&format!("fuzzing `{t}` for {seconds} s"));
        // The corpus lives in the repository as one archive per target
        // (fuzz/corpus/TARGET.tar.gz); libFuzzer works on it unpacked.
        let archive = fuzz_dir.join("corpus").join(format!("{t}.tar.gz"));
        let corpus = fuzz_dir.join("target/corpus").join(t);
        let _ = std::fs::remove_dir_all(&corpus);
        std::fs::create_dir_all(&corpus)?;
        if archive.exists() {
            run_tool(
                "tar",
                &[
                    "xzf",
                    &archive.to_string_lossy(),
                    "-C",
                    &corpus.to_string_lossy(),
                ],
            )?;
        }
        let seeds = fuzz_dir.join("seeds").join(t);
        let mut cmd = Command::new(&cargo_bin);
        // cargo-fuzz passes a few -Z flags; this is how a stable toolchain accepts them.
        cmd.env("RUSTC_BOOTSTRAP", "1")
            .args([
                "fuzz",
                "run",
                "--sanitizer",
                "none",
                "--debug-assertions",
                t,
            ])
            .arg(&corpus);
        if seeds.is_dir() {
            cmd.arg(&seeds);
        }
        let out = cmd
            .args([
                "--",
                &format!("-max_total_time={seconds}"),
                "-print_final_stats=1",
            ])
            .current_dir(&fuzz_dir)
            .output()
            .context("cannot run cargo fuzz")?;
        let log = String::from_utf8_lossy(&out.stderr);
        let stat = |name: &str| {
            log.lines()
                .find_map(|l| l.strip_prefix(&format!("stat::{name}:")))
                .map_or_else(|| "?".to_string(), |v| v.trim().to_string())
        };
        // Keep the corpus small enough to live in the repository: only inputs that add
        // coverage.
        let _ = Command::new(&cargo_bin)
            .env("RUSTC_BOOTSTRAP", "1")
            .args([
                "fuzz",
                "cmin",
                "--sanitizer",
                "none",
                "--debug-assertions",
                t,
            ])
            .arg(&corpus)
            .current_dir(&fuzz_dir)
            .output();
        std::fs::create_dir_all(fuzz_dir.join("corpus"))?;
        run_tool(
            "tar",
            &[
                "czf",
                &archive.to_string_lossy(),
                "-C",
                &corpus.to_string_lossy(),
                ".",
            ],
        )?;
        let artifacts = fuzz_dir.join("artifacts").join(t);
        let crashes = std::fs::read_dir(&artifacts).map_or(0, |d| d.count());
        if !out.status.success() {
            eprintln!(
                "{}",
                log.lines()
                    .rev()
                    .take(40)
                    .collect::<Vec<_>>()
                    .into_iter()
                    .rev()
                    .collect::<Vec<_>>()
                    .join("\n")
            );
        }
        rows.push(format!(
            "| {t} | {seconds} | {} | {} | {crashes} |",
            stat("number_of_executed_units"),
            std::fs::read_dir(&corpus).map_or(0, |d| d.count()),
        ));
    }
    println!("| target | seconds | executions | corpus files | crash artifacts |");
    println!("|---|---|---|---|---|");
    for r in rows {
        println!("{r}");
    }
    Ok(())
}

fn run_tool(tool: &str, args: &[&str]) -> Result<()> {
    let status = Command::new(tool)
        .args(args)
        .status()
        .with_context(|| format!("cannot run {tool}"))?;
    if !status.success() {
        bail!("`{tool} {}` failed ({status})", args.join(" "));
    }
    Ok(())
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask is in the workspace")
        .to_path_buf()
}

/// Cargo's target directory: `CARGO_TARGET_DIR` if set, else `target/` in the workspace.
fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root().join("target"), PathBuf::from)
}

fn step(what: &str) {
    eprintln!("==> {what}");
}

fn cargo(args: &[&str], extra: &[String]) -> Result<()> {
    cargo_env(args, extra, &[])
}

/// [`cargo`] with `env` set for it.
fn cargo_env(args: &[&str], extra: &[String], env: &[(&str, &Path)]) -> Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(&cargo)
        .args(args)
        .args(extra)
        .envs(env.iter().copied())
        .current_dir(root())
        .status()
        .with_context(|| format!("cannot run {cargo}"))?;
    if !status.success() {
        bail!("`cargo {}` failed ({status})", args.join(" "));
    }
    Ok(())
}

/// Installs the wasm32-wasip2 standard library through rustup when it is missing.
fn ensure_target() -> Result<()> {
    let out = Command::new("rustc")
        .args(["--print", "sysroot"])
        .output()
        .context("cannot run rustc")?;
    let sysroot = String::from_utf8_lossy(&out.stdout).trim().to_string();
    if Path::new(&sysroot)
        .join("lib/rustlib")
        .join(TARGET)
        .exists()
    {
        return Ok(());
    }
    step(&format!(
        "installing the {TARGET} target (rustup target add {TARGET})"
    ));
    let status = Command::new("rustup")
        .args(["target", "add", TARGET])
        .status()
        .context(
            "cannot run rustup: install the wasm32-wasip2 target for your toolchain by hand",
        )?;
    if !status.success() {
        bail!("`rustup target add {TARGET}` failed");
    }
    Ok(())
}

/// `-p NAME` for every guest crate.
fn guest_package_args() -> Result<Vec<String>> {
    let mut args = Vec::new();
    for dir in GUEST_DIRS {
        for (_, name) in guest_packages(dir)? {
            args.push("-p".into());
            args.push(name);
        }
    }
    Ok(args)
}

/// (crate directory, package name) of every crate directly under `dir`, from the
/// `name = ` line of each Cargo.toml.
fn guest_packages(dir: &str) -> Result<Vec<(PathBuf, String)>> {
    let mut entries: Vec<_> = std::fs::read_dir(root().join(dir))
        .with_context(|| format!("cannot list {dir}"))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("Cargo.toml").exists())
        .collect();
    entries.sort();
    let mut out = Vec::new();
    for crate_dir in entries {
        let manifest = crate_dir.join("Cargo.toml");
        let text = std::fs::read_to_string(&manifest)?;
        let name = text
            .lines()
            .find_map(|l| {
                l.trim()
                    .strip_prefix("name = ")
                    .map(|v| v.trim_matches('"').to_string())
            })
            .with_context(|| format!("no package name in {}", manifest.display()))?;
        out.push((crate_dir, name));
    }
    Ok(out)
}

fn build_plugins() -> Result<()> {
    ensure_target()?;
    let packages = guest_package_args()?;
    step(&format!(
        "building {} guest components for {TARGET}",
        packages.len() / 2
    ));
    cargo(
        &[
            "build",
            "--locked",
            "--target",
            TARGET,
            "--profile",
            GUEST_PROFILE,
        ],
        &packages,
    )?;
    eprintln!("    components in target/{TARGET}/{GUEST_PROFILE}/");
    skill_library()?;
    python::build_skills(&root())
}

/// Copies the shipped skills (plugins/*) into target/skills/ as `<dir name>.wasm`: the
/// library `skillhost run` and `skillhost conformance` load by default. The test
/// plugins stay out of it.
fn skill_library() -> Result<()> {
    let lib = root().join("target/skills");
    if lib.exists() {
        std::fs::remove_dir_all(&lib).with_context(|| format!("cannot clear {}", lib.display()))?;
    }
    std::fs::create_dir_all(&lib)?;
    let built = target_dir().join(TARGET).join(GUEST_PROFILE);
    let mut n = 0;
    for (dir, package) in guest_packages("plugins")? {
        let wasm = built.join(format!("{}.wasm", package.replace('-', "_")));
        let name = dir
            .file_name()
            .expect("a crate directory")
            .to_string_lossy();
        std::fs::copy(&wasm, lib.join(format!("{name}.wasm")))
            .with_context(|| format!("cannot copy {}", wasm.display()))?;
        n += 1;
    }
    eprintln!("    {n} shipped skills in target/skills/");
    Ok(())
}

fn demo() -> Result<()> {
    build_plugins()?;
    let run = |args: &[&str]| {
        let extra: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        cargo(
            &["run", "--locked", "--quiet", "-p", "skillhost-cli", "--"],
            &extra,
        )
    };
    step("building the host and inspecting the pick-from skill");
    run(&["inspect", "target/skills/pick-from.wasm"])?;
    let out = root().join("target/demo");
    std::fs::create_dir_all(&out)?;
    let mut pictures = Vec::new();
    for (robot, what) in [
        (
            "pr2",
            "PR2-like robot: planned and guarded motion, holonomic base",
        ),
        (
            "little-helper",
            "Little-Helper-like robot: blind arm, differential drive, QR codes",
        ),
    ] {
        step(&format!(
            "the kanban box exchange (examples/tasks/kanban.toml) on the {what}"
        ));
        let events = out.join(format!("kanban-{robot}.events.jsonl"));
        let picture = out.join(format!("kanban-{robot}.svg"));
        run(&[
            "run",
            "kanban",
            "--robot",
            robot,
            "--events",
            &events.display().to_string(),
            "--svg",
            &picture.display().to_string(),
        ])?;
        pictures.push(picture);
    }
    step("the same skills' conformance cases on both robots");
    run(&["conformance"])?;
    for p in pictures {
        eprintln!("    picture: {}", p.display());
    }
    Ok(())
}
