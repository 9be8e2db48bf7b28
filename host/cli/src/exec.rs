//! `skillhost exec`: one execution in the built-in test cell.

use anyhow::{Context as _, bail};
use parking_lot::{Mutex, RwLock};
use skillhost_runtime::{Argument, Context, Outcome, Runtime, RuntimeConfig, testcell};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

/// Arguments of `skillhost exec`.
#[derive(clap::Args)]
pub struct Args {
    /// The skill component (.wasm).
    skill: PathBuf,
    /// An argument `name=value`: an entity id, or a number for `number` parameters.
    /// Repeat for several (e.g. `--arg object=BOX-1`).
    #[arg(long = "arg", value_name = "NAME=VALUE")]
    args: Vec<String>,
    /// Print the execution record as JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Run on a simulated robot in this scenario (a file, or a shipped name:
    /// logistics, rotor-caps) instead of the test cell.
    #[arg(long)]
    world: Option<String>,
    /// The robot: a simulated profile (pr2, little-helper, or a profile file), or
    /// `ros2:PROFILE` for a robot driven over ROS 2 on the profile's `[ros2]`
    /// interfaces (the DDS domain from ROS_DOMAIN_ID when set; docs/ros2.md).
    #[arg(long, default_value = "pr2", requires = "world")]
    robot: String,
    /// Seed of the simulator's noise and sampling.
    #[arg(long, default_value_t = 1, requires = "world")]
    seed: u64,
    /// Write the simulator's event log (JSON lines) here, for `skillhost sim render --run`.
    #[arg(long, requires = "world")]
    events: Option<PathBuf>,
    /// Record the execution's trace to this file (JSON: every import call with its
    /// arguments and result, every export's result, the component's SHA-256), to
    /// re-run it offline with `skillhost replay`.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    #[command(flatten)]
    policy: crate::PolicyArgs,
}

fn parse_arg(s: &str) -> anyhow::Result<Argument> {
    let Some((name, value)) = s.split_once('=') else {
        bail!("`--arg {s}`: expected NAME=VALUE, e.g. object=BOX-1");
    };
    Ok(match value.parse::<f64>() {
        Ok(n) => Argument::number(name, n),
        Err(_) => Argument::entity(name, value),
    })
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let rt = Runtime::new(RuntimeConfig {
        record_traces: args.trace.is_some(),
        ..Default::default()
    })?;
    let skill = rt
        .load_file(&args.skill, &args.policy.policy())
        .with_context(|| format!("{} was rejected", args.skill.display()))?;
    let arguments = args
        .args
        .iter()
        .map(|a| parse_arg(a))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let (ctx, cell, place) = match &args.world {
        Some(w) => {
            let cell = crate::cell::Cell::new(w, &args.robot, args.seed)?;
            let place = cell.place.clone();
            (cell.ctx.clone(), Some(cell), place)
        }
        None => {
            let (world, bot) = testcell::test_cell();
            let ctx = Context {
                world: Arc::new(RwLock::new(world)),
                robot: Arc::new(Mutex::new(bot)),
                cancel: Default::default(),
            };
            (ctx, None, "in the test cell".to_string())
        }
    };
    let run = rt.execute(&skill, &ctx, &arguments)?;
    if let (Some(path), Some(trace)) = (&args.trace, &run.trace) {
        crate::replay::write_trace(path, trace)?;
    }
    if let (Some(path), Some(cell)) = (&args.events, &cell) {
        let Some(log) = cell.event_log() else {
            anyhow::bail!("--events: a ROS 2 robot keeps its own log");
        };
        std::fs::write(path, log).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&run)?);
    } else {
        println!("{} {} {place}", run.skill, run.version);
        for c in &run.calls {
            match &c.error {
                None => println!("  {:<20} {:>6.2} s", c.call, c.duration),
                Some(e) => println!("  {:<20} error: {e}", c.call),
            }
        }
        for l in &run.logs {
            println!("  log {:?}: {}", l.level, l.message);
        }
        if run.logs_dropped > 0 {
            println!("  ({} log lines dropped at the cap)", run.logs_dropped);
        }
        if !run.output.is_empty() {
            println!(
                "  guest output ({} bytes kept, {} dropped):",
                run.output.len(),
                run.output_dropped
            );
            for line in run.output.lines().take(20) {
                println!("    | {line}");
            }
        }
        println!("world-model changes committed:");
        for c in &run.committed {
            println!("  {c}");
        }
        if run.committed.is_empty() {
            println!("  none");
        }
        println!("simulated time: {:.2} s", run.sim_time);
        if let Some(p) = &args.events {
            println!("event log: {}", p.display());
        }
        if let (Some(p), Some(t)) = (&args.trace, &run.trace) {
            println!("trace: {} ({} calls)", p.display(), t.events.len());
        }
        println!("result: {}", run.outcome);
        if let Outcome::Succeeded { values, .. } = &run.outcome
            && !values.is_empty()
        {
            println!("values:");
            for (name, value) in values {
                println!("  {name} = {value}");
            }
        }
    }
    Ok(if matches!(run.outcome, Outcome::Succeeded { .. }) {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
