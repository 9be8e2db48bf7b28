//! `skillhost state ...`: a host's state directory, read offline.

use anyhow::Context as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// `skillhost state` subcommands.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Check that the stored world model is exactly its base with every logged
    /// transaction applied (no transaction half written) and that every row is valid,
    /// and summarise what is stored. Exits 1 if the state is damaged, listing each
    /// problem with its row or transaction. Run it on a stopped host's directory.
    Check {
        /// The state directory (`serve --state DIR`).
        dir: PathBuf,
    },
}

pub fn run(cmd: &Command) -> anyhow::Result<ExitCode> {
    match cmd {
        Command::Check { dir } => {
            if !dir.join(skillhost_state::FILE).exists() {
                anyhow::bail!(
                    "{}: no state here ({} missing)",
                    dir.display(),
                    skillhost_state::FILE
                );
            }
            let db = skillhost_state::StateDb::open(dir)
                .with_context(|| format!("cannot open {}", dir.display()))?;
            let report = match db.inspect() {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("damaged: {e}");
                    return Ok(ExitCode::FAILURE);
                }
            };
            if !report.problems.is_empty() {
                eprintln!(
                    "damaged: {}: {} problem(s) in the stored world:",
                    db.path().display(),
                    report.problems.len()
                );
                for p in &report.problems {
                    eprintln!("  {p}");
                }
                return Ok(ExitCode::FAILURE);
            }
            let runs = db.runs()?;
            let interrupted = runs
                .iter()
                .filter(|r| {
                    matches!(
                        r.record["state"].as_str(),
                        Some("queued" | "running" | "interrupted")
                    )
                })
                .count();
            println!(
                "ok: world at revision {}, consistent with {} logged transaction(s); {} run(s), {interrupted} unfinished",
                report.revision,
                report.transactions,
                runs.len()
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}
