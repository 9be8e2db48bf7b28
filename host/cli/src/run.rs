//! `skillhost run`: a programmed task on a simulated robot, or one driven over ROS 2.

use crate::cell::Cell;
use crate::library::LibraryArgs;
use skillhost_runtime::Runtime;
use skillhost_tasks::{Progress, Task, TaskReport};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `skillhost run`.
#[derive(clap::Args)]
pub struct Args {
    /// The task file (TOML, see docs/tasks.md), or a shipped task's name (kanban,
    /// clear-workstation, rotor-caps-little-helper, rotor-caps-pr2).
    task: String,
    /// The robot: a simulated profile (pr2, little-helper, or a profile file), or
    /// `ros2:PROFILE` for a robot driven over ROS 2 on the profile's `[ros2]`
    /// interfaces (the DDS domain from ROS_DOMAIN_ID when set; docs/ros2.md).
    #[arg(long, default_value = "pr2")]
    robot: String,
    /// The scenario: a file, or a shipped name (logistics, rotor-caps). Default: the
    /// task's `world`.
    #[arg(long)]
    world: Option<String>,
    /// Seed of the simulator's noise and sampling.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print the report as JSON on stdout (progress goes to stderr).
    #[arg(long)]
    json: bool,
    /// Where to write the simulator's event log (JSON lines) for `skillhost sim render
    /// --run`; default: <task>-<robot>-<seed>.events.jsonl in the current directory.
    #[arg(long)]
    events: Option<PathBuf>,
    /// Write the trace of every skill execution to this directory
    /// (`step-N-SKILL.trace.json`), to re-run one offline with `skillhost replay`.
    #[arg(long, value_name = "DIR")]
    traces: Option<PathBuf>,
    /// Also render the run as an SVG picture to this file.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Record the run as MCAP to this file: joint states, tf, base pose, detections,
    /// world-model changes and events, with ROS 2 message schemas (opens in Foxglove
    /// and the ros2 bag tools; docs/ros2.md).
    #[arg(long, value_name = "FILE.mcap")]
    record: Option<PathBuf>,
    #[command(flatten)]
    library: LibraryArgs,
}

/// Directory of the shipped task files.
pub fn shipped_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tasks")
}

/// A task from a path, or a shipped one by name.
pub fn task(name: &str) -> anyhow::Result<Task> {
    let path = Path::new(name);
    if path.extension().is_some() || path.exists() {
        return Ok(Task::load(path)?);
    }
    let shipped = shipped_dir().join(format!("{name}.toml"));
    if shipped.exists() {
        return Ok(Task::load(&shipped)?);
    }
    let mut known: Vec<String> = std::fs::read_dir(shipped_dir())
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter_map(|e| {
                    e.path()
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                })
                .collect()
        })
        .unwrap_or_default();
    known.sort();
    anyhow::bail!(
        "`{name}` is neither a task file nor a shipped task ({})",
        known.join(", ")
    )
}

/// Prints the report; `clock` names the robot's time ("simulated", or "on the robot").
fn print_report(report: &TaskReport, clock: &str) {
    println!("report:");
    for r in &report.steps {
        println!(
            "  {:>2}. {}{} {} ({})",
            r.step,
            if report.total_steps.is_some() {
                String::new()
            } else {
                format!("[step {}] ", r.number)
            },
            r.skill,
            r.arguments_text(),
            if r.version.is_empty() {
                "-"
            } else {
                &r.version
            }
        );
        if !r.within.is_empty() {
            println!("      in {}", r.within.join(", "));
        }
        for b in &r.bindings {
            println!("      chose {b}");
        }
        println!("      {}", r.summary());
        println!(
            "      {:.1} s {clock}, {} primitive calls, {} world-model changes",
            r.sim_time,
            r.primitive_calls,
            r.changes.len()
        );
        for c in &r.changes {
            println!("        {c}");
        }
    }
    if !report.flow.is_empty() {
        println!("control flow:");
        for f in &report.flow {
            println!("  {f}");
        }
    }
    let ran = report.steps.iter().filter(|s| s.succeeded()).count();
    let of = match report.total_steps {
        Some(n) => format!("{ran}/{n} steps"),
        None => format!("{ran} skill calls"),
    };
    match &report.failure {
        None => println!("succeeded: {of}, {:.1} s {clock}", report.sim_time),
        Some(f) => println!(
            "FAILED at {f}\n{of} succeeded, {:.1} s {clock}",
            report.sim_time
        ),
    }
}

/// Runs `skillhost run`.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let task = task(&args.task)?;
    let world = match (&args.world, &task.world) {
        (Some(w), _) => w.clone(),
        (None, Some(w)) => w.clone(),
        (None, None) => anyhow::bail!(
            "{}: the task names no `world`; pass --world <scenario>",
            task.path.display()
        ),
    };
    let rt = Runtime::new(skillhost_runtime::RuntimeConfig {
        record_traces: args.traces.is_some(),
        ..Default::default()
    })?;
    let library = args.library.load(&rt)?;
    let mut cell = Cell::new(&world, &args.robot, args.seed)?;
    let recorder = args.record.as_deref().map(|p| cell.record(p)).transpose()?;
    {
        let model = cell.ctx.world.read();
        task.check(&library, &*model)?;
    }
    let mut err = std::io::stderr();
    let shape = if task.is_linear() {
        format!("{} steps", task.steps.len())
    } else {
        "with control flow".to_string()
    };
    let _ = writeln!(err, "{}: {shape} {}", task.name, cell.place);
    let report = skillhost_tasks::run(&rt, &library, &cell.ctx, &task, &mut |p| {
        if let Some(r) = &recorder {
            crate::record::progress(r, &p);
        }
        report_progress(&mut err, p)
    });
    if let Some(r) = &recorder {
        crate::record::event(r, "run-finished", &report);
    }
    crate::record::finish(recorder);
    let events = args.events.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "{}-{}-{}.events.jsonl",
            task.name, cell.profile.name, args.seed
        ))
    });
    if let Some(dir) = &args.traces {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
        for s in &report.steps {
            if let Some(t) = &s.trace {
                let file = dir.join(format!("step-{}-{}.trace.json", s.step, s.skill));
                crate::replay::write_trace(&file, t)?;
            }
        }
        let _ = writeln!(err, "traces: {}", dir.display());
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report, cell.clock_word());
    }
    // The task has run: a file that cannot be written is a warning, not a failure.
    let Some(log) = cell.event_log() else {
        if args.svg.is_some() || args.events.is_some() {
            eprintln!("warning: no event log or picture: a ROS 2 robot keeps its own log");
        }
        return Ok(exit_code(&report));
    };
    match std::fs::write(&events, &log) {
        Ok(()) if !args.json => println!("event log: {}", events.display()),
        Ok(()) => {}
        Err(e) => eprintln!("warning: cannot write {}: {e}", events.display()),
    }
    if let Some(svg) = &args.svg {
        let picture = skillhost_sim::events::from_json_lines(&log)
            .map(|parsed| skillhost_sim::render::render(&cell.scenario, &parsed));
        match picture.map(|p| std::fs::write(svg, p)) {
            Ok(Ok(())) if !args.json => println!("picture: {}", svg.display()),
            Ok(Ok(())) => {}
            Ok(Err(e)) => eprintln!("warning: cannot write {}: {e}", svg.display()),
            Err(e) => eprintln!("warning: event log unreadable for the picture: {e}"),
        }
    }
    Ok(exit_code(&report))
}

/// A task's progress on stderr, one line a step.
fn report_progress(err: &mut std::io::Stderr, p: Progress<'_>) {
    match p {
        Progress::Starting {
            step,
            total: Some(total),
            skill,
            ..
        } => {
            let _ = write!(err, "[{step}/{total}] {skill} ... ");
            let _ = err.flush();
        }
        Progress::Starting {
            step,
            total: None,
            number,
            skill,
        } => {
            let _ = write!(err, "[{step}] step {number}: {skill} ... ");
            let _ = err.flush();
        }
        Progress::Flow(text) => {
            let _ = writeln!(err, "{text}");
        }
        Progress::Finished(r) => {
            let _ = writeln!(
                err,
                "{} ({:.1} s) {}",
                if r.succeeded() { "ok" } else { "FAILED" },
                r.sim_time,
                r.arguments_text()
            );
        }
    }
}

fn exit_code(report: &TaskReport) -> ExitCode {
    if report.succeeded {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
