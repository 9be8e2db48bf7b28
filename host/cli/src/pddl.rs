//! `skillhost pddl ...`: the planning domain and problem as PDDL files, and our planner
//! and validator on any PDDL domain and problem in the supported fragment.

use crate::cell::Cell;
use crate::library::LibraryArgs;
use anyhow::Context as _;
use skillhost_planning::{
    Domain, Goal, Metric, Options, PddlTask, Problem, domain_pddl, plan, problem_pddl, read_pddl,
    read_plan, validate,
};
use skillhost_runtime::Runtime;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

/// `skillhost pddl` subcommands.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Write the domain of the loaded skills and the problem of a scenario's world model
    /// as PDDL 2.1 (`domain.pddl`, `problem.pddl`), for Metric-FF, ENHSP or others.
    Export(ExportArgs),
    /// Plan a PDDL domain and problem with the embedded planner: the plan on stdout in
    /// the IPC format, one `(action arg ...)` per line, `; cost = N` last; diagnostics on
    /// stderr. Exit 0 with a plan, 1 when there is none, 2 on a bad file.
    Solve(SolveArgs),
    /// Replay a plan (IPC format, e.g. another planner's) on a PDDL domain and problem:
    /// every step's preconditions, then the goal. Prints the cost, or the first step that
    /// fails and why. Exit 0 when valid, 1 when not, 2 on a bad file.
    Validate(ValidateArgs),
}

/// Arguments of `skillhost pddl solve`.
#[derive(clap::Args)]
pub struct SolveArgs {
    /// The domain file.
    domain: PathBuf,
    /// The problem file.
    problem: PathBuf,
    /// Planning time budget [s]: the best plan found by then is printed.
    #[arg(long, default_value_t = 10.0)]
    budget: f64,
    /// Stop at the first plan found (no search for cheaper ones).
    #[arg(long)]
    first: bool,
    /// Memory budget of a search pass — its packed states, queues and table of seen
    /// states [MiB]; reaching it ends the search
    /// with "memory budget of N MiB reached" (not a time-out, not a proof that there is
    /// no plan).
    #[arg(long, value_name = "MIB", default_value_t = 2048, value_parser = clap::value_parser!(u64).range(1..=1 << 20))]
    memory: u64,
}

/// Arguments of `skillhost pddl validate`.
#[derive(clap::Args)]
pub struct ValidateArgs {
    /// The domain file.
    domain: PathBuf,
    /// The problem file.
    problem: PathBuf,
    /// The plan file.
    plan: PathBuf,
}

fn read_file(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// Reads the domain and problem; `Err` carries the exit code for a bad file.
fn load(domain: &Path, problem: &Path) -> Result<PddlTask, ExitCode> {
    let texts = read_file(domain).and_then(|d| Ok((d, read_file(problem)?)));
    let (d, p) = texts.map_err(|e| {
        eprintln!("error: {e:#}");
        ExitCode::from(2)
    })?;
    let names = (domain.display().to_string(), problem.display().to_string());
    read_pddl((&names.0, &d), (&names.1, &p)).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })
}

fn solve(a: &SolveArgs) -> anyhow::Result<ExitCode> {
    if !(a.budget.is_finite() && a.budget > 0.0) {
        anyhow::bail!("--budget must be a positive number of seconds");
    }
    let t = match load(&a.domain, &a.problem) {
        Ok(t) => t,
        Err(code) => return Ok(code),
    };
    eprintln!(
        "{} / {}: {} actions, {} objects; cost = {}",
        t.domain_name,
        t.problem_name,
        t.domain.actions.len(),
        t.problem.objects.len(),
        match &t.metric {
            Metric::TotalCost => "total-cost".to_string(),
            Metric::PlanLength => "plan length (no metric)".to_string(),
            Metric::Expression(e) => format!("the metric, {e}"),
        }
    );
    let opts = Options {
        time_budget: Duration::from_secs_f64(a.budget),
        first_only: a.first,
        max_memory: (a.memory as usize) << 20,
        // Each better plan as it comes, for a long budget.
        on_better: Some(skillhost_planning::OnBetter(std::sync::Arc::new(
            |cost, ms| {
                eprintln!("; plan of cost {cost} after {ms:.0} ms");
            },
        ))),
        ..Options::default()
    };
    match plan(&t.domain, &t.problem, &t.goal, &opts) {
        Ok(p) => {
            for s in &p.steps {
                println!("{s}");
            }
            println!("; cost = {}", p.cost);
            eprintln!(
                "{} steps, cost {}{}; first plan after {:.1} ms, {} better ones, {:.0} ms in all; {} ground actions, {} states ({:.0} states/s), {} kept × about {} bytes ({:.1} MB)",
                p.steps.len(),
                p.cost,
                if p.optimal { " (optimal)" } else { "" },
                p.first_ms,
                p.improvements.saturating_sub(1),
                p.total_ms,
                p.ground_actions,
                p.expanded,
                p.expanded as f64 / (p.total_ms / 1e3).max(1e-6),
                p.kept_states.0,
                p.kept_states.1 / p.kept_states.0.max(1),
                p.kept_states.1 as f64 / 1e6
            );
            let over_time: Vec<String> = p
                .history
                .iter()
                .map(|(ms, cost)| format!("{cost} at {ms:.0} ms"))
                .collect();
            eprintln!("cost over time: {}", over_time.join(", "));
            Ok(ExitCode::SUCCESS)
        }
        Err(why) => {
            eprintln!("no plan: {why}");
            Ok(ExitCode::FAILURE)
        }
    }
}

fn check(a: &ValidateArgs) -> anyhow::Result<ExitCode> {
    let t = match load(&a.domain, &a.problem) {
        Ok(t) => t,
        Err(code) => return Ok(code),
    };
    let text = match read_file(&a.plan) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e:#}");
            return Ok(ExitCode::from(2));
        }
    };
    let steps = match read_plan(&text, &t.domain, &t.problem) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {}:{e}", a.plan.display());
            return Ok(ExitCode::from(2));
        }
    };
    match validate(&t.domain, &t.problem, &t.goal, &steps) {
        Ok(cost) => {
            println!("plan valid: {} steps, cost = {cost}", steps.len());
            Ok(ExitCode::SUCCESS)
        }
        Err(why) => {
            println!("plan invalid: {why}");
            Ok(ExitCode::FAILURE)
        }
    }
}

/// Arguments of `skillhost pddl export`.
#[derive(clap::Args)]
pub struct ExportArgs {
    #[command(flatten)]
    problem: crate::plan::GoalArgs,
    /// Directory for domain.pddl and problem.pddl (created if missing).
    #[arg(short, long, default_value = ".")]
    out: PathBuf,
    #[command(flatten)]
    library: LibraryArgs,
}

/// Runs `skillhost pddl ...`.
pub fn run(cmd: &Command) -> anyhow::Result<ExitCode> {
    match cmd {
        Command::Solve(a) => solve(a),
        Command::Validate(a) => check(a),
        Command::Export(a) => {
            let goal = a.problem.goal_text()?;
            let rt = Runtime::new(Default::default())?;
            let library = a.library.load(&rt)?;
            let cell = Cell::new(&a.problem.world, &a.problem.robot, 1)?;
            let problem = Problem::from_world(&*cell.ctx.world.read())?;
            let g = Goal::parse(&goal, &problem)?;
            let domain = Domain::from_skills(library.iter().map(|s| s.descriptor()));
            std::fs::create_dir_all(&a.out)
                .with_context(|| format!("cannot create {}", a.out.display()))?;
            let (d, p) = (a.out.join("domain.pddl"), a.out.join("problem.pddl"));
            std::fs::write(&d, domain_pddl(&domain, &problem.types))
                .with_context(|| format!("cannot write {}", d.display()))?;
            let name = format!("{}-{}", cell.scenario.name, cell.profile.name);
            std::fs::write(&p, problem_pddl(&problem, &g, &name))
                .with_context(|| format!("cannot write {}", p.display()))?;
            println!("{}\n{}", d.display(), p.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}
