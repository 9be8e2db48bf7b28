//! `skillhost plan`: plan a goal from the world model, and with `--execute` reach it on
//! a simulated robot under the execution monitor.

use crate::cell::Cell;
use crate::library::LibraryArgs;
use anyhow::Context as _;
use skillhost_planning::{Domain, Goal, Options, Problem, plan, read_plan, validate};
use skillhost_runtime::Runtime;
use skillhost_tasks::{Decision, MonitorOptions, run_goal};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// The world, robot and goal of a planning command.
#[derive(clap::Args)]
pub struct GoalArgs {
    /// The scenario: a file, or a shipped name (logistics, rotor-caps).
    #[arg(long)]
    pub world: String,
    /// The robot: a simulated profile (pr2, little-helper, or a profile file), or
    /// `ros2:PROFILE` for a robot driven over ROS 2 on the profile's `[ros2]`
    /// interfaces (the DDS domain from ROS_DOMAIN_ID when set; docs/ros2.md).
    #[arg(long, default_value = "pr2")]
    pub robot: String,
    /// The goal, in the descriptor language (docs/planning.md), e.g.
    /// "(and (not (empty FEEDER)) (hand-empty))"; or @FILE to read it from a file.
    #[arg(long)]
    pub goal: String,
}

impl GoalArgs {
    /// The goal's text (read from the file for `@FILE`).
    pub fn goal_text(&self) -> anyhow::Result<String> {
        match self.goal.strip_prefix('@') {
            Some(file) => std::fs::read_to_string(file)
                .map_err(|e| anyhow::anyhow!("cannot read goal file {file}: {e}")),
            None => Ok(self.goal.clone()),
        }
    }
}

/// Arguments of `skillhost plan`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    problem: GoalArgs,
    /// Execute the plan on the robot, replanning when the world disagrees.
    #[arg(long)]
    execute: bool,
    /// Scripted disturbances for the simulator (TOML, docs/simulator.md); with --execute.
    #[arg(long, requires = "execute")]
    disturb: Option<PathBuf>,
    /// Random faults for the simulator (TOML: seed, missed-detection, gripper-slip,
    /// navigation-failure, navigation-deviation, [moved-station]; docs/simulator.md);
    /// with --execute.
    #[arg(long, requires = "execute")]
    faults: Option<PathBuf>,
    /// Seed of the simulator's noise and sampling.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Planning time budget per plan [s].
    #[arg(long, default_value_t = 2.0)]
    budget: f64,
    /// Use this plan (IPC format, e.g. from Metric-FF on `skillhost pddl export`'s
    /// files) instead of planning: it is checked against the world model and, with
    /// --execute, run under the monitor, which replans if the world disagrees.
    #[arg(long)]
    plan: Option<PathBuf>,
    /// Print the plan (or the run's report) as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// With --execute: write the simulator's event log here (JSON lines).
    #[arg(long, requires = "execute")]
    events: Option<PathBuf>,
    /// With --execute: record the run as MCAP to this file (joint states, tf, base pose,
    /// detections, world-model changes, the monitor's decisions; docs/ros2.md).
    #[arg(long, requires = "execute", value_name = "FILE.mcap")]
    record: Option<PathBuf>,
    #[command(flatten)]
    library: LibraryArgs,
}

fn print_decision(d: &Decision) {
    match d {
        Decision::Planned {
            cause,
            steps,
            cost,
            optimal,
            planning_ms,
        } => {
            println!(
                "plan ({cause}): {} skills, cost {cost}{} — {planning_ms:.0} ms",
                steps.len(),
                if *optimal { ", optimal" } else { "" }
            );
            for (i, s) in steps.iter().enumerate() {
                println!("  {:>2}. {s}", i + 1);
            }
        }
        Decision::Step(r) => println!(
            "  [{}] {} {} ({:.1} s)",
            r.step,
            if r.succeeded() { "ok    " } else { "FAILED" },
            r.skill,
            r.sim_time
        ),
        Decision::Corrected { what } => println!("  world model corrected: {what}"),
        Decision::Excluded { skill, reason } => println!("  excluded {skill}: {reason}"),
        Decision::SkillsChanged { .. }
        | Decision::EffectsMissing { .. }
        | Decision::LookAgain { .. }
        | Decision::Avoided { .. } => {
            println!("  {}", d.summary())
        }
        Decision::GoalReached => println!("goal reached"),
        Decision::Unverified { unconfirmed } => {
            println!(
                "goal unverified: the world model says it holds, but these were not confirmed:"
            );
            for u in unconfirmed {
                println!("  - {u}");
            }
        }
        Decision::GaveUp { reason } => println!("gave up: {reason}"),
    }
}

/// Runs `skillhost plan`.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let goal = args.problem.goal_text()?;
    if !(args.budget.is_finite() && args.budget > 0.0) {
        anyhow::bail!("--budget must be a positive number of seconds");
    }
    let rt = Runtime::new(Default::default())?;
    let library = args.library.load(&rt)?;
    let mut cell = Cell::disturbed(
        &args.problem.world,
        &args.problem.robot,
        args.seed,
        args.disturb.as_deref(),
        args.faults.as_deref(),
    )?;
    let planner = Options {
        time_budget: Duration::from_secs_f64(args.budget),
        ..Options::default()
    };
    let problem = Problem::from_world(&*cell.ctx.world.read())?;
    let g = Goal::parse(&goal, &problem)?;
    let domain = Domain::from_skills(library.iter().map(|s| s.descriptor()));
    let imported = match &args.plan {
        None => None,
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            let steps = read_plan(&text, &domain, &problem)
                .map_err(|e| anyhow::anyhow!("{}:{e}", path.display()))?;
            let cost = match validate(&domain, &problem, &g, &steps) {
                Ok(cost) => {
                    eprintln!(
                        "imported plan: {} steps, cost {cost}, valid in the world model",
                        steps.len()
                    );
                    cost
                }
                Err(why) if args.execute => {
                    eprintln!("imported plan does not apply ({why}); the monitor will replan");
                    f64::NAN
                }
                Err(why) => {
                    println!("plan invalid: {why}");
                    return Ok(ExitCode::FAILURE);
                }
            };
            Some((steps, cost))
        }
    };
    if !args.execute {
        if let Some((steps, cost)) = imported {
            for s in &steps {
                println!("{s}");
            }
            println!("; cost = {cost}");
            return Ok(ExitCode::SUCCESS);
        }
        for e in &domain.excluded {
            eprintln!("note: {} is not planned with: {}", e.skill, e.reason);
        }
        return match plan(&domain, &problem, &g, &planner) {
            Ok(p) if args.json => {
                println!("{}", serde_json::to_string_pretty(&p)?);
                Ok(ExitCode::SUCCESS)
            }
            Ok(p) => {
                for s in &p.steps {
                    println!("{s}");
                }
                println!(
                    "; cost = {} ({} skills{}; first plan {:.0} ms, {:.0} ms in all, {} states)",
                    p.cost,
                    p.steps.len(),
                    if p.optimal {
                        ", optimal"
                    } else {
                        ", best found within the budget"
                    },
                    p.first_ms,
                    p.total_ms,
                    p.expanded
                );
                Ok(ExitCode::SUCCESS)
            }
            Err(why) => {
                eprintln!("no plan: {why}");
                Ok(ExitCode::FAILURE)
            }
        };
    }
    eprintln!("{}", cell.place);
    let recorder = args.record.as_deref().map(|p| cell.record(p)).transpose()?;
    let opts = MonitorOptions {
        planner,
        initial_plan: imported.map(|(steps, _)| steps),
        ..MonitorOptions::default()
    };
    let json = args.json;
    let report = run_goal(&rt, &library, &cell.ctx, &goal, &opts, &mut |d| {
        if let Some(r) = &recorder {
            crate::record::event(r, "decision", d);
        }
        if !json {
            print_decision(d);
        }
    });
    if let (Some(r), Ok(report)) = (&recorder, &report) {
        crate::record::event(r, "goal-finished", report);
    }
    crate::record::finish(recorder);
    let report = report?;
    match (&args.events, cell.event_log()) {
        (Some(path), Some(log)) => {
            if let Err(e) = std::fs::write(path, log) {
                eprintln!("warning: cannot write {}: {e}", path.display());
            }
        }
        (Some(path), None) => eprintln!(
            "warning: {} not written: a ROS 2 robot keeps its own log",
            path.display()
        ),
        (None, _) => {}
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{}: {} skills executed, {} replans, {:.1} s {}, cost {}",
            if report.succeeded {
                "succeeded"
            } else if !report.unconfirmed.is_empty() {
                "UNVERIFIED"
            } else {
                "FAILED"
            },
            report.skills_executed,
            report.replans,
            report.sim_time,
            cell.clock_word(),
            report.cost
        );
    }
    Ok(if report.succeeded {
        ExitCode::SUCCESS
    } else if !report.unconfirmed.is_empty() {
        ExitCode::from(UNVERIFIED)
    } else {
        ExitCode::FAILURE
    })
}

/// Exit code of a run whose goal holds in the model but was not confirmed.
pub const UNVERIFIED: u8 = 3;
