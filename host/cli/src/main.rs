//! `skillhost`: inspect skill components and run them.

mod conformance;
mod exec;
mod inspect;
mod library;
mod pddl;
mod plan;
mod run;
mod sim;

use clap::{Parser, Subcommand};
use skillhost_runtime::{ImportPolicy, Interface};
use std::process::ExitCode;

/// skillhost — a runtime for robot skills as sandboxed WebAssembly components.
#[derive(Parser)]
#[command(name = "skillhost", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Show a skill component's descriptor, imports, required capabilities and size.
    ///
    /// The component is fully validated as the host would load it (a component of the
    /// skill world, allowed imports, a valid descriptor); a rejected component prints
    /// the reason and exits with status 2.
    Inspect(inspect::Args),
    /// Execute a skill once and report every phase, primitive call and world-model
    /// change: on a simulated robot in a scenario (`--world`, `--robot`), or in the
    /// built-in test cell (a table with BOX-1 in front of the in-memory test robot).
    /// Exits 1 if the skill did not succeed.
    Exec(exec::Args),
    /// Run a programmed task (a TOML list of skill calls) on a simulated robot: a
    /// progress line per step, then a report of each step's result, simulated time and
    /// world-model changes, and an event log for `skillhost sim render`. The task is
    /// checked against the skills and the world model before anything runs. Exits 1 if
    /// a step fails, 2 if the task cannot start.
    Run(run::Args),
    /// Run the plugins' conformance cases on the simulated robot profiles and print a
    /// table plugin × profile × case → pass/fail, simulated time, reason. Each plugin
    /// ships its cases in a conformance.toml (docs/conformance.md). Exits 1 if any case
    /// fails.
    Conformance(conformance::Args),
    /// Plan a goal from the world model with the loaded skills and print the plan in IPC
    /// format (`(skill arg ...)` lines, `; cost = N` last); with `--execute`, reach it on
    /// the simulated robot, replanning when a step fails or the goal does not hold.
    /// Exits 1 if there is no plan or the goal was not reached.
    Plan(plan::Args),
    /// PDDL: the planning domain and problem as files for other planners.
    #[command(subcommand)]
    Pddl(pddl::Command),
    /// The simulator: pictures of scenarios and runs.
    #[command(subcommand)]
    Sim(sim::Command),
}

/// `--allow` value: host interfaces a skill may import.
#[derive(clap::Args, Clone, Debug)]
pub struct PolicyArgs {
    /// Host interfaces the skill may import, comma-separated (default: all of
    /// world-model, arm, gripper, base, perception, robot, log).
    #[arg(long, value_delimiter = ',', value_parser = parse_interface)]
    allow: Option<Vec<Interface>>,
}

impl PolicyArgs {
    fn policy(&self) -> ImportPolicy {
        match &self.allow {
            Some(list) => ImportPolicy::allow(list.iter().copied()),
            None => ImportPolicy::default(),
        }
    }
}

fn parse_interface(s: &str) -> Result<Interface, String> {
    Interface::from_name(s).ok_or_else(|| {
        let all: Vec<_> = Interface::ALL.iter().map(|i| i.name()).collect();
        format!("unknown interface `{s}` (known: {})", all.join(", "))
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Inspect(a) => inspect::run(a),
        Command::Exec(a) => exec::run(a),
        Command::Run(a) => run::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Pddl(c) => pddl::run(c),
        Command::Conformance(a) => conformance::run(a),
        Command::Sim(c) => sim::run(c),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
