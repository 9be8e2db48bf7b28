//! `skillhost inspect`.

use anyhow::Context as _;
use serde::Serialize;
use skillhost_runtime::{Import, Runtime, Skill};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `skillhost inspect`.
#[derive(clap::Args)]
pub struct Args {
    /// The skill component (.wasm).
    skill: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    policy: crate::PolicyArgs,
}

#[derive(Serialize)]
struct Report<'a> {
    file: String,
    size: usize,
    descriptor: &'a skillhost_domain::Descriptor,
    capabilities: Vec<&'static str>,
    /// The WIT package version the component was built against.
    wit: String,
    imports: &'a [Import],
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let rt = Runtime::new(Default::default())?;
    let skill = rt
        .load_file(&args.skill, &args.policy.policy())
        .with_context(|| format!("{} was rejected", args.skill.display()))?;
    if args.json {
        let report = Report {
            file: args.skill.display().to_string(),
            size: skill.size(),
            descriptor: &skill.descriptor().descriptor,
            capabilities: skill.capabilities().iter().map(|c| c.name()).collect(),
            wit: format!("{}@{}", skillhost_runtime::PACKAGE, skill.wit_version()),
            imports: skill.imports(),
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", text(&skill, &args.skill.display().to_string()));
    }
    Ok(ExitCode::SUCCESS)
}

fn text(skill: &Skill, file: &str) -> String {
    use std::fmt::Write;
    let d = skill.descriptor();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} {} — {}",
        d.descriptor.name, d.version, d.descriptor.summary
    );
    let _ = writeln!(
        s,
        "file:          {file} ({:.1} KiB)",
        skill.size() as f64 / 1024.0
    );
    let _ = writeln!(
        s,
        "built against: {}@{}",
        skillhost_runtime::PACKAGE,
        skill.wit_version()
    );
    let _ = writeln!(s, "parameters:");
    for p in &d.descriptor.parameters {
        let _ = writeln!(s, "  {:<12} {:<10} {}", p.name, p.type_name, p.description);
    }
    let caps: Vec<_> = skill.capabilities().iter().map(|c| c.name()).collect();
    let _ = writeln!(
        s,
        "requires:      {}",
        if caps.is_empty() {
            "nothing".into()
        } else {
            caps.join(", ")
        }
    );
    let _ = writeln!(s, "preconditions: {}", d.preconditions);
    let _ = writeln!(s, "effects:       {}", d.effects);
    let _ = writeln!(s, "cost:          {}", d.cost);
    let _ = writeln!(s, "imports:");
    for i in skill.imports() {
        let (name, class) = match i {
            Import::Host { interface } => (
                format!(
                    "{}/{interface}@{}",
                    skillhost_runtime::PACKAGE,
                    skill.wit_version()
                ),
                "host interface",
            ),
            Import::Types => (
                format!(
                    "{}/types@{}",
                    skillhost_runtime::PACKAGE,
                    skill.wit_version()
                ),
                "type definitions",
            ),
            Import::Wasi { name } => (name.clone(), "WASI, sandboxed (empty context)"),
            Import::Other { name, .. } => (name.clone(), "not provided"),
        };
        let _ = writeln!(s, "  {name:<42} {class}");
    }
    s
}
