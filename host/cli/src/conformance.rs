//! `skillhost conformance`: every plugin's conformance cases on every robot profile.

use crate::library::LibraryArgs;
use anyhow::{Context as _, bail};
use skillhost_conformance::{CaseResult, Suite, Verdict, run_case};
use skillhost_runtime::{ImportPolicy, Runtime};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Arguments of `skillhost conformance`.
#[derive(clap::Args)]
pub struct Args {
    /// What to test: skill components (.wasm, with `<name>.conformance.toml` or
    /// `conformance.toml` beside them), conformance files, or plugin directories holding
    /// a conformance.toml. Default: every plugin in this checkout's plugins/.
    targets: Vec<PathBuf>,
    /// Robot profiles to run on (shipped names or profile files), comma-separated;
    /// `ros2:PROFILE` runs the cases with the simulated robot served on ROS 2 and
    /// driven over DDS (on the profile's domain, or ROS_DOMAIN_ID).
    #[arg(long, value_delimiter = ',', default_value = "pr2,little-helper")]
    robots: Vec<String>,
    /// Print the results as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Cases run in parallel (default: the machine's cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// The conformance file for the .wasm components given, instead of the one beside
    /// each (a project's `conformance.toml` next to its `target/`).
    #[arg(long, value_name = "FILE")]
    cases: Option<PathBuf>,
    #[command(flatten)]
    library: LibraryArgs,
}

/// The plugins/ directory of this checkout.
fn plugins_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../plugins")
}

/// Conformance files of `dir`'s immediate subdirectories.
fn suites_under(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot list {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path().join("conformance.toml")))
        .filter(|p| p.exists())
        .collect();
    out.sort();
    Ok(out)
}

/// The cases file of a component: `<stem>.conformance.toml`, else `conformance.toml`,
/// beside it.
fn cases_of(wasm: &Path) -> anyhow::Result<PathBuf> {
    let dir = wasm.parent().unwrap_or(Path::new("."));
    let stem = wasm.file_stem().unwrap_or_default().to_string_lossy();
    for p in [
        dir.join(format!("{stem}.conformance.toml")),
        dir.join("conformance.toml"),
    ] {
        if p.exists() {
            return Ok(p);
        }
    }
    bail!(
        "{}: no conformance cases beside it ({stem}.conformance.toml or conformance.toml; see docs/conformance.md)",
        wasm.display()
    )
}

fn table(results: &[CaseResult]) {
    let w =
        |f: fn(&CaseResult) -> usize, min: usize| results.iter().map(f).max().unwrap_or(0).max(min);
    let (ws, wr, wc) = (
        w(|r| r.skill.len(), 6),
        w(|r| r.robot.len(), 5),
        w(|r| r.case.chars().count(), 4),
    );
    println!(
        "{:<ws$}  {:<wr$}  {:<wc$}  {:<6} {:>9}  detail",
        "plugin", "robot", "case", "result", "sim time"
    );
    for r in results {
        let (verdict, detail) = match &r.verdict {
            Verdict::Pass => ("pass", r.observed.clone()),
            Verdict::Fail(why) => ("FAIL", why.clone()),
            Verdict::Error(why) => ("ERROR", why.clone()),
        };
        let detail: String = detail.chars().take(110).collect();
        println!(
            "{:<ws$}  {:<wr$}  {:<wc$}  {:<6} {:>7.1} s  {detail}",
            r.skill,
            r.robot,
            r.case,
            verdict,
            r.sim_time,
            wc = wc + r.case.len() - r.case.chars().count()
        );
    }
}

/// Runs `skillhost conformance`.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let rt = Runtime::new(Default::default())?;
    let mut library = args.library.load(&rt)?;
    let mut files = Vec::new();
    if args.targets.is_empty() {
        files = suites_under(&plugins_dir())?;
        if files.is_empty() {
            bail!("no plugins/*/conformance.toml found");
        }
    }
    if args.cases.is_some()
        && !args
            .targets
            .iter()
            .any(|t| t.extension().is_some_and(|x| x == "wasm"))
    {
        bail!("--cases is for the .wasm components given: name at least one");
    }
    for t in &args.targets {
        if t.extension().is_some_and(|x| x == "wasm") {
            let skill = rt
                .load_file(t, &ImportPolicy::default())
                .with_context(|| format!("{} was rejected", t.display()))?;
            library.replace(Arc::new(skill));
            match &args.cases {
                Some(c) if !files.contains(c) => files.push(c.clone()),
                Some(_) => {}
                None => files.push(cases_of(t)?),
            }
        } else if t.is_dir() {
            let f = t.join("conformance.toml");
            if !f.exists() {
                bail!("{}: no conformance.toml in it", t.display());
            }
            files.push(f);
        } else {
            files.push(t.clone());
        }
    }
    let suites = files
        .iter()
        .map(|f| Suite::load(f))
        .collect::<Result<Vec<_>, _>>()?;
    let mut jobs = Vec::new();
    for s in &suites {
        if library.get(&s.skill).is_none() {
            bail!(
                "{}: skill `{}` is not in the library {} (pass its .wasm)",
                s.path.display(),
                s.skill,
                args.library.dirs_text()
            );
        }
        for c in &s.cases {
            for r in &args.robots {
                // A case for `pr2` is also one for `ros2:pr2`.
                let profile = r
                    .strip_prefix(skillhost_conformance::ROS2_PREFIX)
                    .unwrap_or(r);
                if c.robots
                    .as_ref()
                    .is_none_or(|rs| rs.iter().any(|x| x == profile))
                {
                    jobs.push((s, c, r.as_str()));
                }
            }
        }
    }
    let started = Instant::now();
    let bar = indicatif::ProgressBar::new(jobs.len() as u64).with_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} cases  {msg}")
            .expect("a valid template"),
    );
    if args.json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let threads = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let next = AtomicUsize::new(0);
    let mut results: Vec<Option<CaseResult>> = vec![None; jobs.len()];
    let slots: Vec<parking_lot::Mutex<&mut Option<CaseResult>>> =
        results.iter_mut().map(parking_lot::Mutex::new).collect();
    std::thread::scope(|scope| {
        for _ in 0..threads.min(jobs.len()) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some((suite, case, robot)) = jobs.get(i) else {
                        break;
                    };
                    let r = run_case(&rt, &library, suite, case, robot);
                    bar.set_message(format!("{} · {} · {}", r.skill, r.robot, r.case));
                    bar.inc(1);
                    **slots[i].lock() = Some(r);
                }
            });
        }
    });
    bar.finish_and_clear();
    drop(slots);
    let results: Vec<CaseResult> = results.into_iter().flatten().collect();
    let wall = started.elapsed().as_secs_f64();
    let passed = results.iter().filter(|r| r.passed()).count();
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "results": results,
                "passed": passed,
                "total": results.len(),
                "wall_s": wall,
            }))?
        );
    } else {
        table(&results);
        println!(
            "{passed} of {} cases passed ({} plugins × {} profiles), {wall:.1} s wall, {:.1} s simulated",
            results.len(),
            suites.len(),
            args.robots.len(),
            results
                .iter()
                .map(|r| r.sim_time + r.setup_time)
                .sum::<f64>()
        );
    }
    Ok(if passed == results.len() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
