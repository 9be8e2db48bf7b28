//! `skillhost pddl ...`: the planning domain and problem as PDDL files.

use crate::library::LibraryArgs;
use crate::sim::Cell;
use anyhow::Context as _;
use skillhost_planning::{Domain, Goal, Problem, domain_pddl, problem_pddl};
use skillhost_runtime::Runtime;
use std::path::PathBuf;
use std::process::ExitCode;

/// `skillhost pddl` subcommands.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Write the domain of the loaded skills and the problem of a scenario's world model
    /// as PDDL 2.1 (`domain.pddl`, `problem.pddl`), for Metric-FF, ENHSP or others.
    Export(ExportArgs),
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
        Command::Export(a) => {
            let goal = a.problem.goal_text()?;
            let rt = Runtime::new(Default::default())?;
            let library = a.library.load(&rt)?;
            let cell = Cell::new(&a.problem.world, &a.problem.robot, 1)?;
            let problem =
                Problem::from_world(&*cell.ctx.world.read().unwrap_or_else(|p| p.into_inner()))?;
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
