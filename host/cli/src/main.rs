//! `skillhost`: inspect skill components, run them, plan with them, and serve and
//! operate a running host.

mod cell;
mod client;
mod conformance;
mod exec;
mod fleet;
mod inspect;
mod library;
mod new;
mod pddl;
mod plan;
mod record;
mod replay;
mod run;
mod serve;
mod signing;
mod sim;
mod state;
mod tls;
mod world;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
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
    /// Create a skill project: a working skill (`--kind manipulation|mobile|sensing`),
    /// its conformance cases and scenario, a README and `test.sh`, which builds it with
    /// `cargo build --release --target wasm32-wasip2` and runs the cases on both
    /// simulated robots. The project stands alone (outside any workspace) and depends
    /// on the SDK of this checkout (or `--sdk PATH`). `--lang python`: the same with
    /// the Python SDK, built by componentize-py.
    New(new::Args),
    /// Show a skill component's descriptor, imports, required capabilities and size.
    ///
    /// The component is fully validated as the host would load it (a component of the
    /// skill world, allowed imports, a valid descriptor); a rejected component prints
    /// the reason and exits with status 2.
    Inspect(inspect::Args),
    /// Execute a skill once and report every phase, primitive call and world-model
    /// change: on a simulated robot in a scenario (`--world`, `--robot`), or in the
    /// built-in test cell (a table with BOX-1 in front of the in-memory test robot).
    /// Exits 1 if the skill did not succeed, 2 if it could not start (a component that
    /// does not load, arguments the host refuses: an unknown entity, a wrong kind).
    Exec(exec::Args),
    /// Run a programmed task (a TOML list of skill calls, with `foreach`, `if` and
    /// `repeat-until` around them if needed) on a simulated robot: a progress line per
    /// skill call, then a report of each step's result, simulated time and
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
    /// "Reached" only when every fact the goal depends on was seen by a look that
    /// covered it (or is the robot's own state). Exits 0 when reached, 1 if there is no
    /// plan or the goal was not reached, 3 if the model says it holds but facts could
    /// not be confirmed (unverified), 2 for bad arguments.
    Plan(plan::Args),
    /// Re-run a recorded execution offline, with no robot, simulator or world model:
    /// every import is answered from the trace (`exec --trace`, `run --traces`,
    /// `runs ID --trace STEP`), and every call the component makes and every result it returns
    /// is compared with it. The recorded component reproduces it exactly; a new build
    /// (`--wasm`) is reported with the first call where it behaves differently. Exits
    /// 0 when identical, 1 when it diverged.
    Replay(replay::Args),
    /// PDDL: the planning domain and problem as files for other planners.
    #[command(subcommand)]
    Pddl(pddl::Command),
    /// The simulator: pictures of scenarios and runs.
    #[command(subcommand)]
    Sim(sim::Command),
    /// Run a long-lived host: one simulated robot, its world model and skill registry,
    /// behind an HTTP/JSON API on loopback, or elsewhere with --token-file and
    /// --tls-cert (docs/service.md). Loads the skill library
    /// first unless --empty. Stops on Ctrl-C.
    Serve(Box<serve::Args>),
    /// Skills of a running host: list, load (upload a new version), activate, rollback,
    /// unload.
    Skill {
        #[command(subcommand)]
        command: client::SkillCommand,
        #[command(flatten)]
        host: client::HostArgs,
    },
    /// Tasks on a running host.
    Task {
        #[command(subcommand)]
        command: TaskCommand,
        #[command(flatten)]
        host: client::HostArgs,
    },
    /// Goals on a running host.
    Goal {
        #[command(subcommand)]
        command: GoalCommand,
        #[command(flatten)]
        host: client::HostArgs,
    },
    /// The runs of a running host: all, one (with its report), --cancel one, or
    /// --resume an interrupted goal run.
    Runs {
        /// A run id.
        id: Option<u64>,
        /// Cancel that run (a queued one does not start; a running task stops before
        /// its next step).
        #[arg(long, conflicts_with = "resume")]
        cancel: bool,
        /// Resume that run: a goal run the host was killed or crashed in is queued
        /// again as a new run, which replans from the world as it is now.
        #[arg(long)]
        resume: bool,
        /// List the traces the host kept of that run's failed executions (step, skill,
        /// outcome); a host keeps the last 32.
        #[arg(long, conflicts_with_all = ["cancel", "resume", "trace"])]
        traces: bool,
        /// Fetch the trace of that run's failed step STEP, for `skillhost replay`.
        #[arg(long, value_name = "STEP", conflicts_with_all = ["cancel", "resume"])]
        trace: Option<usize>,
        /// Where `--trace` writes it [default: run-ID-step-STEP.trace.json].
        #[arg(long, short = 'o', requires = "trace")]
        output: Option<std::path::PathBuf>,
        #[command(flatten)]
        host: client::HostArgs,
    },
    /// Follow a running host's events (skill loads and switches, runs, steps), one
    /// JSON object per line.
    Events {
        #[command(flatten)]
        host: client::HostArgs,
    },
    /// World models: a scenario's as a robot starts in it (`show`, offline), or a
    /// running host's as a snapshot file (`export`).
    World {
        #[command(subcommand)]
        command: WorldCommand,
        #[command(flatten)]
        host: client::HostArgs,
    },
    /// A host's state directory (serve --state), offline.
    #[command(subcommand)]
    State(state::Command),
    /// The fleet: publish skills to a NATS JetStream fleet, roll them out to its hosts
    /// in gated, reversible waves, watch hosts and rollouts (docs/fleet.md). Hosts join
    /// with `serve --fleet URL --robot-id ID`.
    Fleet {
        #[command(subcommand)]
        command: fleet::Command,
        #[command(flatten)]
        conn: fleet::ConnArgs,
    },
    /// Make a signing key pair (minisign, Ed25519) for `skillhost sign`.
    Keygen(signing::KeygenArgs),
    /// Sign components: FILE.wasm.minisig next to each, which `skill load` uploads with
    /// it and `serve --require-signed` checks.
    Sign(signing::SignArgs),
}

/// `skillhost world ...`.
#[derive(Subcommand)]
enum WorldCommand {
    /// Print the world model a robot starts from in a scenario, offline: every entity's
    /// id, kind, pose, size and attributes (approach poses, `accepts`, `full`, ...),
    /// what each location holds, and the relations.
    Show(world::ShowArgs),
    /// Write the whole world model (kinds, entities, relations, revision) as JSON, for
    /// `skillhost serve --load-world`.
    Export {
        /// Output file (default: stdout).
        #[arg(short, long)]
        output: Option<std::path::PathBuf>,
    },
}

/// `skillhost task ...`.
#[derive(Subcommand)]
enum TaskCommand {
    /// Queue a task file; prints its run id.
    Submit {
        /// The task file (TOML, docs/tasks.md).
        file: std::path::PathBuf,
    },
}

/// `skillhost goal ...`.
#[derive(Subcommand)]
enum GoalCommand {
    /// Queue a goal; prints its run id.
    Submit {
        /// The goal, e.g. "(and (not (empty FEEDER)) (hand-empty))".
        goal: String,
    },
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
    s.parse().map_err(|_| {
        let all: Vec<&str> = Interface::ALL.iter().map(|i| i.name()).collect();
        format!("unknown interface `{s}` (known: {})", all.join(", "))
    })
}

/// Shown under every command's `--help`: one meaning for each status in every command.
const EXIT_STATUS: &str = "Exit status: 0 done; 1 it ran and did not succeed (a skill, \
    step, case or goal failed); 2 it could not start (bad arguments or files, a component \
    or host that refuses); 3 `plan --execute` only: the model says the goal holds but \
    facts could not be confirmed (unverified).";

/// `command` and all its subcommands, with [`EXIT_STATUS`] under their help.
fn with_exit_status(command: clap::Command) -> clap::Command {
    command
        .after_help(EXIT_STATUS)
        .mut_subcommands(with_exit_status)
}

fn main() -> ExitCode {
    let matches = with_exit_status(Cli::command()).get_matches();
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let result = match &cli.command {
        Command::New(a) => new::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Exec(a) => exec::run(a),
        Command::Run(a) => run::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Pddl(c) => pddl::run(c),
        Command::Conformance(a) => conformance::run(a),
        Command::Sim(c) => sim::run(c),
        Command::Serve(a) => serve::run(a),
        Command::Skill { command, host } => client::skill(command, host),
        Command::Task {
            command: TaskCommand::Submit { file },
            host,
        } => client::submit_task(file, host),
        Command::Goal {
            command: GoalCommand::Submit { goal },
            host,
        } => client::submit_goal(goal, host),
        Command::Runs {
            id,
            traces: true,
            host,
            ..
        } => client::traces(*id, host),
        Command::Runs {
            id,
            trace: Some(step),
            output,
            host,
            ..
        } => client::trace(*id, *step, output.as_deref(), host),
        Command::Runs {
            id,
            cancel,
            resume,
            host,
            ..
        } => client::runs(*id, *cancel, *resume, host),
        Command::Events { host } => client::events(host),
        Command::World {
            command: WorldCommand::Show(a),
            ..
        } => world::show(a),
        Command::World {
            command: WorldCommand::Export { output },
            host,
        } => client::export_world(output.as_deref(), host),
        Command::State(c) => state::run(c),
        Command::Fleet { command, conn } => fleet::run(command, conn),
        Command::Keygen(a) => signing::keygen(a),
        Command::Sign(a) => signing::sign(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
