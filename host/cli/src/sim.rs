//! `skillhost sim ...`: the simulator's own commands, and loading scenarios and
//! profiles by name or path for the other commands.

use anyhow::{Context as _, bail};
use skillhost_sim::{Profile, Scenario, events, render};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `skillhost sim` subcommands.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Write a top-down SVG picture of a scenario: fixtures, items, labelled with ids;
    /// with `--run`, also the robot's start and end footprint, the path it drove, where
    /// items were left and where a blind motion collided.
    Render(RenderArgs),
    /// Serve a simulated robot as a ROS 2 robot over DDS, until Ctrl-C: joint states, tf
    /// and odometry 50 times a second, and the arm's FollowJointTrajectory, the
    /// gripper's GripperCommand and Nav2's NavigateToPose action servers, and velocity
    /// control on cmd_vel (docs/ros2.md). Any ROS 2 node on the same domain can drive
    /// it; nothing needs a ROS installation.
    Ros2(Ros2Args),
}

/// Arguments of `skillhost sim ros2`.
#[derive(clap::Args)]
pub struct Ros2Args {
    /// Robot profile: pr2, little-helper, or a profile file.
    #[arg(long, default_value = "pr2")]
    robot: String,
    /// Scenario: a file, or a shipped one (logistics, rotor-caps).
    #[arg(long, default_value = "logistics")]
    world: String,
    /// Seed of the simulator's noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The DDS domain, 0 to 232.
    #[arg(long, env = "ROS_DOMAIN_ID", default_value_t = 0)]
    domain_id: u16,
    /// How service and action requests are matched to replies: `enhanced` (ROS 2's
    /// default middleware, rmw_fastrtps) or `cyclone` (rmw_cyclonedds).
    #[arg(long, default_value = "enhanced", value_parser = service_mapping)]
    service_mapping: skillhost_ros2::ServiceMapping,
}

fn service_mapping(s: &str) -> Result<skillhost_ros2::ServiceMapping, String> {
    match s {
        "enhanced" => Ok(skillhost_ros2::ServiceMapping::Enhanced),
        "cyclone" => Ok(skillhost_ros2::ServiceMapping::Cyclone),
        _ => Err(format!("`{s}`: enhanced or cyclone")),
    }
}

/// `skillhost sim ros2`.
fn serve_ros2(a: &Ros2Args) -> anyhow::Result<ExitCode> {
    let scenario = scenario(&a.world)?;
    let profile = std::sync::Arc::new(profile(&a.robot)?);
    let robot = skillhost_sim::SimRobot::new(profile.clone(), &scenario, a.seed);
    let interfaces = skillhost_ros2::Interfaces {
        domain_id: a.domain_id,
        service_mapping: a.service_mapping,
        ..Default::default()
    };
    let server = skillhost_sim_ros2::SimServer::start(robot, interfaces)
        .context("serving the simulator on ROS 2")?;
    let i = server.interfaces();
    // A closed standard output (a caller that read only the first line) must not stop
    // the robot: write errors are ignored.
    use std::io::Write as _;
    let mut out = std::io::stdout();
    let _ = writeln!(
        out,
        "serving the simulated {} in `{}` (seed {}) as a ROS 2 robot on DDS domain {}",
        profile.name, scenario.name, a.seed, i.domain_id
    );
    for (what, name) in i.names() {
        let _ = writeln!(out, "  {what}: {name}");
    }
    let _ = writeln!(out, "Ctrl-C stops it");
    let _ = out.flush();
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?
        .block_on(async {
            let _ = tokio::signal::ctrl_c().await;
        });
    drop(server);
    Ok(ExitCode::SUCCESS)
}

/// Arguments of `skillhost sim render`.
#[derive(clap::Args)]
pub struct RenderArgs {
    /// A scenario file, or the name of a shipped one (logistics, rotor-caps).
    scenario: String,
    /// An event log written by `skillhost exec --events` (JSON lines).
    #[arg(long)]
    run: Option<PathBuf>,
    /// Output file (default: <scenario name>.svg in the current directory).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// A scenario from a path, or a shipped one by name.
pub fn scenario(name: &str) -> anyhow::Result<Scenario> {
    let path = Path::new(name);
    if path.extension().is_some() || path.exists() {
        Ok(Scenario::load(path)?)
    } else {
        Scenario::shipped(name).with_context(|| {
            format!(
                "`{name}` is neither a scenario file nor a shipped scenario (logistics, rotor-caps)"
            )
        })
    }
}

/// A robot profile from a path, or a shipped one by name.
pub fn profile(name: &str) -> anyhow::Result<Profile> {
    Ok(Profile::named(name)?)
}

pub fn run(cmd: &Command) -> anyhow::Result<ExitCode> {
    match cmd {
        Command::Ros2(a) => serve_ros2(a),
        Command::Render(a) => {
            let s = scenario(&a.scenario)?;
            let log = match &a.run {
                Some(p) => {
                    let text = std::fs::read_to_string(p)
                        .with_context(|| format!("cannot read {}", p.display()))?;
                    match events::from_json_lines(&text) {
                        Ok(e) => e,
                        Err(e) => bail!("{}: not an event log: {e}", p.display()),
                    }
                }
                None => Vec::new(),
            };
            let out = a
                .output
                .clone()
                .unwrap_or_else(|| PathBuf::from(format!("{}.svg", s.name)));
            std::fs::write(&out, render::render(&s, &log))
                .with_context(|| format!("cannot write {}", out.display()))?;
            println!("{}", out.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}
