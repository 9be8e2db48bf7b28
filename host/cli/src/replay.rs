//! `skillhost replay`: re-run a recorded execution offline, against its trace.

use crate::library::LibraryArgs;
use anyhow::{Context as _, bail};
use skillhost_runtime::trace::{TRACE_FORMAT, Trace};
use skillhost_runtime::{ImportPolicy, Runtime, Skill};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `skillhost replay`.
#[derive(clap::Args)]
pub struct Args {
    /// The trace (JSON), written by `exec --trace`, `run --traces`, or fetched from a
    /// running host with `skillhost runs ID --trace STEP`.
    trace: PathBuf,
    /// Replay this build instead of the recorded component: the report names the first
    /// call where it behaves differently. Default: the skill of that name in the
    /// library (its SHA-256 is compared with the recorded one).
    #[arg(long, value_name = "NEW.wasm")]
    wasm: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    library: LibraryArgs,
}

/// Writes `trace` as pretty JSON to `path`.
pub fn write_trace(path: &Path, trace: &Trace) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(trace)?;
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

/// Reads a trace file, checking its format.
pub fn read_trace(path: &Path) -> anyhow::Result<Trace> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let format = serde_json::from_str::<serde_json::Value>(&text)
        .with_context(|| format!("{}: not JSON", path.display()))?
        .get("format")
        .and_then(serde_json::Value::as_u64);
    if format != Some(u64::from(TRACE_FORMAT)) {
        bail!(
            "{}: not a skillhost trace of format {TRACE_FORMAT} (found format {format:?})",
            path.display()
        );
    }
    serde_json::from_str(&text).with_context(|| format!("{}: not a readable trace", path.display()))
}

/// Runs `skillhost replay`.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let trace = read_trace(&args.trace)?;
    let rt = Runtime::new(Default::default())?;
    let (loaded, library);
    let skill: &Skill = match &args.wasm {
        Some(w) => {
            loaded = rt
                .load_file(w, &ImportPolicy::default())
                .with_context(|| format!("{} was rejected", w.display()))?;
            &loaded
        }
        None => {
            library = args.library.load(&rt)?;
            library.get(&trace.skill).with_context(|| {
                format!(
                    "skill `{}` is not in the library {}: pass the component with --wasm",
                    trace.skill,
                    args.library.dirs_text()
                )
            })?
        }
    };
    if skill.name() != trace.skill {
        bail!(
            "the trace is of `{}`, the component is `{}`",
            trace.skill,
            skill.name()
        );
    }
    let report = rt.replay(skill, &trace)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{} {} on {}: {} events recorded ({})",
            trace.skill,
            trace.version,
            trace.robot,
            trace.events.len(),
            trace.outcome
        );
        println!(
            "component: {}",
            if report.same_component {
                format!(
                    "the recorded one (sha256 {})",
                    short(&trace.component_sha256)
                )
            } else {
                format!(
                    "a different build (sha256 {}; recorded {})",
                    short(skill.digest()),
                    short(&trace.component_sha256)
                )
            }
        );
        match &report.divergence {
            None => println!(
                "identical: all {} events reproduced exactly ({:.1} ms)",
                report.events,
                report.wall_time * 1e3
            ),
            Some(d) => println!(
                "diverged after {} of {} events: {d}",
                report.agreed, report.events
            ),
        }
    }
    Ok(if report.identical() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn short(digest: &str) -> &str {
    &digest[..digest.len().min(12)]
}
